//! The one status enum of envlight and the error type that carries it.
//!
//! [`Status`] is `#[repr(i32)]` and mirrors the C enum `envlight_status` value for value (see
//! `docs/DESIGN.md`): 0 is success, positive values are success with a note (outputs were
//! written), negative values are errors (outputs untouched). Every fallible function of the crate
//! returns [`Error`], which pairs a status with a readable message; the FFI layer stores that
//! message in the thread-local "last error".

use std::fmt;

use crate::c_enum::{c_enum, CEnum, UnknownValue};

c_enum! {
    /// Status codes shared by the Rust API and the C ABI (`envlight_status`, `int32_t`).
    pub enum Status: i32, c_field "envlight_status", prefix "ENVLIGHT_" {
        /// Success.
        Ok = 0, "OK";
        /// Success, but the classical estimator was used because the CNN or ONNX Runtime was unavailable.
        OkFallback = 1, "OK_FALLBACK";
        /// A required pointer was null.
        NullPointer = -1, "ERR_NULL_POINTER";
        /// An enum value out of range, a bad config field, a struct_size below the struct's minimum, a zero-length quaternion, normal or direction.
        InvalidArgument = -2, "ERR_INVALID_ARGUMENT";
        /// Frame width or height under 16 or over 8192, a bad panorama size, a direction count of 0 or over ENVLIGHT_RADIANCE_MAX_DIRECTIONS, or a cube-map face size that is not a power of two up to ENVLIGHT_CUBEMAP_MAX_FACE_SIZE.
        InvalidSize = -3, "ERR_INVALID_SIZE";
        /// Row stride smaller than width x bytes per pixel.
        InvalidStride = -4, "ERR_INVALID_STRIDE";
        /// width x height x bytes per pixel or stride x height overflows size_t.
        SizeOverflow = -5, "ERR_SIZE_OVERFLOW";
        /// The frame buffer is shorter than stride x (height - 1) + width x bytes per pixel, or a cube-map buffer shorter than envlight_cubemap_size says.
        BufferTooSmall = -6, "ERR_BUFFER_TOO_SMALL";
        /// A float input (SH, quaternion, normal, timestamp) is NaN or infinite, or a result would be.
        NonFinite = -7, "ERR_NON_FINITE";
        /// ONNX Runtime could not be found or loaded.
        RuntimeNotFound = -8, "ERR_RUNTIME_NOT_FOUND";
        /// ONNX Runtime was found but its API version is too old.
        RuntimeIncompatible = -9, "ERR_RUNTIME_INCOMPATIBLE";
        /// Model bytes or file unreadable as ONNX, or wrong input/output names or shapes.
        ModelInvalid = -10, "ERR_MODEL_INVALID";
        /// ONNX Runtime failed during inference, or the model produced non-finite output.
        Inference = -11, "ERR_INFERENCE";
        /// Null handle, or a handle whose magic field says it was freed or is not an envlight estimator.
        InvalidHandle = -12, "ERR_INVALID_HANDLE";
        /// A file could not be read.
        Io = -13, "ERR_IO";
        /// A Rust panic was caught at the API boundary (a bug in envlight; please report it).
        Panic = -14, "ERR_PANIC";
        /// The estimator holds no world probe: no frame with an orientation since it was created or reset, or world_probe is 0.
        NoProbe = -15, "ERR_NO_PROBE";
    }
}

impl Status {
    /// Every status, in declaration order (for exhaustive tests and generated docs).
    pub const ALL: &'static [Status] = <Status as CEnum>::ALL;

    /// The numeric code (the C enum value).
    pub fn code(self) -> i32 {
        self as i32
    }

    /// The status for a numeric code, `None` when no status has that value.
    pub fn from_code(code: i32) -> Option<Status> {
        <Status as CEnum>::from_code(code.into())
    }

    /// True for `Ok` and the positive "success with a note" codes.
    pub fn is_success(self) -> bool {
        self.code() >= 0
    }

    /// The C name of the status, e.g. `ENVLIGHT_ERR_INVALID_SIZE`.
    pub fn name(self) -> &'static str {
        self.c_name()
    }

    /// A one-line, generic description of the status (the specific message lives in [`Error`]);
    /// the same sentence documents the constant in the C header.
    pub fn message(self) -> &'static str {
        self.doc().trim()
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An error: a [`Status`] plus a specific, human-readable message.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message} ({status})")]
pub struct Error {
    pub status: Status,
    pub message: String,
}

/// One constructor per status whose message is the caller's: `Error::io("...")` etc.
macro_rules! constructors {
    ($($name:ident => $status:ident),* $(,)?) => {
        $(
            #[doc = concat!("An `", stringify!($status), "` error with `message`.")]
            pub fn $name(message: impl Into<String>) -> Self {
                Self::new(Status::$status, message)
            }
        )*
    };
}

impl Error {
    constructors! {
        invalid_argument => InvalidArgument,
        invalid_size => InvalidSize,
        invalid_stride => InvalidStride,
        size_overflow => SizeOverflow,
        buffer_too_small => BufferTooSmall,
        runtime_not_found => RuntimeNotFound,
        runtime_incompatible => RuntimeIncompatible,
        model_invalid => ModelInvalid,
        inference => Inference,
        invalid_handle => InvalidHandle,
        io => Io,
        panic => Panic,
        no_probe => NoProbe,
    }

    pub fn new(status: Status, message: impl Into<String>) -> Self {
        Error { status, message: message.into() }
    }
    pub fn null_pointer(what: &str) -> Self {
        Self::new(Status::NullPointer, format!("{what} is null"))
    }
    pub fn non_finite(what: &str) -> Self {
        Self::new(Status::NonFinite, format!("{what} contains NaN or infinity"))
    }
    /// An I/O failure on a named file: "`what` `path`: `e`" (e.g. "cannot read model.onnx: ...").
    pub fn io_at(what: &str, path: &std::path::Path, e: std::io::Error) -> Self {
        Self::io(format!("{what} {}: {e}", path.display()))
    }
    /// An error from a caught panic payload (`catch_unwind`'s `Err`).
    pub fn from_panic(payload: &(dyn std::any::Any + Send)) -> Self {
        let what = if let Some(s) = payload.downcast_ref::<&str>() {
            (*s).to_string()
        } else if let Some(s) = payload.downcast_ref::<String>() {
            s.clone()
        } else {
            "unknown panic payload".to_string()
        };
        Self::panic(format!("internal error (panic caught): {what}"))
    }
    /// The numeric status code.
    pub fn code(&self) -> i32 {
        self.status.code()
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::io(e.to_string())
    }
}

/// A C enum field with a value no variant has is `InvalidArgument`.
impl From<UnknownValue> for Error {
    fn from(e: UnknownValue) -> Self {
        Error::invalid_argument(e.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_follow_the_abi_rules() {
        // The values themselves are pinned by the checked-in header (tests/header.rs) and the C
        // harness; here, the rules every status obeys.
        let mut codes: Vec<i32> = Status::ALL.iter().map(|s| s.code()).collect();
        codes.sort_unstable();
        codes.dedup();
        assert_eq!(codes.len(), Status::ALL.len(), "two statuses share a value");
        assert_eq!(Status::Ok.code(), 0);
        for &s in Status::ALL {
            let name = s.name();
            assert_eq!(Status::from_code(s.code()), Some(s));
            assert_eq!(s.is_success(), s.code() >= 0);
            // Errors are named ENVLIGHT_ERR_*, successes ENVLIGHT_OK*.
            let prefix = if s.is_success() { "ENVLIGHT_OK" } else { "ENVLIGHT_ERR_" };
            assert!(name.starts_with(prefix), "{name}");
            assert!(!s.message().is_empty() && !s.message().contains('\n'), "{name}");
        }
        assert_eq!(Status::from_code(2), None);
        assert_eq!(Status::from_code(-16), None);
    }

    #[test]
    fn error_display_and_panic_payloads() {
        let e = Error::invalid_size("width 15 is under 16");
        assert_eq!(e.status, Status::InvalidSize);
        assert_eq!(e.to_string(), "width 15 is under 16 (ENVLIGHT_ERR_INVALID_SIZE)");
        let p = std::panic::catch_unwind(|| panic!("boom {}", 1)).unwrap_err();
        let e = Error::from_panic(p.as_ref());
        assert_eq!(e.status, Status::Panic);
        assert!(e.message.contains("boom 1"), "{}", e.message);
        let io: Error = std::io::Error::new(std::io::ErrorKind::NotFound, "nope").into();
        assert_eq!(io.status, Status::Io);
    }
}
