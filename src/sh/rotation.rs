//! Rotation of bands 0–2 (`result(ω) = f(q⁻¹ ω)`, the contract's convention) and the left–right
//! mirror. Band 1 is a permuted 3×3 rotation; band 2 is solved exactly from five sample
//! directions (Filament's method), in f64.

#![allow(clippy::needless_range_loop)]

use glam::{DMat3, DQuat, DVec3, Quat};
use std::sync::OnceLock;

use super::{eval_basis_f64, ShCoefficients};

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
}
