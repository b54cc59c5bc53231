//! Colour: the one owner of every colour rule in envlight (the library and the lab use these).
//!
//! * sRGB transfer functions (IEC 61966-2-1) and their 8-bit lookup tables. A camera frame's
//!   8-bit value `v` stands for the linear value `srgb_to_linear(v / 255)`; the SH contract's
//!   unit 1.0 is the radiance a frame shows as full white (`v = 255`) after this decoding.
//! * Luminance with the Rec. 709 / sRGB primaries' weights.
//! * CIELUV (D65), the target of the training's auxiliary decoder.
//! * Display encoding: linear → clamped → sRGB → 8 bits, for previews and contact sheets.

/// sRGB decoding (IEC 61966-2-1) of a value in [0, 1]: the linear segment below 0.04045, the
/// 2.4 power above.
#[inline]
pub fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// sRGB encoding (IEC 61966-2-1) of a linear value in [0, 1] (the inverse of [`srgb_to_linear`];
/// the breakpoint 0.0031308 = 0.04045 / 12.92).
#[inline]
pub fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// `srgb_to_linear(v / 255)` for every 8-bit value: how every sRGB frame is decoded.
pub fn srgb8_to_linear_table() -> &'static [f32; 256] {
    static T: std::sync::OnceLock<[f32; 256]> = std::sync::OnceLock::new();
    T.get_or_init(|| std::array::from_fn(|v| srgb_to_linear(v as f32 / 255.0)))
}

/// `v / 255` for every 8-bit value: the values as stored (an sRGB frame's codes as the model
/// input holds them, a linear frame's values).
pub fn unit8_table() -> &'static [f32; 256] {
    static T: std::sync::OnceLock<[f32; 256]> = std::sync::OnceLock::new();
    T.get_or_init(|| std::array::from_fn(|v| v as f32 / 255.0))
}

/// `linear_to_srgb(v / 255)` for every 8-bit value: a linear-encoded frame as the model (which
/// wants sRGB) sees it.
pub fn linear8_to_srgb_table() -> &'static [f32; 256] {
    static T: std::sync::OnceLock<[f32; 256]> = std::sync::OnceLock::new();
    T.get_or_init(|| std::array::from_fn(|v| linear_to_srgb(v as f32 / 255.0)))
}

/// Rec. 709 luminance weights of linear sRGB (the Y row of the sRGB → XYZ matrix, rounded as
/// in ITU-R BT.709).
pub const LUMINANCE: [f32; 3] = [0.2126, 0.7152, 0.0722];

/// Luminance of a linear RGB triple.
#[inline]
pub fn luminance(c: [f32; 3]) -> f32 {
    LUMINANCE[0] * c[0] + LUMINANCE[1] * c[1] + LUMINANCE[2] * c[2]
}

/// CIELUV (D65 white, L in [0, 100]) of linear sRGB: sRGB → XYZ (IEC 61966-2-1 matrix), then
/// CIE 1976 L*u*v* with the cube-root / linear branches joined at (6/29)³.
pub fn linear_rgb_to_luv(c: [f32; 3]) -> [f32; 3] {
    let (r, g, b) = (c[0] as f64, c[1] as f64, c[2] as f64);
    let x = 0.4124564 * r + 0.3575761 * g + 0.1804375 * b;
    let y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
    let z = 0.0193339 * r + 0.1191920 * g + 0.9503041 * b;
    const XN: f64 = 0.95047;
    const ZN: f64 = 1.08883;
    let dn = XN + 15.0 + 3.0 * ZN;
    let (un, vn) = (4.0 * XN / dn, 9.0 / dn);
    let eps = (6.0f64 / 29.0).powi(3);
    let l = if y > eps { 116.0 * y.cbrt() - 16.0 } else { (29.0f64 / 3.0).powi(3) * y };
    let d = x + 15.0 * y + 3.0 * z;
    if d <= 1e-12 {
        return [l as f32, 0.0, 0.0];
    }
    let (up, vp) = (4.0 * x / d, 9.0 * y / d);
    [l as f32, (13.0 * l * (up - un)) as f32, (13.0 * l * (vp - vn)) as f32]
}

/// The 8-bit sRGB display code of a linear value: clamped to [0, 1], encoded, rounded. NaN
/// shows as black. Callers choose their exposure/tone curve first (e.g. irradiance / π).
#[inline]
pub fn linear_to_display(v: f32) -> u8 {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    (linear_to_srgb(v) * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trip_and_tables() {
        for i in 0..=1000 {
            let x = i as f32 / 1000.0;
            assert!((linear_to_srgb(srgb_to_linear(x)) - x).abs() < 2e-6, "{x}");
        }
        // The two branches meet at the breakpoints (continuity of the standard's curve).
        assert!((srgb_to_linear(0.04045) - 0.04045 / 12.92).abs() < 1e-7);
        let dec = srgb8_to_linear_table();
        assert_eq!(dec[0], 0.0);
        assert_eq!(dec[255], 1.0);
        assert!((dec[128] - 0.215_861).abs() < 1e-6, "{}", dec[128]);
        assert!(dec.windows(2).all(|w| w[0] < w[1]));
        assert!((linear8_to_srgb_table()[128] - linear_to_srgb(128.0 / 255.0)).abs() < 1e-7);
    }

    #[test]
    fn luminance_and_luv_of_known_colours() {
        assert!((luminance([1.0, 1.0, 1.0]) - 1.0).abs() < 1e-6);
        assert_eq!(luminance([0.0, 1.0, 0.0]), 0.7152);
        // D65 white: L = 100, u = v = 0; black: all zero; pure red has a positive u.
        let w = linear_rgb_to_luv([1.0, 1.0, 1.0]);
        assert!((w[0] - 100.0).abs() < 1e-3 && w[1].abs() < 1e-2 && w[2].abs() < 1e-2, "{w:?}");
        assert_eq!(linear_rgb_to_luv([0.0; 3]), [0.0; 3]);
        // Pure sRGB red: L* 53.24, u* 175.01, v* 37.76 (standard tables).
        let red = linear_rgb_to_luv([1.0, 0.0, 0.0]);
        assert!(
            (red[0] - 53.24).abs() < 0.05 && (red[1] - 175.0).abs() < 0.2 && (red[2] - 37.76).abs() < 0.1,
            "{red:?}"
        );
    }

    #[test]
    fn display_codes() {
        assert_eq!(linear_to_display(0.0), 0);
        assert_eq!(linear_to_display(1.0), 255);
        assert_eq!(linear_to_display(7.0), 255);
        assert_eq!(linear_to_display(-1.0), 0);
        assert_eq!(linear_to_display(f32::NAN), 0);
        assert_eq!(linear_to_display(srgb_to_linear(128.0 / 255.0)), 128);
    }
}
