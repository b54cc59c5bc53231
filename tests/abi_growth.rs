//! The ABI only grows: every declaration of a released header (`tests/abi/<version>/envlight.h`,
//! kept unchanged) is still in `include/envlight.h`, unchanged, and a field added since a release
//! starts at or after that release's `sizeof` of its struct, so that an older caller's
//! `struct_size` (which covers its struct's tail padding) never reaches it (README "Versions and
//! compatibility"; the run-time side is `tests/abi/run.sh`).
use std::path::Path;

use envlight::ffi::sized::{CallerSized, Layout};
use envlight::ffi::{envlight_config, envlight_frame, envlight_result};

/// The released headers, oldest first.
const RELEASES: &[&str] = &["1.0"];

fn read(rel: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The header without comments, whitespace collapsed to single spaces.
fn code(header: &str) -> String {
    let mut out = String::new();
    let mut rest = header;
    while let Some(i) = rest.find("/*") {
        out.push_str(&rest[..i]);
        rest = rest[i..].split_once("*/").map_or("", |(_, r)| r);
    }
    out.push_str(rest);
    let no_line_comments: Vec<&str> = out.lines().map(|l| l.split("//").next().unwrap_or("")).collect();
    no_line_comments.join("\n")
}

fn squash(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// `#define NAME VALUE` lines.
fn defines(code: &str) -> Vec<String> {
    code.lines().map(str::trim).filter(|l| l.starts_with("#define ENVLIGHT_")).map(squash).collect()
}

/// Function prototypes: `... envlight_name(...)`, one string each (preprocessor lines and the
/// braces of `extern "C" {` and struct bodies dropped).
fn prototypes(code: &str) -> Vec<String> {
    let no_pp: Vec<&str> = code.lines().filter(|l| !l.trim_start().starts_with('#')).collect();
    squash(&no_pp.join("\n"))
        .split(';')
        .map(|d| d.rsplit(['{', '}']).next().unwrap_or(d).trim())
        .filter(|d| {
            d.split_once('(').is_some_and(|(head, _)| {
                head.rsplit([' ', '*']).next().is_some_and(|name| name.starts_with("envlight_"))
            })
        })
        .map(str::to_string)
        .collect()
}

/// The member declarations of `typedef struct NAME { ... } NAME;`, in order.
fn fields(code: &str, name: &str) -> Vec<String> {
    let flat = squash(code);
    let start = flat.find(&format!("typedef struct {name} {{")).unwrap_or_else(|| panic!("no struct {name}"));
    let body = &flat[start..];
    let body = &body[body.find('{').unwrap() + 1..body.find('}').unwrap()];
    body.split(';').map(str::trim).filter(|d| !d.is_empty()).map(str::to_string).collect()
}

/// The name of a member declaration (`float sh_camera[27]` → `sh_camera`).
fn member_name(decl: &str) -> &str {
    let last = decl.rsplit([' ', '*']).next().unwrap();
    last.split('[').next().unwrap()
}

#[test]
fn every_released_declaration_is_still_there_unchanged() {
    let current = code(&read("include/envlight.h"));
    let (cur_defines, cur_protos) = (defines(&current), prototypes(&current));
    for v in RELEASES {
        let old = code(&read(&format!("tests/abi/{v}/envlight.h")));
        let old_protos = prototypes(&old);
        assert!(old_protos.len() >= 16, "{v}: parsed {} prototypes: {old_protos:?}", old_protos.len());
        for p in &old_protos {
            assert!(cur_protos.contains(p), "{v}'s `{p}` is gone or changed in include/envlight.h");
        }
        for d in defines(&old) {
            // The version macros are the one thing that changes between releases.
            if d.starts_with("#define ENVLIGHT_VERSION_") {
                continue;
            }
            assert!(cur_defines.contains(&d), "{v}'s `{d}` is gone or changed in include/envlight.h");
        }
        for s in ["envlight_config", "envlight_frame", "envlight_result"] {
            let (old_f, cur_f) = (fields(&old, s), fields(&current, s));
            assert_eq!(old_f[0], "uint32_t struct_size", "{v}: {s} begins with struct_size");
            assert!(
                cur_f.len() >= old_f.len() && cur_f[..old_f.len()] == old_f[..],
                "{s}: the fields of {v} must stay, in order, unchanged, with new ones only after them:\n  \
                 {v}: {old_f:?}\n  now: {cur_f:?}"
            );
        }
    }
}

/// `sizeof` of a release's struct on this target, from the fields it had (a prefix of `layout`).
fn released_size(layout: &Layout, released_fields: usize) -> usize {
    let f = &layout.fields[..released_fields];
    let align = f.iter().map(|f| f.align).max().unwrap().max(4);
    let end = f.last().map_or(4, |f| f.offset + f.size);
    end.div_ceil(align) * align
}

fn new_fields_start_after_each_release<T: CallerSized>(c_name: &str) {
    let l = &T::LAYOUT;
    assert_eq!(l.c_name, c_name);
    for v in RELEASES {
        let old = fields(&code(&read(&format!("tests/abi/{v}/envlight.h"))), c_name);
        let n = old.len() - 1; // without struct_size
        let names: Vec<&str> = old[1..].iter().map(|d| member_name(d)).collect();
        let table: Vec<&str> = l.fields[..n].iter().map(|f| f.name).collect();
        assert_eq!(names, table, "{c_name}: the library's field table begins with {v}'s fields");
        let size = released_size(l, n);
        // A `reservedN` field fills such padding: the library never reads it.
        for f in l.fields[n..].iter().filter(|f| !f.name.starts_with("reserved")) {
            assert!(
                f.offset >= size,
                "{c_name}.{} starts at byte {} inside {v}'s sizeof({c_name}) = {size}: an older caller's \
                 struct_size covers those bytes (its tail padding), so they would be read as this field. \
                 Put an explicit `uint32_t reservedN` before it so that it starts at {size} or later",
                f.name,
                f.offset
            );
        }
    }
}

#[test]
fn fields_added_after_a_release_start_after_its_size() {
    new_fields_start_after_each_release::<envlight_config>("envlight_config");
    new_fields_start_after_each_release::<envlight_frame>("envlight_frame");
    new_fields_start_after_each_release::<envlight_result>("envlight_result");
}

#[test]
fn the_parsers_see_what_they_should() {
    // The checks above are only as good as these parsers: they must find what a header declares.
    let h = code(
        "/** doc with envlight_x(int); */\n#define ENVLIGHT_A 1\ntypedef struct envlight_s {\n  /** d */\n  uint32_t \
         struct_size;\n  float sh[27];\n  const char *p;\n} envlight_s;\n#ifdef __cplusplus\nextern \"C\" {\n#endif\n\
         int32_t envlight_f(const float *a,\n    float *b);\nconst char *envlight_g(void);\n",
    );
    assert_eq!(defines(&h), ["#define ENVLIGHT_A 1"]);
    assert_eq!(
        prototypes(&h),
        ["int32_t envlight_f(const float *a, float *b)", "const char *envlight_g(void)"]
    );
    assert_eq!(fields(&h, "envlight_s"), ["uint32_t struct_size", "float sh[27]", "const char *p"]);
    assert_eq!(member_name("float sh[27]"), "sh");
    assert_eq!(member_name("const char *p"), "p");
}
