//! Loading `scenes/robots/*.toml`: the shipped robots have the numbers of their papers (in SI),
//! and every rule of the format rejects a bad value with the right dotted field and the exact
//! line and column of that value.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use axode::robot::{ActuatorKind, Drive, Robot, RobotError, Routing, Skeleton};

fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/robots")
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

macro_rules! assert_close {
    ($a:expr, $b:expr) => {{
        let (a, b) = ($a, $b);
        assert!(close(a, b), "{} = {a}, expected {b}", stringify!($a));
    }};
}

// --------------------------------------------------------------------------------------------
// The shipped robots

#[test]
fn bajo2012_has_table_ii() {
    let r = Robot::load(&robots_dir().join("bajo2012.toml")).unwrap();
    assert_eq!(r.name, "bajo2012");
    assert!(!r.description.is_empty());
    assert_eq!(r.n_segments(), 3);
    let lengths = [0.050, 0.050, 0.045];
    let disks = [7, 7, 6];
    let eps = [0.010, 0.008, 0.008];
    for (k, s) in r.segments.iter().enumerate() {
        assert_close!(s.length_m, lengths[k]);
        assert_eq!(s.disks, disks[k]);
        assert_close!(s.disk_height_m, 0.0035);
        assert_close!(s.disk_radius_m, 0.004);
        assert_close!(s.disk_pitch_m(), lengths[k] / disks[k] as f64);
        assert_close!(s.sigma_of_disk_m(0), 0.0);
        assert_close!(s.sigma_of_disk_m(s.disks), lengths[k]);
        assert_eq!(s.gap_limit_rad, None);
        let a = &s.actuation;
        assert_eq!(a.kind, ActuatorKind::Backbone);
        assert_eq!(a.count, 3);
        assert_close!(a.pitch_radius_m, 0.003);
        assert_close!(a.phase_rad, 0.0);
        // chosen: lubricated NiTi in steel holes; the simulator uses it only where a scene
        // switches line friction on.
        assert_close!(a.line_friction, 0.15);
        assert_eq!(a.line_viscous_n_s_m, 0.0);
        assert_eq!(a.routing, Routing::Central);
        assert_eq!(a.drive, Drive::PushPull);
        assert_close!(a.angle_rad(1), 2.0 * PI / 3.0); // β = 120°
        assert_close!(s.detection.epsilon_m, eps[k]);
        assert_close!(s.detection.zeta_rad_s, 0.1);
        assert_close!(s.detection.window_s, 0.5);
    }
    // EI: segment 2's own backbones plus segment 3's it carries (the file's arithmetic); segment
    // 3 markedly more compliant; segment 1 (a tube, calibrated) stiffer than both.
    let ei: Vec<f64> = r
        .segments
        .iter()
        .map(|s| s.bending_stiffness_n_m2)
        .collect();
    let own = 6.0e-4;
    assert_close!(ei[2], 0.3 * own);
    assert_close!(ei[1], own + ei[2]);
    assert!(ei[0] > own + ei[1], "{ei:?}");
    // Sensors on the base and every end disk, 80 Hz, identity mounts.
    assert_eq!(r.sensors.len(), 4);
    for id in 0..=3 {
        let s = r.sensor(id).unwrap();
        assert_eq!(s.rate_hz, Some(80.0));
        assert_eq!(s.offset, axode::math::Iso3::identity());
    }
    assert!(r.sensor(4).is_none());
    assert_close!(r.total_length_m(), 0.145);
}

#[test]
fn desectbot_ball_differs_from_desectbot_in_its_name_and_skeleton_only() {
    let a = Robot::load(&robots_dir().join("desectbot.toml")).unwrap();
    let mut b = Robot::load(&robots_dir().join("desectbot-ball.toml")).unwrap();
    assert_eq!(b.name, "desectbot-ball");
    assert!(b.segments.iter().all(|s| s.skeleton == Skeleton::Ball));
    b.name = a.name.clone();
    b.description = a.description.clone();
    for s in &mut b.segments {
        s.skeleton = Skeleton::Scd;
    }
    assert_eq!(a, b);
}

#[test]
fn desectbot_has_the_seed_numbers() {
    let r = Robot::load(&robots_dir().join("desectbot.toml")).unwrap();
    assert_eq!(r.name, "desectbot");
    assert_eq!(r.n_segments(), 2);
    for s in &r.segments {
        assert_close!(s.length_m, 0.018);
        assert_close!(s.disk_radius_m, 0.00275); // 5.5 mm diameter
        assert!(s.disk_height_m < s.disk_pitch_m());
        assert_close!(s.gap_limit_rad.unwrap(), 16f64.to_radians());
        // The seed's SCD disks (desectbot-ball.toml has ball joints): crossed pairs of
        // one-axis gaps, four pairs (eq (13)'s four joint groups) per segment.
        assert_eq!(s.skeleton, Skeleton::Scd);
        assert_eq!(s.disks, 8);
        let a = &s.actuation;
        assert_eq!(a.kind, ActuatorKind::Tendon);
        assert_eq!(a.count, 4);
        assert_close!(a.pitch_radius_m, 0.00225);
        assert_eq!(a.drive, Drive::PullOnly);
        assert_close!(a.line_friction, 0.15);
        assert_eq!(a.line_viscous_n_s_m, 0.0);
        assert!(s.bending_stiffness_n_m2 > 0.0);
        assert!(s.detection.epsilon_m > 0.0);
    }
    assert_eq!(r.segments[0].actuation.routing, Routing::Central);
    assert_eq!(r.segments[1].actuation.routing, Routing::Offset);
    assert_close!(r.segments[0].actuation.phase_rad, 0.0);
    assert_close!(r.segments[1].actuation.phase_rad, PI / 4.0); // staggered 45°
                                                                // One tip sensor at 25 Hz.
    assert_eq!(r.sensors.len(), 1);
    assert_eq!(r.sensors[0].id, 2);
    assert_eq!(r.sensor(2).unwrap().rate_hz, Some(25.0));
    assert!(r.sensor(1).is_none());
}

// --------------------------------------------------------------------------------------------
// A small valid robot and edits of it

const BASE: &str = r#"name = "t"
description = "test robot"

[[segment]]
length_mm = 50.0
disks = 5
disk_height_mm = 3.0
disk_radius_mm = 4.0
bending_stiffness_n_m2 = 6.0e-4
gap_limit_deg = 16.0
[segment.actuation]
kind = "backbone"
count = 3
pitch_radius_mm = 3.0
phase_deg = 0.0
routing = "central"
drive = "push-pull"
[segment.detection]
epsilon_mm = 10.0
zeta_rad_s = 0.1
window_s = 0.5

[[segment]]
length_mm = 40.0
disks = 4
disk_height_mm = 3.0
disk_radius_mm = 4.0
bending_stiffness_n_m2 = 2.0e-4
gap_limit_deg = 16.0
[segment.actuation]
kind = "tendon"
count = 4
pitch_radius_mm = 2.5
phase_deg = 45.0
routing = "offset"
drive = "pull-only"
line_friction = 0.15
line_viscous_n_s_m = 0.5
max_tension_n = 60.0
[segment.detection]
epsilon_mm = 8.0
zeta_rad_s = 0.1
window_s = 0.5

[[sensor]]
id = 0
offset_mm = [1.0, 2.0, 3.0]
rotation_deg = [0.0, 0.0, 90.0]
rate_hz = 80.0

[[sensor]]
id = 2
"#;

/// Which table a key lives in: top level, the k-th `[[segment]]` (1-based), or the k-th
/// `[[sensor]]`.
#[derive(Clone, Copy)]
enum In {
    Top,
    Seg(usize),
    Sensor(usize),
}

/// Index of the line `key = ...` in table `t`, found independently of the library.
fn line_of(lines: &[&str], t: In, key: &str) -> usize {
    let (mut seg, mut sen) = (0, 0);
    for (i, l) in lines.iter().enumerate() {
        match l.trim() {
            "[[segment]]" => seg += 1,
            "[[sensor]]" => sen += 1,
            _ => {}
        }
        let here = match t {
            In::Top => seg == 0 && sen == 0,
            In::Seg(k) => seg == k && sen == 0,
            In::Sensor(k) => sen == k,
        };
        if here && l.starts_with(&format!("{key} = ")) {
            return i;
        }
    }
    panic!("no {key} in the test robot");
}

/// BASE with `key = value` in table `t`, and the 1-based (line, column) where `value` starts.
fn with(t: In, key: &str, value: &str) -> (String, usize, usize) {
    let mut lines: Vec<String> = BASE.lines().map(str::to_owned).collect();
    let i = line_of(&BASE.lines().collect::<Vec<_>>(), t, key);
    lines[i] = format!("{key} = {value}");
    (lines.join("\n") + "\n", i + 1, key.chars().count() + 4)
}

/// BASE without the line `key = ...` in table `t`.
fn without(t: In, key: &str) -> String {
    let lines: Vec<&str> = BASE.lines().collect();
    let i = line_of(&lines, t, key);
    let mut out: Vec<&str> = lines.clone();
    out.remove(i);
    out.join("\n") + "\n"
}

fn parse(text: &str) -> Result<Robot, RobotError> {
    Robot::from_toml_str(text, Path::new("scenes/robots/t.toml"))
}

/// Asserts that `text` is rejected as Invalid at (line, column) naming `field`, with a message
/// containing `needle`.
#[track_caller]
fn assert_invalid(text: &str, line: usize, column: usize, field: &str, needle: &str) {
    match parse(text) {
        Err(RobotError::Invalid {
            path,
            line: l,
            column: c,
            field: f,
            message,
        }) => {
            assert_eq!(path, Path::new("scenes/robots/t.toml"));
            assert_eq!(
                (f.as_str(), l, c),
                (field, line, column),
                "message: {message}"
            );
            assert!(
                message.contains(needle),
                "{field}: {message:?} lacks {needle:?}"
            );
        }
        other => panic!("{field}: expected Invalid, got {other:?}"),
    }
}

#[track_caller]
fn reject(t: In, key: &str, value: &str, field: &str, needle: &str) {
    let (text, line, column) = with(t, key, value);
    assert_invalid(&text, line, column, field, needle);
}

/// [`reject`] for each of `bad`.
#[track_caller]
fn reject_each(t: In, key: &str, bad: &[&str], field: &str, needle: &str) {
    for value in bad {
        reject(t, key, value, field, needle);
    }
}

#[track_caller]
fn accept(t: In, key: &str, value: &str) -> Robot {
    let (text, _, _) = with(t, key, value);
    parse(&text).unwrap_or_else(|e| panic!("{key} = {value}: {e}"))
}

#[test]
fn base_robot_loads_in_si() {
    let r = parse(BASE).unwrap();
    assert_eq!(r.n_segments(), 2);
    assert_close!(r.segments[1].length_m, 0.040);
    assert_close!(r.segments[1].actuation.pitch_radius_m, 0.0025);
    assert_close!(r.segments[1].detection.epsilon_m, 0.008);
    let s0 = r.sensor(0).unwrap();
    assert!(
        (s0.offset.translation.vector - axode::math::Vec3::new(1e-3, 2e-3, 3e-3)).norm() < 1e-15
    );
    let x = s0.offset.rotation * axode::math::Vec3::x();
    assert!(
        (x - axode::math::Vec3::y()).norm() < 1e-12,
        "90° about z maps x to y: {x}"
    );
    let s2 = r.sensor(2).unwrap();
    assert_eq!(s2.offset, axode::math::Iso3::identity());
    assert_eq!(s2.rate_hz, None);
}

#[test]
fn display_names_file_line_column_field() {
    let (text, line, column) = with(In::Seg(2), "length_mm", "-5");
    let e = parse(&text).unwrap_err();
    assert_eq!((line, column), (24, 13));
    assert_eq!(
        e.to_string(),
        "scenes/robots/t.toml:24:13: segment[2].length_mm: must be positive, got -5"
    );
}

#[test]
fn lengths_heights_radii_stiffness_must_be_positive_and_finite() {
    for (key, seg) in [
        ("length_mm", 1),
        ("length_mm", 2),
        ("disk_height_mm", 1),
        ("disk_radius_mm", 2),
        ("bending_stiffness_n_m2", 1),
        ("bending_stiffness_n_m2", 2),
    ] {
        let field = format!("segment[{seg}].{key}");
        for bad in ["0.0", "-5", "nan", "inf", "-inf"] {
            reject(In::Seg(seg), key, bad, &field, "must be positive");
        }
    }
    // Integers are fine where a float is expected.
    let r = accept(In::Seg(1), "length_mm", "60");
    assert_close!(r.segments[0].length_m, 0.060);
}

#[test]
fn disks_at_least_one() {
    reject(In::Seg(1), "disks", "0", "segment[1].disks", "at least 1");
    reject(In::Seg(2), "disks", "-3", "segment[2].disks", "got -3");
    let r = accept(In::Seg(2), "disks", "1");
    assert_close!(r.segments[1].disk_pitch_m(), 0.040);
}

#[test]
fn disks_must_not_overlap() {
    // Segment 1: L/N = 50/5 = 10 mm.
    reject(
        In::Seg(1),
        "disk_height_mm",
        "10.0",
        "segment[1].disk_height_mm",
        "overlap",
    );
    reject(
        In::Seg(1),
        "disk_height_mm",
        "12",
        "segment[1].disk_height_mm",
        "10.0000 mm",
    );
    accept(In::Seg(1), "disk_height_mm", "9.99");
    // More disks shrink the pitch: 50/20 = 2.5 mm < 3 mm height; blamed on the height.
    let (text, _, _) = with(In::Seg(1), "disks", "20");
    let lines: Vec<&str> = BASE.lines().collect();
    let hl = line_of(&lines, In::Seg(1), "disk_height_mm") + 1;
    assert_invalid(&text, hl, 18, "segment[1].disk_height_mm", "overlap");
}

#[test]
fn line_friction_is_a_coefficient_in_zero_to_one_and_off_when_absent() {
    let r = parse(BASE).unwrap();
    assert_eq!(r.segments[0].actuation.line_friction, 0.0);
    assert_eq!(r.segments[0].actuation.line_viscous_n_s_m, 0.0);
    assert_close!(r.segments[1].actuation.line_friction, 0.15);
    assert_close!(r.segments[1].actuation.line_viscous_n_s_m, 0.5);
    let actuation = |key: &str, bad: &[&str], needle: &str| {
        reject_each(
            In::Seg(2),
            key,
            bad,
            &format!("segment[2].actuation.{key}"),
            needle,
        );
    };
    actuation("line_friction", &["-0.1", "1.5", "nan", "inf"], "[0, 1]");
    actuation(
        "line_viscous_n_s_m",
        &["-1.0", "inf", "nan"],
        "zero or positive",
    );
    let r = accept(In::Seg(2), "line_friction", "1");
    assert_close!(r.segments[1].actuation.line_friction, 1.0);
    let r = parse(&without(In::Seg(2), "line_friction")).unwrap();
    assert_eq!(r.segments[1].actuation.line_friction, 0.0);
}

#[test]
fn a_drive_s_max_tension_is_positive_and_defaults_by_its_drive() {
    let r = parse(BASE).unwrap();
    assert_close!(r.segments[1].actuation.max_tension_n, 60.0);
    // None given: a push-pull backbone is unlimited, a pull-only tendon saturates where seed
    // 001's 0.5 mm NiTi tendon meets its superelastic plateau, 400 MPa · π · (0.25 mm)².
    assert_eq!(r.segments[0].actuation.max_tension_n, f64::INFINITY);
    let r = parse(&without(In::Seg(2), "max_tension_n")).unwrap();
    assert!((r.segments[1].actuation.max_tension_n - 78.54).abs() < 0.005);
    reject_each(
        In::Seg(2),
        "max_tension_n",
        &["0.0", "-5.0", "nan", "inf"],
        "segment[2].actuation.max_tension_n",
        "positive",
    );
}

#[test]
fn gap_limit_in_zero_to_ninety_degrees() {
    for bad in ["0.0", "-16", "90.5", "180", "nan", "inf"] {
        reject(
            In::Seg(2),
            "gap_limit_deg",
            bad,
            "segment[2].gap_limit_deg",
            "(0, 90]",
        );
    }
    let r = accept(In::Seg(2), "gap_limit_deg", "90");
    assert_close!(r.segments[1].gap_limit_rad.unwrap(), PI / 2.0);
    let r = parse(&without(In::Seg(2), "gap_limit_deg")).unwrap();
    assert_eq!(r.segments[1].gap_limit_rad, None);
}

/// BASE with `line` inserted after the line `gap_limit_deg = ...` of segment k, and the 1-based
/// (line, column) of the inserted value (after `key = `).
fn inserted(k: usize, line: &str) -> (String, usize, usize) {
    let mut lines: Vec<String> = BASE.lines().map(str::to_owned).collect();
    let i = line_of(
        &BASE.lines().collect::<Vec<_>>(),
        In::Seg(k),
        "gap_limit_deg",
    ) + 1;
    lines.insert(i, line.to_owned());
    let column = line.find(" = ").expect("key = value") + 4;
    (lines.join("\n") + "\n", i + 1, column)
}

#[test]
fn skeleton_is_ball_unless_scd_and_scd_needs_an_even_number_of_disks() {
    let r = parse(BASE).unwrap();
    assert!(r.segments.iter().all(|s| s.skeleton == Skeleton::Ball));
    // Segment 2 has 4 disks: two crossed pairs.
    let (text, _, _) = inserted(2, r#"skeleton = "scd""#);
    let r = parse(&text).unwrap();
    assert_eq!(r.segments[1].skeleton, Skeleton::Scd);
    assert_eq!(r.segments[0].skeleton, Skeleton::Ball);
    let (text, _, _) = inserted(2, r#"skeleton = "ball""#);
    assert_eq!(parse(&text).unwrap().segments[1].skeleton, Skeleton::Ball);
    // Segment 1 has 5: one gap would be left without its crossed partner.
    let (text, line, column) = inserted(1, r#"skeleton = "scd""#);
    assert_invalid(
        &text,
        line,
        column,
        "segment[1].skeleton",
        "even number of disks",
    );
    // An unknown skeleton is a parse error at its value.
    let (text, line, column) = inserted(2, r#"skeleton = "rolling""#);
    assert_parse(&text, line, column, "unknown variant");
}

#[test]
fn at_least_three_backbones_or_tendons() {
    for bad in ["2", "1", "0", "-1"] {
        reject(
            In::Seg(1),
            "count",
            bad,
            "segment[1].actuation.count",
            "span the bending plane",
        );
        reject(
            In::Seg(2),
            "count",
            bad,
            "segment[2].actuation.count",
            "span the bending plane",
        );
    }
    reject(
        In::Seg(1),
        "count",
        "2",
        "segment[1].actuation.count",
        "backbones",
    );
    reject(
        In::Seg(2),
        "count",
        "2",
        "segment[2].actuation.count",
        "tendons",
    );
    let r = accept(In::Seg(2), "count", "3");
    assert_close!(
        r.segments[1].actuation.angle_rad(2),
        PI / 4.0 + 4.0 * PI / 3.0
    );
}

#[test]
fn pitch_radius_inside_the_disk() {
    reject(
        In::Seg(1),
        "pitch_radius_mm",
        "4.0",
        "segment[1].actuation.pitch_radius_mm",
        "disk radius 4 mm",
    );
    reject(
        In::Seg(1),
        "pitch_radius_mm",
        "5",
        "segment[1].actuation.pitch_radius_mm",
        "less than",
    );
    reject(
        In::Seg(1),
        "pitch_radius_mm",
        "0",
        "segment[1].actuation.pitch_radius_mm",
        "positive",
    );
    reject(
        In::Seg(2),
        "pitch_radius_mm",
        "-1",
        "segment[2].actuation.pitch_radius_mm",
        "positive",
    );
    accept(In::Seg(1), "pitch_radius_mm", "3.99");
}

#[test]
fn offset_routing_must_fit_through_the_proximal_disks() {
    // Segment 1 disks shrunk to 2.4 mm; segment 2's offset tendons at 2.5 mm cannot pass.
    let (text, _, _) = with(In::Seg(1), "disk_radius_mm", "2.4");
    let text = text.replace("pitch_radius_mm = 3.0", "pitch_radius_mm = 2.0");
    let lines: Vec<&str> = BASE.lines().collect();
    let l = line_of(&lines, In::Seg(2), "pitch_radius_mm") + 1;
    assert_invalid(
        &text,
        l,
        19,
        "segment[2].actuation.pitch_radius_mm",
        "segment 1",
    );
    // Central routing does not pass through segment 1: fine.
    let text = text.replace("routing = \"offset\"", "routing = \"central\"");
    parse(&text).unwrap();
}

#[test]
fn offset_routing_on_segment_one_is_allowed() {
    let r = accept(In::Seg(1), "routing", "\"offset\"");
    assert_eq!(r.segments[0].actuation.routing, Routing::Offset);
}

#[test]
fn phase_must_be_finite() {
    reject(
        In::Seg(1),
        "phase_deg",
        "inf",
        "segment[1].actuation.phase_deg",
        "finite",
    );
    reject(
        In::Seg(2),
        "phase_deg",
        "nan",
        "segment[2].actuation.phase_deg",
        "finite",
    );
    let r = accept(In::Seg(1), "phase_deg", "-30");
    assert_close!(r.segments[0].actuation.phase_rad, -PI / 6.0);
}

#[test]
fn tendons_cannot_push() {
    reject(
        In::Seg(2),
        "drive",
        "\"push-pull\"",
        "segment[2].actuation.drive",
        "cannot push",
    );
    // Backbones may be driven pull-only.
    let r = accept(In::Seg(1), "drive", "\"pull-only\"");
    assert_eq!(r.segments[0].actuation.drive, Drive::PullOnly);
}

#[test]
fn detection_thresholds() {
    for bad in ["0.0", "-1", "nan", "inf"] {
        reject(
            In::Seg(1),
            "epsilon_mm",
            bad,
            "segment[1].detection.epsilon_mm",
            "positive",
        );
        reject(
            In::Seg(2),
            "window_s",
            bad,
            "segment[2].detection.window_s",
            "positive",
        );
    }
    for bad in ["-0.1", "nan", "inf"] {
        reject(
            In::Seg(2),
            "zeta_rad_s",
            bad,
            "segment[2].detection.zeta_rad_s",
            "zero or positive",
        );
    }
    let r = accept(In::Seg(2), "zeta_rad_s", "0.0");
    assert_eq!(r.segments[1].detection.zeta_rad_s, 0.0);
}

#[test]
fn at_least_one_segment() {
    let first_seg = BASE.find("[[segment]]").unwrap();
    let first_sensor = BASE.find("[[sensor]]").unwrap();
    let none = format!("{}{}", &BASE[..first_seg], &BASE[first_sensor..]);
    // Sensor 2 would be out of range too, but the missing segments are reported first.
    assert_invalid(&none, 1, 1, "segment", "at least one");
    let empty = format!(
        "segment = []\n{}{}",
        &BASE[..first_seg],
        &BASE[first_sensor..]
    );
    assert_invalid(&empty, 1, 11, "segment", "at least one");
}

#[test]
fn name_must_not_be_empty() {
    reject(In::Top, "name", "\"\"", "name", "must not be empty");
    reject(In::Top, "name", "\"   \"", "name", "must not be empty");
    // description is optional.
    let r = parse(&without(In::Top, "description")).unwrap();
    assert_eq!(r.description, "");
}

#[test]
fn sensor_ids_in_range_and_unique() {
    reject(In::Sensor(2), "id", "3", "sensor[2].id", "0 (base) to 2");
    reject(In::Sensor(1), "id", "-1", "sensor[1].id", "got -1");
    reject(
        In::Sensor(2),
        "id",
        "0",
        "sensor[2].id",
        "already used by sensor[1]",
    );
    let r = accept(In::Sensor(2), "id", "1");
    assert!(r.sensor(1).is_some() && r.sensor(2).is_none());
}

#[test]
fn sensor_mounts_and_rates() {
    reject(
        In::Sensor(1),
        "rate_hz",
        "0",
        "sensor[1].rate_hz",
        "positive",
    );
    reject(
        In::Sensor(1),
        "rate_hz",
        "-25",
        "sensor[1].rate_hz",
        "positive",
    );
    reject(
        In::Sensor(1),
        "offset_mm",
        "[0.0, nan, 0.0]",
        "sensor[1].offset_mm",
        "finite",
    );
    reject(
        In::Sensor(1),
        "rotation_deg",
        "[0.0, inf, 0.0]",
        "sensor[1].rotation_deg",
        "finite",
    );
    reject(
        In::Sensor(1),
        "rotation_deg",
        "[400.0, 0.0, 0.0]",
        "sensor[1].rotation_deg",
        "at most 360",
    );
    reject(
        In::Sensor(1),
        "rotation_deg",
        "[1e300, 1e300, 0.0]",
        "sensor[1].rotation_deg",
        "at most 360",
    );
    // One tracker samples all its sensors at one rate: sensor[1] names 80 Hz, and the last
    // table of BASE is sensor[2], which names none.
    let line = BASE.lines().count() + 1;
    let text = format!("{BASE}rate_hz = 25.0\n");
    assert_invalid(
        &text,
        line,
        11,
        "sensor[2].rate_hz",
        "differs from sensor[1]'s 80 Hz",
    );
    let r = parse(&format!("{BASE}rate_hz = 80.0\n")).unwrap();
    assert_eq!(r.sensor_rate_hz(), Some(80.0));
    assert_eq!(parse(BASE).unwrap().sensor_rate_hz(), Some(80.0));
}

// --------------------------------------------------------------------------------------------
// Parse errors

#[track_caller]
fn assert_parse(text: &str, line: usize, column: usize, needle: &str) {
    match parse(text) {
        Err(RobotError::Parse {
            path,
            line: l,
            column: c,
            message,
        }) => {
            assert_eq!(path, Path::new("scenes/robots/t.toml"));
            assert_eq!((l, c), (line, column), "message: {message}");
            assert!(message.contains(needle), "{message:?} lacks {needle:?}");
            assert!(!message.contains('\n'), "one-line message: {message:?}");
        }
        other => panic!("expected Parse, got {other:?}"),
    }
}

#[test]
fn unknown_keys_are_errors_with_line_and_column() {
    let lines: Vec<&str> = BASE.lines().collect();
    // In segment 2's main table: insert a misspelt key after its length.
    let l = line_of(&lines, In::Seg(2), "length_mm");
    let mut v: Vec<&str> = lines.clone();
    v.insert(l + 1, "lenght_mm = 40.0");
    assert_parse(
        &(v.join("\n") + "\n"),
        l + 2,
        1,
        "unknown field `lenght_mm`",
    );
    // In a detection table.
    let l = line_of(&lines, In::Seg(1), "window_s");
    let mut v: Vec<&str> = lines.clone();
    v.insert(l + 1, "  epsilon_deg = 3");
    assert_parse(
        &(v.join("\n") + "\n"),
        l + 2,
        3,
        "unknown field `epsilon_deg`",
    );
    // At the top.
    assert_parse(
        &format!("colour = \"red\"\n{BASE}"),
        1,
        1,
        "unknown field `colour`",
    );
    // In a sensor.
    assert_parse(
        &format!("{BASE}rate = 3\n"),
        lines.len() + 1,
        1,
        "unknown field `rate`",
    );
}

#[test]
fn syntax_and_type_errors_have_line_and_column() {
    let (text, line, _) = with(In::Seg(1), "length_mm", "= 5");
    match parse(&text) {
        Err(RobotError::Parse { line: l, .. }) => assert_eq!(l, line),
        other => panic!("expected Parse, got {other:?}"),
    }
    let (text, line, column) = with(In::Seg(2), "disks", "\"seven\"");
    assert_parse(&text, line, column, "\"seven\"");
    let (text, line, column) = with(In::Seg(1), "kind", "\"rope\"");
    assert_parse(&text, line, column, "rope");
    let (text, line, column) = with(In::Seg(2), "routing", "\"diagonal\"");
    assert_parse(&text, line, column, "diagonal");
    let (text, line, column) = with(In::Sensor(1), "offset_mm", "[1.0, 2.0]");
    assert_parse(&text, line, column, "3");
    // An unterminated string.
    let (text, line, _) = with(In::Top, "name", "\"t");
    match parse(&text) {
        Err(RobotError::Parse { line: l, .. }) => assert_eq!(l, line),
        other => panic!("expected Parse, got {other:?}"),
    }
}

#[test]
fn missing_keys_are_errors() {
    for (t, key) in [
        (In::Seg(2), "length_mm"),
        (In::Seg(1), "disks"),
        (In::Seg(2), "bending_stiffness_n_m2"),
        (In::Seg(1), "count"),
        (In::Seg(2), "drive"),
        (In::Seg(1), "epsilon_mm"),
        (In::Sensor(1), "id"),
        (In::Top, "name"),
    ] {
        match parse(&without(t, key)) {
            Err(RobotError::Parse {
                message,
                line,
                column,
                ..
            }) => {
                assert!(
                    message.contains(&format!("missing field `{key}`")),
                    "{message}"
                );
                assert!(line >= 1 && column >= 1);
            }
            other => panic!("{key}: expected Parse, got {other:?}"),
        }
    }
}

#[test]
fn missing_file_is_io_naming_the_path() {
    let p = robots_dir().join("no_such_robot.toml");
    match Robot::load(&p) {
        Err(e @ RobotError::Io { .. }) => {
            let RobotError::Io {
                ref path,
                ref source,
            } = e
            else {
                unreachable!()
            };
            assert_eq!(path, &p);
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
            assert!(e.to_string().contains("no_such_robot.toml"), "{e}");
        }
        other => panic!("expected Io, got {other:?}"),
    }
}

#[test]
fn load_and_from_str_agree() {
    let p = robots_dir().join("bajo2012.toml");
    let text = std::fs::read_to_string(&p).unwrap();
    assert_eq!(
        Robot::load(&p).unwrap(),
        Robot::from_toml_str(&text, &p).unwrap()
    );
}

// --------------------------------------------------------------------------------------------
// Never panic

mod fuzz {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// Any cut, splice or byte noise in a valid file yields Ok or an error, never a panic,
        /// and a reported position lies inside the text.
        #[test]
        fn edits_of_a_valid_file_never_panic(
            cut in 0usize..BASE.len(),
            insert in "[ -~\n]{0,12}",
            keep in 0usize..BASE.len(),
        ) {
            let mut s: String = BASE.chars().take(keep.max(cut)).collect();
            let at = cut.min(s.len());
            s.insert_str(at, &insert);
            s.push_str(&BASE[keep.max(cut).min(BASE.len())..]);
            match parse(&s) {
                Ok(_) => {}
                Err(RobotError::Parse { line, column, .. })
                | Err(RobotError::Invalid { line, column, .. }) => {
                    prop_assert!(line >= 1 && column >= 1);
                    prop_assert!(line <= s.lines().count().max(1) + 1);
                }
                Err(e) => prop_assert!(false, "unexpected {e:?}"),
            }
        }

        #[test]
        fn arbitrary_text_never_panics(s in "\\PC{0,200}") {
            let _ = parse(&s);
        }

        #[test]
        fn arbitrary_numbers_never_panic(
            v in prop_oneof![any::<f64>().prop_map(|x| format!("{x:?}")),
                             any::<i64>().prop_map(|x| x.to_string())],
            which in 0usize..12,
        ) {
            let keys = [
                (In::Seg(1), "length_mm"), (In::Seg(1), "disks"), (In::Seg(1), "disk_height_mm"),
                (In::Seg(2), "disk_radius_mm"), (In::Seg(2), "gap_limit_deg"),
                (In::Seg(1), "count"), (In::Seg(2), "pitch_radius_mm"),
                (In::Seg(2), "phase_deg"), (In::Seg(1), "epsilon_mm"),
                (In::Sensor(1), "id"), (In::Sensor(1), "rate_hz"), (In::Seg(1), "window_s"),
            ];
            let (t, key) = keys[which];
            let (text, _, _) = with(t, key, &v);
            let _ = parse(&text);
        }
    }
}

/// `[guard] creep_bound_mm`: the creep check's bound, 1 mm unless given, within 0.1 mm and the
/// rigid check's 5 mm; DESectBot's files give 3 mm, Bajo & Simaan's none.
#[test]
fn the_guard_s_creep_bound_defaults_to_a_millimetre_and_is_checked() {
    assert_close!(parse(BASE).unwrap().guard.creep_bound_m, 1e-3);
    let bajo = Robot::load(&robots_dir().join("bajo2012.toml")).unwrap();
    assert_close!(bajo.guard.creep_bound_m, 1e-3);
    for f in ["desectbot.toml", "desectbot-ball.toml"] {
        let r = Robot::load(&robots_dir().join(f)).unwrap();
        assert_close!(r.guard.creep_bound_m, 3e-3);
    }
    let text = |v: &str| format!("{BASE}\n[guard]\ncreep_bound_mm = {v}\n");
    let line = BASE.lines().count() + 3;
    let r = parse(&text("2.5")).unwrap();
    assert_close!(r.guard.creep_bound_m, 2.5e-3);
    for v in ["0.0", "-1.0", "nan", "0.05", "5.5", "inf"] {
        let needle = "must be within [0.1, 5] mm";
        assert_invalid(&text(v), line, 18, "guard.creep_bound_mm", needle);
    }
    // A misspelt key is an error, not a default.
    let typo = format!("{BASE}\n[guard]\ncreep_bound = 2.0\n");
    assert!(parse(&typo).is_err());
}
