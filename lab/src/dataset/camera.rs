//! The camera of a view: the perspective render of its world ([`render_linear`]), auto-exposure
//! ([`auto_exposure`]), what the camera does to the exposed image ([`develop`]: blur, sensor
//! noise, the response curve quantised to 8 bits ([`Quantiser`]), JPEG), and the CIELUV target
//! of the final frame ([`frame_luv`]).
use glam::{Mat3, Quat, Vec3};

use super::view::{view_seed, ViewParams};
use super::world::World;
use super::{FRAME_H, FRAME_W, LUV_H, LUV_W};
use crate::panorama::fast_atan2;
use crate::random::Rng;
use envlight::colour::{linear_rgb_to_luv, luminance, srgb8_to_linear_table, srgb_to_linear};
use envlight::error::Error;

/// Renders the linear-radiance perspective view (no exposure), `FRAME_H×FRAME_W×3`.
pub fn render_linear(world: &World, q_cam_to_world: Quat, hfov_deg: f32, ss: usize) -> Vec<f32> {
    render_linear_sized(world, q_cam_to_world, hfov_deg, ss, FRAME_W, FRAME_H)
}

pub fn render_linear_sized(
    world: &World,
    q_cam_to_world: Quat,
    hfov_deg: f32,
    ss: usize,
    w: usize,
    h: usize,
) -> Vec<f32> {
    let m = Mat3::from_quat(q_cam_to_world);
    let tx = (hfov_deg.to_radians() * 0.5).tan();
    let ty = tx * h as f32 / w as f32;
    let (cx, cy, cz) = (m.x_axis, m.y_axis, m.z_axis);
    let inv = 1.0 / (ss * ss) as f32;
    let mut out = vec![0.0f32; w * h * 3];
    let step_x = 2.0 * tx / w as f32;
    let step_y = 2.0 * ty / h as f32;
    // One sub-row of samples at a time, in structure-of-arrays form, so that the direction,
    // warp and atan2 maths vectorise; the bilinear fetches follow as a gather.
    let n = w * ss;
    let xs: Vec<f32> = (0..n).map(|k| -tx + (k as f32 + 0.5) / ss as f32 * step_x).collect();
    let (mut dx, mut dy, mut dz) = (vec![0.0f32; n], vec![0.0f32; n], vec![0.0f32; n]);
    let (mut u, mut v) = (vec![0.0f32; n], vec![0.0f32; n]);
    let t = world.translation;
    let t2 = t.length_squared();
    let g = world.gains;
    for j in 0..h {
        let row = &mut out[j * w * 3..(j + 1) * w * 3];
        for b in 0..ss {
            let y = ty - (j as f32 + (b as f32 + 0.5) / ss as f32) * step_y;
            let base = cy * y + cz;
            for k in 0..n {
                dx[k] = base.x + cx.x * xs[k];
                dy[k] = base.y + cx.y * xs[k];
                dz[k] = base.z + cx.z * xs[k];
            }
            if t != Vec3::ZERO {
                for k in 0..n {
                    let il = 1.0 / (dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k]).sqrt();
                    let (ex, ey, ez) = (dx[k] * il, dy[k] * il, dz[k] * il);
                    let bb = t.x * ex + t.y * ey + t.z * ez;
                    let s = -bb + (bb * bb - t2 + 1.0).max(0.0).sqrt();
                    dx[k] = t.x + s * ex;
                    dy[k] = t.y + s * ey;
                    dz[k] = t.z + s * ez;
                }
            }
            if world.mirror {
                dx.iter_mut().for_each(|x| *x = -*x);
            }
            for k in 0..n {
                let horiz = (dx[k] * dx[k] + dz[k] * dz[k]).sqrt();
                u[k] = 0.5 + fast_atan2(dx[k], dz[k]) * (0.5 / std::f32::consts::PI);
                v[k] = fast_atan2(horiz, dy[k]) * (1.0 / std::f32::consts::PI);
            }
            for i in 0..w {
                let mut acc = [0.0f32; 3];
                for a in 0..ss {
                    let k = i * ss + a;
                    let c = world.pano.sample_uv(u[k], v[k]);
                    acc[0] += c[0];
                    acc[1] += c[1];
                    acc[2] += c[2];
                }
                row[i * 3] += acc[0];
                row[i * 3 + 1] += acc[1];
                row[i * 3 + 2] += acc[2];
            }
        }
        for px in row.chunks_exact_mut(3) {
            px[0] *= inv * g[0];
            px[1] *= inv * g[1];
            px[2] *= inv * g[2];
        }
    }
    out
}

/// 8-bit quantiser of a response curve: code(x) = round(255·f(clip(x))) computed as the number
/// of decision thresholds `f⁻¹((v − ½)/255)`, v = 1..=255, that x reaches. Exact and ~10× faster
/// than evaluating the curve per value.
pub struct Quantiser {
    thresholds: [f32; 255],
    /// `start[i]` = the code of `i / LUT_SIZE`, the first candidate for values in that bin.
    start: Vec<u8>,
}

const LUT_SIZE: usize = 4096;

impl Quantiser {
    pub fn srgb() -> &'static Quantiser {
        static Q: std::sync::OnceLock<Quantiser> = std::sync::OnceLock::new();
        Q.get_or_init(|| Quantiser::from_inverse(|e| srgb_to_linear(e as f32) as f64))
    }

    /// Pure gamma response `f(x) = x^(1/γ)`.
    pub fn gamma(g: f32) -> Quantiser {
        Quantiser::from_inverse(|e| e.powf(g as f64))
    }

    /// The quantiser of any increasing response `f` on [0, 1] with `f(0) = 0`, `f(1) = 1`, given
    /// by its inverse `inv(y) = f⁻¹(y)` (code fraction → linear value).
    pub fn from_inverse(inv: impl Fn(f64) -> f64) -> Quantiser {
        let mut thresholds = [0.0f32; 255];
        for (k, t) in thresholds.iter_mut().enumerate() {
            *t = inv((k as f64 + 0.5) / 255.0) as f32;
        }
        let start = (0..=LUT_SIZE)
            .map(|i| thresholds.partition_point(|t| *t <= i as f32 / LUT_SIZE as f32) as u8)
            .collect();
        Quantiser { thresholds, start }
    }

    /// The code of `x`: a table lookup, then a short walk over the thresholds in its bin.
    #[inline]
    pub fn code(&self, x: f32) -> u8 {
        if x.is_nan() || x <= 0.0 {
            return 0; // also NaN; every threshold is > 0
        }
        if x >= 1.0 {
            return 255;
        }
        let mut c = self.start[(x * LUT_SIZE as f32) as usize] as usize;
        while c < 255 && self.thresholds[c] <= x {
            c += 1;
        }
        c as u8
    }
}

/// Median luminance (element of rank ⌊N/2⌋) of a linear RGB image.
pub fn median_luminance(rgb: &[f32]) -> f32 {
    let mut lum: Vec<f32> = rgb.chunks_exact(3).map(|c| luminance([c[0], c[1], c[2]])).collect();
    if lum.is_empty() {
        return 0.0;
    }
    let mid = lum.len() / 2;
    let (_, m, _) = lum.select_nth_unstable_by(mid, f32::total_cmp);
    *m
}

/// Auto-exposure: `k = target / median`, falling back to the mean luminance of the view and
/// then of the whole panorama when the median is zero (a mostly black view).
pub fn auto_exposure(rgb: &[f32], target: f32, pano_mean: f64) -> (f32, f32) {
    let median = median_luminance(rgb);
    let base = if median > 1e-12 {
        median
    } else {
        let n = (rgb.len() / 3).max(1) as f64;
        let mean = rgb.chunks_exact(3).map(|c| luminance([c[0], c[1], c[2]]) as f64).sum::<f64>() / n;
        if mean > 1e-12 {
            mean as f32
        } else {
            pano_mean as f32
        }
    };
    (target / base, median)
}

/// What the camera does to the exposed linear image `lin` (`FRAME_H×FRAME_W×3`, k·L) of the
/// view `params`: optional blur and sensor noise (on linear values, before clipping), then its
/// response curve quantised to 8 bits (sRGB, or a pure gamma), then optional JPEG compression.
/// Returns the frame, sRGB (or the view's response) 8-bit, row 0 = top.
pub fn develop(lin: &mut [f32], params: &ViewParams) -> Result<Vec<u8>, Error> {
    if params.blur_sigma > 0.0 {
        gaussian_blur(lin, FRAME_W, FRAME_H, params.blur_sigma);
    }
    if params.noise != [0.0; 2] {
        // Its own stream, seeded by the view, so noise never moves any other draw.
        let mut r = Rng::new(view_seed(0x6e6f697365, &params.panorama, params.view), 2);
        add_sensor_noise(lin, params.noise, &mut r);
    }
    let gq;
    let quant = if params.gamma > 0.0 {
        gq = Quantiser::gamma(params.gamma);
        &gq
    } else {
        Quantiser::srgb()
    };
    let frame: Vec<u8> = lin.iter().map(|v| quant.code(*v)).collect();
    if params.jpeg_quality > 0 {
        return jpeg_roundtrip(&frame, FRAME_W, FRAME_H, params.jpeg_quality);
    }
    Ok(frame)
}

/// Sensor noise on linear values (before clipping and the response curve): shot noise and read
/// noise, `σ² = a·x + b²` for `noise = [a, b]`, Gaussian.
pub fn add_sensor_noise(lin: &mut [f32], noise: [f32; 2], rng: &mut Rng) {
    let [a, b] = noise;
    for v in lin.iter_mut() {
        let sigma = (a * v.max(0.0) + b * b).sqrt();
        *v += sigma * rng.normal();
    }
}

/// Motion blur along the rows of a `w × h` RGB image: a box of `length_px` pixels (the image
/// motion during the exposure), its two end taps weighted by the fraction they cover, edges
/// clamped. Lengths below one pixel leave the image as it is.
pub fn motion_blur_rows(img: &mut [f32], w: usize, h: usize, length_px: f32) {
    // Also NaN.
    if length_px.is_nan() || length_px <= 1.0 {
        return;
    }
    // Odd taps: ⌈L⌉ rounded up to odd, the excess split between the two end taps.
    let taps = (length_px.ceil() as usize) | 1;
    let end = (length_px - (taps - 2) as f32) / 2.0;
    let mut kernel = vec![1.0 / length_px; taps];
    kernel[0] = end / length_px;
    kernel[taps - 1] = end / length_px;
    blur_lines(img, h, w, w, 1, &kernel);
}

/// Gaussian blur of an RGB image, σ in pixels: a separable kernel over ±⌈3σ⌉ taps, edges
/// clamped.
///
/// Kept by hand instead of `image::imageops::blur` for a measured reason: image 0.25.10 sizes
/// its kernel by OpenCV's rule, `2·((σ − 0.8)/0.3 + 1) + 1` taps (at least 3), which for the σ
/// this augmentation draws (0.3–1.0) is 3 or 5 taps. Measured on an impulse, its σ = 0.8 blur
/// has a standard deviation of 0.69 px (this one: 0.80) and its σ = 1.0 blur 0.96 px (this
/// one: 1.00), and the width jumps where the rule switches from 3 to 5 taps (σ ≈ 0.95): the
/// `blur_sigma` recorded in the manifest would no longer be the blur applied. Speed is no
/// reason either way: on a 256×192 frame this one takes 1.4–2.4 ms, image's 1.5–2.8 ms (200
/// runs each for σ = 0.3, 0.5, 0.8, 1.0, on this 2-core machine under load).
fn gaussian_blur(img: &mut [f32], w: usize, h: usize, sigma: f32) {
    let r = (3.0 * sigma).ceil() as isize;
    let mut k: Vec<f32> = (-r..=r).map(|i| (-(i * i) as f32 / (2.0 * sigma * sigma)).exp()).collect();
    let s: f32 = k.iter().sum();
    k.iter_mut().for_each(|v| *v /= s);
    blur_lines(img, h, w, w, 1, &k); // rows
    blur_lines(img, w, h, 1, w, &k); // columns
}

/// Convolves `count` lines of `len` RGB pixels with the odd-length `kernel`, in place, edges
/// clamped: line `i` starts at pixel `i · line_step`, and its pixels are `step` pixels apart.
fn blur_lines(img: &mut [f32], count: usize, len: usize, line_step: usize, step: usize, kernel: &[f32]) {
    let r = kernel.len() / 2;
    let mut line = vec![[0.0f32; 3]; len + 2 * r];
    for i in 0..count {
        let at = |j: usize| (i * line_step + j * step) * 3;
        for (k, px) in line.iter_mut().enumerate() {
            let o = at(k.saturating_sub(r).min(len - 1));
            *px = [img[o], img[o + 1], img[o + 2]];
        }
        for j in 0..len {
            let mut acc = [0.0f32; 3];
            for (kv, px) in kernel.iter().zip(&line[j..j + kernel.len()]) {
                for c in 0..3 {
                    acc[c] += kv * px[c];
                }
            }
            img[at(j)..at(j) + 3].copy_from_slice(&acc);
        }
    }
}

fn jpeg_roundtrip(frame: &[u8], w: usize, h: usize, quality: u8) -> Result<Vec<u8>, Error> {
    use image::ImageEncoder;
    let mut buf = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut buf, quality)
        .write_image(frame, w as u32, h as u32, image::ExtendedColorType::Rgb8)
        .map_err(|e| Error::invalid_argument(format!("jpeg encode: {e}")))?;
    let img = image::load_from_memory_with_format(&buf, image::ImageFormat::Jpeg)
        .map_err(|e| Error::invalid_argument(format!("jpeg decode: {e}")))?;
    Ok(img.into_rgb8().into_raw())
}

/// CIELUV of an sRGB-encoded 8-bit frame, box-averaged (in linear light) by `FRAME_W/LUV_W`.
pub fn frame_luv(frame: &[u8]) -> Vec<[f32; 3]> {
    let dec = srgb8_to_linear_table();
    let f = FRAME_W / LUV_W;
    let mut out = Vec::with_capacity(LUV_W * LUV_H);
    let norm = 1.0 / (f * f) as f32;
    for y in 0..LUV_H {
        for x in 0..LUV_W {
            let mut acc = [0.0f32; 3];
            for sy in 0..f {
                let row = (y * f + sy) * FRAME_W;
                for sx in 0..f {
                    let i = (row + x * f + sx) * 3;
                    for c in 0..3 {
                        acc[c] += dec[frame[i + c] as usize];
                    }
                }
            }
            out.push(linear_rgb_to_luv(acc.map(|v| v * norm)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiser_matches_direct_rounding() {
        let q = Quantiser::srgb();
        for i in 0..20000 {
            let x = i as f32 / 15000.0 - 0.1;
            let direct = envlight::colour::linear_to_display(x);
            let c = q.code(x);
            assert!((c as i32 - direct as i32).abs() <= 1, "{x}: {c} vs {direct}");
        }
        assert_eq!(q.code(f32::NAN), 0);
        for i in 0..200_000 {
            let x = i as f32 / 150_000.0 - 0.01;
            let exact = q.thresholds.partition_point(|t| *t <= x) as u8;
            assert_eq!(q.code(x), exact, "{x}");
        }
        assert_eq!(q.code(2.0), 255);
        assert_eq!(q.code(0.0), 0);
        let g = Quantiser::gamma(2.0);
        assert_eq!(g.code(0.25), 128); // sqrt(0.25)*255 = 127.5 -> 128
    }

    /// The blur is the separable Gaussian it says: on an impulse, the response is the sampled
    /// Gaussian of that σ (normalised), the same in both directions, and edges keep the mean.
    #[test]
    fn blur_is_a_normalised_gaussian_with_clamped_edges() {
        let (w, h) = (33usize, 21usize);
        let mut img = vec![0.0f32; w * h * 3];
        let c = (10 * w + 16) * 3;
        img[c..c + 3].copy_from_slice(&[1.0, 2.0, 3.0]);
        let sigma = 0.8f32;
        gaussian_blur(&mut img, w, h, sigma);
        let g = |d: f32| (-d * d / (2.0 * sigma * sigma)).exp();
        let norm: f32 = (-3..=3).map(|d| g(d as f32)).sum();
        for (dx, dy) in [(0i32, 0i32), (1, 0), (0, 1), (2, -1), (3, 3)] {
            let want = g(dx as f32) * g(dy as f32) / (norm * norm);
            let o = ((10 + dy) as usize * w + (16 + dx) as usize) * 3;
            for ch in 0..3 {
                let got = img[o + ch] / (ch + 1) as f32;
                assert!((got - want).abs() < 1e-6, "({dx}, {dy}) ch {ch}: {got} vs {want}");
            }
        }
        assert_eq!(img[(10 * w + 20) * 3], 0.0, "nothing beyond 3σ");
        let mut flat = vec![0.25f32; w * h * 3];
        gaussian_blur(&mut flat, w, h, 1.0);
        assert!(flat.iter().all(|v| (v - 0.25).abs() < 1e-6));
    }

    /// Motion blur spreads an impulse over `length` pixels of its row, ends weighted by the
    /// fraction they cover, and keeps the energy.
    #[test]
    fn motion_blur_is_a_box_along_the_rows() {
        let (w, h) = (21usize, 3usize);
        let mut img = vec![0.0f32; w * h * 3];
        let c = (w + 10) * 3;
        img[c] = 1.0;
        motion_blur_rows(&mut img, w, h, 4.4);
        let row: Vec<f32> = (0..w).map(|x| img[(w + x) * 3]).collect();
        let want = [0.7 / 4.4, 1.0 / 4.4, 1.0 / 4.4, 1.0 / 4.4, 0.7 / 4.4];
        for (d, wv) in want.iter().enumerate() {
            assert!((row[8 + d] - wv).abs() < 1e-6, "{row:?}");
        }
        assert!((row.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(img[..w * 3].iter().chain(&img[2 * w * 3..]).all(|&v| v == 0.0), "rows stay apart");
        let before = img.clone();
        motion_blur_rows(&mut img, w, h, 0.9);
        assert_eq!(img, before, "under a pixel: no blur");
    }
}
