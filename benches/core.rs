//! Core benchmarks (criterion): frame preprocessing, SH projection/rotation, SH
//! post-processing, end-to-end estimation with the analytic fixture.
//!
//! Targets (one core): 1920×1080 RGBA8 → model input < 1 ms; all SH post-processing together
//! (dering + rotate + dominant light + Unity conversion) < 20 µs. A plain copy of the
//! 1920×1080 frame is measured in the same run as a baseline so the figures can be read as
//! ratios (absolute times on a shared machine are noisy).
//!
//! Run: `cargo bench --bench core` (ONNX Runtime from scripts/fetch_onnxruntime.sh for the
//! CNN end-to-end figures; they are skipped with a message without it).

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use envlight::classical::ClassicalEstimator;
use envlight::estimator::{Estimator, EstimatorConfig, Method, ModelSource};
use envlight::frame::Frame;
use envlight::sh::{self, ShCoefficients};
use glam::Quat;

fn test_frame(w: usize, h: usize) -> Vec<u8> {
    let mut s = 7u32;
    (0..w * h * 4)
        .map(|i| {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            // Smooth gradient plus noise, like a camera image.
            ((i / 4 % w) * 200 / w) as u8 ^ ((s >> 29) as u8)
        })
        .collect()
}

fn test_sh() -> ShCoefficients {
    // A sky-like environment: bright from above with a strong directional component,
    // so that deringing has work to do.
    let mut sh =
        sh::sh_of_directional(glam::Vec3::new(0.3, 0.9, 0.2).normalize(), glam::Vec3::new(3.0, 2.8, 2.5));
    for c in 0..3 {
        sh.rgb[c][0] += 0.2;
    }
    sh
}

fn preprocessing(c: &mut Criterion) {
    let mut g = c.benchmark_group("preprocess");
    for (w, h) in [(256usize, 192usize), (1920, 1080)] {
        let buf = test_frame(w, h);
        let frame = Frame::rgba_tight(&buf, w as u32, h as u32).unwrap();
        for (mw, mh) in [(128u32, 96u32), (64, 48)] {
            let mut out = vec![0.0f32; 3 * (mw * mh) as usize];
            g.bench_function(format!("rgba {w}x{h} -> model input {mw}x{mh}"), |b| {
                b.iter(|| frame.write_model_input(mw, mh, black_box(&mut out)))
            });
        }
        g.bench_function(format!("rgba {w}x{h} -> linear 64x{}", if w == 1920 { 36 } else { 48 }), |b| {
            let (lw, lh) = envlight::classical::work_size(w as u32, h as u32);
            b.iter(|| black_box(frame.to_linear_rgb(lw, lh)))
        });
    }
    let big = test_frame(1920, 1080);
    let mut dst = vec![0u8; big.len()];
    g.bench_function("baseline: memcpy rgba 1920x1080", |b| b.iter(|| dst.copy_from_slice(black_box(&big))));
    g.finish();
}

fn sh_maths(c: &mut Criterion) {
    let mut g = c.benchmark_group("sh");
    let (pw, ph) = (1024usize, 512usize);
    let pano: Vec<f32> = (0..pw * ph * 3).map(|i| ((i * 7919) % 1000) as f32 / 500.0).collect();
    g.bench_function("project_equirect 1024x512 (f64)", |b| {
        b.iter(|| black_box(sh::project_equirect(black_box(&pano), pw, ph)))
    });
    let s = test_sh();
    let q = Quat::from_euler(glam::EulerRot::YXZ, 0.7, -0.2, 0.1);
    g.bench_function("rotate", |b| b.iter(|| black_box(sh::rotate(black_box(&s), black_box(q)))));
    g.bench_function("dering", |b| b.iter(|| black_box(sh::dering(black_box(&s)))));
    g.bench_function("dominant_light", |b| b.iter(|| black_box(sh::dominant_light(black_box(&s)))));
    g.bench_function("post-processing: dering + rotate + dominant + to_unity", |b| {
        b.iter(|| {
            let (d, _) = sh::dering(black_box(&s));
            let w = sh::rotate(&d, black_box(q));
            let (light, ambient) = sh::dominant_light(&w);
            black_box((light, sh::to_unity(&ambient)))
        })
    });
    g.finish();
}

fn end_to_end(c: &mut Criterion) {
    let mut g = c.benchmark_group("estimate");
    let frames: Vec<(usize, usize, Vec<u8>)> =
        [(256, 192), (1920, 1080)].iter().map(|&(w, h)| (w, h, test_frame(w, h))).collect();
    let classical =
        Estimator::new(EstimatorConfig { method: Method::Classical, ..EstimatorConfig::default() }).unwrap();
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mean_color.onnx");
    let cnn = Estimator::new(EstimatorConfig {
        method: Method::Cnn,
        model: ModelSource::File(fixture),
        fallback_to_classical: false,
        ..EstimatorConfig::default()
    });
    if let Err(e) = &cnn {
        eprintln!("SKIPPING the CNN end-to-end benchmarks: {e}");
    }
    let q = Quat::from_rotation_y(0.4);
    for (w, h, buf) in &frames {
        let frame = Frame::rgba_tight(buf, *w as u32, *h as u32).unwrap();
        g.bench_function(format!("classical {w}x{h} (full pipeline)"), |b| {
            b.iter(|| black_box(classical.estimate(black_box(&frame), Some(q), None).unwrap()))
        });
        if let Ok(cnn) = &cnn {
            g.bench_function(format!("cnn fixture {w}x{h} (full pipeline)"), |b| {
                b.iter(|| black_box(cnn.estimate(black_box(&frame), Some(q), None).unwrap()))
            });
        }
    }
    if envlight::model::embedded_model().is_some() {
        match Estimator::new(EstimatorConfig { fallback_to_classical: false, ..EstimatorConfig::default() }) {
            Ok(shipped) => {
                for (w, h, buf) in &frames {
                    let frame = Frame::rgba_tight(buf, *w as u32, *h as u32).unwrap();
                    g.bench_function(format!("cnn embedded model {w}x{h} (full pipeline)"), |b| {
                        b.iter(|| black_box(shipped.estimate(black_box(&frame), Some(q), None).unwrap()))
                    });
                }
            }
            Err(e) => eprintln!("SKIPPING the embedded-model benchmarks: {e}"),
        }
    }
    let ce = ClassicalEstimator::new(75.0).unwrap();
    let lin = vec![0.5f32; 64 * 48 * 3];
    g.bench_function("classical projection only 64x48", |b| {
        b.iter(|| black_box(ce.estimate_linear(black_box(&lin), 64, 48).unwrap()))
    });
    if let Ok(cnn) = &cnn {
        let m = cnn.model().unwrap();
        let input = vec![0.5f32; 3 * 64 * 48];
        g.bench_function("cnn fixture: ORT run only (64x48 input)", |b| {
            b.iter(|| black_box(m.run(black_box(&input)).unwrap()))
        });
    }
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(30)
}

criterion_group! { name = benches; config = config(); targets = preprocessing, sh_maths, end_to_end }
criterion_main!(benches);
