//! Head-turn sequences (`envlight eval-turns`): the world-space probe ([`envlight::probe`])
//! against the single-frame CNN on the same frames, over real HDR panoramas.
//!
//! # A turn
//! `frames` views of one panorama, rendered by the dataset's renderer ([`dataset::render_linear`],
//! 2×2 supersampling, no translation, sRGB): yaw `y₀ + sweep · i / frames` (360°) or
//! `y₀ + sweep · i / (frames − 1)` (a partial look-around), pitch uniform in ±`pitch_jitter`
//! and roll uniform in ±`roll_jitter` per frame, horizontal field of view `hfov`, timestamps
//! `i / fps`. `y₀` and the jitter come from a ChaCha8 generator seeded by the seed (or the turn
//! seed, to redraw the turns over the same split), the panorama's name and the turn. Exposure is **auto** (each frame `k_i = target / median
//! luminance`, [`dataset::auto_exposure`]) or **locked** (`k_0` for every frame). A **scene
//! change** switches, at frame `frames / 2`, to the next panorama of the split (a different
//! room) at its own yaw. Ground truth per frame: [`dataset::ground_truth`] × `k_i`, exact
//! irradiance at the 512 Fibonacci normals of the camera, as `envlight eval`.
//!
//! That is the **ideal** camera. `--camera realistic` ([`camera`]) renders the same poses
//! through a phone-like camera instead: lagging auto-exposure and white balance, an S-curve on
//! top of sRGB, sensor noise, 4:2:0 chroma, motion blur along the turn and a reported pose off
//! by about a degree; its ground truth is × `k_i · g_i,c`, the frame's white-balance gains
//! included.
//!
//! # What runs on each frame
//! * **single-frame**: the CNN on the frame alone, deringed — what `envlight_estimate` returns
//!   without an orientation (the model input is computed once and shared with the probe);
//! * **fused**: the probe fed with the same model input, the saturation scan of the 8-bit
//!   frame, the orientation, the timestamp and the CNN's raw output as its prior; its world SH
//!   rotated into the camera and deringed, as the estimator does. Variants ([`Variant`]) change
//!   the clipped-light source (the probe's rule, taken as read, the oracle from the HDR render),
//!   the host exposure (none, or the true `k_i`), or probe settings.
//!
//! The oracle clipped radiance is the mean of `k_i · L` over the pixels with a channel at 255,
//! per channel — the quantity the model's optional `clip` output is trained to predict.

pub mod camera;
pub mod figure;
pub mod reflect;
pub mod score;

use std::path::{Path, PathBuf};

use crate::random::Rng;
use glam::{Quat, Vec3};
use rayon::prelude::*;

use crate::dataset::{
    self, assign_splits, camera_rotation, fnv1a64, list_panoramas, read_indoor_flags, render_linear,
    splitmix64, PreparedPanorama, ViewParams, World, FRAME_H, FRAME_W, N_NORMALS,
};
use envlight::error::{Error, Status};
use envlight::estimator::{Estimator, EstimatorConfig, Method};
use envlight::frame::{CellSaturation, Frame};
use envlight::model::{Model, ModelSource};
use envlight::probe::clip::{ClipRestoration, ClipRule, HiddenMatch};
use envlight::probe::hidden::{BlobEstimate, HiddenCell, HiddenLight};
use envlight::probe::schedule::CnnReason;
use envlight::probe::{Observation, ProbeConfig, ProbeEstimate, WorkingImage, WorldProbe};
use envlight::sh::{self, ShCoefficients};

/// One kind of turn.
#[derive(Clone, Debug, PartialEq)]
pub struct TurnSpec {
    pub name: String,
    pub sweep_deg: f32,
    pub locked: bool,
    /// Switch to another panorama half-way.
    pub change: bool,
    /// A still camera: no pitch or roll jitter either (with no sweep, every frame is the same).
    pub still: bool,
}

impl TurnSpec {
    fn new(name: &str, sweep_deg: f32, locked: bool, change: bool) -> TurnSpec {
        TurnSpec { name: name.to_string(), sweep_deg, locked, change, still: false }
    }
}

/// The turns of the README table: 360° and 120°, auto and locked exposure, a scene change, a
/// still camera.
pub fn standard_specs() -> Vec<TurnSpec> {
    vec![
        TurnSpec::new("360 auto", 360.0, false, false),
        TurnSpec::new("360 locked", 360.0, true, false),
        TurnSpec::new("120 auto", 120.0, false, false),
        TurnSpec::new("120 locked", 120.0, true, false),
        TurnSpec::new("change auto", 360.0, false, true),
        TurnSpec::new("change locked", 360.0, true, true),
        TurnSpec { still: true, ..TurnSpec::new("still", 0.0, false, false) },
    ]
}

/// How the probe is driven.
#[derive(Clone, Debug)]
pub struct Variant {
    pub name: String,
    pub probe: ProbeConfig,
    /// Give the probe the oracle clipped radiance.
    pub oracle_clip: bool,
    /// Give the probe the model's `clip` output when the model has one (the library's
    /// default; `no-model-clip` turns it off to measure what it is worth).
    pub model_clip: bool,
    /// Give the probe the true exposure as the host's.
    pub host_exposure: bool,
    /// Which hidden-light estimate the probe gets ([`HiddenSource`]).
    pub hidden: HiddenSource,
}

/// The hidden-light estimate a variant feeds the probe (issue #23's ablation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HiddenSource {
    /// The library's model (the default, what `Estimator::estimate` does).
    Learned,
    /// None: the probe's area rule and irradiance match (`area`).
    Off,
    /// Every blob at one constant luminance, in the model's colour (`constant`).
    Constant,
    /// Every blob at its true mean radiance (`blob-oracle`).
    Oracle,
    /// The model's estimate plus its bright-tail probability times the tail's mean excess
    /// (`expected`): the mean, not the median, of a two-part prior, with no CNN.
    Expected,
    /// Every clipped pixel at its own true radiance (`pixel-oracle`): what the distribution of
    /// the light within each blob is worth on top of `blob-oracle`.
    PixelOracle,
}

/// The area-weighted mean luminance of the training blobs above e⁴ (frame units; the
/// `envlight clip-features` rows of the 100 training panoramas): what a blob that is the bright
/// tail hides, on average over its pixels.
pub const FAR_MEAN_LUM: f32 = 640.0;

/// The `constant` ablation's luminance: e^0.76, the mean ln luminance of the training blobs
/// (`training/clip_trees.py` report, `train_ln_lum_mean`).
pub const CONSTANT_LN_LUM: f32 = 0.76;

impl Variant {
    /// `probe` (library defaults) or `+`-joined modifiers of the defaults: `as-read`, `oracle`,
    /// `area` (no hidden-light model: the area rule), `constant`, `blob-oracle`, `pixel-oracle`,
    /// `hidden-match:none|scale|tail`,
    /// `host` (the true exposure as the host's), `match-seen`, `rule:SCALE:EXPONENT`,
    /// `match:X` (irradiance match target, 0 = off), `cube:N` (texels a face side), `prior-frames:N`
    /// / `prior-runs:N` (the prior's memory with the CNN on every frame / on the schedule),
    /// `share:X` / `spread:X` (change evidence), `no-model-clip` (ignore
    /// the model's `clip` output), `no-wb` (the probe does not follow the white balance),
    /// `every-frame` (the CNN on every frame), `schedule` (the default), `novel:X` / `skip:N` (the CNN schedule's novel
    /// share and minimum rate), `track:X` / `track-max:N` / `track-still:N` (tracking's novel
    /// share, 0 = off, most frames tracked in a row, and that of a still camera:
    /// `envlight::probe::track`), e.g.
    /// `as-read+floor:1`.
    pub fn named(name: &str, hfov_deg: f32) -> Result<Variant, Error> {
        let mut v = Variant {
            name: name.to_string(),
            probe: ProbeConfig { hfov_deg, ..ProbeConfig::default() },
            oracle_clip: false,
            model_clip: true,
            host_exposure: false,
            hidden: HiddenSource::Learned,
        };
        let number =
            |s: &str| s.parse::<f32>().map_err(|_| invalid(format!("bad number in variant '{name}'")));
        for token in name.split('+').filter(|t| *t != "probe") {
            let parts: Vec<&str> = token.split(':').collect();
            match parts.as_slice() {
                ["as-read"] => {
                    v.probe.clip = ClipRestoration::AsRead;
                    v.hidden = HiddenSource::Off;
                }
                ["area"] => v.hidden = HiddenSource::Off,
                ["constant"] => v.hidden = HiddenSource::Constant,
                ["blob-oracle"] => v.hidden = HiddenSource::Oracle,
                ["expected"] => v.hidden = HiddenSource::Expected,
                ["pixel-oracle"] => v.hidden = HiddenSource::PixelOracle,
                ["hidden-match", "none"] => v.probe.hidden_match = HiddenMatch::None,
                ["hidden-match", "scale"] => v.probe.hidden_match = HiddenMatch::Scale,
                ["hidden-match", "tail"] => v.probe.hidden_match = HiddenMatch::Tail,
                ["hidden-match", "unsure"] => v.probe.hidden_match = HiddenMatch::Unsure,
                ["oracle"] => v.oracle_clip = true,
                ["no-model-clip"] => v.model_clip = false,
                ["host"] | ["host-exposure"] => v.host_exposure = true,
                ["match-seen"] => v.probe.fill = envlight::probe::PriorFill::MatchSeen,
                ["rule", a, b] => {
                    v.probe.clip = ClipRestoration::Rule(ClipRule { scale: number(a)?, exponent: number(b)? })
                }
                ["match", x] => v.probe.irradiance_match = number(x)?,
                ["cube", x] => v.probe.cube_size = number(x)? as usize,
                ["prior-frames", x] => v.probe.prior_frames = number(x)? as u32,
                ["prior-runs", x] => v.probe.scheduled_prior_runs = number(x)? as u32,
                ["share", x] => v.probe.change_share = number(x)?,
                ["spread", x] => v.probe.change_spread = number(x)?,
                ["every-frame"] => v.probe.cnn_every_frame = true,
                ["schedule"] => v.probe.cnn_every_frame = false,
                ["novel", x] => {
                    v.probe.cnn_every_frame = false;
                    v.probe.cnn_novel_share = number(x)?
                }
                ["skip", x] => {
                    v.probe.cnn_every_frame = false;
                    v.probe.cnn_max_skipped = number(x)? as u32
                }
                ["track", x] => v.probe.track_novel_share = number(x)?,
                ["track-max", x] => v.probe.track_max = number(x)? as u32,
                ["track-still", x] => v.probe.track_max_still = number(x)? as u32,
                ["no-wb"] => v.probe.white_balance = false,
                _ => return Err(invalid(format!("unknown variant modifier '{token}' in '{name}'"))),
            }
        }
        Ok(v)
    }
}

/// Options of `envlight eval-turns`.
#[derive(Clone, Debug)]
pub struct TurnOptions {
    pub panoramas: PathBuf,
    pub split: String,
    pub fractions: (f64, f64),
    pub seed: u64,
    /// Seed of the turns (yaw, jitter) alone, so that their noise can be measured on the same
    /// panoramas; `None` = `seed`.
    pub turn_seed: Option<u64>,
    pub frames: usize,
    pub fps: f64,
    pub hfov_deg: f32,
    pub pitch_jitter_deg: f32,
    pub roll_jitter_deg: f32,
    pub supersample: usize,
    pub target_median: f32,
    pub model: Option<PathBuf>,
    pub runtime: Option<PathBuf>,
    /// At most this many panoramas of the split (all when `None`).
    pub limit: Option<usize>,
    pub specs: Vec<TurnSpec>,
    pub variants: Vec<Variant>,
    /// Write every rendered turn's frames here ([`save_turn`]).
    pub save_turns: Option<PathBuf>,
    /// The camera that renders the frames ([`camera`]).
    pub camera: camera::Camera,
}

impl Default for TurnOptions {
    fn default() -> Self {
        TurnOptions {
            panoramas: PathBuf::from("../shared/hdri"),
            split: "val".into(),
            fractions: (0.85, 0.15),
            seed: 1,
            turn_seed: None,
            frames: 48,
            fps: 30.0,
            hfov_deg: 75.0,
            pitch_jitter_deg: 20.0,
            roll_jitter_deg: 3.0,
            supersample: 2,
            target_median: 0.18,
            model: None,
            runtime: None,
            limit: None,
            specs: standard_specs(),
            variants: Vec::new(),
            save_turns: None,
            camera: camera::Camera::Ideal,
        }
    }
}

fn invalid(msg: impl Into<String>) -> Error {
    Error::new(Status::InvalidArgument, msg)
}

/// Working grid of the probe: the model's input.
pub const WORK_W: u32 = 64;
pub const WORK_H: u32 = 48;

/// One rendered frame of a turn with everything the estimators and the scores need.
#[derive(Clone, Debug)]
pub struct TurnFrame {
    /// The orientation reported to the estimators: the true one for the ideal camera, off by
    /// the pose error for the realistic one ([`camera`]); renders and truth use the true one.
    pub q: Quat,
    pub t: f64,
    /// True exposure k.
    pub exposure: f32,
    /// The camera's white-balance gains (luminance 1; `[1; 3]` for the ideal camera): the
    /// frame's units are `k · gains[c]` per channel.
    pub gains: [f32; 3],
    pub panorama: String,
    /// The 8-bit sRGB frame (kept only when a figure wants it).
    pub pixels: Option<Vec<u8>>,
    pub input: Vec<f32>,
    pub cells: Vec<CellSaturation>,
    /// The same cells as counts only (`Frame::scan_clipped`), what a tracked frame gets.
    pub clipped_cells: Vec<CellSaturation>,
    /// The hidden-light model's cells ([`HiddenLight::estimate`]), and the same blobs at one
    /// constant luminance, at their true means, with their expected tail excess, and every
    /// clipped pixel at its own true radiance (`pixel-oracle`).
    pub hidden: Vec<HiddenCell>,
    pub hidden_constant: Vec<HiddenCell>,
    pub hidden_oracle: Vec<HiddenCell>,
    pub hidden_expected: Vec<HiddenCell>,
    pub hidden_pixel_oracle: Vec<HiddenCell>,
    pub oracle_clip: Option<[f32; 3]>,
    /// The model's `clip` output, exponentiated (frame units), when the model has one.
    pub model_clip: Option<[f32; 3]>,
    /// Share of the frame's pixels whose largest 8-bit channel is at least 128, 186 and 225
    /// (linear 0.22, 0.5, 0.75): the bright tail below the clip, for the clip-rule study.
    pub tail: [f32; 3],
    /// Camera-space ground truth irradiance at the normals, × k · gains (the frame's units).
    pub gt_irr: Vec<[f32; 3]>,
    pub cnn_raw: ShCoefficients,
    pub single: ShCoefficients,
}

/// A rendered turn.
#[derive(Clone, Debug)]
pub struct Turn {
    pub panorama: String,
    pub spec: TurnSpec,
    pub frames: Vec<TurnFrame>,
}

/// The panoramas of the split, in name order.
pub fn split_panoramas(opts: &TurnOptions) -> Result<Vec<PathBuf>, Error> {
    let paths = list_panoramas(&opts.panoramas)?;
    let names: Vec<String> = paths.iter().map(|p| file_name(p)).collect();
    let assignment =
        assign_splits(&names, read_indoor_flags(&opts.panoramas).as_ref(), opts.seed, opts.fractions);
    let mut out: Vec<PathBuf> = paths
        .into_iter()
        .filter(|p| opts.split == "all" || assignment[&file_name(p)] == opts.split)
        .collect();
    if let Some(n) = opts.limit {
        out.truncate(n);
    }
    if out.len() < 2 {
        return Err(invalid(format!("the {} split has fewer than 2 panoramas", opts.split)));
    }
    Ok(out)
}

fn file_name(p: &Path) -> String {
    p.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

/// The CNN the turns run (the embedded model unless a file is given).
pub fn load_model(opts: &TurnOptions) -> Result<Estimator, Error> {
    Estimator::new(EstimatorConfig {
        method: Method::Cnn,
        model: opts.model.clone().map_or(ModelSource::Embedded, ModelSource::File),
        runtime_path: opts.runtime.clone(),
        hfov_deg: opts.hfov_deg,
        fallback_to_classical: false,
        ..EstimatorConfig::default()
    })
}

/// Renders one turn of `prep` (`second` is the room after a scene change).
pub fn render_turn(
    prep: &PreparedPanorama,
    second: &PreparedPanorama,
    spec: &TurnSpec,
    opts: &TurnOptions,
    model: &Model,
    keep_pixels: bool,
) -> Result<Turn, Error> {
    let normals = sh::fibonacci_sphere(N_NORMALS);
    // Deterministic per-turn randomness (panorama and turn name hashed into the seed).
    let seed = opts.turn_seed.unwrap_or(opts.seed);
    let turn_seed = splitmix64(seed ^ fnv1a64(&prep.name) ^ splitmix64(fnv1a64(&spec.name)));
    let mut rng = Rng::new(turn_seed, 0);
    let yaw0 = rng.uniform(-180.0, 180.0);
    let yaw0_second = rng.uniform(-180.0, 180.0);
    let n = opts.frames.max(1);
    let step = if spec.sweep_deg >= 360.0 {
        spec.sweep_deg / n as f32
    } else {
        spec.sweep_deg / (n.max(2) - 1) as f32
    };
    // The camera's own stream of the same seed: the poses are the same under either camera.
    let mut cam = camera::CameraRun::new(&opts.camera, turn_seed);
    let mut frames = Vec::with_capacity(n);
    let mut hidden_light = HiddenLight::new()?;
    let (fw, fh) = (FRAME_W as u32, FRAME_H as u32);
    for i in 0..n {
        let room = if spec.change && i >= n / 2 { second } else { prep };
        let yaw =
            if std::ptr::eq(room, second) && spec.change { yaw0_second } else { yaw0 } + step * i as f32;
        let jitter = if spec.still { 0.0 } else { 1.0 };
        let pitch = jitter * rng.uniform(-opts.pitch_jitter_deg, opts.pitch_jitter_deg);
        let roll = jitter * rng.uniform(-opts.roll_jitter_deg, opts.roll_jitter_deg);
        let q = camera_rotation(yaw, pitch, roll);
        let world = World { pano: &room.pano, mirror: false, gains: [1.0; 3], translation: Vec3::ZERO };
        let lin = render_linear(&world, q, opts.hfov_deg, opts.supersample);
        let scene = camera::Scene {
            locked: spec.locked,
            target_median: opts.target_median,
            pano_mean: room.mean_luminance,
            yaw_step_deg: step,
            hfov_deg: opts.hfov_deg,
        };
        let camera::Shot { pixels, exposure: k, gains, reported, oracle_clip } =
            cam.shoot(lin.clone(), q, &scene);
        let mut tail = [0.0f32; 3];
        for px in pixels.chunks_exact(3) {
            let m = px[0].max(px[1]).max(px[2]);
            for (t, code) in tail.iter_mut().zip([128u8, 186, 225]) {
                *t += f32::from(m >= code);
            }
        }
        let tail = tail.map(|t| t / (pixels.len() / 3) as f32);
        let mut params = ViewParams::pose(yaw, pitch, roll, opts.hfov_deg);
        params.panorama = room.name.clone();
        let (_, irr) = dataset::ground_truth(room, &params, &normals)?;
        let frame = Frame::rgb_tight(&pixels, fw, fh)?;
        let mut input = vec![0.0f32; 3 * (WORK_W * WORK_H) as usize];
        frame.write_model_input(WORK_W, WORK_H, &mut input);
        let mut cells = vec![CellSaturation::default(); (WORK_W * WORK_H) as usize];
        frame.scan_saturation(WORK_W, WORK_H, &mut cells);
        let mut clipped_cells = cells.clone();
        frame.scan_clipped(WORK_W, WORK_H, &mut clipped_cells);
        let hidden = hidden_light.estimate(&frame, opts.hfov_deg, WORK_W, WORK_H).to_vec();
        let (hidden_constant, hidden_oracle, hidden_expected) = blob_ablations(&hidden_light, &lin, k, gains);
        let (step, _, _) = hidden_light.scan().grid();
        let hidden_pixel_oracle = hidden_light.cells_with_pixels(|_, x, y| {
            let o = (y * step * FRAME_W + x * step) * 3;
            std::array::from_fn(|c| lin[o + c] * k * gains[c])
        });
        let (cnn_raw, model_clip) = model.run_with_clip(&input)?;
        let model_clip = model_clip.map(|c| c.map(f32::exp));
        frames.push(TurnFrame {
            q: reported,
            t: i as f64 / opts.fps,
            exposure: k,
            gains,
            panorama: room.name.clone(),
            pixels: keep_pixels.then_some(pixels),
            input,
            cells,
            clipped_cells,
            hidden,
            hidden_constant,
            hidden_oracle,
            hidden_expected,
            hidden_pixel_oracle,
            oracle_clip,
            model_clip,
            tail,
            gt_irr: irr.into_iter().map(|e| std::array::from_fn(|c| e[c] * k * gains[c])).collect(),
            cnn_raw,
            single: sh::dering(&cnn_raw).0,
        });
    }
    Ok(Turn { panorama: prep.name.clone(), spec: spec.clone(), frames })
}

/// The cells of the last frame of `hidden` with every blob at [`CONSTANT_LN_LUM`] (in the
/// model's colour), at its true mean (`lin` × `k` × `gains`, the exposed render in the frame's
/// white balance, before the realistic camera's blur and noise), and with its expected
/// bright-tail excess ([`HiddenSource::Expected`]).
fn blob_ablations(
    hidden: &HiddenLight,
    lin: &[f32],
    k: f32,
    gains: [f32; 3],
) -> (Vec<HiddenCell>, Vec<HiddenCell>, Vec<HiddenCell>) {
    let scan = hidden.scan();
    let constant = hidden.cells_with(|_, e| {
        let s = CONSTANT_LN_LUM.exp() / envlight::colour::luminance(e.radiance).max(1e-6);
        BlobEstimate { radiance: e.radiance.map(|v| v * s), ..*e }
    });
    let (step, _, _) = scan.grid();
    let oracle = hidden.cells_with(|i, e| {
        let b = scan.blobs()[i];
        let mut sum = [0.0f64; 3];
        for (x, y) in scan.blob_pixels(&b) {
            let o = (y * step * FRAME_W + x * step) * 3;
            for c in 0..3 {
                sum[c] += f64::from(lin[o + c] * k * gains[c]);
            }
        }
        BlobEstimate { radiance: sum.map(|v| (v / f64::from(b.len)) as f32), ..*e }
    });
    let expected = hidden.cells_with(|_, e| {
        let y = envlight::colour::luminance(e.radiance).max(1e-6);
        let s = 1.0 + e.p_far * (FAR_MEAN_LUM - y).max(0.0) / y;
        BlobEstimate { radiance: e.radiance.map(|v| v * s), ..*e }
    });
    (constant, oracle, expected)
}

/// The probe's per-frame outputs for one turn.
#[derive(Clone, Debug)]
pub struct FusedFrame {
    pub estimate: ProbeEstimate,
    /// Camera-space SH after deringing, frame units (what the estimator returns).
    pub camera: ShCoefficients,
    /// Why the CNN ran for the frame (`None`: the probe fused its pixels alone).
    pub cnn: Option<CnnReason>,
    /// The probe tracked the frame (`envlight::probe::track`) instead of fusing it in full.
    pub tracked: bool,
}

/// Feeds a turn to a fresh probe of `variant`; `observe` sees the probe and its estimate after
/// every frame.
pub fn run_probe(
    turn: &Turn,
    variant: &Variant,
    mut observe: impl FnMut(usize, &mut WorldProbe, &ProbeEstimate),
) -> Result<Vec<FusedFrame>, Error> {
    // A model's `clip` output is wanted on every frame (as `Estimator::new` decides).
    let clip_model = variant.model_clip && turn.frames.iter().any(|f| f.model_clip.is_some());
    let config =
        ProbeConfig { cnn_every_frame: variant.probe.cnn_every_frame || clip_model, ..variant.probe };
    let mut probe = WorldProbe::new(config)?;
    let mut out = Vec::with_capacity(turn.frames.len());
    for (i, f) in turn.frames.iter().enumerate() {
        // The CNN's output is at hand for every frame; the probe's schedule decides, as in
        // `Estimator::estimate`, which frames get it.
        let cnn = probe.cnn_reason(f.q, Some(f.t));
        let obs = Observation {
            image: WorkingImage { width: WORK_W, height: WORK_H, srgb_planar: &f.input },
            saturation: &f.cells,
            orientation: f.q,
            timestamp_s: Some(f.t),
            exposure: variant.host_exposure.then_some(f.exposure),
            prior: cnn.map(|_| f.cnn_raw),
            clip_radiance: if variant.oracle_clip {
                f.oracle_clip
            } else if variant.model_clip && cnn.is_some() {
                f.model_clip
            } else {
                None
            },
            hidden: match variant.hidden {
                HiddenSource::Learned => Some(&f.hidden),
                HiddenSource::Off => None,
                HiddenSource::Constant => Some(&f.hidden_constant),
                HiddenSource::Oracle => Some(&f.hidden_oracle),
                HiddenSource::Expected => Some(&f.hidden_expected),
                HiddenSource::PixelOracle => Some(&f.hidden_pixel_oracle),
            },
        };
        // A frame the map already holds is tracked, as `Estimator::estimate` does, from what
        // the estimator prepares for it (the CNN's estimate when the schedule ran it); when the
        // comparison says otherwise it is fused in full.
        let tracked = if probe.tracks(f.q, Some(f.t)) {
            probe.track(&Observation { saturation: &f.clipped_cells, hidden: None, ..obs })?
        } else {
            None
        };
        let (estimate, tracked) = match tracked {
            Some(e) => (e, true),
            None => (probe.update(&obs)?, false),
        };
        let camera = sh::dering(&sh::rotate(&estimate.sh_world, f.q.inverse())).0;
        observe(i, &mut probe, &estimate);
        out.push(FusedFrame { estimate, camera, cnn, tracked });
    }
    Ok(out)
}

/// Renders every turn of every panorama of the split and hands each to `visit` with the room of
/// its last frame (in parallel over panoramas; `visit` must be thread-safe). The second room of a
/// scene change is the next panorama of the split.
pub fn for_each_turn(
    opts: &TurnOptions,
    model: &Model,
    progress: &indicatif::ProgressBar,
    visit: impl Fn(Turn, &PreparedPanorama) -> Result<(), Error> + Sync,
) -> Result<(), Error> {
    let paths = split_panoramas(opts)?;
    (0..paths.len()).into_par_iter().try_for_each(|i| {
        let prep = PreparedPanorama::load(&paths[i])?;
        let needs_second = opts.specs.iter().any(|s| s.change);
        let second =
            if needs_second { Some(PreparedPanorama::load(&paths[(i + 1) % paths.len()])?) } else { None };
        for spec in &opts.specs {
            let room = if spec.change { second.as_ref().unwrap_or(&prep) } else { &prep };
            let keep = opts.save_turns.is_some();
            let turn = render_turn(&prep, second.as_ref().unwrap_or(&prep), spec, opts, model, keep)?;
            if let Some(dir) = &opts.save_turns {
                save_turn(dir, &turn)?;
            }
            visit(turn, room)?;
            progress.inc(1);
        }
        Ok(())
    })
}

/// Writes `turn` (rendered with its pixels) as `DIR/<turn>-<panorama>.turn` for cost tools
/// (`examples/probe_cost.rs turns DIR`): `ELTURN01`, u32 width, height and frame count, then per
/// frame the camera-to-world quaternion (4 × f32, x y z w), the timestamp (f64) and the RGB8
/// pixels, all little-endian.
pub fn save_turn(dir: &Path, turn: &Turn) -> Result<(), Error> {
    let stem = turn.panorama.rsplit_once('.').map_or(turn.panorama.as_str(), |(s, _)| s);
    let name = format!("{}-{stem}.turn", turn.spec.name.replace(' ', "_"));
    let mut out = b"ELTURN01".to_vec();
    for v in [FRAME_W as u32, FRAME_H as u32, turn.frames.len() as u32] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for f in &turn.frames {
        let pixels = f.pixels.as_ref().ok_or_else(|| invalid("save_turn needs the turn's pixels"))?;
        for v in f.q.to_array() {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&f.t.to_le_bytes());
        out.extend_from_slice(pixels);
    }
    std::fs::create_dir_all(dir)
        .and_then(|_| std::fs::write(dir.join(name), out))
        .map_err(|e| Error::new(Status::Io, format!("{}: {e}", dir.display())))
}
