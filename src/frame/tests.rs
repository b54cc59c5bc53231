//! The frame descriptor: validation statuses, layouts giving identical output, the resizes, the
//! encodings and the saturation scan in every layout.

use super::*;
use crate::error::Status;

/// A deterministic test image: RGB8, top-left, tight.
fn test_rgb(w: u32, h: u32) -> Vec<u8> {
    let mut v = Vec::with_capacity((w * h * 3) as usize);
    let mut s: u32 = 12345;
    for y in 0..h {
        for x in 0..w {
            s = s.wrapping_mul(1_103_515_245).wrapping_add(12345);
            v.push((x * 255 / w) as u8);
            v.push((y * 255 / h) as u8);
            v.push((s >> 24) as u8);
        }
    }
    v
}

/// Re-lays out a tight top-left RGB8 image in `format`, with `pad` extra bytes per row and
/// the given origin.
fn relayout(rgb: &[u8], w: u32, h: u32, format: PixelFormat, pad: usize, origin: Origin) -> (Vec<u8>, usize) {
    let bpp = format.bytes_per_pixel();
    let stride = w as usize * bpp + pad;
    let mut out = vec![0xAB; stride * h as usize];
    for y in 0..h as usize {
        let by = if origin == Origin::BottomLeft { h as usize - 1 - y } else { y };
        for x in 0..w as usize {
            let s = &rgb[(y * w as usize + x) * 3..][..3];
            let d = &mut out[by * stride + x * bpp..][..bpp];
            match format {
                PixelFormat::Rgba8 => d.copy_from_slice(&[s[0], s[1], s[2], 7]),
                PixelFormat::Bgra8 => d.copy_from_slice(&[s[2], s[1], s[0], 200]),
                PixelFormat::Rgb8 => d.copy_from_slice(s),
            }
        }
    }
    (out, stride)
}

#[test]
fn validation_statuses() {
    let buf = vec![0u8; 64 * 64 * 4];
    let f = |w, h, stride, len: usize| {
        Frame::new(&buf[..len], w, h, stride, PixelFormat::Rgba8, Origin::TopLeft, Encoding::Srgb).map(|_| ())
    };
    assert!(f(16, 16, 64, 16 * 64).is_ok());
    for (w, h) in [(0, 16), (15, 16), (16, 15), (8193, 16), (16, 8193), (0, 0)] {
        assert_eq!(f(w, h, 1 << 16, 0).unwrap_err().status, Status::InvalidSize, "{w}x{h}");
    }
    assert_eq!(f(16, 16, 63, 16 * 64).unwrap_err().status, Status::InvalidStride);
    assert_eq!(f(16, 16, 0, 16 * 64).unwrap_err().status, Status::InvalidStride);
    assert_eq!(f(16, 16, usize::MAX, 16 * 64).unwrap_err().status, Status::SizeOverflow);
    assert_eq!(f(16, 16, usize::MAX / 8, 16 * 64).unwrap_err().status, Status::SizeOverflow);
    // Exactly stride*(h-1) + w*bpp is enough; one byte less is not.
    assert!(f(16, 16, 100, 100 * 15 + 64).is_ok());
    assert_eq!(f(16, 16, 100, 100 * 15 + 63).unwrap_err().status, Status::BufferTooSmall);
    assert_eq!(Frame::rgba_tight(&buf, 8193, 1).unwrap_err().status, Status::InvalidSize);
    assert_eq!(Frame::required_len(8192, 8192, 8192 * 4, PixelFormat::Rgba8).unwrap(), 8192 * 8192 * 4);
    assert_eq!(Frame::required_len(16, 16, 48, PixelFormat::Rgb8).unwrap(), 48 * 16);
}

#[test]
fn every_layout_gives_identical_output() {
    let (w, h) = (97, 61);
    let rgb = test_rgb(w, h);
    let reference = Frame::rgb_tight(&rgb, w, h).unwrap();
    let want_model = reference.to_model_input(64, 48);
    let want_lin = reference.to_linear_rgb(32, 24);
    for format in [PixelFormat::Rgba8, PixelFormat::Bgra8, PixelFormat::Rgb8] {
        for pad in [0, 1, 13] {
            for origin in [Origin::TopLeft, Origin::BottomLeft] {
                let (buf, stride) = relayout(&rgb, w, h, format, pad, origin);
                let fr = Frame::new(&buf, w, h, stride, format, origin, Encoding::Srgb).unwrap();
                assert_eq!(fr.to_model_input(64, 48), want_model, "{format:?} pad {pad} {origin:?}");
                assert_eq!(fr.to_linear_rgb(32, 24), want_lin, "{format:?} pad {pad} {origin:?}");
            }
        }
    }
}

#[test]
fn same_size_is_exact_and_oriented() {
    // No resize: the values are the bytes / 255, in NCHW with row 0 = top.
    let (w, h) = (16, 16);
    let rgb = test_rgb(w, h);
    let (buf, stride) = relayout(&rgb, w, h, PixelFormat::Bgra8, 3, Origin::BottomLeft);
    let fr = Frame::new(&buf, w, h, stride, PixelFormat::Bgra8, Origin::BottomLeft, Encoding::Srgb).unwrap();
    let m = fr.to_model_input(w, h);
    let plane = (w * h) as usize;
    for i in 0..plane {
        for c in 0..3 {
            assert_eq!(m[c * plane + i], rgb[i * 3 + c] as f32 / 255.0);
        }
    }
    assert_eq!(fr.to_rgb8(w, h), rgb);
}

#[test]
fn box_downscale_is_an_area_average() {
    // 4x4 blocks of alternating 0/255 columns average to 127 or 128 (u8 rounding), a
    // checkerboard would alias to 0 or 255 with point sampling.
    let (w, h) = (64, 64);
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    for y in 0..h as usize {
        for x in 0..w as usize {
            let v = if (x + y) % 2 == 0 { 255 } else { 0 };
            rgb[(y * w as usize + x) * 3..][..3].fill(v);
        }
    }
    let fr = Frame::rgb_tight(&rgb, w, h).unwrap();
    for v in fr.to_rgb8(16, 16) {
        assert!((127..=128).contains(&v), "{v}");
    }
    // Uniform images stay exact at any size.
    let solid = vec![200u8; 1920 * 1080 * 4];
    let fr = Frame::rgba_tight(&solid, 1920, 1080).unwrap();
    assert!(fr.to_model_input(128, 96).iter().all(|&v| v == 200.0 / 255.0));
}

#[test]
fn saturation_scan_finds_single_clipped_pixels_in_any_layout() {
    let (w, h) = (256u32, 192u32);
    let mut rgb = vec![100u8; (w * h * 3) as usize];
    // One clipped pixel (only its green channel saturates) at column 10, row 20.
    rgb[((20 * w + 10) * 3) as usize..][..3].copy_from_slice(&[200, 255, 50]);
    let lut = colour::srgb8_to_linear_table();
    for format in [PixelFormat::Rgba8, PixelFormat::Bgra8, PixelFormat::Rgb8] {
        for origin in [Origin::TopLeft, Origin::BottomLeft] {
            let (buf, stride) = relayout(&rgb, w, h, format, 5, origin);
            let fr = Frame::new(&buf, w, h, stride, format, origin, Encoding::Srgb).unwrap();
            let mut cells = vec![CellSaturation::default(); 64 * 48];
            assert_eq!(fr.scan_saturation(64, 48, &mut cells), 1, "{format:?} {origin:?}");
            let c = cells[5 * 64 + 2];
            assert_eq!((c.samples, c.clipped), (16, 1));
            assert_eq!(c.clipped_linear, [lut[200], lut[255], lut[50]]);
            assert!((c.unclipped_linear[0] - 15.0 * lut[100]).abs() < 1e-5);
            assert_eq!(cells.iter().map(|c| c.clipped).sum::<u32>(), 1);
            assert!(cells.iter().all(|c| c.samples == 16));
        }
    }
    // A large frame is sampled, about 4x4 per cell; a clipped block bigger than the step is seen.
    let (w, h) = (1920u32, 1080u32);
    let mut big = vec![0u8; (w * h * 4) as usize];
    for y in 500..520 {
        for x in 900..920 {
            big[((y * w + x) * 4) as usize..][..4].fill(255);
        }
    }
    let fr = Frame::rgba_tight(&big, w, h).unwrap();
    let mut cells = vec![CellSaturation::default(); 64 * 48];
    assert!(fr.scan_saturation(64, 48, &mut cells) > 0);
    let samples: u32 = cells.iter().map(|c| c.samples).sum();
    assert!(samples < 64 * 48 * 40, "{samples} samples");
}

#[test]
fn encodings() {
    let buf = [[255u8, 128, 0, 255]; 256].concat();
    let srgb = Frame::rgba_tight(&buf, 16, 16).unwrap();
    let lin = Frame::new(&buf, 16, 16, 64, PixelFormat::Rgba8, Origin::TopLeft, Encoding::Linear).unwrap();
    let l = srgb.to_linear_rgb(4, 4);
    assert!((l[0] - 1.0).abs() < 1e-6 && (l[1] - 0.215_861).abs() < 1e-5 && l[2] == 0.0);
    let l = lin.to_linear_rgb(4, 4);
    assert_eq!(&l[..3], &[1.0, 128.0 / 255.0, 0.0]);
    // Linear frames are sRGB-encoded for the model.
    let m = lin.to_model_input(4, 4);
    assert!((m[16] - crate::colour::linear_to_srgb(128.0 / 255.0)).abs() < 1e-7);
    assert!((m[16] - 0.736_65).abs() < 1e-4, "{}", m[16]);
}

#[test]
fn clipped_fraction_follows_the_rule() {
    // 16x16 BGRA with a stride gap: one pixel per row has B = 255 (stored first), one has
    // only alpha = 255 (not clipped), the rest are 254 everywhere.
    let mut buf = vec![254u8; 16 * 72];
    for y in 0..16 {
        buf[y * 72] = 255; // pixel 0: blue channel saturated
        buf[y * 72 + 4 + 3] = 255; // pixel 1: alpha only
        buf[y * 72 + 64..y * 72 + 72].fill(255); // the stride padding is not a pixel
    }
    let f = Frame::new(&buf, 16, 16, 72, PixelFormat::Bgra8, Origin::BottomLeft, Encoding::Srgb).unwrap();
    assert_eq!(f.clipped_fraction(), 1.0 / 16.0);
    assert!(is_clipped([0, 255, 0]) && !is_clipped([254, 254, 254]));
}

/// The clipped pixels of row `y` of `fr` as column ranges, found pixel by pixel (the test's own
/// reading of [`is_clipped`], independent of the blob scan's runs).
fn naive_runs(fr: &Frame<'_>, y: usize) -> Vec<std::ops::Range<usize>> {
    let (bpp, offs) = (fr.format.bytes_per_pixel(), fr.format.rgb_offsets());
    let row = fr.row_bytes(y);
    let clipped: Vec<bool> =
        row.chunks_exact(bpp).map(|p| is_clipped([p[offs[0]], p[offs[1]], p[offs[2]]])).collect();
    let mut out = Vec::new();
    let mut x = 0;
    while x < clipped.len() {
        if clipped[x] {
            let x0 = x;
            while x < clipped.len() && clipped[x] {
                x += 1;
            }
            out.push(x0..x);
        } else {
            x += 1;
        }
    }
    out
}

#[test]
fn saturation_from_runs_is_the_scan_bit_for_bit() {
    // Sizes that divide the grid and that do not, every layout, blobs of every shape (single
    // pixels, runs across cell borders, whole white rows, one channel at 255), sRGB and linear.
    for (w, h) in [(256u32, 192u32), (250, 190), (300, 200), (64, 48), (511, 383)] {
        let mut s = w * 7 + h;
        let mut rgb = test_rgb(w, h);
        for (i, v) in rgb.iter_mut().enumerate() {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let (x, y) = ((i / 3) % w as usize, (i / 3) / w as usize);
            let disc = (x as i32 - 40).pow(2) + (y as i32 - 30).pow(2) < 200;
            if disc || y == 100 || (s >> 28) == 0 || (x % 37 == 3 && i % 3 == 1) {
                *v = 255;
            }
        }
        for format in [PixelFormat::Rgba8, PixelFormat::Bgra8, PixelFormat::Rgb8] {
            for (origin, encoding) in
                [(Origin::TopLeft, Encoding::Srgb), (Origin::BottomLeft, Encoding::Linear)]
            {
                let (buf, stride) = relayout(&rgb, w, h, format, 3, origin);
                let fr = Frame::new(&buf, w, h, stride, format, origin, encoding).unwrap();
                let (mut want, mut got) = (
                    vec![CellSaturation::default(); 64 * 48],
                    vec![CellSaturation { samples: 9, ..Default::default() }; 64 * 48],
                );
                let n = fr.scan_saturation(64, 48, &mut want);
                assert!(n > 0);
                let m = fr.scan_saturation_with_runs(64, 48, &mut got, |y| naive_runs(&fr, y).into_iter());
                assert_eq!(m, Some(n), "{w}x{h} {format:?} {origin:?}");
                assert!(want == got, "{w}x{h} {format:?} {origin:?}: cells differ");
                // The counts alone: the same samples and clipped samples, no sums.
                let mut counts = vec![CellSaturation { samples: 9, ..Default::default() }; 64 * 48];
                assert_eq!(fr.scan_clipped(64, 48, &mut counts), n);
                let no_sums = |c: &CellSaturation| CellSaturation {
                    samples: c.samples,
                    clipped: c.clipped,
                    ..Default::default()
                };
                assert!(
                    counts.iter().zip(&want).all(|(c, f)| *c == no_sums(f)),
                    "{w}x{h} {format:?}: counts differ"
                );
            }
        }
    }
    // A frame sampled more sparsely than every pixel is left to the scan.
    let big = vec![255u8; 1024 * 768 * 4];
    let fr = Frame::rgba_tight(&big, 1024, 768).unwrap();
    let mut cells = vec![CellSaturation { samples: 9, ..Default::default() }; 64 * 48];
    assert_eq!(fr.scan_saturation_with_runs(64, 48, &mut cells, |y| naive_runs(&fr, y).into_iter()), None);
    assert!(cells.iter().all(|c| c.samples == 9), "nothing written");
}
