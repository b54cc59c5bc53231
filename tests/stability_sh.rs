//! Numerical stability of the SH maths on hard inputs (issue 6): extreme HDR suns against the
//! closed-form SH of a disc light, deringing and dominant-light extraction on them, and drift
//! under long chains of rotations including gimbal-lock poses. The figures quoted in
//! docs/robustness.md come from `scripts/robustness_report.sh`, which runs these with
//! `--nocapture` and collects the `REPORT` lines.
use envlight::sh::{self, ShCoefficients, BAND_OF};
use glam::{DVec3, Quat, Vec3};
use std::f64::consts::PI;

/// Closed-form SH of a cap of angular radius `alpha` and radiance `l` centred on +y, plus a
/// uniform floor `floor` over the whole sphere. Zonal coefficients about the cap axis:
/// `z₀ = 2πK₀(1−cosα)`, `z₁ = πK₁ sin²α`, `z₂ = 2πK₂₀ cosα sin²α`, turned into the full set by
/// `c_lm = z_l · sqrt(4π/(2l+1)) · Y_lm(axis)`; the floor adds `floor·sqrt(4π)` to the DC term.
fn analytic_cap_sh(alpha: f64, l: f64, floor: f64) -> [f64; 9] {
    let (s, c) = alpha.sin_cos();
    let k = sh::BASIS_K;
    let z = [2.0 * PI * k[0] * (1.0 - c), PI * k[1] * s * s, 2.0 * PI * k[6] * c * s * s];
    let y = sh::eval_basis_f64(DVec3::Y);
    let mut out = [0.0; 9];
    for i in 0..9 {
        let band = BAND_OF[i];
        out[i] = (l - floor) * z[band] * (4.0 * PI / (2 * band + 1) as f64).sqrt() * y[i];
    }
    out[0] += floor * (4.0 * PI).sqrt();
    out
}

/// An equirect panorama whose top `rows` rows form a polar cap of radiance `sun` over a floor.
/// With `height = 720` one row spans exactly 0.25°, so a 1-row cap is a 0.5° disc and the
/// panorama is exactly piecewise constant: the projection has no discretisation error and what
/// remains is arithmetic.
fn cap_panorama(width: usize, height: usize, rows: usize, sun: f32, floor: f32) -> Vec<f32> {
    let mut px = vec![floor; width * height * 3];
    for v in px[..rows * width * 3].iter_mut() {
        *v = sun;
    }
    px
}

fn rel(a: &[f64; 9], b: &[f64; 9]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

#[test]
fn extreme_suns_match_closed_form_in_f64() {
    let (w, h) = (1440, 720);
    let alpha = 0.25f64.to_radians();
    for sun in [1e2f32, 1e4, 1e6] {
        let pano = cap_panorama(w, h, 1, sun, 1e-6);
        let want = analytic_cap_sh(alpha, sun as f64, 1e-6);
        let got64 = sh::project_equirect(&pano, w, h);
        let got32 = sh::project_equirect_f32(&pano, w, h);
        let e64 = rel(&got64.rgb[0].map(|v| v as f64), &want);
        let e32 = rel(&got32.rgb[0].map(|v| v as f64), &want);
        // The DC term carries the floor: the relative error there is what f32 loses.
        let dc64 = (got64.rgb[0][0] as f64 - want[0]).abs() / want[0];
        let dc32 = (got32.rgb[0][0] as f64 - want[0]).abs() / want[0];
        println!("REPORT extreme_hdr sun={sun:e} f64_rel={e64:.2e} f32_rel={e32:.2e} f64_dc_rel={dc64:.2e} f32_dc_rel={dc32:.2e}");
        assert!(e64 < 1e-6, "f64 projection off by {e64:e} at sun {sun:e}");
        assert!(got64.is_finite());
    }
}

#[test]
fn f32_accumulation_loses_the_floor() {
    // Why f64: with a 1e2 sun, every floor pixel adds ~3e-12 to an accumulator near 2e-3,
    // below half an f32 ulp, so the f32 sum drops the whole floor (~0.2% of the DC term).
    let (w, h) = (1440, 720);
    let pano = cap_panorama(w, h, 1, 1e2, 1e-6);
    let want = analytic_cap_sh(0.25f64.to_radians(), 1e2, 1e-6);
    let dc32 = (sh::project_equirect_f32(&pano, w, h).rgb[0][0] as f64 - want[0]).abs() / want[0];
    let dc64 = (sh::project_equirect(&pano, w, h).rgb[0][0] as f64 - want[0]).abs() / want[0];
    println!("REPORT f32_vs_f64 dc_rel_f32={dc32:.2e} dc_rel_f64={dc64:.2e}");
    assert!(dc32 > 1e-4, "expected f32 to lose the floor, error {dc32:e}");
    assert!(dc64 < 1e-6);
}

/// Rotates the polar-cap SH so the sun sits at `dir`.
fn sun_at(dir: Vec3, sun: f32) -> ShCoefficients {
    let (w, h) = (1440, 720);
    let polar = sh::project_equirect(&cap_panorama(w, h, 1, sun, 1e-6), w, h);
    sh::rotate(&polar, Quat::from_rotation_arc(Vec3::Y, dir))
}

#[test]
fn dering_and_dominant_light_on_extreme_suns() {
    let dirs = [Vec3::Y, Vec3::new(0.3, 0.5, -0.8).normalize(), Vec3::new(-0.9, 0.1, 0.2).normalize()];
    let normals = sh::fibonacci_sphere(4096);
    for sun in [1e2f32, 1e4, 1e6] {
        for &d in &dirs {
            let s = sun_at(d, sun);
            let (dr, cutoff) = sh::dering(&s);
            let worst =
                normals.iter().map(|n| sh::irradiance(&dr, *n).min_element()).fold(f32::MAX, f32::min);
            let exact_min = sh::min_irradiance(&dr).iter().copied().fold(f32::MAX, f32::min);
            let (light, ambient) = sh::dominant_light(&s);
            let err_deg = light.direction.dot(d).clamp(-1.0, 1.0).acos().to_degrees();
            println!(
                "REPORT sun={sun:e} dir={d:?} cutoff={cutoff:.3} min_irr_sampled={worst:.3e} min_irr_exact={exact_min:.3e} light_dir_err_deg={err_deg:.2e}"
            );
            assert!(worst >= 0.0 && exact_min >= 0.0, "negative irradiance after dering");
            assert!(err_deg < 1.0, "dominant light {err_deg}° off");
            assert!(ambient.is_finite() && light.color.is_finite());
        }
    }
}

fn band_norms(x: &ShCoefficients) -> [f64; 3] {
    let mut n = [0.0f64; 3];
    for ch in &x.rgb {
        for (i, v) in ch.iter().enumerate() {
            n[BAND_OF[i]] += (*v as f64).powi(2);
        }
    }
    n.map(f64::sqrt)
}

/// xorshift64: deterministic and dependency-free.
fn rng(seed: u64) -> impl FnMut() -> f32 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        ((s >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }
}

#[test]
fn million_rotations_do_not_drift() {
    let mut r = rng(0x9E37_79B9_7F4A_7C15);
    let mut s = ShCoefficients::zero();
    for v in s.rgb.iter_mut().flatten() {
        *v = r();
    }
    let orig = s;
    let n0 = band_norms(&orig);
    let (mut worst_step, mut worst_total, mut worst_err) = (0.0f64, 0.0f64, 0.0f64);
    let steps = 1_000_000;
    for _ in 0..steps {
        let q = Quat::from_xyzw(r(), r(), r(), r()).normalize();
        for rot in [q, q.inverse()] {
            let before = band_norms(&s);
            s = sh::rotate(&s, rot);
            let after = band_norms(&s);
            for b in 0..3 {
                worst_step = worst_step.max((after[b] - before[b]).abs() / before[b]);
                worst_total = worst_total.max((after[b] - n0[b]).abs() / n0[b]);
            }
        }
        let e = s.to_packed().iter().zip(orig.to_packed()).map(|(a, b)| (a - b).powi(2)).sum::<f32>().sqrt()
            / orig.to_packed().iter().map(|b| b * b).sum::<f32>().sqrt();
        worst_err = worst_err.max(e as f64);
    }
    println!(
        "REPORT rotation_drift steps={steps} pairs max_rel_err={worst_err:.2e} max_step_norm_change={worst_step:.2e} max_norm_change_vs_start={worst_total:.2e}"
    );
    assert!(worst_err < 1e-4, "drift {worst_err:e}");
    assert!(worst_step < 1e-5, "a single rotation changed a band norm by {worst_step:e}");
    // f32 storage rounds every coefficient at every step; over 2e6 steps that random walk is the
    // only source of norm change, and it stays far below the 1e-4 error budget.
    assert!(worst_total < 1e-4, "band norm drifted by {worst_total:e}");
}

#[test]
fn gimbal_lock_poses_rotate_exactly() {
    let mut r = rng(77);
    let mut s = ShCoefficients::zero();
    for v in s.rgb.iter_mut().flatten() {
        *v = r();
    }
    let poses = [
        ("pitch +90", Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2)),
        ("pitch -90", Quat::from_rotation_x(std::f32::consts::FRAC_PI_2)),
        ("yaw 180", Quat::from_rotation_y(std::f32::consts::PI)),
        (
            "yaw 180 pitch 90",
            Quat::from_rotation_y(std::f32::consts::PI) * Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2),
        ),
    ];
    let dirs = sh::fibonacci_sphere(256);
    for (name, q) in poses {
        let rs = sh::rotate(&s, q);
        let worst = dirs
            .iter()
            .map(|w| (sh::radiance(&rs, *w) - sh::radiance(&s, q.inverse() * *w)).abs().max_element())
            .fold(0.0f32, f32::max);
        let back = sh::rotate(&rs, q.inverse());
        let err =
            back.to_packed().iter().zip(s.to_packed()).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        println!("REPORT gimbal pose='{name}' max_pointwise_err={worst:.2e} round_trip_err={err:.2e}");
        assert!(worst < 1e-5 && err < 1e-5, "{name}: {worst:e} / {err:e}");
    }
    // A light straight ahead (+z) under a yaw of 180° ends up behind (−z).
    let ahead = sh::sh_of_directional(Vec3::Z, Vec3::ONE);
    let behind = sh::rotate(&ahead, Quat::from_rotation_y(std::f32::consts::PI));
    let (light, _) = sh::dominant_light(&behind);
    assert!((light.direction - Vec3::NEG_Z).length() < 1e-5);
}
