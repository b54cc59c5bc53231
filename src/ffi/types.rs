//! The C structs of the ABI and their conversion into validated Rust values: the C side passes
//! plain integers and raw pointers; everything past this file is typed and checked once
//! (`EstimatorConfig::validate`, `Frame::new`, [`crate::pose`]).
//!
//! Each struct begins with `struct_size` and has one field table (`caller_sized!`, the rule in
//! [`super::sized`]); a field appended in a later release goes at the end of the struct and of
//! its table, and takes the default of the value handed to [`super::sized::read`] when an older
//! caller's `struct_size` ends before it.

use std::ffi::{c_char, CStr};
use std::path::PathBuf;

use super::sized::{caller_sized, full_size, zeroed_with_size};
use crate::c_enum::CEnum;
use crate::error::Error;
use crate::estimator::{Estimate, EstimatorConfig, Method, ModelSource};
use crate::frame::{Encoding, Frame, Origin, PixelFormat};

/// Configuration of an estimator. Declare it with `ENVLIGHT_CONFIG_INIT` (which sets
/// `struct_size`), fill it with `envlight_config_default()` and then change fields:
///
/// ```c
/// envlight_config cfg = ENVLIGHT_CONFIG_INIT;
/// envlight_config_default(&cfg);
/// cfg.method = ENVLIGHT_METHOD_CLASSICAL;
/// ```
///
/// `struct_size` must reach the end of `hysteresis_exit` (the 1.0 minimum); every later field
/// (from `world_probe` on, and any field a later release appends) takes its default when it lies
/// past `struct_size`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct envlight_config {
    /// `sizeof(envlight_config)` as the caller's header declares it (see "STRUCT SIZES" at the
    /// top of this header). Set by `ENVLIGHT_CONFIG_INIT`; never written by the library.
    pub struct_size: u32,
    /// `ENVLIGHT_METHOD_CNN` or `ENVLIGHT_METHOD_CLASSICAL`. Default: CNN (the library embeds the
    /// shipped model; a build made without `model/envlight.onnx` defaults to classical).
    pub method: u32,
    /// Path of an `.onnx` model file (NUL-terminated, borrowed only during
    /// `envlight_estimator_new`; UTF-8 on Windows), or NULL for the model embedded in the library.
    /// Default NULL. The file must be a regular file of at most 64 MiB, self-contained (no ONNX
    /// external data), with an input of at most 1024×1024 (`ENVLIGHT_ERR_INVALID_ARGUMENT` /
    /// `ENVLIGHT_ERR_MODEL_INVALID`, see `envlight_estimator_new`).
    pub model_path: *const c_char,
    /// Absolute path of ONNX Runtime (`libonnxruntime.so`, `.dylib` on Apple, `onnxruntime.dll` on
    /// Windows; NUL-terminated, borrowed only during `envlight_estimator_new`; UTF-8 on Windows).
    /// Default NULL. A relative path is `ENVLIGHT_ERR_INVALID_ARGUMENT`. Only absolute paths are
    /// loaded, each resolved once (symbolic links followed) to the file that is opened, in this
    /// order, the first that exists winning:
    ///   1. `runtime_path`, when not NULL (if it does not load, that is the error);
    ///   2. the environment variable `ENVLIGHT_ORT_PATH`, when set and non-empty: the absolute path
    ///      of the library or of a directory holding it (relative: `ENVLIGHT_ERR_RUNTIME_NOT_FOUND`;
    ///      if it does not load, that is the error);
    ///   3. the library file name in the directory of the file holding envlight's code (the
    ///      envlight `.so` / `.dll` / `.dylib`, or the executable when envlight is linked
    ///      statically);
    ///   4. only when `runtime_search_system` is 1: the platform loader's search for the file name
    ///      (`dlopen` search on Unix; on Windows `LoadLibraryExW` with
    ///      `LOAD_LIBRARY_SEARCH_DEFAULT_DIRS`: application directory, System32, `AddDllDirectory`
    ///      directories).
    ///
    /// The working directory, the executable's directory (unless it holds envlight's code) and
    /// `PATH` are never searched. The loaded module is checked to be the chosen file and to offer
    /// the ONNX Runtime API version envlight needs. One runtime serves the whole process: once one
    /// is loaded, a `runtime_path` naming another file is `ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE` (or the
    /// classical fallback) and that file is not loaded.
    pub runtime_path: *const c_char,
    /// ONNX Runtime intra-op threads, 1..=64 (`ENVLIGHT_ERR_INVALID_ARGUMENT` outside). Default 1.
    /// n threads work on one inference: the calling thread and n − 1 threads of the estimator's
    /// ONNX Runtime pool. Those pool threads come from one budget for the whole process: all live
    /// CNN estimators together hold at most 63 (as many as one estimator at 64); an estimator
    /// created while the budget is short gets the pool threads that are left (down to none, i.e.
    /// it runs on its caller's thread alone, as with 1), and freeing an estimator returns its
    /// threads. With the default 1, envlight starts no thread.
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
    /// Hysteresis of the (smoothed) estimate: a settled estimate holds still until it would change
    /// by more than this fraction (relative L2 change of the 27 coefficients), then follows until
    /// its change per frame falls under `hysteresis_exit`. Finite, ≥ 0; 0 = off. Applies to calls
    /// with a timestamp. Default 0 (Unity's package uses 0.04).
    pub hysteresis_enter: f32,
    /// See `hysteresis_enter`; finite, 0 ≤ `hysteresis_exit` ≤ `hysteresis_enter`. Default 0
    /// (Unity's package uses 0.01).
    pub hysteresis_exit: f32,
    /// 1 = fuse the frames passed to `envlight_estimate` **with an orientation** into a
    /// world-space light probe: a cube map of the room's radiance built from every frame (each
    /// pixel along its world direction through a pinhole camera with `hfov_deg`, square pixels,
    /// principal point at the image centre), clipped light sources restored, every frame brought
    /// to one exposure, the CNN filling the directions not seen yet, changes of scene detected
    /// from disagreeing pixels; the result is then that probe in the current frame's units and
    /// camera (`coverage`, `frames_fused` report it). 0 = every frame is estimated alone. Frames
    /// without an orientation are always estimated alone and leave the probe untouched;
    /// `envlight_estimator_reset` clears it. Other values are `ENVLIGHT_ERR_INVALID_ARGUMENT`.
    /// Default 1.
    pub world_probe: u32,
    /// 1 = end the ONNX Runtime search (see `runtime_path`) with the platform loader's own library
    /// search; 0 = never use it. Other values are invalid. Default 0.
    pub runtime_search_system: u32,
    /// Unused (the tail padding of the 1.0 and 1.1 struct, which such a caller's `struct_size`
    /// covers, so no field may live there); ignored by the library. (Since 1.2.)
    pub reserved0: u32,
    /// 1 = with `world_probe`, run the CNN on every frame that comes with an orientation (for
    /// evaluation, or hosts that want it); 0 = run it only when the probe's schedule says it can
    /// change the answer: the first frame after a reset, a gap or a pose jump, a view that shows
    /// much the probe's prior has not seen, evidence of a change of scene, and otherwise at least
    /// one frame in 16 (the other frames are fused from their pixels alone; `cnn_ran` reports
    /// it). With 0, since 1.2.3, a frame whose view the probe's map already holds may also be
    /// *tracked*, at most every other frame: fused without the hidden-light model, its texels with
    /// a clipped pixel left to the next full frame (a frame that disagrees with the map is fused
    /// in full); 1 turns that off too. Other values are `ENVLIGHT_ERR_INVALID_ARGUMENT`. Default 0
    /// since 1.2.2 (1 in 1.2.0 and 1.2.1), also for a caller whose `struct_size` ends before this
    /// field: on validation turns the schedule runs the CNN on 20–48% of a head turn's frames and
    /// 6% of a still camera's, within 3% of the accuracy of 1 (README, "The CNN's schedule").
    /// (Since 1.2.)
    pub cnn_every_frame: u32,
}

/// A frame descriptor. The pixels are borrowed for the duration of the call only. Declare it
/// with `ENVLIGHT_FRAME_INIT` (which sets `struct_size` and zeroes the rest):
///
/// ```c
/// envlight_frame f = ENVLIGHT_FRAME_INIT;
/// f.data = pixels; f.data_len = len; f.width = w; f.height = h;
/// f.format = ENVLIGHT_FORMAT_BGRA8; f.origin = ENVLIGHT_ORIGIN_BOTTOM_LEFT;
/// ```
///
/// `struct_size` must reach the end of `encoding` (the 1.0 minimum); `exposure`, and any field a
/// later release appends, takes its default when it lies past `struct_size`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct envlight_frame {
    /// `sizeof(envlight_frame)` as the caller's header declares it. Set by `ENVLIGHT_FRAME_INIT`.
    pub struct_size: u32,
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
    /// This frame's relative exposure, when the platform reports one (ARCore/ARKit/Quest camera
    /// metadata: exposure time × gain): linear pixel value = scene radiance × `exposure`, in any
    /// unit that stays the same from frame to frame (only ratios matter). Used by the world probe
    /// to bring frames to one exposure; otherwise the probe estimates the ratio from the overlap
    /// with what it has seen. 0 or NaN = unknown (estimated); negative is
    /// `ENVLIGHT_ERR_INVALID_ARGUMENT`, ±inf `ENVLIGHT_ERR_NON_FINITE`. Set it to 0 when unknown.
    /// Default (past `struct_size`): 0.
    pub exposure: f32,
}

/// The result of `envlight_estimate`. All SH arrays follow the SH contract (`sh[c*9 + i]`,
/// radiance, Unity axes). "World" means the frame given by the orientation; when no orientation
/// is passed, world = camera. Declare it with `ENVLIGHT_RESULT_INIT`:
///
/// ```c
/// envlight_result r = ENVLIGHT_RESULT_INIT;
/// int32_t s = envlight_estimate(est, &f, q, t, &r);
/// ```
///
/// `struct_size` must reach the end of `used_fallback` (the 1.0 minimum); the library writes
/// only the fields within `struct_size` (`coverage`, `frames_fused`, `cnn_ran` and any field a later release
/// appends are left alone when they lie past it).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct envlight_result {
    /// `sizeof(envlight_result)` as the caller's header declares it. Set by
    /// `ENVLIGHT_RESULT_INIT`; never written by the library.
    pub struct_size: u32,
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
    /// Fraction of the sphere's solid angle the world probe has seen, 0..1 (0 when the frame was
    /// estimated alone: no orientation, or `world_probe` 0).
    pub coverage: f32,
    /// Frames fused into the world probe since it last started: after `envlight_estimator_reset`
    /// or after it detected a new scene (0 when the frame was estimated alone).
    pub frames_fused: u32,
    /// 1 when the CNN (or the classical estimator standing in for it) ran for this frame; 0 when
    /// the world probe fused the frame from its pixels alone (see `cnn_every_frame`). Always 1
    /// for a frame estimated alone. (Since 1.2.)
    pub cnn_ran: u32,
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

caller_sized!(envlight_config, "ENVLIGHT_CONFIG_INIT", required through hysteresis_exit, [
    method, model_path, runtime_path, intra_op_threads, hfov_deg, smoothing_half_life_s, dering,
    fallback_to_classical, hysteresis_enter, hysteresis_exit, world_probe, runtime_search_system,
    reserved0, cnn_every_frame,
]);
caller_sized!(envlight_frame, "ENVLIGHT_FRAME_INIT", required through encoding, [
    data, data_len, width, height, stride_bytes, format, origin, encoding, exposure,
]);
caller_sized!(envlight_result, "ENVLIGHT_RESULT_INIT", required through used_fallback, [
    sh_camera, sh_world, light_direction, light_color, ambient_world, used_fallback, coverage,
    frames_fused, cnn_ran,
]);

impl envlight_config {
    /// All zero but `struct_size`, like `ENVLIGHT_CONFIG_INIT` (for Rust callers of the C ABI).
    pub fn sized() -> Self {
        zeroed_with_size()
    }

    /// The C view of a configuration (string fields NULL: only defaults are written this way).
    pub(super) fn from_rust(d: &EstimatorConfig) -> Self {
        envlight_config {
            struct_size: full_size::<Self>(),
            method: d.method as u32,
            model_path: std::ptr::null(),
            runtime_path: std::ptr::null(),
            intra_op_threads: u32::try_from(d.intra_op_threads).unwrap_or(u32::MAX),
            hfov_deg: d.hfov_deg,
            smoothing_half_life_s: d.smoothing_half_life_s,
            dering: u32::from(d.dering),
            fallback_to_classical: u32::from(d.fallback_to_classical),
            hysteresis_enter: d.hysteresis_enter,
            hysteresis_exit: d.hysteresis_exit,
            world_probe: u32::from(d.world_probe),
            runtime_search_system: u32::from(d.runtime_search_system),
            reserved0: 0,
            cnn_every_frame: u32::from(d.cnn_every_frame),
        }
    }

    /// Converts the C fields (enum codes, 0/1 flags, path strings); the numeric fields are
    /// checked by [`EstimatorConfig::validate`] when the estimator is built.
    ///
    /// Safety: the string fields are null or NUL-terminated.
    pub(super) unsafe fn as_config(&self) -> Result<EstimatorConfig, Error> {
        let model = match optional_path(self.model_path, "config.model_path")? {
            None => ModelSource::Embedded,
            Some(p) => ModelSource::File(p),
        };
        Ok(EstimatorConfig {
            method: Method::from_c(self.method.into())?,
            model,
            intra_op_threads: self.intra_op_threads as usize,
            runtime_path: optional_path(self.runtime_path, "config.runtime_path")?,
            hfov_deg: self.hfov_deg,
            smoothing_half_life_s: self.smoothing_half_life_s,
            dering: bool_field(self.dering, "config.dering")?,
            fallback_to_classical: bool_field(self.fallback_to_classical, "config.fallback_to_classical")?,
            hysteresis_enter: self.hysteresis_enter,
            hysteresis_exit: self.hysteresis_exit,
            world_probe: bool_field(self.world_probe, "config.world_probe")?,
            runtime_search_system: bool_field(self.runtime_search_system, "config.runtime_search_system")?,
            cnn_every_frame: bool_field(self.cnn_every_frame, "config.cnn_every_frame")?,
        })
    }
}

impl envlight_frame {
    /// All zero but `struct_size`, like `ENVLIGHT_FRAME_INIT`.
    pub fn sized() -> Self {
        zeroed_with_size()
    }

    /// Validates the descriptor into a [`Frame`] over the caller's pixels.
    ///
    /// Safety: `data` is null or points to `data_len` readable bytes that outlive the frame.
    pub(super) unsafe fn as_frame(&self) -> Result<Frame<'_>, Error> {
        if self.data.is_null() {
            return Err(Error::null_pointer("frame->data"));
        }
        let format = PixelFormat::from_c(self.format.into())?;
        let origin = Origin::from_c(self.origin.into())?;
        let encoding = Encoding::from_c(self.encoding.into())?;
        // A slice may not exceed isize::MAX bytes; no real buffer does, so such a length is a bug.
        if self.data_len > isize::MAX as usize {
            return Err(Error::invalid_argument("frame->data_len exceeds PTRDIFF_MAX"));
        }
        let stride = if self.stride_bytes == 0 {
            (self.width as usize)
                .checked_mul(format.bytes_per_pixel())
                .ok_or_else(|| Error::size_overflow("width × bytes per pixel overflows"))?
        } else {
            self.stride_bytes
        };
        let data = std::slice::from_raw_parts(self.data, self.data_len);
        // 0 and NaN mean "unknown"; `with_exposure` rejects the rest of the invalid values.
        let exposure = (self.exposure != 0.0 && !self.exposure.is_nan()).then_some(self.exposure);
        Frame::new(data, self.width, self.height, stride, format, origin, encoding)?.with_exposure(exposure)
    }
}

impl envlight_result {
    /// All zero but `struct_size`, like `ENVLIGHT_RESULT_INIT`.
    pub fn sized() -> Self {
        zeroed_with_size()
    }
}

impl From<&Estimate> for envlight_result {
    fn from(e: &Estimate) -> Self {
        envlight_result {
            struct_size: full_size::<Self>(),
            sh_camera: e.sh_camera.to_packed(),
            sh_world: e.sh_world.to_packed(),
            light_direction: e.dominant.direction.to_array(),
            light_color: e.dominant.color.to_array(),
            ambient_world: e.ambient.to_packed(),
            used_fallback: u32::from(e.used_fallback),
            coverage: e.coverage,
            frames_fused: e.frames_fused,
            cnn_ran: u32::from(e.cnn_ran),
        }
    }
}
