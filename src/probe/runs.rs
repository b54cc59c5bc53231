//! Run-length sets of grid pixels: what the blob scan ([`super::blobs`]) labels, erodes and
//! dilates instead of visiting pixels one by one with their 8 neighbours.
//!
//! A set is held row by row as maximal **runs** (horizontal intervals of pixels), sorted by
//! row, then column ([`RowRuns`]). Every operation the blob features need costs the number of
//! runs, not of pixels:
//! * **8-connected labelling** ([`label`]): union-find over runs, a run joining every run of
//!   the row above that reaches its columns widened by one (the diagonal neighbours);
//! * **interior count** ([`count_interior`]): a pixel whose 8 neighbours are all in the set is
//!   in the set's erosion by a 3×3 square, which is, row by row, the intersection of the rows
//!   above, at and below, each run shrunk by one pixel at both ends;
//! * **dilation by one pixel** ([`dilate`]): each row of the result is the union of the rows
//!   above, at and below, each run widened by one pixel, clamped to the grid. Dilating `d` times
//!   gives the pixels at Chebyshev distance ≤ `d` (the grid is convex, so clamping each step
//!   clamps the whole), and the difference of two dilations ([`for_each_difference`]) is a ring.

/// The grid pixels `x0..=x1` of grid row `y`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Run {
    pub y: u32,
    pub x0: u32,
    pub x1: u32,
}

impl Run {
    /// Its pixels (a run is never empty).
    #[inline]
    #[allow(clippy::len_without_is_empty)]
    pub fn len(&self) -> u32 {
        self.x1 - self.x0 + 1
    }
}

/// A set of grid pixels as runs over the rows `y_lo .. y_lo + rows`, row-major; the runs of a
/// row are disjoint and sorted.
#[derive(Clone, Debug, Default)]
pub struct RowRuns {
    pub y_lo: u32,
    /// `runs[offsets[i]..offsets[i + 1]]` is row `y_lo + i` (`offsets.len()` = rows + 1).
    offsets: Vec<u32>,
    pub runs: Vec<Run>,
}

impl RowRuns {
    /// Starts an empty set whose first row is `y_lo`.
    pub fn start(&mut self, y_lo: u32) {
        self.y_lo = y_lo;
        self.offsets.clear();
        self.offsets.push(0);
        self.runs.clear();
    }
    /// Closes the current row (the runs pushed since the last call).
    #[inline]
    pub fn end_row(&mut self) {
        self.offsets.push(self.runs.len() as u32);
    }
    /// Rows held.
    pub fn rows(&self) -> u32 {
        self.offsets.len() as u32 - 1
    }
    /// The runs of row `y` (none outside the rows held).
    #[inline]
    pub fn row(&self, y: u32) -> &[Run] {
        match y.checked_sub(self.y_lo) {
            Some(i) if i < self.rows() => {
                &self.runs[self.offsets[i as usize] as usize..self.offsets[i as usize + 1] as usize]
            }
            _ => &[],
        }
    }
    /// Index of the first run of row `y` (`y` within the rows held, or one past them).
    pub fn row_start(&self, y: u32) -> usize {
        self.offsets[(y - self.y_lo) as usize] as usize
    }
}

/// Labels the 8-connected components of `set` (module docs): `blob[i]` is the component of run
/// `i`, components numbered in the order of their first run (their first pixel in row-major
/// order). Returns the number of components. `parent` is scratch.
pub fn label(set: &RowRuns, parent: &mut Vec<u32>, blob: &mut Vec<u32>) -> u32 {
    let n = set.runs.len();
    parent.clear();
    parent.extend(0..n as u32);
    for y in set.y_lo + 1..set.y_lo + set.rows() {
        let (above, here) = (set.row_start(y - 1), set.row_start(y));
        let (above_end, here_end) = (here, set.row_start(y + 1));
        let mut j = above;
        for i in here..here_end {
            let r = set.runs[i];
            // Runs above that end left of this one's widened span touch no later run either.
            while j < above_end && set.runs[j].x1 + 1 < r.x0 {
                j += 1;
            }
            let mut k = j;
            while k < above_end && set.runs[k].x0 <= r.x1 + 1 {
                union(parent, i as u32, k as u32);
                k += 1;
            }
        }
    }
    // The smaller index is always the root, so a component's root is its first run.
    blob.clear();
    blob.resize(n, 0);
    let mut count = 0;
    for i in 0..n {
        let root = find(parent, i as u32) as usize;
        if root == i {
            blob[i] = count;
            count += 1;
        } else {
            blob[i] = blob[root];
        }
    }
    count
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        // Path halving.
        let p = parent[parent[i as usize] as usize];
        parent[i as usize] = p;
        i = p;
    }
    i
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi as usize] = lo;
    }
}

/// For every run of `set` (a set over the whole grid, `gh` rows from 0), `f(run index, pixels
/// of it whose 8 neighbours are all in the set)` (module docs); pixels on the grid's edge have
/// neighbours outside it and are never interior. `scratch` holds one row's intersection.
pub fn count_interior(set: &RowRuns, gh: u32, scratch: &mut Vec<(u32, u32)>, mut f: impl FnMut(usize, u32)) {
    let shrunk = |r: &Run| (r.x1 >= r.x0 + 2).then(|| (r.x0 + 1, r.x1 - 1));
    for y in 1..gh.saturating_sub(1) {
        let here = set.row(y);
        if here.is_empty() {
            continue;
        }
        // The rows above and below, shrunk and intersected.
        scratch.clear();
        let (mut a, mut b) =
            (set.row(y - 1).iter().filter_map(shrunk), set.row(y + 1).iter().filter_map(shrunk));
        let (mut p, mut q) = (a.next(), b.next());
        while let (Some(u), Some(v)) = (p, q) {
            let (lo, hi) = (u.0.max(v.0), u.1.min(v.1));
            if lo <= hi {
                scratch.push((lo, hi));
            }
            if u.1 < v.1 {
                p = a.next();
            } else {
                q = b.next();
            }
        }
        let first = set.row_start(y);
        let mut k = 0;
        for (i, r) in here.iter().enumerate() {
            let Some((lo, hi)) = shrunk(r) else { continue };
            while k < scratch.len() && scratch[k].1 < lo {
                k += 1;
            }
            let mut n = 0;
            let mut m = k;
            while m < scratch.len() && scratch[m].0 <= hi {
                n += scratch[m].1.min(hi) + 1 - scratch[m].0.max(lo);
                m += 1;
            }
            if n > 0 {
                f(first + i, n);
            }
        }
    }
}

/// `dst` = `src` dilated by one pixel within a `gw × gh` grid (module docs). `src` must hold at
/// least one row.
pub fn dilate(src: &RowRuns, gw: u32, gh: u32, dst: &mut RowRuns) {
    let y_lo = src.y_lo.saturating_sub(1);
    let y_hi = (src.y_lo + src.rows()).min(gh - 1);
    dst.start(y_lo);
    for y in y_lo..=y_hi {
        // A three-way merge of the rows above, at and below by first column, widened, into
        // their union.
        let [above, here, below] = [src.row(y.wrapping_sub(1)), src.row(y), src.row(y + 1)];
        let (mut i, mut j, mut k) = (0, 0, 0);
        let x0_of = |rows: &[Run], i: usize| rows.get(i).map_or(u32::MAX, |r| r.x0);
        let mut open: Option<(u32, u32)> = None;
        loop {
            let (a, b, c) = (x0_of(above, i), x0_of(here, j), x0_of(below, k));
            let r = if a <= b && a <= c && a != u32::MAX {
                i += 1;
                above[i - 1]
            } else if b <= c && b != u32::MAX {
                j += 1;
                here[j - 1]
            } else if c != u32::MAX {
                k += 1;
                below[k - 1]
            } else {
                break;
            };
            let (x0, x1) = (r.x0.saturating_sub(1), (r.x1 + 1).min(gw - 1));
            open = match open {
                Some((a, b)) if x0 <= b + 1 => Some((a, b.max(x1))),
                Some((a, b)) => {
                    dst.runs.push(Run { y, x0: a, x1: b });
                    Some((x0, x1))
                }
                None => Some((x0, x1)),
            };
        }
        if let Some((a, b)) = open {
            dst.runs.push(Run { y, x0: a, x1: b });
        }
        dst.end_row();
    }
}

/// `f(y, x0, x1)` for every interval of pixels of `outer` not in `inner`, where `inner ⊆ outer`.
pub fn for_each_difference(outer: &RowRuns, inner: &RowRuns, mut f: impl FnMut(u32, u32, u32)) {
    for y in outer.y_lo..outer.y_lo + outer.rows() {
        let mut holes = inner.row(y).iter().peekable();
        for r in outer.row(y) {
            let mut x = r.x0;
            while let Some(h) = holes.next_if(|h| h.x1 <= r.x1) {
                if h.x0 > x {
                    f(y, x, h.x0 - 1);
                }
                x = h.x1 + 1;
            }
            if x <= r.x1 {
                f(y, x, r.x1);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The set of a `w × h` boolean mask.
    fn set_of(mask: &[bool], w: u32, h: u32) -> RowRuns {
        let mut s = RowRuns::default();
        s.start(0);
        for y in 0..h {
            let mut x = 0;
            while x < w {
                if mask[(y * w + x) as usize] {
                    let x0 = x;
                    while x + 1 < w && mask[(y * w + x + 1) as usize] {
                        x += 1;
                    }
                    s.runs.push(Run { y, x0, x1: x });
                }
                x += 1;
            }
            s.end_row();
        }
        s
    }

    fn mask_of(s: &RowRuns, w: u32, h: u32) -> Vec<bool> {
        let mut m = vec![false; (w * h) as usize];
        for r in &s.runs {
            for x in r.x0..=r.x1 {
                m[(r.y * w + x) as usize] = true;
            }
        }
        m
    }

    fn random_mask(w: u32, h: u32, density: u32, seed: u32) -> Vec<bool> {
        let mut s = seed;
        (0..w * h)
            .map(|_| {
                s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                (s >> 24) % 100 < density
            })
            .collect()
    }

    #[test]
    fn operations_agree_with_their_pixel_definitions() {
        let (w, h) = (23u32, 17u32);
        let at = |m: &[bool], x: i64, y: i64| {
            x >= 0 && y >= 0 && x < w as i64 && y < h as i64 && m[(y as u32 * w + x as u32) as usize]
        };
        for (seed, density) in (0..40).map(|s| (s, [5, 20, 45, 70, 95][s as usize % 5])) {
            let m = random_mask(w, h, density, seed);
            let set = set_of(&m, w, h);
            // Dilation: a pixel within Chebyshev 1 of the set.
            let mut d = RowRuns::default();
            dilate(&set, w, h, &mut d);
            let want: Vec<bool> = (0..w * h)
                .map(|p| {
                    let (x, y) = ((p % w) as i64, (p / w) as i64);
                    (-1..=1).any(|dy| (-1..=1).any(|dx| at(&m, x + dx, y + dy)))
                })
                .collect();
            assert_eq!(mask_of(&d, w, h), want, "dilation, seed {seed}");
            // The ring: the dilation without the set.
            let mut ring = vec![false; (w * h) as usize];
            for_each_difference(&d, &set, |y, x0, x1| {
                (x0..=x1).for_each(|x| ring[(y * w + x) as usize] = true)
            });
            let want_ring: Vec<bool> = want.iter().zip(&m).map(|(a, b)| *a && !*b).collect();
            assert_eq!(ring, want_ring, "ring, seed {seed}");
            // Interior: all 8 neighbours in the set, inside the grid.
            let mut interior = vec![0u32; set.runs.len()];
            count_interior(&set, h, &mut Vec::new(), |i, n| interior[i] += n);
            for (i, r) in set.runs.iter().enumerate() {
                let n = (r.x0..=r.x1)
                    .filter(|&x| {
                        let (x, y) = (x as i64, r.y as i64);
                        (-1..=1).all(|dy| (-1..=1).all(|dx| at(&m, x + dx, y + dy)))
                    })
                    .count();
                assert_eq!(interior[i] as usize, n, "interior of run {i}, seed {seed}");
            }
            // Labelling: flood fill with 8-connectivity from each run's first pixel.
            let (mut parent, mut blob) = (Vec::new(), Vec::new());
            let count = label(&set, &mut parent, &mut blob);
            let mut comp = vec![u32::MAX; (w * h) as usize];
            let mut next = 0;
            for p in 0..w * h {
                if !m[p as usize] || comp[p as usize] != u32::MAX {
                    continue;
                }
                let mut stack = vec![p];
                comp[p as usize] = next;
                while let Some(q) = stack.pop() {
                    let (x, y) = ((q % w) as i64, (q / w) as i64);
                    for (dx, dy) in (-1..=1).flat_map(|dy| (-1..=1).map(move |dx| (dx, dy))) {
                        let (nx, ny) = (x + dx, y + dy);
                        if at(&m, nx, ny) && comp[(ny as u32 * w + nx as u32) as usize] == u32::MAX {
                            comp[(ny as u32 * w + nx as u32) as usize] = next;
                            stack.push(ny as u32 * w + nx as u32);
                        }
                    }
                }
                next += 1;
            }
            assert_eq!(count, next, "components, seed {seed}");
            for (i, r) in set.runs.iter().enumerate() {
                assert_eq!(blob[i], comp[(r.y * w + r.x0) as usize], "run {i}, seed {seed}");
            }
        }
    }

    #[test]
    fn a_dilation_is_clamped_to_the_grid_and_keeps_its_rows() {
        let (w, h) = (5u32, 4u32);
        let mut m = vec![false; 20];
        m[0] = true; // the top-left corner
        let set = set_of(&m, w, h);
        let mut d = RowRuns::default();
        dilate(&set, w, h, &mut d);
        assert_eq!(d.runs, vec![Run { y: 0, x0: 0, x1: 1 }, Run { y: 1, x0: 0, x1: 1 }]);
        assert_eq!((d.y_lo, d.rows()), (0, 4), "rows 0..=3: the source's rows, one more below (none above)");
    }
}
