//! Spherical-harmonics maths and **the SH contract** that every part of envlight follows
//! (the C header, the C# package, the Python training code and the README cite this module).
//!
//! # The contract
//!
//! * **Layout.** `out27[c*9 + i]`: channel `c` ∈ {R, G, B}; basis `i` in the order
//!   `1, y, z, x, xy, yz, 3z²−1, xz, x²−y²` with the constants of [`BASIS_K`]
//!   (0.282095, 0.488603 ×3, 1.092548, 1.092548, 0.315392, 1.092548, 0.546274) and **no**
//!   Condon–Shortley sign. This is also Unity's `SphericalHarmonicsL2` coefficient order.
//! * **Axes** are Unity's, in camera space: +x right, +y up, +z forward (where the camera looks).
//! * **Meaning.** The coefficients are the projection `c_i = ∫ L(ω) Y_i(ω) dω` of linear
//!   **radiance**, in units where 1.0 is the radiance that the frame shows as full white after
//!   sRGB decoding. The units are relative to the exposure, not absolute.
//! * **Irradiance** `E(n) = Σ Â_l c_i Y_i(n)` with `Â = π, 2π/3, π/4` ([`IRRADIANCE_BAND_FACTORS`],
//!   the clamped-cosine convolution of Ramamoorthi & Hanrahan 2001).
//! * **Unity.** `SphericalHarmonicsL2[c, i] = c_i × UNITY_SCALE[i]` (the basis constant times
//!   `Â_l / π`), after rotating to world space. See [`to_unity`].
//! * **Equirectangular panoramas:** the centre column faces +z, longitude grows toward +x, the
//!   top row is +y. See [`equirect_direction`].
//! * **Rotation** by a quaternion `q` means `result(ω) = f(q⁻¹ ω)`: the lighting is carried
//!   along by `q`. A camera-to-world rotation therefore takes camera-space SH to world space.
//!
//! References: R. Ramamoorthi, P. Hanrahan, "An Efficient Representation for Irradiance
//! Environment Maps" (2001); P.-P. Sloan, "Stupid Spherical Harmonics (SH) Tricks" (2008) and
//! "Deringing Spherical Harmonics" (2017); Filament `libs/ibl/src/CubemapSH.cpp`.

// Index loops mirror the maths (c = channel, i = basis) and read better than iterator chains here.
#![allow(clippy::needless_range_loop)]

use glam::{DMat3, DQuat, DVec3, Quat, Vec3};
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Coefficients per colour channel (bands 0, 1 and 2).
pub const SH_COEFFS: usize = 9;
/// Coefficients for all three channels.
pub const SH27: usize = 27;

/// Band index `l` of each basis function.
pub const BAND_OF: [usize; 9] = [0, 1, 1, 1, 2, 2, 2, 2, 2];

/// `K_0 = sqrt(1/(4π))`.
const K0: f64 = 0.282_094_791_773_878_1;
/// `K_1 = sqrt(3/(4π))`, for y, z, x.
const K1: f64 = 0.488_602_511_902_919_9;
/// `K_2 = sqrt(15/(4π))`, for xy, yz, xz.
const K2: f64 = 1.092_548_430_592_079_2;
/// `K_20 = sqrt(5/(16π))`, for 3z²−1.
const K20: f64 = 0.315_391_565_252_52;
/// `K_22 = sqrt(15/(16π))`, for x²−y².
const K22: f64 = 0.546_274_215_296_039_6;

/// The normalisation constant of each basis function, in contract order.
pub const BASIS_K: [f64; 9] = [K0, K1, K1, K1, K2, K2, K20, K2, K22];

/// `Â_l`: the clamped-cosine kernel's SH coefficients divided by `sqrt(4π/(2l+1))`, i.e. the
/// factors that turn radiance SH into irradiance SH: π, 2π/3, π/4 (Ramamoorthi & Hanrahan, Eq. 8).
pub const IRRADIANCE_BAND_FACTORS: [f32; 3] =
    [std::f32::consts::PI, 2.0 * std::f32::consts::PI / 3.0, std::f32::consts::PI / 4.0];

/// Unity's `SphericalHarmonicsL2` stores `c_i · K_i · Â_l / π`, so that its shader evaluation
/// (`ShadeSH9`) is a plain polynomial giving irradiance / π:
/// `K0`, `K1·2/3` (×3), `K2/4`, `K2/4`, `K20/4`, `K2/4`, `K22/4`
/// = 0.282095, 0.325735, 0.325735, 0.325735, 0.273137, 0.273137, 0.078848, 0.273137, 0.136569.
pub const UNITY_SCALE: [f32; 9] = [
    K0 as f32,
    (K1 * 2.0 / 3.0) as f32,
    (K1 * 2.0 / 3.0) as f32,
    (K1 * 2.0 / 3.0) as f32,
    (K2 / 4.0) as f32,
    (K2 / 4.0) as f32,
    (K20 / 4.0) as f32,
    (K2 / 4.0) as f32,
    (K22 / 4.0) as f32,
];

/// Second-order SH for three colour channels, `rgb[c][i]` in contract order.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ShCoefficients {
    pub rgb: [[f32; 9]; 3],
}

impl ShCoefficients {
    pub fn zero() -> Self {
        Self::default()
    }

    /// From the packed contract layout `p[c*9 + i]`.
    pub fn from_packed(p: &[f32; 27]) -> Self {
        let mut rgb = [[0.0; 9]; 3];
        for (c, ch) in rgb.iter_mut().enumerate() {
            ch.copy_from_slice(&p[c * 9..c * 9 + 9]);
        }
        Self { rgb }
    }

    /// To the packed contract layout `p[c*9 + i]`.
    pub fn to_packed(&self) -> [f32; 27] {
        let mut p = [0.0; 27];
        for c in 0..3 {
            p[c * 9..c * 9 + 9].copy_from_slice(&self.rgb[c]);
        }
        p
    }

    pub fn is_finite(&self) -> bool {
        self.rgb.iter().flatten().all(|v| v.is_finite())
    }

    pub fn scale(&self, k: f32) -> Self {
        self.map(|_, _, v| v * k)
    }

    /// Scales each colour channel by its own factor (a white-balance change).
    pub fn scale_rgb(&self, k: [f32; 3]) -> Self {
        self.map(|c, _, v| v * k[c])
    }

    pub fn add(&self, o: &Self) -> Self {
        self.map(|c, i, v| v + o.rgb[c][i])
    }

    pub fn sub(&self, o: &Self) -> Self {
        self.map(|c, i, v| v - o.rgb[c][i])
    }

    /// `self + (o − self)·t`.
    pub fn lerp(&self, o: &Self, t: f32) -> Self {
        self.map(|c, i, v| v + (o.rgb[c][i] - v) * t)
    }

    /// The DC (band-0) radiance coefficient of each channel.
    pub fn dc(&self) -> [f32; 3] {
        [self.rgb[0][0], self.rgb[1][0], self.rgb[2][0]]
    }

    fn map(&self, f: impl Fn(usize, usize, f32) -> f32) -> Self {
        let mut out = *self;
        for c in 0..3 {
            for i in 0..9 {
                out.rgb[c][i] = f(c, i, self.rgb[c][i]);
            }
        }
        out
    }
}

// ---------------------------------------------------------------------------------------------
// Basis

/// The nine basis functions at unit direction `d`, in contract order (f64).
pub fn eval_basis_f64(d: DVec3) -> [f64; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        K0,
        K1 * y,
        K1 * z,
        K1 * x,
        K2 * x * y,
        K2 * y * z,
        K20 * (3.0 * z * z - 1.0),
        K2 * x * z,
        K22 * (x * x - y * y),
    ]
}

/// The nine basis functions at unit direction `d`, in contract order.
pub fn eval_basis(d: Vec3) -> [f32; 9] {
    eval_basis_f64(d.as_dvec3()).map(|v| v as f32)
}

/// The SH of a directional (delta) light of integrated intensity `color` arriving from
/// `direction` (toward the light): `c_i = color · Y_i(direction)`.
pub fn sh_of_directional(direction: Vec3, color: Vec3) -> ShCoefficients {
    let y = eval_basis(direction.normalize());
    let col = color.to_array();
    let mut out = ShCoefficients::zero();
    for c in 0..3 {
        for i in 0..9 {
            out.rgb[c][i] = col[c] * y[i];
        }
    }
    out
}

/// Radiance `L(d) = Σ c_i Y_i(d)`.
pub fn radiance(sh: &ShCoefficients, d: Vec3) -> Vec3 {
    eval_weighted(sh, d, [1.0; 3])
}

/// Irradiance `E(n) = Σ Â_l c_i Y_i(n)` at unit normal `n`.
pub fn irradiance(sh: &ShCoefficients, n: Vec3) -> Vec3 {
    eval_weighted(sh, n, IRRADIANCE_BAND_FACTORS)
}

fn eval_weighted(sh: &ShCoefficients, d: Vec3, band: [f32; 3]) -> Vec3 {
    let y = eval_basis_f64(d.as_dvec3());
    let mut out = [0.0f64; 3];
    for (c, o) in out.iter_mut().enumerate() {
        for i in 0..9 {
            *o += band[BAND_OF[i]] as f64 * sh.rgb[c][i] as f64 * y[i];
        }
    }
    Vec3::new(out[0] as f32, out[1] as f32, out[2] as f32)
}

// ---------------------------------------------------------------------------------------------
// Equirectangular panoramas

/// Direction of the equirectangular coordinate `(u, v)` ∈ [0,1)²: `u = 0.5` faces +z, `u`
/// grows toward +x (longitude φ = 2π(u − ½), φ = +π/2 is +x), `v = 0` is the top (+y).
pub fn equirect_direction(u: f64, v: f64) -> DVec3 {
    let phi = (u - 0.5) * 2.0 * PI;
    let theta = (0.5 - v) * PI; // elevation
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    DVec3::new(ct * sp, st, ct * cp)
}

/// Inverse of [`equirect_direction`]: `u` in [0, 1), `v` in [0, 1].
pub fn direction_to_equirect(d: DVec3) -> (f64, f64) {
    let d = d.normalize();
    let phi = d.x.atan2(d.z);
    let theta = d.y.clamp(-1.0, 1.0).asin();
    let mut u = phi / (2.0 * PI) + 0.5;
    if u >= 1.0 {
        u -= 1.0;
    }
    if u < 0.0 {
        u += 1.0;
    }
    (u, 0.5 - theta / PI)
}

/// Exact solid angle of one pixel in row `row` of a `width × height` equirect image:
/// the band between elevations θ_top and θ_bottom covers 2π(sin θ_top − sin θ_bottom).
pub fn equirect_pixel_solid_angle(row: usize, width: usize, height: usize) -> f64 {
    let top = (0.5 - row as f64 / height as f64) * PI;
    let bottom = (0.5 - (row + 1) as f64 / height as f64) * PI;
    2.0 * PI * (top.sin() - bottom.sin()) / width as f64
}

/// Projects an equirectangular radiance image (interleaved linear RGB, row 0 at the top) onto
/// SH, treating each pixel as constant radiance over its exact footprint: the basis functions
/// are integrated in closed form over every pixel (see [`PixelBasisIntegrals`]), so a
/// piecewise-constant panorama is projected without quadrature error. Accumulation is f64: a
/// 1e6 sun next to a 1e-6 floor loses the floor entirely in f32 sums over 500k pixels (see
/// docs/robustness.md and [`project_equirect_f32`]).
///
/// Panics if `rgb.len() != width * height * 3`; callers validate sizes (see `panorama`).
pub fn project_equirect(rgb: &[f32], width: usize, height: usize) -> ShCoefficients {
    assert_eq!(rgb.len(), width * height * 3, "equirect buffer size");
    let grid = PixelBasisIntegrals::new(width, height);
    let mut acc = [[0.0f64; 9]; 3];
    for row in 0..height {
        let mut row_acc = [[0.0f64; 9]; 3];
        for col in 0..width {
            let y = grid.weights(row, col);
            let px = &rgb[(row * width + col) * 3..][..3];
            for c in 0..3 {
                let l = px[c] as f64;
                for i in 0..9 {
                    row_acc[c][i] += l * y[i];
                }
            }
        }
        for c in 0..3 {
            for i in 0..9 {
                acc[c][i] += row_acc[c][i];
            }
        }
    }
    let mut out = ShCoefficients::zero();
    for c in 0..3 {
        for i in 0..9 {
            out.rgb[c][i] = acc[c][i] as f32;
        }
    }
    out
}

/// [`project_equirect`] restricted to the listed pixels (indices `row * width + col`): the
/// projection of the image masked to those pixels (zero elsewhere), with the same closed-form
/// pixel integrals and f64 accumulation. By linearity, the projections of a partition of the
/// pixels sum to the projection of the whole image. Used for the dataset's light-source edits.
///
/// Panics if the buffer size is wrong or an index is out of range.
pub fn project_equirect_pixels(rgb: &[f32], width: usize, height: usize, pixels: &[u32]) -> ShCoefficients {
    assert_eq!(rgb.len(), width * height * 3, "equirect buffer size");
    let grid = PixelBasisIntegrals::new(width, height);
    let mut acc = [[0.0f64; 9]; 3];
    for &p in pixels {
        let p = p as usize;
        let y = grid.weights(p / width, p % width);
        let px = &rgb[p * 3..][..3];
        for c in 0..3 {
            let l = px[c] as f64;
            for i in 0..9 {
                acc[c][i] += l * y[i];
            }
        }
    }
    let mut out = ShCoefficients::zero();
    for c in 0..3 {
        for i in 0..9 {
            out.rgb[c][i] = acc[c][i] as f32;
        }
    }
    out
}

/// The same projection accumulated in f32 throughout. Only for the stability report, which
/// shows why [`project_equirect`] accumulates in f64.
pub fn project_equirect_f32(rgb: &[f32], width: usize, height: usize) -> ShCoefficients {
    assert_eq!(rgb.len(), width * height * 3, "equirect buffer size");
    let grid = PixelBasisIntegrals::new(width, height);
    let mut out = ShCoefficients::zero();
    for row in 0..height {
        for col in 0..width {
            let y = grid.weights(row, col).map(|v| v as f32);
            let px = &rgb[(row * width + col) * 3..][..3];
            for c in 0..3 {
                for i in 0..9 {
                    out.rgb[c][i] += px[c] * y[i];
                }
            }
        }
    }
    out
}

/// Closed-form integrals `∫_pixel Y_i(ω) dω` over the pixels of an equirect grid.
///
/// With elevation θ and longitude φ, `x = cosθ sinφ`, `y = sinθ`, `z = cosθ cosφ` and
/// `dω = cosθ dθ dφ`, every basis monomial separates into a θ-integral per row and a
/// φ-integral per column:
/// `1 → T₀P₀`, `y → T_sP₀`, `z → T_cP_c`, `x → T_cP_s`, `xy → T_scP_s`, `yz → T_scP_c`,
/// `z² → T_ccP_cc`, `xz → T_ccP_sc`, `x² − y² → T_ccP_ss − T_ssP₀`,
/// where `T₀ = ∫cosθ`, `T_s = ∫sinθcosθ`, `T_c = ∫cos²θ`, `T_sc = ∫sinθcos²θ`,
/// `T_cc = ∫cos³θ`, `T_ss = ∫sin²θcosθ` and `P₀ = Δφ`, `P_s = ∫sinφ`, `P_c = ∫cosφ`,
/// `P_ss = ∫sin²φ`, `P_cc = ∫cos²φ`, `P_sc = ∫sinφcosφ`.
pub struct PixelBasisIntegrals {
    rows: Vec<[f64; 6]>,
    cols: Vec<[f64; 6]>,
}

impl PixelBasisIntegrals {
    pub fn new(width: usize, height: usize) -> Self {
        let theta = |r: usize| (0.5 - r as f64 / height as f64) * PI;
        let rows = (0..height)
            .map(|r| {
                // Antiderivatives in θ, evaluated from the bottom edge (θ_b) to the top (θ_t).
                let f = |t: f64| {
                    let (s, c) = t.sin_cos();
                    [
                        s,
                        s * s / 2.0,
                        t / 2.0 + (2.0 * t).sin() / 4.0,
                        -c * c * c / 3.0,
                        s - s * s * s / 3.0,
                        s * s * s / 3.0,
                    ]
                };
                let (top, bottom) = (f(theta(r)), f(theta(r + 1)));
                std::array::from_fn(|k| top[k] - bottom[k])
            })
            .collect();
        let phi = |c: usize| (c as f64 / width as f64 - 0.5) * 2.0 * PI;
        let cols = (0..width)
            .map(|c| {
                let g = |p: f64| {
                    let (s, co) = p.sin_cos();
                    [p, -co, s, p / 2.0 - (2.0 * p).sin() / 4.0, p / 2.0 + (2.0 * p).sin() / 4.0, s * s / 2.0]
                };
                let (a, b) = (g(phi(c)), g(phi(c + 1)));
                std::array::from_fn(|k| b[k] - a[k])
            })
            .collect();
        Self { rows, cols }
    }

    /// `∫ Y_i dω` over pixel (`row`, `col`), in contract order.
    #[inline]
    pub fn weights(&self, row: usize, col: usize) -> [f64; 9] {
        let [t0, ts, tc, tsc, tcc, tss] = self.rows[row];
        let [p0, ps, pc, pss, pcc, psc] = self.cols[col];
        [
            K0 * t0 * p0,
            K1 * ts * p0,
            K1 * tc * pc,
            K1 * tc * ps,
            K2 * tsc * ps,
            K2 * tsc * pc,
            K20 * (3.0 * tcc * pcc - t0 * p0),
            K2 * tcc * psc,
            K22 * (tcc * pss - tss * p0),
        ]
    }
}

// ---------------------------------------------------------------------------------------------
// Rotation

/// Band-1 and band-2 rotation matrices for `q` (normalised here), acting on coefficient
/// vectors in contract order (y, z, x) and (xy, yz, 3z²−1, xz, x²−y²) so that the rotated
/// function is `f(q⁻¹ ω)`. Both are orthogonal up to f64 rounding.
pub fn rotation_matrices(q: Quat) -> ([[f64; 3]; 3], [[f64; 5]; 5]) {
    let q = q.as_dquat().normalize();
    let r = DMat3::from_quat(q);
    // Band 1 is linear in (x, y, z): f(ω) = K1 c·ω, so f(R⁻¹ω) = K1 (R c)·ω.
    // In (y, z, x) order, M1[a][b] = R[perm[a]][perm[b]].
    let perm = [1usize, 2, 0];
    let mut m1 = [[0.0; 3]; 3];
    for (a, row) in m1.iter_mut().enumerate() {
        for (b, v) in row.iter_mut().enumerate() {
            *v = r.col(perm[b])[perm[a]];
        }
    }
    (m1, band2_rotation(q))
}

/// Five directions on which the band-2 basis is linearly independent (Filament's choice).
/// Band 2 is closed under rotation, so matching the rotated function at 5 points is exact:
/// `A c' = B c` with `A[k][m] = Y_m(n_k)` and `B[k][m] = Y_m(q⁻¹ n_k)`.
fn band2_directions() -> [DVec3; 5] {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    [
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 1.0),
        DVec3::new(s, s, 0.0),
        DVec3::new(s, 0.0, s),
        DVec3::new(0.0, s, s),
    ]
}

fn band2_of(d: DVec3) -> [f64; 5] {
    let y = eval_basis_f64(d);
    [y[4], y[5], y[6], y[7], y[8]]
}

fn band2_inverse_a() -> &'static [[f64; 5]; 5] {
    static INV: OnceLock<[[f64; 5]; 5]> = OnceLock::new();
    INV.get_or_init(|| {
        let dirs = band2_directions();
        let mut a = [[0.0; 5]; 5];
        for (k, d) in dirs.iter().enumerate() {
            a[k] = band2_of(*d);
        }
        invert5(a).expect("band-2 sample directions are independent")
    })
}

fn band2_rotation(q: DQuat) -> [[f64; 5]; 5] {
    let inv_a = band2_inverse_a();
    let qi = q.inverse();
    let mut b = [[0.0; 5]; 5];
    for (k, d) in band2_directions().iter().enumerate() {
        b[k] = band2_of(qi * *d);
    }
    let mut m = [[0.0; 5]; 5];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..5).map(|k| inv_a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// Gauss–Jordan inverse with partial pivoting.
fn invert5(mut a: [[f64; 5]; 5]) -> Option<[[f64; 5]; 5]> {
    let mut inv = [[0.0; 5]; 5];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for col in 0..5 {
        let piv = (col..5).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if a[piv][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, piv);
        inv.swap(col, piv);
        let p = a[col][col];
        for j in 0..5 {
            a[col][j] /= p;
            inv[col][j] /= p;
        }
        for r in 0..5 {
            if r != col {
                let f = a[r][col];
                for j in 0..5 {
                    a[r][j] -= f * a[col][j];
                    inv[r][j] -= f * inv[col][j];
                }
            }
        }
    }
    Some(inv)
}

/// Rotates bands 0–2 by `q` (normalised here): `result(ω) = f(q⁻¹ ω)`. Exact and orthogonal;
/// the DC term is unchanged and each band's norm is preserved.
pub fn rotate(sh: &ShCoefficients, q: Quat) -> ShCoefficients {
    let (m1, m2) = rotation_matrices(q);
    let mut out = *sh;
    for c in 0..3 {
        let src = sh.rgb[c].map(|v| v as f64);
        for a in 0..3 {
            out.rgb[c][1 + a] = (0..3).map(|b| m1[a][b] * src[1 + b]).sum::<f64>() as f32;
        }
        for a in 0..5 {
            out.rgb[c][4 + a] = (0..5).map(|b| m2[a][b] * src[4 + b]).sum::<f64>() as f32;
        }
    }
    out
}

/// The SH of the environment mirrored left–right (x → −x): the basis functions odd in x
/// (x, xy, xz; indices 3, 4, 7) change sign.
pub fn mirror_x(sh: &ShCoefficients) -> ShCoefficients {
    let mut out = *sh;
    for ch in out.rgb.iter_mut() {
        for i in [3, 4, 7] {
            ch[i] = -ch[i];
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Minimum of an L2 function on the sphere, windowing and deringing

/// A band ≤ 2 function on the unit sphere written as `nᵀQn + b·n + a`. Using x²+y²+z² = 1,
/// `3z²−1 = 2z² − x² − y²`, so band 2 is a traceless quadratic form, band 1 linear, band 0 constant.
struct SphereQuadratic {
    q: [[f64; 3]; 3],
    b: [f64; 3],
    a: f64,
}

impl SphereQuadratic {
    /// For `f(n) = Σ w_l s_i Y_i(n)` (band weights `w`).
    fn new(s: &[f32; 9], w: [f32; 3]) -> Self {
        let c: [f64; 9] = std::array::from_fn(|i| s[i] as f64 * w[BAND_OF[i]] as f64);
        let (c4, c5, c6, c7, c8) = (K2 * c[4], K2 * c[5], K20 * c[6], K2 * c[7], K22 * c[8]);
        Self {
            q: [
                [-c6 + c8, c4 / 2.0, c7 / 2.0],
                [c4 / 2.0, -c6 - c8, c5 / 2.0],
                [c7 / 2.0, c5 / 2.0, 2.0 * c6],
            ],
            b: [K1 * c[3], K1 * c[1], K1 * c[2]],
            a: K0 * c[0],
        }
    }

    fn eval(&self, n: [f64; 3]) -> f64 {
        let mut v = self.a;
        for i in 0..3 {
            v += self.b[i] * n[i];
            for j in 0..3 {
                v += self.q[i][j] * n[i] * n[j];
            }
        }
        v
    }

    /// Global minimum on the unit sphere: the trust-region subproblem. In the eigenbasis of Q
    /// (eigenvalues μ₀ ≤ μ₁ ≤ μ₂), the minimiser is n = −b'/(2(μ − λ)) with λ ≤ μ₀ and |n| = 1,
    /// found by bisection on the monotone secular function; the "hard case" (b' orthogonal to
    /// the lowest eigenvector) is handled explicitly. A few fixed candidates guard rounding.
    fn min(&self) -> f64 {
        let (mu, v) = jacobi_eigen3(self.q);
        let bp: [f64; 3] = std::array::from_fn(|k| (0..3).map(|i| v[i][k] * self.b[i]).sum());
        let to_world =
            |np: [f64; 3]| -> [f64; 3] { std::array::from_fn(|i| (0..3).map(|k| v[i][k] * np[k]).sum()) };
        let norm2 = |lam: f64| -> f64 {
            (0..3)
                .map(|k| {
                    let d = 2.0 * (mu[k] - lam);
                    if d == 0.0 {
                        if bp[k] == 0.0 {
                            0.0
                        } else {
                            f64::INFINITY
                        }
                    } else {
                        (bp[k] / d).powi(2)
                    }
                })
                .sum()
        };
        let mut best = f64::INFINITY;
        let scale = mu.iter().map(|m| m.abs()).fold(0.0, f64::max)
            + bp.iter().map(|b| b.abs()).fold(0.0, f64::max)
            + 1e-300;
        // Secular equation on λ < μ₀: |n(λ)|² decreases from +∞ (or its hard-case limit) to 0.
        let mut hi = mu[0];
        let mut lo = mu[0] - scale - 1.0;
        while norm2(lo) > 1.0 {
            lo -= (mu[0] - lo) * 2.0;
        }
        if norm2(hi - 1e-15 * scale) >= 1.0 || bp[0].abs() > 1e-14 * scale {
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if norm2(mid) > 1.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let lam = 0.5 * (lo + hi);
            let np: [f64; 3] = std::array::from_fn(|k| {
                let d = 2.0 * (mu[k] - lam);
                if d == 0.0 {
                    0.0
                } else {
                    -bp[k] / d
                }
            });
            let len = (np[0] * np[0] + np[1] * np[1] + np[2] * np[2]).sqrt();
            if len > 0.0 {
                best = best.min(self.eval(to_world(np.map(|x| x / len))));
            }
        }
        // Hard case: λ = μ₀, n = (±t, −b'₁/(2(μ₁−μ₀)), −b'₂/(2(μ₂−μ₀))).
        let rest: [f64; 2] = std::array::from_fn(|j| {
            let k = j + 1;
            let d = 2.0 * (mu[k] - mu[0]);
            if d.abs() < 1e-300 {
                0.0
            } else {
                -bp[k] / d
            }
        });
        let r2 = rest[0] * rest[0] + rest[1] * rest[1];
        if r2 <= 1.0 {
            let t = (1.0 - r2).sqrt();
            for s in [t, -t] {
                best = best.min(self.eval(to_world([s, rest[0], rest[1]])));
            }
        }
        for k in 0..3 {
            for s in [1.0, -1.0] {
                let np: [f64; 3] = std::array::from_fn(|j| if j == k { s } else { 0.0 });
                best = best.min(self.eval(to_world(np)));
            }
        }
        best
    }
}

/// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi rotations. Returns the
/// eigenvalues in ascending order and the eigenvectors as columns of `v`.
fn jacobi_eigen3(mut a: [[f64; 3]; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..50 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let diag = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= 1e-300 || off <= 1e-17 * diag {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in v.iter_mut() {
                let (vkp, vkq) = (row[p], row[q]);
                row[p] = c * vkp - s * vkq;
                row[q] = s * vkp + c * vkq;
            }
        }
    }
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]));
    let mu = idx.map(|i| a[i][i]);
    let mut vs = [[0.0; 3]; 3];
    for (new, &old) in idx.iter().enumerate() {
        for (r, row) in vs.iter_mut().enumerate() {
            row[new] = v[r][old];
        }
    }
    (mu, vs)
}

/// The exact minimum over the unit sphere of each channel's irradiance `E(n)`.
pub fn min_irradiance(sh: &ShCoefficients) -> [f32; 3] {
    std::array::from_fn(|c| SphereQuadratic::new(&sh.rgb[c], IRRADIANCE_BAND_FACTORS).min() as f32)
}

/// The exact minimum over the unit sphere of each channel's radiance `L(ω)`.
pub fn min_radiance(sh: &ShCoefficients) -> [f32; 3] {
    std::array::from_fn(|c| SphereQuadratic::new(&sh.rgb[c], [1.0; 3]).min() as f32)
}

/// Filament's windowing function for band `l` and cutoff `w` (in band units): a sinc lobe
/// raised to the 4th power, equivalent to applying a sinc low-pass four times. `h_0 = 1`,
/// `h_l = 0` for `l ≥ w`, and `h_l → 1` as `w → ∞`.
pub fn window_factor(l: usize, cutoff: f32) -> f32 {
    if l == 0 {
        return 1.0;
    }
    if cutoff.is_nan() || l as f32 >= cutoff {
        return 0.0;
    }
    if cutoff.is_infinite() {
        return 1.0;
    }
    let x = std::f32::consts::PI * l as f32 / cutoff;
    (x.sin() / x).powi(4)
}

/// Applies [`window_factor`] to every band.
pub fn window(sh: &ShCoefficients, cutoff: f32) -> ShCoefficients {
    let h = [0, 1, 2].map(|l| window_factor(l, cutoff));
    let mut out = *sh;
    for ch in out.rgb.iter_mut() {
        for (i, v) in ch.iter_mut().enumerate() {
            *v *= h[BAND_OF[i]];
        }
    }
    out
}

/// Deringing (Sloan 2017, Filament's `windowSH`): the largest cutoff — i.e. the gentlest
/// window — for which every channel's irradiance is non-negative over the whole sphere, found
/// by bisection on the exact minimum. Returns the windowed SH and the cutoff (`f32::INFINITY`
/// when the input needed no windowing).
///
/// A small margin (1e-5 of each channel's mean irradiance) keeps the result non-negative under
/// f32 evaluation elsewhere. A channel whose DC term is ≤ 0 has no non-negative window; it is
/// documented and handled by zeroing that channel (its irradiance is then exactly 0).
pub fn dering(sh: &ShCoefficients) -> (ShCoefficients, f32) {
    let mut base = *sh;
    for ch in base.rgb.iter_mut() {
        // NaN counts as non-positive here.
        if ch[0].is_nan() || ch[0] <= 0.0 {
            *ch = [0.0; 9];
        }
    }
    let ok = |s: &ShCoefficients| {
        let mins = min_irradiance(s);
        (0..3).all(|c| mins[c] >= 1e-5 * (s.rgb[c][0] * K0 as f32 * std::f32::consts::PI))
    };
    if base == *sh && ok(sh) {
        return (*sh, f32::INFINITY);
    }
    if ok(&base) {
        return (base, f32::INFINITY);
    }
    // At cutoff ≤ 1 only band 0 remains, which is non-negative by construction of `base`.
    let (mut lo, mut hi) = (1.0f32, 64.0f32);
    if ok(&window(&base, hi)) {
        return (window(&base, hi), hi);
    }
    for _ in 0..24 {
        let mid = 0.5 * (lo + hi);
        if ok(&window(&base, mid)) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (window(&base, lo), lo)
}

// ---------------------------------------------------------------------------------------------
// Dominant light

/// A directional light: `direction` points **toward** the light (unit), `color` is its RGB
/// integrated intensity, so a Lambertian surface facing it receives irradiance `color·max(0, n·d)`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DominantLight {
    pub direction: Vec3,
    pub color: Vec3,
}

/// Rec. 709 luminance weights, used to pick one direction for all three channels.
pub const LUMA: [f32; 3] = [0.2126, 0.7152, 0.0722];

/// Extracts a dominant directional light (after Sloan, "Stupid SH Tricks", §"Extracting a
/// directional light"): the direction is that of the luminance-weighted band-1 vector; each
/// channel's colour is the least-squares fit of `color·Y_i(d)` to band 1 (Σ_{i∈band 1} Y_i(d)² =
/// 3/(4π)), clamped to be non-negative and to leave a non-negative DC term in the ambient
/// remainder. Band 1 alone is used because band 2 of real environments (a bright horizon ring,
/// a sky above a dark floor) often points against the light and would cancel it; for a pure
/// directional light both fits agree exactly. Returns the light and `sh − light`. With no
/// band-1 energy the light is black and points up.
pub fn dominant_light(sh: &ShCoefficients) -> (DominantLight, ShCoefficients) {
    let lum = |i: usize| (0..3).map(|c| LUMA[c] * sh.rgb[c][i]).sum::<f32>();
    let v = Vec3::new(lum(3), lum(1), lum(2));
    let len = v.length();
    if len.is_nan() || len <= 1e-12 * (lum(0).abs() + 1e-30) || !len.is_finite() {
        let light = DominantLight { direction: Vec3::Y, color: Vec3::ZERO };
        return (light, *sh);
    }
    let d = v / len;
    let y = eval_basis(d);
    let inv_norm = 4.0 * std::f32::consts::PI / 3.0;
    let color: [f32; 3] = std::array::from_fn(|c| {
        let fit = (1..4).map(|i| sh.rgb[c][i] * y[i]).sum::<f32>() * inv_norm;
        let max_by_dc = (sh.rgb[c][0] / y[0]).max(0.0);
        fit.clamp(0.0, max_by_dc)
    });
    let light = DominantLight { direction: d, color: Vec3::from_array(color) };
    let ambient = sh.sub(&sh_of_directional(d, light.color));
    (light, ambient)
}

// ---------------------------------------------------------------------------------------------
// Unity

/// Contract SH → Unity `SphericalHarmonicsL2` storage (`[c*9+i]`, same order). Rotate to world
/// space first.
pub fn to_unity(sh: &ShCoefficients) -> [f32; 27] {
    let mut out = [0.0; 27];
    for c in 0..3 {
        for i in 0..9 {
            out[c * 9 + i] = sh.rgb[c][i] * UNITY_SCALE[i];
        }
    }
    out
}

/// Unity `SphericalHarmonicsL2` storage → contract SH.
pub fn from_unity(u: &[f32; 27]) -> ShCoefficients {
    let mut out = ShCoefficients::zero();
    for c in 0..3 {
        for i in 0..9 {
            out.rgb[c][i] = u[c * 9 + i] / UNITY_SCALE[i];
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Sampling

/// `n` near-uniform unit vectors (Fibonacci sphere, pole along +y): for point `k`,
/// `y = 1 − (2k+1)/n`, azimuth `k·π(3−√5)`, `x = r cos φ`, `z = r sin φ`. Used for the
/// evaluator's 512 irradiance normals and the dataset's ground truth.
pub fn fibonacci_sphere(n: usize) -> Vec<Vec3> {
    let golden = PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let y = 1.0 - (2.0 * k as f64 + 1.0) / n as f64;
            let r = (1.0 - y * y).max(0.0).sqrt();
            let (s, c) = (k as f64 * golden).sin_cos();
            Vec3::new((r * c) as f32, y as f32, (r * s) as f32)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel_err(a: &ShCoefficients, b: &ShCoefficients) -> f32 {
        let num: f32 = a.to_packed().iter().zip(b.to_packed()).map(|(x, y)| (x - y).powi(2)).sum();
        let den: f32 = b.to_packed().iter().map(|y| y * y).sum();
        (num / den.max(1e-30)).sqrt()
    }

    /// A deterministic pseudo-random stream (xorshift) so tests need no RNG crate.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
        fn signed(&mut self) -> f32 {
            self.next() * 2.0 - 1.0
        }
        fn sh(&mut self) -> ShCoefficients {
            let mut s = ShCoefficients::zero();
            for v in s.rgb.iter_mut().flatten() {
                *v = self.signed();
            }
            s
        }
        fn quat(&mut self) -> Quat {
            Quat::from_xyzw(self.signed(), self.signed(), self.signed(), self.signed()).normalize()
        }
        fn dir(&mut self) -> Vec3 {
            loop {
                let v = Vec3::new(self.signed(), self.signed(), self.signed());
                if v.length() > 0.1 && v.length() < 1.0 {
                    return v.normalize();
                }
            }
        }
    }

    #[test]
    fn constants_match_contract_values() {
        let contract =
            [0.282095, 0.488603, 0.488603, 0.488603, 1.092548, 1.092548, 0.315392, 1.092548, 0.546274];
        for (k, c) in BASIS_K.iter().zip(contract) {
            assert!((k - c).abs() < 1e-6, "{k} vs {c}");
        }
        let unity =
            [0.282095, 0.325735, 0.325735, 0.325735, 0.273137, 0.273137, 0.078848, 0.273137, 0.136569];
        for (k, c) in UNITY_SCALE.iter().zip(unity) {
            assert!((k - c).abs() < 1e-6, "{k} vs {c}");
        }
        assert!((K0 - (1.0 / (4.0 * PI)).sqrt()).abs() < 1e-15);
        assert!((K1 - (3.0 / (4.0 * PI)).sqrt()).abs() < 1e-15);
        assert!((K2 - (15.0 / (4.0 * PI)).sqrt()).abs() < 1e-15);
        assert!((K20 - (5.0 / (16.0 * PI)).sqrt()).abs() < 1e-15);
        assert!((K22 - (15.0 / (16.0 * PI)).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn equirect_mapping_follows_contract() {
        let c = equirect_direction(0.5, 0.5);
        assert!((c - DVec3::Z).length() < 1e-12, "centre column faces +z");
        let r = equirect_direction(0.75, 0.5);
        assert!((r - DVec3::X).length() < 1e-12, "longitude grows toward +x");
        let top = equirect_direction(0.3, 0.0);
        assert!((top - DVec3::Y).length() < 1e-12, "top row is +y");
        for &(u, v) in &[(0.1, 0.2), (0.6, 0.7), (0.99, 0.45)] {
            let (u2, v2) = direction_to_equirect(equirect_direction(u, v));
            assert!((u - u2).abs() < 1e-12 && (v - v2).abs() < 1e-12);
        }
        let total: f64 = (0..64).map(|r| equirect_pixel_solid_angle(r, 128, 64) * 128.0).sum();
        assert!((total - 4.0 * PI).abs() < 1e-12);
    }

    #[test]
    fn basis_is_orthonormal() {
        // Numerical quadrature on a fine equirect grid.
        let (w, h) = (512usize, 256usize);
        let mut gram = [[0.0f64; 9]; 9];
        for row in 0..h {
            let dw = equirect_pixel_solid_angle(row, w, h);
            for col in 0..w {
                let d = equirect_direction((col as f64 + 0.5) / w as f64, (row as f64 + 0.5) / h as f64);
                let y = eval_basis_f64(d);
                for i in 0..9 {
                    for j in 0..9 {
                        gram[i][j] += y[i] * y[j] * dw;
                    }
                }
            }
        }
        for i in 0..9 {
            for j in 0..9 {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((gram[i][j] - want).abs() < 1e-4, "gram[{i}][{j}] = {}", gram[i][j]);
            }
        }
    }

    #[test]
    fn uniform_environment_projects_to_dc_only() {
        let (w, h) = (256, 128);
        let rgb: Vec<f32> = (0..w * h).flat_map(|_| [1.0f32, 0.5, 0.25]).collect();
        let sh = project_equirect(&rgb, w, h);
        let k = (4.0 * PI).sqrt() as f32; // ∫ Y_0 = 4π·K0 = sqrt(4π)
        for (c, l) in [1.0f32, 0.5, 0.25].iter().enumerate() {
            assert!((sh.rgb[c][0] - l * k).abs() < 1e-5);
            for i in 1..9 {
                assert!(sh.rgb[c][i].abs() < 1e-5, "c{c} i{i} = {}", sh.rgb[c][i]);
            }
            // Irradiance of a uniform environment of radiance L is πL in every direction.
            let e = irradiance(&sh, Vec3::new(0.3, -0.5, 0.8).normalize());
            assert!((e[c] - std::f32::consts::PI * l).abs() < 1e-4);
        }
    }

    #[test]
    fn projections_of_a_pixel_partition_sum_to_the_full_projection() {
        let (w, h) = (64usize, 32usize);
        let mut r = Rng(0x9e37_79b9);
        let rgb: Vec<f32> = (0..w * h * 3).map(|_| r.next() * 4.0).collect();
        let (a, b): (Vec<u32>, Vec<u32>) = (0..(w * h) as u32).partition(|i| (i * 7 + i / 13) % 3 == 0);
        let sum = project_equirect_pixels(&rgb, w, h, &a).add(&project_equirect_pixels(&rgb, w, h, &b));
        assert!(rel_err(&sum, &project_equirect(&rgb, w, h)) < 1e-6);
        assert_eq!(project_equirect_pixels(&rgb, w, h, &[]), ShCoefficients::zero());
    }

    #[test]
    fn projection_of_a_small_bright_patch_matches_a_directional_light() {
        // One bright pixel straight ahead (+z) on a 2048x1024 grid approximates a delta light.
        let (w, h) = (2048, 1024);
        let mut rgb = vec![0.0f32; w * h * 3];
        let (row, col) = (h / 2, w / 2);
        let omega = equirect_pixel_solid_angle(row, w, h) as f32;
        let px = (row * w + col) * 3;
        rgb[px..px + 3].copy_from_slice(&[1.0 / omega, 2.0 / omega, 3.0 / omega]);
        let sh = project_equirect(&rgb, w, h);
        let d = equirect_direction((col as f64 + 0.5) / w as f64, (row as f64 + 0.5) / h as f64);
        let want = sh_of_directional(d.as_vec3(), Vec3::new(1.0, 2.0, 3.0));
        assert!(rel_err(&sh, &want) < 1e-4, "{:?}", sh);
    }

    #[test]
    fn clamped_cosine_closed_form() {
        // The clamped cosine max(0, ω·z) has zonal SH: l0 = sqrt(π)/2, l1 = sqrt(π/3), l2 = sqrt(5π)/8.
        let (w, h) = (1024, 512);
        let mut rgb = vec![0.0f32; w * h * 3];
        for row in 0..h {
            for col in 0..w {
                let d = equirect_direction((col as f64 + 0.5) / w as f64, (row as f64 + 0.5) / h as f64);
                let v = d.z.max(0.0) as f32;
                rgb[(row * w + col) * 3..][..3].copy_from_slice(&[v, v, v]);
            }
        }
        let sh = project_equirect(&rgb, w, h);
        let sp = PI.sqrt();
        let want = [sp / 2.0, 0.0, (PI / 3.0).sqrt(), 0.0, 0.0, 0.0, (5.0 * PI).sqrt() / 8.0, 0.0, 0.0];
        for i in 0..9 {
            assert!((sh.rgb[0][i] as f64 - want[i]).abs() < 2e-4, "i{i}: {} vs {}", sh.rgb[0][i], want[i]);
        }
        // And the irradiance factors: a directional light gives E(n) ≈ max(0, n·d) (L2 approx).
        let light = sh_of_directional(Vec3::Z, Vec3::ONE);
        let e_facing = irradiance(&light, Vec3::Z)[0];
        // Σ Â_l Y_l0(z)² = π/(4π)·1 + 2π/3·3/(4π) + π/4·5/(4π) = 1/4 + 1/2 + 5/16 = 1.0625
        assert!((e_facing - 1.0625).abs() < 1e-5, "{e_facing}");
    }

    #[test]
    fn rotation_round_trip_and_norms() {
        let mut rng = Rng(0x1234_5678_9abc_def0);
        for _ in 0..1000 {
            let sh = rng.sh();
            let q = rng.quat();
            let back = rotate(&rotate(&sh, q), q.inverse());
            assert!(rel_err(&back, &sh) < 1e-5);
            let r = rotate(&sh, q);
            for c in 0..3 {
                let n1: f32 = (1..4).map(|i| sh.rgb[c][i].powi(2)).sum();
                let n1r: f32 = (1..4).map(|i| r.rgb[c][i].powi(2)).sum();
                let n2: f32 = (4..9).map(|i| sh.rgb[c][i].powi(2)).sum();
                let n2r: f32 = (4..9).map(|i| r.rgb[c][i].powi(2)).sum();
                assert!((n1 - n1r).abs() <= 1e-5 * n1.max(1e-6));
                assert!((n2 - n2r).abs() <= 1e-5 * n2.max(1e-6));
            }
        }
    }

    #[test]
    fn rotation_is_function_composition() {
        // result(ω) = f(q⁻¹ω) checked pointwise for random SH, rotations and directions.
        let mut rng = Rng(42);
        for _ in 0..200 {
            let sh = rng.sh();
            let q = rng.quat();
            let r = rotate(&sh, q);
            let w = rng.dir();
            let lhs = radiance(&r, w);
            let rhs = radiance(&sh, q.inverse() * w);
            assert!((lhs - rhs).length() < 1e-4, "{lhs} vs {rhs}");
        }
        // A light at +z, rotated 90° about +y, lands at +x.
        let light = sh_of_directional(Vec3::Z, Vec3::ONE);
        let q = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
        let want = sh_of_directional(Vec3::X, Vec3::ONE);
        assert!(rel_err(&rotate(&light, q), &want) < 1e-5);
    }

    #[test]
    fn band_matrices_are_orthogonal() {
        let mut rng = Rng(7);
        for _ in 0..100 {
            let (m1, m2) = rotation_matrices(rng.quat());
            for i in 0..3 {
                for j in 0..3 {
                    let d: f64 = (0..3).map(|k| m1[i][k] * m1[j][k]).sum();
                    assert!((d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
                }
            }
            for i in 0..5 {
                for j in 0..5 {
                    let d: f64 = (0..5).map(|k| m2[i][k] * m2[j][k]).sum();
                    assert!((d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-10);
                }
            }
        }
    }

    #[test]
    fn mirror_matches_reflected_function() {
        let mut rng = Rng(99);
        let sh = rng.sh();
        let m = mirror_x(&sh);
        for _ in 0..50 {
            let d = rng.dir();
            let lhs = radiance(&m, d);
            let rhs = radiance(&sh, Vec3::new(-d.x, d.y, d.z));
            assert!((lhs - rhs).length() < 1e-5);
        }
    }

    #[test]
    fn exact_minimum_matches_dense_sampling() {
        let mut rng = Rng(2024);
        let dirs = fibonacci_sphere(20000);
        for _ in 0..200 {
            let sh = rng.sh();
            let exact = min_irradiance(&sh);
            for c in 0..3 {
                let sampled = dirs.iter().map(|d| irradiance(&sh, *d)[c]).fold(f32::INFINITY, f32::min);
                assert!(exact[c] <= sampled + 1e-5, "exact {} above sampled {}", exact[c], sampled);
                assert!(sampled - exact[c] < 2e-2, "exact {} far below sampled {}", exact[c], sampled);
            }
        }
        // Hard case: pure band-2 zonal function has its minimum on a circle (b = 0).
        let mut zonal = ShCoefficients::zero();
        zonal.rgb[0][0] = 1.0;
        zonal.rgb[0][6] = 1.0;
        let e = min_irradiance(&zonal)[0] as f64;
        let want = PI * K0 - PI / 4.0 * K20; // at z = 0
        assert!((e - want).abs() < 1e-6, "{e} vs {want}");
    }

    #[test]
    fn dering_gives_non_negative_irradiance_and_is_minimal() {
        let mut rng = Rng(5);
        let dirs = fibonacci_sphere(4096);
        let mut windowed = 0;
        for _ in 0..300 {
            let mut sh = rng.sh();
            for c in 0..3 {
                sh.rgb[c][0] = sh.rgb[c][0].abs() + 0.05;
            }
            let (d, cutoff) = dering(&sh);
            for n in &dirs {
                let e = irradiance(&d, *n);
                assert!(e.min_element() >= 0.0, "negative irradiance {e} after dering");
            }
            if cutoff.is_finite() {
                windowed += 1;
                // Minimal: a slightly gentler window goes negative.
                let gentler = window(&sh, cutoff * 1.02);
                assert!(min_irradiance(&gentler).iter().any(|&m| m < 1e-4), "window not minimal");
            } else {
                assert_eq!(d, sh);
            }
        }
        assert!(windowed > 50, "test should exercise windowing ({windowed})");
    }

    #[test]
    fn dering_of_a_directional_light() {
        // A delta light's L2 irradiance rings negative on the far side; deringing fixes it.
        let sh = sh_of_directional(Vec3::new(0.2, 0.9, 0.1).normalize(), Vec3::new(5.0, 4.0, 3.0));
        assert!(min_irradiance(&sh).iter().all(|&m| m < 0.0));
        let (d, cutoff) = dering(&sh);
        assert!(cutoff.is_finite());
        assert!(min_irradiance(&d).iter().all(|&m| m >= 0.0));
        // A negative-DC channel is zeroed, documented behaviour.
        let mut neg = sh;
        neg.rgb[1][0] = -1.0;
        let (d, _) = dering(&neg);
        assert_eq!(d.rgb[1], [0.0; 9]);
    }

    #[test]
    fn dominant_light_recovers_a_directional_light() {
        let dir = Vec3::new(0.3, 0.8, -0.5).normalize();
        let col = Vec3::new(3.0, 2.0, 1.0);
        let mut sh = sh_of_directional(dir, col);
        let (light, ambient) = dominant_light(&sh);
        assert!((light.direction - dir).length() < 1e-5);
        assert!((light.color - col).length() < 1e-4);
        assert!(ambient.to_packed().iter().all(|v| v.abs() < 1e-5));
        // Light plus a uniform ambient: the ambient comes back as the remainder.
        let amb = 0.7 * (4.0 * PI).sqrt() as f32;
        for c in 0..3 {
            sh.rgb[c][0] += amb;
        }
        let (light, ambient) = dominant_light(&sh);
        assert!((light.direction - dir).length() < 1e-5);
        assert!((light.color - col).length() < 1e-4);
        for c in 0..3 {
            assert!((ambient.rgb[c][0] - amb).abs() < 1e-4);
        }
        // No band-1 energy: black light, SH unchanged.
        let (light, ambient) = dominant_light(&ShCoefficients::zero());
        assert_eq!(light.color, Vec3::ZERO);
        assert_eq!(ambient, ShCoefficients::zero());
    }

    #[test]
    fn unity_round_trip_and_shade_sh9() {
        let mut rng = Rng(11);
        let sh = rng.sh();
        let u = to_unity(&sh);
        let back = from_unity(&u);
        assert!(rel_err(&back, &sh) < 1e-6);
        // Unity's ShadeSH9 polynomial on the stored coefficients gives irradiance / π.
        for _ in 0..50 {
            let n = rng.dir();
            for c in 0..3 {
                let s = &u[c * 9..c * 9 + 9];
                let poly = s[0]
                    + s[1] * n.y
                    + s[2] * n.z
                    + s[3] * n.x
                    + s[4] * n.x * n.y
                    + s[5] * n.y * n.z
                    + s[6] * (3.0 * n.z * n.z - 1.0)
                    + s[7] * n.x * n.z
                    + s[8] * (n.x * n.x - n.y * n.y);
                let e = irradiance(&sh, n)[c] / std::f32::consts::PI;
                assert!((poly - e).abs() < 1e-5, "{poly} vs {e}");
            }
        }
    }

    #[test]
    fn fibonacci_sphere_is_unit_and_balanced() {
        let pts = fibonacci_sphere(512);
        assert_eq!(pts.len(), 512);
        let mean = pts.iter().fold(Vec3::ZERO, |a, p| a + *p) / 512.0;
        assert!(mean.length() < 1e-2);
        assert!(pts.iter().all(|p| (p.length() - 1.0).abs() < 1e-5));
    }
}
