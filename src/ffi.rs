//! The C ABI of envlight (header: `include/envlight.h`, generated from this file by cbindgen).
//!
//! This module only checks and converts: every `extern "C"` body runs inside
//! [`ffi_panic_boundary!`], which catches panics (→ `ENVLIGHT_ERR_PANIC`), stores the message of
//! any error in a thread-local "last error" and turns `Result`s into `int32_t` status codes. The
//! maths lives in [`crate::sh`], frame validation in [`crate::frame`] and estimation in
//! [`crate::estimator`].
//!
//! Conventions shared by every function (style of rustls-ffi):
//! * results are computed into locals and copied to the caller's buffers only on success, so on any
//!   error the outputs are untouched;
//! * float inputs are checked for NaN/infinity (`ENVLIGHT_ERR_NON_FINITE`), enums arrive as plain
//!   integers so that out-of-range values are representable and rejected
//!   (`ENVLIGHT_ERR_INVALID_ARGUMENT`);
//! * pointers are read with unaligned reads, so misaligned `float*` are tolerated, and an input and
//!   an output array may be the same buffer.
#![allow(non_camel_case_types)]

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::OnceLock;

use glam::{Quat, Vec3};

use crate::error::{Error, Status};
use crate::estimator::{Estimator, EstimatorConfig, Method, ModelSource};
use crate::frame::{Encoding, Frame, Origin, PixelFormat};
use crate::sh::{self, ShCoefficients};

// ---------------------------------------------------------------------------------------------
// Status codes (values mirror `crate::error::Status`; checked at compile time below).
// ---------------------------------------------------------------------------------------------

/// A status code returned by every envlight function (`int32_t`): 0 is success, positive values
/// are success with a note (outputs were written), negative values are errors (outputs untouched,
/// message in `envlight_last_error_message()`).
pub type envlight_status = i32;

/// Success.
pub const ENVLIGHT_OK: envlight_status = 0;
/// Success, but the classical estimator was used because the CNN / ONNX Runtime was unavailable.
pub const ENVLIGHT_OK_FALLBACK: envlight_status = 1;
/// A required pointer was null.
pub const ENVLIGHT_ERR_NULL_POINTER: envlight_status = -1;
/// An enum value out of range, a bad config field, a zero-length quaternion or normal.
pub const ENVLIGHT_ERR_INVALID_ARGUMENT: envlight_status = -2;
/// Frame width or height under 16 or over 8192.
pub const ENVLIGHT_ERR_INVALID_SIZE: envlight_status = -3;
/// Row stride smaller than width × bytes per pixel.
pub const ENVLIGHT_ERR_INVALID_STRIDE: envlight_status = -4;
/// width × height × bytes per pixel or stride × height overflows `size_t`.
pub const ENVLIGHT_ERR_SIZE_OVERFLOW: envlight_status = -5;
/// The frame buffer is shorter than stride × (height − 1) + width × bytes per pixel.
pub const ENVLIGHT_ERR_BUFFER_TOO_SMALL: envlight_status = -6;
/// A float input (SH, quaternion, normal, timestamp) is NaN or infinite, or a result would be.
pub const ENVLIGHT_ERR_NON_FINITE: envlight_status = -7;
/// ONNX Runtime could not be found or loaded.
pub const ENVLIGHT_ERR_RUNTIME_NOT_FOUND: envlight_status = -8;
/// ONNX Runtime was found but its API version is too old.
pub const ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE: envlight_status = -9;
/// Model bytes/file unreadable as ONNX, or wrong input/output names or shapes.
pub const ENVLIGHT_ERR_MODEL_INVALID: envlight_status = -10;
/// ONNX Runtime failed during inference, or the model produced non-finite output.
pub const ENVLIGHT_ERR_INFERENCE: envlight_status = -11;
/// Null handle, or a handle whose magic field says it was freed or is not an envlight estimator.
pub const ENVLIGHT_ERR_INVALID_HANDLE: envlight_status = -12;
/// A file could not be read.
pub const ENVLIGHT_ERR_IO: envlight_status = -13;
/// A Rust panic was caught at the API boundary (a bug in envlight; please report it).
pub const ENVLIGHT_ERR_PANIC: envlight_status = -14;

// The C constants must never drift from the Rust enum.
const _: () = {
    assert!(ENVLIGHT_OK == Status::Ok as i32);
    assert!(ENVLIGHT_OK_FALLBACK == Status::OkFallback as i32);
    assert!(ENVLIGHT_ERR_NULL_POINTER == Status::NullPointer as i32);
    assert!(ENVLIGHT_ERR_INVALID_ARGUMENT == Status::InvalidArgument as i32);
    assert!(ENVLIGHT_ERR_INVALID_SIZE == Status::InvalidSize as i32);
    assert!(ENVLIGHT_ERR_INVALID_STRIDE == Status::InvalidStride as i32);
    assert!(ENVLIGHT_ERR_SIZE_OVERFLOW == Status::SizeOverflow as i32);
    assert!(ENVLIGHT_ERR_BUFFER_TOO_SMALL == Status::BufferTooSmall as i32);
    assert!(ENVLIGHT_ERR_NON_FINITE == Status::NonFinite as i32);
    assert!(ENVLIGHT_ERR_RUNTIME_NOT_FOUND == Status::RuntimeNotFound as i32);
    assert!(ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE == Status::RuntimeIncompatible as i32);
    assert!(ENVLIGHT_ERR_MODEL_INVALID == Status::ModelInvalid as i32);
    assert!(ENVLIGHT_ERR_INFERENCE == Status::Inference as i32);
    assert!(ENVLIGHT_ERR_INVALID_HANDLE == Status::InvalidHandle as i32);
    assert!(ENVLIGHT_ERR_IO == Status::Io as i32);
    assert!(ENVLIGHT_ERR_PANIC == Status::Panic as i32);
};

/// Number of floats in a packed SH27 array: `sh[c*9 + i]`, channel c ∈ {R,G,B}, basis i ∈ 0..9.
pub const ENVLIGHT_SH_FLOATS: u32 = 27;

/// `envlight_config.method`: the CNN (ONNX Runtime); needs a model (embedded or `model_path`).
pub const ENVLIGHT_METHOD_CNN: u32 = 0;
/// `envlight_config.method`: the model-free classical estimator (visible-frame projection).
pub const ENVLIGHT_METHOD_CLASSICAL: u32 = 1;

/// `envlight_frame.format`: 4 bytes per pixel, R, G, B, A (alpha ignored).
pub const ENVLIGHT_FORMAT_RGBA8: u32 = 0;
/// `envlight_frame.format`: 4 bytes per pixel, B, G, R, A (alpha ignored).
pub const ENVLIGHT_FORMAT_BGRA8: u32 = 1;
/// `envlight_frame.format`: 3 bytes per pixel, R, G, B.
pub const ENVLIGHT_FORMAT_RGB8: u32 = 2;

/// `envlight_frame.origin`: the first row in memory is the top of the image.
pub const ENVLIGHT_ORIGIN_TOP_LEFT: u32 = 0;
/// `envlight_frame.origin`: the first row in memory is the bottom of the image (Unity textures).
pub const ENVLIGHT_ORIGIN_BOTTOM_LEFT: u32 = 1;

/// `envlight_frame.encoding`: 8-bit values are sRGB-encoded (ordinary camera frames).
pub const ENVLIGHT_ENCODING_SRGB: u32 = 0;
/// `envlight_frame.encoding`: 8-bit values are linear.
pub const ENVLIGHT_ENCODING_LINEAR: u32 = 1;

// ---------------------------------------------------------------------------------------------
// C structs
// ---------------------------------------------------------------------------------------------

/// Configuration of an estimator. Always initialise it with `envlight_config_default()` and then
/// change fields, so that new fields added later get their defaults.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct envlight_config {
    /// `ENVLIGHT_METHOD_CNN` or `ENVLIGHT_METHOD_CLASSICAL`. Default: CNN when the library embeds a
    /// model, else classical.
    pub method: u32,
    /// Path of an `.onnx` model file (NUL-terminated, borrowed only during
    /// `envlight_estimator_new`; UTF-8 on Windows), or NULL for the model embedded in the library.
    /// Default NULL.
    pub model_path: *const c_char,
    /// Path of ONNX Runtime (`libonnxruntime.so`, `.dylib` on Apple, `onnxruntime.dll` on Windows;
    /// NUL-terminated, borrowed only during `envlight_estimator_new`; UTF-8 on Windows), tried
    /// first; NULL = lookup order `ENVLIGHT_ORT_PATH`, next to the envlight library, system.
    /// Default NULL.
    pub runtime_path: *const c_char,
    /// ONNX Runtime intra-op threads, ≥ 1. Default 1.
    pub intra_op_threads: u32,
    /// Horizontal field of view of the camera in degrees, used by the classical estimator.
    /// Default 75.
    pub hfov_deg: f32,
    /// Temporal smoothing half-life in seconds (0 = off). Default 0.
    pub smoothing_half_life_s: f32,
    /// 1 = apply the deringing window (irradiance ≥ 0), 0 = off. Other values are invalid.
    /// Default 1.
    pub dering: u32,
    /// 1 = if ONNX Runtime or the model cannot be loaded, use the classical estimator and report
    /// `ENVLIGHT_OK_FALLBACK`; 0 = fail instead. Other values are invalid. Default 1.
    pub fallback_to_classical: u32,
}

/// A frame descriptor. The pixels are borrowed for the duration of the call only.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct envlight_frame {
    /// First byte of the first row in memory. Must not be NULL.
    pub data: *const u8,
    /// Number of readable bytes at `data`; at least `stride × (height − 1) + width × bpp`.
    pub data_len: usize,
    /// Width in pixels, 16..=8192.
    pub width: u32,
    /// Height in pixels, 16..=8192.
    pub height: u32,
    /// Bytes from one row to the next; 0 = tightly packed (width × bpp).
    pub stride_bytes: usize,
    /// `ENVLIGHT_FORMAT_*`.
    pub format: u32,
    /// `ENVLIGHT_ORIGIN_*`.
    pub origin: u32,
    /// `ENVLIGHT_ENCODING_*`.
    pub encoding: u32,
}

/// The result of `envlight_estimate`. All SH arrays follow the SH contract (`sh[c*9 + i]`,
/// radiance, Unity axes). "World" means the frame given by the orientation; when no orientation
/// is passed, world = camera.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct envlight_result {
    /// Radiance SH27 in camera space (+x right, +y up, +z forward), after smoothing/deringing.
    pub sh_camera: [f32; 27],
    /// `sh_camera` rotated by the orientation (camera-to-world), i.e. `result(w) = f(q⁻¹ w)`.
    pub sh_world: [f32; 27],
    /// Unit vector toward the dominant light, world space.
    pub light_direction: [f32; 3],
    /// RGB intensity of the dominant light (radiance × solid angle, contract units).
    pub light_color: [f32; 3],
    /// World-space SH27 remainder after removing the dominant light.
    pub ambient_world: [f32; 27],
    /// 1 when the classical estimator was used because the CNN / ONNX Runtime was unavailable.
    pub used_fallback: u32,
}

/// An estimator (opaque). Create with `envlight_estimator_new`, free with
/// `envlight_estimator_free`. One handle may be used from several threads at once.
pub struct envlight_estimator {
    _private: [u8; 0],
}

/// What an `envlight_estimator*` really points to. `magic` comes first so that it can be read
/// (and checked) before the rest of the struct is trusted.
#[repr(C)]
struct Handle {
    magic: u64,
    estimator: Estimator,
}

const MAGIC_LIVE: u64 = u64::from_le_bytes(*b"envlEst1");
const MAGIC_DEAD: u64 = u64::from_le_bytes(*b"envlDEAD");

// ---------------------------------------------------------------------------------------------
// Boundary machinery: last error, panic boundary, null checks, checked reads and writes.
// ---------------------------------------------------------------------------------------------

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: String) {
    let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
    // `try_with`: during thread teardown the slot may be gone; the status code still reports.
    let _ = LAST_ERROR.try_with(|e| *e.borrow_mut() = message);
}

fn clear_last_error() {
    let _ = LAST_ERROR.try_with(|e| {
        if !e.borrow().as_bytes().is_empty() {
            *e.borrow_mut() = CString::default();
        }
    });
}

/// Runs `body`, converting its `Result` (or a panic) into a status code and the last error.
fn boundary(body: impl FnOnce() -> Result<Status, Error>) -> i32 {
    clear_last_error();
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(status)) => status as i32,
        Ok(Err(e)) => {
            let code = e.status as i32;
            set_last_error(e.to_string());
            code
        }
        Err(payload) => {
            let e = Error::from_panic(payload.as_ref());
            set_last_error(e.to_string());
            // Dropping a panic payload can itself panic; never let that unwind into C.
            let _ = catch_unwind(AssertUnwindSafe(move || drop(payload)));
            ENVLIGHT_ERR_PANIC
        }
    }
}

/// Wraps the body of every `extern "C"` function: the body evaluates to
/// `Result<Status, Error>`; panics become `ENVLIGHT_ERR_PANIC`; errors set the last error.
macro_rules! ffi_panic_boundary {
    ($($body:tt)*) => {
        boundary(move || { $($body)* })
    };
}

/// `check_null!(a, b)`: returns `ENVLIGHT_ERR_NULL_POINTER` naming the first null argument.
macro_rules! check_null {
    ($($p:ident),+ $(,)?) => {
        $( if $p.is_null() { return Err(Error::null_pointer(stringify!($p))); } )+
    };
}

/// Reads `N` floats (unaligned reads are fine, so is aliasing with an output).
///
/// Safety: `p` is non-null and points to `N` readable floats.
unsafe fn read_floats<const N: usize>(p: *const f32) -> [f32; N] {
    std::ptr::read_unaligned(p as *const [f32; N])
}

/// Safety: `p` is non-null and points to `N` writable floats.
unsafe fn write_floats<const N: usize>(p: *mut f32, v: [f32; N]) {
    std::ptr::write_unaligned(p as *mut [f32; N], v)
}

fn finite<const N: usize>(v: &[f32; N]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Reads and checks an input SH27.
///
/// Safety: `p` is non-null and points to 27 readable floats.
unsafe fn read_sh(p: *const f32, what: &str) -> Result<ShCoefficients, Error> {
    let v: [f32; 27] = read_floats(p);
    if !finite(&v) {
        return Err(Error::non_finite(what));
    }
    Ok(ShCoefficients::from_packed(&v))
}

/// Results must be finite: huge finite inputs can overflow float32 in a sum.
fn checked_out<const N: usize>(v: [f32; N], what: &str) -> Result<[f32; N], Error> {
    if finite(&v) {
        Ok(v)
    } else {
        Err(Error::new(
            Status::NonFinite,
            format!("{what} would not be finite (inputs too large for float32)"),
        ))
    }
}

/// Normalises a finite, non-zero vector in f64 (so that huge or tiny components still work).
fn unit_f64<const N: usize>(v: [f32; N], what: &str) -> Result<[f32; N], Error> {
    if !finite(&v) {
        return Err(Error::non_finite(what));
    }
    let len = v.iter().map(|&x| f64::from(x) * f64::from(x)).sum::<f64>().sqrt();
    if len == 0.0 || !len.is_finite() {
        return Err(Error::invalid_argument(format!("{what} has zero length")));
    }
    Ok(v.map(|x| (f64::from(x) / len) as f32))
}

fn unit_quat(v: [f32; 4], what: &str) -> Result<Quat, Error> {
    unit_f64(v, what).map(Quat::from_array)
}

fn unit_vec3(v: [f32; 3], what: &str) -> Result<Vec3, Error> {
    unit_f64(v, what).map(Vec3::from_array)
}

fn bool_field(v: u32, what: &str) -> Result<bool, Error> {
    match v {
        0 => Ok(false),
        1 => Ok(true),
        _ => Err(Error::invalid_argument(format!("{what} is {v}; must be 0 or 1"))),
    }
}

/// Safety: `p` is null or a NUL-terminated string.
unsafe fn optional_path(p: *const c_char, what: &str) -> Result<Option<PathBuf>, Error> {
    if p.is_null() {
        return Ok(None);
    }
    let bytes = CStr::from_ptr(p).to_bytes();
    if bytes.is_empty() {
        return Err(Error::invalid_argument(format!("{what} is an empty string (use NULL)")));
    }
    path_from_c(bytes, what).map(Some)
}

/// A C path string as a `PathBuf`: the bytes as they are on Unix (paths are byte strings there);
/// UTF-8 on Windows, whose native paths are UTF-16 (invalid UTF-8 is an error, not a lossy guess).
fn path_from_c(bytes: &[u8], what: &str) -> Result<PathBuf, Error> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let _ = what;
        Ok(PathBuf::from(std::ffi::OsStr::from_bytes(bytes)))
    }
    #[cfg(not(unix))]
    {
        std::str::from_utf8(bytes)
            .map(PathBuf::from)
            .map_err(|_| Error::invalid_argument(format!("{what} is not valid UTF-8")))
    }
}

/// Checks an estimator handle's magic before trusting it.
///
/// Safety: `p` is null or points to at least 8 readable bytes (a live handle, or memory the
/// caller owns); a freed handle is read only "where cheap" — see `envlight_estimator_free`.
unsafe fn handle<'a>(p: *const envlight_estimator) -> Result<&'a Handle, Error> {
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

fn method_to_c(m: Method) -> u32 {
    match m {
        Method::Cnn => ENVLIGHT_METHOD_CNN,
        Method::Classical => ENVLIGHT_METHOD_CLASSICAL,
    }
}

/// Safety: the string fields of `c` are null or NUL-terminated.
unsafe fn config_from_c(c: &envlight_config) -> Result<EstimatorConfig, Error> {
    let method = match c.method {
        ENVLIGHT_METHOD_CNN => Method::Cnn,
        ENVLIGHT_METHOD_CLASSICAL => Method::Classical,
        v => {
            return Err(Error::invalid_argument(format!(
                "config.method is {v}; must be ENVLIGHT_METHOD_CNN (0) or ENVLIGHT_METHOD_CLASSICAL (1)"
            )))
        }
    };
    if c.intra_op_threads == 0 {
        return Err(Error::invalid_argument("config.intra_op_threads must be at least 1"));
    }
    for (v, what) in
        [(c.hfov_deg, "config.hfov_deg"), (c.smoothing_half_life_s, "config.smoothing_half_life_s")]
    {
        if !v.is_finite() {
            return Err(Error::invalid_argument(format!("{what} is not finite")));
        }
    }
    let model = match optional_path(c.model_path, "config.model_path")? {
        None => ModelSource::Embedded,
        Some(p) => ModelSource::File(p),
    };
    Ok(EstimatorConfig {
        method,
        model,
        intra_op_threads: c.intra_op_threads as usize,
        runtime_path: optional_path(c.runtime_path, "config.runtime_path")?,
        hfov_deg: c.hfov_deg,
        smoothing_half_life_s: c.smoothing_half_life_s,
        dering: bool_field(c.dering, "config.dering")?,
        fallback_to_classical: bool_field(c.fallback_to_classical, "config.fallback_to_classical")?,
    })
}

/// Safety: `f.data` is null or points to `f.data_len` readable bytes.
unsafe fn frame_from_c(f: &envlight_frame) -> Result<Frame<'_>, Error> {
    if f.data.is_null() {
        return Err(Error::null_pointer("frame->data"));
    }
    let format = match f.format {
        ENVLIGHT_FORMAT_RGBA8 => PixelFormat::Rgba8,
        ENVLIGHT_FORMAT_BGRA8 => PixelFormat::Bgra8,
        ENVLIGHT_FORMAT_RGB8 => PixelFormat::Rgb8,
        v => {
            return Err(Error::invalid_argument(format!(
                "frame->format is {v}; not an ENVLIGHT_FORMAT_* value"
            )))
        }
    };
    let origin = match f.origin {
        ENVLIGHT_ORIGIN_TOP_LEFT => Origin::TopLeft,
        ENVLIGHT_ORIGIN_BOTTOM_LEFT => Origin::BottomLeft,
        v => {
            return Err(Error::invalid_argument(format!(
                "frame->origin is {v}; not an ENVLIGHT_ORIGIN_* value"
            )))
        }
    };
    let encoding = match f.encoding {
        ENVLIGHT_ENCODING_SRGB => Encoding::Srgb,
        ENVLIGHT_ENCODING_LINEAR => Encoding::Linear,
        v => {
            return Err(Error::invalid_argument(format!(
                "frame->encoding is {v}; not an ENVLIGHT_ENCODING_* value"
            )))
        }
    };
    // A slice may not exceed isize::MAX bytes; no real buffer does, so such a length is a bug.
    if f.data_len > isize::MAX as usize {
        return Err(Error::invalid_argument("frame->data_len exceeds PTRDIFF_MAX"));
    }
    let stride = if f.stride_bytes == 0 {
        (f.width as usize)
            .checked_mul(format.bytes_per_pixel())
            .ok_or_else(|| Error::size_overflow("width × bytes per pixel overflows"))?
    } else {
        f.stride_bytes
    };
    let data = std::slice::from_raw_parts(f.data, f.data_len);
    Frame::new(data, f.width, f.height, stride, format, origin, encoding)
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
// Library information
// ---------------------------------------------------------------------------------------------

/// The library version, e.g. `"0.1.0"`.
///
/// * Ownership: a static string owned by the library; never free it.
/// * Threading: any thread, any time.
/// * Never fails; does not touch the last error.
#[no_mangle]
pub extern "C" fn envlight_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// The message of the last error on the calling thread, or `""` when the last envlight call on
/// this thread succeeded (or there was none).
///
/// * Ownership: owned by the library; valid until the next envlight call on the same thread
///   (except `envlight_last_error_message`, `envlight_version` and `envlight_status_name`, which
///   leave it alone). Copy it if you need it longer. Never NULL.
/// * Threading: thread-local; each thread sees only its own last error.
/// * Never fails.
#[no_mangle]
pub extern "C" fn envlight_last_error_message() -> *const c_char {
    LAST_ERROR.try_with(|e| e.borrow().as_ptr()).unwrap_or(c"".as_ptr())
}

/// The C name of a status code, e.g. `"ENVLIGHT_ERR_INVALID_SIZE"`, or
/// `"ENVLIGHT_UNKNOWN_STATUS"` for a value that is not a status.
///
/// * Ownership: a static string owned by the library; never free it. Never NULL.
/// * Threading: any thread, any time.
/// * Never fails; does not touch the last error.
#[no_mangle]
pub extern "C" fn envlight_status_name(status: i32) -> *const c_char {
    static NAMES: OnceLock<Vec<CString>> = OnceLock::new();
    let lookup = || {
        let names = NAMES
            .get_or_init(|| Status::ALL.iter().map(|s| CString::new(s.name()).unwrap_or_default()).collect());
        Status::ALL.iter().position(|s| *s as i32 == status).map(|i| names[i].as_ptr())
    };
    catch_unwind(lookup).ok().flatten().unwrap_or(c"ENVLIGHT_UNKNOWN_STATUS".as_ptr())
}

// ---------------------------------------------------------------------------------------------
// One-call estimation
// ---------------------------------------------------------------------------------------------

/// Estimates the lighting of one frame as camera-space radiance SH27 (SH contract layout).
///
/// The frame is RGBA8, sRGB-encoded, top row first, tightly packed (`width × 4` bytes per row,
/// alpha ignored). A process-wide estimator with the default configuration is created on first
/// use: the CNN with the model embedded in the library when there is one, else the classical
/// estimator. **Until a trained model ships, the library embeds none and this function uses the
/// classical estimator** (`ENVLIGHT_OK`). No temporal smoothing; deringing on.
///
/// * Ownership: `rgba` (`width × height × 4` bytes) is borrowed for the call; `out27` is written
///   only on success.
/// * Nullability: `rgba` and `out27` must not be NULL.
/// * Threading: any thread; concurrent calls are safe (the shared estimator is created once,
///   under a lock, and is thread-safe).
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
        let sh = checked_out(est.sh_camera.to_packed(), "estimate")?;
        write_floats(out27, sh);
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

/// Fills `*out` with the default configuration (see the field docs of `envlight_config`).
///
/// * Ownership: `*out` is caller-owned; its string fields are set to NULL.
/// * Nullability: `out` must not be NULL.
/// * Threading: any thread.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_ERR_NULL_POINTER`; `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `out` points to a writable `envlight_config`.
#[no_mangle]
pub unsafe extern "C" fn envlight_config_default(out: *mut envlight_config) -> i32 {
    ffi_panic_boundary! {
        check_null!(out);
        let d = EstimatorConfig::default();
        let c = envlight_config {
            method: method_to_c(d.method),
            model_path: std::ptr::null(),
            runtime_path: std::ptr::null(),
            intra_op_threads: u32::try_from(d.intra_op_threads).unwrap_or(1),
            hfov_deg: d.hfov_deg,
            smoothing_half_life_s: d.smoothing_half_life_s,
            dering: u32::from(d.dering),
            fallback_to_classical: u32::from(d.fallback_to_classical),
        };
        std::ptr::write_unaligned(out, c);
        Ok(Status::Ok)
    }
}

/// Creates an estimator. Loading the CNN initialises ONNX Runtime (lookup order: `runtime_path`,
/// `ENVLIGHT_ORT_PATH`, next to the envlight library, the system) and the model; this is the slow
/// call, do it once.
///
/// * Ownership: `config` and its strings are borrowed for the call. On success `*out` receives a
///   new handle owned by the caller, to be released with `envlight_estimator_free`; on error
///   `*out` is untouched.
/// * Nullability: `config` may be NULL (= `envlight_config_default`); `out` must not be NULL.
/// * Threading: any thread; creating several estimators concurrently is safe.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_OK_FALLBACK` (the CNN could not be loaded and
///   `fallback_to_classical` is 1, so the estimator is classical); `ENVLIGHT_ERR_NULL_POINTER`;
///   `ENVLIGHT_ERR_INVALID_ARGUMENT` (method, dering or fallback flag out of range, threads 0,
///   non-finite or out-of-range hfov / half-life, empty path string);
///   `ENVLIGHT_ERR_RUNTIME_NOT_FOUND`, `ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE`,
///   `ENVLIGHT_ERR_MODEL_INVALID`, `ENVLIGHT_ERR_IO` (model file unreadable) — these four only with
///   method CNN and `fallback_to_classical` 0; `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `config` is NULL or a valid `envlight_config` whose string fields are NULL or NUL-terminated;
/// `out` points to a writable `envlight_estimator*`.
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
            config_from_c(&std::ptr::read_unaligned(config))?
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
///   `*out` is written only on success.
/// * Nullability: `estimator` non-NULL (else `ENVLIGHT_ERR_INVALID_HANDLE`); `frame`,
///   `frame->data` and `out` non-NULL; `orientation_xyzw` may be NULL (= identity, world = camera).
/// * Threading: any thread; one handle may be used by several threads at once (the session and
///   the smoothing state are each behind a lock; with smoothing on, concurrent callers share one
///   filter, so give it frames in timestamp order). Must not race with
///   `envlight_estimator_free` of the same handle.
/// * Returns `ENVLIGHT_OK`; `ENVLIGHT_OK_FALLBACK` (classical fallback in use);
///   `ENVLIGHT_ERR_INVALID_HANDLE` (NULL, freed where detectable, or foreign handle);
///   `ENVLIGHT_ERR_NULL_POINTER`; `ENVLIGHT_ERR_INVALID_ARGUMENT` (format, origin or encoding out
///   of range, zero-length orientation, `data_len` > PTRDIFF_MAX); `ENVLIGHT_ERR_NON_FINITE`
///   (orientation or timestamp ±inf); `ENVLIGHT_ERR_INVALID_SIZE`; `ENVLIGHT_ERR_INVALID_STRIDE`;
///   `ENVLIGHT_ERR_SIZE_OVERFLOW`; `ENVLIGHT_ERR_BUFFER_TOO_SMALL`; `ENVLIGHT_ERR_INFERENCE`;
///   `ENVLIGHT_ERR_PANIC`.
///
/// # Safety
/// `estimator` is NULL or a pointer obtained from `envlight_estimator_new` (a freed one is
/// detected where cheap; see `envlight_estimator_free`); `frame` points to a valid
/// `envlight_frame` whose `data` has `data_len` readable bytes; `orientation_xyzw` is NULL or
/// points to 4 floats; `out` points to a writable `envlight_result`.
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
        let orientation = if orientation_xyzw.is_null() {
            None
        } else {
            Some(unit_quat(read_floats(orientation_xyzw), "orientation_xyzw")?)
        };
        let timestamp = if timestamp_s.is_nan() {
            None
        } else if timestamp_s.is_infinite() {
            return Err(Error::non_finite("timestamp_s"));
        } else {
            Some(timestamp_s)
        };
        let desc = std::ptr::read_unaligned(frame);
        let frame = frame_from_c(&desc)?;
        let e = h.estimator.estimate(&frame, orientation, timestamp)?;
        let r = envlight_result {
            sh_camera: e.sh_camera.to_packed(),
            sh_world: e.sh_world.to_packed(),
            light_direction: e.dominant.direction.to_array(),
            light_color: e.dominant.color.to_array(),
            ambient_world: e.ambient.to_packed(),
            used_fallback: u32::from(e.used_fallback),
        };
        let all_finite = finite(&r.sh_camera)
            && finite(&r.sh_world)
            && finite(&r.light_direction)
            && finite(&r.light_color)
            && finite(&r.ambient_world);
        if !all_finite {
            return Err(Error::inference("the estimate is not finite"));
        }
        std::ptr::write_unaligned(out, r);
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

// ---------------------------------------------------------------------------------------------
// SH maths (pure functions of their inputs)
// ---------------------------------------------------------------------------------------------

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
        let q = unit_quat(read_floats(quat_xyzw), "quat_xyzw")?;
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
        let n = unit_vec3(read_floats(normal), "normal")?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panic_becomes_status_and_message() {
        let code = ffi_panic_boundary! {
            if ENVLIGHT_SH_FLOATS == 27 {
                panic!("deliberate test panic");
            }
            Ok(Status::Ok)
        };
        assert_eq!(code, ENVLIGHT_ERR_PANIC);
        let msg = unsafe { CStr::from_ptr(envlight_last_error_message()) }.to_string_lossy().into_owned();
        assert!(msg.contains("deliberate test panic"), "{msg}");
        // The next successful call clears it.
        let mut out = [0f32; 27];
        let inp = [0f32; 27];
        assert_eq!(unsafe { envlight_sh_to_unity(inp.as_ptr(), out.as_mut_ptr()) }, ENVLIGHT_OK);
        assert_eq!(unsafe { CStr::from_ptr(envlight_last_error_message()) }.to_bytes(), b"");
    }

    #[test]
    fn status_names_cover_every_status() {
        for s in Status::ALL {
            let name = unsafe { CStr::from_ptr(envlight_status_name(s as i32)) };
            assert_eq!(name.to_str().unwrap(), s.name());
        }
        let unknown = unsafe { CStr::from_ptr(envlight_status_name(12345)) };
        assert_eq!(unknown.to_bytes(), b"ENVLIGHT_UNKNOWN_STATUS");
    }

    #[test]
    fn version_matches_cargo() {
        let v = unsafe { CStr::from_ptr(envlight_version()) };
        assert_eq!(v.to_str().unwrap(), env!("CARGO_PKG_VERSION"));
    }

    #[test]
    fn null_and_foreign_handles_are_rejected() {
        assert_eq!(unsafe { envlight_estimator_reset(std::ptr::null()) }, ENVLIGHT_ERR_INVALID_HANDLE);
        let fake = [0u64; 8];
        let p = fake.as_ptr() as *const envlight_estimator;
        assert_eq!(unsafe { envlight_estimator_reset(p) }, ENVLIGHT_ERR_INVALID_HANDLE);
        let dead = [MAGIC_DEAD, 0, 0, 0];
        let p = dead.as_ptr() as *mut envlight_estimator;
        assert_eq!(unsafe { envlight_estimator_free(p) }, ENVLIGHT_ERR_INVALID_HANDLE);
        let msg = unsafe { CStr::from_ptr(envlight_last_error_message()) }.to_string_lossy().into_owned();
        assert!(msg.contains("already freed"), "{msg}");
        assert_eq!(unsafe { envlight_estimator_free(std::ptr::null_mut()) }, ENVLIGHT_OK);
    }

    #[test]
    fn unit_vectors_are_normalised_in_f64() {
        let q = unit_quat([0.0, 3e38, 0.0, 3e38], "q").unwrap();
        assert!((q.length() - 1.0).abs() < 1e-6);
        let n = unit_vec3([1e-40, 0.0, 0.0], "n").unwrap();
        assert_eq!(n, Vec3::X);
        assert_eq!(unit_vec3([0.0; 3], "n").unwrap_err().status, Status::InvalidArgument);
        assert_eq!(unit_vec3([f32::NAN, 0.0, 1.0], "n").unwrap_err().status, Status::NonFinite);
    }
}
