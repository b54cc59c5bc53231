//! The camera's pose at capture as a host reports it: the camera-to-world orientation and the
//! capture timestamp. Each is validated here, once, for the Rust API and the C ABI alike.
//!
//! * Orientation: a quaternion `(x, y, z, w)` of any non-zero, finite length, normalised in f64
//!   (so components near `f32::MAX` or below `f32::MIN_POSITIVE` still work); NaN or ±inf is
//!   `NonFinite`, zero length `InvalidArgument`. It maps camera space (Unity axes: +x right,
//!   +y up, +z forward) to world space; SH are carried along as the contract says
//!   (`result(ω) = f(q⁻¹ ω)`, see [`crate::sh`]).
//! * Timestamp: seconds on any monotonic clock. NaN means "none given"; ±inf is `NonFinite`.

use glam::Quat;

use crate::error::Error;

/// Normalises a finite, non-zero vector in f64. `NonFinite` for NaN/inf components,
/// `InvalidArgument` for a zero (or, after scaling, unrepresentable) length.
pub fn normalize_f64<const N: usize>(v: [f32; N], what: &str) -> Result<[f32; N], Error> {
    if !v.iter().all(|x| x.is_finite()) {
        return Err(Error::non_finite(what));
    }
    let len = v.iter().map(|&x| f64::from(x) * f64::from(x)).sum::<f64>().sqrt();
    if len == 0.0 || !len.is_finite() {
        return Err(Error::invalid_argument(format!("{what} has zero length")));
    }
    Ok(v.map(|x| (f64::from(x) / len) as f32))
}

/// A camera-to-world orientation, normalised (module docs).
pub fn orientation(q: Quat) -> Result<Quat, Error> {
    normalize_f64(q.to_array(), "orientation").map(Quat::from_array)
}

/// A capture timestamp: `None` for NaN (no timestamp), the value when finite, `NonFinite` for ±inf.
pub fn timestamp(t: f64) -> Result<Option<f64>, Error> {
    if t.is_nan() {
        Ok(None)
    } else if t.is_infinite() {
        Err(Error::non_finite("timestamp_s"))
    } else {
        Ok(Some(t))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Status;
    use glam::Vec3;

    #[test]
    fn orientations_are_normalised_in_f64() {
        let q = orientation(Quat::from_xyzw(0.0, 3e38, 0.0, 3e38)).unwrap();
        assert!((q.length() - 1.0).abs() < 1e-6);
        let tiny = orientation(Quat::from_xyzw(0.0, 0.0, 0.0, 1e-40)).unwrap();
        assert_eq!(tiny, Quat::IDENTITY);
        assert_eq!(
            orientation(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)).unwrap_err().status,
            Status::InvalidArgument
        );
        assert_eq!(
            orientation(Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0)).unwrap_err().status,
            Status::NonFinite
        );
        let n = normalize_f64([1e-40, 0.0, 0.0], "n").unwrap();
        assert_eq!(Vec3::from_array(n), Vec3::X);
    }

    #[test]
    fn timestamps() {
        assert_eq!(timestamp(f64::NAN).unwrap(), None);
        assert_eq!(timestamp(-3.5).unwrap(), Some(-3.5));
        assert_eq!(timestamp(f64::INFINITY).unwrap_err().status, Status::NonFinite);
        assert_eq!(timestamp(f64::NEG_INFINITY).unwrap_err().status, Status::NonFinite);
    }
}
