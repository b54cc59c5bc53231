//! The labelling the run-length scan replaced (round 1 of issue #23: a flood fill from every
//! clipped pixel and rings grown pixel by pixel from the blob's boundary, with `f32` sums),
//! verbatim but for its names, kept as the reference the run-length scan must reproduce
//! ([`super::tests`]): the trees were trained on its features.

use super::*;
use crate::frame::is_clipped;

/// One blob of the current frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OldBlob {
    /// Its grid pixels: `BlobScan::pixels()[start..start + len]` (index `y · grid_w + x`).
    pub start: u32,
    pub len: u32,
    /// Mean linear RGB of its pixels as read (each channel ≤ 1).
    pub read: [f32; 3],
    /// Index of its feature row, when described (one of the [`MAX_BLOBS`] largest).
    pub row: Option<u32>,
}

/// Per-blob pixel statistics gathered while labelling.
#[derive(Clone, Copy, Debug, Default)]
struct OldStats {
    n: u32,
    read: [f32; 3],
    read_min: f32,
    clipped: [u32; 3],
    all: u32,
    border: u32,
    sum_y: f32,
    x0: u32,
    x1: u32,
    y0: u32,
    y1: u32,
    boundary_start: u32,
    boundary_len: u32,
}

/// The blob scanner (module docs): owns every buffer, reused from frame to frame.
#[derive(Clone, Debug, Default)]
pub struct OldScan {
    step: usize,
    gw: usize,
    gh: usize,
    /// Label stamps: pixel `p` belongs to blob `b` of this frame when `label[p] == base + b`.
    label: Vec<u32>,
    base: u32,
    next_label: u32,
    /// Ring stamps: pixel `p` has been reached by the current blob's rings when `ring[p] == ring_stamp`.
    ring: Vec<u32>,
    ring_stamp: u32,
    /// The grid's 8-bit R, G, B, filled for the rows within [`RINGS`] of a row with a clipped
    /// pixel (the only rows the labelling and the rings read), and which rows have one.
    grid_codes: Vec<[u8; 3]>,
    row_clipped: Vec<bool>,
    stack: Vec<u32>,
    frontier: Vec<u32>,
    next: Vec<u32>,
    pixels: Vec<u32>,
    boundary: Vec<u32>,
    stats: Vec<OldStats>,
    blobs: Vec<OldBlob>,
    order: Vec<u32>,
    features: Vec<Features>,
    clipped_total: usize,
}

impl OldScan {
    pub fn new() -> Self {
        Self::default()
    }

    /// Grid step and size of the last scan.
    pub fn grid(&self) -> (usize, usize, usize) {
        (self.step, self.gw, self.gh)
    }
    /// The blobs of the last scan, in scan order (first pixel in row-major order).
    pub fn blobs(&self) -> &[OldBlob] {
        &self.blobs
    }
    /// Grid pixel indices of all blobs, blob after blob.
    pub fn pixels(&self) -> &[u32] {
        &self.pixels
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
    /// when the grid grows or a frame has more blobs than any before.
    pub fn scan(&mut self, frame: &Frame<'_>, hfov_deg: f32) {
        self.prepare(frame);
        self.label_blobs(frame);
        self.describe(frame, hfov_deg);
    }

    /// Sizes the buffers for `frame`'s grid and starts a new set of stamps.
    fn prepare(&mut self, frame: &Frame<'_>) {
        let (w, h) = (frame.width() as usize, frame.height() as usize);
        let step = (w / GRID_W).min(h / GRID_H).max(1);
        let (gw, gh) = (w / step, h / step);
        let n = gw * gh;
        if (step, gw, gh) != (self.step, self.gw, self.gh) || self.label.len() != n {
            (self.step, self.gw, self.gh) = (step, gw, gh);
            self.label = vec![0; n];
            self.ring = vec![0; n];
            self.grid_codes = vec![[0; 3]; n];
            self.row_clipped = vec![false; gh];
            self.next_label = 1;
            self.ring_stamp = 0;
        }
        // Stamps are never cleared per frame; before they could wrap, start over.
        if self.next_label > u32::MAX - n as u32 - 1 {
            self.label.fill(0);
            self.next_label = 1;
        }
        self.base = self.next_label;
        self.blobs.clear();
        self.stats.clear();
        self.pixels.clear();
        self.boundary.clear();
        self.features.clear();
        self.clipped_total = 0;
    }

    /// The 8-bit R, G, B of grid pixel `(x, y)` of a row that [`BlobScan::fill_rows`] filled.
    #[inline]
    fn codes(&self, x: usize, y: usize) -> [u8; 3] {
        self.grid_codes[y * self.gw + x]
    }

    /// Marks the grid rows with a clipped pixel and copies the codes of the rows within
    /// [`RINGS`] of one: a table read per neighbour instead of a walk into the caller's buffer.
    fn fill_rows(&mut self, frame: &Frame<'_>, offs: [usize; 3], bpp: usize, mask: &[u8; 64]) {
        let (gw, gh, step) = (self.gw, self.gh, self.step);
        for y in 0..gh {
            self.row_clipped[y] = row_has_clipped(frame.row_bytes(y * step), mask);
        }
        let mut last_clipped: Option<usize> = None;
        let mut next_clipped = (0..gh).find(|&y| self.row_clipped[y]);
        for y in 0..gh {
            if self.row_clipped[y] {
                last_clipped = Some(y);
            }
            if next_clipped.is_some_and(|n| n < y) {
                next_clipped = (y..gh).find(|&r| self.row_clipped[r]);
            }
            let near =
                last_clipped.is_some_and(|l| y - l <= RINGS) || next_clipped.is_some_and(|n| n - y <= RINGS);
            if !near {
                continue;
            }
            let row = frame.row_bytes(y * step);
            for (x, c) in self.grid_codes[y * gw..(y + 1) * gw].iter_mut().enumerate() {
                let o = x * step * bpp;
                *c = [row[o + offs[0]], row[o + offs[1]], row[o + offs[2]]];
            }
        }
    }

    /// The 8-bit R, G, B of grid pixel `(x, y)`, read from the frame (any row).
    #[inline]
    fn frame_codes(&self, frame: &Frame<'_>, offs: [usize; 3], bpp: usize, x: usize, y: usize) -> [u8; 3] {
        let row = frame.row_bytes(y * self.step);
        let o = x * self.step * bpp;
        [row[o + offs[0]], row[o + offs[1]], row[o + offs[2]]]
    }

    /// The labelling pass: every 8-connected set of clipped grid pixels becomes a blob, with its
    /// pixel statistics and boundary (the pixels with an unclipped or missing neighbour).
    fn label_blobs(&mut self, frame: &Frame<'_>) {
        let (lut, offs) = frame.linear_table_and_offsets();
        let bpp = frame.format().bytes_per_pixel();
        let mask = channel_mask(bpp, offs);
        self.fill_rows(frame, offs, bpp, &mask);
        let (gw, gh) = (self.gw, self.gh);
        for y in 0..gh {
            if !self.row_clipped[y] {
                continue;
            }
            for x in 0..gw {
                let p = y * gw + x;
                if self.label[p] >= self.base || !is_clipped(self.codes(x, y)) {
                    continue;
                }
                let stamp = self.base + self.blobs.len() as u32;
                let start = self.pixels.len() as u32;
                let mut st = OldStats {
                    x0: x as u32,
                    x1: x as u32,
                    y0: y as u32,
                    y1: y as u32,
                    boundary_start: self.boundary.len() as u32,
                    ..OldStats::default()
                };
                self.label[p] = stamp;
                self.stack.push(p as u32);
                while let Some(q) = self.stack.pop() {
                    let (qx, qy) = (q as usize % gw, q as usize / gw);
                    self.pixels.push(q);
                    let c = self.codes(qx, qy);
                    let lin = c.map(|v| lut[v as usize]);
                    st.n += 1;
                    for ch in 0..3 {
                        st.read[ch] += lin[ch];
                        st.clipped[ch] += u32::from(c[ch] == CLIPPED_CODE);
                    }
                    st.read_min += lin[0].min(lin[1]).min(lin[2]);
                    st.all += u32::from(c.iter().all(|&v| v == CLIPPED_CODE));
                    st.sum_y += qy as f32;
                    (st.x0, st.x1) = (st.x0.min(qx as u32), st.x1.max(qx as u32));
                    (st.y0, st.y1) = (st.y0.min(qy as u32), st.y1.max(qy as u32));
                    let on_border = qx == 0 || qy == 0 || qx + 1 == gw || qy + 1 == gh;
                    st.border += u32::from(on_border);
                    let mut boundary = on_border;
                    for ny in qy.saturating_sub(1)..=(qy + 1).min(gh - 1) {
                        for nx in qx.saturating_sub(1)..=(qx + 1).min(gw - 1) {
                            let r = ny * gw + nx;
                            if self.label[r] == stamp {
                                continue;
                            }
                            if is_clipped(self.codes(nx, ny)) {
                                self.label[r] = stamp;
                                self.stack.push(r as u32);
                            } else {
                                boundary = true;
                            }
                        }
                    }
                    if boundary {
                        self.boundary.push(q);
                    }
                }
                st.boundary_len = self.boundary.len() as u32 - st.boundary_start;
                let inv = 1.0 / st.n as f32;
                self.blobs.push(OldBlob { start, len: st.n, read: st.read.map(|v| v * inv), row: None });
                self.stats.push(st);
                self.clipped_total += st.n as usize;
            }
        }
        self.next_label = self.base + self.blobs.len() as u32;
    }

    /// Features of the [`MAX_BLOBS`] largest blobs (module docs).
    fn describe(&mut self, frame: &Frame<'_>, hfov_deg: f32) {
        if self.blobs.is_empty() {
            return;
        }
        let (lut, offs) = frame.linear_table_and_offsets();
        let bpp = frame.format().bytes_per_pixel();
        let (gw, gh) = (self.gw, self.gh);
        // The frame: mean luminance and bright tail on a sparse subsample.
        let (mut sum, mut bright, mut count) = (0.0f32, 0u32, 0u32);
        for y in (FRAME_SAMPLE / 2..gh).step_by(FRAME_SAMPLE) {
            for x in (FRAME_SAMPLE / 2..gw).step_by(FRAME_SAMPLE) {
                let c = self.frame_codes(frame, offs, bpp, x, y);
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
        // The largest blobs, ties by scan order.
        self.order.clear();
        self.order.extend(0..self.blobs.len() as u32);
        if self.order.len() > MAX_BLOBS {
            let stats = &self.stats;
            self.order.select_nth_unstable_by(MAX_BLOBS - 1, |&a, &b| {
                stats[b as usize].n.cmp(&stats[a as usize].n).then(a.cmp(&b))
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
            let rim = rings.rim;
            let (rim_g, rim_r, rim_b) = (rim[1].max(LUM_FLOOR), rim[0].max(LUM_FLOOR), rim[2].max(LUM_FLOOR));
            let row: Features = [
                n.ln(),
                (n / grid_px).ln(),
                (n * pixel_sr).ln(),
                (bw / bh).ln(),
                n / (bw * bh),
                st.boundary_len as f32 / n,
                st.border as f32 / n,
                (st.sum_y / n + 0.5) / gh as f32,
                st.clipped[0] as f32 / n,
                st.clipped[1] as f32 / n,
                st.clipped[2] as f32 / n,
                st.all as f32 / n,
                read[0],
                read[1],
                read[2],
                st.read_min / n,
                ring_ln[0],
                ring_ln[1],
                ring_ln[2],
                ring_ln[3],
                rings.ring1_max.max(LUM_FLOOR).ln(),
                ring_ln[0] - ring_ln[1],
                ring_ln[0] - ring_ln[3],
                (rim_r / rim_g).ln(),
                (rim_b / rim_g).ln(),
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
    /// first, the mean RGB of the first two (the rim), and the first ring's size.
    fn rings(&mut self, frame: &Frame<'_>, b: usize) -> OldRings {
        let (lut, _) = frame.linear_table_and_offsets();
        let (gw, gh) = (self.gw, self.gh);
        if self.ring_stamp == u32::MAX {
            self.ring.fill(0);
            self.ring_stamp = 0;
        }
        self.ring_stamp += 1;
        let stamp = self.ring_stamp;
        let st = self.stats[b];
        let blob = self.blobs[b];
        for &p in &self.pixels[blob.start as usize..(blob.start + blob.len) as usize] {
            self.ring[p as usize] = stamp;
        }
        self.frontier.clear();
        self.frontier.extend_from_slice(
            &self.boundary[st.boundary_start as usize..(st.boundary_start + st.boundary_len) as usize],
        );
        let mut out = OldRings::default();
        let (mut rim, mut rim_n) = ([0.0f32; 3], 0u32);
        for d in 0..RINGS {
            self.next.clear();
            let (mut sum, mut count) = (0.0f32, 0u32);
            for i in 0..self.frontier.len() {
                let p = self.frontier[i] as usize;
                let (px, py) = (p % gw, p / gw);
                for ny in py.saturating_sub(1)..=(py + 1).min(gh - 1) {
                    for nx in px.saturating_sub(1)..=(px + 1).min(gw - 1) {
                        let q = ny * gw + nx;
                        if self.ring[q] == stamp {
                            continue;
                        }
                        self.ring[q] = stamp;
                        self.next.push(q as u32);
                        let c = self.codes(nx, ny).map(|v| lut[v as usize]);
                        let l = luminance(c);
                        sum += l;
                        count += 1;
                        if d == 0 {
                            out.ring1_max = out.ring1_max.max(l);
                        }
                        if d < 2 {
                            for ch in 0..3 {
                                rim[ch] += c[ch];
                            }
                            rim_n += 1;
                        }
                    }
                }
            }
            // A ring with no pixel (a blob filling the frame) reads as the clip level.
            out.lum[d] = if count > 0 { sum / count as f32 } else { 1.0 };
            if d == 0 {
                out.ring1_count = count;
            }
            std::mem::swap(&mut self.frontier, &mut self.next);
        }
        out.rim = if rim_n > 0 { rim.map(|v| v / rim_n as f32) } else { [1.0; 3] };
        out
    }
}

/// What the rings around one blob read.
#[derive(Clone, Copy, Debug, Default)]
struct OldRings {
    lum: [f32; RINGS],
    ring1_max: f32,
    ring1_count: u32,
    rim: [f32; 3],
}
