//! The dominant directional light of an SH environment and the ambient remainder without it.

use glam::Vec3;

use super::{eval_basis, sh_of_directional, ShCoefficients};
use crate::colour::LUMINANCE;

/// A directional light: `direction` points **toward** the light (unit), `color` is its RGB
/// integrated intensity, so a Lambertian surface facing it receives irradiance `color·max(0, n·d)`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DominantLight {
    pub direction: Vec3,
    pub color: Vec3,
}

/// Extracts a dominant directional light (after Sloan, "Stupid SH Tricks", §"Extracting a
/// directional light"): the direction is that of the luminance-weighted band-1 vector (Rec. 709
/// weights, one direction for all three channels); each
/// channel's colour is the least-squares fit of `color·Y_i(d)` to band 1 (Σ_{i∈band 1} Y_i(d)² =
/// 3/(4π)), clamped to be non-negative and to leave a non-negative DC term in the ambient
/// remainder. Band 1 alone is used because band 2 of real environments (a bright horizon ring,
/// a sky above a dark floor) often points against the light and would cancel it; for a pure
/// directional light both fits agree exactly. Returns the light and `sh − light`. With no
/// band-1 energy the light is black and points up.
pub fn dominant_light(sh: &ShCoefficients) -> (DominantLight, ShCoefficients) {
    let lum = |i: usize| (0..3).map(|c| LUMINANCE[c] * sh.rgb[c][i]).sum::<f32>();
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sh::*;
    #[allow(unused_imports)]
    use glam::{DVec3, Quat, Vec3};
    #[allow(unused_imports)]
    use std::f64::consts::PI;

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
}
