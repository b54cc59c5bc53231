//! Step 3 of the probe (module docs of [`super`]): the frame's exposure and white balance,
//! relative to the map, from the overlap; the host's exposure; the reference frame.

use super::{Observation, WorldProbe};
use crate::colour::luminance;
use crate::sh::ShCoefficients;

/// Fewest comparable texels for an exposure ratio from the overlap (a median of 4 is robust to
/// one bad texel).
pub const EXPOSURE_MIN_TEXELS: usize = 4;

/// Largest |ln e| accepted from any estimate: 24 stops (ln 2²⁴ = 16.6) either side of the
/// reference frame, beyond any camera's exposure range and far inside f32's (2^±126), so that
/// map radiance × exposure cannot overflow.
const LN_EXPOSURE_LIMIT: f32 = 16.6;

/// The weight of the previous frame's white balance in the next one's, in texels: a frame whose
/// overlap has `n` comparable texels moves the gains `n / (n + 16)` of the way to its medians.
/// A camera's white balance moves slowly, while the median of a few dark or strongly coloured
/// texels is noisy (on the realistic camera of `envlight eval-turns`, this halves the frames'
/// white-balance error in the few turns where few texels are comparable).
pub const WHITE_BALANCE_PRIOR_TEXELS: f32 = 16.0;

/// Largest spread of the texels' chroma ratios (median |ln ratio − median|, red or blue) for
/// a white-balance estimate: under a pure gain change they agree to a few % (median spread
/// 0.02–0.04 over the frames of the realistic camera's turns, 90th percentile at most 0.10),
/// while a frame of another room fit to the map spreads by 0.1–0.2; such a frame keeps the
/// previous frame's gains, so it cannot recolour the map before the change rules see it.
pub const WHITE_BALANCE_MAX_SPREAD: f32 = 0.1;

/// Largest |ln| of a white-balance ratio (red or blue over green, frame over map): a factor 2,
/// beyond the gap between a camera's tungsten and daylight settings seen from one room.
const LN_WHITE_BALANCE_LIMIT: f32 = std::f32::consts::LN_2;

/// Where a frame's exposure came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExposureSource {
    /// The first frame of the map: it defines the units.
    Reference,
    /// The host's exposure.
    Host,
    /// The median ratio over the overlap with the map.
    Overlap,
    /// Nothing comparable where the frame looks at the map (too dark, too clipped): the previous
    /// frame's exposure.
    Previous,
    /// No overlap at all (the pose jumped): the ratio of the CNN's DC term to the prior's.
    Prior,
}

impl WorldProbe {
    /// The frame's exposure (module docs, step 3): `(e, source, (ln ratio over the overlap, texels))`.
    pub(super) fn exposure(&mut self, obs: &Observation<'_>) -> (f32, ExposureSource, (Option<f32>, usize)) {
        let overlap = self.map.exposure_from_overlap(&self.cube, EXPOSURE_MIN_TEXELS);
        if self.fused == 0 {
            let (e, s) = self.reference_exposure(obs.exposure);
            return (e, s, overlap);
        }
        let estimated = match overlap.0 {
            Some(ln) => {
                (f64::from(ln.clamp(-LN_EXPOSURE_LIMIT, LN_EXPOSURE_LIMIT)).exp(), ExposureSource::Overlap)
            }
            // Nothing to compare, but the frame looks where the map has seen (too dark, too
            // clipped): it continues the stream, whose exposure moves little from one frame to
            // the next — far less than the CNN's guess is off (a factor ~1.7).
            None if self.map.overlaps_measured() => (f64::from(self.last_exposure), ExposureSource::Previous),
            // No overlap: the CNN's estimate of this frame says how bright it is (the schedule
            // runs the CNN for such a frame; without one, the previous exposure is all there is).
            None => match &obs.prior {
                Some(cnn) => (self.prior_ratio(cnn), ExposureSource::Prior),
                None => (f64::from(self.last_exposure), ExposureSource::Previous),
            },
        };
        let (e, source) = match (obs.exposure, self.host_scale) {
            (Some(x), Some(s)) => (s * f64::from(x), ExposureSource::Host),
            (Some(x), None) => {
                self.host_scale = Some(estimated.0 / f64::from(x));
                estimated
            }
            (None, _) => estimated,
        };
        (clamp_exposure(e), source, overlap)
    }

    /// The frame's white balance (module docs, step 3), with the splat divided by it so that
    /// it is in the map's. `applied`: the gains the splat is already divided by (a restart that
    /// keeps part of the map re-estimates against that part); `None`: the splat is raw.
    pub(super) fn balance_splat(&mut self, applied: Option<[f32; 3]>) -> (usize, f32) {
        let base = applied.unwrap_or([1.0; 3]);
        // The previous frame's gains relative to what is applied: the expectation.
        let previous: [f32; 3] = std::array::from_fn(|c| self.white_balance[c] / base[c]);
        let mut found = (0, 0.0);
        let relative = if self.config.white_balance {
            let expected = previous.map(|g| g * self.last_exposure);
            let (u, n, spread) = self.map.chroma_from_overlap(&self.cube, EXPOSURE_MIN_TEXELS, expected);
            found = (n, spread);
            match (u, n) {
                (Some(u), n) if spread <= WHITE_BALANCE_MAX_SPREAD => {
                    // The previous gains count as WHITE_BALANCE_PRIOR_TEXELS texels of evidence.
                    let k = n as f32 / (n as f32 + WHITE_BALANCE_PRIOR_TEXELS);
                    let was = [(previous[0] / previous[1]).ln(), (previous[2] / previous[1]).ln()];
                    gains_from_chroma(std::array::from_fn(|i| was[i] + k * (u[i] - was[i])))
                }
                _ => previous,
            }
        } else {
            previous
        };
        self.map.scale_splat(relative.map(|g| 1.0 / g));
        self.white_balance = std::array::from_fn(|c| base[c] * relative[c]);
        found
    }

    /// The exposure of a frame that starts the map: 1 (it defines the units); the host's
    /// exposure, if any, fixes the host-to-map factor.
    pub(super) fn reference_exposure(&mut self, host: Option<f32>) -> (f32, ExposureSource) {
        self.host_scale = host.map(|x| 1.0 / f64::from(x));
        (1.0, ExposureSource::Reference)
    }

    /// No overlap: luminance DC of the CNN (frame units, in the map's white balance) over that
    /// of the prior (map units).
    pub(super) fn prior_ratio(&self, cnn: &ShCoefficients) -> f64 {
        let dc = cnn.dc();
        let (a, b) =
            (luminance(std::array::from_fn(|c| dc[c] / self.white_balance[c])), luminance(self.prior.dc()));
        if self.prior_count > 0 && a > 0.0 && b > 0.0 {
            f64::from(a) / f64::from(b)
        } else {
            1.0
        }
    }
}

/// White-balance gains from the chroma log ratios `[ln R/G, ln B/G]` (frame over map), each
/// within ±[`LN_WHITE_BALANCE_LIMIT`]: `(e^u_R, 1, e^u_B)` scaled to luminance 1, so that the
/// exposure stays a luminance ratio.
pub(super) fn gains_from_chroma(u: [f32; 2]) -> [f32; 3] {
    let [r, b] = u.map(|x| x.clamp(-LN_WHITE_BALANCE_LIMIT, LN_WHITE_BALANCE_LIMIT).exp());
    let y = luminance([r, 1.0, b]);
    [r / y, 1.0 / y, b / y]
}

pub(super) fn clamp_exposure(e: f64) -> f32 {
    let lim = f64::from(LN_EXPOSURE_LIMIT).exp();
    if e.is_finite() && e > 0.0 {
        e.clamp(1.0 / lim, lim) as f32
    } else {
        1.0
    }
}
