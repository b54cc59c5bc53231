//! The estimator: one frame in, camera- and world-space SH27 lighting out.
//!
//! Pipeline: frame → preprocess ([`Frame::to_model_input`] or the classical estimator's
//! linear image) → CNN ([`Model`]) or [`ClassicalEstimator`] → decode → optional deringing
//! ([`sh::dering()`]) → optional temporal smoothing ([`TemporalFilter`]) → rotation to world
//! space by the camera orientation ([`sh::rotate`]) → dominant light ([`sh::dominant_light`]).
//!
//! **World probe.** When an orientation is given and `world_probe` is on (the default), the
//! frame is also fused into the world-space light probe ([`crate::probe`]): the model input is
//! computed once into the probe's buffer, the backend's raw SH is the probe's prior for the
//! directions not seen yet, and the estimate is the probe's world SH (in this frame's units),
//! deringed, with the camera-space SH its rotation into the camera. Without an orientation, or
//! with `world_probe` off, every frame is estimated alone, as before. The probe only sees
//! frames with an orientation; [`Estimator::reset`] clears it with the smoothing state.
//!
//! Smoothing happens in **world** space when an orientation is given (the lighting of the
//! scene is what is stable while the camera turns; smoothing camera-space SH would smear the
//! light around during a head turn) and in camera space otherwise; the camera-space result is
//! then the smoothed world SH rotated back. Switching between frames with and without an
//! orientation resets the filter (the two spaces cannot be mixed).
//!
//! Fallback: with [`Method::Cnn`], if ONNX Runtime or the model cannot be loaded and
//! `fallback_to_classical` is set, the classical estimator is used instead; every estimate then
//! says `used_fallback` (the C ABI returns `ENVLIGHT_OK_FALLBACK`) and
//! [`Estimator::fallback_reason`] tells why.
//!
//! `Estimator` is `Send + Sync`: the ONNX Runtime session and the temporal state are each
//! behind a `Mutex`; concurrent `estimate` calls are safe (they serialise on the session).
//! Every output is checked to be finite; a non-finite result is an `Inference` error, never a
//! value.

use std::path::PathBuf;
use std::sync::Mutex;

use glam::Quat;

use crate::c_enum::c_enum;
use crate::classical::{validate_hfov, ClassicalEstimator, DEFAULT_HFOV_DEG};
use crate::error::{Error, Status};
use crate::frame::{CellSaturation, Frame};
pub use crate::model::ModelSource;
use crate::model::{check_intra_op_threads, embedded_model, Model, ModelOptions};
use crate::pose;
use crate::probe::clip::HiddenMatch;
use crate::probe::cubemap::{CubemapSpec, CubemapWriter};
use crate::probe::hidden::HiddenLight;
use crate::probe::radiance::{check_direction, Interpolation, RadianceField, MAX_DIRECTIONS};
use crate::probe::{Observation, ProbeConfig, WorkingImage, WorldProbe};
use crate::sh::{self, DominantLight, ShCoefficients};
use crate::temporal::{Hysteresis, TemporalFilter};

c_enum! {
    /// `envlight_config.method`: which estimator produces the SH.
    pub enum Method: u32, c_field "envlight_config.method", prefix "ENVLIGHT_METHOD_" {
        /// The CNN through ONNX Runtime; needs a model (embedded or `model_path`).
        Cnn = 0, "CNN";
        /// The model-free classical estimator (visible-frame projection).
        Classical = 1, "CLASSICAL";
    }
}

/// Estimator configuration. `Default` gives the documented defaults.
#[derive(Clone, Debug)]
pub struct EstimatorConfig {
    /// Default: `Cnn` when this build embeds a model, else `Classical`.
    pub method: Method,
    /// Default: `Embedded`.
    pub model: ModelSource,
    /// ONNX Runtime intra-op threads, 1..=64 ([`crate::model::MAX_INTRA_OP_THREADS`]). Default 1.
    pub intra_op_threads: usize,
    /// Explicit `libonnxruntime.so`, first in the runtime lookup order; must be absolute. Default none.
    pub runtime_path: Option<PathBuf>,
    /// End the runtime lookup with the platform's library search ([`crate::runtime`]). Default false.
    pub runtime_search_system: bool,
    /// Horizontal field of view (degrees) for the classical estimator, in (1, 179). Default 75.
    pub hfov_deg: f32,
    /// Temporal smoothing half-life in seconds, ≥ 0; 0 = off (default).
    pub smoothing_half_life_s: f32,
    /// Hysteresis of the smoothed estimate ([`Hysteresis`]): relative change that wakes a settled
    /// output, ≥ 0; 0 = off (default). Unity uses 0.04.
    pub hysteresis_enter: f32,
    /// Relative change per frame under which a following output settles, in `0..=hysteresis_enter`.
    /// Default 0; Unity uses 0.01.
    pub hysteresis_exit: f32,
    /// Apply the deringing window (irradiance ≥ 0 everywhere). Default true.
    pub dering: bool,
    /// When the CNN cannot be loaded, use the classical estimator and flag it. Default true.
    pub fallback_to_classical: bool,
    /// Fuse frames that come with an orientation into the world-space probe (module docs).
    /// Default true.
    pub world_probe: bool,
    /// With the world probe, run the CNN and the whole pixel path on every oriented frame
    /// instead of when the probe's schedule says it can change the answer
    /// ([`crate::probe::schedule`]; at most every other frame tracked without the hidden-light
    /// model, [`crate::probe::track`]). Default false (the schedule; README, "The CNN's
    /// schedule").
    pub cnn_every_frame: bool,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        EstimatorConfig {
            method: if embedded_model().is_some() { Method::Cnn } else { Method::Classical },
            model: ModelSource::Embedded,
            intra_op_threads: 1,
            runtime_path: None,
            runtime_search_system: false,
            hfov_deg: DEFAULT_HFOV_DEG,
            smoothing_half_life_s: 0.0,
            hysteresis_enter: 0.0,
            hysteresis_exit: 0.0,
            dering: true,
            fallback_to_classical: true,
            world_probe: true,
            cnn_every_frame: false,
        }
    }
}

impl EstimatorConfig {
    /// Checks the numeric fields (`InvalidArgument` with the field's name).
    pub fn validate(&self) -> Result<(), Error> {
        check_intra_op_threads(self.intra_op_threads)?;
        if let Some(p) = &self.runtime_path {
            crate::runtime::check_absolute_config_path(p)?;
        }
        validate_hfov(self.hfov_deg)?;
        if !self.smoothing_half_life_s.is_finite() || self.smoothing_half_life_s < 0.0 {
            return Err(Error::invalid_argument(format!(
                "smoothing_half_life_s is {}; must be finite and >= 0 (0 = off)",
                self.smoothing_half_life_s
            )));
        }
        let (enter, exit) = (self.hysteresis_enter, self.hysteresis_exit);
        if !(enter.is_finite() && exit.is_finite() && enter >= 0.0 && (0.0..=enter).contains(&exit)) {
            return Err(Error::invalid_argument(format!(
                "hysteresis_enter {enter} / hysteresis_exit {exit}: need finite 0 <= exit <= enter (0 = off)"
            )));
        }
        Ok(())
    }
}

/// One estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Camera space, after deringing/smoothing.
    pub sh_camera: ShCoefficients,
    /// World space: rotated by the orientation (equal to `sh_camera` when none was given).
    pub sh_world: ShCoefficients,
    /// Dominant light in world space (camera space when no orientation was given).
    pub dominant: DominantLight,
    /// World-space remainder after removing the dominant light.
    pub ambient: ShCoefficients,
    /// The classical estimator stood in for the CNN.
    pub used_fallback: bool,
    /// Fraction of the sphere the world probe has seen, 0..1 (0 when the probe was not used).
    pub coverage: f32,
    /// Frames fused into the world probe since it last started (0 when it was not used).
    pub frames_fused: u32,
    /// The backend (the CNN, or the classical estimator standing in) ran on this frame; false
    /// when the world probe fused the frame from its pixels alone ([`crate::probe::schedule`]).
    pub cnn_ran: bool,
}

enum Backend {
    Cnn(Model),
    Classical,
}

/// Temporal state plus the space it lives in.
struct Smoothing {
    filter: TemporalFilter,
    hysteresis: Hysteresis,
    world_space: bool,
}

/// The world probe and its per-frame buffers (allocated for the first frame of a size), and the
/// cube-map writer's tables (for the last cube-map spec).
struct ProbeState {
    probe: WorldProbe,
    input: Vec<f32>,
    /// The input sRGB-decoded, for a model with the `linear` input (empty otherwise).
    linear: Vec<f32>,
    cells: Vec<CellSaturation>,
    /// The hidden-light model (`None` if its embedded trees did not load: the probe's rule).
    hidden: Option<HiddenLight>,
    cubemap: CubemapWriter,
}

/// The one check on a backend's raw SH (camera-only and probe paths alike): never pass
/// non-finite numbers on.
fn finite_backend_sh(sh: ShCoefficients) -> Result<ShCoefficients, Error> {
    if sh.is_finite() {
        Ok(sh)
    } else {
        Err(Error::inference("the estimator produced non-finite SH"))
    }
}

/// Frame → lighting. See the module docs.
pub struct Estimator {
    config: EstimatorConfig,
    backend: Backend,
    classical: ClassicalEstimator,
    smoothing: Mutex<Smoothing>,
    probe: Mutex<ProbeState>,
    fallback_reason: Option<Error>,
}

impl std::fmt::Debug for Estimator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Estimator")
            .field("config", &self.config)
            .field("method_in_use", &self.method_in_use())
            .field("fallback_reason", &self.fallback_reason)
            .finish()
    }
}

impl Estimator {
    /// Builds an estimator; with `Method::Cnn` this initialises ONNX Runtime and loads the model
    /// (the slow part — do it once). Errors: `InvalidArgument` for bad config fields; without
    /// fallback, the runtime/model errors (`RuntimeNotFound`, `RuntimeIncompatible`,
    /// `ModelInvalid`, `Io`).
    pub fn new(config: EstimatorConfig) -> Result<Estimator, Error> {
        config.validate()?;
        let classical = ClassicalEstimator::new(config.hfov_deg)?;
        let mut fallback_reason = None;
        let backend = match config.method {
            Method::Classical => Backend::Classical,
            Method::Cnn => {
                let options = ModelOptions {
                    intra_op_threads: config.intra_op_threads,
                    runtime_path: config.runtime_path.clone(),
                    runtime_search_system: config.runtime_search_system,
                };
                match Model::load(&config.model, &options) {
                    Ok(m) => Backend::Cnn(m),
                    Err(e) if config.fallback_to_classical && can_fall_back(e.status) => {
                        fallback_reason = Some(e);
                        Backend::Classical
                    }
                    Err(e) => return Err(e),
                }
            }
        };
        let smoothing = Smoothing {
            filter: TemporalFilter::new(config.smoothing_half_life_s),
            hysteresis: Hysteresis::new(config.hysteresis_enter, config.hysteresis_exit),
            world_space: false,
        };
        // A model's `clip` output reads each frame's clipped pixels: it is wanted on every frame.
        let cnn_every_frame = config.cnn_every_frame || matches!(&backend, Backend::Cnn(m) if m.has_clip());
        let probe_config =
            ProbeConfig { hfov_deg: config.hfov_deg, cnn_every_frame, ..ProbeConfig::default() };
        let probe = ProbeState {
            probe: WorldProbe::new(probe_config)?,
            input: Vec::new(),
            linear: Vec::new(),
            cells: Vec::new(),
            hidden: HiddenLight::new().ok().map(|mut h| {
                // The default match reads only the radiance.
                h.set_uncertainty(ProbeConfig::default().hidden_match != HiddenMatch::Scale);
                h
            }),
            cubemap: CubemapWriter::default(),
        };
        Ok(Estimator {
            config,
            backend,
            classical,
            smoothing: Mutex::new(smoothing),
            probe: Mutex::new(probe),
            fallback_reason,
        })
    }

    /// The configuration this estimator was built with.
    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    /// The method actually producing estimates (`Classical` when falling back).
    pub fn method_in_use(&self) -> Method {
        match self.backend {
            Backend::Cnn(_) => Method::Cnn,
            Backend::Classical => Method::Classical,
        }
    }

    /// True when the CNN was requested but the classical estimator is used instead.
    pub fn uses_fallback(&self) -> bool {
        self.fallback_reason.is_some()
    }

    /// Why the CNN could not be used (when [`Estimator::uses_fallback`]).
    pub fn fallback_reason(&self) -> Option<&Error> {
        self.fallback_reason.as_ref()
    }

    /// The loaded model, if the CNN is in use.
    pub fn model(&self) -> Option<&Model> {
        match &self.backend {
            Backend::Cnn(m) => Some(m),
            Backend::Classical => None,
        }
    }

    /// Clears the temporal smoothing state and the world probe.
    pub fn reset(&self) {
        let mut s = self.smoothing.lock().unwrap_or_else(|e| e.into_inner());
        s.filter.reset();
        s.hysteresis.reset();
        drop(s);
        self.probe.lock().unwrap_or_else(|e| e.into_inner()).probe.reset();
    }

    /// The raw camera-space SH of the backend (no deringing, smoothing or rotation).
    pub fn estimate_raw(&self, frame: &Frame<'_>) -> Result<ShCoefficients, Error> {
        finite_backend_sh(match &self.backend {
            Backend::Cnn(m) => m.estimate(frame)?,
            Backend::Classical => self.classical.estimate(frame),
        })
    }

    /// The world probe's estimate for an oriented frame: `(world SH, coverage, frames fused, the
    /// backend ran)`. The model input is computed once, into the probe's buffer, for the backend
    /// (when the probe's schedule asks for it) and the probe.
    fn estimate_probe(
        &self,
        frame: &Frame<'_>,
        q: Quat,
        timestamp_s: Option<f64>,
    ) -> Result<(ShCoefficients, f32, u32, bool), Error> {
        let mut st = self.probe.lock().unwrap_or_else(|e| e.into_inner());
        let (w, h) = match &self.backend {
            Backend::Cnn(m) => m.input_size(),
            Backend::Classical => crate::classical::work_size(frame.width(), frame.height()),
        };
        let n = w as usize * h as usize;
        let st = &mut *st;
        st.input.resize(3 * n, 0.0);
        st.cells.resize(n, CellSaturation::default());
        // The schedule reads the probe's state, not this frame: decided first, so that the
        // model's decoded input is made only for a frame the CNN will see.
        let run_backend = st.probe.cnn_reason(q, timestamp_s).is_some();
        let has_linear = matches!(&self.backend, Backend::Cnn(m) if m.has_linear());
        let decoded = run_backend && has_linear;
        st.linear.resize(if has_linear { 3 * n } else { 0 }, 0.0);
        frame.write_model_inputs(w, h, &mut st.input, decoded.then_some(&mut st.linear[..]));
        // A model with the `clip` output (docs/DESIGN.md) tells the probe the radiance behind
        // the clipped pixels (its log, in frame units); without it the probe uses its own rule.
        let (prior, clip_radiance) = match &self.backend {
            _ if !run_backend => (None, None),
            Backend::Cnn(m) => {
                let (sh, clip) = m.run_with_clip_decoded(&st.input, decoded.then_some(&st.linear[..]))?;
                (Some(finite_backend_sh(sh)?), clip.map(|c| c.map(f32::exp)))
            }
            Backend::Classical => (Some(finite_backend_sh(self.classical.estimate(frame))?), None),
        };
        // A frame the map already holds is tracked, not merged (`probe::track`): it needs the
        // working image, the CNN's estimate when the schedule ran it, and where its clipped
        // pixels are, not their sums nor the hidden light.
        if st.probe.tracks(q, timestamp_s) {
            frame.scan_clipped(w, h, &mut st.cells);
            let tracked = st.probe.track(&Observation {
                image: WorkingImage { width: w, height: h, srgb_planar: &st.input },
                saturation: &st.cells,
                orientation: q,
                timestamp_s,
                exposure: frame.exposure(),
                prior,
                clip_radiance: None,
                hidden: None,
            })?;
            if let Some(out) = tracked {
                return Ok((out.sh_world, out.coverage, out.frames_fused, prior.is_some()));
            }
        }
        let hfov = st.probe.config().hfov_deg;
        let hidden = st.hidden.as_mut().map(|m| {
            m.estimate(frame, hfov, w, h);
            &*m
        });
        // The blob scan has found every clipped pixel when its grid is the frame's own: the
        // saturation scan reuses its runs instead of reading those rows again.
        let with_runs = hidden
            .filter(|m| m.scan().grid().0 == 1)
            .and_then(|m| frame.scan_saturation_with_runs(w, h, &mut st.cells, |y| m.scan().clipped_runs(y)));
        if with_runs.is_none() {
            frame.scan_saturation(w, h, &mut st.cells);
        }
        let hidden = hidden.map(|m| m.cells());
        let out = st.probe.update(&Observation {
            image: WorkingImage { width: w, height: h, srgb_planar: &st.input },
            saturation: &st.cells,
            orientation: q,
            timestamp_s,
            exposure: frame.exposure(),
            prior,
            clip_radiance,
            hidden,
        })?;
        Ok((out.sh_world, out.coverage, out.frames_fused, prior.is_some()))
    }

    /// Runs `f` on the world probe's radiance field after the last frame it fused
    /// ([`crate::probe::radiance`]), under the probe's lock. `NoProbe` when no frame with an
    /// orientation was fused since the estimator was created or reset (always, with
    /// `world_probe` off).
    pub fn with_radiance<R>(&self, f: impl FnOnce(&RadianceField) -> R) -> Result<R, Error> {
        self.check_world_probe()?;
        let mut st = self.probe.lock().unwrap_or_else(|e| e.into_inner());
        Ok(f(st.probe.radiance_field()?))
    }

    /// The radiance arriving from each world direction of `directions` (Unity axes, any non-zero
    /// length) into `out`, linear RGB in the units of the last frame the probe fused: the probe's
    /// map where it has seen, the prior where it has not, blended by the rule of its SH estimate,
    /// bilinear between texels ([`crate::probe::radiance`]). Errors (`out` untouched):
    /// `InvalidSize` for 0 or more than [`MAX_DIRECTIONS`] directions or an `out` of another
    /// length, `NonFinite` / `InvalidArgument` for a non-finite or zero direction, `NoProbe`
    /// (see [`Estimator::with_radiance`]).
    pub fn radiance(&self, directions: &[[f32; 3]], out: &mut [[f32; 3]]) -> Result<(), Error> {
        check_direction_count(directions.len())?;
        if out.len() != directions.len() {
            return Err(Error::invalid_size(format!(
                "{} directions but room for {} results",
                directions.len(),
                out.len()
            )));
        }
        for (i, d) in directions.iter().enumerate() {
            check_direction(*d, i)?;
        }
        self.with_radiance(|field| {
            for (o, d) in out.iter_mut().zip(directions) {
                *o = field.sample(glam::Vec3::from_array(*d), Interpolation::Bilinear);
            }
        })
    }

    /// Writes the world probe's radiance as an engine cube map with a prefiltered mip chain in
    /// the layout of `spec` into `out` ([`crate::probe::cubemap`]). Errors (`out` untouched):
    /// `BufferTooSmall` when `out` is shorter than `spec.byte_len()`, `NoProbe` (see
    /// [`Estimator::with_radiance`]). The first call with a spec builds its tables (allocates);
    /// later calls with the same spec do not.
    pub fn cubemap(&self, spec: CubemapSpec, out: &mut [u8]) -> Result<(), Error> {
        if out.len() < spec.byte_len() {
            return Err(Error::buffer_too_small(format!(
                "the cube map needs {} bytes; the buffer has {}",
                spec.byte_len(),
                out.len()
            )));
        }
        self.check_world_probe()?;
        let mut st = self.probe.lock().unwrap_or_else(|e| e.into_inner());
        let st = &mut *st;
        let field = st.probe.radiance_field()?;
        st.cubemap.write(field, spec, out);
        Ok(())
    }

    /// `NoProbe` when this estimator was configured without the world probe.
    fn check_world_probe(&self) -> Result<(), Error> {
        if self.config.world_probe {
            Ok(())
        } else {
            Err(Error::no_probe("world_probe is off: this estimator keeps no radiance map"))
        }
    }

    /// Estimates the lighting of `frame`.
    ///
    /// * `orientation`: camera-to-world rotation (normalised here; must be finite and non-zero:
    ///   `NonFinite` / `InvalidArgument` otherwise). With `world_probe` on, the frame is fused
    ///   into the world probe (module docs); its exposure ([`Frame::exposure`]) is used there.
    /// * `timestamp_s`: seconds on any monotonic clock, for smoothing; `None` = no smoothing step
    ///   (the raw estimate is returned and the filter state is untouched). Non-finite timestamps
    ///   are treated like `None`.
    pub fn estimate(
        &self,
        frame: &Frame<'_>,
        orientation: Option<Quat>,
        timestamp_s: Option<f64>,
    ) -> Result<Estimate, Error> {
        let q = match orientation {
            None => None,
            Some(q) => Some(pose::orientation(q)?),
        };
        let (cam, world_raw, coverage, frames_fused, cnn_ran) = match q {
            Some(q) if self.config.world_probe => {
                let (mut world, coverage, fused, ran) = self.estimate_probe(frame, q, timestamp_s)?;
                if self.config.dering {
                    world = sh::dering(&world).0;
                }
                (sh::rotate(&world, q.inverse()), world, coverage, fused, ran)
            }
            _ => {
                let mut cam = self.estimate_raw(frame)?;
                if self.config.dering {
                    cam = sh::dering(&cam).0;
                }
                (cam, q.map_or(cam, |q| sh::rotate(&cam, q)), 0.0, 0, true)
            }
        };
        let world = {
            let mut s = self.smoothing.lock().unwrap_or_else(|e| e.into_inner());
            let world_space = q.is_some();
            if s.world_space != world_space {
                s.filter.reset();
                s.hysteresis.reset();
                s.world_space = world_space;
            }
            let smoothed = s.filter.update(&world_raw, timestamp_s);
            // Like smoothing, hysteresis acts on a stream: a one-off estimate (no timestamp)
            // neither sees nor disturbs it.
            match timestamp_s.filter(|t| t.is_finite()) {
                Some(_) => s.hysteresis.update(&smoothed),
                None => smoothed,
            }
        };
        // Unsmoothed world SH rotate back to exactly `cam`; skip the round trip then.
        let sh_camera = match q {
            None => world,
            Some(_) if world == world_raw => cam,
            Some(q) => sh::rotate(&world, q.inverse()),
        };
        let (dominant, ambient) = sh::dominant_light(&world);
        let est = Estimate {
            sh_camera,
            sh_world: world,
            dominant,
            ambient,
            used_fallback: self.uses_fallback(),
            coverage,
            frames_fused,
            cnn_ran,
        };
        let finite = est.sh_camera.is_finite()
            && est.sh_world.is_finite()
            && est.ambient.is_finite()
            && est.dominant.direction.is_finite()
            && est.dominant.color.is_finite();
        if !finite {
            return Err(Error::inference("the estimate is not finite"));
        }
        Ok(est)
    }
}

/// A radiance query's direction count: 1..=[`MAX_DIRECTIONS`] (`InvalidSize`).
pub fn check_direction_count(count: usize) -> Result<(), Error> {
    if count == 0 || count > MAX_DIRECTIONS {
        return Err(Error::invalid_size(format!(
            "{count} directions: a radiance query takes 1..={MAX_DIRECTIONS}"
        )));
    }
    Ok(())
}

/// Load errors after which the classical estimator may stand in.
fn can_fall_back(status: Status) -> bool {
    matches!(
        status,
        Status::RuntimeNotFound | Status::RuntimeIncompatible | Status::ModelInvalid | Status::Io
    )
}

// Estimator is shared across threads by the C ABI; keep that a compile-time fact.
const _: fn() = || {
    fn assert<T: Send + Sync>() {}
    assert::<Estimator>();
};

#[cfg(test)]
mod tests {
    use super::*;

    /// A classical estimator estimating every frame alone (no world probe).
    fn classical(half_life: f32) -> Estimator {
        Estimator::new(EstimatorConfig {
            method: Method::Classical,
            smoothing_half_life_s: half_life,
            world_probe: false,
            ..EstimatorConfig::default()
        })
        .unwrap()
    }

    fn top_bright_frame() -> Vec<u8> {
        let (w, h) = (64usize, 48usize);
        let mut buf = vec![0u8; w * h * 4];
        for y in 0..h / 2 {
            buf[y * w * 4..(y + 1) * w * 4].fill(255);
        }
        buf
    }

    #[test]
    fn config_validation() {
        for cfg in [
            EstimatorConfig { hfov_deg: f32::NAN, ..Default::default() },
            EstimatorConfig { hfov_deg: 0.0, ..Default::default() },
            EstimatorConfig { smoothing_half_life_s: -1.0, ..Default::default() },
            EstimatorConfig { smoothing_half_life_s: f32::INFINITY, ..Default::default() },
            EstimatorConfig { intra_op_threads: 0, ..Default::default() },
            EstimatorConfig { intra_op_threads: 65, ..Default::default() },
            EstimatorConfig { hysteresis_enter: -0.1, ..Default::default() },
            EstimatorConfig { hysteresis_enter: 0.01, hysteresis_exit: 0.02, ..Default::default() },
            EstimatorConfig { hysteresis_enter: f32::NAN, ..Default::default() },
        ] {
            assert_eq!(Estimator::new(cfg).unwrap_err().status, Status::InvalidArgument);
        }
        if embedded_model().is_none() {
            assert_eq!(EstimatorConfig::default().method, Method::Classical);
        }
    }

    #[test]
    fn classical_pipeline_and_orientation() {
        let e = classical(0.0);
        let buf = top_bright_frame();
        let fr = Frame::rgba_tight(&buf, 64, 48).unwrap();
        let a = e.estimate(&fr, None, None).unwrap();
        assert!(!a.used_fallback);
        assert_eq!(a.sh_camera, a.sh_world);
        assert!(a.dominant.direction.y > 0.5, "{:?}", a.dominant.direction);
        // Camera pitched down by 90° about +x: its "up" (+y) becomes world +z... check the
        // light follows the rotation and the camera-space SH is unchanged.
        let q = Quat::from_rotation_x(std::f32::consts::FRAC_PI_2);
        let b = e.estimate(&fr, Some(q * 3.0), None).unwrap();
        assert_eq!(b.sh_camera, a.sh_camera);
        let want = q * a.dominant.direction;
        assert!((b.dominant.direction - want).length() < 1e-4, "{:?} vs {want:?}", b.dominant.direction);
        assert_eq!(
            e.estimate(&fr, Some(Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0)), None).unwrap_err().status,
            Status::NonFinite
        );
        assert_eq!(
            e.estimate(&fr, Some(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)), None).unwrap_err().status,
            Status::InvalidArgument
        );
        // Deringing leaves non-negative irradiance.
        let mins = sh::min_irradiance(&a.sh_camera);
        assert!(mins.iter().all(|&m| m >= 0.0), "{mins:?}");
    }

    #[test]
    fn smoothing_in_world_space_is_stable_under_rotation() {
        // The same lighting seen by a turning camera: world SH stays put from the first frame.
        let e = classical(0.5);
        let buf = top_bright_frame();
        let fr = Frame::rgba_tight(&buf, 64, 48).unwrap();
        let first = e.estimate(&fr, Some(Quat::IDENTITY), Some(0.0)).unwrap();
        // Same frame, same orientation: smoothing is a fixed point.
        let again = e.estimate(&fr, Some(Quat::IDENTITY), Some(0.1)).unwrap();
        for (x, y) in first.sh_world.to_packed().iter().zip(again.sh_world.to_packed()) {
            assert!((x - y).abs() < 1e-5);
        }
        // A black frame half a half-life... one half-life later: DC halfway.
        let black = vec![0u8; 64 * 48 * 4];
        let frb = Frame::rgba_tight(&black, 64, 48).unwrap();
        let half = e.estimate(&frb, Some(Quat::IDENTITY), Some(0.6)).unwrap();
        assert!((half.sh_world.rgb[0][0] - 0.5 * first.sh_world.rgb[0][0]).abs() < 1e-4);
        e.reset();
        let after_reset = e.estimate(&frb, Some(Quat::IDENTITY), Some(0.7)).unwrap();
        assert!(after_reset.sh_world.rgb[0][0].abs() < 1e-6);
    }

    #[test]
    fn oriented_frames_are_fused_into_the_world_probe() {
        let e = Estimator::new(EstimatorConfig { method: Method::Classical, ..EstimatorConfig::default() })
            .unwrap();
        assert!(e.config().world_probe, "on by default");
        let buf = top_bright_frame();
        let fr = Frame::rgba_tight(&buf, 64, 48).unwrap();
        let alone = e.estimate(&fr, None, None).unwrap();
        assert_eq!((alone.coverage, alone.frames_fused), (0.0, 0), "no orientation: estimated alone");
        let mut last = alone;
        for i in 0..12 {
            let q = Quat::from_rotation_y(0.5 * i as f32);
            let est =
                e.estimate(&fr.with_exposure(Some(2.0)).unwrap(), Some(q), Some(i as f64 / 30.0)).unwrap();
            assert_eq!(est.frames_fused, i + 1);
            assert!(
                est.coverage > last.coverage || i > 10,
                "coverage {} after {}",
                est.coverage,
                last.coverage
            );
            assert!(
                est.sh_world.is_finite() && sh::min_irradiance(&est.sh_camera).iter().all(|&m| m >= -1e-6)
            );
            last = est;
        }
        assert!(last.coverage > 0.4, "{}", last.coverage);
        // Frames without an orientation leave the probe alone.
        assert_eq!(e.estimate(&fr, None, Some(1.0)).unwrap().frames_fused, 0);
        assert_eq!(e.estimate(&fr, Some(Quat::IDENTITY), Some(1.1)).unwrap().frames_fused, 13);
        e.reset();
        assert_eq!(e.estimate(&fr, Some(Quat::IDENTITY), Some(1.2)).unwrap().frames_fused, 1);
        // Off: the per-frame estimate, rotated.
        let off = classical(0.0);
        let q = Quat::from_rotation_y(0.7);
        let est = off.estimate(&fr, Some(q), None).unwrap();
        assert_eq!((est.coverage, est.frames_fused), (0.0, 0));
        assert_eq!(est.sh_camera, alone.sh_camera);
        // Bad exposures are refused where they enter.
        assert_eq!(fr.with_exposure(Some(-1.0)).unwrap_err().status, Status::InvalidArgument);
        assert_eq!(fr.with_exposure(Some(f32::INFINITY)).unwrap_err().status, Status::NonFinite);
    }
}
