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
//! Reflections (issue #26, target: each at most 0.2 ms): the radiance query at 1,000 directions
//! and the engine cube map at the default size (32² a face, 6 levels, half floats) and at 64²,
//! each alone on a fresh field and after a new frame (the field rebuilt), against the plain
//! turning estimate in the same run.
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
use envlight::probe::cubemap::{CubemapFormat, CubemapSpec, DEFAULT_FACE_SIZE};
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
    let busy = common::busy_frame(W, H, 40);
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

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .sample_size(40)
}

fn reflections(c: &mut Criterion) {
    let mut g = c.benchmark_group("reflections");
    let buf = common::lamp_frame(W, H, 7, 180, 40);
    let frame = Frame::rgba_tight(&buf, W as u32, H as u32).unwrap();
    let on = estimator(true);
    let (mut t, mut k) = (0.0f64, 0u32);
    let mut turn = || {
        k += 1;
        t += 1.0 / 30.0;
        (Quat::from_rotation_y((7.5 * (k % 48) as f32).to_radians()), t)
    };
    for _ in 0..48 {
        let (q, t) = turn();
        on.estimate(&frame, Some(q), Some(t)).unwrap();
    }
    let dirs: Vec<[f32; 3]> = envlight::sh::fibonacci_sphere(1000).iter().map(|d| d.to_array()).collect();
    let mut out = vec![[0.0f32; 3]; dirs.len()];
    let default = CubemapSpec::new(DEFAULT_FACE_SIZE, 0, CubemapFormat::Rgba16F).unwrap();
    let large = CubemapSpec::new(64, 0, CubemapFormat::Rgba16F).unwrap();
    let mut cube = vec![0u8; large.byte_len()];
    g.bench_function("estimate 256x192 turning (baseline)", |b| {
        b.iter(|| {
            let (q, t) = turn();
            black_box(on.estimate(black_box(&frame), Some(q), Some(t)).unwrap())
        })
    });
    g.bench_function("estimate + radiance at 1000 directions", |b| {
        b.iter(|| {
            let (q, t) = turn();
            black_box(on.estimate(black_box(&frame), Some(q), Some(t)).unwrap());
            on.radiance(black_box(&dirs), &mut out).unwrap()
        })
    });
    g.bench_function("radiance at 1000 directions (field fresh)", |b| {
        b.iter(|| on.radiance(black_box(&dirs), &mut out).unwrap())
    });
    g.bench_function("estimate + cube map 32x32, 6 levels, half (default)", |b| {
        b.iter(|| {
            let (q, t) = turn();
            black_box(on.estimate(black_box(&frame), Some(q), Some(t)).unwrap());
            on.cubemap(default, &mut cube).unwrap()
        })
    });
    g.bench_function("cube map 32x32, 6 levels, half (field fresh)", |b| {
        b.iter(|| on.cubemap(default, black_box(&mut cube)).unwrap())
    });
    g.bench_function("cube map 64x64, 7 levels, half (field fresh)", |b| {
        b.iter(|| on.cubemap(large, black_box(&mut cube)).unwrap())
    });
    // Without the CNN (whose run dominates the noise of the differences above): the probe's update
    // alone, then with the field rebuilt and read after it.
    let mut input = vec![0.0f32; 3 * 64 * 48];
    let mut cells = vec![CellSaturation::default(); 64 * 48];
    frame.write_model_input(64, 48, &mut input);
    frame.scan_saturation(64, 48, &mut cells);
    let prior = on.estimate_raw(&frame).unwrap();
    let mut p = WorldProbe::new(ProbeConfig::default()).unwrap();
    let mut writer = envlight::probe::cubemap::CubemapWriter::default();
    let mut update = |p: &mut WorldProbe| {
        let (q, t) = turn();
        let obs = Observation {
            image: WorkingImage { width: 64, height: 48, srgb_planar: &input },
            saturation: &cells,
            orientation: q,
            timestamp_s: Some(t),
            exposure: None,
            prior: Some(prior),
            clip_radiance: None,
            hidden: None,
        };
        black_box(p.update(&obs).unwrap());
    };
    let dirs: Vec<glam::Vec3> = dirs.iter().map(|d| glam::Vec3::from_array(*d)).collect();
    g.bench_function("probe update only (turning)", |b| b.iter(|| update(&mut p)));
    g.bench_function("probe update + field + radiance at 1000 directions", |b| {
        b.iter(|| {
            update(&mut p);
            let field = p.radiance_field().unwrap();
            for (o, d) in out.iter_mut().zip(&dirs) {
                *o = field.sample(*d, envlight::probe::radiance::Interpolation::Bilinear);
            }
        })
    });
    g.bench_function("probe update + field + cube map 32x32 (default)", |b| {
        b.iter(|| {
            update(&mut p);
            writer.write(p.radiance_field().unwrap(), default, &mut cube);
        })
    });
    g.finish();
}

criterion_group! { name = benches; config = config(); targets = probe, reflections }
criterion_main!(benches);
