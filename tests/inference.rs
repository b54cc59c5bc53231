//! The whole inference path with the analytic fixture `tests/fixtures/mean_color.onnx`
//! (sh[c*9+0] = mean of model-input channel c, all else 0): frame layouts, strides, flips,
//! resize, normalisation, ONNX Runtime and decoding, asserted against numbers computed
//! independently from the bytes.
//!
//! Needs ONNX Runtime (scripts/fetch_onnxruntime.sh); fails with instructions without it,
//! unless ENVLIGHT_SKIP_ORT=1.

mod common;

use envlight::colour::linear_to_srgb;
use envlight::estimator::{Estimator, EstimatorConfig, Method, ModelSource};
use envlight::frame::{Encoding, Frame, Origin, PixelFormat};
use envlight::model::{Model, ModelOptions, OutputEncoding};
use envlight::{ShCoefficients, Status};

const FORMATS: [PixelFormat; 3] = [PixelFormat::Rgba8, PixelFormat::Bgra8, PixelFormat::Rgb8];
const ORIGINS: [Origin; 2] = [Origin::TopLeft, Origin::BottomLeft];

fn cnn() -> Estimator {
    let e = Estimator::new(EstimatorConfig {
        method: Method::Cnn,
        model: ModelSource::File(common::fixture()),
        dering: false,
        fallback_to_classical: false,
        ..EstimatorConfig::default()
    })
    .expect("fixture loads");
    assert!(!e.uses_fallback());
    assert_eq!(e.model().unwrap().input_size(), (64, 48));
    e
}

/// Lays out a top-row-first RGB image `rgb` (w×h) in any format / padding / origin.
fn layout(
    rgb: &[[u8; 3]],
    w: usize,
    h: usize,
    format: PixelFormat,
    pad: usize,
    origin: Origin,
) -> (Vec<u8>, usize) {
    let bpp = format.bytes_per_pixel();
    let stride = w * bpp + pad;
    let mut buf = vec![0x5Au8; stride * h];
    for y in 0..h {
        let by = if origin == Origin::BottomLeft { h - 1 - y } else { y };
        for x in 0..w {
            let [r, g, b] = rgb[y * w + x];
            let px: &[u8] = match format {
                PixelFormat::Rgba8 => &[r, g, b, 17],
                PixelFormat::Bgra8 => &[b, g, r, 99],
                PixelFormat::Rgb8 => &[r, g, b],
            };
            buf[by * stride + x * bpp..][..bpp].copy_from_slice(px);
        }
    }
    (buf, stride)
}

/// Runs every layout of `rgb` through `est` and returns the (identical) SH.
fn sh_in_every_layout(
    est: &Estimator,
    rgb: &[[u8; 3]],
    w: usize,
    h: usize,
    encoding: Encoding,
) -> ShCoefficients {
    let mut first: Option<ShCoefficients> = None;
    for format in FORMATS {
        for pad in [0usize, 3, 64] {
            for origin in ORIGINS {
                let (buf, stride) = layout(rgb, w, h, format, pad, origin);
                let frame = Frame::new(&buf, w as u32, h as u32, stride, format, origin, encoding).unwrap();
                let e = est.estimate(&frame, None, None).unwrap();
                assert!(!e.used_fallback);
                match first {
                    None => first = Some(e.sh_camera),
                    Some(f) => assert_eq!(e.sh_camera, f, "{format:?} pad {pad} {origin:?} differs"),
                }
            }
        }
    }
    first.unwrap()
}

fn assert_dc_only(sh: &ShCoefficients, want: [f64; 3], tol: f64) {
    for (c, (ch, want)) in sh.rgb.iter().zip(want).enumerate() {
        assert!((ch[0] as f64 - want).abs() <= tol, "channel {c}: {} vs {want}", ch[0]);
        for (i, x) in ch.iter().enumerate().skip(1) {
            assert_eq!(*x, 0.0, "channel {c} coefficient {i}");
        }
    }
}

#[test]
fn solid_colour_is_exact_at_any_size_and_layout() {
    if !common::ort_available() {
        return;
    }
    let est = cnn();
    let colour = [200u8, 100, 3];
    let want = colour.map(|v| v as f64 / 255.0);
    // Same size as the model input, downscales (integer and not), an upscale-ish small frame.
    for (w, h) in [(64, 48), (1920, 1080), (256, 192), (97, 33), (16, 16)] {
        let rgb = vec![colour; w * h];
        if w * h > 100_000 {
            // The big frame once, tight RGBA (the 18 layouts are covered by the others).
            let buf: Vec<u8> = rgb.iter().flat_map(|p| [p[0], p[1], p[2], 255]).collect();
            let sh = est
                .estimate(&Frame::rgba_tight(&buf, w as u32, h as u32).unwrap(), None, None)
                .unwrap()
                .sh_camera;
            assert_dc_only(&sh, want, 1e-6);
        } else {
            assert_dc_only(&sh_in_every_layout(&est, &rgb, w, h, Encoding::Srgb), want, 1e-6);
        }
    }
}

#[test]
fn pixel_exact_mean_without_resize() {
    if !common::ort_available() {
        return;
    }
    let est = cnn();
    // A 64x48 pseudo-random image: the model input is the bytes / 255 exactly, so the output is
    // the byte mean / 255 (computed here in f64, independently of envlight).
    let (w, h) = (64, 48);
    let mut s = 1u32;
    let rgb: Vec<[u8; 3]> = (0..w * h)
        .map(|_| {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            [(s >> 24) as u8, (s >> 16) as u8, (s >> 8) as u8]
        })
        .collect();
    let want: [f64; 3] =
        std::array::from_fn(|c| rgb.iter().map(|p| p[c] as f64).sum::<f64>() / (w * h) as f64 / 255.0);
    assert_dc_only(&sh_in_every_layout(&est, &rgb, w, h, Encoding::Srgb), want, 1e-6);
}

#[test]
fn half_black_half_white_and_quadrants_through_resize() {
    if !common::ort_available() {
        return;
    }
    let est = cnn();
    // Left half black, right half white, 2x the model size: box downscale keeps the halves.
    let (w, h) = (128, 96);
    let rgb: Vec<[u8; 3]> = (0..w * h).map(|i| if i % w < w / 2 { [0; 3] } else { [255; 3] }).collect();
    assert_dc_only(&sh_in_every_layout(&est, &rgb, w, h, Encoding::Srgb), [0.5; 3], 1e-6);
    // Four coloured quadrants at 20x the model size (1280x960 -> 64x48): every output pixel lies
    // inside one quadrant, so the mean is the quadrant average exactly.
    let (w, h) = (1280usize, 960usize);
    let q = [[255u8, 0, 0], [0, 255, 0], [0, 0, 255], [51, 102, 204]];
    let rgb: Vec<[u8; 3]> =
        (0..w * h).map(|i| q[(i % w >= w / 2) as usize + 2 * ((i / w) >= h / 2) as usize]).collect();
    let want: [f64; 3] = std::array::from_fn(|c| q.iter().map(|p| p[c] as f64).sum::<f64>() / 4.0 / 255.0);
    for format in FORMATS {
        for origin in ORIGINS {
            let (buf, stride) = layout(&rgb, w, h, format, 4, origin);
            let frame = Frame::new(&buf, w as u32, h as u32, stride, format, origin, Encoding::Srgb).unwrap();
            assert_dc_only(&est.estimate(&frame, None, None).unwrap().sh_camera, want, 1e-6);
        }
    }
}

#[test]
fn linear_frames_are_srgb_encoded_for_the_model() {
    if !common::ort_available() {
        return;
    }
    let est = cnn();
    let colour = [128u8, 255, 0];
    let rgb = vec![colour; 64 * 48];
    let want = colour.map(|v| linear_to_srgb(v as f32 / 255.0) as f64);
    assert_dc_only(&sh_in_every_layout(&est, &rgb, 64, 48, Encoding::Linear), want, 1e-6);
    assert!((want[0] - 0.736_65).abs() < 1e-4);
}

#[test]
fn model_sources_batches_and_log_scale_decoding() {
    if !common::ort_available() {
        return;
    }
    let bytes = std::fs::read(common::fixture()).unwrap();
    let opts = ModelOptions::default();
    let from_bytes = Model::load(&ModelSource::Bytes(bytes.clone()), &opts).unwrap();
    assert_eq!(from_bytes.encoding(), OutputEncoding::Linear);
    assert_eq!(from_bytes.sh_order(), 2);
    assert!(from_bytes.dynamic_batch());
    // A batch of three constant inputs 0.25, 0.5, 1.0.
    let per = 3 * 64 * 48;
    let input: Vec<f32> = [0.25f32, 0.5, 1.0].iter().flat_map(|&v| std::iter::repeat_n(v, per)).collect();
    let out = from_bytes.run_batch(&input, 3).unwrap();
    for (k, v) in [0.25f32, 0.5, 1.0].into_iter().enumerate() {
        assert_dc_only(&out[k], [v as f64; 3], 1e-6);
    }
    assert_eq!(from_bytes.run(&input[..per - 1]).unwrap_err().status, Status::InvalidArgument);
    // log_scale: y0 = ln 2, y[1+c*9] = mean/2 -> decoded DC = mean.
    let log_path = common::fixture().with_file_name("mean_color_log_scale.onnx");
    let log = Model::load(&ModelSource::File(log_path.clone()), &opts).unwrap();
    assert_eq!(log.encoding(), OutputEncoding::LogScale);
    assert_dc_only(&log.run(&input[per..2 * per]).unwrap(), [0.5; 3], 1e-6);
    // Patch ln 2 into 100: exp overflows to infinity -> an Inference error, not a value.
    let mut log_bytes = std::fs::read(&log_path).unwrap();
    let ln2 = std::f32::consts::LN_2.to_le_bytes();
    let at = log_bytes.windows(4).position(|w| w == ln2).expect("ln 2 constant in the fixture");
    log_bytes[at..at + 4].copy_from_slice(&100.0f32.to_le_bytes());
    let overflow = Model::load(&ModelSource::Bytes(log_bytes), &opts).unwrap();
    assert_eq!(overflow.run(&input[..per]).unwrap_err().status, Status::Inference);
}

fn patched(from: &[u8], to: &[u8]) -> Vec<u8> {
    patched_file(&common::fixture(), from, to)
}

fn patched_file(path: &std::path::Path, from: &[u8], to: &[u8]) -> Vec<u8> {
    let mut b = std::fs::read(path).unwrap();
    let mut n = 0;
    let mut i = 0;
    while i + from.len() <= b.len() {
        if &b[i..i + from.len()] == from {
            b[i..i + from.len()].copy_from_slice(to);
            n += 1;
            i += from.len();
        } else {
            i += 1;
        }
    }
    assert!(n > 0, "pattern not in fixture");
    b
}

#[test]
fn optional_clip_output_is_detected_by_name() {
    if !common::ort_available() {
        return;
    }
    let opts = ModelOptions::default();
    let path = common::fixture().with_file_name("mean_color_clip.onnx");
    let m = Model::load(&ModelSource::File(path.clone()), &opts).unwrap();
    assert!(m.has_clip());
    // 64x48 RGB frame at the model's size: grey 100 with one pixel (200, 255, 30).
    let mut px = vec![100u8; 64 * 48 * 3];
    px[..3].copy_from_slice(&[200, 255, 30]);
    let frame = Frame::rgb_tight(&px, 64, 48).unwrap();
    assert_eq!(frame.clipped_fraction(), 1.0 / (64.0 * 48.0));
    let (sh, clip) = m.estimate_with_clip(&frame).unwrap();
    let clip = clip.expect("clip output");
    for (got, want) in clip.iter().zip([200.0 / 255.0, 1.0, 100.0 / 255.0]) {
        assert!((got - want).abs() < 1e-7, "{clip:?}"); // the fixture's clip = max per channel
    }
    // The SH output is unchanged by the extra output, and the old entry points still work.
    assert_eq!(sh, m.estimate(&frame).unwrap());
    let mean_r = (100.0 * (64.0 * 48.0 - 1.0) + 200.0) / (64.0 * 48.0) / 255.0;
    assert!((sh.rgb[0][0] as f64 - mean_r).abs() < 1e-6);
    // A single-output model has no clip.
    let plain = Model::load(&ModelSource::File(common::fixture()), &opts).unwrap();
    assert!(!plain.has_clip());
    assert_eq!(plain.estimate_with_clip(&frame).unwrap().1, None);
    // Any other extra output is rejected.
    let e = Model::load(&ModelSource::Bytes(patched_file(&path, b"clip", b"clop")), &opts).unwrap_err();
    assert_eq!(e.status, Status::ModelInvalid);
    assert!(e.message.contains("clop"), "{e}");
}

#[test]
fn the_optional_linear_input_gets_the_decoded_frame() {
    if !common::ort_available() {
        return;
    }
    let opts = ModelOptions::default();
    let path = common::fixture().with_file_name("mean_linear.onnx");
    let m = Model::load(&ModelSource::File(path.clone()), &opts).unwrap();
    // 64x48 RGB at the model's size: every 8-bit code in turn, so the mean covers the table.
    let px: Vec<u8> = (0..64 * 48 * 3).map(|i| ((i * 7 + i / 3) % 256) as u8).collect();
    let frame = Frame::rgb_tight(&px, 64, 48).unwrap();
    let sh = m.estimate(&frame).unwrap();
    let table = envlight::colour::srgb8_to_linear_table();
    for c in 0..3 {
        let codes = px.iter().skip(c).step_by(3);
        let n = (64 * 48) as f64;
        let lin = codes.clone().map(|&v| table[v as usize] as f64).sum::<f64>() / n;
        let srgb = codes.map(|&v| v as f64 / 255.0).sum::<f64>() / n;
        assert!((sh.rgb[c][0] as f64 - lin).abs() < 1e-6, "channel {c}: {} vs {lin}", sh.rgb[c][0]);
        assert!((sh.rgb[c][1] as f64 - srgb).abs() < 1e-6, "channel {c}: {} vs {srgb}", sh.rgb[c][1]);
    }
    // A linear-encoded frame: `frame` holds its sRGB encoding, `linear` the decode of that.
    let lin_px = vec![128u8; 64 * 48 * 3];
    let frame =
        Frame::new(&lin_px, 64, 48, 64 * 3, PixelFormat::Rgb8, Origin::TopLeft, Encoding::Linear).unwrap();
    let sh = m.estimate(&frame).unwrap();
    let encoded = linear_to_srgb(128.0 / 255.0);
    let decoded = envlight::colour::srgb_to_linear(encoded);
    let (l, e) = (sh.rgb[1][0] - decoded, sh.rgb[1][1] - encoded);
    // (ONNX Runtime's float mean of 3,072 equal values is within a few ulps of 1536 / 3072.)
    assert!(l.abs() < 1e-5 && e.abs() < 1e-5, "{:?} {l} {e}", sh.rgb[1]);
    // The probe path hands the model its decode too (through an estimator with an orientation).
    let est = Estimator::new(EstimatorConfig {
        method: Method::Cnn,
        model: ModelSource::File(path.clone()),
        ..EstimatorConfig::default()
    })
    .unwrap();
    let frame = Frame::rgb_tight(&px, 64, 48).unwrap();
    let turned = est.estimate(&frame, Some(glam::Quat::IDENTITY), None).unwrap();
    assert!(turned.cnn_ran && turned.frames_fused == 1);
    // A decoded input of the wrong length is refused.
    let input = frame.to_model_input(64, 48);
    let e = m.run_with_clip_decoded(&input, Some(&input[1..])).unwrap_err();
    assert_eq!(e.status, Status::InvalidArgument);
    // Values that are no 8-bit code / 255 are decoded by the formula.
    let mut input = vec![0.3f32; 3 * 64 * 48];
    input[0] = 0.5;
    let sh = m.run(&input).unwrap();
    let want = (envlight::colour::srgb_to_linear(0.5) as f64
        + 3071.0 * envlight::colour::srgb_to_linear(0.3) as f64)
        / 3072.0;
    assert!((sh.rgb[0][0] as f64 - want).abs() < 1e-6, "{} vs {want}", sh.rgb[0][0]);
    // Any other second input is rejected, by name.
    let e = Model::load(&ModelSource::Bytes(patched_file(&path, b"linear", b"lineal")), &opts).unwrap_err();
    assert_eq!(e.status, Status::ModelInvalid);
    assert!(e.message.contains("lineal"), "{e}");
}

#[test]
fn invalid_models_are_rejected_with_model_invalid() {
    if !common::ort_available() {
        return;
    }
    let opts = ModelOptions::default();
    let load = |b: Vec<u8>| Model::load(&ModelSource::Bytes(b), &opts).map(|_| ()).unwrap_err();
    let e = load(b"not an onnx model".to_vec());
    assert_eq!(e.status, Status::ModelInvalid, "{e}");
    assert_eq!(load(Vec::new()).status, Status::ModelInvalid);
    // Input renamed (graph still valid): wrong I/O name.
    let e = load(patched(b"frame", b"image"));
    assert_eq!(e.status, Status::ModelInvalid);
    assert!(e.message.contains("frame"), "{e}");
    // Unknown output encoding in the metadata.
    let e = load(patched(b"linear", b"linxar"));
    assert_eq!(e.status, Status::ModelInvalid);
    assert!(e.message.contains("envlight.encoding"), "{e}");
    // Missing model file: Io.
    let e = Model::load(&ModelSource::File("/nonexistent/model.onnx".into()), &opts).unwrap_err();
    assert_eq!(e.status, Status::Io);
    // ... with fallback enabled the estimator uses the classical method and says so.
    let est = Estimator::new(EstimatorConfig {
        method: Method::Cnn,
        model: ModelSource::File("/nonexistent/model.onnx".into()),
        ..EstimatorConfig::default()
    })
    .unwrap();
    assert!(est.uses_fallback());
    assert_eq!(est.fallback_reason().unwrap().status, Status::Io);
    let buf = vec![128u8; 64 * 48 * 4];
    assert!(est.estimate(&Frame::rgba_tight(&buf, 64, 48).unwrap(), None, None).unwrap().used_fallback);
}

#[test]
fn threads_share_one_estimator_with_identical_results() {
    if !common::ort_available() {
        return;
    }
    let est = std::sync::Arc::new(cnn());
    let frames: Vec<Vec<u8>> = (0..8u8)
        .map(|k| (0..96 * 72 * 4).map(|i| (i as u8).wrapping_mul(k + 1).wrapping_add(k)).collect())
        .collect();
    let single: Vec<ShCoefficients> = frames
        .iter()
        .map(|f| est.estimate(&Frame::rgba_tight(f, 96, 72).unwrap(), None, None).unwrap().sh_camera)
        .collect();
    std::thread::scope(|s| {
        for (f, want) in frames.iter().zip(&single) {
            let est = est.clone();
            s.spawn(move || {
                for _ in 0..20 {
                    let got = est.estimate(&Frame::rgba_tight(f, 96, 72).unwrap(), None, None).unwrap();
                    assert_eq!(got.sh_camera, *want);
                }
            });
        }
    });
}

#[test]
fn explicit_runtime_path_after_init() {
    if !common::ort_available() {
        return;
    }
    // Once ONNX Runtime is up, a bad explicit path is still reported, not silently ignored.
    let e = envlight::runtime::runtime(Some(std::path::Path::new("/nonexistent/libonnxruntime.so")), false)
        .unwrap_err();
    assert_eq!(e.status, Status::RuntimeNotFound);
    let rt = envlight::runtime::loaded().unwrap();
    assert!(rt.version().starts_with("1."), "{}", rt.version());
    assert!(envlight::runtime::runtime(Some(rt.path()), false).is_ok());
}

#[test]
fn embedded_model_loads_and_estimates_when_present() {
    if !common::ort_available() {
        return;
    }
    let Some(bytes) = envlight::model::embedded_model() else {
        eprintln!("no embedded model in this build; nothing to check");
        return;
    };
    assert!(!bytes.is_empty());
    let model =
        Model::load(&ModelSource::Embedded, &ModelOptions::default()).expect("embedded model is valid");
    let est = Estimator::new(EstimatorConfig::default()).unwrap();
    assert_eq!(est.method_in_use(), Method::Cnn);
    assert!(!est.uses_fallback());
    let buf: Vec<u8> = (0..256 * 192 * 4).map(|i| (i % 253) as u8).collect();
    let frame = Frame::rgba_tight(&buf, 256, 192).unwrap();
    let a = est.estimate(&frame, None, None).unwrap();
    assert!(a.sh_camera.is_finite() && !a.used_fallback);
    // The estimator's raw CNN output is the model's on the same preprocessed input.
    let (w, h) = model.input_size();
    assert_eq!(est.estimate_raw(&frame).unwrap(), model.run(&frame.to_model_input(w, h)).unwrap());
}
