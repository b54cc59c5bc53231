//! Tracking ([`super::super::track`]): which frames are tracked, what a tracked frame changes
//! (not the texels it sees clipped) and when it is fused in full after all.

use super::*;

/// What the estimator does with a frame of `room` at exposure `k`: the schedule's prior, then
/// tracking when the probe allows it (counts-only cells, nothing else), else the full update.
/// Returns the estimate and whether the frame was tracked.
fn look_estimator(f: &mut Feeder, room: &Room, q: Quat, k: f32, t: f64) -> (ProbeEstimate, bool) {
    let reason = f.probe.cnn_reason(q, Some(t));
    let (px, _) = room.frame(q, k);
    if reason.is_none() && f.probe.tracks(q, Some(t)) {
        let frame = Frame::rgb_tight(&px, W, H).unwrap();
        frame.write_model_input(WORK.0, WORK.1, &mut f.input);
        frame.scan_clipped(WORK.0, WORK.1, &mut f.cells);
        let obs = Observation {
            image: WorkingImage { width: WORK.0, height: WORK.1, srgb_planar: &f.input },
            saturation: &f.cells,
            orientation: q,
            timestamp_s: Some(t),
            exposure: None,
            prior: None,
            clip_radiance: None,
            hidden: None,
        };
        if let Some(est) = f.probe.track(&obs).unwrap() {
            return (est, true);
        }
    }
    let prior = reason.map(|_| sh::rotate(&room.sh(), q.inverse()).scale(0.85 * k));
    (f.feed(&px, q, Some(t), None, prior, None).unwrap(), false)
}

fn scheduled() -> Feeder {
    Feeder::new(ProbeConfig { hfov_deg: HFOV, cnn_every_frame: false, ..ProbeConfig::default() })
}

#[test]
fn a_still_camera_is_tracked_between_merges_and_follows_the_exposure() {
    let room = Room::a();
    let mut f = scheduled();
    let q = pose(35.0, 0.0); // the sun in view
    let looks: Vec<_> = (0..24).map(|i| look_estimator(&mut f, &room, q, 1.0, i as f64 / 30.0)).collect();
    let tracked: Vec<bool> = looks.iter().map(|l| l.1).collect();
    assert!(!tracked[0], "the first frame is merged");
    // Never more than TRACK_MAX_STILL in a row, and most frames of a still view tracked.
    let max = super::super::track::TRACK_MAX_STILL as usize;
    assert!(tracked.windows(max + 1).all(|w| w.iter().any(|t| !t)), "{tracked:?}");
    assert!(tracked.iter().filter(|&&t| t).count() >= 24 * max / (max + 1) - 2, "{tracked:?}");
    // A tracked frame is merged (the count grows) but for the texels it sees clipped.
    for w in looks.windows(2) {
        assert_eq!(w[1].0.frames_fused, w[0].0.frames_fused + 1);
    }
    // Bring the probe to a frame that will be tracked, then halve the exposure: the estimate
    // follows it, and the sun's texels (clipped at either exposure) keep what the full frames
    // restored.
    let mut i = 24;
    let mut last = looks.last().unwrap().0;
    while !f.probe.tracks(q, Some(i as f64 / 30.0)) {
        last = look_estimator(&mut f, &room, q, 1.0, i as f64 / 30.0).0;
        i += 1;
    }
    let map = f.probe.map();
    let sun: Vec<usize> =
        (0..map.weight.len()).filter(|&t| map.weight[t] > 0.0 && map.clipped[t] > map::C_LOW).collect();
    let before: Vec<[f32; 3]> = sun.iter().map(|&t| map.radiance[t]).collect();
    assert!(!sun.is_empty(), "the sun is clipped");
    let (dark, tracked) = look_estimator(&mut f, &room, q, 0.5, i as f64 / 30.0);
    assert!(tracked, "a still frame at another exposure is tracked");
    let after: Vec<[f32; 3]> = sun.iter().map(|&t| f.probe.map().radiance[t]).collect();
    assert_eq!(before, after, "the texels a tracked frame sees clipped are left as they were");
    let ratio = dark.sh_world.rgb[1][0] / last.sh_world.rgb[1][0];
    assert!(
        (ratio - 0.5).abs() < 0.02 && (dark.exposure / last.exposure - 0.5).abs() < 0.02,
        "{ratio} {}",
        dark.exposure
    );
}

#[test]
fn a_tracked_frame_that_disagrees_with_the_map_is_fused_in_full() {
    let (a, b) = (Room::a(), Room::b());
    let mut f = scheduled();
    let q = pose(0.0, 0.0);
    let mut i = 0;
    while i < 3
        || !(f.probe.cnn_reason(q, Some(i as f64 / 30.0)).is_none()
            && f.probe.tracks(q, Some(i as f64 / 30.0)))
    {
        look_estimator(&mut f, &a, q, 1.0, i as f64 / 30.0);
        i += 1;
    }
    // Another room at the same pose: the rules (pose and state) allow tracking, the comparison
    // does not, and the probe is left as it was for the full update.
    let t = i as f64 / 30.0;
    let (px, _) = b.frame(q, 1.0);
    let frame = Frame::rgb_tight(&px, W, H).unwrap();
    frame.write_model_input(WORK.0, WORK.1, &mut f.input);
    frame.scan_clipped(WORK.0, WORK.1, &mut f.cells);
    let (wb, exposure, evidence) = (f.probe.white_balance, f.probe.last_exposure, f.probe.evidence);
    let obs = Observation {
        image: WorkingImage { width: WORK.0, height: WORK.1, srgb_planar: &f.input },
        saturation: &f.cells,
        orientation: q,
        timestamp_s: Some(t),
        exposure: None,
        prior: None,
        clip_radiance: None,
        hidden: None,
    };
    assert!(f.probe.track(&obs).unwrap().is_none(), "another room is not tracked");
    assert_eq!((f.probe.white_balance, f.probe.last_exposure, f.probe.evidence), (wb, exposure, evidence));
    // The full update sees the evidence, and the next frame is not tracked.
    let est = f.feed(&px, q, Some(t), None, None, None).unwrap();
    assert!(est.held, "{:?}", est.overlap);
    assert!(!f.probe.tracks(q, Some(t + 1.0 / 30.0)));
}

#[test]
fn a_camera_that_moves_by_more_than_still_deg_is_tracked_at_most_every_other_frame() {
    // 1.5° a frame: more than STILL_DEG from the last full frame whenever one was tracked, so
    // the turn's limit holds; at 0.3° a frame the still one does, until the view has moved.
    let room = Room::a();
    let run = |step: f32| {
        let mut f = scheduled();
        (0..40)
            .map(|i| look_estimator(&mut f, &room, pose(30.0 + step * i as f32, 0.0), 1.0, i as f64 / 30.0).1)
            .collect::<Vec<bool>>()
    };
    let (slow, fast) = (run(0.3), run(1.5));
    let turn_max = super::super::track::TRACK_MAX as usize;
    assert!(fast.windows(turn_max + 1).all(|w| w.iter().any(|t| !t)), "{fast:?}");
    assert!(fast.iter().any(|&t| t), "{fast:?}");
    // Within 1° of the last full frame: at most 3 frames of 0.3° (0.9°) tracked in a row.
    assert!(slow.windows(5).all(|w| w.iter().any(|t| !t)), "{slow:?}");
    assert!(slow.windows(turn_max + 1).any(|w| w.iter().all(|&t| t)), "{slow:?}");
    // The turn's limit also holds for a still camera when the still one is set lower.
    let mut f = Feeder::new(ProbeConfig {
        hfov_deg: HFOV,
        cnn_every_frame: false,
        track_max_still: 0,
        ..ProbeConfig::default()
    });
    let q = pose(35.0, 0.0);
    let still: Vec<bool> =
        (0..24).map(|i| look_estimator(&mut f, &room, q, 1.0, i as f64 / 30.0).1).collect();
    assert!(still.windows(turn_max + 1).all(|w| w.iter().any(|t| !t)), "{still:?}");
    assert!(still.iter().any(|&t| t), "{still:?}");
}

#[test]
fn a_turn_merges_a_frame_every_few_and_nothing_is_tracked_with_the_cnn_on_every_frame() {
    let room = Room::a();
    let mut f = scheduled();
    let turn: Vec<bool> = (0..48)
        .map(|i| look_estimator(&mut f, &room, pose(7.5 * i as f32, 0.0), 1.0, i as f64 / 30.0).1)
        .collect();
    let max = super::super::track::TRACK_MAX as usize;
    assert!(turn.windows(max + 1).all(|w| w.iter().any(|t| !t)), "{turn:?}");
    assert!(turn.iter().any(|&t| t), "a turn at 7.5° a frame has frames the map holds: {turn:?}");
    let mut every =
        Feeder::new(ProbeConfig { hfov_deg: HFOV, cnn_every_frame: true, ..ProbeConfig::default() });
    let q = pose(0.0, 0.0);
    assert!((0..20).all(|i| !look_estimator(&mut every, &room, q, 1.0, i as f64 / 30.0).1));
    // Off, and a bad share.
    let mut off =
        Feeder::new(ProbeConfig { hfov_deg: HFOV, track_novel_share: 0.0, ..ProbeConfig::default() });
    assert!((0..20).all(|i| !look_estimator(&mut off, &room, q, 1.0, i as f64 / 30.0).1));
    for share in [-0.1, 1.5, f32::NAN] {
        let e =
            WorldProbe::new(ProbeConfig { track_novel_share: share, ..ProbeConfig::default() }).unwrap_err();
        assert_eq!(e.status, Status::InvalidArgument);
    }
}

#[test]
fn a_light_switched_on_in_front_of_a_still_camera_is_restored_within_track_max_still_frames() {
    // The switch shows only in pixels that clip (a small bright source), so no tracked frame
    // disagrees with the map: the next full frame, at most TRACK_MAX_STILL frames on, restores
    // it. Compared with the limit of every other frame (1.2.3's) after as many frames.
    let on = Room { sun_radius_deg: 4.0, ..Room::a() };
    let off = Room { sun_radiance: 0.0, ..on };
    let q = pose(35.0, 0.0);
    let max = super::super::track::TRACK_MAX_STILL as usize;
    let run = |track_max_still: u32| {
        let mut f = Feeder::new(ProbeConfig {
            hfov_deg: HFOV,
            cnn_every_frame: false,
            track_max_still,
            ..ProbeConfig::default()
        });
        let looks: Vec<_> = (0..16 + max + 1)
            .map(|i| look_estimator(&mut f, if i < 16 { &off } else { &on }, q, 1.0, i as f64 / 30.0))
            .collect();
        let dc = |l: &(ProbeEstimate, bool)| l.0.sh_world.rgb[1][0];
        (dc(&looks[15]), dc(looks.last().unwrap()), looks[16..].iter().filter(|l| l.1).count())
    };
    let ((dark, still, tracked), (_, every_other, _)) = (run(max as u32), run(1));
    assert!(tracked <= max, "a full frame within {} frames of the switch", max + 1);
    assert!(every_other > 1.2 * dark, "the light matters: {dark} -> {every_other}");
    assert!((still / every_other - 1.0).abs() < 0.05, "{dark} -> {still}, against {every_other}");
}
