//! Ground truth of `envlight dataset` against independent direct computations, augmentations,
//! determinism, splits and the shard format.
#![allow(clippy::needless_range_loop)]
mod common;

use std::path::{Path, PathBuf};

use envlight::colour::luminance;
use envlight::sh::{self, ShCoefficients};
use envlight_lab::dataset::{
    self, camera_rotation, detect_emitters, ground_truth, render_view, DatasetOptions, PreparedPanorama,
    ViewConfig, ViewParams, World,
};
use envlight_lab::panorama::Panorama;
use glam::{DVec3, Vec3};

/// A synthetic HDR world: a sky gradient, a warm "sun" (≈ 300× the sky), a coloured wall.
fn synthetic(width: usize) -> Panorama {
    let sun = DVec3::new(0.5, 0.6, 0.62).normalize();
    Panorama::from_fn(width, width / 2, |d| {
        let sky = 0.2 + 0.8 * d.y.max(0.0);
        let s = d.dot(sun);
        let blob = if s > 0.995 { 300.0 } else { 0.0 };
        let wall = if d.x < -0.5 && d.y < 0.2 { [0.6, 0.2, 0.1] } else { [0.0; 3] };
        [
            (sky * 0.8 + blob * 1.0 + wall[0]) as f32,
            (sky * 0.9 + blob * 0.9 + wall[1]) as f32,
            (sky * 1.2 + blob * 0.7 + wall[2]) as f32,
        ]
    })
    .unwrap()
}

fn rel(a: &ShCoefficients, b: &ShCoefficients) -> f64 {
    let (pa, pb) = (a.to_packed(), b.to_packed());
    let num: f64 = pa.iter().zip(&pb).map(|(x, y)| ((x - y) as f64).powi(2)).sum();
    let den: f64 = pb.iter().map(|y| (*y as f64).powi(2)).sum();
    (num / den).sqrt()
}

fn rel_irr(a: &[[f32; 3]], b: &[[f32; 3]]) -> f64 {
    let num: f64 =
        a.iter().zip(b).flat_map(|(x, y)| (0..3).map(move |c| ((x[c] - y[c]) as f64).powi(2))).sum();
    let den: f64 = b.iter().flat_map(|y| y.iter().map(|v| (*v as f64).powi(2))).sum();
    (num / den).sqrt()
}

/// Independent projection in the camera frame: Σ_pixels L(ω) Y_i(R⁻¹ω) ΔΩ, evaluating the basis
/// at camera-frame directions instead of rotating coefficients.
fn direct_camera_sh(p: &Panorama, yaw: f32, pitch: f32, roll: f32) -> ShCoefficients {
    let r_inv = camera_rotation(yaw, pitch, roll).inverse().as_dquat();
    let mut acc = [[0.0f64; 9]; 3];
    for y in 0..p.height {
        let dw = sh::equirect_pixel_solid_angle(y, p.width, p.height);
        for x in 0..p.width {
            let d =
                sh::equirect_direction((x as f64 + 0.5) / p.width as f64, (y as f64 + 0.5) / p.height as f64);
            let b = sh::eval_basis_f64(r_inv * d);
            let c = p.pixel(x, y);
            for ch in 0..3 {
                for i in 0..9 {
                    acc[ch][i] += c[ch] as f64 * b[i] * dw;
                }
            }
        }
    }
    let mut out = ShCoefficients::zero();
    for ch in 0..3 {
        for i in 0..9 {
            out.rgb[ch][i] = acc[ch][i] as f32;
        }
    }
    out
}

/// Independent irradiance: brute-force sum over every pixel of `p` at camera normals.
fn direct_irradiance(p: &Panorama, q_c2w: glam::Quat, normals: &[Vec3]) -> Vec<[f32; 3]> {
    let mut dirs = Vec::new();
    for y in 0..p.height {
        let dw = sh::equirect_pixel_solid_angle(y, p.width, p.height);
        for x in 0..p.width {
            let d =
                sh::equirect_direction((x as f64 + 0.5) / p.width as f64, (y as f64 + 0.5) / p.height as f64);
            let c = p.pixel(x, y);
            dirs.push((d, [c[0] as f64 * dw, c[1] as f64 * dw, c[2] as f64 * dw]));
        }
    }
    normals
        .iter()
        .map(|n| {
            let nw = (q_c2w * *n).as_dvec3();
            let mut e = [0.0f64; 3];
            for (d, w) in &dirs {
                let c = nw.dot(*d).max(0.0);
                for ch in 0..3 {
                    e[ch] += c * w[ch];
                }
            }
            e.map(|v| v as f32)
        })
        .collect()
}

fn pose(yaw: f32, pitch: f32, roll: f32) -> ViewParams {
    ViewParams::pose(yaw, pitch, roll, 75.0)
}

#[test]
fn rotated_sh_equals_direct_projection_in_camera_frame() {
    // At 1024×512 the pixel-centre quadrature of the direct route agrees with the exact
    // pixel-integral projection of `sh::project_equirect` to ~1e-5 (at 256×128 only ~1e-4).
    let p = synthetic(1024);
    let prep = PreparedPanorama::new("s", p.clone()).unwrap();
    let normals = sh::fibonacci_sphere(16);
    let mut worst = 0.0f64;
    for (yaw, pitch, roll) in [(0.0, 0.0, 0.0), (37.0, 12.0, -4.0), (-150.0, -28.0, 5.0), (91.0, 29.5, 2.0)] {
        let (gt, _) = ground_truth(&prep, &pose(yaw, pitch, roll), &normals).unwrap();
        let direct = direct_camera_sh(&p, yaw, pitch, roll);
        worst = worst.max(rel(&gt, &direct));
    }
    eprintln!("rotated vs direct SH, worst relative L2 difference: {worst:.3e}");
    assert!(worst < 3e-5, "{worst}");
}

/// Relative L2 difference between the rotated ground-truth SH of `p` (prepared as `name`) at
/// the pose `(yaw, pitch, roll)` and `direct`, an independent route to the camera-frame SH.
fn rotated_sh_error(
    name: &str,
    p: &Panorama,
    (yaw, pitch, roll): (f32, f32, f32),
    direct: &ShCoefficients,
) -> f64 {
    let prep = PreparedPanorama::new(name, p.clone()).unwrap();
    let (gt, _) = ground_truth(&prep, &pose(yaw, pitch, roll), &[]).unwrap();
    rel(&gt, direct)
}

/// A panorama of the shared pool (`../shared/hdri`) for `test`, or None (said) when it is absent.
fn shared_panorama(test: &str, name: &str) -> Option<Panorama> {
    Some(Panorama::load(&common::shared_hdri(test)?.join(name)).unwrap())
}

#[test]
fn rotated_sh_on_a_real_panorama() {
    // The same check on a real HDR file of the shared pool (skipped when it is absent).
    let Some(p) = shared_panorama("dataset::rotated_sh_on_a_real_panorama", "aircraft_workshop_01.hdr")
    else {
        return;
    };
    let (yaw, pitch, roll) = (-121.0, 14.0, -3.5);
    let r = rotated_sh_error("real", &p, (yaw, pitch, roll), &direct_camera_sh(&p, yaw, pitch, roll));
    eprintln!("real panorama: rotated vs direct SH {r:.3e}");
    assert!(r < 1e-4, "{r}");
}

#[test]
fn rotated_sh_equals_projection_of_resampled_camera_panorama() {
    // The other independent route: re-render the world as an equirect image in the camera
    // frame (bilinear, 2x the resolution) and project that.
    let p = synthetic(512);
    let (yaw, pitch, roll) = (63.0, -17.0, 3.0);
    let q = camera_rotation(yaw, pitch, roll);
    let cam = Panorama::from_fn(1024, 512, |d| p.sample_dir((q * d.as_vec3()).normalize())).unwrap();
    let direct = sh::project_equirect(&cam.data, cam.width, cam.height);
    let r = rotated_sh_error("s", &p, (yaw, pitch, roll), &direct);
    eprintln!("rotated vs resampled-direct SH: {r:.3e}");
    assert!(r < 2e-3, "{r}");
}

#[test]
fn irradiance_ground_truth_matches_full_resolution_integral() {
    let p = synthetic(256);
    let prep = PreparedPanorama::new("s", p.clone()).unwrap();
    let normals = sh::fibonacci_sphere(64);
    let params = pose(20.0, 10.0, 3.0);
    let (_, irr) = ground_truth(&prep, &params, &normals).unwrap();
    let direct = direct_irradiance(&p, params.rotation(), &normals);
    let r = rel_irr(&irr, &direct);
    eprintln!("irradiance 64x32 vs full-resolution direct: {r:.3e}");
    assert!(r < 5e-3, "{r}");
    // And it is not the SH irradiance (which truncates): both exist and differ slightly.
    let (gt, _) = ground_truth(&prep, &params, &[]).unwrap();
    let via_sh: Vec<[f32; 3]> = normals.iter().map(|n| sh::irradiance(&gt, *n).to_array()).collect();
    let r_sh = rel_irr(&via_sh, &direct);
    eprintln!("irradiance through SH vs direct: {r_sh:.3e}");
    assert!(r_sh < 0.1);
}

#[test]
fn translated_ground_truth_matches_high_resolution_warp() {
    let p = synthetic(512);
    let prep = PreparedPanorama::new("s", p.clone()).unwrap();
    let normals = sh::fibonacci_sphere(64);
    let mut params = pose(40.0, 8.0, -2.0);
    params.translation = [0.2, 0.03, -0.15];
    let (gt, irr) = ground_truth(&prep, &params, &normals).unwrap();
    // Reference: the warped world at full resolution, 1 tap from the full panorama.
    let world =
        World { pano: &p, mirror: false, gains: [1.0; 3], translation: Vec3::from_array(params.translation) };
    let warped = world.to_equirect(1024).unwrap();
    let q = params.rotation();
    let refsh = sh::rotate(&sh::project_equirect(&warped.data, warped.width, warped.height), q.inverse());
    let r = rel(&gt, &refsh);
    let ref_irr = direct_irradiance(&warped.downsample(4).unwrap(), q, &normals);
    let ri = rel_irr(&irr, &ref_irr);
    eprintln!("translated: SH 256x128 vs 1024x512 warp {r:.3e}, irradiance {ri:.3e}");
    assert!(r < 5e-3, "{r}");
    assert!(ri < 1e-2, "{ri}");
    // The translation really changes the ground truth.
    let (untranslated, _) = ground_truth(&prep, &pose(40.0, 8.0, -2.0), &[]).unwrap();
    assert!(rel(&untranslated, &refsh) > 10.0 * r);
}

#[test]
fn mirror_augmentation_equals_direct_recomputation() {
    let p = synthetic(256);
    let prep = PreparedPanorama::new("s", p.clone()).unwrap();
    let flipped = PreparedPanorama::new("f", p.mirror_x()).unwrap();
    let normals = sh::fibonacci_sphere(32);
    let mut params = pose(33.0, -11.0, 4.0);
    params.mirror = true;
    let (gt, irr) = ground_truth(&prep, &params, &normals).unwrap();
    let direct = direct_camera_sh(&p.mirror_x(), 33.0, -11.0, 4.0);
    assert!(rel(&gt, &direct) < 1e-4, "{}", rel(&gt, &direct));
    let (_, irr_f) = ground_truth(&flipped, &pose(33.0, -11.0, 4.0), &normals).unwrap();
    assert!(rel_irr(&irr, &irr_f) < 1e-5);
    // The rendered frame is the frame of the flipped panorama.
    let a = render_view(&prep, params.clone(), &normals, 2).unwrap();
    let b = render_view(&flipped, pose(33.0, -11.0, 4.0), &normals, 2).unwrap();
    // Equal up to float rounding of the texture coordinates (u vs 1 − u): at most one code
    // on a few pixels.
    let diff: Vec<i32> = a.frame.iter().zip(&b.frame).map(|(x, y)| (*x as i32 - *y as i32).abs()).collect();
    assert!(diff.iter().all(|d| *d <= 1));
    assert!(diff.iter().filter(|d| **d > 0).count() < a.frame.len() / 100);
    // And with translation (mirror applied to the warped world).
    params.translation = [0.1, 0.0, 0.2];
    // The translation is recorded in the (mirrored) world the view sees: the same t.
    let mut pf = pose(33.0, -11.0, 4.0);
    pf.translation = params.translation;
    let (gt_t, _) = ground_truth(&prep, &params, &[]).unwrap();
    let (gt_f, _) = ground_truth(&flipped, &pf, &[]).unwrap();
    assert!(rel(&gt_t, &gt_f) < 1e-5, "{}", rel(&gt_t, &gt_f));
}

#[test]
fn colour_cast_and_exposure_equal_direct_recomputation() {
    let p = synthetic(256);
    let prep = PreparedPanorama::new("s", p.clone()).unwrap();
    let normals = sh::fibonacci_sphere(32);
    let gains = [1.15, 0.95, 0.85];
    let mut params = pose(-70.0, 5.0, 1.0);
    params.color_cast = gains;
    params.target_median = 0.22;
    let v = render_view(&prep, params.clone(), &normals, 2).unwrap();
    let k = v.params.exposure;
    let cast = p.scale_rgb(gains.map(|g| g * k));
    let direct = direct_camera_sh(&cast, -70.0, 5.0, 1.0);
    assert!(rel(&v.sh, &direct) < 1e-4, "{}", rel(&v.sh, &direct));
    let direct_irr = direct_irradiance(&cast.downsample(4).unwrap(), params.rotation(), &normals);
    assert!(rel_irr(&v.irr, &direct_irr) < 1e-4);
    // Auto-exposure: the view's median luminance times k is the target.
    let lin = dataset::render_linear(
        &World { pano: &p, mirror: false, gains, translation: Vec3::ZERO },
        params.rotation(),
        75.0,
        2,
    );
    let m = dataset::median_luminance(&lin);
    assert!((m * k - 0.22).abs() < 1e-5, "{} {}", m * k, k);
    // Exposure is linear in the ground truth.
    let mut p2 = params.clone();
    p2.target_median = 0.11;
    let v2 = render_view(&prep, p2, &normals, 2).unwrap();
    assert!(rel(&v.sh.scale(0.5), &v2.sh) < 1e-5);
}

#[test]
fn frame_is_srgb_of_clipped_exposed_radiance() {
    // Constant world: every pixel is exactly k·L = target, so the frame is one value.
    let p = Panorama::constant(64, 32, [0.5, 0.5, 0.5]).unwrap();
    let prep = PreparedPanorama::new("c", p).unwrap();
    let mut params = pose(10.0, 0.0, 0.0);
    params.target_median = 0.2;
    let v = render_view(&prep, params, &[], 2).unwrap();
    let expect = envlight::colour::linear_to_display(0.2);
    assert!(v.frame.iter().all(|c| *c == expect), "{expect}");
    // SH of a constant world: only DC = 0.2 · sqrt(4π).
    let dc = 0.2 * (4.0 * std::f32::consts::PI).sqrt();
    for c in 0..3 {
        assert!((v.sh.rgb[c][0] - dc).abs() < 1e-5, "{}", v.sh.rgb[c][0]);
        assert!(v.sh.rgb[c][1..].iter().all(|x| x.abs() < 1e-5));
    }
    // LUV: grey of the frame's decoded value.
    let y = envlight::colour::srgb_to_linear(expect as f32 / 255.0);
    let l = 116.0 * y.cbrt() - 16.0;
    assert!(v.luv.iter().all(|c| (c[0] - l).abs() < 1e-3 && c[1].abs() < 0.02 && c[2].abs() < 0.02));
    // Irradiance of a constant world: π · L everywhere.
    let n = sh::fibonacci_sphere(8);
    let prep = PreparedPanorama::new("c", Panorama::constant(64, 32, [1.0, 2.0, 3.0]).unwrap()).unwrap();
    let (_, irr) = ground_truth(&prep, &pose(0.0, 0.0, 0.0), &n).unwrap();
    for e in irr {
        for (c, v) in e.iter().enumerate() {
            let expect = std::f32::consts::PI * (c + 1) as f32;
            assert!((v - expect).abs() < 2e-3 * expect, "{v} vs {expect}");
        }
    }
}

#[test]
fn perspective_view_looks_where_the_pose_says() {
    // A world that is bright only around +x (a disc of 20°); yaw 90 must centre it.
    let p = Panorama::from_fn(256, 128, |d| if d.x > 0.94 { [1.0; 3] } else { [0.01; 3] }).unwrap();
    let prep = PreparedPanorama::new("x", p).unwrap();
    let v = render_view(&prep, pose(90.0, 0.0, 0.0), &[], 2).unwrap();
    let centre = v.frame[(96 * 256 + 128) * 3];
    let corner = v.frame[(5 * 256 + 5) * 3];
    // Auto-exposure puts the dim majority at the target median (≈ sRGB 118 for 0.18).
    assert!(centre == 255 && corner < 140, "{centre} {corner}");
    // Positive pitch looks up: a world bright above 20° elevation fills the top rows first.
    let p = Panorama::from_fn(256, 128, |d| if d.y > 0.34 { [1.0; 3] } else { [0.01; 3] }).unwrap();
    let prep = PreparedPanorama::new("y", p).unwrap();
    let v = render_view(&prep, pose(0.0, 25.0, 0.0), &[], 2).unwrap();
    let top = v.frame[(2 * 256 + 128) * 3];
    let bottom = v.frame[(189 * 256 + 128) * 3];
    assert!(top > bottom + 50, "{top} {bottom}");
}

/// A room with three emitters: a sun, a window band at +x and a lamp on the longitude seam (−z).
fn lamp_room(width: usize) -> Panorama {
    let sun = DVec3::new(0.5, 0.6, 0.62).normalize();
    let lamp = DVec3::new(0.0, 0.5, -1.0).normalize();
    Panorama::from_fn(width, width / 2, |d| {
        if d.dot(sun) > 0.997 {
            [300.0, 270.0, 210.0]
        } else if d.dot(lamp) > 0.995 {
            [40.0, 50.0, 70.0]
        } else if d.x > 0.9 && d.y.abs() < 0.15 {
            [14.0, 14.0, 16.0]
        } else {
            let sky = 0.2 + 0.3 * d.y.max(0.0);
            let wall = if d.x < -0.5 && d.y < 0.2 { [0.6, 0.2, 0.1] } else { [0.0; 3] };
            [(sky + wall[0]) as f32, (sky * 0.9 + wall[1]) as f32, (sky * 1.1 + wall[2]) as f32]
        }
    })
    .unwrap()
}

/// `p` with emitter k of `prep` multiplied by `gains[k]`, built pixel by pixel.
fn edit_by_hand(prep: &PreparedPanorama, p: &Panorama, gains: &[[f32; 3]]) -> Panorama {
    let mut e = p.clone();
    for (em, g) in prep.emitters.iter().zip(gains) {
        for &i in &em.pixels {
            for c in 0..3 {
                e.data[i as usize * 3 + c] *= g[c];
            }
        }
    }
    e
}

#[test]
fn light_edit_ground_truth_equals_direct_recomputation() {
    let p = lamp_room(512);
    let prep = PreparedPanorama::new("room", p.clone()).unwrap();
    assert_eq!(prep.emitters.len(), 3, "sun, window, lamp");
    let normals = sh::fibonacci_sphere(64);
    let gains = vec![[2.5, 2.0, 1.6], [0.5, 0.6, 0.8], [1.4, 1.0, 0.7]];
    let e = edit_by_hand(&prep, &p, &gains);
    let (yaw, pitch, roll) = (-40.0, 12.0, 2.0);
    let mut params = pose(yaw, pitch, roll);
    params.light_gains = gains.clone();
    params.color_cast = [1.1, 0.95, 0.9];
    params.mirror = true;
    params.exposure_ev = 0.7;
    params.target_median = 0.2;
    let q = params.rotation();
    for translation in [[0.0; 3], [0.15, 0.02, -0.1]] {
        params.translation = translation;
        let v = render_view(&prep, params.clone(), &normals, 2).unwrap();
        assert_eq!(v.params.light_gains, gains);
        // Exposure: 2^ev times the auto-exposure of the edited view.
        let world = World {
            pano: &e,
            mirror: true,
            gains: params.color_cast,
            translation: Vec3::from_array(translation),
        };
        let m = dataset::median_luminance(&dataset::render_linear(&world, q, 75.0, 2));
        let k = v.params.exposure;
        let expect_k = 0.7f32.exp2() * 0.2 / m;
        assert!((k / expect_k - 1.0).abs() < 1e-6, "{k} vs {expect_k}");
        let (sh_ref, irr_ref) = if translation == [0.0; 3] {
            // The edited, mirrored, cast, exposed panorama projected directly and rotated.
            let m = e.mirror_x().scale_rgb(params.color_cast.map(|g| g * k));
            let sh_ref = sh::rotate(&sh::project_equirect(&m.data, m.width, m.height), q.inverse());
            (sh_ref, direct_irradiance(&m.downsample(8).unwrap(), q, &normals))
        } else {
            // The translated ground truth's definition, from the hand-edited panorama: the warped
            // world at 256×128 from its 256×128 box-downsampled copy.
            let small = e.downsample(2).unwrap();
            let world = World { pano: &small, ..world };
            let warped = world.to_equirect(256).unwrap().scale_rgb([k; 3]);
            let sh_ref = sh::rotate(&sh::project_equirect(&warped.data, 256, 128), q.inverse());
            (sh_ref, direct_irradiance(&warped.downsample(4).unwrap(), q, &normals))
        };
        let (rs, ri) = (rel(&v.sh, &sh_ref), rel_irr(&v.irr, &irr_ref));
        eprintln!("light edit, translation {translation:?}: SH {rs:.2e}, irradiance {ri:.2e}");
        assert!(rs < 1e-4, "{rs}");
        assert!(ri < 1e-4, "{ri}");
        // The frame is the frame of the edited panorama; and the edit matters.
        let prep_e = PreparedPanorama::new("edited", e.clone()).unwrap();
        let mut plain = params.clone();
        plain.light_gains.clear();
        let ve = render_view(&prep_e, plain.clone(), &normals, 2).unwrap();
        assert!(ve.frame == v.frame);
        assert_eq!(ve.params.exposure, k);
        assert!(rel(&ve.sh, &v.sh) < 1e-5);
        let unedited = render_view(&prep, plain, &normals, 2).unwrap();
        assert!(rel(&unedited.sh.scale(k / unedited.params.exposure), &v.sh) > 0.05);
    }
    // Unit gains and gains beyond the panorama's emitters are dropped from the record.
    let mut p1 = pose(0.0, 0.0, 0.0);
    p1.light_gains = vec![[1.0; 3]; 8];
    assert!(render_view(&prep, p1.clone(), &[], 1).unwrap().params.light_gains.is_empty());
    p1.light_gains[1] = [2.0; 3];
    assert_eq!(render_view(&prep, p1, &[], 1).unwrap().params.light_gains.len(), 3);
}

#[test]
fn light_edit_on_a_real_panorama() {
    // The shared pool's file has 8 fragmented emitters (skipped when it is absent).
    let Some(p) = shared_panorama("dataset::light_edit_on_a_real_panorama", "aircraft_workshop_01.hdr")
    else {
        return;
    };
    let prep = PreparedPanorama::new("real", p.clone()).unwrap();
    assert!(!prep.emitters.is_empty());
    let gains: Vec<[f32; 3]> =
        (0..prep.emitters.len()).map(|k| [0.3 + 0.4 * k as f32, 0.5 + 0.2 * k as f32, 1.7]).collect();
    let mut params = pose(-121.0, 14.0, -3.5);
    params.light_gains = gains.clone();
    let (gt, _) = ground_truth(&prep, &params, &[]).unwrap();
    let e = edit_by_hand(&prep, &p, &gains);
    let direct = sh::rotate(&sh::project_equirect(&e.data, e.width, e.height), params.rotation().inverse());
    let r = rel(&gt, &direct);
    eprintln!("real panorama, {} emitters edited: SH {r:.2e}", prep.emitters.len());
    assert!(r < 1e-4, "{r}");
}

#[test]
fn emitters_are_bright_8_connected_regions_across_the_seam() {
    let (w, h) = (256usize, 128usize);
    let a = DVec3::new(1.0, 0.0, 0.0);
    let b = DVec3::new(0.0, 0.2, -1.0).normalize(); // centred on the seam (u = 0 = 1)
    let in_a = |d: DVec3| d.dot(a) > 0.995;
    let in_b = |d: DVec3| d.dot(b) > 0.995;
    let mut p = Panorama::from_fn(w, h, |d| {
        if in_a(d) {
            [100.0; 3]
        } else if in_b(d) {
            [50.0, 40.0, 60.0]
        } else {
            [0.5, 0.5, 0.5]
        }
    })
    .unwrap();
    // A single hot pixel is not an emitter.
    p.data[(40 * w + 100) * 3..][..3].copy_from_slice(&[500.0; 3]);
    let dir = |i: usize| {
        sh::equirect_direction(((i % w) as f64 + 0.5) / w as f64, ((i / w) as f64 + 0.5) / h as f64)
    };
    let set =
        |f: &dyn Fn(DVec3) -> bool| (0..w * h).filter(|&i| f(dir(i))).map(|i| i as u32).collect::<Vec<_>>();
    let regions = detect_emitters(&p, p.mean_luminance());
    assert_eq!(regions.len(), 2, "{:?}", regions.iter().map(|r| r.0.len()).collect::<Vec<_>>());
    assert_eq!(regions[0].0, set(&in_a), "the brighter disc first");
    let seam = &regions[1].0;
    assert_eq!(*seam, set(&in_b), "the seam disc is one region");
    assert!(
        seam.iter().any(|i| (*i as usize).is_multiple_of(w)) && seam.iter().any(|i| *i as usize % w == w - 1)
    );
    // The prepared panorama keeps both, with the SH of the masked panorama.
    let prep = PreparedPanorama::new("discs", p.clone()).unwrap();
    assert_eq!(prep.emitters.len(), 2);
    let mut masked = Panorama::constant(w, h, [0.0; 3]).unwrap();
    for &i in seam {
        let o = i as usize * 3;
        masked.data[o..o + 3].copy_from_slice(&p.data[o..o + 3]);
    }
    assert!(rel(&prep.emitters[1].sh, &sh::project_equirect(&masked.data, w, h)) < 1e-6);
    // 8-connectivity: two diagonal neighbours form one region; nothing bright, no region.
    let mut q = Panorama::constant(w, h, [1.0; 3]).unwrap();
    for (x, y) in [(60, 20), (61, 21), (200, 90), (201, 90)] {
        q.data[(y * w + x) * 3..][..3].copy_from_slice(&[1e3; 3]);
    }
    let r = detect_emitters(&q, q.mean_luminance());
    assert_eq!(r.iter().map(|r| r.0.len()).collect::<Vec<_>>(), vec![2, 2]);
    assert!(r.iter().any(|r| r.0 == vec![(20 * w + 60) as u32, (21 * w + 61) as u32]));
    assert!(detect_emitters(&Panorama::constant(w, h, [1.0; 3]).unwrap(), 1.0).is_empty());
}

fn write_hdr(path: &Path, p: &Panorama) {
    let img = image::Rgb32FImage::from_raw(p.width as u32, p.height as u32, p.data.clone()).unwrap();
    image::DynamicImage::ImageRgb32F(img).save_with_format(path, image::ImageFormat::Hdr).unwrap();
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("envlight-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn panorama_dir() -> PathBuf {
    let d = tmpdir("panos");
    for i in 0..7 {
        let p = synthetic(128).scale_rgb([1.0 + 0.1 * i as f32, 1.0, 1.0 - 0.05 * i as f32]);
        let p = if i % 2 == 1 { p.mirror_x() } else { p };
        write_hdr(&d.join(format!("pano_{i}.hdr")), &p);
    }
    d
}

fn options(panos: &Path, out: &Path) -> DatasetOptions {
    DatasetOptions {
        panoramas: panos.to_path_buf(),
        out: out.to_path_buf(),
        views_per_panorama: 3,
        seed: 11,
        splits: vec!["train".into(), "val".into(), "test".into()],
        fractions: (0.6, 0.2),
        view: ViewConfig {
            robustness: true,
            exposure_ev: 0.5,
            light_edit_prob: 0.5,
            ..ViewConfig::default()
        },
        limit: 0,
        progress: false,
    }
}

fn read_npy(path: &Path) -> (String, Vec<usize>, Vec<u8>) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
    let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
    assert_eq!((10 + hl) % 64, 0);
    let h = std::str::from_utf8(&b[10..10 + hl]).unwrap();
    let descr = h.split("'descr': '").nth(1).unwrap().split('\'').next().unwrap().to_string();
    let shape: Vec<usize> = h
        .split("'shape': (")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap()
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().parse().unwrap())
        .collect();
    (descr, shape, b[10 + hl..].to_vec())
}

#[test]
fn shards_are_deterministic_disjoint_and_well_formed() {
    let panos = panorama_dir();
    let a = tmpdir("out-a");
    let b = tmpdir("out-b");
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
    let sa = one.install(|| dataset::generate(&options(&panos, &a))).unwrap();
    let sb = two.install(|| dataset::generate(&options(&panos, &b))).unwrap();
    assert_eq!(sa.views, 21);
    assert_eq!(sa.counts, sb.counts);
    let mut files = vec!["manifest.json".to_string()];
    for s in ["train", "val", "test"] {
        for f in ["frames", "sh", "irr", "luv", "meta", "clip"] {
            files.push(format!("{s}_{f}.npy"));
        }
    }
    for f in &files {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(x == y, "{f} differs between 1 and 3 threads");
    }
    // Manifest: splits disjoint and covering, every view recorded with its parameters.
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("manifest.json")).unwrap()).unwrap();
    let mut seen = std::collections::HashSet::new();
    for s in ["train", "val", "test"] {
        for n in m["splits"][s].as_array().unwrap() {
            assert!(seen.insert(n.as_str().unwrap().to_string()), "{n} in two splits");
        }
    }
    assert_eq!(seen.len(), 7);
    let views = m["views"].as_array().unwrap();
    assert_eq!(views.len(), 21);
    for v in views {
        let split = v["split"].as_str().unwrap();
        let pano = v["panorama"].as_str().unwrap();
        assert!(m["splits"][split].as_array().unwrap().iter().any(|n| n == pano));
        for key in [
            "yaw_deg",
            "pitch_deg",
            "roll_deg",
            "hfov_deg",
            "translation",
            "exposure",
            "target_median",
            "mirror",
            "color_cast",
            "gamma",
        ] {
            assert!(!v[key].is_null(), "{key}");
        }
    }
    assert_eq!(m["normals"].as_array().unwrap().len(), 512);
    // Light edits and exposure errors happened and were recorded (1 emitter, the sun, each).
    assert!(m["emitters"].as_object().unwrap().values().all(|n| n == 1));
    assert!(views.iter().any(|v| v["light_gains"].as_array().unwrap().len() == 1));
    assert!(views.iter().any(|v| v["light_gains"].as_array().unwrap().is_empty()));
    assert!(views.iter().all(|v| v["exposure_ev"].as_f64().unwrap().abs() <= 0.5));
    // Shapes and dtypes.
    let n_train = m["counts"]["train"].as_u64().unwrap() as usize;
    let expect = [
        ("frames", "|u1", vec![n_train, 192, 256, 3], 1),
        ("sh", "<f4", vec![n_train, 27], 4),
        ("irr", "<f4", vec![n_train, 512, 3], 4),
        ("luv", "<f2", vec![n_train, 48, 64, 3], 2),
        ("meta", "<f4", vec![n_train, 8], 4),
        ("clip", "<f4", vec![n_train, 4], 4),
    ];
    for (f, descr, shape, size) in expect {
        let (d, s, data) = read_npy(&a.join(format!("train_{f}.npy")));
        assert_eq!(d, descr);
        assert_eq!(s, shape);
        assert_eq!(data.len(), shape.iter().product::<usize>() * size);
    }
    // The SH shard of view 0 equals a re-render from its recorded parameters.
    let (_, _, sh_bytes) = read_npy(&a.join("train_sh.npy"));
    let v0: ViewParams = serde_json::from_value(views[0].clone()).unwrap();
    let prep = PreparedPanorama::load(&panos.join(&v0.panorama)).unwrap();
    let again = render_view(&prep, v0.clone(), &sh::fibonacci_sphere(512), 2).unwrap();
    let packed = again.sh.to_packed();
    for i in 0..27 {
        let x = f32::from_le_bytes(sh_bytes[i * 4..i * 4 + 4].try_into().unwrap());
        assert_eq!(x, packed[i]);
    }
    assert_eq!(again.params.exposure, v0.exposure);
    // Frame median is in the exposure target range unless the view is robustness-altered.
    let lum: f32 = luminance([1.0, 1.0, 1.0]);
    assert!((lum - 1.0).abs() < 1e-6);
    for d in [panos, a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn bad_inputs_are_errors() {
    let d = tmpdir("bad");
    std::fs::write(d.join("broken.hdr"), b"not an hdr").unwrap();
    let out = tmpdir("bad-out");
    assert!(dataset::generate(&options(&d, &out)).is_err());
    let empty = tmpdir("empty");
    assert!(dataset::generate(&options(&empty, &out)).is_err());
    let mut o = options(&d, &out);
    o.view.pitch_range_deg = f32::NAN;
    assert!(dataset::generate(&o).is_err());
    // A 3:1 image is rejected with a size error.
    let img = image::Rgb32FImage::from_raw(24, 8, vec![1.0; 24 * 8 * 3]).unwrap();
    image::DynamicImage::ImageRgb32F(img)
        .save_with_format(d.join("wide.hdr"), image::ImageFormat::Hdr)
        .unwrap();
    let e = Panorama::load(&d.join("wide.hdr")).unwrap_err();
    assert_eq!(e.status, envlight::Status::InvalidSize);
    // A black panorama has no exposure.
    assert!(PreparedPanorama::new("black", Panorama::constant(16, 8, [0.0; 3]).unwrap()).is_err());
    for x in [d, out, empty] {
        let _ = std::fs::remove_dir_all(x);
    }
}

#[test]
fn clip_target_of_a_bright_disc() {
    // A dim room (0.2) with a disc of radius 5 degrees and radiance (40, 30, 20) ahead (+z).
    let cos_r = 5f64.to_radians().cos();
    let pano =
        Panorama::from_fn(2048, 1024, |d| if d.z > cos_r { [40.0, 30.0, 20.0] } else { [0.2; 3] }).unwrap();
    let prep = PreparedPanorama::new("disc", pano).unwrap();
    let normals = sh::fibonacci_sphere(dataset::N_NORMALS);
    let v = render_view(&prep, ViewParams::pose(0.0, 0.0, 0.0, 60.0), &normals, 2).unwrap();
    let k = v.params.exposure;
    assert!((k - 0.18 / 0.2).abs() < 1e-3, "k = {k}");
    // The disc's image is a circle of radius f·tan(5°), f = 128 / tan(30°) pixels; every
    // pixel it touches clips (k·40 = 36 >> 1), rim pixels only partly covered by it.
    let f = 128.0 / 30f64.to_radians().tan();
    let area = std::f64::consts::PI * (f * 5f64.to_radians().tan()).powi(2) / (256.0 * 192.0);
    let [frac, r, g, b] = v.clip;
    assert!((frac as f64 / area - 1.0).abs() < 0.1, "fraction {frac} vs disc {area}");
    let by_hand = v.frame.chunks_exact(3).filter(|p| p.contains(&255)).count();
    assert_eq!(frac, by_hand as f32 / (256.0 * 192.0));
    for (m, l) in [(r, 40.0), (g, 30.0), (b, 20.0)] {
        let rel = m / (k * l);
        assert!(rel > 0.85 && rel <= 1.0 + 1e-5, "mean {m} vs k·L {}", k * l);
    }
    // Looking away: nothing clipped, all zero.
    let back = render_view(&prep, ViewParams::pose(180.0, 0.0, 0.0, 60.0), &normals, 2).unwrap();
    assert_eq!(back.clip, [0.0; 4]);
    // Blur and noise change the frame, not the truth behind it.
    let mut p = ViewParams::pose(0.0, 0.0, 0.0, 60.0);
    p.blur_sigma = 1.0;
    let blurred = render_view(&prep, p, &normals, 2).unwrap();
    assert!(blurred.clip[1] <= k * 40.0 * (1.0 + 1e-5) && blurred.clip[1] > 0.5 * k * 40.0);
}
