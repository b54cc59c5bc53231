//! Mutated ONNX bytes through the model loader (seeded with tests/fixtures/*.onnx and the
//! shipped model): every outcome is `Ok` or a `ModelInvalid`-style error, never a panic.
#![no_main]
use envlight::model::{Model, ModelOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let options = ModelOptions::default();
    if let Ok(model) = Model::from_bytes(data, &options) {
        let (w, h) = model.input_size();
        let input = vec![0.5f32; (w * h * 3) as usize];
        if let Ok(sh) = model.run(&input) {
            assert!(sh.is_finite());
        }
    }
});
