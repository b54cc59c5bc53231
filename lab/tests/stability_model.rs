//! The shipped model on real views (issues 4 and 6): quantisation sensitivity (±1 level of
//! noise per pixel moves `nrmse` by less than 0.01) and low-light frames (median under 5/255)
//! whose ambient level stays within a documented factor of the truth. Views are rendered by the
//! dataset generator from validation panoramas of the shipped model (see model/MODEL_CARD.md)
//! in `../shared/hdri` (skipped, saying so, when a clone has no `../shared`). `REPORT` lines feed
//! docs/robustness.md.
mod common;

use envlight::estimator::{Estimator, EstimatorConfig, Method};
use envlight::frame::Frame;
use envlight::sh;
use envlight_lab::dataset::{self, PreparedPanorama, ViewParams};
use envlight_lab::eval;
use envlight_lab::random::Rng;

/// Validation panoramas of the shipped model (never trained on), indoor and outdoor.
const VAL: [&str; 6] = [
    "blocky_photo_studio.hdr",
    "chinese_garden.hdr",
    "fireplace.hdr",
    "evening_meadow.hdr",
    "christmas_photo_studio_04.hdr",
    "future_parking.hdr",
];
const POSES: [(f32, f32, f32); 4] =
    [(0.0, 0.0, 75.0), (90.0, 15.0, 60.0), (-135.0, -20.0, 90.0), (180.0, 5.0, 75.0)];

fn cnn() -> Estimator {
    assert!(envlight::model::embedded_model().is_some(), "this build embeds no model");
    Estimator::new(EstimatorConfig {
        method: Method::Cnn,
        fallback_to_classical: false,
        ..EstimatorConfig::default()
    })
    .expect("embedded model (is ONNX Runtime fetched?)")
}

fn rgba(rgb: &[u8]) -> Vec<u8> {
    rgb.chunks(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect()
}

fn predict(est: &Estimator, rgb: &[u8]) -> sh::ShCoefficients {
    let px = rgba(rgb);
    let f = Frame::rgba_tight(&px, dataset::FRAME_W as u32, dataset::FRAME_H as u32).unwrap();
    est.estimate(&f, None, None).unwrap().sh_camera
}

/// The views of the validation panoramas, or `None` (said) without the shared pool.
fn views(test: &str, target_median: f32) -> Option<Vec<dataset::View>> {
    let hdri = common::shared_hdri(test)?;
    let normals = sh::fibonacci_sphere(dataset::N_NORMALS);
    let mut out = Vec::new();
    for name in VAL {
        let prep = PreparedPanorama::load(&hdri.join(name)).expect("panorama in ../shared/hdri");
        for (yaw, pitch, hfov) in POSES {
            let mut p = ViewParams::pose(yaw, pitch, 0.0, hfov);
            p.panorama = name.into();
            p.target_median = target_median;
            out.push(dataset::render_view(&prep, p, &normals, 2).unwrap());
        }
    }
    Some(out)
}

/// How much the shipped model's `nrmse` moves when a view's frame is perturbed: over the views
/// at median 0.18, `|nrmse(perturbed) − nrmse(clean)|` for every frame `perturb` makes of each
/// view's frame. Returns (cases, mean, worst), or `None` without the shared pool.
fn nrmse_changes(test: &str, mut perturb: impl FnMut(&[u8]) -> Vec<Vec<u8>>) -> Option<(usize, f64, f64)> {
    let views = views(test, 0.18)?;
    let est = cnn();
    let normals = sh::fibonacci_sphere(dataset::N_NORMALS);
    let nrmse = |frame: &[u8], v: &dataset::View| {
        eval::nrmse(&eval::sh_irradiance(&predict(&est, frame), &normals), &v.irr)
    };
    let (mut sum, mut worst, mut n) = (0.0f64, 0.0f64, 0);
    for v in views {
        let clean = nrmse(&v.frame, &v);
        for frame in perturb(&v.frame) {
            let d = (nrmse(&frame, &v) - clean).abs();
            sum += d;
            worst = worst.max(d);
            n += 1;
        }
    }
    Some((n, sum / n as f64, worst))
}

#[test]
fn a_one_level_shift_moves_nrmse_by_less_than_0_01() {
    let Some((n, mean, worst)) = nrmse_changes("stability_model::a_one_level_shift", |frame| {
        vec![
            frame.iter().map(|b| b.saturating_add(1)).collect(),
            frame.iter().map(|b| b.saturating_sub(1)).collect(),
        ]
    }) else {
        return;
    };
    println!(
        "REPORT quantisation_shift cases={n} mean_abs_nrmse_change={mean:.5} max_abs_nrmse_change={worst:.5}"
    );
    assert!(mean < 0.01, "a ±1 level shift moved nrmse by {mean} on average ({worst} at worst)");
}

#[test]
fn one_level_of_noise_moves_nrmse_by_less_than_0_01() {
    // −1, 0 or +1 per value, uniformly, from the lab's generator.
    let mut r = Rng::new(0x853c_49e6_748f_ea9b, 0);
    let Some((n, mean, worst)) = nrmse_changes("stability_model::one_level_of_noise", |frame| {
        vec![frame.iter().map(|&b| (b as i32 + r.int(0..=2) as i32 - 1).clamp(0, 255) as u8).collect()]
    }) else {
        return;
    };
    println!(
        "REPORT quantisation_noise views={n} mean_abs_nrmse_change={mean:.5} max_abs_nrmse_change={worst:.5}"
    );
    assert!(mean < 0.01, "±1 level of noise moved nrmse by {mean} on average ({worst} at worst)");
}

/// The documented bound: in frames whose median is under 5/255, the estimated mean irradiance is
/// within this factor of the truth (either way). Measured on these 24 views with the shipped model:
/// 0.43×–5.98×, median 1.06× (docs/robustness.md); 8-bit frames that dark keep little but the
/// brightest sources.
const LOW_LIGHT_FACTOR: f64 = 6.0;

#[test]
fn low_light_frames_keep_ambient_within_a_factor_of_the_truth() {
    let Some(views) = views("stability_model::low_light_frames", 0.0012) else { return };
    let est = cnn();
    let normals = sh::fibonacci_sphere(dataset::N_NORMALS);
    let mut ratios = Vec::new();
    // Linear median 0.0012 is sRGB code ≈ 4/255.
    for v in views {
        let mut codes: Vec<u8> = v.frame.clone();
        codes.sort_unstable();
        let median = codes[codes.len() / 2];
        assert!(median < 5, "{}: median code {median} is not low-light", v.params.panorama);
        let pred = eval::sh_irradiance(&predict(&est, &v.frame), &normals);
        let mean = |e: &[[f32; 3]]| {
            e.iter().map(|c| (c[0] + c[1] + c[2]) as f64 / 3.0).sum::<f64>() / e.len() as f64
        };
        let r = mean(&pred) / mean(&v.irr);
        assert!(r.is_finite() && r > 0.0, "{}: ratio {r}", v.params.panorama);
        ratios.push(r);
    }
    ratios.sort_by(f64::total_cmp);
    let (lo, med, hi) = (ratios[0], ratios[ratios.len() / 2], ratios[ratios.len() - 1]);
    println!("REPORT low_light views={} ambient_ratio_min={lo:.3} median={med:.3} max={hi:.3} bound={LOW_LIGHT_FACTOR}", ratios.len());
    assert!(
        lo >= 1.0 / LOW_LIGHT_FACTOR && hi <= LOW_LIGHT_FACTOR,
        "ambient ratio out of [1/{LOW_LIGHT_FACTOR}, {LOW_LIGHT_FACTOR}]: {lo}..{hi}"
    );
}
