//! `envlight bench-models`: times the full path from an RGBA8 frame to SH27 for every model
//! (and the classical estimator) in one process, interleaved round-robin so that machine noise
//! hits every model alike. ONNX Runtime runs on one intra-op thread.
//!
//! Each model is timed twice: with a frame already at its own input size (preprocessing is
//! then a format conversion) and with a 256×192 frame (the paper's input size, so the resize is
//! included). The output is a Markdown table on stdout and, with `--json`, the raw figures for
//! `benches/speed_vs_error.py`, which joins them with `envlight eval` metrics and plots.
use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;

use super::CliResult;
use envlight::estimator::{Estimator, EstimatorConfig, Method, ModelSource};
use envlight::frame::Frame;
use envlight_lab::eval::quantile;

#[derive(clap::Args)]
pub struct Args {
    /// ONNX models to time (each must follow the model I/O contract in docs/DESIGN.md).
    #[arg(long, num_args = 1.., required = true)]
    models: Vec<PathBuf>,
    /// Timed runs per model and frame size (after warm-up).
    #[arg(long, default_value_t = 500)]
    runs: usize,
    /// Untimed warm-up runs per model and frame size.
    #[arg(long, default_value_t = 50)]
    warmup: usize,
    /// An example image to time on (resized); a synthetic gradient frame when absent.
    #[arg(long)]
    frame: Option<PathBuf>,
    /// Also time the classical estimator as a model-free reference row.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    classical: bool,
    /// Write the figures as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
}

#[derive(Serialize)]
struct Timing {
    frame_width: u32,
    frame_height: u32,
    median_ms: f64,
    p90_ms: f64,
    p99_ms: f64,
    runs: usize,
}

#[derive(Serialize)]
struct Row {
    name: String,
    path: Option<String>,
    input_width: u32,
    input_height: u32,
    at_input_size: Timing,
    at_256x192: Timing,
}

struct Subject {
    name: String,
    path: Option<PathBuf>,
    estimator: Estimator,
    input: (u32, u32),
}

fn summarise(mut ms: Vec<f64>, size: (u32, u32)) -> Timing {
    ms.sort_by(f64::total_cmp);
    Timing {
        frame_width: size.0,
        frame_height: size.1,
        median_ms: quantile(&ms, 0.5),
        p90_ms: quantile(&ms, 0.9),
        p99_ms: quantile(&ms, 0.99),
        runs: ms.len(),
    }
}

/// An RGBA8 frame of the given size: the example image resized, or a smooth colour gradient.
fn make_frame(source: Option<&image::RgbaImage>, w: u32, h: u32) -> Vec<u8> {
    match source {
        Some(img) => image::imageops::resize(img, w, h, image::imageops::FilterType::Triangle).into_raw(),
        None => (0..h)
            .flat_map(|y| {
                (0..w).flat_map(move |x| {
                    [(x * 255 / w.max(1)) as u8, (y * 255 / h.max(1)) as u8, ((x + y) % 256) as u8, 255]
                })
            })
            .collect(),
    }
}

pub fn run(args: Args) -> CliResult {
    if args.runs == 0 {
        return Err("--runs must be at least 1".into());
    }
    let example = match &args.frame {
        Some(p) => {
            Some(image::open(p).map_err(|e| format!("cannot read {}: {e}", p.display()))?.into_rgba8())
        }
        None => None,
    };
    let mut subjects = Vec::new();
    for path in &args.models {
        let cfg = EstimatorConfig {
            method: Method::Cnn,
            model: ModelSource::File(path.clone()),
            intra_op_threads: 1,
            fallback_to_classical: false,
            ..EstimatorConfig::default()
        };
        let estimator = Estimator::new(cfg).map_err(|e| format!("{}: {e}", path.display()))?;
        let input = estimator.model().map(|m| m.input_size()).unwrap_or((256, 192));
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        subjects.push(Subject { name, path: Some(path.clone()), estimator, input });
    }
    if args.classical {
        let cfg = EstimatorConfig { method: Method::Classical, ..EstimatorConfig::default() };
        subjects.push(Subject {
            name: "classical".into(),
            path: None,
            estimator: Estimator::new(cfg)?,
            input: (64, 48),
        });
    }

    let sizes: Vec<[(u32, u32); 2]> = subjects.iter().map(|s| [s.input, (256, 192)]).collect();
    let frames: Vec<[Vec<u8>; 2]> =
        sizes.iter().map(|sz| sz.map(|(w, h)| make_frame(example.as_ref(), w, h))).collect();
    let mut times: Vec<[Vec<f64>; 2]> = subjects.iter().map(|_| [Vec::new(), Vec::new()]).collect();

    let bar =
        envlight_lab::progress::bar(((args.warmup + args.runs) * subjects.len() * 2) as u64, "runs", true);
    for round in 0..args.warmup + args.runs {
        for (k, s) in subjects.iter().enumerate() {
            for v in 0..2 {
                let (w, h) = sizes[k][v];
                let frame = Frame::rgba_tight(&frames[k][v], w, h)?;
                let t = Instant::now();
                let est = s.estimator.estimate(&frame, None, None)?;
                let dt = t.elapsed().as_secs_f64() * 1e3;
                std::hint::black_box(est);
                if round >= args.warmup {
                    times[k][v].push(dt);
                }
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();

    let rows: Vec<Row> = subjects
        .iter()
        .zip(times)
        .zip(&sizes)
        .map(|((s, [a, b]), sz)| Row {
            name: s.name.clone(),
            path: s.path.as_ref().map(|p| p.display().to_string()),
            input_width: s.input.0,
            input_height: s.input.1,
            at_input_size: summarise(a, sz[0]),
            at_256x192: summarise(b, sz[1]),
        })
        .collect();

    println!(
        "End-to-end RGBA8 frame → SH27 (ONNX Runtime, 1 intra-op thread), {} runs after {} warm-up:\n",
        args.runs, args.warmup
    );
    println!("| model | input | median ms (frame at input size) | p90 | p99 | median ms (256×192 frame) | p90 | p99 |");
    println!("|---|---|---|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {}×{} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            r.name,
            r.input_width,
            r.input_height,
            r.at_input_size.median_ms,
            r.at_input_size.p90_ms,
            r.at_input_size.p99_ms,
            r.at_256x192.median_ms,
            r.at_256x192.p90_ms,
            r.at_256x192.p99_ms
        );
    }
    if let Some(p) = &args.json {
        std::fs::write(p, serde_json::to_string_pretty(&rows)?)?;
    }
    Ok(())
}
