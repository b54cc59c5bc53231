//! Temporal smoothing of SH estimates: an exponential moving average in SH space whose
//! strength is a half-life in seconds, so it behaves the same at any frame rate.
//!
//! With the previous smoothed value `s`, a new estimate `x` and the time step `dt`:
//! `s' = s + α (x − s)`, `α = 1 − 2^(−dt / half_life)`. After one half-life a step change is
//! half absorbed, whatever the number of frames in between. SH are linear in radiance, so
//! averaging coefficients averages the lighting.
//!
//! Robustness rules (the output is always finite):
//! * half-life `0` (or negative / non-finite, which the estimator rejects earlier): off, `x` is
//!   returned and nothing is stored;
//! * first sample, or after [`TemporalFilter::reset`]: `s' = x`;
//! * no timestamp or a non-finite timestamp: no smoothing step — `x` is returned as is and the
//!   state is left untouched (a one-off estimate does not disturb the filter);
//! * time going backwards (`dt < 0`: a clock reset, a replayed stream): reset, `s' = x`;
//! * `dt = 0` (a repeated timestamp): `α = 0`, the smoothed value holds;
//! * a gap longer than [`SNAP_HALF_LIVES`] half-lives: snap, `s' = x` (α would be > 0.999);
//! * a non-finite `x` is never absorbed: `s` is returned and the state kept (callers reject such
//!   estimates before, this is a last line of defence).

use crate::sh::ShCoefficients;

/// Gaps longer than this many half-lives snap to the new estimate.
pub const SNAP_HALF_LIVES: f64 = 10.0;

/// The exponential-moving-average filter.
#[derive(Clone, Debug, Default)]
pub struct TemporalFilter {
    half_life_s: f64,
    state: Option<(ShCoefficients, f64)>,
}

/// `α = 1 − 2^(−dt / half_life)`, clamped to [0, 1]; 1 when the filter is off.
pub fn smoothing_alpha(dt_s: f64, half_life_s: f64) -> f64 {
    if half_life_s.is_nan() || half_life_s <= 0.0 || !half_life_s.is_finite() {
        return 1.0;
    }
    if !dt_s.is_finite() || dt_s > SNAP_HALF_LIVES * half_life_s {
        return 1.0;
    }
    if dt_s <= 0.0 {
        return 0.0;
    }
    (1.0 - (-dt_s / half_life_s).exp2()).clamp(0.0, 1.0)
}

impl TemporalFilter {
    /// A filter with the given half-life in seconds (≤ 0 or non-finite: off).
    pub fn new(half_life_s: f32) -> Self {
        let h = half_life_s as f64;
        TemporalFilter { half_life_s: if h.is_finite() && h > 0.0 { h } else { 0.0 }, state: None }
    }

    pub fn enabled(&self) -> bool {
        self.half_life_s > 0.0
    }

    pub fn half_life_s(&self) -> f64 {
        self.half_life_s
    }

    /// Forgets the history; the next sample is taken as is.
    pub fn reset(&mut self) {
        self.state = None;
    }

    /// The current smoothed value, if any.
    pub fn current(&self) -> Option<ShCoefficients> {
        self.state.map(|(s, _)| s)
    }

    /// Feeds an estimate taken at `timestamp_s` and returns the smoothed value (module docs).
    pub fn update(&mut self, x: &ShCoefficients, timestamp_s: Option<f64>) -> ShCoefficients {
        if !self.enabled() {
            return *x;
        }
        let Some(t) = timestamp_s.filter(|t| t.is_finite()) else {
            return *x;
        };
        if !x.is_finite() {
            return self.current().unwrap_or_else(ShCoefficients::zero);
        }
        let next = match self.state {
            None => *x,
            Some((s, t_prev)) => {
                let dt = t - t_prev;
                if dt < 0.0 {
                    *x
                } else {
                    let a = smoothing_alpha(dt, self.half_life_s) as f32;
                    let v = s.lerp(x, a);
                    if v.is_finite() {
                        v
                    } else {
                        *x
                    }
                }
            }
        };
        self.state = Some((next, t));
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sh(v: f32) -> ShCoefficients {
        ShCoefficients::from_packed(&[v; 27])
    }

    #[test]
    fn alpha_closed_form() {
        assert_eq!(smoothing_alpha(0.5, 0.5), 0.5);
        assert!((smoothing_alpha(1.0, 0.5) - 0.75).abs() < 1e-15);
        assert_eq!(smoothing_alpha(0.0, 0.5), 0.0);
        assert_eq!(smoothing_alpha(-1.0, 0.5), 0.0);
        assert_eq!(smoothing_alpha(5.01, 0.5), 1.0);
        assert_eq!(smoothing_alpha(f64::NAN, 0.5), 1.0);
        assert_eq!(smoothing_alpha(0.1, 0.0), 1.0);
    }

    #[test]
    fn half_absorbed_after_one_half_life_at_any_frame_rate() {
        for fps in [10.0, 30.0, 90.0] {
            let mut f = TemporalFilter::new(0.5);
            f.update(&sh(0.0), Some(0.0));
            let n = (0.5 * fps) as usize;
            let mut out = sh(0.0);
            for k in 1..=n {
                out = f.update(&sh(1.0), Some(k as f64 / fps));
            }
            assert!((out.rgb[0][0] - 0.5).abs() < 1e-5, "{fps} fps: {}", out.rgb[0][0]);
        }
    }

    #[test]
    fn robust_to_bad_time() {
        let mut f = TemporalFilter::new(1.0);
        assert_eq!(f.update(&sh(1.0), Some(10.0)), sh(1.0));
        // No or non-finite timestamp: pass-through, state untouched.
        assert_eq!(f.update(&sh(5.0), None), sh(5.0));
        assert_eq!(f.update(&sh(5.0), Some(f64::NAN)), sh(5.0));
        assert_eq!(f.update(&sh(5.0), Some(f64::INFINITY)), sh(5.0));
        assert_eq!(f.current(), Some(sh(1.0)));
        // Same timestamp: hold.
        assert_eq!(f.update(&sh(3.0), Some(10.0)), sh(1.0));
        // One half-life later: halfway.
        assert!((f.update(&sh(3.0), Some(11.0)).rgb[2][8] - 2.0).abs() < 1e-6);
        // Backwards: reset to the new value.
        assert_eq!(f.update(&sh(7.0), Some(3.0)), sh(7.0));
        // Huge gap: snap.
        assert_eq!(f.update(&sh(-1.0), Some(1e12)), sh(-1.0));
        // Non-finite estimate never enters the state.
        let mut bad = sh(1.0);
        bad.rgb[1][4] = f32::NAN;
        let out = f.update(&bad, Some(1e12 + 0.1));
        assert!(out.is_finite());
        assert_eq!(out, sh(-1.0));
        // Huge values whose blend overflows are replaced by the new estimate.
        let mut g = TemporalFilter::new(1.0);
        g.update(&sh(f32::MAX), Some(0.0));
        let out = g.update(&sh(-f32::MAX), Some(1.0));
        assert!(out.is_finite());
        // Off.
        let mut off = TemporalFilter::new(0.0);
        assert_eq!(off.update(&sh(2.0), Some(0.0)), sh(2.0));
        assert_eq!(off.update(&sh(4.0), Some(0.1)), sh(4.0));
        assert!(!TemporalFilter::new(f32::NAN).enabled());
        f.reset();
        assert_eq!(f.current(), None);
    }
}
