//! The C ABI of envlight (header: `include/envlight.h`, generated from these files by cbindgen,
//! plus what [`header`] adds: the enum constants and the struct initialisers).
//!
//! This module only checks and converts: every `extern "C"` body runs inside
//! `ffi_panic_boundary!`, which catches panics (→ `ENVLIGHT_ERR_PANIC`), stores the message of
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
//!
//! Files: this one holds the boundary machinery and the library-information functions;
//! [`sized`] the `struct_size` rule of caller-allocated structs; [`types`] the C structs and
//! their conversion into validated Rust values; [`estimator`] the estimator handle and the
//! estimation functions; [`reflection`] the world probe's radiance and cube map; [`sh`] the pure
//! SH maths.
#![allow(non_camel_case_types)]

use std::cell::RefCell;
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::OnceLock;

use crate::error::{Error, Status};
use crate::sh::ShCoefficients;

/// The major version of this header and library (semantic versioning; the compatibility rule is
/// "STRUCT SIZES AND VERSIONS" at the top of this header). `envlight_version()` gives the
/// library's own version at run time.
pub const ENVLIGHT_VERSION_MAJOR: u32 = 1;
/// The minor version: raised when a release adds functions, constants or struct fields.
pub const ENVLIGHT_VERSION_MINOR: u32 = 2;
/// The patch version: raised for fixes that change no declaration.
pub const ENVLIGHT_VERSION_PATCH: u32 = 5;

/// Number of floats in a packed SH27 array: `sh[c*9 + i]`, channel c ∈ {R,G,B}, basis i ∈ 0..9.
pub const ENVLIGHT_SH_FLOATS: u32 = 27;

/// The smallest thread stack, in bytes, on which every function of this API may be called
/// (256 KiB). The CNN path runs ONNX Runtime's session creation and inference on the calling
/// thread (with `intra_op_threads` 1 no other thread is used), and a thread with too small a stack
/// crashes inside ONNX Runtime, where envlight cannot turn it into a status. Measured on Linux
/// x86-64 with ONNX Runtime 1.31.1 (tests/c/stack_probe.c, glibc threads whose static TLS shares
/// the stack mapping): 33.5 KiB is the least on which creation, `envlight_estimate` and
/// `envlight_estimate_sh` with the embedded model succeed (33 KiB crashes); this value keeps a
/// margin of about 7× for other platforms and runtime versions. Every platform's default
/// thread stack is larger (Linux 8 MiB, Windows 1 MiB, macOS / iOS secondary threads 512 KiB,
/// Android 1 MiB); a host that creates threads with an explicit small stack (job systems) must
/// give at least this much. Tested: the C harness and `tests/thread_stack.rs` run a CNN estimate
/// on a thread with exactly this stack.
pub const ENVLIGHT_MIN_THREAD_STACK_BYTES: u32 = 256 * 1024;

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
            Status::Panic as i32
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

// ---------------------------------------------------------------------------------------------
// Library information
// ---------------------------------------------------------------------------------------------

/// The library's version, `"MAJOR.MINOR.PATCH"` (e.g. `"1.0.0"`): the values of
/// `ENVLIGHT_VERSION_MAJOR` / `_MINOR` / `_PATCH` this library was built with. An application
/// built against header X.Y runs against any library X.Z with Z ≥ Y; it may compare this
/// string's major and minor numbers with its header's macros at start-up.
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

// The entry points, after the machinery above: `macro_rules!` macros are visible to the modules
// declared below them.
pub mod estimator;
pub mod header;
pub mod reflection;
pub mod sh;
pub mod sized;
pub mod types;

pub use estimator::*;
pub use reflection::*;
pub use sh::*;
pub use types::*;

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    #[test]
    fn panic_becomes_status_and_message() {
        let code = ffi_panic_boundary! {
            if ENVLIGHT_SH_FLOATS == 27 {
                panic!("deliberate test panic");
            }
            Ok(Status::Ok)
        };
        assert_eq!(code, Status::Panic as i32);
        let msg = unsafe { CStr::from_ptr(envlight_last_error_message()) }.to_string_lossy().into_owned();
        assert!(msg.contains("deliberate test panic"), "{msg}");
        // The next successful call clears it.
        let mut out = [0f32; 27];
        let inp = [0f32; 27];
        assert_eq!(unsafe { envlight_sh_to_unity(inp.as_ptr(), out.as_mut_ptr()) }, Status::Ok as i32);
        assert_eq!(unsafe { CStr::from_ptr(envlight_last_error_message()) }.to_bytes(), b"");
    }

    #[test]
    fn status_names_cover_every_status() {
        for &s in Status::ALL {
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
        let header = format!("{ENVLIGHT_VERSION_MAJOR}.{ENVLIGHT_VERSION_MINOR}.{ENVLIGHT_VERSION_PATCH}");
        assert_eq!(header, env!("CARGO_PKG_VERSION"), "the header's version macros are the crate's version");
    }
}
