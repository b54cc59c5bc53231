//! Clipped light: the radiance that saturated pixels hide.
//!
//! A pixel with a channel at 255 only says "at least full white". Lamps, windows and the sun
//! are exactly such pixels, and they carry most of a scene's light: taken as they read, they
//! make fusion no better than averaging single-frame estimates (issue #12). The probe therefore
//! restores them, per frame, with one number per colour channel, the **clipped radiance**: the
//! mean true linear radiance over the frame's clipped pixels, in the frame's units (1.0 = full
//! white). It is assigned to every clipped pixel, which keeps the frame's total clipped energy
//! while spreading it evenly over its clipped pixels, and averaged per texel over the frames
//! that see a texel saturated.
//!
//! Where it comes from, in order:
//! 1. the caller ([`crate::probe::Observation::clip_radiance`]): a learned estimate — the
//!    model's optional `clip` output is exactly this quantity (as a natural log) — or, in the
//!    lab, the oracle value from the HDR render;
//! 2. otherwise [`ClipRule`], a model-free rule from the clipped share of the frame alone. Its
//!    scale is then set once per estimate by the probe's irradiance match (`crate::probe`
//!    module docs, step 6): the rule decides how the hidden light is shared between the
//!    saturated texels, the CNN's estimate of the light how much there is.
//!
//! # The area rule
//! `R = clamp(a · f^b, 1, R_MAX)` in luminance, with `f` the clipped share of the frame's
//! samples, coloured by the clipped pixels' own reading: `R_c = R · m_c / lum(m)`, `m` their mean
//! linear RGB as read. A small clipped area is a compact source, far brighter than white (the
//! sun, a bare bulb); a large one is a window or an overcast sky, a few times white. With `b ≈
//! −1` each frame's hidden energy `(R − 1)·f` would be the same whatever its clipped area.
//!
//! The rule is a weak predictor: a least-squares fit of `ln R` against `ln f` on the oracle
//! clipped radiance of the 100 training panoramas' turns (`envlight eval-turns --split train
//! --calibrate-clip`) gives `R = 5.09 · f^0.14` with a residual of 1.34 in ln R, and adding the
//! bright tail below the clip, the clipped blobs, the frame's mean and the CNN's DC only brings
//! it to 1.28 (2026-12-18). That is why the probe's irradiance match sets the scale and the
//! rule only shares the light between texels; under the match (in its earlier form, which
//! matched the luminous energy alone), the default constants ([`ClipRule::CALIBRATED`], from an
//! earlier calibration that this fit does not reproduce) and the least-squares fit scored the
//! same on the turns (README, "The world probe").

use crate::colour::luminance;

/// Largest restored clipped radiance, in units of full white (about 17 stops above white: the
/// sun in an auto-exposed frame, 1e4–1e5, is the brightest thing a camera meets).
pub const R_MAX: f32 = 1.0e5;

/// How the probe restores clipped pixels when the caller gives no clipped radiance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ClipRestoration {
    /// Clipped pixels are taken as they read (lower bounds; for measurements).
    AsRead,
    /// The area rule (module docs).
    Rule(ClipRule),
}

impl Default for ClipRestoration {
    fn default() -> Self {
        ClipRestoration::Rule(ClipRule::CALIBRATED)
    }
}

/// `R = clamp(scale · f^exponent, 1, R_MAX)` (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipRule {
    pub scale: f32,
    pub exponent: f32,
}

impl ClipRule {
    /// The default rule (module docs: the irradiance match sets its scale).
    pub const CALIBRATED: ClipRule = ClipRule { scale: 2.0, exponent: -0.5 };

    /// The rule's clipped luminance for a clipped share `f` of the frame (0 < f ≤ 1).
    pub fn luminance(&self, f: f32) -> f32 {
        let r = self.scale * f.max(1e-9).powf(self.exponent);
        if r.is_finite() {
            r.clamp(1.0, R_MAX)
        } else {
            R_MAX
        }
    }
}

/// What the probe's irradiance match (`crate::probe` module docs, step 6) may do to the
/// hidden-light model's estimate ([`crate::probe::hidden`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum HiddenMatch {
    /// Nothing: the estimate is taken as given.
    None,
    /// Scale all of it, as it scales the area rule's: the model places the hidden light
    /// (blob by blob, in its colour), the CNN's prior sets how much there is (the default: on
    /// the validation turns it beats every other use, README "The world probe").
    #[default]
    Scale,
    /// Keep it, and add only the light the prior wants beyond it, spread over the share of the
    /// saturated texels that may be the bright tail (the sun, sunlit windows, bare bulbs: what
    /// local context under-predicts).
    Tail,
    /// Keep the part of it the model is sure of, and let the match rescale the rest (the
    /// blobs with a large expected error or a bright-tail probability,
    /// [`crate::probe::hidden::BlobEstimate::unsure`]).
    Unsure,
}

/// The clipped pixels of one frame, as the saturation scan saw them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ClippedReading {
    /// Samples scanned and, of those, clipped.
    pub samples: u32,
    pub clipped: u32,
    /// Mean linear RGB of the clipped samples as read (each channel ≤ 1).
    pub mean_read: [f32; 3],
}

impl ClippedReading {
    /// Share of the frame that is clipped.
    pub fn fraction(&self) -> f32 {
        super::share(self.clipped as usize, self.samples as usize)
    }
}

/// The clipped radiance of a frame (module docs): the caller's value when it gives one
/// (negative or non-finite channels are the caller's error, checked before), else the rule's.
/// Never below the reading itself: a clipped pixel is at least what it shows. With nothing
/// clipped, the (zero) reading.
pub fn clipped_radiance(reading: &ClippedReading, given: Option<[f32; 3]>, how: ClipRestoration) -> [f32; 3] {
    let read = reading.mean_read;
    if reading.clipped == 0 {
        return read;
    }
    let r = match (given, how) {
        (Some(r), _) => r,
        (None, ClipRestoration::AsRead) => read,
        (None, ClipRestoration::Rule(rule)) => {
            let y = luminance(read);
            let target = rule.luminance(reading.fraction());
            if y > 0.0 {
                read.map(|c| c * target / y)
            } else {
                [target; 3]
            }
        }
    };
    std::array::from_fn(|c| r[c].clamp(read[c], R_MAX))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reading(samples: u32, clipped: u32, mean_read: [f32; 3]) -> ClippedReading {
        ClippedReading { samples, clipped, mean_read }
    }

    #[test]
    fn rule_closed_form_and_bounds() {
        let rule = ClipRule { scale: 2.0, exponent: -0.5 };
        assert!((rule.luminance(0.01) - 20.0).abs() < 1e-4);
        assert_eq!(rule.luminance(1.0), 2.0);
        assert_eq!(ClipRule { scale: 0.5, exponent: 0.0 }.luminance(0.5), 1.0, "never below white");
        assert_eq!(rule.luminance(0.0), R_MAX.min(2.0 * 1e-9f32.powf(-0.5)));
        assert_eq!(ClipRule { scale: 1.0, exponent: -10.0 }.luminance(1e-6), R_MAX);
    }

    #[test]
    fn colour_comes_from_the_reading() {
        let r = reading(100, 1, [1.0, 0.5, 0.25]);
        let rule = ClipRule { scale: 1.0, exponent: -0.5 };
        let out = clipped_radiance(&r, None, ClipRestoration::Rule(rule));
        assert!((luminance(out) - 10.0).abs() < 1e-3, "{out:?}");
        assert!((out[0] / out[1] - 2.0).abs() < 1e-5 && (out[1] / out[2] - 2.0).abs() < 1e-5);
    }

    #[test]
    fn given_values_win_but_never_undercut_the_reading() {
        assert_eq!(
            clipped_radiance(&reading(10, 0, [0.0; 3]), Some([5.0; 3]), ClipRestoration::AsRead),
            [0.0; 3]
        );
        let r = reading(10, 5, [1.0, 1.0, 0.8]);
        assert_eq!(clipped_radiance(&r, Some([3.0, 4.0, 5.0]), ClipRestoration::AsRead), [3.0, 4.0, 5.0]);
        assert_eq!(clipped_radiance(&r, Some([0.5, 2.0, 0.1]), ClipRestoration::AsRead), [1.0, 2.0, 0.8]);
        assert_eq!(clipped_radiance(&r, None, ClipRestoration::AsRead), [1.0, 1.0, 0.8]);
        assert_eq!(clipped_radiance(&r, Some([1e9; 3]), ClipRestoration::AsRead), [R_MAX; 3]);
    }
}
