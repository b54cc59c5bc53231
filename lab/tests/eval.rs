//! The evaluation metrics and baselines against closed forms, and an end-to-end run.
#![allow(clippy::needless_range_loop, clippy::useless_vec)]
use std::path::PathBuf;

use envlight::sh::{self, ShCoefficients};
use envlight_lab::dataset::ViewConfig;
use envlight_lab::eval::{self, EvalOptions, Subject};
use envlight_lab::panorama::Panorama;
use glam::Vec3;

const PI: f32 = std::f32::consts::PI;

fn dc(rgb: [f32; 3]) -> ShCoefficients {
    let mut s = ShCoefficients::zero();
    for c in 0..3 {
        s.rgb[c][0] = rgb[c];
    }
    s
}

#[test]
fn sh_mse_is_the_mean_over_27_coefficients() {
    let gt = dc([1.0, 2.0, 3.0]);
    let mut pred = gt;
    pred.rgb[1][4] += 0.3;
    pred.rgb[2][8] -= 0.6;
    let expect = (0.09 + 0.36) / 27.0;
    assert!((eval::sh_mse(&pred, &gt) - expect).abs() < 1e-7 * expect);
    assert_eq!(eval::sh_mse(&gt, &gt), 0.0);
}

#[test]
fn nrmse_and_scale_invariant_nrmse() {
    let gt: Vec<[f32; 3]> = (0..50).map(|i| [1.0 + i as f32 * 0.1, 2.0, 0.5]).collect();
    let twice: Vec<[f32; 3]> = gt.iter().map(|e| e.map(|v| 2.0 * v)).collect();
    assert!((eval::nrmse(&twice, &gt) - 1.0).abs() < 1e-9);
    assert!(eval::si_nrmse(&twice, &gt) < 1e-7);
    assert!((eval::best_scale(&twice, &gt) - 0.5).abs() < 1e-9);
    // A negative best scale is clamped to 0: the fit is then E = 0, error 1.
    let neg: Vec<[f32; 3]> = gt.iter().map(|e| e.map(|v| -v)).collect();
    assert_eq!(eval::best_scale(&neg, &gt), 0.0);
    assert!((eval::si_nrmse(&neg, &gt) - 1.0).abs() < 1e-12);
    let zero = vec![[0.0f32; 3]; 50];
    assert!((eval::nrmse(&zero, &gt) - 1.0).abs() < 1e-12);
    // Orthogonal residual: pred = gt + r with r ⟂ gt, |r| = |gt| → nrmse 1, s* = 1/2, si = 1/√2.
    let a: Vec<[f32; 3]> = vec![[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]];
    let b: Vec<[f32; 3]> = vec![[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    assert!((eval::nrmse(&b, &a) - 1.0).abs() < 1e-12);
    assert!((eval::si_nrmse(&b, &a) - 0.5f64.sqrt()).abs() < 1e-9);
}

#[test]
fn chroma_angle() {
    let red = vec![[1.0f32, 0.0, 0.0]; 4];
    let green = vec![[0.0f32, 3.0, 0.0]; 4];
    let yellow = vec![[2.0f32, 2.0, 0.0]; 4];
    assert!((eval::chroma_deg(&red, &green) - 90.0).abs() < 1e-9);
    assert!((eval::chroma_deg(&yellow, &red) - 45.0).abs() < 1e-6);
    assert!(eval::chroma_deg(&yellow, &yellow.iter().map(|e| e.map(|v| v * 7.0)).collect::<Vec<_>>()) < 1e-5);
    assert_eq!(eval::chroma_deg(&vec![[0.0; 3]; 4], &red), 90.0);
}

#[test]
fn dominant_direction_angle_and_eligibility() {
    let up = sh::sh_of_directional(Vec3::Y, Vec3::ONE);
    let right = sh::sh_of_directional(Vec3::X, Vec3::ONE);
    // A delta light: band energies 1 : 3 : 5 (Σ_m Y_lm² = (2l+1)/4π), so band 1 holds 1/3.
    assert!((eval::band1_energy_fraction(&up) - 1.0 / 3.0).abs() < 1e-6);
    assert!((eval::dir_deg(&right, &up).unwrap() - 90.0).abs() < 1e-4);
    assert!(eval::dir_deg(&up, &up).unwrap() < 1e-3);
    let diag = sh::sh_of_directional(Vec3::new(1.0, 1.0, 0.0).normalize(), Vec3::ONE);
    assert!((eval::dir_deg(&diag, &up).unwrap() - 45.0).abs() < 1e-3);
    // Uniform light has no direction: not eligible. Gray-world predictions score 90°.
    assert_eq!(eval::dir_deg(&up, &dc([1.0; 3])), None);
    assert_eq!(eval::dir_deg(&dc([1.0; 3]), &up), Some(90.0));
    // Eligibility threshold: DC + a light whose band-1 share is just under / over 20%.
    let ambient = |a: f32| up.add(&dc([a; 3]));
    // ℓ0 = K0 + a, ℓ1² = 3/(4π) total band 1, band 2 = 5/(4π): fraction = (3/4π) / ((K0+a)² + 8/4π).
    let k0 = 0.282_095f32;
    let a_at = |f: f32| ((3.0 / (4.0 * PI)) / f - 8.0 / (4.0 * PI)).sqrt() - k0;
    assert!(eval::dir_deg(&up, &ambient(a_at(0.2) * 0.99)).is_some());
    assert!(eval::dir_deg(&up, &ambient(a_at(0.2) * 1.01)).is_none());
}

#[test]
fn negative_irradiance_flag() {
    // The SH of a delta light has irradiance 1/4 + t/2 + (5/32)(3t² − 1) (× its intensity/π…),
    // negative near t = −8/15: flagged. Uniform light never is.
    assert!(eval::goes_negative(&sh::sh_of_directional(Vec3::Z, Vec3::ONE)));
    assert!(!eval::goes_negative(&dc([1.0, 0.5, 0.2])));
    let soft = sh::sh_of_directional(Vec3::Z, Vec3::ONE).add(&dc([1.0; 3]));
    assert!(!eval::goes_negative(&soft));
}

#[test]
fn gray_world_is_uniform_radiance_of_the_mean_linear_colour() {
    let frame: Vec<u8> =
        (0..256 * 192).flat_map(|i| if i % 2 == 0 { [255u8, 0, 128] } else { [0u8, 0, 128] }).collect();
    let s = eval::gray_world(&frame);
    let b = envlight::colour::srgb_to_linear(128.0 / 255.0);
    let m = [0.5, 0.0, b];
    for c in 0..3 {
        assert!((s.rgb[c][0] - m[c] * 2.0 * PI.sqrt()).abs() < 1e-5);
        assert!(s.rgb[c][1..].iter().all(|v| *v == 0.0));
        // Its irradiance is π·m in every direction.
        let e = sh::irradiance(&s, Vec3::new(0.3, -0.4, 0.866).normalize());
        assert!((e.to_array()[c] - PI * m[c]).abs() < 1e-5);
    }
}

#[test]
fn npy_prior_reader_round_trips() {
    let dir = std::env::temp_dir().join(format!("envlight-prior-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sh.npy");
    let mut w = envlight_lab::dataset::NpyWriter::create(&path, "<f4", 4, &[2, 27]).unwrap();
    let a: Vec<f32> = (0..27).map(|i| i as f32).collect();
    let b: Vec<f32> = (0..27).map(|i| -(i as f32) * 3.0).collect();
    w.write_f32(&a).unwrap();
    w.write_f32(&b).unwrap();
    w.finish().unwrap();
    let all = eval::read_sh_npy(&path).unwrap();
    assert_eq!(all.len(), 2);
    let m = eval::mean_sh(&all).to_packed();
    for i in 0..27 {
        assert_eq!(m[i], -(i as f32));
    }
    std::fs::write(&path, b"junk").unwrap();
    assert!(eval::read_sh_npy(&path).is_err());
    let _ = std::fs::remove_dir_all(dir);
}

fn world_dir(name: &str, panos: &[Panorama]) -> PathBuf {
    let d = std::env::temp_dir().join(format!("envlight-eval-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    for (i, p) in panos.iter().enumerate() {
        let img = image::Rgb32FImage::from_raw(p.width as u32, p.height as u32, p.data.clone()).unwrap();
        image::DynamicImage::ImageRgb32F(img)
            .save_with_format(d.join(format!("p{i}.hdr")), image::ImageFormat::Hdr)
            .unwrap();
    }
    d
}

fn opts(dir: &std::path::Path, view: ViewConfig) -> EvalOptions {
    EvalOptions {
        panoramas: dir.to_path_buf(),
        subject: Subject::Classical,
        views: 3,
        seed: 5,
        split: "all".into(),
        fractions: (0.7, 0.15),
        view,
        prior_sh: None,
        prior_panoramas: None,
        progress: false,
    }
}

#[test]
fn uniform_world_is_solved_exactly_by_gray_world_and_classical() {
    // Uniform grey radiance: the frame is uniform, k·L = target exactly, and both gray-world and
    // classical recover the SH up to 8-bit quantisation.
    let panos: Vec<Panorama> =
        (0..4).map(|i| Panorama::constant(64, 32, [0.3 + 0.1 * i as f32; 3]).unwrap()).collect();
    let d = world_dir("uniform", &panos);
    let r = eval::evaluate(&opts(&d, ViewConfig::plain())).unwrap();
    assert_eq!(r.views.len(), 12);
    let get = |m: &str| r.methods.iter().find(|s| s.method == m).unwrap().clone();
    assert_eq!(get("oracle_l2").sh_mse.mean, 0.0);
    assert!(get("oracle_l2").nrmse.mean < 2e-3, "{}", get("oracle_l2").nrmse.mean);
    assert!(get("gray_world").nrmse.mean < 0.01, "{}", get("gray_world").nrmse.mean);
    assert!(get("classical").nrmse.mean < 0.01, "{}", get("classical").nrmse.mean);
    assert!(get("gray_world").chroma_deg.mean < 0.5);
    assert_eq!(get("gray_world").dir_deg.n, 0, "uniform light has no direction");
    assert_eq!(get("gray_world").neg, 0.0);
    // The prior is the mean of the train split's DC (targets vary per view): not exact, but
    // the right order of magnitude.
    assert!(get("mean_prior").nrmse.mean < 0.6);
    let table = eval::markdown_table(&r);
    for m in ["classical", "gray_world", "mean_prior", "oracle_l2", "sh_mse 25%"] {
        assert!(table.contains(m), "{table}");
    }
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn directional_world_ranks_the_baselines_sensibly_and_writes_a_sheet() {
    // A bright patch above-right plus a dim floor: strongly directional.
    let sun = Vec3::new(0.4, 0.8, 0.3).normalize();
    let panos: Vec<Panorama> = (0..5)
        .map(|i| {
            let s = glam::Quat::from_rotation_y(i as f32) * sun;
            Panorama::from_fn(128, 64, |d| {
                let b = if d.as_vec3().dot(s) > 0.97 { 40.0 } else { 0.2 };
                [b, b * 0.9, b * 0.8]
            })
            .unwrap()
        })
        .collect();
    let d = world_dir("dir", &panos);
    let o = opts(&d, ViewConfig::default());
    let r = eval::evaluate(&o).unwrap();
    let get = |m: &str| r.methods.iter().find(|s| s.method == m).unwrap().clone();
    let oracle = get("oracle_l2");
    assert!(oracle.nrmse.mean < get("gray_world").nrmse.mean);
    assert!(oracle.dir_deg.mean < 1e-3, "{}", oracle.dir_deg.mean);
    assert!(get("gray_world").dir_deg.mean == 90.0 || get("gray_world").dir_deg.n == 0);
    assert_eq!(r.views.len(), 15);
    for v in &r.views {
        assert_eq!(v.metrics.len(), 4);
        assert!(v.metrics.values().all(|m| m.nrmse.is_finite() && m.sh_mse.is_finite()));
    }
    let sheet = d.join("sheet.png");
    let picks = eval::write_sheet(&r, &o, &sheet).unwrap();
    assert_eq!(picks.len(), 3);
    let img = image::open(&sheet).unwrap();
    assert_eq!((img.width(), img.height()), (256 + 3 * 192, 3 * 192));
    let json = serde_json::to_string(&r).unwrap();
    assert!(json.contains("\"sh_mse\""));
    let _ = std::fs::remove_dir_all(d);
}
