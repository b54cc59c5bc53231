//! Metrics, baselines and the evaluator (`envlight eval`).
//!
//! Views of held-out panoramas are rendered with the dataset generator
//! ([`crate::dataset::render_view`], the same code that writes the training shards), every
//! estimator under test and every baseline predicts camera-space SH27 from the 8-bit frame, and
//! the predictions are scored against the exact ground truth. The metric definitions are fixed
//! (docs/metrics.md; the README quotes them):
//!
//! * `sh_mse` — mean over the 27 coefficients of `(pred − gt)²` ([`sh_mse`]).
//! * `nrmse` — `‖E_pred − E_gt‖₂ / ‖E_gt‖₂` over the 512 Fibonacci normals × RGB, where
//!   `E_pred` is the irradiance of the predicted SH and `E_gt` the irradiance integrated
//!   directly from the full (warped, exposed) panorama — no SH truncation ([`nrmse`]).
//! * `si_nrmse` — the same after the best non-negative scalar fit `s* = max(0, ⟨E_pred, E_gt⟩ /
//!   ⟨E_pred, E_pred⟩)` of `E_pred` to `E_gt` (`s* = 0` when `E_pred ≡ 0`) ([`si_nrmse`]).
//! * `chroma_deg` — the angle between the mean (over the normals) RGB irradiance vectors of
//!   prediction and truth; 90° when either mean is the zero vector ([`chroma_deg`]).
//! * `dir_deg` — the angle between the dominant light directions, the directions of the
//!   luminance-weighted band-1 vectors `(ℓ₃, ℓ₁, ℓ₂)`, `ℓ_i = 0.2126 c_R,i + 0.7152 c_G,i +
//!   0.0722 c_B,i` (as [`envlight::sh::dominant_light`]). Reported only for views whose ground
//!   truth's band 1 holds at least 20% of the luminance SH's energy, `(ℓ₁² + ℓ₂² + ℓ₃²) / Σ_{i=0..8} ℓ_i²
//!   ≥ 0.2`; a prediction with no band-1 energy scores 90° ([`dir_deg`]).
//! * `neg` — the fraction of predictions whose irradiance is negative somewhere on the sphere
//!   (exact minimum, [`envlight::sh::min_irradiance`], any channel below −1e-6 × that channel's
//!   mean irradiance) ([`goes_negative`]).
//!
//! Baselines, in the same run:
//! * `oracle_l2` — the ground-truth SH itself: the floor any 27-coefficient estimate reaches on
//!   `nrmse` (its error is the band-3+ content of the panorama's irradiance).
//! * `mean_prior` — the mean camera-space GT SH of the training split.
//! * `gray_world` — uniform radiance equal to the frame's mean linear colour `m` (8-bit values
//!   sRGB-decoded, plain mean over pixels): `c₀ = m · ∫Y₀ dω = m · 0.282095 · 4π = m · 2√π`,
//!   all other coefficients 0.
//! * `classical` — [`envlight::classical::ClassicalEstimator`] (visible-frame projection, unseen
//!   sphere filled with the frame mean), given each view's true horizontal FOV, raw (no
//!   deringing).
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::Vec3;
use rayon::prelude::*;
use serde::Serialize;

use crate::dataset::{
    self, render_view, render_views, IrradianceSource, PanoramaPool, PreparedPanorama, View, ViewConfig,
    ViewParams, FRAME_H, FRAME_W, N_NORMALS,
};
use envlight::classical::ClassicalEstimator;
use envlight::colour::{luminance, LUMINANCE};
use envlight::error::{Error, Status};
use envlight::estimator::{Estimator, EstimatorConfig, Method};
use envlight::frame::Frame;
use envlight::model::ModelSource;
use envlight::sh::{self, ShCoefficients};

/// Fraction of the GT luminance-SH energy band 1 must hold for `dir_deg` to be reported.
pub const DIR_MIN_BAND1_ENERGY: f64 = 0.2;

// ---------------------------------------------------------------------------------------------
// Metrics

/// Mean over the 27 coefficients of `(pred − gt)²`.
pub fn sh_mse(pred: &ShCoefficients, gt: &ShCoefficients) -> f64 {
    let (p, g) = (pred.to_packed(), gt.to_packed());
    p.iter().zip(&g).map(|(a, b)| ((a - b) as f64).powi(2)).sum::<f64>() / 27.0
}

/// Irradiance of `sh` at `normals`.
pub fn sh_irradiance(sh: &ShCoefficients, normals: &[Vec3]) -> Vec<[f32; 3]> {
    normals.iter().map(|n| sh::irradiance(sh, *n).to_array()).collect()
}

fn dot(a: &[[f32; 3]], b: &[[f32; 3]]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (0..3).map(|c| x[c] as f64 * y[c] as f64).sum::<f64>()).sum()
}

/// `‖E_pred − E_gt‖₂ / ‖E_gt‖₂` over all normals × RGB.
pub fn nrmse(e_pred: &[[f32; 3]], e_gt: &[[f32; 3]]) -> f64 {
    scaled_nrmse(e_pred, e_gt, 1.0)
}

fn scaled_nrmse(e_pred: &[[f32; 3]], e_gt: &[[f32; 3]], s: f64) -> f64 {
    let num: f64 = e_pred
        .iter()
        .zip(e_gt)
        .map(|(p, g)| (0..3).map(|c| (s * p[c] as f64 - g[c] as f64).powi(2)).sum::<f64>())
        .sum();
    let den = dot(e_gt, e_gt);
    if den > 0.0 {
        (num / den).sqrt()
    } else if num > 0.0 {
        f64::INFINITY
    } else {
        0.0
    }
}

/// The best non-negative scale of `e_pred` onto `e_gt` (least squares).
pub fn best_scale(e_pred: &[[f32; 3]], e_gt: &[[f32; 3]]) -> f64 {
    let pp = dot(e_pred, e_pred);
    if pp > 0.0 {
        (dot(e_pred, e_gt) / pp).max(0.0)
    } else {
        0.0
    }
}

/// [`nrmse`] after the best non-negative scalar fit of `e_pred` to `e_gt`.
pub fn si_nrmse(e_pred: &[[f32; 3]], e_gt: &[[f32; 3]]) -> f64 {
    scaled_nrmse(e_pred, e_gt, best_scale(e_pred, e_gt))
}

#[allow(clippy::needless_range_loop)]
fn mean_rgb(e: &[[f32; 3]]) -> [f64; 3] {
    let n = e.len().max(1) as f64;
    let mut m = [0.0f64; 3];
    for v in e {
        for c in 0..3 {
            m[c] += v[c] as f64;
        }
    }
    m.map(|x| x / n)
}

fn angle_deg(a: [f64; 3], b: [f64; 3]) -> f64 {
    let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    if !(na > 0.0 && nb > 0.0) {
        return 90.0;
    }
    let c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb);
    c.clamp(-1.0, 1.0).acos().to_degrees()
}

/// Angle between the mean RGB irradiance vectors.
pub fn chroma_deg(e_pred: &[[f32; 3]], e_gt: &[[f32; 3]]) -> f64 {
    angle_deg(mean_rgb(e_pred), mean_rgb(e_gt))
}

/// Luminance-weighted coefficients `ℓ_i`.
pub fn luminance_sh(sh: &ShCoefficients) -> [f64; 9] {
    std::array::from_fn(|i| (0..3).map(|c| LUMINANCE[c] as f64 * sh.rgb[c][i] as f64).sum())
}

/// Dominant direction (x, y, z) = (ℓ₃, ℓ₁, ℓ₂), not normalised.
pub fn dominant_vector(sh: &ShCoefficients) -> [f64; 3] {
    let l = luminance_sh(sh);
    [l[3], l[1], l[2]]
}

/// Share of the luminance SH's energy in band 1.
pub fn band1_energy_fraction(sh: &ShCoefficients) -> f64 {
    let l = luminance_sh(sh);
    let total: f64 = l.iter().map(|v| v * v).sum();
    if total > 0.0 {
        (l[1] * l[1] + l[2] * l[2] + l[3] * l[3]) / total
    } else {
        0.0
    }
}

/// Angle between dominant directions, `None` where the GT's band 1 holds < 20% of its energy.
pub fn dir_deg(pred: &ShCoefficients, gt: &ShCoefficients) -> Option<f64> {
    if band1_energy_fraction(gt) < DIR_MIN_BAND1_ENERGY {
        return None;
    }
    Some(angle_deg(dominant_vector(pred), dominant_vector(gt)))
}

/// Whether the irradiance of `sh` goes below zero anywhere (exact minimum, tiny tolerance).
pub fn goes_negative(sh: &ShCoefficients) -> bool {
    let mins = sh::min_irradiance(sh);
    (0..3).any(|c| {
        let mean = (sh.rgb[c][0] * 0.282_095 * std::f32::consts::PI).abs();
        mins[c] < -1e-6 * mean.max(1e-30)
    })
}

/// All metrics of one prediction.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct ViewMetrics {
    pub sh_mse: f64,
    pub nrmse: f64,
    pub si_nrmse: f64,
    pub chroma_deg: f64,
    pub dir_deg: Option<f64>,
    pub neg: bool,
}

pub fn view_metrics(
    pred: &ShCoefficients,
    gt: &ShCoefficients,
    e_gt: &[[f32; 3]],
    normals: &[Vec3],
) -> ViewMetrics {
    let e_pred = sh_irradiance(pred, normals);
    ViewMetrics {
        sh_mse: sh_mse(pred, gt),
        nrmse: nrmse(&e_pred, e_gt),
        si_nrmse: si_nrmse(&e_pred, e_gt),
        chroma_deg: chroma_deg(&e_pred, e_gt),
        dir_deg: dir_deg(pred, gt),
        neg: goes_negative(pred),
    }
}

/// Quantile `q` ∈ [0, 1] of an ascending sample, with linear interpolation between order
/// statistics (numpy's default, so the Python reports agree). The lab's one quantile rule:
/// `envlight bench-models` uses it for its timing percentiles too.
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

/// Mean and quartiles of a sample.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Stats {
    pub n: usize,
    pub mean: f64,
    pub q25: f64,
    pub median: f64,
    pub q75: f64,
}

impl Stats {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Stats {
        let mut v: Vec<f64> = values.into_iter().filter(|x| !x.is_nan()).collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let mean = if n > 0 { v.iter().sum::<f64>() / n as f64 } else { f64::NAN };
        Stats { n, mean, q25: quantile(&v, 0.25), median: quantile(&v, 0.5), q75: quantile(&v, 0.75) }
    }
}

/// Aggregated metrics of one method.
#[derive(Clone, Debug, Serialize)]
pub struct MethodSummary {
    pub method: String,
    pub sh_mse: Stats,
    pub nrmse: Stats,
    pub si_nrmse: Stats,
    pub chroma_deg: Stats,
    /// Over the views where `dir_deg` is defined (`dir_deg.n` of them).
    pub dir_deg: Stats,
    pub neg: f64,
}

pub fn summarise(method: &str, m: &[ViewMetrics]) -> MethodSummary {
    MethodSummary {
        method: method.to_string(),
        sh_mse: Stats::of(m.iter().map(|v| v.sh_mse)),
        nrmse: Stats::of(m.iter().map(|v| v.nrmse)),
        si_nrmse: Stats::of(m.iter().map(|v| v.si_nrmse)),
        chroma_deg: Stats::of(m.iter().map(|v| v.chroma_deg)),
        dir_deg: Stats::of(m.iter().filter_map(|v| v.dir_deg)),
        neg: if m.is_empty() { f64::NAN } else { m.iter().filter(|v| v.neg).count() as f64 / m.len() as f64 },
    }
}

// ---------------------------------------------------------------------------------------------
// Baselines

/// Mean linear colour of an sRGB 8-bit RGB frame (plain mean over pixels).
pub fn frame_mean_linear(frame: &[u8]) -> [f32; 3] {
    let mut acc = [0.0f64; 3];
    for px in frame.chunks_exact(3) {
        for c in 0..3 {
            acc[c] += envlight::colour::srgb8_to_linear_table()[px[c] as usize] as f64;
        }
    }
    let n = (frame.len() / 3).max(1) as f64;
    acc.map(|v| (v / n) as f32)
}

/// Gray-world: uniform radiance equal to the frame's mean linear colour.
pub fn gray_world(frame: &[u8]) -> ShCoefficients {
    let m = frame_mean_linear(frame);
    let mut sh = ShCoefficients::zero();
    for (ch, mc) in sh.rgb.iter_mut().zip(m) {
        ch[0] = mc * sh::DC_SPHERE_INTEGRAL as f32;
    }
    sh
}

/// Mean of a set of SH.
pub fn mean_sh<'a>(it: impl IntoIterator<Item = &'a ShCoefficients>) -> ShCoefficients {
    let mut acc = [0.0f64; 27];
    let mut n = 0usize;
    for s in it {
        for (a, v) in acc.iter_mut().zip(s.to_packed()) {
            *a += v as f64;
        }
        n += 1;
    }
    let mut p = [0.0f32; 27];
    for (o, a) in p.iter_mut().zip(acc) {
        *o = (a / n.max(1) as f64) as f32;
    }
    ShCoefficients::from_packed(&p)
}

/// Reads an `[N, 27]` float32 `.npy` (e.g. a dataset's `train_sh.npy`), through `npyz`.
pub fn read_sh_npy(path: &Path) -> Result<Vec<ShCoefficients>, Error> {
    let bad =
        |why: &str| Error::invalid_argument(format!("{}: not an [N, 27] <f4 .npy ({why})", path.display()));
    let f = std::fs::File::open(path).map_err(|e| Error::io_at("cannot read", path, e))?;
    let npy = npyz::NpyFile::new(std::io::BufReader::new(f)).map_err(|e| bad(&e.to_string()))?;
    if npy.dtype().descr() != "'<f4'" || npy.order() != npyz::Order::C {
        return Err(bad("dtype/order"));
    }
    if npy.shape().len() != 2 || npy.shape()[1] != 27 {
        return Err(bad("shape"));
    }
    let values: Vec<f32> = npy.into_vec().map_err(|e| bad(&e.to_string()))?;
    let out: Vec<ShCoefficients> = values
        .chunks_exact(27)
        .map(|row| ShCoefficients::from_packed(row.try_into().expect("chunks of 27")))
        .collect();
    if out.iter().any(|s| !s.is_finite()) {
        return Err(bad("non-finite values"));
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// The evaluator

/// The estimator under test.
#[derive(Clone, Debug)]
pub enum Subject {
    /// The classical estimator (then the `classical` baseline row is the subject).
    Classical,
    /// The CNN: an `.onnx` file, or the embedded model when `None`.
    Cnn { model: Option<PathBuf>, runtime: Option<PathBuf>, dering: bool },
}

#[derive(Clone, Debug)]
pub struct EvalOptions {
    pub panoramas: PathBuf,
    pub subject: Subject,
    /// Views per panorama.
    pub views: usize,
    pub seed: u64,
    /// `test`, `val`, `train` or `all`.
    pub split: String,
    pub fractions: (f64, f64),
    pub view: ViewConfig,
    /// `[N, 27]` `.npy` of training SH for the mean prior (else rendered from a train split).
    pub prior_sh: Option<PathBuf>,
    /// Folder whose train split gives the mean prior (default: `panoramas`).
    pub prior_panoramas: Option<PathBuf>,
    pub progress: bool,
}

/// One evaluated view with every method's prediction and metrics.
#[derive(Clone, Debug, Serialize)]
pub struct ViewRecord {
    pub params: ViewParams,
    pub gt_sh: [f32; 27],
    pub predictions: BTreeMap<String, [f32; 27]>,
    pub metrics: BTreeMap<String, ViewMetrics>,
}

#[derive(Clone, Debug, Serialize)]
pub struct EvalReport {
    pub generator: String,
    pub subject: String,
    pub split: String,
    pub seed: u64,
    pub views_per_panorama: usize,
    pub panoramas: Vec<String>,
    pub prior_source: String,
    pub metric_definitions: &'static str,
    pub methods: Vec<MethodSummary>,
    pub views: Vec<ViewRecord>,
    pub seconds: f64,
}

pub const METRIC_DEFINITIONS: &str = "see docs/metrics.md: sh_mse = mean_27 (pred-gt)^2; nrmse = |E_pred-E_gt|_2/|E_gt|_2 over 512 Fibonacci normals x RGB, E_gt integrated directly from the panorama; si_nrmse = nrmse after the best non-negative scalar fit; chroma_deg = angle between mean RGB irradiance vectors; dir_deg = angle between luminance band-1 directions where GT band 1 holds >= 20% of the luminance SH energy; neg = fraction of predictions with negative irradiance somewhere";

/// Method names in table order (the subject first).
pub fn method_names(subject: &Subject) -> Vec<&'static str> {
    match subject {
        Subject::Classical => vec!["classical", "gray_world", "mean_prior", "oracle_l2"],
        Subject::Cnn { .. } => vec!["cnn", "classical", "gray_world", "mean_prior", "oracle_l2"],
    }
}

/// Renders the views of `names` in `dir` (parallel, deterministic order).
fn render_all(
    dir: &Path,
    names: &[String],
    opts: &EvalOptions,
    normals: &[Vec3],
    bar: &indicatif::ProgressBar,
) -> Result<Vec<View>, Error> {
    let per: Vec<Result<Vec<View>, Error>> = names
        .par_iter()
        .map(|name| {
            let prep = PreparedPanorama::load(&dir.join(name))?;
            render_views(&prep, &opts.view, opts.seed, opts.views, normals, bar)
        })
        .collect();
    let mut out = Vec::new();
    for v in per {
        out.extend(v?);
    }
    Ok(out)
}

/// The mean-SH prior and a description of where it came from.
fn mean_prior(opts: &EvalOptions, normals: &[Vec3]) -> Result<(ShCoefficients, String), Error> {
    if let Some(p) = &opts.prior_sh {
        let all = read_sh_npy(p)?;
        if all.is_empty() {
            return Err(Error::invalid_argument(format!("{} holds no SH", p.display())));
        }
        return Ok((mean_sh(&all), format!("{} ({} views)", p.display(), all.len())));
    }
    let dir = opts.prior_panoramas.as_ref().unwrap_or(&opts.panoramas);
    let train = PanoramaPool::load(dir, opts.seed, opts.fractions, 0)?.members("train");
    if train.is_empty() {
        return Err(Error::invalid_argument(format!(
            "the train split of {} is empty; pass --prior-sh or --prior-panoramas",
            dir.display()
        )));
    }
    let views = render_all(dir, &train, opts, normals, &indicatif::ProgressBar::hidden())?;
    let sh: Vec<ShCoefficients> = views.iter().map(|v| v.sh).collect();
    let overlap = opts.prior_panoramas.is_none() && opts.split == "all";
    Ok((
        mean_sh(&sh),
        format!(
            "train split of {} ({} panoramas, {} views){}",
            dir.display(),
            train.len(),
            sh.len(),
            if overlap { "; NOTE: overlaps the evaluated panoramas (--split all)" } else { "" }
        ),
    ))
}

/// Runs the evaluation.
pub fn evaluate(opts: &EvalOptions) -> Result<EvalReport, Error> {
    let start = std::time::Instant::now();
    opts.view.validate()?;
    if opts.views == 0 {
        return Err(Error::invalid_argument("--views must be at least 1"));
    }
    if !["test", "val", "train", "all"].contains(&opts.split.as_str()) {
        return Err(Error::invalid_argument(format!(
            "unknown split '{}' (test, val, train, all)",
            opts.split
        )));
    }
    let normals = sh::fibonacci_sphere(N_NORMALS);
    let eval_names = PanoramaPool::load(&opts.panoramas, opts.seed, opts.fractions, 0)?.members(&opts.split);
    if eval_names.is_empty() {
        return Err(Error::invalid_argument(format!(
            "the {} split of {} is empty",
            opts.split,
            opts.panoramas.display()
        )));
    }

    let (prior, prior_source) = mean_prior(opts, &normals)?;

    let cnn = match &opts.subject {
        Subject::Classical => None,
        Subject::Cnn { model, runtime, dering } => {
            let cfg = EstimatorConfig {
                method: Method::Cnn,
                model: match model {
                    Some(p) => ModelSource::File(p.clone()),
                    None => ModelSource::Embedded,
                },
                runtime_path: runtime.clone(),
                dering: *dering,
                fallback_to_classical: false,
                ..EstimatorConfig::default()
            };
            Some(Estimator::new(cfg)?)
        }
    };

    let total = eval_names.len() * opts.views;
    let bar = crate::progress::bar(total as u64, "views", opts.progress);
    let views = render_all(&opts.panoramas, &eval_names, opts, &normals, &bar)?;
    bar.finish_and_clear();

    let methods = method_names(&opts.subject);
    let records: Vec<Result<ViewRecord, Error>> = views
        .par_iter()
        .map(|v| {
            let frame = Frame::rgb_tight(&v.frame, FRAME_W as u32, FRAME_H as u32)?;
            let mut preds: BTreeMap<String, ShCoefficients> = BTreeMap::new();
            let classical = ClassicalEstimator::new(v.params.hfov_deg)?.estimate(&frame);
            preds.insert("classical".into(), classical);
            preds.insert("gray_world".into(), gray_world(&v.frame));
            preds.insert("mean_prior".into(), prior);
            preds.insert("oracle_l2".into(), v.sh);
            if let Some(est) = &cnn {
                preds.insert("cnn".into(), est.estimate(&frame, None, None)?.sh_camera);
            }
            let metrics =
                preds.iter().map(|(k, p)| (k.clone(), view_metrics(p, &v.sh, &v.irr, &normals))).collect();
            Ok(ViewRecord {
                params: v.params.clone(),
                gt_sh: v.sh.to_packed(),
                predictions: preds.iter().map(|(k, p)| (k.clone(), p.to_packed())).collect(),
                metrics,
            })
        })
        .collect();
    let records: Vec<ViewRecord> = records.into_iter().collect::<Result<_, _>>()?;

    let summaries = methods
        .iter()
        .map(|m| {
            let ms: Vec<ViewMetrics> = records.iter().map(|r| r.metrics[*m]).collect();
            summarise(m, &ms)
        })
        .collect();
    Ok(EvalReport {
        generator: dataset::GENERATOR_VERSION.to_string(),
        subject: methods[0].to_string(),
        split: opts.split.clone(),
        seed: opts.seed,
        views_per_panorama: opts.views,
        panoramas: eval_names,
        prior_source,
        metric_definitions: METRIC_DEFINITIONS,
        methods: summaries,
        views: records,
        seconds: start.elapsed().as_secs_f64(),
    })
}

fn fmt_num(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e4) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

/// The Markdown table of a report.
pub fn markdown_table(r: &EvalReport) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "{} views ({} panoramas × {}, split `{}`, seed {}); mean prior: {}\n\n",
        r.views.len(),
        r.panoramas.len(),
        r.views_per_panorama,
        r.split,
        r.seed,
        r.prior_source
    ));
    s.push_str("| method | sh_mse mean | sh_mse 25% | sh_mse 50% | sh_mse 75% | nrmse | si_nrmse | chroma_deg | dir_deg (n) | neg |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for m in &r.methods {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} | {} ({}) | {:.3} |\n",
            m.method,
            fmt_num(m.sh_mse.mean),
            fmt_num(m.sh_mse.q25),
            fmt_num(m.sh_mse.median),
            fmt_num(m.sh_mse.q75),
            fmt_num(m.nrmse.mean),
            fmt_num(m.si_nrmse.mean),
            m.chroma_deg.mean,
            if m.dir_deg.n > 0 { format!("{:.2}", m.dir_deg.mean) } else { "–".into() },
            m.dir_deg.n,
            m.neg
        ));
    }
    s.push_str("\nnrmse, si_nrmse, chroma_deg, dir_deg: means over views (quartiles in --json). Definitions: docs/metrics.md.\n");
    s
}

// ---------------------------------------------------------------------------------------------
// Contact sheet

/// Side of one irradiance-sphere tile.
pub const SPHERE_SIZE: usize = FRAME_H;

/// Camera-space normals of a sphere in front of the camera, as the camera sees it (the
/// hemisphere facing the camera, n_z < 0; image right = +x, image up = +y). `None` outside.
pub fn sphere_normal(px: usize, py: usize, size: usize) -> Option<Vec3> {
    let x = (px as f32 + 0.5) / size as f32 * 2.0 - 1.0;
    let y = 1.0 - (py as f32 + 0.5) / size as f32 * 2.0;
    let r2 = x * x + y * y;
    (r2 <= 1.0).then(|| Vec3::new(x, y, -(1.0 - r2).sqrt()))
}

fn tonemap(e: f32) -> u8 {
    // Irradiance π corresponds to a white Lambertian surface (albedo 1) shown at full white.
    envlight::colour::linear_to_display(e / std::f32::consts::PI)
}

/// Tiles: frame | GT sphere | predicted sphere | error (|ΔY| / mean Y_gt, black→red→yellow,
/// saturating at 0.5), one row per view.
pub fn contact_sheet(rows: &[(&View, &ShCoefficients, &PreparedPanorama)]) -> image::RgbImage {
    let w = FRAME_W + 3 * SPHERE_SIZE;
    let h = FRAME_H * rows.len().max(1);
    let mut img = image::RgbImage::new(w as u32, h as u32);
    for (r, (view, pred, prep)) in rows.iter().enumerate() {
        let oy = r * FRAME_H;
        for y in 0..FRAME_H {
            for x in 0..FRAME_W {
                let i = (y * FRAME_W + x) * 3;
                img.put_pixel(
                    x as u32,
                    (oy + y) as u32,
                    image::Rgb([view.frame[i], view.frame[i + 1], view.frame[i + 2]]),
                );
            }
        }
        // GT: exact irradiance of the (warped, exposed) world at every sphere normal.
        let gt_src = gt_irradiance_source(prep, &view.params);
        let q = view.params.rotation();
        let k = view.params.exposure;
        let mut gt = vec![[0.0f32; 3]; SPHERE_SIZE * SPHERE_SIZE];
        let mut pr = gt.clone();
        let mut mean_y = 0.0f64;
        let mut count = 0usize;
        for py in 0..SPHERE_SIZE {
            for px in 0..SPHERE_SIZE {
                if let Some(n) = sphere_normal(px, py, SPHERE_SIZE) {
                    let e = gt_src.irradiance(q * n);
                    let g = e.map(|v| v * k);
                    gt[py * SPHERE_SIZE + px] = g;
                    pr[py * SPHERE_SIZE + px] = sh::irradiance(pred, n).to_array();
                    mean_y += luminance(g) as f64;
                    count += 1;
                }
            }
        }
        let mean_y = (mean_y / count.max(1) as f64).max(1e-12) as f32;
        for py in 0..SPHERE_SIZE {
            for px in 0..SPHERE_SIZE {
                let i = py * SPHERE_SIZE + px;
                let inside = sphere_normal(px, py, SPHERE_SIZE).is_some();
                let (g, p) = (gt[i], pr[i]);
                let (cg, cp, ce) = if inside {
                    let err = (luminance(p) - luminance(g)).abs() / mean_y;
                    let t = (err / 0.5).clamp(0.0, 1.0);
                    let ramp = [(t * 2.0).min(1.0), (t * 2.0 - 1.0).max(0.0), 0.0];
                    (g.map(tonemap), p.map(tonemap), ramp.map(|v| (v * 255.0) as u8))
                } else {
                    ([40; 3], [40; 3], [40; 3])
                };
                let yy = (oy + py) as u32;
                img.put_pixel((FRAME_W + px) as u32, yy, image::Rgb(cg));
                img.put_pixel((FRAME_W + SPHERE_SIZE + px) as u32, yy, image::Rgb(cp));
                img.put_pixel((FRAME_W + 2 * SPHERE_SIZE + px) as u32, yy, image::Rgb(ce));
            }
        }
    }
    img
}

/// The exact-irradiance source of a view's world without exposure (mirror, colour cast and
/// warp applied), as in [`dataset::ground_truth`] for translated views.
fn gt_irradiance_source(prep: &PreparedPanorama, p: &ViewParams) -> IrradianceSource {
    let world = dataset::World {
        pano: &prep.warp_src,
        mirror: p.mirror,
        gains: p.color_cast,
        translation: Vec3::from_array(p.translation),
    };
    match world.to_equirect(prep.warp_src.width).and_then(|w| w.downsample((w.width / 64).max(1))) {
        Ok(small) => IrradianceSource::new(&small),
        Err(_) => prep.irr.clone(),
    }
}

/// Indices of the best, median and worst views by `method`'s nrmse.
pub fn best_median_worst(r: &EvalReport, method: &str) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..r.views.len()).collect();
    idx.sort_by(|&a, &b| r.views[a].metrics[method].nrmse.total_cmp(&r.views[b].metrics[method].nrmse));
    if idx.is_empty() {
        return idx;
    }
    vec![idx[0], idx[idx.len() / 2], idx[idx.len() - 1]]
}

/// Writes the contact sheet for the subject's best / median / worst views.
pub fn write_sheet(r: &EvalReport, opts: &EvalOptions, out: &Path) -> Result<Vec<usize>, Error> {
    let picks = best_median_worst(r, &r.subject);
    let normals = sh::fibonacci_sphere(N_NORMALS);
    let mut rendered = Vec::new();
    for &i in &picks {
        let rec = &r.views[i];
        let prep = PreparedPanorama::load(&opts.panoramas.join(&rec.params.panorama))?;
        let v = render_view(&prep, rec.params.clone(), &normals, opts.view.supersample)?;
        let pred = ShCoefficients::from_packed(&rec.predictions[&r.subject]);
        rendered.push((v, pred, prep));
    }
    let rows: Vec<(&View, &ShCoefficients, &PreparedPanorama)> =
        rendered.iter().map(|(v, p, q)| (v, p, q)).collect();
    let img = contact_sheet(&rows);
    img.save(out).map_err(|e| Error::new(Status::Io, format!("cannot write {}: {e}", out.display())))?;
    Ok(picks)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.25), 1.75);
        assert_eq!(quantile(&v, 0.5), 2.5);
        assert_eq!(quantile(&v, 0.75), 3.25);
        let s = Stats::of([4.0, 1.0, 3.0, 2.0, f64::NAN]);
        assert_eq!((s.n, s.mean, s.median), (4, 2.5, 2.5));
    }
}
