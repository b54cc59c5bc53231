//! The shared HDR panoramas (`../shared/hdri` beside the repository: 118 CC0 panoramas, never
//! copied into it), which some lab tests need. A clone without them skips those tests with one
//! clear line; CI, which has them, sets `ENVLIGHT_REQUIRE_SHARED=1`, so that a missing pool fails
//! there instead of passing unnoticed.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};

/// `../shared/hdri`, or `None` after saying that `test` is skipped. When `ENVLIGHT_SKIP_LOG`
/// names a file (scripts/test.sh sets it), the test's name is appended there too, so that the
/// suite can list what it skipped (cargo captures the output of passing tests).
pub fn shared_hdri(test: &str) -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/hdri");
    if dir.is_dir() {
        return Some(dir);
    }
    let why = format!(
        "needs the shared HDR panoramas in {} (absent in this clone; CI and the project machines have \
         ../shared/hdri beside the repository)",
        dir.display()
    );
    if std::env::var("ENVLIGHT_REQUIRE_SHARED").as_deref() == Ok("1") {
        panic!("{test} {why}, and ENVLIGHT_REQUIRE_SHARED=1");
    }
    eprintln!("SKIPPED {test}: {why}");
    if let Some(log) = std::env::var_os("ENVLIGHT_SKIP_LOG") {
        if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(log) {
            // One write of the whole line: tests run in threads, and `writeln!` may write the
            // name and the newline apart, so that two names ran together in the log.
            let _ = f.write_all(format!("{test}\n").as_bytes());
        }
    }
    None
}
