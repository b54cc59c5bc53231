//! Light sources of a panorama and their editing (module docs of [`super`], "Light-source
//! editing"): detection of the emitters ([`detect_emitters`]), what each one keeps so that an
//! edit needs no re-projection ([`Emitter`]), and the edited panorama, irradiance copy, warp
//! source and SH of a view ([`PreparedPanorama`]'s `edited_*` methods).
use super::prepared::{IrradianceSource, PreparedPanorama};
use super::view::ViewParams;
use crate::panorama::Panorama;
use envlight::colour::luminance;
use envlight::sh::{self, ShCoefficients};

/// A pixel is part of an emitter when its luminance exceeds this multiple of the panorama's
/// solid-angle-weighted mean luminance. Why 8, measured on the 118 panoramas of the shared
/// pool (mean over panoramas of the solid angle / share of the light above the threshold):
/// 2× 5.6% / 65%, 4× 2.2% / 55%, **8× 0.93% / 48%**, 16× 0.38% / 42%. Above ~8× the mask is
/// concentrated light (suns, lamps, windows, softboxes: half the light in 1% of the sphere);
/// going down to 4× more than doubles the area for 7 points of light, the extra being bright
/// sky, clouds and lit walls, which are not light sources to edit; going up to 16× starts
/// cutting emitters into core and rim. A relative threshold adapts to the exposure of the file,
/// and bounds what an edit can touch: pixels above 8× the mean carry more than 8× their share
/// of the light, so together they always cover less than 1/8 of the sphere. (On the pool this
/// finds 5.8 emitters per panorama on average; 72 of 118 reach the cap of [`MAX_EMITTERS`].)
pub const EMITTER_REL_THRESHOLD: f64 = 8.0;
/// Components with fewer pixels are ignored (single hot pixels, sensor sparkle).
pub const EMITTER_MIN_PIXELS: usize = 2;
/// At most this many emitters per panorama, the most powerful ones.
pub const MAX_EMITTERS: usize = 8;

/// One detected light source of a panorama (see the module docs of [`super`], "Light-source editing").
#[derive(Clone, Debug)]
pub struct Emitter {
    /// Full-resolution pixel indices `y · width + x`, ascending.
    pub pixels: Vec<u32>,
    /// Σ luminance · ΔΩ over the region (what the emitters are ranked by).
    pub power: f64,
    /// World-space SH27 of the panorama masked to the region (f64 projection).
    pub sh: ShCoefficients,
    /// The region's part of the [`IrradianceSource`] weights: `(index, radiance share · ΔΩ)` for
    /// every 64×32 pixel whose box contains region pixels.
    pub irr_share: Vec<(u32, [f32; 3])>,
    /// Indices of the [`PreparedPanorama::warp_src`] pixels whose box contains region pixels.
    pub warp_pixels: Vec<u32>,
}

/// A light-edited copy of a [`PreparedPanorama`]'s full-resolution panorama (derefs to
/// [`Panorama`]). When dropped it restores the edited pixels and gives its buffer back to the
/// panorama's pool of clean copies.
pub struct EditedPanorama<'a> {
    prep: &'a PreparedPanorama,
    edits: Vec<(usize, [f32; 3])>,
    pano: Panorama,
}

impl std::ops::Deref for EditedPanorama<'_> {
    type Target = Panorama;
    fn deref(&self) -> &Panorama {
        &self.pano
    }
}

impl Drop for EditedPanorama<'_> {
    fn drop(&mut self) {
        let mut data = std::mem::take(&mut self.pano.data);
        let orig = &self.prep.pano.data;
        for &(k, _) in &self.edits {
            for &i in &self.prep.emitters[k].pixels {
                let o = i as usize * 3;
                data[o..o + 3].copy_from_slice(&orig[o..o + 3]);
            }
        }
        if let Ok(mut pool) = self.prep.scratch.lock() {
            pool.push(data);
        }
    }
}

/// The emitters of `p` (module docs): connected components (8-connectivity, wrapping in
/// longitude) of the pixels whose luminance exceeds `EMITTER_REL_THRESHOLD · mean_luminance`,
/// at least [`EMITTER_MIN_PIXELS`] pixels each, the [`MAX_EMITTERS`] most powerful (Σ luminance
/// · ΔΩ; ties by first pixel). Returns `(pixels ascending, power)`, most powerful first.
/// O(pixels): one labelling pass, a flood fill that visits each bright pixel once, one
/// gathering pass.
pub fn detect_emitters(p: &Panorama, mean_luminance: f64) -> Vec<(Vec<u32>, f64)> {
    const NONE: u32 = 0;
    const BRIGHT: u32 = u32::MAX;
    let (w, h) = (p.width, p.height);
    let thr = EMITTER_REL_THRESHOLD * mean_luminance;
    let row_dw: Vec<f64> = (0..h).map(|y| sh::equirect_pixel_solid_angle(y, w, h)).collect();
    let mut label: Vec<u32> = p
        .data
        .chunks_exact(3)
        .map(|c| if luminance([c[0], c[1], c[2]]) as f64 > thr { BRIGHT } else { NONE })
        .collect();
    // (pixel count, power, first pixel) per component; component c has label c + 1.
    let mut comps: Vec<(usize, f64, usize)> = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    for start in 0..w * h {
        if label[start] != BRIGHT {
            continue;
        }
        let id = comps.len() as u32 + 1;
        let (mut count, mut power) = (0usize, 0.0f64);
        label[start] = id;
        stack.push(start);
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            let c = p.pixel(x, y);
            count += 1;
            power += luminance(c) as f64 * row_dw[y];
            for ny in y.saturating_sub(1)..=(y + 1).min(h - 1) {
                for nx in [if x == 0 { w - 1 } else { x - 1 }, x, if x + 1 == w { 0 } else { x + 1 }] {
                    let j = ny * w + nx;
                    if label[j] == BRIGHT {
                        label[j] = id;
                        stack.push(j);
                    }
                }
            }
        }
        comps.push((count, power, start));
    }
    let mut order: Vec<usize> = (0..comps.len()).filter(|&c| comps[c].0 >= EMITTER_MIN_PIXELS).collect();
    order.sort_by(|&a, &b| comps[b].1.total_cmp(&comps[a].1).then(comps[a].2.cmp(&comps[b].2)));
    order.truncate(MAX_EMITTERS);
    // Label → output slot, then gather every kept region in ascending pixel order.
    let mut slot = vec![usize::MAX; comps.len() + 1];
    let mut out: Vec<(Vec<u32>, f64)> = Vec::with_capacity(order.len());
    for (k, &c) in order.iter().enumerate() {
        slot[c + 1] = k;
        out.push((Vec::with_capacity(comps[c].0), comps[c].1));
    }
    if !out.is_empty() {
        for (i, &l) in label.iter().enumerate() {
            if l != NONE && slot[l as usize] != usize::MAX {
                out[slot[l as usize]].0.push(i as u32);
            }
        }
    }
    out
}

/// The per-emitter data of `regions` of `pano` (see [`Emitter`]): SH of the masked panorama,
/// shares of the `irr_factor`-downsampled copy's pixels, touched `warp_factor` blocks.
pub(super) fn build_emitters(
    pano: &Panorama,
    regions: Vec<(Vec<u32>, f64)>,
    irr_factor: usize,
    warp_factor: usize,
) -> Vec<Emitter> {
    let w = pano.width;
    let (iw, ih) = (w / irr_factor, pano.height / irr_factor);
    let ww = w / warp_factor;
    let mut irr_acc = vec![[0.0f64; 3]; iw * ih];
    let mut irr_seen = vec![false; iw * ih];
    let mut warp_seen = vec![false; ww * (pano.height / warp_factor)];
    let norm = 1.0 / (irr_factor * irr_factor) as f64;
    regions
        .into_iter()
        .map(|(pixels, power)| {
            let sh = sh::project_equirect_pixels(&pano.data, w, pano.height, &pixels);
            let mut irr_touched: Vec<u32> = Vec::new();
            let mut warp_pixels: Vec<u32> = Vec::new();
            for &i in &pixels {
                let (x, y) = (i as usize % w, i as usize / w);
                let c = pano.pixel(x, y);
                let s = (y / irr_factor) * iw + x / irr_factor;
                if !irr_seen[s] {
                    irr_seen[s] = true;
                    irr_touched.push(s as u32);
                }
                for ch in 0..3 {
                    irr_acc[s][ch] += c[ch] as f64;
                }
                let b = (y / warp_factor) * ww + x / warp_factor;
                if !warp_seen[b] {
                    warp_seen[b] = true;
                    warp_pixels.push(b as u32);
                }
            }
            let irr_share = irr_touched
                .iter()
                .map(|&s| {
                    let dw = sh::equirect_pixel_solid_angle(s as usize / iw, iw, ih);
                    irr_seen[s as usize] = false;
                    let a = std::mem::replace(&mut irr_acc[s as usize], [0.0; 3]);
                    (s, a.map(|v| (v * norm * dw) as f32))
                })
                .collect();
            for &b in &warp_pixels {
                warp_seen[b as usize] = false;
            }
            Emitter { pixels, power, sh, irr_share, warp_pixels }
        })
        .collect()
}

impl PreparedPanorama {
    /// `(emitter index, gain)` of the gains of `params` that change something: those of this
    /// panorama's emitters that are not `[1, 1, 1]`.
    pub fn active_edits(&self, params: &ViewParams) -> Vec<(usize, [f32; 3])> {
        params
            .light_gains
            .iter()
            .take(self.emitters.len())
            .enumerate()
            .filter(|(_, g)| **g != [1.0; 3])
            .map(|(k, g)| (k, *g))
            .collect()
    }

    /// The full-resolution panorama with the emitters of `edits` (indices into `emitters`, as
    /// from [`Self::active_edits`]) multiplied by their gains: a copy of `pano` (from the pool
    /// of clean copies when one is free) with the region pixels scaled.
    pub fn edited_panorama(&self, edits: &[(usize, [f32; 3])]) -> EditedPanorama<'_> {
        let pooled = self.scratch.lock().ok().and_then(|mut pool| pool.pop());
        let mut data = pooled.unwrap_or_else(|| self.pano.data.clone());
        for &(k, g) in edits {
            for &i in &self.emitters[k].pixels {
                let px = &mut data[i as usize * 3..][..3];
                for c in 0..3 {
                    px[c] *= g[c];
                }
            }
        }
        let pano = Panorama {
            width: self.pano.width,
            height: self.pano.height,
            data,
            sanitised: self.pano.sanitised,
        };
        EditedPanorama { prep: self, edits: edits.to_vec(), pano }
    }

    /// `warp_src` of the edited panorama `edited` (from [`Self::edited_panorama`] with the same
    /// `edits`): only the blocks the edited regions touch are recomputed, bit-identical to
    /// downsampling all of `edited`.
    pub fn edited_warp_src(&self, edited: &Panorama, edits: &[(usize, [f32; 3])]) -> Panorama {
        let mut src = self.warp_src.clone();
        let ww = src.width;
        for &(k, _) in edits {
            for &b in &self.emitters[k].warp_pixels {
                let (x, y) = (b as usize % ww, b as usize / ww);
                let v = edited.box_average(self.warp_factor, x, y);
                src.data[b as usize * 3..][..3].copy_from_slice(&v);
            }
        }
        src
    }

    /// The irradiance source of the edited panorama: `base + Σ (g − 1) · share` per pixel.
    pub fn edited_irradiance_source(&self, edits: &[(usize, [f32; 3])]) -> IrradianceSource {
        let mut src = self.irr.clone();
        for &(k, g) in edits {
            for &(s, share) in &self.emitters[k].irr_share {
                let s = s as usize;
                src.wr[s] += (g[0] - 1.0) * share[0];
                src.wg[s] += (g[1] - 1.0) * share[1];
                src.wb[s] += (g[2] - 1.0) * share[2];
            }
        }
        src
    }

    /// World-space SH of the edited panorama, `sh_world + Σ (g − 1) ∘ sh_k` (summed in f64).
    pub fn edited_sh_world(&self, edits: &[(usize, [f32; 3])]) -> ShCoefficients {
        if edits.is_empty() {
            return self.sh_world;
        }
        let mut acc = self.sh_world.rgb.map(|ch| ch.map(|v| v as f64));
        for &(k, g) in edits {
            for ((acc_c, e_c), g_c) in acc.iter_mut().zip(&self.emitters[k].sh.rgb).zip(g) {
                for (a, e) in acc_c.iter_mut().zip(e_c) {
                    *a += (g_c as f64 - 1.0) * *e as f64;
                }
            }
        }
        ShCoefficients { rgb: acc.map(|ch| ch.map(|v| v as f32)) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dim room with two lamps, one of them on the longitude seam (−z).
    fn two_lamps(width: usize) -> Panorama {
        let a = glam::DVec3::new(1.0, 0.3, 0.2).normalize();
        let b = glam::DVec3::new(0.0, -0.1, -1.0).normalize();
        Panorama::from_fn(width, width / 2, |d| {
            if d.dot(a) > 0.99 {
                [300.0, 250.0, 200.0]
            } else if d.dot(b) > 0.99 {
                [80.0, 90.0, 120.0]
            } else {
                [0.3, 0.3 + 0.1 * d.y as f32, 0.25]
            }
        })
        .unwrap()
    }

    #[test]
    fn edited_panoramas_come_back_clean_to_the_pool() {
        let prep = PreparedPanorama::new("l", two_lamps(512)).unwrap();
        assert_eq!(prep.warp_factor, 2);
        assert_eq!(prep.emitters.len(), 2);
        let by_hand = |edits: &[(usize, [f32; 3])]| {
            let mut p = prep.pano.clone();
            for &(k, g) in edits {
                for &i in &prep.emitters[k].pixels {
                    for (v, g) in p.data[i as usize * 3..][..3].iter_mut().zip(g) {
                        *v *= g;
                    }
                }
            }
            p
        };
        let e1 = [(0, [2.0, 1.5, 0.5])];
        let e2 = [(1, [0.3, 0.4, 0.5])];
        let a = prep.edited_panorama(&e1);
        assert_eq!(*a, by_hand(&e1));
        let b = prep.edited_panorama(&e2); // a second copy while the first is in use
        assert_eq!(*b, by_hand(&e2));
        drop(a);
        drop(b);
        assert_eq!(prep.scratch.lock().unwrap().len(), 2);
        assert!(prep.scratch.lock().unwrap().iter().all(|d| *d == prep.pano.data));
        let both = [e1[0], e2[0]];
        assert_eq!(*prep.edited_panorama(&both), by_hand(&both));
        assert_eq!(prep.scratch.lock().unwrap().len(), 2);
        // The warp source refreshed block by block is the downsampled edited panorama.
        let full = prep.edited_panorama(&both);
        assert_eq!(prep.edited_warp_src(&full, &both), full.downsample(prep.warp_factor).unwrap());
        // Shares: the edited irradiance copy is that of the downsampled edited panorama.
        let direct = IrradianceSource::new(&full.downsample(8).unwrap());
        let edited = prep.edited_irradiance_source(&both);
        for (x, y) in [(&edited.wr, &direct.wr), (&edited.wg, &direct.wg), (&edited.wb, &direct.wb)] {
            for (u, v) in x.iter().zip(y) {
                assert!((u - v).abs() <= 1e-6 * v.abs().max(1e-3), "{u} {v}");
            }
        }
    }
}
