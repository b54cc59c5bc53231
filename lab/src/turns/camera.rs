//! The camera of a turn (`envlight eval-turns --camera`): the **ideal** camera the turn tables
//! have always used (the exposure applied exactly, sRGB, 8 bits, the true pose) or a
//! **realistic** phone or headset camera, whose 3A lags the scene and whose pipeline is not the
//! ideal sRGB one. The judge of issue #23 uses a camera of its own; these are our parameters.
//!
//! # The realistic camera ([`RealisticCamera`], defaults in brackets), per frame in this order
//! 1. **Motion blur** along the turn: a horizontal box over the image motion during the
//!    exposure, `shutter` [0.25] × the turn's yaw step per frame, in pixels at the image centre
//!    (a 360° turn of 48 frames at 75°: 5.5 px of 256; [`motion_blur_rows`]).
//! 2. **Auto-exposure** with lag: the metering target is the ideal camera's,
//!    `k* = target / median luminance` ([`auto_exposure`]); the exposure follows it as a
//!    first-order filter in `ln k` with time constant `ae_tau_frames` [4]: each frame closes
//!    `1 − e^(−1/τ)` of the gap. The first frame starts converged.
//! 3. **Sensor noise** on the exposed raw values `k·L`, before white balance and clipping: shot
//!    plus read noise, `σ² = a·x + b²` with `noise` = [a, b] [0.0006, 0.002]
//!    ([`add_sensor_noise`]): 5% at mid-grey, 30% at 1% of white.
//! 4. **Auto white balance** with lag: per-channel gains `g` (luminance-normalised:
//!    `Σ Y_c g_c = 1`, so they tint without changing the exposure) drift toward a grey-world
//!    target — `ln g*_c = awb_strength` [1] `× (ln m̄ − ln m_c)`, `m_c` the frame's mean raw
//!    value over pixels below 0.95 of the clip, `ln m̄` the mean of the three `ln m_c`, each
//!    gain within `1/awb_limit .. awb_limit` [2] — with time constant `awb_tau_frames` [8]. A
//!    lamp-lit corner pulls the gains toward blue, a window or the sky toward red, as a phone's
//!    AWB does: over the validation turns the red/green and blue/green ratios drift by a median
//!    10% from the first frame's, and by up to 2.6×.
//! 5. **Tone curve**: an S-curve on top of sRGB, `S(y) = (1 − s)·y + s·(3y² − 2y³)` on the
//!    sRGB-encoded value `y` with contrast `s` = `tone_contrast` [0.35] (slope 1.18 at
//!    mid-grey, 0.65 at black and white; S(0) = 0, S(½) = ½, S(1) = 1), clipped and quantised
//!    to 8 bits ([`Quantiser`]).
//! 6. **4:2:0 chroma**: the 8-bit frame to full-range YCbCr (JFIF, BT.601), Cb and Cr averaged
//!    over 2×2 blocks, each 8 bits, and back to RGB ([`chroma_420`]).
//! 7. **Pose error**: the orientation reported to the estimators is the true one turned by a
//!    small camera-space rotation, a per-axis AR(1) process of correlation time
//!    `pose_tau_frames` [8] and rms angle `pose_error_deg` [1°] (a tracker's slow wander, not
//!    white jitter). Renders and ground truth use the true orientation.
//!
//! At **locked** exposure the camera locks its white balance too (what an app that locks its
//! camera for light estimation does): both stay at the first frame's converged values.
//!
//! # Ground truth and units
//! The SH contract's unit is "what the current frame shows as full white after sRGB decoding".
//! The S-curve keeps full white at full white (`S(1) = 1`), so that is the raw value 1 after
//! exposure and white balance: the truth is `k_i · g_i,c · L_c` per channel, the frame's own
//! exposure **and white-balance gains** — what the CNN is trained to output too (the training
//! views' colour casts are in their ground truth). The scorer's chroma (the angle between mean
//! RGB irradiances) is therefore measured against the current frame's white balance. Mid-tones
//! are not linear in this unit (the tone curve bends them), which is part of what the camera
//! tests.
//!
//! Every draw (noise, pose error) comes from its own stream of the turn's seed, so the poses of
//! a turn are the same under either camera and the same seed gives the same frames.
use glam::{Quat, Vec3};

use crate::dataset::{add_sensor_noise, auto_exposure, motion_blur_rows, Quantiser, FRAME_H, FRAME_W};
use crate::random::Rng;
use envlight::colour::{linear_to_srgb, luminance, srgb_to_linear};
use envlight::error::{Error, Status};
use envlight::frame::is_clipped;

/// The parameters of the realistic camera (module docs; `Default` gives ours).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RealisticCamera {
    /// Auto-exposure time constant, frames (0 = follows the target at once).
    pub ae_tau_frames: f32,
    /// Auto-white-balance time constant, frames.
    pub awb_tau_frames: f32,
    /// Share of the grey-world correction, in ln (0 = no white balance: gains stay 1).
    pub awb_strength: f32,
    /// Largest gain (and 1 / the smallest) before the luminance normalisation.
    pub awb_limit: f32,
    /// Contrast of the S-curve on the sRGB-encoded value (0 = plain sRGB).
    pub tone_contrast: f32,
    /// Sensor noise `[a, b]`: `σ² = a·x + b²` on raw values.
    pub noise: [f32; 2],
    /// Exposure time as a share of the frame interval (motion blur; 0 = none).
    pub shutter: f32,
    /// Subsample the chroma 4:2:0.
    pub chroma_420: bool,
    /// RMS angle of the reported orientation's error, degrees (0 = the true pose).
    pub pose_error_deg: f32,
    /// Correlation time of the pose error, frames.
    pub pose_tau_frames: f32,
}

impl Default for RealisticCamera {
    fn default() -> Self {
        RealisticCamera {
            ae_tau_frames: 4.0,
            awb_tau_frames: 8.0,
            awb_strength: 1.0,
            awb_limit: 2.0,
            tone_contrast: 0.35,
            noise: [0.0006, 0.002],
            shutter: 0.25,
            chroma_420: true,
            pose_error_deg: 1.0,
            pose_tau_frames: 8.0,
        }
    }
}

/// Which camera renders the turns.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum Camera {
    /// Exposure applied exactly, sRGB, 8 bits, the true pose.
    #[default]
    Ideal,
    Realistic(RealisticCamera),
}

impl Camera {
    /// `ideal`, `realistic`, or `realistic` with `+`-joined effects switched off, for ablations:
    /// `no-ae` (the exposure follows its target at once), `no-awb`, `no-tone`, `no-noise`,
    /// `no-blur`, `no-420`, `no-pose`; e.g. `realistic+no-awb+no-pose`.
    pub fn named(name: &str) -> Result<Camera, Error> {
        let mut tokens = name.split('+').map(str::trim);
        let mut c = match tokens.next() {
            Some("ideal") if !name.contains('+') => return Ok(Camera::Ideal),
            Some("realistic") => RealisticCamera::default(),
            _ => return Err(invalid(format!("unknown camera '{name}' (ideal, realistic[+no-EFFECT…])"))),
        };
        for t in tokens {
            match t {
                "no-ae" => c.ae_tau_frames = 0.0,
                "no-awb" => c.awb_strength = 0.0,
                "no-tone" => c.tone_contrast = 0.0,
                "no-noise" => c.noise = [0.0; 2],
                "no-blur" => c.shutter = 0.0,
                "no-420" => c.chroma_420 = false,
                "no-pose" => c.pose_error_deg = 0.0,
                _ => return Err(invalid(format!("unknown camera modifier '{t}' in '{name}'"))),
            }
        }
        Ok(Camera::Realistic(c))
    }
}

fn invalid(msg: String) -> Error {
    Error::new(Status::InvalidArgument, msg)
}

/// What one frame of a turn asks of the camera.
#[derive(Clone, Copy, Debug)]
pub struct Scene {
    /// Keep the exposure (and white balance) of the first frame.
    pub locked: bool,
    /// The auto-exposure's median target and the panorama's mean luminance (its fallback).
    pub target_median: f32,
    pub pano_mean: f64,
    /// The camera's yaw motion per frame (degrees) and its horizontal field of view.
    pub yaw_step_deg: f32,
    pub hfov_deg: f32,
}

/// One frame as the camera delivers it.
#[derive(Clone, Debug)]
pub struct Shot {
    /// 8-bit RGB, `FRAME_H × FRAME_W`, row 0 = top.
    pub pixels: Vec<u8>,
    /// Exposure `k` (raw value = radiance × k) and white-balance gains `g` (luminance 1): the
    /// frame's units are `k · g_c` per channel (module docs).
    pub exposure: f32,
    pub gains: [f32; 3],
    /// The orientation reported to the estimators.
    pub reported: Quat,
    /// The mean of `k · g_c · L_c` (noise-free) over the pixels with a channel at 255.
    pub oracle_clip: Option<[f32; 3]>,
}

/// The camera's state through one turn: 3A, the pose error and the noise stream.
pub struct CameraRun {
    camera: Camera,
    /// The realistic camera's response, quantised (built once per turn).
    quantiser: Option<Quantiser>,
    rng: Rng,
    /// The exposure and (realistic camera) the white balance's `ln g` of the previous frame.
    k: Option<f32>,
    ln_g: Option<[f32; 3]>,
    pose: PoseError,
}

/// The error of the reported orientation (module docs, step 7): a rotation vector in camera
/// space whose components are AR(1) processes of stationary standard deviation `σ = rms / √3`.
#[derive(Clone, Copy, Debug)]
pub struct PoseError {
    rotation: Vec3,
    sigma: f32,
    rho: f32,
}

impl PoseError {
    /// An error of rms angle `rms_deg` and correlation time `tau_frames`, drawn from its
    /// stationary distribution.
    pub fn new(rms_deg: f32, tau_frames: f32, rng: &mut Rng) -> PoseError {
        let sigma = rms_deg.to_radians() / 3f32.sqrt();
        let rotation = Vec3::new(rng.normal(), rng.normal(), rng.normal()) * sigma;
        PoseError { rotation, sigma, rho: (-1.0 / tau_frames.max(1e-3)).exp() }
    }

    /// The next frame's error as a rotation (camera space: reported = true · error).
    pub fn next(&mut self, rng: &mut Rng) -> Quat {
        let n = Vec3::new(rng.normal(), rng.normal(), rng.normal());
        self.rotation = self.rotation * self.rho + n * (self.sigma * (1.0 - self.rho * self.rho).sqrt());
        Quat::from_scaled_axis(self.rotation)
    }
}

/// `1 − e^(−1/τ)`: the share of the gap a first-order filter of time constant `τ` frames closes
/// per frame (1 for `τ ≤ 0`).
fn filter_step(tau_frames: f32) -> f32 {
    if tau_frames > 0.0 {
        1.0 - (-1.0 / tau_frames).exp()
    } else {
        1.0
    }
}

/// The S-curve of the tone mapping on an sRGB-encoded value in [0, 1] (module docs, step 5).
pub fn s_curve(y: f32, contrast: f32) -> f32 {
    (1.0 - contrast) * y + contrast * y * y * (3.0 - 2.0 * y)
}

/// The realistic camera's response `linear → code / 255`: the S-curve on top of sRGB.
pub fn response(x: f32, contrast: f32) -> f32 {
    s_curve(linear_to_srgb(x.clamp(0.0, 1.0)), contrast)
}

/// Its quantiser: the inverse of the S-curve (bisection: it is increasing for contrast ≤ 1),
/// then sRGB decoding.
fn response_quantiser(contrast: f32) -> Quantiser {
    Quantiser::from_inverse(|v| {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let c = f64::from(contrast);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            let s = (1.0 - c) * mid + c * mid * mid * (3.0 - 2.0 * mid);
            if s < v {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        f64::from(srgb_to_linear((0.5 * (lo + hi)) as f32))
    })
}

impl CameraRun {
    /// A camera at the start of a turn; `seed` seeds its noise and pose error.
    pub fn new(camera: &Camera, seed: u64) -> CameraRun {
        let mut rng = Rng::new(seed, 7);
        let (quantiser, pose) = match camera {
            Camera::Realistic(c) => (
                Some(response_quantiser(c.tone_contrast)),
                PoseError::new(c.pose_error_deg, c.pose_tau_frames, &mut rng),
            ),
            Camera::Ideal => (None, PoseError::new(0.0, 1.0, &mut rng)),
        };
        CameraRun { camera: camera.clone(), quantiser, rng, k: None, ln_g: None, pose }
    }

    /// Shoots the linear-radiance render `lin` (`FRAME_H × FRAME_W × 3`, no exposure) seen from
    /// the true orientation `q`.
    pub fn shoot(&mut self, mut lin: Vec<f32>, q: Quat, scene: &Scene) -> Shot {
        let target = auto_exposure(&lin, scene.target_median, scene.pano_mean).0;
        let Camera::Realistic(c) = self.camera else {
            let k = match self.k {
                Some(k) if scene.locked => k,
                _ => target,
            };
            self.k = Some(k);
            let quant = Quantiser::srgb();
            let pixels: Vec<u8> = lin.iter().map(|v| quant.code(v * k)).collect();
            let oracle_clip = oracle(&pixels, &lin, k, [1.0; 3]);
            return Shot { pixels, exposure: k, gains: [1.0; 3], reported: q, oracle_clip };
        };
        // 1. Motion blur: the image moves by the yaw step × the shutter's share of the frame.
        let px_per_rad = 0.5 * FRAME_W as f32 / (0.5 * scene.hfov_deg.to_radians()).tan();
        motion_blur_rows(
            &mut lin,
            FRAME_W,
            FRAME_H,
            c.shutter * scene.yaw_step_deg.to_radians() * px_per_rad,
        );
        // 2. Auto-exposure.
        let k = match self.k {
            Some(k) if scene.locked => k,
            Some(k) => (k.ln() + filter_step(c.ae_tau_frames) * (target.ln() - k.ln())).exp(),
            None => target,
        };
        self.k = Some(k);
        // 3. Raw frame with noise; 4. white balance metered on the noise-free raw frame.
        let mut raw: Vec<f32> = lin.iter().map(|v| v * k).collect();
        let ln_g = match self.ln_g {
            Some(g) if scene.locked => g,
            Some(g) => {
                let t = grey_world_target(&raw, &c);
                let a = filter_step(c.awb_tau_frames);
                std::array::from_fn(|ch| g[ch] + a * (t[ch] - g[ch]))
            }
            None => grey_world_target(&raw, &c),
        };
        self.ln_g = Some(ln_g);
        let gains = normalised_gains(ln_g);
        add_sensor_noise(&mut raw, c.noise, &mut self.rng);
        // 5. Tone curve and 8 bits, 6. chroma.
        let quant = self.quantiser.as_ref().expect("built for the realistic camera");
        let mut pixels: Vec<u8> =
            raw.chunks_exact(3).flat_map(|p| [0, 1, 2].map(|ch| quant.code(p[ch] * gains[ch]))).collect();
        if c.chroma_420 {
            chroma_420(&mut pixels, FRAME_W, FRAME_H);
        }
        // 7. The reported pose.
        let reported = (q * self.pose.next(&mut self.rng)).normalize();
        let oracle_clip = oracle(&pixels, &lin, k, gains);
        Shot { pixels, exposure: k, gains, reported, oracle_clip }
    }
}

/// The grey-world target `ln g*` (before normalisation) of a raw frame (module docs, step 4).
fn grey_world_target(raw: &[f32], c: &RealisticCamera) -> [f32; 3] {
    let (mut sum, mut n) = ([0.0f64; 3], 0usize);
    for p in raw.chunks_exact(3) {
        if p[0].max(p[1]).max(p[2]) < 0.95 {
            n += 1;
            for ch in 0..3 {
                sum[ch] += f64::from(p[ch].max(0.0));
            }
        }
    }
    if n == 0 || sum.iter().any(|&s| s <= 0.0) {
        return [0.0; 3];
    }
    let ln_m = sum.map(|s| (s / n as f64).ln() as f32);
    let mean = ln_m.iter().sum::<f32>() / 3.0;
    let lim = c.awb_limit.max(1.0).ln();
    ln_m.map(|l| (c.awb_strength * (mean - l)).clamp(-lim, lim))
}

/// `exp(ln g)` scaled to luminance 1.
fn normalised_gains(ln_g: [f32; 3]) -> [f32; 3] {
    let g = ln_g.map(f32::exp);
    let y = luminance(g);
    g.map(|v| v / y)
}

/// Mean of `k · g_c · lin_c` over the pixels of the frame with a channel at 255.
fn oracle(pixels: &[u8], lin: &[f32], k: f32, gains: [f32; 3]) -> Option<[f32; 3]> {
    let (mut sum, mut clipped) = ([0.0f64; 3], 0usize);
    for (px, l) in pixels.chunks_exact(3).zip(lin.chunks_exact(3)) {
        if is_clipped([px[0], px[1], px[2]]) {
            clipped += 1;
            for ch in 0..3 {
                sum[ch] += f64::from(l[ch] * k * gains[ch]);
            }
        }
    }
    (clipped > 0).then(|| sum.map(|s| (s / clipped as f64) as f32))
}

/// 4:2:0 chroma subsampling of an 8-bit RGB image (`w × h`, even sizes use every pixel; an odd
/// last row or column forms blocks of one): full-range YCbCr (JFIF, BT.601), Y kept per pixel,
/// Cb and Cr averaged over 2×2 blocks, all three rounded to 8 bits, then back to RGB.
pub fn chroma_420(pixels: &mut [u8], w: usize, h: usize) {
    // JFIF: Y = 0.299 R + 0.587 G + 0.114 B, Cb = 128 + (B − Y) / 1.772, Cr = 128 + (R − Y) / 1.402.
    const KR: f32 = 0.299;
    const KB: f32 = 0.114;
    let code = |v: f32| v.round().clamp(0.0, 255.0);
    let at = |x: usize, y: usize| (y * w + x) * 3;
    for by in (0..h).step_by(2) {
        for bx in (0..w).step_by(2) {
            let (bw, bh) = ((w - bx).min(2), (h - by).min(2));
            let (mut cb, mut cr) = (0.0f32, 0.0f32);
            let mut luma = [0.0f32; 4];
            for (j, y) in luma.iter_mut().enumerate().take(bw * bh) {
                let o = at(bx + j % bw, by + j / bw);
                let [r, g, b] = [0, 1, 2].map(|c| f32::from(pixels[o + c]));
                let yv = KR * r + (1.0 - KR - KB) * g + KB * b;
                *y = code(yv);
                cb += (b - yv) / (2.0 * (1.0 - KB));
                cr += (r - yv) / (2.0 * (1.0 - KR));
            }
            let n = (bw * bh) as f32;
            let (cb, cr) = (code(128.0 + cb / n) - 128.0, code(128.0 + cr / n) - 128.0);
            for (j, &yv) in luma.iter().enumerate().take(bw * bh) {
                let r = yv + 2.0 * (1.0 - KR) * cr;
                let b = yv + 2.0 * (1.0 - KB) * cb;
                let g = (yv - KR * r - KB * b) / (1.0 - KR - KB);
                let o = at(bx + j % bw, by + j / bw);
                pixels[o..o + 3].copy_from_slice(&[r, g, b].map(|v| code(v) as u8));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(locked: bool) -> Scene {
        Scene { locked, target_median: 0.18, pano_mean: 0.1, yaw_step_deg: 7.5, hfov_deg: 75.0 }
    }

    fn flat(rgb: [f32; 3]) -> Vec<f32> {
        (0..FRAME_W * FRAME_H).flat_map(|_| rgb).collect()
    }

    #[test]
    fn the_ideal_camera_is_the_exposure_and_srgb() {
        let mut run = CameraRun::new(&Camera::Ideal, 1);
        let q = Quat::from_rotation_y(0.3);
        let shot = run.shoot(flat([0.5, 1.0, 2.0]), q, &scene(false));
        // A flat frame: its median is its luminance.
        let k = 0.18 / luminance([0.5, 1.0, 2.0]);
        assert!((shot.exposure - k).abs() < 1e-6 && shot.gains == [1.0; 3] && shot.reported == q);
        let want = Quantiser::srgb().code(0.5 * k);
        assert_eq!(shot.pixels[0], want);
        // Locked: the first frame's exposure stays.
        let mut run = CameraRun::new(&Camera::Ideal, 1);
        run.shoot(flat([0.1; 3]), q, &scene(true));
        assert!((run.shoot(flat([0.4; 3]), q, &scene(true)).exposure - 1.8).abs() < 1e-5);
    }

    #[test]
    fn auto_exposure_and_white_balance_lag_the_scene() {
        let cam = RealisticCamera { noise: [0.0; 2], ..RealisticCamera::default() };
        let mut run = CameraRun::new(&Camera::Realistic(cam), 3);
        let grey = run.shoot(flat([0.2; 3]), Quat::IDENTITY, &scene(false));
        assert!((grey.exposure - 0.9).abs() < 1e-4, "{}", grey.exposure);
        for g in grey.gains {
            assert!((g - 1.0).abs() < 1e-5, "a grey scene needs no white balance: {:?}", grey.gains);
        }
        // The scene turns twice as bright and warm: both follow, the exposure faster.
        let warm = [0.6, 0.4, 0.2];
        let mut shots = Vec::new();
        for _ in 0..40 {
            shots.push(run.shoot(flat(warm), Quat::IDENTITY, &scene(false)));
        }
        let k_target = 0.18 / luminance(warm);
        let gap0 = (grey.exposure / k_target).ln();
        let gap1 = (shots[0].exposure / k_target).ln();
        assert!((gap1 / gap0 - (-0.25f32).exp()).abs() < 1e-3, "{gap1} / {gap0}");
        assert!((shots[39].exposure / k_target - 1.0).abs() < 1e-3);
        for s in &shots {
            assert!((luminance(s.gains) - 1.0).abs() < 1e-5, "luminance-normalised: {:?}", s.gains);
        }
        // Toward the grey world's correction (red down, blue up), a tenth of the way per frame.
        let (g1, g40) = (shots[0].gains, shots[39].gains);
        assert!(g1[0] < 1.0 && g1[2] > 1.0 && g40[0] < g1[0] && g40[2] > g1[2], "{g1:?} {g40:?}");
        let want = normalised_gains(grey_world_target(&flat(warm.map(|v| v * k_target)), &cam));
        for ch in 0..3 {
            assert!((g40[ch] / want[ch] - 1.0).abs() < 0.02, "{g40:?} vs {want:?}");
        }
        // Locked: nothing moves.
        let mut run = CameraRun::new(&Camera::Realistic(cam), 3);
        let a = run.shoot(flat([0.2; 3]), Quat::IDENTITY, &scene(true));
        let b = run.shoot(flat(warm), Quat::IDENTITY, &scene(true));
        assert_eq!((a.exposure, a.gains), (b.exposure, b.gains));
    }

    #[test]
    fn full_white_stays_the_unit_and_the_curve_is_an_s() {
        let c = 0.35;
        assert_eq!((s_curve(0.0, c), s_curve(0.5, c), s_curve(1.0, c)), (0.0, 0.5, 1.0));
        assert!(s_curve(0.25, c) < 0.25 && s_curve(0.75, c) > 0.75);
        let q = response_quantiser(c);
        for i in 0..=1000 {
            let x = i as f32 / 1000.0;
            let direct = (response(x, c) * 255.0).round() as i32;
            assert!((i32::from(q.code(x)) - direct).abs() <= 1, "{x}");
        }
        assert_eq!((q.code(1.0), q.code(0.9999), q.code(0.0)), (255, 255, 0));
    }

    #[test]
    fn chroma_is_halved_luma_kept() {
        let (w, h) = (8usize, 6usize);
        // Grey and uniform-colour images survive (±1 code for the rounding of Y, Cb, Cr).
        for rgb in [[128u8, 128, 128], [255, 255, 255], [200, 90, 30]] {
            let mut img: Vec<u8> = (0..w * h).flat_map(|_| rgb).collect();
            chroma_420(&mut img, w, h);
            for px in img.chunks_exact(3) {
                for c in 0..3 {
                    assert!((i32::from(px[c]) - i32::from(rgb[c])).abs() <= 1, "{rgb:?} -> {px:?}");
                }
            }
        }
        // A red/green column pair inside one block: the colours mix, luma stays per pixel.
        let mut img: Vec<u8> =
            (0..w * h).flat_map(|i| if i % 2 == 0 { [200, 20, 20] } else { [20, 200, 20] }).collect();
        let luma = |p: &[u8]| 0.299 * f32::from(p[0]) + 0.587 * f32::from(p[1]) + 0.114 * f32::from(p[2]);
        let before: Vec<f32> = img.chunks_exact(3).map(luma).collect();
        chroma_420(&mut img, w, h);
        let (red, green) = (&img[0..3], &img[3..6]);
        assert!(red[0] < 200 && red[1] > 20 && green[0] > 20, "{red:?} {green:?}");
        for (p, y) in img.chunks_exact(3).zip(before) {
            assert!((luma(p) - y).abs() < 3.0, "{p:?}: luma {} vs {y}", luma(p));
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_frames_and_the_pose_wanders_by_a_degree() {
        let cam = Camera::Realistic(RealisticCamera::default());
        let lin: Vec<f32> = (0..FRAME_W * FRAME_H * 3).map(|i| ((i * 7919) % 1000) as f32 / 2000.0).collect();
        let shots = |seed| {
            let mut run = CameraRun::new(&cam, seed);
            (0..4).map(|_| run.shoot(lin.clone(), Quat::IDENTITY, &scene(false))).collect::<Vec<_>>()
        };
        let (a, b, c) = (shots(5), shots(5), shots(6));
        for (x, y) in a.iter().zip(&b) {
            assert_eq!((&x.pixels, x.reported), (&y.pixels, y.reported));
        }
        assert_ne!(a[3].pixels, c[3].pixels);
        let mut rng = Rng::new(9, 0);
        let mut pose = PoseError::new(1.0, 8.0, &mut rng);
        let angles: Vec<f32> =
            (0..20_000).map(|_| pose.next(&mut rng).angle_between(Quat::IDENTITY)).collect();
        let rms = (angles.iter().map(|a| a * a).sum::<f32>() / angles.len() as f32).sqrt().to_degrees();
        assert!((0.9..1.1).contains(&rms), "rms pose error {rms}°");
        assert!(angles.windows(2).all(|w| (w[0] - w[1]).abs() < 1.5f32.to_radians()));
    }
}
