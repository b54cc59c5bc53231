//! `envlight clip-features`: the hidden-light model's training rows — clipped blobs of varied
//! views, described by the library's own features, with their exact targets
//! (`envlight_lab::clipdata`).
use std::path::PathBuf;

use envlight_lab::clipdata::{self, ClipFeatureOptions};
use envlight_lab::dataset::PanoramaPool;

use super::{pair, CliResult};

#[derive(clap::Args)]
pub struct Args {
    /// Folder of equirectangular .hdr / .exr panoramas.
    #[arg(long)]
    pub panoramas: PathBuf,
    /// Output folder (created): manifest.json + {split}_{features,targets,groups}.npy.
    #[arg(long)]
    pub out: PathBuf,
    /// Views per panorama.
    #[arg(long, default_value_t = 100)]
    pub views: usize,
    /// Seed of the split and of the views (1 = the split of the shipped CNN and of eval-turns).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Which splits to write.
    #[arg(long, value_delimiter = ',', default_value = "train,val")]
    pub splits: Vec<String>,
    /// Train and val fractions of the split rule.
    #[arg(long, value_delimiter = ',', default_value = "0.85,0.15")]
    pub split_fractions: Vec<f64>,
}

pub fn run(a: Args) -> CliResult {
    let fractions = pair(&a.split_fractions, "split-fractions", "TRAIN,VAL")?;
    let pool = PanoramaPool::load(&a.panoramas, a.seed, fractions, 0)?;
    let total: usize = a.splits.iter().map(|s| pool.members(s).len()).sum();
    let bar = envlight_lab::progress::bar(total as u64, "panoramas", true);
    let opts = ClipFeatureOptions {
        panoramas: a.panoramas,
        out: a.out.clone(),
        splits: a.splits.clone(),
        seed: a.seed,
        fractions,
        views: a.views,
    };
    let start = std::time::Instant::now();
    let rows = clipdata::generate(&opts, &bar)?;
    bar.finish_and_clear();
    for (s, n) in a.splits.iter().zip(rows) {
        println!("{s}: {n} blobs");
    }
    eprintln!("wrote {} in {:.1} s", a.out.display(), start.elapsed().as_secs_f64());
    Ok(())
}
