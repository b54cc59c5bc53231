//! The probe against synthetic rooms with closed-form lighting: a textured background plus a
//! small sun disc, rendered through the same pinhole camera into 8-bit sRGB frames.

use glam::{Quat, Vec3};

use super::estimate::{EstimateSums, MATCH_SCALE_MAX};
use super::*;
use crate::colour::luminance;
use crate::error::Status;
use crate::frame::Frame;

/// Bad inputs and garbage frames (split off so that each test file reads in one sitting).
mod inputs;
/// Tracking.
mod track;

const W: u32 = 256;
const H: u32 = 192;
const WORK: (u32, u32) = (64, 48);
const HFOV: f32 = 75.0;

/// A room: background radiance plus a sun disc.
#[derive(Clone, Copy)]
struct Room {
    tint: [f32; 3],
    sun_dir: Vec3,
    sun_radius_deg: f32,
    sun_radiance: f32,
    /// Wall pattern: cycles around the horizon and phase.
    walls: (f32, f32),
    /// Colour variation around the horizon: channel c is scaled by `1 + a·sin(2·azimuth + c)`.
    hues: f32,
}

impl Room {
    fn a() -> Room {
        let d = Vec3::new(40f32.to_radians().sin(), 0.17, 40f32.to_radians().cos()).normalize();
        Room {
            tint: [0.30, 0.28, 0.25],
            sun_dir: d,
            sun_radius_deg: 2.0,
            sun_radiance: 150.0,
            walls: (3.0, 0.0),
            hues: 0.0,
        }
    }
    fn b() -> Room {
        let d = Vec3::new(-0.6, 0.05, -0.8).normalize();
        Room {
            tint: [0.08, 0.12, 0.20],
            sun_dir: d,
            sun_radius_deg: 3.0,
            sun_radiance: 60.0,
            walls: (5.0, 1.0),
            hues: 0.0,
        }
    }

    fn background(&self, d: Vec3) -> [f32; 3] {
        // Brighter above, with walls of varying brightness around the horizon (texture for the
        // exposure ratio).
        let (cycles, phase) = self.walls;
        let azimuth = d.x.atan2(d.z);
        let k = (0.6 + 0.4 * d.y) * (1.0 + 0.8 * (cycles * azimuth + phase).sin() * (1.0 - d.y * d.y));
        std::array::from_fn(|c| self.tint[c] * k * (1.0 + self.hues * (2.0 * azimuth + c as f32).sin()))
    }

    fn radiance(&self, d: Vec3) -> [f32; 3] {
        if d.dot(self.sun_dir) >= self.sun_radius_deg.to_radians().cos() {
            [self.sun_radiance; 3]
        } else {
            self.background(d)
        }
    }

    /// Exact world SH: the background projected on a fine equirect grid plus the disc as a
    /// delta light of radiance × solid angle.
    fn sh(&self) -> ShCoefficients {
        let (pw, ph) = (512usize, 256usize);
        let mut rgb = Vec::with_capacity(pw * ph * 3);
        for y in 0..ph {
            for x in 0..pw {
                let u = (x as f64 + 0.5) / pw as f64;
                let v = (y as f64 + 0.5) / ph as f64;
                rgb.extend_from_slice(&self.background(sh::equirect_direction(u, v).as_vec3()));
            }
        }
        let bg = sh::project_equirect(&rgb, pw, ph);
        let omega = 2.0 * std::f32::consts::PI * (1.0 - self.sun_radius_deg.to_radians().cos());
        let sun_bg = self.background(self.sun_dir);
        let sun = sh::sh_of_directional(
            self.sun_dir,
            Vec3::from_array(sun_bg.map(|b| (self.sun_radiance - b) * omega)),
        );
        bg.add(&sun)
    }

    /// An 8-bit sRGB frame at exposure `k` and the oracle clipped radiance.
    fn frame(&self, q: Quat, k: f32) -> (Vec<u8>, Option<[f32; 3]>) {
        self.frame_rgb(q, [k; 3])
    }

    /// The same with a per-channel exposure `k` (an exposure times white-balance gains).
    fn frame_rgb(&self, q: Quat, k: [f32; 3]) -> (Vec<u8>, Option<[f32; 3]>) {
        let rays = CameraRays::new(W, H, HFOV);
        let mut out = Vec::with_capacity((W * H * 3) as usize);
        let (mut sum, mut n) = ([0.0f64; 3], 0usize);
        for ray in (0..rays.len()).map(|p| rays.ray(p)) {
            let r = self.radiance(q * ray);
            let l: [f32; 3] = std::array::from_fn(|c| r[c] * k[c]);
            let codes = l.map(|v| (crate::colour::linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8);
            if codes.contains(&255) {
                n += 1;
                for c in 0..3 {
                    sum[c] += l[c] as f64;
                }
            }
            out.extend_from_slice(&codes);
        }
        (out, (n > 0).then(|| sum.map(|s| (s / n as f64) as f32)))
    }
}

/// Camera-to-world rotation: yaw about +y, then pitch about the camera's +x (positive looks up).
fn pose(yaw_deg: f32, pitch_deg: f32) -> Quat {
    Quat::from_rotation_y(yaw_deg.to_radians()) * Quat::from_rotation_x(-pitch_deg.to_radians())
}

/// Builds the observation of one frame and feeds it.
struct Feeder {
    probe: WorldProbe,
    input: Vec<f32>,
    cells: Vec<CellSaturation>,
}

impl Feeder {
    fn new(config: ProbeConfig) -> Feeder {
        let n = (WORK.0 * WORK.1) as usize;
        Feeder {
            probe: WorldProbe::new(config).unwrap(),
            input: vec![0.0; 3 * n],
            cells: vec![CellSaturation::default(); n],
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn feed(
        &mut self,
        pixels: &[u8],
        q: Quat,
        t: Option<f64>,
        exposure: Option<f32>,
        prior: impl Into<Option<ShCoefficients>>,
        clip: Option<[f32; 3]>,
    ) -> Result<ProbeEstimate, Error> {
        let frame = Frame::rgb_tight(pixels, W, H).unwrap();
        frame.write_model_input(WORK.0, WORK.1, &mut self.input);
        frame.scan_saturation(WORK.0, WORK.1, &mut self.cells);
        let obs = Observation {
            image: WorkingImage { width: WORK.0, height: WORK.1, srgb_planar: &self.input },
            saturation: &self.cells,
            orientation: q,
            timestamp_s: t,
            exposure,
            prior: prior.into(),
            clip_radiance: clip,
            hidden: None,
        };
        self.probe.update(&obs)
    }

    /// A frame of `room` as the estimator feeds it: the CNN-like prior only when the schedule
    /// asks for it; returns the schedule's reason.
    fn look_scheduled(&mut self, room: &Room, q: Quat, t: f64) -> Option<schedule::CnnReason> {
        let reason = self.probe.cnn_reason(q, Some(t));
        let (px, _) = room.frame(q, 1.0);
        let prior = reason.map(|_| sh::rotate(&room.sh(), q.inverse()).scale(0.85));
        self.feed(&px, q, Some(t), None, prior, None).unwrap();
        reason
    }

    /// A frame of `room` with a CNN-like prior (the true camera SH, `prior_gain` × too bright).
    fn look(&mut self, room: &Room, q: Quat, k: f32, t: f64, oracle: bool, prior_gain: f32) -> ProbeEstimate {
        self.look_rgb(room, q, [k; 3], t, oracle, prior_gain)
    }

    /// [`Feeder::look`] at a per-channel exposure.
    fn look_rgb(
        &mut self,
        room: &Room,
        q: Quat,
        k: [f32; 3],
        t: f64,
        oracle: bool,
        prior_gain: f32,
    ) -> ProbeEstimate {
        let (px, clip) = room.frame_rgb(q, k);
        let prior = sh::rotate(&room.sh(), q.inverse()).scale_rgb(k.map(|v| v * prior_gain));
        self.feed(&px, q, Some(t), None, prior, if oracle { clip } else { None }).unwrap()
    }
}

/// Irradiance nrmse over 256 Fibonacci normals.
fn irradiance_nrmse(pred: &ShCoefficients, truth: &ShCoefficients) -> f32 {
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for n in sh::fibonacci_sphere(256) {
        let (p, g) = (sh::irradiance(pred, n), sh::irradiance(truth, n));
        num += (p - g).length_squared() as f64;
        den += g.length_squared() as f64;
    }
    (num / den).sqrt() as f32
}

/// A 360° turn of `frames` frames, pitch alternating ±20°, with a prior 15% too dark: the last
/// estimate and the largest clipped share seen.
fn turn(feeder: &mut Feeder, room: &Room, frames: usize, k: f32, oracle: bool) -> (ProbeEstimate, f32) {
    let mut last = None;
    let mut clipped = 0.0f32;
    for i in 0..frames {
        let yaw = 360.0 * i as f32 / frames as f32;
        let pitch = if i % 2 == 0 { 20.0 } else { -20.0 };
        let e = feeder.look(room, pose(yaw, pitch), k, i as f64 / 30.0, oracle, 0.85);
        clipped = clipped.max(e.clipped_share);
        last = Some(e);
    }
    (last.unwrap(), clipped)
}

#[test]
fn a_full_turn_recovers_the_room_and_its_sun() {
    let room = Room::a();
    let truth = room.sh();
    let k = 1.5;
    let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() });
    let first = f.look(&room, pose(0.0, 0.0), k, 0.0, true, 0.7);
    let (est, clipped) = turn(&mut f, &room, 24, k, true);
    assert!(est.coverage > 0.6 && est.coverage > 3.0 * first.coverage, "coverage {}", est.coverage);
    assert!(clipped > 0.0, "the sun must clip");
    let err = irradiance_nrmse(&est.sh_world, &truth.scale(k));
    let err_first = irradiance_nrmse(&first.sh_world, &truth.scale(k));
    eprintln!("nrmse after 1 frame {err_first}, after the turn {err}");
    assert!(err < 0.1 && err < 0.3 * err_first, "nrmse {err} (first frame {err_first})");
    // The dominant light (the sun and the bright sky above) is where it should be.
    let (light, _) = sh::dominant_light(&est.sh_world);
    let (want, _) = sh::dominant_light(&truth);
    assert!(light.direction.dot(want.direction) > 0.98, "{:?} vs {:?}", light.direction, want.direction);
    // Taken as read, with no irradiance match, the clipped sun is lost: much worse.
    let as_read = ProbeConfig {
        hfov_deg: HFOV,
        clip: ClipRestoration::AsRead,
        irradiance_match: 0.0,
        ..ProbeConfig::default()
    };
    let (plain, _) = turn(&mut Feeder::new(as_read), &room, 24, k, false);
    let err_read = irradiance_nrmse(&plain.sh_world, &truth.scale(k));
    eprintln!("taken as read: {err_read}");
    assert!(err_read > 3.0 * err, "as read {err_read} vs restored {err}");
    // The irradiance match puts much of it back from the prior alone.
    let matched = ProbeConfig { irradiance_match: IRRADIANCE_MATCH, ..as_read };
    let (m, _) = turn(&mut Feeder::new(matched), &room, 24, k, false);
    let err_match = irradiance_nrmse(&m.sh_world, &truth.scale(k));
    eprintln!("taken as read, irradiance matched: {err_match}");
    assert!(err_match < 0.6 * err_read, "matched {err_match} vs as read {err_read}");
}

/// Luminous energy ∫L dω of an SH.
fn energy(sh: &ShCoefficients) -> f32 {
    luminance(sh.dc()) * sh::DC_SPHERE_INTEGRAL as f32
}

/// `|a − b|²` in irradiance over the sphere.
fn irradiance_distance(a: &ShCoefficients, b: &ShCoefficients) -> f64 {
    let d = a.sub(b).rgb;
    sh::irradiance_inner(&d, &d)
}

#[test]
fn the_irradiance_match_is_the_least_squares_multiplier() {
    let mut probe = WorldProbe::new(ProbeConfig::default()).unwrap();
    let mut rng = sh::test_support::Rng(11);
    let (base, hidden) = (rng.sh(), rng.sh());
    let sums = |base: &ShCoefficients, hidden: &ShCoefficients| EstimateSums {
        base: base.rgb,
        hidden: hidden.rgb,
        hidden_energy: 1.0,
        saturated: 0.1,
        prior_energy: 1.0,
        ..EstimateSums::default()
    };
    // A prior that is exactly `base + 2·hidden` at the full target: the multiplier is 2.
    probe.prior = base.add(&hidden.scale(2.0)).scale(1.0 / IRRADIANCE_MATCH);
    let (k, per_sr) = probe.irradiance_match(&sums(&base, &hidden), 1.0);
    assert!((k - 2.0).abs() < 1e-4 && per_sr == 0.0, "{k} {per_sr}");
    // Any prior: k minimises the irradiance distance, as a search over k confirms.
    probe.prior = rng.sh().add(&hidden.scale(3.0));
    let (k, _) = probe.irradiance_match(&sums(&base, &hidden), 1.0);
    let target = probe.prior.scale(IRRADIANCE_MATCH);
    let at = |k: f32| irradiance_distance(&base.add(&hidden.scale(k)), &target);
    assert!(k > 0.0 && k < MATCH_SCALE_MAX);
    for dk in [-0.1, -0.01, 0.01, 0.1] {
        assert!(at(k) < at(k + dk), "k {k}: {} vs {} at {}", at(k), at(k + dk), k + dk);
    }
    // Half coverage is the full target; none is 1× the prior.
    let (k_half, _) = probe.irradiance_match(&sums(&base, &hidden), 0.5);
    assert_eq!(k_half, k);
    let (k_none, _) = probe.irradiance_match(&sums(&base, &hidden), 0.0);
    let at_prior = |k: f32| irradiance_distance(&base.add(&hidden.scale(k)), &probe.prior);
    assert!(at_prior(k_none) < at_prior(k_none + 0.01) && at_prior(k_none) < at_prior(k_none - 0.01));
    // Hidden light pointing away from the prior's light is not added: never below the reading.
    probe.prior = base.sub(&hidden);
    assert_eq!(probe.irradiance_match(&sums(&base, &hidden), 1.0).0, 0.0);
    // With nothing restored, the saturated share gets the light, also by least squares.
    probe.prior = base.add(&hidden.scale(5.0)).scale(1.0 / IRRADIANCE_MATCH);
    let spread =
        EstimateSums { spread: hidden.rgb, hidden_energy: 0.0, ..sums(&base, &ShCoefficients::zero()) };
    let (k, per_sr) = probe.irradiance_match(&spread, 1.0);
    assert!(k == 1.0 && (per_sr - 5.0).abs() < 1e-3, "{k} {per_sr}");
}

#[test]
fn the_irradiance_match_brings_the_estimate_to_the_prior_and_never_below_the_reading() {
    let room = Room::a();
    let k = 1.5;
    let rule = ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() };
    let off = ProbeConfig { irradiance_match: 0.0, ..rule };
    let as_read = ProbeConfig { clip: ClipRestoration::AsRead, irradiance_match: 0.0, ..rule };
    // The turn's prior is 0.85 × the truth: the matched estimate is much closer to the target,
    // 1.3 × that, than the rule alone, and its energy is near the target's.
    let (est, _) = turn(&mut Feeder::new(rule), &room, 24, k, false);
    let (unmatched, _) = turn(&mut Feeder::new(off), &room, 24, k, false);
    let target = room.sh().scale(IRRADIANCE_MATCH * 0.85 * k);
    let (d_match, d_off) =
        (irradiance_distance(&est.sh_world, &target), irradiance_distance(&unmatched.sh_world, &target));
    eprintln!(
        "distance to the target {d_match} (the rule alone {d_off}); energy {} vs {}",
        energy(&est.sh_world),
        energy(&target)
    );
    assert!(d_match < 0.25 * d_off, "matched {d_match} vs rule alone {d_off}");
    assert!((energy(&est.sh_world) / energy(&target) - 1.0).abs() < 0.1);
    assert!(
        (energy(&unmatched.sh_world) / energy(&target) - 1.0).abs() > 0.1,
        "the test must move the energy"
    );
    // A prior far too dark cannot take away what the frames measured: the estimate keeps at
    // least the energy of the clipped pixels as read.
    let mut dark = Feeder::new(rule);
    let mut read = Feeder::new(as_read);
    for i in 0..24 {
        let (yaw, pitch) = (15.0 * i as f32, if i % 2 == 0 { 20.0 } else { -20.0 });
        let t = i as f64 / 30.0;
        let (d, r) = (
            dark.look(&room, pose(yaw, pitch), k, t, false, 0.1),
            read.look(&room, pose(yaw, pitch), k, t, false, 0.1),
        );
        assert!(energy(&d.sh_world) >= 0.999 * energy(&r.sh_world), "frame {i}: {d:?} vs {r:?}");
    }
    // A caller's clipped radiance (here the oracle) is taken as given.
    let (oracle, _) = turn(&mut Feeder::new(rule), &room, 24, k, true);
    let (oracle_off, _) = turn(&mut Feeder::new(off), &room, 24, k, true);
    assert_eq!(oracle.sh_world, oracle_off.sh_world);
}

/// Room A over yaw 0..165° (the map covers about -37° to 202°), then room B from `b_yaw0`,
/// turning into A's part. Returns B's first-frame comparison and asserts that the restart kept
/// every merged frame of B and forgot A's texels.
fn new_room_after_a_discontinuity(b_yaw0: f32) -> Overlap {
    let (a, b) = (Room::a(), Room::b());
    let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() });
    for i in 0..12 {
        f.look(&a, pose(15.0 * i as f32, 0.0), 1.5, i as f64 / 30.0, true, 1.0);
    }
    let (mut restart, mut held, mut first) = (None, 0, None);
    for i in 0..12 {
        let e = f.look(&b, pose(b_yaw0 + 15.0 * i as f32, 0.0), 3.0, 0.5 + i as f64 / 30.0, true, 1.0);
        first.get_or_insert(e.overlap);
        if e.restarted {
            restart = Some((i, e.frames_fused));
            break;
        }
        held += u32::from(e.held);
    }
    let (at, fused) = restart.expect("room B was never detected");
    // Every merged frame of B was kept (the held evidence frame was never merged): B counts
    // from its first frame, not from the restart.
    assert!(at >= 3, "B's first frames barely overlap A: nothing to compare before frame 3");
    assert_eq!(fused, at + 1 - held, "restart at B's frame {at} kept {fused} frames ({held} held)");
    // A's texels (yaw 90°, seen only in A) are forgotten.
    let t = f.probe.cube().texel_of(pose(90.0, 0.0) * Vec3::Z);
    assert_eq!(f.probe.map().weight[t], 0.0);
    first.unwrap()
}

#[test]
fn a_new_room_seen_first_where_the_map_is_empty_keeps_its_frames_at_the_restart() {
    // From yaw 250°, where the map is empty (the pose jumped).
    assert_eq!(new_room_after_a_discontinuity(250.0).compared, 0);
}

#[test]
fn a_new_room_merged_unchecked_keeps_its_frames_at_the_restart() {
    // From yaw 231°: B's first frame grazes A's edge, too few texels to judge, and is merged.
    let first = new_room_after_a_discontinuity(231.0);
    assert!((1..CHANGE_MIN_TEXELS).contains(&first.compared), "{first:?}");
}

#[test]
fn a_scene_switch_is_followed() {
    let (a, b) = (Room::a(), Room::b());
    let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() });
    turn(&mut f, &a, 24, 1.5, true);
    let mut restarted_at = None;
    let mut last = None;
    for i in 0..16 {
        let e = f.look(&b, pose(15.0 * i as f32, 0.0), 3.0, 1.0 + i as f64 / 30.0, true, 0.7);
        if e.restarted && restarted_at.is_none() {
            restarted_at = Some(i);
        }
        last = Some(e);
    }
    let at = restarted_at.expect("the switch was never detected");
    assert!(at <= 2, "restarted at frame {at}");
    let last = last.unwrap();
    let (to_b, to_a) = (
        irradiance_nrmse(&last.sh_world, &b.sh().scale(3.0)),
        irradiance_nrmse(&last.sh_world, &a.sh().scale(3.0)),
    );
    assert!(to_b < 0.25 && to_b < 0.5 * to_a, "to B {to_b}, to A {to_a}");
}

#[test]
fn a_stable_room_never_restarts() {
    let room = Room::a();
    let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() });
    for i in 0..48 {
        // Auto exposure from the frame: darker when the sun is in view.
        let yaw = 7.5 * i as f32;
        let k = if (yaw - 40.0).abs() < 40.0 { 0.8 } else { 1.6 };
        let e =
            f.look(&room, pose(yaw, if i % 3 == 0 { 18.0 } else { -5.0 }), k, i as f64 / 10.0, false, 0.7);
        assert!(!e.restarted && !e.held, "frame {i}: {e:?}");
    }
}

/// Angle between the DC colours of two SH (the mean colour of their light), degrees.
fn dc_colour_angle(a: &ShCoefficients, b: &ShCoefficients) -> f32 {
    let (a, b) = (Vec3::from_array(a.dc()), Vec3::from_array(b.dc()));
    a.angle_between(b).to_degrees()
}

/// A camera's white balance drifting through a turn, warm to cool: gains of luminance 1.
fn drifting_gains(i: usize, frames: usize) -> [f32; 3] {
    let t = i as f32 / (frames - 1) as f32;
    let g = [1.15 - 0.3 * t, 1.0, 0.85 + 0.35 * t];
    let y = luminance(g);
    g.map(|v| v / y)
}

#[test]
fn the_estimate_follows_the_camera_white_balance() {
    let room = Room::a();
    let (k, frames) = (1.5, 24);
    let run = |white_balance: bool, gains: &dyn Fn(usize) -> [f32; 3]| {
        let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, white_balance, ..ProbeConfig::default() });
        let mut last = None;
        for i in 0..frames {
            let (yaw, pitch) = (360.0 * i as f32 / frames as f32, if i % 2 == 0 { 20.0 } else { -20.0 });
            let kg = gains(i).map(|g| g * k);
            last = Some(f.look_rgb(&room, pose(yaw, pitch), kg, i as f64 / 30.0, true, 1.0));
        }
        last.unwrap()
    };
    // The truth is in the last frame's white balance.
    let (g0, g_last) = (drifting_gains(0, frames), drifting_gains(frames - 1, frames));
    let truth = room.sh().scale_rgb(g_last.map(|g| g * k));
    let drifting = |i| drifting_gains(i, frames);
    let (followed, ignored) = (run(true, &drifting), run(false, &drifting));
    let (a_on, a_off) =
        (dc_colour_angle(&followed.sh_world, &truth), dc_colour_angle(&ignored.sh_world, &truth));
    eprintln!("colour error: followed {a_on}°, ignored {a_off}°; gains {:?}", followed.white_balance);
    assert!(a_on < 0.5 && a_off > 3.0, "followed {a_on}°, ignored {a_off}°");
    assert!(irradiance_nrmse(&followed.sh_world, &truth) < 0.1);
    // The gains found are the camera's, relative to the first frame (the map's units), but for
    // the lag of the previous frame's weight (WHITE_BALANCE_PRIOR_TEXELS): this room has few
    // mid-tone texels, and the camera drifts by 1.3% a frame.
    for c in [0, 2] {
        let (got, want) = (
            followed.white_balance[c] / followed.white_balance[1],
            (g_last[c] / g0[c]) / (g_last[1] / g0[1]),
        );
        assert!((got / want - 1.0).abs() < 0.03, "channel {c}: {got} vs {want}");
    }
    // A camera that keeps its white balance: the gains stay 1 and nothing changes.
    let fixed = run(true, &|_| g0);
    assert!(fixed.white_balance.iter().all(|g| (g - 1.0).abs() < 0.005), "{:?}", fixed.white_balance);
    let plain = run(false, &|_| g0);
    let truth0 = room.sh().scale_rgb(g0.map(|g| g * k));
    let (e_on, e_off) =
        (irradiance_nrmse(&fixed.sh_world, &truth0), irradiance_nrmse(&plain.sh_world, &truth0));
    assert!((e_on - e_off).abs() < 0.005, "{e_on} vs {e_off}");
}

#[test]
fn another_room_does_not_pass_for_a_white_balance_change() {
    let room = Room::a();
    // The same room with colours that vary around it: to the first, no gains explain it.
    let other = Room { hues: 0.7, ..Room::a() };
    let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() });
    for i in 0..12 {
        f.look(&room, pose(200.0 + 5.0 * i as f32, 0.0), 1.0, i as f64 / 30.0, false, 1.0);
    }
    let e = f.look(&other, pose(260.0, 0.0), 1.0, 0.4, false, 1.0);
    assert!(e.overlap.white_balance_texels >= EXPOSURE_MIN_TEXELS, "{:?}", e.overlap);
    assert!(e.overlap.white_balance_spread > WHITE_BALANCE_MAX_SPREAD, "{:?}", e.overlap);
    assert!(e.white_balance.iter().all(|g| (g - 1.0).abs() < 0.01), "{:?}", e.white_balance);
    // The first room through other gains: a tight fit, followed.
    let g = [1.1, 1.0, 0.9].map(|v| v / luminance([1.1, 1.0, 0.9]));
    let e = f.look_rgb(&room, pose(195.0, 0.0), g, 0.433, false, 1.0);
    assert!(e.overlap.white_balance_spread < 0.02, "{:?}", e.overlap);
    let ratio = |w: [f32; 3], c: usize| w[c] / w[1];
    assert!((ratio(e.white_balance, 0) / ratio(g, 0) - 1.0).abs() < 0.03, "{:?}", e.white_balance);
}

#[test]
fn exposure_ratio_of_a_bracketed_pair() {
    let room = Room::a();
    let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() });
    // Away from the sun, so nothing clips; two stops apart, turned by 12°.
    let a = f.look(&room, pose(200.0, 0.0), 0.5, 0.0, false, 1.0);
    assert_eq!(a.exposure_source, ExposureSource::Reference);
    let b = f.look(&room, pose(212.0, 0.0), 2.0, 0.033, false, 1.0);
    assert_eq!(b.exposure_source, ExposureSource::Overlap);
    assert!((b.exposure.ln() - 4f32.ln()).abs() < 0.01, "exposure {}", b.exposure);
    assert!(b.overlap.exposure_texels > 30, "{:?}", b.overlap);
    // The host's exposure is used as given once its unit is known.
    let (px, _) = room.frame(pose(220.0, 0.0), 1.0);
    let prior = sh::rotate(&room.sh(), pose(220.0, 0.0).inverse());
    let c = f.feed(&px, pose(220.0, 0.0), Some(0.066), Some(10.0), prior, None).unwrap();
    let d = f.feed(&px, pose(220.0, 0.0), Some(0.1), Some(20.0), prior, None).unwrap();
    assert_eq!(d.exposure_source, ExposureSource::Host);
    assert!((d.exposure / c.exposure - 2.0).abs() < 1e-4, "{} / {}", d.exposure, c.exposure);
}

#[test]
fn a_frame_with_no_overlap_falls_back_on_the_prior() {
    let room = Room::a();
    let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() });
    let a = f.look(&room, pose(200.0, 0.0), 1.0, 0.0, false, 1.0);
    // Facing the other way, at twice the exposure: the prior (the true SH here) gives the ratio.
    let b = f.look(&room, pose(20.0, 0.0), 2.0, 0.033, true, 1.0);
    assert_eq!(b.exposure_source, ExposureSource::Prior);
    assert_eq!(b.overlap.exposure_texels, 0);
    assert!((b.exposure - 2.0).abs() < 0.2, "exposure {}", b.exposure);
    assert!(b.coverage > 1.5 * a.coverage && b.frames_fused == 2 && b.sh_world.is_finite());
}

#[test]
fn a_frame_with_nothing_to_compare_where_the_map_has_seen_keeps_the_previous_exposure() {
    let room = Room::a();
    let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() });
    f.look(&room, pose(200.0, 0.0), 1.0, 0.0, false, 1.0);
    let b = f.look(&room, pose(207.5, 0.0), 1.0, 0.033, false, 1.0);
    assert_eq!(b.exposure_source, ExposureSource::Overlap);
    // A black frame (the lens covered) where the map has seen, with a CNN guess 3× too bright:
    // nothing is comparable, and the stream's exposure carries on.
    let black = vec![0u8; (W * H * 3) as usize];
    let prior = sh::rotate(&room.sh(), pose(215.0, 0.0).inverse()).scale(3.0);
    let c = f.feed(&black, pose(215.0, 0.0), Some(0.067), None, prior, None).unwrap();
    assert_eq!(c.exposure_source, ExposureSource::Previous);
    assert_eq!(c.overlap.exposure_texels, 0);
    assert_eq!(c.exposure, b.exposure);
}

#[test]
fn srgb_codes_match_the_rounding_they_replace() {
    // The splat used `((v·255 + ½) as usize).min(255)`; the vectorised codes must agree with it
    // on the working image's values (k / 255) and on anything else a caller may pass.
    let reference = |v: f32| ((v * 255.0 + 0.5) as usize).min(255) as u8;
    let mut values: Vec<f32> = (0..=255).map(|k| k as f32 / 255.0).collect();
    values.extend((0..=255).map(|k| (k as f32 + 0.5) / 255.0));
    values.extend([-1.0, -0.0, -1e-9, 1e-9, 0.999_999, 1.0, 1.5, 1e30, -1e30, f32::INFINITY, f32::NAN]);
    values.extend((0..10_000).map(|i| i as f32 * 1.3e-4 - 0.1));
    let mut codes = Vec::new();
    srgb_codes(&values, &mut codes);
    for (&v, &c) in values.iter().zip(&codes) {
        assert_eq!(c, reference(v), "{v}");
    }
}

/// The sun-room turn with the hidden light given per cell: every clipped cell's mean at
/// `lum` (white) with a bright-tail share `far` of its clipped pixels.
fn hidden_turn(config: ProbeConfig, room: &Room, lum: f32, far: f32, prior_gain: f32) -> ProbeEstimate {
    let mut f = Feeder::new(config);
    let mut last = None;
    for i in 0..24 {
        let q = pose(15.0 * i as f32, if i % 2 == 0 { 20.0 } else { -20.0 });
        let (px, _) = room.frame(q, 1.5);
        let frame = Frame::rgb_tight(&px, W, H).unwrap();
        frame.write_model_input(WORK.0, WORK.1, &mut f.input);
        frame.scan_saturation(WORK.0, WORK.1, &mut f.cells);
        let hidden: Vec<HiddenCell> = f
            .cells
            .iter()
            .map(|c| HiddenCell {
                clipped: c.clipped,
                radiance: [lum * c.clipped as f32; 3],
                far: far * c.clipped as f32,
                unsure: far * c.clipped as f32,
            })
            .collect();
        let obs = Observation {
            image: WorkingImage { width: WORK.0, height: WORK.1, srgb_planar: &f.input },
            saturation: &f.cells,
            orientation: q,
            timestamp_s: Some(i as f64 / 30.0),
            exposure: None,
            prior: Some(sh::rotate(&room.sh(), q.inverse()).scale(1.5 * prior_gain)),
            clip_radiance: None,
            hidden: Some(&hidden),
        };
        last = Some(f.probe.update(&obs).unwrap());
    }
    last.unwrap()
}

#[test]
fn the_hidden_light_places_the_light_and_each_match_mode_does_what_it_says() {
    let room = Room::a();
    let base = ProbeConfig { hfov_deg: HFOV, ..ProbeConfig::default() };
    assert_eq!(base.hidden_match, HiddenMatch::Scale, "the default");
    let given = ProbeConfig { hidden_match: HiddenMatch::None, ..base };
    let tail_mode = ProbeConfig { hidden_match: HiddenMatch::Tail, ..base };
    let truth = room.sh().scale(1.5);
    // The sun (150 × 1.5 = 225 in frame units) restored exactly and taken as given: the turn
    // recovers the room; with no tail share the tail mode adds nothing.
    let exact = hidden_turn(given, &room, 225.0, 0.0, 0.85);
    assert_eq!(hidden_turn(tail_mode, &room, 225.0, 0.0, 0.85).sh_world, exact.sh_world);
    let err = irradiance_nrmse(&exact.sh_world, &truth);
    assert!(err < 0.1, "nrmse {err}");
    // The model says 20 (far too dark): taken as given the sun is lost; the default match
    // scales the hidden light toward 1.3 × the prior (here the truth × 0.85), as it does the
    // area rule's, and the tail mode adds light where the tail share is.
    let dark = hidden_turn(given, &room, 20.0, 0.5, 0.85);
    let scaled = hidden_turn(base, &room, 20.0, 0.5, 0.85);
    let tail = hidden_turn(tail_mode, &room, 20.0, 0.5, 0.85);
    let nrmse = |e: &ProbeEstimate| irradiance_nrmse(&e.sh_world, &truth);
    let (e_dark, e_scaled, e_tail) = (nrmse(&dark), nrmse(&scaled), nrmse(&tail));
    eprintln!("hidden light 20: given {e_dark}, scaled {e_scaled}, tail-matched {e_tail}, exact {err}");
    assert!(e_scaled < 0.5 * e_dark && e_tail < 0.5 * e_dark, "{e_scaled} {e_tail} vs given {e_dark}");
    // The tail mode never takes away what the model restored, even with a prior 10× too dark;
    // the default can (the prior sets the amount), never below the reading.
    let low = hidden_turn(tail_mode, &room, 225.0, 0.5, 0.1);
    let given_low = hidden_turn(given, &room, 225.0, 0.5, 0.1);
    assert!(energy(&low.sh_world) >= 0.999 * energy(&given_low.sh_world));
    let scaled_low = hidden_turn(base, &room, 225.0, 0.5, 0.1);
    assert!(energy(&scaled_low.sh_world) < 0.9 * energy(&given_low.sh_world));
    let read = hidden_turn(ProbeConfig { irradiance_match: 0.0, ..given }, &room, 1.0, 0.0, 0.1);
    assert!(energy(&scaled_low.sh_world) >= 0.999 * energy(&read.sh_world));
}

#[test]
fn the_cnn_schedule_runs_the_cnn_when_it_can_change_the_answer() {
    use schedule::CnnReason::*;
    let room = Room::a();
    let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, cnn_every_frame: false, ..ProbeConfig::default() });
    // A still camera: the first frame, then the minimum rate only.
    let still: Vec<_> = (0..40).map(|i| f.look_scheduled(&room, pose(0.0, 0.0), i as f64 / 30.0)).collect();
    assert_eq!(still[0], Some(Start));
    let runs: Vec<usize> = (0..still.len()).filter(|&i| still[i].is_some()).collect();
    let gap = schedule::MAX_SKIPPED as usize + 1;
    assert_eq!(runs, [0, gap, 2 * gap], "still camera: {still:?}");
    assert!(runs[1..].iter().all(|&i| still[i] == Some(MinimumRate)), "{still:?}");
    // A turn at 7.5° a frame: a new view every few frames, not every frame.
    let turn: Vec<_> =
        (0..48).map(|i| f.look_scheduled(&room, pose(7.5 * i as f32, 0.0), (40 + i) as f64 / 30.0)).collect();
    let novel = turn.iter().filter(|r| **r == Some(NovelView)).count();
    let ran = turn.iter().filter(|r| r.is_some()).count();
    assert!(novel >= 6 && ran <= 30, "turn: {novel} novel views, {ran} runs of 48: {turn:?}");
    // A gap in time, and a reset.
    assert_eq!(f.look_scheduled(&room, pose(0.0, 0.0), 100.0), Some(Gap));
    f.probe.reset();
    assert_eq!(f.probe.cnn_reason(pose(0.0, 0.0), Some(100.1)), Some(Start));
    // A pose jump to where the map has nothing: novel (or merged unchecked: change).
    let mut g = Feeder::new(ProbeConfig { hfov_deg: HFOV, cnn_every_frame: false, ..ProbeConfig::default() });
    for i in 0..3 {
        g.look_scheduled(&room, pose(0.0, 0.0), i as f64 / 30.0);
    }
    assert!(matches!(g.look_scheduled(&room, pose(180.0, 0.0), 0.1), Some(NovelView | Change)));
    // Staying there: the epoch that the jump opened stays open (nothing seen before it is in
    // view to close it), but only its first frames run the CNN, then the minimum rate.
    let stay: Vec<_> =
        (0..20).map(|i| g.look_scheduled(&room, pose(180.0, 0.0), 0.2 + i as f64 / 30.0)).collect();
    let changes = stay.iter().filter(|r| **r == Some(Change)).count();
    assert!(changes >= 1 && changes <= schedule::EPOCH_RUNS as usize, "after the jump: {stay:?}");
    assert!(stay.iter().filter(|r| r.is_some()).count() <= schedule::EPOCH_RUNS as usize + 2, "{stay:?}");
    // Forced.
    let mut h = Feeder::new(ProbeConfig { hfov_deg: HFOV, cnn_every_frame: true, ..ProbeConfig::default() });
    assert!((0..20).all(|i| h.look_scheduled(&room, pose(0.0, 0.0), i as f64 / 30.0) == Some(Forced)));
}

#[test]
fn the_prior_remembers_fewer_runs_under_the_schedule() {
    // The same frames, each with a CNN estimate: 40 at one brightness, then 12 at twice it. The
    // prior is a running mean over its window, so after the step it has moved by
    // 1 − (1 − 1/window)^12 of it: 16 runs under the schedule, 32 with the CNN on every frame.
    let room = Room::a();
    let moved = |cnn_every_frame: bool| {
        let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, cnn_every_frame, ..ProbeConfig::default() });
        let before = (0..40).map(|i| f.look(&room, pose(0.0, 0.0), 1.0, i as f64 / 30.0, false, 1.0)).last();
        let after = (40..52).map(|i| f.look(&room, pose(0.0, 0.0), 1.0, i as f64 / 30.0, false, 2.0)).last();
        after.unwrap().energies.prior / before.unwrap().energies.prior - 1.0
    };
    let expected = |window: u32| 1.0 - (1.0 - 1.0 / window as f32).powi(12);
    let defaults = ProbeConfig::default();
    let (scheduled, every) = (moved(false), moved(true));
    assert!((scheduled - expected(defaults.scheduled_prior_runs)).abs() < 0.01, "{scheduled}");
    assert!((every - expected(defaults.prior_frames)).abs() < 0.01, "{every}");
    assert_eq!((defaults.prior_window(), defaults.scheduled_prior_runs, defaults.prior_frames), (16, 16, 32));
}

#[test]
fn a_change_of_scene_runs_the_cnn_until_the_probe_restarts() {
    let (a, b) = (Room::a(), Room::b());
    let mut f = Feeder::new(ProbeConfig { hfov_deg: HFOV, cnn_every_frame: false, ..ProbeConfig::default() });
    for i in 0..20 {
        f.look_scheduled(&a, pose(0.0, 0.0), i as f64 / 30.0);
    }
    // Room b at the same pose: the frames disagree with the map, so the CNN runs on the next
    // frames (rule 4) and the restarted probe gets fresh estimates of the new room.
    let after: Vec<_> = (20..30).map(|i| f.look_scheduled(&b, pose(0.0, 0.0), i as f64 / 30.0)).collect();
    let ran = after.iter().filter(|r| r.is_some()).count();
    assert!(ran >= 2 && after[1].is_some(), "after the change: {after:?}");
}
// The radiance field (issue #26) against the same synthetic rooms.
#[path = "reflection_tests.rs"]
mod reflection;
