//! Tracking: a frame that the map already holds is compared with it, not merged (issue #27).
//!
//! Under the CNN's schedule most frames of a head turn do not run the CNN, and their pixel path
//! (the saturation scan with its linear sums, the hidden-light model's blob scan at the frame's
//! resolution, the merge and the estimate) was then most of a posed frame. At 30 fps a turn moves
//! the view by a few degrees a frame, so consecutive frames show nearly the same texels, and a
//! frame whose view the map already holds adds a few more samples to texels that hold dozens.
//! What such a frame must still do is follow the camera: its exposure and white balance, so
//! that the estimate is in *its* units (the SH contract), and the change rules, so that a new
//! scene is seen from its first frame.
//!
//! So with the schedule (not with [`ProbeConfig::cnn_every_frame`](super::ProbeConfig)) a frame
//! is **tracked** when all of these hold, decided from the probe's state and the pose before any
//! pixel is read ([`WorldProbe::tracks`]):
//! * the CNN does not run for it ([`WorldProbe::cnn_reason`] is `None`: not the first frame,
//!   no gap, no evidence of change, no young epoch, no novel view for the prior);
//! * no epoch is open and the last frame was not evidence of a new scene, nor the previous
//!   frame's disagreement a hint of change (the schedule's rule 4);
//! * fewer than [`ProbeConfig::track_max`](super::ProbeConfig) frames in a row were tracked
//!   (the map keeps merging a moving view every few frames, and a still one as often);
//! * at most [`ProbeConfig::track_novel_share`](super::ProbeConfig) of the view's solid angle
//!   falls on texels that the last merged frame did not touch (the novelty rule of the schedule,
//!   against the last merged frame instead of the prior's runs).
//!
//! A tracked frame ([`WorldProbe::track`]) needs the working image and where its clipped pixels
//! are ([`crate::frame::Frame::scan_clipped`]: counts per cell, no sums, no hidden-light model):
//! it is splatted with its clipped cells at their working pixel's value (a lower bound of what
//! they hold), its white balance and exposure come from the overlap as for any frame (those
//! read only unclipped, well-seen texels), and it is compared with the map. Then:
//! * when it agrees (at least [`super::CHANGE_MIN_TEXELS`] compared texels, no evidence of a
//!   new scene, at most the schedule's [`CHANGE_HINT`] of them disagreeing), it is not merged:
//!   the estimate is the last merged frame's in map units (the map and the prior have not
//!   changed) at this frame's exposure and white balance, and `frames_fused` does not grow;
//! * otherwise it is not tracked after all: `track` returns `None`, leaves the probe as it was
//!   (apart from the clock, which the full update sets alike) and the caller fuses the frame in
//!   full ([`WorldProbe::update`]), so that evidence, epochs and restarts follow the same rules
//!   on the same data as without tracking.
//!
//! **Measured** (README, "The CNN's schedule"): on the validation turns, pooled over six draws,
//! the defaults track about half of a turn's frames and most of a still camera's, and every
//! cell of the fused error at 16 and 48 frames stays within 3% of the CNN and the full path on
//! every frame. The constants were chosen on those turns.

use glam::Mat3;

use super::estimate::ProbeEnergies;
use super::map::Overlap;
use super::radiance::{FieldInputs, MatchScales};
use super::schedule::CHANGE_HINT;
use super::{clip::HiddenMatch, Observation, ProbeEstimate, WorldProbe, CHANGE_MIN_TEXELS};
use crate::error::Error;
use crate::sh::ShCoefficients;

/// Share of a view on texels the last merged frame did not touch, above which a frame is merged
/// (the default of [`ProbeConfig::track_novel_share`](super::ProbeConfig)): at 7.5° a frame
/// and a 75° field of view a turn reaches it in about four frames, so with [`TRACK_MAX`] the map
/// still merges one frame in four of a fast turn. Chosen among 0.15–0.5 on the validation
/// turns.
pub const TRACK_NOVEL_SHARE: f32 = 0.3;
/// Most frames tracked in a row (the default of [`ProbeConfig::track_max`](super::ProbeConfig)).
pub const TRACK_MAX: u32 = 2;
/// The novelty is estimated on every `RAY_STEP`-th ray in each direction, as the schedule's.
const RAY_STEP: usize = 4;

/// An estimate in map units: what a tracked frame returns, at its exposure and white balance.
#[derive(Clone, Copy, Debug)]
pub(super) struct MapEstimate {
    pub sh_map: ShCoefficients,
    pub coverage: f32,
    pub energies: ProbeEnergies,
    pub fill: f32,
    pub scales: MatchScales,
}

impl WorldProbe {
    /// Whether the next frame, at `orientation` and `timestamp_s`, may be tracked instead of
    /// merged (module docs of [`track`](self)): the estimator asks after
    /// [`WorldProbe::cnn_reason`] said the CNN need not run, and then prepares only what
    /// [`WorldProbe::track`] reads.
    pub fn tracks(&self, orientation: glam::Quat, timestamp_s: Option<f64>) -> bool {
        let c = &self.config;
        if c.cnn_every_frame || c.track_novel_share <= 0.0 || self.tracked >= c.track_max {
            return false;
        }
        let (Some(rays), Ok(q), Some(_)) =
            (&self.rays, crate::pose::orientation(orientation), &self.last_estimate)
        else {
            return false;
        };
        if self.fused == 0
            || self.prior_count == 0
            || self.epoch.is_some()
            || self.evidence > 0
            || self.schedule.hints_change()
            || self.is_gap(timestamp_s)
        {
            return false;
        }
        self.unmerged_share(rays, Mat3::from_quat(q)) <= c.track_novel_share
    }

    /// Share of the view's solid angle on texels the last merged frame did not touch.
    fn unmerged_share(&self, rays: &super::geometry::CameraRays, camera_to_world: Mat3) -> f32 {
        let (w, h) = (rays.width as usize, rays.height as usize);
        let (mut novel, mut all) = (0.0f32, 0.0f32);
        for y in (RAY_STEP / 2..h).step_by(RAY_STEP) {
            for x in (RAY_STEP / 2..w).step_by(RAY_STEP) {
                let p = y * w + x;
                let omega = rays.solid_angle[p];
                let t = self.cube.texel_of(camera_to_world * rays.ray(p));
                all += omega;
                if self.map.weight[t] == 0.0 || self.map.last_seen[t] < self.stamp {
                    novel += omega;
                }
            }
        }
        if all > 0.0 {
            novel / all
        } else {
            1.0
        }
    }

    /// Tracks one frame (module docs of [`track`](self)): `obs.saturation` may be
    /// [`crate::frame::Frame::scan_clipped`]'s counts, and `obs.clip_radiance` and `obs.hidden`
    /// are not read; `obs.prior` (the CNN ran for the frame) goes into the prior. `Ok(None)` when the frame is not to be tracked (the rules, or
    /// what its comparison with the map showed): the probe is as it was and the caller fuses the
    /// frame with [`WorldProbe::update`]. Errors as `update`, the probe then unchanged.
    pub fn track(&mut self, obs: &Observation<'_>) -> Result<Option<ProbeEstimate>, Error> {
        let q = super::validate(obs)?;
        let (w, h) = (obs.image.width, obs.image.height);
        let same_rays = self.rays.as_ref().is_some_and(|r| r.matches(w, h, self.config.hfov_deg));
        let Some(cached) = self.last_estimate.filter(|_| same_rays && self.tracks(q, obs.timestamp_s)) else {
            return Ok(None);
        };
        self.note_time(obs.timestamp_s);
        self.splat(obs, q, [0.0; 3], true);
        let (previous_white_balance, previous_host_scale) = (self.white_balance, self.host_scale);
        let (white_balance_texels, white_balance_spread) = self.balance_splat(None);
        let (e, exposure_source, (ln_exposure, exposure_texels)) = self.exposure(obs);
        let (compared, disagreeing, spread) = self.map.disagreement(&self.cube, e, u32::MAX);
        let overlap = Overlap {
            exposure_texels,
            ln_exposure,
            white_balance_texels,
            white_balance_spread,
            compared,
            disagreeing,
            spread,
        };
        if compared < CHANGE_MIN_TEXELS
            || self.is_evidence(compared, disagreeing, spread)
            || overlap.disagreement() > CHANGE_HINT
        {
            (self.white_balance, self.host_scale) = (previous_white_balance, previous_host_scale);
            return Ok(None);
        }
        self.last_exposure = e;
        self.tracked += 1;
        let ran = obs.prior.is_some();
        // The CNN's estimate of the frame still goes into the prior, which the estimate then
        // reads anew; the texels the frame touched count as seen by this run.
        let cached = match &obs.prior {
            Some(prior) => {
                self.merge_prior(prior, q, e);
                let (sh_map, coverage, energies, (fill, scales)) = self.estimate_map_units();
                MapEstimate { sh_map, coverage, energies, fill, scales }
            }
            None => cached,
        };
        self.last_estimate = Some(cached);
        self.schedule.note(&self.map, ran, ran, overlap.disagreement());
        let gains = self.white_balance.map(|g| g * e);
        let sh_world = cached.sh_map.scale_rgb(gains);
        if !sh_world.is_finite() {
            return Err(Error::inference("the probe's estimate is not finite"));
        }
        self.field.note_estimate(FieldInputs {
            gains,
            fill: cached.fill,
            scales: cached.scales,
            unsure: self.config.hidden_match == HiddenMatch::Unsure,
        });
        let samples: u32 = obs.saturation.iter().map(|c| c.samples).sum();
        let clipped: u32 = obs.saturation.iter().map(|c| c.clipped).sum();
        Ok(Some(ProbeEstimate {
            sh_world,
            coverage: cached.coverage,
            frames_fused: self.fused,
            exposure: e,
            white_balance: self.white_balance,
            exposure_source,
            overlap,
            held: false,
            restarted: false,
            clip_radiance: [0.0; 3],
            clipped_share: super::share(clipped as usize, samples as usize),
            energies: cached.energies,
        }))
    }
}
