//! Procedural HDR scenes for training (`envlight synth`).
//!
//! The real pool has 118 panoramas; the paper had 2,142. This module renders equirectangular
//! HDR panoramas of procedurally built scenes, in the layout and conventions of
//! `../shared/hdri` (RGBE `.hdr`, 2:1, centre column +z, top row +y; see [`envlight::sh`]), so that
//! `envlight dataset` takes them unchanged. Each panorama comes with a JSON sidecar listing the
//! scene's parameters and its emitters' positions, colours and power, and the output folder
//! gets a `manifest.json` (`files[].{file, indoor}`) like the real pool's.
//!
//! * Indoor ([`indoor`]): box, L-shaped, corridor and hall rooms, box furniture, ceiling
//!   panels, downlights, pendants, floor and table lamps (2200–6500 K, luminous flux of real
//!   fixtures), screens, and windows / open doors onto a real outdoor panorama from the pool
//!   (training split only) or a synthetic sky; radiosity with multiple diffuse bounces.
//! * Outdoor ([`outdoor`]): Preetham clear sky, partly cloudy and CIE overcast weather, a sun of
//!   physically derived illuminance, textured ground, box buildings with shadows.
//!
//! Units are photometric (cd/m², lux, lm); the dataset's auto-exposure makes them relative.
//! Everything is deterministic per `(seed, index)`: the scene is drawn from one
//! [`crate::random::Rng`] stream (ChaCha8) and rendering uses hashes, never thread-dependent
//! state.
//!
//! The parts: [`randomiser`] draws a scene, [`indoor`] and [`outdoor`] light and render it
//! ([`sky`], [`colour`], [`materials`] and [`noise`] are their physics and textures), the
//! sidecar records it, and this module runs the generator.
pub mod colour;
pub mod indoor;
pub mod materials;
pub mod noise;
pub mod outdoor;
pub mod randomiser;
mod sidecar;
pub mod sky;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::Vec3;
use rayon::prelude::*;
use serde::Serialize;

use crate::panorama::Panorama;
use crate::random::{splitmix64, Rng};
use envlight::error::{Error, Status};
use envlight::sh;
pub use randomiser::OutdoorPool;
use randomiser::{random_indoor, random_outdoor};
use sidecar::{indoor_info, SceneInfo, Sidecar};

/// Bumped whenever the same seed would produce different bytes (2: the one lab RNG, with
/// `rand`'s unbiased integer ranges and weighted choice, instead of a local one).
pub const GENERATOR_VERSION: &str = "envlight-synth/2";

/// Renders `f(direction)` into a `width`×`width/2` equirect panorama with `ss`×`ss` stratified
/// samples per pixel (rows in parallel).
pub fn render_equirect(
    width: usize,
    ss: usize,
    f: impl Fn(Vec3) -> [f32; 3] + Sync,
) -> Result<Panorama, Error> {
    if width < 8 || !width.is_multiple_of(2) {
        return Err(Error::invalid_argument(format!(
            "panorama width must be even and at least 8, got {width}"
        )));
    }
    let (w, h) = (width, width / 2);
    let ss = ss.clamp(1, 8);
    let inv = 1.0 / (ss * ss) as f32;
    let rows: Vec<Vec<f32>> = (0..h)
        .into_par_iter()
        .map(|y| {
            let mut row = vec![0.0f32; w * 3];
            for x in 0..w {
                let mut acc = [0.0f32; 3];
                for j in 0..ss {
                    for i in 0..ss {
                        let u = (x as f64 + (i as f64 + 0.5) / ss as f64) / w as f64;
                        let v = (y as f64 + (j as f64 + 0.5) / ss as f64) / h as f64;
                        let c = f(sh::equirect_direction(u, v).as_vec3());
                        for k in 0..3 {
                            acc[k] += c[k];
                        }
                    }
                }
                for k in 0..3 {
                    row[x * 3 + k] = acc[k] * inv;
                }
            }
            row
        })
        .collect();
    Panorama::new(w, h, rows.concat())
}

// ---------------------------------------------------------------------------------------------
// The generator

/// Options of one `envlight synth` run.
#[derive(Clone, Debug)]
pub struct SynthOptions {
    pub out: PathBuf,
    pub count: usize,
    /// Panorama width (height = width / 2).
    pub width: usize,
    pub seed: u64,
    /// Fraction of indoor scenes.
    pub indoor_fraction: f32,
    /// Real outdoor panoramas for the windows (None: synthetic skies only).
    pub pool_dir: Option<PathBuf>,
    pub pool_files: Vec<String>,
    pub supersample: usize,
    pub bounces: usize,
    /// Number of the first panorama (so several runs can fill one folder).
    pub first_index: usize,
    pub progress: bool,
    /// Keep tone-mapped thumbnails in the summary (for `--preview`).
    pub thumbnails: bool,
}

/// One rendered scene.
pub struct SynthScene {
    pub name: String,
    pub indoor: bool,
    pub panorama: Panorama,
    sidecar: Sidecar,
}

fn scene_seed(seed: u64, index: usize) -> u64 {
    splitmix64(seed ^ splitmix64(index as u64 ^ 0x5359_4e54))
}

/// Draws and renders scene `index` of `opts` (deterministic in `(seed, index)`).
pub fn render_scene(opts: &SynthOptions, index: usize) -> Result<SynthScene, Error> {
    let start = std::time::Instant::now();
    let pool = opts.pool_dir.as_ref().map(|d| OutdoorPool { dir: d.clone(), files: opts.pool_files.clone() });
    let mut attempt = 0u64;
    loop {
        let mut r = Rng::new(scene_seed(opts.seed, index) ^ attempt, 0);
        let indoor = r.chance(opts.indoor_fraction);
        let name = format!("synth_{}_{:05}.hdr", opts.seed, index);
        let result: Result<(Panorama, SceneInfo), Error> = if indoor {
            random_indoor(&mut r, pool.as_ref(), opts.width).and_then(|(mut s, floor)| {
                let sol = s.solve(opts.bounces);
                let p = s.render(&sol, opts.width, opts.supersample)?;
                Ok((p, indoor_info(&s, floor, sol.bounces_run)))
            })
        } else {
            let s = random_outdoor(&mut r);
            s.render(opts.width, opts.supersample).map(|p| (p, SceneInfo::Outdoor(Box::new(s))))
        };
        match result {
            Ok((panorama, scene)) => {
                let sidecar = Sidecar {
                    generator: GENERATOR_VERSION,
                    seed: opts.seed,
                    index,
                    file: name.clone(),
                    width: panorama.width,
                    height: panorama.height,
                    units: "linear sRGB radiance in cd/m^2 (colours have unit Rec. 709 luminance); illuminance in lux, flux in lm",
                    scene,
                    seconds: start.elapsed().as_secs_f64(),
                };
                return Ok(SynthScene { name, indoor, panorama, sidecar });
            }
            // A draw that cannot be built (no room for the camera) is redrawn deterministically.
            Err(e) if e.status == Status::InvalidArgument && attempt < 16 => attempt += 1,
            Err(e) => return Err(e),
        }
    }
}

/// Writes a panorama as Radiance RGBE.
pub fn write_hdr(p: &Panorama, path: &Path) -> Result<(), Error> {
    let img = image::Rgb32FImage::from_raw(p.width as u32, p.height as u32, p.data.clone())
        .ok_or_else(|| Error::invalid_argument("panorama buffer size mismatch"))?;
    img.save_with_format(path, image::ImageFormat::Hdr)
        .map_err(|e| Error::new(Status::Io, format!("cannot write {}: {e}", path.display())))
}

#[derive(Serialize)]
struct ManifestFile {
    file: String,
    indoor: bool,
    sidecar: String,
}

#[derive(Serialize)]
struct Manifest {
    generator: &'static str,
    seed: u64,
    width: usize,
    indoor_fraction: f32,
    bounces: usize,
    supersample: usize,
    outdoor_pool: Option<String>,
    outdoor_pool_files: Vec<String>,
    files: Vec<ManifestFile>,
}

pub struct SynthSummary {
    pub count: usize,
    pub indoor: usize,
    pub seconds: f64,
    /// Tone-mapped 256×128 sRGB thumbnails (RGB8), when `SynthOptions::thumbnails` is set.
    pub thumbnails: Vec<Vec<u8>>,
}

/// Width of the preview thumbnails.
pub const THUMB_W: usize = 256;

/// A 256×128 sRGB preview: exposure puts the median luminance at 0.18, then clip and encode.
pub fn thumbnail(p: &Panorama) -> Result<Vec<u8>, Error> {
    let small = if p.width.is_multiple_of(THUMB_W) { p.downsample_to(THUMB_W)? } else { p.clone() };
    let median = crate::dataset::median_luminance(&small.data);
    let k = if median > 0.0 { 0.18 / median } else { 1.0 };
    Ok(small.data.iter().map(|v| envlight::colour::linear_to_display(v * k)).collect())
}

/// Writes thumbnails as a PNG contact sheet, `cols` per row.
pub fn write_contact_sheet(thumbs: &[Vec<u8>], cols: usize, path: &Path) -> Result<(), Error> {
    let (tw, th) = (THUMB_W, THUMB_W / 2);
    let cols = cols.max(1).min(thumbs.len().max(1));
    let rows = thumbs.len().div_ceil(cols);
    let mut img = image::RgbImage::new((cols * tw) as u32, (rows * th) as u32);
    for (n, t) in thumbs.iter().enumerate() {
        if t.len() != tw * th * 3 {
            continue;
        }
        let (ox, oy) = ((n % cols) * tw, (n / cols) * th);
        for y in 0..th {
            for x in 0..tw {
                let i = (y * tw + x) * 3;
                img.put_pixel((ox + x) as u32, (oy + y) as u32, image::Rgb([t[i], t[i + 1], t[i + 2]]));
            }
        }
    }
    img.save(path).map_err(|e| Error::new(Status::Io, format!("cannot write {}: {e}", path.display())))
}

/// Renders `opts.count` scenes into `opts.out` (panorama, sidecar, manifest).
pub fn generate(opts: &SynthOptions) -> Result<SynthSummary, Error> {
    if opts.count == 0 {
        return Err(Error::invalid_argument("count must be at least 1"));
    }
    if !(0.0..=1.0).contains(&opts.indoor_fraction) {
        return Err(Error::invalid_argument("indoor fraction must be in [0, 1]"));
    }
    if opts.width < 64 || !opts.width.is_multiple_of(2) || opts.width > 8192 {
        return Err(Error::invalid_argument("width must be even and in 64..=8192"));
    }
    std::fs::create_dir_all(&opts.out)
        .map_err(|e| Error::new(Status::Io, format!("cannot create {}: {e}", opts.out.display())))?;
    let start = std::time::Instant::now();
    let bar = crate::progress::bar(opts.count as u64, "panoramas", opts.progress);
    let mut files = Vec::new();
    let mut indoor = 0;
    let mut thumbnails = Vec::new();
    for i in opts.first_index..opts.first_index + opts.count {
        let s = render_scene(opts, i)?;
        write_hdr(&s.panorama, &opts.out.join(&s.name))?;
        let side = s.name.replace(".hdr", ".json");
        let text = serde_json::to_string_pretty(&s.sidecar)
            .map_err(|e| Error::invalid_argument(format!("sidecar: {e}")))?;
        std::fs::write(opts.out.join(&side), text + "\n")
            .map_err(|e| Error::new(Status::Io, format!("cannot write {side}: {e}")))?;
        indoor += usize::from(s.indoor);
        if opts.thumbnails {
            thumbnails.push(thumbnail(&s.panorama)?);
        }
        files.push(ManifestFile { file: s.name, indoor: s.indoor, sidecar: side });
        bar.inc(1);
    }
    bar.finish_and_clear();
    // Merge with the entries of earlier runs into the same folder.
    let path = opts.out.join("manifest.json");
    let mut by_name: BTreeMap<String, serde_json::Value> = BTreeMap::new();
    if let Ok(text) = std::fs::read_to_string(&path) {
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
            for f in v.get("files").and_then(|f| f.as_array()).into_iter().flatten() {
                if let Some(n) = f.get("file").and_then(|x| x.as_str()) {
                    by_name.insert(n.to_string(), f.clone());
                }
            }
        }
    }
    for f in &files {
        by_name.insert(
            f.file.clone(),
            serde_json::to_value(f).map_err(|e| Error::invalid_argument(e.to_string()))?,
        );
    }
    let manifest = Manifest {
        generator: GENERATOR_VERSION,
        seed: opts.seed,
        width: opts.width,
        indoor_fraction: opts.indoor_fraction,
        bounces: opts.bounces,
        supersample: opts.supersample,
        outdoor_pool: opts.pool_dir.as_ref().map(|p| p.display().to_string()),
        outdoor_pool_files: opts.pool_files.clone(),
        files: Vec::new(),
    };
    let mut v = serde_json::to_value(&manifest).map_err(|e| Error::invalid_argument(e.to_string()))?;
    v["files"] = serde_json::Value::Array(by_name.into_values().collect());
    let text = serde_json::to_string_pretty(&v).map_err(|e| Error::invalid_argument(e.to_string()))?;
    std::fs::write(&path, text + "\n")
        .map_err(|e| Error::new(Status::Io, format!("cannot write manifest: {e}")))?;
    Ok(SynthSummary { count: files.len(), indoor, seconds: start.elapsed().as_secs_f64(), thumbnails })
}

/// The outdoor panoramas of `dir` that `envlight dataset` would put in `split` with this seed
/// and these fractions (so windows never show a validation panorama).
pub fn outdoor_pool_files(
    dir: &Path,
    split: &str,
    seed: u64,
    fractions: (f64, f64),
) -> Result<Vec<String>, Error> {
    let pool = crate::dataset::PanoramaPool::load(dir, seed, fractions, 0)?;
    let indoor = pool.indoor.as_ref().ok_or_else(|| {
        Error::invalid_argument(format!("{} has no manifest.json with indoor flags", dir.display()))
    })?;
    Ok(pool.members(split).into_iter().filter(|n| indoor.get(n) == Some(&false)).collect())
}
