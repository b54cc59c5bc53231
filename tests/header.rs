//! The checked-in C header `include/envlight.h` must be exactly what cbindgen generates from
//! `src/ffi/` with `cbindgen.toml`, plus what cbindgen cannot generate
//! (`envlight::ffi::header::after_includes`: the enum constants declared once by `c_enum!`, the
//! struct initialisers). Regenerate with `ENVLIGHT_BLESS=1 cargo test --test header`.
use std::path::Path;

fn generate() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut config = cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml");
    // What cbindgen cannot generate (the C enums' constants, the initialiser macros).
    config.after_includes = Some(envlight::ffi::header::after_includes());
    // cbindgen follows `pub mod` from mod.rs to types.rs, estimator.rs and sh.rs; naming those
    // files again would declare every item twice.
    let builder = cbindgen::Builder::new().with_config(config).with_src(root.join("src/ffi/mod.rs"));
    let bindings = builder.generate().expect("cbindgen failed on src/ffi/");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("header is UTF-8")
}

#[test]
fn header_is_fresh() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/envlight.h");
    let generated = generate();
    if std::env::var_os("ENVLIGHT_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&path, &generated).expect("write include/envlight.h");
        return;
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    if checked_in != generated {
        let line = checked_in
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .map_or_else(|| "length differs".to_string(), |i| format!("first difference at line {}", i + 1));
        panic!(
            "include/envlight.h is stale ({line}); run `ENVLIGHT_BLESS=1 cargo test --test header` and commit it"
        );
    }
}

#[test]
fn header_declares_the_fixed_signatures() {
    let h = generate().split_whitespace().collect::<Vec<_>>().join(" ");
    for sig in [
        "int32_t envlight_estimate_sh(const uint8_t *rgba, uint32_t width, uint32_t height, float *out27);",
        "int32_t envlight_sh_rotate(const float *in27, const float *quat_xyzw, float *out27);",
        "int32_t envlight_sh_to_unity(const float *in27, float *out27);",
        "int32_t envlight_sh_irradiance(const float *sh27, const float *normal, float *out_rgb);",
        "int32_t envlight_estimator_radiance(const struct envlight_estimator *estimator, const float *directions_xyz, size_t count, float *out_rgb);",
    ] {
        assert!(h.contains(sig), "header lacks `{sig}`");
    }
    for name in ["ENVLIGHT_OK 0", "ENVLIGHT_ERR_PANIC -14", "ENVLIGHT_H"] {
        assert!(h.contains(name), "header lacks `{name}`");
    }
}
