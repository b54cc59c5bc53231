//! The world-space light probe: every frame of a head turn adds what it sees to one map of the
//! room, so the lighting estimate improves as the camera looks around instead of jumping with
//! each frame (issue #12).
//!
//! A single frame sees about a tenth of the sphere; within a few seconds of looking around the
//! camera has seen half of the room or more. The probe keeps:
//! * a **world-space radiance map** ([`map`]): a cube map of 6 × 16² texels (5.6° at the face
//!   centres, [`geometry`]) with, per texel, the fused linear radiance, its weight, its
//!   saturation state and its age;
//! * a **prior**: the CNN's estimates rotated to world space and averaged over frames, which
//!   fills the directions not seen yet (mostly ceiling or sky, and the floor);
//! * the **exposure** and **white-balance** bookkeeping that brings every frame to the map's
//!   reference units.
//!
//! # One frame ([`WorldProbe::update`])
//! 1. **Pixels.** The working image is the frame box-downscaled to the CNN's input (64×48 for
//!    the shipped model: the buffer the model path computes anyway), sRGB-decoded. Pixel `p`
//!    of the pinhole camera (square pixels, principal point at the centre, `hfov_deg` from the
//!    config; [`geometry::CameraRays`]) looks along `q·ray_p` in the world, `q` the
//!    camera-to-world orientation, and lands in that direction's texel.
//! 2. **Clipped pixels** are found at the source resolution ([`crate::frame::Frame::scan_saturation`]):
//!    the working pixels that contain any get their exact linear mean rebuilt with the clipped
//!    part at the **hidden light** of the cell: the hidden-light model's estimate for the blobs
//!    that fall in it ([`hidden`], [`Observation::hidden`]: per 8-connected clipped blob at the
//!    frame's resolution, from its clip pattern, size, rim and falloff), else the frame's
//!    **clipped radiance** ([`clip`]: given by the caller — a learned model output — or the
//!    model-free area rule). With the model, each pixel also carries the share of its samples
//!    that may be the **bright tail** (the model's probability that its blob is more than 55×
//!    the clip level), merged per texel like the clipped share ([`map`]).
//! 3. **Exposure.** `e_t` (frame units per map unit: pixel = map radiance × `e_t`) is the host's
//!    exposure when it gives one (one unknown factor between host and map units, fixed by the
//!    first frame that has both); otherwise the median luminance ratio between the frame and
//!    the map over texels seen well and unclipped in both; with fewer than
//!    [`EXPOSURE_MIN_TEXELS`] such texels, the previous frame's exposure when the frame looks
//!    where the map has seen (it is too dark or too clipped to compare: the exposure of a stream
//!    moves little from frame to frame, and chaining the CNN's guess instead drifted the
//!    exposure of dark locked turns by factors up to 3.4), else (no overlap: the pose jumped) the
//!    ratio of the CNN's DC term to the prior's. The first frame after a reset defines the map
//!    units (`e = 1`).
//!    **White balance.** A camera's auto white balance changes its per-channel gains from frame
//!    to frame as the view changes, so before the exposure each frame gets gains `w_t` (frame
//!    over map per channel on top of `e_t`, luminance 1, so that `e_t` stays a luminance
//!    ratio): the medians over the overlap of `ln(o_R/o_G) − ln(m_R/m_G)` and of the same for
//!    blue ([`map::RadianceMap::chroma_from_overlap`]). Ratios to green cancel the exposure and
//!    each texel's own colour, so every texel under a pure gain change measures the same two
//!    numbers; only mid-tone texels take part (every channel within [`map::CHROMA_DARK`],
//!    [`map::CHROMA_BRIGHT`]), where a camera's tone curve, sRGB or not, is closest to a power
//!    law and a ratio observed in one frame holds in the next (the map then stores what a frame
//!    shows, as it does for the exposure), with the same window on the map's side (a window on
//!    the frame alone would pick the texels that noise lifted over its floor). The previous
//!    frame's gains weigh as [`WHITE_BALANCE_PRIOR_TEXELS`] texels in the new ones; with fewer
//!    than [`EXPOSURE_MIN_TEXELS`] texels, or ratios spread by more than
//!    [`WHITE_BALANCE_MAX_SPREAD`] (the frame does not look like a colour change of the map: a
//!    new room), they carry on unchanged (a camera's white balance drifts slowly), and a frame
//!    held back as evidence of a new scene leaves them as they were. The splat is divided
//!    by `w_t` at once, so the exposure, the change rules and the merge compare and store the
//!    frame in the map's white balance; the prior is merged as `rotate(cnn_t, q_t) / (e_t·w_t)`
//!    and the estimate leaves as `e_t·w_t` per channel, in the current frame's white balance. A
//!    restart that keeps part of the map re-estimates `w_t` against that part; one that starts
//!    afresh takes the frame's own (`w = 1`). A host's exposure replaces `e_t` only: the gains
//!    still come from the overlap.
//! 4. **Change.** At `e_t`, a texel disagrees when its luminance differs from the map's by more
//!    than a factor 2 ([`map::DISAGREE_LN`]). When more than [`ProbeConfig::change_share`] of at
//!    least [`CHANGE_MIN_TEXELS`] compared texels disagree, the frame is evidence of a new
//!    scene and is held back (not merged, so one odd frame cannot corrupt the map); after
//!    [`ProbeConfig::change_frames`] such frames in a row the probe restarts. Isolated
//!    disagreeing texels (a lamp switched off) are replaced in place by the merge rules. A texel
//!    the frame sees clipped is compared through its lower bound ([`map::RadianceMap::disagreement`]),
//!    so a new, brighter room at a locked exposure is evidence too. Both are decided by evidence
//!    in the pixels, never by elapsed time, so they behave the same at 10 or 90 fps.
//!    A frame with fewer than [`CHANGE_MIN_TEXELS`] texels to compare — it looks where the map
//!    has nothing (the pose jumped: a relocalisation, a cut in the stream) or grazes its edge —
//!    is merged unchecked and opens an **epoch**. While it is open, each frame is also compared
//!    with the texels last seen before it alone, since its own recent frames will agree with
//!    it whatever it shows: evidence there counts as evidence, and agreement over most of a
//!    frame's compared texels closes the epoch (a few agreeing texels can be a new room that
//!    happens to look alike there). A restart forgets only what was seen before an open epoch,
//!    so a new room that was first seen unchecked keeps its frames when it is finally compared
//!    with the old one. Without an epoch a restart starts from the current frame.
//! 5. **Merge** ([`map`] module docs: saturation-aware rules) and prior update: the prior is
//!    the running mean of `rotate(cnn_t, q_t) / (e_t·w_t)` over the last
//!    [`ProbeConfig::prior_window`] CNN runs.
//! 6. **Estimate.** Texel `j` is trusted in proportion to its weight, `α_j = min(1, w_j /
//!    WEIGHT_FULL)`, and its radiance is `α_j·L_j + (1 − α_j)·max(0, prior(ω_j))`; the SH is
//!    `Σ_j radiance_j ∫_j Y_i dω`, multiplied by `e_t·w_t` so that it is in the current frame's
//!    units and white balance, as the SH contract wants. The caller rotates it into the camera (`rotate(sh, q⁻¹)`).
//!    Coverage = `Σ_j α_j Ω_j / 4π`.
//!    **Irradiance match.** How much light clipping hides varies by orders of magnitude
//!    between scenes, and nothing in a frame's clipped area predicts it well (the area rule's
//!    residual is ln sd 1.3 on the training turns), while the CNN, trained on HDR panoramas,
//!    estimates the light within about ±50%. So the area rule only says *where* the hidden
//!    light is: its excess over the reading, `α_j·(L_j − read_j)`, is scaled by the one factor
//!    that brings the estimate's irradiance closest, in least squares over all normals
//!    ([`sh::irradiance_inner`]), to [`IRRADIANCE_MATCH`] × the prior's (ramping from 1× as the
//!    coverage grows to [`MATCH_RAMP_COVERAGE`]). All 27 coefficients of the prior take part,
//!    not just its total, so hidden light is kept where the CNN sees the light come from and
//!    not elsewhere. The factor is in [0, 50]: the estimate never drops below what the frames
//!    read. A caller's clipped radiance (a learned `clip` output) is taken as given.
//!    **With the hidden-light model** ([`ProbeConfig::hidden_match`], default
//!    [`HiddenMatch::Scale`]) the model's estimate takes the area rule's place: it decides
//!    where the hidden light is and in what colour, blob by blob, and the match still sets how
//!    much. Per blob the model is far closer than the area rule, but the blobs that carry the
//!    energy (large windows and skies, the sun) are the ones it knows least well, so its
//!    totals per turn spread as widely as the rule's; taken as given (`HiddenMatch::None`), or
//!    kept with the match only adding light where the bright tail may be
//!    (`HiddenMatch::Tail`), or rescaling only its uncertain part (`HiddenMatch::Unsure`), it
//!    was worse or no better on the validation turns (README, "The world probe").
//!    **Radiance.** The texel rule above is written once (`radiance::texel_parts`); the SH
//!    estimate projects it and [`WorldProbe::radiance_field`] evaluates it with the same
//!    multipliers, for reflections ([`radiance`], [`cubemap`]).
//!
//! # The CNN's schedule
//! The default ([`ProbeConfig::cnn_every_frame`] off). The CNN only feeds
//! the prior. With the schedule and an orientation the estimator asks
//! [`WorldProbe::cnn_reason`] before running it: the CNN runs
//! on the first frame, after a gap, on evidence of change, when the view shows much that the
//! prior's estimates have not seen, and at least every 16th frame ([`schedule`] has the rules and
//! their reasons). A frame without it ([`Observation::prior`] `None`) is fused from its pixels;
//! the prior is then not updated, and it averages fewer runs
//! ([`ProbeConfig::scheduled_prior_runs`], 16) so that it remembers about as many frames as
//! with the CNN on every frame.
//!
//! # Tracking
//! Also under the schedule, a frame whose view the map already holds (at most 30% of it on
//! texels no frame merged since the last full one, nothing pointing to a change, the frame
//! before it fused in full, or one of the last 8 while the camera stays within 1° of it) is
//! **tracked** ([`track`]): from its working image and where its
//! clipped pixels are (no sums, no hidden-light model), the probe reads its white balance and
//! exposure and compares it with the map as in steps 3 and 4, and merges it except for the
//! texels it sees clipped, which keep what the full frames restored. A frame that disagrees is
//! fused in full after all. It skips the costliest part of a frame, the clipped light, on up to
//! every other frame of a turn and 7 in 8 of a still camera's.
//!
//! # Time
//! Timestamps only detect interruptions: time going backwards (a new clock, a replayed stream)
//! or a gap longer than [`ProbeConfig::gap_s`] (the app was paused; the user may have moved)
//! caps every texel's weight at [`STALE_WEIGHT`], so the next observations replace what they see
//! while the rest still fills in. A missing or non-finite timestamp is no information: the frame
//! is fused as the next one. [`WorldProbe::reset`] forgets everything.
//!
//! # Cost
//! Per frame: the saturation scan of the source frame (from the blob scan's runs when the
//! hidden-light model has read every pixel: the two would otherwise both read every row with a
//! clipped pixel), a pass over the working pixels' sRGB codes and one over their rays (rotate,
//! find the texel: both without branches, so they vectorise), the accumulation of the pixels
//! into their texels, a median over at most the touched texels, the merge of the touched
//! texels, and three passes over the 1536 texels for the estimate (the prior, vectorised; every
//! texel's reading and prior, its SH sums in 4-wide lanes; the saturated texels' hidden light,
//! with the irradiance match). On the frames of 16 saved turns (library 1.2.5) a frame fused in
//! full spends about 0.45 M instructions in the scan, 0.79 M in the update and 1.11 M in the
//! hidden-light model ([`hidden`]; 1.37 M on 64 turns with more clipped light), against 1.10 M
//! for a run of the compact CNN, which the schedule runs on about half of a turn's frames: the
//! pixel path, not the CNN, is most of a merged frame, and a tracked one skips the model and the
//! scan's sums (README, "The CNN's schedule", measured by `examples/probe_cost.rs`).
//! Every buffer is allocated when the probe is built or when the working size or field of view
//! changes; none per frame.

pub mod blobs;
pub mod clip;
pub mod cubemap;
mod estimate;
mod exposure;
pub mod forest;
pub mod geometry;
pub mod hidden;
pub mod map;
pub mod radiance;
pub mod runs;
pub mod schedule;
pub mod track;

use std::sync::{Arc, OnceLock};

use glam::{Mat3, Quat};

use crate::colour::srgb8_to_linear_table;
use crate::error::Error;
use crate::frame::CellSaturation;
use crate::sh::{self, ShCoefficients};
use clip::{clipped_radiance, ClipRestoration, ClippedReading, HiddenMatch};
use geometry::{CameraRays, CubeMap};
use hidden::HiddenCell;
use map::{Overlap, PixelValue, RadianceMap};
use radiance::{FieldInputs, RadianceField};
use schedule::{CnnReason, CnnSchedule};

pub use estimate::{ProbeEnergies, IRRADIANCE_MATCH, MATCH_RAMP_COVERAGE};
pub use exposure::{
    ExposureSource, EXPOSURE_MIN_TEXELS, WHITE_BALANCE_MAX_SPREAD, WHITE_BALANCE_PRIOR_TEXELS,
};

/// Texels per cube-face side: 6 × 16² = 1536 texels, 5.6° at the face centres — several
/// working pixels (1.2° at 64×48, 75°) per texel, and a few thousand texels in all.
pub const CUBE_SIZE: usize = 16;
/// Fewest compared texels for a frame to count as evidence of a new scene (about a tenth of a
/// 75° frame's texels).
pub const CHANGE_MIN_TEXELS: usize = 12;
/// The weight cap of a stale map (after a gap or a clock going backwards): a quarter of a fresh
/// full-coverage observation, which then carries 80% of the blend.
pub const STALE_WEIGHT: f32 = 0.25;
/// How the probe fills the texels it has not seen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PriorFill {
    /// The world-averaged CNN prior as it is.
    Plain,
    /// The prior scaled so that, over the seen texels, its energy matches the map's.
    MatchSeen,
}

/// Probe settings. `Default` gives the library defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeConfig {
    /// Horizontal field of view of the camera, degrees, in (1, 179).
    pub hfov_deg: f32,
    /// Restoration of clipped pixels when the caller gives no clipped radiance.
    pub clip: ClipRestoration,
    /// CNN runs averaged into the prior with the CNN on every frame (a running mean over at most
    /// this many: about a second of a 30 fps turn).
    pub prior_frames: u32,
    /// The same with the CNN's schedule ([`schedule::SCHEDULED_PRIOR_RUNS`], the default), which
    /// runs it on about half the frames of a turn: the prior then remembers about as many frames
    /// as with the CNN on every frame. Also the window of the schedule's novelty rule.
    pub scheduled_prior_runs: u32,
    /// Consecutive evidence frames before a restart.
    pub change_frames: u32,
    /// Share of disagreeing texels that makes a frame evidence of a new scene.
    pub change_share: f32,
    /// Median |ln luminance ratio| (after the exposure) that makes a frame evidence of a new
    /// scene.
    pub change_spread: f32,
    /// A gap between timestamps longer than this (seconds) makes the map stale.
    pub gap_s: f64,
    /// Unseen-texel fill.
    pub fill: PriorFill,
    /// The irradiance match (module docs, step 6): the light hidden in saturated texels is
    /// scaled to bring the estimate's irradiance closest to `irradiance_match ×` the prior's
    /// once half of the sphere is seen. 0 = off (the restoration as it is).
    pub irradiance_match: f32,
    /// Ask for the CNN on every frame instead of on the schedule's evidence ([`schedule`]).
    /// Default false: the schedule (README, "The CNN's schedule").
    pub cnn_every_frame: bool,
    /// The schedule's novel share and minimum rate ([`schedule::NOVEL_SHARE`],
    /// [`schedule::MAX_SKIPPED`]).
    pub cnn_novel_share: f32,
    pub cnn_max_skipped: u32,
    /// What the irradiance match may do to the hidden-light model's estimate, when a frame
    /// comes with one ([`Observation::hidden`]).
    pub hidden_match: HiddenMatch,
    /// Follow the camera's white balance: per-channel gains of each frame from its overlap
    /// with the map (module docs, step 3). Off = every frame in the map's white balance.
    pub white_balance: bool,
    /// Texels per cube-face side: [`CUBE_SIZE`] (the library's), or another power of two in
    /// 8..=64 (for measurements: README, "Reflections").
    pub cube_size: usize,
    /// Tracking under the schedule ([`track`]): a frame whose view has at most this share of its
    /// solid angle on texels no frame merged since the last full one may be tracked
    /// ([`track::TRACK_NOVEL_SHARE`]); 0 = never. In [0, 1]. No frame is tracked with
    /// [`ProbeConfig::cnn_every_frame`].
    pub track_novel_share: f32,
    /// Most frames tracked in a row ([`track::TRACK_MAX`]); 0 = never.
    pub track_max: u32,
    /// Most frames tracked in a row while the camera stays within [`track::STILL_DEG`] of the
    /// last frame merged in full ([`track::TRACK_MAX_STILL`]); `track_max` when that is higher.
    pub track_max_still: u32,
}

impl Default for ProbeConfig {
    fn default() -> Self {
        ProbeConfig {
            hfov_deg: 75.0,
            clip: ClipRestoration::default(),
            prior_frames: 32,
            scheduled_prior_runs: schedule::SCHEDULED_PRIOR_RUNS,
            change_frames: 2,
            change_share: 0.5,
            change_spread: 0.25,
            gap_s: 2.0,
            fill: PriorFill::Plain,
            irradiance_match: IRRADIANCE_MATCH,
            cnn_every_frame: false,
            cnn_novel_share: schedule::NOVEL_SHARE,
            cnn_max_skipped: schedule::MAX_SKIPPED,
            hidden_match: HiddenMatch::default(),
            white_balance: true,
            cube_size: CUBE_SIZE,
            track_novel_share: track::TRACK_NOVEL_SHARE,
            track_max: track::TRACK_MAX,
            track_max_still: track::TRACK_MAX_STILL,
        }
    }
}

impl ProbeConfig {
    /// How many CNN runs the prior averages: [`ProbeConfig::prior_frames`] with the CNN on every
    /// frame, [`ProbeConfig::scheduled_prior_runs`] with the schedule (at least 1).
    pub fn prior_window(&self) -> u32 {
        if self.cnn_every_frame { self.prior_frames } else { self.scheduled_prior_runs }.max(1)
    }
}

/// The frame at the working resolution: sRGB-encoded values / 255, planar R, G, B planes of
/// `width × height`, row 0 = top — the CNN's input layout ([`crate::frame::Frame::write_model_input`]).
#[derive(Clone, Copy, Debug)]
pub struct WorkingImage<'a> {
    pub width: u32,
    pub height: u32,
    pub srgb_planar: &'a [f32],
}

/// Everything the probe needs about one frame.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    pub image: WorkingImage<'a>,
    /// [`crate::frame::Frame::scan_saturation`] of the source frame on the working grid.
    pub saturation: &'a [CellSaturation],
    /// Camera-to-world rotation (normalised here; finite and non-zero).
    pub orientation: Quat,
    /// Seconds on any clock; `None` = unknown (module docs, "Time").
    pub timestamp_s: Option<f64>,
    /// The host's relative exposure (linear pixel value = scene radiance × exposure, any fixed
    /// unit), finite and > 0; `None` = unknown, estimated.
    pub exposure: Option<f32>,
    /// The CNN's camera-space SH27 of this frame (frame units); `None` when it did not run for
    /// this frame ([`WorldProbe::cnn_reason`]): the prior is then not updated.
    pub prior: Option<ShCoefficients>,
    /// The mean true linear radiance of the frame's clipped pixels per channel, in frame units
    /// (the model's `clip` output, exponentiated); `None` = the probe's own rule.
    pub clip_radiance: Option<[f32; 3]>,
    /// The hidden-light model's estimate on the working grid ([`hidden::HiddenLight::estimate`]
    /// with the working image's size), used for the cells it covers; `None` = the probe's own
    /// rule. A `clip_radiance` takes precedence.
    pub hidden: Option<&'a [HiddenCell]>,
}

/// The probe's estimate after one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeEstimate {
    /// World-space radiance SH27 in the current frame's units.
    pub sh_world: ShCoefficients,
    /// Fraction of the sphere seen, 0..1 (`Σ α_j Ω_j / 4π`).
    pub coverage: f32,
    /// Frames merged into the map since the last restart.
    pub frames_fused: u32,
    /// The exposure used: frame units per map unit.
    pub exposure: f32,
    /// The white balance used: per-channel gains of the frame over the map on top of the
    /// exposure (frame units per map unit are `exposure × white_balance[c]`; luminance ≈ 1).
    pub white_balance: [f32; 3],
    /// How the exposure was found.
    pub exposure_source: ExposureSource,
    /// The comparison with the map.
    pub overlap: Overlap,
    /// The frame was held back as evidence of a new scene (not merged).
    pub held: bool,
    /// The probe restarted from this frame.
    pub restarted: bool,
    /// The clipped radiance used (frame units; the reading itself when nothing was clipped; 0
    /// for a tracked frame, which restores nothing).
    pub clip_radiance: [f32; 3],
    /// Share of the frame's samples that were clipped.
    pub clipped_share: f32,
    /// The luminous energies of the estimate's parts (map units), for tools.
    pub energies: ProbeEnergies,
}

/// `part / whole`, 0 when `whole` is 0 (a share of nothing is no evidence).
fn share(part: usize, whole: usize) -> f32 {
    if whole == 0 {
        0.0
    } else {
        part as f32 / whole as f32
    }
}

/// The world-space probe (module docs). Not thread-safe by itself; the estimator keeps it
/// behind its lock.
#[derive(Debug)]
pub struct WorldProbe {
    config: ProbeConfig,
    cube: Arc<CubeMap>,
    map: RadianceMap,
    rays: Option<CameraRays>,
    /// The working image's 8-bit sRGB codes, planar (scratch of the splat).
    codes: Vec<u8>,
    /// Per texel: the prior's radiance, one plane per channel (scratch of the estimate).
    prior_radiance: [Vec<f32>; 3],
    /// World-space prior in map units and the number of frames in its mean.
    prior: ShCoefficients,
    prior_count: u32,
    /// Map exposure per host exposure unit, once known.
    host_scale: Option<f64>,
    last_time: Option<f64>,
    /// The previous frame's exposure (frame units per map unit).
    last_exposure: f32,
    /// The current (until it is estimated: the previous) frame's white balance, per channel on
    /// top of the exposure; the splat is divided by it once estimated.
    white_balance: [f32; 3],
    /// Frames merged since the last restart.
    fused: u32,
    /// Frames merged since the last reset: the texels' age stamp (`last_seen`).
    stamp: u32,
    /// The stamp of the first frame after the last discontinuity (module docs, step 4).
    epoch: Option<u32>,
    evidence: u32,
    /// A frame since the last restart came with the caller's clipped radiance: the restoration
    /// is the caller's knowledge, not the area rule's guess, and the irradiance match leaves it be.
    clip_given: bool,
    /// When the CNN is needed ([`schedule`]).
    schedule: CnnSchedule,
    /// A frame since the last restart came with the hidden-light model's estimate: the match
    /// follows [`ProbeConfig::hidden_match`].
    learned: bool,
    /// The radiance in every direction after the last update ([`radiance`]).
    field: RadianceField,
    /// Frames tracked in a row.
    tracked: u32,
    /// The stamp of the last frame merged in full (not tracked).
    full_stamp: u32,
    /// The orientation of the last frame merged in full.
    full_orientation: Quat,
}

/// The shared default cube map (its basis integrals take a few milliseconds to build).
fn default_cube() -> Arc<CubeMap> {
    static CUBE: OnceLock<Arc<CubeMap>> = OnceLock::new();
    CUBE.get_or_init(|| Arc::new(CubeMap::new(CUBE_SIZE))).clone()
}

impl WorldProbe {
    /// A probe with an empty map. `InvalidArgument` for a bad field of view or share.
    pub fn new(config: ProbeConfig) -> Result<Self, Error> {
        crate::classical::validate_hfov(config.hfov_deg)?;
        if !(config.change_share > 0.0 && config.change_share <= 1.0) {
            return Err(Error::invalid_argument("probe change_share must be in (0, 1]"));
        }
        if config.gap_s.is_nan() || config.gap_s <= 0.0 {
            return Err(Error::invalid_argument("probe gap_s must be > 0"));
        }
        if !(0.0..=1.0).contains(&config.track_novel_share) {
            return Err(Error::invalid_argument("probe track_novel_share must be in [0, 1]"));
        }
        let cube = match config.cube_size {
            CUBE_SIZE => default_cube(),
            8 | 32 | 64 => Arc::new(CubeMap::new(config.cube_size)),
            other => {
                return Err(Error::invalid_argument(format!("probe cube_size {other}: 8, 16, 32 or 64")))
            }
        };
        let n = cube.len();
        Ok(WorldProbe {
            config,
            map: RadianceMap::new(n),
            cube,
            rays: None,
            codes: Vec::new(),
            prior_radiance: std::array::from_fn(|_| vec![0.0; n]),
            prior: ShCoefficients::zero(),
            prior_count: 0,
            host_scale: None,
            last_time: None,
            last_exposure: 1.0,
            white_balance: [1.0; 3],
            fused: 0,
            stamp: 0,
            epoch: None,
            evidence: 0,
            clip_given: false,
            schedule: CnnSchedule::new(n),
            learned: false,
            field: RadianceField::new(config.cube_size),
            tracked: 0,
            full_stamp: 0,
            full_orientation: Quat::IDENTITY,
        })
    }

    pub fn config(&self) -> &ProbeConfig {
        &self.config
    }

    /// The cube-map geometry and the map (read-only, for tools and tests).
    pub fn cube(&self) -> &CubeMap {
        &self.cube
    }
    pub fn map(&self) -> &RadianceMap {
        &self.map
    }

    /// Forgets the map, the prior, the exposure reference and the clock.
    pub fn reset(&mut self) {
        self.map.clear();
        self.prior = ShCoefficients::zero();
        self.prior_count = 0;
        self.host_scale = None;
        self.last_time = None;
        self.last_exposure = 1.0;
        self.white_balance = [1.0; 3];
        self.fused = 0;
        self.stamp = 0;
        self.epoch = None;
        self.evidence = 0;
        self.clip_given = false;
        self.schedule.clear();
        self.learned = false;
        self.field.clear();
        self.tracked = 0;
        self.full_stamp = 0;
    }

    /// Whether the next frame, at `orientation` and `timestamp_s`, needs the CNN's estimate, and
    /// why (`None`: its pixels are enough). The rules are [`schedule`]'s; the estimator and
    /// `envlight eval-turns` both ask here.
    pub fn cnn_reason(&self, orientation: Quat, timestamp_s: Option<f64>) -> Option<CnnReason> {
        if self.config.cnn_every_frame {
            return Some(CnnReason::Forced);
        }
        let (Some(rays), Ok(q)) = (&self.rays, crate::pose::orientation(orientation)) else {
            // Nothing splatted yet (or a pose that `update` will refuse).
            return Some(CnnReason::Start);
        };
        if self.fused == 0 || self.prior_count == 0 {
            return Some(CnnReason::Start);
        }
        if self.is_gap(timestamp_s) {
            return Some(CnnReason::Gap);
        }
        let young_epoch = self
            .epoch
            .is_some_and(|since| self.stamp.saturating_add(1).saturating_sub(since) <= schedule::EPOCH_RUNS);
        let change = self.evidence > 0 || young_epoch;
        self.schedule.reason(&self.cube, rays, Mat3::from_quat(q), &self.config, change)
    }

    /// Fuses one frame and returns the estimate (module docs). Errors: `NonFinite` /
    /// `InvalidArgument` for a bad orientation, exposure, prior or clipped radiance;
    /// `InvalidSize` when the image or the saturation grid does not match its size (the probe is
    /// unchanged after these); `Inference` if the estimate were not finite.
    pub fn update(&mut self, obs: &Observation<'_>) -> Result<ProbeEstimate, Error> {
        let q = validate(obs)?;
        let (w, h) = (obs.image.width, obs.image.height);
        self.note_time(obs.timestamp_s);
        if !self.rays.as_ref().is_some_and(|r| r.matches(w, h, self.config.hfov_deg)) {
            self.rays = Some(CameraRays::new(w, h, self.config.hfov_deg));
        }
        let reading = clipped_reading(obs.saturation);
        let clip_r = clipped_radiance(&reading, obs.clip_radiance, self.config.clip);
        self.splat(obs, q, clip_r, false);
        let previous_white_balance = self.white_balance;
        let (wb_texels, wb_spread) = if self.fused > 0 {
            self.balance_splat(None)
        } else {
            self.white_balance = [1.0; 3];
            (0, 0.0)
        };

        let (mut e, mut source, ln_overlap) = self.exposure(obs);
        let mut overlap = Overlap {
            exposure_texels: ln_overlap.1,
            ln_exposure: ln_overlap.0,
            white_balance_texels: wb_texels,
            white_balance_spread: wb_spread,
            ..Overlap::default()
        };
        let (mut held, mut restarted) = (false, false);
        if self.fused > 0 {
            let (compared, disagreeing, spread) = self.map.disagreement(&self.cube, e, u32::MAX);
            overlap.compared = compared;
            overlap.disagreeing = disagreeing;
            overlap.spread = spread;
            let mut evidence = self.is_evidence(compared, disagreeing, spread);
            if let Some(since) = self.epoch {
                // Is the world since the discontinuity the one seen before it? Evidence on what
                // came before counts as on the whole; agreement ends the epoch only when most of
                // the frame is compared with what came before, since a few texels that agree
                // can be a new room that happens to look alike there.
                let (old, old_disagreeing, old_spread) = self.map.disagreement(&self.cube, e, since);
                let changed = self.is_evidence(old, old_disagreeing, old_spread);
                evidence |= changed;
                if !changed && old >= CHANGE_MIN_TEXELS && 2 * old >= compared {
                    self.epoch = None;
                }
            }
            if compared < CHANGE_MIN_TEXELS && self.epoch.is_none() {
                // Merged unchecked: what follows is checked against what came before.
                self.epoch = Some(self.stamp + 1);
            }
            self.evidence = if evidence { self.evidence + 1 } else { 0 };
            if self.evidence >= self.config.change_frames.max(1) {
                (e, source) = self.restart(obs);
                restarted = true;
            } else {
                held = evidence;
            }
        }
        if !held {
            self.clip_given |= obs.clip_radiance.is_some();
            self.learned |= obs.clip_radiance.is_none() && obs.hidden.is_some();
            self.fused += 1;
            self.stamp += 1;
            self.map.merge(&self.cube, e, self.stamp, true);
            self.full_stamp = self.stamp;
            self.full_orientation = q;
            if let Some(prior) = &obs.prior {
                self.merge_prior(prior, q, e);
            }
        }
        self.schedule.note(&self.map, obs.prior.is_some(), !held, overlap.disagreement());
        self.last_exposure = e;
        self.tracked = 0;
        let white_balance = self.white_balance;
        let (sh_world, coverage, energies) = self.estimate_frame(e)?;
        if held {
            // Evidence of a new scene: its colours say nothing of the camera's white balance.
            self.white_balance = previous_white_balance;
        }
        Ok(ProbeEstimate {
            sh_world,
            coverage,
            frames_fused: self.fused,
            exposure: e,
            white_balance,
            exposure_source: source,
            overlap,
            held,
            restarted,
            clip_radiance: clip_r,
            clipped_share: reading.fraction(),
            energies,
        })
    }

    /// Step 6 for a frame at exposure `e` and the current white balance: the estimate in the
    /// frame's units, its coverage and energies; the radiance field is told of it.
    fn estimate_frame(&mut self, e: f32) -> Result<(ShCoefficients, f32, ProbeEnergies), Error> {
        let (sh_map, coverage, energies, (fill, scales)) = self.estimate_map_units();
        let gains = self.white_balance.map(|g| g * e);
        let sh_world = sh_map.scale_rgb(gains);
        if !sh_world.is_finite() {
            return Err(Error::inference("the probe's estimate is not finite"));
        }
        self.field.note_estimate(FieldInputs {
            gains,
            fill,
            scales,
            unsure: self.config.hidden_match == HiddenMatch::Unsure,
        });
        Ok((sh_world, coverage, energies))
    }

    /// A frame whose comparison with the map says "new scene" (module docs, step 4).
    fn is_evidence(&self, compared: usize, disagreeing: usize, spread: f32) -> bool {
        compared >= CHANGE_MIN_TEXELS
            && (disagreeing as f32 > self.config.change_share * compared as f32
                || spread > self.config.change_spread)
    }

    /// The time rules (module docs, "Time").
    fn note_time(&mut self, t: Option<f64>) {
        if self.is_gap(t) {
            self.map.cap_weights(STALE_WEIGHT);
        }
        if let Some(t) = t.filter(|t| t.is_finite()) {
            self.last_time = Some(t);
        }
    }

    /// A frame at `t` follows an interruption: time went backwards or jumped by more than
    /// [`ProbeConfig::gap_s`] since the last frame (module docs, "Time").
    fn is_gap(&self, t: Option<f64>) -> bool {
        match (t.filter(|t| t.is_finite()), self.last_time) {
            (Some(t), Some(prev)) => t < prev || t - prev > self.config.gap_s,
            _ => false,
        }
    }

    /// Splats the frame's pixels, clipped cells rebuilt with the clipped radiance `clip_r`; a
    /// `tracked` frame's clipped cells ([`crate::frame::Frame::scan_clipped`]: counts, no sums)
    /// at their working pixel's value, a lower bound (sRGB decoding is convex) and nothing
    /// restored: a tracked frame is compared with the map, never merged.
    fn splat(&mut self, obs: &Observation<'_>, q: Quat, clip_r: [f32; 3], tracked: bool) {
        let lut = srgb8_to_linear_table();
        let plane = obs.image.width as usize * obs.image.height as usize;
        srgb_codes(obs.image.srgb_planar, &mut self.codes);
        let (r, gb) = self.codes.split_at(plane);
        let (g, b) = gb.split_at(plane);
        let rays = self.rays.as_ref().expect("rays are set before the splat");
        self.map.splat_frame(&self.cube, rays, Mat3::from_quat(q), |p| {
            let cell = &obs.saturation[p];
            let measured = [lut[r[p] as usize], lut[g[p] as usize], lut[b[p] as usize]];
            if cell.clipped == 0 || cell.samples == 0 {
                return PixelValue::Measured(measured);
            }
            let inv = 1.0 / cell.samples as f32;
            let n = cell.clipped as f32;
            if tracked {
                return PixelValue::Clipped { restored: measured, read: measured, share: n * inv, far: 0.0 };
            }
            // The model's estimate for the cell where it has one (not with a caller's clip).
            let learned =
                obs.hidden.filter(|_| obs.clip_radiance.is_none()).and_then(|h| Some((h[p].mean()?, h[p])));
            let unsure = self.config.hidden_match == HiddenMatch::Unsure;
            let (r, far) = learned.map_or((clip_r, 0.0), |(m, h)| {
                (m, if unsure { h.unsure } else { h.far } / h.clipped as f32)
            });
            let read: [f32; 3] =
                std::array::from_fn(|c| (cell.unclipped_linear[c] + cell.clipped_linear[c]) * inv);
            let restored =
                std::array::from_fn(|c| ((cell.unclipped_linear[c] + n * r[c]) * inv).max(read[c]));
            PixelValue::Clipped { restored, read, share: n * inv, far: far * n * inv }
        });
    }

    fn merge_prior(&mut self, cnn_camera: &ShCoefficients, q: Quat, e: f32) {
        let world = sh::rotate(cnn_camera, q).scale_rgb(self.white_balance.map(|g| 1.0 / (g * e)));
        if !world.is_finite() {
            return;
        }
        self.prior_count = (self.prior_count + 1).min(self.config.prior_window());
        self.prior = self.prior.lerp(&world, 1.0 / self.prior_count as f32);
    }

    /// A new scene (module docs, step 4): forgets the map — all of it, or, after a
    /// discontinuity, what was seen before it — and the prior; returns the frame's exposure
    /// in the units of what is kept.
    fn restart(&mut self, obs: &Observation<'_>) -> (f32, ExposureSource) {
        self.evidence = 0;
        self.clip_given = false;
        self.schedule.clear();
        self.learned = false;
        let kept = self.epoch.take().map_or(0, |since| self.map.forget_before(since));
        let exposure = if kept > 0 {
            self.fused = kept;
            // The white balance against what is kept (the splat is in the whole map's).
            self.balance_splat(Some(self.white_balance));
            let (e, source, _) = self.exposure(obs);
            (e, source)
        } else {
            self.map.clear();
            self.fused = 0;
            // The frame defines the units: back to its own white balance.
            self.map.scale_splat(self.white_balance);
            self.white_balance = [1.0; 3];
            self.reference_exposure(obs.exposure)
        };
        self.prior = ShCoefficients::zero();
        self.prior_count = 0;
        exposure
    }
}

/// The 8-bit codes `⌊v·255 + ½⌋` (clamped to 0..=255) of sRGB values / 255: exactly the codes
/// the working image was made from. One loop without branches, which vectorises; the table
/// lookups that follow cannot.
fn srgb_codes(values: &[f32], out: &mut Vec<u8>) {
    out.resize(values.len(), 0);
    for (o, &v) in out.iter_mut().zip(values) {
        *o = geometry::small_int(geometry::floor_small(geometry::clamp_small(v * 255.0 + 0.5, 255.0))) as u8;
    }
}

/// The frame-wide clipped reading from the per-cell scan.
fn clipped_reading(cells: &[CellSaturation]) -> ClippedReading {
    let mut r = ClippedReading::default();
    let mut sum = [0.0f64; 3];
    for c in cells {
        r.samples += c.samples;
        r.clipped += c.clipped;
        for (s, v) in sum.iter_mut().zip(c.clipped_linear) {
            *s += f64::from(v);
        }
    }
    if r.clipped > 0 {
        r.mean_read = sum.map(|s| (s / f64::from(r.clipped)) as f32);
    }
    r
}

/// Checks an observation; returns the normalised orientation.
fn validate(obs: &Observation<'_>) -> Result<Quat, Error> {
    let q = crate::pose::orientation(obs.orientation)?;
    let n = obs.image.width as usize * obs.image.height as usize;
    if n == 0 || obs.image.srgb_planar.len() != 3 * n || obs.saturation.len() != n {
        return Err(Error::invalid_size(format!(
            "probe working image {}x{} needs {} floats and {} saturation cells; got {} and {}",
            obs.image.width,
            obs.image.height,
            3 * n,
            n,
            obs.image.srgb_planar.len(),
            obs.saturation.len()
        )));
    }
    if let Some(x) = obs.exposure {
        if !x.is_finite() {
            return Err(Error::non_finite("exposure"));
        }
        if x <= 0.0 {
            return Err(Error::invalid_argument(format!("exposure is {x}; must be > 0 (or unknown)")));
        }
    }
    if obs.prior.is_some_and(|p| !p.is_finite()) {
        return Err(Error::non_finite("prior SH"));
    }
    if let Some(h) = obs.hidden {
        if h.len() != n {
            return Err(Error::invalid_size(format!("probe hidden light has {} cells; needs {n}", h.len())));
        }
        // One branch-free pass (a comparison with NaN is false): this runs on every posed frame.
        let finite_nonneg = |v: f32| (0.0..=f32::MAX).contains(&v);
        let ok = h.iter().fold(true, |ok, c| {
            ok & c.radiance.iter().fold(c.far.abs() <= f32::MAX, |o, &v| o & finite_nonneg(v))
        });
        if !ok {
            return Err(Error::non_finite("hidden light"));
        }
    }
    if let Some(r) = obs.clip_radiance {
        if r.iter().any(|v| !v.is_finite()) {
            return Err(Error::non_finite("clip_radiance"));
        }
        if r.iter().any(|&v| v < 0.0) {
            return Err(Error::invalid_argument("clip_radiance must be >= 0"));
        }
    }
    Ok(q)
}

#[cfg(test)]
mod tests;
