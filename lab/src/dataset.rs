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
//! pitch, roll, hfov, exposure, target median, mirror, gamma with 0 = sRGB curve).
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use glam::{Mat3, Quat, Vec3};
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::panorama::{fast_atan2, Panorama};
use envlight::colour::{linear_rgb_to_luv, luminance, srgb8_to_linear_table, srgb_to_linear};
use envlight::error::Error;
use envlight::sh::{self, ShCoefficients};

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
/// Bumped whenever the same seed would produce different bytes.
pub const GENERATOR_VERSION: &str = "envlight-dataset/1";

/// A pixel is part of an emitter when its luminance exceeds this multiple of the panorama's
/// solid-angle-weighted mean luminance. Why 8, measured on the 118 panoramas of the shared
/// pool (mean over panoramas of the solid angle / share of the light above the threshold):
/// 2× 5.6% / 65%, 4× 2.2% / 55%, **8× 0.93% / 48%**, 16× 0.38% / 42%. Above ~8× the mask is
/// concentrated light (suns, lamps, windows, softboxes: half the light in 1% of the sphere);
/// going down to 4× more than doubles the area for 7 points of light, the extra being bright
/// sky, clouds and lit walls, which are not light sources to edit; going up to 16× starts
/// cutting emitters into core and rim. A relative threshold adapts to the exposure of the file,
/// and bounds what an edit can touch: pixels above 8× the mean carry more than 8× their share
/// of the light, so together they always cover less than 1/8 of the sphere. (On the pool this
/// finds 5.8 emitters per panorama on average; 72 of 118 reach the cap of [`MAX_EMITTERS`].)
pub const EMITTER_REL_THRESHOLD: f64 = 8.0;
/// Components with fewer pixels are ignored (single hot pixels, sensor sparkle).
pub const EMITTER_MIN_PIXELS: usize = 2;
/// At most this many emitters per panorama, the most powerful ones.
pub const MAX_EMITTERS: usize = 8;

// ---------------------------------------------------------------------------------------------
// Configuration and per-view parameters

/// Ranges the view parameters are drawn from.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ViewConfig {
    /// Pitch ~ U[−r, r] degrees (30 by default; the paper uses 15).
    pub pitch_range_deg: f32,
    /// Roll ~ U[−r, r] degrees.
    pub roll_range_deg: f32,
    pub hfov_min_deg: f32,
    pub hfov_max_deg: f32,
    /// Largest camera translation inside the unit sphere (0 disables).
    pub translation_max: f32,
    /// Probability that a view is translated at all (the others use the exact rotation path).
    pub translation_prob: f32,
    /// Probability of the horizontal-mirror augmentation.
    pub mirror_prob: f32,
    /// Colour-cast strength c: gains ~ U[1−c, 1+c] per channel, normalised to unit luminance.
    pub color_cast: f32,
    pub target_min: f32,
    pub target_max: f32,
    /// Camera response / noise / blur / JPEG variation.
    pub robustness: bool,
    /// S×S supersampling per pixel.
    pub supersample: usize,
    /// Exposure error e in EV: after auto-exposure, k ← k·2^u with u ~ U[−e, e] (0 = off).
    #[serde(default)]
    pub exposure_ev: f32,
    /// Probability that each detected emitter of a view gets a light-edit gain (0 = off).
    #[serde(default)]
    pub light_edit_prob: f32,
    /// Light-edit strength s ≥ 1: an edited emitter's luminance gain is log-uniform in [1/s, s].
    #[serde(default = "default_light_edit_scale")]
    pub light_edit_scale: f32,
    /// Light-edit tint τ: per-channel factors U[1−τ, 1+τ], normalised to unit luminance.
    #[serde(default = "default_light_edit_tint")]
    pub light_edit_tint: f32,
}

fn default_light_edit_scale() -> f32 {
    2.0
}

fn default_light_edit_tint() -> f32 {
    0.15
}

impl Default for ViewConfig {
    fn default() -> Self {
        ViewConfig {
            pitch_range_deg: 30.0,
            roll_range_deg: 5.0,
            hfov_min_deg: 60.0,
            hfov_max_deg: 100.0,
            translation_max: 0.3,
            translation_prob: 0.5,
            mirror_prob: 0.5,
            color_cast: 0.2,
            target_min: 0.1,
            target_max: 0.3,
            robustness: false,
            supersample: 2,
            exposure_ev: 0.0,
            light_edit_prob: 0.0,
            light_edit_scale: default_light_edit_scale(),
            light_edit_tint: default_light_edit_tint(),
        }
    }
}

impl ViewConfig {
    /// Pure rotations, no augmentation: the setting for ground-truth checks.
    pub fn plain() -> Self {
        ViewConfig {
            translation_max: 0.0,
            translation_prob: 0.0,
            mirror_prob: 0.0,
            color_cast: 0.0,
            ..ViewConfig::default()
        }
    }

    pub fn validate(&self) -> Result<(), Error> {
        let finite = [
            self.pitch_range_deg,
            self.roll_range_deg,
            self.hfov_min_deg,
            self.hfov_max_deg,
            self.translation_max,
            self.translation_prob,
            self.mirror_prob,
            self.color_cast,
            self.target_min,
            self.target_max,
            self.exposure_ev,
            self.light_edit_prob,
            self.light_edit_scale,
            self.light_edit_tint,
        ];
        if finite.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid_argument("view configuration has a non-finite value"));
        }
        if !(0.0..=89.0).contains(&self.pitch_range_deg) || !(0.0..=90.0).contains(&self.roll_range_deg) {
            return Err(Error::invalid_argument(
                "pitch range must be in [0, 89] and roll range in [0, 90] degrees",
            ));
        }
        if !(self.hfov_min_deg > 1.0 && self.hfov_min_deg <= self.hfov_max_deg && self.hfov_max_deg < 170.0) {
            return Err(Error::invalid_argument("hfov range must satisfy 1 < min <= max < 170 degrees"));
        }
        if !(0.0..=0.9).contains(&self.translation_max) {
            return Err(Error::invalid_argument("translation must be in [0, 0.9] (inside the unit sphere)"));
        }
        for (p, name) in
            [(self.translation_prob, "translation probability"), (self.mirror_prob, "mirror probability")]
        {
            if !(0.0..=1.0).contains(&p) {
                return Err(Error::invalid_argument(format!("{name} must be in [0, 1]")));
            }
        }
        if !(0.0..=0.9).contains(&self.color_cast) {
            return Err(Error::invalid_argument("colour cast must be in [0, 0.9]"));
        }
        if !(self.target_min > 0.0 && self.target_min <= self.target_max && self.target_max <= 1.0) {
            return Err(Error::invalid_argument("exposure target range must satisfy 0 < min <= max <= 1"));
        }
        if !(1..=8).contains(&self.supersample) {
            return Err(Error::invalid_argument("supersample must be in 1..=8"));
        }
        if !(0.0..=8.0).contains(&self.exposure_ev) {
            return Err(Error::invalid_argument("exposure error must be in [0, 8] EV"));
        }
        if !(0.0..=1.0).contains(&self.light_edit_prob) {
            return Err(Error::invalid_argument("light-edit probability must be in [0, 1]"));
        }
        if !(1.0..=100.0).contains(&self.light_edit_scale) {
            return Err(Error::invalid_argument("light-edit scale must be in [1, 100] (gains in [1/s, s])"));
        }
        if !(0.0..=0.9).contains(&self.light_edit_tint) {
            return Err(Error::invalid_argument("light-edit tint must be in [0, 0.9]"));
        }
        Ok(())
    }
}

/// Everything that determines one view (recorded in the manifest).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ViewParams {
    /// Index of the view within its split's shard files.
    pub index: usize,
    pub split: String,
    pub panorama: String,
    /// Number of this view among its panorama's views (part of the RNG seed).
    pub view: usize,
    pub yaw_deg: f32,
    pub pitch_deg: f32,
    pub roll_deg: f32,
    pub hfov_deg: f32,
    /// Camera position inside the unit sphere, world (panorama) frame.
    pub translation: [f32; 3],
    /// Exposure k (set by auto-exposure when the view is rendered).
    pub exposure: f32,
    pub target_median: f32,
    /// Median luminance of the view before exposure (k = target / median).
    pub median_luminance: f32,
    pub mirror: bool,
    pub color_cast: [f32; 3],
    /// Pure-gamma response exponent; 0 means the sRGB curve.
    pub gamma: f32,
    /// Sensor noise: sigma² = a·x + b² in linear units (0, 0 = none).
    pub noise: [f32; 2],
    /// Gaussian blur sigma in pixels (0 = none).
    pub blur_sigma: f32,
    /// JPEG quality (0 = not compressed).
    pub jpeg_quality: u8,
    /// Exposure error in EV applied after auto-exposure: `exposure = 2^exposure_ev · target /
    /// median` (0 = none).
    #[serde(default)]
    pub exposure_ev: f32,
    /// RGB gain of each emitter of the panorama (in [`PreparedPanorama::emitters`] order;
    /// `[1, 1, 1]` = unedited). Empty when no emitter is edited.
    #[serde(default)]
    pub light_gains: Vec<[f32; 3]>,
}

impl ViewParams {
    pub fn meta_row(&self) -> [f32; 8] {
        [
            self.yaw_deg,
            self.pitch_deg,
            self.roll_deg,
            self.hfov_deg,
            self.exposure,
            self.target_median,
            if self.mirror { 1.0 } else { 0.0 },
            self.gamma,
        ]
    }

    /// A plain pose (no translation, no augmentation, sRGB, exposure given).
    pub fn pose(yaw_deg: f32, pitch_deg: f32, roll_deg: f32, hfov_deg: f32) -> Self {
        ViewParams {
            index: 0,
            split: String::new(),
            panorama: String::new(),
            view: 0,
            yaw_deg,
            pitch_deg,
            roll_deg,
            hfov_deg,
            translation: [0.0; 3],
            exposure: 1.0,
            target_median: 0.18,
            median_luminance: 0.0,
            mirror: false,
            color_cast: [1.0; 3],
            gamma: 0.0,
            noise: [0.0; 2],
            blur_sigma: 0.0,
            jpeg_quality: 0,
            exposure_ev: 0.0,
            light_gains: Vec::new(),
        }
    }

    pub fn translated(&self) -> bool {
        self.translation != [0.0; 3]
    }

    pub fn rotation(&self) -> Quat {
        camera_rotation(self.yaw_deg, self.pitch_deg, self.roll_deg)
    }
}

/// Camera-to-world rotation: yaw about +y, then pitch about the camera's +x (positive looks
/// up), then roll about the camera's +z. Intrinsic order, so `R = R_y(yaw) R_x(−pitch) R_z(roll)`.
pub fn camera_rotation(yaw_deg: f32, pitch_deg: f32, roll_deg: f32) -> Quat {
    Quat::from_rotation_y(yaw_deg.to_radians())
        * Quat::from_rotation_x(-pitch_deg.to_radians())
        * Quat::from_rotation_z(roll_deg.to_radians())
}

// ---------------------------------------------------------------------------------------------
// Deterministic randomness

/// 64-bit FNV-1a of a string (stable across platforms and Rust versions).
pub fn fnv1a64(s: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in s.as_bytes() {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// SplitMix64 finaliser: a bijective 64-bit mix.
pub fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

fn view_seed(seed: u64, panorama: &str, view: usize) -> u64 {
    splitmix64(splitmix64(seed ^ fnv1a64(panorama)) ^ splitmix64(view as u64 ^ 0x5eed))
}

struct Rng(ChaCha8Rng);

impl Rng {
    fn new(seed: u64, stream: u64) -> Self {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        r.set_stream(stream);
        Rng(r)
    }
    /// U[0, 1) with 53 random bits.
    fn unit(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        (lo as f64 + (hi as f64 - lo as f64) * self.unit()) as f32
    }
    fn chance(&mut self, p: f32) -> bool {
        self.unit() < p as f64
    }
    /// Standard normal (Box–Muller).
    fn normal(&mut self) -> f32 {
        let u1 = 1.0 - self.unit(); // (0, 1]
        let u2 = self.unit();
        ((-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()) as f32
    }
}

/// Draws the parameters of view number `view` of `panorama` (exposure is set at render time).
/// Geometry and augmentation draws use stream 0, robustness draws stream 1, so toggling
/// `robustness` does not change the poses. `light_gains` has [`MAX_EMITTERS`] slots when any is
/// edited (the panorama's emitters are not known here); [`render_view`] keeps those of the
/// panorama's emitters.
pub fn sample_view(cfg: &ViewConfig, seed: u64, panorama: &str, view: usize) -> ViewParams {
    let s = view_seed(seed, panorama, view);
    let mut r = Rng::new(s, 0);
    let mut p = ViewParams::pose(0.0, 0.0, 0.0, 0.0);
    p.panorama = panorama.to_string();
    p.view = view;
    p.yaw_deg = r.uniform(-180.0, 180.0);
    p.pitch_deg = r.uniform(-cfg.pitch_range_deg, cfg.pitch_range_deg);
    p.roll_deg = r.uniform(-cfg.roll_range_deg, cfg.roll_range_deg);
    p.hfov_deg = r.uniform(cfg.hfov_min_deg, cfg.hfov_max_deg);
    // Translation: horizontal-ish (vertical component at most 0.25 of the horizontal one).
    let translate = r.chance(cfg.translation_prob);
    let radius = r.uniform(0.0, cfg.translation_max);
    let azimuth = r.uniform(0.0, std::f32::consts::TAU);
    let vertical = r.uniform(-0.25, 0.25);
    if translate && radius > 0.0 {
        let dir = Vec3::new(azimuth.cos(), vertical, azimuth.sin()).normalize();
        p.translation = (dir * radius).to_array();
    }
    p.mirror = r.chance(cfg.mirror_prob);
    let mut g = [0.0f32; 3];
    for gc in g.iter_mut() {
        *gc = r.uniform(1.0 - cfg.color_cast, 1.0 + cfg.color_cast);
    }
    let lum = luminance(g);
    p.color_cast = g.map(|v| v / lum);
    p.target_median = r.uniform(cfg.target_min, cfg.target_max);
    // Draws added later come after all of the above (and are made whether or not their
    // feature is on), so the existing parameters keep their values for the same seed.
    let ev = r.uniform(-cfg.exposure_ev, cfg.exposure_ev);
    if cfg.exposure_ev > 0.0 {
        p.exposure_ev = ev;
    }
    // One slot per possible emitter; `render_view` trims them to the panorama's emitters.
    let ln_s = cfg.light_edit_scale.max(1.0).ln();
    let mut gains = [[1.0f32; 3]; MAX_EMITTERS];
    for g in gains.iter_mut() {
        let edit = r.chance(cfg.light_edit_prob);
        let a = r.uniform(-ln_s, ln_s).exp();
        let mut t = [0.0f32; 3];
        for tc in t.iter_mut() {
            *tc = r.uniform(1.0 - cfg.light_edit_tint, 1.0 + cfg.light_edit_tint);
        }
        let lum = luminance(t);
        if edit {
            *g = t.map(|v| a * v / lum);
        }
    }
    if gains.iter().any(|g| *g != [1.0; 3]) {
        p.light_gains = gains.to_vec();
    }

    let mut q = Rng::new(s, 1);
    let use_gamma = q.chance(0.5);
    let gamma = q.uniform(1.8, 2.6);
    let use_noise = q.chance(0.5);
    let noise = [q.uniform(0.0, 0.004), q.uniform(0.0, 0.004)];
    let use_blur = q.chance(0.3);
    let blur = q.uniform(0.3, 1.0);
    let use_jpeg = q.chance(0.3);
    let quality = 40 + (q.unit() * 56.0) as u8; // 40..=95
    if cfg.robustness {
        p.gamma = if use_gamma { gamma } else { 0.0 };
        p.noise = if use_noise { noise } else { [0.0; 2] };
        p.blur_sigma = if use_blur { blur } else { 0.0 };
        p.jpeg_quality = if use_jpeg { quality } else { 0 };
    }
    p
}

// ---------------------------------------------------------------------------------------------
// Per-panorama precomputation

/// A 64×32 copy of a world in structure-of-arrays form (direction, radiance × solid angle) for
/// direct irradiance sums.
#[derive(Clone, Debug)]
pub struct IrradianceSource {
    dx: Vec<f32>,
    dy: Vec<f32>,
    dz: Vec<f32>,
    wr: Vec<f32>,
    wg: Vec<f32>,
    wb: Vec<f32>,
}

impl IrradianceSource {
    pub fn new(p: &Panorama) -> Self {
        let n = p.width * p.height;
        let mut s = IrradianceSource {
            dx: Vec::with_capacity(n),
            dy: Vec::with_capacity(n),
            dz: Vec::with_capacity(n),
            wr: Vec::with_capacity(n),
            wg: Vec::with_capacity(n),
            wb: Vec::with_capacity(n),
        };
        for y in 0..p.height {
            let dw = sh::equirect_pixel_solid_angle(y, p.width, p.height);
            let v = (y as f64 + 0.5) / p.height as f64;
            for x in 0..p.width {
                let u = (x as f64 + 0.5) / p.width as f64;
                let d = sh::equirect_direction(u, v);
                let c = p.pixel(x, y);
                s.dx.push(d.x as f32);
                s.dy.push(d.y as f32);
                s.dz.push(d.z as f32);
                s.wr.push((c[0] as f64 * dw) as f32);
                s.wg.push((c[1] as f64 * dw) as f32);
                s.wb.push((c[2] as f64 * dw) as f32);
            }
        }
        s
    }

    /// `E(n) = Σ L(ω_j) max(0, n·ω_j) ΔΩ_j`, summed in 8 independent lanes (so the compiler
    /// vectorises it) and combined in f64.
    pub fn irradiance(&self, n: Vec3) -> [f32; 3] {
        const L: usize = 8;
        let (mut r, mut g, mut b) = ([0.0f32; L], [0.0f32; L], [0.0f32; L]);
        let chunks = self.dx.len() / L;
        for k in 0..chunks {
            let o = k * L;
            let (dx, dy, dz) = (&self.dx[o..o + L], &self.dy[o..o + L], &self.dz[o..o + L]);
            let (wr, wg, wb) = (&self.wr[o..o + L], &self.wg[o..o + L], &self.wb[o..o + L]);
            for l in 0..L {
                let c = (n.x * dx[l] + n.y * dy[l] + n.z * dz[l]).max(0.0);
                r[l] += c * wr[l];
                g[l] += c * wg[l];
                b[l] += c * wb[l];
            }
        }
        let mut out = [0.0f64; 3];
        for l in 0..L {
            out[0] += r[l] as f64;
            out[1] += g[l] as f64;
            out[2] += b[l] as f64;
        }
        for j in chunks * L..self.dx.len() {
            let c = (n.x * self.dx[j] + n.y * self.dy[j] + n.z * self.dz[j]).max(0.0) as f64;
            out[0] += c * self.wr[j] as f64;
            out[1] += c * self.wg[j] as f64;
            out[2] += c * self.wb[j] as f64;
        }
        out.map(|v| v as f32)
    }
}

/// One detected light source of a panorama (see the module docs, "Light-source editing").
#[derive(Clone, Debug)]
pub struct Emitter {
    /// Full-resolution pixel indices `y · width + x`, ascending.
    pub pixels: Vec<u32>,
    /// Σ luminance · ΔΩ over the region (what the emitters are ranked by).
    pub power: f64,
    /// World-space SH27 of the panorama masked to the region (f64 projection).
    pub sh: ShCoefficients,
    /// The region's part of the [`IrradianceSource`] weights: `(index, radiance share · ΔΩ)` for
    /// every 64×32 pixel whose box contains region pixels.
    pub irr_share: Vec<(u32, [f32; 3])>,
    /// Indices of the [`PreparedPanorama::warp_src`] pixels whose box contains region pixels.
    pub warp_pixels: Vec<u32>,
}

/// A loaded panorama with what every view of it shares.
pub struct PreparedPanorama {
    pub name: String,
    pub pano: Panorama,
    /// World-space SH27 of the full-resolution panorama (f64 projection).
    pub sh_world: ShCoefficients,
    /// 64×32 box-downsampled world for irradiance.
    pub irr: IrradianceSource,
    /// 256×128 box-downsampled copy, the source of the warped world of translated views.
    pub warp_src: Panorama,
    /// Solid-angle-weighted mean luminance (exposure fallback for black views).
    pub mean_luminance: f64,
    /// Detected light sources, most powerful first (at most [`MAX_EMITTERS`]).
    pub emitters: Vec<Emitter>,
    /// Box factor from `pano` to `warp_src`.
    pub warp_factor: usize,
    /// Clean copies of `pano.data` that [`PreparedPanorama::edited_panorama`] reuses (at most
    /// one per concurrent edited view), so that an edited view only scales and restores its
    /// regions instead of copying and faulting in a fresh full-resolution buffer (~2.4 ms at
    /// 1024×512).
    scratch: Mutex<Vec<Vec<f32>>>,
}

/// A light-edited copy of a [`PreparedPanorama`]'s full-resolution panorama (derefs to
/// [`Panorama`]). When dropped it restores the edited pixels and gives its buffer back to the
/// panorama's pool of clean copies.
pub struct EditedPanorama<'a> {
    prep: &'a PreparedPanorama,
    edits: Vec<(usize, [f32; 3])>,
    pano: Panorama,
}

impl std::ops::Deref for EditedPanorama<'_> {
    type Target = Panorama;
    fn deref(&self) -> &Panorama {
        &self.pano
    }
}

impl Drop for EditedPanorama<'_> {
    fn drop(&mut self) {
        let mut data = std::mem::take(&mut self.pano.data);
        let orig = &self.prep.pano.data;
        for &(k, _) in &self.edits {
            for &i in &self.prep.emitters[k].pixels {
                let o = i as usize * 3;
                data[o..o + 3].copy_from_slice(&orig[o..o + 3]);
            }
        }
        if let Ok(mut pool) = self.prep.scratch.lock() {
            pool.push(data);
        }
    }
}

/// The emitters of `p` (module docs): connected components (8-connectivity, wrapping in
/// longitude) of the pixels whose luminance exceeds `EMITTER_REL_THRESHOLD · mean_luminance`,
/// at least [`EMITTER_MIN_PIXELS`] pixels each, the [`MAX_EMITTERS`] most powerful (Σ luminance
/// · ΔΩ; ties by first pixel). Returns `(pixels ascending, power)`, most powerful first.
/// O(pixels): one labelling pass, a flood fill that visits each bright pixel once, one
/// gathering pass.
pub fn detect_emitters(p: &Panorama, mean_luminance: f64) -> Vec<(Vec<u32>, f64)> {
    const NONE: u32 = 0;
    const BRIGHT: u32 = u32::MAX;
    let (w, h) = (p.width, p.height);
    let thr = EMITTER_REL_THRESHOLD * mean_luminance;
    let row_dw: Vec<f64> = (0..h).map(|y| sh::equirect_pixel_solid_angle(y, w, h)).collect();
    let mut label: Vec<u32> = p
        .data
        .chunks_exact(3)
        .map(|c| if luminance([c[0], c[1], c[2]]) as f64 > thr { BRIGHT } else { NONE })
        .collect();
    // (pixel count, power, first pixel) per component; component c has label c + 1.
    let mut comps: Vec<(usize, f64, usize)> = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    for start in 0..w * h {
        if label[start] != BRIGHT {
            continue;
        }
        let id = comps.len() as u32 + 1;
        let (mut count, mut power) = (0usize, 0.0f64);
        label[start] = id;
        stack.push(start);
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            let c = p.pixel(x, y);
            count += 1;
            power += luminance(c) as f64 * row_dw[y];
            for ny in y.saturating_sub(1)..=(y + 1).min(h - 1) {
                for nx in [if x == 0 { w - 1 } else { x - 1 }, x, if x + 1 == w { 0 } else { x + 1 }] {
                    let j = ny * w + nx;
                    if label[j] == BRIGHT {
                        label[j] = id;
                        stack.push(j);
                    }
                }
            }
        }
        comps.push((count, power, start));
    }
    let mut order: Vec<usize> = (0..comps.len()).filter(|&c| comps[c].0 >= EMITTER_MIN_PIXELS).collect();
    order.sort_by(|&a, &b| comps[b].1.total_cmp(&comps[a].1).then(comps[a].2.cmp(&comps[b].2)));
    order.truncate(MAX_EMITTERS);
    // Label → output slot, then gather every kept region in ascending pixel order.
    let mut slot = vec![usize::MAX; comps.len() + 1];
    let mut out: Vec<(Vec<u32>, f64)> = Vec::with_capacity(order.len());
    for (k, &c) in order.iter().enumerate() {
        slot[c + 1] = k;
        out.push((Vec::with_capacity(comps[c].0), comps[c].1));
    }
    if !out.is_empty() {
        for (i, &l) in label.iter().enumerate() {
            if l != NONE && slot[l as usize] != usize::MAX {
                out[slot[l as usize]].0.push(i as u32);
            }
        }
    }
    out
}

/// The per-emitter data of `regions` of `pano` (see [`Emitter`]): SH of the masked panorama,
/// shares of the `irr_factor`-downsampled copy's pixels, touched `warp_factor` blocks.
fn build_emitters(
    pano: &Panorama,
    regions: Vec<(Vec<u32>, f64)>,
    irr_factor: usize,
    warp_factor: usize,
) -> Vec<Emitter> {
    let w = pano.width;
    let (iw, ih) = (w / irr_factor, pano.height / irr_factor);
    let ww = w / warp_factor;
    let mut irr_acc = vec![[0.0f64; 3]; iw * ih];
    let mut irr_seen = vec![false; iw * ih];
    let mut warp_seen = vec![false; ww * (pano.height / warp_factor)];
    let norm = 1.0 / (irr_factor * irr_factor) as f64;
    regions
        .into_iter()
        .map(|(pixels, power)| {
            let sh = sh::project_equirect_pixels(&pano.data, w, pano.height, &pixels);
            let mut irr_touched: Vec<u32> = Vec::new();
            let mut warp_pixels: Vec<u32> = Vec::new();
            for &i in &pixels {
                let (x, y) = (i as usize % w, i as usize / w);
                let c = pano.pixel(x, y);
                let s = (y / irr_factor) * iw + x / irr_factor;
                if !irr_seen[s] {
                    irr_seen[s] = true;
                    irr_touched.push(s as u32);
                }
                for ch in 0..3 {
                    irr_acc[s][ch] += c[ch] as f64;
                }
                let b = (y / warp_factor) * ww + x / warp_factor;
                if !warp_seen[b] {
                    warp_seen[b] = true;
                    warp_pixels.push(b as u32);
                }
            }
            let irr_share = irr_touched
                .iter()
                .map(|&s| {
                    let dw = sh::equirect_pixel_solid_angle(s as usize / iw, iw, ih);
                    irr_seen[s as usize] = false;
                    let a = std::mem::replace(&mut irr_acc[s as usize], [0.0; 3]);
                    (s, a.map(|v| (v * norm * dw) as f32))
                })
                .collect();
            for &b in &warp_pixels {
                warp_seen[b as usize] = false;
            }
            Emitter { pixels, power, sh, irr_share, warp_pixels }
        })
        .collect()
}

/// Largest integer factor ≤ `width / target` dividing both sides (so any 2:1 size works).
fn box_factor(p: &Panorama, target_w: usize) -> usize {
    let mut f = (p.width / target_w).max(1);
    while f > 1 && (!p.width.is_multiple_of(f) || !p.height.is_multiple_of(f) || p.width / f < 8) {
        f -= 1;
    }
    f
}

impl PreparedPanorama {
    pub fn new(name: &str, pano: Panorama) -> Result<Self, Error> {
        let mean_luminance = pano.mean_luminance();
        if mean_luminance.is_nan() || mean_luminance <= 0.0 || !mean_luminance.is_finite() {
            return Err(Error::invalid_argument(format!(
                "panorama {name} has no light (mean luminance {mean_luminance})"
            )));
        }
        let sh_world = sh::project_equirect(&pano.data, pano.width, pano.height);
        let irr_factor = box_factor(&pano, IRR_SRC_W);
        let small = pano.downsample(irr_factor)?;
        let irr = IrradianceSource::new(&small);
        let warp_factor = box_factor(&pano, WARP_W);
        let warp_src = pano.downsample(warp_factor)?;
        let regions = detect_emitters(&pano, mean_luminance);
        let emitters = build_emitters(&pano, regions, irr_factor, warp_factor);
        Ok(PreparedPanorama {
            name: name.to_string(),
            pano,
            sh_world,
            irr,
            warp_src,
            mean_luminance,
            emitters,
            warp_factor,
            scratch: Mutex::new(Vec::new()),
        })
    }

    /// `(emitter index, gain)` of the gains of `params` that change something: those of this
    /// panorama's emitters that are not `[1, 1, 1]`.
    pub fn active_edits(&self, params: &ViewParams) -> Vec<(usize, [f32; 3])> {
        params
            .light_gains
            .iter()
            .take(self.emitters.len())
            .enumerate()
            .filter(|(_, g)| **g != [1.0; 3])
            .map(|(k, g)| (k, *g))
            .collect()
    }

    /// The full-resolution panorama with the emitters of `edits` (indices into `emitters`, as
    /// from [`Self::active_edits`]) multiplied by their gains: a copy of `pano` (from the pool
    /// of clean copies when one is free) with the region pixels scaled.
    pub fn edited_panorama(&self, edits: &[(usize, [f32; 3])]) -> EditedPanorama<'_> {
        let pooled = self.scratch.lock().ok().and_then(|mut pool| pool.pop());
        let mut data = pooled.unwrap_or_else(|| self.pano.data.clone());
        for &(k, g) in edits {
            for &i in &self.emitters[k].pixels {
                let px = &mut data[i as usize * 3..][..3];
                for c in 0..3 {
                    px[c] *= g[c];
                }
            }
        }
        let pano = Panorama {
            width: self.pano.width,
            height: self.pano.height,
            data,
            sanitised: self.pano.sanitised,
        };
        EditedPanorama { prep: self, edits: edits.to_vec(), pano }
    }

    /// `warp_src` of the edited panorama `edited` (from [`Self::edited_panorama`] with the same
    /// `edits`): only the blocks the edited regions touch are recomputed, bit-identical to
    /// downsampling all of `edited`.
    pub fn edited_warp_src(&self, edited: &Panorama, edits: &[(usize, [f32; 3])]) -> Panorama {
        let mut src = self.warp_src.clone();
        let ww = src.width;
        for &(k, _) in edits {
            for &b in &self.emitters[k].warp_pixels {
                let (x, y) = (b as usize % ww, b as usize / ww);
                let v = edited.box_average(self.warp_factor, x, y);
                src.data[b as usize * 3..][..3].copy_from_slice(&v);
            }
        }
        src
    }

    /// The irradiance source of the edited panorama: `base + Σ (g − 1) · share` per pixel.
    pub fn edited_irradiance_source(&self, edits: &[(usize, [f32; 3])]) -> IrradianceSource {
        let mut src = self.irr.clone();
        for &(k, g) in edits {
            for &(s, share) in &self.emitters[k].irr_share {
                let s = s as usize;
                src.wr[s] += (g[0] - 1.0) * share[0];
                src.wg[s] += (g[1] - 1.0) * share[1];
                src.wb[s] += (g[2] - 1.0) * share[2];
            }
        }
        src
    }

    /// World-space SH of the edited panorama, `sh_world + Σ (g − 1) ∘ sh_k` (summed in f64).
    pub fn edited_sh_world(&self, edits: &[(usize, [f32; 3])]) -> ShCoefficients {
        if edits.is_empty() {
            return self.sh_world;
        }
        let mut acc = self.sh_world.rgb.map(|ch| ch.map(|v| v as f64));
        for &(k, g) in edits {
            for ((acc_c, e_c), g_c) in acc.iter_mut().zip(&self.emitters[k].sh.rgb).zip(g) {
                for (a, e) in acc_c.iter_mut().zip(e_c) {
                    *a += (g_c as f64 - 1.0) * *e as f64;
                }
            }
        }
        ShCoefficients { rgb: acc.map(|ch| ch.map(|v| v as f32)) }
    }

    pub fn load(path: &Path) -> Result<Self, Error> {
        let name = file_name(path);
        PreparedPanorama::new(&name, Panorama::load(path)?)
    }
}

fn file_name(path: &Path) -> String {
    path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

// ---------------------------------------------------------------------------------------------
// The source world seen by one view

/// The world as one view sees it: panorama, mirror, colour cast and camera translation.
#[derive(Clone, Copy)]
pub struct World<'a> {
    pub pano: &'a Panorama,
    pub mirror: bool,
    pub gains: [f32; 3],
    pub translation: Vec3,
}

impl World<'_> {
    /// Radiance arriving at the camera from world direction `d` (need not be unit).
    #[inline]
    pub fn sample(&self, d: Vec3) -> [f32; 3] {
        let mut p = d;
        if self.translation != Vec3::ZERO {
            p = warp(self.translation, d);
        }
        if self.mirror {
            p.x = -p.x;
        }
        let c = self.pano.sample_dir_fast(p);
        [c[0] * self.gains[0], c[1] * self.gains[1], c[2] * self.gains[2]]
    }

    /// The world rendered as an equirect image of `width`×`width/2` (pixel centres, one tap).
    pub fn to_equirect(&self, width: usize) -> Result<Panorama, Error> {
        let height = width / 2;
        let cols: Vec<(f32, f32)> = (0..width)
            .map(|x| {
                let (s, c) = (((x as f64 + 0.5) / width as f64 - 0.5) * std::f64::consts::TAU).sin_cos();
                (s as f32, c as f32)
            })
            .collect();
        let mut data = Vec::with_capacity(width * height * 3);
        for y in 0..height {
            let theta = (0.5 - (y as f64 + 0.5) / height as f64) * std::f64::consts::PI;
            let (st, ct) = (theta.sin() as f32, theta.cos() as f32);
            for &(sp, cp) in &cols {
                data.extend_from_slice(&self.sample(Vec3::new(ct * sp, st, ct * cp)));
            }
        }
        Panorama::new(width, height, data)
    }
}

/// The point of the unit sphere that a ray from `t` (|t| < 1) in direction `d` hits.
#[inline]
pub fn warp(t: Vec3, d: Vec3) -> Vec3 {
    let d = d.normalize();
    let b = t.dot(d);
    let s = -b + (b * b - t.length_squared() + 1.0).max(0.0).sqrt();
    t + d * s
}

// ---------------------------------------------------------------------------------------------
// Rendering

/// Renders the linear-radiance perspective view (no exposure), `FRAME_H×FRAME_W×3`.
pub fn render_linear(world: &World, q_cam_to_world: Quat, hfov_deg: f32, ss: usize) -> Vec<f32> {
    render_linear_sized(world, q_cam_to_world, hfov_deg, ss, FRAME_W, FRAME_H)
}

pub fn render_linear_sized(
    world: &World,
    q_cam_to_world: Quat,
    hfov_deg: f32,
    ss: usize,
    w: usize,
    h: usize,
) -> Vec<f32> {
    let m = Mat3::from_quat(q_cam_to_world);
    let tx = (hfov_deg.to_radians() * 0.5).tan();
    let ty = tx * h as f32 / w as f32;
    let (cx, cy, cz) = (m.x_axis, m.y_axis, m.z_axis);
    let inv = 1.0 / (ss * ss) as f32;
    let mut out = vec![0.0f32; w * h * 3];
    let step_x = 2.0 * tx / w as f32;
    let step_y = 2.0 * ty / h as f32;
    // One sub-row of samples at a time, in structure-of-arrays form, so that the direction,
    // warp and atan2 maths vectorise; the bilinear fetches follow as a gather.
    let n = w * ss;
    let xs: Vec<f32> = (0..n).map(|k| -tx + (k as f32 + 0.5) / ss as f32 * step_x).collect();
    let (mut dx, mut dy, mut dz) = (vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n]);
    let (mut u, mut v) = (vec![0.0f32; n], vec![0.0f32; n]);
    let t = world.translation;
    let t2 = t.length_squared();
    let g = world.gains;
    for j in 0..h {
        let row = &mut out[j * w * 3..(j + 1) * w * 3];
        for b in 0..ss {
            let y = ty - (j as f32 + (b as f32 + 0.5) / ss as f32) * step_y;
            let base = cy * y + cz;
            for k in 0..n {
                dx[k] = base.x + cx.x * xs[k];
                dy[k] = base.y + cx.y * xs[k];
                dz[k] = base.z + cx.z * xs[k];
            }
            if t != Vec3::ZERO {
                for k in 0..n {
                    let il = 1.0 / (dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k]).sqrt();
                    let (ex, ey, ez) = (dx[k] * il, dy[k] * il, dz[k] * il);
                    let bb = t.x * ex + t.y * ey + t.z * ez;
                    let s = -bb + (bb * bb - t2 + 1.0).max(0.0).sqrt();
                    dx[k] = t.x + s * ex;
                    dy[k] = t.y + s * ey;
                    dz[k] = t.z + s * ez;
                }
            }
            if world.mirror {
                dx.iter_mut().for_each(|x| *x = -*x);
            }
            for k in 0..n {
                let horiz = (dx[k] * dx[k] + dz[k] * dz[k]).sqrt();
                u[k] = 0.5 + fast_atan2(dx[k], dz[k]) * (0.5 / std::f32::consts::PI);
                v[k] = fast_atan2(horiz, dy[k]) * (1.0 / std::f32::consts::PI);
            }
            for i in 0..w {
                let mut acc = [0.0f32; 3];
                for a in 0..ss {
                    let k = i * ss + a;
                    let c = world.pano.sample_uv(u[k], v[k]);
                    acc[0] += c[0];
                    acc[1] += c[1];
                    acc[2] += c[2];
                }
                row[i * 3] += acc[0];
                row[i * 3 + 1] += acc[1];
                row[i * 3 + 2] += acc[2];
            }
        }
        for px in row.chunks_exact_mut(3) {
            px[0] *= inv * g[0];
            px[1] *= inv * g[1];
            px[2] *= inv * g[2];
        }
    }
    out
}

/// 8-bit quantiser of a response curve: code(x) = round(255·f(clip(x))) computed as the number
/// of decision thresholds `f⁻¹((v − ½)/255)`, v = 1..=255, that x reaches. Exact and ~10× faster
/// than evaluating the curve per value.
pub struct Quantiser {
    thresholds: [f32; 255],
    /// `start[i]` = the code of `i / LUT_SIZE`, the first candidate for values in that bin.
    start: Vec<u8>,
}

const LUT_SIZE: usize = 4096;

impl Quantiser {
    pub fn srgb() -> &'static Quantiser {
        static Q: std::sync::OnceLock<Quantiser> = std::sync::OnceLock::new();
        Q.get_or_init(|| Quantiser::from_inverse(|e| srgb_to_linear(e as f32) as f64))
    }

    /// Pure gamma response `f(x) = x^(1/γ)`.
    pub fn gamma(g: f32) -> Quantiser {
        Quantiser::from_inverse(|e| e.powf(g as f64))
    }

    fn from_inverse(inv: impl Fn(f64) -> f64) -> Quantiser {
        let mut thresholds = [0.0f32; 255];
        for (k, t) in thresholds.iter_mut().enumerate() {
            *t = inv((k as f64 + 0.5) / 255.0) as f32;
        }
        let start = (0..=LUT_SIZE)
            .map(|i| thresholds.partition_point(|t| *t <= i as f32 / LUT_SIZE as f32) as u8)
            .collect();
        Quantiser { thresholds, start }
    }

    /// The code of `x`: a table lookup, then a short walk over the thresholds in its bin.
    #[inline]
    pub fn code(&self, x: f32) -> u8 {
        if x.is_nan() || x <= 0.0 {
            return 0; // also NaN; every threshold is > 0
        }
        if x >= 1.0 {
            return 255;
        }
        let mut c = self.start[(x * LUT_SIZE as f32) as usize] as usize;
        while c < 255 && self.thresholds[c] <= x {
            c += 1;
        }
        c as u8
    }
}

/// Median luminance (element of rank ⌊N/2⌋) of a linear RGB image.
pub fn median_luminance(rgb: &[f32]) -> f32 {
    let mut lum: Vec<f32> = rgb.chunks_exact(3).map(|c| luminance([c[0], c[1], c[2]])).collect();
    if lum.is_empty() {
        return 0.0;
    }
    let mid = lum.len() / 2;
    let (_, m, _) = lum.select_nth_unstable_by(mid, f32::total_cmp);
    *m
}

/// Auto-exposure: `k = target / median`, falling back to the mean luminance of the view and
/// then of the whole panorama when the median is zero (a mostly black view).
pub fn auto_exposure(rgb: &[f32], target: f32, pano_mean: f64) -> (f32, f32) {
    let median = median_luminance(rgb);
    let base = if median > 1e-12 {
        median
    } else {
        let n = (rgb.len() / 3).max(1) as f64;
        let mean = rgb.chunks_exact(3).map(|c| luminance([c[0], c[1], c[2]]) as f64).sum::<f64>() / n;
        if mean > 1e-12 {
            mean as f32
        } else {
            pano_mean as f32
        }
    };
    (target / base, median)
}

fn gaussian_blur(img: &mut [f32], w: usize, h: usize, sigma: f32) {
    let r = (3.0 * sigma).ceil() as isize;
    let mut k: Vec<f32> = (-r..=r).map(|i| (-(i * i) as f32 / (2.0 * sigma * sigma)).exp()).collect();
    let s: f32 = k.iter().sum();
    k.iter_mut().for_each(|v| *v /= s);
    let mut tmp = vec![0.0f32; img.len()];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut acc = 0.0;
                for (ki, kv) in k.iter().enumerate() {
                    let xx = (x as isize + ki as isize - r).clamp(0, w as isize - 1) as usize;
                    acc += kv * img[(y * w + xx) * 3 + c];
                }
                tmp[(y * w + x) * 3 + c] = acc;
            }
        }
    }
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut acc = 0.0;
                for (ki, kv) in k.iter().enumerate() {
                    let yy = (y as isize + ki as isize - r).clamp(0, h as isize - 1) as usize;
                    acc += kv * tmp[(yy * w + x) * 3 + c];
                }
                img[(y * w + x) * 3 + c] = acc;
            }
        }
    }
}

fn jpeg_roundtrip(frame: &[u8], w: usize, h: usize, quality: u8) -> Result<Vec<u8>, Error> {
    use image::ImageEncoder;
    let mut buf = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut buf, quality)
        .write_image(frame, w as u32, h as u32, image::ExtendedColorType::Rgb8)
        .map_err(|e| Error::invalid_argument(format!("jpeg encode: {e}")))?;
    let img = image::load_from_memory_with_format(&buf, image::ImageFormat::Jpeg)
        .map_err(|e| Error::invalid_argument(format!("jpeg decode: {e}")))?;
    Ok(img.into_rgb8().into_raw())
}

/// IEEE 754 binary16 bits of an f32, round to nearest even (overflow → ±inf, NaN kept).
pub fn f32_to_f16_bits(v: f32) -> u16 {
    let x = v.to_bits();
    let sign = ((x >> 16) & 0x8000) as u16;
    let exp = ((x >> 23) & 0xff) as i32;
    let man = x & 0x007f_ffff;
    if exp == 0xff {
        return sign | 0x7c00 | if man != 0 { 0x0200 } else { 0 };
    }
    let e = exp - 127 + 15;
    if e >= 0x1f {
        return sign | 0x7c00;
    }
    if e <= 0 {
        if e < -10 {
            return sign;
        }
        let m = man | 0x0080_0000;
        let shift = (14 - e) as u32;
        let half = 1u32 << (shift - 1);
        let mut r = m >> shift;
        let rem = m & ((1u32 << shift) - 1);
        if rem > half || (rem == half && (r & 1) == 1) {
            r += 1;
        }
        return sign | r as u16;
    }
    let mut r = ((e as u32) << 10) | (man >> 13);
    let rem = man & 0x1fff;
    if rem > 0x1000 || (rem == 0x1000 && (r & 1) == 1) {
        r += 1; // may carry into the exponent, which is the correct rounding (up to inf)
    }
    sign | r as u16
}

/// f32 value of binary16 bits (for tests and readers).
pub fn f16_bits_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0f32 } else { 1.0 };
    let e = ((h >> 10) & 0x1f) as i32;
    let m = (h & 0x3ff) as f32;
    match e {
        0 => sign * m * 2f32.powi(-24),
        0x1f => {
            if m == 0.0 {
                sign * f32::INFINITY
            } else {
                f32::NAN
            }
        }
        _ => sign * (1.0 + m / 1024.0) * 2f32.powi(e - 15),
    }
}

/// CIELUV of an sRGB-encoded 8-bit frame, box-averaged (in linear light) by `FRAME_W/LUV_W`.
pub fn frame_luv(frame: &[u8]) -> Vec<[f32; 3]> {
    let dec = srgb8_to_linear_table();
    let f = FRAME_W / LUV_W;
    let mut out = Vec::with_capacity(LUV_W * LUV_H);
    let norm = 1.0 / (f * f) as f32;
    for y in 0..LUV_H {
        for x in 0..LUV_W {
            let mut acc = [0.0f32; 3];
            for sy in 0..f {
                let row = (y * f + sy) * FRAME_W;
                for sx in 0..f {
                    let i = (row + x * f + sx) * 3;
                    for c in 0..3 {
                        acc[c] += dec[frame[i + c] as usize];
                    }
                }
            }
            out.push(linear_rgb_to_luv(acc.map(|v| v * norm)));
        }
    }
    out
}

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
}

/// The ground truth of `params` without exposure (k = 1): camera-space SH and irradiance at
/// `normals` (camera space), light edits included.
pub fn ground_truth(
    prep: &PreparedPanorama,
    params: &ViewParams,
    normals: &[Vec3],
) -> Result<(ShCoefficients, Vec<[f32; 3]>), Error> {
    ground_truth_edited(prep, params, normals, &prep.active_edits(params), None)
}

/// [`ground_truth`] for the light edits `edits` (from [`PreparedPanorama::active_edits`]);
/// `edited` is the edited full-resolution panorama when the caller has it already (built here
/// when a translated view needs it).
fn ground_truth_edited(
    prep: &PreparedPanorama,
    params: &ViewParams,
    normals: &[Vec3],
    edits: &[(usize, [f32; 3])],
    edited: Option<&Panorama>,
) -> Result<(ShCoefficients, Vec<[f32; 3]>), Error> {
    let q = params.rotation();
    let g = params.color_cast;
    if !params.translated() {
        let mut sw = prep.edited_sh_world(edits);
        if params.mirror {
            sw = sh::mirror_x(&sw);
        }
        let sh_cam = sh::rotate(&sw.scale_rgb(g), q.inverse());
        let edited_irr;
        let irr_src = if edits.is_empty() {
            &prep.irr
        } else {
            edited_irr = prep.edited_irradiance_source(edits);
            &edited_irr
        };
        let irr = normals
            .iter()
            .map(|n| {
                let mut nw = q * *n;
                if params.mirror {
                    nw.x = -nw.x;
                }
                let e = irr_src.irradiance(nw);
                [e[0] * g[0], e[1] * g[1], e[2] * g[2]]
            })
            .collect();
        return Ok((sh_cam, irr));
    }
    let (edited_full, edited_warp);
    let warp_src = if edits.is_empty() {
        &prep.warp_src
    } else {
        let full = match edited {
            Some(e) => e,
            None => {
                edited_full = prep.edited_panorama(edits);
                &*edited_full
            }
        };
        edited_warp = prep.edited_warp_src(full, edits);
        &edited_warp
    };
    let world = World {
        pano: warp_src,
        mirror: params.mirror,
        gains: g,
        translation: Vec3::from_array(params.translation),
    };
    let warped = world.to_equirect(warp_src.width)?;
    let sh_world = sh::project_equirect(&warped.data, warped.width, warped.height);
    let sh_cam = sh::rotate(&sh_world, q.inverse());
    let small = warped.downsample(box_factor(&warped, IRR_SRC_W))?;
    let src = IrradianceSource::new(&small);
    let irr = normals.iter().map(|n| src.irradiance(q * *n)).collect();
    Ok((sh_cam, irr))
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
    if params.blur_sigma > 0.0 {
        gaussian_blur(&mut lin, FRAME_W, FRAME_H, params.blur_sigma);
    }
    if params.noise != [0.0; 2] {
        let mut r = Rng::new(view_seed(0x6e6f697365, &params.panorama, params.view), 2);
        let [a, b] = params.noise;
        for v in lin.iter_mut() {
            let sigma = (a * v.max(0.0) + b * b).sqrt();
            *v += sigma * r.normal();
        }
    }
    let gq;
    let quant = if params.gamma > 0.0 {
        gq = Quantiser::gamma(params.gamma);
        &gq
    } else {
        Quantiser::srgb()
    };
    let mut frame: Vec<u8> = lin.iter().map(|v| quant.code(*v)).collect();
    if params.jpeg_quality > 0 {
        frame = jpeg_roundtrip(&frame, FRAME_W, FRAME_H, params.jpeg_quality)?;
    }
    let luv = frame_luv(&frame);
    let (sh_cam, irr) = ground_truth_edited(prep, &params, normals, &edits, edited.as_deref())?;
    let sh_cam = sh_cam.scale(k);
    let irr = irr.into_iter().map(|e| e.map(|v| v * k)).collect();
    Ok(View { params, frame, sh: sh_cam, irr, luv })
}

// ---------------------------------------------------------------------------------------------
// Panorama discovery and splits

/// `.hdr` / `.exr` files directly in `dir`, sorted by file name.
pub fn list_panoramas(dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let rd = std::fs::read_dir(dir).map_err(|e| Error::io_at("cannot list", dir, e))?;
    let mut out: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension()
                    .map(|e| {
                        let e = e.to_string_lossy().to_ascii_lowercase();
                        e == "hdr" || e == "exr"
                    })
                    .unwrap_or(false)
        })
        .collect();
    out.sort_by_key(|p| file_name(p));
    if out.is_empty() {
        return Err(Error::invalid_argument(format!("no .hdr/.exr panoramas in {}", dir.display())));
    }
    Ok(out)
}

/// `indoor` flags from `dir/manifest.json` (`files[].file` + `files[].indoor`), if present.
pub fn read_indoor_flags(dir: &Path) -> Option<HashMap<String, bool>> {
    let text = std::fs::read_to_string(dir.join("manifest.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let mut out = HashMap::new();
    for f in v.get("files")?.as_array()? {
        if let (Some(file), Some(indoor)) =
            (f.get("file").and_then(|x| x.as_str()), f.get("indoor").and_then(|x| x.as_bool()))
        {
            out.insert(file.to_string(), indoor);
        }
    }
    (!out.is_empty()).then_some(out)
}

pub const SPLITS: [&str; 3] = ["train", "val", "test"];

/// Assigns each name to "train" / "val" / "test" (module docs). `fractions` = (train, val);
/// test gets the rest.
pub fn assign_splits(
    names: &[String],
    indoor: Option<&HashMap<String, bool>>,
    seed: u64,
    fractions: (f64, f64),
) -> BTreeMap<String, &'static str> {
    let mut strata: BTreeMap<u8, Vec<&String>> = BTreeMap::new();
    for n in names {
        let key = match indoor.and_then(|m| m.get(n)) {
            Some(true) => 1,
            Some(false) => 2,
            None => 0,
        };
        strata.entry(key).or_default().push(n);
    }
    let mut out = BTreeMap::new();
    for (_, mut group) in strata {
        group.sort_by(|a, b| {
            let (ha, hb) = (splitmix64(seed ^ fnv1a64(a)), splitmix64(seed ^ fnv1a64(b)));
            ha.cmp(&hb).then_with(|| a.cmp(b))
        });
        let n = group.len();
        let n_train = ((fractions.0 * n as f64).round() as usize).min(n);
        let n_val = ((fractions.1 * n as f64).round() as usize).min(n - n_train);
        for (i, name) in group.into_iter().enumerate() {
            let s = if i < n_train {
                "train"
            } else if i < n_train + n_val {
                "val"
            } else {
                "test"
            };
            out.insert(name.clone(), s);
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// .npy writing

/// A streaming writer of one NumPy `.npy` (format 1.0, C order, little-endian) array.
pub struct NpyWriter {
    out: BufWriter<File>,
    path: PathBuf,
    expected: u64,
    written: u64,
}

/// The `.npy` 1.0 header for `descr` (e.g. `<f4`, `|u1`, `<f2`) and `shape`, padded so the data
/// starts at a multiple of 64 bytes.
pub fn npy_header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let shape_s = match shape.len() {
        1 => format!("({},)", shape[0]),
        _ => format!("({})", shape.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ")),
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_s}, }}");
    let unpadded = 10 + dict.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    dict.push_str(&" ".repeat(pad));
    dict.push('\n');
    let mut h = Vec::with_capacity(10 + dict.len());
    h.extend_from_slice(b"\x93NUMPY\x01\x00");
    h.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    h.extend_from_slice(dict.as_bytes());
    h
}

impl NpyWriter {
    pub fn create(path: &Path, descr: &str, item_size: usize, shape: &[usize]) -> Result<Self, Error> {
        let f = File::create(path).map_err(|e| Error::io_at("cannot create", path, e))?;
        let mut out = BufWriter::with_capacity(1 << 20, f);
        out.write_all(&npy_header(descr, shape)).map_err(|e| Error::io_at("cannot write", path, e))?;
        let expected = shape.iter().product::<usize>() as u64 * item_size as u64;
        Ok(NpyWriter { out, path: path.to_path_buf(), expected, written: 0 })
    }

    pub fn write(&mut self, bytes: &[u8]) -> Result<(), Error> {
        self.written += bytes.len() as u64;
        self.out.write_all(bytes).map_err(|e| Error::io_at("cannot write", &self.path, e))
    }

    pub fn write_f32(&mut self, v: &[f32]) -> Result<(), Error> {
        let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.write(&bytes)
    }

    pub fn finish(mut self) -> Result<(), Error> {
        if self.written != self.expected {
            return Err(Error::invalid_argument(format!(
                "{}: wrote {} data bytes, header promises {}",
                self.path.display(),
                self.written,
                self.expected
            )));
        }
        self.out.flush().map_err(|e| Error::io_at("cannot write", &self.path, e))
    }
}

struct SplitWriters {
    frames: NpyWriter,
    sh: NpyWriter,
    irr: NpyWriter,
    luv: NpyWriter,
    meta: NpyWriter,
}

impl SplitWriters {
    fn create(out: &Path, split: &str, n: usize) -> Result<Self, Error> {
        let p = |s: &str| out.join(format!("{split}_{s}.npy"));
        Ok(SplitWriters {
            frames: NpyWriter::create(&p("frames"), "|u1", 1, &[n, FRAME_H, FRAME_W, 3])?,
            sh: NpyWriter::create(&p("sh"), "<f4", 4, &[n, 27])?,
            irr: NpyWriter::create(&p("irr"), "<f4", 4, &[n, N_NORMALS, 3])?,
            luv: NpyWriter::create(&p("luv"), "<f2", 2, &[n, LUV_H, LUV_W, 3])?,
            meta: NpyWriter::create(&p("meta"), "<f4", 4, &[n, 8])?,
        })
    }

    fn write(&mut self, v: &View) -> Result<(), Error> {
        self.frames.write(&v.frame)?;
        self.sh.write_f32(&v.sh.to_packed())?;
        let irr: Vec<f32> = v.irr.iter().flatten().copied().collect();
        self.irr.write_f32(&irr)?;
        let luv: Vec<u8> = v.luv.iter().flatten().flat_map(|x| f32_to_f16_bits(*x).to_le_bytes()).collect();
        self.luv.write(&luv)?;
        self.meta.write_f32(&v.params.meta_row())
    }

    fn finish(self) -> Result<(), Error> {
        self.frames.finish()?;
        self.sh.finish()?;
        self.irr.finish()?;
        self.luv.finish()?;
        self.meta.finish()
    }
}

// ---------------------------------------------------------------------------------------------
// The generator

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
    let mut paths = list_panoramas(&opts.panoramas)?;
    if opts.limit > 0 {
        paths.truncate(opts.limit);
    }
    let names: Vec<String> = paths.iter().map(|p| file_name(p)).collect();
    let indoor = read_indoor_flags(&opts.panoramas);
    let assignment = assign_splits(&names, indoor.as_ref(), opts.seed, opts.fractions);
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::io_at("cannot create", &opts.out, e))?;
    let normals = sh::fibonacci_sphere(N_NORMALS);

    let mut split_members: BTreeMap<&str, Vec<String>> = BTreeMap::new();
    for s in SPLITS {
        split_members.insert(s, names.iter().filter(|n| assignment[*n] == s).cloned().collect());
    }
    let total: usize =
        opts.splits.iter().map(|s| split_members[s.as_str()].len() * opts.views_per_panorama).sum();
    let bar = if opts.progress {
        indicatif::ProgressBar::new(total as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} views {per_sec} eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );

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
        // Remove stale files of a split that now has no views.
        if n == 0 {
            for f in ["frames", "sh", "irr", "luv", "meta"] {
                let _ = std::fs::remove_file(opts.out.join(format!("{split}_{f}.npy")));
            }
            continue;
        }
        let mut writers = SplitWriters::create(&opts.out, split, n)?;
        let chunk = rayon::current_num_threads().max(1) * 2;
        let mut index = 0;
        for group in members.chunks(chunk) {
            let rendered: Vec<Result<(usize, Vec<View>), Error>> = group
                .par_iter()
                .map(|name| {
                    let prep = PreparedPanorama::load(&opts.panoramas.join(name))?;
                    let views: Result<Vec<View>, Error> = (0..opts.views_per_panorama)
                        .into_par_iter()
                        .map(|j| {
                            let p = sample_view(&opts.view, opts.seed, name, j);
                            let v = render_view(&prep, p, &normals, opts.view.supersample);
                            bar.inc(1);
                            v
                        })
                        .collect();
                    Ok((prep.emitters.len(), views?))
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
        stratified_by_indoor: indoor.is_some(),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f16_conversion() {
        for (v, bits) in [
            (0.0f32, 0x0000u16),
            (-0.0, 0x8000),
            (1.0, 0x3c00),
            (-2.0, 0xc000),
            (65504.0, 0x7bff),
            (65520.0, 0x7c00),
            (1e-8, 0x0000),
            (5.960_464_5e-8, 0x0001),
            (0.333_333_34, 0x3555),
            (100.0, 0x5640),
            (f32::INFINITY, 0x7c00),
        ] {
            assert_eq!(f32_to_f16_bits(v), bits, "{v}");
        }
        assert!(f16_bits_to_f32(f32_to_f16_bits(f32::NAN)).is_nan());
        // Round trip of every finite half.
        for h in 0u16..0x7c00 {
            assert_eq!(f32_to_f16_bits(f16_bits_to_f32(h)), h);
        }
        // Rounding error below half an ulp.
        for i in 0..10000 {
            let v = i as f32 * 0.0173 - 80.0;
            let r = f16_bits_to_f32(f32_to_f16_bits(v));
            assert!((r - v).abs() <= v.abs() * (1.0 / 2048.0) + 3e-8, "{v} {r}");
        }
    }

    #[test]
    fn npy_header_layout() {
        let h = npy_header("<f4", &[3, 27]);
        assert_eq!(h.len() % 64, 0);
        assert_eq!(&h[..8], b"\x93NUMPY\x01\x00");
        let s = String::from_utf8_lossy(&h[10..]);
        assert!(s.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 27), }"));
        assert!(s.ends_with('\n'));
        assert!(String::from_utf8_lossy(&npy_header("|u1", &[5])).contains("(5,)"));
    }

    #[test]
    fn quantiser_matches_direct_rounding() {
        let q = Quantiser::srgb();
        for i in 0..20000 {
            let x = i as f32 / 15000.0 - 0.1;
            let direct = envlight::colour::linear_to_display(x);
            let c = q.code(x);
            assert!((c as i32 - direct as i32).abs() <= 1, "{x}: {c} vs {direct}");
        }
        assert_eq!(q.code(f32::NAN), 0);
        for i in 0..200_000 {
            let x = i as f32 / 150_000.0 - 0.01;
            let exact = q.thresholds.partition_point(|t| *t <= x) as u8;
            assert_eq!(q.code(x), exact, "{x}");
        }
        assert_eq!(q.code(2.0), 255);
        assert_eq!(q.code(0.0), 0);
        let g = Quantiser::gamma(2.0);
        assert_eq!(g.code(0.25), 128); // sqrt(0.25)*255 = 127.5 -> 128
    }

    #[test]
    fn camera_rotation_conventions() {
        let fwd = |q: Quat| q * Vec3::Z;
        assert!((fwd(camera_rotation(90.0, 0.0, 0.0)) - Vec3::X).length() < 1e-6);
        assert!(fwd(camera_rotation(0.0, 20.0, 0.0)).y > 0.3, "positive pitch looks up");
        let q = camera_rotation(0.0, 0.0, 10.0);
        assert!((fwd(q) - Vec3::Z).length() < 1e-6);
        // yaw is applied in the world: pitch then keeps the horizon level.
        let q = camera_rotation(90.0, 30.0, 0.0);
        assert!((q * Vec3::X).y.abs() < 1e-6);
        let f = fwd(q);
        assert!((f - Vec3::new(30f32.to_radians().cos(), 30f32.to_radians().sin(), 0.0)).length() < 1e-5);
    }

    #[test]
    fn warp_hits_unit_sphere() {
        let t = Vec3::new(0.2, 0.05, -0.1);
        for d in sh::fibonacci_sphere(64) {
            let p = warp(t, d);
            assert!((p.length() - 1.0).abs() < 1e-5);
            assert!((p - t).normalize().dot(d) > 0.99999);
        }
        assert_eq!(warp(Vec3::ZERO, Vec3::new(0.0, 2.0, 0.0)), Vec3::Y);
    }

    #[test]
    fn splits_are_disjoint_deterministic_and_stratified() {
        let names: Vec<String> = (0..40).map(|i| format!("pano_{i:02}.hdr")).collect();
        let indoor: HashMap<String, bool> =
            names.iter().enumerate().map(|(i, n)| (n.clone(), i % 4 == 0)).collect();
        let a = assign_splits(&names, Some(&indoor), 7, (0.7, 0.15));
        let b = assign_splits(&names, Some(&indoor), 7, (0.7, 0.15));
        assert_eq!(a, b);
        assert_eq!(a.len(), 40);
        let count = |s: &str, ind: bool| a.iter().filter(|(n, v)| **v == s && indoor[*n] == ind).count();
        assert_eq!(count("train", true), 7); // 10 indoor
        assert_eq!(count("val", true), 2);
        assert_eq!(count("train", false), 21); // 30 outdoor
        let c = assign_splits(&names, None, 8, (0.7, 0.15));
        assert_ne!(a, c, "seed changes the split");
    }

    #[test]
    fn sampled_views_are_in_range_and_deterministic() {
        let cfg = ViewConfig { robustness: true, ..ViewConfig::default() };
        for j in 0..200 {
            let p = sample_view(&cfg, 3, "x.hdr", j);
            assert_eq!(p, sample_view(&cfg, 3, "x.hdr", j));
            assert!((-180.0..=180.0).contains(&p.yaw_deg));
            assert!(p.pitch_deg.abs() <= 30.0 && p.roll_deg.abs() <= 5.0);
            assert!((60.0..=100.0).contains(&p.hfov_deg));
            assert!(Vec3::from_array(p.translation).length() <= 0.3 + 1e-6);
            assert!((0.1..=0.3).contains(&p.target_median));
            assert!((luminance(p.color_cast) - 1.0).abs() < 1e-5);
            assert!(p.gamma == 0.0 || (1.8..=2.6).contains(&p.gamma));
            assert!(p.jpeg_quality == 0 || (40..=95).contains(&p.jpeg_quality));
            let plain = sample_view(&ViewConfig::default(), 3, "x.hdr", j);
            assert_eq!(plain.yaw_deg, p.yaw_deg, "robustness does not move poses");
        }
        assert_ne!(sample_view(&cfg, 3, "x.hdr", 0).yaw_deg, sample_view(&cfg, 4, "x.hdr", 0).yaw_deg);
    }

    /// `sample_view(robustness on, seed 1, "aircraft_workshop_01.hdr", 0..3)` as written to a
    /// manifest by the generator before exposure error and light editing existed.
    #[allow(clippy::type_complexity)]
    const BEFORE: [(f32, f32, f32, f32, [f32; 3], bool, [f32; 3], f32, u8); 3] = [
        (
            -77.42974,
            -3.8489325,
            0.2519637,
            90.321594,
            [0.04509114, -0.008659367, -0.030809963],
            false,
            [1.0993575, 0.9914183, 0.7924419],
            0.23933212,
            72,
        ),
        (
            113.12265,
            8.590192,
            -0.08660082,
            88.280945,
            [-0.26865104, 0.039273378, -0.098144636],
            true,
            [0.9579937, 0.99768245, 1.1466485],
            0.1132465,
            0,
        ),
        (
            69.350204,
            8.580809,
            -1.1330703,
            61.232582,
            [0.13941295, -0.0115802875, -0.039141238],
            false,
            [1.0531396, 0.98368233, 1.0051662],
            0.15914533,
            0,
        ),
    ];

    #[test]
    fn new_draws_leave_existing_parameters_unchanged() {
        let off = ViewConfig { robustness: true, ..ViewConfig::default() };
        let on = ViewConfig { exposure_ev: 1.0, light_edit_prob: 0.7, light_edit_scale: 3.0, ..off.clone() };
        let name = "aircraft_workshop_01.hdr";
        for (j, b) in BEFORE.iter().enumerate() {
            let p = sample_view(&off, 1, name, j);
            let got = (
                p.yaw_deg,
                p.pitch_deg,
                p.roll_deg,
                p.hfov_deg,
                p.translation,
                p.mirror,
                p.color_cast,
                p.target_median,
                p.jpeg_quality,
            );
            assert_eq!(got, *b, "view {j} changed");
            assert_eq!(p.exposure_ev, 0.0);
            assert!(p.light_gains.is_empty());
        }
        for j in 0..300 {
            let (a, mut b) = (sample_view(&off, 5, name, j), sample_view(&on, 5, name, j));
            assert_eq!(b, sample_view(&on, 5, name, j), "same seed, same parameters");
            assert!(b.exposure_ev.abs() <= 1.0);
            assert!(b.light_gains.is_empty() || b.light_gains.len() == MAX_EMITTERS);
            for g in &b.light_gains {
                let lum = luminance(*g);
                assert!((1.0 / 3.0 - 1e-5..=3.0 + 1e-5).contains(&lum), "{g:?}");
                for c in g {
                    // t_c / lum(t) with t_c in [0.85, 1.15].
                    assert!(*c >= lum * 0.85 / 1.15 - 1e-5 && *c <= lum * 1.15 / 0.85 + 1e-5, "{g:?}");
                }
            }
            b.exposure_ev = 0.0;
            b.light_gains.clear();
            assert_eq!(a, b, "turning the features on changes only their own fields");
        }
        let edited = (0..300).filter(|j| !sample_view(&on, 5, name, *j).light_gains.is_empty()).count();
        assert!(edited > 250, "{edited}"); // 1 − 0.3⁸ of the views have an edited slot
    }

    #[test]
    fn old_manifests_parse() {
        let mut v = serde_json::to_value(ViewParams::pose(1.0, 2.0, 3.0, 70.0)).unwrap();
        let o = v.as_object_mut().unwrap();
        o.remove("exposure_ev");
        o.remove("light_gains");
        let p: ViewParams = serde_json::from_value(v).unwrap();
        assert_eq!(p, ViewParams::pose(1.0, 2.0, 3.0, 70.0));
        let mut c = serde_json::to_value(ViewConfig::default()).unwrap();
        for k in ["exposure_ev", "light_edit_prob", "light_edit_scale", "light_edit_tint"] {
            c.as_object_mut().unwrap().remove(k);
        }
        assert_eq!(serde_json::from_value::<ViewConfig>(c).unwrap(), ViewConfig::default());
    }

    #[test]
    fn validate_rejects_bad_exposure_error_and_light_edits() {
        assert!(ViewConfig::default().validate().is_ok());
        assert!(ViewConfig::plain().validate().is_ok());
        let (d, p) = (ViewConfig::default(), ViewConfig::plain());
        assert_eq!((d.exposure_ev, d.light_edit_prob), (0.0, 0.0), "off by default");
        assert_eq!((p.exposure_ev, p.light_edit_prob), (0.0, 0.0), "off in plain()");
        let ok = ViewConfig {
            exposure_ev: 1.5,
            light_edit_prob: 1.0,
            light_edit_scale: 1.0,
            ..ViewConfig::default()
        };
        assert!(ok.validate().is_ok());
        let bad = [
            ViewConfig { exposure_ev: -0.1, ..ViewConfig::default() },
            ViewConfig { exposure_ev: f32::NAN, ..ViewConfig::default() },
            ViewConfig { exposure_ev: f32::INFINITY, ..ViewConfig::default() },
            ViewConfig { light_edit_prob: -0.01, ..ViewConfig::default() },
            ViewConfig { light_edit_prob: 1.01, ..ViewConfig::default() },
            ViewConfig { light_edit_prob: f32::NAN, ..ViewConfig::default() },
            ViewConfig { light_edit_scale: 0.99, ..ViewConfig::default() },
            ViewConfig { light_edit_scale: f32::INFINITY, ..ViewConfig::default() },
            ViewConfig { light_edit_tint: -0.1, ..ViewConfig::default() },
            ViewConfig { light_edit_tint: 0.91, ..ViewConfig::default() },
            ViewConfig { light_edit_tint: f32::NAN, ..ViewConfig::default() },
        ];
        for c in bad {
            assert!(c.validate().is_err(), "{c:?}");
        }
    }

    /// A dim room with two lamps, one of them on the longitude seam (−z).
    fn two_lamps(width: usize) -> Panorama {
        let a = glam::DVec3::new(1.0, 0.3, 0.2).normalize();
        let b = glam::DVec3::new(0.0, -0.1, -1.0).normalize();
        Panorama::from_fn(width, width / 2, |d| {
            if d.dot(a) > 0.99 {
                [300.0, 250.0, 200.0]
            } else if d.dot(b) > 0.99 {
                [80.0, 90.0, 120.0]
            } else {
                [0.3, 0.3 + 0.1 * d.y as f32, 0.25]
            }
        })
        .unwrap()
    }

    #[test]
    fn edited_panoramas_come_back_clean_to_the_pool() {
        let prep = PreparedPanorama::new("l", two_lamps(512)).unwrap();
        assert_eq!(prep.warp_factor, 2);
        assert_eq!(prep.emitters.len(), 2);
        let by_hand = |edits: &[(usize, [f32; 3])]| {
            let mut p = prep.pano.clone();
            for &(k, g) in edits {
                for &i in &prep.emitters[k].pixels {
                    for (v, g) in p.data[i as usize * 3..][..3].iter_mut().zip(g) {
                        *v *= g;
                    }
                }
            }
            p
        };
        let e1 = [(0, [2.0, 1.5, 0.5])];
        let e2 = [(1, [0.3, 0.4, 0.5])];
        let a = prep.edited_panorama(&e1);
        assert_eq!(*a, by_hand(&e1));
        let b = prep.edited_panorama(&e2); // a second copy while the first is in use
        assert_eq!(*b, by_hand(&e2));
        drop(a);
        drop(b);
        assert_eq!(prep.scratch.lock().unwrap().len(), 2);
        assert!(prep.scratch.lock().unwrap().iter().all(|d| *d == prep.pano.data));
        let both = [e1[0], e2[0]];
        assert_eq!(*prep.edited_panorama(&both), by_hand(&both));
        assert_eq!(prep.scratch.lock().unwrap().len(), 2);
        // The warp source refreshed block by block is the downsampled edited panorama.
        let full = prep.edited_panorama(&both);
        assert_eq!(prep.edited_warp_src(&full, &both), full.downsample(prep.warp_factor).unwrap());
        // Shares: the edited irradiance copy is that of the downsampled edited panorama.
        let direct = IrradianceSource::new(&full.downsample(8).unwrap());
        let edited = prep.edited_irradiance_source(&both);
        for (x, y) in [(&edited.wr, &direct.wr), (&edited.wg, &direct.wg), (&edited.wb, &direct.wb)] {
            for (u, v) in x.iter().zip(y) {
                assert!((u - v).abs() <= 1e-6 * v.abs().max(1e-3), "{u} {v}");
            }
        }
    }
}
