//! `envlight eval-turns` scores the probe by driving `WorldProbe` directly (so that it can try
//! variants and oracles); the product path is `Estimator::estimate` with an orientation and a
//! timestamp, which is what a host calls through `envlight_estimate`. This test feeds the same
//! rendered turn (a real validation panorama, auto exposure, and a scene change half-way; and the
//! realistic camera, whose white balance moves and whose reported pose is off) through both and
//! requires the same camera-space SH, so the turn tables measure the library's defaults.
//! It needs the shared panoramas (skipped, saying so, when a clone has no `../shared`).
mod common;

use envlight::estimator::{Estimator, EstimatorConfig, Method};
use envlight::frame::Frame;
use envlight::sh;
use envlight_lab::dataset::{PreparedPanorama, FRAME_H, FRAME_W};
use envlight_lab::turns::camera::Camera;
use envlight_lab::turns::{self, render_turn, run_probe, standard_specs, TurnOptions, Variant};

#[test]
fn eval_turns_drive_the_probe_exactly_as_the_library_does() {
    let Some(panoramas) =
        common::shared_hdri("turns::eval_turns_drive_the_probe_exactly_as_the_library_does")
    else {
        return;
    };
    let opts = TurnOptions { panoramas, frames: 16, ..TurnOptions::default() };
    let paths = turns::split_panoramas(&opts).expect("validation panoramas");
    let first = PreparedPanorama::load(&paths[0]).unwrap();
    let second = PreparedPanorama::load(&paths[1]).unwrap();
    let cnn = turns::load_model(&opts).expect("embedded model (is ONNX Runtime fetched?)");
    let model = cnn.model().expect("a CNN backend");
    let variant = Variant::named("probe", opts.hfov_deg).unwrap();
    let realistic = TurnOptions { camera: Camera::named("realistic").unwrap(), ..opts.clone() };
    let runs = standard_specs()
        .into_iter()
        .filter(|s| s.name == "360 auto" || s.name == "change locked")
        .map(|s| (s, &opts))
        .chain(standard_specs().into_iter().filter(|s| s.name == "360 auto").map(|s| (s, &realistic)));
    for (spec, opts) in runs {
        let turn = render_turn(&first, &second, &spec, opts, model, true).unwrap();
        let fused = run_probe(&turn, &variant, |_, _, _| {}).unwrap();
        // A fresh estimator with the library's defaults apart from hfov, as the judge runs it.
        let library = Estimator::new(EstimatorConfig {
            method: Method::Cnn,
            hfov_deg: opts.hfov_deg,
            fallback_to_classical: false,
            ..EstimatorConfig::default()
        })
        .unwrap();
        let mut worst = 0.0f32;
        for (f, ours) in turn.frames.iter().zip(&fused) {
            let pixels = f.pixels.as_ref().unwrap();
            let frame = Frame::rgb_tight(pixels, FRAME_W as u32, FRAME_H as u32).unwrap();
            let est = library.estimate(&frame, Some(f.q), Some(f.t)).unwrap();
            assert_eq!(est.frames_fused, ours.estimate.frames_fused, "{}", spec.name);
            assert_eq!(est.cnn_ran, ours.cnn.is_some(), "{}: the CNN's schedule", spec.name);
            assert!((est.coverage - ours.estimate.coverage).abs() < 1e-6, "{}", spec.name);
            let scale = ours.camera.rgb.iter().flatten().fold(1e-6f32, |m, v| m.max(v.abs()));
            for (a, b) in est.sh_camera.rgb.iter().flatten().zip(ours.camera.rgb.iter().flatten()) {
                worst = worst.max((a - b).abs() / scale);
            }
            assert!(sh::min_irradiance(&est.sh_camera).iter().all(|&m| m >= -1e-5), "{}", spec.name);
        }
        assert!(worst < 1e-4, "{}: library and eval-turns differ by {worst} (relative)", spec.name);
    }
}
