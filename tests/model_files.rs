//! Model files and models that must be refused promptly, with a documented status, before
//! anything large is read or allocated (`src/model_limits.rs`): a FIFO, `/dev/zero`, a directory,
//! a file over 64 MiB, inputs over 1024×1024, external data. Statuses are the same with and
//! without the classical fallback: these are configuration errors, not a missing runtime.
mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use envlight::estimator::{Estimator, EstimatorConfig, Method, ModelSource};
use envlight::frame::Frame;
use envlight::model::{Model, ModelOptions};
use envlight::model_limits::MAX_MODEL_BYTES;
use envlight::Status;

fn bound_model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/models").join(name)
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("envlight-model-files-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Creates a CNN estimator from `path` with and without the fallback; both must fail with
/// `status` within `limit`.
fn refused(path: &Path, status: Status, limit: Duration) {
    for fallback in [false, true] {
        let t = Instant::now();
        let cfg = EstimatorConfig {
            method: Method::Cnn,
            model: ModelSource::File(path.to_path_buf()),
            fallback_to_classical: fallback,
            ..EstimatorConfig::default()
        };
        let e = Estimator::new(cfg).unwrap_err();
        assert_eq!(e.status, status, "{}: {e}", path.display());
        assert!(t.elapsed() < limit, "{}: took {:?}", path.display(), t.elapsed());
    }
}

#[test]
fn special_files_are_refused_at_once() {
    let dir = scratch("special");
    let fifo = dir.join("model.fifo");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo reads a NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    // No writer ever opens the FIFO: a blocking open would hang here forever.
    refused(&fifo, Status::InvalidArgument, Duration::from_secs(2));
    refused(Path::new("/dev/zero"), Status::InvalidArgument, Duration::from_secs(2));
    refused(&dir, Status::InvalidArgument, Duration::from_secs(2));
    // A missing file is still Io (and would fall back).
    let e = Model::from_file(&dir.join("missing.onnx"), &ModelOptions::default()).unwrap_err();
    assert_eq!(e.status, Status::Io, "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_model_over_64_mib_is_refused_without_reading_it() {
    let dir = scratch("big");
    let f = dir.join("big.onnx");
    // Sparse, so the test writes nothing close to 64 MiB.
    std::fs::File::create(&f).unwrap().set_len(MAX_MODEL_BYTES + 1).unwrap();
    refused(&f, Status::InvalidArgument, Duration::from_secs(2));
    let e =
        Model::from_bytes(&vec![0u8; MAX_MODEL_BYTES as usize + 1], &ModelOptions::default()).unwrap_err();
    assert_eq!(e.status, Status::InvalidArgument, "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn model_inputs_are_bounded_at_1024() {
    if !common::ort_available() {
        return;
    }
    for name in ["input_1025.onnx", "input_8192.onnx"] {
        refused(&bound_model(name), Status::InvalidArgument, Duration::from_secs(10));
    }
    // The bound itself is accepted and runs.
    let m = Model::from_file(&bound_model("input_1024.onnx"), &ModelOptions::default()).unwrap();
    assert_eq!(m.input_size(), (1024, 1024));
    let px = vec![128u8; 64 * 48 * 4];
    let sh = m.estimate(&Frame::rgba_tight(&px, 64, 48).unwrap()).unwrap();
    // A constant 128 frame, upscaled 64×48 -> 1024×1024 by the resize filter: the mean moves by
    // less than a 255th (measured 0.50291 against 128/255 = 0.50196).
    assert!((sh.rgb[0][0] - 128.0 / 255.0).abs() < 1.0 / 255.0, "{:?}", sh.rgb[0][0]);
}

#[test]
fn external_data_is_refused() {
    if !common::ort_available() {
        return;
    }
    let e = Model::from_file(&bound_model("external_data.onnx"), &ModelOptions::default()).unwrap_err();
    assert_eq!(e.status, Status::ModelInvalid, "{e}");
    assert!(e.message.contains("external data"), "{e}");
}
