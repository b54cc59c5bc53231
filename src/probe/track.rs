//! Tracking: a frame whose view the map already holds is fused without the hidden-light model
//! (issue #27).
//!
//! Under the CNN's schedule the pixel path was most of a posed frame, and most of the pixel path
//! was the clipped light: the saturation scan's linear sums of the cells with a clipped pixel and
//! the hidden-light model's blob scan at the frame's resolution ([`super::hidden`]). At 30 fps a
//! turn moves the view by a few degrees a frame, so consecutive frames show nearly the same
//! clipped blobs, and the map already holds their restored light. What every frame must still do
//! is follow the camera: its exposure and white balance, so that the estimate is in *its* units
//! (the SH contract), and the change rules, so that a new scene is seen from its first frame;
//! and its unclipped pixels are cheap to merge and keep the map averaging.
//!
//! So with the schedule (not with [`ProbeConfig::cnn_every_frame`](super::ProbeConfig)) a frame
//! is **tracked** when all of these hold, decided from the probe's state and the pose before any
//! pixel is read ([`WorldProbe::tracks`]):
//! * the map and the prior hold something (not the first frame after a reset or a restart) and
//!   the clock did not jump (the schedule's rules 2 and 3);
//! * no epoch is open and the last frame was not evidence of a new scene, nor the previous
//!   frame's disagreement a hint of change (rule 4): the CNN may still run for the frame, for a
//!   view new to the prior (rule 5) or the minimum rate (rule 6), and its estimate then goes into
//!   the prior as for any frame;
//! * the frame before it was fused in full (at most [`ProbeConfig::track_max`](super::ProbeConfig)
//!   tracked frames in a row, 1 by default), so clipped light in view is restored from every
//!   other frame; while the camera stays within [`STILL_DEG`] of the last frame fused in full,
//!   at most [`ProbeConfig::track_max_still`](super::ProbeConfig) (7 by default), since the
//!   hidden-light model would only estimate the same pixels again;
//! * at most [`ProbeConfig::track_novel_share`](super::ProbeConfig) of the view's solid angle
//!   falls on texels that no frame merged since the last full one (never seen, seen long ago, or
//!   seen clipped by tracked frames only).
//!
//! A tracked frame ([`WorldProbe::track`]) needs the working image and where its clipped pixels
//! are ([`crate::frame::Frame::scan_clipped`]: counts per cell; no sums, no hidden-light model):
//! it is splatted with its clipped cells at their working pixel's value (a lower bound of what
//! they hold), its white balance and exposure come from the overlap as for any frame (they read
//! only unclipped, well-seen texels), and it is compared with the map. Then:
//! * when it agrees (at least [`super::CHANGE_MIN_TEXELS`] compared texels, no evidence of a new
//!   scene, at most the schedule's [`CHANGE_HINT`] of them disagreeing), it is merged **except for
//!   the texels it sees any clipped pixel in**, which keep what the full frames restored, and the
//!   estimate is made as for any frame (`frames_fused` grows);
//! * otherwise it is not tracked after all: `track` returns `None`, leaves the probe as it was
//!   (apart from the clock, which the full update sets alike) and the caller fuses the frame in
//!   full ([`WorldProbe::update`]), so that evidence, epochs and restarts follow the same rules on
//!   the same data as without tracking.
//!
//! A frame without a clipped pixel is merged exactly as in full; what tracking skips is the
//! clipped light, read again on the next frame.
//!
//! **Measured** (README, "The CNN's schedule"; docs/frame-cost.md for the constants): see
//! [`TRACK_NOVEL_SHARE`], [`TRACK_MAX`] and [`TRACK_MAX_STILL`]. The constants were chosen on
//! the validation turns.

use glam::Mat3;

use super::map::Overlap;
use super::schedule::CHANGE_HINT;
use super::{Observation, ProbeEstimate, WorldProbe, CHANGE_MIN_TEXELS};
use crate::error::Error;

/// Share of a view on texels no frame merged since the last full one, above which a frame is
/// fused in full (the default of [`ProbeConfig::track_novel_share`](super::ProbeConfig)): new
/// clipped light (or a region never seen) needs the hidden-light model. Chosen with
/// [`TRACK_MAX`] on the validation turns, against 0.2 and 0.5 (docs/frame-cost.md).
pub const TRACK_NOVEL_SHARE: f32 = 0.3;
/// Most frames tracked in a row (the default of [`ProbeConfig::track_max`](super::ProbeConfig)):
/// 1, every other frame at most. With 2 the irradiance was as close to the CNN and the full
/// path on every frame (within 1.7% pairwise), but the clipped texels, restored from a third of
/// the frames, made glossy reflections worse (n = 64 si-nrmse after the 360° auto turns up to
/// 0.06 the SH's above 1.2.2's; with 1, within 0.01 of it on the validation turns, and 0.02 above
/// it over all 118 panoramas, +2.4% turn by turn: README, "The CNN's schedule").
pub const TRACK_MAX: u32 = 1;
/// Most frames tracked in a row while the camera has not moved (the default of
/// [`ProbeConfig::track_max_still`](super::ProbeConfig)): a full frame at least every 8th frame, so
/// the restored light in view is read again several times a second at 30 fps. A change that shows
/// in unclipped pixels is disagreement on the tracked frame itself, which is then fused in full;
/// one that shows only in clipped pixels (a small lamp switched on) waits for the next full frame,
/// at most 7 frames on (a test checks it). The limit of every other frame is for turns, where each
/// clipped texel is in view for a few frames only and needs them all; a camera that keeps its view
/// gains nothing from the hidden-light model's same estimate of the same pixels.
///
/// Measured (library 1.2.4, validation, six draws of the still-camera turns): 87.5% of the frames
/// tracked against 50%, the same fused nrmse at frames 16 and 48 (0.609), and 1.50 M instructions a
/// frame against 2.26 M on 8 saved still turns; the turns, which move by more than [`STILL_DEG`] a
/// frame, are unchanged to the bit.
pub const TRACK_MAX_STILL: u32 = 7;
/// Rotation from the last frame merged in full under which the camera counts as still, in
/// degrees: a fifth of a map texel (5.6° at 16² a face), so the view's texels are the same.
pub const STILL_DEG: f32 = 1.0;

impl WorldProbe {
    /// Whether the next frame, at `orientation` and `timestamp_s`, may be tracked instead of
    /// merged (module docs of [`track`](self)): the estimator asks after
    /// [`WorldProbe::cnn_reason`] said the CNN need not run, and then prepares only what
    /// [`WorldProbe::track`] reads.
    pub fn tracks(&self, orientation: glam::Quat, timestamp_s: Option<f64>) -> bool {
        let c = &self.config;
        if c.cnn_every_frame || c.track_novel_share <= 0.0 || c.track_max == 0 {
            return false;
        }
        let (Some(rays), Ok(q)) = (&self.rays, crate::pose::orientation(orientation)) else {
            return false;
        };
        // |cos(θ/2)| of the rotation between the two orientations, against that of STILL_DEG.
        let still = q.dot(self.full_orientation).abs() >= (STILL_DEG.to_radians() / 2.0).cos();
        if self.tracked >= if still { c.track_max.max(c.track_max_still) } else { c.track_max } {
            return false;
        }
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

    /// Share of the view's solid angle on texels no frame merged since the last full one.
    fn unmerged_share(&self, rays: &super::geometry::CameraRays, camera_to_world: Mat3) -> f32 {
        let map = &self.map;
        super::schedule::view_share(&self.cube, rays, camera_to_world, |t| {
            map.weight[t] == 0.0 || map.last_seen[t] < self.full_stamp
        })
    }

    /// Tracks one frame (module docs of [`track`](self)): `obs.saturation` may be
    /// [`crate::frame::Frame::scan_clipped`]'s counts, and `obs.clip_radiance` and `obs.hidden`
    /// are not read; `obs.prior` (the CNN ran for the frame) goes into the prior. `Ok(None)`
    /// when the frame is not to be tracked (the rules, or what its comparison with the map
    /// showed): the probe is as it was and the caller fuses the frame with
    /// [`WorldProbe::update`]. Errors as `update`.
    pub fn track(&mut self, obs: &Observation<'_>) -> Result<Option<ProbeEstimate>, Error> {
        let q = super::validate(obs)?;
        let (w, h) = (obs.image.width, obs.image.height);
        let same_rays = self.rays.as_ref().is_some_and(|r| r.matches(w, h, self.config.hfov_deg));
        if !same_rays || !self.tracks(q, obs.timestamp_s) {
            return Ok(None);
        }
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
        // Merged but for the texels it sees clipped; the CNN's estimate, when the schedule ran
        // it, goes into the prior as for any frame.
        self.fused += 1;
        self.stamp += 1;
        self.map.merge(&self.cube, e, self.stamp, false);
        if let Some(prior) = &obs.prior {
            self.merge_prior(prior, q, e);
        }
        self.schedule.note(&self.map, obs.prior.is_some(), true, overlap.disagreement());
        let (sh_world, coverage, energies) = self.estimate_frame(e)?;
        let samples: u32 = obs.saturation.iter().map(|c| c.samples).sum();
        let clipped: u32 = obs.saturation.iter().map(|c| c.clipped).sum();
        Ok(Some(ProbeEstimate {
            sh_world,
            coverage,
            frames_fused: self.fused,
            exposure: e,
            white_balance: self.white_balance,
            exposure_source,
            overlap,
            held: false,
            restarted: false,
            clip_radiance: [0.0; 3],
            clipped_share: super::share(clipped as usize, samples as usize),
            energies,
        }))
    }
}
