//! The probe's radiance in every direction (issue #26): the one rule that gives a texel its
//! radiance, shared by the SH estimate and by reflections, and the interpolated field that
//! [`WorldProbe::radiance_field`] hands to the radiance query and to the engine cube map
//! ([`super::cubemap`]).
//!
//! # One rule per texel (the probe's module docs, step 6)
//! Texel `j`, trusted `α_j = min(1, w_j / WEIGHT_FULL)`, holds in map units
//! `L_j = base_j + k_h · hidden_j + k_s · spread_j` (`texel_parts`):
//! * `base_j = (1 − α_j) · fill · max(0, prior(ω_j)) + α_j · read_j`: the prior where the map has
//!   not seen, the reading (clipped pixels as read) where it has;
//! * `hidden_j = α_j · max(0, restored_j − read_j)`: the light clipping hid, where the
//!   restoration put it;
//! * `spread_j = α_j · clipped_j · colour_j`: the saturated share in the texel's own colour
//!   (luminance 1), for a map with nothing restored;
//! * `far_j`: what takes `spread_j`'s place under `HiddenMatch::Tail` and `Unsure` once the
//!   hidden-light model restored the texel ([`super::clip::HiddenMatch`]): the share that may be
//!   the bright tail, `α_j · far_j · colour_j`, or the uncertain part of the hidden light,
//!   `u_j · hidden_j` with `u_j = min(1, far_j / clipped_j)`.
//!
//! The SH estimate projects the three parts onto the basis and fits the irradiance match's
//! multipliers `k_h`, `k_s` ([`MatchScales`]) to those sums; the field combines the same parts
//! with the same multipliers and multiplies by the frame's exposure and white balance
//! (`e · w_c`). So the probe's SH
//! estimate is exactly `e · Σ_j L_j ∫_j Y_i dω` over the field's texels (tested), before the
//! estimator's deringing.
//!
//! # The field
//! Linear radiance in the units of the last frame the probe fused (the SH contract's: 1.0 = what
//! that frame shows as full white). Every part is ≥ 0 and so are the multipliers, so no value is
//! negative; a non-finite one (which the estimate's finiteness check already rules out) would
//! read as 0.
//!
//! Between texel centres the field is **bilinear on each face's texel grid**, across face edges
//! too: each face is padded with a one-texel border taken from its neighbours (the texel that a
//! border cell's centre, on the face plane extended past the edge, falls in), and each corner cell
//! is the mean of its two border neighbours. At an edge both faces then weigh the same two texels
//! equally, so the field has no seam. [`Interpolation::Nearest`] reads the texel itself (the map's
//! 5.6° blocks), for comparison (README, "Reflections").
//!
//! The field is rebuilt lazily, on the first read after an update, so the SH path pays nothing
//! for it: one pass over the texels and their padding, no allocation.

use glam::Vec3;

use super::estimate::trust;
use super::geometry::{face_coords, texel_of_dir, FACE_AXES};
use super::map::RadianceMap;
use super::WorldProbe;
use crate::colour::luminance;
use crate::error::Error;

/// The most directions one radiance query takes (2²⁴: a 4096 × 2048 panorama, 192 MiB of
/// directions). The query allocates nothing per direction; the bound keeps one call, which holds
/// the probe's lock, under a second or so.
pub const MAX_DIRECTIONS: usize = 1 << 24;

/// How the field is read between texel centres (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Interpolation {
    /// Bilinear on the cube, across face edges (the library's).
    #[default]
    Bilinear,
    /// The texel the direction falls in.
    Nearest,
}

/// The irradiance match's two multipliers of one estimate (the probe's module docs, step 6):
/// of the hidden light, and of the saturated share when nothing was restored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatchScales {
    pub hidden: f32,
    pub per_sr: f32,
    /// `per_sr` multiplies `far` instead of `spread` (the tail modes, module docs).
    pub tail: bool,
}

/// One texel's radiance in three parts, map units (module docs).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct TexelParts {
    pub base: [f32; 3],
    pub hidden: [f32; 3],
    pub spread: [f32; 3],
    /// `α_j · clipped_j`, the trusted saturated share; 0 when `hidden` and `spread` are 0.
    pub saturated: f32,
    pub far: [f32; 3],
    /// `far`'s solid-angle weight (`α_j · far_j`) or luminance (`Unsure`), for the match's sums.
    pub far_sr: f32,
}

impl TexelParts {
    /// The texel's radiance under the irradiance match's multipliers `k`.
    #[inline(always)]
    pub fn radiance(&self, k: MatchScales) -> [f32; 3] {
        let extra = if k.tail { &self.far } else { &self.spread };
        std::array::from_fn(|c| self.base[c] + k.hidden * self.hidden[c] + k.per_sr * extra[c])
    }
}

/// The parts of a texel of trust `a` (module docs): `prior` = `max(0, prior(ω))`, `restored` /
/// `read` / `clipped` / `far` = the map's texel state, `fill` = the unseen-texel fill factor,
/// `unsure` = the match is `HiddenMatch::Unsure`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn texel_parts(
    a: f32,
    fill: f32,
    prior: [f32; 3],
    restored: [f32; 3],
    read: [f32; 3],
    clipped: f32,
    far: f32,
    unsure: bool,
) -> TexelParts {
    let mut parts = TexelParts {
        base: std::array::from_fn(|c| (1.0 - a) * fill * prior[c] + a * read[c]),
        ..TexelParts::default()
    };
    let share = a * clipped;
    if share > 0.0 {
        parts.hidden = std::array::from_fn(|c| a * (restored[c] - read[c]).max(0.0));
        let y = luminance(restored);
        let colour = if y > 0.0 { restored.map(|v| v / y) } else { [1.0; 3] };
        parts.spread = colour.map(|v| share * v);
        parts.saturated = share;
        let f = a * far;
        if f > 0.0 && unsure {
            let u = (far / clipped).min(1.0);
            parts.far = parts.hidden.map(|v| u * v);
            parts.far_sr = luminance(parts.far);
        } else if f > 0.0 {
            parts.far = colour.map(|v| f * v);
            parts.far_sr = f;
        }
    }
    parts
}

/// What the field of one estimate needs besides the map: the exposure and white balance (frame
/// units per map unit), the unseen-texel fill and the irradiance match's multipliers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FieldInputs {
    /// Frame units per map unit, per channel: exposure × white balance.
    pub gains: [f32; 3],
    pub fill: f32,
    pub scales: MatchScales,
    /// The match is `HiddenMatch::Unsure` (`texel_parts`).
    pub unsure: bool,
}

/// A padded cell that is a face corner: the mean of its two border neighbours.
const CORNER: u32 = u32::MAX;

/// A cube of `n × n` faces with a one-texel border borrowed from the adjacent faces (module
/// docs), for interpolation across face edges: cell `(i, j)` of face `f` (`i, j ∈ 0..n+2`) is
/// texel `(i − 1, j − 1)` inside the face; `cells` hold `6 (n + 2)²` values, face-major, row `j`
/// then column `i`, in the probe's texel order ([`super::geometry`]).
#[derive(Clone, Debug)]
pub struct PaddedCube {
    n: usize,
    /// The texel each cell copies (`CORNER` for a face's four corners).
    source: Vec<u32>,
}

impl PaddedCube {
    /// The padding of a cube of `n × n` faces (`1 ≤ n`, `6 n² < 2²²`).
    pub fn new(n: usize) -> Self {
        let m = n + 2;
        let step = 2.0 / n as f32;
        let mut source = Vec::with_capacity(6 * m * m);
        for (f, axes) in FACE_AXES.iter().enumerate() {
            let [a, u, v] = axes.map(Vec3::from_array);
            for j in 0..m {
                for i in 0..m {
                    let (edge_i, edge_j) = (i == 0 || i == m - 1, j == 0 || j == m - 1);
                    source.push(match (edge_i, edge_j) {
                        (true, true) => CORNER,
                        (false, false) => ((f * n + j - 1) * n + i - 1) as u32,
                        _ => {
                            // The cell's centre on the face plane, past the edge.
                            let s = -1.0 + (i as f32 - 0.5) * step;
                            let t = -1.0 + (j as f32 - 0.5) * step;
                            texel_of_dir(n, a + s * u + t * v) as u32
                        }
                    });
                }
            }
        }
        PaddedCube { n, source }
    }

    /// Texels per face side.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Fills `cells` (resized to `6 (n + 2)²`; no allocation once it has been) from the cube's
    /// texels.
    pub fn pad(&self, texels: &[[f32; 3]], cells: &mut Vec<[f32; 3]>) {
        let m = self.n + 2;
        cells.resize(self.source.len(), [0.0; 3]);
        for (cell, &s) in cells.iter_mut().zip(&self.source) {
            if s != CORNER {
                *cell = texels[s as usize];
            }
        }
        let mean = |a: [f32; 3], b: [f32; 3]| std::array::from_fn(|c| 0.5 * (a[c] + b[c]));
        for f in 0..6 {
            let at = |i: usize, j: usize| (f * m + j) * m + i;
            for (i, j, di, dj) in
                [(0, 0, 1, 1), (m - 1, 0, m - 2, 1), (0, m - 1, 1, m - 2), (m - 1, m - 1, m - 2, m - 2)]
            {
                cells[at(i, j)] = mean(cells[at(di, j)], cells[at(i, dj)]);
            }
        }
    }

    /// The four padded cells and weights of the bilinear value at position `(s, t) ∈ [−1, 1]²`
    /// of face `face` (module docs).
    #[inline]
    pub fn bilinear_taps(&self, face: usize, s: f32, t: f32) -> [(u32, f32); 4] {
        let (n, m) = (self.n as f32, self.n + 2);
        // Padded cell i has its centre at i (texel i − 1's centre, (s + 1) n / 2 = i − ½).
        let (x, y) = ((s + 1.0) * 0.5 * n + 0.5, (t + 1.0) * 0.5 * n + 0.5);
        let (x0, y0) = (x.floor().clamp(0.0, n), y.floor().clamp(0.0, n));
        let (fx, fy) = (x - x0, y - y0);
        let base = ((face * m + y0 as usize) * m + x0 as usize) as u32;
        let m = m as u32;
        [
            (base, (1.0 - fx) * (1.0 - fy)),
            (base + 1, fx * (1.0 - fy)),
            (base + m, (1.0 - fx) * fy),
            (base + m + 1, fx * fy),
        ]
    }

    /// The bilinear value at position `(s, t) ∈ [−1, 1]²` of face `face` from padded `cells`.
    #[inline]
    pub fn bilinear(&self, cells: &[[f32; 3]], face: usize, s: f32, t: f32) -> [f32; 3] {
        let mut v = [0.0f32; 3];
        for (i, w) in self.bilinear_taps(face, s, t) {
            let x = cells[i as usize];
            for c in 0..3 {
                v[c] += w * x[c];
            }
        }
        v
    }
}

/// The probe's radiance field (module docs): per texel and padded, in frame units.
#[derive(Clone, Debug)]
pub struct RadianceField {
    padding: PaddedCube,
    texels: Vec<[f32; 3]>,
    cells: Vec<[f32; 3]>,
    /// The inputs of the last estimate; `None` before the first one after a reset.
    inputs: Option<FieldInputs>,
    /// `texels` and `cells` hold the field of `inputs`.
    fresh: bool,
}

impl RadianceField {
    /// The field of a cube of `n × n` faces; every buffer is allocated here.
    pub(super) fn new(n: usize) -> Self {
        let padding = PaddedCube::new(n);
        let cells = vec![[0.0; 3]; padding.source.len()];
        RadianceField { texels: vec![[0.0; 3]; 6 * n * n], cells, padding, inputs: None, fresh: false }
    }

    /// Texels per face side.
    pub fn n(&self) -> usize {
        self.padding.n
    }

    /// The radiance of every texel, frame units, in the probe's texel order
    /// ([`super::geometry`]).
    pub fn texels(&self) -> &[[f32; 3]] {
        &self.texels
    }

    /// The padding of the field's cube and the padded cells (for resampling).
    pub(super) fn padding(&self) -> &PaddedCube {
        &self.padding
    }
    pub(super) fn cells(&self) -> &[[f32; 3]] {
        &self.cells
    }

    /// The radiance arriving from direction `d` (any non-zero length, finite), frame units.
    #[inline]
    pub fn sample(&self, d: Vec3, interpolation: Interpolation) -> [f32; 3] {
        match interpolation {
            Interpolation::Nearest => self.texels[texel_of_dir(self.padding.n, d)],
            Interpolation::Bilinear => {
                let (face, s, t) = face_coords(d);
                self.padding.bilinear(&self.cells, face, s, t)
            }
        }
    }

    /// A field of the given texels (frame units), for the cube map's tests.
    #[cfg(test)]
    pub(super) fn set_texels_for_tests(&mut self, texels: Vec<[f32; 3]>) {
        self.texels = texels;
        self.padding.pad(&self.texels, &mut self.cells);
        self.inputs = Some(FieldInputs {
            gains: [1.0; 3],
            fill: 1.0,
            scales: MatchScales { hidden: 1.0, per_sr: 0.0, tail: false },
            unsure: false,
        });
        self.fresh = true;
    }

    /// Forgets the estimate (a reset): the field is unavailable until the next one.
    pub(super) fn clear(&mut self) {
        self.inputs = None;
        self.fresh = false;
    }

    /// A new estimate: the field is rebuilt on its next read.
    pub(super) fn note_estimate(&mut self, inputs: FieldInputs) {
        self.inputs = Some(inputs);
        self.fresh = false;
    }
}

/// Checks one caller direction of a radiance query: finite (`NonFinite`) and of non-zero length
/// (`InvalidArgument`).
pub fn check_direction(d: [f32; 3], index: usize) -> Result<Vec3, Error> {
    let v = Vec3::from_array(d);
    if !v.is_finite() {
        return Err(Error::non_finite(&format!("direction {index}")));
    }
    if v == Vec3::ZERO {
        return Err(Error::invalid_argument(format!("direction {index} has zero length")));
    }
    Ok(v)
}

/// Texel `t`'s radiance in frame units (module docs), never negative or non-finite.
#[inline]
fn texel_value(map: &RadianceMap, prior: &[Vec<f32>; 3], t: usize, inputs: &FieldInputs) -> [f32; 3] {
    let pr = [prior[0][t], prior[1][t], prior[2][t]];
    let parts = texel_parts(
        trust(map.weight[t]),
        inputs.fill,
        pr,
        map.radiance[t],
        map.read[t],
        map.clipped[t],
        map.far[t],
        inputs.unsure,
    );
    let l = parts.radiance(inputs.scales);
    std::array::from_fn(|c| {
        let v = l[c] * inputs.gains[c];
        if v.is_finite() {
            v.max(0.0)
        } else {
            0.0
        }
    })
}

impl WorldProbe {
    /// The radiance field after the last update (module docs), rebuilt here when stale.
    /// `NoProbe` when nothing was fused since the probe was built or reset.
    pub fn radiance_field(&mut self) -> Result<&RadianceField, Error> {
        let field = &mut self.field;
        let Some(inputs) = field.inputs else {
            return Err(Error::no_probe(
                "no frame with an orientation since the estimator was created or reset",
            ));
        };
        if !field.fresh {
            for (t, v) in field.texels.iter_mut().enumerate() {
                *v = texel_value(&self.map, &self.prior_radiance, t, &inputs);
            }
            field.padding.pad(&field.texels, &mut field.cells);
            field.fresh = true;
        }
        Ok(field)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::probe::geometry::CubeMap;

    #[test]
    fn padded_borders_are_the_neighbouring_faces_texels() {
        let n = 8;
        let pad = PaddedCube::new(n);
        let cube = CubeMap::new(n);
        // A field that is a smooth function of direction: every border cell holds the value of a
        // texel whose centre is within one texel of the cell's extended position.
        let texels: Vec<[f32; 3]> = cube.direction.iter().map(|d| [d.x, d.y, d.z]).collect();
        let mut cells = Vec::new();
        pad.pad(&texels, &mut cells);
        assert_eq!(cells.len(), 6 * (n + 2) * (n + 2));
        let step = 2.0 / n as f32;
        for (f, axes) in FACE_AXES.iter().enumerate() {
            let [a, u, v] = axes.map(Vec3::from_array);
            for j in 0..n + 2 {
                for i in 0..n + 2 {
                    let want =
                        (a + (-1.0 + (i as f32 - 0.5) * step) * u + (-1.0 + (j as f32 - 0.5) * step) * v)
                            .normalize();
                    let got = Vec3::from_array(cells[(f * (n + 2) + j) * (n + 2) + i]);
                    let corner = (i == 0 || i == n + 1) && (j == 0 || j == n + 1);
                    let tol = if corner { 0.35 } else { 0.2 };
                    assert!(
                        got.normalize().dot(want) > 1.0 - tol,
                        "face {f} cell ({i}, {j}): {got:?} vs {want:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn bilinear_reads_texel_centres_exactly_and_is_continuous_across_edges() {
        let n = 16;
        let pad = PaddedCube::new(n);
        let cube = CubeMap::new(n);
        let texels: Vec<[f32; 3]> = (0..cube.len()).map(|t| [t as f32, (t % 7) as f32, 1.0]).collect();
        let mut cells = Vec::new();
        pad.pad(&texels, &mut cells);
        for (t, d) in cube.direction.iter().enumerate() {
            let (f, s, tt) = face_coords(*d);
            let v = pad.bilinear(&cells, f, s, tt);
            for c in 0..3 {
                assert!((v[c] - texels[t][c]).abs() < 1e-3 * (1.0 + texels[t][c].abs()), "texel {t}: {v:?}");
            }
        }
        // Walk across every face edge: the value moves by less than the texel step either side.
        let smooth: Vec<[f32; 3]> =
            cube.direction.iter().map(|d| [d.x + 2.0, d.y + 2.0, d.z + 2.0]).collect();
        pad.pad(&smooth, &mut cells);
        let mut worst = 0.0f32;
        for k in 0..4000 {
            let phi = k as f32 * 0.0123;
            let d0 = Vec3::new(phi.cos(), (0.7 * phi).sin(), phi.sin()).normalize();
            let d1 = (d0 + Vec3::new(1e-4, -2e-4, 1e-4)).normalize();
            let sample = |d: Vec3| {
                let (f, s, t) = face_coords(d);
                Vec3::from_array(pad.bilinear(&cells, f, s, t))
            };
            worst = worst.max((sample(d0) - sample(d1)).length());
        }
        assert!(worst < 0.01, "largest jump {worst} over 2e-4 rad");
    }
}
