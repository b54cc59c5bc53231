//! Engine cube maps of the probe's radiance (issue #26): the radiance field ([`super::radiance`])
//! as a world-space cube map in Unity's face order and orientation, with a GGX-prefiltered mip
//! chain for glossy reflections, written into a caller's buffer ([`CubemapWriter`]).
//!
//! # Layout (what `envlight_estimator_cubemap` writes)
//! * Faces in the order +X, −X, +Y, −Y, +Z, −Z: Unity's `CubemapFace` 0..5, also the D3D, Vulkan
//!   and OpenGL order. World axes are Unity's (+x right, +y up, +z forward).
//! * Face `f` of size `s`: rows from the top, texels from the left; texel (column `i`, row `j`)
//!   looks along `major_f + u·U_f + v·V_f` with `u = 2(i + ½)/s − 1`, `v = 2(j + ½)/s − 1` and
//!   ([`UNITY_FACES`]) +X: (+x, −z, −y), −X: (−x, +z, −y), +Y: (+y, +x, +z), −Y: (−y, +x, −z),
//!   +Z: (+z, +x, −y), −Z: (−z, −x, −y). This is the D3D convention GPUs sample cube maps in, as
//!   Unity's render pipelines state it (`CUBEMAP_FACE_BASIS_MAPPING`,
//!   `com.unity.render-pipelines.core/ShaderLibrary/Sampling/Sampling.hlsl`); the first row a
//!   face's data holds is its top.
//! * Mip levels from 0 (`s = face_size`) to `mip_count − 1` (`s = face_size >> m`); level `m`,
//!   face `f` starts at texel `Σ_{m' < m} 6 s_{m'}² + f s_m²` ([`CubemapSpec::face_offset`]), which
//!   is the `sourceDataStartIndex / 4` of Unity's `Cubemap.SetPixelData(data, m, face, ...)`.
//! * Texels R, G, B, A (A = 1) of linear radiance in the probe's frame units, as 16-bit
//!   (`RGBAHalf`, values above 65504 clamped to it) or 32-bit floats, native byte order.
//!
//! The probe's own faces have the same axes, with `v` up instead of down (`u_probe = u`,
//! `v_probe = −v` on every face), so a face is the probe's face with its rows flipped.
//!
//! # The mip chain
//! Level `m` is the radiance prefiltered for GGX of perceptual roughness `r_m`, the roughness that
//! Unity's shaders read from that level: the inverse of `mip = 6 r (1.7 − 0.7 r)`
//! (`MipmapLevelToPerceptualRoughness`, `UNITY_SPECCUBE_LOD_STEPS = 6`, in
//! `com.unity.render-pipelines.core/ShaderLibrary/ImageBasedLighting.hlsl`, used by Built-in and
//! URP alike), `α_m = r_m²`: r = 0, 0.100, 0.215, 0.342, 0.492, 0.681, 1 for levels 0..6 and 1
//! beyond ([`mip_roughness`]). Prefiltered, as in the split-sum approximation with `n = v = r`
//! (Karis 2013): `L_m(ω) = ∫ L(l) D(h; α_m) (ω·l)₊ dl / ∫ D(h; α_m) (ω·l)₊ dl`, `h = (ω + l)/|ω + l|`,
//! `L` the bilinear field.
//! * Level 0 (the mirror) is the field itself, bilinear.
//! * The others are computed at `min(s, n)` texels a face and resampled to `s` bilinearly. A lobe at
//!   least two cells of an 8²-a-face box-filtered pyramid level wide at half maximum (half width
//!   `1.287 α`: levels 5 and 6) is integrated over that level's cells by the point rule with the
//!   exact kernel; a narrower one by filtered importance sampling (Křivánek & Colbert 2008):
//!   [`FIS_SAMPLES`] Hammersley samples of the lobe, each weighted by `ω·l` and read at the
//!   pyramid level whose cell matches its solid angle plus one (`½ log₂(Ω_sample / Ω_texel) + 1`,
//!   interpolated between two levels; level 0 is the bilinear field).
//! * Against brute-force quadrature of the integral (a room with a lamp 50 × brighter than its
//!   walls, 11° across), the 32² chain's levels 1–5 are within 1.8%, 2.7%, 6.2%, 7.7% and 0.5%
//!   (nrmse over the level's texels), and 2–15% for a lamp of 6° (tests).
//!
//! # Cost
//! The sample tables are built when the spec (face size, mip count) or the probe's resolution
//! changes, and every scratch buffer then; a call with the same spec allocates nothing. A call
//! is separable bilinear resampling of the field for the narrow levels, the table sums for the wide
//! ones, and the format conversion (README, "Reflections", for the measured cost).

use glam::Vec3;
use half::slice::HalfFloatSliceExt;

use super::geometry::{face_coords, plane_rect_solid_angle, texel_of_dir, FACE_AXES};
use super::radiance::{PaddedCube, RadianceField};
use crate::c_enum::{c_enum, CEnum};
use crate::error::Error;

c_enum! {
    /// Texel formats of `envlight_estimator_cubemap`: R, G, B, A (A = 1) of linear radiance per
    /// texel, native byte order.
    pub enum CubemapFormat: u32, c_field "envlight_estimator_cubemap format", prefix "ENVLIGHT_CUBEMAP_" {
        /// IEEE 754 half floats, 8 bytes a texel (Unity `TextureFormat.RGBAHalf`); values above 65504 are clamped to it.
        Rgba16F = 0, "RGBA16F";
        /// 32-bit floats, 16 bytes a texel (Unity `TextureFormat.RGBAFloat`).
        Rgba32F = 1, "RGBA32F";
    }
}

impl CubemapFormat {
    /// Bytes per texel.
    pub fn texel_bytes(self) -> usize {
        match self {
            CubemapFormat::Rgba16F => 8,
            CubemapFormat::Rgba32F => 16,
        }
    }

    /// The format for a value a C caller passed (`InvalidArgument` otherwise).
    pub fn from_c_value(code: u32) -> Result<Self, Error> {
        Ok(<Self as CEnum>::from_c(code.into())?)
    }
}

/// Largest face size: 256 (6 × 256² texels at level 0, 6 MiB in half floats).
pub const MAX_FACE_SIZE: u32 = 256;
/// The face size the library suggests (and its cost is measured at): 32, six levels, twice the
/// probe's resolution at level 0. Unity's shaders read levels up to 6 (roughness 1), which only
/// 64 and larger hold; with 32 they read level 5 (roughness 0.68) for anything rougher
/// (README, "Reflections").
pub const DEFAULT_FACE_SIZE: u32 = 32;
/// Unity's `UNITY_SPECCUBE_LOD_STEPS`: the mip level its shaders read at roughness 1.
pub const LOD_STEPS: u32 = 6;
/// GGX samples per texel of a filtered level (tests bound the error they leave).
pub const FIS_SAMPLES: u32 = 64;
/// Pyramid levels added to the one whose texel matches a sample's solid angle.
const LOD_BIAS: f32 = 1.0;
/// Most pyramid cells a level is integrated over directly (`6 × 8²`).
const DENSE_CELLS: usize = 384;
/// Half width at half maximum of the reflected GGX lobe in radians per unit α (`2 · 0.6436`:
/// `D` falls to half where `sin²θ_h = (√2 − 1) α² / (1 − α²)`, and `l` is at twice `h`'s angle).
const LOBE_HALF_WIDTH: f32 = 1.287;

/// The perceptual roughness Unity's shaders read from mip level `level` (module docs).
pub fn mip_roughness(level: u32) -> f32 {
    let x = (level as f32 / LOD_STEPS as f32).min(1.0);
    (1.7 / 1.4 - (2.89 / 1.96 - (2.8 / 1.96) * x).max(0.0).sqrt()).clamp(0.0, 1.0)
}

/// `(major, U, V)` of the six faces in the engine layout (module docs).
pub const UNITY_FACES: [[[f32; 3]; 3]; 6] = [
    [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]],
    [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]],
    [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
    [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]],
    [[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]],
];

/// A cube map to write: face size, mip levels and format, checked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CubemapSpec {
    pub face_size: u32,
    pub mip_count: u32,
    pub format: CubemapFormat,
}

impl CubemapSpec {
    /// `face_size`: a power of two in `1..=MAX_FACE_SIZE` (`InvalidSize`); `mip_count`: 0 for the
    /// full chain down to 1 × 1, else `1..=log₂(face_size) + 1` (`InvalidArgument`).
    pub fn new(face_size: u32, mip_count: u32, format: CubemapFormat) -> Result<Self, Error> {
        if !face_size.is_power_of_two() || face_size > MAX_FACE_SIZE {
            return Err(Error::invalid_size(format!(
                "cube-map face size {face_size}: must be a power of two in 1..={MAX_FACE_SIZE}"
            )));
        }
        let full = face_size.trailing_zeros() + 1;
        let mip_count = if mip_count == 0 { full } else { mip_count };
        if mip_count > full {
            return Err(Error::invalid_argument(format!(
                "mip_count {mip_count}: a face of {face_size} has at most {full} levels (0 = all)"
            )));
        }
        Ok(CubemapSpec { face_size, mip_count, format })
    }

    /// Face size of level `m`.
    pub fn level_size(&self, m: u32) -> usize {
        (self.face_size >> m).max(1) as usize
    }

    /// The first texel of face `face` of level `m` in the buffer (module docs).
    pub fn face_offset(&self, m: u32, face: usize) -> usize {
        (0..m).map(|l| 6 * self.level_size(l).pow(2)).sum::<usize>() + face * self.level_size(m).pow(2)
    }

    /// Texels in the whole buffer.
    pub fn texel_count(&self) -> usize {
        self.face_offset(self.mip_count, 0)
    }

    /// Bytes of the whole buffer.
    pub fn byte_len(&self) -> usize {
        self.texel_count() * self.format.texel_bytes()
    }
}

/// The sources a filtered level reads: the box-filtered pyramid of the probe's texels, level `ℓ`
/// with `n >> ℓ` texels a face (probe order; level 0 is the texels), each cell above level 0 the
/// solid-angle-weighted mean of its four children.
#[derive(Clone, Debug)]
struct Pyramid {
    n: usize,
    /// The field's padding: its cells follow the pyramid in the sources.
    padding: PaddedCube,
    /// Where level `ℓ` starts in the sources.
    offsets: Vec<usize>,
    /// Per cell of levels ≥ 1, in order: its children's source indices and weights.
    children: Vec<[(u32, f32); 4]>,
}

impl Pyramid {
    fn new(n: usize) -> Self {
        let levels = n.trailing_zeros() as usize + 1;
        let mut offsets = vec![0usize];
        for l in 0..levels {
            offsets.push(offsets[l] + 6 * (n >> l).pow(2));
        }
        let mut children = Vec::new();
        for l in 1..levels {
            let (k, fine) = (n >> l, n >> (l - 1));
            let omega = |i: usize, j: usize| {
                let step = 2.0 / fine as f64;
                let (s0, t0) = (-1.0 + i as f64 * step, -1.0 + j as f64 * step);
                plane_rect_solid_angle(s0, s0 + step, t0, t0 + step)
            };
            for f in 0..6 {
                for j in 0..k {
                    for i in 0..k {
                        let kids = [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(di, dj)| (2 * i + di, 2 * j + dj));
                        let total: f64 = kids.iter().map(|&(a, b)| omega(a, b)).sum();
                        children.push(kids.map(|(a, b)| {
                            let index = offsets[l - 1] + (f * fine + b) * fine + a;
                            (index as u32, (omega(a, b) / total) as f32)
                        }));
                    }
                }
            }
        }
        Pyramid { n, padding: PaddedCube::new(n), offsets, children }
    }

    /// Levels, 0 included.
    fn levels(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The pyramid of `field`'s texels, then its padded cells, into `sources`.
    fn build(&self, field: &RadianceField, sources: &mut Vec<[f32; 3]>) {
        let (texels, end) = (field.texels(), self.offsets[self.levels()]);
        sources.resize(end + field.cells().len(), [0.0; 3]);
        sources[..texels.len()].copy_from_slice(texels);
        sources[end..].copy_from_slice(field.cells());
        let first = self.offsets[1];
        for (c, kids) in self.children.iter().enumerate() {
            let mut v = [0.0f32; 3];
            for &(k, w) in kids {
                let x = sources[k as usize];
                for ch in 0..3 {
                    v[ch] += w * x[ch];
                }
            }
            sources[first + c] = v;
        }
    }

    /// The sources that read level `l` in direction `d`, with weights summing to `w`: the field's
    /// bilinear value on level 0 (its padded cells follow the pyramid), the cell `d` falls in above.
    fn taps(&self, l: usize, d: Vec3, w: f32, out: &mut Vec<(u32, f32)>) {
        if l == 0 {
            let (face, s, t) = face_coords(d);
            let padded = self.offsets[self.levels()] as u32;
            out.extend(self.padding.bilinear_taps(face, s, t).map(|(c, b)| (padded + c, w * b)));
        } else {
            out.push(((self.offsets[l] + texel_of_dir(self.n >> l, d)) as u32, w));
        }
    }
}

/// `i`-th of `count` points of the Hammersley set on the unit square.
fn hammersley(i: u32, count: u32) -> (f32, f32) {
    ((i as f32 + 0.5) / count as f32, i.reverse_bits() as f32 / 4_294_967_296.0)
}

/// Unit centre direction of texel `(i, j)` of probe face `f` on a cube of `res × res` faces.
fn probe_texel_direction(f: usize, i: usize, j: usize, res: usize) -> Vec3 {
    let [a, u, v] = FACE_AXES[f].map(Vec3::from_array);
    let step = 2.0 / res as f32;
    (a + (-1.0 + (i as f32 + 0.5) * step) * u + (-1.0 + (j as f32 + 0.5) * step) * v).normalize()
}

/// GGX `D(h)` at `cos² θ_h`, roughness `α`.
fn ggx_d(cos2: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let x = cos2 * (a2 - 1.0) + 1.0;
    a2 / (std::f32::consts::PI * x * x)
}

/// A prefiltered level (module docs): computed at `res` texels a face (probe order) from the
/// pyramid's sources by its table (per texel: the sources read and their weights, summing to 1),
/// then resampled to the level's size.
#[derive(Clone, Debug)]
struct Level {
    /// The padding of the level's `res × res` faces (`res` = `padding.n()`).
    padding: PaddedCube,
    row_start: Vec<u32>,
    source: Vec<u32>,
    weight: Vec<f32>,
}

impl Level {
    /// The table of roughness `alpha` at `res` texels a face over `pyramid`.
    fn new(alpha: f32, res: usize, pyramid: &Pyramid) -> Self {
        // A lobe several pyramid cells wide is integrated over those cells directly (point rule,
        // exact kernel); the narrower ones by filtered importance sampling.
        let half_width = LOBE_HALF_WIDTH * alpha;
        let dense = (0..pyramid.levels()).find(|&l| {
            let k = pyramid.n >> l;
            6 * k * k <= DENSE_CELLS && 2.0 / k as f32 <= half_width / 2.0
        });
        let texel_omega = 4.0 * std::f32::consts::PI / (6 * pyramid.n * pyramid.n) as f32;
        let top = (pyramid.levels() - 1) as f32;
        let mut level = Level {
            padding: PaddedCube::new(res),
            row_start: vec![0],
            source: Vec::new(),
            weight: Vec::new(),
        };
        let mut taps: Vec<(u32, f32)> = Vec::new();
        for f in 0..6 {
            for j in 0..res {
                for i in 0..res {
                    let w = probe_texel_direction(f, i, j, res);
                    let up = if w.z.abs() < 0.999 { Vec3::Z } else { Vec3::X };
                    let t1 = up.cross(w).normalize();
                    let t2 = w.cross(t1);
                    taps.clear();
                    if let Some(l) = dense {
                        let k = pyramid.n >> l;
                        for c in 0..6 * k * k {
                            let (f, j, i) = (c / (k * k), (c / k) % k, c % k);
                            let d = probe_texel_direction(f, i, j, k);
                            let nl = w.dot(d);
                            if nl > 0.0 {
                                let step = 2.0 / k as f64;
                                let (s0, t0) = (-1.0 + i as f64 * step, -1.0 + j as f64 * step);
                                let omega = plane_rect_solid_angle(s0, s0 + step, t0, t0 + step) as f32;
                                let cos2 = w.dot((w + d).normalize()).powi(2);
                                taps.push(((pyramid.offsets[l] + c) as u32, ggx_d(cos2, alpha) * nl * omega));
                            }
                        }
                    }
                    for k in (0..FIS_SAMPLES).filter(|_| dense.is_none()) {
                        let (u1, u2) = hammersley(k, FIS_SAMPLES);
                        let cos2 = ((1.0 - u1) / (1.0 + (alpha * alpha - 1.0) * u1)).clamp(0.0, 1.0);
                        let (cos_h, sin_h) = (cos2.sqrt(), (1.0 - cos2).sqrt());
                        let (sp, cp) = (std::f32::consts::TAU * u2).sin_cos();
                        let h = t1 * (sin_h * cp) + t2 * (sin_h * sp) + w * cos_h;
                        let l = 2.0 * w.dot(h) * h - w;
                        let nl = 2.0 * cos2 - 1.0;
                        if nl <= 0.0 {
                            continue;
                        }
                        // pdf of l = D(h) (n·h) / (4 v·h) = D / 4 with n = v.
                        let pdf = ggx_d(cos2, alpha) / 4.0;
                        let sample_omega = 1.0 / (FIS_SAMPLES as f32 * pdf.max(1e-30));
                        let lod = (0.5 * (sample_omega / texel_omega).log2() + LOD_BIAS).clamp(0.0, top);
                        let (l0, frac) = (lod.floor(), lod - lod.floor());
                        pyramid.taps(l0 as usize, l, nl * (1.0 - frac), &mut taps);
                        if frac > 0.0 {
                            pyramid.taps(l0 as usize + 1, l, nl * frac, &mut taps);
                        }
                    }
                    taps.sort_unstable_by_key(|x| x.0);
                    let total: f32 = taps.iter().map(|x| x.1).sum();
                    let mut last = u32::MAX;
                    for &(c, wt) in taps.iter().filter(|x| x.1 > 0.0) {
                        if c == last {
                            *level.weight.last_mut().expect("a tap was pushed") += wt / total;
                        } else {
                            level.source.push(c);
                            level.weight.push(wt / total);
                            last = c;
                        }
                    }
                    level.row_start.push(level.source.len() as u32);
                }
            }
        }
        level
    }

    /// The level's texels (probe order) from the pyramid's `sources` into `out`.
    fn apply(&self, sources: &[[f32; 3]], out: &mut Vec<[f32; 3]>) {
        out.clear();
        for r in self.row_start.windows(2) {
            let (a, b) = (r[0] as usize, r[1] as usize);
            let (source, weight) = (&self.source[a..b], &self.weight[a..b]);
            // Two sums, so that the additions of consecutive taps need not wait for each other.
            let (mut even, mut odd) = ([0.0f32; 3], [0.0f32; 3]);
            let pairs = source.len() / 2;
            for p in 0..pairs {
                let (x, y) = (sources[source[2 * p] as usize], sources[source[2 * p + 1] as usize]);
                let (wx, wy) = (weight[2 * p], weight[2 * p + 1]);
                for c in 0..3 {
                    even[c] += wx * x[c];
                    odd[c] += wy * y[c];
                }
            }
            if source.len() % 2 == 1 {
                let (x, w) = (sources[source[2 * pairs] as usize], weight[2 * pairs]);
                for c in 0..3 {
                    even[c] += w * x[c];
                }
            }
            out.push(std::array::from_fn(|c| even[c] + odd[c]));
        }
    }
}

/// Writes cube maps of a radiance field (module docs); holds the tables and scratch of the last
/// spec so that calls with the same spec allocate nothing.
#[derive(Debug, Default)]
pub struct CubemapWriter {
    /// The spec and field resolution the tables are for, the pyramid and levels 1...
    plan: Option<(CubemapSpec, usize, Pyramid, Vec<Level>)>,
    sources: Vec<[f32; 3]>,
    level: Vec<[f32; 3]>,
    level_cells: Vec<[f32; 3]>,
    columns: Vec<(u32, f32)>,
    tmp: Vec<[f32; 3]>,
    row: Vec<f32>,
    row_half: Vec<half::f16>,
}

impl CubemapWriter {
    /// Builds the tables of `spec` for a field of `n` texels a face, unless they are built.
    fn prepare(&mut self, spec: CubemapSpec, n: usize) {
        if self.plan.as_ref().is_some_and(|p| p.0 == spec && p.1 == n) {
            return;
        }
        let pyramid = Pyramid::new(n);
        let levels = (1..spec.mip_count)
            .map(|m| Level::new(mip_roughness(m).powi(2), spec.level_size(m).min(n), &pyramid))
            .collect();
        let size = spec.face_size as usize;
        self.columns = Vec::with_capacity(size);
        self.tmp = Vec::with_capacity((n + 2) * size);
        self.row = Vec::with_capacity(4 * size);
        self.row_half = Vec::with_capacity(4 * size);
        self.level = Vec::with_capacity(6 * n * n);
        self.level_cells = Vec::with_capacity(6 * (n + 2) * (n + 2));
        self.sources = Vec::with_capacity(pyramid.offsets[pyramid.levels()]);
        self.plan = Some((spec, n, pyramid, levels));
    }

    /// Writes the cube map of `field` in the layout of `spec` into `out` (at least
    /// `spec.byte_len()` bytes; the caller checks).
    pub fn write(&mut self, field: &RadianceField, spec: CubemapSpec, out: &mut [u8]) {
        self.prepare(spec, field.n());
        let Some((_, _, pyramid, levels)) = &self.plan else { return };
        let mut rows = RowWriter { out, spec, row: &mut self.row, half: &mut self.row_half };
        // Level 0, the mirror: the field itself.
        resample(
            field.padding(),
            field.cells(),
            0,
            spec.level_size(0),
            &mut self.columns,
            &mut self.tmp,
            &mut rows,
        );
        if !levels.is_empty() {
            pyramid.build(field, &mut self.sources);
        }
        for (m, level) in (1..).zip(levels) {
            level.apply(&self.sources, &mut self.level);
            level.padding.pad(&self.level, &mut self.level_cells);
            let size = spec.level_size(m);
            resample(&level.padding, &self.level_cells, m, size, &mut self.columns, &mut self.tmp, &mut rows);
        }
    }
}

/// Largest finite half float.
const HALF_MAX: f32 = 65504.0;

/// Converts finished rows of RGBA floats into the caller's buffer.
struct RowWriter<'a> {
    out: &'a mut [u8],
    spec: CubemapSpec,
    row: &'a mut Vec<f32>,
    half: &'a mut Vec<half::f16>,
}

impl RowWriter<'_> {
    /// Writes `self.row` (RGBA floats) as row `r` of face `face` of level `m` (`size` texels a
    /// side).
    fn emit(&mut self, m: u32, face: usize, r: usize, size: usize) {
        let b = self.spec.format.texel_bytes();
        let start = (self.spec.face_offset(m, face) + r * size) * b;
        let dst = &mut self.out[start..start + size * b];
        match self.spec.format {
            CubemapFormat::Rgba32F => dst.copy_from_slice(as_bytes(self.row)),
            CubemapFormat::Rgba16F => {
                for v in self.row.iter_mut() {
                    *v = v.min(HALF_MAX);
                }
                self.half.resize(self.row.len(), half::f16::ZERO);
                self.half.convert_from_f32_slice(self.row);
                dst.copy_from_slice(as_bytes(self.half));
            }
        }
    }
}

/// The bytes of a slice of plain numbers (`f32`, `f16`), native byte order.
fn as_bytes<T: Copy>(v: &[T]) -> &[u8] {
    // SAFETY: `T` is a float type without padding or invalid bit patterns; any initialised value
    // is a valid sequence of bytes, and `u8` has alignment 1.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<u8>(), std::mem::size_of_val(v)) }
}

/// Resamples a padded cube (`padding`, `cells`) into level `m` (`size × size` faces) of the engine
/// layout, bilinearly and separably: each padded row along x for the level's columns, then each
/// engine row between two of those.
fn resample(
    padding: &PaddedCube,
    cells: &[[f32; 3]],
    m: u32,
    size: usize,
    columns: &mut Vec<(u32, f32)>,
    tmp: &mut Vec<[f32; 3]>,
    rows: &mut RowWriter<'_>,
) {
    let n = padding.n();
    let stride = n + 2;
    let scale = n as f32 / size as f32;
    // A position k (in level texels) is at n k / size in source texels; padded cell i has its
    // centre at i, source texel i − 1's, so cell coordinate = source coordinate + ½.
    let position = |k: f32| {
        let p = (k * scale + 0.5).clamp(0.0, n as f32 + 1.0);
        let p0 = p.floor().min(n as f32);
        (p0 as u32, p - p0)
    };
    columns.clear();
    columns.extend((0..size).map(|c| position(c as f32 + 0.5)));
    for face in 0..6 {
        tmp.clear();
        for y in 0..stride {
            let line = &cells[(face * stride + y) * stride..][..stride];
            tmp.extend(columns.iter().map(|&(x0, fx)| {
                let (a, b) = (line[x0 as usize], line[x0 as usize + 1]);
                std::array::from_fn(|c| a[c] + fx * (b[c] - a[c]))
            }));
        }
        for r in 0..size {
            // Engine row r (down the face) is at probe row position size − r − ½ (up the face).
            let (y0, fy) = position((size - r) as f32 - 0.5);
            let lo = &tmp[y0 as usize * size..][..size];
            let hi = &tmp[(y0 as usize + 1) * size..][..size];
            rows.row.resize(4 * size, 1.0);
            for ((t, a), b) in rows.row.chunks_exact_mut(4).zip(lo).zip(hi) {
                t[0] = a[0] + fy * (b[0] - a[0]);
                t[1] = a[1] + fy * (b[1] - a[1]);
                t[2] = a[2] + fy * (b[2] - a[2]);
            }
            rows.emit(m, face, r, size);
        }
    }
}
