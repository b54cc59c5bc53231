//! The light transport of a room (module docs of [`super`]): direct irradiance per patch, the
//! Monte Carlo form-factor rows, the Jacobi iteration of the bounces, and the rendering of the
//! solved room.
use glam::Vec3;
use rayon::prelude::*;

use super::geometry::{Hit, EPS};
use super::{IndoorScene, Shape};
use crate::panorama::Panorama;
use crate::synth::noise::{hash32, hash_unit};
use envlight::error::Error;

/// Sentinel in the hit table: the ray left through a window or hit an emitter.
const NONE: u32 = u32::MAX;

/// Radiosity solution: irradiance per patch.
#[derive(Clone, Debug)]
pub struct Radiosity {
    pub direct: Vec<[f32; 3]>,
    pub total: Vec<[f32; 3]>,
    pub bounces_run: usize,
}

impl IndoorScene {
    fn direct(&self, pi: usize, emitter_radiance: &[[f32; 3]]) -> [f32; 3] {
        let pa = &self.patches[pi];
        if pa.hidden {
            return [0.0; 3];
        }
        let n = pa.normal;
        let p = pa.pos + n * EPS;
        let mut e = [0.0f32; 3];
        let mut add = |c: [f32; 3], w: f32| {
            for k in 0..3 {
                e[k] += c[k] * w;
            }
        };
        let jitter = |s: u32, axis: u32| hash_unit(pi as i32, (s * 2 + axis) as i32, 0x000d_1ec7) * 0.999;
        for (ei, em) in self.emitters.iter().enumerate() {
            match &em.shape {
                Shape::Sphere { centre, radius } => {
                    let c = Vec3::from_array(*centre);
                    let l = c - p;
                    let r2 = l.length_squared();
                    let ld = l / r2.sqrt();
                    let cos = n.dot(ld);
                    if cos > 0.0 && self.visible(p, c - ld * *radius) {
                        let intensity = em.flux_lm / (4.0 * std::f32::consts::PI);
                        add(em.colour, intensity * cos / r2);
                    }
                }
                Shape::Rect { face, rect } => {
                    let f = &self.faces[*face];
                    let ne = f.normal();
                    let (lu, lv) = (rect.hi[0] - rect.lo[0], rect.hi[1] - rect.lo[1]);
                    let su = ((lu / 0.3).ceil() as u32).clamp(1, 4);
                    let sv = ((lv / 0.3).ceil() as u32).clamp(1, 4);
                    let da = rect.area() / (su * sv) as f32;
                    for j in 0..sv {
                        for i in 0..su {
                            let s = j * su + i;
                            let u = rect.lo[0] + (i as f32 + jitter(s, 0)) / su as f32 * lu;
                            let v = rect.lo[1] + (j as f32 + jitter(s, 1)) / sv as f32 * lv;
                            let q = f.point(u, v) + ne * EPS;
                            let l = q - p;
                            let r2 = l.length_squared().max(1e-6);
                            let ld = l / r2.sqrt();
                            let (cp, ce) = (n.dot(ld), -ne.dot(ld));
                            if cp > 0.0 && ce > 0.0 && self.visible(p, q) {
                                add(emitter_radiance[ei], da * cp * ce / r2);
                            }
                        }
                    }
                }
            }
        }
        if let Some(day) = &self.daylight {
            for w in &self.windows {
                let f = &self.faces[w.face];
                let nw = f.normal();
                let (lu, lv) = (w.rect.hi[0] - w.rect.lo[0], w.rect.hi[1] - w.rect.lo[1]);
                let su = ((lu / 0.25).ceil() as u32).clamp(2, 6);
                let sv = ((lv / 0.25).ceil() as u32).clamp(2, 6);
                let da = w.rect.area() / (su * sv) as f32;
                for j in 0..sv {
                    for i in 0..su {
                        let s = 64 + j * su + i;
                        let u = w.rect.lo[0] + (i as f32 + jitter(s, 0)) / su as f32 * lu;
                        let v = w.rect.lo[1] + (j as f32 + jitter(s, 1)) / sv as f32 * lv;
                        let q = f.point(u, v);
                        let l = q - p;
                        let r2 = l.length_squared().max(1e-6);
                        let ld = l / r2.sqrt();
                        let (cp, cw) = (n.dot(ld), -nw.dot(ld));
                        if cp > 0.0 && cw > 0.0 && self.visible(p, q) {
                            add(day.sky_radiance(ld), da * cp * cw / r2);
                        }
                    }
                }
            }
            let cos = n.dot(day.sun_dir);
            if cos > 0.0 && day.sun_illuminance.iter().any(|v| *v > 0.0) {
                if let Hit::Window = self.trace(p, day.sun_dir) {
                    add(day.sun_illuminance, cos);
                }
            }
        }
        e
    }

    fn gather_row(&self, pi: usize) -> Vec<u32> {
        let k = self.gather_rays.max(1);
        let pa = &self.patches[pi];
        if pa.hidden {
            return vec![NONE; k];
        }
        let n = pa.normal;
        let (t, b) = n.any_orthonormal_pair();
        let side = (k as f32).sqrt().ceil() as usize;
        let p = pa.pos + n * EPS;
        (0..k)
            .map(|s| {
                let (i, j) = (s % side, s / side);
                let h = hash32((pi as u32).wrapping_mul(0x9e37_79b9) ^ s as u32);
                let ju = (h & 0xffff) as f32 / 65536.0;
                let jv = (h >> 16) as f32 / 65536.0;
                let u1 = ((i as f32 + ju) / side as f32).min(0.999_999);
                let u2 = (j as f32 + jv) / side.max(k.div_ceil(side)) as f32;
                let r = u1.sqrt();
                let phi = std::f32::consts::TAU * u2;
                let d =
                    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u1).max(0.0).sqrt()).normalize();
                match self.trace(p, d) {
                    Hit::Face { face, p } => {
                        let f = &self.faces[face];
                        let (u, v) = f.uv(p);
                        f.patch_at(u, v) as u32
                    }
                    _ => NONE,
                }
            })
            .collect()
    }

    /// Solves the light transport with `bounces` diffuse bounces (stops early when the update
    /// falls below 1e-6 of the total).
    pub fn solve(&mut self, bounces: usize) -> Radiosity {
        self.build_patches();
        let emitter_radiance: Vec<[f32; 3]> = self.emitters.iter().map(|e| e.radiance()).collect();
        let n = self.patches.len();
        let direct: Vec<[f32; 3]> =
            (0..n).into_par_iter().map(|i| self.direct(i, &emitter_radiance)).collect();
        let k = self.gather_rays.max(1);
        let hits: Vec<u32> = if bounces > 0 {
            (0..n).into_par_iter().flat_map_iter(|i| self.gather_row(i)).collect()
        } else {
            Vec::new()
        };
        let albedo: Vec<[f32; 3]> = self
            .patches
            .iter()
            .map(|p| self.materials[self.faces[p.face as usize].material].albedo)
            .collect();
        let mut total = direct.clone();
        let mut run = 0;
        for _ in 0..bounces {
            let b: Vec<[f32; 3]> =
                total.iter().zip(&albedo).map(|(e, a)| [e[0] * a[0], e[1] * a[1], e[2] * a[2]]).collect();
            let next: Vec<[f32; 3]> = (0..n)
                .into_par_iter()
                .map(|i| {
                    let mut acc = [0.0f32; 3];
                    for &h in &hits[i * k..(i + 1) * k] {
                        if h != NONE {
                            let c = b[h as usize];
                            acc[0] += c[0];
                            acc[1] += c[1];
                            acc[2] += c[2];
                        }
                    }
                    let d = direct[i];
                    [d[0] + acc[0] / k as f32, d[1] + acc[1] / k as f32, d[2] + acc[2] / k as f32]
                })
                .collect();
            let change: f64 = next.iter().zip(&total).map(|(a, b)| (a[1] - b[1]).abs() as f64).sum();
            let size: f64 = next.iter().map(|a| a[1].abs() as f64).sum();
            total = next;
            run += 1;
            if change <= 1e-6 * size {
                break;
            }
        }
        Radiosity { direct, total, bounces_run: run }
    }

    /// Area-weighted mean irradiance over the visible patches (luminance channel G by default).
    pub fn mean_irradiance(&self, e: &[[f32; 3]]) -> [f64; 3] {
        let (mut acc, mut area) = ([0.0f64; 3], 0.0f64);
        for (p, v) in self.patches.iter().zip(e) {
            if p.hidden {
                continue;
            }
            for k in 0..3 {
                acc[k] += v[k] as f64 * p.area as f64;
            }
            area += p.area as f64;
        }
        acc.map(|v| v / area.max(1e-12))
    }

    /// Visible surface area (m²).
    pub fn visible_area(&self) -> f64 {
        self.patches.iter().filter(|p| !p.hidden).map(|p| p.area as f64).sum()
    }

    fn irradiance_at(&self, sol: &Radiosity, face: usize, u: f32, v: f32) -> [f32; 3] {
        let f = &self.faces[face];
        let fu = (u - f.rect.lo[0]) / (f.rect.hi[0] - f.rect.lo[0]) * f.nu as f32 - 0.5;
        let fv = (v - f.rect.lo[1]) / (f.rect.hi[1] - f.rect.lo[1]) * f.nv as f32 - 0.5;
        let fu = fu.clamp(0.0, (f.nu - 1) as f32);
        let fv = fv.clamp(0.0, (f.nv - 1) as f32);
        let (i0, j0) = (fu as usize, fv as usize);
        let (i1, j1) = ((i0 + 1).min(f.nu - 1), (j0 + 1).min(f.nv - 1));
        let (tu, tv) = (fu - i0 as f32, fv - j0 as f32);
        let at = |i: usize, j: usize| sol.total[f.first_patch + j * f.nu + i];
        let (a, b, c, d) = (at(i0, j0), at(i1, j0), at(i0, j1), at(i1, j1));
        [0, 1, 2].map(|k| {
            let top = a[k] + (b[k] - a[k]) * tu;
            let bottom = c[k] + (d[k] - c[k]) * tu;
            top + (bottom - top) * tv
        })
    }

    /// Radiance arriving at the camera along unit direction `d`.
    pub fn shade(&self, sol: &Radiosity, emitter_radiance: &[[f32; 3]], d: Vec3) -> [f32; 3] {
        match self.trace(self.camera, d) {
            Hit::Sphere(i) => emitter_radiance[i],
            Hit::Window => self.daylight.as_ref().map(|day| day.view_radiance(d)).unwrap_or([0.0; 3]),
            Hit::Nothing => [0.0; 3],
            Hit::Face { face, p } => {
                let f = &self.faces[face];
                let (u, v) = f.uv(p);
                for &ei in &f.emitters {
                    if let Shape::Rect { rect, .. } = &self.emitters[ei].shape {
                        if rect.contains(u, v) {
                            return emitter_radiance[ei];
                        }
                    }
                }
                let e = self.irradiance_at(sol, face, u, v);
                let a = self.materials[f.material].at(u, v);
                [0, 1, 2].map(|k| a[k] * e[k] * std::f32::consts::FRAC_1_PI)
            }
        }
    }

    /// Renders the equirectangular panorama seen from `camera` (`width`×`width/2`, `ss`×`ss`
    /// stratified samples per pixel).
    pub fn render(&self, sol: &Radiosity, width: usize, ss: usize) -> Result<Panorama, Error> {
        let emitter_radiance: Vec<[f32; 3]> = self.emitters.iter().map(|e| e.radiance()).collect();
        crate::synth::render_equirect(width, ss, |d| self.shade(sol, &emitter_radiance, d))
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::white_box;
    use super::super::{Emitter, EmitterKind};
    use super::*;

    /// A closed room of uniform albedo ρ lit by one small isotropic bulb of flux Φ: all emitted
    /// flux lands on the walls, a fraction ρ is re-emitted and lands again, so after n bounces
    /// the area-weighted mean irradiance is `Φ/A · Σ_{j≤n} ρʲ`, converging to `Φ/(A(1 − ρ))`.
    /// This holds for any closed geometry; the tolerance covers the Monte Carlo form factors
    /// (144 rays per patch) and the midpoint quadrature of the direct term.
    #[test]
    fn closed_white_room_follows_the_interreflection_series() {
        for rho in [0.5f32, 0.8] {
            let mut s = white_box(rho);
            s.add_emitter(Emitter {
                kind: EmitterKind::Bulb,
                shape: Shape::Sphere { centre: [0.1, 1.3, -0.05], radius: 0.05 },
                colour: [1.0; 3],
                kelvin: 6500.0,
                flux_lm: 1000.0,
            });
            s.patch_size = 0.2;
            let area: f64 = 2.0 * (4.0 * 2.8 + 3.0 * 2.8 + 4.0 * 3.0);
            let phi = 1000.0f64;
            let direct = s.solve(0);
            assert!((s.visible_area() - area).abs() < 1e-3);
            let e0 = s.mean_irradiance(&direct.total)[1];
            assert!((e0 / (phi / area) - 1.0).abs() < 0.01, "direct: {e0} vs {}", phi / area);
            for n in [1usize, 3] {
                let sol = s.solve(n);
                let want = phi / area * (0..=n).map(|j| (rho as f64).powi(j as i32)).sum::<f64>();
                let got = s.mean_irradiance(&sol.total)[1];
                assert!((got / want - 1.0).abs() < 0.02, "rho {rho}, {n} bounces: {got} vs {want}");
            }
            let sol = s.solve(400);
            let want = phi / (area * (1.0 - rho as f64));
            let got = s.mean_irradiance(&sol.total)[1];
            assert!((got / want - 1.0).abs() < 0.03, "rho {rho}, converged: {got} vs {want}");
        }
    }

    /// What the camera sees of a wall is ρ·E/π of the solved irradiance at that point.
    #[test]
    fn rendered_walls_are_consistent_with_the_lamp() {
        let rho = 0.6;
        let mut s = white_box(rho);
        s.add_emitter(Emitter {
            kind: EmitterKind::Bulb,
            shape: Shape::Sphere { centre: [0.0, 1.4, 0.0], radius: 0.05 },
            colour: [1.0; 3],
            kelvin: 6500.0,
            flux_lm: 1000.0,
        });
        s.camera = Vec3::new(0.5, 1.4, 0.5);
        let sol = s.solve(0);
        let er: Vec<[f32; 3]> = s.emitters.iter().map(|e| e.radiance()).collect();
        // Looking straight at the far wall z = −1.5: the point (0, 1.4, −1.5) is 1.5 m from the
        // bulb along the normal, so E = (Φ/4π)/1.5² and L = ρE/π.
        let l = s.shade(&sol, &er, (Vec3::new(0.0, 1.4, -1.5) - s.camera).normalize())[1];
        let want = rho * (1000.0 / (4.0 * std::f32::consts::PI)) / (1.5 * 1.5) / std::f32::consts::PI;
        assert!((l / want - 1.0).abs() < 0.03, "{l} vs {want}");
        // The bulb itself: L = Φ/(4π² r²).
        let lb = s.shade(&sol, &er, (Vec3::new(0.0, 1.4, 0.0) - s.camera).normalize())[1];
        let wb = 1000.0 / (4.0 * std::f32::consts::PI.powi(2) * 0.05 * 0.05);
        assert!((lb / wb - 1.0).abs() < 1e-4);
    }
}
