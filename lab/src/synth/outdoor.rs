//! Outdoor scenes: a physically based sky ([`super::sky`]) over a textured ground plane with
//! box buildings, seen from a camera standing on the ground.
//!
//! Lighting is the first reflection of sun and sky: ground and building faces receive the sun
//! (with per-point shadow rays against the buildings) plus the sky's irradiance on their normal;
//! vertical faces also receive the ground's light through the lower half of their hemisphere
//! (view factor ½ of a uniform infinite ground). Sky occlusion by buildings is ignored, which
//! overestimates the skylight next to a tall wall slightly. Distant geometry fades into the
//! horizon sky with a visibility of `80 km / turbidity` (aerial perspective).
//!
//! The sun disc (0.53°) is narrower than a pixel of a 512-wide panorama, so instead of being
//! ray traced it is splatted: its illuminance is distributed bilinearly over the four pixels
//! around its direction, each receiving `weight × E / Ω_pixel`. The panorama's integral of
//! radiance — and so its SH projection up to second-order terms — is exactly that of the sun.
use glam::Vec3;
use serde::Serialize;

use super::indoor::Aabb;
use super::materials::Material;
use super::sky::Sky;
use crate::panorama::Panorama;
use envlight::error::Error;
use envlight::sh;

const EPS: f32 = 1e-3;

#[derive(Clone, Debug, Serialize)]
pub struct Building {
    pub min: [f32; 3],
    pub max: [f32; 3],
    pub material: Material,
}

#[derive(Clone, Debug, Serialize)]
pub struct OutdoorScene {
    pub sky: Sky,
    pub ground: Material,
    pub ground_kind: String,
    pub camera_height: f32,
    pub buildings: Vec<Building>,
    /// Visibility (m) for aerial perspective; 0 disables it.
    pub visibility_m: f32,
}

/// Irradiance shared by all points of a kind (no sun), computed once per scene.
struct Ambient {
    ground: [f32; 3],
    /// +x, −x, +y, −y, +z, −z
    faces: [[f32; 3]; 6],
}

fn normal_index(n: Vec3) -> usize {
    if n.x > 0.5 {
        0
    } else if n.x < -0.5 {
        1
    } else if n.y > 0.5 {
        2
    } else if n.y < -0.5 {
        3
    } else if n.z > 0.5 {
        4
    } else {
        5
    }
}

impl OutdoorScene {
    fn boxes(&self) -> impl Iterator<Item = Aabb> + '_ {
        self.buildings.iter().map(|b| Aabb::new(Vec3::from_array(b.min), Vec3::from_array(b.max)))
    }

    /// Nearest building hit `(t, index, normal)` of a ray from `o` along `d`.
    fn hit_building(&self, o: Vec3, d: Vec3) -> Option<(f32, usize, Vec3)> {
        let inv = d.recip();
        let mut best: Option<(f32, usize, Vec3)> = None;
        for (i, b) in self.boxes().enumerate() {
            if let Some((tn, axis)) = b.entry(o, inv) {
                if best.is_none_or(|(bt, _, _)| tn < bt) {
                    let mut n = Vec3::ZERO;
                    n[axis] = if d[axis] > 0.0 { -1.0 } else { 1.0 };
                    best = Some((tn, i, n));
                }
            }
        }
        best
    }

    fn sun_visible(&self, p: Vec3) -> bool {
        self.hit_building(p, Vec3::from_array(self.sky.sun_dir)).is_none()
    }

    fn ambient(&self) -> Ambient {
        let sun = self.sky.effective_sun();
        let s = Vec3::from_array(self.sky.sun_dir);
        let ground = self.sky.irradiance(Vec3::Y, 32);
        let rho_g = self.ground.albedo;
        // Mean ground radiance (unshadowed), seen by vertical faces through half their hemisphere.
        let lg: Vec<f32> =
            (0..3).map(|k| rho_g[k] * (ground[k] + sun[k] * s.y.max(0.0)) / std::f32::consts::PI).collect();
        let mut faces = [[0.0f32; 3]; 6];
        for (i, n) in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z].into_iter().enumerate() {
            let e = self.sky.irradiance(n, 24);
            let below = (1.0 - n.y) * 0.5; // view factor of the ground plane
            faces[i] = [0, 1, 2].map(|k| e[k] + lg[k] * std::f32::consts::PI * below);
        }
        Ambient { ground, faces }
    }

    fn haze(&self, l: [f32; 3], t: f32, d: Vec3) -> [f32; 3] {
        if self.visibility_m <= 0.0 {
            return l;
        }
        let tr = (-t * 3.912 / self.visibility_m).exp();
        let h = Vec3::new(d.x, 0.02, d.z).normalize();
        let sky = self.sky.radiance(h);
        [0, 1, 2].map(|k| l[k] * tr + sky[k] * (1.0 - tr))
    }

    fn shade(&self, amb: &Ambient, d: Vec3) -> [f32; 3] {
        let o = Vec3::new(0.0, self.camera_height, 0.0);
        let sun = self.sky.effective_sun();
        let s = Vec3::from_array(self.sky.sun_dir);
        let tg = if d.y < 0.0 { self.camera_height / -d.y } else { f32::INFINITY };
        let b = self.hit_building(o, d);
        if let Some((t, i, n)) = b.filter(|(t, _, _)| *t < tg) {
            let p = o + d * t;
            let m = &self.buildings[i].material;
            let a = if n.y.abs() > 0.5 { m.at(p.x, p.z) } else { m.at(p.x + p.z, p.y) };
            let mut e = amb.faces[normal_index(n)];
            let c = n.dot(s);
            if c > 0.0 && self.sun_visible(p + n * EPS) {
                for k in 0..3 {
                    e[k] += sun[k] * c;
                }
            }
            let l = [0, 1, 2].map(|k| a[k] * e[k] / std::f32::consts::PI);
            return self.haze(l, t, d);
        }
        if tg.is_finite() {
            let p = o + d * tg;
            let a = self.ground.at(p.x, p.z);
            let mut e = amb.ground;
            if s.y > 0.0 && self.sun_visible(p + Vec3::Y * EPS) {
                for k in 0..3 {
                    e[k] += sun[k] * s.y;
                }
            }
            let l = [0, 1, 2].map(|k| a[k] * e[k] / std::f32::consts::PI);
            return self.haze(l, tg, d);
        }
        self.sky.radiance(d)
    }

    /// Renders the panorama seen from the camera, sun splatted (module docs).
    pub fn render(&self, width: usize, ss: usize) -> Result<Panorama, Error> {
        let amb = self.ambient();
        let mut p = super::render_equirect(width, ss, |d| self.shade(&amb, d))?;
        let s = Vec3::from_array(self.sky.sun_dir);
        let e = self.sky.effective_sun();
        let camera = Vec3::new(0.0, self.camera_height, 0.0);
        if s.y > 0.0 && e.iter().any(|v| *v > 0.0) && self.sun_visible(camera) {
            splat(&mut p, s, e);
        }
        Ok(p)
    }
}

/// Adds a point source of integrated radiance `e` (∫L dω per channel) in direction `d`,
/// bilinearly over the four nearest pixel centres, preserving ∫L dω exactly.
pub fn splat(p: &mut Panorama, d: Vec3, e: [f32; 3]) {
    let (w, h) = (p.width, p.height);
    let (u, v) = sh::direction_to_equirect(d.as_dvec3());
    let fx = u * w as f64 - 0.5;
    let fy = (v * h as f64 - 0.5).clamp(0.0, (h - 1) as f64);
    let (x0, y0) = (fx.floor(), fy.floor());
    let (tx, ty) = (fx - x0, fy - y0);
    for (dx, dy, wgt) in
        [(0, 0, (1.0 - tx) * (1.0 - ty)), (1, 0, tx * (1.0 - ty)), (0, 1, (1.0 - tx) * ty), (1, 1, tx * ty)]
    {
        let x = (x0 as i64 + dx).rem_euclid(w as i64) as usize;
        let y = ((y0 as i64 + dy) as usize).min(h - 1);
        let omega = sh::equirect_pixel_solid_angle(y, w, h);
        let i = (y * w + x) * 3;
        for (v, ek) in p.data[i..i + 3].iter_mut().zip(e) {
            *v += (wgt * ek as f64 / omega) as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::indoor::Material;
    use crate::synth::sky::{Weather, SUN_ANGULAR_RADIUS};
    use glam::DVec3;
    use std::f64::consts::PI;

    /// A lone sun over a black ground and a black sky: the panorama's SH equals the closed-form
    /// SH of a disc light of the same power (cap of radius α: zonal `z₀ = 2πK₀(1−cosα)`,
    /// `z₁ = πK₁ sin²α`, `z₂ = 2πK₂₀ cosα sin²α`, `c_lm = L z_l sqrt(4π/(2l+1)) Y_lm(s)`).
    #[test]
    fn lone_sun_over_black_ground_has_the_sh_of_a_disc_light() {
        for (dir, width) in [(Vec3::new(0.3, 0.6, -0.5), 512usize), (Vec3::new(-0.8, 0.15, 0.2), 1024)] {
            let mut sky = Sky::new(Weather::Black, 3.0, dir);
            sky.sun_illuminance = [90_000.0, 80_000.0, 60_000.0];
            let scene = OutdoorScene {
                sky,
                ground: Material::plain([0.0; 3]),
                ground_kind: "black".into(),
                camera_height: 1.6,
                buildings: vec![],
                visibility_m: 0.0,
            };
            let p = scene.render(width, 1).unwrap();
            let got = sh::project_equirect(&p.data, p.width, p.height);
            let s = dir.normalize().as_dvec3();
            let alpha = SUN_ANGULAR_RADIUS as f64;
            let (sa, ca) = alpha.sin_cos();
            let k = sh::BASIS_K;
            let z = [2.0 * PI * k[0] * (1.0 - ca), PI * k[1] * sa * sa, 2.0 * PI * k[6] * ca * sa * sa];
            let y = sh::eval_basis_f64(s);
            for (c, e) in [90_000.0f64, 80_000.0, 60_000.0].into_iter().enumerate() {
                let l = e / (2.0 * PI * (1.0 - ca)); // radiance giving ∫L dω = e
                let dc = l * z[0] * (4.0 * PI).sqrt() * y[0];
                #[allow(clippy::needless_range_loop)]
                for i in 0..9 {
                    let band = sh::BAND_OF[i];
                    let want = l * z[band] * (4.0 * PI / (2 * band + 1) as f64).sqrt() * y[i];
                    let g = got.rgb[c][i] as f64;
                    assert!((g - want).abs() <= 2e-3 * dc, "{width} ch {c} coeff {i}: {g} vs {want}");
                }
            }
            let _ = DVec3::ZERO;
        }
    }

    #[test]
    fn ground_is_lit_by_sun_and_sky_and_shadowed_by_buildings() {
        let mut sky = Sky::new(Weather::Clear, 3.0, Vec3::new(0.0, 0.5, 1.0));
        sky.finish();
        let mut scene = OutdoorScene {
            sky,
            ground: Material::plain([0.2; 3]),
            ground_kind: "plain".into(),
            camera_height: 1.6,
            buildings: vec![],
            visibility_m: 0.0,
        };
        let amb = scene.ambient();
        let down_front = Vec3::new(0.0, -1.0, 0.3).normalize();
        let lit = scene.shade(&amb, down_front)[1];
        let s = Vec3::from_array(scene.sky.sun_dir);
        let want = 0.2 * (amb.ground[1] + scene.sky.sun_illuminance[1] * s.y) / std::f32::consts::PI;
        assert!((lit / want - 1.0).abs() < 1e-4, "{lit} vs {want}");
        // A wall between that ground point and the sun casts a shadow on it.
        scene.buildings.push(Building {
            min: [-5.0, 0.0, 2.0],
            max: [5.0, 20.0, 3.0],
            material: Material::plain([0.3; 3]),
        });
        let shadowed = scene.shade(&amb, down_front)[1];
        let want_shadow = 0.2 * amb.ground[1] / std::f32::consts::PI;
        assert!((shadowed / want_shadow - 1.0).abs() < 1e-4);
    }
}
