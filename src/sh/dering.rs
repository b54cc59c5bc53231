//! The exact minimum of a band ≤ 2 function on the sphere (a trust-region subproblem), Filament's
//! windowing function, and deringing: the gentlest window that makes irradiance non-negative.

#![allow(clippy::needless_range_loop)]

use super::{ShCoefficients, BAND_OF, IRRADIANCE_BAND_FACTORS, K0, K1, K2, K20, K22};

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
}
