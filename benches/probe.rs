//! The world probe's cost per frame (criterion): `Estimator::estimate` of a 256×192 frame with an
//! orientation, `world_probe` off (the plain per-frame estimate, the baseline) against on, in the
//! same run, so the extra cost reads as a difference and a ratio on a loaded machine. Target
//! (issue #12): at most 0.1 ms extra per frame; with the hidden-light model (issue #23), at
//! most 0.3 ms.
//!
//! Two camera paths: a fixed pose (every frame overlaps the map completely: the most texels
//! compared and merged) and a turn of 7.5° per frame (new texels every frame). Also the probe's
//! update alone, the source-resolution saturation scan and the hidden-light model alone.
//!
//! Run: `cargo bench --bench probe` (the embedded model through ONNX Runtime; without ONNX
//! Runtime the classical estimator is the backend, said so on stderr).

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use envlight::estimator::{Estimator, EstimatorConfig, Method};
use envlight::frame::{CellSaturation, Frame};
use envlight::probe::{Observation, ProbeConfig, WorkingImage, WorldProbe};
use glam::Quat;

const W: usize = 256;
const H: usize = 192;

fn estimator(world_probe: bool) -> Estimator {
    let cfg = EstimatorConfig { world_probe, fallback_to_classical: false, ..EstimatorConfig::default() };
    match Estimator::new(cfg.clone()) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("the embedded model is unavailable ({e}); benchmarking with the classical estimator");
            Estimator::new(EstimatorConfig { method: Method::Classical, ..cfg }).unwrap()
        }
    }
}

fn probe(c: &mut Criterion) {
    let mut g = c.benchmark_group("probe");
    let buf = common::lamp_frame(W, H, 7, 180, 40);
    let frame = Frame::rgba_tight(&buf, W as u32, H as u32).unwrap();
    let (off, on) = (estimator(false), estimator(true));
    let pose = Quat::from_rotation_y(0.4);
    let mut t = 0.0f64;
    g.bench_function("estimate 256x192 + orientation, world_probe off (baseline)", |b| {
        b.iter(|| black_box(off.estimate(black_box(&frame), Some(pose), None).unwrap()))
    });
    g.bench_function("estimate 256x192 + orientation, world_probe on, fixed pose", |b| {
        b.iter(|| {
            t += 1.0 / 30.0;
            black_box(on.estimate(black_box(&frame), Some(pose), Some(t)).unwrap())
        })
    });
    let mut k = 0u32;
    g.bench_function("estimate 256x192 + orientation, world_probe on, turning 7.5 deg/frame", |b| {
        b.iter(|| {
            k += 1;
            t += 1.0 / 30.0;
            let q = Quat::from_rotation_y((7.5 * (k % 48) as f32).to_radians());
            black_box(on.estimate(black_box(&frame), Some(q), Some(t)).unwrap())
        })
    });
    // The probe alone, on a prepared working image.
    let mut input = vec![0.0f32; 3 * 64 * 48];
    let mut cells = vec![CellSaturation::default(); 64 * 48];
    frame.write_model_input(64, 48, &mut input);
    frame.scan_saturation(64, 48, &mut cells);
    g.bench_function("saturation scan 256x192 -> 64x48 cells", |b| {
        b.iter(|| black_box(frame.scan_saturation(64, 48, black_box(&mut cells))))
    });
    // The hidden-light model as the library runs it (radiance heads only: the default match
    // reads nothing else).
    let mut hidden = envlight::probe::hidden::HiddenLight::new().unwrap();
    hidden.set_uncertainty(false);
    g.bench_function("hidden-light model (blob scan, features, trees) 256x192 -> 64x48 cells", |b| {
        b.iter(|| black_box(hidden.estimate(black_box(&frame), 75.0, 64, 48).len()))
    });
    // A busier frame: 40 clipped discs of radius 1-12 px (a validation frame has 35 blobs on
    // average, most of them specks), the worst the turns meet being a frame mostly clipped.
    let busy = busy_frame(W, H, 40);
    let busy_frame = Frame::rgba_tight(&busy, W as u32, H as u32).unwrap();
    g.bench_function("hidden-light model, 40 blobs", |b| {
        b.iter(|| black_box(hidden.estimate(black_box(&busy_frame), 75.0, 64, 48).len()))
    });
    g.bench_function("estimate 256x192 + orientation, world_probe on, 40 blobs, turning", |b| {
        b.iter(|| {
            k += 1;
            t += 1.0 / 30.0;
            let q = Quat::from_rotation_y((7.5 * (k % 48) as f32).to_radians());
            black_box(on.estimate(black_box(&busy_frame), Some(q), Some(t)).unwrap())
        })
    });
    g.bench_function("estimate 256x192 + orientation, world_probe off, 40 blobs (baseline)", |b| {
        b.iter(|| black_box(off.estimate(black_box(&busy_frame), Some(pose), None).unwrap()))
    });
    let mut p = WorldProbe::new(ProbeConfig::default()).unwrap();
    let prior = off.estimate_raw(&frame).unwrap();
    g.bench_function("probe update only (64x48 working image, fixed pose)", |b| {
        b.iter(|| {
            t += 1.0 / 30.0;
            let obs = Observation {
                image: WorkingImage { width: 64, height: 48, srgb_planar: &input },
                saturation: &cells,
                orientation: pose,
                timestamp_s: Some(t),
                exposure: None,
                prior: Some(prior),
                clip_radiance: None,
                hidden: None,
            };
            black_box(p.update(black_box(&obs)).unwrap())
        })
    });
    g.finish();
}

/// `lamp_frame`'s gradient with `n` saturated discs of radius 1–12 px at fixed pseudo-random
/// places.
fn busy_frame(w: usize, h: usize, n: u32) -> Vec<u8> {
    let mut buf = common::lamp_frame(w, h, 3, -100, -100);
    let mut s = 12345u32;
    let mut next = |m: u32| {
        s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (s >> 8) % m
    };
    for _ in 0..n {
        let (cx, cy, r) = (next(w as u32) as i32, next(h as u32) as i32, 1 + next(12) as i32);
        for y in (cy - r).max(0)..(cy + r + 1).min(h as i32) {
            for x in (cx - r).max(0)..(cx + r + 1).min(w as i32) {
                if (x - cx).pow(2) + (y - cy).pow(2) <= r * r {
                    let o = (y as usize * w + x as usize) * 4;
                    buf[o..o + 3].copy_from_slice(&[255, 250, 240]);
                }
            }
        }
    }
    buf
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .sample_size(40)
}

criterion_group! { name = benches; config = config(); targets = probe }
criterion_main!(benches);
