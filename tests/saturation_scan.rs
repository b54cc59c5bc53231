//! `Frame::scan_saturation` against a plain reference that follows its documentation cell by
//! cell (spans `⌊i·W/cols⌋`, samples every `step` pixels, linear sums exact, here in `f64`,
//! and rounded to `f32` once), on frames with scattered clipped pixels and blocks, in every layout, origin and
//! encoding, at sizes that sample every pixel and sizes that sample every few. The scan's
//! fast paths (whole bands without a clipped pixel, vectorised row tests) must give exactly the
//! reference's counts and sums.

use envlight::colour::srgb8_to_linear_table;
use envlight::frame::{is_clipped, CellSaturation, Encoding, Frame, Origin, PixelFormat};

/// The documented scan, one cell at a time.
fn reference(frame: &Frame<'_>, data: &[u8], cols: usize, rows: usize) -> (Vec<CellSaturation>, u32) {
    let (w, h) = (frame.width() as usize, frame.height() as usize);
    let step = ((w / cols).min(h / rows) / 4).max(1);
    let bpp = frame.format().bytes_per_pixel();
    let offs = match frame.format() {
        PixelFormat::Bgra8 => [2, 1, 0],
        _ => [0, 1, 2],
    };
    let decode = |v: u8| match frame.encoding() {
        Encoding::Srgb => srgb8_to_linear_table()[v as usize],
        Encoding::Linear => v as f32 / 255.0,
    };
    let mut cells = vec![CellSaturation::default(); cols * rows];
    let mut total = 0;
    for cy in 0..rows {
        for cx in 0..cols {
            let c = &mut cells[cy * cols + cx];
            // Exact in f64: every decoded value is a multiple of 2^-40 below 1, and a cell has
            // far fewer than 2^13 samples.
            let (mut unclipped, mut clipped) = ([0.0f64; 3], [0.0f64; 3]);
            for y in (cy * h / rows..(cy + 1) * h / rows).step_by(step) {
                let buf_row = if frame.origin() == Origin::BottomLeft { h - 1 - y } else { y };
                for x in (cx * w / cols..(cx + 1) * w / cols).step_by(step) {
                    let p = &data[buf_row * frame.stride() + x * bpp..][..bpp];
                    let rgb = offs.map(|o| p[o]);
                    c.samples += 1;
                    let sum = if is_clipped(rgb) {
                        c.clipped += 1;
                        &mut clipped
                    } else {
                        &mut unclipped
                    };
                    for (s, v) in sum.iter_mut().zip(rgb) {
                        *s += f64::from(decode(v));
                    }
                }
            }
            (c.unclipped_linear, c.clipped_linear) = (unclipped.map(|v| v as f32), clipped.map(|v| v as f32));
            if c.clipped == 0 {
                c.unclipped_linear = [0.0; 3];
            }
            total += c.clipped;
        }
    }
    (cells, total)
}

/// A noisy frame with isolated saturated channels and a few saturated blocks.
fn test_frame(w: usize, h: usize, bpp: usize, pad: usize, seed: u32) -> Vec<u8> {
    let stride = w * bpp + pad;
    let mut s = seed;
    let mut next = move || {
        s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        s >> 8
    };
    let mut data: Vec<u8> = (0..stride * h).map(|_| (next() % 250) as u8).collect();
    for _ in 0..(w * h / 500).max(3) {
        let i = (next() as usize) % (stride * h);
        data[i] = 255;
    }
    for _ in 0..3 {
        let (x0, y0, r) = (next() as usize % w, next() as usize % h, 1 + next() as usize % 12);
        for y in y0..(y0 + r).min(h) {
            for x in x0..(x0 + r).min(w) {
                data[y * stride + x * bpp..][..bpp].fill(255);
            }
        }
    }
    data
}

#[test]
fn the_scan_matches_the_documented_reference() {
    let sizes =
        [(256, 192, 64, 48), (97, 61, 64, 48), (1920, 1080, 64, 48), (640, 480, 32, 24), (16, 16, 5, 3)];
    let mut checked_clipped = 0;
    for (k, &(w, h, cols, rows)) in sizes.iter().enumerate() {
        for format in [PixelFormat::Rgba8, PixelFormat::Bgra8, PixelFormat::Rgb8] {
            for (origin, encoding, pad) in
                [(Origin::TopLeft, Encoding::Srgb, 0), (Origin::BottomLeft, Encoding::Linear, 7)]
            {
                let bpp = format.bytes_per_pixel();
                let data = test_frame(w, h, bpp, pad, 11 + k as u32);
                let stride = w * bpp + pad;
                let frame = Frame::new(&data, w as u32, h as u32, stride, format, origin, encoding).unwrap();
                let (want, want_total) = reference(&frame, &data, cols, rows);
                let mut got = vec![CellSaturation { samples: 99, ..Default::default() }; cols * rows];
                let total = frame.scan_saturation(cols as u32, rows as u32, &mut got);
                assert_eq!(total, want_total, "{w}x{h} {format:?} {origin:?}");
                assert!(got == want, "{w}x{h} {format:?} {origin:?} {encoding:?}: cells differ");
                checked_clipped += total;
            }
        }
    }
    assert!(checked_clipped > 100, "the frames must have clipped samples: {checked_clipped}");
}

#[test]
fn a_frame_without_clipped_pixels_only_counts_samples() {
    let (w, h) = (256usize, 192usize);
    let data: Vec<u8> = (0..w * h * 4).map(|i| if i % 4 == 3 { 255 } else { (i % 251) as u8 }).collect();
    let frame = Frame::rgba_tight(&data, w as u32, h as u32).unwrap();
    let mut cells = vec![CellSaturation { clipped: 3, ..Default::default() }; 64 * 48];
    assert_eq!(frame.scan_saturation(64, 48, &mut cells), 0, "alpha at 255 is not clipping");
    assert!(cells.iter().all(|c| *c == CellSaturation { samples: 16, ..Default::default() }));
}
