//! Training rows for the hidden-light model (`envlight clip-features`, issue #23): views of the
//! panoramas through a varied camera, their clipped blobs described by the library's own
//! [`BlobScan`] (so training and run time read the same features), and each blob's exact target,
//! the mean of the true linear radiance `k·L` over its pixels, which the panorama knows.
//!
//! # One view (deterministic in `(seed, panorama, view)`)
//! * **Pose, field of view, white balance, light edits**: [`sample_view`] with [`view_config`] —
//!   pitch ±30°, roll ±5°, hfov 60–100°, a ±20% colour cast, and each emitter of the panorama
//!   scaled by a gain log-uniform in [1/4, 4] and tinted ±15% with probability ½ (the
//!   existing light edits, wider than the CNN's ×2 so that the model cannot learn one
//!   panorama's lamps by heart). No translation, no mirror (neither changes a blob).
//! * **Exposure**: auto-exposure to the view's target median (0.1–0.3), then off by `2^u`,
//!   `u ~ U[−2, 2]` — what a locked exposure does as the camera turns, and what auto-exposure
//!   does when it lags.
//! * **Camera** ([`ClipCamera`]): sensor noise (σ² = a·x + b², a, b ∈ [0, 0.004], half of the
//!   views), then a response: sRGB (35%), a pure gamma 1.8–2.6 (15%), sRGB with a contrast
//!   S-curve (25%), or a highlight shoulder that clips at 1.5–4× white followed by sRGB and an
//!   S-curve (25%). The model must not rely on the exact sRGB falloff near 255.
//! * **Targets**: for every blob, the mean of `k·L` over its grid pixels (frame units: 1 = the
//!   radiance an ideal sRGB camera shows as full white), before noise and response.
//!
//! # Output (`OUT/`)
//! `SPLIT_features.npy` (f32 [N, F], [`FEATURE_NAMES`] order), `SPLIT_targets.npy` (f32 [N, 7]:
//! true mean R, G, B, grid pixels, mean R, G, B as read), `SPLIT_groups.npy` (i32 [N, 3]:
//! panorama index, view, blob index in the view) and `manifest.json` (panoramas, features,
//! settings).
use std::path::PathBuf;

use rayon::prelude::*;
use serde::Serialize;

use crate::dataset::{
    auto_exposure, render_linear, sample_view, NpyWriter, PanoramaPool, PreparedPanorama, ViewConfig, World,
    FRAME_H, FRAME_W,
};
use crate::random::{fnv1a64, splitmix64, Rng};
use envlight::colour::linear_to_srgb;
use envlight::error::Error;
use envlight::frame::Frame;
use envlight::probe::blobs::{BlobScan, FEATURE_NAMES, N_FEATURES};

/// One training row: a blob's features and its targets ([`TARGET_COLUMNS`]).
pub type ClipRow = ([f32; N_FEATURES], [f32; 7]);

/// Columns of `SPLIT_targets.npy`.
pub const TARGET_COLUMNS: [&str; 7] = ["true_r", "true_g", "true_b", "pixels", "read_r", "read_g", "read_b"];

/// The view ranges of the clip rows (module docs).
pub fn view_config() -> ViewConfig {
    ViewConfig {
        translation_max: 0.0,
        translation_prob: 0.0,
        mirror_prob: 0.0,
        light_edit_prob: 0.5,
        light_edit_scale: 4.0,
        light_edit_tint: 0.15,
        ..ViewConfig::default()
    }
}

/// How the varied camera turns exposed linear radiance into 8-bit codes (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Response {
    Srgb,
    Gamma(f32),
    /// A highlight shoulder reaching 1 at `white` (linear, > 1; `f32::INFINITY` = none), then
    /// sRGB, then `y + contrast · (smoothstep(y) − y)` in the encoded domain.
    Tone {
        white: f32,
        contrast: f32,
    },
}

/// The linear value below which the shoulder leaves the signal alone.
const KNEE: f32 = 0.5;

impl Response {
    /// The encoded value in [0, 1] of exposed linear radiance `x`.
    pub fn encode(&self, x: f32) -> f32 {
        let x = x.max(0.0);
        match *self {
            Response::Srgb => linear_to_srgb(x.min(1.0)),
            Response::Gamma(g) => x.min(1.0).powf(1.0 / g),
            Response::Tone { white, contrast } => {
                // f(x) = t + (1 − t)·u / (1 + u/m), u = (x − t)/(1 − t): slope 1 at the knee, 1 at `white`.
                let y = if x > KNEE && white.is_finite() {
                    let u = (x - KNEE) / (1.0 - KNEE);
                    let big_u = (white - KNEE) / (1.0 - KNEE);
                    let m = big_u / (big_u - 1.0);
                    KNEE + (1.0 - KNEE) * u / (1.0 + u / m)
                } else {
                    x
                };
                let y = linear_to_srgb(y.min(1.0));
                y + contrast * (y * y * (3.0 - 2.0 * y) - y)
            }
        }
    }

    /// The 8-bit code of `x`.
    pub fn code(&self, x: f32) -> u8 {
        (self.encode(x) * 255.0 + 0.5).clamp(0.0, 255.0) as u8
    }
}

/// The varied camera of one view (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ClipCamera {
    /// Exposure error after auto-exposure, in stops.
    pub ev: f32,
    pub response: Response,
    /// σ² = a·x + b² (linear), `[0, 0]` = none.
    pub noise: [f32; 2],
}

impl ClipCamera {
    /// The camera of one view, drawn from its own stream.
    pub fn sample(r: &mut Rng) -> ClipCamera {
        let ev = r.uniform(-2.0, 2.0);
        let pick = r.unit();
        let (g, white, contrast) = (r.uniform(1.8, 2.6), r.uniform(1.5, 4.0), r.uniform(0.0, 0.6));
        let response = if pick < 0.35 {
            Response::Srgb
        } else if pick < 0.5 {
            Response::Gamma(g)
        } else if pick < 0.75 {
            Response::Tone { white: f32::INFINITY, contrast }
        } else {
            Response::Tone { white, contrast }
        };
        let noisy = r.chance(0.5);
        let noise = [r.uniform(0.0, 0.004), r.uniform(0.0, 0.004)];
        ClipCamera { ev, response, noise: if noisy { noise } else { [0.0; 2] } }
    }
}

/// One view: its 8-bit frame, the true exposed radiance `k·L` and its field of view.
pub struct ClipView {
    pub frame: Vec<u8>,
    pub truth: Vec<f32>,
    pub hfov_deg: f32,
    pub camera: ClipCamera,
}

/// Renders view `view` of `prep` (module docs).
pub fn render_clip_view(prep: &PreparedPanorama, seed: u64, view: usize) -> ClipView {
    let mut params = sample_view(&view_config(), seed, &prep.name, view);
    params.light_gains.truncate(prep.emitters.len());
    let edits = prep.active_edits(&params);
    let edited = (!edits.is_empty()).then(|| prep.edited_panorama(&edits));
    let world = World {
        pano: edited.as_deref().unwrap_or(&prep.pano),
        mirror: false,
        gains: params.color_cast,
        translation: glam::Vec3::ZERO,
    };
    let mut truth = render_linear(&world, params.rotation(), params.hfov_deg, 2);
    let mut r = Rng::new(splitmix64(seed ^ fnv1a64(&prep.name) ^ splitmix64(view as u64 ^ 0xc1f)), 3);
    let camera = ClipCamera::sample(&mut r);
    let k = auto_exposure(&truth, params.target_median, prep.mean_luminance).0 * camera.ev.exp2();
    truth.iter_mut().for_each(|v| *v *= k);
    let [a, b] = camera.noise;
    let frame = truth
        .iter()
        .map(|&v| {
            let v = if a > 0.0 || b > 0.0 { v + (a * v.max(0.0) + b * b).sqrt() * r.normal() } else { v };
            camera.response.code(v)
        })
        .collect();
    ClipView { frame, truth, hfov_deg: params.hfov_deg, camera }
}

/// The feature rows and targets of one view's blobs (described blobs only).
pub fn view_rows(scan: &mut BlobScan, view: &ClipView) -> Result<Vec<ClipRow>, Error> {
    let frame = Frame::rgb_tight(&view.frame, FRAME_W as u32, FRAME_H as u32)?;
    scan.scan(&frame, view.hfov_deg);
    let (step, _, _) = scan.grid();
    let mut out = Vec::new();
    for blob in scan.blobs() {
        let Some(row) = blob.row else { continue };
        let mut sum = [0.0f64; 3];
        for (x, y) in scan.blob_pixels(blob) {
            let o = (y * step * FRAME_W + x * step) * 3;
            for (s, v) in sum.iter_mut().zip(&view.truth[o..o + 3]) {
                *s += f64::from(*v);
            }
        }
        let n = blob.len as f64;
        let t = [
            (sum[0] / n) as f32,
            (sum[1] / n) as f32,
            (sum[2] / n) as f32,
            blob.len as f32,
            blob.read[0],
            blob.read[1],
            blob.read[2],
        ];
        out.push((scan.features()[row as usize], t));
    }
    Ok(out)
}

/// Options of `envlight clip-features`.
#[derive(Clone, Debug)]
pub struct ClipFeatureOptions {
    pub panoramas: PathBuf,
    pub out: PathBuf,
    pub splits: Vec<String>,
    pub seed: u64,
    pub fractions: (f64, f64),
    pub views: usize,
}

#[derive(Serialize)]
struct Manifest<'a> {
    generator: &'a str,
    seed: u64,
    views_per_panorama: usize,
    split_fractions: [f64; 2],
    features: &'a [&'a str],
    targets: &'a [&'a str],
    view_config: ViewConfig,
    panoramas: std::collections::BTreeMap<&'a str, Vec<String>>,
    rows: std::collections::BTreeMap<&'a str, usize>,
}

/// Writes the rows of every requested split (module docs); returns the rows per split.
pub fn generate(opts: &ClipFeatureOptions, progress: &indicatif::ProgressBar) -> Result<Vec<usize>, Error> {
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::io_at("cannot create", &opts.out, e))?;
    let pool = PanoramaPool::load(&opts.panoramas, opts.seed, opts.fractions, 0)?;
    let mut members = std::collections::BTreeMap::new();
    let mut counts = std::collections::BTreeMap::new();
    let mut out = Vec::new();
    for split in &opts.splits {
        let names = pool.members(split);
        let per_pano: Vec<Vec<(ClipRow, [i32; 3])>> = names
            .par_iter()
            .enumerate()
            .map(|(i, name)| {
                let prep = PreparedPanorama::load(&pool.dir.join(name))?;
                let mut scan = BlobScan::new();
                let mut rows = Vec::new();
                for v in 0..opts.views {
                    let view = render_clip_view(&prep, opts.seed, v);
                    for (b, row) in view_rows(&mut scan, &view)?.into_iter().enumerate() {
                        rows.push((row, [i as i32, v as i32, b as i32]));
                    }
                }
                progress.inc(1);
                Ok(rows)
            })
            .collect::<Result<_, Error>>()?;
        let n: usize = per_pano.iter().map(Vec::len).sum();
        let path = |what: &str| opts.out.join(format!("{split}_{what}.npy"));
        let mut fw = NpyWriter::create(&path("features"), "<f4", 4, &[n, N_FEATURES])?;
        let mut tw = NpyWriter::create(&path("targets"), "<f4", 4, &[n, TARGET_COLUMNS.len()])?;
        let mut gw = NpyWriter::create(&path("groups"), "<i4", 4, &[n, 3])?;
        for ((f, t), g) in per_pano.iter().flatten() {
            fw.write_f32(f)?;
            tw.write_f32(t)?;
            gw.write(&g.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())?;
        }
        fw.finish()?;
        tw.finish()?;
        gw.finish()?;
        members.insert(split.as_str(), names);
        counts.insert(split.as_str(), n);
        out.push(n);
    }
    let manifest = Manifest {
        generator: "envlight-clip-features/1",
        seed: opts.seed,
        views_per_panorama: opts.views,
        split_fractions: [opts.fractions.0, opts.fractions.1],
        features: &FEATURE_NAMES,
        targets: &TARGET_COLUMNS,
        view_config: view_config(),
        panoramas: members,
        rows: counts,
    };
    let text = serde_json::to_string_pretty(&manifest).map_err(|e| Error::invalid_argument(e.to_string()))?;
    let path = opts.out.join("manifest.json");
    std::fs::write(&path, text + "\n").map_err(|e| Error::io_at("cannot write", &path, e))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use envlight::colour::srgb_to_linear;

    #[test]
    fn responses_are_monotone_and_clip_where_they_say() {
        let tone = Response::Tone { white: 2.0, contrast: 0.5 };
        for resp in [
            Response::Srgb,
            Response::Gamma(2.2),
            tone,
            Response::Tone { white: f32::INFINITY, contrast: 0.3 },
        ] {
            let mut last = 0u8;
            for i in 0..4000 {
                let c = resp.code(i as f32 / 1000.0);
                assert!(c >= last, "{resp:?}");
                last = c;
            }
            assert_eq!(resp.code(0.0), 0);
        }
        assert_eq!(Response::Srgb.code(1.0), 255);
        assert!(tone.code(1.0) < 255 && tone.code(2.0) == 255, "the shoulder moves the clip to 2");
        // Below the knee the shoulder is the identity: sRGB with the S-curve.
        let y = linear_to_srgb(0.2);
        assert!((tone.encode(0.2) - (y + 0.5 * (y * y * (3.0 - 2.0 * y) - y))).abs() < 1e-6);
        assert!((srgb_to_linear(Response::Srgb.encode(0.3)) - 0.3).abs() < 1e-5);
    }
}
