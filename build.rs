// Embeds the shipped model when `model/envlight.onnx` exists; otherwise the library
// is built without an embedded CNN and `envlight_estimate_sh` uses the classical estimator.
use std::path::Path;

fn main() {
    println!("cargo:rustc-check-cfg=cfg(envlight_embedded_model)");
    println!("cargo:rerun-if-changed=model/envlight.onnx");
    let manifest = std::env::var("CARGO_MANIFEST_DIR").unwrap();
    if Path::new(&manifest).join("model/envlight.onnx").exists() {
        println!("cargo:rustc-cfg=envlight_embedded_model");
    }
}
