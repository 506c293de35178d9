//! The simulator against mechanics: a uniform moment bends a chain into constant curvature, a
//! commanded shape matches the constant-curvature model, tendons only pull, runs repeat exactly.

use axode::kinematics::end_disks_in_world;
use axode::math::{Vec3, THETA_0};
use axode::robot::{Drive, Robot};
use axode::sample::Psi;
use axode::sim::{
    calibrated_lengths_m, gap_angles_rad, settle_shape, Divergence, Obstacle, ObstacleShape,
    SimConfig, SimError, Simulator,
};

fn robot(name: &str) -> Robot {
    let path = format!("{}/scenes/robots/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Robot::load(path.as_ref()).unwrap()
}

fn psi_deg(v: &[(f64, f64)]) -> Vec<Psi> {
    v.iter()
        .map(|&(t, d)| Psi {
            theta_l: t.to_radians(),
            delta: d.to_radians(),
        })
        .collect()
}

#[test]
fn a_uniform_moment_gives_constant_curvature() {
    // A pure couple at the tip loads every gap with the same moment M: each gap bends M/k
    // (k = EI/pitch of its segment), whatever the shape.
    let robot = robot("bajo2012");
    let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
    sim.set_actuation(false);
    let m = 0.004;
    sim.apply_torque(3, robot.segments[2].disks, Vec3::new(0.0, m, 0.0));
    sim.run_until(2.0).unwrap();
    for (k, gaps) in gap_angles_rad(&sim.snapshot()).iter().enumerate() {
        let seg = &robot.segments[k];
        let expected = m / (seg.bending_stiffness_n_m2 / seg.disk_pitch_m());
        for (j, g) in gaps.iter().enumerate() {
            assert!(
                (g - expected).abs() < 0.02 * expected,
                "segment {} gap {j}: {g} vs {expected}",
                k + 1
            );
        }
    }
}

#[test]
fn commanded_shapes_match_the_constant_curvature_model() {
    // Bending 0–45°, any δ; each end disk within 0.5 mm and 0.5° of eqs (4)–(5).
    let robot = robot("bajo2012");
    let commands = [
        [(90.0, 0.0), (90.0, 0.0), (90.0, 0.0)],
        [(45.0, 45.0), (45.0, -45.0), (45.0, 45.0)],
        [(72.0, 0.0), (72.0, 0.0), (72.0, 45.0)],
        [(60.0, 170.0), (80.0, -100.0), (50.0, 10.0)],
        [(89.0, -30.0), (55.0, 120.0), (67.0, -160.0)],
    ];
    for c in commands {
        let psi = psi_deg(&c);
        let report = settle_shape(&robot, &psi, SimConfig::default(), 1.0, 2.0, &[]).unwrap();
        for s in &report.segments {
            assert!(
                s.position_error_mm < 0.5,
                "{c:?} segment {}: {} mm",
                s.segment,
                s.position_error_mm
            );
            assert!(
                s.angle_error_deg < 0.5,
                "{c:?} segment {}: {}°",
                s.segment,
                s.angle_error_deg
            );
            // A free segment bends uniformly: gap angles equal within 2 %.
            let mean = s.gap_angles_rad.iter().sum::<f64>() / s.gap_angles_rad.len() as f64;
            for g in &s.gap_angles_rad {
                assert!(
                    (g - mean).abs() <= 0.02 * mean + 1e-6,
                    "{c:?} segment {}: {:?}",
                    s.segment,
                    s.gap_angles_rad
                );
            }
        }
    }
}

/// Segment k's end disk in its base frame by the closed form of docs/design.md
/// ("Conventions"), written out here as an independent route: with Θ = θ0 − θ_L,
/// R = Rz(−δ)·Ry(Θ)·Rz(δ) and p = Rz(−δ)·(L/Θ)·[1 − cos Θ, 0, sin Θ].
fn closed_form_end_disk(length_m: f64, psi: Psi) -> axode::math::Iso3 {
    use axode::math::{Iso3, Quat};
    let theta = THETA_0 - psi.theta_l;
    let rz = |a: f64| Quat::from_axis_angle(&Vec3::z_axis(), a);
    let r = rz(-psi.delta) * Quat::from_axis_angle(&Vec3::y_axis(), theta) * rz(psi.delta);
    let p = rz(-psi.delta) * (Vec3::new(1.0 - theta.cos(), 0.0, theta.sin()) * (length_m / theta));
    Iso3::from_parts(p.into(), r)
}

#[test]
fn the_end_disks_compose_the_segments() {
    let robot = robot("bajo2012");
    let straight = psi_deg(&[(90.0, 10.0), (90.0, 20.0), (90.0, 30.0)]);
    let poses = end_disks_in_world(&robot, &straight);
    assert!((poses[2].translation.vector - Vec3::new(0.0, 0.0, 0.145)).norm() < 1e-15);

    // Bent and turned, every order of the product gives a different pose: only
    // {W} = {B_1}, g_1 · g_2 · g_3 matches.
    let psi = psi_deg(&[(60.0, 30.0), (50.0, -80.0), (70.0, 150.0)]);
    let poses = end_disks_in_world(&robot, &psi);
    let g: Vec<_> = robot
        .segments
        .iter()
        .zip(&psi)
        .map(|(s, p)| closed_form_end_disk(s.length_m, *p))
        .collect();
    let expected = [g[0], g[0] * g[1], g[0] * g[1] * g[2]];
    for (k, (got, want)) in poses.iter().zip(&expected).enumerate() {
        let dp = (got.translation.vector - want.translation.vector).norm();
        let dr = (got.rotation.inverse() * want.rotation).angle();
        assert!(
            dp < 1e-12 && dr < 1e-12,
            "segment {}: {dp} m, {dr} rad",
            k + 1
        );
    }
    let reversed = g[2] * g[1] * g[0];
    assert!(
        (reversed.translation.vector - poses[2].translation.vector).norm() > 1e-3,
        "the test must tell the order of the product"
    );
}

#[test]
fn offset_routing_is_compensated_and_tendons_only_pull() {
    // Bending DESectBot's proximal segment drags its distal tendons; the calibrated lengths
    // include their path through segment 1, so segment 2 stays straight (seed 001: ≤ 1.15°).
    let robot = robot("desectbot");
    let psi = psi_deg(&[(60.0, 0.0), (90.0, 0.0)]);
    let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
    let mut t = 0.0;
    while t < 3.0 {
        let f = (t / 1.0f64).min(1.0);
        let now: Vec<Psi> = psi
            .iter()
            .map(|p| Psi {
                theta_l: THETA_0 + f * (p.theta_l - THETA_0),
                delta: p.delta,
            })
            .collect();
        sim.set_command(&now).unwrap();
        sim.step().unwrap();
        for a in &sim.snapshot().actuators {
            assert!(a.tension_n >= 0.0, "a tendon pushed: {a:?}");
        }
        t = sim.t_s();
    }
    let snap = sim.snapshot();
    let rel = snap.end_disk(1).unwrap().rotation.inverse() * snap.end_disk(2).unwrap().rotation;
    assert!(
        rel.angle().to_degrees() < 1.5,
        "distal segment bent {}°",
        rel.angle().to_degrees()
    );
    let bent = snap.end_disk(1).unwrap().rotation.angle().to_degrees();
    assert!((bent - 30.0).abs() < 0.5, "proximal segment {bent}°");
    assert!(robot
        .segments
        .iter()
        .all(|s| s.actuation.drive == Drive::PullOnly));
}

#[test]
fn identical_inputs_give_bit_identical_snapshots() {
    let robot = robot("bajo2012");
    let run = || {
        let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
        sim.set_command(&psi_deg(&[(70.0, 20.0), (80.0, -40.0), (60.0, 100.0)]))
            .unwrap();
        sim.run_until(0.5).unwrap();
        sim.snapshot()
    };
    assert_eq!(run(), run());
}

#[test]
fn a_fork_continues_bit_for_bit() {
    // What lets trials share a pre-roll: a fork taken mid-contact (warm-started contacts, servo
    // integrators, line friction, a compliant actuation's shadow robot, the SCD's joint limits)
    // steps exactly as the simulator it was taken from.
    use axode::sim::LineFriction;
    let cases = [
        ("bajo2012", SimConfig::default()),
        (
            "bajo2012",
            SimConfig {
                line_friction: LineFriction::Robot,
                actuation_yield: Some(0.5),
                ..SimConfig::default()
            },
        ),
        ("desectbot", SimConfig::default()),
    ];
    for (name, config) in cases {
        let robot = robot(name);
        let n = robot.n_segments();
        let mut sim = Simulator::new(&robot, config).unwrap();
        sim.set_command(&psi_deg(&vec![(70.0, 20.0); n])).unwrap();
        sim.run_until(0.3).unwrap();
        // A ball in the way of the last segment's end disk, where the next command carries it.
        let tip = |s: &Simulator| s.snapshot().disks[n - 1].last().unwrap().translation.vector;
        let now = tip(&sim);
        let mut ahead = Simulator::new(&robot, sim.config().clone()).unwrap();
        ahead.set_command(&psi_deg(&vec![(70.0, 20.0); n])).unwrap();
        ahead.run_until(0.3).unwrap();
        ahead.set_command(&psi_deg(&vec![(60.0, 20.0); n])).unwrap();
        ahead.run_until(0.4).unwrap();
        let later = tip(&ahead);
        sim.add_obstacle(&Obstacle {
            name: "ball".into(),
            shape: ObstacleShape::Sphere {
                center_m: now + (later - now) * 0.5 + (later - now).normalize() * 0.004,
                radius_m: 0.004,
            },
            friction: 0.5,
            compliance: None,
        })
        .unwrap();
        sim.set_command(&psi_deg(&vec![(60.0, 20.0); n])).unwrap();
        sim.run_until(0.4).unwrap();
        let mut fork = sim.fork();
        assert_eq!(fork.snapshot(), sim.snapshot(), "{name}: at the fork");
        assert!(
            !sim.snapshot().contacts.is_empty(),
            "{name}: no contact at the fork"
        );
        sim.set_command(&psi_deg(&vec![(55.0, -30.0); n])).unwrap();
        fork.set_command(&psi_deg(&vec![(55.0, -30.0); n])).unwrap();
        for step in 0..40 {
            sim.step().unwrap();
            fork.step().unwrap();
            assert_eq!(fork.snapshot(), sim.snapshot(), "{name}: step {step}");
        }
    }
}

#[test]
fn the_commanded_lengths_are_the_calibrated_map_of_the_command() {
    // The simulator computes the commanded lengths on the layout and paths it built once; the
    // public map rebuilds both from the robot file: the same bits, on central routing with
    // tube exits (bajo2012, push-pull backbones) and on offset routing (DESectBot's tendons on
    // segment 2).
    for (name, psi) in [
        (
            "bajo2012",
            psi_deg(&[(70.0, 20.0), (80.0, -40.0), (60.0, 100.0)]),
        ),
        ("desectbot", psi_deg(&[(60.0, 30.0), (75.0, -120.0)])),
    ] {
        let robot = robot(name);
        let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
        let commanded = |sim: &Simulator| -> Vec<f64> {
            sim.snapshot()
                .actuators
                .iter()
                .map(|a| a.commanded_m)
                .collect()
        };
        let straight = vec![
            Psi {
                theta_l: THETA_0,
                delta: 0.0
            };
            robot.n_segments()
        ];
        assert_eq!(
            commanded(&sim),
            calibrated_lengths_m(&robot, &straight),
            "{name}"
        );
        sim.set_command(&psi).unwrap();
        let want = calibrated_lengths_m(&robot, &psi);
        assert_eq!(commanded(&sim), want, "{name}");
        assert_ne!(
            want,
            calibrated_lengths_m(&robot, &straight),
            "{name}: a bent command"
        );
    }
}

#[test]
fn an_unstable_step_stops_with_an_error_naming_time_and_body() {
    let robot = robot("bajo2012");
    // A servo gain far past what an explicit force at this step can follow.
    let config = SimConfig {
        actuator_gain: 1e5,
        ..SimConfig::default()
    };
    let mut sim = Simulator::new(&robot, config).unwrap();
    sim.set_command(&psi_deg(&[(45.0, 0.0), (45.0, 0.0), (45.0, 0.0)]))
        .unwrap();
    let err = sim.run_until(20.0).unwrap_err();
    let text = err.to_string();
    let SimError::Diverged {
        t_s, segment, disk, ..
    } = err
    else {
        panic!("not a divergence: {text}");
    };
    assert!(t_s > 0.0 && t_s < 20.0 && (1..=3).contains(&segment) && disk >= 1);
    assert!(
        text.contains(&format!("t = {t_s:.4} s"))
            && text.contains(&format!("segment {segment} disk {disk}"))
            && text.contains("diverged"),
        "{text}"
    );
}

/// A chain twisted about its own axis keeps its disks' centres where they are: only their
/// angular speed shows the runaway, against the bound of one radian per step (100 rad/s at the
/// 10 ms default). The torque on the tip disk twists the whole chain through its twist
/// springs; whichever disk turns fastest first is named.
#[test]
fn a_spinning_disk_is_caught_by_its_angular_speed() {
    let robot = robot("bajo2012");
    let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
    sim.set_actuation(false);
    let tip = robot.segments[2].disks;
    sim.apply_torque(3, tip, Vec3::new(0.0, 0.0, 1e3));
    let err = sim.run_until(1.0).unwrap_err();
    let text = err.to_string();
    match err {
        SimError::Diverged {
            cause:
                Divergence::AngularSpeed {
                    rate_rad_s,
                    bound_rad_s,
                },
            ..
        } => {
            assert!(rate_rad_s > bound_rad_s, "{text}");
            assert!((bound_rad_s - 100.0).abs() < 1e-9, "{text}");
        }
        _ => panic!("{text}"),
    }
    assert!(text.contains("rad/s"), "{text}");
}

/// A disk inside an obstacle deeper than its own diameter is a contact the solver has lost:
/// the step stops naming the disk and the obstacle. A ball of 12 mm around segment 2's disk 4
/// holds that disk 13.75 mm deep (its radius and half the disk's height); its neighbours,
/// 7.1 mm away, only 6.6 mm, within their 8 mm bound.
#[test]
fn a_disk_sunk_into_an_obstacle_stops_the_step_naming_disk_and_obstacle() {
    let robot = robot("bajo2012");
    let config = SimConfig {
        // No push-out: the disk stays where the obstacle caught it.
        contact_max_corrective_velocity: 1e-9,
        ..SimConfig::default()
    };
    let mut sim = Simulator::new(&robot, config).unwrap();
    let sigma = robot.segments[0].length_m + robot.segments[1].sigma_of_disk_m(4);
    sim.add_obstacle(&Obstacle {
        name: "ball".into(),
        shape: ObstacleShape::Sphere {
            center_m: Vec3::new(0.0, 0.0, sigma),
            radius_m: 0.012,
        },
        friction: 0.0,
        compliance: None,
    })
    .unwrap();
    let err = sim.step().unwrap_err();
    let text = err.to_string();
    match err {
        SimError::Diverged {
            segment: 2,
            disk: 4,
            cause:
                Divergence::Penetration {
                    obstacle,
                    depth_m,
                    bound_m,
                },
            ..
        } => {
            assert_eq!(obstacle, "ball");
            assert!(
                depth_m > bound_m && (bound_m - 0.008).abs() < 1e-12,
                "{text}"
            );
        }
        _ => panic!("{text}"),
    }
    assert!(
        text.contains("segment 2 disk 4") && text.contains("ball"),
        "{text}"
    );
}

#[test]
fn bad_settings_are_errors() {
    let robot = robot("bajo2012");
    for config in [
        SimConfig {
            dt_s: 0.0,
            ..SimConfig::default()
        },
        SimConfig {
            solver_iterations: 0,
            ..SimConfig::default()
        },
        // Runs that would take days: a step far below the accuracy tests', a solver asked
        // for a billion iterations.
        SimConfig {
            dt_s: 1e-9,
            ..SimConfig::default()
        },
        SimConfig {
            solver_iterations: 1_000_000_000,
            ..SimConfig::default()
        },
        SimConfig {
            actuator_gain: f64::NAN,
            ..SimConfig::default()
        },
        SimConfig {
            actuation_yield: Some(0.0),
            ..SimConfig::default()
        },
    ] {
        assert!(matches!(
            Simulator::new(&robot, config),
            Err(SimError::Config { .. })
        ));
    }
    let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
    assert!(matches!(
        sim.set_command(&psi_deg(&[(45.0, 0.0)])),
        Err(SimError::CommandShape { .. })
    ));
    // Obstacles beyond a room (parry's queries panic at ~1e197 m) and meshes' poses likewise.
    for shape in [
        ObstacleShape::Sphere {
            center_m: Vec3::new(0.0, 0.0, 0.1),
            radius_m: 1e197,
        },
        ObstacleShape::Sphere {
            center_m: Vec3::new(1e3, 0.0, 0.1),
            radius_m: 0.01,
        },
        ObstacleShape::Rod {
            a_m: Vec3::new(-1e197, 0.0, 0.05),
            b_m: Vec3::new(1e197, 0.0, 0.05),
            radius_m: 0.003,
        },
    ] {
        let err = sim
            .add_obstacle(&Obstacle {
                name: "far".into(),
                shape,
                friction: 0.5,
                compliance: None,
            })
            .unwrap_err()
            .to_string();
        assert!(err.contains("far") && err.contains("100 m"), "{err}");
    }
}

/// Compliant actuation follows the stiff servo exactly in free motion (the shadow robot's
/// tensions are the ones applied) and yields more to a load it did not plan for.
#[test]
fn compliant_actuation_matches_free_motion_and_yields_to_an_external_load() {
    let robot = robot("bajo2012");
    let compliant = SimConfig {
        actuation_yield: Some(0.3),
        ..SimConfig::default()
    };
    let command = psi_deg(&[(60.0, 0.0), (60.0, 0.0), (60.0, 0.0)]);
    let settle = |config: SimConfig, torque: Option<Vec3>| {
        let mut sim = Simulator::new(&robot, config).unwrap();
        sim.set_command(&command).unwrap();
        if let Some(t) = torque {
            // On segment 1's end disk: segment 1's actuators carry it.
            sim.apply_torque(1, robot.segments[0].disks, t);
        }
        sim.run_until(3.0).unwrap();
        sim.snapshot()
    };
    let free_stiff = settle(SimConfig::default(), None);
    let free_compliant = settle(compliant.clone(), None);
    assert_eq!(
        free_stiff.disks, free_compliant.disks,
        "free motion is the same motion"
    );

    // A torque about the bending-plane normal, against the bend.
    let torque = Some(Vec3::new(0.0, -0.01, 0.0));
    let angle_from_free = |s: &axode::sim::Snapshot| {
        let free = free_stiff.end_disk(1).unwrap().rotation;
        let loaded = s.end_disk(1).unwrap().rotation;
        free.angle_to(&loaded)
    };
    let stiff = angle_from_free(&settle(SimConfig::default(), torque));
    let soft = angle_from_free(&settle(compliant, torque));
    assert!(
        soft > 2.0 * stiff && soft > 1e-3,
        "stiff servo deflected {stiff} rad, compliant {soft} rad"
    );
}

/// Bends DESectBot's segment 1 from straight to 40° over 1 s (from 0.2 s) and holds it to
/// 1.6 s, among `obstacles`: every step's largest tendon tension, N, and the last snapshot.
fn bend_desectbot(robot: &Robot, obstacles: &[Obstacle]) -> (Vec<f64>, axode::sim::Snapshot) {
    let traj = axode::synth::QuinticTrajectory::bend_one(2, 1, 40f64.to_radians(), 0.2, 1.0);
    let mut sim = Simulator::new(robot, SimConfig::default()).unwrap();
    for o in obstacles {
        sim.add_obstacle(o).unwrap();
    }
    let mut peaks = Vec::new();
    while sim.t_s() < 1.6 {
        sim.set_command(&traj.at(sim.t_s()).0).unwrap();
        sim.step().unwrap();
        let snap = sim.snapshot();
        peaks.push(
            snap.actuators
                .iter()
                .map(|a| a.tension_n)
                .fold(0.0, f64::max),
        );
    }
    (peaks, sim.snapshot())
}

/// A tendon drive saturates (robot field `max_tension_n`): held against a rod, DESectBot's
/// segment 1 winds its tendons up past 20 N without a limit, and with a limit of 20 N no
/// tension ever exceeds it while the clamp holds it there; in free motion the default limit
/// (DESectBot's, docs/decisions.md) is far above what the bend needs, and no bit changes.
#[test]
fn a_tendon_s_tension_saturates_at_its_maximum_and_free_motion_does_not_feel_it() {
    let free = robot("desectbot");
    let default_n = free.segments[0].actuation.max_tension_n;
    assert!(default_n.is_finite() && default_n > 0.0);
    let traj = axode::synth::QuinticTrajectory::bend_one(2, 1, 40f64.to_radians(), 0.2, 1.0);
    let psi_of = |t: f64| traj.at(t).0;
    let rod = axode::sim::hit_rod(&free, &psi_of, 1, 6, 0.7, 0.002, 0.03, "rod");
    let (unlimited, _) = {
        let mut r = free.clone();
        r.segments
            .iter_mut()
            .for_each(|s| s.actuation.max_tension_n = f64::INFINITY);
        bend_desectbot(&r, std::slice::from_ref(&rod))
    };
    let limit_n = 20.0;
    let unlimited_peak = unlimited.iter().copied().fold(0.0, f64::max);
    assert!(unlimited_peak > 1.5 * limit_n, "{unlimited_peak} N");
    let mut limited = free.clone();
    limited
        .segments
        .iter_mut()
        .for_each(|s| s.actuation.max_tension_n = limit_n);
    let (held, _) = bend_desectbot(&limited, std::slice::from_ref(&rod));
    assert!(held.iter().all(|t| *t <= limit_n), "above {limit_n} N");
    let at_limit = held.iter().filter(|t| **t == limit_n).count();
    assert!(at_limit > 10, "the clamp held {at_limit} steps");
    // Free motion: the same bend without the rod needs a fraction of the default limit, and
    // the default changes nothing against no limit at all.
    let (with_default, end_default) = bend_desectbot(&free, &[]);
    let mut no_limit = free.clone();
    no_limit
        .segments
        .iter_mut()
        .for_each(|s| s.actuation.max_tension_n = f64::INFINITY);
    let (without, end_without) = bend_desectbot(&no_limit, &[]);
    let free_peak = with_default.iter().copied().fold(0.0, f64::max);
    assert!(
        free_peak < 0.5 * default_n,
        "{free_peak} N of {default_n} N"
    );
    assert_eq!(with_default, without);
    assert_eq!(end_default, end_without);
}

#[test]
fn a_settle_that_asks_too_much_is_refused_before_a_step() {
    let robot = robot("bajo2012");
    let psi = Psi::from_deg_pairs(&[60.0, 0.0, 60.0, 0.0, 60.0, 0.0]);
    for (ramp_s, hold_s, field) in [
        (1.0, 1e308, "hold_s"),
        (-1.0, 1.0, "ramp_s"),
        (f64::NAN, 1.0, "ramp_s"),
    ] {
        match settle_shape(&robot, &psi, SimConfig::default(), ramp_s, hold_s, &[]) {
            Err(SimError::Config { field: f, message }) => {
                assert_eq!(f, field);
                assert!(message.contains("within [0, 100] s"), "{message}");
            }
            other => panic!("{:?}", other.map(|_| ())),
        }
    }
}
