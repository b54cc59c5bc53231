//! The picture of one turn (README "World-space probe"): seven frames of the turn, the probe's
//! world map after each of them, and the scores over the whole turn.
//!
//! Layout, 7 columns of 128 pixels:
//! * row 1: the camera frames (8-bit sRGB as the estimators saw them, 128×96);
//! * row 2: the probe's world map after that frame as an equirect image (128×64, the SH
//!   contract's equirect convention: centre column +z, top row +y), in that frame's units and
//!   sRGB-encoded like a frame; texels not seen yet are dark grey;
//! * row 3: over the turn's frames (x), irradiance nrmse of the fused estimate (orange) and of the
//!   single-frame CNN (blue), 0 at the bottom to 1 at the top, and the probe's coverage (green,
//!   0 to 1); thin grey ticks mark the frames of rows 1 and 2.

use image::{Rgb, RgbImage};

use super::score::TurnScores;
use super::Turn;
use crate::dataset::{FRAME_H, FRAME_W};
use envlight::colour::linear_to_display;
use envlight::probe::{ProbeEstimate, WorldProbe};
use envlight::sh;

pub const COLUMNS: usize = 7;
const TILE_W: usize = 128;
const THUMB_H: usize = 96;
const MAP_H: usize = 64;
const PLOT_H: usize = 220;

const FUSED: Rgb<u8> = Rgb([240, 140, 20]);
const SINGLE: Rgb<u8> = Rgb([60, 120, 230]);
const COVERAGE: Rgb<u8> = Rgb([60, 180, 80]);
const UNSEEN: [u8; 3] = [28, 28, 28];

/// The frames of rows 1 and 2: evenly spread, first and last included.
pub fn picked_frames(frames: usize) -> Vec<usize> {
    (0..COLUMNS).map(|c| c * (frames.max(1) - 1) / (COLUMNS - 1)).collect()
}

/// The probe's map as a 128×64 equirect tile in the frame's units (module docs).
pub fn map_tile(probe: &WorldProbe, estimate: &ProbeEstimate) -> Vec<[u8; 3]> {
    let (cube, map) = (probe.cube(), probe.map());
    let mut out = Vec::with_capacity(TILE_W * MAP_H);
    for y in 0..MAP_H {
        for x in 0..TILE_W {
            let d = sh::equirect_direction((x as f64 + 0.5) / TILE_W as f64, (y as f64 + 0.5) / MAP_H as f64);
            let t = cube.texel_of(d.as_vec3());
            out.push(if map.weight[t] > 0.0 {
                map.radiance[t].map(|v| linear_to_display(v * estimate.exposure))
            } else {
                UNSEEN
            });
        }
    }
    out
}

/// Draws the figure; `maps` are the tiles of [`map_tile`] after the frames of [`picked_frames`].
pub fn draw(turn: &Turn, scores: &TurnScores, maps: &[Vec<[u8; 3]>]) -> RgbImage {
    let w = COLUMNS * TILE_W;
    let h = THUMB_H + MAP_H + PLOT_H + 8;
    let mut img = RgbImage::from_pixel(w as u32, h as u32, Rgb([255, 255, 255]));
    let picks = picked_frames(turn.frames.len());
    for (col, &i) in picks.iter().enumerate() {
        if let Some(px) = &turn.frames[i].pixels {
            // Nearest-neighbour thumbnail of the 256×192 frame.
            for y in 0..THUMB_H {
                for x in 0..TILE_W {
                    let (sx, sy) = (x * FRAME_W / TILE_W, y * FRAME_H / THUMB_H);
                    let p = &px[(sy * FRAME_W + sx) * 3..][..3];
                    img.put_pixel((col * TILE_W + x) as u32, y as u32, Rgb([p[0], p[1], p[2]]));
                }
            }
        }
        if let Some(tile) = maps.get(col) {
            for y in 0..MAP_H {
                for x in 0..TILE_W {
                    img.put_pixel((col * TILE_W + x) as u32, (THUMB_H + y) as u32, Rgb(tile[y * TILE_W + x]));
                }
            }
        }
    }
    let top = THUMB_H + MAP_H + 8;
    let n = turn.frames.len().max(2);
    let xs = |i: usize| 8.0 + (w as f32 - 16.0) * i as f32 / (n - 1) as f32;
    let ys = |v: f64| (top + PLOT_H - 6) as f32 - (PLOT_H - 12) as f32 * v.clamp(0.0, 1.0) as f32;
    for gy in [0.0, 0.25, 0.5, 0.75, 1.0] {
        line(&mut img, (xs(0), ys(gy)), (xs(n - 1), ys(gy)), Rgb([225, 225, 225]));
    }
    for &i in &picks {
        line(&mut img, (xs(i), ys(0.0)), (xs(i), ys(1.0)), Rgb([200, 200, 200]));
    }
    let series: [(&[f64], Rgb<u8>); 2] = [(&scores.single, SINGLE), (&scores.fused, FUSED)];
    for (values, colour) in series {
        for i in 1..values.len() {
            thick_line(&mut img, (xs(i - 1), ys(values[i - 1])), (xs(i), ys(values[i])), colour);
        }
    }
    for i in 1..scores.coverage.len() {
        let (a, b) = (scores.coverage[i - 1] as f64, scores.coverage[i] as f64);
        thick_line(&mut img, (xs(i - 1), ys(a)), (xs(i), ys(b)), COVERAGE);
    }
    img
}

fn line(img: &mut RgbImage, a: (f32, f32), b: (f32, f32), c: Rgb<u8>) {
    let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
    for s in 0..=steps {
        let t = s as f32 / steps as f32;
        let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
        if x >= 0.0 && y >= 0.0 && (x as u32) < img.width() && (y as u32) < img.height() {
            img.put_pixel(x as u32, y as u32, c);
        }
    }
}

fn thick_line(img: &mut RgbImage, a: (f32, f32), b: (f32, f32), c: Rgb<u8>) {
    for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
        line(img, (a.0 + dx, a.1 + dy), (b.0 + dx, b.1 + dy), c);
    }
}
