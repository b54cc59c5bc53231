//! The `envlight` command-line tool. Each subcommand lives in its own module under `src/cli/`.
use clap::{Parser, Subcommand};

mod cli;

#[derive(Parser)]
#[command(name = "envlight", version, about = "Environment-lighting estimation (SH27) from LDR frames")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Estimate SH lighting from an image file.
    Estimate(cli::estimate::Args),
    /// Render mixed-reality views + ground truth from HDR panoramas into training shards.
    Dataset(cli::dataset::Args),
    /// Evaluate an estimator on views of held-out panoramas.
    Eval(cli::eval::Args),
    /// Evaluate the world-space probe on head turns against the single-frame estimate.
    EvalTurns(cli::eval_turns::Args),
    /// Print the SH27 of k·L of a panorama in a given camera frame.
    ProjectSh(cli::project_sh::Args),
    /// Time every model against the paper replica and join with evaluation metrics.
    BenchModels(cli::bench_models::Args),
    /// Dump the clipped blobs of varied views with their features and exact targets (hidden-light model).
    ClipFeatures(cli::clip_features::Args),
    /// Render procedural HDR panoramas (indoor rooms with radiosity, outdoor skies) for training.
    Synth(cli::synth::Args),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Estimate(a) => cli::estimate::run(a),
        Command::Dataset(a) => cli::dataset::run(a),
        Command::Eval(a) => cli::eval::run(a),
        Command::EvalTurns(a) => cli::eval_turns::run(a),
        Command::ProjectSh(a) => cli::project_sh::run(a),
        Command::BenchModels(a) => cli::bench_models::run(a),
        Command::Synth(a) => cli::synth::run(a),
        Command::ClipFeatures(a) => cli::clip_features::run(a),
    };
    if let Err(e) = result {
        eprintln!("envlight: error: {e}");
        std::process::exit(1);
    }
}
