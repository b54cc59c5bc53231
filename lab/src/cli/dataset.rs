//! `envlight dataset`: render mixed-reality views + ground truth into `.npy` shards.
use std::path::PathBuf;

use envlight_lab::dataset::{self, DatasetOptions, ViewConfig};

use super::{pair, with_threads, CliResult};

#[derive(clap::Args)]
pub struct Args {
    /// Folder of equirectangular .hdr / .exr panoramas (2:1). A manifest.json with
    /// files[].{file, indoor} there makes the split stratified by indoor/outdoor.
    #[arg(long)]
    pub panoramas: PathBuf,
    /// Output folder (created): manifest.json + {split}_{frames,sh,irr,luv,meta}.npy.
    #[arg(long)]
    pub out: PathBuf,
    /// Views rendered per panorama.
    #[arg(long, default_value_t = 8)]
    pub views_per_panorama: usize,
    /// Seed of the split and of every view's parameters.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Which splits to write.
    #[arg(long, value_delimiter = ',', default_value = "train,val,test")]
    pub splits: Vec<String>,
    /// Train and val fractions of the panoramas (test gets the rest).
    #[arg(long, value_delimiter = ',', default_value = "0.7,0.15")]
    pub split_fractions: Vec<f64>,
    /// Pitch range ±DEG (the paper uses 15).
    #[arg(long, default_value_t = 30.0)]
    pub pitch_range: f32,
    /// Roll range ±DEG.
    #[arg(long, default_value_t = 5.0)]
    pub roll_range: f32,
    /// Horizontal field of view range MIN,MAX in degrees.
    #[arg(long, value_delimiter = ',', default_value = "60,100")]
    pub hfov: Vec<f32>,
    /// Largest camera translation inside the unit sphere (0 = rotations only).
    #[arg(long, default_value_t = 0.3)]
    pub translation: f32,
    /// Fraction of views that are translated.
    #[arg(long, default_value_t = 0.5)]
    pub translation_prob: f32,
    /// Probability of the horizontal-mirror augmentation.
    #[arg(long, default_value_t = 0.5)]
    pub mirror_prob: f32,
    /// Colour-cast strength c (per-channel gains U[1-c, 1+c], unit luminance; 0 = off).
    #[arg(long, default_value_t = 0.2)]
    pub color_cast: f32,
    /// Exposure target range for the median luminance MIN,MAX.
    #[arg(long, value_delimiter = ',', default_value = "0.1,0.3")]
    pub target: Vec<f32>,
    /// Camera-response (gamma 1.8-2.6), sensor noise, blur and JPEG variation.
    #[arg(long)]
    pub robustness: bool,
    /// Supersampling factor per axis.
    #[arg(long, default_value_t = 2)]
    pub supersample: usize,
    /// Exposure error ±EV: after auto-exposure the exposure is multiplied by 2^u, u ~ U[-EV, EV]
    /// (the camera's auto-exposure missing). The ground truth follows the final exposure
    /// (0 = off).
    #[arg(long, default_value_t = 0.0)]
    pub exposure_ev: f32,
    /// Light-source editing: probability that each detected emitter (lamp, window, sun: pixels
    /// above 8x the panorama's mean luminance) of a view gets a random RGB gain. Only the
    /// emitter's own pixels change, so indirect light is not updated; the ground truth is exact
    /// for the edited panorama (0 = off).
    #[arg(long, default_value_t = 0.0)]
    pub light_edit_prob: f32,
    /// Light-edit strength S >= 1: an edited emitter's brightness gain is log-uniform in [1/S, S].
    #[arg(long, default_value_t = 2.0)]
    pub light_edit_scale: f32,
    /// Light-edit tint T in [0, 0.9]: per-channel factors U[1-T, 1+T], normalised to unit
    /// luminance (0 = brightness only).
    #[arg(long, default_value_t = 0.15)]
    pub light_edit_tint: f32,
    /// Use only the first N panoramas by name (0 = all).
    #[arg(long, default_value_t = 0)]
    pub limit: usize,
    /// Worker threads (0 = rayon's default). The output does not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(a: Args) -> CliResult {
    let (hfov_min_deg, hfov_max_deg) = pair(&a.hfov, "hfov", "two comma-separated numbers")?;
    let (target_min, target_max) = pair(&a.target, "target", "two comma-separated numbers")?;
    let fractions = pair(&a.split_fractions, "split-fractions", "TRAIN,VAL")?;
    let view = ViewConfig {
        pitch_range_deg: a.pitch_range,
        roll_range_deg: a.roll_range,
        hfov_min_deg,
        hfov_max_deg,
        translation_max: a.translation,
        translation_prob: if a.translation > 0.0 { a.translation_prob } else { 0.0 },
        mirror_prob: a.mirror_prob,
        color_cast: a.color_cast,
        target_min,
        target_max,
        robustness: a.robustness,
        supersample: a.supersample,
        exposure_ev: a.exposure_ev,
        light_edit_prob: a.light_edit_prob,
        light_edit_scale: a.light_edit_scale,
        light_edit_tint: a.light_edit_tint,
    };
    let opts = DatasetOptions {
        panoramas: a.panoramas,
        out: a.out,
        views_per_panorama: a.views_per_panorama,
        seed: a.seed,
        splits: a.splits,
        fractions,
        view,
        limit: a.limit,
        progress: !a.quiet,
    };
    let summary = with_threads(a.threads, || dataset::generate(&opts))??;
    let counts: Vec<String> = summary.counts.iter().map(|(k, v)| format!("{k} {v}")).collect();
    eprintln!(
        "wrote {} views ({}) to {} in {:.2} s ({:.0} views/s)",
        summary.views,
        counts.join(", "),
        opts.out.display(),
        summary.seconds,
        summary.views as f64 / summary.seconds.max(1e-9)
    );
    eprintln!(
        "emitters: mean {:.2} per panorama ({} panoramas, {} in all)",
        summary.mean_emitters(),
        summary.emitters.len(),
        summary.emitters.values().sum::<usize>()
    );
    Ok(())
}
