//! Colour of light sources: black bodies in linear sRGB.
//!
//! Lamps are specified by correlated colour temperature (2200–6500 K) and luminous flux, so the
//! generator needs the linear-sRGB chromaticity of a Planckian radiator. It is computed from
//! first principles: Planck's law sampled every 5 nm over 380–780 nm, weighted by the CIE 1931
//! 2° colour-matching functions in the multi-lobe Gaussian fit of Wyman, Sloan & Shirley,
//! "Simple Analytic Approximations to the CIE XYZ Color Matching Functions" (JCGT 2013), then
//! XYZ → linear sRGB (IEC 61966-2-1 matrix, D65). The result is normalised to unit Rec. 709
//! luminance, so "colour × lumens" is flux in the luminance units the panoramas use.

/// CIE 1931 x̄, ȳ, z̄ at `nm` (Wyman et al. 2013, eq. 3 / table 1).
fn cie_cmf(nm: f64) -> [f64; 3] {
    let g = |x: f64, mu: f64, s1: f64, s2: f64| {
        let t = (x - mu) / if x < mu { s1 } else { s2 };
        (-0.5 * t * t).exp()
    };
    let x = 1.056 * g(nm, 599.8, 37.9, 31.0) + 0.362 * g(nm, 442.0, 16.0, 26.7)
        - 0.065 * g(nm, 501.1, 20.4, 26.2);
    let y = 0.821 * g(nm, 568.8, 46.9, 40.5) + 0.286 * g(nm, 530.9, 16.3, 31.1);
    let z = 1.217 * g(nm, 437.0, 11.8, 36.0) + 0.681 * g(nm, 459.0, 26.0, 13.8);
    [x, y, z]
}

/// Planck's spectral radiance (arbitrary scale) at wavelength `nm` and temperature `kelvin`.
fn planck(nm: f64, kelvin: f64) -> f64 {
    const C2: f64 = 1.438_776_9e-2; // h·c / k_B in m·K
    let l = nm * 1e-9;
    1.0 / (l.powi(5) * ((C2 / (l * kelvin)).exp() - 1.0))
}

/// CIE XYZ → linear sRGB (D65).
pub fn xyz_to_linear_srgb(xyz: [f64; 3]) -> [f64; 3] {
    let [x, y, z] = xyz;
    [
        3.2404542 * x - 1.5371385 * y - 0.4985314 * z,
        -0.9692660 * x + 1.8760108 * y + 0.0415560 * z,
        0.0556434 * x - 0.2040259 * y + 1.0572252 * z,
    ]
}

/// Linear-sRGB colour of a black body at `kelvin`, normalised to unit luminance. Channels that
/// fall outside the sRGB gamut (below 0) are clipped before normalising.
pub fn blackbody_rgb(kelvin: f64) -> [f32; 3] {
    let mut xyz = [0.0f64; 3];
    let mut nm = 380.0;
    while nm <= 780.0 {
        let p = planck(nm, kelvin);
        let c = cie_cmf(nm);
        for k in 0..3 {
            xyz[k] += p * c[k];
        }
        nm += 5.0;
    }
    let rgb = xyz_to_linear_srgb(xyz).map(|v| v.max(0.0));
    normalise_luminance(rgb.map(|v| v as f32))
}

/// `c` scaled to unit Rec. 709 luminance (unchanged when it has none).
pub fn normalise_luminance(c: [f32; 3]) -> [f32; 3] {
    let l = envlight::colour::luminance(c);
    if l > 0.0 {
        c.map(|v| v / l)
    } else {
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blackbody_is_warm_at_low_and_near_white_at_6500k() {
        let warm = blackbody_rgb(2200.0);
        assert!(warm[0] > 1.5 * warm[2] * 4.0, "2200 K must be strongly red: {warm:?}");
        let d = blackbody_rgb(6500.0);
        // A 6500 K Planckian radiator is close to D65 (the sRGB white): channels within ~15%.
        for c in d {
            assert!((c - 1.0).abs() < 0.15, "6500 K should be near white: {d:?}");
        }
        for t in [2200.0, 3000.0, 4000.0, 5000.0, 6500.0] {
            let c = blackbody_rgb(t);
            assert!((envlight::colour::luminance(c) - 1.0).abs() < 1e-5);
            assert!(c.iter().all(|v| v.is_finite() && *v >= 0.0));
        }
        // Monotone: hotter is bluer.
        assert!(blackbody_rgb(3000.0)[2] < blackbody_rgb(5000.0)[2]);
    }

    #[test]
    fn cmf_fit_peaks_where_the_cie_tables_do() {
        // ȳ peaks at 555 nm with value ~1; the fit should agree within a few per cent.
        let y555 = cie_cmf(555.0)[1];
        assert!((y555 - 1.0).abs() < 0.03, "y(555) = {y555}");
        assert!(cie_cmf(555.0)[1] > cie_cmf(500.0)[1] && cie_cmf(555.0)[1] > cie_cmf(610.0)[1]);
    }
}
