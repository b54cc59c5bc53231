//! Locating, verifying and initialising ONNX Runtime (the `ort` crate's `load-dynamic` backend).
//!
//! ONNX Runtime is a shared library (`libonnxruntime.so`, from the pinned PyPI wheel fetched by
//! `scripts/fetch_onnxruntime.sh`) loaded at run time. Loading a library runs its code, so which
//! file is loaded is a security decision, taken here and nowhere else: `ort` is only ever handed
//! the absolute path of a file this module has chosen, opened and checked. (`ort`'s own loader
//! would resolve a relative name against the executable's directory and then the loader's search
//! path, and it panics when the library is missing; envlight never lets it choose.)
//!
//! # Search order
//!
//! Every candidate is an absolute path, resolved once (symbolic links followed) to the file that is
//! then opened — nothing is ever joined with the working directory:
//! 1. `runtime_path` of the configuration, when set. It must be absolute (`InvalidArgument`
//!    otherwise). Authoritative: if it does not load, that is the error.
//! 2. The `ENVLIGHT_ORT_PATH` environment variable, when set and non-empty: the absolute path of
//!    the library, or of a directory holding [`LIBRARY_NAME`] (`RuntimeNotFound` when relative).
//!    Authoritative too.
//! 3. [`LIBRARY_NAME`] in the directory of the file that holds envlight's own code — the
//!    `.so`/`.dll`/`.dylib` for C and Unity hosts, the executable when envlight is linked
//!    statically. That file is found from the address of one of our functions (`/proc/self/maps`
//!    on Linux and Android, `dladdr` elsewhere on Unix when it gives an absolute path,
//!    `GetModuleHandleExW` + `GetModuleFileNameW` on Windows).
//! 4. Only when the host opts in (`runtime_search_system`): [`LIBRARY_NAME`] through the platform
//!    loader's own search — `dlopen(name)` on Unix (`LD_LIBRARY_PATH`, runpaths, the loader cache
//!    and default directories), `LoadLibraryExW(name, LOAD_LIBRARY_SEARCH_DEFAULT_DIRS)` on
//!    Windows (the application directory, System32 and `AddDllDirectory` directories; never the
//!    working directory or `PATH`).
//!
//! Nothing else is searched: not the working directory, not the executable's directory (unless
//! envlight's code is in the executable), not a `deps/` parent, not `PATH`.
//!
//! # Verification
//!
//! A candidate is opened with the platform loader (`RTLD_NOW | RTLD_LOCAL`; on Windows
//! `LOAD_LIBRARY_SEARCH_DLL_LOAD_DIR | LOAD_LIBRARY_SEARCH_DEFAULT_DIRS`). Then the file mapped at
//! its `OrtGetApiBase` symbol must be the file that was chosen (same device and inode on Unix),
//! and it must offer the C API version `ort` needs; otherwise it is closed and reported
//! (`RuntimeNotFound` / `RuntimeIncompatible`). After `ort::init_from` has been given that
//! absolute path, `ort`'s API table must be the one the probed library returned, so that a
//! runtime initialised earlier in the process by someone else cannot slip in. Every failure is an
//! [`Error`], never a panic (ort calls are wrapped in `catch_unwind`).
//!
//! # One runtime per process
//!
//! ONNX Runtime can be initialised only once per process (one `ort` environment). The first
//! successful load is kept for the life of the process; later estimators without a
//! `runtime_path` use it. A later `runtime_path` naming the same file is accepted; one naming a
//! different file is `RuntimeIncompatible` and that file is not loaded (a missing one is
//! `RuntimeNotFound`, a relative one `InvalidArgument`). Failures are not cached, so a caller can
//! retry with a corrected path.
//!
//! # Threads
//!
//! One process-wide budget of ONNX Runtime pool threads: see [`threads`].
//!
//! # Telemetry
//!
//! Switched off before the first library is opened, unless the host decided (`ORT_DISABLE_TELEMETRY`
//! set): see [`telemetry`].

mod platform;
pub mod telemetry;
pub mod threads;

use std::ffi::{c_char, c_void, CStr};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use crate::error::{Error, Status};
use platform::Open;

/// Environment variable naming the ONNX Runtime library (or a directory that holds it); absolute.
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

/// Where a runtime was found (the steps of the search order in the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// 1. The configuration's `runtime_path`.
    ConfigPath,
    /// 2. The `ENVLIGHT_ORT_PATH` environment variable.
    EnvironmentVariable,
    /// 3. The directory of the file holding envlight's code.
    LibraryDirectory,
    /// 4. The platform loader's search (opt-in).
    SystemSearch,
}

impl Source {
    fn describe(self) -> &'static str {
        match self {
            Source::ConfigPath => "the configured runtime_path",
            Source::EnvironmentVariable => ORT_PATH_ENV,
            Source::LibraryDirectory => "the directory of the envlight library",
            Source::SystemSearch => "the system's library search (runtime_search_system)",
        }
    }
}

/// A loaded, initialised ONNX Runtime.
pub struct Runtime {
    env: ort::environment::Environment,
    path: PathBuf,
    version: String,
    source: Source,
}

impl Runtime {
    /// The `ort` environment, for `Session::builder`.
    pub fn environment(&self) -> &ort::environment::Environment {
        &self.env
    }
    /// The library that was loaded: an absolute path with symbolic links resolved.
    pub fn path(&self) -> &Path {
        &self.path
    }
    /// ONNX Runtime's version string, e.g. `1.31.1`.
    pub fn version(&self) -> &str {
        &self.version
    }
    /// Which step of the search order found it.
    pub fn source(&self) -> Source {
        self.source
    }
}

impl std::fmt::Debug for Runtime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Runtime")
            .field("path", &self.path)
            .field("version", &self.version)
            .field("source", &self.source)
            .finish()
    }
}

static RUNTIME: OnceLock<Runtime> = OnceLock::new();
static INIT_LOCK: Mutex<()> = Mutex::new(());

/// The process-wide ONNX Runtime, loading it on first use (search order in the module docs).
/// `explicit` is the configuration's `runtime_path`; `search_system` its `runtime_search_system`.
pub fn runtime(explicit: Option<&Path>, search_system: bool) -> Result<&'static Runtime, Error> {
    if let Some(p) = explicit {
        check_absolute_config_path(p)?;
    }
    if let Some(rt) = RUNTIME.get() {
        return check_loaded(rt, explicit);
    }
    let _guard = INIT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(rt) = RUNTIME.get() {
        return check_loaded(rt, explicit);
    }
    let rt = load(explicit, search_system)?;
    Ok(RUNTIME.get_or_init(|| rt))
}

/// The runtime if it has been loaded already (never loads).
pub fn loaded() -> Option<&'static Runtime> {
    RUNTIME.get()
}

/// The rule for a configured `runtime_path`: absolute (`InvalidArgument` otherwise).
pub fn check_absolute_config_path(p: &Path) -> Result<(), Error> {
    if p.is_absolute() {
        Ok(())
    } else {
        Err(Error::invalid_argument(format!(
            "config.runtime_path must be an absolute path; it is {:?} (envlight never searches the working directory)",
            p.display().to_string()
        )))
    }
}

/// A runtime is up: an explicit path must name the very same file (nothing else is loaded).
fn check_loaded(rt: &'static Runtime, explicit: Option<&Path>) -> Result<&'static Runtime, Error> {
    let Some(p) = explicit else { return Ok(rt) };
    let Some(resolved) = platform::resolve(p) else {
        return Err(Error::runtime_not_found(format!(
            "ONNX Runtime could not be loaded from {}: no such file (from {})",
            p.display(),
            Source::ConfigPath.describe()
        )));
    };
    if platform::same_file(&resolved, &rt.path) {
        return Ok(rt);
    }
    Err(Error::runtime_incompatible(format!(
        "ONNX Runtime is already loaded in this process from {}; a process can hold one runtime, so \
         runtime_path {} was not loaded (pass the same path, or NULL)",
        rt.path.display(),
        p.display()
    )))
}

/// One place the library is looked for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Candidate {
    /// An absolute path; for [`Source::SystemSearch`] the bare [`LIBRARY_NAME`] the loader searches.
    pub path: PathBuf,
    pub source: Source,
    /// A failure here ends the search (the host named this file).
    pub authoritative: bool,
}

/// The search order (module docs) as a list of candidates, or the configuration error that
/// prevents a search.
pub fn candidates(explicit: Option<&Path>, search_system: bool) -> Result<Vec<Candidate>, Error> {
    let env = std::env::var_os(ORT_PATH_ENV).filter(|v| !v.is_empty()).map(PathBuf::from);
    search_order(explicit, env, platform::own_image_file, search_system)
}

/// [`candidates`] from its inputs: the configured path, the value of `ENVLIGHT_ORT_PATH` and the
/// file holding envlight's code (asked for only when the search gets that far).
fn search_order(
    explicit: Option<&Path>,
    env: Option<PathBuf>,
    own_image: impl FnOnce() -> Option<PathBuf>,
    search_system: bool,
) -> Result<Vec<Candidate>, Error> {
    if let Some(p) = explicit {
        check_absolute_config_path(p)?;
        return Ok(vec![Candidate {
            path: p.to_path_buf(),
            source: Source::ConfigPath,
            authoritative: true,
        }]);
    }
    if let Some(p) = env {
        if !p.is_absolute() {
            return Err(Error::runtime_not_found(format!(
                "{ORT_PATH_ENV} must be an absolute path; it is {:?}",
                p.display().to_string()
            )));
        }
        let p = if p.is_dir() { p.join(LIBRARY_NAME) } else { p };
        return Ok(vec![Candidate { path: p, source: Source::EnvironmentVariable, authoritative: true }]);
    }
    let mut out = Vec::new();
    if let Some(dir) = own_image().as_deref().and_then(Path::parent) {
        out.push(Candidate {
            path: dir.join(LIBRARY_NAME),
            source: Source::LibraryDirectory,
            authoritative: false,
        });
    }
    if search_system {
        out.push(Candidate {
            path: PathBuf::from(LIBRARY_NAME),
            source: Source::SystemSearch,
            authoritative: false,
        });
    }
    Ok(out)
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
    /// The file that is loaded: absolute, symbolic links resolved.
    pub path: PathBuf,
    pub version: String,
    /// The library's API table for [`required_api_version`] (compared with `ort`'s after init).
    api: usize,
}

/// Checks that the file at `path` (absolute) is an ONNX Runtime this build can use, without
/// involving `ort`: it must exist and be a regular file (`RuntimeNotFound`), the platform loader
/// must open it (`RuntimeNotFound`), the file mapped at its `OrtGetApiBase` must be that file and
/// it must offer API version [`required_api_version`] (`RuntimeIncompatible` otherwise). A
/// compatible library stays loaded (ort opens the same file next); an incompatible one is closed.
pub fn probe(path: &Path) -> Result<Probe, Error> {
    if !path.is_absolute() {
        return Err(Error::invalid_argument(format!("{} is not an absolute path", path.display())));
    }
    let not_found = |why: &str| {
        Error::runtime_not_found(format!("ONNX Runtime could not be loaded from {}: {why}", path.display()))
    };
    let resolved = platform::resolve(path).ok_or_else(|| not_found("no such file"))?;
    if !resolved.is_file() {
        return Err(not_found("not a regular file"));
    }
    probe_open(Open::Exactly(&resolved), Some(&resolved))
}

/// Opens a library and checks it (see [`probe`]). `expected` is the file that must be mapped;
/// `None` for the system search, where the mapped file is what the loader chose.
fn probe_open(what: Open<'_>, expected: Option<&Path>) -> Result<Probe, Error> {
    let label = match &what {
        Open::Exactly(p) => p.display().to_string(),
        Open::SystemSearch(name) => format!("{name} (system search)"),
    };
    // SAFETY: loading a library runs its initialisers, which is inherent to using it; the symbol is
    // called with the signature onnxruntime_c_api.h declares.
    unsafe {
        let lib = platform::open(what).map_err(|why| {
            Error::runtime_not_found(format!(
                "ONNX Runtime could not be loaded from {label}: {}",
                with_sources(&why)
            ))
        })?;
        // An incompatible library is closed when `lib` drops on an error return.
        let get_base = match lib.get::<unsafe extern "C" fn() -> *const OrtApiBase>(b"OrtGetApiBase\0") {
            Ok(f) => *f,
            Err(_) => {
                return Err(Error::runtime_incompatible(format!(
                    "{label} is not ONNX Runtime (no OrtGetApiBase symbol)"
                )))
            }
        };
        let mapped = platform::file_at_address(get_base as *const c_void).ok_or_else(|| {
            Error::runtime_incompatible(format!("{label}: cannot tell which file the loader mapped"))
        })?;
        if let Some(expected) = expected {
            if !platform::same_file(&mapped, expected) {
                return Err(Error::runtime_incompatible(format!(
                    "the loader mapped {} when asked for {}; not using it",
                    mapped.display(),
                    expected.display()
                )));
            }
        }
        let base = get_base();
        if base.is_null() {
            return Err(Error::runtime_incompatible(format!("{label}: OrtGetApiBase returned null")));
        }
        let v = ((*base).get_version_string)();
        let version =
            if v.is_null() { String::new() } else { CStr::from_ptr(v).to_string_lossy().into_owned() };
        let minor = version.split('.').nth(1).and_then(|m| m.parse::<u32>().ok()).unwrap_or(0);
        let need = required_api_version();
        let api = if minor < need { std::ptr::null() } else { ((*base).get_api)(need) };
        if api.is_null() {
            return Err(Error::runtime_incompatible(format!(
                "ONNX Runtime at {} is version '{version}'; envlight needs API version {need} (ONNX Runtime >= 1.{need})",
                mapped.display()
            )));
        }
        // Keep it loaded for the process: ort opens the same file next and the OS shares the image.
        std::mem::forget(lib);
        Ok(Probe { path: expected.map_or(mapped, Path::to_path_buf), version, api: api as usize })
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

fn load(explicit: Option<&Path>, search_system: bool) -> Result<Runtime, Error> {
    // Before any candidate is opened (loading runs its initialisers), under INIT_LOCK.
    telemetry::disable_unless_set();
    let mut tried = Vec::new();
    let mut incompatible: Option<Error> = None;
    for c in candidates(explicit, search_system)? {
        let probed = match c.source {
            Source::SystemSearch => probe_open(Open::SystemSearch(LIBRARY_NAME), None),
            _ => probe(&c.path),
        };
        match probed {
            Ok(p) => return init_ort(p, c.source),
            Err(e) => {
                if c.authoritative {
                    return Err(Error::new(
                        e.status,
                        format!("{} (from {})", e.message, c.source.describe()),
                    ));
                }
                if e.status == Status::RuntimeIncompatible && incompatible.is_none() {
                    incompatible = Some(e.clone());
                }
                tried.push(format!("{} ({})", c.path.display(), c.source.describe()));
            }
        }
    }
    if let Some(e) = incompatible {
        return Err(e);
    }
    let system = if search_system {
        ""
    } else {
        "; the system's search path is not used unless runtime_search_system is set"
    };
    Err(Error::runtime_not_found(format!(
        "ONNX Runtime ({LIBRARY_NAME}) not found; tried {}{system}. Put it next to the envlight library \
         (scripts/fetch_onnxruntime.sh), or set {ORT_PATH_ENV} or the config's runtime_path to its absolute path",
        if tried.is_empty() { "nothing (the envlight library's directory is unknown)".into() } else { tried.join(", ") },
    )))
}

fn init_ort(p: Probe, source: Source) -> Result<Runtime, Error> {
    let path = p.path.clone();
    let api = p.api;
    let result = std::panic::catch_unwind(|| -> Result<ort::environment::Environment, String> {
        // An absolute, resolved path: ort opens exactly this file (the loader returns the image the
        // probe mapped) and cannot re-resolve it.
        let builder = ort::init_from(&path).map_err(|e| e.to_string())?;
        // ort keeps the first library it was given for the process; it must be the probed one.
        if ort::api() as *const ort::sys::OrtApi as usize != api {
            return Err(
                "ort was already initialised in this process with another ONNX Runtime library".into()
            );
        }
        builder.with_name("envlight").with_telemetry(false).build().map_err(|e| e.to_string())
    });
    match result {
        Ok(Ok(env)) => Ok(Runtime { env, path: p.path, version: p.version, source }),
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
    fn explicit_path_is_authoritative_and_must_be_absolute() {
        let c = candidates(Some(Path::new("/nonexistent/libonnxruntime.so")), true).unwrap();
        assert_eq!(c.len(), 1);
        assert!(c[0].authoritative);
        assert_eq!(c[0].source, Source::ConfigPath);
        for rel in ["libonnxruntime.so", "./libonnxruntime.so", "lib/libonnxruntime.so"] {
            let e = candidates(Some(Path::new(rel)), false).unwrap_err();
            assert_eq!(e.status, Status::InvalidArgument, "{rel}: {e}");
            assert_eq!(runtime(Some(Path::new(rel)), false).unwrap_err().status, Status::InvalidArgument);
        }
    }

    #[test]
    fn probe_reports_missing_and_non_ort_libraries() {
        let e = probe(Path::new("/nonexistent/libonnxruntime.so")).unwrap_err();
        assert_eq!(e.status, Status::RuntimeNotFound);
        assert!(e.message.contains("/nonexistent/libonnxruntime.so"), "{}", e.message);
        // A real shared library that is not ONNX Runtime: the C library, by its absolute path.
        #[cfg(target_os = "linux")]
        {
            let libc_path = platform::file_at_address(libc::getpid as *const c_void).expect("libc is mapped");
            let e = probe(&libc_path).unwrap_err();
            assert_eq!(e.status, Status::RuntimeIncompatible, "{}", e.message);
            assert_eq!(probe(Path::new("libc.so.6")).unwrap_err().status, Status::InvalidArgument);
        }
        // Not a library at all; not a regular file.
        let e = probe(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml").as_path()).unwrap_err();
        assert_eq!(e.status, Status::RuntimeNotFound, "{}", e.message);
        let e = probe(Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap_err();
        assert_eq!(e.status, Status::RuntimeNotFound, "{}", e.message);
        assert!(e.message.contains("not a regular file"), "{}", e.message);
    }

    #[test]
    fn search_order_is_config_env_own_directory_then_opt_in_system() {
        let own = || Some(PathBuf::from("/opt/app/plugins/libenvlight.so"));
        let env_path = PathBuf::from("/opt/ort/lib/libonnxruntime.so");
        let env = Some(env_path.clone());
        // The configured path wins over everything and is the only candidate.
        let c = search_order(Some(Path::new("/a/libonnxruntime.so")), env.clone(), own, true).unwrap();
        assert_eq!(c.iter().map(|c| c.source).collect::<Vec<_>>(), [Source::ConfigPath]);
        // Then the environment variable, alone and authoritative.
        let c = search_order(None, env.clone(), own, true).unwrap();
        assert_eq!((c.len(), c[0].source, c[0].authoritative), (1, Source::EnvironmentVariable, true));
        assert_eq!(c[0].path, env_path);
        let e = search_order(None, Some(PathBuf::from("lib/libonnxruntime.so")), own, true).unwrap_err();
        assert_eq!(e.status, Status::RuntimeNotFound, "{e}");
        // A directory in the variable means the library inside it.
        let dir = std::env::temp_dir();
        let c = search_order(None, Some(dir.clone()), own, false).unwrap();
        assert_eq!(c[0].path, dir.join(LIBRARY_NAME));
        // Otherwise: the directory of the envlight library, and the system only when opted in.
        let c = search_order(None, None, own, false).unwrap();
        assert_eq!(c.len(), 1, "{c:?}");
        assert_eq!(c[0].path, Path::new("/opt/app/plugins").join(LIBRARY_NAME));
        assert!(!c[0].authoritative);
        let c = search_order(None, None, own, true).unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!((c[1].source, c[1].path.as_path()), (Source::SystemSearch, Path::new(LIBRARY_NAME)));
        assert!(search_order(None, None, || None, false).unwrap().is_empty());
        // Every candidate but the opt-in system search is absolute.
        for c in search_order(None, None, own, true).unwrap() {
            assert!(c.path.is_absolute() || c.source == Source::SystemSearch, "{c:?}");
        }
    }

    #[test]
    fn real_search_order_starts_from_our_own_image() {
        let c = candidates(None, false).unwrap();
        if std::env::var_os(ORT_PATH_ENV).is_some_and(|v| !v.is_empty()) {
            assert_eq!(c[0].source, Source::EnvironmentVariable);
        } else {
            let own = platform::own_image_file().expect("our image is known");
            assert_eq!(c[0].path, own.parent().unwrap().join(LIBRARY_NAME));
        }
    }
}
