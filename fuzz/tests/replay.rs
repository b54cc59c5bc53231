//! Every committed corpus file (`fuzz/corpus/<target>/`) through its target body, on stable Rust
//! and without libFuzzer or a sanitizer: the bodies' own assertions (no panic across the API,
//! documented statuses only, finite outputs, untouched outputs on error) still hold for every
//! input that a campaign kept, so a corpus entry that once found a bug stays a regression test.
//! CI runs this (`scripts/fuzz_replay.sh`); the AddressSanitizer replay of the same corpora is
//! `scripts/fuzz_replay.sh --asan` (nightly + cargo-fuzz).
use std::path::PathBuf;

fn replay(target: &str, run: fn(&[u8])) {
    envlight_fuzz::use_repo_runtime();
    let dir: PathBuf = envlight_fuzz::repo_root().join("fuzz/corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{}: empty corpus", dir.display());
    for f in &files {
        let data = std::fs::read(f).unwrap();
        run(&data);
    }
    eprintln!("fuzz replay: {target}: {} corpus files, no failure", files.len());
}

/// Every target with its body; a target without a corpus folder fails the test.
const TARGETS: [(&str, fn(&[u8])); 5] = [
    ("c_boundary", envlight_fuzz::c_boundary::run),
    ("frame_descriptor", envlight_fuzz::frame_descriptor::run),
    ("model_loader", envlight_fuzz::model_loader::run),
    ("model_shipped", envlight_fuzz::model_shipped::run),
    ("panorama_decoder", envlight_fuzz::panorama_decoder::run),
];

#[test]
fn every_corpus_replays() {
    for (target, run) in TARGETS {
        replay(target, run);
    }
}
