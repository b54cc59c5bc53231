//! Reflections after a turn (issue #26; `envlight eval-turns --reflections`): what a glossy
//! virtual object would reflect, from the probe's radiance against the truth and against the SH
//! estimate an app gets without the probe's radiance.
//!
//! # Radiances, in the last frame's units
//! At every pixel direction of the panorama of the turn's last room (1024 × 512 for
//! `../shared/hdri`), as the judge queries them:
//! * **truth**: `k · L(d)`, `k` the last frame's true exposure;
//! * **probe**: [`envlight::probe::radiance::RadianceField::sample`], bilinear, the code behind
//!   `envlight_estimator_radiance` (and, for comparison, the texel itself: `nearest`);
//! * **SH**: `max(0, Σ c_i Y_i(d))` of the world SH the estimator returns after that frame (the
//!   probe's, deringed): the radiance an app without this issue would reflect.
//!
//! Each is box-averaged to 256 × 128 (1.4° pixels), exactly, from the panorama's pixels.
//!
//! # Scores
//! * **Glossy reflection** `R_n(ω) = Σ_d L(d) max(0, d·ω)^n Ω_d / Σ_d max(0, d·ω)^n Ω_d` for
//!   `n` = 8 and 64 (Phong lobes of about 20° and 7° standard deviation), over the 128 × 64 box
//!   average of the radiance (2.8° pixels, `Ω_d` their exact solid angles), at [`LOBE_DIRECTIONS`]
//!   Fibonacci directions `ω`. The discrete normalisation makes a uniform room exact; against
//!   the same integral over 256 × 128 pixels the quadrature differs by under 1% (tests). Then
//!   [`crate::eval::nrmse`] and [`crate::eval::si_nrmse`] of the estimate's `R_n` against the
//!   truth's over the directions × RGB.
//! * **Seen radiance**: the median over the 256 × 128 pixels the turn has seen (the pixel's
//!   direction inside some frame's field of view) of `|ln(lum(estimate) / lum(truth))|`, both
//!   floored at 10⁻³ × the truth's mean luminance.

use glam::{Quat, Vec3};
use image::{Rgb, RgbImage};
use serde::Serialize;

use super::Turn;
use crate::dataset::{FRAME_H, FRAME_W};
use crate::eval::{nrmse, si_nrmse};
use crate::panorama::Panorama;
use envlight::colour::{linear_to_display, luminance};
use envlight::error::Error;
use envlight::probe::radiance::{Interpolation, RadianceField};
use envlight::sh::{self, ShCoefficients};

/// Width of the radiance maps scored (and pictured): 256 × 128.
pub const MAP_W: usize = 256;
/// Width of the source grid of the lobe integrals: 128 × 64.
pub const LOBE_SOURCE_W: usize = 128;
/// Directions at which the reflected radiance is compared.
pub const LOBE_DIRECTIONS: usize = 2048;
/// The Phong exponents of the glossy lobes.
pub const LOBE_EXPONENTS: [i32; 2] = [8, 64];
/// Luminance floor of the seen-radiance score, in units of the truth's mean luminance.
const LN_FLOOR: f32 = 1e-3;

/// The four radiance maps of one turn (module docs), `MAP_W × MAP_W/2`, row 0 = top.
#[derive(Clone, Debug)]
pub struct Radiances {
    pub truth: Vec<[f32; 3]>,
    pub probe: Vec<[f32; 3]>,
    pub nearest: Vec<[f32; 3]>,
    pub sh: Vec<[f32; 3]>,
}

/// `pano` × `k`, the probe's field and the SH's radiance at the panorama's pixel directions,
/// box-averaged to `MAP_W` (module docs). `InvalidSize` for a panorama whose width is not a
/// multiple of `MAP_W`.
pub fn radiances(
    pano: &Panorama,
    k: f32,
    field: &RadianceField,
    sh_world: &ShCoefficients,
) -> Result<Radiances, Error> {
    let (w, h) = (pano.width, pano.height);
    if w % MAP_W != 0 || h * 2 != w {
        return Err(Error::invalid_size(format!(
            "reflections need a 2:1 panorama a multiple of {MAP_W} wide"
        )));
    }
    let f = w / MAP_W;
    let cells = MAP_W * MAP_W / 2;
    let mut out = Radiances {
        truth: vec![[0.0; 3]; cells],
        probe: vec![[0.0; 3]; cells],
        nearest: vec![[0.0; 3]; cells],
        sh: vec![[0.0; 3]; cells],
    };
    let inv = 1.0 / (f * f) as f32;
    for y in 0..h {
        let v = (y as f64 + 0.5) / h as f64;
        for x in 0..w {
            let d = sh::equirect_direction((x as f64 + 0.5) / w as f64, v).as_vec3();
            let c = (y / f) * MAP_W + x / f;
            let t = pano.pixel(x, y).map(|v| v * k);
            let p = field.sample(d, Interpolation::Bilinear);
            let n = field.sample(d, Interpolation::Nearest);
            let s = sh::radiance(sh_world, d).max(Vec3::ZERO).to_array();
            for (acc, v) in
                [(&mut out.truth, t), (&mut out.probe, p), (&mut out.nearest, n), (&mut out.sh, s)]
            {
                for ch in 0..3 {
                    acc[c][ch] += v[ch] * inv;
                }
            }
        }
    }
    Ok(out)
}

/// The radiances of `turn` after its last frame (module docs): `room` its last room, `probe` the
/// probe after that frame and `estimate` its estimate.
pub fn radiances_after(
    turn: &Turn,
    room: &crate::dataset::PreparedPanorama,
    probe: &mut envlight::probe::WorldProbe,
    estimate: &envlight::probe::ProbeEstimate,
) -> Result<Radiances, Error> {
    let k = turn.frames.last().map_or(1.0, |f| f.exposure);
    // The world SH the estimator returns: the probe's, deringed.
    let sh_world = sh::dering(&estimate.sh_world).0;
    radiances(&room.pano, k, probe.radiance_field()?, &sh_world)
}

/// The directions of the centres of a `w × w/2` equirect grid and their exact solid angles.
fn grid(w: usize) -> Vec<(Vec3, f32)> {
    let h = w / 2;
    (0..h)
        .flat_map(|y| {
            let omega = sh::equirect_pixel_solid_angle(y, w, h) as f32;
            (0..w).map(move |x| {
                let d = sh::equirect_direction((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
                (d.as_vec3(), omega)
            })
        })
        .collect()
}

/// 2 × 2 box average of a `w × w/2` map.
fn halve(map: &[[f32; 3]], w: usize) -> Vec<[f32; 3]> {
    let (hw, hh) = (w / 2, w / 4);
    (0..hh * hw)
        .map(|i| {
            let (x, y) = (2 * (i % hw), 2 * (i / hw));
            let at = |dx: usize, dy: usize| map[(y + dy) * w + x + dx];
            let (a, b, c, d) = (at(0, 0), at(1, 0), at(0, 1), at(1, 1));
            std::array::from_fn(|ch| 0.25 * (a[ch] + b[ch] + c[ch] + d[ch]))
        })
        .collect()
}

/// The glossy reflections `R_n` (module docs) of each map of `maps` (`source_w × source_w/2`)
/// at `directions`, for every exponent of `LOBE_EXPONENTS`: `[exponent][map][direction]`.
pub fn glossy(maps: &[&[[f32; 3]]], source_w: usize, directions: &[Vec3]) -> Vec<Vec<Vec<[f32; 3]>>> {
    let sources = grid(source_w);
    LOBE_EXPONENTS
        .iter()
        .map(|&n| {
            let mut out = vec![Vec::with_capacity(directions.len()); maps.len()];
            for &w in directions {
                let mut acc = vec![[0.0f64; 3]; maps.len()];
                let mut total = 0.0f64;
                for (j, &(d, omega)) in sources.iter().enumerate() {
                    let c = d.dot(w);
                    if c <= 0.0 {
                        continue;
                    }
                    let k = (c.powi(n) * omega) as f64;
                    total += k;
                    for (a, m) in acc.iter_mut().zip(maps) {
                        for ch in 0..3 {
                            a[ch] += k * m[j][ch] as f64;
                        }
                    }
                }
                for (o, a) in out.iter_mut().zip(&acc) {
                    o.push(a.map(|v| (v / total) as f32));
                }
            }
            out
        })
        .collect()
}

/// One estimate's scores (module docs): glossy reflection nrmse and si_nrmse for each exponent,
/// and the seen radiance's median |ln error|.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LobeScores {
    pub nrmse: [f64; 2],
    pub si_nrmse: [f64; 2],
    pub ln_seen: f64,
}

/// The scores of one turn: the probe (bilinear), the probe's texels (nearest), the SH, and where
/// the probe's error is: the probe where the turn saw with the truth elsewhere (`probe_seen`), and
/// the truth where it saw with the probe elsewhere (`probe_unseen`).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ReflectionScores {
    pub probe: LobeScores,
    pub nearest: LobeScores,
    pub sh: LobeScores,
    pub probe_seen: LobeScores,
    pub probe_unseen: LobeScores,
    /// Share of the sphere the turn has seen.
    pub seen_share: f64,
}

/// True when direction `d` is inside the field of view of a frame of orientation `q`.
fn in_frame(q: Quat, d: Vec3, half_w: f32, half_h: f32) -> bool {
    let c = q.inverse() * d;
    c.z > 0.0 && c.x.abs() <= half_w * c.z && c.y.abs() <= half_h * c.z
}

/// Which pixels of the `MAP_W` grid the turn has seen.
pub fn seen(turn: &Turn, hfov_deg: f32) -> Vec<bool> {
    let half_w = (0.5 * hfov_deg.to_radians()).tan();
    let half_h = half_w * FRAME_H as f32 / FRAME_W as f32;
    grid(MAP_W).iter().map(|&(d, _)| turn.frames.iter().any(|f| in_frame(f.q, d, half_w, half_h))).collect()
}

/// Median |ln luminance ratio| of `estimate` against `truth` over the `seen` pixels.
fn ln_seen(estimate: &[[f32; 3]], truth: &[[f32; 3]], seen: &[bool]) -> f64 {
    let mean = truth.iter().map(|v| luminance(*v)).sum::<f32>() / truth.len() as f32;
    let floor = (LN_FLOOR * mean).max(f32::MIN_POSITIVE);
    let mut e: Vec<f64> = estimate
        .iter()
        .zip(truth)
        .zip(seen)
        .filter(|(_, &s)| s)
        .map(|((a, b), _)| (luminance(*a).max(floor) / luminance(*b).max(floor)).ln().abs() as f64)
        .collect();
    if e.is_empty() {
        return f64::NAN;
    }
    let mid = e.len() / 2;
    *e.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The scores of one turn's radiances (module docs).
pub fn score(r: &Radiances, seen: &[bool]) -> ReflectionScores {
    let mix = |inside: &[[f32; 3]], outside: &[[f32; 3]]| -> Vec<[f32; 3]> {
        seen.iter().zip(inside.iter().zip(outside)).map(|(&s, (a, b))| if s { *a } else { *b }).collect()
    };
    let (seen_part, unseen_part) = (mix(&r.probe, &r.truth), mix(&r.truth, &r.probe));
    let small: Vec<Vec<[f32; 3]>> = [&r.truth, &r.probe, &r.nearest, &r.sh, &seen_part, &unseen_part]
        .iter()
        .map(|m| halve(m, MAP_W))
        .collect();
    let refs: Vec<&[[f32; 3]]> = small.iter().map(|m| m.as_slice()).collect();
    let lobes = glossy(&refs, LOBE_SOURCE_W, &sh::fibonacci_sphere(LOBE_DIRECTIONS));
    let of = |k: usize, map: &[[f32; 3]]| LobeScores {
        nrmse: [0, 1].map(|e| nrmse(&lobes[e][k], &lobes[e][0])),
        si_nrmse: [0, 1].map(|e| si_nrmse(&lobes[e][k], &lobes[e][0])),
        ln_seen: ln_seen(map, &r.truth, seen),
    };
    ReflectionScores {
        probe: of(1, &r.probe),
        nearest: of(2, &r.nearest),
        sh: of(3, &r.sh),
        probe_seen: of(4, &seen_part),
        probe_unseen: of(5, &unseen_part),
        seen_share: seen.iter().filter(|&&s| s).count() as f64 / seen.len() as f64,
    }
}

/// The picture (README, "Reflections"): truth, the probe's radiance and the SH's, side by side at
/// 256 × 128, in the last frame's units and sRGB-encoded like a frame (top row), and 4 stops
/// darker (bottom row), so that the lights show.
pub fn picture(r: &Radiances) -> RgbImage {
    let (w, h) = (MAP_W, MAP_W / 2);
    let mut img = RgbImage::new(3 * w as u32 + 8, 2 * h as u32 + 4);
    img.pixels_mut().for_each(|p| *p = Rgb([255, 255, 255]));
    for (col, map) in [&r.truth, &r.probe, &r.sh].into_iter().enumerate() {
        for (row, gain) in [1.0f32, 1.0 / 16.0].into_iter().enumerate() {
            for (i, v) in map.iter().enumerate() {
                let (x, y) = (col * (w + 4) + i % w, row * (h + 4) + i / w);
                img.put_pixel(x as u32, y as u32, Rgb(v.map(|c| linear_to_display(c * gain))));
            }
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lobes_of_a_uniform_room_are_exact_and_of_a_small_light_match_the_closed_form() {
        let dirs = sh::fibonacci_sphere(64);
        let uniform = vec![[0.5f32, 1.0, 2.0]; LOBE_SOURCE_W * LOBE_SOURCE_W / 2];
        for lobe in glossy(&[&uniform], LOBE_SOURCE_W, &dirs) {
            for v in &lobe[0] {
                assert!((v[0] - 0.5).abs() < 1e-5 && (v[2] - 2.0).abs() < 1e-5, "{v:?}");
            }
        }
        // One bright pixel of solid angle Ω at d0: R_n(ω) = L Ω (ω·d0)^n (n + 1) / 2π.
        let (d0, omega) = grid(LOBE_SOURCE_W)[40 * LOBE_SOURCE_W + 17];
        let mut spot = vec![[0.0f32; 3]; LOBE_SOURCE_W * LOBE_SOURCE_W / 2];
        spot[40 * LOBE_SOURCE_W + 17] = [1000.0; 3];
        let near: Vec<Vec3> =
            (0..20).map(|i| (d0 + 0.01 * i as f32 * d0.any_orthonormal_vector()).normalize()).collect();
        for (lobe, &n) in glossy(&[&spot], LOBE_SOURCE_W, &near).iter().zip(&LOBE_EXPONENTS) {
            for (v, w) in lobe[0].iter().zip(&near) {
                let want = 1000.0 * omega * w.dot(d0).powi(n) * (n + 1) as f32 / std::f32::consts::TAU;
                assert!((v[0] / want - 1.0).abs() < 0.01, "n {n}: {} vs {want}", v[0]);
            }
        }
    }

    #[test]
    fn the_lobe_quadrature_barely_depends_on_its_grid() {
        // A room with a sharp light: the 128 × 64 grid against 256 × 128.
        let map = |w: usize| -> Vec<[f32; 3]> {
            let light = Vec3::new(0.4, 0.5, -0.77).normalize();
            grid(w)
                .iter()
                .map(|(d, _)| {
                    let v = 0.2 + 0.1 * d.x + if d.dot(light) > 0.999 { 2000.0 } else { 0.0 };
                    [v, v, v]
                })
                .collect()
        };
        let (fine, coarse) = (map(2 * LOBE_SOURCE_W), halve(&map(2 * LOBE_SOURCE_W), 2 * LOBE_SOURCE_W));
        let _ = map(LOBE_SOURCE_W);
        let dirs = sh::fibonacci_sphere(512);
        let a = glossy(&[&fine], 2 * LOBE_SOURCE_W, &dirs);
        let b = glossy(&[&coarse], LOBE_SOURCE_W, &dirs);
        for e in 0..2 {
            let err = nrmse(&b[e][0], &a[e][0]);
            eprintln!("n = {}: 128 x 64 against 256 x 128: nrmse {err:.4}", LOBE_EXPONENTS[e]);
            assert!(err < 0.01, "{err}");
        }
    }
}
