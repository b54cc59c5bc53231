//! The probe's statuses on bad input, and its outputs on garbage frames: never non-finite.

use glam::Quat;

use super::*;

#[test]
fn bad_inputs_return_statuses_and_leave_the_probe_alone() {
    let room = Room::a();
    let (px, _) = room.frame(Quat::IDENTITY, 1.0);
    let prior = room.sh();
    let mut f = Feeder::new(ProbeConfig::default());
    f.feed(&px, Quat::IDENTITY, Some(0.0), None, prior, None).unwrap();
    let bad_q = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0);
    assert_eq!(f.feed(&px, bad_q, None, None, prior, None).unwrap_err().status, Status::NonFinite);
    let zero_q = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    assert_eq!(f.feed(&px, zero_q, None, None, prior, None).unwrap_err().status, Status::InvalidArgument);
    for (x, status) in
        [(-1.0, Status::InvalidArgument), (0.0, Status::InvalidArgument), (f32::INFINITY, Status::NonFinite)]
    {
        assert_eq!(f.feed(&px, Quat::IDENTITY, None, Some(x), prior, None).unwrap_err().status, status);
    }
    let mut bad_prior = prior;
    bad_prior.rgb[2][5] = f32::INFINITY;
    assert_eq!(
        f.feed(&px, Quat::IDENTITY, None, None, bad_prior, None).unwrap_err().status,
        Status::NonFinite
    );
    assert_eq!(
        f.feed(&px, Quat::IDENTITY, None, None, prior, Some([1.0, f32::NAN, 1.0])).unwrap_err().status,
        Status::NonFinite
    );
    assert_eq!(
        f.feed(&px, Quat::IDENTITY, None, None, prior, Some([1.0, -1.0, 1.0])).unwrap_err().status,
        Status::InvalidArgument
    );
    assert_eq!(f.probe.fused, 1, "errors must not fuse anything");
    // Odd clocks are not errors: NaN (no information), backwards, a huge gap.
    for t in [Some(f64::NAN), Some(-5.0), Some(1e12), None, Some(f64::INFINITY)] {
        let e = f.feed(&px, Quat::IDENTITY, t, None, prior, None).unwrap();
        assert!(e.sh_world.is_finite());
        if t == Some(1e12) {
            // A gap makes the map stale: every weight capped before this frame's merge.
            assert!(f.probe.map.weight.iter().all(|&w| w <= STALE_WEIGHT + 1.0));
        }
    }
    let mut wrong = Feeder::new(ProbeConfig::default());
    wrong.cells.pop();
    let frame = Frame::rgb_tight(&px, W, H).unwrap();
    frame.write_model_input(WORK.0, WORK.1, &mut wrong.input);
    let obs = Observation {
        image: WorkingImage { width: WORK.0, height: WORK.1, srgb_planar: &wrong.input },
        saturation: &wrong.cells,
        orientation: Quat::IDENTITY,
        timestamp_s: None,
        exposure: None,
        prior: Some(prior),
        clip_radiance: None,
        hidden: None,
    };
    assert_eq!(wrong.probe.update(&obs).unwrap_err().status, Status::InvalidSize);
    assert!(WorldProbe::new(ProbeConfig { hfov_deg: f32::NAN, ..ProbeConfig::default() }).is_err());
    // Hidden light per cell: one bad value anywhere is refused, and nothing is fused.
    let good = HiddenCell { clipped: 1, radiance: [2.0, 0.0, 3.0], far: 0.5, unsure: 0.0 };
    let mut cells = vec![good; (WORK.0 * WORK.1) as usize];
    let valid = Observation { saturation: &f.cells, hidden: Some(&cells), ..obs };
    assert!(f.probe.update(&valid).is_ok(), "valid hidden light");
    let fused = f.probe.fused;
    for (i, bad) in [
        HiddenCell { radiance: [f32::NAN, 1.0, 1.0], ..good },
        HiddenCell { radiance: [1.0, f32::INFINITY, 1.0], ..good },
        HiddenCell { radiance: [1.0, 1.0, -1e-3], ..good },
        HiddenCell { far: f32::NEG_INFINITY, ..good },
        HiddenCell { far: f32::NAN, ..good },
    ]
    .into_iter()
    .enumerate()
    {
        let at = [0, 777, cells.len() - 1][i % 3];
        cells[at] = bad;
        let obs = Observation { saturation: &f.cells, hidden: Some(&cells), ..obs };
        assert_eq!(f.probe.update(&obs).unwrap_err().status, Status::NonFinite, "{bad:?}");
        cells[at] = good;
    }
    assert_eq!(f.probe.fused, fused, "errors must not fuse anything");
}

#[test]
fn garbage_never_comes_out_non_finite() {
    let mut f = Feeder::new(ProbeConfig::default());
    let mut s = 0x2545_f491_u32;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        s
    };
    let mut ok = 0;
    for i in 0..60 {
        let px: Vec<u8> =
            (0..W * H * 3).map(|_| if next() % 7 == 0 { 255 } else { (next() >> 24) as u8 }).collect();
        let q = Quat::from_xyzw(
            (next() as f32 / u32::MAX as f32) - 0.5,
            (next() as f32 / u32::MAX as f32) - 0.5,
            (next() as f32 / u32::MAX as f32) - 0.5,
            1e-3,
        );
        let exposure = [None, Some(1e-30), Some(1e30), Some(1.0)][i % 4];
        let mut prior = ShCoefficients::zero();
        prior.rgb[i % 3][0] = [0.0, 1e6, -1e6, 3.0, 1e30][i % 5];
        let clip = [None, Some([1e30; 3]), Some([0.0; 3])][i % 3];
        match f.feed(&px, q, Some(i as f64 * 0.05), exposure, prior, clip) {
            Ok(e) => {
                ok += 1;
                assert!(
                    e.sh_world.is_finite()
                        && e.coverage.is_finite()
                        && e.exposure.is_finite()
                        && e.exposure > 0.0
                );
            }
            // Radiance beyond f32 (a 1e30 prior at a 1e13 exposure) is reported, never returned.
            Err(e) => assert_eq!(e.status, Status::Inference, "{e}"),
        }
    }
    assert!(ok >= 48, "{ok} of 60 frames estimated");
    f.probe.reset();
    assert!(f.probe.map.is_empty());
}
