//! `envlight eval-turns`: head-turn sequences over held-out panoramas, the world-space probe
//! against the single-frame CNN (see `envlight_lab::turns`).
use std::path::PathBuf;
use std::sync::Mutex;

use envlight_lab::dataset::PreparedPanorama;
use envlight_lab::turns::camera::Camera;
use envlight_lab::turns::score::{self, TurnScores};
use envlight_lab::turns::{self, figure, reflect, standard_specs, TurnOptions, TurnSpec, Variant};

use super::{pair, CliResult};

#[derive(clap::Args)]
pub struct Args {
    /// Folder of equirectangular .hdr / .exr panoramas.
    #[arg(long)]
    pub panoramas: PathBuf,
    /// Which panoramas: the train/val/test split of the folder, or all.
    #[arg(long, default_value = "val")]
    pub split: String,
    /// Train and val fractions of the split rule.
    #[arg(long, value_delimiter = ',', default_value = "0.85,0.15")]
    pub split_fractions: Vec<f64>,
    /// Seed of the split and of the turns.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Seed of the turns alone (yaw, jitter), to redraw them over the same split (default: --seed).
    #[arg(long)]
    pub turn_seed: Option<u64>,
    /// Frames per turn.
    #[arg(long, default_value_t = 48)]
    pub frames: usize,
    /// Frame rate of the timestamps.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Horizontal field of view (degrees), of the views and of the probe.
    #[arg(long, default_value_t = 75.0)]
    pub hfov: f32,
    /// Pitch jitter ±DEG per frame.
    #[arg(long, default_value_t = 20.0)]
    pub pitch_jitter: f32,
    /// At most this many panoramas of the split.
    #[arg(long)]
    pub limit: Option<usize>,
    /// Turns (comma list of names of the standard set, e.g. "360 auto,change auto"); all by default.
    #[arg(long, value_delimiter = ',')]
    pub specs: Vec<String>,
    /// Probe variants: probe (library defaults), as-read, oracle, host-exposure, match-seen,
    /// rule:SCALE:EXPONENT, no-model-clip (ignore the model's `clip` output), every-frame (the
    /// CNN on every frame, `cnn_every_frame` = 1), schedule (the CNN's schedule, the default),
    /// novel:X / skip:N / prior-runs:N (the schedule with another novel share / minimum rate /
    /// prior memory in runs), prior-frames:N (the prior's memory with the CNN on every frame),
    /// track:X / track-max:N / track-still:N (tracking's novel share, 0 = never tracked / most
    /// tracked frames in a row / the same for a still camera), `+`-joined.
    #[arg(long, value_delimiter = ',', default_value = "probe,as-read,oracle,host-exposure")]
    pub variants: Vec<String>,
    /// The camera of the frames: ideal (the exposure applied exactly, sRGB, the true pose) or
    /// realistic (lagging auto-exposure and white balance, an S-curve on sRGB, noise, 4:2:0
    /// chroma, motion blur, a pose error of about 1°), `+no-EFFECT` to switch one off (ae, awb,
    /// tone, noise, blur, 420, pose), e.g. realistic+no-awb.
    #[arg(long, default_value = "ideal")]
    pub camera: String,
    /// ONNX model (default: the embedded one).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Explicit libonnxruntime.so.
    #[arg(long)]
    pub runtime: Option<PathBuf>,
    /// Fit the clipped-light area rule to the oracle on these turns and print it.
    #[arg(long)]
    pub calibrate_clip: bool,
    /// Write every turn's scores as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the picture of one turn (the first variant, the first turn of --figure-spec).
    #[arg(long)]
    pub figure: Option<PathBuf>,
    /// Panorama of the figure (default: the first of the split).
    #[arg(long)]
    pub figure_panorama: Option<String>,
    /// Turn of the figure.
    #[arg(long, default_value = "360 auto")]
    pub figure_spec: String,
    /// Write every rendered turn's frames and poses to this folder (one `.turn` file each, for
    /// `examples/probe_cost.rs turns DIR`; 7 MB a turn).
    #[arg(long)]
    pub save_turns: Option<PathBuf>,
    /// Score reflections after each turn's last frame (README, "Reflections"): glossy lobes of
    /// the probe's radiance and of the SH's against the truth.
    #[arg(long)]
    pub reflections: bool,
    /// Write the reflections picture of the figure's turn (--figure-panorama, --figure-spec).
    #[arg(long)]
    pub reflections_figure: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(a: Args) -> CliResult {
    let fractions = pair(&a.split_fractions, "split-fractions", "TRAIN,VAL")?;
    let mut specs = standard_specs();
    if !a.specs.is_empty() {
        specs.retain(|s| a.specs.iter().any(|n| n.trim() == s.name));
        if specs.is_empty() {
            return Err(format!("no turn named {:?}", a.specs).into());
        }
    }
    let variants =
        a.variants.iter().map(|v| Variant::named(v.trim(), a.hfov)).collect::<Result<Vec<_>, _>>()?;
    let opts = TurnOptions {
        panoramas: a.panoramas.clone(),
        split: a.split.clone(),
        fractions,
        seed: a.seed,
        turn_seed: a.turn_seed,
        frames: a.frames,
        fps: a.fps,
        hfov_deg: a.hfov,
        pitch_jitter_deg: a.pitch_jitter,
        limit: a.limit,
        specs,
        variants,
        camera: Camera::named(a.camera.trim())?,
        model: a.model.clone(),
        runtime: a.runtime.clone(),
        save_turns: a.save_turns.clone(),
        ..TurnOptions::default()
    };
    let start = std::time::Instant::now();
    let estimator = turns::load_model(&opts)?;
    let model = estimator.model().ok_or("the CNN did not load")?;
    let panoramas = turns::split_panoramas(&opts)?;
    let bar = if a.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new((panoramas.len() * opts.specs.len()) as u64)
    };
    let scores: Mutex<Vec<TurnScores>> = Mutex::new(Vec::new());
    let clip_samples: Mutex<Vec<score::ClipSample>> = Mutex::new(Vec::new());
    turns::for_each_turn(&opts, model, &bar, |turn, room| {
        if a.calibrate_clip {
            clip_samples.lock().unwrap().extend(score::clip_samples(&turn));
        }
        for v in &opts.variants {
            let mut reflections = None;
            let fused = turns::run_probe(&turn, v, |i, probe, est| {
                if a.reflections && i + 1 == turn.frames.len() {
                    reflections = Some(reflect::radiances_after(&turn, room, probe, est));
                }
            })?;
            let mut s = score::score_turn(&turn, &v.name, &fused);
            if let Some(r) = reflections {
                s.reflections = Some(reflect::score(&r?, &reflect::seen(&turn, opts.hfov_deg)));
            }
            scores.lock().unwrap().push(s);
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    let mut scores = scores.into_inner().unwrap();
    scores.sort_by(|x, y| (&x.variant, &x.spec, &x.panorama).cmp(&(&y.variant, &y.spec, &y.panorama)));
    let mut summaries = Vec::new();
    for v in &opts.variants {
        for spec in &opts.specs {
            let group: Vec<&TurnScores> =
                scores.iter().filter(|s| s.variant == v.name && s.spec == spec.name).collect();
            summaries.extend(score::summarise(&group));
        }
    }
    println!(
        "{} panoramas ({} split, seed {}{}), {} camera, {} frames per turn at {} fps, hfov {}°, pitch ±{}°; medians over turns\n",
        panoramas.len(),
        opts.split,
        opts.seed,
        opts.turn_seed.map_or(String::new(), |t| format!(", turn seed {t}")),
        a.camera.trim(),
        opts.frames,
        opts.fps,
        opts.hfov_deg,
        opts.pitch_jitter_deg
    );
    print!("{}", score::markdown(&summaries));
    print!("\n{}", score::last_frame_markdown(&summaries));
    if a.reflections {
        println!("\nReflections after the last frame (medians over turns):\n");
        print!("{}", score::reflections_markdown(&scores));
    }
    let clip_samples_out = clip_samples.into_inner().unwrap();
    if a.calibrate_clip {
        let samples = &clip_samples_out;
        match score::fit_clip_rule(samples) {
            Some((rule, sd)) => println!(
                "\nclip rule fit on {} clipped frames: R = {:.4} · f^{:.4} (residual sd {:.3} in ln R)",
                samples.len(),
                rule.scale,
                rule.exponent,
                sd
            ),
            None => println!("\nclip rule: too few clipped frames to fit"),
        }
    }
    if let Some(p) = &a.json {
        let doc =
            serde_json::json!({ "summaries": summaries, "turns": scores, "clip_samples": clip_samples_out });
        std::fs::write(p, serde_json::to_string_pretty(&doc)? + "\n")?;
        eprintln!("wrote {}", p.display());
    }
    if a.figure.is_some() || a.reflections_figure.is_some() {
        write_figure(&opts, model, &panoramas, &a)?;
    }
    eprintln!("{:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}

fn write_figure(
    opts: &TurnOptions,
    model: &envlight::model::Model,
    panoramas: &[PathBuf],
    a: &Args,
) -> CliResult {
    let spec =
        standard_specs().into_iter().find(|s| s.name == a.figure_spec).ok_or("unknown --figure-spec")?;
    let i = match &a.figure_panorama {
        Some(name) => panoramas
            .iter()
            .position(|p| p.file_name().is_some_and(|f| f.to_string_lossy() == *name))
            .ok_or("--figure-panorama is not in the split")?,
        None => 0,
    };
    let prep = envlight_lab::dataset::PreparedPanorama::load(&panoramas[i])?;
    let second = envlight_lab::dataset::PreparedPanorama::load(&panoramas[(i + 1) % panoramas.len()])?;
    let turn = turns::render_turn(&prep, &second, &spec, opts, model, true)?;
    let variant = opts.variants.first().ok_or("no variant")?;
    let picks = figure::picked_frames(turn.frames.len());
    let mut maps = Vec::new();
    let mut reflections = None;
    let fused = turns::run_probe(&turn, variant, |i, probe, est| {
        if picks.contains(&i) {
            maps.push(figure::map_tile(probe, est));
        }
        if i + 1 == turn.frames.len() {
            reflections =
                Some(reflect::radiances_after(&turn, second_or_first(&spec, &prep, &second), probe, est));
        }
    })?;
    if let Some(out) = &a.figure {
        let s = score::score_turn(&turn, &variant.name, &fused);
        figure::draw(&turn, &s, &maps).save(out)?;
        eprintln!("wrote {}", out.display());
    }
    if let (Some(out), Some(r)) = (&a.reflections_figure, reflections) {
        reflect::picture(&r?).save(out)?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

/// The room of a turn's last frame.
fn second_or_first<'a>(
    spec: &TurnSpec,
    first: &'a PreparedPanorama,
    second: &'a PreparedPanorama,
) -> &'a PreparedPanorama {
    if spec.change {
        second
    } else {
        first
    }
}
