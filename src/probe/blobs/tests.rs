//! The blob scan's tests: closed-form features, and the run-length scan against the labelling
//! it replaced ([`super::reference`]) on structured and random frames.

use super::reference::OldScan;
use super::*;
use crate::frame::{Encoding, Origin, PixelFormat, MIN_FRAME_SIZE};
use proptest::prelude::*;

/// A `w × h` RGB8 frame of code `bg` with the listed pixels set to `code`.
fn frame_with(w: usize, h: usize, bg: [u8; 3], px: &[(usize, usize, [u8; 3])]) -> Vec<u8> {
    let mut buf: Vec<u8> = (0..w * h).flat_map(|_| bg).collect();
    for &(x, y, c) in px {
        buf[(y * w + x) * 3..][..3].copy_from_slice(&c);
    }
    buf
}

fn square(x0: usize, y0: usize, side: usize, c: [u8; 3]) -> Vec<(usize, usize, [u8; 3])> {
    (0..side * side).map(|i| (x0 + i % side, y0 + i / side, c)).collect()
}

fn feature(scan: &BlobScan, blob: usize, name: &str) -> f32 {
    let i = FEATURE_NAMES.iter().position(|n| *n == name).unwrap();
    scan.features()[scan.blobs()[blob].row.unwrap() as usize][i]
}

#[test]
fn a_white_square_on_grey_has_its_closed_form_features() {
    let (w, h) = (256, 192);
    let grey = [100u8, 120, 140];
    let buf = frame_with(w, h, grey, &square(103, 51, 3, [255; 3]));
    let frame = Frame::rgb_tight(&buf, w as u32, h as u32).unwrap();
    let mut scan = BlobScan::new();
    scan.scan(&frame, 75.0);
    assert_eq!(scan.grid(), (1, 256, 192));
    assert_eq!(scan.blobs().len(), 1);
    assert_eq!(scan.clipped_pixels(), 9);
    let lut = crate::colour::srgb8_to_linear_table();
    let g = grey.map(|v| lut[v as usize]);
    let f = |n: &str| feature(&scan, 0, n);
    assert!((f("ln_pixels") - 9f32.ln()).abs() < 1e-6);
    assert!((f("ln_share") - (9.0 / (256.0 * 192.0f32)).ln()).abs() < 1e-5);
    let t = 2.0 * 37.5f32.to_radians().tan() / 256.0;
    assert!((f("ln_solid_angle") - (9.0 * t * t).ln()).abs() < 1e-5);
    assert_eq!((f("ln_bbox_aspect"), f("fill")), (0.0, 1.0));
    assert!((f("boundary_share") - 8.0 / 9.0).abs() < 1e-6);
    assert_eq!(f("border_share"), 0.0);
    assert!((f("centre_v") - 52.5 / 192.0).abs() < 1e-6);
    for n in ["clip_r", "clip_g", "clip_b", "clip_all", "read_r", "read_g", "read_b", "read_min"] {
        assert_eq!(f(n), 1.0, "{n}");
    }
    // Every ring is the grey background: no falloff, the grey's colour, and a first ring of
    // the 16 pixels around a 3×3 square.
    for d in 1..=4 {
        assert!((f(&format!("ln_ring{d}")) - luminance(g).ln()).abs() < 1e-5);
    }
    assert!((f("ln_ring1_max") - luminance(g).ln()).abs() < 1e-5);
    assert!(f("falloff_12").abs() < 1e-6 && f("falloff_14").abs() < 1e-6);
    assert!((f("rim_ln_rg") - (g[0] / g[1]).ln()).abs() < 1e-5);
    assert!((f("rim_ln_bg") - (g[2] / g[1]).ln()).abs() < 1e-5);
    assert!((f("ln_ring1_per_pixel") - (16.0f32 / 9.0).ln()).abs() < 1e-6);
    assert!((f("frame_ln_blobs") - 2f32.ln()).abs() < 1e-6);
    assert!(
        (f("frame_ln_mean") - luminance(g).ln()).abs() < 1e-4,
        "the subsample (every 4th pixel from 2) misses the square"
    );
    assert_eq!((f("frame_bright"), f("share_of_clipped")), (0.0, 1.0));
}

#[test]
fn clip_pattern_falloff_connectivity_and_the_frame_edge() {
    let (w, h) = (64, 48);
    let mut px = vec![(10, 10, [255, 200, 255]), (11, 11, [255, 255, 255])]; // diagonal: one blob
    px.extend([(12, 10, [255, 128, 0])]); // touches (11, 11) diagonally
    px.extend(square(0, 30, 3, [255, 255, 0])); // on the left edge
    for x in 9..=13 {
        // A bright first ring above the first blob.
        px.push((x, 9, [250, 250, 250]));
    }
    let buf = frame_with(w, h, [20, 20, 20], &px);
    let frame = Frame::rgb_tight(&buf, w as u32, h as u32).unwrap();
    let mut scan = BlobScan::new();
    scan.scan(&frame, 75.0);
    assert_eq!(scan.blobs().len(), 2);
    let f = |b, n| feature(&scan, b, n);
    assert!((f(0, "clip_r") - 1.0).abs() < 1e-6);
    assert!((f(0, "clip_g") - 1.0 / 3.0).abs() < 1e-6 && (f(0, "clip_b") - 2.0 / 3.0).abs() < 1e-6);
    assert!((f(0, "clip_all") - 1.0 / 3.0).abs() < 1e-6);
    let lut = crate::colour::srgb8_to_linear_table();
    assert!((f(0, "read_min") - (lut[200] + 1.0) / 3.0).abs() < 1e-6);
    assert!(f(0, "falloff_12") > 1.0, "a bright rim falls off");
    assert!(f(0, "ln_ring1_max") > f(0, "ln_ring2"));
    assert!((f(1, "border_share") - 3.0 / 9.0).abs() < 1e-6);
    assert_eq!(f(1, "clip_b"), 0.0);
    assert!((f(1, "share_of_clipped") - 9.0 / 12.0).abs() < 1e-6);
    // Labels are stamps: a second scan of another frame starts afresh.
    let buf2 = frame_with(w, h, [20, 20, 20], &square(30, 30, 2, [255; 3]));
    scan.scan(&Frame::rgb_tight(&buf2, w as u32, h as u32).unwrap(), 75.0);
    assert_eq!((scan.blobs().len(), scan.clipped_pixels()), (1, 4));
}

#[test]
fn a_large_frame_reads_its_grid_and_layouts_agree() {
    // 1024×768 = 4 × (256×192): step 4, the grid is every 4th pixel.
    let (w, h) = (1024usize, 768usize);
    let buf = frame_with(w, h, [60, 60, 60], &square(400, 200, 20, [255; 3]));
    let frame = Frame::rgb_tight(&buf, w as u32, h as u32).unwrap();
    let mut scan = BlobScan::new();
    scan.scan(&frame, 75.0);
    assert_eq!(scan.grid(), (4, 256, 192));
    assert_eq!(scan.clipped_pixels(), 25, "a 20-pixel square is 5×5 grid pixels");
    // The same pixels as BGRA, bottom-up: the same features.
    let mut bgra = vec![0u8; w * h * 4];
    for y in 0..h {
        for x in 0..w {
            let s = &buf[(y * w + x) * 3..][..3];
            bgra[((h - 1 - y) * w + x) * 4..][..4].copy_from_slice(&[s[2], s[1], s[0], 7]);
        }
    }
    let f2 =
        Frame::new(&bgra, w as u32, h as u32, w * 4, PixelFormat::Bgra8, Origin::BottomLeft, Encoding::Srgb)
            .unwrap();
    let mut scan2 = BlobScan::new();
    scan2.scan(&f2, 75.0);
    assert_eq!(scan.features(), scan2.features());
}

#[test]
fn only_the_largest_blobs_are_described() {
    let (w, h) = (256, 192);
    // 400 isolated specks (every 4th pixel of a 80×20 block region) and one 3×3 lamp.
    let mut px: Vec<_> = (0..400).map(|i| (4 * (i % 50) + 20, 4 * (i / 50) + 100, [255u8; 3])).collect();
    px.extend(square(10, 10, 3, [255; 3]));
    let buf = frame_with(w, h, [30, 30, 30], &px);
    let mut scan = BlobScan::new();
    scan.scan(&Frame::rgb_tight(&buf, w as u32, h as u32).unwrap(), 75.0);
    assert_eq!(scan.blobs().len(), 401);
    assert_eq!(scan.features().len(), MAX_BLOBS);
    assert!(scan.blobs()[0].row.is_some(), "the lamp is described");
    assert_eq!(scan.blobs().iter().filter(|b| b.row.is_some()).count(), MAX_BLOBS);
    assert!(scan.features().iter().flatten().all(|v| v.is_finite()));
}

/// The features computed from sums of pixel values: the reference adds `f32`s in flood-fill
/// order, whose rounding grows with a blob's size, while the run-length scan's fixed-point sums
/// are exact; they must agree within `assert_like_reference`'s tolerance (5·10⁻⁵, relative
/// above 1). Every other feature comes from counts and must be bit-identical.
const SUMMED: [&str; 13] = [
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
];

/// A small LCG stream.
struct Lcg(u32);
impl Lcg {
    fn next(&mut self, m: u32) -> u32 {
        self.0 = self.0.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (self.0 >> 8) % m
    }
    /// A clipped pixel's codes: usually white, else one or two channels at 255.
    fn clipped(&mut self) -> [u8; 3] {
        match self.next(6) {
            0..=2 => [255; 3],
            3 => [255, self.next(255) as u8, self.next(256) as u8],
            4 => [self.next(255) as u8, 255, 255],
            _ => [self.next(256) as u8, self.next(256) as u8, 255],
        }
    }
}

/// Test frames, RGB8 `w × h`: noise around a gradient, then a clipped pattern.
fn pattern_frame(kind: u32, w: usize, h: usize, seed: u32) -> Vec<u8> {
    let mut r = Lcg(seed);
    let mut buf: Vec<u8> = (0..w * h)
        .flat_map(|i| {
            let base = (40 + (i % w) * 180 / w) as u32;
            let v = (base + r.next(30)).min(254) as u8;
            [v, v.saturating_sub(r.next(20) as u8), v.saturating_sub(r.next(40) as u8)]
        })
        .collect();
    let set = |buf: &mut Vec<u8>, r: &mut Lcg, x: usize, y: usize| {
        if x < w && y < h {
            let c = r.clipped();
            buf[(y * w + x) * 3..][..3].copy_from_slice(&c);
        }
    };
    match kind {
        // Specks and clusters at a random density.
        0 => {
            let density = 1 + r.next(40);
            for y in 0..h {
                for x in 0..w {
                    if r.next(100) < density {
                        set(&mut buf, &mut r, x, y);
                    }
                }
            }
        }
        // Discs, some touching the frame's edges.
        1 => {
            for _ in 0..1 + r.next(30) {
                let (cx, cy, rad) = (r.next(w as u32) as i64, r.next(h as u32) as i64, r.next(25) as i64);
                for y in (cy - rad).max(0)..(cy + rad + 1).min(h as i64) {
                    for x in (cx - rad).max(0)..(cx + rad + 1).min(w as i64) {
                        if (x - cx).pow(2) + (y - cy).pow(2) <= rad * rad {
                            set(&mut buf, &mut r, x as usize, y as usize);
                        }
                    }
                }
            }
        }
        // Rings with holes, combs and spirals: shapes whose runs merge late in union-find.
        2 => {
            let (cx, cy) = (w as f32 / 2.0, h as f32 / 2.0);
            for y in 0..h {
                for x in 0..w {
                    let (dx, dy) = (x as f32 - cx, y as f32 - cy);
                    let (rad, ang) = ((dx * dx + dy * dy).sqrt(), dy.atan2(dx));
                    let spiral = ((rad - 6.0 * ang).rem_euclid(std::f32::consts::TAU * 6.0)) < 5.0;
                    let comb = y % 9 < 6 && (x % 7 == 0 || y % 9 == 0) && x < w / 3;
                    let annulus = (20.0..24.0).contains(&rad);
                    if spiral && rad > 30.0 || comb || annulus {
                        set(&mut buf, &mut r, x, y);
                    }
                }
            }
        }
        // Diagonals and a checkerboard (connected only through corners), a full row and column.
        3 => {
            for i in 0..w.min(h) {
                set(&mut buf, &mut r, i, i);
                set(&mut buf, &mut r, w - 1 - i, i);
            }
            for y in h / 3..h / 3 + 20 {
                for x in w / 2..w / 2 + 20 {
                    if (x + y) % 2 == 0 {
                        set(&mut buf, &mut r, x, y);
                    }
                }
            }
            (0..w).for_each(|x| set(&mut buf, &mut r, x, h - 1));
            (0..h).for_each(|y| set(&mut buf, &mut r, 0, y));
        }
        // Most of the frame clipped (an over-exposed view), with dark islands.
        _ => {
            for y in 0..h {
                for x in 0..w {
                    if r.next(100) < 97 || (x / 8 + y / 8) % 5 != 0 {
                        set(&mut buf, &mut r, x, y);
                    }
                }
            }
        }
    }
    buf
}

/// The run-length scan against the reference on one frame: the same blobs (the same pixels,
/// in the same order), the same described ones, and the same features.
fn assert_like_reference(frame: &Frame<'_>, what: &str) {
    let (mut new, mut old) = (BlobScan::new(), OldScan::new());
    new.scan(frame, 75.0);
    old.scan(frame, 75.0);
    assert_eq!(new.grid(), old.grid(), "{what}");
    assert_eq!(new.blobs().len(), old.blobs().len(), "{what}: blob count");
    assert_eq!(new.clipped_pixels(), old.clipped_pixels(), "{what}");
    let gw = new.grid().1;
    for (i, (a, b)) in new.blobs().iter().zip(old.blobs()).enumerate() {
        let mut want: Vec<u32> = old.pixels()[b.start as usize..(b.start + b.len) as usize].to_vec();
        want.sort_unstable();
        let got: Vec<u32> = new.blob_pixels(a).map(|(x, y)| (y * gw + x) as u32).collect();
        assert_eq!(got, want, "{what}: pixels of blob {i}");
        assert_eq!((a.len, a.row), (b.len, b.row), "{what}: blob {i}");
        for c in 0..3 {
            assert!(
                (a.read[c] - b.read[c]).abs() <= 1e-4 * b.read[c],
                "{what}: blob {i} read {:?} {:?}",
                a.read,
                b.read
            );
        }
    }
    assert_eq!(new.features().len(), old.features().len(), "{what}");
    for (k, (a, b)) in new.features().iter().zip(old.features()).enumerate() {
        for (j, name) in FEATURE_NAMES.iter().enumerate() {
            if SUMMED.contains(name) {
                let tol = 5e-5 * b[j].abs().max(1.0);
                assert!(
                    (a[j] - b[j]).abs() <= tol,
                    "{what}: row {k} {name}: {} vs the reference's {}",
                    a[j],
                    b[j]
                );
            } else {
                assert_eq!(a[j].to_bits(), b[j].to_bits(), "{what}: row {k} {name}: {} vs {}", a[j], b[j]);
            }
        }
    }
}

#[test]
fn the_run_length_scan_gives_the_reference_features_on_random_and_structured_frames() {
    let mut scanned = 0;
    for seed in 0..60u32 {
        let kind = seed % 5;
        // Mostly 256×192; some odd and tiny grids, and a frame read every 2nd pixel.
        let (w, h) = match seed % 6 {
            4 => (37 + (seed as usize % 11), 16 + (seed as usize % 7)),
            5 => (512, 384),
            _ => (256, 192),
        };
        let buf = pattern_frame(kind, w, h, seed);
        let frame = Frame::rgb_tight(&buf, w as u32, h as u32).unwrap();
        assert_like_reference(&frame, &format!("kind {kind}, {w}x{h}, seed {seed}"));
        scanned += 1;
    }
    // Every layout, and linear-encoded frames.
    let (w, h) = (256usize, 192usize);
    let rgb = pattern_frame(1, w, h, 99);
    let mut bgra = vec![0u8; w * h * 4];
    for y in 0..h {
        for x in 0..w {
            let s = &rgb[(y * w + x) * 3..][..3];
            bgra[((h - 1 - y) * w + x) * 4..][..4].copy_from_slice(&[s[2], s[1], s[0], 255]);
        }
    }
    let bgra_frame =
        Frame::new(&bgra, w as u32, h as u32, w * 4, PixelFormat::Bgra8, Origin::BottomLeft, Encoding::Srgb)
            .unwrap();
    assert_like_reference(&bgra_frame, "BGRA bottom-up, alpha 255");
    let linear =
        Frame::new(&rgb, w as u32, h as u32, w * 3, PixelFormat::Rgb8, Origin::TopLeft, Encoding::Linear)
            .unwrap();
    assert_like_reference(&linear, "linear RGB");
    assert_eq!(scanned, 60);
}

#[test]
fn a_scan_reuses_its_buffers_and_forgets_the_previous_frame() {
    let (w, h) = (256usize, 192usize);
    let busy = pattern_frame(0, w, h, 5);
    let lamp = frame_with(w, h, [30, 30, 30], &square(100, 100, 4, [255; 3]));
    let mut scan = BlobScan::new();
    scan.scan(&Frame::rgb_tight(&busy, w as u32, h as u32).unwrap(), 75.0);
    assert!(scan.blobs().len() > MAX_BLOBS);
    scan.scan(&Frame::rgb_tight(&lamp, w as u32, h as u32).unwrap(), 75.0);
    assert_eq!((scan.blobs().len(), scan.clipped_pixels(), scan.runs().len()), (1, 16, 4));
    assert_eq!(scan.blob_pixels(&scan.blobs()[0]).next(), Some((100, 100)));
    assert_like_reference(&Frame::rgb_tight(&lamp, w as u32, h as u32).unwrap(), "after a busy frame");
}

/// A pixel code for the random frames: mostly unclipped (dark, mid, near the clip level), else
/// white or one or two channels at the clip level, in the patterns the clip features count.
fn code_of(k: u8) -> [u8; 3] {
    match k % 10 {
        0 => [12, 10, 8],
        1 => [120, 130, 90],
        2 => [254, 250, 240],
        3 | 4 => [250, 180, 60],
        5 | 6 => [255; 3],
        7 => [255, 200, 90],
        8 => [40, 255, 255],
        _ => [0, 0, 255],
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// Any mask on a small grid (16–48 × 16–36 pixels, the smallest frames there are: many
    /// blobs on the edges and corners, frames filled up to every pixel), with random codes: the
    /// run-length scan gives the reference's blobs, pixels and features (`assert_like_reference`).
    #[test]
    fn the_run_length_scan_gives_the_reference_features_on_any_mask(
        (w, h, keys) in (MIN_FRAME_SIZE as usize..=48, MIN_FRAME_SIZE as usize..=36)
            .prop_flat_map(|(w, h)| (Just(w), Just(h), prop::collection::vec(any::<u8>(), w * h))),
        clipped_share in 0u8..=10,
    ) {
        // `clipped_share` tilts the keys towards clipped codes (10: every pixel clipped).
        let buf: Vec<u8> = keys
            .iter()
            .flat_map(|&k| {
                let clipped = k % 10 < clipped_share;
                code_of(if clipped { 5 + k / 10 % 5 } else { k / 10 % 5 })
            })
            .collect();
        let frame = Frame::rgb_tight(&buf, w as u32, h as u32).unwrap();
        assert_like_reference(&frame, &format!("{w}x{h}, share {clipped_share}"));
    }
}
