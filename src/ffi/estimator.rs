//! The estimator handle (opaque, checked by a magic field) and the estimation functions:
//! the one-call `envlight_estimate_sh` on a process-wide estimator, and the handle API.

use std::sync::OnceLock;

use glam::Quat;

use super::sized::{self, Output};
use super::types::*;
use super::{boundary, read_floats, write_floats};
use crate::error::{Error, Status};
use crate::estimator::{Estimator, EstimatorConfig};
use crate::frame::{Frame, PixelFormat};
use crate::pose;

/// An estimator (opaque). Create with `envlight_estimator_new`, free with
/// `envlight_estimator_free`. One handle may be used from several threads at once.
pub struct envlight_estimator {
    _private: [u8; 0],
}

/// What an `envlight_estimator*` really points to. `magic` comes first so that it can be read
/// (and checked) before the rest of the struct is trusted.
#[repr(C)]
pub(super) struct Handle {
    magic: u64,
    pub(super) estimator: Estimator,
}

const MAGIC_LIVE: u64 = u64::from_le_bytes(*b"envlEst1");
const MAGIC_DEAD: u64 = u64::from_le_bytes(*b"envlDEAD");

/// Checks an estimator handle's magic before trusting it.
///
/// Safety: `p` is null or points to at least 8 readable bytes (a live handle, or memory the
/// caller owns); a freed handle is read only "where cheap" — see `envlight_estimator_free`.
pub(super) unsafe fn handle<'a>(p: *const envlight_estimator) -> Result<&'a Handle, Error> {
    if p.is_null() {
        return Err(Error::invalid_handle("estimator handle is null"));
    }
    if !(p as usize).is_multiple_of(std::mem::align_of::<Handle>()) {
        return Err(Error::invalid_handle("not an envlight estimator (misaligned pointer)"));
    }
    match std::ptr::read_volatile(p as *const u64) {
        MAGIC_LIVE => Ok(&*(p as *const Handle)),
        MAGIC_DEAD => Err(Error::invalid_handle("estimator handle was already freed")),
        _ => Err(Error::invalid_handle("not an envlight estimator (bad magic)")),
    }
}

/// The process-wide estimator of `envlight_estimate_sh`, created on first use.
fn global_estimator() -> Result<&'static Estimator, Error> {
    static GLOBAL: OnceLock<Result<Estimator, Error>> = OnceLock::new();
    GLOBAL.get_or_init(|| Estimator::new(EstimatorConfig::default())).as_ref().map_err(Clone::clone)
}

fn fallback_status(used_fallback: bool) -> Status {
    if used_fallback {
        Status::OkFallback
    } else {
        Status::Ok
    }
}

// ---------------------------------------------------------------------------------------------
// One-call estimation
// ---------------------------------------------------------------------------------------------

/// Estimates the lighting of one frame as camera-space radiance SH27 (SH contract layout).
///
/// The frame is RGBA8, sRGB-encoded, top row first, tightly packed (`width × 4` bytes per row,
/// alpha ignored). A process-wide estimator with the default configuration is created on first
/// use. The library embeds the shipped model (`model/envlight.onnx`), so this is the CNN, through
/// ONNX Runtime found by the lookup order of `envlight_estimator_new`. When ONNX Runtime or the
/// model cannot be loaded the classical estimator stands in and the status is
/// `ENVLIGHT_OK_FALLBACK`, never `ENVLIGHT_OK`: `ENVLIGHT_OK` always means the CNN produced the
/// result. No temporal smoothing, no world probe; deringing on. The first call loads ONNX Runtime
/// like `envlight_estimator_new` (and so may set `ORT_DISABLE_TELEMETRY`, see "PROCESS STATE").
///
/// * Ownership: `rgba` (`width × height × 4` bytes) is borrowed for the call; `out27` is written
///   only on success.
/// * Nullability: `rgba` and `out27` must not be NULL.
/// * Threading: any thread with a stack of at least `ENVLIGHT_MIN_THREAD_STACK_BYTES`; concurrent
///   calls are safe (the shared estimator is created once, under a lock, and is thread-safe).
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_OK_FALLBACK` when the CNN was wanted but ONNX Runtime or the
///   model could not be loaded, so the classical estimator was used; `ENVLIGHT_ERR_NULL_POINTER`;
///   `ENVLIGHT_ERR_INVALID_SIZE` (width or height outside 16..=8192);
///   `ENVLIGHT_ERR_INFERENCE`; `ENVLIGHT_ERR_RUNTIME_NOT_FOUND`, `ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE`,
///   `ENVLIGHT_ERR_MODEL_INVALID` (only if the fallback also failed); `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `rgba` points to `width × height × 4` readable bytes; `out27` to 27 writable floats.
#[no_mangle]
pub unsafe extern "C" fn envlight_estimate_sh(
    rgba: *const u8,
    width: u32,
    height: u32,
    out27: *mut f32,
) -> i32 {
    ffi_panic_boundary! {
        check_null!(rgba, out27);
        let len = tight_rgba_len(width, height)?;
        let frame = Frame::rgba_tight(std::slice::from_raw_parts(rgba, len), width, height)?;
        let est = global_estimator()?.estimate(&frame, None, None)?;
        write_floats(out27, est.sh_camera.to_packed());
        Ok(fallback_status(est.used_fallback))
    }
}

/// `width × height × 4` once the size checks pass: the slice must not be formed for bogus sizes.
fn tight_rgba_len(width: u32, height: u32) -> Result<usize, Error> {
    let stride = (width as usize).saturating_mul(4);
    Frame::required_len(width, height, stride, PixelFormat::Rgba8)
}

// ---------------------------------------------------------------------------------------------
// Estimator handles
// ---------------------------------------------------------------------------------------------

/// Fills `*out` with the default configuration (see the field docs of `envlight_config`):
/// every field within `out->struct_size`, which the caller sets first (`ENVLIGHT_CONFIG_INIT`).
///
/// * Ownership: `*out` is caller-owned; its string fields are set to NULL; `struct_size` is read,
///   never written, and nothing past it is touched.
/// * Nullability: `out` must not be NULL.
/// * Threading: any thread.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_NULL_POINTER`; `ENVLIGHT_ERR_INVALID_ARGUMENT`
///   (`struct_size` below the 1.0 minimum, e.g. 0: nothing is written); `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `out` points to `out->struct_size` writable bytes (at least 4).
#[no_mangle]
pub unsafe extern "C" fn envlight_config_default(out: *mut envlight_config) -> i32 {
    ffi_panic_boundary! {
        check_null!(out);
        let out = Output::new(out, "config")?;
        out.write(&envlight_config::from_rust(&EstimatorConfig::default()));
        Ok(Status::Ok)
    }
}

/// Creates an estimator. Loading the CNN initialises ONNX Runtime (lookup order: `runtime_path`,
/// `ENVLIGHT_ORT_PATH`, next to the envlight library, the system) and the model; this is the slow
/// call, do it once. The first call that loads ONNX Runtime sets `ORT_DISABLE_TELEMETRY=1` unless
/// the host has set that variable (see "PROCESS STATE" at the top of this header).
///
/// * Ownership: `config` and its strings are borrowed for the call; only the fields within
///   `config->struct_size` are read (the others take their defaults). On success `*out` receives
///   a new handle owned by the caller, to be released with `envlight_estimator_free`; on error
///   `*out` is untouched.
/// * Nullability: `config` may be NULL (= `envlight_config_default`); `out` must not be NULL.
/// * Threading: any thread with a stack of at least `ENVLIGHT_MIN_THREAD_STACK_BYTES`; creating
///   several estimators concurrently is safe.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_OK_FALLBACK` (the CNN could not be loaded and
///   `fallback_to_classical` is 1, so the estimator is classical); `ENVLIGHT_ERR_NULL_POINTER`;
///   `ENVLIGHT_ERR_INVALID_ARGUMENT`, also with `fallback_to_classical` 1 (configuration errors
///   do not fall back): `struct_size` below the 1.0 minimum (e.g. 0), method, dering, fallback or system-search flag out of range,
///   `intra_op_threads` outside 1..=64, non-finite or out-of-range hfov / half-life /
///   hysteresis, an empty path string, a relative `runtime_path`, a `model_path` that is not a
///   regular file (a FIFO, device or directory is refused without being read) or is over 64 MiB,
///   a model whose input is larger than 1024×1024;
///   `ENVLIGHT_ERR_RUNTIME_NOT_FOUND`, `ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE`,
///   `ENVLIGHT_ERR_MODEL_INVALID` (also a model that stores tensors outside the file, ONNX
///   external data), `ENVLIGHT_ERR_IO` (model file missing or unreadable) — these four only with
///   method CNN and `fallback_to_classical` 0; `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `config` is NULL or points to `config->struct_size` readable bytes (at least 4) of an
/// `envlight_config` whose string fields (those within `struct_size`) are NULL or
/// NUL-terminated; `out` points to a writable `envlight_estimator*`.
#[no_mangle]
pub unsafe extern "C" fn envlight_estimator_new(
    config: *const envlight_config,
    out: *mut *mut envlight_estimator,
) -> i32 {
    ffi_panic_boundary! {
        check_null!(out);
        let cfg = if config.is_null() {
            EstimatorConfig::default()
        } else {
            let defaults = envlight_config::from_rust(&EstimatorConfig::default());
            sized::read(config, defaults, "config")?.as_config()?
        };
        let estimator = Estimator::new(cfg)?;
        let status = fallback_status(estimator.uses_fallback());
        let handle = Box::into_raw(Box::new(Handle { magic: MAGIC_LIVE, estimator }));
        std::ptr::write_unaligned(out, handle.cast());
        Ok(status)
    }
}

/// Estimates the lighting of one frame.
///
/// `orientation_xyzw` is the camera-to-world rotation (normalised here); the world-space fields
/// of the result are rotated by it. `timestamp_s` (seconds, any origin, increasing) drives the
/// temporal smoothing when the half-life is > 0; NaN = no smoothing step (the raw estimate is
/// returned and the smoothing state is left alone).
///
/// * Ownership: the handle, `frame`, its pixels and the orientation are borrowed for the call;
///   only the fields within `frame->struct_size` are read (`exposure` is 0, unknown, when it lies
///   past it). `*out` is written only on success, and then only its fields within
///   `out->struct_size` (its `struct_size` is never written).
/// * Nullability: `estimator` non-NULL (else `ENVLIGHT_ERR_INVALID_HANDLE`); `frame`,
///   `frame->data` and `out` non-NULL; `orientation_xyzw` may be NULL (= identity, world = camera).
/// * Threading: any thread (with a CNN handle: with a stack of at least
///   `ENVLIGHT_MIN_THREAD_STACK_BYTES`); one handle may be used by several threads at once (the session and
///   the smoothing state are each behind a lock; with smoothing on, concurrent callers share one
///   filter, so give it frames in timestamp order). Must not race with
///   `envlight_estimator_free` of the same handle.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_OK_FALLBACK` (classical fallback in use);
///   `ENVLIGHT_ERR_INVALID_HANDLE` (NULL, freed where detectable, or foreign handle);
///   `ENVLIGHT_ERR_NULL_POINTER`; `ENVLIGHT_ERR_INVALID_ARGUMENT` (`frame->struct_size` or
///   `out->struct_size` below the 1.0 minimum, e.g. 0; format, origin or encoding out of range;
///   zero-length orientation; `data_len` > PTRDIFF_MAX; a negative `frame->exposure`);
///   `ENVLIGHT_ERR_NON_FINITE` (orientation with a NaN or ±inf component, timestamp ±inf,
///   `frame->exposure` ±inf); `ENVLIGHT_ERR_INVALID_SIZE`; `ENVLIGHT_ERR_INVALID_STRIDE`;
///   `ENVLIGHT_ERR_SIZE_OVERFLOW`; `ENVLIGHT_ERR_BUFFER_TOO_SMALL`; `ENVLIGHT_ERR_INFERENCE`;
///   `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `estimator` is NULL or a pointer obtained from `envlight_estimator_new` (a freed one is
/// detected where cheap; see `envlight_estimator_free`); `frame` points to a valid
/// `envlight_frame` of `frame->struct_size` readable bytes (at least 4) whose `data` has
/// `data_len` readable bytes; `orientation_xyzw` is NULL or points to 4 floats; `out` points to
/// `out->struct_size` writable bytes (at least 4).
#[no_mangle]
pub unsafe extern "C" fn envlight_estimate(
    estimator: *const envlight_estimator,
    frame: *const envlight_frame,
    orientation_xyzw: *const f32,
    timestamp_s: f64,
    out: *mut envlight_result,
) -> i32 {
    ffi_panic_boundary! {
        let h = handle(estimator)?;
        check_null!(frame, out);
        let desc = sized::read(frame, envlight_frame::sized(), "frame")?;
        let out = Output::new(out, "out")?;
        let orientation = if orientation_xyzw.is_null() {
            None
        } else {
            Some(pose::orientation(Quat::from_array(read_floats(orientation_xyzw)))?)
        };
        let timestamp = pose::timestamp(timestamp_s)?;
        let frame = desc.as_frame()?;
        // `Estimator::estimate` guarantees a finite estimate (or an `Inference` error).
        let e = h.estimator.estimate(&frame, orientation, timestamp)?;
        out.write(&envlight_result::from(&e));
        Ok(fallback_status(e.used_fallback))
    }
}

/// Clears the temporal smoothing state (e.g. after a scene cut).
///
/// * Ownership: the handle is borrowed.
/// * Nullability: `estimator` non-NULL (else `ENVLIGHT_ERR_INVALID_HANDLE`).
/// * Threading: any thread, concurrently with `envlight_estimate` on the same handle; must not
///   race with `envlight_estimator_free`.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_INVALID_HANDLE`; `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `estimator` is NULL or a pointer obtained from `envlight_estimator_new` (a freed one is
/// detected where cheap; see `envlight_estimator_free`).
#[no_mangle]
pub unsafe extern "C" fn envlight_estimator_reset(estimator: *const envlight_estimator) -> i32 {
    ffi_panic_boundary! {
        handle(estimator)?.estimator.reset();
        Ok(Status::Ok)
    }
}

/// Writes 1 to `*out` when the estimator runs the classical fallback instead of the CNN it was
/// configured with, else 0.
///
/// * Ownership: the handle is borrowed; `*out` is written only on success.
/// * Nullability: `estimator` non-NULL (else `ENVLIGHT_ERR_INVALID_HANDLE`), `out` non-NULL.
/// * Threading: any thread; must not race with `envlight_estimator_free`.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_INVALID_HANDLE`; `ENVLIGHT_ERR_NULL_POINTER`;
///   `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `estimator` is NULL or a pointer obtained from `envlight_estimator_new` (a freed one is
/// detected where cheap; see `envlight_estimator_free`); `out` points to a writable `uint32_t`.
#[no_mangle]
pub unsafe extern "C" fn envlight_estimator_uses_fallback(
    estimator: *const envlight_estimator,
    out: *mut u32,
) -> i32 {
    ffi_panic_boundary! {
        let h = handle(estimator)?;
        check_null!(out);
        std::ptr::write_unaligned(out, u32::from(h.estimator.uses_fallback()));
        Ok(Status::Ok)
    }
}

/// Frees an estimator. NULL is a no-op.
///
/// Before releasing the memory the handle's magic field is overwritten, so a later use of the
/// freed pointer is reported as `ENVLIGHT_ERR_INVALID_HANDLE` where that memory still reads back
/// as not-ours (typical, not guaranteed). **Freeing the same handle twice is undefined
/// behaviour**, as is freeing while another thread uses the handle.
///
/// * Ownership: takes ownership of the handle; the pointer is dangling afterwards.
/// * Nullability: `estimator` may be NULL.
/// * Threading: any thread, but no other call may be using the same handle.
/// * Returns `ENVLIGHT_OK` (also for NULL); `ENVLIGHT_ERR_INVALID_HANDLE` (bad magic: nothing is
///   freed); `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `estimator` is NULL or a pointer from `envlight_estimator_new` not yet freed.
#[no_mangle]
pub unsafe extern "C" fn envlight_estimator_free(estimator: *mut envlight_estimator) -> i32 {
    ffi_panic_boundary! {
        if estimator.is_null() {
            return Ok(Status::Ok);
        }
        handle(estimator)?;
        let h = estimator as *mut Handle;
        std::ptr::write_volatile(std::ptr::addr_of_mut!((*h).magic), MAGIC_DEAD);
        drop(Box::from_raw(h));
        Ok(Status::Ok)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    #[test]
    fn null_and_foreign_handles_are_rejected() {
        assert_eq!(unsafe { envlight_estimator_reset(std::ptr::null()) }, Status::InvalidHandle as i32);
        let fake = [0u64; 8];
        let p = fake.as_ptr() as *const envlight_estimator;
        assert_eq!(unsafe { envlight_estimator_reset(p) }, Status::InvalidHandle as i32);
        let dead = [MAGIC_DEAD, 0, 0, 0];
        let p = dead.as_ptr() as *mut envlight_estimator;
        assert_eq!(unsafe { envlight_estimator_free(p) }, Status::InvalidHandle as i32);
        let msg = unsafe { CStr::from_ptr(super::super::envlight_last_error_message()) }
            .to_string_lossy()
            .into_owned();
        assert!(msg.contains("already freed"), "{msg}");
        assert_eq!(unsafe { envlight_estimator_free(std::ptr::null_mut()) }, Status::Ok as i32);
    }
}
