//! The missing / incompatible ONNX Runtime paths. Its own test binary: ONNX Runtime can be
//! initialised only once per process, and nothing here may initialise it.

use std::path::{Path, PathBuf};

use envlight::estimator::{Estimator, EstimatorConfig, Method, ModelSource};
use envlight::frame::Frame;
use envlight::Status;

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mean_color.onnx")
}

const BOGUS: &str = "/nonexistent/dir/libonnxruntime.so";

fn cnn_config(runtime: &str, fallback: bool) -> EstimatorConfig {
    EstimatorConfig {
        method: Method::Cnn,
        model: ModelSource::File(fixture()),
        runtime_path: Some(PathBuf::from(runtime)),
        fallback_to_classical: fallback,
        ..EstimatorConfig::default()
    }
}

#[test]
fn missing_runtime_is_a_status() {
    let e = envlight::runtime::runtime(Some(Path::new(BOGUS)), false).unwrap_err();
    assert_eq!(e.status, Status::RuntimeNotFound);
    assert!(e.message.contains(BOGUS), "{e}");
    let e = Estimator::new(cnn_config(BOGUS, false)).unwrap_err();
    assert_eq!(e.status, Status::RuntimeNotFound, "{e}");
}

#[test]
fn non_ort_library_is_incompatible() {
    // Any real shared library that is not ONNX Runtime, by its absolute path.
    #[cfg(target_os = "linux")]
    for lib in ["/lib/x86_64-linux-gnu/libm.so.6", "/usr/lib/x86_64-linux-gnu/libm.so.6", "/lib64/libm.so.6"]
    {
        if Path::new(lib).exists() {
            let e = Estimator::new(cnn_config(lib, false)).unwrap_err();
            assert_eq!(e.status, Status::RuntimeIncompatible, "{e}");
        }
    }
    // A bare name is never searched for: it is a configuration error, with or without fallback.
    for fallback in [false, true] {
        let e = Estimator::new(cnn_config("libc.so.6", fallback)).unwrap_err();
        assert_eq!(e.status, Status::InvalidArgument, "{e}");
    }
}

#[test]
fn fallback_uses_classical_and_flags_it() {
    let est = Estimator::new(cnn_config(BOGUS, true)).unwrap();
    assert!(est.uses_fallback());
    assert_eq!(est.method_in_use(), Method::Classical);
    assert_eq!(est.fallback_reason().unwrap().status, Status::RuntimeNotFound);
    let classical =
        Estimator::new(EstimatorConfig { method: Method::Classical, ..EstimatorConfig::default() }).unwrap();
    assert!(!classical.uses_fallback());
    let buf: Vec<u8> = (0..256 * 192 * 4).map(|i| (i % 251) as u8).collect();
    let frame = Frame::rgba_tight(&buf, 256, 192).unwrap();
    let a = est.estimate(&frame, None, None).unwrap();
    let b = classical.estimate(&frame, None, None).unwrap();
    assert!(a.used_fallback);
    assert!(!b.used_fallback);
    assert_eq!(a.sh_camera, b.sh_camera);
    assert!(a.sh_camera.is_finite());
    // Nothing in this process has loaded ONNX Runtime.
    assert!(envlight::runtime::loaded().is_none());
}
