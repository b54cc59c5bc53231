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
//!
//! The parts: [`geometry`] (boxes, faces, ray casting), [`lights`] (emitters, windows,
//! daylight), [`radiosity`] (the solve and the rendering); materials are [`crate::synth::materials`].
pub mod geometry;
pub mod lights;
pub mod radiosity;

use glam::Vec3;

pub use crate::synth::materials::{Material, Texture};
use geometry::EPS;
pub use geometry::{face_axes, Aabb, Face, Rect, RoomShape, Solid, SolidRole};
pub use lights::{Daylight, Emitter, EmitterKind, Shape, Window};
pub use radiosity::Radiosity;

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
}

#[cfg(test)]
mod tests {
    use super::geometry::Hit;
    use super::*;

    pub(super) fn white_box(rho: f32) -> IndoorScene {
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
}
