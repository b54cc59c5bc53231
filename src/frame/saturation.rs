//! The saturation scan ([`Frame::scan_saturation`]): where a frame's clipped pixels are, on a
//! grid of cells, with the exact linear sums the world probe rebuilds those cells from. Found
//! at the frame's own resolution, before any resize averages a small source away.
//!
//! The sums are kept in fixed point while a cell is scanned ([`FIXED_ONE`] per unit of linear
//! value) and rounded to `f32` once: every 8-bit code's decoded `f32` value is a whole number of
//! 2⁻⁴⁰ units, so a sum is exact whatever the order or grouping of its additions, and the scans
//! that read pixels differently (one by one, by runs, a white run at once) agree bit for bit.

use std::sync::OnceLock;

use super::{
    channel_mask, clipped_flags, colour, is_clipped, row_has_clipped, CellSaturation, Encoding, Frame,
    CLIPPED_CODE,
};

/// Fixed-point units per unit of linear value (module docs). The smallest non-zero decoded
/// value, code 1 of the linear encoding (1/255 > 2⁻⁸; sRGB's is 3.0·10⁻⁴ > 2⁻¹²), has no bit
/// below 2⁻³⁵, and a cell of 2¹⁶ samples sums below 2⁵⁶.
const FIXED_ONE: f64 = (1u64 << 40) as f64;

impl Frame<'_> {
    /// Clipping statistics of a `cols × rows` grid laid over the frame (row 0 = top), written to
    /// `out` (row-major, `cols × rows` cells), at the frame's own resolution: a small light
    /// source (the sun is ½°) covers only part of a downscaled pixel, so saturation must be
    /// detected before the resize averages it away. A pixel is clipped when any of its 8-bit
    /// R, G, B values is [`CLIPPED_CODE`]. Cell `(cx, cy)` holds source columns
    /// `⌊cx·W/cols⌋ .. ⌊(cx+1)·W/cols⌋` (rows likewise), sampled every `step` pixels in both
    /// directions, `step = max(1, ⌊min(W/cols, H/rows) / 4⌋)`: every pixel of a 256×192 frame on a
    /// 64×48 grid, about 4×4 samples per cell of larger frames (so the cost stays that of a small
    /// frame; a source smaller than `step` pixels may be missed). For the cells with a clipped
    /// sample the linear RGB sums of their unclipped and clipped samples are filled in too
    /// (decoded by the frame's encoding), so a caller can rebuild those cells exactly.
    /// Returns the number of clipped samples. Allocates nothing.
    ///
    /// # Panics
    /// If `out.len() != cols × rows` or a dimension is 0 (programming errors).
    pub fn scan_saturation(&self, cols: u32, rows: u32, out: &mut [CellSaturation]) -> u32 {
        self.scan_cells(cols, rows, out, true)
    }

    /// [`Frame::scan_saturation`] without the linear sums: every cell's `samples` and
    /// `clipped`, with `unclipped_linear` and `clipped_linear` left at 0 (so a cell with
    /// `clipped > 0` and zero sums is a count only: a clipped sample reads 1 in some channel).
    /// The world probe tracks a frame with it ([`crate::probe::WorldProbe::track`]): it needs
    /// where the clipped pixels are, not their exact readings, and the sums are most of the
    /// scan's cost in a frame with much clipped light. Same panics.
    pub fn scan_clipped(&self, cols: u32, rows: u32, out: &mut [CellSaturation]) -> u32 {
        self.scan_cells(cols, rows, out, false)
    }

    /// The saturation scan, with (`sums`) or without the linear sums of the cells with a clipped
    /// sample.
    fn scan_cells(&self, cols: u32, rows: u32, out: &mut [CellSaturation], sums: bool) -> u32 {
        assert!(cols > 0 && rows > 0, "empty saturation grid");
        assert_eq!(out.len(), cols as usize * rows as usize, "saturation grid has the wrong length");
        let (w, h) = (self.width as usize, self.height as usize);
        let (cols, rows) = (cols as usize, rows as usize);
        let step = saturation_step(w, h, cols, rows);
        let mask = channel_mask(self.format.bytes_per_pixel(), self.format.rgb_offsets());
        let mut total = 0;
        // The last band without a clipped sample and its sampled rows: a clean band with as
        // many rows is a copy of it.
        let mut clean: Option<(usize, usize)> = None;
        // Most bands of cells hold no clipped pixel: one branch-free pass over each of their
        // sampled rows (a superset of the samples) settles them, and their cells only count
        // samples. The few others are scanned pixel by pixel.
        for (cy, ys) in cell_spans(rows, h).enumerate() {
            let band = cy * cols..(cy + 1) * cols;
            let mut sampled = ys.clone().step_by(step);
            if sampled.any(|y| row_has_clipped(self.row_bytes(y), &mask)) {
                total += self.scan_band(ys, step, &mut out[band], sums);
                continue;
            }
            let band_rows = ys.step_by(step).len();
            match clean {
                Some((from, n)) if n == band_rows => {
                    out.copy_within(from * cols..(from + 1) * cols, band.start)
                }
                _ => {
                    for (cell, xs) in out[band].iter_mut().zip(cell_spans(cols, w)) {
                        let samples = band_rows as u32 * samples_along(xs.len(), step);
                        *cell = CellSaturation { samples, ..CellSaturation::default() };
                    }
                }
            }
            clean = Some((cy, band_rows));
        }
        total
    }

    /// [`Frame::scan_saturation`] of one band of cells (source rows `ys`) that has a clipped
    /// pixel in one of its sampled rows; returns the band's clipped samples.
    fn scan_band(
        &self,
        ys: std::ops::Range<usize>,
        step: usize,
        cells: &mut [CellSaturation],
        sums: bool,
    ) -> u32 {
        let (w, cols) = (self.width as usize, cells.len());
        let (bpp, offs) = (self.format.bytes_per_pixel(), self.format.rgb_offsets());
        let clipped = |p: &[u8]| is_clipped([p[offs[0]], p[offs[1]], p[offs[2]]]);
        let mask = channel_mask(bpp, offs);
        // Pass 1: samples and clipped samples. At unit steps a row's clipped flags are found
        // in one vectorised pass and summed per cell; otherwise pixel by pixel.
        cells.fill(CellSaturation::default());
        let mut flags = [0u8; FLAG_ROW];
        let by_flags = step == 1 && w <= FLAG_ROW;
        let sampled_rows = ys.clone().step_by(step).len() as u32;
        for (cell, xs) in cells.iter_mut().zip(cell_spans(cols, w)) {
            cell.samples = sampled_rows * samples_along(xs.len(), step);
        }
        for y in ys.clone().step_by(step) {
            let row = self.row_bytes(y);
            if !row_has_clipped(row, &mask) {
                continue;
            }
            if by_flags {
                clipped_flags(row, bpp, &mut flags[..w]);
                if w == 4 * cols {
                    // Cells of 4 columns (a 256-wide frame on 64 cells): a cell's flags are one
                    // word, and their sum (at most 4) its top byte times 0x01010101.
                    for (cell, f) in cells.iter_mut().zip(flags[..w].chunks_exact(4)) {
                        let word = u32::from_le_bytes([f[0], f[1], f[2], f[3]]);
                        cell.clipped += word.wrapping_mul(0x0101_0101) >> 24;
                    }
                } else {
                    for (cell, xs) in cells.iter_mut().zip(cell_spans(cols, w)) {
                        cell.clipped += flags[xs].iter().map(|&f| u32::from(f)).sum::<u32>();
                    }
                }
            } else {
                for (cell, xs) in cells.iter_mut().zip(cell_spans(cols, w)) {
                    let span = row[xs.start * bpp..xs.end * bpp].chunks_exact(bpp).step_by(step);
                    cell.clipped += span.filter(|p| clipped(p)).count() as u32;
                }
            }
        }
        let total: u32 = cells.iter().map(|c| c.clipped).sum();
        if total == 0 || !sums {
            return total;
        }
        // Pass 2: the linear sums, for the cells with a clipped sample only, cell by cell.
        let table = self.fixed_table();
        for (cell, xs) in cells.iter_mut().zip(cell_spans(cols, w)) {
            if cell.clipped == 0 {
                continue;
            }
            let mut sums = CellSums::default();
            for y in ys.clone().step_by(step) {
                let row = self.row_bytes(y);
                for p in row[xs.start * bpp..xs.end * bpp].chunks_exact(bpp).step_by(step) {
                    let sum = if clipped(p) { &mut sums.clipped } else { &mut sums.unclipped };
                    add_fixed(sum, p, offs, table);
                }
            }
            sums.write(cell);
        }
        total
    }

    /// [`Frame::scan_saturation`] of a frame whose clipped pixels are already known as runs, as
    /// the hidden-light model's blob scan finds them: `runs(y)` gives the clipped pixels of row
    /// `y` (0 = top) as sorted, disjoint, non-empty half-open column ranges, under
    /// [`is_clipped`]. The two scans would otherwise both read every row that has a clipped
    /// pixel. Only when the grid samples every pixel (`step` = 1: up to 511 × 383 pixels on a
    /// 64 × 48 grid) and has at most 256 columns; otherwise it returns `None` and writes
    /// nothing. The cells are those of [`Frame::scan_saturation`] bit for bit: the per-pixel
    /// test becomes the runs' segments, and every sum is exact (fixed point), so the segments' order and
    /// grouping do not matter (tests).
    ///
    /// # Panics
    /// As [`Frame::scan_saturation`].
    pub fn scan_saturation_with_runs<R>(
        &self,
        cols: u32,
        rows: u32,
        out: &mut [CellSaturation],
        runs: impl Fn(usize) -> R,
    ) -> Option<u32>
    where
        R: Iterator<Item = std::ops::Range<usize>>,
    {
        assert!(cols > 0 && rows > 0, "empty saturation grid");
        assert_eq!(out.len(), cols as usize * rows as usize, "saturation grid has the wrong length");
        let (w, h) = (self.width as usize, self.height as usize);
        let (cols, rows) = (cols as usize, rows as usize);
        if saturation_step(w, h, cols, rows) != 1 || cols > RUNS_MAX_COLS {
            return None;
        }
        let (bpp, offs) = (self.format.bytes_per_pixel(), self.format.rgb_offsets());
        let table = self.fixed_table();
        // Each touched cell's sums, for one band at a time.
        let mut sums = [CellSums::default(); RUNS_MAX_COLS];
        // Cell column c holds source columns bounds[c] .. bounds[c + 1].
        let mut bounds = [0usize; RUNS_MAX_COLS + 1];
        for (c, xs) in cell_spans(cols, w).enumerate() {
            bounds[c + 1] = xs.end;
        }
        // The cell of column `x`: the last `c` with `bounds[c] = ⌊c·w / cols⌋ ≤ x`, that is
        // `c·w < (x + 1)·cols`.
        let cell_of = |x: usize| ((x + 1) * cols - 1) / w;
        let mut total = 0;
        for (cy, ys) in cell_spans(rows, h).enumerate() {
            let band = &mut out[cy * cols..(cy + 1) * cols];
            for (c, cell) in band.iter_mut().enumerate() {
                let samples = (ys.len() * (bounds[c + 1] - bounds[c])) as u32;
                *cell = CellSaturation { samples, ..CellSaturation::default() };
            }
            // Pass 1: each run's pixels, cell by cell, and which cells got any.
            let (mut touched, mut band_clipped) = ([0u64; RUNS_MAX_COLS / 64], 0);
            for y in ys.clone() {
                let mut c = 0;
                for run in runs(y) {
                    let mut x = run.start;
                    while x < run.end && c < cols {
                        if bounds[c + 1] <= x {
                            c += 1;
                            continue;
                        }
                        let end = run.end.min(bounds[c + 1]);
                        band[c].clipped += (end - x) as u32;
                        band_clipped += (end - x) as u32;
                        touched[c / 64] |= 1 << (c % 64);
                        x = end;
                    }
                }
            }
            if band_clipped == 0 {
                continue;
            }
            total += band_clipped;
            // Pass 2: the linear sums of the cells with a clipped pixel, row by row: a run at
            // once when it is white (every channel at the clip code, most of a clipped sky or
            // lamp: its length times one code's value, exact in fixed point), else pixel by
            // pixel, and the unclipped pixels between the runs where they fall in such a cell.
            let is_touched = |c: usize| touched[c / 64] & (1 << (c % 64)) != 0;
            for_each_bit(&touched, |c| sums[c] = CellSums::default());
            for y in ys {
                let row = self.row_bytes(y);
                let mut x = 0;
                let mut row_runs = runs(y);
                loop {
                    let run = row_runs.next();
                    let gap_end = run.as_ref().map_or(w, |r| r.start);
                    if x < gap_end {
                        for c in cell_of(x)..=cell_of(gap_end - 1) {
                            if is_touched(c) {
                                let span = x.max(bounds[c])..gap_end.min(bounds[c + 1]);
                                for p in row[span.start * bpp..span.end * bpp].chunks_exact(bpp) {
                                    add_fixed(&mut sums[c].unclipped, p, offs, table);
                                }
                            }
                        }
                    }
                    let Some(run) = run else { break };
                    let white = is_white(&row[run.start * bpp..run.end * bpp], bpp);
                    for c in cell_of(run.start)..=cell_of(run.end - 1) {
                        let span = run.start.max(bounds[c])..run.end.min(bounds[c + 1]);
                        let sum = &mut sums[c].clipped;
                        if white {
                            let v = span.len() as u64 * table[CLIPPED_CODE as usize];
                            sum.iter_mut().for_each(|s| *s += v);
                        } else {
                            for p in row[span.start * bpp..span.end * bpp].chunks_exact(bpp) {
                                add_fixed(sum, p, offs, table);
                            }
                        }
                    }
                    x = run.end;
                }
            }
            for_each_bit(&touched, |c| sums[c].write(&mut band[c]));
        }
        Some(total)
    }

    /// The frame's decoding table in fixed point (module docs).
    fn fixed_table(&self) -> &'static [u64; 256] {
        static SRGB: OnceLock<[u64; 256]> = OnceLock::new();
        static LINEAR: OnceLock<[u64; 256]> = OnceLock::new();
        let (cell, lut) = match self.encoding {
            Encoding::Srgb => (&SRGB, colour::srgb8_to_linear_table()),
            Encoding::Linear => (&LINEAR, colour::unit8_table()),
        };
        cell.get_or_init(|| {
            std::array::from_fn(|i| {
                let v = f64::from(lut[i]) * FIXED_ONE;
                debug_assert_eq!(v.fract(), 0.0, "code {i} is not a whole number of units");
                v as u64
            })
        })
    }
}

/// One cell's sums while it is scanned, in fixed point.
#[derive(Clone, Copy, Default)]
struct CellSums {
    unclipped: [u64; 3],
    clipped: [u64; 3],
}

impl CellSums {
    /// Into `cell`, each sum rounded to the nearest `f32` (exact through `f64`: below 2⁵³; through
    /// `i64`, which converts in one instruction where `u64` takes several).
    #[inline(always)]
    fn write(&self, cell: &mut CellSaturation) {
        let value = |s: [u64; 3]| s.map(|v| (v as i64 as f64 / FIXED_ONE) as f32);
        (cell.unclipped_linear, cell.clipped_linear) = (value(self.unclipped), value(self.clipped));
    }
}

/// Adds pixel `p`'s R, G, B (bytes `offs`) decoded by `table` to `sum`.
#[inline(always)]
fn add_fixed(sum: &mut [u64; 3], p: &[u8], offs: [usize; 3], table: &[u64; 256]) {
    for (s, o) in sum.iter_mut().zip(offs) {
        *s += table[p[o] as usize];
    }
}

/// `f(i)` for every set bit `i` of `words`, in order.
#[inline(always)]
fn for_each_bit(words: &[u64], mut f: impl FnMut(usize)) {
    for (word, &bits) in words.iter().enumerate() {
        let mut bits = bits;
        while bits != 0 {
            f(word * 64 + bits.trailing_zeros() as usize);
            bits &= bits - 1;
        }
    }
}

/// Whether every pixel of `px` (`bpp` bytes each) is at the clip code in R, G and B. Every
/// format keeps R, G and B in its first three bytes, in some order ([`clipped_flags`]). The
/// saturation scan and the hidden-light model's blob scan both add such a run at once.
#[inline]
pub(crate) fn is_white(px: &[u8], bpp: usize) -> bool {
    #[inline(always)]
    fn all<const S: usize>(px: &[u8]) -> bool {
        px.chunks_exact(S).fold(CLIPPED_CODE, |a, p| a & p[0] & p[1] & p[2]) == CLIPPED_CODE
    }
    match bpp {
        4 => all::<4>(px),
        3 => all::<3>(px),
        _ => px.chunks_exact(bpp).all(|p| p[..3].iter().all(|&b| b == CLIPPED_CODE)),
    }
}

/// The most grid columns [`Frame::scan_saturation_with_runs`] takes (tables on the stack);
/// wider grids go to [`Frame::scan_saturation`].
const RUNS_MAX_COLS: usize = 256;

/// The widest row [`Frame::scan_band`] flags at once (on the stack, 1 KiB); wider rows sampled
/// at unit steps (rare: a wide frame's step is usually above 1) go pixel by pixel.
const FLAG_ROW: usize = 1024;

/// The `n` cells of a `len`-pixel axis: cell `i` is `⌊i·len/n⌋ .. ⌊(i+1)·len/n⌋`, computed
/// incrementally (no division per cell: the saturation scan visits 12k segments a frame).
fn cell_spans(n: usize, len: usize) -> impl Iterator<Item = std::ops::Range<usize>> {
    let (q, r) = (len / n, len % n);
    let (mut start, mut acc) = (0, 0);
    (0..n).map(move |_| {
        acc += r;
        let mut end = start + q;
        if acc >= n {
            acc -= n;
            end += 1;
        }
        let span = start..end;
        start = end;
        span
    })
}

/// The sampling step of [`Frame::scan_saturation`] on a `cols × rows` grid over `w × h` pixels:
/// about 4 × 4 samples per cell of a large frame, every pixel of a small one.
fn saturation_step(w: usize, h: usize, cols: usize, rows: usize) -> usize {
    ((w / cols).min(h / rows) / 4).max(1)
}

/// Samples of a `len`-pixel span taken every `step` pixels (no division at the usual step 1).
#[inline]
fn samples_along(len: usize, step: usize) -> u32 {
    (if step == 1 { len } else { len.div_ceil(step) }) as u32
}
