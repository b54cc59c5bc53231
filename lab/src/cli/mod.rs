//! CLI subcommands. Each module exposes `Args` (clap) and `run(Args) -> CliResult`.
pub mod bench_models;
pub mod clip_features;
pub mod dataset;
pub mod estimate;
pub mod eval;
pub mod eval_turns;
pub mod project_sh;
pub mod synth;

/// Errors are printed as one line by `main`, which exits non-zero.
pub type CliResult = Result<(), Box<dyn std::error::Error>>;

/// The two values of a comma-separated flag (`--hfov 60,100`); `usage` completes the message
/// "--FLAG takes ..." when there are not exactly two.
pub fn pair<T: Copy>(values: &[T], flag: &str, usage: &str) -> Result<(T, T), String> {
    match values {
        [a, b] => Ok((*a, *b)),
        _ => Err(format!("--{flag} takes {usage}")),
    }
}

/// Runs `f` on a pool of `threads` worker threads (0 = rayon's default pool). The generators'
/// output does not depend on it.
pub fn with_threads<T: Send>(
    threads: usize,
    f: impl FnOnce() -> T + Send,
) -> Result<T, rayon::ThreadPoolBuildError> {
    if threads == 0 {
        return Ok(f());
    }
    Ok(rayon::ThreadPoolBuilder::new().num_threads(threads).build()?.install(f))
}
