//! SH maths for C callers: pure functions of their inputs (the maths is in [`crate::sh`]).

use glam::{Quat, Vec3};

use super::{boundary, checked_out, finite, read_floats, read_sh, write_floats};
use crate::error::{Error, Status};
use crate::pose::normalize_f64;
use crate::sh;

/// Rotates SH27 by a quaternion: `result(w) = f(q⁻¹ w)` (a light at direction d moves to q·d).
/// `quat_xyzw` is normalised here (any non-zero length is accepted).
///
/// * Ownership: all arrays are the caller's; `out27` is written only on success. `in27` and
///   `out27` may be the same buffer.
/// * Nullability: no argument may be NULL.
/// * Threading: any thread, concurrently.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_NULL_POINTER`; `ENVLIGHT_ERR_NON_FINITE` (NaN/inf in
///   `in27` or `quat_xyzw`, or a result beyond float32); `ENVLIGHT_ERR_INVALID_ARGUMENT`
///   (zero-length quaternion); `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `in27`/`out27` point to 27 floats, `quat_xyzw` to 4.
#[no_mangle]
pub unsafe extern "C" fn envlight_sh_rotate(in27: *const f32, quat_xyzw: *const f32, out27: *mut f32) -> i32 {
    ffi_panic_boundary! {
        check_null!(in27, quat_xyzw, out27);
        let sh = read_sh(in27, "in27")?;
        let q = Quat::from_array(normalize_f64(read_floats(quat_xyzw), "quat_xyzw")?);
        write_floats(out27, checked_out(sh::rotate(&sh, q).to_packed(), "rotated SH")?);
        Ok(Status::Ok)
    }
}

/// Converts SH27 (contract layout) to Unity's `SphericalHarmonicsL2` storage:
/// `out[c*9 + i] = in[c*9 + i] × K_i`, K = (0.282095, 0.325735 ×3, 0.273137, 0.273137, 0.078848,
/// 0.273137, 0.136569). Rotate to world space first (`envlight_sh_rotate`).
///
/// * Ownership: caller's arrays; `out27` is written only on success; `in27` and `out27` may be
///   the same buffer.
/// * Nullability: no argument may be NULL.
/// * Threading: any thread, concurrently.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_NULL_POINTER`; `ENVLIGHT_ERR_NON_FINITE`;
///   `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `in27`/`out27` point to 27 floats.
#[no_mangle]
pub unsafe extern "C" fn envlight_sh_to_unity(in27: *const f32, out27: *mut f32) -> i32 {
    ffi_panic_boundary! {
        check_null!(in27, out27);
        let sh = read_sh(in27, "in27")?;
        write_floats(out27, checked_out(sh::to_unity(&sh), "Unity SH")?);
        Ok(Status::Ok)
    }
}

/// The inverse of `envlight_sh_to_unity`: Unity `SphericalHarmonicsL2` storage to SH27.
///
/// * Ownership: caller's arrays; `out27` is written only on success; `in27` and `out27` may be
///   the same buffer.
/// * Nullability: no argument may be NULL.
/// * Threading: any thread, concurrently.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_NULL_POINTER`; `ENVLIGHT_ERR_NON_FINITE` (also when a
///   huge input would overflow); `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `in27`/`out27` point to 27 floats.
#[no_mangle]
pub unsafe extern "C" fn envlight_sh_from_unity(in27: *const f32, out27: *mut f32) -> i32 {
    ffi_panic_boundary! {
        check_null!(in27, out27);
        let u: [f32; 27] = read_floats(in27);
        if !finite(&u) {
            return Err(Error::non_finite("in27"));
        }
        write_floats(out27, checked_out(sh::from_unity(&u).to_packed(), "SH")?);
        Ok(Status::Ok)
    }
}

/// Irradiance at a surface with normal `normal` (normalised here):
/// `E(n) = Σ Â_l c_i Y_i(n)`, Â = π, 2π/3, π/4. Divide by π for the outgoing radiance of a white
/// Lambertian surface.
///
/// * Ownership: caller's arrays; `out_rgb` is written only on success.
/// * Nullability: no argument may be NULL.
/// * Threading: any thread, concurrently.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_NULL_POINTER`; `ENVLIGHT_ERR_NON_FINITE` (NaN/inf in
///   `sh27` or `normal`, or a result beyond float32); `ENVLIGHT_ERR_INVALID_ARGUMENT` (zero-length
///   normal); `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `sh27` points to 27 floats, `normal` and `out_rgb` to 3.
#[no_mangle]
pub unsafe extern "C" fn envlight_sh_irradiance(
    sh27: *const f32,
    normal: *const f32,
    out_rgb: *mut f32,
) -> i32 {
    ffi_panic_boundary! {
        check_null!(sh27, normal, out_rgb);
        let sh = read_sh(sh27, "sh27")?;
        let n = Vec3::from_array(normalize_f64(read_floats(normal), "normal")?);
        write_floats(out_rgb, checked_out(sh::irradiance(&sh, n).to_array(), "irradiance")?);
        Ok(Status::Ok)
    }
}

/// Applies the smallest Filament-style deringing window that makes the irradiance non-negative
/// everywhere (the input is copied unchanged when it already is).
///
/// * Ownership: caller's arrays; `out27` is written only on success; `in27` and `out27` may be
///   the same buffer.
/// * Nullability: no argument may be NULL.
/// * Threading: any thread, concurrently.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_NULL_POINTER`; `ENVLIGHT_ERR_NON_FINITE`;
///   `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `in27`/`out27` point to 27 floats.
#[no_mangle]
pub unsafe extern "C" fn envlight_sh_dering(in27: *const f32, out27: *mut f32) -> i32 {
    ffi_panic_boundary! {
        check_null!(in27, out27);
        let sh = read_sh(in27, "in27")?;
        write_floats(out27, checked_out(sh::dering(&sh).0.to_packed(), "deringed SH")?);
        Ok(Status::Ok)
    }
}

/// Extracts the dominant directional light of SH27: the unit direction toward it, its RGB
/// intensity, and (optionally) the SH27 remainder without it.
///
/// * Ownership: caller's arrays; outputs are written only on success; `sh27` may alias
///   `ambient27`.
/// * Nullability: `sh27`, `direction3`, `color3` non-NULL; `ambient27` may be NULL (not wanted).
/// * Threading: any thread, concurrently.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_NULL_POINTER`; `ENVLIGHT_ERR_NON_FINITE`;
///   `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `sh27` and `ambient27` (if not NULL) point to 27 floats, `direction3`/`color3` to 3.
#[no_mangle]
pub unsafe extern "C" fn envlight_sh_dominant_light(
    sh27: *const f32,
    direction3: *mut f32,
    color3: *mut f32,
    ambient27: *mut f32,
) -> i32 {
    ffi_panic_boundary! {
        check_null!(sh27, direction3, color3);
        let sh = read_sh(sh27, "sh27")?;
        let (light, ambient) = sh::dominant_light(&sh);
        let dir = checked_out(light.direction.to_array(), "light direction")?;
        let color = checked_out(light.color.to_array(), "light color")?;
        let ambient = checked_out(ambient.to_packed(), "ambient SH")?;
        write_floats(direction3, dir);
        write_floats(color3, color);
        if !ambient27.is_null() {
            write_floats(ambient27, ambient);
        }
        Ok(Status::Ok)
    }
}
