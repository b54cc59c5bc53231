//! Scores of head turns: per-frame nrmse of the fused and single-frame estimates in each
//! frame's camera and exposure, world jitter, exposure-ratio error, and the tables of the README.
//!
//! * **nrmse / si_nrmse** — [`crate::eval::nrmse`] and [`crate::eval::si_nrmse`] of the
//!   camera-space irradiance at the 512 normals against the exact ground truth × `k_i`.
//! * **world jitter** — over the second half of a turn, each frame's world-space irradiance at
//!   512 fixed world normals against the mean over those frames: the median over frames of the
//!   nrmse (and of the si_nrmse) to that mean. Meaningful at locked exposure, where the frames
//!   share units.
//! * **exposure error** — `|ln e_i − ln(k_i / k_r)|`, `e_i` the probe's exposure and `k_r` the
//!   true exposure of the frame its map started from; **white-balance error** — the same for
//!   the probe's white balance against the camera's gains, in the red/green and blue/green
//!   ratios (the larger of the two), medians over every frame of every turn.
//! * **last frame** ([`LastFrame`]) — issue #23's terms: ln-scale (ln of the estimate's mean
//!   irradiance luminance over the truth's), its absolute value, the 80th percentile of nrmse
//!   and the chroma angle ([`crate::eval::chroma_deg`]; against the truth in the frame's
//!   white balance).
//! * Summaries are medians over turns at frames 1, 8, 16 and 48 (1-based), with the ratio of the
//!   fused median to the single-frame median.

use glam::Vec3;
use serde::Serialize;

use super::{FusedFrame, Turn};
use crate::eval::{best_scale, chroma_deg, goes_negative, nrmse, quantile, sh_irradiance, si_nrmse, Stats};
use envlight::colour::luminance;
use envlight::probe::clip::ClipRule;
use envlight::probe::ExposureSource;
use envlight::sh::{self, ShCoefficients};

/// Frames (1-based) at which the tables report.
pub const CHECKPOINTS: [usize; 4] = [1, 8, 16, 48];

/// World jitter of one turn.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Jitter {
    pub fused: f64,
    pub fused_si: f64,
    pub single: f64,
    pub single_si: f64,
}

/// Every per-frame score of one turn under one variant.
#[derive(Clone, Debug, Serialize)]
pub struct TurnScores {
    pub panorama: String,
    pub spec: String,
    pub variant: String,
    pub fused: Vec<f64>,
    pub fused_si: Vec<f64>,
    pub single: Vec<f64>,
    pub single_si: Vec<f64>,
    /// ln of the best scale of the estimate onto the truth: > 0 when the estimate is too dark.
    pub fused_ln_scale: Vec<f64>,
    pub single_ln_scale: Vec<f64>,
    /// ln of the ratio of mean irradiance luminance over the normals (the total light), truth
    /// over estimate.
    pub fused_ln_energy: Vec<f64>,
    pub single_ln_energy: Vec<f64>,
    /// [`crate::eval::chroma_deg`]: the angle between the mean RGB irradiances of the estimate
    /// and of the truth (in the frame's white balance).
    pub fused_chroma: Vec<f64>,
    pub single_chroma: Vec<f64>,
    pub coverage: Vec<f32>,
    /// Per frame: the share of the frame's samples that were clipped, and the probe's luminous
    /// energies (map units, [`envlight::probe::ProbeEnergies`]).
    pub clipped_share: Vec<f32>,
    pub energies: Vec<[f32; 5]>,
    /// Per frame: texels compared with the map and the median |ln ratio| over them (the
    /// scene-change evidence, [`envlight::probe::map::Overlap`]).
    pub compared: Vec<usize>,
    pub spread: Vec<f32>,
    pub restarts: Vec<usize>,
    pub held: usize,
    /// Frames whose fused estimate has negative irradiance somewhere.
    pub negative: usize,
    pub exposure_error: Vec<f32>,
    /// `max(|ln w_R/w_G − ln t_R/t_G|, |ln w_B/w_G − ln t_B/t_G|)`: `w` the probe's white
    /// balance, `t` the camera's gains over those of the frame its map started from.
    pub white_balance_error: Vec<f32>,
    pub jitter: Jitter,
    /// Per frame: the CNN ran (the probe's schedule, `envlight::probe::schedule`).
    pub cnn: Vec<bool>,
    /// Per frame: the probe's frames merged since its last restart.
    pub frames_fused: Vec<u32>,
    /// Per frame: the probe tracked it (`envlight::probe::track`) instead of fusing it in full.
    pub tracked: Vec<bool>,
    /// Reflections after the last frame (`--reflections`, [`super::reflect`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reflections: Option<super::reflect::ReflectionScores>,
}

/// Scores one turn.
pub fn score_turn(turn: &Turn, variant: &str, fused: &[FusedFrame]) -> TurnScores {
    let normals = sh::fibonacci_sphere(crate::dataset::N_NORMALS);
    let mut s = TurnScores {
        panorama: turn.panorama.clone(),
        spec: turn.spec.name.clone(),
        variant: variant.to_string(),
        fused: Vec::new(),
        fused_si: Vec::new(),
        single: Vec::new(),
        single_si: Vec::new(),
        fused_ln_scale: Vec::new(),
        single_ln_scale: Vec::new(),
        fused_ln_energy: Vec::new(),
        single_ln_energy: Vec::new(),
        fused_chroma: Vec::new(),
        single_chroma: Vec::new(),
        coverage: Vec::new(),
        clipped_share: Vec::new(),
        energies: Vec::new(),
        compared: Vec::new(),
        spread: Vec::new(),
        restarts: Vec::new(),
        held: 0,
        negative: 0,
        exposure_error: Vec::new(),
        white_balance_error: Vec::new(),
        jitter: Jitter { fused: 0.0, fused_si: 0.0, single: 0.0, single_si: 0.0 },
        cnn: fused.iter().map(|f| f.cnn.is_some()).collect(),
        frames_fused: fused.iter().map(|f| f.estimate.frames_fused).collect(),
        tracked: fused.iter().map(|f| f.tracked).collect(),
        reflections: None,
    };
    let mut k_ref = turn.frames.first().map_or(1.0, |f| f.exposure);
    let mut g_ref = turn.frames.first().map_or([1.0; 3], |f| f.gains);
    for (i, (f, out)) in turn.frames.iter().zip(fused).enumerate() {
        let (ef, es) = (sh_irradiance(&out.camera, &normals), sh_irradiance(&f.single, &normals));
        s.fused.push(nrmse(&ef, &f.gt_irr));
        s.fused_si.push(si_nrmse(&ef, &f.gt_irr));
        s.single.push(nrmse(&es, &f.gt_irr));
        s.single_si.push(si_nrmse(&es, &f.gt_irr));
        s.fused_ln_scale.push(best_scale(&ef, &f.gt_irr).ln());
        s.single_ln_scale.push(best_scale(&es, &f.gt_irr).ln());
        s.fused_ln_energy.push((mean_luminance(&f.gt_irr) / mean_luminance(&ef)).ln());
        s.single_ln_energy.push((mean_luminance(&f.gt_irr) / mean_luminance(&es)).ln());
        s.fused_chroma.push(chroma_deg(&ef, &f.gt_irr));
        s.single_chroma.push(chroma_deg(&es, &f.gt_irr));
        s.coverage.push(out.estimate.coverage);
        s.clipped_share.push(out.estimate.clipped_share);
        let en = out.estimate.energies;
        s.energies.push([en.prior, en.read, en.hidden, en.saturated_sr, en.estimate]);
        s.compared.push(out.estimate.overlap.compared);
        s.spread.push(out.estimate.overlap.spread);
        s.negative += usize::from(goes_negative(&out.camera));
        s.held += usize::from(out.estimate.held);
        if out.estimate.restarted {
            s.restarts.push(i);
        }
        if out.estimate.exposure_source == ExposureSource::Reference {
            k_ref = f.exposure;
            g_ref = f.gains;
        }
        s.exposure_error.push((out.estimate.exposure.ln() - (f.exposure / k_ref).ln()).abs());
        let w = out.estimate.white_balance;
        let ln_ratio = |g: [f32; 3], c: usize| (g[c] / g[1]).ln();
        let t: [f32; 3] = std::array::from_fn(|c| f.gains[c] / g_ref[c]);
        s.white_balance_error
            .push([0, 2].map(|c| (ln_ratio(w, c) - ln_ratio(t, c)).abs()).into_iter().fold(0.0, f32::max));
    }
    s.jitter = world_jitter(turn, fused, &normals);
    s
}

fn mean_luminance(e: &[[f32; 3]]) -> f64 {
    e.iter().map(|v| f64::from(luminance(*v))).sum::<f64>() / e.len().max(1) as f64
}

/// World jitter over the second half of the turn (module docs).
fn world_jitter(turn: &Turn, fused: &[FusedFrame], normals: &[Vec3]) -> Jitter {
    let half = turn.frames.len() / 2;
    let world = |pick: &dyn Fn(usize) -> ShCoefficients| -> (f64, f64) {
        let e: Vec<Vec<[f32; 3]>> = (half..turn.frames.len())
            .map(|i| sh_irradiance(&sh::rotate(&pick(i), turn.frames[i].q), normals))
            .collect();
        let n = e.len().max(1) as f32;
        let mean: Vec<[f32; 3]> = (0..normals.len())
            .map(|j| std::array::from_fn(|c| e.iter().map(|x| x[j][c]).sum::<f32>() / n))
            .collect();
        let a = Stats::of(e.iter().map(|x| nrmse(x, &mean))).median;
        let b = Stats::of(e.iter().map(|x| si_nrmse(x, &mean))).median;
        (a, b)
    };
    let (fused_j, fused_si) = world(&|i| fused[i].camera);
    let (single_j, single_si) = world(&|i| turn.frames[i].single);
    Jitter { fused: fused_j, fused_si, single: single_j, single_si }
}

/// One row of a summary: medians over turns at the checkpoints.
#[derive(Clone, Debug, Serialize)]
pub struct SpecSummary {
    pub variant: String,
    pub spec: String,
    pub turns: usize,
    /// `(frame, median fused, median single, fused / single)` per checkpoint.
    pub at: Vec<(usize, f64, f64, f64)>,
    pub si_at_last: (f64, f64),
    pub jitter: Jitter,
    pub coverage_last: f64,
    pub restarts_per_turn: f64,
    pub held_per_turn: f64,
    pub negative: usize,
    pub exposure_error_median: f64,
    /// Share of the frames on which the CNN ran.
    pub cnn_share: f64,
    /// Share of the frames the probe tracked (`envlight::probe::track`).
    pub tracked_share: f64,
    pub white_balance_error_median: f64,
    /// The last frame in the terms (fused, single).
    pub last: LastFrame,
}

/// The scores at the last frame of a turn as issue #23 states them: medians over turns of
/// nrmse, si_nrmse, ln-scale (ln of the estimate's mean irradiance luminance over the truth's),
/// its absolute value and the chroma angle, and the 80th percentile of nrmse; each `(fused,
/// single)`.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LastFrame {
    pub nrmse: (f64, f64),
    pub si_nrmse: (f64, f64),
    pub ln_scale: (f64, f64),
    pub abs_ln_scale: (f64, f64),
    pub nrmse_p80: (f64, f64),
    pub chroma_deg: (f64, f64),
}

/// Summarises the turns of one (variant, spec).
pub fn summarise(scores: &[&TurnScores]) -> Option<SpecSummary> {
    let first = scores.first()?;
    let frames = first.fused.len();
    let med = |f: &dyn Fn(&TurnScores) -> f64| Stats::of(scores.iter().map(|s| f(s))).median;
    let at = CHECKPOINTS
        .iter()
        .filter(|&&c| c <= frames)
        .map(|&c| {
            let (a, b) = (med(&|s| s.fused[c - 1]), med(&|s| s.single[c - 1]));
            (c, a, b, a / b)
        })
        .collect();
    Some(SpecSummary {
        variant: first.variant.clone(),
        spec: first.spec.clone(),
        turns: scores.len(),
        at,
        si_at_last: (med(&|s| s.fused_si[frames - 1]), med(&|s| s.single_si[frames - 1])),
        jitter: Jitter {
            fused: med(&|s| s.jitter.fused),
            fused_si: med(&|s| s.jitter.fused_si),
            single: med(&|s| s.jitter.single),
            single_si: med(&|s| s.jitter.single_si),
        },
        coverage_last: med(&|s| s.coverage[frames - 1] as f64),
        restarts_per_turn: scores.iter().map(|s| s.restarts.len()).sum::<usize>() as f64
            / scores.len() as f64,
        held_per_turn: scores.iter().map(|s| s.held).sum::<usize>() as f64 / scores.len() as f64,
        negative: scores.iter().map(|s| s.negative).sum(),
        exposure_error_median: Stats::of(
            scores.iter().flat_map(|s| s.exposure_error.iter().map(|&e| e as f64)),
        )
        .median,
        cnn_share: scores.iter().flat_map(|s| &s.cnn).filter(|&&c| c).count() as f64
            / scores.iter().map(|s| s.cnn.len()).sum::<usize>().max(1) as f64,
        tracked_share: scores.iter().flat_map(|s| &s.tracked).filter(|&&c| c).count() as f64
            / scores.iter().map(|s| s.tracked.len()).sum::<usize>().max(1) as f64,
        white_balance_error_median: Stats::of(
            scores.iter().flat_map(|s| s.white_balance_error.iter().map(|&e| e as f64)),
        )
        .median,
        last: last_frame(scores, frames - 1),
    })
}

/// [`LastFrame`] at frame index `i`.
fn last_frame(scores: &[&TurnScores], i: usize) -> LastFrame {
    type Column = fn(&TurnScores) -> &Vec<f64>;
    let med = |v: Column, g: fn(f64) -> f64| Stats::of(scores.iter().map(|s| g(v(s)[i]))).median;
    let same = |x| x;
    let p80 = |v: Column| {
        let mut x: Vec<f64> = scores.iter().map(|s| v(s)[i]).collect();
        x.sort_by(f64::total_cmp);
        quantile(&x, 0.8)
    };
    let (fused, single): (Column, Column) = (|s| &s.fused, |s| &s.single);
    let (fused_e, single_e): (Column, Column) = (|s| &s.fused_ln_energy, |s| &s.single_ln_energy);
    LastFrame {
        nrmse: (med(fused, same), med(single, same)),
        si_nrmse: (med(|s| &s.fused_si, same), med(|s| &s.single_si, same)),
        // ln_energy is ln(truth / estimate): the scale is its negative.
        ln_scale: (med(fused_e, |x| -x), med(single_e, |x| -x)),
        abs_ln_scale: (med(fused_e, f64::abs), med(single_e, f64::abs)),
        nrmse_p80: (p80(fused), p80(single)),
        chroma_deg: (med(|s| &s.fused_chroma, same), med(|s| &s.single_chroma, same)),
    }
}

/// The table of issue #23's terms at the last frame ([`LastFrame`]): one row per (variant, spec).
pub fn last_frame_markdown(summaries: &[SpecSummary]) -> String {
    let mut out = String::from(
        "| variant | turn | nrmse fused / single | si fused / single | ln-scale fused / single | \
         abs ln-scale fused / single | 80th pct nrmse fused / single | chroma fused / single | wb err |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for s in summaries {
        let l = &s.last;
        let pair = |p: (f64, f64), d: usize| format!(" {:.d$} / {:.d$} |", p.0, p.1);
        out.push_str(&format!("| {} | {} |", s.variant, s.spec));
        for (p, d) in [(l.nrmse, 3), (l.si_nrmse, 3), (l.ln_scale, 2), (l.abs_ln_scale, 2), (l.nrmse_p80, 3)]
        {
            out.push_str(&pair(p, d));
        }
        out.push_str(&format!(
            " {:.1}° / {:.1}° | {:.3} |\n",
            l.chroma_deg.0, l.chroma_deg.1, s.white_balance_error_median
        ));
    }
    out
}

/// The README table: one row per (variant, spec).
pub fn markdown(summaries: &[SpecSummary]) -> String {
    let mut out = String::new();
    let cps: Vec<usize> = summaries.first().map(|s| s.at.iter().map(|a| a.0).collect()).unwrap_or_default();
    out.push_str("| variant | turn | n |");
    for c in &cps {
        out.push_str(&format!(" {c} fr: fused / single |"));
    }
    out.push_str(" ratio @last | si @last fused / single | coverage | restarts | jitter fused (si) | jitter single (si) | exp. err | neg | CNN | tracked |\n|---|---|---|");
    for _ in &cps {
        out.push_str("---|");
    }
    out.push_str("---|---|---|---|---|---|---|---|---|---|\n");
    for s in summaries {
        out.push_str(&format!("| {} | {} | {} |", s.variant, s.spec, s.turns));
        for a in &s.at {
            out.push_str(&format!(" {:.3} / {:.3} |", a.1, a.2));
        }
        let last = s.at.last().map_or(f64::NAN, |a| a.3);
        out.push_str(&format!(
            " **{:.2}×** | {:.3} / {:.3} | {:.2} | {:.2} | {:.3} ({:.3}) | {:.3} ({:.3}) | {:.3} | {} | {:.0}% | {:.0}% |\n",
            last,
            s.si_at_last.0,
            s.si_at_last.1,
            s.coverage_last,
            s.restarts_per_turn,
            s.jitter.fused,
            s.jitter.fused_si,
            s.jitter.single,
            s.jitter.single_si,
            s.exposure_error_median,
            s.negative,
            100.0 * s.cnn_share,
            100.0 * s.tracked_share
        ));
    }
    out
}

/// One clipped frame of the clip-rule study.
#[derive(Clone, Debug, Serialize)]
pub struct ClipSample {
    pub panorama: String,
    pub spec: String,
    pub frame: usize,
    /// Clipped share of the frame and the oracle mean clipped luminance (frame units).
    pub share: f32,
    pub oracle: f32,
    /// Shares of pixels at or above codes 128, 186, 225 (largest channel).
    pub tail: [f32; 3],
    /// 4-connected components of clipped cells on the working grid, and the largest one's share
    /// of the clipped cells.
    pub blobs: usize,
    pub largest: f32,
    /// Luminance of the CNN's DC coefficient and of the frame's mean (linear, frame units).
    pub cnn_dc: f32,
    pub mean: f32,
    /// The frame's true exposure (linear pixel = panorama radiance × exposure).
    pub exposure: f32,
}

/// The study samples of every frame of `turn` with clipped pixels.
pub fn clip_samples(turn: &Turn) -> Vec<ClipSample> {
    let lut = envlight::colour::srgb8_to_linear_table();
    let (w, h) = (super::WORK_W as usize, super::WORK_H as usize);
    turn.frames
        .iter()
        .enumerate()
        .filter_map(|(i, f)| {
            let (n, c) =
                f.cells.iter().fold((0u32, 0u32), |(n, c), cell| (n + cell.samples, c + cell.clipped));
            let r = f.oracle_clip?;
            if c == 0 || n == 0 {
                return None;
            }
            let (blobs, largest) =
                components(&f.cells.iter().map(|c| c.clipped > 0).collect::<Vec<_>>(), w, h);
            let plane = w * h;
            let mean = (0..plane)
                .map(|p| {
                    luminance(std::array::from_fn(|ch| {
                        lut[((f.input[ch * plane + p] * 255.0).round() as usize).min(255)]
                    }))
                })
                .sum::<f32>()
                / plane as f32;
            Some(ClipSample {
                panorama: turn.panorama.clone(),
                spec: turn.spec.name.clone(),
                frame: i,
                share: c as f32 / n as f32,
                oracle: luminance(r),
                tail: f.tail,
                blobs,
                largest,
                cnn_dc: luminance(f.cnn_raw.dc()),
                mean,
                exposure: f.exposure,
            })
        })
        .collect()
}

/// 4-connected components of the set cells of a `w × h` grid: (count, largest / all set).
fn components(set: &[bool], w: usize, h: usize) -> (usize, f32) {
    let mut seen = vec![false; set.len()];
    let (mut count, mut largest, mut total) = (0usize, 0usize, 0usize);
    let mut stack = Vec::new();
    for start in 0..set.len() {
        if !set[start] || seen[start] {
            continue;
        }
        count += 1;
        let mut size = 0;
        seen[start] = true;
        stack.push(start);
        while let Some(p) = stack.pop() {
            size += 1;
            let (x, y) = (p % w, p / w);
            let mut visit = |q: usize| {
                if set[q] && !seen[q] {
                    seen[q] = true;
                    stack.push(q);
                }
            };
            if x > 0 {
                visit(p - 1);
            }
            if x + 1 < w {
                visit(p + 1);
            }
            if y > 0 {
                visit(p - w);
            }
            if y + 1 < h {
                visit(p + w);
            }
        }
        largest = largest.max(size);
        total += size;
    }
    (count, if total > 0 { largest as f32 / total as f32 } else { 0.0 })
}

/// Least-squares fit of `ln R = ln a + b ln f` (the area rule) and the residual standard
/// deviation in ln units.
pub fn fit_clip_rule(samples: &[ClipSample]) -> Option<(ClipRule, f64)> {
    let pts: Vec<(f64, f64)> = samples
        .iter()
        .filter(|s| s.share > 0.0 && s.oracle > 0.0)
        .map(|s| ((s.share as f64).ln(), (s.oracle as f64).ln()))
        .collect();
    let n = pts.len() as f64;
    if n < 3.0 {
        return None;
    }
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let a = my - b * mx;
    let sd = (pts.iter().map(|p| (p.1 - a - b * p.0).powi(2)).sum::<f64>() / (n - 2.0)).sqrt();
    Some((ClipRule { scale: a.exp() as f32, exponent: b as f32 }, sd))
}

/// The reflections table (README, "Reflections"): per (variant, spec) with reflection scores,
/// medians over turns of the probe's and the SH's glossy-reflection errors and their ratio, the
/// seen radiance's |ln error|, and the probe's texels without interpolation.
pub fn reflections_markdown(scores: &[TurnScores]) -> String {
    let mut groups: Vec<(&str, &str)> =
        scores.iter().map(|s| (s.variant.as_str(), s.spec.as_str())).collect();
    groups.dedup();
    let mut out = String::from(
        "| variant | turn | n | n=64 si: probe / SH (ratio) | n=64 nrmse: probe / SH (ratio) | n=8 si: probe / SH (ratio) | n=8 nrmse: probe / SH (ratio) | seen median abs ln: probe / SH | nearest texel: n=64 si, n=8 si, seen ln | n=64 si, probe only where seen / only where unseen |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (variant, spec) in groups {
        let r: Vec<super::reflect::ReflectionScores> = scores
            .iter()
            .filter(|s| s.variant == variant && s.spec == spec)
            .filter_map(|s| s.reflections)
            .collect();
        if r.is_empty() {
            continue;
        }
        let med = |f: &dyn Fn(&super::reflect::ReflectionScores) -> f64| Stats::of(r.iter().map(f)).median;
        let cell = |p: f64, q: f64| format!("{p:.3} / {q:.3} (**{:.2}×**)", p / q);
        out.push_str(&format!(
            "| {variant} | {spec} | {} | {} | {} | {} | {} | {:.3} / {:.3} | {:.3}, {:.3}, {:.3} | {:.3} / {:.3} |\n",
            r.len(),
            cell(med(&|x| x.probe.si_nrmse[1]), med(&|x| x.sh.si_nrmse[1])),
            cell(med(&|x| x.probe.nrmse[1]), med(&|x| x.sh.nrmse[1])),
            cell(med(&|x| x.probe.si_nrmse[0]), med(&|x| x.sh.si_nrmse[0])),
            cell(med(&|x| x.probe.nrmse[0]), med(&|x| x.sh.nrmse[0])),
            med(&|x| x.probe.ln_seen),
            med(&|x| x.sh.ln_seen),
            med(&|x| x.nearest.si_nrmse[1]),
            med(&|x| x.nearest.si_nrmse[0]),
            med(&|x| x.nearest.ln_seen),
            med(&|x| x.probe_seen.si_nrmse[1]),
            med(&|x| x.probe_unseen.si_nrmse[1]),
        ));
    }
    out
}
