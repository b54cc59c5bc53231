//! Runs N frames of the probe bench's workload (`benches/probe.rs`: a 256×192 lamp frame) through
//! one path, for instruction counts under callgrind, where criterion's timing loop is too slow:
//!
//! ```text
//! cargo build --profile profiling --example probe_cost
//! valgrind --tool=callgrind target/profiling/examples/probe_cost turn 50
//! callgrind_annotate --inclusive=yes callgrind.out.<pid>
//! ```
//!
//! Paths: `off` (estimate, world_probe off), `fixed` / `turn` (world_probe on, fixed pose /
//! 7.5° per frame), `scan` (the saturation scan alone), `update` (the probe update alone, fixed
//! pose), `hidden` / `hidden-busy` (the hidden-light model alone as the library runs it, radiance
//! heads only, on the lamp frame / on `common::busy_frame`'s 40 clipped discs), `busy-off` /
//! `busy-turn` (estimate of the busy frame, world_probe off / on turning), `time` (wall time per
//! frame of off / fixed / turn, interleaved in batches of 10 frames for `N` rounds so that a
//! loaded machine slows all three alike; medians), `reflections` (the same for a turning estimate
//! alone, then followed by `Estimator::radiance` at 1,000 directions, by the default cube map
//! (32², 6 levels, half floats) and by the 64² one). Without ONNX Runtime (`ENVLIGHT_ORT_PATH`)
//! the classical estimator is the backend.

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;

use envlight::estimator::{Estimator, EstimatorConfig, Method};
use envlight::frame::{CellSaturation, Frame};
use envlight::probe::{Observation, ProbeConfig, WorkingImage, WorldProbe};
use glam::Quat;

const W: usize = 256;
const H: usize = 192;

fn estimator(world_probe: bool) -> Estimator {
    let cfg = EstimatorConfig { world_probe, fallback_to_classical: false, ..EstimatorConfig::default() };
    Estimator::new(cfg.clone()).unwrap_or_else(|e| {
        eprintln!("the embedded model is unavailable ({e}); using the classical estimator");
        Estimator::new(EstimatorConfig { method: Method::Classical, ..cfg }).unwrap()
    })
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map_or("turn", String::as_str);
    let n: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(50);
    let buf = common::lamp_frame(W, H, 7, 180, 40);
    let frame = Frame::rgba_tight(&buf, W as u32, H as u32).unwrap();
    let pose = Quat::from_rotation_y(0.4);
    match path {
        "off" | "fixed" | "turn" => {
            let e = estimator(path != "off");
            for k in 0..n {
                let q = match path {
                    "turn" => Quat::from_rotation_y((7.5 * (k % 48) as f32).to_radians()),
                    _ => pose,
                };
                black_box(e.estimate(black_box(&frame), Some(q), Some(f64::from(k) / 30.0)).unwrap());
            }
        }
        "scan" | "update" => {
            let mut input = vec![0.0f32; 3 * 64 * 48];
            let mut cells = vec![CellSaturation::default(); 64 * 48];
            frame.write_model_input(64, 48, &mut input);
            frame.scan_saturation(64, 48, &mut cells);
            let prior = estimator(false).estimate_raw(&frame).unwrap();
            let mut p = WorldProbe::new(ProbeConfig::default()).unwrap();
            for k in 0..n {
                if path == "scan" {
                    black_box(frame.scan_saturation(64, 48, black_box(&mut cells)));
                    continue;
                }
                let obs = Observation {
                    image: WorkingImage { width: 64, height: 48, srgb_planar: &input },
                    saturation: &cells,
                    orientation: pose,
                    timestamp_s: Some(f64::from(k) / 30.0),
                    exposure: None,
                    prior,
                    clip_radiance: None,
                    hidden: None,
                };
                black_box(p.update(black_box(&obs)).unwrap());
            }
        }
        "hidden" | "hidden-busy" => {
            let busy = common::busy_frame(W, H, 40);
            let f = if path == "hidden" { frame } else { Frame::rgba_tight(&busy, W as u32, H as u32).unwrap() };
            let mut hidden = envlight::probe::hidden::HiddenLight::new().unwrap();
            hidden.set_uncertainty(false);
            for _ in 0..n {
                black_box(hidden.estimate(black_box(&f), 75.0, 64, 48).len());
            }
        }
        "busy-off" | "busy-turn" => {
            let busy = common::busy_frame(W, H, 40);
            let f = Frame::rgba_tight(&busy, W as u32, H as u32).unwrap();
            let e = estimator(path == "busy-turn");
            for k in 0..n {
                let q = Quat::from_rotation_y((7.5 * (k % 48) as f32).to_radians());
                black_box(e.estimate(black_box(&f), Some(q), Some(f64::from(k) / 30.0)).unwrap());
            }
        }
        "time" => time_interleaved(&frame, n),
        "reflections" => time_reflections(&frame, n),
        other => panic!(
            "unknown path {other}: off, fixed, turn, scan, update, hidden, hidden-busy, busy-off, busy-turn, time or reflections"
        ),
    }
}

/// Median wall time per frame of the three estimate paths, interleaved (module docs).
fn time_interleaved(frame: &Frame<'_>, rounds: u32) {
    use std::time::Instant;
    let (off, on_fixed, on_turn) = (estimator(false), estimator(true), estimator(true));
    let pose = Quat::from_rotation_y(0.4);
    let mut samples = [Vec::new(), Vec::new(), Vec::new()];
    let mut k = 0u32;
    for round in 0..rounds + 2 {
        for (path, e) in [&off, &on_fixed, &on_turn].into_iter().enumerate() {
            let start = Instant::now();
            for _ in 0..10 {
                k += 1;
                let q = if path == 2 {
                    Quat::from_rotation_y((7.5 * (k % 48) as f32).to_radians())
                } else {
                    pose
                };
                black_box(e.estimate(black_box(frame), Some(q), Some(f64::from(k) / 30.0)).unwrap());
            }
            // The first two rounds warm up.
            if round >= 2 {
                samples[path].push(start.elapsed().as_secs_f64() / 10.0 * 1e6);
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let [a, b, c] = samples.each_mut().map(median);
    println!("per frame (µs, medians of {rounds} batches of 10): off {a:.1}, on fixed {b:.1} (+{:.1}), on turning {c:.1} (+{:.1})", b - a, c - a);
}

/// Median wall time per frame of a turning estimate alone and followed by each reflection output,
/// interleaved like [`time_interleaved`].
fn time_reflections(frame: &Frame<'_>, rounds: u32) {
    use envlight::probe::cubemap::{CubemapFormat, CubemapSpec, DEFAULT_FACE_SIZE};
    use std::time::Instant;
    let estimators: Vec<Estimator> = (0..4).map(|_| estimator(true)).collect();
    let dirs: Vec<[f32; 3]> = envlight::sh::fibonacci_sphere(1000).iter().map(|d| d.to_array()).collect();
    let mut out = vec![[0.0f32; 3]; dirs.len()];
    let small = CubemapSpec::new(DEFAULT_FACE_SIZE, 0, CubemapFormat::Rgba16F).unwrap();
    let large = CubemapSpec::new(64, 0, CubemapFormat::Rgba16F).unwrap();
    let mut cube = vec![0u8; large.byte_len()];
    let mut samples = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
    let mut k = 0u32;
    for round in 0..rounds + 2 {
        for (path, e) in estimators.iter().enumerate() {
            let start = Instant::now();
            for _ in 0..10 {
                k += 1;
                let q = Quat::from_rotation_y((7.5 * (k % 48) as f32).to_radians());
                black_box(e.estimate(black_box(frame), Some(q), Some(f64::from(k) / 30.0)).unwrap());
                match path {
                    1 => e.radiance(&dirs, &mut out).unwrap(),
                    2 => e.cubemap(small, &mut cube).unwrap(),
                    3 => e.cubemap(large, &mut cube).unwrap(),
                    _ => {}
                }
            }
            if round >= 2 {
                samples[path].push(start.elapsed().as_secs_f64() / 10.0 * 1e6);
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let [a, b, c, d] = samples.each_mut().map(median);
    println!(
        "per frame (µs, medians of {rounds} batches of 10): estimate {a:.1}; + radiance at 1000 directions {b:.1} (+{:.1}, {:.3}x); + cube map 32² {c:.1} (+{:.1}, {:.3}x); + cube map 64² {d:.1} (+{:.1}, {:.3}x)",
        b - a,
        (b - a) / a,
        c - a,
        (c - a) / a,
        d - a,
        (d - a) / a
    );
}
