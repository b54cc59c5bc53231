//! Shared helpers for the integration tests that need ONNX Runtime.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

pub fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mean_color.onnx")
}

/// True when the ORT-dependent tests should run. When ONNX Runtime cannot be loaded this
/// panics with instructions, unless `ENVLIGHT_SKIP_ORT=1` (then the caller skips, saying so).
pub fn ort_available() -> bool {
    match envlight::runtime::runtime(None, false) {
        Ok(rt) => {
            eprintln!("using ONNX Runtime {} from {}", rt.version(), rt.path().display());
            true
        }
        Err(e) => {
            if std::env::var("ENVLIGHT_SKIP_ORT").as_deref() == Ok("1") {
                eprintln!("SKIPPED (ENVLIGHT_SKIP_ORT=1): ONNX Runtime unavailable: {e}");
                false
            } else {
                panic!(
                    "ONNX Runtime is required for this test but could not be loaded: {e}\n\
                     Run scripts/fetch_onnxruntime.sh (it puts libonnxruntime.so next to target/debug), \
                     or set ENVLIGHT_ORT_PATH, or set ENVLIGHT_SKIP_ORT=1 to skip."
                )
            }
        }
    }
}
