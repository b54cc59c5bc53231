//! The clipped blobs of a frame and what their surroundings say (issue #23): the 8-connected
//! regions of clipped pixels at (about) the frame's source resolution, and the local features the
//! hidden-light model ([`super::hidden`]) reads. The lab's `envlight clip-features` dumps the same
//! rows with their exact targets for training, so the features the model learned from and the
//! ones it is fed at run time are computed by this one file.
//!
//! # The grid
//! A frame of `W × H` pixels is read every `step = max(1, ⌊min(W / 256, H / 192)⌋)` pixels in
//! both directions (nearest sampling, no resize: a resize would average a small source away),
//! giving a grid of `⌊W / step⌋ × ⌊H / step⌋` pixels — every pixel of a 256×192 frame, the
//! resolution the model was trained at. A grid pixel is clipped under [`crate::frame::is_clipped`].
//!
//! # A blob and its features ([`FEATURE_NAMES`])
//! A blob is a maximal 8-connected set of clipped grid pixels. A clipped pixel only bounds its
//! radiance from below; what the frame still tells (the study `../shared/notes/clipped-light.md`,
//! in order of importance) is
//! 1. the blob's own clip pattern: which channels are at 255 and how often, and the decoded
//!    values (lower bounds);
//! 2. its size and shape;
//! 3. the colour of its unclipped rim;
//! 4. the falloff in the first [`RINGS`] grid pixels around it (ring `d` = the pixels at
//!    Chebyshev distance `d` from the blob; farther rings add nothing at 256×192);
//! 5. a little of the frame: its clipped share, its number of blobs, its mean level and bright
//!    tail (read on a sparse subsample).
//!
//! Luminances are floored at [`LUM_FLOOR`] before their log, so every feature is finite.
//!
//! # Cost
//! The clipped pixels are held as runs ([`super::runs`]): rows without a clipped pixel are
//! skipped by one vectorised test (the saturation scan's), a row with one is cut into runs, and
//! the labelling (union-find over runs), the boundary (an erosion) and the rings (dilations) cost
//! the number of runs; only the per-pixel sums (the clip pattern, the readings, the ring
//! luminances) visit pixels, each once, in row order. Sums of pixel values are kept in fixed
//! point (units of 2⁻⁴⁰, which holds every 8-bit code's linear value and its luminance terms
//! exactly), so a feature does not depend on the order in which pixels are visited. Nothing is
//! allocated per frame once the buffers have grown to the frame's runs and blobs. At most
//! [`MAX_BLOBS`] blobs (the largest) are described, and the library's hidden-light model leaves
//! specks undescribed ([`BlobScan::set_speck_pixels`]); the rest take the estimate of the
//! smallest described one ([`super::hidden`]).

use super::runs::{self, RowRuns, Run};
use crate::colour::{luminance, LUMINANCE};
use crate::frame::{channel_mask, clipped_flags, row_has_clipped, Frame, CLIPPED_CODE};

/// The grid the frame is sampled to (module docs): its nominal width and height.
pub const GRID_W: usize = 256;
pub const GRID_H: usize = 192;
/// Rings of falloff read around a blob, in grid pixels.
pub const RINGS: usize = 4;
/// The most blobs described per frame (the largest ones).
pub const MAX_BLOBS: usize = 256;
/// Floor of every luminance before its logarithm (sRGB code ≈ 1).
pub const LUM_FLOOR: f32 = 1e-4;
/// Spacing of the frame-statistics subsample, in grid pixels.
const FRAME_SAMPLE: usize = 4;
/// Largest 8-bit code of a "bright" pixel of the frame's tail (linear 0.75).
const BRIGHT_CODE: u8 = 225;

/// Number of features per blob.
pub const N_FEATURES: usize = 31;
/// The features, in the order of a feature row. Names are part of the model file
/// ([`super::forest`]): a model trained on another list does not load.
pub const FEATURE_NAMES: [&str; N_FEATURES] = [
    "ln_pixels",
    "ln_share",
    "ln_solid_angle",
    "ln_bbox_aspect",
    "fill",
    "boundary_share",
    "border_share",
    "centre_v",
    "clip_r",
    "clip_g",
    "clip_b",
    "clip_all",
    "read_r",
    "read_g",
    "read_b",
    "read_min",
    "ln_ring1",
    "ln_ring2",
    "ln_ring3",
    "ln_ring4",
    "ln_ring1_max",
    "falloff_12",
    "falloff_14",
    "rim_ln_rg",
    "rim_ln_bg",
    "ln_ring1_per_pixel",
    "frame_ln_clipped",
    "frame_ln_blobs",
    "frame_ln_mean",
    "frame_bright",
    "share_of_clipped",
];

/// One feature row.
pub type Features = [f32; N_FEATURES];

/// One blob of the current frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Blob {
    /// Its runs: `BlobScan::runs()[first..first + runs]`, in row-major order.
    pub first: u32,
    pub runs: u32,
    /// Its grid pixels.
    pub len: u32,
    /// Mean linear RGB of its pixels as read (each channel ≤ 1).
    pub read: [f32; 3],
    /// Index of its feature row, when described (one of the [`MAX_BLOBS`] largest).
    pub row: Option<u32>,
}

/// Fixed-point unit of the pixel sums (module docs, "Cost"): 2⁴⁰ per unit of linear value. The
/// smallest non-zero term, the blue luminance weight of code 1 (2.2·10⁻⁵ > 2⁻¹⁶), has no bit
/// below 2⁻³⁹, and a sum over a 2²²-pixel grid stays below 2⁶².
const FIXED: f64 = (1u64 << 40) as f64;

/// A code's linear value and its luminance term in each byte position of a pixel (the weight of
/// the channel the frame's format keeps there), in fixed point.
#[derive(Clone, Copy, Debug, Default)]
struct CodeValue {
    lin: u64,
    lum: [u64; 3],
}

/// A fixed-point sum as a value.
#[inline]
fn value(sum: u64) -> f32 {
    (sum as f64 / FIXED) as f32
}
/// A fixed-point sum over `n` pixels as their mean.
#[inline]
fn mean(sum: u64, n: u32) -> f32 {
    (sum as f64 / FIXED / f64::from(n)) as f32
}

/// Per-blob pixel statistics gathered from its runs.
#[derive(Clone, Copy, Debug)]
struct PixelStats {
    n: u32,
    read: [u64; 3],
    read_min: u64,
    clipped: [u32; 3],
    all: u32,
    border: u32,
    /// Pixels with all 8 neighbours clipped (the rest are its boundary).
    interior: u32,
    sum_y: u64,
    x0: u32,
    x1: u32,
    y0: u32,
    y1: u32,
}

impl Default for PixelStats {
    fn default() -> Self {
        PixelStats {
            n: 0,
            read: [0; 3],
            read_min: 0,
            clipped: [0; 3],
            all: 0,
            border: 0,
            interior: 0,
            sum_y: 0,
            x0: u32::MAX,
            x1: 0,
            y0: u32::MAX,
            y1: 0,
        }
    }
}

/// The blob scanner (module docs): owns every buffer, reused from frame to frame.
#[derive(Clone, Debug, Default)]
pub struct BlobScan {
    step: usize,
    gw: usize,
    gh: usize,
    /// Fixed-point values of the 256 codes under the last frame's decoding table (its address)
    /// and channel order.
    codes: Vec<CodeValue>,
    codes_for: (usize, [usize; 3]),
    /// Which grid pixels of a row are clipped (scratch, one byte each).
    flags: Vec<u8>,
    /// Every run of clipped grid pixels, row-major, and the blob of each.
    frame_runs: RowRuns,
    parent: Vec<u32>,
    run_blob: Vec<u32>,
    /// The runs again, blob after blob.
    runs: Vec<Run>,
    /// Scratch of the erosion and of the rings.
    interior: Vec<(u32, u32)>,
    rings: [RowRuns; 2],
    stats: Vec<PixelStats>,
    blobs: Vec<Blob>,
    order: Vec<u32>,
    features: Vec<Features>,
    clipped_total: usize,
    /// Blobs of at most this many grid pixels are not described unless every blob is one
    /// ([`BlobScan::set_speck_pixels`]; 0, the default, describes them all).
    speck_pixels: u32,
}

impl BlobScan {
    pub fn new() -> Self {
        Self::default()
    }

    /// Leaves blobs of at most `pixels` grid pixels undescribed (no rings, no feature row), unless
    /// every blob of the frame is one, when the largest is described. The lab's training rows
    /// describe every blob (0, the default); the library's hidden-light model skips specks
    /// ([`super::hidden::SPECK_PIXELS`]).
    pub fn set_speck_pixels(&mut self, pixels: u32) {
        self.speck_pixels = pixels;
    }

    /// Grid step and size of the last scan.
    pub fn grid(&self) -> (usize, usize, usize) {
        (self.step, self.gw, self.gh)
    }
    /// The blobs of the last scan, in scan order (first pixel in row-major order).
    pub fn blobs(&self) -> &[Blob] {
        &self.blobs
    }
    /// The runs of all blobs, blob after blob ([`Blob::first`]).
    pub fn runs(&self) -> &[Run] {
        &self.runs
    }
    /// The runs of `blob`, in row-major order.
    pub fn blob_runs(&self, blob: &Blob) -> &[Run] {
        &self.runs[blob.first as usize..(blob.first + blob.runs) as usize]
    }
    /// The grid pixels `(x, y)` of `blob`, in row-major order.
    pub fn blob_pixels<'s>(&'s self, blob: &Blob) -> impl Iterator<Item = (usize, usize)> + 's {
        self.blob_runs(blob).iter().flat_map(|r| (r.x0..=r.x1).map(move |x| (x as usize, r.y as usize)))
    }
    /// The clipped pixels of grid row `y` of the last scan as sorted column ranges
    /// ([`crate::frame::Frame::scan_saturation_with_runs`] reads them).
    pub fn clipped_runs(&self, y: usize) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        self.frame_runs.row(y as u32).iter().map(|r| r.x0 as usize..r.x1 as usize + 1)
    }
    /// The feature rows of the described blobs ([`Blob::row`]).
    pub fn features(&self) -> &[Features] {
        &self.features
    }
    /// Clipped grid pixels of the last scan.
    pub fn clipped_pixels(&self) -> usize {
        self.clipped_total
    }

    /// Labels the clipped blobs of `frame` and describes the largest (module docs); `hfov_deg`
    /// is the camera's horizontal field of view (for the blobs' solid angle). Allocates only
    /// when a frame has more runs or blobs than any before.
    pub fn scan(&mut self, frame: &Frame<'_>, hfov_deg: f32) {
        self.prepare(frame);
        self.find_runs(frame);
        self.label(frame);
        self.describe(frame, hfov_deg);
    }

    /// The grid of `frame`, the code values of its decoding, and an empty scan.
    fn prepare(&mut self, frame: &Frame<'_>) {
        let (w, h) = (frame.width() as usize, frame.height() as usize);
        let step = (w / GRID_W).min(h / GRID_H).max(1);
        (self.step, self.gw, self.gh) = (step, w / step, h / step);
        let (lut, offs) = frame.linear_table_and_offsets();
        debug_assert!(
            offs.iter().all(|&o| o < 3),
            "R, G, B in the first three bytes (clipped_flags, Pixels)"
        );
        if self.codes_for != (lut.as_ptr() as usize, offs) || self.codes.len() != 256 {
            let fixed = |v: f32, k: f32| (f64::from(k) * f64::from(v) * FIXED).round() as u64;
            // The weight of the channel at byte position j.
            let weight: [f32; 3] =
                std::array::from_fn(|j| LUMINANCE[offs.iter().position(|&o| o == j).unwrap_or(0)]);
            self.codes = lut
                .iter()
                .map(|&v| CodeValue { lin: fixed(v, 1.0), lum: weight.map(|k| fixed(v, k)) })
                .collect();
            self.codes_for = (lut.as_ptr() as usize, offs);
        }
        self.flags.resize(self.gw, 0);
        self.blobs.clear();
        self.stats.clear();
        self.runs.clear();
        self.features.clear();
        self.clipped_total = 0;
    }

    /// Every row's runs of clipped grid pixels into `frame_runs`.
    fn find_runs(&mut self, frame: &Frame<'_>) {
        let (_, offs) = frame.linear_table_and_offsets();
        let bpp = frame.format().bytes_per_pixel();
        let mask = channel_mask(bpp, offs);
        let (gw, stride) = (self.gw, self.step * bpp);
        self.frame_runs.start(0);
        for y in 0..self.gh {
            let row = frame.row_bytes(y * self.step);
            if row_has_clipped(row, &mask) {
                clipped_flags(row, stride, &mut self.flags[..gw]);
                push_runs(&self.flags[..gw], y as u32, &mut self.frame_runs.runs);
            }
            self.frame_runs.end_row();
        }
    }

    /// The labelling pass: every 8-connected set of clipped grid pixels becomes a blob, with its
    /// pixel statistics ([`super::runs`] for the labelling and the boundary).
    fn label(&mut self, frame: &Frame<'_>) {
        let count = runs::label(&self.frame_runs, &mut self.parent, &mut self.run_blob) as usize;
        self.stats.resize(count, PixelStats::default());
        let (_, offs) = frame.linear_table_and_offsets();
        let stride = self.step * frame.format().bytes_per_pixel();
        let (gw, gh) = (self.gw as u32, self.gh as u32);
        for y in 0..gh {
            let here = self.frame_runs.row_start(y)..self.frame_runs.row_start(y + 1);
            if here.is_empty() {
                continue;
            }
            let row = frame.row_bytes(y as usize * self.step);
            for i in here {
                let r = self.frame_runs.runs[i];
                let st = &mut self.stats[self.run_blob[i] as usize];
                let len = r.len();
                st.n += len;
                st.sum_y += u64::from(len) * u64::from(y);
                (st.x0, st.x1) = (st.x0.min(r.x0), st.x1.max(r.x1));
                (st.y0, st.y1) = (st.y0.min(y), st.y1.max(y));
                st.border += if y == 0 || y + 1 == gh {
                    len
                } else {
                    u32::from(r.x0 == 0) + u32::from(r.x1 + 1 == gw && r.x1 > 0)
                };
                let px = run_bytes(row, &r, stride);
                let sums = match stride {
                    3 => run_sums::<3>(px, stride, &self.codes),
                    4 => run_sums::<4>(px, stride, &self.codes),
                    _ => run_sums::<0>(px, stride, &self.codes),
                };
                // Byte positions to channels.
                for (ch, &o) in offs.iter().enumerate() {
                    st.read[ch] += sums.read[o];
                    st.clipped[ch] += sums.clipped[o];
                }
                st.read_min += sums.read_min;
                st.all += sums.all;
            }
        }
        let (stats, run_blob) = (&mut self.stats, &self.run_blob);
        runs::count_interior(&self.frame_runs, gh, &mut self.interior, |i, n| {
            stats[run_blob[i] as usize].interior += n;
        });
        // The runs grouped by blob (a counting sort, stable: row-major within a blob).
        for st in &self.stats {
            self.blobs.push(Blob {
                first: 0,
                runs: 0,
                len: st.n,
                read: st.read.map(|s| mean(s, st.n)),
                row: None,
            });
            self.clipped_total += st.n as usize;
        }
        for &b in &self.run_blob {
            self.blobs[b as usize].runs += 1;
        }
        let mut first = 0;
        for blob in &mut self.blobs {
            (blob.first, first, blob.runs) = (first, first + blob.runs, 0);
        }
        self.runs.resize(self.frame_runs.runs.len(), Run::default());
        for (r, &b) in self.frame_runs.runs.iter().zip(&self.run_blob) {
            let blob = &mut self.blobs[b as usize];
            self.runs[(blob.first + blob.runs) as usize] = *r;
            blob.runs += 1;
        }
    }

    /// Features of the [`MAX_BLOBS`] largest blobs (module docs).
    fn describe(&mut self, frame: &Frame<'_>, hfov_deg: f32) {
        if self.blobs.is_empty() {
            return;
        }
        let (lut, offs) = frame.linear_table_and_offsets();
        let stride = self.step * frame.format().bytes_per_pixel();
        let (gw, gh) = (self.gw, self.gh);
        // The frame: mean luminance and bright tail on a sparse subsample.
        let (mut sum, mut bright, mut count) = (0.0f32, 0u32, 0u32);
        for y in (FRAME_SAMPLE / 2..gh).step_by(FRAME_SAMPLE) {
            let row = frame.row_bytes(y * self.step);
            for x in (FRAME_SAMPLE / 2..gw).step_by(FRAME_SAMPLE) {
                let p = &row[x * stride..];
                let c = [p[offs[0]], p[offs[1]], p[offs[2]]];
                sum += luminance(c.map(|v| lut[v as usize]));
                bright += u32::from(c[0].max(c[1]).max(c[2]) >= BRIGHT_CODE);
                count += 1;
            }
        }
        let count = count.max(1) as f32;
        let grid_px = (gw * gh) as f32;
        let pixel_sr = {
            let t = 2.0 * (hfov_deg.to_radians() * 0.5).tan() / gw as f32;
            t * t
        };
        let frame_features = [
            (self.clipped_total as f32 / grid_px).ln(),
            (1.0 + self.blobs.len() as f32).ln(),
            (sum / count).max(LUM_FLOOR).ln(),
            bright as f32 / count,
        ];
        // The blobs to describe: all but the specks (at most `speck_pixels`), or the largest
        // when every blob is one; then the largest of them, ties by scan order.
        self.order.clear();
        let (blobs, speck) = (&self.blobs, self.speck_pixels);
        self.order.extend((0..blobs.len() as u32).filter(|&b| blobs[b as usize].len > speck));
        if self.order.is_empty() {
            let largest =
                (0..blobs.len() as u32).min_by_key(|&b| (std::cmp::Reverse(blobs[b as usize].len), b));
            self.order.extend(largest);
        }
        if self.order.len() > MAX_BLOBS {
            let blobs = &self.blobs;
            self.order.select_nth_unstable_by(MAX_BLOBS - 1, |&a, &b| {
                blobs[b as usize].len.cmp(&blobs[a as usize].len).then(a.cmp(&b))
            });
            self.order.truncate(MAX_BLOBS);
            self.order.sort_unstable();
        }
        for i in 0..self.order.len() {
            let b = self.order[i] as usize;
            let rings = self.rings(frame, b);
            let st = self.stats[b];
            let n = st.n as f32;
            let (bw, bh) = ((st.x1 - st.x0 + 1) as f32, (st.y1 - st.y0 + 1) as f32);
            let read = self.blobs[b].read;
            let ring_ln = rings.lum.map(|l| l.max(LUM_FLOOR).ln());
            let rim = rings.rim.map(|v| v.max(LUM_FLOOR));
            let row: Features = [
                n.ln(),
                (n / grid_px).ln(),
                (n * pixel_sr).ln(),
                (bw / bh).ln(),
                n / (bw * bh),
                (st.n - st.interior) as f32 / n,
                st.border as f32 / n,
                (st.sum_y as f32 / n + 0.5) / gh as f32,
                st.clipped[0] as f32 / n,
                st.clipped[1] as f32 / n,
                st.clipped[2] as f32 / n,
                st.all as f32 / n,
                read[0],
                read[1],
                read[2],
                mean(st.read_min, st.n),
                ring_ln[0],
                ring_ln[1],
                ring_ln[2],
                ring_ln[3],
                rings.ring1_max.max(LUM_FLOOR).ln(),
                ring_ln[0] - ring_ln[1],
                ring_ln[0] - ring_ln[3],
                (rim[0] / rim[1]).ln(),
                (rim[2] / rim[1]).ln(),
                (rings.ring1_count.max(1) as f32 / n).ln(),
                frame_features[0],
                frame_features[1],
                frame_features[2],
                frame_features[3],
                n / self.clipped_total as f32,
            ];
            self.blobs[b].row = Some(self.features.len() as u32);
            self.features.push(row);
        }
    }

    /// The rings of blob `b` (module docs): mean luminance of each, the brightest pixel of the
    /// first, the mean RGB of the first two (the rim), and the first ring's size. Ring `d` is
    /// the blob dilated `d` times less dilated `d − 1` times ([`super::runs`]).
    fn rings(&mut self, frame: &Frame<'_>, b: usize) -> Rings {
        let (_, offs) = frame.linear_table_and_offsets();
        let stride = self.step * frame.format().bytes_per_pixel();
        let (gw, gh) = (self.gw as u32, self.gh as u32);
        let blob = self.blobs[b];
        let [mut inner, mut outer] = std::mem::take(&mut self.rings);
        // The blob as a set: its runs are row-major, on consecutive rows (it is connected).
        let runs = &self.runs[blob.first as usize..(blob.first + blob.runs) as usize];
        inner.start(runs[0].y);
        for (k, r) in runs.iter().enumerate() {
            inner.runs.push(*r);
            if runs.get(k + 1).is_none_or(|next| next.y != r.y) {
                inner.end_row();
            }
        }
        let mut out = Rings::default();
        let (mut rim, mut rim_n) = ([0u64; 3], 0u32);
        for d in 0..RINGS {
            runs::dilate(&inner, gw, gh, &mut outer);
            let mut ring = RingSums::default();
            runs::for_each_difference(&outer, &inner, |y, x0, x1| {
                let row = frame.row_bytes(y as usize * self.step);
                let px = run_bytes(row, &Run { y, x0, x1 }, stride);
                // Ring 1 wants its brightest pixel and the rim, ring 2 the rim, the others less.
                match (d, stride) {
                    (0, 3) => ring.add::<3, true, true>(px, stride, &self.codes),
                    (0, 4) => ring.add::<4, true, true>(px, stride, &self.codes),
                    (0, _) => ring.add::<0, true, true>(px, stride, &self.codes),
                    (1, 3) => ring.add::<3, false, true>(px, stride, &self.codes),
                    (1, 4) => ring.add::<4, false, true>(px, stride, &self.codes),
                    (1, _) => ring.add::<0, false, true>(px, stride, &self.codes),
                    (_, 3) => ring.add::<3, false, false>(px, stride, &self.codes),
                    (_, 4) => ring.add::<4, false, false>(px, stride, &self.codes),
                    _ => ring.add::<0, false, false>(px, stride, &self.codes),
                }
            });
            // A ring with no pixel (a blob filling the frame) reads as the clip level.
            out.lum[d] = if ring.count > 0 { mean(ring.lum, ring.count) } else { 1.0 };
            if d == 0 {
                (out.ring1_count, out.ring1_max) = (ring.count, value(ring.max));
            }
            if d < 2 {
                for (sum, r) in rim.iter_mut().zip(ring.rim) {
                    *sum += r;
                }
                rim_n += ring.count;
            }
            std::mem::swap(&mut inner, &mut outer);
        }
        // Byte positions to channels.
        out.rim = if rim_n > 0 { offs.map(|j| mean(rim[j], rim_n)) } else { [1.0; 3] };
        self.rings = [inner, outer];
        out
    }
}

/// What the rings around one blob read.
#[derive(Clone, Copy, Debug, Default)]
struct Rings {
    lum: [f32; RINGS],
    ring1_max: f32,
    ring1_count: u32,
    rim: [f32; 3],
}

/// The bytes of the grid pixels of `r` in `row` (grid pixels `stride` bytes apart): whole
/// strides, which the row always holds (the grid is `⌊W / step⌋` wide).
#[inline]
fn run_bytes<'r>(row: &'r [u8], r: &Run, stride: usize) -> &'r [u8] {
    &row[r.x0 as usize * stride..(r.x1 as usize + 1) * stride]
}

/// The first three bytes of every pixel of `px`, `S` bytes apart (`S = 0`: `stride`): a
/// constant `S` lets the compiler drop the bounds checks of the pixel loops.
#[inline(always)]
fn pixels<const S: usize>(px: &[u8], stride: usize) -> impl Iterator<Item = [u8; 3]> + '_ {
    px.chunks_exact(if S > 0 { S } else { stride }).map(|p| [p[0], p[1], p[2]])
}

/// One run's clip pattern and readings, by byte position (fixed point).
#[derive(Default)]
struct RunSums {
    read: [u64; 3],
    clipped: [u32; 3],
    read_min: u64,
    all: u32,
}

#[inline(always)]
fn run_sums<const S: usize>(px: &[u8], stride: usize, codes: &[CodeValue]) -> RunSums {
    // Most clipped runs are white (every channel at the clip code): their sums are `n` times
    // one code's, exactly, since the sums are fixed point. Telling costs one AND per byte,
    // which vectorises, against three table lookups per pixel.
    if crate::frame::is_white(px, if S > 0 { S } else { stride }) {
        let n = (px.len() / if S > 0 { S } else { stride }) as u32;
        let lin = codes[CLIPPED_CODE as usize].lin * u64::from(n);
        return RunSums { read: [lin; 3], clipped: [n; 3], read_min: lin, all: n };
    }
    let mut s = RunSums::default();
    // The clip pattern in one pass of comparisons, which vectorises, and the readings in
    // another, whose table lookups do not.
    for c in pixels::<S>(px, stride) {
        #[allow(clippy::needless_range_loop)] // indexed: the zipped form costs 0.5% more
        for j in 0..3 {
            s.clipped[j] += u32::from(c[j] == CLIPPED_CODE);
        }
        s.all += u32::from(c[0] & c[1] & c[2] == CLIPPED_CODE);
    }
    for c in pixels::<S>(px, stride) {
        for j in 0..3 {
            s.read[j] += codes[c[j] as usize].lin;
        }
        s.read_min += codes[c[0].min(c[1]).min(c[2]) as usize].lin;
    }
    s
}

/// One ring's sums (fixed point; the rim by byte position).
#[derive(Default)]
struct RingSums {
    lum: u64,
    count: u32,
    max: u64,
    rim: [u64; 3],
}

impl RingSums {
    /// Adds the pixels of `px` (its brightest pixel when `MAX`, its RGB when `RIM`).
    #[inline(always)]
    fn add<const S: usize, const MAX: bool, const RIM: bool>(
        &mut self,
        px: &[u8],
        stride: usize,
        codes: &[CodeValue],
    ) {
        for c in pixels::<S>(px, stride) {
            let v = c.map(|b| codes[b as usize]);
            let l = v[0].lum[0] + v[1].lum[1] + v[2].lum[2];
            self.lum += l;
            self.count += 1;
            if MAX {
                self.max = self.max.max(l);
            }
            if RIM {
                for (sum, c) in self.rim.iter_mut().zip(&v) {
                    *sum += c.lin;
                }
            }
        }
    }
}

/// The runs of the set bytes of `flags` (row `y`), appended to `out`; eight clear bytes are
/// skipped at a time.
fn push_runs(flags: &[u8], y: u32, out: &mut Vec<Run>) {
    let mut x = 0;
    while x < flags.len() {
        if let Some(word) = flags.get(x..x + 8) {
            if u64::from_ne_bytes(word.try_into().expect("8 bytes")) == 0 {
                x += 8;
                continue;
            }
        }
        if flags[x] == 0 {
            x += 1;
            continue;
        }
        let x0 = x;
        // Eight set bytes at a time too: a clipped sky's rows are long runs.
        while let Some(word) = flags.get(x..x + 8) {
            if u64::from_ne_bytes(word.try_into().expect("8 bytes")) != 0x0101_0101_0101_0101 {
                break;
            }
            x += 8;
        }
        while x < flags.len() && flags[x] != 0 {
            x += 1;
        }
        out.push(Run { y, x0: x0 as u32, x1: x as u32 - 1 });
    }
}

#[cfg(test)]
mod reference;
#[cfg(test)]
mod tests;
