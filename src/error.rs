//! The one status enum of envlight and the error type that carries it.
//!
//! [`Status`] is `#[repr(i32)]` and mirrors the C enum `envlight_status` value for value (see
//! `docs/DESIGN.md`): 0 is success, positive values are success with a note (outputs were
//! written), negative values are errors (outputs untouched). Every fallible function of the crate
//! returns [`Error`], which pairs a status with a readable message; the FFI layer stores that
//! message in the thread-local "last error".

use std::fmt;

/// Status codes shared by the Rust API and the C ABI (`envlight_status`, `int32_t`).
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Status {
    /// Success.
    Ok = 0,
    /// Success, but the classical estimator was used because the CNN / ONNX Runtime was unavailable.
    OkFallback = 1,
    /// A required pointer was null.
    NullPointer = -1,
    /// An enum value out of range, a bad config field, NaN where a finite number is required.
    InvalidArgument = -2,
    /// Width/height under 16 or over 8192 (frames), or a bad panorama size.
    InvalidSize = -3,
    /// Stride smaller than width × bytes per pixel.
    InvalidStride = -4,
    /// width × height × bpp or stride × height overflows.
    SizeOverflow = -5,
    /// The frame buffer is shorter than stride × (height − 1) + width × bpp.
    BufferTooSmall = -6,
    /// A float input (SH, quaternion, normal) is NaN or infinite.
    NonFinite = -7,
    /// ONNX Runtime could not be found or loaded.
    RuntimeNotFound = -8,
    /// ONNX Runtime was found but its API version is too old.
    RuntimeIncompatible = -9,
    /// Model bytes/file unreadable, or wrong input/output names or shapes.
    ModelInvalid = -10,
    /// ONNX Runtime failed during `run`, or the model produced non-finite output.
    Inference = -11,
    /// Null handle, or a handle whose magic field says it was freed / is not ours.
    InvalidHandle = -12,
    /// A file could not be read.
    Io = -13,
    /// A Rust panic was caught at the FFI boundary (a bug).
    Panic = -14,
}

impl Status {
    /// Every status, in declaration order (for exhaustive tests and generated docs).
    pub const ALL: [Status; 16] = [
        Status::Ok,
        Status::OkFallback,
        Status::NullPointer,
        Status::InvalidArgument,
        Status::InvalidSize,
        Status::InvalidStride,
        Status::SizeOverflow,
        Status::BufferTooSmall,
        Status::NonFinite,
        Status::RuntimeNotFound,
        Status::RuntimeIncompatible,
        Status::ModelInvalid,
        Status::Inference,
        Status::InvalidHandle,
        Status::Io,
        Status::Panic,
    ];

    /// The numeric code (the C enum value).
    pub fn code(self) -> i32 {
        self as i32
    }

    /// The status for a numeric code, `None` when no status has that value.
    pub fn from_code(code: i32) -> Option<Status> {
        Status::ALL.iter().copied().find(|s| s.code() == code)
    }

    /// True for `Ok` and the positive "success with a note" codes.
    pub fn is_success(self) -> bool {
        self.code() >= 0
    }

    /// The C name of the status, e.g. `ENVLIGHT_ERR_INVALID_SIZE`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ENVLIGHT_OK",
            Status::OkFallback => "ENVLIGHT_OK_FALLBACK",
            Status::NullPointer => "ENVLIGHT_ERR_NULL_POINTER",
            Status::InvalidArgument => "ENVLIGHT_ERR_INVALID_ARGUMENT",
            Status::InvalidSize => "ENVLIGHT_ERR_INVALID_SIZE",
            Status::InvalidStride => "ENVLIGHT_ERR_INVALID_STRIDE",
            Status::SizeOverflow => "ENVLIGHT_ERR_SIZE_OVERFLOW",
            Status::BufferTooSmall => "ENVLIGHT_ERR_BUFFER_TOO_SMALL",
            Status::NonFinite => "ENVLIGHT_ERR_NON_FINITE",
            Status::RuntimeNotFound => "ENVLIGHT_ERR_RUNTIME_NOT_FOUND",
            Status::RuntimeIncompatible => "ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE",
            Status::ModelInvalid => "ENVLIGHT_ERR_MODEL_INVALID",
            Status::Inference => "ENVLIGHT_ERR_INFERENCE",
            Status::InvalidHandle => "ENVLIGHT_ERR_INVALID_HANDLE",
            Status::Io => "ENVLIGHT_ERR_IO",
            Status::Panic => "ENVLIGHT_ERR_PANIC",
        }
    }

    /// A one-line, generic description of the status (the specific message lives in [`Error`]).
    pub fn message(self) -> &'static str {
        match self {
            Status::Ok => "success",
            Status::OkFallback => {
                "success; the classical estimator was used because the CNN or ONNX Runtime was unavailable"
            }
            Status::NullPointer => "a required pointer was null",
            Status::InvalidArgument => "invalid argument",
            Status::InvalidSize => "invalid size (frames must be 16..=8192 pixels in each dimension)",
            Status::InvalidStride => "row stride is smaller than width x bytes per pixel",
            Status::SizeOverflow => "image size computation overflows",
            Status::BufferTooSmall => "buffer is too small for the given size and stride",
            Status::NonFinite => "a float input is NaN or infinite",
            Status::RuntimeNotFound => "ONNX Runtime could not be found or loaded",
            Status::RuntimeIncompatible => "ONNX Runtime was found but its API version is too old",
            Status::ModelInvalid => "the model is unreadable or has the wrong inputs/outputs",
            Status::Inference => "inference failed or produced non-finite output",
            Status::InvalidHandle => "invalid handle (null, freed, or not created by envlight)",
            Status::Io => "a file could not be read",
            Status::Panic => "internal error: a panic was caught at the API boundary",
        }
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

impl Error {
    pub fn new(status: Status, message: impl Into<String>) -> Self {
        Error { status, message: message.into() }
    }
    pub fn null_pointer(what: &str) -> Self {
        Self::new(Status::NullPointer, format!("{what} is null"))
    }
    pub fn invalid_argument(message: impl Into<String>) -> Self {
        Self::new(Status::InvalidArgument, message)
    }
    pub fn invalid_size(message: impl Into<String>) -> Self {
        Self::new(Status::InvalidSize, message)
    }
    pub fn invalid_stride(message: impl Into<String>) -> Self {
        Self::new(Status::InvalidStride, message)
    }
    pub fn size_overflow(message: impl Into<String>) -> Self {
        Self::new(Status::SizeOverflow, message)
    }
    pub fn buffer_too_small(message: impl Into<String>) -> Self {
        Self::new(Status::BufferTooSmall, message)
    }
    pub fn non_finite(what: &str) -> Self {
        Self::new(Status::NonFinite, format!("{what} contains NaN or infinity"))
    }
    pub fn runtime_not_found(message: impl Into<String>) -> Self {
        Self::new(Status::RuntimeNotFound, message)
    }
    pub fn runtime_incompatible(message: impl Into<String>) -> Self {
        Self::new(Status::RuntimeIncompatible, message)
    }
    pub fn model_invalid(message: impl Into<String>) -> Self {
        Self::new(Status::ModelInvalid, message)
    }
    pub fn inference(message: impl Into<String>) -> Self {
        Self::new(Status::Inference, message)
    }
    pub fn invalid_handle(message: impl Into<String>) -> Self {
        Self::new(Status::InvalidHandle, message)
    }
    pub fn io(message: impl Into<String>) -> Self {
        Self::new(Status::Io, message)
    }
    /// An I/O failure on a named file: "`what` `path`: `e`" (e.g. "cannot read model.onnx: ...").
    pub fn io_at(what: &str, path: &std::path::Path, e: std::io::Error) -> Self {
        Self::io(format!("{what} {}: {e}", path.display()))
    }
    pub fn panic(message: impl Into<String>) -> Self {
        Self::new(Status::Panic, message)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_match_design_table() {
        let expected: [(Status, i32, &str); 16] = [
            (Status::Ok, 0, "ENVLIGHT_OK"),
            (Status::OkFallback, 1, "ENVLIGHT_OK_FALLBACK"),
            (Status::NullPointer, -1, "ENVLIGHT_ERR_NULL_POINTER"),
            (Status::InvalidArgument, -2, "ENVLIGHT_ERR_INVALID_ARGUMENT"),
            (Status::InvalidSize, -3, "ENVLIGHT_ERR_INVALID_SIZE"),
            (Status::InvalidStride, -4, "ENVLIGHT_ERR_INVALID_STRIDE"),
            (Status::SizeOverflow, -5, "ENVLIGHT_ERR_SIZE_OVERFLOW"),
            (Status::BufferTooSmall, -6, "ENVLIGHT_ERR_BUFFER_TOO_SMALL"),
            (Status::NonFinite, -7, "ENVLIGHT_ERR_NON_FINITE"),
            (Status::RuntimeNotFound, -8, "ENVLIGHT_ERR_RUNTIME_NOT_FOUND"),
            (Status::RuntimeIncompatible, -9, "ENVLIGHT_ERR_RUNTIME_INCOMPATIBLE"),
            (Status::ModelInvalid, -10, "ENVLIGHT_ERR_MODEL_INVALID"),
            (Status::Inference, -11, "ENVLIGHT_ERR_INFERENCE"),
            (Status::InvalidHandle, -12, "ENVLIGHT_ERR_INVALID_HANDLE"),
            (Status::Io, -13, "ENVLIGHT_ERR_IO"),
            (Status::Panic, -14, "ENVLIGHT_ERR_PANIC"),
        ];
        for (s, code, name) in expected {
            assert_eq!(s as i32, code);
            assert_eq!(s.code(), code);
            assert_eq!(s.name(), name);
            assert_eq!(Status::from_code(code), Some(s));
            assert!(!s.message().is_empty());
            assert_eq!(s.is_success(), code >= 0);
        }
        assert_eq!(Status::from_code(2), None);
        assert_eq!(Status::from_code(-15), None);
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
