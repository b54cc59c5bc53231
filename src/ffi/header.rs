//! The parts of `include/envlight.h` that cbindgen cannot generate from `src/ffi/`, inserted after
//! its `#include`s by the generator (`tests/header.rs`): the constants of the C enums (declared
//! once, each in its own module, with `c_enum!`; cbindgen does not expand macros) and the
//! initialiser macros of the caller-allocated structs (macros expand where they are used, after
//! the structs).

use crate::c_enum::CEnum;
use crate::error::Status;
use crate::estimator::Method;
use crate::frame::{Encoding, Origin, PixelFormat};
use crate::probe::cubemap::CubemapFormat;

/// Everything the header holds between its `#include`s and cbindgen's declarations.
pub fn after_includes() -> String {
    // cbindgen adds the blank lines that follow the block.
    enum_constants() + INIT_MACROS
}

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

/// The `#define` block of one enum in the header's doxygen style (what cbindgen writes for a
/// `const`), headed by a plain comment with the type's documentation.
fn block<E: CEnum>(out: &mut String) {
    out.push_str(&comment(E::DOC, "/*"));
    out.push('\n');
    for v in E::ALL {
        out.push_str(&comment(v.doc(), "/**"));
        out.push_str(&format!("#define {} {}\n\n", v.c_name(), v.code()));
    }
}

/// A C comment (`open` = `/**` for doxygen, `/*` for a plain one) of documentation lines as
/// rustdoc stores them (one leading space per line, which is dropped).
fn comment(doc: &str, open: &str) -> String {
    let mut out = format!("{open}\n");
    for line in doc.lines() {
        let line = line.strip_prefix(' ').unwrap_or(line);
        if line.is_empty() {
            out.push_str(" *\n");
        } else {
            out.push_str(&format!(" * {line}\n"));
        }
    }
    out.push_str(" */\n");
    out
}

/// The C constants of every enum of the ABI: the status codes (with the `envlight_status` typedef
/// every function's `int32_t` result means), then the values of the `envlight_config` and
/// `envlight_frame` enum fields and the cube-map formats.
fn enum_constants() -> String {
    let mut out = String::from("\n");
    out.push_str(&comment(
        " A status code returned by every envlight function that can fail: 0 is success, positive\n \
         values are success with a note (outputs were written), negative values are errors (outputs\n \
         untouched, message in `envlight_last_error_message()`); see the ENVLIGHT_OK and\n \
         ENVLIGHT_ERR_* constants below.\n",
        "/**",
    ));
    out.push_str("typedef int32_t envlight_status;\n\n");
    block::<Status>(&mut out);
    block::<Method>(&mut out);
    block::<PixelFormat>(&mut out);
    block::<Origin>(&mut out);
    block::<Encoding>(&mut out);
    block::<CubemapFormat>(&mut out);
    out.truncate(out.trim_end().len());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_block_has_every_constant_with_its_value_and_doc() {
        let h = after_includes() + "\n";
        assert!(h.contains("typedef int32_t envlight_status;"));
        assert!(h.contains("/**\n * Success.\n */\n#define ENVLIGHT_OK 0\n"), "{h}");
        assert!(h.contains("#define ENVLIGHT_ERR_PANIC -14\n"));
        assert!(h.contains("#define ENVLIGHT_FORMAT_RGB8 2\n"));
        assert!(h.contains("#define ENVLIGHT_ORIGIN_BOTTOM_LEFT 1\n"));
        assert!(h.contains("#define ENVLIGHT_ENCODING_LINEAR 1\n"));
        assert!(h.contains("#define ENVLIGHT_METHOD_CLASSICAL 1\n"));
        assert!(h.contains("#define ENVLIGHT_RESULT_INIT ENVLIGHT_STRUCT_INIT(envlight_result)"));
        // Each value once: no variant is declared twice.
        for s in Status::ALL {
            assert_eq!(h.matches(&format!("#define {} ", s.c_name())).count(), 1);
        }
    }
}
