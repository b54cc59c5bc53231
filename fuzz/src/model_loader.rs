//! Arbitrary bytes as an ONNX model through `Model::from_bytes` (ONNX Runtime's parser and session
//! creation, then envlight's contract checks: names, shapes, metadata, the size and input bounds)
//! and, when a model loads, one run on a fixed input and one estimate on a frame (through the
//! reused input buffer). Seeds (`scripts/fuzz_campaign.sh`): the test fixtures
//! (`tests/fixtures/*.onnx`, `tests/c/*.onnx`) and the bound models (`tests/c/models/*.onnx`). The shipped 4 MB model is mutated by `model_shipped`.
use envlight::frame::Frame;
use envlight::model::{Model, ModelOptions};
use envlight::model_limits::MAX_INPUT_SIDE;
use envlight::Status;

pub fn run(data: &[u8]) {
    crate::use_repo_runtime();
    check(data);
}

/// Loads `bytes` as a model and checks what the library promises about the outcome.
pub fn check(bytes: &[u8]) {
    let options = ModelOptions::default();
    let model = match Model::from_bytes(bytes, &options) {
        Ok(m) => m,
        Err(e) => {
            assert!(
                matches!(e.status, Status::ModelInvalid | Status::InvalidArgument),
                "unexpected status {:?}: {}",
                e.status,
                e.message
            );
            return;
        }
    };
    let (w, h) = model.input_size();
    assert!((1..=MAX_INPUT_SIDE as u32).contains(&w) && (1..=MAX_INPUT_SIDE as u32).contains(&h), "{w}x{h}");
    let input = vec![0.5f32; 3 * w as usize * h as usize];
    match model.run(&input) {
        Ok(sh) => assert!(sh.is_finite()),
        Err(e) => assert_eq!(e.status, Status::Inference, "{}", e.message),
    }
    let px: Vec<u8> = (0..32 * 24 * 4).map(|i| (i * 7 % 251) as u8).collect();
    let frame = Frame::rgba_tight(&px, 32, 24).expect("a valid frame");
    match model.estimate(&frame) {
        Ok(sh) => assert!(sh.is_finite()),
        Err(e) => assert_eq!(e.status, Status::Inference, "{}", e.message),
    }
}
