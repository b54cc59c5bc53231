//! The probe's two fixed geometries: the world-space **cube map** that holds the radiance, and
//! the **pinhole camera** whose working pixels are splatted into it.
//!
//! Both rest on one closed form. A rectangle `[x0, x1] × [y0, y1]` on the plane `z = 1` subtends
//! the solid angle `Ω = F(x1, y1) − F(x0, y1) − F(x1, y0) + F(x0, y0)` with
//! `F(x, y) = atan(x·y / √(1 + x² + y²))` ([`plane_rect_solid_angle`]). A camera pixel is such a
//! rectangle on the image plane, and a cube-map texel is one on its face (each face is the plane
//! at distance 1 along its axis), so the texel solid angles of a whole cube sum to 4π exactly.
//!
//! # Cube map
//! Six faces in the order +x, −x, +y, −y, +z, −z, each `n × n` texels; face `f` has a major axis
//! `a_f` and in-plane axes `u_f`, `v_f` ([`FACE_AXES`]), and texel `(i, j)` of face `f` covers
//! `u ∈ [−1 + 2i/n, −1 + 2(i+1)/n]`, `v` likewise in `j`, on the plane `a_f + u·u_f + v·v_f`.
//! Texel index = `(f·n + j)·n + i`. A direction goes to the face of its largest-magnitude
//! component ([`CubeMap::texel_of`]): one comparison chain and a division, no trigonometry.
//!
//! Each texel stores its unit centre direction, its solid angle and `∫_texel Y_i(ω) dω` (the
//! basis integrated over the texel by an 8×8 midpoint rule of sub-rectangles, each weighted by
//! its exact solid angle), so projecting the map onto SH is one multiply-add per basis function
//! and texel.
//!
//! # Camera
//! Pinhole, looking along +z (+x right, +y up, image row 0 = top: the SH contract's camera axes),
//! square pixels, principal point at the image centre, horizontal field of view `hfov`: the
//! image plane `z = 1` spans `x ∈ ±tan(hfov/2)` and `y ∈ ±tan(hfov/2)·h/w` — the same camera as
//! the classical estimator and the dataset renderer. [`CameraRays`] holds each pixel's unit
//! centre ray and exact solid angle.

use glam::{DVec3, Mat3, Vec3};

use crate::sh::eval_basis_f64;

/// Solid angle of the rectangle `[x0, x1] × [y0, y1]` on the plane `z = 1` (module docs).
pub fn plane_rect_solid_angle(x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
    let f = |x: f64, y: f64| (x * y / (1.0 + x * x + y * y).sqrt()).atan();
    f(x1, y1) - f(x0, y1) - f(x1, y0) + f(x0, y0)
}

/// The pinhole camera of the whole library (the classical estimator and the world probe): image
/// plane at z = 1 with x spanning ±tan(hfov/2), square pixels (which fix the vertical extent),
/// principal point at the centre, row 0 at the top (+y). Yields each pixel's unit centre ray and
/// exact solid angle ([`plane_rect_solid_angle`]), row-major from the top row.
pub fn pinhole_pixels(width: u32, height: u32, hfov_deg: f32) -> impl Iterator<Item = (DVec3, f64)> {
    let (w, h) = (width.max(1) as usize, height.max(1) as usize);
    let half_w = ((hfov_deg as f64).to_radians() * 0.5).tan();
    let px = 2.0 * half_w / w as f64;
    let half_h = px * h as f64 / 2.0;
    (0..h).flat_map(move |r| {
        let (y1, y0) = (half_h - r as f64 * px, half_h - (r + 1) as f64 * px);
        (0..w).map(move |c| {
            let (x0, x1) = (-half_w + c as f64 * px, -half_w + (c + 1) as f64 * px);
            let ray = DVec3::new(0.5 * (x0 + x1), 0.5 * (y0 + y1), 1.0).normalize();
            (ray, plane_rect_solid_angle(x0, x1, y0, y1))
        })
    })
}

/// `(major, u, v)` axes of the six faces, in face order +x, −x, +y, −y, +z, −z. Each triple is
/// right-handed up to the sign of the major axis; any fixed choice works, since directions and
/// texels are mapped both ways through the same table.
pub const FACE_AXES: [[[f32; 3]; 3]; 6] = [
    [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
    [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
    [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
    [[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
];

/// Sub-rectangles per texel side for the basis integrals (8×8: the midpoint rule's error on a
/// 5.6° texel is far below f32 precision of the sums).
const BASIS_SUBDIVISION: usize = 8;

/// The cube-map geometry (module docs).
#[derive(Clone, Debug)]
pub struct CubeMap {
    /// Texels per face side.
    pub n: usize,
    /// Unit centre direction of each texel.
    pub direction: Vec<Vec3>,
    /// Exact solid angle of each texel (steradians).
    pub solid_angle: Vec<f32>,
    /// `∫_texel Y_i dω` of each texel, contract order.
    pub basis_integral: Vec<[f32; 9]>,
    /// `Y_i` at each texel's centre direction (to evaluate SH radiance per texel), one plane
    /// per basis function (`basis_planes[i][t]`), so that loops over the texels vectorise.
    pub basis_planes: [Vec<f32>; 9],
}

impl CubeMap {
    /// A cube map with `n × n` texels per face (`n ≥ 1`).
    pub fn new(n: usize) -> Self {
        let n = n.max(1);
        assert!(
            6 * n * n < 1 << 22,
            "cube map of {n}² texels per face: texel_of needs fewer than 2^22 texels"
        );
        let count = 6 * n * n;
        let mut cube = CubeMap {
            n,
            direction: Vec::with_capacity(count),
            solid_angle: Vec::with_capacity(count),
            basis_integral: Vec::with_capacity(count),
            basis_planes: std::array::from_fn(|_| Vec::with_capacity(count)),
        };
        let step = 2.0 / n as f64;
        let sub = step / BASIS_SUBDIVISION as f64;
        for axes in FACE_AXES {
            let [a, u, v] = axes.map(|x| Vec3::from_array(x).as_dvec3());
            let on_face = |s: f64, t: f64| (a + u * s + v * t).normalize();
            for j in 0..n {
                for i in 0..n {
                    let (s0, t0) = (-1.0 + i as f64 * step, -1.0 + j as f64 * step);
                    let omega = plane_rect_solid_angle(s0, s0 + step, t0, t0 + step);
                    let mut integral = [0.0f64; 9];
                    for sj in 0..BASIS_SUBDIVISION {
                        for si in 0..BASIS_SUBDIVISION {
                            let (x0, y0) = (s0 + si as f64 * sub, t0 + sj as f64 * sub);
                            let w = plane_rect_solid_angle(x0, x0 + sub, y0, y0 + sub);
                            let y = eval_basis_f64(on_face(x0 + 0.5 * sub, y0 + 0.5 * sub));
                            for (acc, yi) in integral.iter_mut().zip(y) {
                                *acc += w * yi;
                            }
                        }
                    }
                    let centre = on_face(s0 + 0.5 * step, t0 + 0.5 * step);
                    cube.direction.push(centre.as_vec3());
                    cube.solid_angle.push(omega as f32);
                    cube.basis_integral.push(integral.map(|x| x as f32));
                    for (plane, y) in cube.basis_planes.iter_mut().zip(eval_basis_f64(centre)) {
                        plane.push(y as f32);
                    }
                }
            }
        }
        cube
    }

    /// Number of texels (`6 n²`).
    pub fn len(&self) -> usize {
        self.direction.len()
    }

    /// Always false: a cube map has at least 6 texels.
    pub fn is_empty(&self) -> bool {
        self.direction.is_empty()
    }

    /// The texel that direction `d` (any non-zero length) falls in.
    #[inline]
    pub fn texel_of(&self, d: Vec3) -> usize {
        texel_index(self.n, d.x, d.y, d.z) as usize
    }

    /// The texel of every camera ray turned by `camera_to_world`, written to `out` (one per
    /// ray): `texel_of(camera_to_world * ray)` for each, bit for bit, in one loop without
    /// branches over the rays' coordinate planes, which the compiler vectorises.
    pub fn texels_of_rays(&self, camera_to_world: Mat3, rays: &CameraRays, out: &mut Vec<u32>) {
        let [xs, ys, zs] = &rays.planes;
        out.resize(xs.len(), 0);
        let [cx, cy, cz] = [camera_to_world.x_axis, camera_to_world.y_axis, camera_to_world.z_axis];
        for (((t, &x), &y), &z) in out.iter_mut().zip(xs).zip(ys).zip(zs) {
            // `Mat3 * Vec3` as glam computes it: (x_axis·x + y_axis·y) + z_axis·z.
            let w = [
                cx.x * x + cy.x * y + cz.x * z,
                cx.y * x + cy.y * y + cz.y * z,
                cx.z * x + cy.z * y + cz.z * z,
            ];
            *t = texel_index(self.n, w[0], w[1], w[2]);
        }
    }
}

/// The texel of direction `(x, y, z)` on a cube of `n × n` faces (module docs): the face of the
/// largest-magnitude component (ties go to x, then y), then `(u/major + 1)·n/2` clamped to the
/// face (the edges `u = ±major` belong to the first / last texel). Selects only, and the index
/// arithmetic in floats (exact: integers below 2²²), so that loops over many directions
/// vectorise.
#[inline(always)]
fn texel_index(n: usize, x: f32, y: f32, z: f32) -> u32 {
    let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
    let on_x = (ax >= ay) & (ax >= az);
    let on_y = !on_x & (ay >= az);
    let on_z = !on_x & !on_y;
    let (pos_x, pos_y, pos_z) = (x >= 0.0, y >= 0.0, z >= 0.0);
    // The (u, v) components of the face table: u = ∓z on ±x, x on ±y and +z, −x on −z; v = ∓z
    // on ±y, y elsewhere. Sign flips are xors of the sign bit, which vectorise better than
    // selects between negated values.
    let u = if on_x { flip(z, pos_x) } else { flip(x, on_z & !pos_z) };
    let v = if on_y { flip(z, pos_y) } else { y };
    // Face index: 0/1 on ±x, 2/3 on ±y, 4/5 on ±z.
    let negative = if on_x {
        !pos_x
    } else if on_y {
        !pos_y
    } else {
        !pos_z
    };
    let face = pick(on_y, 2.0) + pick(on_z, 4.0) + pick(negative, 1.0);
    // The face's component is the largest one: the maximum, without selecting it.
    let major = max_of(max_of(ax, ay), az);
    let nf = n as f32;
    let inv = 0.5 * nf / max_of(major, f32::MIN_POSITIVE);
    let i = floor_small(clamp_small(u * inv + 0.5 * nf, nf - 1.0));
    let j = floor_small(clamp_small(v * inv + 0.5 * nf, nf - 1.0));
    small_int((face * nf + j) * nf + i)
}

/// The texel of direction `d` (any non-zero length) on a cube of `n × n` faces: [`CubeMap::texel_of`]
/// for any size, without building the cube's tables (`n·n·6 < 2²²`).
#[inline]
pub fn texel_of_dir(n: usize, d: Vec3) -> usize {
    texel_index(n, d.x, d.y, d.z) as usize
}

/// The face of direction `d` (any non-zero length, finite) and its position `(s, t)` on the face
/// plane along the face's `u` and `v` axes ([`FACE_AXES`]), each in `[−1, 1]`: the continuous
/// coordinates that [`CubeMap::texel_of`] floors (same face choice: the largest-magnitude
/// component, ties to x, then y). For interpolating between texels.
#[inline]
pub fn face_coords(d: Vec3) -> (usize, f32, f32) {
    let (ax, ay, az) = (d.x.abs(), d.y.abs(), d.z.abs());
    let (axis, major, positive) = if ax >= ay && ax >= az {
        (0, ax, d.x >= 0.0)
    } else if ay >= az {
        (1, ay, d.y >= 0.0)
    } else {
        (2, az, d.z >= 0.0)
    };
    let face = 2 * axis + usize::from(!positive);
    let [_, u, v] = FACE_AXES[face].map(Vec3::from_array);
    let inv = 1.0 / major.max(f32::MIN_POSITIVE);
    (face, (d.dot(u) * inv).clamp(-1.0, 1.0), (d.dot(v) * inv).clamp(-1.0, 1.0))
}

/// The larger of `a` and `b` (`b` when either is NaN): one comparison, which vectorises
/// without the NaN fix-ups of `f32::max`.
#[inline(always)]
fn max_of(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// `x` clamped to `[0, hi]`, NaN to 0 (as a saturating cast would take it), in comparisons
/// that vectorise.
#[inline(always)]
pub(super) fn clamp_small(x: f32, hi: f32) -> f32 {
    let x = max_of(x, 0.0);
    if x < hi {
        x
    } else {
        hi
    }
}

/// `-v` when `cond`, else `v` (a sign-bit xor).
#[inline(always)]
fn flip(v: f32, cond: bool) -> f32 {
    f32::from_bits(v.to_bits() ^ (u32::from(cond) << 31))
}

/// `value` when `cond`, else 0.
#[inline(always)]
fn pick(cond: bool, value: f32) -> f32 {
    if cond {
        value
    } else {
        0.0
    }
}

/// 2²³: from there on the spacing of f32 values is 1.
const SHIFT: f32 = 8_388_608.0;

/// `⌊x⌋` for `0 ≤ x < 2²²`, exactly, in operations that vectorise (a float-to-int cast would
/// stay scalar on x86-64): adding 2²³ rounds `x` to the nearest integer `r`; one less when
/// `r > x`.
#[inline(always)]
pub(super) fn floor_small(x: f32) -> f32 {
    let r = (x + SHIFT) - SHIFT;
    r - if r > x { 1.0 } else { 0.0 }
}

/// The integer value of `x`, an integer in `0..2²²` held as a float: after adding 2²³ it is
/// the low bits of the mantissa.
#[inline(always)]
pub(super) fn small_int(x: f32) -> u32 {
    (x + SHIFT).to_bits() - SHIFT.to_bits()
}

/// Per-pixel camera rays of one working-image geometry (module docs).
#[derive(Clone, Debug)]
pub struct CameraRays {
    pub width: u32,
    pub height: u32,
    pub hfov_deg: f32,
    /// Exact solid angle of each pixel, row-major from the top row.
    pub solid_angle: Vec<f32>,
    /// The unit camera-space centre ray of each pixel, row-major from the top row, as x, y and z
    /// planes (so that [`CubeMap::texels_of_rays`] vectorises; [`Self::ray`] reads one).
    planes: [Vec<f32>; 3],
}

impl CameraRays {
    /// Tabulates a `width × height` pinhole image with horizontal field of view `hfov_deg`
    /// (callers validate it: finite, in (1, 179)).
    pub fn new(width: u32, height: u32, hfov_deg: f32) -> Self {
        let (w, h) = (width.max(1) as usize, height.max(1) as usize);
        let mut solid_angle = Vec::with_capacity(w * h);
        let mut planes: [Vec<f32>; 3] = std::array::from_fn(|_| Vec::with_capacity(w * h));
        for (d, omega) in pinhole_pixels(width, height, hfov_deg) {
            for (plane, v) in planes.iter_mut().zip(d.as_vec3().to_array()) {
                plane.push(v);
            }
            solid_angle.push(omega as f32);
        }
        CameraRays { width: w as u32, height: h as u32, hfov_deg, solid_angle, planes }
    }

    /// Number of pixels.
    pub fn len(&self) -> usize {
        self.solid_angle.len()
    }

    /// True for an image without pixels (never: sizes are at least 1 × 1).
    pub fn is_empty(&self) -> bool {
        self.solid_angle.is_empty()
    }

    /// The unit camera-space centre ray of pixel `p` (row-major from the top row).
    pub fn ray(&self, p: usize) -> Vec3 {
        Vec3::new(self.planes[0][p], self.planes[1][p], self.planes[2][p])
    }

    /// True when this table is for `width × height` at `hfov_deg`.
    pub fn matches(&self, width: u32, height: u32, hfov_deg: f32) -> bool {
        self.width == width && self.height == height && self.hfov_deg == hfov_deg
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn texel_solid_angles_sum_to_the_sphere() {
        for n in [1, 4, 16] {
            let cube = CubeMap::new(n);
            let total: f64 = cube.solid_angle.iter().map(|&w| w as f64).sum();
            assert!((total - 4.0 * PI).abs() < 1e-5, "n = {n}: {total}");
            // ∫Y_0 = √(4π) and ∫Y_i = 0 otherwise, over the whole sphere.
            for i in 0..9 {
                let s: f64 = cube.basis_integral.iter().map(|b| b[i] as f64).sum();
                let want = if i == 0 { (4.0 * PI).sqrt() } else { 0.0 };
                assert!((s - want).abs() < 1e-4, "n = {n}, basis {i}: {s}");
            }
        }
    }

    #[test]
    fn basis_integrals_are_orthonormal_on_the_map() {
        // Σ_texels Y_i(centre) ∫Y_k ≈ δ_ik: projecting the basis functions reproduces them.
        let cube = CubeMap::new(16);
        for i in 0..9 {
            for k in 0..9 {
                let s: f64 = (0..cube.len())
                    .map(|t| cube.basis_planes[i][t] as f64 * cube.basis_integral[t][k] as f64)
                    .sum();
                let want = if i == k { 1.0 } else { 0.0 };
                assert!((s - want).abs() < 5e-3, "({i}, {k}): {s}");
            }
        }
    }

    #[test]
    fn directions_round_trip_to_their_texels() {
        let cube = CubeMap::new(16);
        for (t, d) in cube.direction.iter().enumerate() {
            assert_eq!(cube.texel_of(*d), t);
            assert_eq!(cube.texel_of(*d * 7.5), t, "length must not matter");
        }
        // Axis directions and face edges stay in range.
        for d in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::ONE, -Vec3::ONE] {
            assert!(cube.texel_of(d) < cube.len());
        }
    }

    /// The branchy `texel_of` the probe shipped with first: the branch-free one must match it.
    fn texel_of_reference(n: usize, d: Vec3) -> usize {
        let (ax, ay, az) = (d.x.abs(), d.y.abs(), d.z.abs());
        let (face, major, u, v) = if ax >= ay && ax >= az {
            if d.x >= 0.0 {
                (0, ax, -d.z, d.y)
            } else {
                (1, ax, d.z, d.y)
            }
        } else if ay >= az {
            if d.y >= 0.0 {
                (2, ay, d.x, -d.z)
            } else {
                (3, ay, d.x, d.z)
            }
        } else if d.z >= 0.0 {
            (4, az, d.x, d.y)
        } else {
            (5, az, -d.x, d.y)
        };
        let inv = 0.5 * n as f32 / major.max(f32::MIN_POSITIVE);
        let i = ((u * inv + 0.5 * n as f32) as usize).min(n - 1);
        let j = ((v * inv + 0.5 * n as f32) as usize).min(n - 1);
        (face * n + j) * n + i
    }

    #[test]
    fn texels_match_the_reference_and_the_batch_matches_one_by_one() {
        let mut s = 7u32;
        let mut r = move || {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (s >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
        };
        for n in [1, 4, 16] {
            let cube = CubeMap::new(n);
            // Random directions, face edges and corners (ties between components), signed zeros.
            let mut dirs: Vec<Vec3> = (0..20_000).map(|_| Vec3::new(r(), r(), r())).collect();
            for a in [-1.0f32, -0.5, -0.0, 0.0, 0.5, 1.0] {
                for b in [-1.0f32, -0.0, 0.0, 1.0] {
                    dirs.extend([Vec3::new(1.0, a, b), Vec3::new(a, -1.0, b), Vec3::new(a, b, 1.0)]);
                    dirs.extend([Vec3::new(-1.0, a, b), Vec3::new(a, 1.0, b), Vec3::new(a, b, -1.0)]);
                }
            }
            for d in dirs {
                assert_eq!(cube.texel_of(d), texel_of_reference(n, d), "n = {n}, {d:?}");
            }
            let rays = CameraRays::new(64, 48, 75.0);
            let mut out = Vec::new();
            for k in 0..50 {
                let q = glam::Quat::from_euler(glam::EulerRot::YXZ, 0.37 * k as f32, 0.9 * r(), 0.2 * r());
                let m = Mat3::from_quat(q);
                cube.texels_of_rays(m, &rays, &mut out);
                assert_eq!(out.len(), rays.len());
                for (p, t) in out.iter().enumerate() {
                    assert_eq!(*t as usize, cube.texel_of(m * rays.ray(p)), "n = {n}, rotation {k}");
                }
            }
        }
    }

    #[test]
    fn face_coords_are_what_texel_of_floors() {
        let mut rng = crate::sh::test_support::Rng(11);
        for n in [1usize, 4, 16, 32] {
            for _ in 0..20_000 {
                let d = rng.dir() * (0.5 + rng.next());
                let (face, u, v) = face_coords(d);
                let cell = |x: f32| (((x + 1.0) * 0.5 * n as f32) as usize).min(n - 1);
                assert_eq!(texel_of_dir(n, d), (face * n + cell(v)) * n + cell(u), "n = {n}, {d:?}");
                // The face plane point a + u·u_axis + v·v_axis points along d.
                let [a, ua, va] = FACE_AXES[face].map(Vec3::from_array);
                assert!((a + u * ua + v * va).normalize().dot(d.normalize()) > 1.0 - 1e-5);
            }
        }
    }

    #[test]
    fn camera_rays_cover_the_frustum() {
        // Solid angle of the frustum: 4 atan(ab / √(1 + a² + b²)), a = tan(hfov/2), b = a·h/w.
        let rays = CameraRays::new(64, 48, 75.0);
        let a = (37.5f64).to_radians().tan();
        let b = a * 48.0 / 64.0;
        let want = 4.0 * (a * b / (1.0 + a * a + b * b).sqrt()).atan();
        let got: f64 = rays.solid_angle.iter().map(|&w| w as f64).sum();
        assert!((got - want).abs() < 1e-5, "{got} vs {want}");
        // Row 0 is the top (+y), column 0 the left (−x); the centre looks along +z.
        assert!(rays.ray(0).y > 0.0 && rays.ray(0).x < 0.0);
        let centre = rays.ray(24 * 64 + 32);
        assert!(centre.z > 0.999);
        assert!(rays.matches(64, 48, 75.0) && !rays.matches(64, 48, 60.0));
    }
}
