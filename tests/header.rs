//! The checked-in C header `include/envlight.h` must be exactly what cbindgen generates from
//! `src/ffi/` with `cbindgen.toml`, plus the enum constants declared once by `c_enum!`
//! (`envlight::c_enum::header_block`). Regenerate with `ENVLIGHT_BLESS=1 cargo test --test header`.
use std::path::Path;

/// `ENVLIGHT_*_INIT`: `struct_size` = the caller's `sizeof`, every other field zero. A designated
/// initialiser in C; in C++ (no designated initialisers before C++20, and `{ size }` would warn
/// under -Wmissing-field-initializers) a value-initialised copy.
const INIT_MACROS: &str = "

/**
 * Initialisers of the structs the caller allocates: struct_size = sizeof(T) as this header
 * declares T, every other field 0 (see STRUCT SIZES AND VERSIONS above). For example
 * `envlight_result r = ENVLIGHT_RESULT_INIT;`.
 */
#if defined(__cplusplus)
#define ENVLIGHT_STRUCT_INIT(T) ([]() { T envlight_v_{}; envlight_v_.struct_size = (uint32_t)sizeof(T); return envlight_v_; }())
#else
#define ENVLIGHT_STRUCT_INIT(T) { .struct_size = (uint32_t)sizeof(T) }
#endif
#define ENVLIGHT_CONFIG_INIT ENVLIGHT_STRUCT_INIT(envlight_config)
#define ENVLIGHT_FRAME_INIT ENVLIGHT_STRUCT_INIT(envlight_frame)
#define ENVLIGHT_RESULT_INIT ENVLIGHT_STRUCT_INIT(envlight_result)";

fn generate() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut config = cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml");
    // cbindgen does not expand macros: the constants of the C enums come from their declaration;
    // the initialisers of the caller-allocated structs are macros of their own (they expand where
    // they are used, after the structs).
    config.after_includes = Some(envlight::c_enum::header_block() + INIT_MACROS);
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
    ] {
        assert!(h.contains(sig), "header lacks `{sig}`");
    }
    for name in ["ENVLIGHT_OK 0", "ENVLIGHT_ERR_PANIC -14", "ENVLIGHT_H"] {
        assert!(h.contains(name), "header lacks `{name}`");
    }
}
