//! Twist estimators against motions whose twist is known in closed form.

use axode::estimate::{
    relative_pose, BackwardDifference, EstimatorConfig, FitMode, RelativePose, SavitzkyGolay,
    TwistEstimator,
};
use axode::kinematics::ConstrainedSegment;
use axode::math::{so3_exp, so3_log, Iso3, Mat3, Quat, Vec3};
use axode::synth::QuinticTrajectory;

fn feed(est: &mut dyn TwistEstimator, poses: &[RelativePose]) -> Vec<axode::estimate::SensedTwist> {
    poses.iter().filter_map(|p| est.push(p)).collect()
}

#[test]
fn savitzky_golay_is_exact_on_polynomial_motion_in_both_modes() {
    // p quadratic in t and a rotation about a fixed axis by a quadratic angle: in the tangent
    // chart at any sample the fitted signal is then exactly quadratic, so the fit is exact.
    let r0 = so3_exp(&Vec3::new(0.2, -0.4, 0.1));
    let axis = Vec3::new(0.3, -0.1, 0.2).normalize();
    let (w, b) = (axis * 0.4, axis * -0.07);
    let (p0, p1, p2) = (
        Vec3::new(0.01, 0.0, 0.04),
        Vec3::new(0.002, -0.003, 0.001),
        Vec3::new(-0.001, 0.0005, 0.002),
    );
    let pose = |t: f64| RelativePose {
        t_s: t,
        p_g_in_b: p0 + p1 * t + p2 * t * t,
        r_g_in_b: so3_exp(&(w * t + b * t * t)) * r0,
    };
    let poses: Vec<_> = (0..120).map(|i| pose(i as f64 / 80.0)).collect();
    for mode in [FitMode::Causal, FitMode::Centred] {
        let mut est = SavitzkyGolay::new(0.4, 2, mode).unwrap();
        let out = feed(&mut est, &poses);
        assert!(out.len() > 50);
        for e in &out {
            let t = e.t_s;
            let v = p1 + 2.0 * p2 * t;
            // Exact angular velocity of exp(φ(t))R0 with φ = wt + bt², by central differences
            // of the rotation itself (an independent route to ω).
            let h = 1e-5;
            let rp = so3_exp(&(w * (t + h) + b * (t + h) * (t + h)));
            let rm = so3_exp(&(w * (t - h) + b * (t - h) * (t - h)));
            let omega = so3_log(&(rp * rm.transpose())) / (2.0 * h);
            assert!((e.twist.v - v).norm() < 1e-12, "{mode:?} v at {t}");
            assert!((e.twist.omega - omega).norm() < 1e-9, "{mode:?} ω at {t}");
            assert!((e.p_g_in_b - pose(t).p_g_in_b).norm() < 1e-12);
            assert!(so3_log(&(e.r_g_in_b * pose(t).r_g_in_b.transpose())).norm() < 1e-12);
        }
    }
}

#[test]
fn declared_delays_match_the_estimates() {
    let poses: Vec<_> = (0..100)
        .map(|i| RelativePose {
            t_s: i as f64 * 0.025,
            p_g_in_b: Vec3::new(0.0, 0.0, i as f64 * 1e-4),
            r_g_in_b: Mat3::identity(),
        })
        .collect();
    let dt = 0.025;
    let configs = [
        EstimatorConfig::Difference,
        EstimatorConfig::SavitzkyGolay {
            window_s: 0.4,
            order: 2,
            mode: FitMode::Causal,
        },
        EstimatorConfig::SavitzkyGolay {
            window_s: 0.4,
            order: 2,
            mode: FitMode::Centred,
        },
    ];
    let expected = [dt / 2.0, 0.0, 0.2];
    for (cfg, want) in configs.iter().zip(expected) {
        let mut est = cfg.build().unwrap();
        assert!((est.delay_s(dt) - want).abs() < 1e-12, "{}", est.describe());
        for e in feed(est.as_mut(), &poses) {
            assert!(
                (e.available_s - e.t_s - want).abs() < 1e-9,
                "{}",
                est.describe()
            );
            assert!((e.twist.v - Vec3::new(0.0, 0.0, 4e-3)).norm() < 1e-12);
        }
    }
}

#[test]
fn backward_difference_is_exact_for_constant_angular_velocity() {
    let w = Vec3::new(0.0, 0.4, 0.3);
    let mut est = BackwardDifference::default();
    let poses: Vec<_> = (0..10)
        .map(|i| {
            let t = i as f64 * 0.025;
            RelativePose {
                t_s: t,
                p_g_in_b: Vec3::new(t, 0.0, 0.0),
                r_g_in_b: so3_exp(&(w * t)),
            }
        })
        .collect();
    for e in feed(&mut est, &poses) {
        assert!((e.twist.omega - w).norm() < 1e-12);
        assert!((e.twist.v - Vec3::x()).norm() < 1e-12);
        assert!(so3_log(&(e.r_g_in_b * so3_exp(&(w * e.t_s)).transpose())).norm() < 1e-12);
    }
}

#[test]
fn estimators_follow_the_model_twist_on_the_papers_trajectory() {
    // Noise-free samples of the constant-curvature model: the sensed twist must equal the
    // model's twist J ψ̇ (an independent route: analytic Jacobians vs fitted samples).
    let seg = ConstrainedSegment::free(0.05).unwrap();
    let traj = QuinticTrajectory::paper(1, 0.0);
    let poses: Vec<_> = (0..=400)
        .map(|i| {
            let t = i as f64 / 80.0;
            let pose = seg.end_disk(traj.at(t).0[0]);
            RelativePose {
                t_s: t,
                p_g_in_b: pose.p_g_in_b,
                r_g_in_b: pose.r_g_in_b,
            }
        })
        .collect();
    // The bias is that of fitting a polynomial to a smooth non-polynomial motion. For a signal
    // with third derivative f3, a quadratic least-squares fit over a window W evaluated at its
    // centre has a derivative bias f3·W²/40 (the projection of t³ on t over [−W/2, W/2] is
    // 3(W/2)²t/5); evaluated at its end, f3·W²/10 (the residual of t³ is (W³/20)·P3, P3'(1) = 6);
    // the midpoint difference quotient, f3·dt²/24. Here f3 ≤ (|Δθ_L| + |Δδ|)·max s''' with the
    // quintic's s''' ≤ 60/T³. v is that of a point at most L away: the same bound times L.
    let f3 = (27f64.to_radians() + 45f64.to_radians()) * 60.0 / 125.0;
    let (w, dt) = (0.4, 1.0 / 80.0);
    let cases = [
        (EstimatorConfig::Difference, f3 * dt * dt / 24.0),
        (
            EstimatorConfig::SavitzkyGolay {
                window_s: w,
                order: 2,
                mode: FitMode::Centred,
            },
            f3 * w * w / 40.0,
        ),
        (
            EstimatorConfig::SavitzkyGolay {
                window_s: w,
                order: 2,
                mode: FitMode::Causal,
            },
            f3 * w * w / 10.0,
        ),
    ];
    for (cfg, bound) in cases {
        let mut est = cfg.build().unwrap();
        let (mut worst, mut worst_v) = (0f64, 0f64);
        for e in feed(est.as_mut(), &poses) {
            let (psi, psi_dot) = traj.at(e.t_s);
            let model = seg.twist(psi[0], psi_dot[0]);
            // Where the detector is enabled (‖ω‖ > ζ = 0.1 rad/s).
            if model.omega.norm() > 0.1 {
                worst = worst.max((e.twist.omega - model.omega).norm());
                worst_v = worst_v.max((e.twist.v - model.v).norm());
            }
        }
        assert!(
            worst > 0.0,
            "{}: no estimate in the gated span",
            est.describe()
        );
        assert!(
            worst < bound,
            "{}: ω error {worst} rad/s over {bound}",
            est.describe()
        );
        assert!(
            worst_v < bound * 0.05,
            "{}: v error {worst_v} m/s",
            est.describe()
        );
    }
}

#[test]
fn relative_pose_ignores_where_the_tracker_is() {
    let base = Iso3::from_parts(
        Vec3::new(0.1, 0.2, -0.3).into(),
        Quat::from_scaled_axis(Vec3::new(0.5, 0.1, -0.2)),
    );
    let rel = Iso3::from_parts(
        Vec3::new(0.01, -0.02, 0.045).into(),
        Quat::from_scaled_axis(Vec3::new(-0.3, 0.2, 0.1)),
    );
    let moved = Iso3::from_parts(
        Vec3::new(-1.0, 0.5, 2.0).into(),
        Quat::from_scaled_axis(Vec3::new(0.0, 1.0, 0.3)),
    );
    let a = relative_pose(0.0, &base, &(base * rel));
    let b = relative_pose(0.0, &(moved * base), &(moved * base * rel));
    assert!((a.p_g_in_b - rel.translation.vector).norm() < 1e-15);
    assert!((a.p_g_in_b - b.p_g_in_b).norm() < 1e-14);
    assert!((a.r_g_in_b - b.r_g_in_b).norm() < 1e-14);
}

#[test]
fn bad_estimator_settings_are_errors() {
    assert!(SavitzkyGolay::new(0.0, 2, FitMode::Causal).is_err());
    assert!(SavitzkyGolay::new(f64::NAN, 2, FitMode::Causal).is_err());
    assert!(SavitzkyGolay::new(0.4, 0, FitMode::Causal).is_err());
    assert!(SavitzkyGolay::new(0.4, 5, FitMode::Causal).is_err());
}
