//! The bodies of the fuzz targets. `fuzz_targets/*.rs` hand libFuzzer's input to these functions.
//! CI (`scripts/fuzz_replay.sh`, from `.ci/run`) builds the targets and replays every file of every
//! committed corpus (`fuzz/corpus/<target>/`, `-runs=0`), so a corpus entry that once found a bug
//! stays a regression test. Campaigns: `scripts/fuzz_campaign.sh`; results in docs/robustness.md.
//!
//! Each body asserts the library's contract for its input: no panic crosses the API, every error
//! is a documented status, outputs are finite, and on error nothing was written.

pub mod c_boundary;
pub mod frame_descriptor;
pub mod model_loader;
pub mod model_shipped;
pub mod panorama_decoder;

use std::path::{Path, PathBuf};

/// The repository root (the fuzz crate lives in `fuzz/`).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("fuzz/ has a parent").to_path_buf()
}

/// Points envlight at the repository's ONNX Runtime unless `ENVLIGHT_ORT_PATH` is already set: the
/// fuzz binaries live in `fuzz/target/...`, where no runtime is installed next to them.
pub fn use_repo_runtime() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if std::env::var_os(envlight::runtime::ORT_PATH_ENV).is_none() {
            let ort = repo_root().join("third_party/onnxruntime/lib").join(envlight::runtime::LIBRARY_NAME);
            std::env::set_var(envlight::runtime::ORT_PATH_ENV, ort);
        }
    });
}
