//! Loading scene files (`scenes/<name>.toml`): a full example converts to the right SI
//! numbers, every validation rule rejects a bad value with the right dotted field and the exact
//! line and column of that value, unknown keys are rejected with their position, waypoint
//! trajectories pass through their waypoints at rest, and the catalogue lists scenes sorted
//! without entering `scenes/robots/`.

use std::path::{Path, PathBuf};

use axode::control::{ControllerConfig, TieredGains};
use axode::estimate::{EstimatorConfig, FitMode};
use axode::localize::Aggregate;
use axode::math::Vec3;
use axode::pipeline::PipelineConfig;
use axode::robot::RobotError;
use axode::sample::Psi;
use axode::scenario::{
    Catalogue, Expect, HitShape, ObstacleSpec, PhysicsSpec, Reaction, Scenario, ScenarioError,
    SensorOverrides, Trajectory,
};
use axode::sensors::TrackerPreset;
use axode::sim::{Compliance, LineFriction, ObstacleShape, SimConfig};
use axode::synth::QuinticTrajectory;

const ROBOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/robots/bajo2012.toml");

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

macro_rules! assert_close {
    ($a:expr, $b:expr) => {{
        let (a, b) = ($a, $b);
        assert!(close(a, b), "{} = {a}, expected {b}", stringify!($a));
    }};
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

fn psi_deg(v: &[f64]) -> Vec<Psi> {
    v.chunks(2)
        .map(|c| Psi {
            theta_l: deg(c[0]),
            delta: deg(c[1]),
        })
        .collect()
}

/// The smallest valid scene; tests append tables or replace lines.
fn minimal() -> String {
    format!(
        r#"description = "minimal"
robot = "{ROBOT}"
duration_s = 8.0

[trajectory]
kind = "quintic"
psi_start_deg = [72, 0, 72, 0, 72, 45]
psi_end_deg = [45, 45, 45, -45, 45, 45]
t_start_s = 1.0
duration_s = 5.0
"#
    )
}

/// Writes `text` as `<dir>/<name>.toml` and loads it.
fn load_in(dir: &Path, name: &str, text: &str) -> Result<Scenario, ScenarioError> {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    Scenario::load(&path)
}

fn load(text: &str) -> Result<Scenario, ScenarioError> {
    let dir = tempfile::tempdir().unwrap();
    load_in(dir.path(), "scene", text)
}

/// 1-based (line, column) of `marker` inside the first occurrence of `needle` in `text`.
fn pos(text: &str, needle: &str, marker: &str) -> (usize, usize) {
    let start = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle:?} not in the text"));
    let off = start
        + needle
            .find(marker)
            .unwrap_or_else(|| panic!("{marker:?} not in {needle:?}"));
    let before = &text[..off];
    let line = 1 + before.matches('\n').count();
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, 1 + before[line_start..].chars().count())
}

/// Asserts that `text` is rejected as Invalid at `field`, at `marker` inside `needle`.
#[track_caller]
fn assert_invalid(text: &str, field: &str, needle: &str, marker: &str) -> String {
    let want = pos(text, needle, marker);
    match load(text) {
        Err(ScenarioError::Invalid {
            field: f,
            line,
            column,
            message,
            ..
        }) => {
            assert_eq!(
                (f.as_str(), (line, column)),
                (field, want),
                "message: {message}\n--- text ---\n{text}"
            );
            message
        }
        other => panic!("expected Invalid at {field}, got {other:?}\n--- text ---\n{text}"),
    }
}

/// Asserts a Parse error at `marker` inside `needle`; returns its message.
#[track_caller]
fn assert_parse(text: &str, needle: &str, marker: &str) -> String {
    let want = pos(text, needle, marker);
    match load(text) {
        Err(ScenarioError::Parse {
            line,
            column,
            message,
            ..
        }) => {
            assert_eq!(
                (line, column),
                want,
                "message: {message}\n--- text ---\n{text}"
            );
            message
        }
        other => panic!("expected Parse, got {other:?}\n--- text ---\n{text}"),
    }
}

// --------------------------------------------------------------------------------------------
// The full example

fn full_example() -> String {
    format!(
        r#"description = "A rod stops disk 4 of segment 2 during the paper's quintic (Fig 8)."
robot = "{ROBOT}"
duration_s = 8.0
seed = 1
trials = 3
reaction = "stop-segment"

[trajectory]
kind = "quintic"
psi_start_deg = [72, 0, 72, 0, 72, 45]
psi_end_deg = [45, 45, 45, -45, 45, 45]
t_start_s = 1.0
duration_s = 5.0

[[obstacle]]
name = "rod"
hit = {{ segment = 2, disk = 4, at_s = 3.0 }}
radius_mm = 2.5
length_mm = 80
friction = 0.8
compliance = {{ stiffness_n_m = 200.0, damping_n_s_m = 0.5 }}

[[obstacle]]
name = "bar"
kind = "rod"
a_mm = [20, -30, 60]
b_mm = [20, 30, 60]

[[obstacle]]
name = "wall"
kind = "box"
center_mm = [0, 0, 200]
half_extents_mm = [50, 50, 5]
rotation_deg = [0, 0, 90]

[[obstacle]]
name = "ball"
kind = "sphere"
center_mm = [-40, 0, 80]
radius_mm = 10.0

[[obstacle]]
name = "floor"
kind = "half-space"
point_mm = [0, 0, -5]
normal = [0, 0, 2]

[sensors]
preset = "aurora"
rate_hz = 80
jitter_position_mm = 0.05
jitter_rotation_deg = 0.1
accuracy_position_mm = 1.0
accuracy_rotation_deg = 0.5
latency_s = 0.01
dropout_probability = 0.02
quantization_position_mm = 0.01
quantization_rotation_deg = 0.02

[pipeline]
estimator = "savitzky-golay"
window_s = 0.41
order = 3
mode = "centred"
localization_window_s = 0.3
aggregate = "median"
gate_on_sensed = true
window_q_s = 0.1
epsilon_mm = [12, 8, 8.5]

[physics]
dt_s = 0.001
solver_iterations = 2
actuation_yield = 0.5
line_friction = "robot"

[controller]
kind = "tiered"
kp_per_s = 3.5
kd = 0.25
kappa = 1.1
max_correction_deg = 4.0

[expect]
detect = [3, 2]
max_latency_s = {{ 3 = 0.8, 2 = 1.0 }}
localization_tolerance_disks = 1
no_false_detections = true
"#
    )
}

#[test]
fn the_full_example_loads_in_si() {
    let dir = tempfile::tempdir().unwrap();
    let s = load_in(dir.path(), "rod-seg2", &full_example()).unwrap();
    assert_eq!(s.name, "rod-seg2");
    assert_eq!(
        s.description,
        "A rod stops disk 4 of segment 2 during the paper's quintic (Fig 8)."
    );
    assert_eq!(s.robot_file, PathBuf::from(ROBOT));
    assert_close!(s.duration_s, 8.0);
    assert_eq!((s.seed, s.trials), (1, 3));
    assert_eq!(s.reaction, Reaction::StopSegment);

    match &s.trajectory {
        Trajectory::Quintic(QuinticTrajectory {
            psi_start,
            psi_end,
            t_start_s,
            duration_s,
        }) => {
            assert_eq!(psi_start, &psi_deg(&[72.0, 0.0, 72.0, 0.0, 72.0, 45.0]));
            assert_eq!(psi_end, &psi_deg(&[45.0, 45.0, 45.0, -45.0, 45.0, 45.0]));
            assert_close!(*t_start_s, 1.0);
            assert_close!(*duration_s, 5.0);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.trajectory.n_segments(), 3);
    assert_close!(s.trajectory.end_s(), 6.0);

    assert_eq!(s.obstacles.len(), 5);
    match &s.obstacles[0] {
        ObstacleSpec::Hit {
            name,
            segment,
            disk,
            at_s,
            shape: HitShape::Rod { radius_m, length_m },
            friction,
            compliance,
        } => {
            assert_eq!((name.as_str(), *segment, *disk), ("rod", 2, 4));
            assert_close!(*at_s, 3.0);
            assert_close!(*radius_m, 0.0025);
            assert_close!(*length_m, 0.080);
            assert_close!(*friction, 0.8);
            assert_eq!(
                *compliance,
                Some(Compliance {
                    stiffness_n_m: 200.0,
                    damping_n_s_m: 0.5
                })
            );
        }
        other => panic!("{other:?}"),
    }
    let explicit = |i: usize| match &s.obstacles[i] {
        ObstacleSpec::Explicit(o) => o.clone(),
        other => panic!("{other:?}"),
    };
    let bar = explicit(1);
    assert_eq!(bar.name, "bar");
    assert_close!(bar.friction, 0.5);
    assert_eq!(bar.compliance, None);
    match bar.shape {
        ObstacleShape::Rod { a_m, b_m, radius_m } => {
            assert!((a_m - Vec3::new(0.020, -0.030, 0.060)).norm() < 1e-15);
            assert!((b_m - Vec3::new(0.020, 0.030, 0.060)).norm() < 1e-15);
            assert_close!(radius_m, 0.003);
        }
        other => panic!("{other:?}"),
    }
    match explicit(2).shape {
        ObstacleShape::Box {
            center_m,
            half_extents_m,
            rotation_rad,
        } => {
            assert!((center_m - Vec3::new(0.0, 0.0, 0.2)).norm() < 1e-15);
            assert!((half_extents_m - Vec3::new(0.05, 0.05, 0.005)).norm() < 1e-15);
            assert!(
                (rotation_rad - Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)).norm() < 1e-15
            );
        }
        other => panic!("{other:?}"),
    }
    match explicit(3).shape {
        ObstacleShape::Sphere { center_m, radius_m } => {
            assert!((center_m - Vec3::new(-0.04, 0.0, 0.08)).norm() < 1e-15);
            assert_close!(radius_m, 0.010);
        }
        other => panic!("{other:?}"),
    }
    match explicit(4).shape {
        ObstacleShape::HalfSpace { point_m, normal } => {
            assert!((point_m - Vec3::new(0.0, 0.0, -0.005)).norm() < 1e-15);
            assert_eq!(normal, Vec3::z());
        }
        other => panic!("{other:?}"),
    }

    assert_eq!(s.sensors.preset, "aurora");
    let o = s.sensors.overrides;
    assert_close!(o.rate_hz.unwrap(), 80.0);
    assert_close!(o.jitter_position_m.unwrap(), 5e-5);
    assert_close!(o.jitter_rotation_rad.unwrap(), deg(0.1));
    assert_close!(o.accuracy_position_m.unwrap(), 1e-3);
    assert_close!(o.accuracy_rotation_rad.unwrap(), deg(0.5));
    assert_close!(o.latency_s.unwrap(), 0.01);
    assert_close!(o.dropout_probability.unwrap(), 0.02);
    assert_close!(o.quantization_position_m.unwrap(), 1e-5);
    assert_close!(o.quantization_rotation_rad.unwrap(), deg(0.02));

    let p = &s.pipeline;
    assert_eq!(
        p.estimator,
        EstimatorConfig::SavitzkyGolay {
            window_s: 0.41,
            order: 3,
            mode: FitMode::Centred
        }
    );
    assert_close!(p.localization_window_s.unwrap(), 0.3);
    assert_eq!(p.aggregate, Aggregate::Median);
    assert!(p.gate_on_sensed);
    assert_close!(p.window_q_s.unwrap(), 0.1);
    let eps = p.epsilon_m.as_ref().unwrap();
    assert_eq!(eps.len(), 3);
    for (e, want) in eps.iter().zip([0.012, 0.008, 0.0085]) {
        assert_close!(*e, want);
    }

    assert_eq!(
        s.physics,
        PhysicsSpec {
            dt_s: Some(0.001),
            solver_iterations: Some(2),
            actuation_yield: Some(0.5),
            line_friction: Some(LineFriction::Robot),
            tip_payload_kg: None,
        }
    );
    let sim = s.physics.apply(SimConfig::default());
    assert_eq!(
        sim,
        SimConfig {
            dt_s: 0.001,
            solver_iterations: 2,
            actuation_yield: Some(0.5),
            line_friction: LineFriction::Robot,
            ..SimConfig::default()
        }
    );

    assert_eq!(
        s.controller,
        ControllerConfig::Tiered(TieredGains {
            kp_per_s: 3.5,
            kd: 0.25,
            kappa: 1.1,
            max_correction_rad: 4f64.to_radians(),
        })
    );

    // Segments sorted; latency bounds sorted by segment.
    assert_eq!(
        s.expect,
        Expect {
            detect: vec![2, 3],
            max_latency_s: vec![(2, 1.0), (3, 0.8)],
            localization_tolerance_disks: Some(1),
            no_false_detections: true,
            methods: Vec::new(),
        }
    );
}

#[test]
fn a_minimal_scene_gets_the_defaults() {
    let s = load(&minimal()).unwrap();
    assert_eq!(s.seed, 0);
    assert_eq!(s.trials, 1);
    assert_eq!(s.reaction, Reaction::None);
    assert!(s.obstacles.is_empty());
    assert_eq!(s.sensors.preset, "trakstar");
    assert_eq!(s.sensors.overrides, SensorOverrides::default());
    assert_eq!(s.pipeline, PipelineConfig::default());
    assert_eq!(s.physics, PhysicsSpec::default());
    assert_eq!(s.physics.apply(SimConfig::default()), SimConfig::default());
    assert_eq!(s.controller, ControllerConfig::OpenLoop);
    assert_eq!(s.expect, Expect::default());
}

#[test]
fn hit_and_shape_defaults() {
    let text = minimal()
        + "[[obstacle]]\nhit = { segment = 3, disk = 6, at_s = 8.0 }\n\
           [[obstacle]]\nkind = \"rod\"\na_mm = [0, 0, 0]\nb_mm = [1, 0, 0]\n";
    let s = load(&text).unwrap();
    match &s.obstacles[0] {
        ObstacleSpec::Hit {
            name,
            shape: HitShape::Rod { radius_m, length_m },
            friction,
            compliance,
            ..
        } => {
            assert_eq!(name, "obstacle-1");
            assert_close!(*radius_m, 0.003);
            assert_close!(*length_m, 0.060);
            assert_close!(*friction, 0.5);
            assert_eq!(*compliance, None);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.obstacles[1].name(), "obstacle-2");
}

#[test]
fn a_wall_is_a_hit_with_kind_wall_and_its_own_keys() {
    let text = minimal()
        + "[[obstacle]]
kind = \"wall\"
hit = { segment = 3, disk = 6, at_s = 4.0 }
";
    let s = load(&text).unwrap();
    match &s.obstacles[0] {
        ObstacleSpec::Hit {
            segment: 3,
            disk: 6,
            shape:
                HitShape::Wall {
                    side_m,
                    thickness_m,
                },
            ..
        } => {
            assert_close!(*side_m, 0.080);
            assert_close!(*thickness_m, 0.010);
        }
        other => panic!("{other:?}"),
    }
    let sized = minimal()
        + "[[obstacle]]
kind = \"wall\"
hit = { segment = 3, disk = 6, at_s = 4.0 }
length_mm = 50
";
    match &load(&sized).unwrap().obstacles[0] {
        ObstacleSpec::Hit {
            shape: HitShape::Wall { side_m, .. },
            ..
        } => assert_close!(*side_m, 0.050),
        other => panic!("{other:?}"),
    }
    // A rod's key on a wall, and a wall with nowhere to go: errors at the key.
    let radius = minimal()
        + "[[obstacle]]
kind = \"wall\"
hit = { segment = 3, disk = 6, at_s = 4.0 }
radius_mm = 3
";
    let e = load(&radius).unwrap_err().to_string();
    assert!(
        e.contains("obstacle[1].radius_mm") && e.contains("a hit wall"),
        "{e}"
    );
    let nowhere = minimal()
        + "[[obstacle]]
kind = \"wall\"
";
    let e = load(&nowhere).unwrap_err().to_string();
    assert!(
        e.contains("obstacle[1].kind") && e.contains("hit = {"),
        "{e}"
    );
    // Another shape with a hit is still refused.
    let both = minimal()
        + "[[obstacle]]
kind = \"box\"
hit = { segment = 3, disk = 6, at_s = 4.0 }
";
    let e = load(&both).unwrap_err().to_string();
    assert!(e.contains("not both"), "{e}");
}

#[test]
fn a_tip_payload_is_read_in_grams_and_refused_below_zero() {
    let text = minimal()
        + "[physics]
tip_payload_g = 20
";
    let s = load(&text).unwrap();
    assert_close!(s.physics.apply(SimConfig::default()).tip_payload_kg, 0.020);
    let e = load(
        &(minimal()
            + "[physics]
tip_payload_g = -1
"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("physics.tip_payload_g"), "{e}");
}

#[test]
fn relative_robot_and_mesh_paths_resolve_against_the_scene_directory() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("robots")).unwrap();
    std::fs::create_dir(dir.path().join("assets")).unwrap();
    std::fs::copy(ROBOT, dir.path().join("robots/r.toml")).unwrap();
    std::fs::write(dir.path().join("assets/m.stl"), b"solid x\nendsolid x\n").unwrap();
    let text = minimal().replace(ROBOT, "robots/r.toml")
        + "[[obstacle]]\nkind = \"mesh\"\npath = \"assets/m.stl\"\nposition_mm = [1, 2, 3]\n";
    let s = load_in(dir.path(), "mesh", &text).unwrap();
    assert_eq!(s.robot_file, dir.path().join("robots/r.toml"));
    match &s.obstacles[0] {
        ObstacleSpec::Explicit(o) => match &o.shape {
            ObstacleShape::Mesh {
                path,
                position_m,
                rotation_rad,
                scale,
            } => {
                assert_eq!(path, &dir.path().join("assets/m.stl"));
                assert!((position_m - Vec3::new(0.001, 0.002, 0.003)).norm() < 1e-15);
                assert_eq!(*rotation_rad, Vec3::zeros());
                assert_close!(*scale, 0.001);
            }
            other => panic!("{other:?}"),
        },
        other => panic!("{other:?}"),
    }
}

// --------------------------------------------------------------------------------------------
// Validation: field, line and column

#[test]
fn top_level_rules() {
    let m = minimal();
    let t = m.replace("description = \"minimal\"\n", "");
    let msg = assert_invalid(&t, "description", "robot", "robot");
    assert!(msg.contains("required"), "{msg}");
    let t = m.replace("\"minimal\"", "\"  \"");
    assert_invalid(&t, "description", "\"  \"", "\"");
    let t = m.replace("\"minimal\"", "\"\"\"two\nlines\"\"\"");
    assert_invalid(&t, "description", "\"\"\"two", "\"");

    let t = m.replace(&format!("robot = \"{ROBOT}\"\n"), "");
    assert_eq!(pos(&t, "description", "d"), (1, 1));
    assert_invalid(&t, "robot", "description", "d");
    let t = m.replace(ROBOT, "/no/such/robot.toml");
    let msg = assert_invalid(&t, "robot", "\"/no/such", "\"");
    assert!(msg.contains("/no/such/robot.toml"), "{msg}");

    let t = m.replacen("duration_s = 8.0", "duration_s = -8.0", 1);
    assert_invalid(&t, "duration_s", "= -8.0", "-8.0");
    let t = m.replacen("duration_s = 8.0", "duration_s = inf", 1);
    assert_invalid(&t, "duration_s", "= inf", "inf");
    let t = m.replacen("duration_s = 8.0\n", "", 1);
    assert_invalid(&t, "duration_s", "description", "d");

    let t = m.clone() + "";
    let t = t.replacen("duration_s = 8.0", "duration_s = 8.0\ntrials = 0", 1);
    assert_invalid(&t, "trials", "trials = 0", "0");
    // A run keeps every trial's records until it writes them: a cap, not an allocation failure.
    let t = m.replacen(
        "duration_s = 8.0",
        "duration_s = 8.0\ntrials = 9223372036854775807",
        1,
    );
    let msg = assert_invalid(&t, "trials", "trials = 9", "9");
    assert!(msg.contains("axode sweep"), "{msg}");
    let t = m.replacen("duration_s = 8.0", "duration_s = 8.0\nseed = -3", 1);
    assert_invalid(&t, "seed", "seed = -3", "-3");

    let t = m.replace("[trajectory]", "[other]");
    assert!(matches!(load(&t), Err(ScenarioError::Parse { .. })));
    let end = m.find("[trajectory]").unwrap();
    let t = m[..end].to_owned();
    assert_invalid(&t, "trajectory", "description", "d");
}

#[test]
fn a_robot_file_that_does_not_load_is_a_robot_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.toml"), "name = \"bad\"\n").unwrap();
    let text = minimal().replace(ROBOT, "bad.toml");
    match load_in(dir.path(), "scene", &text) {
        Err(e @ ScenarioError::Robot { .. }) => {
            let shown = e.to_string();
            let ScenarioError::Robot { path, source } = e else {
                unreachable!()
            };
            assert_eq!(path, dir.path().join("scene.toml"));
            assert!(matches!(source, RobotError::Invalid { ref field, .. } if field == "segment"));
            assert!(shown.contains("bad.toml"), "{shown}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn trajectory_rules() {
    let m = minimal();
    let t = m.replace("[72, 0, 72, 0, 72, 45]", "[72, 0, 72, 0, 72]");
    let msg = assert_invalid(&t, "trajectory.psi_start_deg", "[72, 0, 72, 0, 72]", "[");
    assert!(msg.contains("6") && msg.contains("got 5"), "{msg}");
    // Each angle is a command a segment can follow: a bend of at most half a turn, |δ| ≤ 720°.
    for (psi, index, bad, what) in [
        ("[72, 0, 300, 0, 72, 45]", 3, "300", "θ_L of segment 2"),
        ("[72, 0, 72, 0, 72, 1e308]", 6, "1e308", "δ of segment 3"),
    ] {
        let t = m.replace("[72, 0, 72, 0, 72, 45]", psi);
        let field = format!("trajectory.psi_start_deg[{index}]");
        let msg = assert_invalid(&t, &field, psi, bad);
        assert!(
            msg.contains(what) && msg.ends_with(&format!("got {bad}°")),
            "{msg}"
        );
    }
    let t = m.replace(
        "[45, 45, 45, -45, 45, 45]",
        "[45, 45, 45, -45, 45, 45, 0, 0]",
    );
    assert_invalid(
        &t,
        "trajectory.psi_end_deg",
        "[45, 45, 45, -45, 45, 45, 0",
        "[",
    );
    let t = m.replace("[45, 45, 45, -45, 45, 45]", "[45, nan, 45, -45, 45, 45]");
    assert_invalid(&t, "trajectory.psi_end_deg[2]", "nan", "nan");
    let t = m.replace("t_start_s = 1.0", "t_start_s = -1.0");
    assert_invalid(&t, "trajectory.t_start_s", "-1.0", "-");
    let t = m.replace("duration_s = 5.0", "duration_s = 0.0");
    assert_invalid(&t, "trajectory.duration_s", "= 0.0", "0.0");
    let t = m.replace("psi_end_deg = [45, 45, 45, -45, 45, 45]\n", "");
    assert_invalid(&t, "trajectory.psi_end_deg", "[trajectory]", "[");
    let t = m.clone() + "[[trajectory.waypoint]]\nt_s = 0.0\npsi_deg = [90, 0, 90, 0, 90, 0]\n";
    assert_invalid(&t, "trajectory.waypoint", "[[trajectory.waypoint]]", "[");

    let wp = format!(
        r#"description = "w"
robot = "{ROBOT}"
duration_s = 8.0
[trajectory]
kind = "waypoints"
[[trajectory.waypoint]]
t_s = 1.0
psi_deg = [90, 0, 90, 0, 90, 0]
[[trajectory.waypoint]]
t_s = 2.0
psi_deg = [60, 0, 90, 0, 90, 0]
"#
    );
    load(&wp).unwrap();
    let t = wp.replace("t_s = 2.0", "t_s = 1.0");
    let msg = assert_invalid(
        &t,
        "trajectory.waypoint[2].t_s",
        "t_s = 1.0\npsi_deg = [60",
        "1.0",
    );
    assert!(msg.contains("increase"), "{msg}");
    let t = wp.replace("t_s = 1.0", "t_s = -1.0");
    assert_invalid(&t, "trajectory.waypoint[1].t_s", "-1.0", "-");
    let t = wp.replace("[60, 0, 90, 0, 90, 0]", "[60, 0, 90, 0]");
    assert_invalid(&t, "trajectory.waypoint[2].psi_deg", "[60, 0, 90, 0]", "[");
    let t = wp.replace(
        "kind = \"waypoints\"",
        "kind = \"waypoints\"\nduration_s = 3.0",
    );
    assert_invalid(&t, "trajectory.duration_s", "duration_s = 3.0", "3.0");
    let t = wp.replace(
        "kind = \"waypoints\"",
        "kind = \"waypoints\"\npsi_start_deg = [0]",
    );
    assert_invalid(&t, "trajectory.psi_start_deg", "[0]", "[");
    let end = wp.find("[[trajectory.waypoint]]").unwrap();
    let t = wp[..end].to_owned();
    assert_invalid(&t, "trajectory.waypoint", "[trajectory]", "[");
}

#[test]
fn obstacle_rules() {
    let m = minimal();
    let hit = |h: &str| m.clone() + "[[obstacle]]\nname = \"rod\"\nhit = " + h + "\n";

    let t = hit("{ segment = 4, disk = 1, at_s = 3.0 }");
    let msg = assert_invalid(&t, "obstacle[1].hit.segment", "segment = 4", "4");
    assert!(msg.contains("1 to 3"), "{msg}");
    let t = hit("{ segment = 0, disk = 1, at_s = 3.0 }");
    assert_invalid(&t, "obstacle[1].hit.segment", "segment = 0", "0");
    // Segment 2 has 7 disks, segment 3 has 6; disk 0 is the base.
    load(&hit("{ segment = 2, disk = 7, at_s = 3.0 }")).unwrap();
    let t = hit("{ segment = 3, disk = 7, at_s = 3.0 }");
    let msg = assert_invalid(&t, "obstacle[1].hit.disk", "disk = 7", "7");
    assert!(msg.contains("1 to 6"), "{msg}");
    let t = hit("{ segment = 2, disk = 0, at_s = 3.0 }");
    assert_invalid(&t, "obstacle[1].hit.disk", "disk = 0", "0");
    let t = hit("{ segment = 2, disk = 4, at_s = -1.0 }");
    assert_invalid(&t, "obstacle[1].hit.at_s", "-1.0", "-");
    let t = hit("{ segment = 2, disk = 4, at_s = 9.0 }");
    assert_invalid(&t, "obstacle[1].hit.at_s", "9.0", "9");
    let t = hit("{ segment = 2, disk = 4, at_s = 3.0 }\nradius_mm = 0");
    assert_invalid(&t, "obstacle[1].radius_mm", "radius_mm = 0", "0");
    let t = hit("{ segment = 2, disk = 4, at_s = 3.0 }\nlength_mm = -60");
    assert_invalid(&t, "obstacle[1].length_mm", "-60", "-");
    let t = hit("{ segment = 2, disk = 4, at_s = 3.0 }\ncenter_mm = [0, 0, 0]");
    let msg = assert_invalid(&t, "obstacle[1].center_mm", "[0, 0, 0]", "[");
    assert!(msg.contains("does not apply"), "{msg}");
    let t = hit("{ segment = 2, disk = 4, at_s = 3.0 }\nkind = \"rod\"");
    assert_invalid(&t, "obstacle[1].kind", "kind = \"rod\"", "\"");
    let t = hit("{ segment = 2, disk = 4, at_s = 3.0 }\nfriction = -0.1");
    assert_invalid(&t, "obstacle[1].friction", "-0.1", "-");
    let t = hit("{ segment = 2, disk = 4, at_s = 3.0 }\n\
         compliance = { stiffness_n_m = 0.0, damping_n_s_m = 1.0 }");
    assert_invalid(&t, "obstacle[1].compliance.stiffness_n_m", "= 0.0,", "0.0");
    let t = hit("{ segment = 2, disk = 4, at_s = 3.0 }\n\
         compliance = { stiffness_n_m = 10.0, damping_n_s_m = -1.0 }");
    assert_invalid(&t, "obstacle[1].compliance.damping_n_s_m", "-1.0", "-");

    // Neither hit nor kind: points at the obstacle's table; duplicate names at the second name.
    let t = m.clone() + "[[obstacle]]\nname = \"x\"\nfriction = 0.3\n";
    assert_invalid(&t, "obstacle[1]", "[[obstacle]]", "[");
    let t = m.clone()
        + "[[obstacle]]\nname = \"x\"\nhit = { segment = 1, disk = 1, at_s = 1.0 }\n\
           [[obstacle]]\nname = \"x\" \nhit = { segment = 1, disk = 2, at_s = 1.0 }\n";
    assert_invalid(&t, "obstacle[2].name", "\"x\" \n", "\"");

    let shape = |s: &str| m.clone() + "[[obstacle]]\nname = \"o\"\n" + s + "\n";
    let t = shape("kind = \"sphere\"\ncenter_mm = [0, 0, 0]\na_mm = [1, 2, 3]\nradius_mm = 1");
    assert_invalid(&t, "obstacle[1].a_mm", "[1, 2, 3]", "[");
    let t = shape("kind = \"sphere\"\ncenter_mm = [0, 0, 0]");
    assert_invalid(&t, "obstacle[1].radius_mm", "[[obstacle]]", "[");
    let t = shape("kind = \"sphere\"\ncenter_mm = [0, 0, nan]\nradius_mm = 1");
    assert_invalid(&t, "obstacle[1].center_mm", "[0, 0, nan]", "[");
    let t = shape("kind = \"rod\"\na_mm = [1, 2, 3]\nb_mm = [1, 2, 3] ");
    assert_invalid(&t, "obstacle[1].b_mm", "[1, 2, 3] ", "[");
    let t = shape("kind = \"rod\"\nb_mm = [1, 2, 3]");
    assert_invalid(&t, "obstacle[1].a_mm", "[[obstacle]]", "[");
    let t = shape("kind = \"box\"\ncenter_mm = [0, 0, 0]\nhalf_extents_mm = [1, 0, 1]");
    assert_invalid(&t, "obstacle[1].half_extents_mm", "[1, 0, 1]", "[");
    let t = shape(
        "kind = \"box\"\ncenter_mm = [0, 0, 0]\nhalf_extents_mm = [1, 1, 1]\n\
         rotation_deg = [0, 0, 400]",
    );
    assert_invalid(&t, "obstacle[1].rotation_deg", "[0, 0, 400]", "[");
    let t = shape("kind = \"half-space\"\npoint_mm = [0, 0, 0]\nnormal = [0, 0, 0] ");
    assert_invalid(&t, "obstacle[1].normal", "[0, 0, 0] ", "[");
    let t = shape("kind = \"half-space\"\npoint_mm = [0, 0, 0]\nnormal = [0, 0, 1]\nscale = 2.0");
    assert_invalid(&t, "obstacle[1].scale", "2.0", "2");

    // Meshes: the file must exist (relative to the scene), be .obj or .stl, scale > 0.
    let t = shape("kind = \"mesh\"\npath = \"missing.stl\"");
    let msg = assert_invalid(&t, "obstacle[1].path", "\"missing.stl\"", "\"");
    assert!(msg.contains("missing.stl"), "{msg}");
    let t = shape("kind = \"mesh\"\npath = \"mesh.ply\"");
    assert_invalid(&t, "obstacle[1].path", "\"mesh.ply\"", "\"");
    let t = shape("kind = \"mesh\"\nposition_mm = [0, 0, 0]");
    assert_invalid(&t, "obstacle[1].path", "[[obstacle]]", "[");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.obj"), "v 0 0 0\n").unwrap();
    let t = shape("kind = \"mesh\"\npath = \"m.obj\"\nscale = 0");
    let want = pos(&t, "scale = 0", "0");
    match load_in(dir.path(), "scene", &t) {
        Err(ScenarioError::Invalid {
            field,
            line,
            column,
            ..
        }) => assert_eq!(
            (field.as_str(), (line, column)),
            ("obstacle[1].scale", want)
        ),
        other => panic!("{other:?}"),
    }
}

#[test]
fn sensors_pipeline_physics_rules() {
    let m = minimal();
    let with = |s: &str| m.clone() + s + "\n";

    // bajo2012 mounts sensors 0-3 itself: nothing more fits, nothing beyond segment 3 exists.
    let t = with("[sensors]\nadd_mounts = [4]");
    let msg = assert_invalid(&t, "sensors.add_mounts[1]", "[4]", "4");
    assert!(msg.contains("0 (base) to 3"), "{msg}");
    let t = with("[sensors]\nadd_mounts = [2]");
    let msg = assert_invalid(&t, "sensors.add_mounts[1]", "[2]", "2");
    assert!(msg.contains("already mounted"), "{msg}");

    let t = with("[sensors]\npreset = \"polaris\"");
    let msg = assert_invalid(&t, "sensors.preset", "\"polaris\"", "\"");
    assert!(msg.contains("trakstar"), "{msg}");
    for p in ["trakstar", "aurora", "ideal"] {
        let s = load(&with(&format!("[sensors]\npreset = \"{p}\""))).unwrap();
        assert_eq!(s.sensors.preset, p);
        assert_eq!(
            Some(s.sensors.tracker.latency_s),
            TrackerPreset::by_name(p).map(|t| t.latency_s)
        );
    }
    // One list of names, matched alike everywhere: the case of a name does not matter.
    let s = load(&with("[sensors]\npreset = \"TrakSTAR\"")).unwrap();
    assert_eq!(s.sensors.preset, "trakstar");
    let t = with("[sensors]\nrate_hz = 0");
    assert_invalid(&t, "sensors.rate_hz", "rate_hz = 0", "0");
    let t = with("[sensors]\ndropout_probability = 1.5");
    assert_invalid(&t, "sensors.dropout_probability", "1.5", "1");
    let t = with("[sensors]\njitter_position_mm = -0.1");
    assert_invalid(&t, "sensors.jitter_position_mm", "-0.1", "-");
    let t = with("[sensors]\nlatency_s = nan");
    assert_invalid(&t, "sensors.latency_s", "nan", "nan");
    let t = with("[sensors]\nquantization_rotation_deg = -1");
    assert_invalid(&t, "sensors.quantization_rotation_deg", "-1", "-");

    let t = with("[pipeline]\nepsilon_mm = [10, 8]");
    let msg = assert_invalid(&t, "pipeline.epsilon_mm", "[10, 8]", "[");
    assert!(msg.contains("(3)") && msg.contains("got 2"), "{msg}");
    let t = with("[pipeline]\nepsilon_mm = [10, 0, 8]");
    assert_invalid(&t, "pipeline.epsilon_mm[2]", "0, 8]", "0");
    let t = with("[pipeline]\norder = 5");
    assert_invalid(&t, "pipeline.order", "order = 5", "5");
    let t = with("[pipeline]\nwindow_s = 0");
    assert_invalid(&t, "pipeline.window_s", "window_s = 0", "0");
    let t = with("[pipeline]\nestimator = \"difference\"\nwindow_s = 0.4");
    let msg = assert_invalid(&t, "pipeline.window_s", "window_s = 0.4", "0");
    assert!(msg.contains("does not apply"), "{msg}");
    let t = with("[pipeline]\nlocalization_window_s = -0.2");
    assert_invalid(&t, "pipeline.localization_window_s", "-0.2", "-");
    let t = with("[pipeline]\nestimator = \"difference\"\nlocalization_window_s = 0.4");
    let msg = assert_invalid(&t, "pipeline.localization_window_s", "= 0.4", "0");
    assert!(msg.contains("does not apply"), "{msg}");
    let t = with("[pipeline]\nestimator = \"difference\"\nmode = \"causal\"");
    assert_invalid(&t, "pipeline.mode", "\"causal\"", "\"");
    let s = load(&with("[pipeline]\nestimator = \"difference\"")).unwrap();
    assert_eq!(s.pipeline.estimator, EstimatorConfig::Difference);
    // A difference estimator scores its own twists: no localization window is kept.
    assert_eq!(s.pipeline.localization_window_s, None);
    let t = with("[pipeline]\nwindow_q_s = -0.5");
    assert_invalid(&t, "pipeline.window_q_s", "-0.5", "-");

    let t = with("[physics]\ndt_s = 0");
    assert_invalid(&t, "physics.dt_s", "dt_s = 0", "0");
    let t = with("[physics]\nsolver_iterations = 0");
    assert_invalid(&t, "physics.solver_iterations", "= 0", "0");
    let t = with("[physics]\nactuation_yield = -1.0");
    assert_invalid(&t, "physics.actuation_yield", "-1.0", "-");
    let t = with("[physics]\nline_friction = 1.5");
    let msg = assert_invalid(&t, "physics.line_friction", "= 1.5", "1");
    assert!(msg.contains("[0, 1]") && msg.contains("1.5"), "{msg}");
    let t = with("[physics]\nline_friction = \"robots\"");
    let msg = assert_invalid(&t, "physics.line_friction", "\"robots\"", "\"");
    assert!(msg.contains("\"robot\""), "{msg}");
    let t = with("[physics]\nline_friction = true");
    assert_invalid(&t, "physics.line_friction", "true", "t");
    for (text, want) in [
        ("\"off\"", LineFriction::Off),
        ("0", LineFriction::Coulomb(0.0)),
        ("0.15", LineFriction::Coulomb(0.15)),
    ] {
        let s = load(&with(&format!("[physics]\nline_friction = {text}"))).unwrap();
        assert_eq!(s.physics.line_friction, Some(want), "{text}");
    }
}

#[test]
fn controller_rules() {
    let m = minimal();
    let with = |s: &str| m.clone() + s + "\n";
    // The tiered controller with every gain defaulted; an empty table is open loop.
    let s = load(&with("[controller]\nkind = \"tiered\"")).unwrap();
    assert_eq!(
        s.controller,
        ControllerConfig::Tiered(TieredGains::default())
    );
    let s = load(&with("[controller]")).unwrap();
    assert_eq!(s.controller, ControllerConfig::OpenLoop);
    let s = load(&with("[controller]\nkind = \"open-loop\"")).unwrap();
    assert_eq!(s.controller, ControllerConfig::OpenLoop);

    let tiered = |key: &str| with(&format!("[controller]\nkind = \"tiered\"\n{key}"));
    assert_invalid(
        &tiered("kp_per_s = 0"),
        "controller.kp_per_s",
        "kp_per_s = 0",
        "0",
    );
    assert_invalid(&tiered("kd = -0.5"), "controller.kd", "-0.5", "-");
    assert_invalid(&tiered("kappa = nan"), "controller.kappa", "nan", "nan");
    assert_invalid(
        &tiered("max_correction_deg = 0"),
        "controller.max_correction_deg",
        "max_correction_deg = 0",
        "0",
    );
    let msg = assert_invalid(
        &tiered("max_correction_deg = 200"),
        "controller.max_correction_deg",
        "200",
        "2",
    );
    assert!(msg.contains("at most 180"), "{msg}");
    // Gains of an open-loop controller are errors at the key.
    let t = with("[controller]\nkind = \"open-loop\"\nkd = 0.1");
    let msg = assert_invalid(&t, "controller.kd", "kd = 0.1", "0");
    assert!(msg.contains("does not apply"), "{msg}");
    let t = with("[controller]\nkp_per_s = 2");
    assert_invalid(&t, "controller.kp_per_s", "kp_per_s = 2", "2");
    // An unknown kind or key is a parse error at it.
    let t = with("[controller]\nkind = \"closed-loop\"");
    assert_parse(&t, "\"closed-loop\"", "\"");
    let t = with("[controller]\nkind = \"tiered\"\nki = 1");
    assert_parse(&t, "ki = 1", "k");
}

#[test]
fn expect_rules() {
    let m = minimal();
    let with = |s: &str| m.clone() + "[expect]\n" + s + "\n";

    let t = with("detect = [1, 4]");
    let msg = assert_invalid(&t, "expect.detect[2]", "4]", "4");
    assert!(msg.contains("1 to 3"), "{msg}");
    let t = with("detect = [2, 2]");
    assert_invalid(&t, "expect.detect[2]", "2]", "2");
    let t = with("detect = [2]\nmax_latency_s = { 4 = 1.0 }");
    assert_invalid(&t, "expect.max_latency_s.4", "4 = 1.0", "4");
    let t = with("detect = [2]\nmax_latency_s = { two = 1.0 }");
    assert_invalid(&t, "expect.max_latency_s.two", "two", "two");
    let t = with("detect = [2]\nmax_latency_s = { 2 = 0.0 }");
    assert_invalid(&t, "expect.max_latency_s.2", "0.0 }", "0");
    let t = with("detect = [2]\nmax_latency_s = { 2 = 1.0, 3 = 1.0 }");
    let msg = assert_invalid(&t, "expect.max_latency_s.3", "3 = 1.0", "3");
    assert!(msg.contains("expect.detect"), "{msg}");
    let t = with("localization_tolerance_disks = -1");
    assert_invalid(&t, "expect.localization_tolerance_disks", "-1", "-");
    // A quoted key works the same as a bare one.
    let s = load(&with("detect = [3]\nmax_latency_s = { \"3\" = 0.5 }")).unwrap();
    assert_eq!(s.expect.max_latency_s, vec![(3, 0.5)]);
}

#[test]
fn unknown_keys_and_choices_are_parse_errors_at_their_position() {
    let m = minimal();
    let t = m.replacen("duration_s = 8.0", "duration_s = 8.0\ncolour = \"red\"", 1);
    let msg = assert_parse(&t, "colour", "colour");
    assert!(msg.contains("colour"), "{msg}");
    let t = m.replace("t_start_s = 1.0", "t_start_ms = 1000");
    assert_parse(&t, "t_start_ms", "t");
    let t = m.clone() + "[[obstacle]]\nhit = { segment = 2, disk = 4, at_s = 3.0 }\nradius = 3\n";
    assert_parse(&t, "radius = 3", "radius");
    let t = m.clone() + "[[obstacle]]\nhit = { segment = 2, disk = 4, at_s = 3.0, sigma = 1 }\n";
    assert_parse(&t, "sigma", "sigma");
    let t = m.clone() + "[sensors]\njitter_position_m = 0.0001\n";
    assert_parse(&t, "jitter_position_m", "j");
    let t = m.clone() + "[expect]\ndetected = [2]\n";
    assert_parse(&t, "detected", "d");
    let t = m.clone() + "[physics]\ndt = 0.001\n";
    assert_parse(&t, "dt = ", "d");
    let t = m.replacen(
        "duration_s = 8.0",
        "duration_s = 8.0\nreaction = \"stop\"",
        1,
    );
    assert_parse(&t, "\"stop\"", "\"");
    let t = m.replace("kind = \"quintic\"", "kind = \"cubic\"");
    assert_parse(&t, "\"cubic\"", "\"");
    let t = m.clone() + "[[obstacle]]\nkind = \"cylinder\"\n";
    assert_parse(&t, "\"cylinder\"", "\"");
    let t = m.clone() + "[pipeline]\naggregate = \"mode\"\n";
    assert_parse(&t, "\"mode\"", "\"");
    // A wrong type is a parse error at the value.
    let t = m.clone() + "[[obstacle]]\nhit = { segment = 2.5, disk = 4, at_s = 3.0 }\n";
    assert_parse(&t, "2.5", "2");
}

// --------------------------------------------------------------------------------------------
// Trajectories

#[test]
fn waypoints_pass_through_their_points_at_rest() {
    let text = format!(
        r#"description = "w"
robot = "{ROBOT}"
duration_s = 8.0
[trajectory]
kind = "waypoints"
[[trajectory.waypoint]]
t_s = 0.5
psi_deg = [90, 0, 90, 0, 90, 0]
[[trajectory.waypoint]]
t_s = 2.0
psi_deg = [60, 30, 80, -20, 90, 45]
[[trajectory.waypoint]]
t_s = 5.0
psi_deg = [45, 90, 45, 0, 70, 45]
"#
    );
    let s = load(&text).unwrap();
    let points = match &s.trajectory {
        Trajectory::Waypoints { points } => points.clone(),
        other => panic!("{other:?}"),
    };
    assert_eq!(points.len(), 3);
    assert_eq!(points[1].1, psi_deg(&[60.0, 30.0, 80.0, -20.0, 90.0, 45.0]));
    assert_eq!(s.trajectory.n_segments(), 3);
    assert_close!(s.trajectory.end_s(), 5.0);

    let at = |t: f64| s.trajectory.at(t);
    for (t, psi) in &points {
        let (p, v) = at(*t);
        for (a, b) in p.iter().zip(psi) {
            assert!((a.theta_l - b.theta_l).abs() < 1e-14 && (a.delta - b.delta).abs() < 1e-14);
        }
        assert!(
            v.iter().all(|d| d.theta_l_dot == 0.0 && d.delta_dot == 0.0),
            "{v:?}"
        );
        // At rest just before and after too (zero velocity and acceleration: ψ̇ ~ h²).
        for h in [-1e-4, 1e-4] {
            let (_, v) = at(t + h);
            assert!(
                v.iter()
                    .all(|d| d.theta_l_dot.abs() < 1e-6 && d.delta_dot.abs() < 1e-6),
                "t = {} : {v:?}",
                t + h
            );
        }
    }
    // Constant before the first and after the last.
    assert_eq!(at(0.0), at(0.5));
    assert_eq!(at(-3.0).0, points[0].1);
    assert_eq!(at(9.0).0, points[2].1);
    assert!(at(9.0).1.iter().all(|d| *d == Default::default()));
    // Half way between two waypoints the quintic blend is half way, at its peak speed 15/8 Δ/T.
    let (p, v) = at(3.5);
    let mid = psi_deg(&[52.5, 60.0, 62.5, -10.0, 80.0, 45.0]);
    for k in 0..3 {
        assert!((p[k].theta_l - mid[k].theta_l).abs() < 1e-14);
        assert!((p[k].delta - mid[k].delta).abs() < 1e-14);
    }
    assert_close!(v[0].delta_dot, 1.875 * deg(60.0) / 3.0);
    // ψ̇ is the derivative of ψ.
    for t in [0.7, 1.3, 1.99, 2.01, 3.0, 4.6] {
        let h = 1e-6;
        let (a, _) = at(t - h);
        let (b, _) = at(t + h);
        let (_, v) = at(t);
        for k in 0..3 {
            let fd = (b[k].theta_l - a[k].theta_l) / (2.0 * h);
            assert!((fd - v[k].theta_l_dot).abs() < 1e-6, "t = {t}, k = {k}");
            let fd = (b[k].delta - a[k].delta) / (2.0 * h);
            assert!((fd - v[k].delta_dot).abs() < 1e-6, "t = {t}, k = {k}");
        }
    }
}

#[test]
fn a_single_waypoint_holds_still() {
    let text = format!(
        "description = \"hold\"\nrobot = \"{ROBOT}\"\nduration_s = 1.0\n[trajectory]\n\
         kind = \"waypoints\"\n[[trajectory.waypoint]]\nt_s = 0.0\npsi_deg = [90, 0, 80, 10, 90, 0]\n"
    );
    let s = load(&text).unwrap();
    for t in [0.0, 0.5, 3.0] {
        let (p, v) = s.trajectory.at(t);
        assert_eq!(p, psi_deg(&[90.0, 0.0, 80.0, 10.0, 90.0, 0.0]));
        assert!(v.iter().all(|d| *d == Default::default()));
    }
}

#[test]
fn the_quintic_matches_synth() {
    let s = load(&minimal()).unwrap();
    let q = axode::synth::QuinticTrajectory::paper(3, 1.0);
    for t in [0.0, 1.0, 2.2, 3.5, 6.0, 7.0] {
        let (a, av) = s.trajectory.at(t);
        let (b, bv) = q.at(t);
        for k in 0..3 {
            assert!((a[k].theta_l - b[k].theta_l).abs() < 1e-14);
            assert!((a[k].delta - b[k].delta).abs() < 1e-14);
            assert!((av[k].theta_l_dot - bv[k].theta_l_dot).abs() < 1e-14);
            assert!((av[k].delta_dot - bv[k].delta_dot).abs() < 1e-14);
        }
    }
}

// --------------------------------------------------------------------------------------------
// Catalogue and names

/// Name and description of every scene of the catalogue in `dir`.
fn catalogue(dir: &Path) -> Result<Vec<(String, String)>, ScenarioError> {
    let entries = Catalogue::Dir(dir.to_path_buf()).entries()?;
    Ok(entries
        .into_iter()
        .map(|e| (e.name, e.description))
        .collect())
}

#[test]
fn the_catalogue_is_sorted_and_skips_subdirectories() {
    let dir = tempfile::tempdir().unwrap();
    let robots = dir.path().join("robots");
    std::fs::create_dir(&robots).unwrap();
    std::fs::copy(ROBOT, robots.join("bajo2012.toml")).unwrap();
    let scene = |d: &str| {
        minimal()
            .replace(ROBOT, "robots/bajo2012.toml")
            .replace("minimal", d)
    };
    std::fs::write(dir.path().join("zeta.toml"), scene("Last one")).unwrap();
    std::fs::write(dir.path().join("alpha.toml"), scene("First one")).unwrap();
    std::fs::write(dir.path().join("mid-2.toml"), scene("Middle")).unwrap();
    std::fs::write(dir.path().join("notes.txt"), "not a scene").unwrap();
    std::fs::create_dir(dir.path().join("logs.toml")).unwrap(); // a directory, not a file
    let list = catalogue(dir.path()).unwrap();
    assert_eq!(
        list,
        vec![
            ("alpha".to_owned(), "First one".to_owned()),
            ("mid-2".to_owned(), "Middle".to_owned()),
            ("zeta".to_owned(), "Last one".to_owned()),
        ]
    );

    // A broken scene fails the catalogue with its own position.
    std::fs::write(dir.path().join("broken.toml"), scene("B") + "oops = 1\n").unwrap();
    match catalogue(dir.path()) {
        Err(ScenarioError::Parse { path, .. }) => assert_eq!(path, dir.path().join("broken.toml")),
        other => panic!("{other:?}"),
    }
    // A missing directory is an Io error naming it.
    let missing = dir.path().join("nope");
    match catalogue(&missing) {
        Err(ScenarioError::Io { path, .. }) => assert_eq!(path, missing),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_catalogue_takes_names_or_paths() {
    // A name is looked up in the directory; a path (`.toml` or a separator) is read as given.
    let scenes = Catalogue::Dir(PathBuf::from("/x/scenes"));
    let looked_up = |name: &str| match scenes.load(name) {
        Err(ScenarioError::Io { path, .. }) => path,
        other => panic!("{name}: {other:?}"),
    };
    assert_eq!(
        looked_up("rod-seg2"),
        PathBuf::from("/x/scenes/rod-seg2.toml")
    );
    assert_eq!(looked_up("my.toml"), PathBuf::from("my.toml"));
    assert_eq!(looked_up("other/rod"), PathBuf::from("other/rod"));
    assert_eq!(looked_up("./a.toml"), PathBuf::from("./a.toml"));
}

#[test]
fn a_missing_scene_file_is_an_io_error() {
    match Scenario::load(Path::new("/no/such/scene.toml")) {
        Err(ScenarioError::Io { path, .. }) => {
            assert_eq!(path, PathBuf::from("/no/such/scene.toml"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_method_expectation_is_read_and_its_errors_name_the_method_field() {
    let text = format!(
        "{}\n[expect]\ndetect = [2]\n\n[expect.method.\"smd-cusum:h=40.0\"]\ndetect = [1]\nmax_latency_s = {{ 1 = 0.5 }}\n",
        minimal()
    );
    let s = load(&text).unwrap();
    assert_eq!(s.expect.detect, vec![2]);
    assert_eq!(s.expect.methods.len(), 1);
    let m = &s.expect.methods[0];
    assert_eq!(m.label, "smd-cusum:h=40", "stored as the canonical label");
    assert_eq!(m.expect.max_latency_s, vec![(1, 0.5)]);

    let unknown = format!("{}\n[expect.method.\"nosuch\"]\ndetect = [1]\n", minimal());
    let err = load(&unknown).unwrap_err().to_string();
    assert!(
        err.contains("expect.method.nosuch") && err.contains("no method named"),
        "{err}"
    );

    let bad = format!(
        "{}\n[expect.method.\"smd-cusum\"]\ndetect = [9]\n",
        minimal()
    );
    let err = load(&bad).unwrap_err().to_string();
    assert!(err.contains("expect.method.smd-cusum.detect[1]"), "{err}");
}
