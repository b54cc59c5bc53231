//! The scene randomiser of `envlight synth`: every random choice of a procedural scene
//! (room shape and size, materials, furniture, windows and doors, lamps, screens, the camera;
//! the weather, sky and buildings of an outdoor scene; what the windows look out on), drawn from
//! one [`Rng`] stream in a fixed order, so a scene depends only on its seed.
use std::path::PathBuf;

use glam::Vec3;

use super::colour::{blackbody_rgb, normalise_luminance};
use super::indoor::{
    face_axes, Aabb, Daylight, Emitter, EmitterKind, IndoorScene, Material, Rect, RoomShape, Shape,
    SolidRole, Texture,
};
use super::outdoor::{Building, OutdoorScene};
use super::sky::{Sky, Weather};
use crate::panorama::Panorama;
use crate::random::Rng;
use envlight::error::Error;

/// A colour of luminance `lum` with a random tint of strength `tint` (0 = grey).
fn tinted(r: &mut Rng, lum: (f32, f32), tint: f32) -> [f32; 3] {
    let lum = r.uniform(lum.0, lum.1);
    let c = [0, 1, 2].map(|_| (1.0 + tint * r.uniform(-1.0, 1.0)).max(0.05));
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
    let scale = r.uniform(scale.0, scale.1);
    let strength = r.uniform(strength.0, strength.1);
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
            let a = normalise_luminance([1.3, 1.0, 0.65]).map(|v| v * r.uniform(0.12, 0.45));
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

/// Where windows look out: real outdoor panoramas (the file names are loaded on demand).
pub struct OutdoorPool {
    pub dir: PathBuf,
    pub files: Vec<String>,
}

fn random_sky(r: &mut Rng) -> (Sky, &'static str) {
    let weather = *r.pick(&[(Weather::Clear, 0.45), (Weather::PartlyCloudy, 0.35), (Weather::Overcast, 0.2)]);
    let elevation = r.uniform(2.0, 85.0).to_radians();
    let azimuth = r.uniform(0.0, std::f32::consts::TAU);
    let dir = Vec3::new(elevation.cos() * azimuth.sin(), elevation.sin(), elevation.cos() * azimuth.cos());
    let turbidity = r.uniform(1.8, 9.0);
    let sky = match weather {
        Weather::Overcast => Sky::overcast(r.log_uniform(2000.0, 25_000.0)),
        _ => {
            let mut s = Sky::new(weather, turbidity, dir);
            if weather == Weather::PartlyCloudy {
                s.cloud_cover = r.uniform(0.2, 0.85);
                s.cloud_albedo = r.uniform(0.5, 0.9);
                s.cloud_scale = r.uniform(0.3, 1.2);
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

pub(super) fn random_outdoor(r: &mut Rng) -> OutdoorScene {
    let (sky, _) = random_sky(r);
    let kind =
        *r.pick(&[("grass", 0.35), ("asphalt", 0.2), ("concrete", 0.2), ("sand", 0.15), ("snow", 0.1)]);
    let (albedo, tex, scale) = match kind {
        "grass" => {
            (normalise_luminance([0.55, 1.0, 0.3]).map(|v| v * r.uniform(0.07, 0.2)), Texture::Noise, 1.0)
        }
        "asphalt" => (tinted(r, (0.05, 0.12), 0.05), Texture::Noise, 0.5),
        "concrete" => (tinted(r, (0.2, 0.35), 0.05), Texture::Tiles, 2.0),
        "sand" => {
            (normalise_luminance([1.2, 1.0, 0.7]).map(|v| v * r.uniform(0.25, 0.4)), Texture::Noise, 2.0)
        }
        _ => (tinted(r, (0.6, 0.85), 0.03), Texture::Noise, 3.0),
    };
    let ground = material(r, albedo, tex, (0.5 * scale, 2.0 * scale), (0.15, 0.45));
    let mut buildings = Vec::new();
    for _ in 0..r.int(0..=6) {
        let dist = r.uniform(6.0, 60.0);
        let az = r.uniform(0.0, std::f32::consts::TAU);
        let (w, d, h) = (r.uniform(3.0, 25.0), r.uniform(3.0, 25.0), r.uniform(3.0, 30.0));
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
        camera_height: r.uniform(1.2, 1.9),
        buildings,
        visibility_m,
    }
}

/// The outdoors behind the windows of an indoor scene: a real pool panorama (70% when a pool is
/// given) or a freshly drawn synthetic outdoor scene.
fn random_daylight(r: &mut Rng, pool: Option<&OutdoorPool>, width: usize) -> Result<Daylight, Error> {
    let yaw = r.uniform(0.0, std::f32::consts::TAU);
    let lux = r.log_uniform(3000.0, 80_000.0);
    let real = pool.filter(|p| !p.files.is_empty()).filter(|_| r.chance(0.7));
    if let Some(p) = real {
        let name = &p.files[r.int(0..=p.files.len() - 1)];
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

/// The walls (x−, x+, z−, z+) that windows, doors and screens go on.
const WALLS: [usize; 4] = [0, 1, 4, 5];
/// The ceiling face.
const CEILING: usize = 3;

/// Draws a random indoor scene (geometry, materials, lights, windows, camera) and the name of
/// its floor.
pub(super) fn random_indoor(
    r: &mut Rng,
    pool: Option<&OutdoorPool>,
    width: usize,
) -> Result<(IndoorScene, String), Error> {
    let (mut s, wall, floor_kind) = random_room(r);
    if s.shape == RoomShape::LShape {
        cut_l_shape(r, &mut s, wall);
    }
    add_furniture(r, &mut s);
    let has_windows = r.chance(0.65);
    if has_windows {
        add_openings(r, &mut s);
    }
    let day = has_windows && !s.windows.is_empty() && r.chance(0.8);
    if day {
        s.daylight = Some(random_daylight(r, pool, width)?);
    }
    // Lamps: always at night, half the time by day.
    let lamps_on = !day || r.chance(0.5);
    let kelvin = r.uniform(2200.0, 6500.0);
    let dimmer = r.log_uniform(0.25, 1.0);
    let style = LampStyle { kelvin, dimmer };
    if lamps_on {
        add_lamps(r, &mut s, &style);
        if r.chance(0.2) {
            add_screen(r, &mut s);
        }
    }
    if s.emitters.is_empty() && s.daylight.is_none() {
        // Always some light: a bulb in the middle of the ceiling.
        let (room, h) = (s.room, s.room.max.y);
        let c = Vec3::new(0.5 * (room.min.x + room.max.x), h - 0.5, 0.5 * (room.min.z + room.max.z));
        if !try_sphere_lamp(r, &mut s, &style, EmitterKind::Pendant, c, 0.08, 0.05, (500.0, 1500.0)) {
            return Err(Error::invalid_argument("scene has no room for a light"));
        }
    }
    s.camera = place_camera(r, &s)?;
    let e = s.room.max - s.room.min;
    let total_area = 2.0 * (e.x * e.z + e.x * e.y + e.z * e.y) + s.solids.len() as f32 * 4.0;
    s.patch_size = (total_area / 2500.0).sqrt().clamp(0.12, 0.8);
    Ok((s, floor_kind.to_string()))
}

/// The empty room: shape, size, materials. Returns it with its wall material (for the block
/// that makes an L) and the name of its floor.
fn random_room(r: &mut Rng) -> (IndoorScene, Material, &'static str) {
    let shape = *r.pick(&[
        (RoomShape::Box, 0.4),
        (RoomShape::LShape, 0.2),
        (RoomShape::Corridor, 0.15),
        (RoomShape::Hall, 0.25),
    ]);
    let (mut w, mut d, h) = match shape {
        RoomShape::Box => (r.uniform(3.0, 7.0), r.uniform(3.0, 8.0), r.uniform(2.4, 3.2)),
        RoomShape::LShape => (r.uniform(5.0, 9.0), r.uniform(5.0, 9.0), r.uniform(2.4, 3.2)),
        RoomShape::Corridor => (r.uniform(1.5, 2.6), r.uniform(8.0, 20.0), r.uniform(2.4, 3.0)),
        RoomShape::Hall => (r.uniform(10.0, 25.0), r.uniform(10.0, 30.0), r.uniform(4.0, 9.0)),
    };
    if r.chance(0.5) {
        std::mem::swap(&mut w, &mut d);
    }
    let room = Aabb::new(Vec3::new(-w * 0.5, 0.0, -d * 0.5), Vec3::new(w * 0.5, h, d * 0.5));
    let wall = wall_material(r);
    let mut walls = [wall.clone(), wall.clone(), wall.clone(), wall.clone()];
    if r.chance(0.2) {
        walls[r.int(0..=3)] = wall_material(r);
    }
    let (floor, floor_kind) = floor_material(r);
    let c = tinted(r, (0.6, 0.9), 0.05);
    let ceiling = material(r, c, Texture::Plain, (1.0, 1.0), (0.0, 0.0));
    (IndoorScene::new(shape, room, floor, ceiling, walls), wall, floor_kind)
}

/// An L-shaped room: a full-height block of `wall` cut out of one corner.
fn cut_l_shape(r: &mut Rng, s: &mut IndoorScene, wall: Material) {
    let e = s.room.max - s.room.min;
    let (w, h, d) = (e.x, e.y, e.z);
    let (cx, cz) = (if r.chance(0.5) { 1.0 } else { -1.0 }, if r.chance(0.5) { 1.0 } else { -1.0 });
    let (cw, cd) = (w * r.uniform(0.35, 0.6), d * r.uniform(0.35, 0.6));
    let corner = Vec3::new(cx * w * 0.5, 0.0, cz * d * 0.5);
    let inner = Vec3::new(corner.x - cx * cw, h, corner.z - cz * cd);
    s.add_solid(Aabb::new(corner, inner), wall, SolidRole::Wall);
}

/// Box furniture, against a wall (60%) or free-standing, clear of the L's block.
fn add_furniture(r: &mut Rng, s: &mut IndoorScene) {
    let (room, h) = (s.room, s.room.max.y);
    let n_furniture = if s.shape == RoomShape::Hall { r.int(0..=12) } else { r.int(0..=7) };
    for _ in 0..n_furniture {
        for _try in 0..20 {
            let (fw, fd, fh) = (r.uniform(0.4, 2.2), r.uniform(0.4, 1.0), r.uniform(0.4, 2.1).min(h - 0.4));
            let (fw, fd) = if r.chance(0.5) { (fw, fd) } else { (fd, fw) };
            let mut c = Vec3::new(r.uniform(room.min.x, room.max.x), 0.0, r.uniform(room.min.z, room.max.z));
            if r.chance(0.6) {
                match r.int(0..=3) {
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
}

/// The in-plane coordinates of wall `face` as (horizontal, vertical) indices into its `(u, v)`:
/// one of a wall's two in-plane axes is y.
fn wall_axes(s: &IndoorScene, face: usize) -> (usize, usize) {
    let (a1, _) = face_axes(s.faces[face].axis);
    if a1 == 1 {
        (1, 0)
    } else {
        (0, 1)
    }
}

/// Windows and doors on the four walls.
fn add_openings(r: &mut Rng, s: &mut IndoorScene) {
    let h = s.room.max.y;
    let hall = s.shape == RoomShape::Hall;
    let n = if hall { r.int(1..=5) } else { r.int(1..=3) };
    for _ in 0..n {
        for _try in 0..20 {
            let face = WALLS[r.int(0..=3)];
            let (hu, hv) = wall_axes(s, face);
            let f = &s.faces[face];
            let len = f.rect.hi[hu] - f.rect.lo[hu];
            let door = r.chance(0.2);
            let (ww, wh, sill) = if door {
                let wh = r.uniform(2.0, 2.3).min(h - 0.15);
                (r.uniform(0.8, 1.6), wh, 0.0)
            } else {
                let wh = r.uniform(0.8, 1.8).min(h - 1.0);
                (r.uniform(0.6, if hall { 4.0 } else { 2.5 }), wh, r.uniform(0.6, (h - wh - 0.2).max(0.61)))
            };
            if ww > len - 0.4 || wh < 0.5 {
                continue;
            }
            let along = r.uniform(f.rect.lo[hu] + ww * 0.5 + 0.2, f.rect.hi[hu] - ww * 0.5 - 0.2);
            let mut c = [0.0f32; 2];
            let mut size = [0.0f32; 2];
            c[hu] = along;
            size[hu] = ww;
            c[hv] = sill + wh * 0.5;
            size[hv] = wh;
            // Doors reach the floor.
            if let Some(rect) = rect_on(s, face, c, size, door.then_some(hv)) {
                s.add_window(face, rect, door);
                break;
            }
        }
    }
}

/// The lamps of a scene share a colour temperature (each within ±300 K of it) and a dimmer.
struct LampStyle {
    kelvin: f32,
    dimmer: f32,
}

impl LampStyle {
    /// A lamp of `kind` and `shape` whose luminous flux is drawn from `flux` (lm, typical of the
    /// fixture) and dimmed.
    fn lamp(&self, r: &mut Rng, kind: EmitterKind, shape: Shape, flux: (f32, f32)) -> Emitter {
        let flux = r.uniform(flux.0, flux.1);
        let k = (self.kelvin + r.uniform(-300.0, 300.0)).clamp(2200.0, 6500.0);
        Emitter { kind, shape, colour: blackbody_rgb(k as f64), kelvin: k, flux_lm: flux * self.dimmer }
    }
}

/// Adds a spherical lamp of `radius` at `c` unless it comes within `margin` of a solid or the
/// room's walls (its flux is drawn only when it fits). Whether it was added.
#[allow(clippy::too_many_arguments)]
fn try_sphere_lamp(
    r: &mut Rng,
    s: &mut IndoorScene,
    style: &LampStyle,
    kind: EmitterKind,
    c: Vec3,
    radius: f32,
    margin: f32,
    flux: (f32, f32),
) -> bool {
    if s.blocked(c, radius + margin) {
        return false;
    }
    let e = style.lamp(r, kind, Shape::Sphere { centre: c.to_array(), radius }, flux);
    s.add_emitter(e);
    true
}

/// Adds a ceiling fixture of `size` centred at `c` where the ceiling is free. Whether it was
/// added.
fn try_ceiling_lamp(
    r: &mut Rng,
    s: &mut IndoorScene,
    style: &LampStyle,
    kind: EmitterKind,
    (c, size): ([f32; 2], [f32; 2]),
    flux: (f32, f32),
) -> bool {
    let Some(rect) = rect_on(s, CEILING, c, size, None) else { return false };
    let e = style.lamp(r, kind, Shape::Rect { face: CEILING, rect }, flux);
    s.add_emitter(e);
    true
}

/// Up to four rounds of fixture draws (ceiling panels, downlights, pendants, a floor lamp, a
/// table lamp), until one placed something; the last round always tries panels.
fn add_lamps(r: &mut Rng, s: &mut IndoorScene, style: &LampStyle) {
    let (room, h) = (s.room, s.room.max.y);
    let area = (room.max.x - room.min.x) * (room.max.z - room.min.z);
    let mut placed = 0;
    for attempt in 0..4 {
        if r.chance(0.45) || (attempt == 3 && placed == 0) {
            // Ceiling panels.
            let n = ((area / r.uniform(6.0, 14.0)).round() as usize).clamp(1, 24);
            for _ in 0..n {
                let size = *r.pick(&[([0.6f32, 0.6f32], 0.5), ([1.2, 0.3], 0.3), ([1.2, 0.6], 0.2)]);
                let size = if r.chance(0.5) { size } else { [size[1], size[0]] };
                let f = s.faces[CEILING].rect;
                let c = [r.uniform(f.lo[0], f.hi[0]), r.uniform(f.lo[1], f.hi[1])];
                let kind = EmitterKind::CeilingPanel;
                placed += usize::from(try_ceiling_lamp(r, s, style, kind, (c, size), (1500.0, 4500.0)));
            }
        }
        if r.chance(0.3) {
            // A grid of downlights.
            let spacing = r.uniform(1.2, 2.2);
            let f = s.faces[CEILING].rect;
            let side = r.uniform(0.12, 0.2);
            let mut u = f.lo[0] + spacing * 0.5;
            while u < f.hi[0] - 0.3 {
                let mut v = f.lo[1] + spacing * 0.5;
                while v < f.hi[1] - 0.3 {
                    let at = ([u, v], [side, side]);
                    placed += usize::from(try_ceiling_lamp(
                        r,
                        s,
                        style,
                        EmitterKind::Downlight,
                        at,
                        (300.0, 900.0),
                    ));
                    v += spacing;
                }
                u += spacing;
            }
        }
        if r.chance(0.3) {
            for _ in 0..r.int(1..=3) {
                let radius = r.uniform(0.1, 0.25);
                let drop = r.uniform(0.4, (h - 2.1).clamp(0.5, 3.0));
                let c =
                    Vec3::new(r.uniform(room.min.x, room.max.x), h - drop, r.uniform(room.min.z, room.max.z));
                let kind = EmitterKind::Pendant;
                placed += usize::from(try_sphere_lamp(r, s, style, kind, c, radius, 0.1, (400.0, 1600.0)));
            }
        }
        if r.chance(0.35) {
            let radius = r.uniform(0.18, 0.25);
            let mut c = Vec3::new(
                r.uniform(room.min.x, room.max.x),
                r.uniform(1.4, 1.7).min(h - 0.4),
                r.uniform(room.min.z, room.max.z),
            );
            if r.chance(0.5) {
                c.x = if r.chance(0.5) { room.min.x + radius + 0.15 } else { room.max.x - radius - 0.15 };
            } else {
                c.z = if r.chance(0.5) { room.min.z + radius + 0.15 } else { room.max.z - radius - 0.15 };
            }
            let kind = EmitterKind::FloorLamp;
            placed += usize::from(try_sphere_lamp(r, s, style, kind, c, radius, 0.05, (800.0, 2500.0)));
        }
        if r.chance(0.4) {
            let tables: Vec<Aabb> = s
                .solids
                .iter()
                .filter(|o| o.role == SolidRole::Furniture && (0.5..1.2).contains(&o.aabb.max.y))
                .map(|o| o.aabb)
                .collect();
            if !tables.is_empty() {
                let t = tables[r.int(0..=tables.len() - 1)];
                let radius = r.uniform(0.1, 0.16);
                let c =
                    Vec3::new(0.5 * (t.min.x + t.max.x), t.max.y + 0.2 + radius, 0.5 * (t.min.z + t.max.z));
                let kind = EmitterKind::TableLamp;
                placed += usize::from(try_sphere_lamp(r, s, style, kind, c, radius, 0.02, (250.0, 800.0)));
            }
        }
        if placed > 0 {
            break;
        }
    }
}

/// A screen on a wall: luminance 80–300 cd/m², cool white.
fn add_screen(r: &mut Rng, s: &mut IndoorScene) {
    let face = WALLS[r.int(0..=3)];
    let (hu, hv) = wall_axes(s, face);
    let f = &s.faces[face];
    let (sw, sh) = (r.uniform(0.9, 1.6), r.uniform(0.5, 0.9));
    let mut c = [0.0f32; 2];
    let mut size = [0.0f32; 2];
    c[hu] = r.uniform(f.rect.lo[hu] + 1.0, (f.rect.hi[hu] - 1.0).max(f.rect.lo[hu] + 1.01));
    size[hu] = sw;
    c[hv] = r.uniform(0.8, 1.2) + sh * 0.5;
    size[hv] = sh;
    if let Some(rect) = rect_on(s, face, c, size, None) {
        let lum = r.uniform(80.0, 300.0);
        let k = r.uniform(6000.0, 7500.0);
        s.add_emitter(Emitter {
            kind: EmitterKind::Screen,
            shape: Shape::Rect { face, rect },
            colour: blackbody_rgb(k as f64),
            kelvin: k,
            flux_lm: lum * std::f32::consts::PI * rect.area(),
        });
    }
}

/// A standing or sitting eye height, clear of furniture and lamps (200 tries).
fn place_camera(r: &mut Rng, s: &IndoorScene) -> Result<Vec3, Error> {
    let (room, h) = (s.room, s.room.max.y);
    for _ in 0..200 {
        let c = Vec3::new(
            r.uniform(room.min.x, room.max.x),
            r.uniform(1.1, 1.8).min(h - 0.3),
            r.uniform(room.min.z, room.max.z),
        );
        let near_lamp = s.emitters.iter().any(|e| match e.shape {
            Shape::Sphere { centre, radius } => (Vec3::from_array(centre) - c).length() < radius + 0.4,
            _ => false,
        });
        if !s.blocked(c, 0.4) && !near_lamp {
            return Ok(c);
        }
    }
    Err(Error::invalid_argument("no free camera position"))
}
