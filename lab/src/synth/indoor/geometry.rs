//! Geometry of a room: boxes, faces and their rectangles, and the rays cast through them
//! ([`IndoorScene`]'s `trace` and `visible`).
use glam::Vec3;
use serde::Serialize;

use super::{IndoorScene, Shape};

/// Offset along the normal for rays leaving a surface.
pub(super) const EPS: f32 = 1e-3;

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
    pub(super) nu: usize,
    pub(super) nv: usize,
    pub(super) first_patch: usize,
}

impl Face {
    pub fn normal(&self) -> Vec3 {
        let mut n = Vec3::ZERO;
        n[self.axis] = self.sign;
        n
    }
    pub(super) fn uv(&self, p: Vec3) -> (f32, f32) {
        let (a1, a2) = face_axes(self.axis);
        (p[a1], p[a2])
    }
    pub(super) fn point(&self, u: f32, v: f32) -> Vec3 {
        let (a1, a2) = face_axes(self.axis);
        let mut p = Vec3::ZERO;
        p[self.axis] = self.coord;
        p[a1] = u;
        p[a2] = v;
        p
    }
    pub(super) fn patch_at(&self, u: f32, v: f32) -> usize {
        let fu = ((u - self.rect.lo[0]) / (self.rect.hi[0] - self.rect.lo[0]) * self.nu as f32) as isize;
        let fv = ((v - self.rect.lo[1]) / (self.rect.hi[1] - self.rect.lo[1]) * self.nv as f32) as isize;
        let i = fu.clamp(0, self.nu as isize - 1) as usize;
        let j = fv.clamp(0, self.nv as isize - 1) as usize;
        self.first_patch + j * self.nu + i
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

/// What a ray hits first.
pub(super) enum Hit {
    Face { face: usize, p: Vec3 },
    Window,
    Sphere(usize),
    Nothing,
}

impl IndoorScene {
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
    pub(super) fn trace(&self, o: Vec3, d: Vec3) -> Hit {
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
    pub(super) fn visible(&self, p: Vec3, q: Vec3) -> bool {
        let d = q - p;
        let dist = d.length();
        if dist <= EPS {
            return true;
        }
        let inv = (d / dist).recip();
        !self.solids.iter().any(|s| matches!(s.aabb.entry(p, inv), Some((t, _)) if t < dist - EPS))
    }
}
