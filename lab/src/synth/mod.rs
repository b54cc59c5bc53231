//! Procedural HDR scenes for training (`envlight synth`).
//!
//! The real pool has 118 panoramas; the paper had 2,142. This module renders equirectangular
//! HDR panoramas of procedurally built scenes, in the layout and conventions of
//! `../shared/hdri` (RGBE `.hdr`, 2:1, centre column +z, top row +y; see [`envlight::sh`]), so that
//! `envlight dataset` takes them unchanged. Each panorama comes with a JSON sidecar listing the
//! scene's parameters and its emitters' positions, colours and power, and the output folder
//! gets a `manifest.json` (`files[].{file, indoor}`) like the real pool's.
//!
//! * Indoor ([`indoor`]): box, L-shaped, corridor and hall rooms, box furniture, ceiling
//!   panels, downlights, pendants, floor and table lamps (2200–6500 K, luminous flux of real
//!   fixtures), screens, and windows / open doors onto a real outdoor panorama from the pool
//!   (training split only) or a synthetic sky; radiosity with multiple diffuse bounces.
//! * Outdoor ([`outdoor`]): Preetham clear sky, partly cloudy and CIE overcast weather, a sun of
//!   physically derived illuminance, textured ground, box buildings with shadows.
//!
//! Units are photometric (cd/m², lux, lm); the dataset's auto-exposure makes them relative.
//! Everything is deterministic per `(seed, index)`: the scene is drawn from a ChaCha8 stream and
//! rendering uses hashes, never thread-dependent state.
pub mod colour;
pub mod indoor;
pub mod noise;
pub mod outdoor;
pub mod sky;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::Vec3;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use crate::panorama::Panorama;
use colour::{blackbody_rgb, normalise_luminance};
use envlight::error::{Error, Status};
use envlight::sh;
use indoor::{
    face_axes, Aabb, Daylight, Emitter, EmitterKind, IndoorScene, Material, Rect, RoomShape, Shape,
    SolidRole, Texture,
};
use outdoor::{Building, OutdoorScene};
use sky::{Sky, Weather};

pub const GENERATOR_VERSION: &str = "envlight-synth/1";

/// Renders `f(direction)` into a `width`×`width/2` equirect panorama with `ss`×`ss` stratified
/// samples per pixel (rows in parallel).
pub fn render_equirect(
    width: usize,
    ss: usize,
    f: impl Fn(Vec3) -> [f32; 3] + Sync,
) -> Result<Panorama, Error> {
    if width < 8 || !width.is_multiple_of(2) {
        return Err(Error::invalid_argument(format!(
            "panorama width must be even and at least 8, got {width}"
        )));
    }
    let (w, h) = (width, width / 2);
    let ss = ss.clamp(1, 8);
    let inv = 1.0 / (ss * ss) as f32;
    let rows: Vec<Vec<f32>> = (0..h)
        .into_par_iter()
        .map(|y| {
            let mut row = vec![0.0f32; w * 3];
            for x in 0..w {
                let mut acc = [0.0f32; 3];
                for j in 0..ss {
                    for i in 0..ss {
                        let u = (x as f64 + (i as f64 + 0.5) / ss as f64) / w as f64;
                        let v = (y as f64 + (j as f64 + 0.5) / ss as f64) / h as f64;
                        let c = f(sh::equirect_direction(u, v).as_vec3());
                        for k in 0..3 {
                            acc[k] += c[k];
                        }
                    }
                }
                for k in 0..3 {
                    row[x * 3 + k] = acc[k] * inv;
                }
            }
            row
        })
        .collect();
    Panorama::new(w, h, rows.concat())
}

// ---------------------------------------------------------------------------------------------
// Random draws

struct Rng(ChaCha8Rng);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(ChaCha8Rng::seed_from_u64(seed))
    }
    fn unit(&mut self) -> f32 {
        (self.0.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }
    fn log_range(&mut self, lo: f32, hi: f32) -> f32 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }
    fn chance(&mut self, p: f32) -> bool {
        self.unit() < p
    }
    fn int(&mut self, lo: usize, hi_inclusive: usize) -> usize {
        lo + (self.0.next_u64() % (hi_inclusive - lo + 1) as u64) as usize
    }
    fn pick<'a, T>(&mut self, v: &'a [(T, f32)]) -> &'a T {
        let total: f32 = v.iter().map(|x| x.1).sum();
        let mut r = self.unit() * total;
        for (x, w) in v {
            if r < *w {
                return x;
            }
            r -= w;
        }
        &v[v.len() - 1].0
    }
    fn seed32(&mut self) -> u32 {
        self.0.next_u32()
    }
}

/// A colour of luminance `lum` with a random tint of strength `tint` (0 = grey).
fn tinted(r: &mut Rng, lum: (f32, f32), tint: f32) -> [f32; 3] {
    let lum = r.range(lum.0, lum.1);
    let c = [0, 1, 2].map(|_| (1.0 + tint * r.range(-1.0, 1.0)).max(0.05));
    normalise_luminance(c).map(|v| (v * lum).min(0.95))
}

/// A material with feature size and contrast drawn from the given ranges.
fn material(
    r: &mut Rng,
    albedo: [f32; 3],
    texture: Texture,
    scale: (f32, f32),
    strength: (f32, f32),
) -> Material {
    let scale = r.range(scale.0, scale.1);
    let strength = r.range(strength.0, strength.1);
    Material { albedo, texture, scale, strength, seed: r.seed32() }
}

fn wall_material(r: &mut Rng) -> Material {
    let tint = if r.chance(0.15) { 0.6 } else { 0.12 };
    let a = tinted(r, (0.35, 0.85), tint);
    let tex = if r.chance(0.3) { Texture::Noise } else { Texture::Plain };
    material(r, a, tex, (0.2, 1.5), (0.05, 0.25))
}

fn floor_material(r: &mut Rng) -> (Material, &'static str) {
    let kind = *r.pick(&[("wood", 0.4), ("tiles", 0.25), ("carpet", 0.2), ("concrete", 0.15)]);
    let m = match kind {
        "wood" => {
            let a = normalise_luminance([1.3, 1.0, 0.65]).map(|v| v * r.range(0.12, 0.45));
            material(r, a, Texture::Planks, (0.12, 0.25), (0.2, 0.5))
        }
        "tiles" => {
            let a = tinted(r, (0.25, 0.75), 0.15);
            material(r, a, Texture::Tiles, (0.3, 0.8), (0.05, 0.3))
        }
        "carpet" => {
            let a = tinted(r, (0.08, 0.4), 0.5);
            material(r, a, Texture::Noise, (0.05, 0.3), (0.1, 0.3))
        }
        _ => {
            let a = tinted(r, (0.2, 0.45), 0.05);
            material(r, a, Texture::Noise, (0.3, 2.0), (0.1, 0.35))
        }
    };
    (m, kind)
}

// ---------------------------------------------------------------------------------------------
// Scene descriptions (the JSON sidecar)

#[derive(Serialize)]
struct DaylightInfo {
    source: String,
    yaw_deg: f32,
    horizontal_lux: f32,
    sun_dir: [f32; 3],
    sun_illuminance: [f32; 3],
}

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum SceneInfo {
    Indoor {
        shape: RoomShape,
        room_min: [f32; 3],
        room_max: [f32; 3],
        camera: [f32; 3],
        floor: String,
        furniture: Vec<[[f32; 3]; 2]>,
        emitters: Vec<EmitterInfo>,
        windows: Vec<WindowInfo>,
        daylight: Option<DaylightInfo>,
        patches: usize,
        bounces_run: usize,
    },
    Outdoor(Box<OutdoorScene>),
}

#[derive(Serialize)]
struct EmitterInfo {
    kind: EmitterKind,
    /// Centre of the emitting surface (m).
    position: [f32; 3],
    /// Sphere: [radius, 0]; rectangle: its two side lengths.
    size: [f32; 2],
    /// Emitting-surface normal (rectangles) or [0, 0, 0] (isotropic spheres).
    normal: [f32; 3],
    colour: [f32; 3],
    kelvin: f32,
    flux_lm: f32,
    /// Radiance of the emitting surface (cd/m² × colour).
    radiance: [f32; 3],
}

#[derive(Serialize)]
struct WindowInfo {
    door: bool,
    centre: [f32; 3],
    normal: [f32; 3],
    size: [f32; 2],
}

#[derive(Serialize)]
struct Sidecar {
    generator: &'static str,
    seed: u64,
    index: usize,
    file: String,
    width: usize,
    height: usize,
    units: &'static str,
    scene: SceneInfo,
    seconds: f64,
}

// ---------------------------------------------------------------------------------------------
// Random scenes

/// Where windows look out: real outdoor panoramas (the file names are loaded on demand).
pub struct OutdoorPool {
    pub dir: PathBuf,
    pub files: Vec<String>,
}

fn random_sky(r: &mut Rng) -> (Sky, &'static str) {
    let weather = *r.pick(&[(Weather::Clear, 0.45), (Weather::PartlyCloudy, 0.35), (Weather::Overcast, 0.2)]);
    let elevation = r.range(2.0, 85.0).to_radians();
    let azimuth = r.range(0.0, std::f32::consts::TAU);
    let dir = Vec3::new(elevation.cos() * azimuth.sin(), elevation.sin(), elevation.cos() * azimuth.cos());
    let turbidity = r.range(1.8, 9.0);
    let sky = match weather {
        Weather::Overcast => Sky::overcast(r.log_range(2000.0, 25_000.0)),
        _ => {
            let mut s = Sky::new(weather, turbidity, dir);
            if weather == Weather::PartlyCloudy {
                s.cloud_cover = r.range(0.2, 0.85);
                s.cloud_albedo = r.range(0.5, 0.9);
                s.cloud_scale = r.range(0.3, 1.2);
                s.cloud_seed = r.seed32();
                s.finish();
            }
            s
        }
    };
    let name = match weather {
        Weather::Clear => "clear",
        Weather::PartlyCloudy => "partly_cloudy",
        Weather::Overcast => "overcast",
        Weather::Black => "black",
    };
    (sky, name)
}

fn random_outdoor(r: &mut Rng) -> OutdoorScene {
    let (sky, _) = random_sky(r);
    let kind =
        *r.pick(&[("grass", 0.35), ("asphalt", 0.2), ("concrete", 0.2), ("sand", 0.15), ("snow", 0.1)]);
    let (albedo, tex, scale) = match kind {
        "grass" => {
            (normalise_luminance([0.55, 1.0, 0.3]).map(|v| v * r.range(0.07, 0.2)), Texture::Noise, 1.0)
        }
        "asphalt" => (tinted(r, (0.05, 0.12), 0.05), Texture::Noise, 0.5),
        "concrete" => (tinted(r, (0.2, 0.35), 0.05), Texture::Tiles, 2.0),
        "sand" => (normalise_luminance([1.2, 1.0, 0.7]).map(|v| v * r.range(0.25, 0.4)), Texture::Noise, 2.0),
        _ => (tinted(r, (0.6, 0.85), 0.03), Texture::Noise, 3.0),
    };
    let ground = material(r, albedo, tex, (0.5 * scale, 2.0 * scale), (0.15, 0.45));
    let mut buildings = Vec::new();
    for _ in 0..r.int(0, 6) {
        let dist = r.range(6.0, 60.0);
        let az = r.range(0.0, std::f32::consts::TAU);
        let (w, d, h) = (r.range(3.0, 25.0), r.range(3.0, 25.0), r.range(3.0, 30.0));
        let c = Vec3::new(az.sin() * dist, 0.0, az.cos() * dist);
        let b = Aabb::new(c - Vec3::new(w * 0.5, 0.0, d * 0.5), c + Vec3::new(w * 0.5, h, d * 0.5));
        if b.distance(Vec3::new(0.0, 1.5, 0.0)) < 4.0 {
            continue;
        }
        let a = tinted(r, (0.1, 0.6), 0.25);
        let tex = if r.chance(0.5) { Texture::Tiles } else { Texture::Noise };
        let m = material(r, a, tex, (1.0, 3.5), (0.2, 0.5));
        buildings.push(Building { min: b.min.to_array(), max: b.max.to_array(), material: m });
    }
    let visibility_m = 80_000.0 / sky.turbidity.max(1.0);
    OutdoorScene {
        sky,
        ground,
        ground_kind: kind.to_string(),
        camera_height: r.range(1.2, 1.9),
        buildings,
        visibility_m,
    }
}

/// The outdoors behind the windows of an indoor scene: a real pool panorama (70% when a pool is
/// given) or a freshly drawn synthetic outdoor scene.
fn random_daylight(r: &mut Rng, pool: Option<&OutdoorPool>, width: usize) -> Result<Daylight, Error> {
    let yaw = r.range(0.0, std::f32::consts::TAU);
    let lux = r.log_range(3000.0, 80_000.0);
    let real = pool.filter(|p| !p.files.is_empty()).filter(|_| r.chance(0.7));
    if let Some(p) = real {
        let name = &p.files[r.int(0, p.files.len() - 1)];
        let pano = Panorama::load(&p.dir.join(name))?;
        return Daylight::new(&pano, yaw, Some(lux), name);
    }
    let scene = random_outdoor(r);
    let pano = scene.render(width.min(512), 1)?;
    Daylight::new(&pano, yaw, None, "synthetic")
}

/// A free rectangle centred at `c` on `face`: at least 10 cm inside the face's edges (except the
/// low edge of coordinate `floor_axis`, which may touch: doors), not covered by a solid, not
/// overlapping a window or emitter already there.
fn rect_on(
    scene: &IndoorScene,
    face: usize,
    c: [f32; 2],
    size: [f32; 2],
    floor_axis: Option<usize>,
) -> Option<Rect> {
    let f = &scene.faces[face];
    let r = Rect {
        lo: [c[0] - size[0] * 0.5, c[1] - size[1] * 0.5],
        hi: [c[0] + size[0] * 0.5, c[1] + size[1] * 0.5],
    };
    let margin = |k: usize| if floor_axis == Some(k) { -1e-4 } else { 0.1 };
    let inside = r.lo[0] >= f.rect.lo[0] + margin(0)
        && r.lo[1] >= f.rect.lo[1] + margin(1)
        && r.hi[0] <= f.rect.hi[0] - 0.1
        && r.hi[1] <= f.rect.hi[1] - 0.1;
    if !inside {
        return None;
    }
    // Not covered by a solid: probe the corners and the centre just in front of the face.
    let n = f.normal();
    let probes = [
        [r.lo[0], r.lo[1]],
        [r.hi[0], r.lo[1]],
        [r.lo[0], r.hi[1]],
        [r.hi[0], r.hi[1]],
        [0.5 * (r.lo[0] + r.hi[0]), 0.5 * (r.lo[1] + r.hi[1])],
    ];
    let clear = probes.iter().all(|[u, v]| {
        let p = scene.face_point(face, *u, *v) + n * 0.05 + Vec3::Y * 0.02;
        !scene.solids.iter().any(|s| s.aabb.expanded(0.02).contains(p))
    });
    let overlaps =
        |a: &Rect| !(r.hi[0] < a.lo[0] || a.hi[0] < r.lo[0] || r.hi[1] < a.lo[1] || a.hi[1] < r.lo[1]);
    let taken = f.windows.iter().any(|&w| overlaps(&scene.windows[w].rect))
        || f.emitters
            .iter()
            .any(|&e| matches!(&scene.emitters[e].shape, Shape::Rect { rect, .. } if overlaps(rect)));
    (clear && !taken).then_some(r)
}

/// Draws a random indoor scene (geometry, materials, lights, windows, camera).
fn random_indoor(
    r: &mut Rng,
    pool: Option<&OutdoorPool>,
    width: usize,
) -> Result<(IndoorScene, String), Error> {
    let shape = *r.pick(&[
        (RoomShape::Box, 0.4),
        (RoomShape::LShape, 0.2),
        (RoomShape::Corridor, 0.15),
        (RoomShape::Hall, 0.25),
    ]);
    let (mut w, mut d, h) = match shape {
        RoomShape::Box => (r.range(3.0, 7.0), r.range(3.0, 8.0), r.range(2.4, 3.2)),
        RoomShape::LShape => (r.range(5.0, 9.0), r.range(5.0, 9.0), r.range(2.4, 3.2)),
        RoomShape::Corridor => (r.range(1.5, 2.6), r.range(8.0, 20.0), r.range(2.4, 3.0)),
        RoomShape::Hall => (r.range(10.0, 25.0), r.range(10.0, 30.0), r.range(4.0, 9.0)),
    };
    if r.chance(0.5) {
        std::mem::swap(&mut w, &mut d);
    }
    let room = Aabb::new(Vec3::new(-w * 0.5, 0.0, -d * 0.5), Vec3::new(w * 0.5, h, d * 0.5));
    let wall = wall_material(r);
    let mut walls = [wall.clone(), wall.clone(), wall.clone(), wall.clone()];
    if r.chance(0.2) {
        walls[r.int(0, 3)] = wall_material(r);
    }
    let (floor, floor_kind) = floor_material(r);
    let c = tinted(r, (0.6, 0.9), 0.05);
    let ceiling = material(r, c, Texture::Plain, (1.0, 1.0), (0.0, 0.0));
    let mut s = IndoorScene::new(shape, room, floor, ceiling, walls);
    if shape == RoomShape::LShape {
        let (cx, cz) = (if r.chance(0.5) { 1.0 } else { -1.0 }, if r.chance(0.5) { 1.0 } else { -1.0 });
        let (cw, cd) = (w * r.range(0.35, 0.6), d * r.range(0.35, 0.6));
        let corner = Vec3::new(cx * w * 0.5, 0.0, cz * d * 0.5);
        let inner = Vec3::new(corner.x - cx * cw, h, corner.z - cz * cd);
        s.add_solid(Aabb::new(corner, inner), wall.clone(), SolidRole::Wall);
    }
    // Furniture: against a wall (60%) or free-standing.
    let n_furniture = if shape == RoomShape::Hall { r.int(0, 12) } else { r.int(0, 7) };
    for _ in 0..n_furniture {
        for _try in 0..20 {
            let (fw, fd, fh) = (r.range(0.4, 2.2), r.range(0.4, 1.0), r.range(0.4, 2.1).min(h - 0.4));
            let (fw, fd) = if r.chance(0.5) { (fw, fd) } else { (fd, fw) };
            let mut c = Vec3::new(r.range(room.min.x, room.max.x), 0.0, r.range(room.min.z, room.max.z));
            if r.chance(0.6) {
                match r.int(0, 3) {
                    0 => c.x = room.min.x + fw * 0.5,
                    1 => c.x = room.max.x - fw * 0.5,
                    2 => c.z = room.min.z + fd * 0.5,
                    _ => c.z = room.max.z - fd * 0.5,
                }
            }
            let b = Aabb::new(c - Vec3::new(fw * 0.5, 0.0, fd * 0.5), c + Vec3::new(fw * 0.5, fh, fd * 0.5));
            let in_room = b.min.x >= room.min.x - 1e-4
                && b.max.x <= room.max.x + 1e-4
                && b.min.z >= room.min.z - 1e-4
                && b.max.z <= room.max.z + 1e-4;
            let hits_wall = s.solids.iter().any(|o| {
                o.role == SolidRole::Wall && b.min.cmplt(o.aabb.max).all() && b.max.cmpgt(o.aabb.min).all()
            });
            if in_room && !hits_wall {
                let a = tinted(r, (0.05, 0.7), 0.4);
                let tex = *r.pick(&[(Texture::Plain, 0.4), (Texture::Noise, 0.4), (Texture::Planks, 0.2)]);
                let m = material(r, a, tex, (0.05, 0.5), (0.1, 0.4));
                s.add_solid(b, m, SolidRole::Furniture);
                break;
            }
        }
    }
    // Windows and doors on the four walls (faces 0, 1, 4, 5).
    let has_windows = r.chance(0.65);
    if has_windows {
        let n = if shape == RoomShape::Hall { r.int(1, 5) } else { r.int(1, 3) };
        for _ in 0..n {
            for _try in 0..20 {
                let face = [0usize, 1, 4, 5][r.int(0, 3)];
                let f = &s.faces[face];
                let (a1, _a2) = face_axes(f.axis);
                // In-plane: one axis is y (height), the other horizontal.
                let (hu, hv) = if a1 == 1 { (1usize, 0usize) } else { (0, 1) }; // index of horizontal coord in (u, v)
                let len = f.rect.hi[hu] - f.rect.lo[hu];
                let door = r.chance(0.2);
                let (ww, wh, sill) = if door {
                    let wh = r.range(2.0, 2.3).min(h - 0.15);
                    (r.range(0.8, 1.6), wh, 0.0)
                } else {
                    let wh = r.range(0.8, 1.8).min(h - 1.0);
                    (
                        r.range(0.6, if shape == RoomShape::Hall { 4.0 } else { 2.5 }),
                        wh,
                        r.range(0.6, (h - wh - 0.2).max(0.61)),
                    )
                };
                if ww > len - 0.4 || wh < 0.5 {
                    continue;
                }
                let along = r.range(f.rect.lo[hu] + ww * 0.5 + 0.2, f.rect.hi[hu] - ww * 0.5 - 0.2);
                let mut c = [0.0f32; 2];
                let mut size = [0.0f32; 2];
                c[hu] = along;
                size[hu] = ww;
                c[hv] = sill + wh * 0.5;
                size[hv] = wh;
                // Doors reach the floor.
                if let Some(rect) = rect_on(&s, face, c, size, door.then_some(hv)) {
                    s.add_window(face, rect, door);
                    break;
                }
            }
        }
    }
    let day = has_windows && !s.windows.is_empty() && r.chance(0.8);
    if day {
        s.daylight = Some(random_daylight(r, pool, width)?);
    }
    // Lamps: always at night, half the time by day.
    let lamps_on = !day || r.chance(0.5);
    let kelvin = r.range(2200.0, 6500.0);
    let dimmer = r.log_range(0.25, 1.0);
    // Luminous flux drawn from `flux` (lm, typical of the fixture), dimmed scene-wide.
    let lamp = |r: &mut Rng, kind: EmitterKind, shape: Shape, flux: (f32, f32)| {
        let flux = r.range(flux.0, flux.1);
        let k = (kelvin + r.range(-300.0, 300.0)).clamp(2200.0, 6500.0);
        Emitter { kind, shape, colour: blackbody_rgb(k as f64), kelvin: k, flux_lm: flux * dimmer }
    };
    if lamps_on {
        let area = w * d;
        let mut placed = 0;
        for attempt in 0..4 {
            if r.chance(0.45) || (attempt == 3 && placed == 0) {
                // Ceiling panels.
                let n = ((area / r.range(6.0, 14.0)).round() as usize).clamp(1, 24);
                for _ in 0..n {
                    let size = *r.pick(&[([0.6f32, 0.6f32], 0.5), ([1.2, 0.3], 0.3), ([1.2, 0.6], 0.2)]);
                    let size = if r.chance(0.5) { size } else { [size[1], size[0]] };
                    let f = &s.faces[3];
                    let c = [r.range(f.rect.lo[0], f.rect.hi[0]), r.range(f.rect.lo[1], f.rect.hi[1])];
                    if let Some(rect) = rect_on(&s, 3, c, size, None) {
                        let e = lamp(
                            r,
                            EmitterKind::CeilingPanel,
                            Shape::Rect { face: 3, rect },
                            (1500.0, 4500.0),
                        );
                        s.add_emitter(e);
                        placed += 1;
                    }
                }
            }
            if r.chance(0.3) {
                // A grid of downlights.
                let spacing = r.range(1.2, 2.2);
                let f = s.faces[3].rect;
                let side = r.range(0.12, 0.2);
                let mut u = f.lo[0] + spacing * 0.5;
                while u < f.hi[0] - 0.3 {
                    let mut v = f.lo[1] + spacing * 0.5;
                    while v < f.hi[1] - 0.3 {
                        if let Some(rect) = rect_on(&s, 3, [u, v], [side, side], None) {
                            let e = lamp(
                                r,
                                EmitterKind::Downlight,
                                Shape::Rect { face: 3, rect },
                                (300.0, 900.0),
                            );
                            s.add_emitter(e);
                            placed += 1;
                        }
                        v += spacing;
                    }
                    u += spacing;
                }
            }
            if r.chance(0.3) {
                for _ in 0..r.int(1, 3) {
                    let radius = r.range(0.1, 0.25);
                    let drop = r.range(0.4, (h - 2.1).clamp(0.5, 3.0));
                    let c =
                        Vec3::new(r.range(room.min.x, room.max.x), h - drop, r.range(room.min.z, room.max.z));
                    if !s.blocked(c, radius + 0.1) {
                        let e = lamp(
                            r,
                            EmitterKind::Pendant,
                            Shape::Sphere { centre: c.to_array(), radius },
                            (400.0, 1600.0),
                        );
                        s.add_emitter(e);
                        placed += 1;
                    }
                }
            }
            if r.chance(0.35) {
                let radius = r.range(0.18, 0.25);
                let mut c = Vec3::new(
                    r.range(room.min.x, room.max.x),
                    r.range(1.4, 1.7).min(h - 0.4),
                    r.range(room.min.z, room.max.z),
                );
                if r.chance(0.5) {
                    c.x = if r.chance(0.5) { room.min.x + radius + 0.15 } else { room.max.x - radius - 0.15 };
                } else {
                    c.z = if r.chance(0.5) { room.min.z + radius + 0.15 } else { room.max.z - radius - 0.15 };
                }
                if !s.blocked(c, radius + 0.05) {
                    let e = lamp(
                        r,
                        EmitterKind::FloorLamp,
                        Shape::Sphere { centre: c.to_array(), radius },
                        (800.0, 2500.0),
                    );
                    s.add_emitter(e);
                    placed += 1;
                }
            }
            if r.chance(0.4) {
                let tables: Vec<Aabb> = s
                    .solids
                    .iter()
                    .filter(|o| o.role == SolidRole::Furniture && (0.5..1.2).contains(&o.aabb.max.y))
                    .map(|o| o.aabb)
                    .collect();
                if !tables.is_empty() {
                    let t = tables[r.int(0, tables.len() - 1)];
                    let radius = r.range(0.1, 0.16);
                    let c = Vec3::new(
                        0.5 * (t.min.x + t.max.x),
                        t.max.y + 0.2 + radius,
                        0.5 * (t.min.z + t.max.z),
                    );
                    if !s.blocked(c, radius + 0.02) {
                        let e = lamp(
                            r,
                            EmitterKind::TableLamp,
                            Shape::Sphere { centre: c.to_array(), radius },
                            (250.0, 800.0),
                        );
                        s.add_emitter(e);
                        placed += 1;
                    }
                }
            }
            if placed > 0 {
                break;
            }
        }
        if r.chance(0.2) {
            // A screen on a wall: luminance 80–300 cd/m², cool white.
            let face = [0usize, 1, 4, 5][r.int(0, 3)];
            let f = &s.faces[face];
            let (a1, _) = face_axes(f.axis);
            let (hu, hv) = if a1 == 1 { (1usize, 0usize) } else { (0, 1) };
            let (sw, sh_) = (r.range(0.9, 1.6), r.range(0.5, 0.9));
            let mut c = [0.0f32; 2];
            let mut size = [0.0f32; 2];
            c[hu] = r.range(f.rect.lo[hu] + 1.0, (f.rect.hi[hu] - 1.0).max(f.rect.lo[hu] + 1.01));
            size[hu] = sw;
            c[hv] = r.range(0.8, 1.2) + sh_ * 0.5;
            size[hv] = sh_;
            if let Some(rect) = rect_on(&s, face, c, size, None) {
                let lum = r.range(80.0, 300.0);
                let k = r.range(6000.0, 7500.0);
                let e = Emitter {
                    kind: EmitterKind::Screen,
                    shape: Shape::Rect { face, rect },
                    colour: blackbody_rgb(k as f64),
                    kelvin: k,
                    flux_lm: lum * std::f32::consts::PI * rect.area(),
                };
                s.add_emitter(e);
            }
        }
    }
    if s.emitters.is_empty() && s.daylight.is_none() {
        // Always some light: a bulb in the middle of the ceiling.
        let c = Vec3::new(0.5 * (room.min.x + room.max.x), h - 0.5, 0.5 * (room.min.z + room.max.z));
        let radius = 0.08;
        let e =
            lamp(r, EmitterKind::Pendant, Shape::Sphere { centre: c.to_array(), radius }, (500.0, 1500.0));
        if !s.blocked(c, radius + 0.05) {
            s.add_emitter(e);
        } else {
            return Err(Error::invalid_argument("scene has no room for a light"));
        }
    }
    // Camera: standing or sitting eye height, clear of furniture and lamps.
    let mut camera = None;
    for _ in 0..200 {
        let c = Vec3::new(
            r.range(room.min.x, room.max.x),
            r.range(1.1, 1.8).min(h - 0.3),
            r.range(room.min.z, room.max.z),
        );
        let near_lamp = s.emitters.iter().any(|e| match e.shape {
            Shape::Sphere { centre, radius } => (Vec3::from_array(centre) - c).length() < radius + 0.4,
            _ => false,
        });
        if !s.blocked(c, 0.4) && !near_lamp {
            camera = Some(c);
            break;
        }
    }
    s.camera = camera.ok_or_else(|| Error::invalid_argument("no free camera position"))?;
    let total_area = 2.0 * (w * d + w * h + d * h) + s.solids.len() as f32 * 4.0;
    s.patch_size = (total_area / 2500.0).sqrt().clamp(0.12, 0.8);
    Ok((s, floor_kind.to_string()))
}

fn indoor_info(s: &IndoorScene, floor: String, bounces_run: usize) -> SceneInfo {
    let emitters = s
        .emitters
        .iter()
        .map(|e| {
            let (position, size, normal) = match &e.shape {
                Shape::Sphere { centre, radius } => (*centre, [*radius, 0.0], [0.0; 3]),
                Shape::Rect { face, rect } => {
                    let f = &s.faces[*face];
                    let c =
                        s.face_point(*face, 0.5 * (rect.lo[0] + rect.hi[0]), 0.5 * (rect.lo[1] + rect.hi[1]));
                    (c.to_array(), [rect.hi[0] - rect.lo[0], rect.hi[1] - rect.lo[1]], f.normal().to_array())
                }
            };
            EmitterInfo {
                kind: e.kind,
                position,
                size,
                normal,
                colour: e.colour,
                kelvin: e.kelvin,
                flux_lm: e.flux_lm,
                radiance: e.radiance(),
            }
        })
        .collect();
    let windows = s
        .windows
        .iter()
        .map(|w| {
            let f = &s.faces[w.face];
            let c = s.face_point(
                w.face,
                0.5 * (w.rect.lo[0] + w.rect.hi[0]),
                0.5 * (w.rect.lo[1] + w.rect.hi[1]),
            );
            WindowInfo {
                door: w.door,
                centre: c.to_array(),
                normal: f.normal().to_array(),
                size: [w.rect.hi[0] - w.rect.lo[0], w.rect.hi[1] - w.rect.lo[1]],
            }
        })
        .collect();
    SceneInfo::Indoor {
        shape: s.shape,
        room_min: s.room.min.to_array(),
        room_max: s.room.max.to_array(),
        camera: s.camera.to_array(),
        floor,
        furniture: s
            .solids
            .iter()
            .filter(|o| o.role == SolidRole::Furniture)
            .map(|o| [o.aabb.min.to_array(), o.aabb.max.to_array()])
            .collect(),
        emitters,
        windows,
        daylight: s.daylight.as_ref().map(|d| DaylightInfo {
            source: d.source.clone(),
            yaw_deg: d.yaw.to_degrees(),
            horizontal_lux: d.horizontal_lux,
            sun_dir: d.sun_dir.to_array(),
            sun_illuminance: d.sun_illuminance,
        }),
        patches: s.patch_count(),
        bounces_run,
    }
}

// ---------------------------------------------------------------------------------------------
// The generator

/// Options of one `envlight synth` run.
#[derive(Clone, Debug)]
pub struct SynthOptions {
    pub out: PathBuf,
    pub count: usize,
    /// Panorama width (height = width / 2).
    pub width: usize,
    pub seed: u64,
    /// Fraction of indoor scenes.
    pub indoor_fraction: f32,
    /// Real outdoor panoramas for the windows (None: synthetic skies only).
    pub pool_dir: Option<PathBuf>,
    pub pool_files: Vec<String>,
    pub supersample: usize,
    pub bounces: usize,
    /// Number of the first panorama (so several runs can fill one folder).
    pub first_index: usize,
    pub progress: bool,
    /// Keep tone-mapped thumbnails in the summary (for `--preview`).
    pub thumbnails: bool,
}

/// One rendered scene.
pub struct SynthScene {
    pub name: String,
    pub indoor: bool,
    pub panorama: Panorama,
    sidecar: Sidecar,
}

fn scene_seed(seed: u64, index: usize) -> u64 {
    crate::dataset::splitmix64(seed ^ crate::dataset::splitmix64(index as u64 ^ 0x5359_4e54))
}

/// Draws and renders scene `index` of `opts` (deterministic in `(seed, index)`).
pub fn render_scene(opts: &SynthOptions, index: usize) -> Result<SynthScene, Error> {
    let start = std::time::Instant::now();
    let pool = opts.pool_dir.as_ref().map(|d| OutdoorPool { dir: d.clone(), files: opts.pool_files.clone() });
    let mut attempt = 0u64;
    loop {
        let mut r = Rng::new(scene_seed(opts.seed, index) ^ attempt);
        let indoor = r.chance(opts.indoor_fraction);
        let name = format!("synth_{}_{:05}.hdr", opts.seed, index);
        let result: Result<(Panorama, SceneInfo), Error> = if indoor {
            random_indoor(&mut r, pool.as_ref(), opts.width).and_then(|(mut s, floor)| {
                let sol = s.solve(opts.bounces);
                let p = s.render(&sol, opts.width, opts.supersample)?;
                Ok((p, indoor_info(&s, floor, sol.bounces_run)))
            })
        } else {
            let s = random_outdoor(&mut r);
            s.render(opts.width, opts.supersample).map(|p| (p, SceneInfo::Outdoor(Box::new(s))))
        };
        match result {
            Ok((panorama, scene)) => {
                let sidecar = Sidecar {
                    generator: GENERATOR_VERSION,
                    seed: opts.seed,
                    index,
                    file: name.clone(),
                    width: panorama.width,
                    height: panorama.height,
                    units: "linear sRGB radiance in cd/m^2 (colours have unit Rec. 709 luminance); illuminance in lux, flux in lm",
                    scene,
                    seconds: start.elapsed().as_secs_f64(),
                };
                return Ok(SynthScene { name, indoor, panorama, sidecar });
            }
            // A draw that cannot be built (no room for the camera) is redrawn deterministically.
            Err(e) if e.status == Status::InvalidArgument && attempt < 16 => attempt += 1,
            Err(e) => return Err(e),
        }
    }
}

/// Writes a panorama as Radiance RGBE.
pub fn write_hdr(p: &Panorama, path: &Path) -> Result<(), Error> {
    let img = image::Rgb32FImage::from_raw(p.width as u32, p.height as u32, p.data.clone())
        .ok_or_else(|| Error::invalid_argument("panorama buffer size mismatch"))?;
    img.save_with_format(path, image::ImageFormat::Hdr)
        .map_err(|e| Error::new(Status::Io, format!("cannot write {}: {e}", path.display())))
}

#[derive(Serialize)]
struct ManifestFile {
    file: String,
    indoor: bool,
    sidecar: String,
}

#[derive(Serialize)]
struct Manifest {
    generator: &'static str,
    seed: u64,
    width: usize,
    indoor_fraction: f32,
    bounces: usize,
    supersample: usize,
    outdoor_pool: Option<String>,
    outdoor_pool_files: Vec<String>,
    files: Vec<ManifestFile>,
}

pub struct SynthSummary {
    pub count: usize,
    pub indoor: usize,
    pub seconds: f64,
    /// Tone-mapped 256×128 sRGB thumbnails (RGB8), when `SynthOptions::thumbnails` is set.
    pub thumbnails: Vec<Vec<u8>>,
}

/// Width of the preview thumbnails.
pub const THUMB_W: usize = 256;

/// A 256×128 sRGB preview: exposure puts the median luminance at 0.18, then clip and encode.
pub fn thumbnail(p: &Panorama) -> Result<Vec<u8>, Error> {
    let small = if p.width.is_multiple_of(THUMB_W) { p.downsample_to(THUMB_W)? } else { p.clone() };
    let median = crate::dataset::median_luminance(&small.data);
    let k = if median > 0.0 { 0.18 / median } else { 1.0 };
    Ok(small.data.iter().map(|v| envlight::colour::linear_to_display(v * k)).collect())
}

/// Writes thumbnails as a PNG contact sheet, `cols` per row.
pub fn write_contact_sheet(thumbs: &[Vec<u8>], cols: usize, path: &Path) -> Result<(), Error> {
    let (tw, th) = (THUMB_W, THUMB_W / 2);
    let cols = cols.max(1).min(thumbs.len().max(1));
    let rows = thumbs.len().div_ceil(cols);
    let mut img = image::RgbImage::new((cols * tw) as u32, (rows * th) as u32);
    for (n, t) in thumbs.iter().enumerate() {
        if t.len() != tw * th * 3 {
            continue;
        }
        let (ox, oy) = ((n % cols) * tw, (n / cols) * th);
        for y in 0..th {
            for x in 0..tw {
                let i = (y * tw + x) * 3;
                img.put_pixel((ox + x) as u32, (oy + y) as u32, image::Rgb([t[i], t[i + 1], t[i + 2]]));
            }
        }
    }
    img.save(path).map_err(|e| Error::new(Status::Io, format!("cannot write {}: {e}", path.display())))
}

/// Renders `opts.count` scenes into `opts.out` (panorama, sidecar, manifest).
pub fn generate(opts: &SynthOptions) -> Result<SynthSummary, Error> {
    if opts.count == 0 {
        return Err(Error::invalid_argument("count must be at least 1"));
    }
    if !(0.0..=1.0).contains(&opts.indoor_fraction) {
        return Err(Error::invalid_argument("indoor fraction must be in [0, 1]"));
    }
    if opts.width < 64 || !opts.width.is_multiple_of(2) || opts.width > 8192 {
        return Err(Error::invalid_argument("width must be even and in 64..=8192"));
    }
    std::fs::create_dir_all(&opts.out)
        .map_err(|e| Error::new(Status::Io, format!("cannot create {}: {e}", opts.out.display())))?;
    let start = std::time::Instant::now();
    let bar = if opts.progress {
        indicatif::ProgressBar::new(opts.count as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} panoramas {per_sec} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut files = Vec::new();
    let mut indoor = 0;
    let mut thumbnails = Vec::new();
    for i in opts.first_index..opts.first_index + opts.count {
        let s = render_scene(opts, i)?;
        write_hdr(&s.panorama, &opts.out.join(&s.name))?;
        let side = s.name.replace(".hdr", ".json");
        let text = serde_json::to_string_pretty(&s.sidecar)
            .map_err(|e| Error::invalid_argument(format!("sidecar: {e}")))?;
        std::fs::write(opts.out.join(&side), text + "\n")
            .map_err(|e| Error::new(Status::Io, format!("cannot write {side}: {e}")))?;
        indoor += usize::from(s.indoor);
        if opts.thumbnails {
            thumbnails.push(thumbnail(&s.panorama)?);
        }
        files.push(ManifestFile { file: s.name, indoor: s.indoor, sidecar: side });
        bar.inc(1);
    }
    bar.finish_and_clear();
    // Merge with the entries of earlier runs into the same folder.
    let path = opts.out.join("manifest.json");
    let mut by_name: BTreeMap<String, serde_json::Value> = BTreeMap::new();
    if let Ok(text) = std::fs::read_to_string(&path) {
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
            for f in v.get("files").and_then(|f| f.as_array()).into_iter().flatten() {
                if let Some(n) = f.get("file").and_then(|x| x.as_str()) {
                    by_name.insert(n.to_string(), f.clone());
                }
            }
        }
    }
    for f in &files {
        by_name.insert(
            f.file.clone(),
            serde_json::to_value(f).map_err(|e| Error::invalid_argument(e.to_string()))?,
        );
    }
    let manifest = Manifest {
        generator: GENERATOR_VERSION,
        seed: opts.seed,
        width: opts.width,
        indoor_fraction: opts.indoor_fraction,
        bounces: opts.bounces,
        supersample: opts.supersample,
        outdoor_pool: opts.pool_dir.as_ref().map(|p| p.display().to_string()),
        outdoor_pool_files: opts.pool_files.clone(),
        files: Vec::new(),
    };
    let mut v = serde_json::to_value(&manifest).map_err(|e| Error::invalid_argument(e.to_string()))?;
    v["files"] = serde_json::Value::Array(by_name.into_values().collect());
    let text = serde_json::to_string_pretty(&v).map_err(|e| Error::invalid_argument(e.to_string()))?;
    std::fs::write(&path, text + "\n")
        .map_err(|e| Error::new(Status::Io, format!("cannot write manifest: {e}")))?;
    Ok(SynthSummary { count: files.len(), indoor, seconds: start.elapsed().as_secs_f64(), thumbnails })
}

/// The outdoor panoramas of `dir` that `envlight dataset` would put in `split` with this seed
/// and these fractions (so windows never show a validation panorama).
pub fn outdoor_pool_files(
    dir: &Path,
    split: &str,
    seed: u64,
    fractions: (f64, f64),
) -> Result<Vec<String>, Error> {
    let paths = crate::dataset::list_panoramas(dir)?;
    let names: Vec<String> =
        paths.iter().filter_map(|p| p.file_name().map(|s| s.to_string_lossy().into_owned())).collect();
    let indoor = crate::dataset::read_indoor_flags(dir).ok_or_else(|| {
        Error::invalid_argument(format!("{} has no manifest.json with indoor flags", dir.display()))
    })?;
    let splits = crate::dataset::assign_splits(&names, Some(&indoor), seed, fractions);
    Ok(names.into_iter().filter(|n| splits.get(n) == Some(&split) && indoor.get(n) == Some(&false)).collect())
}
