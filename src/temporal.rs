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
//!
//! [`Hysteresis`] then holds the smoothed output still while it only wanders by estimator noise,
//! so that virtual objects do not shimmer in a steady room (its rule is on the type).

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

/// Hysteresis on a (smoothed) estimate: two thresholds on relative changes, measured as
/// `‖a − b‖ / ‖b‖` over the 27 coefficients.
///
/// `Settled --(‖x − held‖ > enter·‖held‖)--> Tracking --(‖x − x_prev‖ < exit·‖x_prev‖)--> Settled`.
/// While settled the output is the held value, so changes up to `enter` never reach the scene;
/// while tracking the output is the input itself, and it settles once the input has (almost)
/// stopped moving: its change per update falls below `exit`. A settled output can therefore sit up
/// to `enter` away from the converged input. `enter = 0` turns it off (the input passes through).
/// Non-finite input is never absorbed. Moved here from the Unity package, which had its own copy.
#[derive(Clone, Debug, Default)]
pub struct Hysteresis {
    enter: f32,
    exit: f32,
    held: Option<ShCoefficients>,
    previous: ShCoefficients,
    tracking: bool,
}

/// `‖a − b‖ / max(‖b‖, 1e-12)` over the 27 coefficients, in f64.
fn relative_change(a: &ShCoefficients, b: &ShCoefficients) -> f64 {
    let (mut diff, mut norm) = (0.0f64, 0.0f64);
    for (x, y) in a.to_packed().iter().zip(b.to_packed()) {
        diff += f64::from(x - y).powi(2);
        norm += f64::from(y).powi(2);
    }
    diff.sqrt() / norm.sqrt().max(1e-12)
}

impl Hysteresis {
    /// Thresholds as validated by the estimator's configuration: finite, `0 ≤ exit ≤ enter`.
    pub fn new(enter: f32, exit: f32) -> Self {
        Hysteresis { enter: enter.max(0.0), exit: exit.clamp(0.0, enter.max(0.0)), ..Default::default() }
    }

    pub fn enabled(&self) -> bool {
        self.enter > 0.0
    }

    /// True while the output follows the input (false: settled, holding still).
    pub fn is_tracking(&self) -> bool {
        self.tracking
    }

    /// Forgets the held value; the next input is taken as is.
    pub fn reset(&mut self) {
        self.held = None;
        self.tracking = false;
    }

    /// Feeds the newest estimate and returns the output (type docs).
    pub fn update(&mut self, x: &ShCoefficients) -> ShCoefficients {
        if !self.enabled() {
            return *x;
        }
        if !x.is_finite() {
            return self.held.unwrap_or(*x);
        }
        let Some(held) = self.held else {
            self.held = Some(*x);
            self.previous = *x;
            self.tracking = false;
            return *x;
        };
        let step = relative_change(x, &self.previous);
        self.previous = *x;
        if !self.tracking {
            if relative_change(x, &held) <= f64::from(self.enter) {
                return held;
            }
            self.tracking = true;
        }
        self.held = Some(*x);
        if step < f64::from(self.exit) {
            self.tracking = false;
        }
        *x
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

    #[test]
    fn hysteresis_holds_still_under_noise_and_follows_a_change() {
        let mut h = Hysteresis::new(0.04, 0.01);
        let base = sh(1.0);
        assert_eq!(h.update(&base), base);
        // 2 % noise either way: the output never moves.
        for k in 0..50 {
            let wobble = if k % 2 == 0 { 1.02 } else { 0.98 };
            assert_eq!(h.update(&base.scale(wobble)), base);
            assert!(!h.is_tracking());
        }
        // A real change (a light switched on: +50 %) is followed at once ...
        let target = base.scale(1.5);
        assert_eq!(h.update(&base.scale(1.2)), base.scale(1.2));
        assert!(h.is_tracking());
        assert_eq!(h.update(&target), target);
        // ... and settles once the input stops moving; then noise is held out again.
        assert_eq!(h.update(&target.scale(1.001)), target.scale(1.001));
        assert!(!h.is_tracking());
        assert_eq!(h.update(&target.scale(1.03)), target.scale(1.001));
        // Non-finite input is never absorbed; reset forgets.
        let mut bad = target;
        bad.rgb[0][0] = f32::NAN;
        assert_eq!(h.update(&bad), target.scale(1.001));
        h.reset();
        assert_eq!(h.update(&base), base);
        // Off: pass-through.
        let mut off = Hysteresis::new(0.0, 0.0);
        assert!(!off.enabled());
        assert_eq!(off.update(&base.scale(1.01)), base.scale(1.01));
    }
}
