//! Equirectangular panoramas under the SH contract (centre column +z, longitude growing toward +x,
//! top row +y) and their exact projection onto SH: per-pixel closed-form basis integrals, f64
//! accumulation.

#![allow(clippy::needless_range_loop)]

use glam::DVec3;
use std::f64::consts::PI;

use super::{ShCoefficients, K0, K1, K2, K20, K22};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sh::test_support::*;
    use crate::sh::*;
    #[allow(unused_imports)]
    use glam::{DVec3, Quat, Vec3};
    #[allow(unused_imports)]
    use std::f64::consts::PI;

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
}
