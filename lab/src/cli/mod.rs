//! CLI subcommands. Each module exposes `Args` (clap) and `run(Args) -> CliResult`.
pub mod bench_models;
pub mod dataset;
pub mod estimate;
pub mod eval;
pub mod eval_turns;
pub mod project_sh;
pub mod synth;

/// Errors are printed as one line by `main`, which exits non-zero.
pub type CliResult = Result<(), Box<dyn std::error::Error>>;
