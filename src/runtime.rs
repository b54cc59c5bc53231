//! Locating and initialising ONNX Runtime (the `ort` crate's `load-dynamic` backend).
//!
//! ONNX Runtime is a shared library (`libonnxruntime.so`, from the pinned PyPI wheel fetched by
//! `scripts/fetch_onnxruntime.sh`) loaded at run time. `ort`'s own lazy loader panics when the
//! library is missing, so envlight never lets it run: [`runtime`] finds a library, probes it with
//! the platform loader itself (`dlopen`, or `LoadLibraryExW` on Windows, through `libloading`:
//! the `OrtGetApiBase` symbol must exist and the API version ort needs must be supported), and
//! only then hands the path to `ort::init_from`. Every failure is an
//! [`Error`] with `RuntimeNotFound` or `RuntimeIncompatible`, never a panic (ort calls are also
//! wrapped in `catch_unwind`).
//!
//! Lookup order:
//! 1. an explicit path (`EstimatorConfig::runtime_path`) — authoritative: if it does not load,
//!    that is the error (no silent fall-through to some other library);
//! 2. the `ENVLIGHT_ORT_PATH` environment variable (a file, or a directory holding
//!    [`LIBRARY_NAME`]) — also authoritative when set and non-empty;
//! 3. next to the envlight library itself (found with `dladdr`, or `GetModuleHandleExW` on
//!    Windows, on one of our functions: the `.so`/`.dll` for C and Unity hosts, the executable when
//!    envlight is linked statically); when that directory
//!    is cargo's `deps/`, its parent too (so `cargo test` binaries find `target/debug/`);
//!    and next to the current executable;
//! 4. the system: [`LIBRARY_NAME`] through the dynamic loader's search path.
//!
//! ONNX Runtime can be initialised only once per process (one `ort` environment). The first
//! successful load wins and is kept for the life of the process; later requests for a
//! *different* explicit path still get the loaded runtime after that path has been probed
//! successfully (a bad explicit path is reported even then). Failures are not cached, so a
//! caller can retry with a corrected path.

use std::ffi::{c_char, c_void, CStr};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use crate::error::{Error, Status};

/// Environment variable naming the ONNX Runtime library (or a directory that holds it).
pub const ORT_PATH_ENV: &str = "ENVLIGHT_ORT_PATH";

/// File name of the library: `libonnxruntime.so` on Linux and Android, `libonnxruntime.dylib` on
/// macOS and iOS, `onnxruntime.dll` on Windows (the names of the official ONNX Runtime builds).
#[cfg(all(unix, not(target_vendor = "apple")))]
pub const LIBRARY_NAME: &str = "libonnxruntime.so";
/// File name of the library on Apple platforms.
#[cfg(target_vendor = "apple")]
pub const LIBRARY_NAME: &str = "libonnxruntime.dylib";
/// File name of the library on Windows.
#[cfg(windows)]
pub const LIBRARY_NAME: &str = "onnxruntime.dll";

/// The ONNX Runtime C API version `ort` is compiled against (the minimum the library must offer).
pub fn required_api_version() -> u32 {
    ort::MINOR_VERSION
}

/// A loaded, initialised ONNX Runtime.
pub struct Runtime {
    env: ort::environment::Environment,
    path: PathBuf,
    version: String,
}

impl Runtime {
    /// The `ort` environment, for `Session::builder`.
    pub fn environment(&self) -> &ort::environment::Environment {
        &self.env
    }
    /// The library that was loaded.
    pub fn path(&self) -> &Path {
        &self.path
    }
    /// ONNX Runtime's version string, e.g. `1.31.1`.
    pub fn version(&self) -> &str {
        &self.version
    }
}

impl std::fmt::Debug for Runtime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Runtime").field("path", &self.path).field("version", &self.version).finish()
    }
}

static RUNTIME: OnceLock<Runtime> = OnceLock::new();
static INIT_LOCK: Mutex<()> = Mutex::new(());

/// The process-wide ONNX Runtime, loading it on first use (see the module docs for the lookup).
pub fn runtime(explicit: Option<&Path>) -> Result<&'static Runtime, Error> {
    if let Some(rt) = RUNTIME.get() {
        if let Some(p) = explicit {
            if !same_file(p, &rt.path) {
                // Report a bad explicit path even though a runtime is already up.
                probe(p)?;
            }
        }
        return Ok(rt);
    }
    let _guard = INIT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(rt) = RUNTIME.get() {
        return Ok(rt);
    }
    let rt = load(explicit)?;
    Ok(RUNTIME.get_or_init(|| rt))
}

/// The runtime if it has been loaded already (never loads).
pub fn loaded() -> Option<&'static Runtime> {
    RUNTIME.get()
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// Where a library is looked for, in order; `authoritative` candidates end the search on failure.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    pub path: PathBuf,
    pub source: &'static str,
    pub authoritative: bool,
}

/// The lookup order (module docs) as a list of candidates.
pub fn candidates(explicit: Option<&Path>) -> Vec<Candidate> {
    let mut out = Vec::new();
    if let Some(p) = explicit {
        out.push(Candidate {
            path: p.to_path_buf(),
            source: "the configured runtime path",
            authoritative: true,
        });
        return out;
    }
    if let Some(v) = std::env::var_os(ORT_PATH_ENV).filter(|v| !v.is_empty()) {
        let p = PathBuf::from(v);
        let p = if p.is_dir() { p.join(LIBRARY_NAME) } else { p };
        out.push(Candidate { path: p, source: ORT_PATH_ENV, authoritative: true });
        return out;
    }
    let mut dirs: Vec<PathBuf> = Vec::new();
    let mut push_dir = |d: PathBuf| {
        if !dirs.contains(&d) {
            dirs.push(d);
        }
    };
    for d in [own_image_dir(), std::env::current_exe().ok().and_then(|e| e.parent().map(Path::to_path_buf))]
        .into_iter()
        .flatten()
    {
        let parent =
            (d.file_name() == Some(std::ffi::OsStr::new("deps"))).then(|| d.parent().map(Path::to_path_buf));
        push_dir(d);
        if let Some(Some(p)) = parent {
            push_dir(p);
        }
    }
    for d in dirs {
        out.push(Candidate {
            path: d.join(LIBRARY_NAME),
            source: "next to the envlight library",
            authoritative: false,
        });
    }
    out.push(Candidate {
        path: PathBuf::from(LIBRARY_NAME),
        source: "the system library path",
        authoritative: false,
    });
    out
}

/// Directory of the binary image (shared library or executable) that contains envlight's code.
#[cfg(unix)]
fn own_image_dir() -> Option<PathBuf> {
    use std::os::unix::ffi::OsStrExt;
    // SAFETY: dladdr only reads the loader's tables; `info` is a plain C struct it fills in.
    unsafe {
        let mut info: libc::Dl_info = std::mem::zeroed();
        let addr = own_image_dir as *const () as *const c_void;
        if libc::dladdr(addr, &mut info) == 0 || info.dli_fname.is_null() {
            return None;
        }
        let name = CStr::from_ptr(info.dli_fname);
        let p = PathBuf::from(std::ffi::OsStr::from_bytes(name.to_bytes()));
        let p = if p.is_absolute() { p } else { std::env::current_dir().ok()?.join(p) };
        p.parent().map(Path::to_path_buf)
    }
}

/// Directory of the binary image (DLL or executable) that contains envlight's code.
#[cfg(windows)]
fn own_image_dir() -> Option<PathBuf> {
    use std::os::windows::ffi::OsStringExt;
    use windows_sys::Win32::System::LibraryLoader::{
        GetModuleFileNameW, GetModuleHandleExW, GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS,
        GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
    };
    // SAFETY: GetModuleHandleExW with FROM_ADDRESS | UNCHANGED_REFCOUNT only looks the module up
    // (no reference is taken, so nothing to release); GetModuleFileNameW writes at most `buf.len()`
    // UTF-16 units and returns how many it wrote (`buf.len()` when the path was truncated).
    unsafe {
        let mut module = std::ptr::null_mut();
        let addr = own_image_dir as *const () as *const u16;
        if GetModuleHandleExW(
            GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
            addr,
            &mut module,
        ) == 0
        {
            return None;
        }
        let mut buf = vec![0u16; 32768];
        let n = GetModuleFileNameW(module, buf.as_mut_ptr(), buf.len() as u32) as usize;
        if n == 0 || n >= buf.len() {
            return None;
        }
        let p = PathBuf::from(std::ffi::OsString::from_wide(&buf[..n]));
        p.parent().map(Path::to_path_buf)
    }
}

/// `OrtApiBase` from onnxruntime_c_api.h (stable since 1.0: two function pointers).
#[repr(C)]
struct OrtApiBase {
    get_api: unsafe extern "C" fn(version: u32) -> *const c_void,
    get_version_string: unsafe extern "C" fn() -> *const c_char,
}

/// What a successful probe found.
#[derive(Debug, Clone)]
pub struct Probe {
    pub path: PathBuf,
    pub version: String,
}

/// Checks that `path` is an ONNX Runtime this build can use, without involving `ort`: the
/// platform loader opens it (`RuntimeNotFound` otherwise), `OrtGetApiBase` exists and the library
/// offers API version [`required_api_version`] (`RuntimeIncompatible` otherwise).
/// A compatible library stays loaded (ort will use it next); an incompatible one is closed.
pub fn probe(path: &Path) -> Result<Probe, Error> {
    // SAFETY: loading a library runs its initialisers, which is inherent to using it; the symbol is
    // called with the signature onnxruntime_c_api.h declares.
    unsafe {
        let lib = open_library(path).map_err(|why| {
            Error::runtime_not_found(format!(
                "ONNX Runtime could not be loaded from {}: {}",
                path.display(),
                with_sources(&why)
            ))
        })?;
        // An incompatible library is closed when `lib` drops on an error return.
        let get_base = match lib.get::<unsafe extern "C" fn() -> *const OrtApiBase>(b"OrtGetApiBase\0") {
            Ok(f) => *f,
            Err(_) => {
                return Err(Error::runtime_incompatible(format!(
                    "{} is not ONNX Runtime (no OrtGetApiBase symbol)",
                    path.display()
                )))
            }
        };
        let base = get_base();
        if base.is_null() {
            return Err(Error::runtime_incompatible(format!(
                "{}: OrtGetApiBase returned null",
                path.display()
            )));
        }
        let v = ((*base).get_version_string)();
        let version =
            if v.is_null() { String::new() } else { CStr::from_ptr(v).to_string_lossy().into_owned() };
        let minor = version.split('.').nth(1).and_then(|m| m.parse::<u32>().ok()).unwrap_or(0);
        let need = required_api_version();
        if minor < need || ((*base).get_api)(need).is_null() {
            return Err(Error::runtime_incompatible(format!(
                "ONNX Runtime at {} is version '{version}'; envlight needs API version {need} (ONNX Runtime >= 1.{need})",
                path.display()
            )));
        }
        // Keep it loaded for the process: ort opens the same file next and the OS shares the image.
        std::mem::forget(lib);
        Ok(Probe { path: path.to_path_buf(), version })
    }
}

/// An error and its `source()` chain in one line (libloading keeps the loader's own message, e.g.
/// dlerror's "cannot open shared object file", in the source).
fn with_sources(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cur = c.source();
    }
    s
}

/// Opens a library the way the probe needs: on Unix with `RTLD_NOW` (unresolved symbols fail here,
/// with the loader's message, rather than later inside ort) and `RTLD_LOCAL` (ONNX Runtime's
/// symbols stay out of the global namespace); on Windows with `LoadLibraryExW` defaults.
///
/// Safety: loading a library runs its initialisers.
unsafe fn open_library(path: &Path) -> Result<libloading::Library, libloading::Error> {
    #[cfg(unix)]
    {
        use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
        Library::open(Some(path), RTLD_NOW | RTLD_LOCAL).map(Into::into)
    }
    #[cfg(windows)]
    {
        libloading::Library::new(path)
    }
}

fn load(explicit: Option<&Path>) -> Result<Runtime, Error> {
    let mut tried = Vec::new();
    let mut incompatible: Option<Error> = None;
    for c in candidates(explicit) {
        match probe(&c.path) {
            Ok(p) => return init_ort(p),
            Err(e) => {
                if c.authoritative {
                    return Err(Error::new(e.status, format!("{} (from {})", e.message, c.source)));
                }
                if e.status == Status::RuntimeIncompatible && incompatible.is_none() {
                    incompatible = Some(e.clone());
                }
                tried.push(c.path.display().to_string());
            }
        }
    }
    if let Some(e) = incompatible {
        return Err(e);
    }
    Err(Error::runtime_not_found(format!(
        "ONNX Runtime ({LIBRARY_NAME}) not found; tried {}. Run scripts/fetch_onnxruntime.sh, or set {ORT_PATH_ENV} \
         or the runtime path in the config",
        tried.join(", ")
    )))
}

fn init_ort(p: Probe) -> Result<Runtime, Error> {
    let path = p.path.clone();
    let result = std::panic::catch_unwind(|| -> Result<ort::environment::Environment, String> {
        let builder = ort::init_from(&path).map_err(|e| e.to_string())?;
        builder.with_name("envlight").with_telemetry(false).build().map_err(|e| e.to_string())
    });
    match result {
        Ok(Ok(env)) => Ok(Runtime { env, path: p.path, version: p.version }),
        Ok(Err(e)) => Err(Error::runtime_incompatible(format!(
            "ONNX Runtime at {} could not be initialised: {e}",
            p.path.display()
        ))),
        Err(panic) => Err(Error::runtime_incompatible(format!(
            "ONNX Runtime at {} could not be initialised (panic: {})",
            p.path.display(),
            Error::from_panic(panic.as_ref()).message
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn explicit_path_is_authoritative() {
        let c = candidates(Some(Path::new("/nonexistent/libonnxruntime.so")));
        assert_eq!(c.len(), 1);
        assert!(c[0].authoritative);
    }

    #[test]
    fn probe_reports_missing_and_non_ort_libraries() {
        let e = probe(Path::new("/nonexistent/libonnxruntime.so")).unwrap_err();
        assert_eq!(e.status, Status::RuntimeNotFound);
        assert!(e.message.contains("/nonexistent/libonnxruntime.so"), "{}", e.message);
        // The loader's own reason is kept, not just "dlopen failed".
        #[cfg(target_os = "linux")]
        assert!(e.message.contains("No such file"), "{}", e.message);
        // A real shared library that is not ONNX Runtime.
        #[cfg(target_os = "linux")]
        {
            let e = probe(Path::new("libc.so.6")).unwrap_err();
            assert_eq!(e.status, Status::RuntimeIncompatible, "{}", e.message);
        }
        // Not a library at all.
        let e = probe(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml").as_path()).unwrap_err();
        assert_eq!(e.status, Status::RuntimeNotFound, "{}", e.message);
    }

    #[test]
    fn default_lookup_ends_with_system_and_includes_own_dir() {
        let c = candidates(None);
        if std::env::var_os(ORT_PATH_ENV).is_some_and(|v| !v.is_empty()) {
            assert_eq!(c.len(), 1);
            return;
        }
        assert_eq!(c.last().unwrap().path, PathBuf::from(LIBRARY_NAME));
        let own = own_image_dir().expect("dladdr finds our image");
        assert!(c.iter().any(|x| x.path == own.join(LIBRARY_NAME)));
        // Test binaries live in target/<profile>/deps; its parent is searched too.
        if own.ends_with("deps") {
            assert!(c.iter().any(|x| x.path == own.parent().unwrap().join(LIBRARY_NAME)));
        }
    }
}
