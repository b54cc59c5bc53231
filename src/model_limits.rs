//! The resource bounds on a model, checked before anything large is read or allocated: what a
//! model file may be, how large a model may be, how large its input may be. A host passes paths
//! and models it may not control (a path typed by a user, a download); none of them may hang the
//! caller or take the process's memory.
//!
//! * A model file must be a regular file. It is opened once (without blocking: `O_NONBLOCK` on
//!   Unix, so a FIFO does not wait for a writer), the opened handle is `fstat`ed — never the path,
//!   which could be swapped — and anything else (a FIFO, `/dev/zero`, a directory, a socket) is
//!   `InvalidArgument` at once.
//! * A model is at most [`MAX_MODEL_BYTES`] (64 MiB; the shipped model is 4 MB), whether it comes
//!   from a file or from bytes: `InvalidArgument` above. A file is read with that cap, so one that
//!   grows while it is read is still refused rather than read to the end.
//! * The model input is at most [`MAX_INPUT_SIDE`] × [`MAX_INPUT_SIDE`] (1024; the shipped model
//!   takes 64×48): `InvalidArgument` above, checked when the model loads, before any input buffer
//!   exists.
//!
//! A missing or unreadable regular file stays `Io` (the classical fallback may stand in).

use std::io::Read;
use std::path::Path;

use crate::error::Error;

/// The largest model accepted, in bytes (file or bytes).
pub const MAX_MODEL_BYTES: u64 = 64 << 20;

/// The largest model input height or width, in pixels.
pub const MAX_INPUT_SIDE: i64 = 1024;

/// The size rule: `InvalidArgument` above [`MAX_MODEL_BYTES`].
pub fn check_model_size(len: u64, what: &str) -> Result<(), Error> {
    if len > MAX_MODEL_BYTES {
        return Err(Error::invalid_argument(format!(
            "{what} is {len} bytes; models are limited to {MAX_MODEL_BYTES} bytes (64 MiB)"
        )));
    }
    Ok(())
}

/// The input-size rule: `InvalidArgument` when the model's H or W exceeds [`MAX_INPUT_SIDE`].
pub fn check_input_size(height: i64, width: i64) -> Result<(), Error> {
    if height > MAX_INPUT_SIDE || width > MAX_INPUT_SIDE {
        return Err(Error::invalid_argument(format!(
            "the model input is {height}x{width} (HxW); at most {MAX_INPUT_SIDE}x{MAX_INPUT_SIDE} is supported"
        )));
    }
    Ok(())
}

/// Reads a model file under the rules of the module docs.
pub fn read_model_file(path: &Path) -> Result<Vec<u8>, Error> {
    let shown = path.display();
    let mut file =
        open_nonblocking(path).map_err(|e| Error::io(format!("cannot open model file {shown}: {e}")))?;
    let meta = file.metadata().map_err(|e| Error::io(format!("cannot stat model file {shown}: {e}")))?;
    if !meta.is_file() {
        return Err(Error::invalid_argument(format!(
            "model_path {shown} is not a regular file (it is {})",
            describe(&meta.file_type())
        )));
    }
    check_model_size(meta.len(), &format!("model file {shown}"))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // One byte over the cap tells a file that grew after fstat from one that is exactly at it.
    (&mut file)
        .take(MAX_MODEL_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(format!("cannot read model file {shown}: {e}")))?;
    check_model_size(bytes.len() as u64, &format!("model file {shown}"))?;
    Ok(bytes)
}

/// Opens for reading without waiting: on Unix `O_NONBLOCK` (a FIFO with no writer would block
/// `open` forever) and `O_NOCTTY` (a terminal never becomes our controlling terminal). Reads of a
/// regular file ignore `O_NONBLOCK`.
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY);
    }
    options.open(path)
}

fn describe(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Status;

    #[test]
    fn size_and_input_bounds() {
        assert!(check_model_size(MAX_MODEL_BYTES, "m").is_ok());
        assert_eq!(check_model_size(MAX_MODEL_BYTES + 1, "m").unwrap_err().status, Status::InvalidArgument);
        assert!(check_input_size(1024, 1024).is_ok());
        assert!(check_input_size(48, 64).is_ok());
        assert_eq!(check_input_size(1025, 64).unwrap_err().status, Status::InvalidArgument);
        assert_eq!(check_input_size(64, 8192).unwrap_err().status, Status::InvalidArgument);
    }

    #[test]
    fn regular_files_are_read_and_nothing_else() {
        let dir = std::env::temp_dir().join(format!("envlight-model-limits-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("m.onnx");
        std::fs::write(&f, b"model bytes").unwrap();
        assert_eq!(read_model_file(&f).unwrap(), b"model bytes");
        let e = read_model_file(&dir).unwrap_err();
        assert_eq!(e.status, Status::InvalidArgument, "{e}");
        assert!(e.message.contains("directory"), "{e}");
        assert_eq!(read_model_file(&dir.join("missing")).unwrap_err().status, Status::Io);
        #[cfg(unix)]
        {
            let e = read_model_file(Path::new("/dev/zero")).unwrap_err();
            assert_eq!(e.status, Status::InvalidArgument, "{e}");
            assert!(e.message.contains("character device"), "{e}");
            let fifo = dir.join("fifo");
            let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
            // SAFETY: mkfifo reads a NUL-terminated path.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
            let t = std::time::Instant::now();
            let e = read_model_file(&fifo).unwrap_err();
            assert_eq!(e.status, Status::InvalidArgument, "{e}");
            assert!(e.message.contains("FIFO"), "{e}");
            assert!(t.elapsed().as_secs() < 2, "a FIFO must not block: {:?}", t.elapsed());
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn oversized_files_are_refused_before_reading() {
        let dir = std::env::temp_dir().join(format!("envlight-model-big-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("big.onnx");
        // Sparse: set_len does not write the 64 MiB.
        let file = std::fs::File::create(&f).unwrap();
        file.set_len(MAX_MODEL_BYTES + 1).unwrap();
        let e = read_model_file(&f).unwrap_err();
        assert_eq!(e.status, Status::InvalidArgument, "{e}");
        file.set_len(MAX_MODEL_BYTES).unwrap();
        assert_eq!(read_model_file(&f).unwrap().len() as u64, MAX_MODEL_BYTES);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
