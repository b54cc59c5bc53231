//! The world as one view sees it ([`World`]): the (edited) panorama, mirrored, colour-cast and
//! seen from a camera translated inside the unit sphere it is painted on ([`warp`]).
use glam::Vec3;

use crate::panorama::Panorama;
use envlight::error::Error;

/// The world as one view sees it: panorama, mirror, colour cast and camera translation.
#[derive(Clone, Copy)]
pub struct World<'a> {
    pub pano: &'a Panorama,
    pub mirror: bool,
    pub gains: [f32; 3],
    pub translation: Vec3,
}

impl World<'_> {
    /// Radiance arriving at the camera from world direction `d` (need not be unit).
    #[inline]
    pub fn sample(&self, d: Vec3) -> [f32; 3] {
        let mut p = d;
        if self.translation != Vec3::ZERO {
            p = warp(self.translation, d);
        }
        if self.mirror {
            p.x = -p.x;
        }
        let c = self.pano.sample_dir_fast(p);
        [c[0] * self.gains[0], c[1] * self.gains[1], c[2] * self.gains[2]]
    }

    /// The world rendered as an equirect image of `width`×`width/2` (pixel centres, one tap).
    pub fn to_equirect(&self, width: usize) -> Result<Panorama, Error> {
        let height = width / 2;
        let cols: Vec<(f32, f32)> = (0..width)
            .map(|x| {
                let (s, c) = (((x as f64 + 0.5) / width as f64 - 0.5) * std::f64::consts::TAU).sin_cos();
                (s as f32, c as f32)
            })
            .collect();
        let mut data = Vec::with_capacity(width * height * 3);
        for y in 0..height {
            let theta = (0.5 - (y as f64 + 0.5) / height as f64) * std::f64::consts::PI;
            let (st, ct) = (theta.sin() as f32, theta.cos() as f32);
            for &(sp, cp) in &cols {
                data.extend_from_slice(&self.sample(Vec3::new(ct * sp, st, ct * cp)));
            }
        }
        Panorama::new(width, height, data)
    }
}

/// The point of the unit sphere that a ray from `t` (|t| < 1) in direction `d` hits.
#[inline]
pub fn warp(t: Vec3, d: Vec3) -> Vec3 {
    let d = d.normalize();
    let b = t.dot(d);
    let s = -b + (b * b - t.length_squared() + 1.0).max(0.0).sqrt();
    t + d * s
}

#[cfg(test)]
mod tests {
    use super::*;
    use envlight::sh;

    #[test]
    fn warp_hits_unit_sphere() {
        let t = Vec3::new(0.2, 0.05, -0.1);
        for d in sh::fibonacci_sphere(64) {
            let p = warp(t, d);
            assert!((p.length() - 1.0).abs() < 1e-5);
            assert!((p - t).normalize().dot(d) > 0.99999);
        }
        assert_eq!(warp(Vec3::ZERO, Vec3::new(0.0, 2.0, 0.0)), Vec3::Y);
    }
}
