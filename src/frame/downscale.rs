//! Box downscale by whole factors (256×192 → 64×48 is 4×4), byte for byte what
//! `fast_image_resize`'s box convolution gives, in a fraction of its instructions (issue #27).
//!
//! For a factor `f` the box filter has exactly `f` taps of weight `1/f`, which
//! `fast_image_resize` (5.5, pinned) turns into one 16-bit fixed-point coefficient `k` with
//! `precision` fractional bits ([`coefficient`], its `Normalizer16` rule), and for 8-bit pixels it
//! runs the vertical pass first, rounding to bytes in between: `t = min(255, (k·Σ_f p + 2^(precision−1))
//! >> precision)` down the columns, then the same along the rows of `t`. Because every tap has
//! the same `k`, `Σ k·p = k·Σ p` exactly in integers, so summing first and multiplying once is
//! the same number: the sums vectorise, and nothing is allocated after the first frame of a size
//! (the scratch rows are per thread). `tests` check the bytes against `fast_image_resize` itself.

use std::cell::RefCell;

/// Fractional bits of `fast_image_resize`'s 8-bit accumulator (32 − 8 − 2: two bits of headroom).
const PRECISION_BITS: u32 = 22;
/// Its coefficients are `i16`: they must stay below 2¹⁵.
const MAX_COEFFICIENT: i64 = 1 << 15;

/// `(precision, k)` of an `f`-tap box (`fast_image_resize`'s `Normalizer16::new` for weights
/// `1/f`): `k = round(2^precision / f)` with the most fractional bits (at most 21) for which `k`
/// still fits an `i16`.
fn coefficient(f: usize) -> (u32, u32) {
    let weight = 1.0 / f as f64;
    let mut precision = 0;
    for p in 0..PRECISION_BITS {
        precision = p;
        if (weight * f64::from(1u32 << (p + 1))).round() as i64 >= MAX_COEFFICIENT {
            break;
        }
    }
    (precision, (weight * f64::from(1u32 << precision)).round() as u32)
}

/// One pass's rounding: `min(255, (k·sum + 2^(precision−1)) >> precision)`. For a factor
/// `f = 2^m` the coefficient is exactly `2^(precision−m)`, and the same number is
/// `(sum + 2^(m−1)) >> m` ([`Rounding::shift`]), which needs no multiply and never exceeds 255.
#[derive(Clone, Copy)]
struct Rounding {
    precision: u32,
    k: u32,
    /// `m` when the factor is `2^m` (m ≥ 1).
    shift: Option<u32>,
}

impl Rounding {
    fn new(f: usize) -> Self {
        let (precision, k) = coefficient(f);
        let shift = (f > 1 && f.is_power_of_two()).then(|| f.trailing_zeros());
        Rounding { precision, k, shift }
    }
    #[inline(always)]
    fn apply(self, sum: u32) -> u8 {
        ((self.k * sum + (1 << (self.precision - 1))) >> self.precision).min(255) as u8
    }
}

/// Per-thread scratch: the column sums of one output row, the vertical pass's row and the result.
#[derive(Default)]
struct Scratch {
    sums: Vec<u32>,
    column: Vec<u8>,
    out: Vec<u8>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// True when `src` is `dst` times whole factors (at least 1) in both directions.
pub(super) fn whole_factors((src_w, src_h): (usize, usize), (dst_w, dst_h): (usize, usize)) -> bool {
    dst_w > 0 && dst_h > 0 && src_w >= dst_w && src_h >= dst_h && src_w % dst_w == 0 && src_h % dst_h == 0
}

/// Downscales a `src_w × src_h` image of `bpp`-byte pixels (`row(y)`: `src_w · bpp` bytes of
/// image row `y`, top first) by the whole factors `src_w / dst_w` and `src_h / dst_h`
/// ([`whole_factors`]), and hands the tightly packed `dst_w × dst_h` result to `f`.
///
/// # Panics
/// Unless [`whole_factors`] holds (a programming error).
pub(super) fn downscale<'a, R>(
    row: impl Fn(usize) -> &'a [u8],
    (src_w, src_h): (usize, usize),
    (dst_w, dst_h): (usize, usize),
    bpp: usize,
    f: impl FnOnce(&[u8]) -> R,
) -> R {
    assert!(
        whole_factors((src_w, src_h), (dst_w, dst_h)),
        "{src_w}x{src_h} -> {dst_w}x{dst_h}: not whole factors"
    );
    let (fx, fy) = (src_w / dst_w, src_h / dst_h);
    let (vertical, horizontal) = (Rounding::new(fy), Rounding::new(fx));
    let row_len = src_w * bpp;
    SCRATCH.with(|s| {
        let s = &mut *s.borrow_mut();
        s.sums.resize(row_len, 0);
        s.column.resize(row_len, 0);
        s.out.resize(dst_w * dst_h * bpp, 0);
        for (oy, out_row) in s.out.chunks_exact_mut(dst_w * bpp).enumerate() {
            // Vertical pass (skipped at factor 1, as fast_image_resize skips it).
            let rows = oy * fy..(oy + 1) * fy;
            let column: &[u8] = match vertical.shift {
                _ if fy == 1 => row(oy),
                // Up to 16 rows of sums fit 16 bits: one pass over 16-byte blocks that vectorises.
                Some(m) if fy <= MAX_ROWS => {
                    let mut sources: [&[u8]; MAX_ROWS] = [&[]; MAX_ROWS];
                    for (slot, y) in sources.iter_mut().zip(rows) {
                        *slot = &row(y)[..row_len];
                    }
                    vertical_shift(&mut s.column, &sources[..fy], m);
                    &s.column
                }
                _ => {
                    let acc = &mut s.sums[..row_len];
                    widen(acc, &row(rows.start)[..row_len]);
                    for y in rows.skip(1) {
                        accumulate(acc, &row(y)[..row_len]);
                    }
                    for (t, &a) in s.column.iter_mut().zip(acc.iter()) {
                        *t = vertical.apply(a);
                    }
                    &s.column
                }
            };
            match horizontal.shift {
                _ if fx == 1 => out_row.copy_from_slice(column),
                Some(m) if bpp == 4 && fx <= 256 => horizontal_rgba_pow2(column, out_row, fx, m),
                _ => {
                    for (o, block) in out_row.chunks_exact_mut(bpp).zip(column.chunks_exact(fx * bpp)) {
                        for (c, o) in o.iter_mut().enumerate() {
                            let sum: u32 = block[c..].iter().step_by(bpp).map(|&v| u32::from(v)).sum();
                            *o = horizontal.apply(sum);
                        }
                    }
                }
            }
        }
        f(&s.out)
    })
}

/// Most rows of [`vertical_shift`]: 16 × 255 plus the rounding half fits 16 bits.
const MAX_ROWS: usize = 16;

/// `acc = row`, widened.
fn widen(acc: &mut [u32], row: &[u8]) {
    for (a, &v) in acc.iter_mut().zip(row) {
        *a = u32::from(v);
    }
}

/// `acc += row`, widened.
fn accumulate(acc: &mut [u32], row: &[u8]) {
    for (a, &v) in acc.iter_mut().zip(row) {
        *a += u32::from(v);
    }
}

/// The vertical pass by `2^m = rows.len() ≤ MAX_ROWS`: `out = (Σ rows + 2^(m−1)) >> m`
/// ([`Rounding::shift`]) in 16-bit lanes, without an intermediate buffer; the common factors get
/// a loop of fixed length, which vectorises.
fn vertical_shift(out: &mut [u8], rows: &[&[u8]], m: u32) {
    match rows {
        [a, b] => vertical_fixed(out, [a, b], m),
        [a, b, c, d] => vertical_fixed(out, [a, b, c, d], m),
        _ => {
            let half = 1u16 << (m - 1);
            for (i, o) in out.iter_mut().enumerate() {
                *o = ((rows.iter().map(|r| u16::from(r[i])).sum::<u16>() + half) >> m) as u8;
            }
        }
    }
}

fn vertical_fixed<const FY: usize>(out: &mut [u8], rows: [&&[u8]; FY], m: u32) {
    let half = 1u16 << (m - 1);
    let n = out.len();
    let rows = rows.map(|r| &r[..n]);
    for (i, o) in out.iter_mut().enumerate() {
        let mut sum = half;
        for r in &rows {
            sum += u16::from(r[i]);
        }
        *o = (sum >> m) as u8;
    }
}

/// The horizontal pass of 4-byte pixels by `fx = 2^m ≤ 256`, two channels at a time in the
/// 16-bit halves of a u32 (R and B, then G and A): `fx` bytes sum to at most 255·256 plus the
/// rounding half, which fits 16 bits. The common factors get a loop of fixed length.
fn horizontal_rgba_pow2(column: &[u8], out: &mut [u8], fx: usize, m: u32) {
    match fx {
        2 => horizontal_rgba_fixed::<2>(column, out, m),
        4 => horizontal_rgba_fixed::<4>(column, out, m),
        8 => horizontal_rgba_fixed::<8>(column, out, m),
        _ => {
            let (pixels, _) = column.as_chunks::<4>();
            for (o, block) in out.as_chunks_mut::<4>().0.iter_mut().zip(pixels.chunks_exact(fx)) {
                *o = sum_rgba(block, m);
            }
        }
    }
}

fn horizontal_rgba_fixed<const FX: usize>(column: &[u8], out: &mut [u8], m: u32) {
    let (pixels, _) = column.as_chunks::<4>();
    let (blocks, _) = pixels.as_chunks::<FX>();
    for (o, block) in out.as_chunks_mut::<4>().0.iter_mut().zip(blocks) {
        *o = sum_rgba(block, m);
    }
}

/// `(Σ pixels + 2^(m−1)) >> m` per channel of 4-byte pixels (at most 256 of them).
#[inline(always)]
fn sum_rgba(pixels: &[[u8; 4]], m: u32) -> [u8; 4] {
    const LANES: u32 = 0x00FF_00FF;
    let half = (1u32 << (m - 1)) * 0x0001_0001;
    let (mut even, mut odd) = (half, half);
    for &p in pixels {
        let p = u32::from_le_bytes(p);
        even += p & LANES;
        odd += (p >> 8) & LANES;
    }
    (((even >> m) & LANES) | (((odd >> m) & LANES) << 8)).to_le_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;
    use fast_image_resize::images::{Image, ImageRef};
    use fast_image_resize::{FilterType, PixelType, ResizeAlg, ResizeOptions, Resizer};

    fn reference(src: &[u8], (sw, sh): (usize, usize), (dw, dh): (usize, usize), bpp: usize) -> Vec<u8> {
        let pt = if bpp == 4 { PixelType::U8x4 } else { PixelType::U8x3 };
        let src = ImageRef::new(sw as u32, sh as u32, src, pt).unwrap();
        let mut dst = Image::new(dw as u32, dh as u32, pt);
        let options =
            ResizeOptions::new().resize_alg(ResizeAlg::Convolution(FilterType::Box)).use_alpha(false);
        Resizer::new().resize(&src, &mut dst, &options).unwrap();
        dst.into_vec()
    }

    #[test]
    fn same_bytes_as_fast_image_resize() {
        let mut s = 0x9E37_79B9u32;
        let mut byte = move || {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            // Mostly noise, with runs of 0 and 255 (the clipping ends).
            match s % 8 {
                0 => 255,
                1 => 0,
                _ => (s >> 8) as u8,
            }
        };
        for (src, dst) in [
            ((256, 192), (64, 48)),
            ((128, 96), (64, 48)),
            ((1920, 1080), (64, 54)),
            ((300, 100), (100, 50)),
            ((640, 480), (64, 48)),
            ((64, 48), (64, 48)),
            ((70, 49), (10, 7)),
            ((192, 48), (64, 48)),
            ((512, 384), (64, 48)),
            ((1024, 768), (64, 48)),
            ((2048, 1536), (8, 6)),
            ((16, 8192), (16, 16)),
        ] {
            for bpp in [3, 4] {
                let img: Vec<u8> = (0..src.0 * src.1 * bpp).map(|_| byte()).collect();
                let want = reference(&img, src, dst, bpp);
                let got = downscale(
                    |y| &img[y * src.0 * bpp..(y + 1) * src.0 * bpp],
                    src,
                    dst,
                    bpp,
                    |o| o.to_vec(),
                );
                assert_eq!(got, want, "{src:?} -> {dst:?}, {bpp} bytes per pixel");
            }
        }
        assert!(!whole_factors((100, 50), (64, 48)) && !whole_factors((32, 24), (64, 48)));
    }

    #[test]
    fn coefficients_follow_the_i16_rule() {
        assert_eq!(coefficient(4), (16, 16384));
        assert_eq!(coefficient(1), (14, 16384));
        assert_eq!(coefficient(3), (16, 21845));
        let (p, k) = coefficient(1000);
        assert!(p == 21 && k == 2097, "{p} {k}");
    }
}
