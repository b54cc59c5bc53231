//! The workloads whose instructions the README counts under callgrind (deterministic, so no
//! machine noise), and their wall time, where criterion's timing loop is too slow for valgrind:
//!
//! ```text
//! cargo build --release --example probe_cost
//! valgrind --tool=callgrind target/release/examples/probe_cost turn 50
//! valgrind --tool=callgrind --toggle-collect='*::estimator::Estimator::estimate' \
//!     target/release/examples/probe_cost turns DIR      # per posed frame of saved turns
//! ```
//!
//! Paths (`N` calls each; a 256×192 RGBA8 lamp frame, as `benches/probe.rs`):
//! * `sh N` — `envlight_estimate_sh`, the C entry point (its process-wide estimator is built by the
//!   first call);
//! * `input N` — `Frame::write_model_input` (box resize to 64×48 and the float planes);
//! * `run N [MODEL]` — `Model::run` of the embedded model (or an `.onnx` file) on a prepared input;
//! * `off` / `fixed` / `turn` / `still N` — `Estimator::estimate` with an orientation: world probe
//!   off; on at a fixed pose; on, turning 7.5° per frame (these three with the CNN on every
//!   frame, `cnn_every_frame` = 1, so that they measure what the probe adds to a CNN run); on at
//!   a fixed pose with the library defaults (the CNN's schedule);
//! * `scan N` / `update N` — the saturation scan alone; the probe update alone (fixed pose, the CNN
//!   prior given every frame);
//! * `hidden N` / `hidden-busy N` — the hidden-light model alone as the library runs it, radiance
//!   heads only, on the lamp frame / on `common::busy_frame`'s 40 clipped discs;
//! * `busy-off N` / `busy-turn N` — `Estimator::estimate` of the busy frame, world probe off / on
//!   turning;
//! * `turns DIR [every]` — every turn saved by `envlight eval-turns --save-turns DIR`, each through a
//!   fresh estimator with the library defaults (`every`: `cnn_every_frame` = 1), as a host would call
//!   `envlight_estimate` for a head turn; prints per frame whether the CNN ran and whether the
//!   frame was merged into the map (`#` both, `+` the CNN only, `.` merged only, `-` neither:
//!   tracked or held), how often each happened, and a digest of each turn's outputs (equal
//!   digests: bit-identical SH);
//! * `turns-time DIR [ROUNDS]` — wall time per frame of the same turns with the library defaults
//!   and with the CNN on every frame, the two fed each frame in turn (means over `ROUNDS`, 3);
//! * `time N` — wall time per frame of off / fixed / turn, interleaved in batches of 10 frames for
//!   `N` rounds so that a loaded machine slows all three alike (medians);
//! * `reflections N` — the same for a turning estimate alone, then followed by
//!   `Estimator::radiance` at 1,000 directions, by the default cube map (32², 6 levels, half
//!   floats) and by the 64² one.
//!
//! Without ONNX Runtime (`ENVLIGHT_ORT_PATH`) the classical estimator is the backend.

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::path::{Path, PathBuf};

use envlight::estimator::{Estimator, EstimatorConfig, Method, ModelSource};
use envlight::frame::{CellSaturation, Frame};
use envlight::model::{Model, ModelOptions};
use envlight::probe::{Observation, ProbeConfig, WorkingImage, WorldProbe};
use glam::Quat;

const W: usize = 256;
const H: usize = 192;

/// The library defaults, the world probe on or off; `every`: the CNN on every frame
/// (`cnn_every_frame` = true) instead of the schedule.
fn estimator(world_probe: bool, every: bool) -> Estimator {
    let cfg = EstimatorConfig {
        world_probe,
        cnn_every_frame: every,
        fallback_to_classical: false,
        ..EstimatorConfig::default()
    };
    Estimator::new(cfg.clone()).unwrap_or_else(|e| {
        eprintln!("the embedded model is unavailable ({e}); using the classical estimator");
        Estimator::new(EstimatorConfig { method: Method::Classical, ..cfg }).unwrap()
    })
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map_or("turn", String::as_str);
    let n: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(50);
    let buf = common::lamp_frame(W, H, 7, 180, 40);
    let frame = Frame::rgba_tight(&buf, W as u32, H as u32).unwrap();
    let pose = Quat::from_rotation_y(0.4);
    match path {
        "sh" => {
            let mut out = [0.0f32; 27];
            for _ in 0..n {
                // SAFETY: `buf` holds W × H × 4 bytes and `out` 27 floats.
                let status = unsafe {
                    envlight::ffi::envlight_estimate_sh(buf.as_ptr(), W as u32, H as u32, out.as_mut_ptr())
                };
                assert!(status >= 0, "envlight_estimate_sh: status {status}");
                black_box(&out);
            }
        }
        "input" => {
            let mut input = vec![0.0f32; 3 * 64 * 48];
            for _ in 0..n {
                frame.write_model_input(64, 48, black_box(&mut input));
            }
        }
        "run" => {
            let source = args.get(3).map_or(ModelSource::Embedded, |p| ModelSource::File(PathBuf::from(p)));
            let model =
                Model::load(&source, &ModelOptions::default()).expect("the model (is ONNX Runtime fetched?)");
            let (w, h) = model.input_size();
            let input = frame.to_model_input(w, h);
            for _ in 0..n {
                black_box(model.run(black_box(&input)).unwrap());
            }
        }
        "off" | "fixed" | "turn" | "still" => {
            let e = estimator(path != "off", path != "still");
            for k in 0..n {
                let q = match path {
                    "turn" => Quat::from_rotation_y((7.5 * (k % 48) as f32).to_radians()),
                    _ => pose,
                };
                black_box(e.estimate(black_box(&frame), Some(q), Some(f64::from(k) / 30.0)).unwrap());
            }
        }
        "scan" | "update" => {
            let mut input = vec![0.0f32; 3 * 64 * 48];
            let mut cells = vec![CellSaturation::default(); 64 * 48];
            frame.write_model_input(64, 48, &mut input);
            frame.scan_saturation(64, 48, &mut cells);
            let prior = estimator(false, false).estimate_raw(&frame).unwrap();
            let mut p = WorldProbe::new(ProbeConfig::default()).unwrap();
            for k in 0..n {
                if path == "scan" {
                    black_box(frame.scan_saturation(64, 48, black_box(&mut cells)));
                    continue;
                }
                let obs = Observation {
                    image: WorkingImage { width: 64, height: 48, srgb_planar: &input },
                    saturation: &cells,
                    orientation: pose,
                    timestamp_s: Some(f64::from(k) / 30.0),
                    exposure: None,
                    prior: Some(prior),
                    clip_radiance: None,
                    hidden: None,
                };
                black_box(p.update(black_box(&obs)).unwrap());
            }
        }
        "hidden" | "hidden-busy" => {
            let busy = common::busy_frame(W, H, 40);
            let f = if path == "hidden" { frame } else { Frame::rgba_tight(&busy, W as u32, H as u32).unwrap() };
            let mut hidden = envlight::probe::hidden::HiddenLight::new().unwrap();
            hidden.set_uncertainty(false);
            for _ in 0..n {
                black_box(hidden.estimate(black_box(&f), 75.0, 64, 48).len());
            }
        }
        "busy-off" | "busy-turn" => {
            let busy = common::busy_frame(W, H, 40);
            let f = Frame::rgba_tight(&busy, W as u32, H as u32).unwrap();
            let e = estimator(path == "busy-turn", true);
            for k in 0..n {
                let q = Quat::from_rotation_y((7.5 * (k % 48) as f32).to_radians());
                black_box(e.estimate(black_box(&f), Some(q), Some(f64::from(k) / 30.0)).unwrap());
            }
        }
        "turns-time" => {
            let dir = args.get(2).map(PathBuf::from).expect("turns-time DIR [ROUNDS]");
            saved_turns_time(&dir, args.get(3).and_then(|s| s.parse().ok()).unwrap_or(3));
        }
        "turns" => {
            let dir = args.get(2).map(PathBuf::from).expect("turns DIR [every]");
            saved_turns(&dir, args.get(3).is_some_and(|a| a == "every"));
        }
        "time" => time_interleaved(&frame, n),
        "reflections" => time_reflections(&frame, n),
        other => panic!(
            "unknown path {other}: sh, input, run, off, fixed, turn, still, scan, update, hidden, hidden-busy, busy-off, busy-turn, turns, time or reflections"
        ),
    }
}

/// One turn saved by `envlight eval-turns --save-turns` (`envlight_lab::turns::save_turn`):
/// `ELTURN01`, then u32 width, height and frame count, then per frame the camera-to-world
/// quaternion (4 × f32, x y z w), the timestamp (f64) and the RGB8 pixels; all little-endian.
struct SavedTurn {
    width: u32,
    height: u32,
    frames: Vec<(Quat, f64, Vec<u8>)>,
}

fn read_turn(path: &Path) -> SavedTurn {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"ELTURN01", "{}: not a saved turn", path.display());
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let f32_at = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let (width, height, count) = (u32_at(8), u32_at(12), u32_at(16) as usize);
    let px = width as usize * height as usize * 3;
    let mut at = 20;
    let frames = (0..count)
        .map(|_| {
            let q = Quat::from_xyzw(f32_at(at), f32_at(at + 4), f32_at(at + 8), f32_at(at + 12));
            let t = f64::from_le_bytes(bytes[at + 16..at + 24].try_into().unwrap());
            // RGBA8, as the judge's frames and envlight_estimate_sh's.
            let rgba =
                bytes[at + 24..at + 24 + px].chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
            at += 24 + px;
            (q, t, rgba)
        })
        .collect();
    SavedTurn { width, height, frames }
}

/// The `.turn` files of `dir`, sorted.
fn turn_paths(dir: &Path) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "turn"))
        .collect();
    paths.sort();
    paths
}

fn saved_turns(dir: &Path, every: bool) {
    let paths = turn_paths(dir);
    let (mut frames, mut ran, mut merged) = (0usize, 0usize, 0usize);
    for p in &paths {
        let turn = read_turn(p);
        // A fresh estimator per turn: its first frame is the first the host ever sends.
        let e = estimator(true, every);
        let mut cnn = String::new();
        // FNV-1a over the bits of every frame's camera-space SH: equal digests, equal outputs
        // (for changes meant to be bit-identical).
        let mut digest = 0xcbf2_9ce4_8422_2325u64;
        let mut fused = 0;
        for (q, t, rgba) in &turn.frames {
            let frame = Frame::rgba_tight(rgba, turn.width, turn.height).unwrap();
            let est = e.estimate(black_box(&frame), Some(*q), Some(*t)).unwrap();
            for v in est.sh_camera.to_packed() {
                digest = (digest ^ u64::from(v.to_bits())).wrapping_mul(0x100_0000_01b3);
            }
            // Merged into the map (`frames_fused` moved: also a restart) or not (tracked, held).
            let into_map = est.frames_fused != fused;
            fused = est.frames_fused;
            cnn.push(match (est.cnn_ran, into_map) {
                (true, true) => '#',
                (true, false) => '+',
                (false, true) => '.',
                (false, false) => '-',
            });
            ran += usize::from(est.cnn_ran);
            merged += usize::from(into_map);
            frames += 1;
        }
        println!("{cnn} {digest:016x} {}", p.file_name().unwrap().to_string_lossy());
    }
    let pct = |n: usize| 100.0 * n as f64 / frames.max(1) as f64;
    println!(
        "{} turns, {frames} frames, the CNN ran on {ran} ({:.1}%), {merged} merged into the map ({:.1}%)",
        paths.len(),
        pct(ran),
        pct(merged)
    );
}

/// Wall time per frame of the saved turns through the library defaults (the schedule) and with
/// the CNN on every frame, the two estimators fed the same frame one after the other so that
/// the machine's load hits both alike (module docs).
fn saved_turns_time(dir: &Path, rounds: u32) {
    use std::time::Instant;
    let paths = turn_paths(dir);
    let turns: Vec<SavedTurn> = paths.iter().map(|p| read_turn(p)).collect();
    let (mut scheduled, mut every) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        for turn in &turns {
            let (a, b) = (estimator(true, false), estimator(true, true));
            for (q, t, rgba) in &turn.frames {
                let frame = Frame::rgba_tight(rgba, turn.width, turn.height).unwrap();
                for (e, out) in [(&a, &mut scheduled), (&b, &mut every)] {
                    let start = Instant::now();
                    black_box(e.estimate(black_box(&frame), Some(*q), Some(*t)).unwrap());
                    out.push(start.elapsed().as_secs_f64() * 1e6);
                }
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let (ms, me) = (mean(&scheduled), mean(&every));
    println!(
        "{} frames x {rounds}: mean {ms:.1} us a frame with the schedule, {me:.1} us with the CNN on every frame ({:.2}x)",
        scheduled.len() / rounds.max(1) as usize,
        ms / me
    );
}

/// Median wall time per frame of the three estimate paths, interleaved (module docs).
fn time_interleaved(frame: &Frame<'_>, rounds: u32) {
    use std::time::Instant;
    let (off, on_fixed, on_turn) = (estimator(false, true), estimator(true, true), estimator(true, true));
    let pose = Quat::from_rotation_y(0.4);
    let mut samples = [Vec::new(), Vec::new(), Vec::new()];
    let mut k = 0u32;
    for round in 0..rounds + 2 {
        for (path, e) in [&off, &on_fixed, &on_turn].into_iter().enumerate() {
            let start = Instant::now();
            for _ in 0..10 {
                k += 1;
                let q = if path == 2 {
                    Quat::from_rotation_y((7.5 * (k % 48) as f32).to_radians())
                } else {
                    pose
                };
                black_box(e.estimate(black_box(frame), Some(q), Some(f64::from(k) / 30.0)).unwrap());
            }
            // The first two rounds warm up.
            if round >= 2 {
                samples[path].push(start.elapsed().as_secs_f64() / 10.0 * 1e6);
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let [a, b, c] = samples.each_mut().map(median);
    println!("per frame (µs, medians of {rounds} batches of 10): off {a:.1}, on fixed {b:.1} (+{:.1}), on turning {c:.1} (+{:.1})", b - a, c - a);
}

/// Median wall time per frame of a turning estimate alone and followed by each reflection output,
/// interleaved like [`time_interleaved`].
fn time_reflections(frame: &Frame<'_>, rounds: u32) {
    use envlight::probe::cubemap::{CubemapFormat, CubemapSpec, DEFAULT_FACE_SIZE};
    use std::time::Instant;
    let estimators: Vec<Estimator> = (0..4).map(|_| estimator(true, true)).collect();
    let dirs: Vec<[f32; 3]> = envlight::sh::fibonacci_sphere(1000).iter().map(|d| d.to_array()).collect();
    let mut out = vec![[0.0f32; 3]; dirs.len()];
    let small = CubemapSpec::new(DEFAULT_FACE_SIZE, 0, CubemapFormat::Rgba16F).unwrap();
    let large = CubemapSpec::new(64, 0, CubemapFormat::Rgba16F).unwrap();
    let mut cube = vec![0u8; large.byte_len()];
    let mut samples = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
    let mut k = 0u32;
    for round in 0..rounds + 2 {
        for (path, e) in estimators.iter().enumerate() {
            let start = Instant::now();
            for _ in 0..10 {
                k += 1;
                let q = Quat::from_rotation_y((7.5 * (k % 48) as f32).to_radians());
                black_box(e.estimate(black_box(frame), Some(q), Some(f64::from(k) / 30.0)).unwrap());
                match path {
                    1 => e.radiance(&dirs, &mut out).unwrap(),
                    2 => e.cubemap(small, &mut cube).unwrap(),
                    3 => e.cubemap(large, &mut cube).unwrap(),
                    _ => {}
                }
            }
            if round >= 2 {
                samples[path].push(start.elapsed().as_secs_f64() / 10.0 * 1e6);
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let [a, b, c, d] = samples.each_mut().map(median);
    println!(
        "per frame (µs, medians of {rounds} batches of 10): estimate {a:.1}; + radiance at 1000 directions {b:.1} (+{:.1}, {:.3}x); + cube map 32² {c:.1} (+{:.1}, {:.3}x); + cube map 64² {d:.1} (+{:.1}, {:.3}x)",
        b - a,
        (b - a) / a,
        c - a,
        (c - a) / a,
        d - a,
        (d - a) / a
    );
}
