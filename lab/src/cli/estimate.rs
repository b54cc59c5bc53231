//! `envlight estimate IMAGE`: the SH27 lighting of one image file, plus its dominant light.
//!
//! The image is decoded with the `image` crate (PNG, JPEG), taken as sRGB, top row first, and
//! fed to an [`Estimator`] exactly as the C ABI would (no orientation, no smoothing). Output is
//! a table (or `--json`) of the 27 camera-space radiance coefficients in the SH contract layout
//! and the dominant directional light. `--preview OUT.png` writes three panels side by side:
//! the input, a white diffuse sphere lit by the estimate (seen by the same camera), and the
//! equirectangular irradiance map (camera space, centre column = +z, the direction the camera
//! looks). Both lit panels show `E(n)/π`, the outgoing radiance of a white Lambertian surface, in
//! the frame's own exposure (1.0 = the frame's white), Reinhard-tone-mapped and sRGB-encoded.
use std::path::{Path, PathBuf};

use envlight::colour::linear_to_display;
use envlight::estimator::{Estimate, Estimator, EstimatorConfig, Method, ModelSource};
use envlight::frame::Frame;
use envlight::sh::{self, ShCoefficients};
use glam::Vec3;

use super::CliResult;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// The CNN through ONNX Runtime (falls back to classical when it cannot be loaded).
    Cnn,
    /// The model-free classical estimator.
    Classical,
}

#[derive(clap::Args)]
pub struct Args {
    /// Image file (PNG or JPEG), taken as an sRGB camera frame.
    pub image: PathBuf,
    /// ONNX model file (implies --method cnn unless given otherwise). Default: the embedded model.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Estimator. Default: cnn when a model is given or embedded, else classical.
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Horizontal field of view of the camera in degrees (used by the classical estimator).
    #[arg(long, default_value_t = 75.0)]
    pub hfov: f32,
    /// Explicit libonnxruntime.so (first in the runtime lookup order).
    #[arg(long)]
    pub runtime: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write a preview PNG: input | diffuse sphere | equirectangular irradiance map.
    #[arg(long, value_name = "OUT.png")]
    pub preview: Option<PathBuf>,
}

const BASIS_NAMES: [&str; 9] = ["1", "y", "z", "x", "xy", "yz", "3z^2-1", "xz", "x^2-y^2"];
const LAYOUT: &str = "sh[c*9+i], c in R,G,B; i: 1, y, z, x, xy, yz, 3z^2-1, xz, x^2-y^2; \
                      camera space +x right, +y up, +z forward; linear radiance, 1.0 = the frame's white";

pub fn run(a: Args) -> CliResult {
    let img = image::ImageReader::open(&a.image)
        .map_err(|e| format!("cannot open {}: {e}", a.image.display()))?
        .with_guessed_format()
        .map_err(|e| format!("cannot read {}: {e}", a.image.display()))?
        .decode()
        .map_err(|e| format!("cannot decode {}: {e}", a.image.display()))?
        .to_rgb8();
    let (width, height) = img.dimensions();
    let frame = Frame::rgb_tight(img.as_raw(), width, height)
        .map_err(|e| format!("{}: {}", a.image.display(), e.message))?;

    let defaults = EstimatorConfig::default();
    let method = match (a.method, &a.model) {
        (Some(MethodArg::Cnn), _) | (None, Some(_)) => Method::Cnn,
        (Some(MethodArg::Classical), _) => Method::Classical,
        (None, None) => defaults.method,
    };
    let config = EstimatorConfig {
        method,
        model: a.model.clone().map_or(ModelSource::Embedded, ModelSource::File),
        runtime_path: a.runtime.clone(),
        hfov_deg: a.hfov,
        fallback_to_classical: true,
        ..defaults
    };
    let estimator = Estimator::new(config)?;
    if let Some(why) = estimator.fallback_reason() {
        eprintln!("envlight: note: the CNN is unavailable ({}); using the classical estimator", why.message);
    }
    let est = estimator.estimate(&frame, None, None)?;
    let method_name = match estimator.method_in_use() {
        Method::Cnn => "cnn",
        Method::Classical => "classical",
    };

    if let Some(out) = &a.preview {
        write_preview(out, &img, &est.sh_camera)?;
    }
    if a.json {
        print_json(&a, width, height, method_name, &est)?;
    } else {
        print_table(&a.image, width, height, method_name, &est)?;
        if let Some(out) = &a.preview {
            emit(&format!("preview written to {}\n", out.display()))?;
        }
    }
    Ok(())
}

fn print_json(a: &Args, width: u32, height: u32, method: &str, est: &Estimate) -> CliResult {
    let v = serde_json::json!({
        "image": a.image.display().to_string(),
        "width": width,
        "height": height,
        "method": method,
        "used_fallback": est.used_fallback,
        "hfov_deg": a.hfov,
        "layout": LAYOUT,
        "sh": est.sh_camera.to_packed().to_vec(),
        "unity_sh": sh::to_unity(&est.sh_camera).to_vec(),
        "dominant_light": {
            "direction": est.dominant.direction.to_array().to_vec(),
            "color": est.dominant.color.to_array().to_vec(),
        },
        "ambient_sh": est.ambient.to_packed().to_vec(),
    });
    emit(&format!("{}\n", serde_json::to_string_pretty(&v)?))
}

/// Writes to stdout; a closed pipe (`envlight estimate ... | head`) is not an error.
fn emit(text: &str) -> CliResult {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

fn print_table(image: &Path, width: u32, height: u32, method: &str, est: &Estimate) -> CliResult {
    use std::fmt::Write;
    let mut t = String::new();
    let fallback = if est.used_fallback { " (fallback: CNN unavailable)" } else { "" };
    writeln!(t, "{} ({width}x{height}), method {method}{fallback}", image.display())?;
    writeln!(t, "SH27, camera space (+x right, +y up, +z forward), linear radiance; out27[c*9+i]")?;
    writeln!(t, "{:>3}  {:<8} {:>12} {:>12} {:>12}", "i", "basis", "R", "G", "B")?;
    for (i, name) in BASIS_NAMES.iter().enumerate() {
        let [r, g, b] = [0, 1, 2].map(|c| est.sh_camera.rgb[c][i]);
        writeln!(t, "{i:>3}  {name:<8} {r:>12.6} {g:>12.6} {b:>12.6}")?;
    }
    let d = est.dominant.direction;
    let c = est.dominant.color;
    writeln!(t, "dominant light: direction ({:.4}, {:.4}, {:.4}) (toward the light)", d.x, d.y, d.z)?;
    writeln!(t, "                color     ({:.4}, {:.4}, {:.4}) (RGB intensity)", c.x, c.y, c.z)?;
    emit(&t)
}

/// Reinhard with a white point: maps `white` to 1 and compresses the highlights smoothly.
fn tone_map(v: f32, white: f32) -> f32 {
    let v = v.max(0.0);
    (v * (1.0 + v / (white * white)) / (1.0 + v)).min(1.0)
}

fn encode_rgb(rgb: [f32; 3], white: f32) -> image::Rgb<u8> {
    image::Rgb(rgb.map(|v| linear_to_display(tone_map(v, white))))
}

/// Outgoing radiance of a white Lambertian surface with normal `n`.
fn diffuse(sh: &ShCoefficients, n: Vec3) -> [f32; 3] {
    (sh::irradiance(sh, n) / std::f32::consts::PI).to_array()
}

fn write_preview(out: &Path, input: &image::RgbImage, sh: &ShCoefficients) -> CliResult {
    const H: u32 = 192;
    const GAP: u32 = 4;
    let in_w = ((input.width() as f64 * H as f64 / input.height() as f64).round() as u32).clamp(1, 4 * H);
    let panel_in = image::imageops::resize(input, in_w, H, image::imageops::FilterType::Triangle);

    // The sphere as seen by the camera: visible normals point back toward it (-z).
    let sphere_n = |x: u32, y: u32| -> Option<Vec3> {
        let u = (x as f32 + 0.5) / H as f32 * 2.0 - 1.0;
        let v = 1.0 - (y as f32 + 0.5) / H as f32 * 2.0;
        let r2 = u * u + v * v;
        (r2 <= 0.94 * 0.94).then(|| Vec3::new(u, v, -(1.0 - r2).max(0.0).sqrt()).normalize())
    };
    let eq_w = 2 * H;
    let eq_n = |x: u32, y: u32| -> Vec3 {
        let d = sh::equirect_direction((x as f64 + 0.5) / eq_w as f64, (y as f64 + 0.5) / H as f64);
        d.as_vec3()
    };
    // One white point for both lit panels: the brightest value shown (at least the frame's white).
    let mut white = 1.0f32;
    for y in 0..H {
        for x in 0..eq_w {
            white = diffuse(sh, eq_n(x, y)).into_iter().fold(white, f32::max);
        }
    }

    let mut canvas = image::RgbImage::from_pixel(in_w + GAP + H + GAP + eq_w, H, image::Rgb([24, 24, 24]));
    image::imageops::replace(&mut canvas, &panel_in, 0, 0);
    let x0 = in_w + GAP;
    for y in 0..H {
        for x in 0..H {
            if let Some(n) = sphere_n(x, y) {
                canvas.put_pixel(x0 + x, y, encode_rgb(diffuse(sh, n), white));
            }
        }
    }
    let x1 = x0 + H + GAP;
    for y in 0..H {
        for x in 0..eq_w {
            canvas.put_pixel(x1 + x, y, encode_rgb(diffuse(sh, eq_n(x, y)), white));
        }
    }
    canvas
        .save_with_format(out, image::ImageFormat::Png)
        .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tone_map_is_monotone_and_bounded() {
        let w = 4.0;
        let mut prev = -1.0;
        for i in 0..100 {
            let v = tone_map(i as f32 * 0.05, w);
            assert!(v >= prev && v <= 1.0);
            prev = v;
        }
        assert!((tone_map(w, w) - 1.0).abs() < 1e-6);
        assert_eq!(tone_map(-1.0, w), 0.0);
    }

    #[test]
    fn uniform_light_gives_uniform_diffuse() {
        // Uniform radiance L: E = pi L, so a white Lambertian surface shows L everywhere.
        let mut s = ShCoefficients::zero();
        for c in 0..3 {
            s.rgb[c][0] = 0.5 * 2.0 * std::f32::consts::PI.sqrt();
        }
        for n in [Vec3::X, Vec3::NEG_Z, Vec3::new(0.3, -0.4, 0.5).normalize()] {
            for v in diffuse(&s, n) {
                assert!((v - 0.5).abs() < 1e-4, "{v}");
            }
        }
    }
}
