//! Step 6 of the probe (module docs of [`super`]): the fused SH from the map and the prior, with
//! the irradiance match that sets how much light the clipped texels hide. The texel rule itself
//! is [`super::radiance::texel_parts`], shared with the radiance field.

use super::clip::{self, HiddenMatch};
use super::map::WEIGHT_FULL;
use super::radiance::{texel_parts, MatchScales};
use super::{PriorFill, WorldProbe};
use crate::colour::luminance;
use crate::sh::{self, ShCoefficients};
use glam::Vec4;

/// Coverage at which the irradiance match reaches its full target: half of the sphere, what a 360°
/// turn at ±20° pitch sees by its middle. Below it the target ramps from 1× the prior, since a
/// map that has seen little is mostly the prior already.
pub const MATCH_RAMP_COVERAGE: f32 = 0.5;

/// The irradiance match's target, in units of the prior. The shipped CNN's single-frame
/// estimates are darker than the truth (median ln scale +0.36 on the turns). Of 1.1–1.5, 1.3
/// and 1.4 were best over all 118 panoramas of `../shared/hdri` (`envlight eval-turns --split
/// all --variants match:X`), and 1.3 the better of the two on the 18 validation panoramas,
/// which the CNN never saw (README "The world probe").
pub const IRRADIANCE_MATCH: f32 = 1.3;

/// Largest multiplier of the hidden light under the irradiance match: 50× the area rule, about the
/// rule's spread (ln sd 1.3, so ±3σ ≈ 50×) on the training turns.
pub(super) const MATCH_SCALE_MAX: f32 = 50.0;

/// Luminous energies `Σ_j Ω_j · lum(value_j)` of one estimate, in map units (module docs,
/// step 6): what the irradiance match scales, exposed for the lab's calibration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProbeEnergies {
    /// The world-averaged prior over the whole sphere.
    pub prior: f32,
    /// The estimate without the hidden light: trusted texels as read, the prior where the map
    /// is not trusted.
    pub read: f32,
    /// What the restoration adds above the reading, before the match's multiplier.
    pub hidden: f32,
    /// Trust-weighted saturated solid angle (steradians).
    pub saturated_sr: f32,
    /// The estimate's own energy, after the match.
    pub estimate: f32,
}

impl WorldProbe {
    /// The fused SH in map units, the coverage, the energies and what the radiance field needs
    /// (module docs, step 6), in one pass over the texels: the SH is linear in the hidden light's
    /// multiplier, so it is kept as the projections of the three parts of every texel
    /// ([`radiance::texel_parts`], the rule the radiance field shares), combined once the
    /// irradiance match has fit the multipliers to them. Only saturated texels pay for the last two.
    pub(super) fn estimate_map_units(&mut self) -> (ShCoefficients, f32, ProbeEnergies, (f32, MatchScales)) {
        self.eval_prior();
        let fill = match self.config.fill {
            PriorFill::MatchSeen => self.match_seen_fill(),
            PriorFill::Plain => 1.0,
        };
        let (cube, map) = (&*self.cube, &self.map);
        let [pr_r, pr_g, pr_b] = &self.prior_radiance;
        let mut sums = EstimateSums::default();
        let unsure = self.config.hidden_match == HiddenMatch::Unsure;
        // Two passes, each coefficient still summed in texel order: every texel's base part,
        // whose sums then stay in registers, and the few saturated texels' other parts.
        let mut base = Projection::default();
        // Slices of one length, so that the loop has no bounds checks.
        let n = cube.len();
        let (pr_r, pr_g, pr_b) = (&pr_r[..n], &pr_g[..n], &pr_b[..n]);
        let (weight, read, omegas, basis) =
            (&map.weight[..n], &map.read[..n], &cube.solid_angle[..n], &cube.basis_integral[..n]);
        for t in 0..n {
            let pr = [pr_r[t], pr_g[t], pr_b[t]];
            let a = trust(weight[t]);
            let omega = omegas[t];
            sums.prior_energy += omega * luminance(pr);
            sums.covered += a * omega;
            // `texel_parts(..).base`: the saturated parts come in the second pass.
            let parts = texel_parts(a, fill, pr, [0.0; 3], read[t], 0.0, 0.0, unsure);
            sums.base_energy += omega * luminance(parts.base);
            base.add(&parts.base, &basis_lanes(&basis[t]));
        }
        let mut proj = [Projection::default(); 3];
        for t in 0..cube.len() {
            if map.clipped[t] <= 0.0 || map.weight[t] <= 0.0 {
                continue;
            }
            let (a, pr) = (trust(map.weight[t]), [pr_r[t], pr_g[t], pr_b[t]]);
            let parts =
                texel_parts(a, fill, pr, map.radiance[t], map.read[t], map.clipped[t], map.far[t], unsure);
            if parts.saturated > 0.0 {
                let (omega, b) = (cube.solid_angle[t], basis_lanes(&cube.basis_integral[t]));
                sums.hidden_energy += omega * luminance(parts.hidden);
                proj[0].add(&parts.hidden, &b);
                sums.saturated += parts.saturated * omega;
                proj[1].add(&parts.spread, &b);
                if parts.far_sr > 0.0 {
                    proj[2].add(&parts.far, &b);
                    sums.far_sr += parts.far_sr * omega;
                }
            }
        }
        sums.base = base.coefficients();
        [sums.hidden, sums.spread, sums.far] = proj.map(|p| p.coefficients());
        let coverage = (sums.covered / (4.0 * std::f32::consts::PI)).clamp(0.0, 1.0);
        let (hidden_scale, per_sr) = self.irradiance_match(&sums, coverage);
        // The extra light goes to the saturated share, or to the share that may be the bright
        // tail when the hidden-light model restored it (clip.rs, `HiddenMatch::Tail`).
        let tail =
            self.learned && matches!(self.config.hidden_match, HiddenMatch::Tail | HiddenMatch::Unsure);
        let (extra, extra_sr) = if tail { (&sums.far, sums.far_sr) } else { (&sums.spread, sums.saturated) };
        let rgb = std::array::from_fn(|c| {
            std::array::from_fn(|i| sums.base[c][i] + hidden_scale * sums.hidden[c][i] + per_sr * extra[c][i])
        });
        let energies = ProbeEnergies {
            prior: sums.prior_energy,
            read: sums.base_energy,
            hidden: sums.hidden_energy,
            saturated_sr: sums.saturated,
            estimate: sums.base_energy + hidden_scale * sums.hidden_energy + per_sr * extra_sr,
        };
        let scales = MatchScales { hidden: hidden_scale, per_sr, tail };
        (ShCoefficients { rgb }, coverage, energies, (fill, scales))
    }

    /// The [`PriorFill::MatchSeen`] factor: the map's luminous energy over the prior's, over
    /// the seen texels (weighted by trust), in [0.25, 4]; 1 without energy on either side.
    pub(super) fn match_seen_fill(&self) -> f32 {
        let (cube, map) = (&*self.cube, &self.map);
        let [pr_r, pr_g, pr_b] = &self.prior_radiance;
        let (mut seen_map, mut seen_prior) = (0.0f32, 0.0f32);
        for t in 0..cube.len() {
            let a = trust(map.weight[t]);
            let omega = cube.solid_angle[t];
            seen_map += a * omega * luminance(map.radiance[t]);
            seen_prior += a * omega * luminance([pr_r[t], pr_g[t], pr_b[t]]);
        }
        if seen_prior > 0.0 && seen_map > 0.0 {
            (seen_map / seen_prior).clamp(0.25, 4.0)
        } else {
            1.0
        }
    }

    /// `max(0, prior(ω_t))` of every texel into `prior_radiance`, one plane per channel: the
    /// basis is stored by function ([`CubeMap::basis_planes`]), so the loop over the texels
    /// vectorises. Each sum runs over `i` in order, as a per-texel dot product would.
    pub(super) fn eval_prior(&mut self) {
        let p = &self.prior.rgb;
        let n = self.cube.len();
        let y: [&[f32]; 9] = std::array::from_fn(|i| &self.cube.basis_planes[i][..n]);
        let [r, g, b] = &mut self.prior_radiance;
        let (r, g, b) = (&mut r[..n], &mut g[..n], &mut b[..n]);
        for t in 0..n {
            let mut s = [p[0][0] * y[0][t], p[1][0] * y[0][t], p[2][0] * y[0][t]];
            for i in 1..9 {
                for c in 0..3 {
                    s[c] += p[c][i] * y[i][t];
                }
            }
            (r[t], g[t], b[t]) = (s[0].max(0.0), s[1].max(0.0), s[2].max(0.0));
        }
    }

    /// The irradiance match (module docs, step 6): the multiplier of the hidden light and, for
    /// a map with saturated texels but nothing restored (clipped pixels taken as read), the
    /// luminance per steradian of saturated share to add. Either is the least-squares
    /// coefficient `k` of `base + k·extra ≈ target·prior` in irradiance: `k = ⟨extra, target·prior
    /// − base⟩ / ⟨extra, extra⟩`, at least 0. `(1, 0)` when off.
    pub(super) fn irradiance_match(&self, sums: &EstimateSums, coverage: f32) -> (f32, f32) {
        let beta = self.config.irradiance_match;
        let given = self.learned && self.config.hidden_match == HiddenMatch::None;
        if beta <= 0.0 || self.clip_given || given || sums.saturated <= 0.0 || sums.prior_energy <= 0.0 {
            return (1.0, 0.0);
        }
        let target = 1.0 + (beta - 1.0) * (coverage / MATCH_RAMP_COVERAGE).min(1.0);
        let mut gap = self.prior.scale(target).sub(&ShCoefficients { rgb: sums.base });
        let fit = |extra: &[[f32; 9]; 3], gap: &ShCoefficients, range: (f32, f32)| {
            let norm = sh::irradiance_inner(extra, extra);
            if norm > 0.0 {
                ((sh::irradiance_inner(extra, &gap.rgb) / norm) as f32).clamp(range.0, range.1)
            } else {
                0.0
            }
        };
        match self.config.hidden_match {
            // The model's estimate stands (the gap is what remains beyond it); the extra light
            // goes where the bright tail may be (added: at least 0) or rescales the uncertain
            // part of the estimate (between none of it and 50×).
            HiddenMatch::Tail | HiddenMatch::Unsure if self.learned => {
                gap = gap.sub(&ShCoefficients { rgb: sums.hidden });
                let range = if self.config.hidden_match == HiddenMatch::Tail {
                    (0.0, clip::R_MAX)
                } else {
                    (-1.0, MATCH_SCALE_MAX - 1.0)
                };
                return (1.0, if sums.far_sr > 0.0 { fit(&sums.far, &gap, range) } else { 0.0 });
            }
            _ => {}
        }
        if sums.hidden_energy > 0.0 {
            (fit(&sums.hidden, &gap, (0.0, MATCH_SCALE_MAX)), 0.0)
        } else {
            (1.0, fit(&sums.spread, &gap, (0.0, clip::R_MAX)))
        }
    }
}

/// The running sums of one estimate (map units): SH projections `Σ_j weight_j · value_j ·
/// ∫_j Y_i dω` and luminous energies `Σ_j weight_j · lum(value_j) · Ω_j`.
#[derive(Default)]
pub(super) struct EstimateSums {
    /// Every texel with saturated ones at their reading, the prior where the map is not
    /// trusted: `α_j · read_j + (1 − α_j) · fill · prior_j`.
    pub(super) base: [[f32; 9]; 3],
    pub(super) base_energy: f32,
    /// What the restoration adds above the reading, `α_j · (L_j − read_j)`.
    pub(super) hidden: [[f32; 9]; 3],
    pub(super) hidden_energy: f32,
    /// Saturated share in the texels' own colour, `α_j · clipped_j · colour_j`, and its solid angle.
    pub(super) spread: [[f32; 9]; 3],
    pub(super) saturated: f32,
    /// The share that may be the bright tail in the texels' colour, `α_j · far_j · colour_j`,
    /// and its solid angle ([`HiddenMatch::Tail`]); or the uncertain part of the hidden light,
    /// `α_j · u_j · (L_j − read_j)`, and its luminous energy ([`HiddenMatch::Unsure`]).
    pub(super) far: [[f32; 9]; 3],
    pub(super) far_sr: f32,
    pub(super) prior_energy: f32,
    pub(super) covered: f32,
}

/// `acc += value ⊗ basis_integral` (the reference [`Projection`] is checked against).
#[cfg(test)]
pub(super) fn add_projection(acc: &mut [[f32; 9]; 3], value: &[f32; 3], b: &[f32; 9]) {
    for c in 0..3 {
        for i in 0..9 {
            acc[c][i] += value[c] * b[i];
        }
    }
}

/// A texel's 9 basis integrals in 4-wide lanes (the last 3 lanes zero), for [`Projection`].
#[inline(always)]
fn basis_lanes(b: &[f32; 9]) -> [Vec4; 3] {
    [Vec4::from_slice(&b[0..4]), Vec4::from_slice(&b[4..8]), Vec4::new(b[8], 0.0, 0.0, 0.0)]
}

/// [`add_projection`]'s sums held in 4-wide lanes: every lane is one coefficient's running sum,
/// added in the same texel order with the same multiply and add, so the result is bit for bit
/// [`add_projection`]'s (a test checks it), at a third of the instructions: the estimate runs on
/// every frame, over every texel.
#[derive(Clone, Copy, Default)]
struct Projection([[Vec4; 3]; 3]);

impl Projection {
    #[inline(always)]
    fn add(&mut self, value: &[f32; 3], b: &[Vec4; 3]) {
        for (acc, &v) in self.0.iter_mut().zip(value) {
            let v = Vec4::splat(v);
            for (a, &bk) in acc.iter_mut().zip(b) {
                *a += v * bk;
            }
        }
    }

    fn coefficients(&self) -> [[f32; 9]; 3] {
        self.0.map(|[l0, l1, l2]| {
            let (l0, l1) = (l0.to_array(), l1.to_array());
            [l0[0], l0[1], l0[2], l0[3], l1[0], l1[1], l1[2], l1[3], l2.x]
        })
    }
}

/// How far a texel of weight `w` is trusted over the prior: `α = min(1, w / WEIGHT_FULL)`.
#[inline]
pub(super) fn trust(w: f32) -> f32 {
    (w / WEIGHT_FULL).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_projection_is_bit_for_bit_the_scalar_one() {
        let cube = crate::probe::geometry::CubeMap::new(8);
        let mut scalar = [[0.0f32; 9]; 3];
        let mut lanes = Projection::default();
        let mut seed = 0x9E37_79B9_u32;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            (seed as f32 / u32::MAX as f32) * 3.0 - 0.5
        };
        for b in &cube.basis_integral {
            let v = [next(), next(), next()];
            add_projection(&mut scalar, &v, b);
            lanes.add(&v, &basis_lanes(b));
        }
        let got = lanes.coefficients();
        for c in 0..3 {
            for i in 0..9 {
                assert_eq!(got[c][i].to_bits(), scalar[c][i].to_bits(), "coefficient [{c}][{i}]");
            }
        }
    }
}
