//! `envlight eval`: score an estimator and the baselines on views of held-out panoramas.
use std::path::PathBuf;

use envlight_lab::dataset::ViewConfig;
use envlight_lab::eval::{self, EvalOptions, Subject};

use super::{pair, CliResult};

#[derive(clap::Args)]
pub struct Args {
    /// Folder of held-out equirectangular .hdr / .exr panoramas.
    #[arg(long)]
    pub panoramas: PathBuf,
    /// ONNX model to evaluate (implies --method cnn).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Estimator under test: classical, or cnn (the --model file, else the embedded model).
    #[arg(long, default_value = "classical")]
    pub method: String,
    /// Explicit libonnxruntime.so for --method cnn.
    #[arg(long)]
    pub runtime: Option<PathBuf>,
    /// Evaluate the CNN's raw output (no deringing window).
    #[arg(long)]
    pub no_dering: bool,
    /// Views per panorama.
    #[arg(long, default_value_t = 8)]
    pub views: usize,
    /// Seed of the split and of the views (the dataset generator's).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Which panoramas: all (the folder is held out), or the test/val/train split of the folder
    /// under the dataset's split rule.
    #[arg(long, default_value = "all")]
    pub split: String,
    /// Train and val fractions of the split rule.
    #[arg(long, value_delimiter = ',', default_value = "0.7,0.15")]
    pub split_fractions: Vec<f64>,
    /// [N, 27] float32 .npy of training SH (e.g. a dataset's train_sh.npy) for the mean prior.
    #[arg(long)]
    pub prior_sh: Option<PathBuf>,
    /// Panorama folder whose train split gives the mean prior (default: --panoramas).
    #[arg(long)]
    pub prior_panoramas: Option<PathBuf>,
    /// Pitch range ±DEG of the views.
    #[arg(long, default_value_t = 30.0)]
    pub pitch_range: f32,
    /// Largest camera translation (0 = rotations only).
    #[arg(long, default_value_t = 0.3)]
    pub translation: f32,
    /// Camera-response / noise / blur / JPEG variation in the views.
    #[arg(long)]
    pub robustness: bool,
    /// Write the full report (summaries + every view) as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a contact sheet PNG: frame | GT irradiance | predicted | error, best/median/worst.
    #[arg(long)]
    pub sheet: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(a: Args) -> CliResult {
    let subject = match (a.method.as_str(), &a.model) {
        (_, Some(m)) => {
            Subject::Cnn { model: Some(m.clone()), runtime: a.runtime.clone(), dering: !a.no_dering }
        }
        ("cnn", None) => Subject::Cnn { model: None, runtime: a.runtime.clone(), dering: !a.no_dering },
        ("classical", None) => Subject::Classical,
        (m, _) => return Err(format!("unknown --method '{m}' (classical, cnn)").into()),
    };
    let fractions = pair(&a.split_fractions, "split-fractions", "TRAIN,VAL")?;
    let view = ViewConfig {
        pitch_range_deg: a.pitch_range,
        translation_max: a.translation,
        translation_prob: if a.translation > 0.0 { ViewConfig::default().translation_prob } else { 0.0 },
        robustness: a.robustness,
        ..ViewConfig::default()
    };
    let opts = EvalOptions {
        panoramas: a.panoramas,
        subject,
        views: a.views,
        seed: a.seed,
        split: a.split,
        fractions,
        view,
        prior_sh: a.prior_sh,
        prior_panoramas: a.prior_panoramas,
        progress: !a.quiet,
    };
    let report = eval::evaluate(&opts)?;
    print!("{}", eval::markdown_table(&report));
    if let Some(p) = &a.json {
        std::fs::write(p, serde_json::to_string_pretty(&report)? + "\n")?;
        eprintln!("wrote {}", p.display());
    }
    if let Some(p) = &a.sheet {
        let picks = eval::write_sheet(&report, &opts, p)?;
        let names: Vec<String> = picks
            .iter()
            .map(|i| {
                let v = &report.views[*i];
                format!(
                    "{}#{} (nrmse {:.3})",
                    v.params.panorama, v.params.view, v.metrics[&report.subject].nrmse
                )
            })
            .collect();
        eprintln!(
            "wrote {} (columns: frame | GT irradiance | {} irradiance | |ΔY|/mean; rows best, median, worst: {})",
            p.display(),
            report.subject,
            names.join(", ")
        );
    }
    eprintln!("evaluated {} views in {:.1} s", report.views.len(), report.seconds);
    Ok(())
}
