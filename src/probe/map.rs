//! The world-space radiance map: per-texel state, one frame's splat, the comparison of a frame
//! with the map (exposure ratio, disagreement) and the merge rules. See the module docs of
//! [`crate::probe`] for the design; this file holds the rules and their constants.
//!
//! # Texel state (map units: radiance = linear pixel value / the frame's exposure)
//! * `weight` — the observations behind the texel, in full-coverage frames (a frame covering a
//!   third of the texel adds ⅓), capped at [`WEIGHT_MAX`];
//! * `radiance` — their weighted mean RGB, clipped pixels restored;
//! * `clipped` — their weighted mean clipped share (the saturation state: 0 = measured,
//!   1 = every pixel behind it was saturated, so its value is the restoration's guess);
//! * `last_seen` — the frame counter of the last observation (its age);
//! * `far` — their weighted mean share of samples that the hidden-light model
//!   ([`super::hidden`]) thinks may be the bright tail (merged as `clipped` is).
//!
//! # One observation `o` of texel `j` (coverage κ, clipped share c), after the frame's exposure
//! is known — the first rule that applies:
//! 1. empty texel: take `o`;
//! 2. `o` unclipped, texel saturated (`clipped > C_LOW`): an unclipped reading is a measurement
//!    and supersedes any restored guess (Debevec's rule that a clipped pixel only bounds the
//!    radiance from below) — if `o` sees the whole texel (κ ≥ [`FULL_VIEW`]): replace; a partial
//!    view may have missed the light and is ignored;
//! 3. `o` clipped, texel unclipped: a texel measured well (weight ≥ [`COMPARE_WEIGHT`]) and at
//!    least [`BOUND_SLACK`] × `o`'s reading (a lower bound) explains it: keep the texel;
//!    otherwise the texel was measured without the light (a partial view, or the light got
//!    brighter): replace;
//! 4. both unclipped, κ ≥ [`COMPARE_COVERAGE`] and `|ln lum(o) − ln lum(texel)| > DISAGREE_LN`
//!    (luminances floored at [`DARK`]): the scene changed here: the history keeps
//!    [`DISAGREE_KEEP`] of its weight;
//! 5. blend: `w' = min(w + κ, WEIGHT_MAX)`, values weighted by `w` and `κ`.
//!
//! Replacing keeps no history, so the texel follows a switched light on the next frame that sees
//! it, whatever the frame rate; a texel that agrees is never forgotten (no decay with time).

use glam::Mat3;

use super::geometry::{CameraRays, CubeMap};
use crate::colour::luminance;

/// A texel with this much weight (half of one full-coverage frame) is fully trusted; below it,
/// its radiance is blended with the prior in proportion.
pub const WEIGHT_FULL: f32 = 0.5;
/// The memory of a texel that keeps agreeing, in full-coverage frames: a new frame moves it by
/// at least 1/9, so slow drifts (clouds, dimmers) are followed while noise averages out.
pub const WEIGHT_MAX: f32 = 8.0;
/// A clipped share below this counts as unclipped (a few saturated sensor pixels in a texel of
/// ~20 working pixels × 16 samples).
pub const C_LOW: f32 = 0.02;
/// Disagreement threshold: a factor 2 in luminance, far above the texel-to-texel noise of the
/// same scene (8-bit quantisation, a texel's footprint seen at different coverage), far below a
/// light switched on or off.
pub const DISAGREE_LN: f32 = std::f32::consts::LN_2;
/// Weight kept by a texel that disagrees with a fresh observation.
pub const DISAGREE_KEEP: f32 = 0.1;
/// Linear luminance under which 8-bit readings are too coarse to compare (sRGB code ≈ 12,
/// where one code step is ~8% of the value).
pub const DARK: f32 = 0.004;
/// Linear luminance over which a reading is too close to clipping to compare exposures
/// (sRGB code ≈ 225: camera response shoulders, partly clipped neighbours).
pub const BRIGHT: f32 = 0.75;
/// Coverage of a texel by the frame above which the two are compared (a partly covered
/// texel sees another part of its footprint than the map holds).
pub const COMPARE_COVERAGE: f32 = 0.5;
/// Map weight above which a texel takes part in comparisons.
pub const COMPARE_WEIGHT: f32 = 0.5;
/// Coverage above which a view of a texel counts as complete (pixel centres binned into a
/// texel of ~5 × 5 working pixels put a fully seen texel's coverage at 0.8–1.2).
pub const FULL_VIEW: f32 = 0.8;
/// A measured texel explains a clipped reading when it is at least this share of the
/// reading's lower bound (8-bit rounding and the sRGB-domain resize blur the bound by a few %).
pub const BOUND_SLACK: f32 = 0.9;
/// The mid-tones in which a texel's colour is compared for the white balance: every channel
/// within `[CHROMA_DARK, CHROMA_BRIGHT]` (linear, frame units; sRGB codes ≈ 23 and 188). Below,
/// a code step is over 4% of the value and noise dominates; above, a camera's tone curve rolls
/// off toward white (a filmic shoulder, an S-curve) and compresses the ratio of two channels.
pub const CHROMA_DARK: f32 = 2.0 * DARK;
pub const CHROMA_BRIGHT: f32 = 0.5;

/// One texel's observation by the current frame, accumulated over its pixels (frame units).
#[derive(Clone, Copy, Debug, Default)]
struct Splat {
    /// Σ Ω_p · L_p of the restored pixel radiance.
    radiance: [f32; 3],
    /// Σ Ω_p · L_p as read (clipped pixels at their reading), once `read_apart`; until the
    /// texel's first clipped pixel the two sums are the same numbers, so only `radiance` is kept.
    read: [f32; 3],
    /// Σ Ω_p, Σ Ω_p · c_p and Σ Ω_p · far_p.
    omega: f32,
    clipped: f32,
    far: f32,
    read_apart: bool,
}

impl Splat {
    /// Adds one pixel of solid angle `omega`.
    #[inline(always)]
    fn add(&mut self, omega: f32, pixel: PixelValue) {
        match pixel {
            PixelValue::Measured(v) => {
                add_scaled(&mut self.radiance, omega, v);
                if self.read_apart {
                    add_scaled(&mut self.read, omega, v);
                }
            }
            PixelValue::Clipped { restored, read, share, far } => {
                if !self.read_apart {
                    self.read = self.radiance;
                    self.read_apart = true;
                }
                add_scaled(&mut self.radiance, omega, restored);
                add_scaled(&mut self.read, omega, read);
                self.clipped += omega * share;
                self.far += omega * far;
            }
        }
        self.omega += omega;
    }

    /// Σ Ω_p · L_p as read.
    fn read(&self) -> [f32; 3] {
        if self.read_apart {
            self.read
        } else {
            self.radiance
        }
    }
}

/// One working pixel for [`RadianceMap::splat_frame`] (frame units).
#[derive(Clone, Copy, Debug)]
pub enum PixelValue {
    /// No clipped sample: the reading is the radiance.
    Measured([f32; 3]),
    /// Some samples clipped: the restored radiance, the mean as read, the clipped share and the
    /// share that may be the bright tail (0 without the hidden-light model).
    Clipped { restored: [f32; 3], read: [f32; 3], share: f32, far: f32 },
}

/// The element of rank ⌊n/2⌋ of a non-empty slice (reordered).
fn median(v: &mut [f32]) -> f32 {
    let n = v.len();
    *v.select_nth_unstable_by(n / 2, f32::total_cmp).1
}

/// The median of a non-empty slice and the median of the absolute deviations from it (the
/// slice is overwritten).
fn median_and_spread(v: &mut [f32]) -> (f32, f32) {
    let m = median(v);
    v.iter_mut().for_each(|x| *x = (*x - m).abs());
    (m, median(v))
}

/// `sum += w · v`, per channel.
#[inline(always)]
fn add_scaled(sum: &mut [f32; 3], w: f32, v: [f32; 3]) {
    for (s, v) in sum.iter_mut().zip(v) {
        *s += w * v;
    }
}

/// The comparison of a frame with the map over their overlap.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overlap {
    /// Texels fit to estimate the exposure ratio, and the ratio's natural log (frame / map).
    pub exposure_texels: usize,
    pub ln_exposure: Option<f32>,
    /// Texels compared for disagreement at the exposure used, and how many disagree.
    pub compared: usize,
    pub disagreeing: usize,
    /// Median |ln luminance ratio| over the compared texels at the exposure used.
    pub spread: f32,
    /// Texels fit to estimate the white balance, and the spread of their chroma ratios (the
    /// larger of the red and blue medians of |ratio − median|).
    pub white_balance_texels: usize,
    pub white_balance_spread: f32,
}

impl Overlap {
    /// Share of the compared texels that disagree (0 when none were compared).
    pub fn disagreement(&self) -> f32 {
        super::share(self.disagreeing, self.compared)
    }
}

/// The radiance map and the current frame's splat (module docs).
#[derive(Clone, Debug)]
pub struct RadianceMap {
    pub weight: Vec<f32>,
    pub radiance: Vec<[f32; 3]>,
    /// The same mean with clipped pixels at their reading (a lower bound of `radiance`).
    pub read: Vec<[f32; 3]>,
    pub clipped: Vec<f32>,
    pub last_seen: Vec<u32>,
    pub far: Vec<f32>,
    splat: Vec<Splat>,
    /// Texels the current frame touched, in first-touch order.
    touched: Vec<u32>,
    /// The texel of each working pixel in the current frame.
    pixel_texel: Vec<u32>,
    /// Scratch for the median of the log exposure ratios (and of the red chroma ratios).
    ratios: Vec<f32>,
    /// Scratch for the median of the blue chroma ratios.
    ratios_blue: Vec<f32>,
}

impl RadianceMap {
    /// An empty map of `texels` texels; every buffer is allocated here, none per frame.
    pub fn new(texels: usize) -> Self {
        RadianceMap {
            weight: vec![0.0; texels],
            radiance: vec![[0.0; 3]; texels],
            read: vec![[0.0; 3]; texels],
            clipped: vec![0.0; texels],
            last_seen: vec![0; texels],
            far: vec![0.0; texels],
            splat: vec![Splat::default(); texels],
            touched: Vec::with_capacity(texels),
            pixel_texel: Vec::new(),
            ratios: Vec::with_capacity(texels),
            ratios_blue: Vec::with_capacity(texels),
        }
    }

    /// Forgets every observation.
    pub fn clear(&mut self) {
        self.weight.fill(0.0);
        self.radiance.fill([0.0; 3]);
        self.read.fill([0.0; 3]);
        self.clipped.fill(0.0);
        self.last_seen.fill(0);
        self.far.fill(0.0);
    }

    /// True when no texel holds an observation.
    pub fn is_empty(&self) -> bool {
        self.weight.iter().all(|&w| w == 0.0)
    }

    /// Caps every texel's weight at `cap` (a stale map: fresh observations take over quickly).
    pub fn cap_weights(&mut self, cap: f32) {
        self.weight.iter_mut().for_each(|w| *w = w.min(cap));
    }

    /// Splats one frame: pixel `p` (camera ray `rays.ray(p)`, solid angle `rays.solid_angle[p]`)
    /// with value `pixel(p)` lands in the texel of its world direction `camera_to_world · ray`.
    pub fn splat_frame(
        &mut self,
        cube: &CubeMap,
        rays: &CameraRays,
        camera_to_world: Mat3,
        mut pixel: impl FnMut(usize) -> PixelValue,
    ) {
        for &t in &self.touched {
            self.splat[t as usize] = Splat::default();
        }
        self.touched.clear();
        cube.texels_of_rays(camera_to_world, rays, &mut self.pixel_texel);
        for (p, (&t, &omega)) in self.pixel_texel.iter().zip(&rays.solid_angle).enumerate() {
            let s = &mut self.splat[t as usize];
            if s.omega == 0.0 {
                self.touched.push(t);
            }
            s.add(omega, pixel(p));
        }
    }

    /// The current splat's share of texel `t` that may be the bright tail.
    fn far_share(&self, t: usize) -> f32 {
        let s = &self.splat[t];
        (s.far / s.omega).clamp(0.0, 1.0)
    }

    /// The current splat of texel `t`: (restored mean, read mean, coverage κ ≤ 1, clipped share).
    fn observation(&self, cube: &CubeMap, t: usize) -> ([f32; 3], [f32; 3], f32, f32) {
        let s = &self.splat[t];
        let inv = 1.0 / s.omega;
        (
            s.radiance.map(|v| v * inv),
            s.read().map(|v| v * inv),
            (s.omega / cube.solid_angle[t]).min(1.0),
            (s.clipped * inv).clamp(0.0, 1.0),
        )
    }

    /// The current frame's observation of texel `t` (restored mean, frame units) when the two
    /// can be compared for the exposure and the white balance: the texel is measured well in the
    /// map (weight ≥ [`COMPARE_WEIGHT`], unclipped) and seen well (κ ≥ [`COMPARE_COVERAGE`]) and
    /// unclipped by the frame.
    #[inline]
    fn comparable(&self, cube: &CubeMap, t: usize) -> Option<[f32; 3]> {
        if self.weight[t] < COMPARE_WEIGHT || self.clipped[t] > C_LOW {
            return None;
        }
        let (o, _, kappa, c) = self.observation(cube, t);
        (kappa >= COMPARE_COVERAGE && c <= C_LOW).then_some(o)
    }

    /// The log exposure ratio (frame / map) from the median over texels seen well and unclipped
    /// in both, with luminance in `[DARK, BRIGHT]` in the frame and above `DARK·e` in the map;
    /// `None` with fewer than `min_texels` such texels.
    pub fn exposure_from_overlap(&mut self, cube: &CubeMap, min_texels: usize) -> (Option<f32>, usize) {
        self.ratios.clear();
        for &t in &self.touched {
            let t = t as usize;
            let Some(o) = self.comparable(cube, t) else { continue };
            let (lo, lm) = (luminance(o), luminance(self.radiance[t]));
            if (DARK..=BRIGHT).contains(&lo) && lm > 0.0 {
                self.ratios.push(lo.ln() - lm.ln());
            }
        }
        let n = self.ratios.len();
        if n < min_texels.max(1) {
            return (None, n);
        }
        (Some(median(&mut self.ratios)), n)
    }

    /// The frame's white balance relative to the map: the log ratios (frame / map) of red to
    /// green and of blue to green, `ln(o_R / o_G) − ln(m_R / m_G)` and the same for blue, each
    /// the median over the texels comparable as for the exposure with every channel in
    /// `[CHROMA_DARK, CHROMA_BRIGHT]` both in the frame and in the map at `expected` (frame
    /// units per map unit per channel: the previous frame's exposure and white balance), and
    /// how many there were; `None` with fewer than `min_texels`. Ratios to green cancel the
    /// exposure and each texel's own colour: under per-channel gains every texel measures the
    /// same two numbers. The window applies to both sides alike: on the frame alone it would
    /// pick the texels that noise lifted above its floor and bias a dark channel upward, frame
    /// after frame.
    pub fn chroma_from_overlap(
        &mut self,
        cube: &CubeMap,
        min_texels: usize,
        expected: [f32; 3],
    ) -> (Option<[f32; 2]>, usize, f32) {
        let mid = |v: f32| (CHROMA_DARK..=CHROMA_BRIGHT).contains(&v);
        self.ratios.clear();
        self.ratios_blue.clear();
        for &t in &self.touched {
            let t = t as usize;
            let Some(o) = self.comparable(cube, t) else { continue };
            let m = self.radiance[t];
            if (0..3).all(|c| mid(o[c]) && mid(m[c] * expected[c])) {
                self.ratios.push((o[0] / o[1]).ln() - (m[0] / m[1]).ln());
                self.ratios_blue.push((o[2] / o[1]).ln() - (m[2] / m[1]).ln());
            }
        }
        let n = self.ratios.len();
        if n < min_texels.max(1) {
            return (None, n, 0.0);
        }
        let (red, red_spread) = median_and_spread(&mut self.ratios);
        let (blue, blue_spread) = median_and_spread(&mut self.ratios_blue);
        (Some([red, blue]), n, red_spread.max(blue_spread))
    }

    /// Multiplies the current frame's splat by `k` per channel (brings it to another white
    /// balance); the clipped shares are unchanged.
    pub fn scale_splat(&mut self, k: [f32; 3]) {
        for &t in &self.touched {
            let s = &mut self.splat[t as usize];
            for (c, k) in k.iter().enumerate() {
                s.radiance[c] *= k;
                s.read[c] *= k;
            }
        }
    }

    /// Compares the frame with the map at exposure `e` (frame units per map unit) over texels
    /// seen well in both and measured (unclipped) in the map, luminances floored at `DARK` in
    /// frame units: `(compared, disagreeing by more than DISAGREE_LN, median |ln ratio|)`.
    ///
    /// A texel the frame sees clipped is compared through its lower bound (the reading): it
    /// disagrees when the map's value is more than `DISAGREE_LN` below the bound, and agrees
    /// otherwise (ratio 0), since a measured texel brighter than a clipped reading explains it.
    /// Without this, a frame of a new, brighter room at a locked exposure — mostly clipped —
    /// would have nothing to compare, be merged, and make the next frame agree with it.
    ///
    /// Only texels last seen before frame stamp `before` take part (`u32::MAX`: all of them),
    /// so that what came after a discontinuity can be checked against what came before it.
    pub fn disagreement(&mut self, cube: &CubeMap, e: f32, before: u32) -> (usize, usize, f32) {
        self.ratios.clear();
        let mut disagreeing = 0;
        for i in 0..self.touched.len() {
            let t = self.touched[i] as usize;
            let Some((lo, clipped, lm)) = self.compared_texel(cube, t, e, before) else { continue };
            let r = if clipped { (lo - lm).max(0.0) } else { (lo - lm).abs() };
            disagreeing += usize::from(r > DISAGREE_LN);
            self.ratios.push(r);
        }
        let n = self.ratios.len();
        if n == 0 {
            return (0, 0, 0.0);
        }
        (n, disagreeing, median(&mut self.ratios))
    }

    /// Texel `t` as [`Self::disagreement`] sees it, when it takes part: `(ln` luminance of the frame's
    /// observation — its reading when clipped —`, clipped, ln` luminance of the map at `e)`.
    #[inline]
    fn compared_texel(&self, cube: &CubeMap, t: usize, e: f32, before: u32) -> Option<(f32, bool, f32)> {
        if self.weight[t] < COMPARE_WEIGHT || self.clipped[t] > C_LOW || self.last_seen[t] >= before {
            return None;
        }
        let (o, read, kappa, c) = self.observation(cube, t);
        if kappa < COMPARE_COVERAGE {
            return None;
        }
        let lm = (luminance(self.radiance[t]) * e).max(DARK).ln();
        let clipped = c > C_LOW;
        let lo = luminance(if clipped { read } else { o }).max(DARK).ln();
        Some((lo, clipped, lm))
    }

    /// Merges the splat at exposure `e` (module docs, rules 1–5); `frame` stamps `last_seen`.
    /// Without `clipped_too`, the texels the splat saw any clipped pixel in are left as they
    /// are: a tracked frame knows where its clipped pixels are, not what is behind them
    /// ([`super::track`]).
    pub fn merge(&mut self, cube: &CubeMap, e: f32, frame: u32, clipped_too: bool) {
        let inv_e = 1.0 / e;
        for i in 0..self.touched.len() {
            let t = self.touched[i] as usize;
            if !clipped_too && self.splat[t].clipped > 0.0 {
                continue;
            }
            let (o, read, kappa, c) = self.observation(cube, t);
            let o = o.map(|v| v * inv_e);
            let o_read = read.map(|v| v * inv_e);
            let (w, m) = (self.weight[t], self.radiance[t]);
            let (lo, lm) = (luminance(o), luminance(m));
            let floor = DARK * inv_e;
            let mut keep = 1.0;
            if w > 0.0 {
                let texel_saturated = self.clipped[t] > C_LOW;
                if c <= C_LOW && texel_saturated {
                    if kappa < FULL_VIEW {
                        // A partial view may have missed the light: it proves nothing.
                        continue;
                    }
                    keep = 0.0;
                } else if c > C_LOW && !texel_saturated {
                    let bound = luminance(read) * inv_e;
                    if w >= COMPARE_WEIGHT && lm >= BOUND_SLACK * bound {
                        self.last_seen[t] = frame;
                        continue;
                    }
                    keep = 0.0;
                } else if c <= C_LOW
                    && kappa >= COMPARE_COVERAGE
                    && (lo.max(floor).ln() - lm.max(floor).ln()).abs() > DISAGREE_LN
                {
                    keep = DISAGREE_KEEP;
                }
            }
            let w_old = w * keep;
            let w_new = w_old + kappa;
            let (a, b) = (w_old / w_new, kappa / w_new);
            self.radiance[t] = std::array::from_fn(|ch| a * m[ch] + b * o[ch]);
            let m_read = self.read[t];
            self.read[t] = std::array::from_fn(|ch| a * m_read[ch] + b * o_read[ch]);
            self.clipped[t] = a * self.clipped[t] + b * c;
            self.far[t] = a * self.far[t] + b * self.far_share(t);
            self.weight[t] = w_new.min(WEIGHT_MAX);
            self.last_seen[t] = frame;
        }
    }

    /// True when the current frame touches a texel the map holds a comparable observation of
    /// (weight ≥ [`COMPARE_WEIGHT`]); false for a frame that looks where the map has not (a
    /// jump of the pose, a cut in the stream).
    pub fn overlaps_measured(&self) -> bool {
        self.touched.iter().any(|&t| self.weight[t as usize] >= COMPARE_WEIGHT)
    }

    /// Forgets the texels last seen before frame stamp `since`; returns how many frames' worth
    /// of stamps remain (the newest stamp − `since` + 1, 0 when no texel is kept).
    pub fn forget_before(&mut self, since: u32) -> u32 {
        let mut newest = None;
        for t in 0..self.weight.len() {
            if self.weight[t] == 0.0 {
                continue;
            }
            if self.last_seen[t] < since {
                self.weight[t] = 0.0;
                self.radiance[t] = [0.0; 3];
                self.read[t] = [0.0; 3];
                self.clipped[t] = 0.0;
                self.last_seen[t] = 0;
                self.far[t] = 0.0;
            } else {
                newest = newest.max(Some(self.last_seen[t]));
            }
        }
        newest.map_or(0, |n| n - since + 1)
    }

    /// The texels the current frame touched.
    pub fn touched(&self) -> impl Iterator<Item = usize> + '_ {
        self.touched.iter().map(|&t| t as usize)
    }

    /// The current frame's coverage κ of texel `t` (0 when untouched).
    pub fn coverage(&self, cube: &CubeMap, t: usize) -> f32 {
        (self.splat[t].omega / cube.solid_angle[t]).min(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    fn setup() -> (CubeMap, CameraRays, RadianceMap) {
        let cube = CubeMap::new(16);
        let rays = CameraRays::new(32, 24, 75.0);
        let map = RadianceMap::new(cube.len());
        (cube, rays, map)
    }

    fn splat_uniform(map: &mut RadianceMap, cube: &CubeMap, rays: &CameraRays, q: Quat, v: f32, clip: f32) {
        map.splat_frame(cube, rays, Mat3::from_quat(q), |_| {
            if clip > 0.0 {
                PixelValue::Clipped { restored: [v; 3], read: [v.min(1.0); 3], share: clip, far: 0.0 }
            } else {
                PixelValue::Measured([v; 3])
            }
        });
    }

    #[test]
    fn a_uniform_frame_fills_its_texels_exactly() {
        let (cube, rays, mut map) = setup();
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 0.3, 0.0);
        map.merge(&cube, 1.0, 1, true);
        let seen: Vec<usize> = map.touched().collect();
        assert!(!seen.is_empty());
        for &t in &seen {
            assert!((map.radiance[t][1] - 0.3).abs() < 1e-6);
            assert!(map.weight[t] > 0.0 && map.weight[t] <= 1.0);
            // Every touched texel is in front of the camera.
            assert!(cube.direction[t].z > 0.0);
        }
        // The covered solid angle is the frustum's.
        // The covered solid angle is the frustum's, less what the coverage clamp (κ ≤ 1) drops
        // where pixel centres crowd into one texel.
        let covered: f32 = seen.iter().map(|&t| map.weight[t] * cube.solid_angle[t]).sum();
        let frustum: f32 = rays.solid_angle.iter().sum();
        assert!(covered <= frustum * 1.0001 && covered > 0.85 * frustum, "{covered} vs {frustum}");
    }

    #[test]
    fn exposure_ratio_of_a_bracketed_pair() {
        let (cube, rays, mut map) = setup();
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 0.1, 0.0);
        map.merge(&cube, 1.0, 1, true);
        // The same scene two stops brighter, turned by 10°: most texels overlap.
        let q = Quat::from_rotation_y(10f32.to_radians());
        splat_uniform(&mut map, &cube, &rays, q, 0.1 * 4.0, 0.0);
        let (ln_e, n) = map.exposure_from_overlap(&cube, 4);
        assert!(n > 20, "{n} texels");
        assert!((ln_e.unwrap() - 4f32.ln()).abs() < 1e-5);
        assert_eq!(map.disagreement(&cube, 4.0, u32::MAX).1, 0);
        let (compared, disagreeing, spread) = map.disagreement(&cube, 1.0, u32::MAX);
        assert_eq!(disagreeing, compared, "a factor 4 disagrees");
        assert!((spread - 4f32.ln()).abs() < 1e-5);
    }

    #[test]
    fn white_balance_of_a_pair_and_the_texels_it_uses() {
        let (cube, rays, mut map) = setup();
        // Coloured texture: every texel its own colour, all in the mid-tones.
        let colour = |p: usize| {
            [0.05 + 0.002 * (p % 100) as f32, 0.08 + 0.001 * (p % 37) as f32, 0.03 + 0.003 * (p % 41) as f32]
        };
        map.splat_frame(&cube, &rays, Mat3::IDENTITY, |p| PixelValue::Measured(colour(p)));
        map.merge(&cube, 1.0, 1, true);
        // The same pixels (so the same texels) through gains 1.2, 1, 0.7 at twice the exposure.
        let gains = [1.2f32, 1.0, 0.7];
        map.splat_frame(&cube, &rays, Mat3::IDENTITY, |p| {
            PixelValue::Measured(std::array::from_fn(|c| 2.0 * gains[c] * colour(p)[c]))
        });
        let (u, n, spread) = map.chroma_from_overlap(&cube, 4, [1.0; 3]);
        let u = u.unwrap();
        assert!(n > 20 && spread < 1e-4, "{n} {spread}");
        assert!((u[0] - 1.2f32.ln()).abs() < 1e-4 && (u[1] - 0.7f32.ln()).abs() < 1e-4, "{u:?}");
        // Dividing the splat by the gains leaves the exposure alone.
        map.scale_splat([1.0 / 1.2, 1.0, 1.0 / 0.7]);
        assert!((map.chroma_from_overlap(&cube, 4, [1.0; 3]).0.unwrap()[0]).abs() < 1e-5);
        assert!((map.exposure_from_overlap(&cube, 4).0.unwrap() - 2f32.ln()).abs() < 1e-4);
        // Too dark or too bright a channel, or a clipped frame: nothing to compare.
        for v in [[0.3, 0.3, 0.005], [0.6, 0.4, 0.3]] {
            map.splat_frame(&cube, &rays, Mat3::IDENTITY, |_| PixelValue::Measured(v));
            assert_eq!(map.chroma_from_overlap(&cube, 1, [1.0; 3]), (None, 0, 0.0), "{v:?}");
        }
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 0.2, 1.0);
        assert_eq!(map.chroma_from_overlap(&cube, 1, [1.0; 3]), (None, 0, 0.0));
    }

    #[test]
    fn unclipped_readings_supersede_saturated_guesses_and_bounds_hold() {
        let (cube, rays, mut map) = setup();
        // Saturated at exposure 1 with a restored guess of 5; later seen unclipped at 1/16: 3.
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 5.0, 1.0);
        map.merge(&cube, 1.0, 1, true);
        let t = cube.texel_of(Vec3::Z);
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 3.0 / 16.0, 0.0);
        map.merge(&cube, 1.0 / 16.0, 2, true);
        assert!((map.radiance[t][0] - 3.0).abs() < 1e-5);
        assert_eq!(map.clipped[t], 0.0);
        // A clipped reading at exposure 1 (bound 1) does not move a measured 3 ...
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 7.0, 1.0);
        map.merge(&cube, 1.0, 3, true);
        assert!((map.radiance[t][0] - 3.0).abs() < 1e-5);
        assert_eq!(map.last_seen[t], 3);
        // ... but one at exposure 1/8 (bound 8 > 3·2) means the light got brighter.
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 20.0 / 8.0, 1.0);
        map.merge(&cube, 1.0 / 8.0, 4, true);
        assert!((map.radiance[t][0] - 20.0).abs() < 1e-4, "{}", map.radiance[t][0]);
    }

    #[test]
    fn a_disagreeing_texel_follows_at_once_an_agreeing_one_averages() {
        let (cube, rays, mut map) = setup();
        for k in 0..20 {
            splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 0.2, 0.0);
            map.merge(&cube, 1.0, k, true);
        }
        let t = cube.texel_of(Vec3::Z);
        assert_eq!(map.weight[t], WEIGHT_MAX);
        // 10% brighter: blended by κ / (8 + κ).
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 0.22, 0.0);
        let k = map.coverage(&cube, t);
        assert!(k > 0.5, "{k}");
        map.merge(&cube, 1.0, 21, true);
        let blended = (WEIGHT_MAX * 0.2 + k * 0.22) / (WEIGHT_MAX + k);
        assert!((map.radiance[t][0] - blended).abs() < 1e-6, "{}", map.radiance[t][0]);
        // 5× darker: the history keeps 10% of its weight.
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 0.04, 0.0);
        map.merge(&cube, 1.0, 22, true);
        let keep = DISAGREE_KEEP * WEIGHT_MAX;
        let want = (keep * blended + k * 0.04) / (keep + k);
        assert!((map.radiance[t][0] - want).abs() < 1e-3, "{} vs {want}", map.radiance[t][0]);
    }

    #[test]
    fn a_clipped_reading_disagrees_only_with_a_map_below_its_bound() {
        let (cube, rays, mut map) = setup();
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 0.1, 0.0);
        map.merge(&cube, 1.0, 1, true);
        // Clipped at full white where the map measured 0.1: a factor 10 under the bound.
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 4.0, 1.0);
        let (compared, disagreeing, spread) = map.disagreement(&cube, 1.0, u32::MAX);
        assert!(compared > 20 && disagreeing == compared, "{compared} {disagreeing}");
        assert!((spread - 10f32.ln()).abs() < 1e-4, "{spread}");
        // At exposure 16 the map's 0.1 is 1.6 in frame units, above the bound: it explains it.
        let (compared, disagreeing, spread) = map.disagreement(&cube, 16.0, u32::MAX);
        assert!(compared > 20 && disagreeing == 0 && spread == 0.0, "{compared} {disagreeing} {spread}");
    }

    #[test]
    fn comparing_with_what_came_before_and_forgetting_keep_to_their_stamps() {
        let (cube, rays, mut map) = setup();
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 0.1, 0.0);
        map.merge(&cube, 1.0, 1, true);
        let q = Quat::from_rotation_y(std::f32::consts::PI);
        splat_uniform(&mut map, &cube, &rays, q, 0.2, 0.0);
        assert_eq!(map.disagreement(&cube, 1.0, u32::MAX).0, 0, "facing away: a jump of the pose");
        assert!(!map.overlaps_measured());
        map.merge(&cube, 1.0, 2, true);
        // Frame 2's texels are compared with everything, but not with what came before it.
        splat_uniform(&mut map, &cube, &rays, q, 0.2, 0.0);
        let (all, _, _) = map.disagreement(&cube, 1.0, u32::MAX);
        assert!(all > 20, "{all}");
        assert_eq!(map.disagreement(&cube, 1.0, 2).0, 0);
        splat_uniform(&mut map, &cube, &rays, Quat::IDENTITY, 0.1, 0.0);
        assert!(map.overlaps_measured());
        let (before, disagreeing, _) = map.disagreement(&cube, 1.0, 2);
        assert!(before == all && disagreeing == 0, "{before} of {all}, {disagreeing}");
        assert_eq!(map.disagreement(&cube, 1.0, 1).0, 0, "nothing was seen before stamp 1");
        assert_eq!(map.forget_before(2), 1);
        assert_eq!(map.weight[cube.texel_of(Vec3::Z)], 0.0);
        assert!(map.weight[cube.texel_of(-Vec3::Z)] > 0.0);
        assert_eq!(map.forget_before(3), 0, "nothing seen since: all forgotten");
        assert!(map.is_empty());
    }
}
