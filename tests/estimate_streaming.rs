//! The streaming Savitzky–Golay fit against its reference refit, and over a day-long stream.

use axode::detect::{SmdDetector, WindowEvent};
use axode::estimate::{
    EstimatorConfig, FitMode, RelativePose, SavitzkyGolay, SavitzkyGolayRefit, SensedTwist,
    TwistEstimator,
};
use axode::localize::{localize, Aggregate, WindowSample};
use axode::math::so3_log;
use axode::pipeline::{CommandHistory, SegmentSensors, SmdRecord, SmdStage};
use axode::robot::Robot;
use axode::sample::Sample;
use axode::screw::isa;
use axode::synth::{synthesize, ContactSpec, NoiseSpec, SynthConfig};

fn robot() -> Robot {
    let path = format!("{}/scenes/robots/bajo2012.toml", env!("CARGO_MANIFEST_DIR"));
    Robot::load(path.as_ref()).unwrap()
}

/// The paper's trajectory at 80 Hz with jitter, 5 % dropouts, a contact at segment 2, and
/// sample instants moved by up to ±30 % of the period (irregular sampling).
fn noisy_stream(robot: &Robot, seed: u64) -> Vec<Sample> {
    let mut config = SynthConfig::paper(robot, 80.0);
    config.seed = seed;
    config.contacts = vec![ContactSpec {
        segment: 2,
        disk: 4,
        at_s: 3.0,
    }];
    config.noise = NoiseSpec {
        position_m: 0.1e-3,
        rotation_rad: 0.1f64.to_radians(),
        dropout_probability: 0.05,
    };
    let mut samples = synthesize(robot, &config).unwrap();
    for (i, s) in samples.iter_mut().enumerate() {
        let wobble = ((i as f64 * 12.9898 + seed as f64).sin() * 43758.5453).fract();
        s.t_s += 0.3 * wobble / 80.0;
    }
    samples
}

fn relative_poses(robot: &Robot, samples: &[Sample], k: usize) -> Vec<RelativePose> {
    let sensors = SegmentSensors::of(robot, k);
    samples
        .iter()
        .filter_map(|s| sensors.relative(s).map(|(_, r)| r))
        .collect()
}

#[derive(Debug, Default)]
struct Worst {
    p: f64,
    r: f64,
    v: f64,
    omega: f64,
}

fn compare(a: &[Option<SensedTwist>], b: &[Option<SensedTwist>], worst: &mut Worst) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        match (x, y) {
            (None, None) => {}
            (Some(x), Some(y)) => {
                assert_eq!(x.t_s, y.t_s);
                assert_eq!(x.available_s, y.available_s);
                worst.p = worst.p.max((x.p_g_in_b - y.p_g_in_b).norm());
                worst.r = worst
                    .r
                    .max(so3_log(&(x.r_g_in_b * y.r_g_in_b.transpose())).norm());
                worst.v = worst.v.max((x.twist.v - y.twist.v).norm());
                worst.omega = worst.omega.max((x.twist.omega - y.twist.omega).norm());
            }
            _ => panic!("one estimator gave an estimate, the other none: {x:?} {y:?}"),
        }
    }
}

/// What the streaming fit may differ from the refit by: the two fit their rotations in
/// different tangent charts (the anchor, at most half a window old, against the sample
/// nearest the evaluation instant), which differ by second-order terms of the
/// Baker–Campbell–Hausdorff series; positions are fitted in one chart by both, and differ by
/// rounding. Measured on these streams (3 seeds, 3 segments, orders 1–4): p 3e-14 m,
/// v 1.3e-12 m/s, R 3.6e-6 rad, ω 3.3e-5 rad/s (0.1° jitter puts ω's own noise near 1e-2).
const TOL_P_M: f64 = 1e-12;
const TOL_V_M_S: f64 = 1e-10;
const TOL_R_RAD: f64 = 2e-5;
const TOL_OMEGA_RAD_S: f64 = 2e-4;

#[test]
fn the_streaming_fit_matches_the_refit_on_noisy_irregular_streams_with_dropouts() {
    let robot = robot();
    let windows = [
        (0.6, FitMode::Causal),
        (0.4, FitMode::Causal),
        (0.4, FitMode::Centred),
    ];
    let mut estimates = 0;
    for (window_s, mode) in windows {
        for order in 1..=4 {
            let mut worst = Worst::default();
            for seed in 1..=3 {
                let samples = noisy_stream(&robot, seed);
                for k in 1..=3 {
                    let poses = relative_poses(&robot, &samples, k);
                    let mut new = SavitzkyGolay::new(window_s, order, mode).unwrap();
                    let mut old = SavitzkyGolayRefit::new(window_s, order, mode).unwrap();
                    let a: Vec<_> = poses.iter().map(|p| new.push(p)).collect();
                    let b: Vec<_> = poses.iter().map(|p| old.push(p)).collect();
                    compare(&a, &b, &mut worst);
                    estimates += a.iter().flatten().count();
                }
            }
            let what = format!("{window_s} s {mode:?} order {order}: {worst:?}");
            assert!(worst.p < TOL_P_M, "{what}");
            assert!(worst.v < TOL_V_M_S, "{what}");
            assert!(worst.r < TOL_R_RAD, "{what}");
            assert!(worst.omega < TOL_OMEGA_RAD_S, "{what}");
        }
    }
    assert!(estimates > 50_000, "{estimates} estimates compared");
}

#[test]
fn a_rotation_about_a_fixed_axis_is_fitted_alike_in_every_chart() {
    // Every chart of a one-axis rotation is the same line, so the two fits agree to rounding.
    let axis = axode::math::Vec3::new(0.3, -0.5, 0.8).normalize();
    let poses: Vec<_> = (0..400)
        .map(|i| {
            let t = i as f64 / 80.0 + 0.002 * (i as f64 * 0.7).sin();
            let angle = 0.4 * t + 0.3 * (1.3 * t).sin();
            RelativePose {
                t_s: t,
                p_g_in_b: axode::math::Vec3::new(0.01 * t, 0.02, 0.045 - 0.001 * t * t),
                r_g_in_b: axode::math::so3_exp(&(axis * angle)),
            }
        })
        .collect();
    let mut new = SavitzkyGolay::new(0.6, 2, FitMode::Causal).unwrap();
    let mut old = SavitzkyGolayRefit::new(0.6, 2, FitMode::Causal).unwrap();
    let a: Vec<_> = poses.iter().map(|p| new.push(p)).collect();
    let b: Vec<_> = poses.iter().map(|p| old.push(p)).collect();
    let mut worst = Worst::default();
    compare(&a, &b, &mut worst);
    assert!(worst.omega < 1e-12 && worst.r < 1e-13, "{worst:?}");
}

/// Segment `k`'s Algorithm 1 steps over `samples` with the robot file's ε, ζ and Q, on the
/// streaming fit or on the refit.
fn smd_records(
    robot: &Robot,
    samples: &[Sample],
    k: usize,
    window_s: f64,
    refit: bool,
) -> Vec<SmdRecord> {
    let seg = &robot.segments[k - 1];
    let det = &seg.detection;
    let detector = SmdDetector::new(
        seg.length_m,
        det.epsilon_m,
        det.zeta_rad_s,
        det.window_s,
        false,
    )
    .unwrap();
    let config = EstimatorConfig::SavitzkyGolay {
        window_s,
        order: 2,
        mode: FitMode::Causal,
    };
    let estimator: Box<dyn TwistEstimator> = if refit {
        Box::new(SavitzkyGolayRefit::new(window_s, 2, FitMode::Causal).unwrap())
    } else {
        config.build().unwrap()
    };
    let history = CommandHistory::for_estimator(k, &config);
    let mut stage = SmdStage::with_estimator(robot, k, estimator, history, detector);
    samples.iter().filter_map(|s| stage.step(s)).collect()
}

/// How far Algorithm 1's μ_k on the streaming fit may be from the refit's where its gate is
/// open (‖ω‖ > ζ_k): the ω tolerance above moves a sensed axis by |δω|/|ω| times its
/// distance; measured 0.9 µm over 8 seeds, against ε_k of 5–10 mm.
const TOL_MU_M: f64 = 5e-6;
/// The same with the gate closed, where a slow ω leaves the axis ill-defined and μ_k is only
/// recorded: measured 10.6 µm.
const TOL_MU_UNGATED_M: f64 = 1e-4;

#[test]
fn algorithm_1_detects_alike_and_mu_stays_within_tolerance_on_the_streaming_fit() {
    let robot = robot();
    let (mut worst_mu, mut worst_ungated) = (0f64, 0f64);
    let mut detections = 0;
    for seed in 1..=8 {
        let samples = noisy_stream(&robot, seed);
        for k in 1..=3 {
            let a = smd_records(&robot, &samples, k, 0.6, false);
            let b = smd_records(&robot, &samples, k, 0.6, true);
            assert_eq!(a.len(), b.len(), "seed {seed} segment {k}");
            for (x, y) in a.iter().zip(&b) {
                assert_eq!(x.step.t_s, y.step.t_s);
                assert_eq!((x.psi, x.psi_dot), (y.psi, y.psi_dot));
                assert_eq!(x.step.gate_open, y.step.gate_open);
                assert_eq!(x.step.event, y.step.event, "seed {seed} segment {k}");
                assert_eq!(x.step.score.is_some(), y.step.score.is_some());
                if let (Some(p), Some(q)) = (x.step.score, y.step.score) {
                    let worst = if x.step.gate_open {
                        &mut worst_mu
                    } else {
                        &mut worst_ungated
                    };
                    *worst = worst.max((p - q).abs());
                }
            }
            detections += a
                .iter()
                .filter(|r| matches!(r.step.event, Some(WindowEvent::Detected(_))))
                .count();
        }
    }
    assert!(worst_mu < TOL_MU_M, "gated μ_k differs by {worst_mu} m");
    assert!(
        worst_ungated < TOL_MU_UNGATED_M,
        "ungated μ_k differs by {worst_ungated} m"
    );
    // Segment 2 (the contact) detects on every seed: the comparison covers detections.
    assert_eq!(detections, 8);
}

#[test]
fn algorithm_2_localizes_alike_on_the_streaming_fit() {
    let robot = robot();
    let (k, window_s) = (2, 0.4);
    for seed in 1..=4 {
        let samples = noisy_stream(&robot, seed);
        let detection = smd_records(&robot, &samples, k, 0.6, false)
            .iter()
            .find_map(|r| match r.step.event {
                Some(WindowEvent::Detected(d)) => Some(d),
                _ => None,
            })
            .expect("segment 2 detects");
        let seg = &robot.segments[k - 1];
        let poses = relative_poses(&robot, &samples, k);
        // The whole stream's commands (the pipeline keeps the last window's and reads them as
        // the estimates come).
        let mut history = CommandHistory::new(k, 1e9);
        for s in &samples {
            history.push(s);
        }
        let localized = |est: &mut dyn TwistEstimator| {
            let window: Vec<WindowSample> = poses
                .iter()
                .filter_map(|p| est.push(p))
                .filter(|e| (detection.window_start_t_s..=detection.detected_t_s).contains(&e.t_s))
                .filter_map(|e| {
                    let (psi, psi_dot) = history.at(e.t_s)?;
                    Some(WindowSample {
                        psi,
                        psi_dot,
                        sensed_isa_point: isa(&e.p_g_in_b, &e.twist)?.point,
                        base: None,
                    })
                })
                .collect();
            let psi_c = history.at(detection.window_start_t_s).unwrap().0;
            localize(seg.length_m, seg.disks, psi_c, &window, Aggregate::Mean)
                .unwrap()
                .unwrap()
        };
        let a = localized(&mut SavitzkyGolay::new(window_s, 2, FitMode::Causal).unwrap());
        let b = localized(&mut SavitzkyGolayRefit::new(window_s, 2, FitMode::Causal).unwrap());
        assert_eq!(a.disk, b.disk, "seed {seed}");
        for (x, y) in a.candidates.iter().zip(&b.candidates) {
            let (x, y) = (x.mean_smd_m.unwrap(), y.mean_smd_m.unwrap());
            assert!((x - y).abs() < TOL_MU_M, "seed {seed}: {x} vs {y}");
        }
    }
}

/// A day of samples at 80 Hz: a wobbling rotation about a turning axis and a wandering
/// position, with 0.1 mm / 0.1° of deterministic pseudo-noise and irregular instants.
fn day_pose(i: u64) -> RelativePose {
    let x = i as f64;
    let hash = |a: f64| ((a * 12.9898).sin() * 43758.5453).fract();
    let t = x / 80.0 + 0.002 * hash(x + 0.5);
    let axis = axode::math::Vec3::new((0.11 * t).sin(), (0.07 * t).cos(), 0.5).normalize();
    let angle = 0.6 * (0.9 * t).sin();
    let jitter = |a: f64| 1e-4 * hash(x * 3.1 + a);
    let tilt = axode::math::Vec3::new(jitter(1.0), jitter(2.0), jitter(3.0)) * 30.0;
    RelativePose {
        t_s: t,
        p_g_in_b: axode::math::Vec3::new(
            0.01 * (0.5 * t).sin() + jitter(4.0),
            0.01 * (0.3 * t).cos() + jitter(5.0),
            0.045 + jitter(6.0),
        ),
        r_g_in_b: axode::math::so3_exp(&(axis * angle + tilt)),
    }
}

#[test]
fn a_day_of_sliding_updates_does_not_drift() {
    // The sums are rebuilt every half window, so after 24 h the streaming fit must still agree
    // with a refit of the same window as closely as after a minute: positions (one chart for
    // both) to rounding, rotations to the chart tolerance.
    const DAY: u64 = 24 * 3600 * 80;
    let checkpoints = [60 * 80, DAY / 2, DAY];
    let mut est = SavitzkyGolay::new(0.6, 2, FitMode::Causal).unwrap();
    let mut worst = Vec::new();
    let mut i = 0;
    for &until in &checkpoints {
        while i < until - 100 {
            est.push(&day_pose(i));
            i += 1;
        }
        // The last 100 samples (1.25 s, over two windows) through both.
        let mut refit = SavitzkyGolayRefit::new(0.6, 2, FitMode::Causal).unwrap();
        let mut w = Worst::default();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        while i < until {
            let pose = day_pose(i);
            a.push(est.push(&pose));
            b.push(refit.push(&pose));
            i += 1;
        }
        // Compare once the refit holds a whole window (0.6 s, 48 samples, and slack for the
        // irregular instants).
        compare(&a[60..], &b[60..], &mut w);
        worst.push(w);
    }
    for w in &worst {
        assert!(w.p < TOL_P_M && w.v < TOL_V_M_S, "{worst:?}");
        assert!(w.r < TOL_R_RAD && w.omega < TOL_OMEGA_RAD_S, "{worst:?}");
    }
    // No growth: the day's end is no worse than its first minute beyond rounding noise.
    assert!(worst[2].p < 1e-14 + 4.0 * worst[0].p, "{worst:?}");
    assert!(worst[2].v < 1e-12 + 4.0 * worst[0].v, "{worst:?}");
}

#[test]
fn a_nan_pose_spoils_only_the_windows_that_hold_it_as_in_the_refit() {
    let robot = robot();
    let samples = noisy_stream(&robot, 5);
    let mut poses = relative_poses(&robot, &samples, 2);
    poses[200].p_g_in_b.x = f64::NAN;
    poses[300].r_g_in_b[(0, 1)] = f64::NAN;
    let mut new = SavitzkyGolay::new(0.6, 2, FitMode::Causal).unwrap();
    let mut old = SavitzkyGolayRefit::new(0.6, 2, FitMode::Causal).unwrap();
    let a: Vec<_> = poses.iter().map(|p| new.push(p)).collect();
    let b: Vec<_> = poses.iter().map(|p| old.push(p)).collect();
    let finite = |e: &SensedTwist| {
        e.twist
            .v
            .iter()
            .chain(e.twist.omega.iter())
            .all(|x| x.is_finite())
    };
    let (mut spoiled, mut clean) = (Vec::new(), Vec::new());
    for (x, y) in a.iter().zip(&b) {
        let (Some(x), Some(y)) = (x, y) else {
            assert_eq!(x.is_some(), y.is_some());
            continue;
        };
        assert_eq!(finite(x), finite(y), "at {}", x.t_s);
        if finite(x) {
            clean.push(Some(*x));
            spoiled.push(Some(*y));
        }
    }
    // Where both are finite, they agree as on a clean stream.
    let mut worst = Worst::default();
    compare(&clean, &spoiled, &mut worst);
    assert!(
        worst.omega < TOL_OMEGA_RAD_S && worst.p < TOL_P_M,
        "{worst:?}"
    );
    assert!(a.iter().flatten().filter(|e| !finite(e)).count() > 40);
    assert!(finite(a.last().unwrap().as_ref().unwrap()), "recovered");
}
