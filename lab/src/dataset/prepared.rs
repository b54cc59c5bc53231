//! What every view of one panorama shares ([`PreparedPanorama`]), computed once when the
//! panorama is loaded: the world-space SH, the 64×32 irradiance copy, the 256×128 warp source
//! and the detected emitters.
use std::path::Path;
use std::sync::Mutex;

use glam::Vec3;

use super::emitters::{build_emitters, detect_emitters, Emitter};
use super::pool::file_name;
use super::{IRR_SRC_W, WARP_W};
use crate::panorama::Panorama;
use envlight::error::Error;
use envlight::sh::{self, ShCoefficients};

/// A 64×32 copy of a world in structure-of-arrays form (direction, radiance × solid angle) for
/// direct irradiance sums.
#[derive(Clone, Debug)]
pub struct IrradianceSource {
    dx: Vec<f32>,
    dy: Vec<f32>,
    dz: Vec<f32>,
    pub(super) wr: Vec<f32>,
    pub(super) wg: Vec<f32>,
    pub(super) wb: Vec<f32>,
}

impl IrradianceSource {
    pub fn new(p: &Panorama) -> Self {
        let n = p.width * p.height;
        let mut s = IrradianceSource {
            dx: Vec::with_capacity(n),
            dy: Vec::with_capacity(n),
            dz: Vec::with_capacity(n),
            wr: Vec::with_capacity(n),
            wg: Vec::with_capacity(n),
            wb: Vec::with_capacity(n),
        };
        for y in 0..p.height {
            let dw = sh::equirect_pixel_solid_angle(y, p.width, p.height);
            let v = (y as f64 + 0.5) / p.height as f64;
            for x in 0..p.width {
                let u = (x as f64 + 0.5) / p.width as f64;
                let d = sh::equirect_direction(u, v);
                let c = p.pixel(x, y);
                s.dx.push(d.x as f32);
                s.dy.push(d.y as f32);
                s.dz.push(d.z as f32);
                s.wr.push((c[0] as f64 * dw) as f32);
                s.wg.push((c[1] as f64 * dw) as f32);
                s.wb.push((c[2] as f64 * dw) as f32);
            }
        }
        s
    }

    /// `E(n) = Σ L(ω_j) max(0, n·ω_j) ΔΩ_j`, summed in 8 independent lanes (so the compiler
    /// vectorises it) and combined in f64.
    pub fn irradiance(&self, n: Vec3) -> [f32; 3] {
        const L: usize = 8;
        let (mut r, mut g, mut b) = ([0.0f32; L], [0.0f32; L], [0.0f32; L]);
        let chunks = self.dx.len() / L;
        for k in 0..chunks {
            let o = k * L;
            let (dx, dy, dz) = (&self.dx[o..o + L], &self.dy[o..o + L], &self.dz[o..o + L]);
            let (wr, wg, wb) = (&self.wr[o..o + L], &self.wg[o..o + L], &self.wb[o..o + L]);
            for l in 0..L {
                let c = (n.x * dx[l] + n.y * dy[l] + n.z * dz[l]).max(0.0);
                r[l] += c * wr[l];
                g[l] += c * wg[l];
                b[l] += c * wb[l];
            }
        }
        let mut out = [0.0f64; 3];
        for l in 0..L {
            out[0] += r[l] as f64;
            out[1] += g[l] as f64;
            out[2] += b[l] as f64;
        }
        for j in chunks * L..self.dx.len() {
            let c = (n.x * self.dx[j] + n.y * self.dy[j] + n.z * self.dz[j]).max(0.0) as f64;
            out[0] += c * self.wr[j] as f64;
            out[1] += c * self.wg[j] as f64;
            out[2] += c * self.wb[j] as f64;
        }
        out.map(|v| v as f32)
    }
}

/// A loaded panorama with what every view of it shares.
pub struct PreparedPanorama {
    pub name: String,
    pub pano: Panorama,
    /// World-space SH27 of the full-resolution panorama (f64 projection).
    pub sh_world: ShCoefficients,
    /// 64×32 box-downsampled world for irradiance.
    pub irr: IrradianceSource,
    /// 256×128 box-downsampled copy, the source of the warped world of translated views.
    pub warp_src: Panorama,
    /// Solid-angle-weighted mean luminance (exposure fallback for black views).
    pub mean_luminance: f64,
    /// Detected light sources, most powerful first (at most [`super::MAX_EMITTERS`]).
    pub emitters: Vec<Emitter>,
    /// Box factor from `pano` to `warp_src`.
    pub warp_factor: usize,
    /// Clean copies of `pano.data` that [`PreparedPanorama::edited_panorama`] reuses (at most
    /// one per concurrent edited view), so that an edited view only scales and restores its
    /// regions instead of copying and faulting in a fresh full-resolution buffer (~2.4 ms at
    /// 1024×512).
    pub(super) scratch: Mutex<Vec<Vec<f32>>>,
}

/// Largest integer factor ≤ `width / target` dividing both sides (so any 2:1 size works).
pub(super) fn box_factor(p: &Panorama, target_w: usize) -> usize {
    let mut f = (p.width / target_w).max(1);
    while f > 1 && (!p.width.is_multiple_of(f) || !p.height.is_multiple_of(f) || p.width / f < 8) {
        f -= 1;
    }
    f
}

impl PreparedPanorama {
    pub fn new(name: &str, pano: Panorama) -> Result<Self, Error> {
        let mean_luminance = pano.mean_luminance();
        if mean_luminance.is_nan() || mean_luminance <= 0.0 || !mean_luminance.is_finite() {
            return Err(Error::invalid_argument(format!(
                "panorama {name} has no light (mean luminance {mean_luminance})"
            )));
        }
        let sh_world = sh::project_equirect(&pano.data, pano.width, pano.height);
        let irr_factor = box_factor(&pano, IRR_SRC_W);
        let small = pano.downsample(irr_factor)?;
        let irr = IrradianceSource::new(&small);
        let warp_factor = box_factor(&pano, WARP_W);
        let warp_src = pano.downsample(warp_factor)?;
        let regions = detect_emitters(&pano, mean_luminance);
        let emitters = build_emitters(&pano, regions, irr_factor, warp_factor);
        Ok(PreparedPanorama {
            name: name.to_string(),
            pano,
            sh_world,
            irr,
            warp_src,
            mean_luminance,
            emitters,
            warp_factor,
            scratch: Mutex::new(Vec::new()),
        })
    }

    pub fn load(path: &Path) -> Result<Self, Error> {
        let name = file_name(path);
        PreparedPanorama::new(&name, Panorama::load(path)?)
    }
}
