//! The platform loader, used so that the file that is loaded is exactly the file that was chosen:
//! which file holds a given code address, how a library is opened (absolute paths only, or the
//! loader's own search when the host opted in), and whether two paths are one file.

use std::ffi::c_void;
use std::path::{Path, PathBuf};

/// How a candidate is handed to the platform loader.
pub(super) enum Open<'a> {
    /// Exactly this file (an absolute, resolved path).
    Exactly(&'a Path),
    /// The loader's own search for a bare file name (only with `runtime_search_system`):
    /// `dlopen(name)` on Unix, `LoadLibraryExW(name, LOAD_LIBRARY_SEARCH_DEFAULT_DIRS)` on Windows.
    SystemSearch(&'a str),
}

/// Opens a library: on Unix with `RTLD_NOW` (unresolved symbols fail here, with the loader's
/// message, rather than later inside ort) and `RTLD_LOCAL` (ONNX Runtime's symbols stay out of the
/// global namespace). On Windows an absolute path is loaded with `LOAD_LIBRARY_SEARCH_DLL_LOAD_DIR |
/// LOAD_LIBRARY_SEARCH_DEFAULT_DIRS`, so that neither the DLL nor its dependencies are taken from
/// the working directory or `PATH`; the system search uses `LOAD_LIBRARY_SEARCH_DEFAULT_DIRS` alone
/// (application directory, System32, `AddDllDirectory` directories).
///
/// Safety: loading a library runs its initialisers.
pub(super) unsafe fn open(what: Open<'_>) -> Result<libloading::Library, libloading::Error> {
    #[cfg(unix)]
    {
        use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
        match what {
            Open::Exactly(p) => Library::open(Some(p), RTLD_NOW | RTLD_LOCAL).map(Into::into),
            Open::SystemSearch(name) => Library::open(Some(name), RTLD_NOW | RTLD_LOCAL).map(Into::into),
        }
    }
    #[cfg(windows)]
    {
        use libloading::os::windows::{
            Library, LOAD_LIBRARY_SEARCH_DEFAULT_DIRS, LOAD_LIBRARY_SEARCH_DLL_LOAD_DIR,
        };
        match what {
            Open::Exactly(p) => Library::load_with_flags(
                p,
                LOAD_LIBRARY_SEARCH_DLL_LOAD_DIR | LOAD_LIBRARY_SEARCH_DEFAULT_DIRS,
            )
            .map(Into::into),
            Open::SystemSearch(name) => {
                Library::load_with_flags(name, LOAD_LIBRARY_SEARCH_DEFAULT_DIRS).map(Into::into)
            }
        }
    }
}

/// The absolute, resolved path of the file mapped at `addr` (a function of a loaded image), or
/// `None` when the platform cannot say.
///
/// Linux and Android read `/proc/self/maps`, the kernel's record of what is mapped: `dladdr` returns
/// the name the library was opened by, which is relative when the host opened it by a relative
/// path and would then be joined with whatever the working directory is now.
pub(super) fn file_at_address(addr: *const c_void) -> Option<PathBuf> {
    #[cfg(any(target_os = "linux", target_os = "android"))]
    {
        if let Some(p) = proc_maps_file(addr as usize) {
            return resolve(&p);
        }
    }
    #[cfg(unix)]
    {
        use std::ffi::CStr;
        use std::os::unix::ffi::OsStrExt;
        // SAFETY: dladdr only reads the loader's tables; `info` is a plain C struct it fills in, and
        // `dli_fname` (when non-null) is a NUL-terminated string owned by the loader.
        let name = unsafe {
            let mut info: libc::Dl_info = std::mem::zeroed();
            if libc::dladdr(addr, &mut info) == 0 || info.dli_fname.is_null() {
                return None;
            }
            PathBuf::from(std::ffi::OsStr::from_bytes(CStr::from_ptr(info.dli_fname).to_bytes()))
        };
        // A relative name would be resolved against today's working directory: refuse it.
        name.is_absolute().then(|| resolve(&name)).flatten()
    }
    #[cfg(windows)]
    {
        module_file_at(addr)
    }
}

/// The pathname column of the `/proc/self/maps` line whose range holds `addr`.
#[cfg(any(target_os = "linux", target_os = "android"))]
fn proc_maps_file(addr: usize) -> Option<PathBuf> {
    use std::io::BufRead;
    use std::os::unix::ffi::OsStrExt;
    let maps = std::fs::File::open("/proc/self/maps").ok()?;
    for line in std::io::BufReader::new(maps).split(b'\n') {
        let line = line.ok()?;
        // "start-end perms offset dev inode   pathname" (the pathname may contain spaces).
        let mut fields = line.splitn(6, |b| *b == b' ');
        let range = fields.next()?;
        let dash = range.iter().position(|b| *b == b'-')?;
        let hex = |s: &[u8]| usize::from_str_radix(std::str::from_utf8(s).ok()?, 16).ok();
        let (start, end) = (hex(&range[..dash])?, hex(&range[dash + 1..])?);
        if !(start..end).contains(&addr) {
            continue;
        }
        let path = fields.nth(4)?.trim_ascii_start();
        return path.starts_with(b"/").then(|| PathBuf::from(std::ffi::OsStr::from_bytes(path)));
    }
    None
}

/// The file of the loaded module that contains `addr`.
#[cfg(windows)]
fn module_file_at(addr: *const c_void) -> Option<PathBuf> {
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
        if GetModuleHandleExW(
            GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
            addr as *const u16,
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
        resolve(&PathBuf::from(std::ffi::OsString::from_wide(&buf[..n])))
    }
}

/// An absolute path with every symbolic link resolved, or `None` when it does not exist. On Windows
/// the `\\?\` prefix that `canonicalize` adds to drive paths is removed again, so that the path
/// reads (and is reported) as the host wrote it.
pub(super) fn resolve(p: &Path) -> Option<PathBuf> {
    let r = std::fs::canonicalize(p).ok()?;
    #[cfg(windows)]
    {
        let s = r.as_os_str().to_string_lossy();
        if let Some(rest) = s.strip_prefix(r"\\?\") {
            if rest.as_bytes().get(1) == Some(&b':') {
                return Some(PathBuf::from(rest));
            }
        }
    }
    Some(r)
}

/// True when `a` and `b` name the same file (device and inode on Unix; resolved paths elsewhere).
pub(super) fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (resolve(a), resolve(b)) {
            (Some(x), Some(y)) => x.as_os_str().eq_ignore_ascii_case(y.as_os_str()),
            _ => false,
        }
    }
}

/// The file that holds envlight's own code: `libenvlight.so` / `envlight.dll` / `.dylib` for C
/// and Unity hosts, the executable when envlight is linked statically.
pub(super) fn own_image_file() -> Option<PathBuf> {
    file_at_address(own_image_file as *const () as *const c_void)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn own_image_is_an_absolute_existing_file() {
        let p = own_image_file().expect("the platform names our own image");
        assert!(p.is_absolute(), "{}", p.display());
        assert!(p.is_file(), "{}", p.display());
        // Statically linked into this test binary: the image is the executable.
        assert!(same_file(&p, &std::env::current_exe().unwrap()), "{} vs the test executable", p.display());
    }

    #[test]
    fn same_file_sees_through_symlinks() {
        let dir = std::env::temp_dir().join(format!("envlight-same-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b, c) = (dir.join("a"), dir.join("b"), dir.join("c"));
        std::fs::write(&a, b"x").unwrap();
        std::fs::write(&c, b"x").unwrap();
        let _ = std::fs::remove_file(&b);
        #[cfg(unix)]
        std::os::unix::fs::symlink(&a, &b).unwrap();
        #[cfg(unix)]
        assert!(same_file(&a, &b));
        assert!(!same_file(&a, &c), "equal contents are not the same file");
        assert!(!same_file(&a, &dir.join("missing")));
        assert_eq!(resolve(&dir.join("missing")), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
