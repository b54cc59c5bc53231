//! `envlight synth`: procedural HDR panoramas (indoor rooms, outdoor skies) for training.
use std::path::PathBuf;

use envlight_lab::synth::{self, SynthOptions};

use super::{pair, with_threads, CliResult};

#[derive(clap::Args)]
pub struct Args {
    /// Output folder (created): synth_SEED_NNNNN.hdr + .json sidecars + manifest.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Number of panoramas.
    #[arg(long, default_value_t = 100)]
    pub count: usize,
    /// Panorama width (height = width / 2); 512 or 1024 match the real pool's layout.
    #[arg(long, default_value_t = 512)]
    pub width: usize,
    /// Seed; scene i depends only on (seed, i).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Index of the first panorama (to extend a folder without redrawing earlier scenes).
    #[arg(long, default_value_t = 0)]
    pub first_index: usize,
    /// Fraction of indoor scenes (the rest are outdoor skies).
    #[arg(long, default_value_t = 0.6)]
    pub indoor_fraction: f32,
    /// Folder of real panoramas (with manifest.json indoor flags) whose OUTDOOR members of
    /// --pool-split are shown through windows. Without it windows show synthetic skies.
    #[arg(long)]
    pub outdoor_pool: Option<PathBuf>,
    /// Only pool panoramas that `envlight dataset` puts in this split (keeps validation
    /// panoramas out of the synthetic data).
    #[arg(long, default_value = "train")]
    pub pool_split: String,
    /// The --seed of the `envlight dataset` run whose split is respected.
    #[arg(long, default_value_t = 1)]
    pub pool_seed: u64,
    /// The --split-fractions of that run.
    #[arg(long, value_delimiter = ',', default_value = "0.85,0.15")]
    pub pool_split_fractions: Vec<f64>,
    /// S×S stratified samples per pixel.
    #[arg(long, default_value_t = 2)]
    pub supersample: usize,
    /// Diffuse bounces of the radiosity solve (stops early once converged).
    #[arg(long, default_value_t = 24)]
    pub bounces: usize,
    /// Worker threads (0 = rayon's default). The output does not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Also write a tone-mapped PNG contact sheet of the panoramas here.
    #[arg(long)]
    pub preview: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(a: Args) -> CliResult {
    let (pool_dir, pool_files) = match &a.outdoor_pool {
        Some(dir) => {
            let fractions = pair(&a.pool_split_fractions, "pool-split-fractions", "TRAIN,VAL")?;
            let files = synth::outdoor_pool_files(dir, &a.pool_split, a.pool_seed, fractions)?;
            if files.is_empty() {
                return Err(
                    format!("no outdoor panoramas of split '{}' in {}", a.pool_split, dir.display()).into()
                );
            }
            (Some(dir.clone()), files)
        }
        None => (None, Vec::new()),
    };
    let opts = SynthOptions {
        out: a.out,
        count: a.count,
        width: a.width,
        seed: a.seed,
        indoor_fraction: a.indoor_fraction,
        pool_dir,
        pool_files,
        supersample: a.supersample,
        bounces: a.bounces,
        first_index: a.first_index,
        progress: !a.quiet,
        thumbnails: a.preview.is_some(),
    };
    let summary = with_threads(a.threads, || synth::generate(&opts))??;
    if let Some(p) = &a.preview {
        synth::write_contact_sheet(&summary.thumbnails, 4, p)?;
        eprintln!("preview: {}", p.display());
    }
    eprintln!(
        "wrote {} panoramas ({} indoor, {} outdoor) to {} in {:.1} s ({:.2} panoramas/s)",
        summary.count,
        summary.indoor,
        summary.count - summary.indoor,
        opts.out.display(),
        summary.seconds,
        summary.count as f64 / summary.seconds.max(1e-9)
    );
    Ok(())
}
