//! The probe's radiance field and engine cube map (issue #26) against the synthetic rooms of the
//! probe's tests: the one-rule identity with the SH estimate, agreement with the room where the
//! turn has seen, statuses, and the cube map's layout and prefiltering.

use super::estimate::add_projection;
use super::*;
use crate::probe::cubemap::{mip_roughness, CubemapFormat, CubemapSpec, CubemapWriter, UNITY_FACES};
use crate::probe::radiance::Interpolation;

/// `Σ_t texel_t ∫_t Y_i dω`: the field's texels projected onto the SH basis.
fn project(field: &radiance::RadianceField, cube: &CubeMap) -> ShCoefficients {
    let mut rgb = [[0.0f32; 9]; 3];
    for (v, b) in field.texels().iter().zip(&cube.basis_integral) {
        add_projection(&mut rgb, v, b);
    }
    ShCoefficients { rgb }
}

#[test]
fn the_sh_estimate_is_the_projection_of_the_radiance_field() {
    let room = Room::a();
    let base = ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() };
    // The library's defaults (area rule + irradiance match: hidden light scaled), the match
    // alone on clipped pixels taken as read (the saturated share path), the seen-energy fill, and
    // a caller's clipped radiance.
    for (config, oracle) in [
        (base, false),
        (ProbeConfig { clip: ClipRestoration::AsRead, ..base }, false),
        (ProbeConfig { fill: PriorFill::MatchSeen, ..base }, false),
        (base, true),
    ] {
        let mut f = Feeder::new(config);
        assert_eq!(f.probe.radiance_field().unwrap_err().status, Status::NoProbe, "before any frame");
        for i in 0..18 {
            let (yaw, pitch) = (20.0 * i as f32, if i % 2 == 0 { 15.0 } else { -15.0 });
            let est = f.look(&room, pose(yaw, pitch), 1.5, i as f64 / 30.0, oracle, 0.85);
            if i % 6 != 5 {
                continue;
            }
            let cube = f.probe.cube().clone();
            let field = f.probe.radiance_field().unwrap();
            let sh = project(field, &cube);
            let scale = est.sh_world.rgb.iter().flatten().fold(0.0f32, |m, v| m.max(v.abs()));
            for (a, b) in sh.rgb.iter().flatten().zip(est.sh_world.rgb.iter().flatten()) {
                assert!((a - b).abs() <= 2e-5 * scale, "{config:?} frame {i}: {a} vs {b}");
            }
            assert!(field.texels().iter().flatten().all(|v| v.is_finite() && *v >= 0.0));
        }
        f.probe.reset();
        assert_eq!(f.probe.radiance_field().unwrap_err().status, Status::NoProbe, "after a reset");
    }
}

/// Median |ln luminance ratio| of the field against the room × `k` over `dirs`.
fn ln_error(field: &radiance::RadianceField, room: &Room, k: f32, dirs: &[Vec3], how: Interpolation) -> f32 {
    let mut e: Vec<f32> = dirs
        .iter()
        .map(|&d| {
            let (got, want) = (luminance(field.sample(d, how)), luminance(room.background(d)) * k);
            (got.max(1e-4) / want.max(1e-4)).ln().abs()
        })
        .collect();
    e.sort_by(f32::total_cmp);
    e[e.len() / 2]
}

#[test]
fn the_field_is_the_room_where_the_turn_has_seen() {
    let room = Room::b();
    let k = 1.5;
    let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() });
    turn(&mut f, &room, 24, k, false);
    let field = f.probe.radiance_field().unwrap();
    // Directions well inside what the turn saw (±20° pitch, 75° × 58° frames), away from the sun.
    let seen: Vec<Vec3> = sh::fibonacci_sphere(2000)
        .into_iter()
        .filter(|d| d.y.abs() < 0.5 && d.dot(room.sun_dir) < 0.9)
        .collect();
    let (bilinear, nearest) = (
        ln_error(field, &room, k, &seen, Interpolation::Bilinear),
        ln_error(field, &room, k, &seen, Interpolation::Nearest),
    );
    eprintln!("median |ln error| where seen: bilinear {bilinear}, nearest {nearest}");
    assert!(bilinear < 0.08, "{bilinear}");
    assert!(bilinear < nearest, "bilinear {bilinear} vs nearest {nearest}");
    // The sun stands out of its walls; the unseen zenith is the prior (positive, finite).
    let sun = luminance(field.sample(room.sun_dir, Interpolation::Bilinear));
    assert!(sun > 5.0 * luminance(room.background(room.sun_dir)) * k, "sun {sun}");
    let zenith = field.sample(Vec3::Y, Interpolation::Bilinear);
    assert!(zenith.iter().all(|v| v.is_finite() && *v > 0.0), "{zenith:?}");
}

/// A field whose texels are `f(centre)`, through a probe fed nothing but this field's values.
fn synthetic_field(f: impl Fn(Vec3) -> [f32; 3]) -> radiance::RadianceField {
    let cube = CubeMap::new(CUBE_SIZE);
    let mut field = radiance::RadianceField::new(CUBE_SIZE);
    field.set_texels_for_tests(cube.direction.iter().map(|d| f(*d)).collect());
    field
}

/// The engine direction of texel `(i, j)` of face `face` at size `s` (module docs of cubemap).
fn engine_direction(face: usize, i: usize, j: usize, s: usize) -> Vec3 {
    let [a, u, v] = UNITY_FACES[face].map(Vec3::from_array);
    let (x, y) = (2.0 * (i as f32 + 0.5) / s as f32 - 1.0, 2.0 * (j as f32 + 0.5) / s as f32 - 1.0);
    (a + x * u + y * v).normalize()
}

/// Level `m` of a written cube map (RGBA32F) as RGB per texel, face by face, rows down.
fn level(out: &[u8], spec: CubemapSpec, m: u32) -> Vec<[f32; 3]> {
    let s = spec.level_size(m);
    let start = spec.face_offset(m, 0) * 16;
    out[start..start + 6 * s * s * 16]
        .chunks_exact(16)
        .map(|t| {
            let c = |k: usize| f32::from_ne_bytes(t[4 * k..4 * k + 4].try_into().unwrap());
            assert_eq!(c(3), 1.0, "alpha");
            [c(0), c(1), c(2)]
        })
        .collect()
}

#[test]
fn the_cube_map_has_unitys_faces_and_orientation() {
    // Smooth radiance, 1 + direction: every texel of level 0 must hold its own direction.
    let field = synthetic_field(|d| [1.0 + d.x, 1.0 + d.y, 1.0 + d.z]);
    for s in [64u32, 16, 4] {
        let spec = CubemapSpec::new(s, 1, CubemapFormat::Rgba32F).unwrap();
        let mut out = vec![0u8; spec.byte_len()];
        CubemapWriter::default().write(&field, spec, &mut out);
        let texels = level(&out, spec, 0);
        let s = s as usize;
        for face in 0..6 {
            for j in 0..s {
                for i in 0..s {
                    let d = engine_direction(face, i, j, s);
                    let v = texels[(face * s + j) * s + i];
                    let got = Vec3::new(v[0] - 1.0, v[1] - 1.0, v[2] - 1.0);
                    assert!(got.dot(d) > 0.98, "s {s} face {face} ({i}, {j}): {got:?} vs {d:?}");
                }
            }
        }
        // +X's top-left texel looks toward +z and +y; +Y's toward −z and −x (D3D's layout).
        let tl = |f: usize| Vec3::from_array(texels[f * s * s]) - Vec3::ONE;
        assert!(tl(0).z > 0.3 && tl(0).y > 0.3, "{:?}", tl(0));
        assert!(tl(2).z < -0.3 && tl(2).x < -0.3, "{:?}", tl(2));
    }
}

/// The exact prefiltered radiance of the bilinear field at `w` (module docs of cubemap) by
/// quadrature over a 64² cube of field samples.
fn brute_force(field: &radiance::RadianceField, fine: &CubeMap, alpha: f32, w: Vec3) -> [f32; 3] {
    let (mut sum, mut total) = ([0.0f64; 3], 0.0f64);
    for (d, &omega) in fine.direction.iter().zip(&fine.solid_angle) {
        let nl = w.dot(*d);
        if nl <= 0.0 {
            continue;
        }
        let h = (w + *d).normalize();
        let c2 = w.dot(h).powi(2);
        let a2 = alpha * alpha;
        let x = c2 * (a2 - 1.0) + 1.0;
        let wt = (a2 / (x * x) * nl * omega) as f64;
        let v = field.sample(*d, Interpolation::Bilinear);
        for c in 0..3 {
            sum[c] += wt * v[c] as f64;
        }
        total += wt;
    }
    sum.map(|s| (s / total) as f32)
}

#[test]
fn the_mip_chain_is_ggx_prefiltered() {
    // Dim walls with a lamp 50 × brighter, 11° across: the hard case for prefiltering.
    let lamp = Vec3::new(0.3, 0.6, 0.74).normalize();
    let field = synthetic_field(|d| {
        let v = 0.1 + 0.05 * d.y + if d.dot(lamp) > 0.98 { 50.0 } else { 0.0 };
        [v, 0.8 * v, 0.6 * v]
    });
    let spec = CubemapSpec::new(32, 0, CubemapFormat::Rgba32F).unwrap();
    assert_eq!(spec.mip_count, 6);
    let mut out = vec![0u8; spec.byte_len()];
    CubemapWriter::default().write(&field, spec, &mut out);
    // Quadrature fine enough for each lobe: 1.4° cells for the wide levels, 0.56° for the narrow.
    let (coarse, fine) = (CubeMap::new(64), CubeMap::new(160));
    // The measured error of each level (module docs of cubemap) with a margin.
    let bounds = [1e-5, 0.03, 0.045, 0.1, 0.12, 0.01];
    let mut lamp_peak = f32::INFINITY;
    for m in 0..spec.mip_count {
        let alpha = mip_roughness(m).powi(2);
        let s = spec.level_size(m);
        let texels = level(&out, spec, m);
        let (mut num, mut den, mut plain) = (0.0f64, 0.0f64, 0.0f64);
        let quadrature = if alpha < 0.1 { &fine } else { &coarse };
        let stride = (s / 8).max(1);
        for face in 0..6 {
            for j in (0..s).step_by(stride) {
                for i in (0..s).step_by(stride) {
                    let d = engine_direction(face, i, j, s);
                    let want = if m == 0 {
                        field.sample(d, Interpolation::Bilinear)
                    } else {
                        brute_force(&field, quadrature, alpha, d)
                    };
                    let got = texels[(face * s + j) * s + i];
                    let unfiltered = field.sample(d, Interpolation::Bilinear);
                    for c in 0..3 {
                        num += ((got[c] - want[c]) as f64).powi(2);
                        plain += ((unfiltered[c] - want[c]) as f64).powi(2);
                        den += (want[c] as f64).powi(2);
                    }
                }
            }
        }
        let (err, err_plain) = ((num / den).sqrt(), (plain / den).sqrt());
        let peak = texels.iter().map(|v| v[0]).fold(0.0f32, f32::max);
        eprintln!(
            "level {m}: roughness {:.3}, nrmse against quadrature {err:.4} (unfiltered {err_plain:.4}), peak {peak:.2}",
            mip_roughness(m)
        );
        assert!(err < bounds[m as usize], "level {m}: {err}");
        assert!(m < 2 || err_plain > 3.0 * err, "level {m} must be filtered: {err_plain} vs {err}");
        assert!(peak <= lamp_peak * 1.0001, "the lamp spreads as the levels get rougher");
        lamp_peak = peak;
    }
}

#[test]
fn half_floats_are_the_floats_rounded_and_clamped() {
    let field = synthetic_field(|d| if d.x > 0.9 { [1e6, 2.0, 0.5] } else { [0.25, 1.0 / 3.0, 3.0] });
    let (s32, s16) = (
        CubemapSpec::new(8, 2, CubemapFormat::Rgba32F).unwrap(),
        CubemapSpec::new(8, 2, CubemapFormat::Rgba16F).unwrap(),
    );
    assert_eq!((s32.byte_len(), s16.byte_len()), (16 * 6 * 80, 8 * 6 * 80));
    let mut w = CubemapWriter::default();
    let (mut a, mut b) = (vec![0u8; s32.byte_len()], vec![0u8; s16.byte_len()]);
    w.write(&field, s32, &mut a);
    w.write(&field, s16, &mut b);
    for (x, h) in a.chunks_exact(4).zip(b.chunks_exact(2)) {
        let x = f32::from_ne_bytes(x.try_into().unwrap());
        let h = half::f16::from_bits(u16::from_ne_bytes(h.try_into().unwrap())).to_f32();
        assert!(h.is_finite() && h >= 0.0);
        assert!((h - x.min(65504.0)).abs() <= 1e-3 * x.min(65504.0), "{x} -> {h}");
    }
    assert!(CubemapSpec::new(48, 1, CubemapFormat::Rgba16F).is_err());
    assert!(CubemapSpec::new(512, 1, CubemapFormat::Rgba16F).is_err());
    assert!(CubemapSpec::new(8, 5, CubemapFormat::Rgba16F).is_err());
    assert_eq!(CubemapSpec::new(8, 0, CubemapFormat::Rgba16F).unwrap().mip_count, 4);
}
