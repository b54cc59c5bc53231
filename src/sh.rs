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
//!
//! # Where things are
//!
//! This module holds the contract's constants, [`ShCoefficients`], basis evaluation, radiance and
//! irradiance, and the Unity conversion. By concept: [`equirect`] (panorama directions and exact
//! projection), [`rotation`], [`dering`](mod@dering) (sphere minimum, windowing), [`light`] (dominant light).
//! Their items are re-exported here, so `sh::rotate` and `sh::rotation::rotate` are the same.

// Index loops mirror the maths (c = channel, i = basis) and read better than iterator chains here.
#![allow(clippy::needless_range_loop)]

use glam::{DVec3, Vec3};
use std::f64::consts::PI;

pub mod dering;
pub mod equirect;
pub mod light;
pub mod rotation;

pub use dering::{dering, min_irradiance, min_radiance, window, window_factor};
pub use equirect::{
    direction_to_equirect, equirect_direction, equirect_pixel_solid_angle, project_equirect,
    project_equirect_f32, project_equirect_pixels, PixelBasisIntegrals,
};
pub use light::{dominant_light, DominantLight};
pub use rotation::{mirror_x, rotate, rotation_matrices};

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

/// `∫_{S²} Y_0 dω = Y_0 · 4π = 2√π` (Y_0 = 1 / (2√π)): the DC coefficient of unit radiance.
pub const DC_SPHERE_INTEGRAL: f64 = 3.544_907_701_811_032;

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

/// `∫_{S²} E_a(n) · E_b(n) dn`, summed over the colour channels: the inner product of two
/// irradiance fields, `Σ_c Σ_i Â_l² a_ci b_ci` because the basis is orthonormal. The squared
/// distance of two estimates in this product is what an irradiance nrmse over uniformly spread
/// normals measures, so least-squares fits of SH to SH use it.
pub fn irradiance_inner(a: &[[f32; 9]; 3], b: &[[f32; 9]; 3]) -> f64 {
    let mut s = 0.0f64;
    for (ac, bc) in a.iter().zip(b) {
        for i in 0..9 {
            let al = IRRADIANCE_BAND_FACTORS[BAND_OF[i]] as f64;
            s += al * al * ac[i] as f64 * bc[i] as f64;
        }
    }
    s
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

/// Helpers shared by the tests of this module and its submodules.
#[cfg(test)]
pub(crate) mod test_support {
    use super::ShCoefficients;
    use glam::{Quat, Vec3};

    pub fn rel_err(a: &ShCoefficients, b: &ShCoefficients) -> f32 {
        let num: f32 = a.to_packed().iter().zip(b.to_packed()).map(|(x, y)| (x - y).powi(2)).sum();
        let den: f32 = b.to_packed().iter().map(|y| y * y).sum();
        (num / den.max(1e-30)).sqrt()
    }

    /// A deterministic pseudo-random stream (xorshift) so tests need no RNG crate.
    pub struct Rng(pub u64);
    impl Rng {
        pub fn next(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
        pub fn signed(&mut self) -> f32 {
            self.next() * 2.0 - 1.0
        }
        pub fn sh(&mut self) -> ShCoefficients {
            let mut s = ShCoefficients::zero();
            for v in s.rgb.iter_mut().flatten() {
                *v = self.signed();
            }
            s
        }
        pub fn quat(&mut self) -> Quat {
            Quat::from_xyzw(self.signed(), self.signed(), self.signed(), self.signed()).normalize()
        }
        pub fn dir(&mut self) -> Vec3 {
            loop {
                let v = Vec3::new(self.signed(), self.signed(), self.signed());
                if v.length() > 0.1 && v.length() < 1.0 {
                    return v.normalize();
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::*;
    use super::*;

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
    fn irradiance_inner_is_the_integral_of_the_product_of_the_irradiances() {
        let mut rng = Rng(7);
        let (a, b) = (rng.sh(), rng.sh());
        // Fibonacci points are equal-area: each carries 4π / n.
        let n = 20_000;
        let integral: f64 = fibonacci_sphere(n)
            .iter()
            .map(|&d| irradiance(&a, d).as_dvec3().dot(irradiance(&b, d).as_dvec3()))
            .sum::<f64>()
            * 4.0
            * PI
            / n as f64;
        let closed = irradiance_inner(&a.rgb, &b.rgb);
        assert!((integral - closed).abs() < 1e-3 * closed.abs().max(1.0), "{integral} vs {closed}");
        assert!(irradiance_inner(&a.rgb, &a.rgb) > 0.0);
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
