//! Reflections (issue #26): the world probe's radiance by direction and as an engine cube map with
//! a prefiltered mip chain. The rules are in [`crate::probe::radiance`] and
//! [`crate::probe::cubemap`]; this file checks and converts.

use std::ffi::c_void;

use glam::Vec3;

use super::estimator::handle;
use super::{boundary, read_floats, write_floats};
use crate::error::{Error, Status};
use crate::estimator::check_direction_count;
use crate::probe::cubemap::{CubemapFormat, CubemapSpec, DEFAULT_FACE_SIZE, MAX_FACE_SIZE};
use crate::probe::radiance::{check_direction, Interpolation, MAX_DIRECTIONS};

/// The most directions one `envlight_estimator_radiance` call takes (2^24, a 4096 × 2048
/// panorama); split larger queries.
pub const ENVLIGHT_RADIANCE_MAX_DIRECTIONS: u32 = 16_777_216;
/// The largest face size of `envlight_estimator_cubemap`.
pub const ENVLIGHT_CUBEMAP_MAX_FACE_SIZE: u32 = 256;
/// The suggested face size of `envlight_estimator_cubemap`: 32 (6 levels, 65,520 bytes in half
/// floats), the size its cost is measured at. Unity's shaders read mip levels 0..6
/// (`UNITY_SPECCUBE_LOD_STEPS` = 6), which only 64 and larger hold in full; at 32, materials
/// rougher than 0.68 read level 5.
pub const ENVLIGHT_CUBEMAP_DEFAULT_FACE_SIZE: u32 = 32;

const _: () = {
    assert!(ENVLIGHT_RADIANCE_MAX_DIRECTIONS as usize == MAX_DIRECTIONS);
    assert!(ENVLIGHT_CUBEMAP_MAX_FACE_SIZE == MAX_FACE_SIZE);
    assert!(ENVLIGHT_CUBEMAP_DEFAULT_FACE_SIZE == DEFAULT_FACE_SIZE);
};

/// The radiance of the room in `count` world directions, as the estimator's world probe holds it
/// after the last `envlight_estimate` with an orientation.
///
/// `directions_xyz[3i..3i+3]` is a direction in the world of the orientations given to
/// `envlight_estimate` (Unity axes: +x right, +y up, +z forward), of any non-zero length; it is
/// the direction light arrives FROM, e.g. the reflection vector of a view ray. `out_rgb[3i..3i+3]`
/// receives the linear RGB radiance from there, in the units of the last frame the probe fused
/// (the SH contract's: 1.0 = what that frame shows as full white after sRGB decoding), never
/// negative or non-finite. It is the probe's map where the frames have seen (clipped light
/// restored, scaled by the same hidden-light multiplier as the SH estimate), the prior where they
/// have not, blended texel by texel exactly as the probe's SH estimate blends them (so that
/// estimate is this radiance projected onto the SH basis, before deringing), and interpolated
/// bilinearly between the 6 × 16² texels, across face edges without a seam. Frames without an
/// orientation do not change it.
///
/// * Ownership: all buffers are the caller's, borrowed for the call; `out_rgb` is written only
///   on success. `directions_xyz` and `out_rgb` may be the same buffer (each direction is read
///   before its result is written); unaligned floats are fine.
/// * Nullability: `estimator` non-NULL (else `ENVLIGHT_ERR_INVALID_HANDLE`), `directions_xyz` and
///   `out_rgb` non-NULL.
/// * Threading: any thread, concurrently with `envlight_estimate` and other calls on the same
///   handle: the probe is behind a lock, held for the call (tens of nanoseconds a direction), so a call
///   sees the probe after one whole frame. Must not race with `envlight_estimator_free`.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_INVALID_HANDLE`; `ENVLIGHT_ERR_NULL_POINTER`;
///   `ENVLIGHT_ERR_INVALID_SIZE` (`count` is 0 or over `ENVLIGHT_RADIANCE_MAX_DIRECTIONS`);
///   `ENVLIGHT_ERR_NON_FINITE` (a direction has NaN or infinity); `ENVLIGHT_ERR_INVALID_ARGUMENT`
///   (a direction of zero length); `ENVLIGHT_ERR_NO_PROBE` (no frame with an orientation since the
///   estimator was created or `envlight_estimator_reset`, or `world_probe` is 0: keep the
///   reflections you had, e.g. the skybox's); `ENVLIGHT_ERR_PANIC`. Every direction is checked
///   before anything is written. With the classical estimator (configured or as the fallback) the
///   probe works the same, with that estimator's SH as its prior.
///
/// # Safety
/// `estimator` is NULL or a pointer obtained from `envlight_estimator_new` (a freed one is
/// detected where cheap; see `envlight_estimator_free`); `directions_xyz` points to `3 × count`
/// readable floats and `out_rgb` to `3 × count` writable floats.
#[no_mangle]
pub unsafe extern "C" fn envlight_estimator_radiance(
    estimator: *const super::envlight_estimator,
    directions_xyz: *const f32,
    count: usize,
    out_rgb: *mut f32,
) -> i32 {
    ffi_panic_boundary! {
        let h = handle(estimator)?;
        check_null!(directions_xyz, out_rgb);
        check_direction_count(count)?;
        for i in 0..count {
            check_direction(read_floats(directions_xyz.add(3 * i)), i)?;
        }
        h.estimator.with_radiance(|field| {
            for i in 0..count {
                let d = Vec3::from_array(read_floats(directions_xyz.add(3 * i)));
                write_floats(out_rgb.add(3 * i), field.sample(d, Interpolation::Bilinear));
            }
        })?;
        Ok(Status::Ok)
    }
}

/// The size in bytes of the buffer `envlight_estimator_cubemap` fills for these arguments (the
/// same checks): `Σ_{m < mips} 6 · (face_size >> m)² · texel bytes`, texel bytes 8 for
/// `ENVLIGHT_CUBEMAP_RGBA16F` and 16 for `ENVLIGHT_CUBEMAP_RGBA32F` (e.g. 65,520 bytes for the
/// default 32 with its 6 levels in half floats, 262,128 for 64 with 7).
///
/// * Ownership: `*out_bytes` is written only on success.
/// * Nullability: `out_bytes` non-NULL.
/// * Threading: any thread, concurrently.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_NULL_POINTER`; `ENVLIGHT_ERR_INVALID_SIZE` (`face_size`
///   not a power of two in 1..=`ENVLIGHT_CUBEMAP_MAX_FACE_SIZE`); `ENVLIGHT_ERR_INVALID_ARGUMENT`
///   (`mip_count` over log2(`face_size`) + 1, or an unknown `format`); `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `out_bytes` points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn envlight_cubemap_size(
    face_size: u32,
    mip_count: u32,
    format: u32,
    out_bytes: *mut usize,
) -> i32 {
    ffi_panic_boundary! {
        check_null!(out_bytes);
        let spec = CubemapSpec::new(face_size, mip_count, CubemapFormat::from_c_value(format)?)?;
        std::ptr::write_unaligned(out_bytes, spec.byte_len());
        Ok(Status::Ok)
    }
}

/// Writes the world probe's radiance as a world-space cube map with a prefiltered mip chain, for a
/// reflection probe (Unity: a `Cubemap` of `face_size`, `mip_count` levels, `RGBAHalf` or
/// `RGBAFloat`, filled with `SetPixelData` per level and face and `Apply(false)`).
///
/// The radiance is that of `envlight_estimator_radiance` (same units, same probe state).
///
/// Layout of `out`, levels m = 0 .. mip_count − 1, each of `s = face_size >> m` texels a side:
/// * level by level; within a level the faces +X, −X, +Y, −Y, +Z, −Z (Unity's `CubemapFace` 0..5);
///   within a face rows from the top, texels from the left; level m, face f starts at texel
///   `Σ_{m' < m} 6 (face_size >> m')² + f s²` (times 4 channels: Unity's `sourceDataStartIndex`
///   in elements).
/// * Orientation (the D3D convention GPUs sample, as Unity's `CUBEMAP_FACE_BASIS_MAPPING` states
///   it): texel (column i, row j) of a face looks along `major + u·U + v·V`, with
///   `u = 2(i + 0.5)/s − 1`, `v = 2(j + 0.5)/s − 1` and (major, U, V) = +X: (+x, −z, −y);
///   −X: (−x, +z, −y); +Y: (+y, +x, +z); −Y: (−y, +x, −z); +Z: (+z, +x, −y); −Z: (−z, −x, −y).
/// * Texels R, G, B, A (A = 1), linear radiance, native byte order: 16-bit half floats
///   (`ENVLIGHT_CUBEMAP_RGBA16F`, values above 65504 clamped to it) or 32-bit floats
///   (`ENVLIGHT_CUBEMAP_RGBA32F`).
/// * Level m is prefiltered for GGX of perceptual roughness r_m, the inverse of Unity's
///   `mip = 6 r (1.7 − 0.7 r)`: r = 0, 0.100, 0.215, 0.342, 0.492, 0.681, 1.000 for levels 0..6,
///   1 beyond; alpha = r². `L_m(w) = ∫ L(l) D(h) (w·l)+ dl / ∫ D(h) (w·l)+ dl` with
///   `h = normalize(w + l)` (the split-sum prefilter with n = v = r). Level 0 is the radiance
///   itself; the others are computed at up to 16² texels a face (levels 5 and 6 by quadrature
///   over an 8²-a-face box-filtered copy of the map, the rest by filtered importance sampling with
///   64 GGX samples a texel) and resampled bilinearly: within 2–8% of exact quadrature of the
///   integral (nrmse per level, a lamp 50 times brighter than its walls; tests).
///
/// `mip_count` 0 means the full chain down to 1 × 1 (log2(face_size) + 1 levels).
///
/// * Ownership: `out` is the caller's, borrowed for the call; its first
///   `envlight_cubemap_size(...)` bytes are written, only on success.
/// * Nullability: `estimator` non-NULL (else `ENVLIGHT_ERR_INVALID_HANDLE`), `out` non-NULL.
/// * Threading: any thread, concurrently with `envlight_estimate` on the same handle (the probe is
///   behind a lock, held for the call). Must not race with `envlight_estimator_free`.
/// * Cost: the first call with a given (face_size, mip_count) builds sample tables (a few
///   milliseconds, allocates); later calls with the same arguments allocate nothing (README,
///   "Reflections", for the time per call).
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_INVALID_HANDLE`; `ENVLIGHT_ERR_NULL_POINTER`;
///   `ENVLIGHT_ERR_INVALID_SIZE`, `ENVLIGHT_ERR_INVALID_ARGUMENT` (as `envlight_cubemap_size`);
///   `ENVLIGHT_ERR_BUFFER_TOO_SMALL` (`out_len` under `envlight_cubemap_size`);
///   `ENVLIGHT_ERR_NO_PROBE` (as `envlight_estimator_radiance`); `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `estimator` is NULL or a pointer obtained from `envlight_estimator_new` (a freed one is
/// detected where cheap; see `envlight_estimator_free`); `out` points to `out_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn envlight_estimator_cubemap(
    estimator: *const super::envlight_estimator,
    face_size: u32,
    mip_count: u32,
    format: u32,
    out: *mut c_void,
    out_len: usize,
) -> i32 {
    ffi_panic_boundary! {
        let h = handle(estimator)?;
        check_null!(out);
        let spec = CubemapSpec::new(face_size, mip_count, CubemapFormat::from_c_value(format)?)?;
        let need = spec.byte_len();
        if out_len < need {
            return Err(Error::buffer_too_small(format!(
                "out_len is {out_len}; the cube map needs {need} bytes (envlight_cubemap_size)"
            )));
        }
        h.estimator.cubemap(spec, std::slice::from_raw_parts_mut(out.cast::<u8>(), need))?;
        Ok(Status::Ok)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::{
        envlight_config, envlight_config_default, envlight_estimate, envlight_estimator,
        envlight_estimator_free, envlight_estimator_new, envlight_estimator_reset, envlight_frame,
        envlight_result,
    };

    /// A classical estimator (no ONNX Runtime needed), `world_probe` as given.
    fn estimator(world_probe: u32) -> *mut envlight_estimator {
        unsafe {
            let mut cfg = envlight_config::sized();
            assert_eq!(envlight_config_default(&mut cfg), 0);
            cfg.method = 1;
            cfg.world_probe = world_probe;
            let mut e = std::ptr::null_mut();
            assert_eq!(envlight_estimator_new(&cfg, &mut e), 0);
            e
        }
    }

    /// One oriented frame: the top half bright, the bottom dark.
    fn estimate(e: *mut envlight_estimator, yaw: f32) {
        let (w, h) = (64u32, 48u32);
        let px: Vec<u8> = (0..w * h)
            .flat_map(|i| if i < w * h / 2 { [230, 220, 200, 255] } else { [40, 40, 50, 255] })
            .collect();
        let frame = envlight_frame {
            data: px.as_ptr(),
            data_len: px.len(),
            width: w,
            height: h,
            stride_bytes: 4 * w as usize,
            ..envlight_frame::sized()
        };
        let q = [0.0, (0.5 * yaw).sin(), 0.0, (0.5 * yaw).cos()];
        let mut r = envlight_result::sized();
        assert!(unsafe { envlight_estimate(e, &frame, q.as_ptr(), f64::NAN, &mut r) } >= 0);
    }

    #[test]
    fn bad_queries_get_statuses_and_leave_the_output_alone() {
        let e = estimator(1);
        let dirs = [0.0f32, 0.0, 1.0, 1.0, 1.0, 0.0];
        let mut out = [7.0f32; 6];
        let call = |d: &[f32], n: usize, o: &mut [f32]| unsafe {
            envlight_estimator_radiance(e, d.as_ptr(), n, o.as_mut_ptr())
        };
        assert_eq!(call(&dirs, 2, &mut out), Status::NoProbe as i32, "before any oriented frame");
        estimate(e, 0.0);
        assert_eq!(
            unsafe { envlight_estimator_radiance(std::ptr::null(), dirs.as_ptr(), 2, out.as_mut_ptr()) },
            Status::InvalidHandle as i32
        );
        assert_eq!(
            unsafe { envlight_estimator_radiance(e, std::ptr::null(), 2, out.as_mut_ptr()) },
            Status::NullPointer as i32
        );
        assert_eq!(
            unsafe { envlight_estimator_radiance(e, dirs.as_ptr(), 2, std::ptr::null_mut()) },
            Status::NullPointer as i32
        );
        assert_eq!(call(&dirs, 0, &mut out), Status::InvalidSize as i32);
        assert_eq!(call(&dirs, MAX_DIRECTIONS + 1, &mut out), Status::InvalidSize as i32);
        assert_eq!(call(&[0.0, 0.0, 1.0, 0.0, 0.0, 0.0], 2, &mut out), Status::InvalidArgument as i32);
        assert_eq!(call(&[0.0, 0.0, 1.0, f32::NAN, 0.0, 1.0], 2, &mut out), Status::NonFinite as i32);
        assert_eq!(call(&[f32::INFINITY, 0.0, 1.0, 0.0, 0.0, 1.0], 2, &mut out), Status::NonFinite as i32);
        assert_eq!(out, [7.0; 6], "untouched on every error");
        // Good input, in place: the bright top of the frame is brighter than its dark bottom.
        let mut io = [0.0f32, 0.5, 1.0, 0.0, -0.5, 1.0];
        assert_eq!(unsafe { envlight_estimator_radiance(e, io.as_ptr(), 2, io.as_mut_ptr()) }, 0);
        assert!(io.iter().all(|v| v.is_finite() && *v >= 0.0) && io[1] > 2.0 * io[4], "{io:?}");
        // Any length, same answer.
        let mut scaled = [0.0f32; 3];
        assert_eq!(call(&[0.0, 5.0, 10.0], 1, &mut scaled), 0);
        assert!((0..3).all(|c| (scaled[c] - io[c]).abs() <= 1e-6 * io[c]), "{scaled:?} vs {io:?}");
        assert_eq!(unsafe { envlight_estimator_reset(e) }, 0);
        assert_eq!(call(&dirs, 2, &mut out), Status::NoProbe as i32, "after a reset");
        unsafe { envlight_estimator_free(e) };
        let off = estimator(0);
        estimate(off, 0.0);
        assert_eq!(call_on(off, &dirs, &mut out), Status::NoProbe as i32, "world_probe 0");
        unsafe { envlight_estimator_free(off) };
    }

    fn call_on(e: *mut envlight_estimator, d: &[f32], o: &mut [f32]) -> i32 {
        unsafe { envlight_estimator_radiance(e, d.as_ptr(), d.len() / 3, o.as_mut_ptr()) }
    }

    #[test]
    fn cube_maps_report_their_size_and_check_their_arguments() {
        let mut bytes = 0usize;
        assert_eq!(unsafe { envlight_cubemap_size(64, 0, 0, &mut bytes) }, 0);
        assert_eq!(bytes, 262_128, "the header's example");
        assert_eq!(unsafe { envlight_cubemap_size(64, 7, 1, &mut bytes) }, 0);
        assert_eq!(bytes, 2 * 262_128);
        for (size, mips, format, want) in [
            (48, 1, 0, Status::InvalidSize),
            (512, 1, 0, Status::InvalidSize),
            (0, 1, 0, Status::InvalidSize),
            (64, 8, 0, Status::InvalidArgument),
            (64, 1, 2, Status::InvalidArgument),
        ] {
            assert_eq!(
                unsafe { envlight_cubemap_size(size, mips, format, &mut bytes) },
                want as i32,
                "{size} {mips} {format}"
            );
        }
        assert_eq!(
            unsafe { envlight_cubemap_size(64, 1, 0, std::ptr::null_mut()) },
            Status::NullPointer as i32
        );
        let e = estimator(1);
        let mut buf = vec![0xABu8; 8 * 6 * 16 * 16 + 1];
        let fill = |b: &mut Vec<u8>, len: usize| unsafe {
            envlight_estimator_cubemap(e, 16, 1, 0, b.as_mut_ptr().cast(), len)
        };
        assert_eq!(fill(&mut buf, 8 * 6 * 256), Status::NoProbe as i32);
        estimate(e, 1.0);
        assert_eq!(fill(&mut buf, 8 * 6 * 256 - 1), Status::BufferTooSmall as i32);
        assert!(buf.iter().all(|&b| b == 0xAB), "untouched");
        assert_eq!(
            unsafe { envlight_estimator_cubemap(e, 16, 1, 0, std::ptr::null_mut(), 4096) },
            Status::NullPointer as i32
        );
        let len = buf.len();
        assert_eq!(fill(&mut buf, len), 0);
        assert_eq!(buf[8 * 6 * 256], 0xAB, "nothing past the cube map");
        unsafe { envlight_estimator_free(e) };
    }
}
