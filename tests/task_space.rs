//! DESectBot's six degrees of freedom and closed-loop task-space control (seed 001, Sections
//! III-C to III-E and IV-A): the base joints follow their commands in the simulator and carry
//! the arm rigidly, the 6-DOF forward kinematics (eq 6) matches the simulated tip, damped least
//! squares on the tip sensor reaches a target step, and the new scene and robot fields are
//! checked with errors that name the file, line and field.

use axode::kinematics::tip_in_world;
use axode::math::{Iso3, Vec3};
use axode::robot::{Robot, RobotError, Skeleton};
use axode::run::{run_scenario, run_scenario_observed, RunObserver};
use axode::sample::{BaseJoints, Psi};
use axode::scenario::{Scenario, ScenarioError};
use axode::sensors::TrackerSample;
use axode::sim::{SimConfig, Simulator};

fn robot(name: &str) -> Robot {
    let path = format!("{}/scenes/robots/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Robot::load(path.as_ref()).unwrap()
}

fn scene_from(text: &str) -> Result<Scenario, ScenarioError> {
    let path = format!("{}/scenes/test-task-space.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::from_toml_str(text, path.as_ref())
}

fn base(d_mm: f64, phi_deg: f64) -> BaseJoints {
    BaseJoints {
        insertion_m: d_mm * 1e-3,
        roll_rad: phi_deg.to_radians(),
    }
}

/// The base disk stands where its joints are commanded at every step, and moving it carries
/// the bent arm rigidly: the tip relative to the base ends where a fixed-base run of the same ψ
/// settles (the chain's shape does not feel a slow insertion and roll), and the tip in the world
/// is that pose moved by Tz(d)·Rz(φ).
#[test]
fn the_base_joints_follow_their_commands_and_carry_the_arm() {
    let robot = robot("desectbot");
    let psi = Psi::from_deg_pairs(&[60.0, 30.0, 70.0, -60.0]);
    let mut fixed = Simulator::new(&robot, SimConfig::default()).unwrap();
    fixed.set_command(&psi).unwrap();
    fixed.run_until(2.0).unwrap();
    let rest = {
        let s = fixed.snapshot();
        s.disks[0][0].inverse() * *s.disks[1].last().unwrap()
    };

    let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
    sim.set_command(&psi).unwrap();
    sim.run_until(0.5).unwrap();
    // 20 mm of insertion and 90° of roll in 1 s (a quintic), then held for 0.5 s.
    let end = base(20.0, 90.0);
    let mut max_base_error: f64 = 0.0;
    while sim.t_s() < 2.0 - 1e-9 {
        let tau = ((sim.t_s() - 0.5) / 1.0).clamp(0.0, 1.0);
        let s = tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        let cmd = BaseJoints {
            insertion_m: s * end.insertion_m,
            roll_rad: s * end.roll_rad,
        };
        sim.set_base(&cmd).unwrap();
        sim.step().unwrap();
        let snap = sim.snapshot();
        let b = snap.disks[0][0];
        let want = cmd.pose();
        max_base_error = max_base_error
            .max((b.translation.vector - want.translation.vector).norm())
            .max(b.rotation.angle_to(&want.rotation));
    }
    assert!(
        max_base_error < 1e-12,
        "base off its command by {max_base_error}"
    );
    let snap = sim.snapshot();
    let moved = snap.disks[0][0].inverse() * *snap.disks[1].last().unwrap();
    let shape_mm = (moved.translation.vector - rest.translation.vector).norm() * 1e3;
    let shape_deg = moved.rotation.angle_to(&rest.rotation).to_degrees();
    assert!(
        shape_mm < 0.05 && shape_deg < 0.05,
        "{shape_mm} mm, {shape_deg}°"
    );
    let tip = snap.disks[1].last().unwrap();
    let want = end.pose() * rest;
    assert!((tip.translation.vector - want.translation.vector).norm() < 5e-5);
}

/// Eq (6) with the base joints against the simulated tip on a few configurations, settled: as
/// close as the fixed-base shapes are to the constant-curvature model (0.5 mm, 0.5°). On ball
/// joints (desectbot-ball), whose shapes are constant-curvature arcs; the SCD's crossed gaps
/// are 0.3–1.1 mm and up to 3.7° off them (docs/physics.md, "The SCD skeleton"), which the
/// base joints' part of eq (6) has nothing to do with (the test above carries the SCD arm).
#[test]
fn the_six_dof_forward_kinematics_matches_the_simulated_tip() {
    let robot = robot("desectbot-ball");
    let cases = [
        (base(0.0, 0.0), [64.0, 0.0, 64.0, 0.0]),
        (base(15.0, 40.0), [45.0, 120.0, 70.0, -30.0]),
        (base(40.0, -150.0), [80.0, -60.0, 40.0, 200.0]),
    ];
    for (b, deg) in cases {
        let psi = Psi::from_deg_pairs(&deg);
        let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
        sim.set_base(&b).unwrap();
        sim.set_command(&psi).unwrap();
        sim.run_until(2.0).unwrap();
        let snap = sim.snapshot();
        let tip = snap.disks[1].last().unwrap();
        let model = tip_in_world(&robot, &b, &psi, &Iso3::identity());
        let mm = (tip.translation.vector - model.translation.vector).norm() * 1e3;
        let deg_off = tip.rotation.angle_to(&model.rotation).to_degrees();
        assert!(
            mm < 0.5 && deg_off < 0.5,
            "{b:?} {deg:?}: {mm} mm, {deg_off}°"
        );
    }
}

#[test]
fn a_base_command_beyond_the_robots_base_is_an_error() {
    let mut sim = Simulator::new(&robot("desectbot"), SimConfig::default()).unwrap();
    assert!(sim.set_base(&base(60.0, 0.0)).is_err(), "past L0 = 50 mm");
    assert!(sim.set_base(&base(-1.0, 0.0)).is_err());
    assert!(
        sim.set_base(&base(50.0, 720.0)).is_ok(),
        "roll is unbounded"
    );
    let mut fixed = Simulator::new(&robot("bajo2012"), SimConfig::default()).unwrap();
    let e = fixed.set_base(&base(1.0, 0.0)).unwrap_err();
    assert!(e.to_string().contains("[base]"), "{e}");
    assert!(fixed.set_base(&BaseJoints::default()).is_ok());
}

/// The true tip (the tracker's noise-free sensor pose, for scoring only) at each tracker
/// instant.
#[derive(Default)]
struct TipTruth {
    tips: Vec<(f64, Vec3)>,
}

impl RunObserver for TipTruth {
    fn tracker_sample(&mut self, s: &TrackerSample) {
        if let Some(Some(p)) = s.truth.get(2) {
            self.tips.push((s.t_s, p.translation.vector));
        }
    }
}

const STEP: &str = r#"
description = "A step of the tip target."
robot = "robots/desectbot.toml"
duration_s = 2.5
seed = 3
[trajectory]
kind = "task-space"
psi_start_deg = [70, 20, 65, -40]
base_start = { insertion_mm = 10.0, roll_deg = 0.0 }
origin = "start"
[[trajectory.point]]
t_s = 0.0
p_mm = [0, 0, 0]
[[trajectory.point]]
t_s = 0.5
p_mm = [0, 0, 0]
[[trajectory.point]]
t_s = 0.52
p_mm = [4, -3, 2]
[sensors]
preset = "PRESET"
"#;

/// A step of 5.4 mm of the target: on the simulated robot (the actuation's calibration, the
/// tracker's latency, the tendons' dynamics the controller does not model), damped least
/// squares on the tip sensor brings the true tip within 0.2 mm of the target within 1 s with an
/// ideal tracker, and within the Aurora's static accuracy (0.9 mm) plus its jitter with the
/// Aurora (the loop closes on what the sensor says).
#[test]
fn a_target_step_is_reached_in_closed_loop() {
    for (preset, tolerance_mm) in [("ideal", 0.2), ("aurora", 2.0)] {
        let s = scene_from(&STEP.replace("PRESET", preset)).unwrap();
        let axode::scenario::Trajectory::TaskSpace(path) = &s.trajectory else {
            panic!("a task-space scene");
        };
        let target = path.points.last().unwrap().1;
        let start = path.points[0].1;
        assert!(((target - start).norm() * 1e3 - 29f64.sqrt()).abs() < 1e-9);
        let mut truth = TipTruth::default();
        let result = run_scenario_observed(&s, 0, s.seed, &mut truth).unwrap();
        let settled: Vec<f64> = truth
            .tips
            .iter()
            .filter(|(t, _)| *t >= 1.5)
            .map(|(_, p)| (p - target).norm() * 1e3)
            .collect();
        assert!(!settled.is_empty());
        let worst = settled.iter().copied().fold(0.0, f64::max);
        assert!(worst < tolerance_mm, "{preset}: {worst} mm from the target");
        // Before the step the tip holds its start.
        let before = truth
            .tips
            .iter()
            .filter(|(t, _)| (0.2..0.5).contains(t))
            .map(|(_, p)| (p - start).norm() * 1e3)
            .fold(0.0, f64::max);
        assert!(before < tolerance_mm, "{preset}: {before} mm off the start");
        let tracking = result.tracking.expect("a task-space run reports eq (15)");
        assert!(tracking.samples > 10);
        assert!(tracking.max_error_mm >= tracking.mean_error_mm);
    }
}

/// Seed 001's square (on its own skeleton, the SCD disks, as the scene is), its first 10 s: the
/// first side and corner. With the insertion per mm in the DLS step, seeds 2 and 5 lost the path here (the
/// distal bend swinging by 20° between cycles; seed 2's true tip 17 mm off it, seed 5's two
/// lurches taken by the guard for faults); with the insertion per arm length the true tip
/// stays within the Aurora's accuracy and jitter (2 mm, as for the step above) and nothing is
/// taken for a fault.
#[test]
fn the_square_on_the_scd_skeleton_tracks_without_lurching() {
    let path = format!(
        "{}/scenes/desectbot-square.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut s = Scenario::load(path.as_ref()).unwrap();
    s.duration_s = 10.0;
    assert!(s.robot.segments.iter().all(|g| g.skeleton == Skeleton::Scd));
    for seed in [2, 5] {
        let r = run_scenario(&s, 0, seed).unwrap();
        assert!(
            r.results.sensor_faults.is_empty(),
            "seed {seed}: {:?}",
            r.results.sensor_faults
        );
        let t = r.tracking.expect("a task-space run reports eq (15)");
        assert!(t.true_max_error_mm < 2.0, "seed {seed}: {t:?}");
    }
}

/// Same scene and seed, same bytes; a joint-space scene has no `tracking` field.
#[test]
fn task_space_runs_repeat_and_only_they_report_tracking() {
    let s = scene_from(&STEP.replace("PRESET", "aurora")).unwrap();
    let a = serde_json::to_string(&run_scenario(&s, 0, 4).unwrap()).unwrap();
    let b = serde_json::to_string(&run_scenario(&s, 0, 4).unwrap()).unwrap();
    assert_eq!(a, b);
    assert!(a.contains("\"tracking\""));
    let path = format!(
        "{}/scenes/desectbot-contact.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let joint = Scenario::load(path.as_ref()).unwrap();
    let doc = serde_json::to_string(&run_scenario(&joint, 0, 1).unwrap()).unwrap();
    assert!(!doc.contains("\"tracking\""));
}

/// The `(line, field)` of a scene's validation error.
fn scene_error(text: &str) -> (usize, String, String) {
    match scene_from(text) {
        Err(ScenarioError::Invalid {
            line,
            field,
            message,
            ..
        }) => (line, field, message),
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn base_and_task_space_keys_are_checked_with_line_and_field() {
    let quintic = |robot: &str, base: &str| {
        format!(
            "description = \"x\"\nrobot = \"robots/{robot}.toml\"\nduration_s = 1.0\n\
             [trajectory]\nkind = \"quintic\"\npsi_start_deg = {}\npsi_end_deg = {}\n\
             duration_s = 0.5\n{base}\n",
            if robot == "bajo2012" {
                "[80, 0, 80, 0, 80, 0]"
            } else {
                "[80, 0, 80, 0]"
            },
            if robot == "bajo2012" {
                "[70, 0, 70, 0, 70, 0]"
            } else {
                "[70, 0, 70, 0]"
            },
        )
    };
    // A fixed base cannot move.
    let (line, field, message) =
        scene_error(&quintic("bajo2012", "base_end = { insertion_mm = 5 }"));
    assert_eq!((line, field.as_str()), (9, "trajectory.base_end"));
    assert!(message.contains("fixed base"), "{message}");
    // Out of the insertion range.
    let (line, field, message) =
        scene_error(&quintic("desectbot", "base_end = { insertion_mm = 51 }"));
    assert_eq!(
        (line, field.as_str()),
        (9, "trajectory.base_end.insertion_mm")
    );
    assert!(message.contains("[0, 50] mm"), "{message}");
    // A moving base and a hit obstacle: placed on the free path, the base's motion with it.
    let rod = "[[obstacle]]\nname = \"rod\"\nhit = { segment = 2, disk = 3, at_s = 0.4 }\n";
    let text = quintic("desectbot", "base_end = { roll_deg = 30 }") + rod;
    assert!(scene_from(&text).is_ok());
    // A good one: the base path is the quintic's.
    let s = scene_from(&quintic(
        "desectbot",
        "base_start = { insertion_mm = 5 }\nbase_end = { insertion_mm = 15, roll_deg = 90 }",
    ))
    .unwrap();
    let (mid, rate) = s.base_path.at(0.25);
    assert!((mid.insertion_m - 0.010).abs() < 1e-12);
    assert!((mid.roll_rad - 45f64.to_radians()).abs() < 1e-12);
    assert!(rate.insertion_m_s > 0.0);

    let step = STEP.replace("PRESET", "aurora");
    // A task-space path's points must be timed in order.
    let text = step.replace("t_s = 0.52", "t_s = 0.5");
    let (line, field, _) = scene_error(&text);
    assert_eq!((line, field.as_str()), (18, "trajectory.point[3].t_s"));
    // A task-space path and a hit obstacle: its path depends on the tip sensor's feedback.
    let (line, field, message) = scene_error(&(step.clone() + rod));
    assert_eq!((line, field.as_str()), (24, "obstacle[1].hit"));
    assert!(message.contains("feedback"), "{message}");
    // Its controller is its own.
    let (line, field, _) = scene_error(&(step.clone() + "[controller]\nkind = \"tiered\"\n"));
    assert_eq!(field, "controller");
    assert!((22..=23).contains(&line), "line {line}");
    // A joint-space trajectory has no points.
    let text = quintic(
        "desectbot",
        "[[trajectory.point]]\nt_s = 0\np_mm = [0, 0, 0]",
    );
    let (line, field, _) = scene_error(&text);
    assert_eq!(field, "trajectory.point");
    assert!((9..=11).contains(&line), "line {line}");
    // λ must be positive.
    let (line, field, _) = scene_error(&step.replace("origin = \"start\"", "lambda_mm2 = 0"));
    assert_eq!((line, field.as_str()), (10, "trajectory.lambda_mm2"));
}

#[test]
fn a_robots_base_table_is_checked_with_line_and_field() {
    let text = std::fs::read_to_string(format!(
        "{}/scenes/robots/bajo2012.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let lines = text.lines().count();
    let with =
        |base: &str| Robot::from_toml_str(&format!("{text}\n[base]\n{base}\n"), "r.toml".as_ref());
    for (base, field) in [
        ("insertion_mm = [10.0, 5.0]", "base.insertion_mm"),
        ("insertion_mm = [-1.0, 5.0]", "base.insertion_mm"),
        ("roll = false", "base"),
    ] {
        match with(base) {
            Err(RobotError::Invalid { line, field: f, .. }) => {
                assert_eq!(f, field, "{base}");
                assert!(line > lines, "{base}: line {line}");
            }
            other => panic!("{base}: {other:?}"),
        }
    }
    let r = with("insertion_mm = [0.0, 30.0]").unwrap();
    let b = r.base.unwrap();
    assert_eq!(b.insertion_range_m, Some((0.0, 0.03)));
    assert!(!b.roll);
    assert!(robot("desectbot").base.unwrap().roll);
    assert!(robot("bajo2012").base.is_none());
}

/// desectbot-rod-seg1 (a rod at disk 6 of segment 1 at 1.5 s) with its base moving as `base`
/// (the lines of a `[trajectory]`'s `base_start` and `base_end`).
fn rod_seg1_on_base(base: &str) -> Scenario {
    let path = format!(
        "{}/scenes/desectbot-rod-seg1.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("duration_s = 2.0\n", &format!("duration_s = 2.0\n{base}\n"));
    Scenario::from_toml_str(&text, path.as_ref()).unwrap()
}

/// A hit rod on a moving base (desectbot-rod-seg1's rod at disk 6 of segment 1 at 1.5 s, the
/// base inserted 10 mm and rolled 0 → 90° on the segments' quintic): placement puts it where
/// the free model stands with the base's motion, so the first true contact is that disk's, near
/// that instant (the simulated robot lags its free model: by 0.1 s on ball joints, by up to 0.2 s
/// on the SCD, whose crossed gaps leave its disks up to a millimetre off the model's arc); at
/// 1.5 s the base has rolled 45°, which a fixed base's placement would miss by 45°. Inserted
/// as it bends, the disk moves mostly along its own axis and its distal disks lead it: no rod
/// across its motion clears the robot's earlier path, and the placement says so.
#[test]
fn a_hit_rod_on_a_moving_base_is_met_by_its_disk_at_its_instant() {
    let s = rod_seg1_on_base(
        "base_start = { insertion_mm = 10, roll_deg = 0 }\n\
         base_end = { insertion_mm = 10, roll_deg = 90 }",
    );
    assert!(s.base_path.moves());
    let (base, _) = s.base_path.at(1.5);
    assert!((base.insertion_m - 0.010).abs() < 1e-12, "{base:?}");
    assert!(
        (base.roll_rad - 45f64.to_radians()).abs() < 1e-12,
        "{base:?}"
    );
    let t = run_scenario(&s, 0, 1).unwrap();
    assert_eq!(t.ground_truth.len(), 1, "{:?}", t.ground_truth);
    let g = &t.ground_truth[0];
    assert_eq!((g.segment, g.disk), (1, 6), "the named disk first: {g:?}");
    assert!(
        (g.first_contact_s - 1.5).abs() < 0.25,
        "first contact at {} s, planned 1.5 s",
        g.first_contact_s
    );
    let inserted = rod_seg1_on_base(
        "base_start = { insertion_mm = 5, roll_deg = 0 }\n\
         base_end = { insertion_mm = 25, roll_deg = 90 }",
    );
    let err = run_scenario(&inserted, 0, 1).unwrap_err().to_string();
    assert!(
        err.contains("obstacle \"rod\"") && err.contains("sideways"),
        "{err}"
    );
}
