//! The hidden light: the radiance behind a frame's clipped pixels, estimated blob by blob from
//! what surrounds it (issue #23). A clipped pixel only says "at least full white"; a dim
//! lampshade and the sun both read 255. The clipped blobs' clip pattern, size, rim colour and
//! falloff ([`super::blobs`]) tell them apart far better than the frame's clipped area: on the
//! validation panoramas, per blob, the trees' ln residual is a fraction of the area rule's
//! (model card, "The hidden-light model").
//!
//! # Per blob ([`BlobEstimate`])
//! The embedded trees ([`super::forest`], `model/clip_trees.bin`) give, from the blob's
//! feature row:
//! * `ln_lum` — the ln of its mean luminance in frame units (1 = full white);
//! * `ln_rg`, `ln_bg` — its colour (ln R/G, ln B/G);
//! * `far` — the log-odds that it is the bright tail, more than e⁴ ≈ 55× the clip level (the
//!   sun, a sunlit window, a bare bulb: 0.6% of blobs, most of the hidden energy, and what local
//!   context under-predicts);
//! * `ln_sd` — the ln of the expected |error| of `ln_lum`.
//!
//! Its radiance is `exp(ln_lum)` in that colour, never below what the blob reads in any
//! channel. Specks of at most [`SPECK_PIXELS`] grid pixels, and blobs beyond
//! [`super::blobs::MAX_BLOBS`], are not described: they take the estimate of the smallest
//! described blob (never below their own reading).
//!
//! # Per cell ([`HiddenCell`])
//! The probe works on a coarser grid (the CNN's input, [`crate::frame::Frame::scan_saturation`]'s
//! cells). Each clipped grid pixel adds its blob's radiance and its probability of being the
//! bright tail to the cell that holds it, so that the probe rebuilds a cell as
//! `(unclipped sum + clipped samples × mean hidden radiance) / samples`.

use std::sync::OnceLock;

use super::blobs::{BlobScan, FEATURE_NAMES};
use super::forest::Forest;
use crate::colour::luminance;
use crate::error::Error;
use crate::frame::Frame;

/// The embedded model (`training/clip_trees.py --export model/clip_trees.bin`).
pub static EMBEDDED_TREES: &[u8] = include_bytes!("../../model/clip_trees.bin");

/// The heads the model must have, in the order [`BlobEstimate`] reads them.
const HEADS: [&str; 5] = ["ln_lum", "ln_rg", "ln_bg", "far", "ln_sd"];

/// The embedded model, parsed once and checked against the library's feature list.
pub fn embedded_trees() -> Result<&'static Forest, &'static Error> {
    static F: OnceLock<Result<Forest, Error>> = OnceLock::new();
    F.get_or_init(|| {
        let f = Forest::parse(EMBEDDED_TREES)?;
        if f.features != FEATURE_NAMES {
            return Err(Error::model_invalid(
                "clip trees: trained on other features than this library computes",
            ));
        }
        if HEADS.iter().any(|h| f.head(h).is_none()) {
            return Err(Error::model_invalid(format!("clip trees: heads {HEADS:?} are required")));
        }
        Ok(f)
    })
    .as_ref()
}

/// One blob's estimate (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BlobEstimate {
    /// Mean linear RGB behind the blob, frame units.
    pub radiance: [f32; 3],
    pub ln_lum: f32,
    /// Expected |error| of `ln_lum` (ln units).
    pub sd: f32,
    /// Probability of the bright tail.
    pub p_far: f32,
    /// How uncertain the estimate is, 0..1: `max(p_far, sd / SD_UNSURE)` (the share of its
    /// light the probe's match may rescale, [`crate::probe::clip::HiddenMatch::Unsure`]).
    pub unsure: f32,
}

/// Blobs of at most this many grid pixels (a 4 × 4 patch, about 1.2° at a 75° field of view) are
/// specks: they take the estimate of the smallest blob described instead of their own rings and
/// trees, unless every blob of the frame is one (the largest is then described). On the 64 turns
/// of `docs/frame-cost.md` they are 70% of the blobs and 0.23% of the hidden light the trees
/// estimate, and on the validation panoramas' exact targets 82% of the blobs and 0.065% of the
/// hidden light. Skipping them saves two thirds of the trees' instructions (8% of a posed
/// frame's), and over all 118 panoramas' 360° turns the fused irradiance and the reflections
/// moved by at most 0.25% in the mean (docs/frame-cost.md, "Specks").
pub const SPECK_PIXELS: u32 = 16;

/// An expected |ln error| at which a blob's estimate counts as wholly uncertain: a factor
/// e^0.5 ≈ 1.65, the spread of the area rule on ordinary blobs.
pub const SD_UNSURE: f32 = 0.5;

/// One cell of the probe's grid (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HiddenCell {
    /// Clipped grid pixels in the cell.
    pub clipped: u32,
    /// Σ of their estimated radiance (frame units).
    pub radiance: [f32; 3],
    /// Σ of their probability of being the bright tail.
    pub far: f32,
    /// Σ of their blobs' uncertainty ([`BlobEstimate::unsure`]).
    pub unsure: f32,
}

impl HiddenCell {
    /// The mean estimated radiance of the cell's clipped pixels (none: `None`).
    pub fn mean(&self) -> Option<[f32; 3]> {
        (self.clipped > 0).then(|| self.radiance.map(|v| v / self.clipped as f32))
    }
}

/// The estimator (module docs): the blob scan, the model and every buffer, reused per frame.
#[derive(Debug)]
pub struct HiddenLight {
    forest: &'static Forest,
    heads: [usize; 5],
    scan: BlobScan,
    estimates: Vec<BlobEstimate>,
    cells: Vec<HiddenCell>,
    /// The cells of `cells` that the last frame wrote: the next frame clears only these, since
    /// a frame's clipped pixels fill a few of its 3,072 cells and clearing all of them cost more
    /// instructions than gathering.
    dirty: Vec<u32>,
    /// Grid column / row → cell column / row of the last layout.
    col_cell: Vec<u32>,
    row_cell: Vec<u32>,
    col_end: Vec<u32>,
    layout: (usize, usize, usize, usize),
    /// Per head, its output for every described blob (scratch).
    outputs: [Vec<f32>; 5],
    /// Evaluate the uncertainty heads (`far`, `ln_sd`); without them `p_far`, `sd` and
    /// `unsure` are 0 (the probe's default match does not read them).
    uncertainty: bool,
}

impl HiddenLight {
    /// The estimator with the embedded model; the model's error when it does not load.
    pub fn new() -> Result<HiddenLight, Error> {
        let forest = embedded_trees().map_err(Clone::clone)?;
        let heads = HEADS.map(|h| forest.head(h).expect("checked in embedded_trees"));
        let mut scan = BlobScan::new();
        scan.set_speck_pixels(SPECK_PIXELS);
        Ok(HiddenLight {
            forest,
            heads,
            scan,
            estimates: Vec::new(),
            cells: Vec::new(),
            dirty: Vec::new(),
            col_cell: Vec::new(),
            row_cell: Vec::new(),
            col_end: Vec::new(),
            layout: (0, 0, 0, 0),
            outputs: Default::default(),
            uncertainty: true,
        })
    }

    /// Whether to evaluate the uncertainty heads (default true). The probe's default match
    /// ([`crate::probe::clip::HiddenMatch::Scale`]) reads only the radiance, and the two heads
    /// are a third of the trees.
    pub fn set_uncertainty(&mut self, on: bool) {
        self.uncertainty = on;
    }

    /// Estimates the hidden light of `frame` (camera field of view `hfov_deg`) and gathers it
    /// on a `cols × rows` grid of cells laid over the frame as [`Frame::scan_saturation`] lays
    /// its own. Allocates only when the sizes grow.
    pub fn estimate(&mut self, frame: &Frame<'_>, hfov_deg: f32, cols: u32, rows: u32) -> &[HiddenCell] {
        self.scan.scan(frame, hfov_deg);
        self.estimate_blobs();
        self.gather(frame, cols as usize, rows as usize);
        &self.cells
    }

    /// The blob scan of the last frame.
    pub fn scan(&self) -> &BlobScan {
        &self.scan
    }
    /// The estimate of every blob of the last frame, in [`BlobScan::blobs`] order.
    pub fn blob_estimates(&self) -> &[BlobEstimate] {
        &self.estimates
    }
    /// The cells of the last frame.
    pub fn cells(&self) -> &[HiddenCell] {
        &self.cells
    }

    fn estimate_blobs(&mut self) {
        self.estimates.clear();
        let f = self.forest;
        let rows = self.scan.features();
        let heads = if self.uncertainty { 5 } else { 3 };
        for (k, out) in self.outputs.iter_mut().enumerate() {
            out.clear();
            out.resize(rows.len(), 0.0);
            if k < heads {
                f.predict_rows(self.heads[k], rows, out);
            }
        }
        let [ln_lum, ln_rg, ln_bg, far, ln_sd] = &self.outputs;
        let (mut smallest, mut fallback) = (u32::MAX, BlobEstimate::default());
        for blob in self.scan.blobs() {
            let Some(row) = blob.row else {
                self.estimates.push(BlobEstimate::default());
                continue;
            };
            let r = row as usize;
            let lum = ln_lum[r].clamp(-10.0, 12.0);
            let chroma = [ln_rg[r].clamp(-5.0, 5.0).exp(), 1.0, ln_bg[r].clamp(-5.0, 5.0).exp()];
            let y = lum.exp() / luminance(chroma);
            let radiance = std::array::from_fn(|c| (chroma[c] * y).max(blob.read[c]));
            let (sd, p_far) = if self.uncertainty {
                (ln_sd[r].clamp(-7.0, 3.0).exp(), 1.0 / (1.0 + (-far[r].clamp(-30.0, 30.0)).exp()))
            } else {
                (0.0, 0.0)
            };
            let unsure = p_far.max((sd / SD_UNSURE).min(1.0));
            let est = BlobEstimate { radiance, ln_lum: lum, sd, p_far, unsure };
            if blob.len < smallest {
                (smallest, fallback) = (blob.len, est);
            }
            self.estimates.push(est);
        }
        for (e, blob) in self.estimates.iter_mut().zip(self.scan.blobs()) {
            if blob.row.is_none() {
                *e = BlobEstimate {
                    radiance: std::array::from_fn(|c| fallback.radiance[c].max(blob.read[c])),
                    ..fallback
                };
            }
        }
    }

    /// The cells of the last frame (of `cols × rows`, as given to [`HiddenLight::estimate`]) with
    /// blob `i`'s estimate replaced by `f(i, estimate)`: the lab's oracles and ablations.
    pub fn cells_with(&self, f: impl Fn(usize, &BlobEstimate) -> BlobEstimate) -> Vec<HiddenCell> {
        let estimates: Vec<BlobEstimate> = self.estimates.iter().enumerate().map(|(i, e)| f(i, e)).collect();
        let mut cells = Vec::new();
        self.gather_into(&estimates, &mut cells);
        cells
    }

    /// The cells of the last frame with every clipped grid pixel `(gx, gy)` of blob `i` at
    /// radiance `f(i, gx, gy)` (blob estimates otherwise unchanged): the lab's per-pixel oracle
    /// and the tests of within-blob rules.
    pub fn cells_with_pixels(&self, f: impl Fn(usize, usize, usize) -> [f32; 3]) -> Vec<HiddenCell> {
        let (_, _, cols, rows) = self.layout;
        let mut cells = vec![HiddenCell::default(); cols * rows];
        for (i, (blob, est)) in self.scan.blobs().iter().zip(&self.estimates).enumerate() {
            for (x, y) in self.scan.blob_pixels(blob) {
                let cell = &mut cells[self.row_cell[y] as usize * cols + self.col_cell[x] as usize];
                cell.clipped += 1;
                for (sum, v) in cell.radiance.iter_mut().zip(f(i, x, y)) {
                    *sum += v;
                }
                cell.far += est.p_far;
                cell.unsure += est.unsure;
            }
        }
        cells
    }

    /// Sets the grid → cell tables for `frame` and `cols × rows`, then gathers the estimates.
    fn gather(&mut self, frame: &Frame<'_>, cols: usize, rows: usize) {
        let (step, gw, gh) = self.scan.grid();
        let (w, h) = (frame.width() as usize, frame.height() as usize);
        if self.layout != (gw, gh, cols, rows) {
            // The cell of source column x is the largest c with ⌊c·W/cols⌋ ≤ x.
            self.col_cell = (0..gw).map(|gx| (((gx * step + 1) * cols - 1) / w) as u32).collect();
            self.row_cell = (0..gh).map(|gy| (((gy * step + 1) * rows - 1) / h) as u32).collect();
            // The last grid column of each column's cell (cells are runs of columns).
            self.col_end = (0..gw as u32).collect();
            for gx in (0..gw.saturating_sub(1)).rev() {
                if self.col_cell[gx] == self.col_cell[gx + 1] {
                    self.col_end[gx] = self.col_end[gx + 1];
                }
            }
            self.layout = (gw, gh, cols, rows);
        }
        let (mut cells, mut dirty) = (std::mem::take(&mut self.cells), std::mem::take(&mut self.dirty));
        if cells.len() == cols * rows {
            for &c in &dirty {
                cells[c as usize] = HiddenCell::default();
            }
        } else {
            cells.clear();
            cells.resize(cols * rows, HiddenCell::default());
            // Room for every cell, so that no later frame allocates.
            dirty.reserve(cols * rows);
        }
        dirty.clear();
        self.add_into(&self.estimates, &mut cells, &mut dirty);
        (self.cells, self.dirty) = (cells, dirty);
    }

    /// Every clipped grid pixel's estimate in its cell of a fresh `cells` (the last layout).
    fn gather_into(&self, estimates: &[BlobEstimate], cells: &mut Vec<HiddenCell>) {
        let (_, _, cols, rows) = self.layout;
        cells.clear();
        cells.resize(cols * rows, HiddenCell::default());
        self.add_into(estimates, cells, &mut Vec::new());
    }

    /// Adds every clipped grid pixel's estimate to its cell of `cells` (the last layout), a
    /// run's pixels cell by cell; the cells it writes first go to `dirty`.
    fn add_into(&self, estimates: &[BlobEstimate], cells: &mut [HiddenCell], dirty: &mut Vec<u32>) {
        let (_, _, cols, _) = self.layout;
        for (blob, est) in self.scan.blobs().iter().zip(estimates) {
            for run in self.scan.blob_runs(blob) {
                let row = self.row_cell[run.y as usize] as usize * cols;
                let mut x = run.x0 as usize;
                while x <= run.x1 as usize {
                    let end = (self.col_end[x] as usize).min(run.x1 as usize);
                    let n = (end + 1 - x) as f32;
                    let c = row + self.col_cell[x] as usize;
                    let cell = &mut cells[c];
                    if cell.clipped == 0 {
                        dirty.push(c as u32);
                    }
                    cell.clipped += (end + 1 - x) as u32;
                    for c in 0..3 {
                        cell.radiance[c] += n * est.radiance[c];
                    }
                    cell.far += n * est.p_far;
                    cell.unsure += n * est.unsure;
                    x = end + 1;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::CellSaturation;

    #[test]
    fn the_embedded_model_reproduces_lightgbm_on_its_checks() {
        let f = embedded_trees().unwrap();
        assert!(f.checks.len() >= 32);
        for (x, want) in &f.checks {
            for (h, w) in want.iter().enumerate() {
                let got = f.predict(h, x);
                assert!((got - w).abs() <= 1e-4 * w.abs().max(1.0), "head {h}: {got} vs LightGBM's {w}");
            }
        }
    }

    /// The probe-benchmark lamp (256×192 RGBA): a saturated disc on a noisy gradient.
    fn lamp() -> Vec<u8> {
        let (w, h) = (256usize, 192usize);
        let mut s = 7u32;
        (0..w * h * 4)
            .map(|i| {
                s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let (x, y) = ((i / 4) % w, (i / 4) / w);
                if (x as i32 - 180).pow(2) + (y as i32 - 40).pow(2) < 40 {
                    255
                } else {
                    ((x * 160 / w) as u8).wrapping_add((s >> 28) as u8)
                }
            })
            .collect()
    }

    /// The lamp with 100+ more blobs, some of one clipped channel.
    fn busy() -> Vec<u8> {
        let mut busy = lamp();
        for (i, v) in busy.iter_mut().enumerate() {
            let (x, y) = ((i / 4) % 256, (i / 4) / 256);
            if (x * 7 + y * 13) % 29 < 3 || (i % 4 == 2 && (x / 9 + y / 5) % 4 == 0) {
                *v = 255;
            }
        }
        busy
    }

    #[test]
    fn specks_take_the_estimate_of_the_smallest_blob_described() {
        let busy = busy();
        let mut hidden = HiddenLight::new().unwrap();
        hidden.estimate(&Frame::rgba_tight(&busy, 256, 192).unwrap(), 75.0, 64, 48);
        let (blobs, est) = (hidden.scan().blobs(), hidden.blob_estimates());
        let described: Vec<usize> = (0..blobs.len()).filter(|&i| blobs[i].row.is_some()).collect();
        let specks = blobs.iter().filter(|b| b.len <= SPECK_PIXELS).count();
        assert!(specks >= 50 && !described.is_empty(), "{specks} specks, {} described", described.len());
        assert!(described.iter().all(|&i| blobs[i].len > SPECK_PIXELS), "no speck is described");
        let smallest = *described.iter().min_by_key(|&&i| (blobs[i].len, i)).unwrap();
        for (b, e) in blobs.iter().zip(est).filter(|(b, _)| b.row.is_none()) {
            for c in 0..3 {
                assert_eq!(e.radiance[c], est[smallest].radiance[c].max(b.read[c]));
            }
        }
        // A frame of specks alone describes its largest, which the others then follow.
        let mut specks_only = vec![40u8; 256 * 192 * 4];
        for (x, y, r) in [(20usize, 20usize, 1usize), (100, 50, 2), (200, 150, 3)] {
            for (dy, dx) in (0..r).flat_map(|dy| (0..r).map(move |dx| (dy, dx))) {
                let i = ((y + dy) * 256 + x + dx) * 4;
                specks_only[i..i + 3].fill(255);
            }
        }
        hidden.estimate(&Frame::rgba_tight(&specks_only, 256, 192).unwrap(), 75.0, 64, 48);
        let blobs = hidden.scan().blobs();
        assert_eq!(blobs.len(), 3);
        assert_eq!(
            blobs.iter().map(|b| (b.len, b.row.is_some())).collect::<Vec<_>>(),
            [(1, false), (4, false), (9, true)]
        );
        let est = hidden.blob_estimates();
        assert!(est[2].radiance.iter().all(|&v| v >= 1.0) && est[0] == est[2] && est[1] == est[2]);
    }

    #[test]
    fn a_frame_keeps_no_cell_of_the_frame_before() {
        // The cells are cleared where the last frame wrote them (`HiddenLight::gather`), so each
        // frame must give what a fresh estimator gives it, whatever came before.
        let dark: Vec<u8> = lamp().iter().map(|v| v / 2).collect();
        let frames = [busy(), lamp(), dark, busy()];
        let mut hidden = HiddenLight::new().unwrap();
        for (k, px) in frames.iter().enumerate() {
            let frame = Frame::rgba_tight(px, 256, 192).unwrap();
            let got = hidden.estimate(&frame, 75.0, 64, 48).to_vec();
            let want = HiddenLight::new().unwrap().estimate(&frame, 75.0, 64, 48).to_vec();
            assert!(got == want, "frame {k}: the cells differ from a fresh estimate");
            assert_eq!(got.iter().any(|c| c.clipped > 0), k != 2, "frame {k}");
        }
    }

    #[test]
    fn cells_hold_every_clipped_pixel_at_no_less_than_its_reading() {
        let (w, h) = (256usize, 192usize);
        let buf = lamp();
        let frame = Frame::rgba_tight(&buf, w as u32, h as u32).unwrap();
        let mut hidden = HiddenLight::new().unwrap();
        let cells = hidden.estimate(&frame, 75.0, 64, 48).to_vec();
        let mut sat = vec![CellSaturation::default(); 64 * 48];
        let n = frame.scan_saturation(64, 48, &mut sat);
        assert_eq!(cells.iter().map(|c| c.clipped).sum::<u32>(), n);
        for (c, s) in cells.iter().zip(&sat) {
            assert_eq!(c.clipped, s.clipped, "the same pixels, cell by cell");
            if let Some(m) = c.mean() {
                assert!(m.iter().all(|v| v.is_finite() && *v >= 1.0), "{m:?}");
                assert!((0.0..=c.clipped as f32).contains(&c.far));
            }
        }
        let est = hidden.blob_estimates()[0];
        assert!(est.sd > 0.0 && (0.0..=1.0).contains(&est.p_far) && est.ln_lum.is_finite());
        // The blob scan's runs give the saturation scan's cells bit for bit (the estimator's
        // path), here and on a frame of many blobs with clipped single channels.
        let busy = busy();
        for (px, blobs) in [(&buf, 1), (&busy, 100)] {
            let frame = Frame::rgba_tight(px, w as u32, h as u32).unwrap();
            hidden.estimate(&frame, 75.0, 64, 48);
            let (mut want, mut got) = (sat.clone(), vec![CellSaturation::default(); 64 * 48]);
            let n = frame.scan_saturation(64, 48, &mut want);
            assert!(n > 0 && hidden.scan().blobs().len() >= blobs, "{} blobs", hidden.scan().blobs().len());
            let m = frame.scan_saturation_with_runs(64, 48, &mut got, |y| hidden.scan().clipped_runs(y));
            assert_eq!(m, Some(n));
            assert!(want == got, "the cells differ");
            // Per pixel: each blob's own estimate gives the estimator's cells, and a pixel's
            // value lands in the cell that holds it.
            let same = hidden.cells_with_pixels(|i, _, _| hidden.blob_estimates()[i].radiance);
            for (a, b) in same.iter().zip(hidden.cells()) {
                assert_eq!(a.clipped, b.clipped);
                for c in 0..3 {
                    assert!((a.radiance[c] - b.radiance[c]).abs() <= 1e-4 * b.radiance[c].max(1.0));
                }
                assert!((a.far - b.far).abs() <= 1e-4 * b.far.max(1.0));
            }
            let at = hidden.cells_with_pixels(|_, x, y| [x as f32, y as f32, 1.0]);
            for (k, cell) in at.iter().enumerate().filter(|(_, c)| c.clipped > 0) {
                let [x, y, one] = cell.mean().unwrap();
                assert_eq!(one, 1.0);
                let (cx, cy) = ((k % 64) as f32, (k / 64) as f32);
                assert!(
                    (cx * 4.0..cx * 4.0 + 4.0).contains(&x) && (cy * 4.0..cy * 4.0 + 4.0).contains(&y),
                    "cell {k}: {x}, {y}"
                );
            }
        }
    }
}
