//! `envlight project-sh`: the SH27 of k·L of a panorama in a given camera frame.
//!
//! The camera-to-world rotation is yaw about +y, then pitch about the camera's +x (positive
//! looks up), then roll about the camera's +z ([`envlight_lab::dataset::camera_rotation`]). The
//! panorama's SH is projected in world space (f64, exact per-row solid angles) and rotated
//! exactly into the camera frame: `sh_cam = k · rotate(sh_world, R⁻¹)`.
use std::path::PathBuf;

use envlight::sh;
use envlight_lab::dataset::camera_rotation;
use envlight_lab::panorama::Panorama;

use super::CliResult;

#[derive(clap::Args)]
pub struct Args {
    /// Equirectangular .hdr / .exr panorama.
    pub panorama: PathBuf,
    /// Yaw in degrees (about +y; positive turns toward +x).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub yaw: f64,
    /// Pitch in degrees (about the camera's +x; positive looks up).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub pitch: f64,
    /// Roll in degrees (about the camera's +z).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub roll: f64,
    /// Exposure multiplier k.
    #[arg(long, default_value_t = 1.0)]
    pub exposure: f64,
    /// Print JSON ({"sh": [27], "layout": ..., ...}) instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> CliResult {
    for (v, name) in [(a.yaw, "yaw"), (a.pitch, "pitch"), (a.roll, "roll"), (a.exposure, "exposure")] {
        if !v.is_finite() {
            return Err(format!("--{name} must be finite").into());
        }
    }
    if a.exposure < 0.0 {
        return Err("--exposure must be non-negative".into());
    }
    let pano = Panorama::load(&a.panorama)?;
    let world = sh::project_equirect(&pano.data, pano.width, pano.height);
    let q = camera_rotation(a.yaw as f32, a.pitch as f32, a.roll as f32);
    let cam = sh::rotate(&world, q.inverse()).scale(a.exposure as f32);
    let packed = cam.to_packed();
    if a.json {
        let v = serde_json::json!({
            "panorama": a.panorama.display().to_string(),
            "width": pano.width,
            "height": pano.height,
            "sanitised_values": pano.sanitised,
            "yaw_deg": a.yaw,
            "pitch_deg": a.pitch,
            "roll_deg": a.roll,
            "exposure": a.exposure,
            "layout": "sh[c*9+i], c in R,G,B; i: 1, y, z, x, xy, yz, 3z^2-1, xz, x^2-y^2; camera space +x right, +y up, +z forward",
            "sh": packed.to_vec(),
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        const NAMES: [&str; 9] = ["1", "y", "z", "x", "xy", "yz", "3z2-1", "xz", "x2-y2"];
        println!("{:>6} {:>14} {:>14} {:>14}", "basis", "R", "G", "B");
        for (i, name) in NAMES.iter().enumerate() {
            println!(
                "{:>6} {:>14.7e} {:>14.7e} {:>14.7e}",
                name, cam.rgb[0][i], cam.rgb[1][i], cam.rgb[2][i]
            );
        }
    }
    Ok(())
}
