//! Hard frames and hard clocks through the whole estimator (issue 6): black, white, saturated
//! primaries, 1-pixel checkerboards, noise, the smallest and largest sizes, stride padding and a
//! bottom-up origin must all give finite SH whose irradiance is non-negative everywhere (the
//! estimator derings). The CNN runs the model embedded in this build, or the analytic fixture
//! when the build embeds none; the classical estimator runs always. The temporal filter must
//! stay finite and bounded under alternating frames, NaN and backwards timestamps and a 10-hour
//! gap, and converge after a step within the configured half-life.
//!
//! Needs ONNX Runtime (scripts/fetch_onnxruntime.sh); `REPORT` lines feed docs/robustness.md.
use envlight::estimator::{Estimator, EstimatorConfig, Method, ModelSource};
use envlight::frame::{Encoding, Frame, Origin, PixelFormat};
use envlight::sh::{self, ShCoefficients};
use std::path::PathBuf;

fn estimators() -> Vec<(&'static str, Estimator)> {
    let model = if envlight::model::embedded_model().is_some() {
        ModelSource::Embedded
    } else {
        ModelSource::File(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mean_color.onnx"))
    };
    let cnn = Estimator::new(EstimatorConfig {
        method: Method::Cnn,
        model,
        fallback_to_classical: false,
        ..EstimatorConfig::default()
    })
    .expect("CNN estimator (is ONNX Runtime fetched? run scripts/fetch_onnxruntime.sh)");
    let classical =
        Estimator::new(EstimatorConfig { method: Method::Classical, ..EstimatorConfig::default() }).unwrap();
    vec![("cnn", cnn), ("classical", classical)]
}

fn rgba(w: usize, h: usize, f: impl Fn(usize, usize) -> [u8; 3]) -> Vec<u8> {
    let mut v = Vec::with_capacity(w * h * 4);
    for y in 0..h {
        for x in 0..w {
            let p = f(x, y);
            v.extend_from_slice(&[p[0], p[1], p[2], 255]);
        }
    }
    v
}

fn check(name: &str, est_name: &str, sh: &ShCoefficients) {
    assert!(sh.is_finite(), "{est_name}/{name}: non-finite SH");
    let min = sh::min_irradiance(sh);
    let worst = sh::fibonacci_sphere(2048)
        .iter()
        .map(|n| sh::irradiance(sh, *n).min_element())
        .fold(f32::MAX, f32::min);
    assert!(
        min.iter().all(|m| *m >= 0.0) && worst >= 0.0,
        "{est_name}/{name}: negative irradiance {min:?} {worst}"
    );
}

#[test]
fn hard_frames_give_finite_non_negative_lighting() {
    let mut noise_state = 0x2545_F491_4F6C_DD1Du64;
    let mut noise = move || {
        noise_state ^= noise_state << 13;
        noise_state ^= noise_state >> 7;
        noise_state ^= noise_state << 17;
        noise_state
    };
    let (w, h) = (256usize, 192usize);
    let mut cases: Vec<(String, usize, usize, Vec<u8>)> = vec![
        ("black".into(), w, h, rgba(w, h, |_, _| [0, 0, 0])),
        ("white".into(), w, h, rgba(w, h, |_, _| [255, 255, 255])),
        ("red".into(), w, h, rgba(w, h, |_, _| [255, 0, 0])),
        ("green".into(), w, h, rgba(w, h, |_, _| [0, 255, 0])),
        ("blue".into(), w, h, rgba(w, h, |_, _| [0, 0, 255])),
        ("checker1px".into(), w, h, rgba(w, h, |x, y| if (x + y) % 2 == 0 { [255; 3] } else { [0; 3] })),
        ("tiny16".into(), 16, 16, rgba(16, 16, |x, _| [(x * 16) as u8, 100, 200])),
    ];
    let noisy: Vec<u8> = (0..w * h)
        .flat_map(|_| {
            let r = noise();
            [r as u8, (r >> 8) as u8, (r >> 16) as u8, 255]
        })
        .collect();
    cases.push(("noise".into(), w, h, noisy));
    cases.push((
        "huge8192".into(),
        8192,
        8192,
        rgba(8192, 8192, |x, y| [(x >> 5) as u8, (y >> 5) as u8, 128]),
    ));

    for (est_name, est) in estimators() {
        let mut count = 0;
        for (name, cw, ch, data) in &cases {
            let frame = Frame::rgba_tight(data, *cw as u32, *ch as u32).unwrap();
            let e = est.estimate(&frame, None, None).unwrap_or_else(|e| panic!("{est_name}/{name}: {e}"));
            check(name, est_name, &e.sh_camera);
            count += 1;
        }
        // Stride padding of 1..=63 bytes and a bottom-up origin give the same lighting as the
        // tight, top-down layout of the same picture.
        let base = &cases[7].3; // noise: every pixel differs, so any layout mistake shows
        let want = est
            .estimate(&Frame::rgba_tight(base, w as u32, h as u32).unwrap(), None, None)
            .unwrap()
            .sh_camera;
        for pad in 1..=63usize {
            let stride = w * 4 + pad;
            let mut buf = vec![0xAAu8; stride * h];
            for y in 0..h {
                buf[y * stride..y * stride + w * 4].copy_from_slice(&base[y * w * 4..(y + 1) * w * 4]);
            }
            let f = Frame::new(
                &buf,
                w as u32,
                h as u32,
                stride,
                PixelFormat::Rgba8,
                Origin::TopLeft,
                Encoding::Srgb,
            )
            .unwrap();
            let got = est.estimate(&f, None, None).unwrap().sh_camera;
            assert_eq!(got, want, "{est_name}: stride padding {pad}");
            count += 1;
        }
        let mut flipped = vec![0u8; w * h * 4];
        for y in 0..h {
            flipped[(h - 1 - y) * w * 4..(h - y) * w * 4].copy_from_slice(&base[y * w * 4..(y + 1) * w * 4]);
        }
        let f = Frame::new(
            &flipped,
            w as u32,
            h as u32,
            w * 4,
            PixelFormat::Rgba8,
            Origin::BottomLeft,
            Encoding::Srgb,
        )
        .unwrap();
        assert_eq!(est.estimate(&f, None, None).unwrap().sh_camera, want, "{est_name}: bottom-left origin");
        count += 1;
        println!("REPORT hard_frames estimator={est_name} cases={count} all_finite=true all_irradiance_non_negative=true");
    }
}

#[test]
fn temporal_filter_survives_hard_clocks() {
    let half_life = 0.5f32;
    let est = Estimator::new(EstimatorConfig {
        method: Method::Classical,
        smoothing_half_life_s: half_life,
        ..EstimatorConfig::default()
    })
    .unwrap();
    let (w, h) = (64usize, 48usize);
    let black = rgba(w, h, |_, _| [0, 0, 0]);
    let white = rgba(w, h, |_, _| [255, 255, 255]);
    let fb = Frame::rgba_tight(&black, w as u32, h as u32).unwrap();
    let fw = Frame::rgba_tight(&white, w as u32, h as u32).unwrap();
    let white_dc = est.estimate(&fw, None, None).unwrap().sh_camera.rgb[0][0];
    let bounded = |s: &ShCoefficients| {
        s.is_finite() && s.rgb.iter().flatten().all(|v| v.abs() <= white_dc * 1.0001 + 1e-6)
    };

    // Alternating black and white at 60 Hz: finite, within [black, white].
    let mut t = 0.0f64;
    for i in 0..600 {
        let f = if i % 2 == 0 { &fb } else { &fw };
        let s = est.estimate(f, None, Some(t)).unwrap().sh_camera;
        assert!(bounded(&s), "alternating frame {i}: {s:?}");
        t += 1.0 / 60.0;
    }
    // NaN timestamps, time going backwards, a 10-hour gap.
    for ts in [f64::NAN, t - 5.0, t - 100.0, t + 36_000.0, f64::NAN, t + 36_000.5] {
        let s = est.estimate(&fw, None, Some(ts)).unwrap().sh_camera;
        assert!(bounded(&s), "timestamp {ts}: {s:?}");
    }
    // Infinite timestamps are rejected by the C ABI; through Rust they are a no-smoothing step.
    let s = est.estimate(&fb, None, Some(f64::INFINITY)).unwrap().sh_camera;
    assert!(bounded(&s));

    // Step response: settle on black, then switch to white at 60 Hz; after one half-life the
    // filter has absorbed at least half of the step, and after 5 half-lives more than 95%.
    est.reset();
    let mut t = 1000.0;
    for _ in 0..10 {
        est.estimate(&fb, None, Some(t)).unwrap();
        t += 1.0 / 60.0;
    }
    let start = t;
    let mut at_half = None;
    let h5 = loop {
        let s = est.estimate(&fw, None, Some(t)).unwrap().sh_camera.rgb[0][0] / white_dc;
        let elapsed = t - start;
        if at_half.is_none() && elapsed >= half_life as f64 - 1e-9 {
            at_half = Some(s);
        }
        if elapsed >= 5.0 * half_life as f64 - 1e-9 {
            break s;
        }
        t += 1.0 / 60.0;
    };
    let h1 = at_half.unwrap();
    println!("REPORT temporal half_life_s={half_life} fraction_after_1_half_life={h1:.4} after_5={h5:.4} alternating_frames=600 bad_timestamps=7");
    assert!((0.5..0.6).contains(&h1), "after one half-life: {h1}");
    assert!(h5 > 0.95, "after five half-lives: {h5}");
}
