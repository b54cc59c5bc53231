//! Indoor scenes: axis-aligned rooms with box furniture, lamps, screens, and windows onto a real
//! or synthetic outdoor panorama, lit by radiosity.
//!
//! # Light transport
//! Every surface is cut into patches of about `patch_size` metres. For each patch:
//! 1. **Direct irradiance** `E₀`: point-like lamps (`I = Φ/4π`, shadow ray to the centre),
//!    Lambertian rectangles (panels, downlights, screens; `L = Φ/(πA)`, stratified samples on the
//!    emitter, `E += L·ΔA·cosθ_p·cosθ_e/r²`), daylight through each window (stratified samples
//!    on the opening, radiance from the outdoor panorama *with its sun removed* in that
//!    direction), and the sun as a directional source wherever a ray toward it leaves through a
//!    window. The sun is taken out of the sampled sky and added back as a directional light
//!    because a 0.5° disc would otherwise be missed by nearly every sample.
//! 2. **Interreflection**: each patch shoots `K` stratified cosine-weighted rays once and records
//!    which patch each hits (a Monte Carlo estimate of its form-factor row). With radiosity
//!    `B = ρE`, the irradiance from other surfaces is `E_ind,i = (1/K) Σ_k B_hit(k)` (for
//!    cosine-weighted rays, irradiance = π × mean radiance = mean radiosity). Jacobi iteration
//!    `E⁽ⁿ⁺¹⁾ = E₀ + G ρ E⁽ⁿ⁾` is run for `bounces` steps (or to convergence), so `bounces = 1` is one
//!    diffuse bounce and many bounces converge to the `1/(1 − ρ)` build-up of a closed room
//!    (tested against that closed form).
//! 3. **Rendering**: a ray from the camera that hits a surface returns `ρ(x)·E(x)/π`, with `E`
//!    interpolated bilinearly between patch centres of that face and `ρ(x)` the textured
//!    albedo; emitters return their radiance, windows the outdoor panorama. Walls are therefore
//!    exactly as bright as the lamps that light them make them, which is what the network learns.
//!
//! Units: luminance units (cd/m², lux, lumens) in the G-weighted sense: colours are normalised
//! to unit Rec. 709 luminance and multiplied by photometric quantities.
use glam::Vec3;
use rayon::prelude::*;
use serde::Serialize;

use super::noise::{fbm2, hash32, hash_unit};
use crate::panorama::Panorama;
use envlight::error::Error;
use envlight::sh;

/// Offset along the normal for rays leaving a surface.
const EPS: f32 = 1e-3;
/// Sentinel in the hit table: the ray left through a window or hit an emitter.
const NONE: u32 = u32::MAX;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Aabb { min: min.min(max), max: min.max(max) }
    }

    /// Strictly inside.
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpgt(self.min).all() && p.cmplt(self.max).all()
    }

    /// Distance from `p` to the box (0 inside).
    pub fn distance(&self, p: Vec3) -> f32 {
        (self.min - p).max(p - self.max).max(Vec3::ZERO).length()
    }

    pub fn expanded(&self, m: f32) -> Aabb {
        Aabb { min: self.min - Vec3::splat(m), max: self.max + Vec3::splat(m) }
    }

    /// Entry distance of a ray from outside (`> EPS`), with the entry axis; `inv` = 1 / direction.
    #[inline]
    pub(crate) fn entry(&self, o: Vec3, inv: Vec3) -> Option<(f32, usize)> {
        let t0 = (self.min - o) * inv;
        let t1 = (self.max - o) * inv;
        let tmin = t0.min(t1);
        let tmax = t0.max(t1);
        // NaN (0 × ∞ on a slab boundary) compares false, which rejects the hit: safe.
        let (mut tn, mut axis) = (tmin.x, 0);
        if tmin.y > tn {
            tn = tmin.y;
            axis = 1;
        }
        if tmin.z > tn {
            tn = tmin.z;
            axis = 2;
        }
        let tf = tmax.x.min(tmax.y).min(tmax.z);
        (tn > EPS && tn <= tf).then_some((tn, axis))
    }
}

/// The two in-plane axes of a face perpendicular to `axis`.
#[inline]
pub fn face_axes(axis: usize) -> (usize, usize) {
    ((axis + 1) % 3, (axis + 2) % 3)
}

#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum Texture {
    Plain,
    Noise,
    Planks,
    Tiles,
}

/// A textured Lambertian material; `albedo` is the mean reflectance (the texture has mean ≈ 1).
#[derive(Clone, Debug, Serialize)]
pub struct Material {
    pub albedo: [f32; 3],
    pub texture: Texture,
    /// Feature size in metres (plank width, tile size, noise scale).
    pub scale: f32,
    /// Texture contrast in [0, 1).
    pub strength: f32,
    pub seed: u32,
}

impl Material {
    pub fn plain(albedo: [f32; 3]) -> Self {
        Material { albedo, texture: Texture::Plain, scale: 1.0, strength: 0.0, seed: 0 }
    }

    /// Reflectance at face coordinates `(u, v)` metres.
    pub fn at(&self, u: f32, v: f32) -> [f32; 3] {
        let s = self.scale.max(1e-3);
        let f = match self.texture {
            Texture::Plain => 1.0,
            Texture::Noise => 1.0 + self.strength * 2.0 * (fbm2(u / s, v / s, self.seed, 4) - 0.5),
            Texture::Planks => {
                let row = (v / s).floor();
                let len = 4.0 * s;
                let off = hash_unit(row as i32, 0, self.seed) * len;
                let col = ((u + off) / len).floor();
                let plank = hash_unit(row as i32, col as i32, self.seed ^ 0x5a5a);
                let grain = fbm2(u / (2.0 * s), v / (0.08 * s), self.seed, 3);
                let seam = if frac(v / s) < 0.03 { 0.6 } else { 1.0 };
                seam * (1.0 + self.strength * (1.2 * (plank - 0.5) + 0.6 * (grain - 0.5)))
            }
            Texture::Tiles => {
                let (fu, fv) = (frac(u / s), frac(v / s));
                let grout = if fu < 0.04 || fv < 0.04 { 0.55 } else { 1.0 };
                let tile = hash_unit((u / s).floor() as i32, (v / s).floor() as i32, self.seed);
                grout * (1.0 + self.strength * (tile - 0.5))
            }
        };
        self.albedo.map(|a| (a * f).clamp(0.0, 0.97))
    }
}

/// Fractional part in [0, 1) also for negative values (`f32::fract` keeps the sign).
#[inline]
fn frac(x: f32) -> f32 {
    x - x.floor()
}

/// An axis-aligned rectangle in a face's `(a1, a2)` coordinates (metres, absolute).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Rect {
    pub lo: [f32; 2],
    pub hi: [f32; 2],
}

impl Rect {
    pub fn contains(&self, u: f32, v: f32) -> bool {
        u >= self.lo[0] && u <= self.hi[0] && v >= self.lo[1] && v <= self.hi[1]
    }
    pub fn area(&self) -> f32 {
        (self.hi[0] - self.lo[0]) * (self.hi[1] - self.lo[1])
    }
}

#[derive(Clone, Debug)]
pub struct Face {
    pub axis: usize,
    /// Normal = `sign · e_axis`.
    pub sign: f32,
    pub coord: f32,
    pub rect: Rect,
    pub material: usize,
    pub windows: Vec<usize>,
    pub emitters: Vec<usize>,
    nu: usize,
    nv: usize,
    first_patch: usize,
}

impl Face {
    pub fn normal(&self) -> Vec3 {
        let mut n = Vec3::ZERO;
        n[self.axis] = self.sign;
        n
    }
    fn uv(&self, p: Vec3) -> (f32, f32) {
        let (a1, a2) = face_axes(self.axis);
        (p[a1], p[a2])
    }
    fn point(&self, u: f32, v: f32) -> Vec3 {
        let (a1, a2) = face_axes(self.axis);
        let mut p = Vec3::ZERO;
        p[self.axis] = self.coord;
        p[a1] = u;
        p[a2] = v;
        p
    }
    fn patch_at(&self, u: f32, v: f32) -> usize {
        let fu = ((u - self.rect.lo[0]) / (self.rect.hi[0] - self.rect.lo[0]) * self.nu as f32) as isize;
        let fv = ((v - self.rect.lo[1]) / (self.rect.hi[1] - self.rect.lo[1]) * self.nv as f32) as isize;
        let i = fu.clamp(0, self.nu as isize - 1) as usize;
        let j = fv.clamp(0, self.nv as isize - 1) as usize;
        self.first_patch + j * self.nu + i
    }
}

#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum EmitterKind {
    CeilingPanel,
    Downlight,
    Pendant,
    FloorLamp,
    TableLamp,
    Screen,
    /// Tests: an isotropic point-like sphere.
    Bulb,
}

#[derive(Clone, Debug, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// A Lambertian rectangle flush with face `face`, emitting along the face normal.
    Rect { face: usize, rect: Rect },
    /// An isotropic sphere (lampshade, bulb).
    Sphere { centre: [f32; 3], radius: f32 },
}

#[derive(Clone, Debug, Serialize)]
pub struct Emitter {
    pub kind: EmitterKind,
    pub shape: Shape,
    /// Unit-luminance linear-sRGB colour.
    pub colour: [f32; 3],
    pub kelvin: f32,
    /// Luminous flux (lm).
    pub flux_lm: f32,
}

impl Emitter {
    /// Radiance of the emitting surface (cd/m² × colour).
    pub fn radiance(&self) -> [f32; 3] {
        let l = match &self.shape {
            Shape::Rect { rect, .. } => self.flux_lm / (std::f32::consts::PI * rect.area()),
            Shape::Sphere { radius, .. } => {
                self.flux_lm / (4.0 * std::f32::consts::PI * std::f32::consts::PI * radius * radius)
            }
        };
        self.colour.map(|c| c * l)
    }
}

/// An opening in a wall of the room (window or open door) that shows the outdoors.
#[derive(Clone, Debug, Serialize)]
pub struct Window {
    pub face: usize,
    pub rect: Rect,
    pub door: bool,
}

/// The outdoors seen through the windows: a panorama at infinity, its sun split out.
#[derive(Clone, Debug)]
pub struct Daylight {
    /// Full resolution, scaled, sun included: what the camera sees through an opening.
    pub view: Panorama,
    /// 128×64, scaled, sun clamped: what the radiosity samples (the sun is `sun_*`).
    pub sky: Panorama,
    /// Rotation of the outdoor panorama about +y (radians).
    pub yaw: f32,
    pub sun_dir: Vec3,
    /// Illuminance from the sun on a plane facing it, per channel.
    pub sun_illuminance: [f32; 3],
    pub horizontal_lux: f32,
    pub source: String,
}

impl Daylight {
    /// Splits the sun out of `pano` (pixels brighter than 30× the upper hemisphere's mean
    /// luminance within 5° of the brightest pixel; their excess over that level becomes a
    /// directional light along its energy-weighted mean direction) and scales everything so the
    /// horizontal illuminance of the upper hemisphere is `horizontal_lux` (None: keep the
    /// panorama's own scale, for synthetic skies that are already in lux).
    pub fn new(
        pano: &Panorama,
        yaw: f32,
        horizontal_lux: Option<f32>,
        source: &str,
    ) -> Result<Daylight, Error> {
        let (w, h) = (pano.width, pano.height);
        let mut e_h = 0.0f64;
        let mut upper = (0.0f64, 0.0f64);
        let (mut best, mut best_i) = (0.0f32, 0usize);
        for y in 0..h {
            let dw = sh::equirect_pixel_solid_angle(y, w, h);
            let v = (y as f64 + 0.5) / h as f64;
            for x in 0..w {
                let d = sh::equirect_direction((x as f64 + 0.5) / w as f64, v);
                let l = envlight::colour::luminance(pano.pixel(x, y));
                if d.y > 0.0 {
                    e_h += l as f64 * d.y * dw;
                    upper.0 += l as f64 * dw;
                    upper.1 += dw;
                }
                if l > best {
                    best = l;
                    best_i = y * w + x;
                }
            }
        }
        if e_h.is_nan() || e_h <= 0.0 {
            return Err(envlight::error::Error::new(
                envlight::error::Status::InvalidArgument,
                format!("outdoor panorama {source} has no light in its upper hemisphere"),
            ));
        }
        let level = (30.0 * upper.0 / upper.1.max(1e-12)) as f32;
        let centre = sh::equirect_direction(
            ((best_i % w) as f64 + 0.5) / w as f64,
            ((best_i / w) as f64 + 0.5) / h as f64,
        );
        let cos5 = 5f64.to_radians().cos();
        let mut clamped = pano.data.clone();
        let mut sun = [0.0f64; 3];
        let mut dir = glam::DVec3::ZERO;
        if best > level {
            for y in 0..h {
                let dw = sh::equirect_pixel_solid_angle(y, w, h);
                let v = (y as f64 + 0.5) / h as f64;
                for x in 0..w {
                    let c = pano.pixel(x, y);
                    let l = envlight::colour::luminance(c);
                    if l <= level {
                        continue;
                    }
                    let d = sh::equirect_direction((x as f64 + 0.5) / w as f64, v);
                    if d.dot(centre) < cos5 {
                        continue;
                    }
                    let keep = level / l;
                    let i = (y * w + x) * 3;
                    for k in 0..3 {
                        let excess = c[k] * (1.0 - keep);
                        sun[k] += excess as f64 * dw;
                        clamped[i + k] = c[k] * keep;
                    }
                    dir += d * ((l - level) as f64 * dw);
                }
            }
        }
        let s = horizontal_lux.map(|t| (t as f64 / e_h) as f32).unwrap_or(1.0);
        let horizontal_lux = horizontal_lux.unwrap_or(e_h as f32);
        let sky_full = Panorama::new(w, h, clamped.iter().map(|v| v * s).collect())?;
        let factor = (w / 128).max(1);
        let sky = if w.is_multiple_of(factor) && h.is_multiple_of(factor) {
            sky_full.downsample(factor)?
        } else {
            sky_full
        };
        let view = Panorama::new(w, h, pano.data.iter().map(|v| v * s).collect())?;
        let sun_dir = if dir.length() > 0.0 { dir.normalize().as_vec3() } else { Vec3::Y };
        let rot = |v: Vec3| glam::Quat::from_rotation_y(yaw) * v;
        Ok(Daylight {
            view,
            sky,
            yaw,
            sun_dir: rot(sun_dir),
            sun_illuminance: sun.map(|v| v as f32 * s),
            horizontal_lux,
            source: source.to_string(),
        })
    }

    /// World direction → the panorama's own frame (undo the yaw).
    #[inline]
    fn local(&self, d: Vec3) -> Vec3 {
        let (s, c) = (-self.yaw).sin_cos();
        Vec3::new(c * d.x + s * d.z, d.y, -s * d.x + c * d.z)
    }

    pub fn sky_radiance(&self, d: Vec3) -> [f32; 3] {
        self.sky.sample_dir(self.local(d))
    }

    pub fn view_radiance(&self, d: Vec3) -> [f32; 3] {
        self.view.sample_dir(self.local(d))
    }
}

#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum RoomShape {
    Box,
    LShape,
    Corridor,
    Hall,
}

#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum SolidRole {
    /// The block cut out of a box to make an L-shaped room (full height).
    Wall,
    Furniture,
}

#[derive(Clone, Debug)]
pub struct Solid {
    pub aabb: Aabb,
    pub material: usize,
    pub role: SolidRole,
}

#[derive(Clone, Copy, Debug)]
struct Patch {
    pos: Vec3,
    normal: Vec3,
    area: f32,
    face: u32,
    hidden: bool,
}

/// An indoor scene. Build with [`IndoorScene::new`] and the `add_*` methods, then
/// [`IndoorScene::solve`] and [`IndoorScene::render`].
#[derive(Clone, Debug)]
pub struct IndoorScene {
    pub shape: RoomShape,
    pub room: Aabb,
    pub solids: Vec<Solid>,
    pub materials: Vec<Material>,
    /// 0..6: the room's inner faces (`axis·2 + side`); then 6 per solid.
    pub faces: Vec<Face>,
    pub emitters: Vec<Emitter>,
    pub windows: Vec<Window>,
    pub daylight: Option<Daylight>,
    pub camera: Vec3,
    pub patch_size: f32,
    pub gather_rays: usize,
    patches: Vec<Patch>,
}

/// Radiosity solution: irradiance per patch.
#[derive(Clone, Debug)]
pub struct Radiosity {
    pub direct: Vec<[f32; 3]>,
    pub total: Vec<[f32; 3]>,
    pub bounces_run: usize,
}

enum Hit {
    Face { face: usize, p: Vec3 },
    Window,
    Sphere(usize),
    Nothing,
}

impl IndoorScene {
    /// A room `room` whose six inner faces use materials `floor`, `ceiling`, `walls` (x−, x+,
    /// z−, z+ in that order).
    pub fn new(
        shape: RoomShape,
        room: Aabb,
        floor: Material,
        ceiling: Material,
        walls: [Material; 4],
    ) -> Self {
        let mut s = IndoorScene {
            shape,
            room,
            solids: Vec::new(),
            materials: Vec::new(),
            faces: Vec::new(),
            emitters: Vec::new(),
            windows: Vec::new(),
            daylight: None,
            camera: (room.min + room.max) * 0.5,
            patch_size: 0.25,
            gather_rays: 144,
            patches: Vec::new(),
        };
        let [wx0, wx1, wz0, wz1] = walls;
        let mats = [wx0, wx1, floor, ceiling, wz0, wz1];
        for (axis, side, m) in [(0, 0, 0), (0, 1, 1), (1, 0, 2), (1, 1, 3), (2, 0, 4), (2, 1, 5)] {
            s.materials.push(mats[m].clone());
            let sign = if side == 0 { 1.0 } else { -1.0 };
            let coord = if side == 0 { room.min[axis] } else { room.max[axis] };
            s.push_face(axis, sign, coord, &room, s.materials.len() - 1);
        }
        s
    }

    fn push_face(&mut self, axis: usize, sign: f32, coord: f32, b: &Aabb, material: usize) {
        let (a1, a2) = face_axes(axis);
        self.faces.push(Face {
            axis,
            sign,
            coord,
            rect: Rect { lo: [b.min[a1], b.min[a2]], hi: [b.max[a1], b.max[a2]] },
            material,
            windows: Vec::new(),
            emitters: Vec::new(),
            nu: 1,
            nv: 1,
            first_patch: 0,
        });
    }

    pub fn add_solid(&mut self, aabb: Aabb, material: Material, role: SolidRole) -> usize {
        self.materials.push(material);
        let m = self.materials.len() - 1;
        for axis in 0..3 {
            self.push_face(axis, -1.0, aabb.min[axis], &aabb, m);
            self.push_face(axis, 1.0, aabb.max[axis], &aabb, m);
        }
        self.solids.push(Solid { aabb, material: m, role });
        self.solids.len() - 1
    }

    /// Whether `p` is inside a solid (or outside the room).
    pub fn blocked(&self, p: Vec3, margin: f32) -> bool {
        !self.room.expanded(-margin).contains(p)
            || self.solids.iter().any(|s| s.aabb.expanded(margin).contains(p))
    }

    pub fn add_window(&mut self, face: usize, rect: Rect, door: bool) -> usize {
        self.windows.push(Window { face, rect, door });
        let i = self.windows.len() - 1;
        self.faces[face].windows.push(i);
        i
    }

    pub fn add_emitter(&mut self, e: Emitter) -> usize {
        let face = if let Shape::Rect { face, .. } = e.shape { Some(face) } else { None };
        self.emitters.push(e);
        let i = self.emitters.len() - 1;
        if let Some(f) = face {
            self.faces[f].emitters.push(i);
        }
        i
    }

    pub fn face_point(&self, face: usize, u: f32, v: f32) -> Vec3 {
        self.faces[face].point(u, v)
    }

    /// Cuts the faces into patches (call after the geometry is final; `solve` does).
    fn build_patches(&mut self) {
        self.patches.clear();
        let ps = self.patch_size.max(0.01);
        for fi in 0..self.faces.len() {
            let f = &self.faces[fi];
            let (lu, lv) = (f.rect.hi[0] - f.rect.lo[0], f.rect.hi[1] - f.rect.lo[1]);
            let nu = ((lu / ps).ceil() as usize).clamp(1, 512);
            let nv = ((lv / ps).ceil() as usize).clamp(1, 512);
            let first = self.patches.len();
            let (du, dv) = (lu / nu as f32, lv / nv as f32);
            let n = f.normal();
            for j in 0..nv {
                for i in 0..nu {
                    let p =
                        f.point(f.rect.lo[0] + (i as f32 + 0.5) * du, f.rect.lo[1] + (j as f32 + 0.5) * dv);
                    let q = p + n * EPS;
                    let hidden = self.solids.iter().any(|s| s.aabb.contains(q)) || !self.room.contains(q);
                    self.patches.push(Patch { pos: p, normal: n, area: du * dv, face: fi as u32, hidden });
                }
            }
            let f = &mut self.faces[fi];
            f.nu = nu;
            f.nv = nv;
            f.first_patch = first;
        }
    }

    pub fn patch_count(&self) -> usize {
        self.patches.len()
    }

    fn sphere_hit(c: Vec3, r: f32, o: Vec3, d: Vec3) -> Option<f32> {
        let oc = o - c;
        let b = oc.dot(d);
        let cc = oc.length_squared() - r * r;
        let disc = b * b - cc;
        if disc < 0.0 {
            return None;
        }
        let s = disc.sqrt();
        let t = -b - s;
        if t > EPS {
            return Some(t);
        }
        let t = -b + s;
        (t > EPS).then_some(t)
    }

    /// First thing a ray from `o` (inside the room) along unit `d` hits.
    fn trace(&self, o: Vec3, d: Vec3) -> Hit {
        let inv = d.recip();
        let (mut best_t, mut best_face) = (f32::INFINITY, usize::MAX);
        for a in 0..3 {
            let (t, side) = if d[a] > 0.0 {
                ((self.room.max[a] - o[a]) * inv[a], 1)
            } else if d[a] < 0.0 {
                ((self.room.min[a] - o[a]) * inv[a], 0)
            } else {
                continue;
            };
            if t < best_t {
                best_t = t;
                best_face = a * 2 + side;
            }
        }
        for (k, s) in self.solids.iter().enumerate() {
            if let Some((t, a)) = s.aabb.entry(o, inv) {
                if t < best_t {
                    best_t = t;
                    best_face = 6 + k * 6 + a * 2 + usize::from(d[a] <= 0.0);
                }
            }
        }
        let mut sphere = None;
        for (i, e) in self.emitters.iter().enumerate() {
            if let Shape::Sphere { centre, radius } = e.shape {
                if let Some(t) = Self::sphere_hit(Vec3::from_array(centre), radius, o, d) {
                    if t < best_t {
                        best_t = t;
                        sphere = Some(i);
                    }
                }
            }
        }
        if let Some(i) = sphere {
            return Hit::Sphere(i);
        }
        if best_face == usize::MAX || !best_t.is_finite() {
            return Hit::Nothing;
        }
        let p = o + d * best_t;
        let f = &self.faces[best_face];
        if !f.windows.is_empty() {
            let (u, v) = f.uv(p);
            if f.windows.iter().any(|&w| self.windows[w].rect.contains(u, v)) {
                return Hit::Window;
            }
        }
        Hit::Face { face: best_face, p }
    }

    /// Nothing solid between `p` and `q` (spheres are not occluders: lampshades glow through).
    fn visible(&self, p: Vec3, q: Vec3) -> bool {
        let d = q - p;
        let dist = d.length();
        if dist <= EPS {
            return true;
        }
        let inv = (d / dist).recip();
        !self.solids.iter().any(|s| matches!(s.aabb.entry(p, inv), Some((t, _)) if t < dist - EPS))
    }

    fn direct(&self, pi: usize, emitter_radiance: &[[f32; 3]]) -> [f32; 3] {
        let pa = &self.patches[pi];
        if pa.hidden {
            return [0.0; 3];
        }
        let n = pa.normal;
        let p = pa.pos + n * EPS;
        let mut e = [0.0f32; 3];
        let mut add = |c: [f32; 3], w: f32| {
            for k in 0..3 {
                e[k] += c[k] * w;
            }
        };
        let jitter = |s: u32, axis: u32| hash_unit(pi as i32, (s * 2 + axis) as i32, 0x000d_1ec7) * 0.999;
        for (ei, em) in self.emitters.iter().enumerate() {
            match &em.shape {
                Shape::Sphere { centre, radius } => {
                    let c = Vec3::from_array(*centre);
                    let l = c - p;
                    let r2 = l.length_squared();
                    let ld = l / r2.sqrt();
                    let cos = n.dot(ld);
                    if cos > 0.0 && self.visible(p, c - ld * *radius) {
                        let intensity = em.flux_lm / (4.0 * std::f32::consts::PI);
                        add(em.colour, intensity * cos / r2);
                    }
                }
                Shape::Rect { face, rect } => {
                    let f = &self.faces[*face];
                    let ne = f.normal();
                    let (lu, lv) = (rect.hi[0] - rect.lo[0], rect.hi[1] - rect.lo[1]);
                    let su = ((lu / 0.3).ceil() as u32).clamp(1, 4);
                    let sv = ((lv / 0.3).ceil() as u32).clamp(1, 4);
                    let da = rect.area() / (su * sv) as f32;
                    for j in 0..sv {
                        for i in 0..su {
                            let s = j * su + i;
                            let u = rect.lo[0] + (i as f32 + jitter(s, 0)) / su as f32 * lu;
                            let v = rect.lo[1] + (j as f32 + jitter(s, 1)) / sv as f32 * lv;
                            let q = f.point(u, v) + ne * EPS;
                            let l = q - p;
                            let r2 = l.length_squared().max(1e-6);
                            let ld = l / r2.sqrt();
                            let (cp, ce) = (n.dot(ld), -ne.dot(ld));
                            if cp > 0.0 && ce > 0.0 && self.visible(p, q) {
                                add(emitter_radiance[ei], da * cp * ce / r2);
                            }
                        }
                    }
                }
            }
        }
        if let Some(day) = &self.daylight {
            for w in &self.windows {
                let f = &self.faces[w.face];
                let nw = f.normal();
                let (lu, lv) = (w.rect.hi[0] - w.rect.lo[0], w.rect.hi[1] - w.rect.lo[1]);
                let su = ((lu / 0.25).ceil() as u32).clamp(2, 6);
                let sv = ((lv / 0.25).ceil() as u32).clamp(2, 6);
                let da = w.rect.area() / (su * sv) as f32;
                for j in 0..sv {
                    for i in 0..su {
                        let s = 64 + j * su + i;
                        let u = w.rect.lo[0] + (i as f32 + jitter(s, 0)) / su as f32 * lu;
                        let v = w.rect.lo[1] + (j as f32 + jitter(s, 1)) / sv as f32 * lv;
                        let q = f.point(u, v);
                        let l = q - p;
                        let r2 = l.length_squared().max(1e-6);
                        let ld = l / r2.sqrt();
                        let (cp, cw) = (n.dot(ld), -nw.dot(ld));
                        if cp > 0.0 && cw > 0.0 && self.visible(p, q) {
                            add(day.sky_radiance(ld), da * cp * cw / r2);
                        }
                    }
                }
            }
            let cos = n.dot(day.sun_dir);
            if cos > 0.0 && day.sun_illuminance.iter().any(|v| *v > 0.0) {
                if let Hit::Window = self.trace(p, day.sun_dir) {
                    add(day.sun_illuminance, cos);
                }
            }
        }
        e
    }

    fn gather_row(&self, pi: usize) -> Vec<u32> {
        let k = self.gather_rays.max(1);
        let pa = &self.patches[pi];
        if pa.hidden {
            return vec![NONE; k];
        }
        let n = pa.normal;
        let (t, b) = n.any_orthonormal_pair();
        let side = (k as f32).sqrt().ceil() as usize;
        let p = pa.pos + n * EPS;
        (0..k)
            .map(|s| {
                let (i, j) = (s % side, s / side);
                let h = hash32((pi as u32).wrapping_mul(0x9e37_79b9) ^ s as u32);
                let ju = (h & 0xffff) as f32 / 65536.0;
                let jv = (h >> 16) as f32 / 65536.0;
                let u1 = ((i as f32 + ju) / side as f32).min(0.999_999);
                let u2 = (j as f32 + jv) / side.max(k.div_ceil(side)) as f32;
                let r = u1.sqrt();
                let phi = std::f32::consts::TAU * u2;
                let d =
                    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u1).max(0.0).sqrt()).normalize();
                match self.trace(p, d) {
                    Hit::Face { face, p } => {
                        let f = &self.faces[face];
                        let (u, v) = f.uv(p);
                        f.patch_at(u, v) as u32
                    }
                    _ => NONE,
                }
            })
            .collect()
    }

    /// Solves the light transport with `bounces` diffuse bounces (stops early when the update
    /// falls below 1e-6 of the total).
    pub fn solve(&mut self, bounces: usize) -> Radiosity {
        self.build_patches();
        let emitter_radiance: Vec<[f32; 3]> = self.emitters.iter().map(|e| e.radiance()).collect();
        let n = self.patches.len();
        let direct: Vec<[f32; 3]> =
            (0..n).into_par_iter().map(|i| self.direct(i, &emitter_radiance)).collect();
        let k = self.gather_rays.max(1);
        let hits: Vec<u32> = if bounces > 0 {
            (0..n).into_par_iter().flat_map_iter(|i| self.gather_row(i)).collect()
        } else {
            Vec::new()
        };
        let albedo: Vec<[f32; 3]> = self
            .patches
            .iter()
            .map(|p| self.materials[self.faces[p.face as usize].material].albedo)
            .collect();
        let mut total = direct.clone();
        let mut run = 0;
        for _ in 0..bounces {
            let b: Vec<[f32; 3]> =
                total.iter().zip(&albedo).map(|(e, a)| [e[0] * a[0], e[1] * a[1], e[2] * a[2]]).collect();
            let next: Vec<[f32; 3]> = (0..n)
                .into_par_iter()
                .map(|i| {
                    let mut acc = [0.0f32; 3];
                    for &h in &hits[i * k..(i + 1) * k] {
                        if h != NONE {
                            let c = b[h as usize];
                            acc[0] += c[0];
                            acc[1] += c[1];
                            acc[2] += c[2];
                        }
                    }
                    let d = direct[i];
                    [d[0] + acc[0] / k as f32, d[1] + acc[1] / k as f32, d[2] + acc[2] / k as f32]
                })
                .collect();
            let change: f64 = next.iter().zip(&total).map(|(a, b)| (a[1] - b[1]).abs() as f64).sum();
            let size: f64 = next.iter().map(|a| a[1].abs() as f64).sum();
            total = next;
            run += 1;
            if change <= 1e-6 * size {
                break;
            }
        }
        Radiosity { direct, total, bounces_run: run }
    }

    /// Area-weighted mean irradiance over the visible patches (luminance channel G by default).
    pub fn mean_irradiance(&self, e: &[[f32; 3]]) -> [f64; 3] {
        let (mut acc, mut area) = ([0.0f64; 3], 0.0f64);
        for (p, v) in self.patches.iter().zip(e) {
            if p.hidden {
                continue;
            }
            for k in 0..3 {
                acc[k] += v[k] as f64 * p.area as f64;
            }
            area += p.area as f64;
        }
        acc.map(|v| v / area.max(1e-12))
    }

    /// Visible surface area (m²).
    pub fn visible_area(&self) -> f64 {
        self.patches.iter().filter(|p| !p.hidden).map(|p| p.area as f64).sum()
    }

    fn irradiance_at(&self, sol: &Radiosity, face: usize, u: f32, v: f32) -> [f32; 3] {
        let f = &self.faces[face];
        let fu = (u - f.rect.lo[0]) / (f.rect.hi[0] - f.rect.lo[0]) * f.nu as f32 - 0.5;
        let fv = (v - f.rect.lo[1]) / (f.rect.hi[1] - f.rect.lo[1]) * f.nv as f32 - 0.5;
        let fu = fu.clamp(0.0, (f.nu - 1) as f32);
        let fv = fv.clamp(0.0, (f.nv - 1) as f32);
        let (i0, j0) = (fu as usize, fv as usize);
        let (i1, j1) = ((i0 + 1).min(f.nu - 1), (j0 + 1).min(f.nv - 1));
        let (tu, tv) = (fu - i0 as f32, fv - j0 as f32);
        let at = |i: usize, j: usize| sol.total[f.first_patch + j * f.nu + i];
        let (a, b, c, d) = (at(i0, j0), at(i1, j0), at(i0, j1), at(i1, j1));
        [0, 1, 2].map(|k| {
            let top = a[k] + (b[k] - a[k]) * tu;
            let bottom = c[k] + (d[k] - c[k]) * tu;
            top + (bottom - top) * tv
        })
    }

    /// Radiance arriving at the camera along unit direction `d`.
    pub fn shade(&self, sol: &Radiosity, emitter_radiance: &[[f32; 3]], d: Vec3) -> [f32; 3] {
        match self.trace(self.camera, d) {
            Hit::Sphere(i) => emitter_radiance[i],
            Hit::Window => self.daylight.as_ref().map(|day| day.view_radiance(d)).unwrap_or([0.0; 3]),
            Hit::Nothing => [0.0; 3],
            Hit::Face { face, p } => {
                let f = &self.faces[face];
                let (u, v) = f.uv(p);
                for &ei in &f.emitters {
                    if let Shape::Rect { rect, .. } = &self.emitters[ei].shape {
                        if rect.contains(u, v) {
                            return emitter_radiance[ei];
                        }
                    }
                }
                let e = self.irradiance_at(sol, face, u, v);
                let a = self.materials[f.material].at(u, v);
                [0, 1, 2].map(|k| a[k] * e[k] * std::f32::consts::FRAC_1_PI)
            }
        }
    }

    /// Renders the equirectangular panorama seen from `camera` (`width`×`width/2`, `ss`×`ss`
    /// stratified samples per pixel).
    pub fn render(&self, sol: &Radiosity, width: usize, ss: usize) -> Result<Panorama, Error> {
        let emitter_radiance: Vec<[f32; 3]> = self.emitters.iter().map(|e| e.radiance()).collect();
        super::render_equirect(width, ss, |d| self.shade(sol, &emitter_radiance, d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn white_box(rho: f32) -> IndoorScene {
        let m = Material::plain([rho; 3]);
        IndoorScene::new(
            RoomShape::Box,
            Aabb::new(Vec3::new(-2.0, 0.0, -1.5), Vec3::new(2.0, 2.8, 1.5)),
            m.clone(),
            m.clone(),
            [m.clone(), m.clone(), m.clone(), m],
        )
    }

    #[test]
    fn rays_hit_the_right_faces_and_patches() {
        let mut s = white_box(0.5);
        s.add_solid(
            Aabb::new(Vec3::new(0.5, 0.0, -0.5), Vec3::new(1.0, 1.0, 0.5)),
            Material::plain([0.3; 3]),
            SolidRole::Furniture,
        );
        s.build_patches();
        let o = Vec3::new(0.0, 1.4, 0.0);
        match s.trace(o, Vec3::Y) {
            Hit::Face { face, p } => {
                assert_eq!(face, 3, "ceiling is axis 1 side 1");
                assert!((p.y - 2.8).abs() < 1e-5);
            }
            _ => panic!("expected the ceiling"),
        }
        match s.trace(Vec3::new(0.0, 0.5, 0.0), Vec3::X) {
            Hit::Face { face, p } => {
                assert_eq!(face, 6, "solid 0, axis 0, min side");
                assert!((p.x - 0.5).abs() < 1e-5);
                assert_eq!(s.faces[face].normal(), -Vec3::X);
            }
            _ => panic!("expected the box"),
        }
        // Patches under the box are hidden, ones beside it are not.
        let floor = &s.faces[2];
        let under = floor.patch_at(0.0, 0.75); // (a1, a2) = (z, x) for the floor
        assert!(s.patches[under].hidden);
        let beside = floor.patch_at(0.0, -1.0);
        assert!(!s.patches[beside].hidden);
    }

    /// A closed room of uniform albedo ρ lit by one small isotropic bulb of flux Φ: all emitted
    /// flux lands on the walls, a fraction ρ is re-emitted and lands again, so after n bounces
    /// the area-weighted mean irradiance is `Φ/A · Σ_{j≤n} ρʲ`, converging to `Φ/(A(1 − ρ))`.
    /// This holds for any closed geometry; the tolerance covers the Monte Carlo form factors
    /// (144 rays per patch) and the midpoint quadrature of the direct term.
    #[test]
    fn closed_white_room_follows_the_interreflection_series() {
        for rho in [0.5f32, 0.8] {
            let mut s = white_box(rho);
            s.add_emitter(Emitter {
                kind: EmitterKind::Bulb,
                shape: Shape::Sphere { centre: [0.1, 1.3, -0.05], radius: 0.05 },
                colour: [1.0; 3],
                kelvin: 6500.0,
                flux_lm: 1000.0,
            });
            s.patch_size = 0.2;
            let area: f64 = 2.0 * (4.0 * 2.8 + 3.0 * 2.8 + 4.0 * 3.0);
            let phi = 1000.0f64;
            let direct = s.solve(0);
            assert!((s.visible_area() - area).abs() < 1e-3);
            let e0 = s.mean_irradiance(&direct.total)[1];
            assert!((e0 / (phi / area) - 1.0).abs() < 0.01, "direct: {e0} vs {}", phi / area);
            for n in [1usize, 3] {
                let sol = s.solve(n);
                let want = phi / area * (0..=n).map(|j| (rho as f64).powi(j as i32)).sum::<f64>();
                let got = s.mean_irradiance(&sol.total)[1];
                assert!((got / want - 1.0).abs() < 0.02, "rho {rho}, {n} bounces: {got} vs {want}");
            }
            let sol = s.solve(400);
            let want = phi / (area * (1.0 - rho as f64));
            let got = s.mean_irradiance(&sol.total)[1];
            assert!((got / want - 1.0).abs() < 0.03, "rho {rho}, converged: {got} vs {want}");
        }
    }

    /// What the camera sees of a wall is ρ·E/π of the solved irradiance at that point.
    #[test]
    fn rendered_walls_are_consistent_with_the_lamp() {
        let rho = 0.6;
        let mut s = white_box(rho);
        s.add_emitter(Emitter {
            kind: EmitterKind::Bulb,
            shape: Shape::Sphere { centre: [0.0, 1.4, 0.0], radius: 0.05 },
            colour: [1.0; 3],
            kelvin: 6500.0,
            flux_lm: 1000.0,
        });
        s.camera = Vec3::new(0.5, 1.4, 0.5);
        let sol = s.solve(0);
        let er: Vec<[f32; 3]> = s.emitters.iter().map(|e| e.radiance()).collect();
        // Looking straight at the far wall z = −1.5: the point (0, 1.4, −1.5) is 1.5 m from the
        // bulb along the normal, so E = (Φ/4π)/1.5² and L = ρE/π.
        let l = s.shade(&sol, &er, (Vec3::new(0.0, 1.4, -1.5) - s.camera).normalize())[1];
        let want = rho * (1000.0 / (4.0 * std::f32::consts::PI)) / (1.5 * 1.5) / std::f32::consts::PI;
        assert!((l / want - 1.0).abs() < 0.03, "{l} vs {want}");
        // The bulb itself: L = Φ/(4π² r²).
        let lb = s.shade(&sol, &er, (Vec3::new(0.0, 1.4, 0.0) - s.camera).normalize())[1];
        let wb = 1000.0 / (4.0 * std::f32::consts::PI.powi(2) * 0.05 * 0.05);
        assert!((lb / wb - 1.0).abs() < 1e-4);
    }
}
