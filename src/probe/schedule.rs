//! When the world probe needs the CNN (issue #27).
//!
//! The library's default since 1.2.2 (`cnn_every_frame = 0`). On the validation turns it runs the
//! CNN on 20–48% of a head turn's frames and on 6% of a still camera's, and its fused error at 16
//! and 48 frames is within 2.1% of the CNN on every frame, pooled over 108 turns a cell (README,
//! "The CNN's schedule"). Since 1.2.3 frames whose view the map already holds are also tracked
//! rather than merged ([`super::track`]).
//!
//! The CNN is most of a frame's cost, and the probe uses it for one thing: its prior, the running
//! mean of the CNN's estimates in world space, which fills what the map has not seen, sets the
//! irradiance match's target and, when the pose jumps, the exposure. Once the prior holds the
//! estimates of the views around the camera, another estimate of the same view adds almost
//! nothing (the CNN sees the same pixels; its error is the same). So the CNN runs for a frame
//! only when one of these says it can change the answer, all decided from the frames themselves
//! (no clock, like the probe's change rules), first rule first:
//!
//! 1. **Forced**: [`ProbeConfig::cnn_every_frame`] (for
//!    evaluation, for hosts that want it, and for a model with a `clip` output, whose per-frame
//!    reading of the clipped pixels the splat uses).
//! 2. **Start**: the map or the prior is empty (the first frame after a reset or a restart).
//! 3. **Gap**: the timestamp went backwards or jumped by more than
//!    [`ProbeConfig::gap_s`] — the rule that makes the map stale
//!    ([`WorldProbe::is_gap`](super::WorldProbe)): the user may be somewhere else.
//! 4. **Change**: the previous frame was evidence of a new scene (held back), an epoch opened
//!    in the last [`EPOCH_RUNS`] frames (a frame was merged unchecked: the pose jumped), or more
//!    than [`CHANGE_HINT`] of the
//!    previous frame's compared texels disagreed with the map (a light switched, a door opened):
//!    the CNN's view of the scene may no longer be the prior's, and a restart clears the prior,
//!    so the frames of a new scene must bring fresh estimates from its first frames on.
//! 5. **Novel view**: more than [`NOVEL_SHARE`] (the default) of the frame's solid angle falls on texels that
//!    none of the CNN estimates in the prior's window saw (the last
//!    [`ProbeConfig::prior_frames`] runs). This is what a
//!    head turn triggers, about every third frame at 7.5° a frame and a 75° field of view; a
//!    pose jump to where the map has nothing always triggers it, so the exposure fallback on the
//!    CNN's DC has a fresh estimate.
//! 6. **Minimum rate**: [`MAX_SKIPPED`] (the default) frames in a row went without it (slow drifts that no
//!    rule above sees: a dimmer, clouds).
//!
//! A frame without a CNN estimate updates the map from its pixels as any other (or is tracked,
//! [`super::track`], as a frame with one may be too); the prior is simply not updated (it averages the last [`SCHEDULED_PRIOR_RUNS`] runs, about as many frames
//! as the 32 runs of the CNN on every frame), and an exposure that would come from the CNN (no
//! overlap) is the previous frame's. A still camera in an unchanging scene runs the CNN on one frame in
//! `MAX_SKIPPED + 1`. The constants were chosen on the 18 validation panoramas' turns
//! (`envlight eval-turns`, README "The world probe"), so their figures flatter a little.

use glam::Mat3;

use super::geometry::{CameraRays, CubeMap};
use super::map::RadianceMap;
use super::ProbeConfig;

/// Share of a frame's solid angle, unseen by the prior's CNN estimates, that makes the CNN run
/// (rule 5; the default of [`ProbeConfig::cnn_novel_share`]). Chosen among 0.1–0.4 on the
/// validation turns.
pub const NOVEL_SHARE: f32 = 0.2;
/// CNN runs in the prior under the schedule (the default of
/// [`ProbeConfig::scheduled_prior_runs`]): half of [`ProbeConfig::prior_frames`]' 32, since the
/// schedule runs the CNN on about half the frames of a 360° or change turn (45–48% of the
/// validation turns' frames). With 32 runs the prior remembered the whole of a 48-frame turn, the first frames,
/// where every view is new and the CNN runs on each, weighing most: +7.4% at 48 frames of the 360°
/// auto turn over 108 turns, against −1.2% with 16 (README, "The CNN's schedule").
pub const SCHEDULED_PRIOR_RUNS: u32 = 16;
/// Most frames in a row without the CNN (rule 6; the default of
/// [`ProbeConfig::cnn_max_skipped`]): one frame in 16 at the least.
pub const MAX_SKIPPED: u32 = 15;
/// Frames of an open epoch that run the CNN (rule 4): a pose jump into another room needs the
/// new room's estimates before the restart. Only the first few: a turn that grazes the map's
/// edge (too few texels to compare, common in a heavily clipped room at a locked exposure)
/// opens an epoch that can stay open for the rest of the turn, and ran the CNN on every one of
/// its frames (on 5% of the runs over the validation turns, up to half of a turn's frames)
/// for no gain in accuracy (README, "The CNN's schedule"). After them the other rules decide;
/// a restart empties the prior, so the next frame runs it anyway (rule 2).
pub const EPOCH_RUNS: u32 = 3;
/// Share of disagreeing texels in a frame that makes the next frame run the CNN (rule 4); a
/// frame of an unchanged room has a few percent (8-bit noise, texels seen at another coverage).
pub const CHANGE_HINT: f32 = 0.1;
/// The novelty is estimated on every `RAY_STEP`-th ray in each direction (192 of a 64×48 image).
const RAY_STEP: usize = 4;

/// Why the CNN runs for a frame (module docs, rules 1–6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CnnReason {
    Forced,
    Start,
    Gap,
    Change,
    NovelView,
    MinimumRate,
}

/// The schedule's memory: which texels the prior's CNN estimates saw, and the recent frames.
#[derive(Clone, Debug)]
pub struct CnnSchedule {
    /// The CNN run (counted from 1 since the last restart) that last saw each texel; 0 = none.
    seen_by: Vec<u32>,
    runs: u32,
    /// Frames in a row without the CNN.
    skipped: u32,
    /// The last frame disagreed with the map in part (rule 4).
    changed: bool,
}

impl CnnSchedule {
    pub fn new(texels: usize) -> Self {
        CnnSchedule { seen_by: vec![0; texels], runs: 0, skipped: 0, changed: false }
    }

    /// Forgets what the CNN saw (a restart or a reset: the prior is empty again).
    pub fn clear(&mut self) {
        self.seen_by.fill(0);
        self.runs = 0;
        self.changed = false;
    }

    /// Rules 4–6 for a frame at `camera_to_world` (rules 1–3 are the probe's state: the caller
    /// checks them first); `change` is the probe's own evidence (held frame, open epoch).
    pub fn reason(
        &self,
        cube: &CubeMap,
        rays: &CameraRays,
        camera_to_world: Mat3,
        config: &ProbeConfig,
        change: bool,
    ) -> Option<CnnReason> {
        if change || self.changed {
            Some(CnnReason::Change)
        } else if self.novel_share(cube, rays, camera_to_world, config.prior_window())
            > config.cnn_novel_share
        {
            Some(CnnReason::NovelView)
        } else if self.skipped >= config.cnn_max_skipped {
            Some(CnnReason::MinimumRate)
        } else {
            None
        }
    }

    /// Share of the frame's solid angle on texels no CNN run of the last `window` saw.
    fn novel_share(&self, cube: &CubeMap, rays: &CameraRays, camera_to_world: Mat3, window: u32) -> f32 {
        view_share(cube, rays, camera_to_world, |t| {
            let by = self.seen_by[t];
            by == 0 || self.runs - by >= window
        })
    }

    /// The last frame's disagreement was a hint of change (rule 4): the next frame runs the CNN
    /// and is merged, not tracked ([`super::track`]).
    pub fn hints_change(&self) -> bool {
        self.changed
    }

    /// Books one frame: `ran` (the CNN's estimate came with it), `merged` (it entered the map and
    /// the prior: the texels it touched are now seen by this run), `disagreement` (share of its
    /// compared texels that disagreed).
    pub fn note(&mut self, map: &RadianceMap, ran: bool, merged: bool, disagreement: f32) {
        self.changed = disagreement > CHANGE_HINT;
        if !ran {
            self.skipped += 1;
            return;
        }
        self.skipped = 0;
        if merged {
            self.runs += 1;
            for t in map.touched() {
                self.seen_by[t] = self.runs;
            }
        }
    }
}

/// Share of a view's solid angle (camera `rays` at `camera_to_world`) on the texels where
/// `novel(texel)` holds, estimated on every [`RAY_STEP`]-th ray in each direction; 1 for a view
/// without rays.
pub(super) fn view_share(
    cube: &CubeMap,
    rays: &CameraRays,
    camera_to_world: Mat3,
    novel: impl Fn(usize) -> bool,
) -> f32 {
    let (w, h) = (rays.width as usize, rays.height as usize);
    let (mut part, mut all) = (0.0f32, 0.0f32);
    for y in (RAY_STEP / 2..h).step_by(RAY_STEP) {
        for x in (RAY_STEP / 2..w).step_by(RAY_STEP) {
            let p = y * w + x;
            let omega = rays.solid_angle[p];
            all += omega;
            if novel(cube.texel_of(camera_to_world * rays.ray(p))) {
                part += omega;
            }
        }
    }
    if all > 0.0 {
        part / all
    } else {
        1.0
    }
}
