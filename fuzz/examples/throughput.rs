//! Executions per second of a fuzz target's body, without libFuzzer or a sanitizer (so the
//! figures are the body's own cost, higher than a `cargo fuzz run -O` campaign's, where
//! AddressSanitizer and the mutator add theirs): the committed corpus of the target, each file
//! mutated like a fuzzer would (1 to 4 random byte flips, inserts or deletes; a fixed seed, so the
//! same inputs before and after a change), for a number of seconds.
//!
//!   CARGO_TARGET_DIR=target cargo run --release --manifest-path fuzz/Cargo.toml \
//!       --no-default-features --example throughput -- TARGET [SECONDS]
use std::time::{Duration, Instant};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let target = args.get(1).map(String::as_str).unwrap_or("c_boundary");
    let secs: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(20.0);
    let run: fn(&[u8]) = match target {
        "c_boundary" => envlight_fuzz::c_boundary::run,
        "frame_descriptor" => envlight_fuzz::frame_descriptor::run,
        "model_loader" => envlight_fuzz::model_loader::run,
        "model_shipped" => envlight_fuzz::model_shipped::run,
        "panorama_decoder" => envlight_fuzz::panorama_decoder::run,
        other => panic!("unknown target {other}"),
    };
    envlight_fuzz::use_repo_runtime();
    let dir = envlight_fuzz::repo_root().join("fuzz/corpus").join(target);
    let mut corpus: Vec<Vec<u8>> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    corpus.sort();
    // Warm-up: the shared handles, models and tables the bodies make once per process.
    run(&corpus[0]);
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (start, limit) = (Instant::now(), Duration::from_secs_f64(secs));
    let mut n = 0u64;
    while start.elapsed() < limit {
        let mut input = corpus[(next() % corpus.len() as u64) as usize].clone();
        for _ in 0..1 + next() % 4 {
            let at = if input.is_empty() { 0 } else { (next() % input.len() as u64) as usize };
            match next() % 3 {
                0 if !input.is_empty() => input[at] ^= 1 << (next() % 8),
                1 => input.insert(at, next() as u8),
                _ if !input.is_empty() => {
                    input.remove(at);
                }
                _ => input.push(next() as u8),
            }
        }
        run(&input);
        n += 1;
    }
    let t = start.elapsed().as_secs_f64();
    println!(
        "{target}: {n} executions in {t:.1} s: {:.1} exec/s ({} corpus files, mutated)",
        n as f64 / t,
        corpus.len()
    );
}
