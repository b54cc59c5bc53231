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
//! * A model must be self-contained: a tensor stored outside the `.onnx` bytes (ONNX "external
//!   data") is `ModelInvalid`. ONNX Runtime resolves such a tensor's file relative to the process's
//!   working directory when a model comes from bytes (measured with 1.31.1: a model naming
//!   `weights.bin` read `./weights.bin`), so a model would make envlight read files the caller did
//!   not name. [`check_self_contained`] walks the protobuf (every tensor of the graph, its nodes'
//!   attributes, subgraphs, sparse tensors, functions and training graphs) before ONNX Runtime
//!   sees the bytes; bytes it cannot parse as ONNX are `ModelInvalid` too.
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

/// Which messages of `onnx.proto` can hold a tensor, and through which fields. Field numbers are
/// those of `onnx/onnx.proto` (IR version 10); anything else is skipped as opaque.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Message {
    Model,
    Graph,
    Node,
    Attribute,
    Tensor,
    SparseTensor,
    Function,
    TrainingInfo,
}

impl Message {
    /// The message type of length-delimited field `field`, when it is one that can hold a tensor.
    fn child(self, field: u64) -> Option<Message> {
        use Message::*;
        match (self, field) {
            (Model, 7) => Some(Graph),
            (Model, 20) => Some(TrainingInfo),
            (Model, 25) => Some(Function),
            (Graph, 1) => Some(Node),
            (Graph, 5) => Some(Tensor),
            (Graph, 15) => Some(SparseTensor),
            (Node, 5) => Some(Attribute),
            (Attribute, 5) | (Attribute, 10) => Some(Tensor),
            (Attribute, 6) | (Attribute, 11) => Some(Graph),
            (Attribute, 22) | (Attribute, 23) => Some(SparseTensor),
            (SparseTensor, 1) | (SparseTensor, 2) => Some(Tensor),
            (Function, 7) => Some(Node),
            (TrainingInfo, 1) | (TrainingInfo, 2) => Some(Graph),
            _ => None,
        }
    }
}

/// `TensorProto.external_data` and `TensorProto.data_location` (`EXTERNAL` = 1).
const TENSOR_EXTERNAL_DATA: u64 = 13;
const TENSOR_DATA_LOCATION: u64 = 14;
/// Deeper nesting is refused (protobuf's own default recursion limit is 100).
const MAX_DEPTH: u32 = 64;

/// The self-containment rule of the module docs: `ModelInvalid` when any tensor refers to
/// external data, or when the bytes do not parse as protobuf.
pub fn check_self_contained(bytes: &[u8]) -> Result<(), Error> {
    scan(bytes, Message::Model, 0)
}

fn varint(b: &[u8], i: &mut usize) -> Option<u64> {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let byte = *b.get(*i)?;
        *i += 1;
        v |= u64::from(byte & 0x7f) << shift;
        if byte & 0x80 == 0 {
            return Some(v);
        }
    }
    None
}

fn scan(b: &[u8], msg: Message, depth: u32) -> Result<(), Error> {
    let malformed = || Error::model_invalid("the model is not a valid ONNX protobuf");
    if depth > MAX_DEPTH {
        return Err(Error::model_invalid(format!("the model nests messages deeper than {MAX_DEPTH}")));
    }
    let mut i = 0;
    while i < b.len() {
        let key = varint(b, &mut i).ok_or_else(malformed)?;
        let (field, wire) = (key >> 3, key & 7);
        if field == 0 {
            return Err(malformed());
        }
        match wire {
            0 => {
                let v = varint(b, &mut i).ok_or_else(malformed)?;
                if msg == Message::Tensor && field == TENSOR_DATA_LOCATION && v == 1 {
                    return Err(external());
                }
            }
            1 | 5 => {
                i = i
                    .checked_add(if wire == 1 { 8 } else { 4 })
                    .filter(|e| *e <= b.len())
                    .ok_or_else(malformed)?;
            }
            2 => {
                let len = varint(b, &mut i).ok_or_else(malformed)?;
                let end = usize::try_from(len).ok().and_then(|l| i.checked_add(l)).filter(|e| *e <= b.len());
                let end = end.ok_or_else(malformed)?;
                if msg == Message::Tensor && field == TENSOR_EXTERNAL_DATA {
                    return Err(external());
                }
                if let Some(child) = msg.child(field) {
                    scan(&b[i..end], child, depth + 1)?;
                }
                i = end;
            }
            // Groups (3, 4) are not used by onnx.proto; 6 and 7 do not exist.
            _ => return Err(malformed()),
        }
    }
    Ok(())
}

fn external() -> Error {
    Error::model_invalid(
        "the model stores a tensor outside the .onnx file (ONNX external data); envlight loads only \
         self-contained models, so that a model never makes it read other files",
    )
}

/// Reads a model file under the rules of the module docs.
pub fn read_model_file(path: &Path) -> Result<Vec<u8>, Error> {
    let shown = path.display();
    let mut file =
        open_nonblocking(path).map_err(|e| Error::io(format!("cannot open model file {shown}: {e}")))?;
    #[cfg(windows)]
    if let Some(what) = windows_non_disk(&file) {
        return Err(Error::invalid_argument(format!(
            "model_path {shown} is not a regular file (it is {what})"
        )));
    }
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
/// regular file ignore `O_NONBLOCK`. On Windows `FILE_FLAG_BACKUP_SEMANTICS`, without which a
/// directory cannot be opened at all (it would be an I/O error rather than "not a regular file").
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY);
    }
    #[cfg(windows)]
    {
        use std::os::windows::fs::OpenOptionsExt;
        options.custom_flags(windows_sys::Win32::Storage::FileSystem::FILE_FLAG_BACKUP_SEMANTICS);
    }
    options.open(path)
}

/// What an open Windows handle is when it is not a file on a disk (a device such as `NUL` or
/// `CON`, a pipe), whose metadata Windows may not even report.
#[cfg(windows)]
fn windows_non_disk(file: &std::fs::File) -> Option<&'static str> {
    use std::os::windows::io::AsRawHandle;
    use windows_sys::Win32::Storage::FileSystem::{
        GetFileType, FILE_TYPE_CHAR, FILE_TYPE_DISK, FILE_TYPE_PIPE,
    };
    // SAFETY: the handle is open for the duration of the call.
    match unsafe { GetFileType(file.as_raw_handle() as _) } {
        FILE_TYPE_DISK => None,
        FILE_TYPE_CHAR => Some("a character device"),
        FILE_TYPE_PIPE => Some("a pipe"),
        _ => Some("not a regular file"),
    }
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

    /// A protobuf field: key then payload.
    fn field(num: u64, wire: u64, payload: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        let put = |mut v: u64, out: &mut Vec<u8>| loop {
            let b = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                out.push(b);
                break;
            }
            out.push(b | 0x80);
        };
        put(num << 3 | wire, &mut out);
        if wire == 2 {
            put(payload.len() as u64, &mut out);
        }
        out.extend_from_slice(payload);
        out
    }

    #[test]
    fn external_data_anywhere_is_refused() {
        let name = field(8, 2, b"w");
        let located = [name.clone(), field(14, 0, &[1])].concat();
        let listed = [name.clone(), field(13, 2, &field(1, 2, b"location"))].concat();
        let inline = [name.clone(), field(9, 2, &[0; 8])].concat();
        let graph_with = |tensor: &[u8]| field(7, 2, &field(5, 2, tensor));
        assert!(check_self_contained(&graph_with(&inline)).is_ok());
        for t in [&located, &listed] {
            // As an initializer, inside a Constant node's attribute, in a subgraph of an If node,
            // as the values of a sparse initializer, in a function body.
            let attr_t = field(7, 2, &field(1, 2, &field(5, 2, &field(5, 2, t))));
            let subgraph = field(7, 2, &field(1, 2, &field(5, 2, &field(6, 2, &field(5, 2, t)))));
            let sparse = field(7, 2, &field(15, 2, &field(1, 2, t)));
            let function = field(25, 2, &field(7, 2, &field(5, 2, &field(5, 2, t))));
            for m in [graph_with(t), attr_t, subgraph, sparse, function] {
                let e = check_self_contained(&m).unwrap_err();
                assert_eq!(e.status, Status::ModelInvalid);
                assert!(e.message.contains("external data"), "{e}");
            }
        }
        // data_location = DEFAULT (0) is fine; a 14 outside a tensor is not a data location.
        assert!(check_self_contained(&graph_with(&[name.clone(), field(14, 0, &[0])].concat())).is_ok());
        assert!(check_self_contained(&field(14, 0, &[1])).is_ok());
        // Malformed: truncated length, a group, field 0.
        for bad in [&[0x3a, 0x05, 0x01][..], &[0x0b], &[0x00, 0x00]] {
            assert_eq!(check_self_contained(bad).unwrap_err().status, Status::ModelInvalid);
        }
        // Nesting beyond the bound.
        // Graph.node (1) -> Node.attribute (5) -> Attribute.g (6) -> Graph: three levels a round.
        let mut deep = field(5, 2, &inline);
        for _ in 0..40 {
            deep = field(1, 2, &field(5, 2, &field(6, 2, &deep)));
        }
        assert_eq!(check_self_contained(&field(7, 2, &deep)).unwrap_err().status, Status::ModelInvalid);
        // The same chain within the bound is accepted.
        let mut shallow = field(5, 2, &inline);
        for _ in 0..10 {
            shallow = field(1, 2, &field(5, 2, &field(6, 2, &shallow)));
        }
        assert!(check_self_contained(&field(7, 2, &shallow)).is_ok());
    }

    #[test]
    fn shipped_and_fixture_models_are_self_contained() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        for m in ["model/envlight.onnx", "tests/fixtures/mean_color.onnx", "tests/c/nonfinite.onnx"] {
            let b = std::fs::read(root.join(m)).unwrap();
            check_self_contained(&b).unwrap_or_else(|e| panic!("{m}: {e}"));
        }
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
