//! Mixed-reality views rendered from HDR panoramas, with exact ground truth
//! (`envlight dataset`).
//!
//! This follows Marques et al. 2021, §4.1 (random yaw/pitch, perspective projection, a warp
//! for camera translation, gamma; ground truth = SH of the rotated, warped HDR panorama) and
//! goes beyond it: roll, random field of view, auto-exposure, exact-GT augmentations (mirror,
//! colour cast, exposure, exposure error, light-source editing), optional camera-response /
//! noise / blur / JPEG robustness, exact irradiance at 512 normals, and a CIELUV target for the
//! auxiliary decoder.
//!
//! # The pipeline for one view
//! 1. **Parameters** ([`sample_view`]) from a ChaCha8 generator seeded by
//!    `(seed, panorama file name, view number)` only, so the output does not depend on the
//!    thread count or on which other panoramas are present.
//! 2. **Source world** (per view): the panorama `P`, optionally light-edited (each detected
//!    emitter's pixels multiplied by an RGB gain `g_k`, see [Light-source editing](#light-source-editing)),
//!    optionally mirrored (`P'(ω) = P(ω with x → −x)`) and multiplied by per-channel colour-cast
//!    gains.
//! 3. **Camera**: camera-to-world rotation `R = R_y(yaw) · R_x(−pitch) · R_z(roll)` ([`camera_rotation`]):
//!    yaw about +y (positive turns toward +x), then pitch about the camera's +x (positive looks
//!    up, hence the minus: a rotation about +x by +θ tilts +z toward −y), then roll about the
//!    camera's +z. Perspective pinhole, horizontal FOV `hfov`, 256×192, row 0 = top.
//! 4. **Translation** (Gardner et al. 2017 / the paper's Eq. 3): the scene is the unit sphere
//!    textured with the panorama, the camera sits at `t` (|t| ≤ 0.3) inside it. A ray `d` from
//!    `t` hits the sphere at `p = t + s·d`, `s = −t·d + sqrt((t·d)² − |t|² + 1)`, and sees `P(p)`.
//!    The warped world `W(d) = P'(p(d))` replaces `P'` for everything below.
//! 5. **Frame**: each pixel averages `S×S` (default 2×2) bilinear taps of the source world.
//!    Auto-exposure `k = target / median(luminance)` (median over the view's pixels, element of
//!    rank ⌊N/2⌋; `target ~ U[0.1, 0.3]`). With `--exposure-ev e` the camera's auto-exposure
//!    misses: `k ← k · 2^u`, `u ~ U[−e, e]` (recorded as `exposure_ev`; `exposure` is the final
//!    k). Frame = `round(255 · sRGB(clip(k·L, 0, 1)))`.
//!    With `--robustness`: optional blur and sensor noise on `k·L` (linear, before clipping), a
//!    pure gamma response (1.8–2.6) instead of sRGB, JPEG compression (quality 40–95).
//! 6. **Ground truth** (all of `k·W`, i.e. the scene the frame shows, in camera space):
//!    * SH27 — without translation, the panorama's SH is projected once (f64) and rotated:
//!      `sh_cam = k · rotate(gains ∘ mirror(sh_world + Σ_k (g_k − 1) ∘ sh_k), R⁻¹)` with `sh_k`
//!      the projection of emitter k's pixels alone; with translation the warped world is
//!      rendered at 256×128 (from a 256×128 box-downsampled copy of the — edited — panorama)
//!      and projected. Both are checked against direct projections in the tests.
//!    * irradiance at the 512 Fibonacci normals (camera space), `E(n) = ∫ k W(ω) max(0, n·ω) dω`,
//!      summed directly over a 64×32 box-downsampled copy of the (edited, warped) world — no SH.
//!    * CIELUV (D65) of the final 8-bit frame decoded as sRGB, box-averaged to 64×48, float16.
//!
//! # Light-source editing
//! Once per panorama ([`PreparedPanorama::new`], deterministic) the **emitters** are found
//! ([`detect_emitters`]): pixels whose luminance exceeds [`EMITTER_REL_THRESHOLD`] × the
//! panorama's solid-angle-weighted mean luminance, grouped into 8-connected components (wrapping
//! in longitude: column 0 touches column W−1); components under [`EMITTER_MIN_PIXELS`] pixels
//! are dropped and at most [`MAX_EMITTERS`] are kept, by solid-angle-weighted luminance power
//! (brightest first). For each emitter the panorama keeps, so that an edit costs no
//! re-projection and the ground truth stays exact by linearity:
//! * its full-resolution pixel indices,
//! * `sh_k`, the f64 projection of the panorama masked to the region ([`sh::project_equirect_pixels`]),
//! * its share of every pixel of the 64×32 irradiance copy (a box average mixes region and
//!   non-region pixels; the share is the region pixels' part), so that the edited copy is
//!   `base + Σ_k (g_k − 1) · share_k` — the same sum as downsampling the edited panorama,
//! * the 256×128 warp-source pixels its region touches, which a translated view recomputes
//!   from the edited panorama (bit-identical to downsampling the whole edited panorama).
//!
//! Per view, independently for each emitter with probability `light_edit_prob`, the gain is
//! `g_k = a · t / lum(t)` with `a` log-uniform in `[1/s, s]` (`light_edit_scale` s) and
//! `t_c ~ U[1 − τ, 1 + τ]` (`light_edit_tint` τ), so `lum(g_k) = a`. Only edited views build
//! the edited full-resolution panorama (a copy with the region pixels multiplied; the copies
//! are pooled per panorama and restored region by region, so a view pays O(region pixels), not
//! a fresh full-resolution allocation); the frame is rendered from it. Gains are recorded in `light_gains` (one per emitter of the panorama, in
//! emitter order; empty when nothing is edited).
//!
//! **Where this breaks physics.** Only the emitter's own pixels change: the walls, floor and
//! objects it lit keep their radiance, so an edited scene's indirect light (and its shading,
//! shadows and specular highlights) is inconsistent with its light sources — a lamp made 2×
//! brighter does not make the room brighter, and a tinted lamp does not tint the shadows or
//! the surfaces it illuminates. The ground truth is exact for the *edited panorama*, which is
//! what the frame shows; it is not the lighting of a physically re-lit scene. The detection is
//! a luminance threshold, so bright non-emitters (a sunlit white wall, a specular reflection of
//! the sun) can count as emitters, and an emitter partly below the threshold is edited only
//! above it (its dimmer rim keeps its radiance).
//!
//! # Splits
//! By panorama, deterministically: each file name gets `h = splitmix64(seed ⊕ fnv1a64(name))`,
//! names are sorted by `h` (ties by name) and the first `round(f_train·n)` go to train, the next
//! `round(f_val·n)` to val, the rest to test. When the panorama folder has a `manifest.json`
//! with `files[].{file, indoor}`, this is done separately for indoor and outdoor (stratified).
//!
//! # Output (docs/DESIGN.md)
//! `OUT/manifest.json` plus per split `S_frames.npy` (u8 [N,192,256,3]), `S_sh.npy` (f32 [N,27]),
//! `S_irr.npy` (f32 [N,512,3]), `S_luv.npy` (f16 [N,48,64,3]), `S_meta.npy` (f32 [N,8]: yaw,
//! pitch, roll, hfov, exposure, target median, mirror, gamma with 0 = sRGB curve), `S_clip.npy`
//! (f32 [N,4]: [`clip_target`], the exact radiance behind the frame's clipped pixels).
//!
//! # Where it lives
//! * [`view`]: [`ViewConfig`], [`ViewParams`], the camera rotation and [`sample_view`].
//! * [`prepared`]: [`PreparedPanorama`], what every view of a panorama shares.
//! * [`emitters`]: emitter detection and light-source editing.
//! * [`world`]: the [`World`] one view sees (mirror, colour cast, translation warp).
//! * [`camera`]: rendering, auto-exposure, blur / noise / response / JPEG, the CIELUV frame.
//! * [`truth`]: the exact ground truth ([`ground_truth`], [`clip_target`]).
//! * [`pool`]: panorama lists, indoor flags and splits ([`PanoramaPool`]).
//! * [`shards`]: the `.npy` writers.
//! * here: one view ([`render_view`]), the views of a panorama ([`render_views`]) and the run
//!   ([`generate`]).
//!
//! Every public item is re-exported here, so `envlight_lab::dataset::X` names it whichever
//! file it lives in.
pub mod camera;
pub mod emitters;
pub mod pool;
pub mod prepared;
pub mod shards;
pub mod truth;
pub mod view;
pub mod world;

use std::collections::BTreeMap;
use std::path::PathBuf;

use glam::Vec3;
use rayon::prelude::*;
use serde::Serialize;

pub use crate::random::{fnv1a64, splitmix64};
pub use camera::{
    add_sensor_noise, auto_exposure, develop, frame_luv, median_luminance, motion_blur_rows, render_linear,
    render_linear_sized, Quantiser,
};
pub use emitters::{
    detect_emitters, EditedPanorama, Emitter, EMITTER_MIN_PIXELS, EMITTER_REL_THRESHOLD, MAX_EMITTERS,
};
pub use pool::{assign_splits, list_panoramas, read_indoor_flags, PanoramaPool, SPLITS};
pub use prepared::{IrradianceSource, PreparedPanorama};
pub use shards::{f16_bits_to_f32, f32_to_f16_bits, npy_header, NpyWriter};
pub use truth::{clip_target, ground_truth};
pub use view::{camera_rotation, sample_view, ViewConfig, ViewParams};
pub use world::{warp, World};

use envlight::error::Error;
use envlight::sh::{self, ShCoefficients};
use shards::SplitWriters;

/// Frame size of every view (4:3, the model's native input).
pub const FRAME_W: usize = 256;
pub const FRAME_H: usize = 192;
/// CIELUV target size.
pub const LUV_W: usize = 64;
pub const LUV_H: usize = 48;
/// Number of fixed irradiance normals (Fibonacci sphere, camera space).
pub const N_NORMALS: usize = 512;
/// Width of the panorama copy the irradiance ground truth is integrated over (64×32).
pub const IRR_SRC_W: usize = 64;
/// Width of the warped world rendered for the SH of translated views (256×128).
pub const WARP_W: usize = 256;
/// Columns of `S_meta.npy`.
pub const META_COLUMNS: [&str; 8] =
    ["yaw_deg", "pitch_deg", "roll_deg", "hfov_deg", "exposure", "target_median", "mirror", "gamma"];
/// Bumped whenever the same seed would produce different bytes (2: sensor noise from
/// `rand_distr`'s normal sampler instead of Box–Muller).
pub const GENERATOR_VERSION: &str = "envlight-dataset/2";

/// One rendered view with its ground truth.
#[derive(Clone, Debug)]
pub struct View {
    pub params: ViewParams,
    /// `FRAME_H×FRAME_W×3` sRGB (or the view's response) 8-bit, row 0 = top.
    pub frame: Vec<u8>,
    /// SH27 of k·W in camera space.
    pub sh: ShCoefficients,
    /// Irradiance of k·W at the `N_NORMALS` camera-space normals.
    pub irr: Vec<[f32; 3]>,
    /// CIELUV, `LUV_H×LUV_W`.
    pub luv: Vec<[f32; 3]>,
    /// [`clip_target`] of the frame.
    pub clip: [f32; 4],
}

/// Renders one view: frame, auto-exposure, robustness, ground truth (sets `params.exposure`
/// and trims `params.light_gains` to the panorama's emitters).
pub fn render_view(
    prep: &PreparedPanorama,
    mut params: ViewParams,
    normals: &[Vec3],
    ss: usize,
) -> Result<View, Error> {
    let q = params.rotation();
    // Keep the gains of this panorama's emitters (none when none of them is edited).
    params.light_gains.truncate(prep.emitters.len());
    if params.light_gains.iter().all(|g| *g == [1.0; 3]) {
        params.light_gains.clear();
    }
    let edits = prep.active_edits(&params);
    let edited = (!edits.is_empty()).then(|| prep.edited_panorama(&edits));
    let world = World {
        pano: edited.as_deref().unwrap_or(&prep.pano),
        mirror: params.mirror,
        gains: params.color_cast,
        translation: Vec3::from_array(params.translation),
    };
    let mut lin = render_linear(&world, q, params.hfov_deg, ss);
    let (k_auto, median) = auto_exposure(&lin, params.target_median, prep.mean_luminance);
    // The exposure error: the camera's auto-exposure misses by `exposure_ev` stops.
    let k = k_auto * params.exposure_ev.exp2();
    params.exposure = k;
    params.median_luminance = median;
    lin.iter_mut().for_each(|v| *v *= k);
    // The radiance behind clipped pixels is k·L before the camera's blur and noise.
    let truth = (params.blur_sigma > 0.0 || params.noise != [0.0; 2]).then(|| lin.clone());
    let frame = develop(&mut lin, &params)?;
    let luv = frame_luv(&frame);
    let clip = clip_target(&frame, truth.as_deref().unwrap_or(&lin));
    let (sh_cam, irr) = truth::ground_truth_edited(prep, &params, normals, &edits, edited.as_deref())?;
    let sh_cam = sh_cam.scale(k);
    let irr = irr.into_iter().map(|e| e.map(|v| v * k)).collect();
    Ok(View { params, frame, sh: sh_cam, irr, luv, clip })
}

/// Renders views `0..count` of `prep` drawn with `cfg` and `seed` ([`sample_view`]), in
/// parallel and in view order, ticking `progress` once per view.
pub fn render_views(
    prep: &PreparedPanorama,
    cfg: &ViewConfig,
    seed: u64,
    count: usize,
    normals: &[Vec3],
    progress: &indicatif::ProgressBar,
) -> Result<Vec<View>, Error> {
    (0..count)
        .into_par_iter()
        .map(|j| {
            let v = render_view(prep, sample_view(cfg, seed, &prep.name, j), normals, cfg.supersample);
            progress.inc(1);
            v
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------

/// Options of one `envlight dataset` run.
#[derive(Clone, Debug)]
pub struct DatasetOptions {
    pub panoramas: PathBuf,
    pub out: PathBuf,
    pub views_per_panorama: usize,
    pub seed: u64,
    /// Which splits to write (any of train/val/test).
    pub splits: Vec<String>,
    /// (train, val) fractions; test gets the rest.
    pub fractions: (f64, f64),
    pub view: ViewConfig,
    /// Use at most this many panoramas (sorted by name), 0 = all.
    pub limit: usize,
    pub progress: bool,
}

#[derive(Serialize)]
struct Manifest<'a> {
    generator: &'a str,
    seed: u64,
    panoramas_dir: String,
    views_per_panorama: usize,
    split_fractions: [f64; 3],
    stratified_by_indoor: bool,
    config: &'a ViewConfig,
    frame_size: [usize; 2],
    luv_size: [usize; 2],
    meta_columns: [&'a str; 8],
    splits: BTreeMap<&'a str, Vec<String>>,
    counts: BTreeMap<&'a str, usize>,
    /// Number of detected emitters per rendered panorama (light-source editing).
    emitters: &'a BTreeMap<String, usize>,
    normals: Vec<[f32; 3]>,
    views: Vec<ViewParams>,
}

/// Summary of a finished run.
#[derive(Clone, Debug)]
pub struct DatasetSummary {
    pub views: usize,
    pub counts: BTreeMap<String, usize>,
    pub seconds: f64,
    /// Detected emitters per rendered panorama (file name → count).
    pub emitters: BTreeMap<String, usize>,
}

impl DatasetSummary {
    /// Mean number of detected emitters per rendered panorama (0 when none was rendered).
    pub fn mean_emitters(&self) -> f64 {
        if self.emitters.is_empty() {
            return 0.0;
        }
        self.emitters.values().sum::<usize>() as f64 / self.emitters.len() as f64
    }
}

/// Generates the shards of `opts` (see the module docs).
pub fn generate(opts: &DatasetOptions) -> Result<DatasetSummary, Error> {
    opts.view.validate()?;
    if opts.views_per_panorama == 0 {
        return Err(Error::invalid_argument("views per panorama must be at least 1"));
    }
    for s in &opts.splits {
        if !SPLITS.contains(&s.as_str()) {
            return Err(Error::invalid_argument(format!("unknown split '{s}' (train, val, test)")));
        }
    }
    let (ft, fv) = opts.fractions;
    if !(ft >= 0.0 && fv >= 0.0 && ft + fv <= 1.0 + 1e-9) {
        return Err(Error::invalid_argument("split fractions must be non-negative and sum to at most 1"));
    }
    let start = std::time::Instant::now();
    let pool = PanoramaPool::load(&opts.panoramas, opts.seed, opts.fractions, opts.limit)?;
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::io_at("cannot create", &opts.out, e))?;
    let normals = sh::fibonacci_sphere(N_NORMALS);

    let split_members: BTreeMap<&str, Vec<String>> = SPLITS.map(|s| (s, pool.members(s))).into();
    let total: usize =
        opts.splits.iter().map(|s| split_members[s.as_str()].len() * opts.views_per_panorama).sum();
    let bar = crate::progress::bar(total as u64, "views", opts.progress);

    let mut all_params = Vec::new();
    let mut counts = BTreeMap::new();
    let mut emitters: BTreeMap<String, usize> = BTreeMap::new();
    for split in SPLITS {
        if !opts.splits.iter().any(|s| s == split) {
            continue;
        }
        let members = &split_members[split];
        let n = members.len() * opts.views_per_panorama;
        counts.insert(split.to_string(), n);
        if n == 0 {
            SplitWriters::remove(&opts.out, split);
            continue;
        }
        let mut writers = SplitWriters::create(&opts.out, split, n)?;
        let chunk = rayon::current_num_threads().max(1) * 2;
        let mut index = 0;
        for group in members.chunks(chunk) {
            let rendered: Vec<Result<(usize, Vec<View>), Error>> = group
                .par_iter()
                .map(|name| {
                    let prep = PreparedPanorama::load(&pool.dir.join(name))?;
                    let views =
                        render_views(&prep, &opts.view, opts.seed, opts.views_per_panorama, &normals, &bar)?;
                    Ok((prep.emitters.len(), views))
                })
                .collect();
            for (name, result) in group.iter().zip(rendered) {
                let (n_emitters, views) = result?;
                emitters.insert(name.clone(), n_emitters);
                for mut v in views {
                    v.params.index = index;
                    v.params.split = split.to_string();
                    index += 1;
                    writers.write(&v)?;
                    all_params.push(v.params);
                }
            }
        }
        writers.finish()?;
    }
    bar.finish_and_clear();

    let manifest = Manifest {
        generator: GENERATOR_VERSION,
        seed: opts.seed,
        panoramas_dir: opts.panoramas.display().to_string(),
        views_per_panorama: opts.views_per_panorama,
        split_fractions: [ft, fv, (1.0 - ft - fv).max(0.0)],
        stratified_by_indoor: pool.indoor.is_some(),
        config: &opts.view,
        frame_size: [FRAME_W, FRAME_H],
        luv_size: [LUV_W, LUV_H],
        meta_columns: META_COLUMNS,
        splits: split_members,
        counts: counts
            .iter()
            .map(|(k, v)| (SPLITS.iter().find(|s| *s == k).copied().unwrap_or("?"), *v))
            .collect(),
        emitters: &emitters,
        normals: normals.iter().map(|n| n.to_array()).collect(),
        views: all_params,
    };
    let path = opts.out.join("manifest.json");
    let text = serde_json::to_string_pretty(&manifest)
        .map_err(|e| Error::invalid_argument(format!("manifest: {e}")))?;
    std::fs::write(&path, text + "\n").map_err(|e| Error::io_at("cannot write", &path, e))?;
    let views = manifest.views.len();
    Ok(DatasetSummary { views, counts, seconds: start.elapsed().as_secs_f64(), emitters })
}
