//! Load cells and the tension-based methods: the statics model `kastner` uses against the
//! simulator's mechanics (a known torque on an end disk shows as its virtual work in the
//! residual of the simulator's tensions), the load cells in the sample stream, `kastner` and
//! `fused` detecting a rod and staying quiet in free motion, and a clear refusal where there are
//! no load cells.

use axode::control::{ControllerConfig, TieredGains};
use axode::kinematics::{contact_residual, disk_in_world, ConstrainedSegment};
use axode::localize::Localization;
use axode::math::Vec3;
use axode::method::MethodConfig;
use axode::observe::NoObserver;
use axode::pipeline::PipelineConfig;
use axode::replay::read_log;
use axode::results::MethodResults;
use axode::robot::Robot;
use axode::run::{run_methods, run_stream_observed, StreamSource, TrialResult};
use axode::sample::Psi;
use axode::scenario::{Catalogue, Scenario};
use axode::sim::{SimConfig, Simulator};
use axode::sweep::GridPoint;
use nalgebra::Vector2;
use std::path::Path;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn robot() -> Robot {
    Robot::load(Path::new(ROOT).join("scenes/robots/bajo2012.toml").as_ref()).unwrap()
}

#[test]
fn a_torque_on_an_end_disk_shows_as_its_virtual_work_in_the_tension_residual() {
    // The robot held at ψ by its length servos, a torque T on segment 1's end disk: in
    // equilibrium the lines' tensions change so that ∇U + J_qψᵀτ = J_ωᵀT (virtual work of a
    // torque on the end disk's rotation, eq 12). The model is the robot file's; the tensions are
    // the simulator's, so this tests the model against the mechanics it stands in for.
    let robot = robot();
    let psi = vec![
        Psi {
            theta_l: 1.1,
            delta: 0.3,
        },
        Psi {
            theta_l: 1.3,
            delta: -0.5,
        },
        Psi {
            theta_l: 1.4,
            delta: 1.0,
        },
    ];
    let settle = |torque: Option<Vec3>| {
        let mut sim = Simulator::new(&robot, SimConfig::default()).unwrap();
        sim.set_command(&psi).unwrap();
        if let Some(t) = torque {
            sim.apply_torque(1, robot.segments[0].disks, t);
        }
        sim.run_until(3.0).unwrap();
        let tensions: Vec<f64> = sim
            .snapshot()
            .actuators
            .iter()
            .map(|a| a.tension_n)
            .collect();
        contact_residual(&robot, &psi, &tensions, &[])
    };
    let free = settle(None);
    let torque = Vec3::new(0.004, -0.006, 0.0);
    let loaded = settle(Some(torque));
    let j_omega = ConstrainedSegment::free(robot.segments[0].length_m)
        .unwrap()
        .jacobian_omega(psi[0]);
    let expected: Vector2<f64> = j_omega.transpose() * torque;
    let got = Vector2::new(loaded[0] - free[0], loaded[1] - free[1]);
    assert!(
        (got - expected).norm() < 0.15 * expected.norm(),
        "residual {got} vs J_ωᵀT {expected}"
    );
    // Segment 1's torque does not load the distal segments' lines (central routing).
    for i in 2..6 {
        assert!(
            (loaded[i] - free[i]).abs() < 0.05 * expected.norm(),
            "entry {i}"
        );
    }
    // And in free equilibrium the model leaves little: under a tenth of that torque's work.
    assert!(
        free.norm() < 0.1 * expected.norm() + 2e-3,
        "free residual {free}"
    );
}

fn method(text: &str) -> MethodConfig {
    MethodConfig::parse(text).unwrap()
}

#[test]
fn kastner_and_fused_detect_a_rod_on_segment_1_and_not_free_motion() {
    let rod = Catalogue::Embedded.load("single-seg1").unwrap();
    let free = Catalogue::Embedded.load("free-motion").unwrap();
    let methods = [method("kastner"), method("fused")];
    for seed in [1, 2] {
        let t = run_methods(&rod, &methods, 0, seed, &mut NoObserver).unwrap();
        for m in &t.methods {
            let seg1 = m.latency_s.iter().find(|l| l.segment == 1);
            assert!(
                seg1.is_some(),
                "seed {seed}: {} missed segment 1",
                m.results.method.label
            );
            assert!(seg1.unwrap().latency_s < 0.5);
        }
        let t = run_methods(&free, &methods, 0, seed, &mut NoObserver).unwrap();
        for m in &t.methods {
            assert!(
                m.results.segments.iter().all(|s| !s.detected),
                "seed {seed}: {} detected in free motion",
                m.results.method.label
            );
        }
    }
}

/// The segments a method detected.
fn detected_segments(m: &MethodResults) -> Vec<usize> {
    m.results
        .segments
        .iter()
        .filter(|s| s.detected)
        .map(|s| s.segment)
        .collect()
}

/// Asserts that segment `k` alone was detected and localized within one disk of `disk`; its answer.
fn only_segment_within_one_disk(m: &MethodResults, k: usize, disk: usize) -> &Localization {
    let label = &m.results.method.label;
    assert_eq!(detected_segments(m), [k], "{label}");
    let answer = m.results.segments[k - 1]
        .localization
        .as_ref()
        .expect("a disk");
    assert!(
        answer.disk.abs_diff(disk) <= 1,
        "{label}: disk {}",
        answer.disk
    );
    answer
}

/// An answer's force magnitude and the simulator's contact force when it was delivered, N.
fn force_and_truth_n(t: &TrialResult, scene: &Scenario, answer: &Localization) -> (f64, f64) {
    let delivered_s = answer.available_s.expect("answered after the detection");
    let truth_n = t
        .contacts
        .force_at_n(delivered_s + scene.sensors.tracker.latency_s);
    let f = answer.force_n.expect("a force");
    (f.iter().map(|x| x * x).sum::<f64>().sqrt(), truth_n)
}

/// `kastner-staged` is the derivative's alarm plus the time it waits to choose the segment: on
/// rods at segments 1 and 3, where the fast alarm's own point-force fit often names another
/// segment first, it names the touched one, no later than the fast alarm plus its delay (the
/// segments are told apart by then here), the rod's disk within one (segment 3's from the
/// load cells' fit at the detection, segment 1's from `beam`), and 0.3 s later the contact force
/// within 20 % (the load cells' point force); in free motion it raises nothing.
#[test]
fn kastner_staged_names_the_touched_segment_a_moment_after_the_fast_alarm() {
    let delay_s = 0.075;
    let methods = [
        method("kastner:criterion=derivative,attribution=fit"),
        method("kastner-staged"),
    ];
    let mut fast_wrong = 0;
    for (name, touched, disk) in [("single-seg1", 1, 5), ("single-seg3", 3, 4)] {
        let scene = Catalogue::Embedded.load(name).unwrap();
        for seed in [1, 2] {
            let t = run_methods(&scene, &methods, 0, seed, &mut NoObserver).unwrap();
            let first = |m: usize| {
                t.methods[m]
                    .results
                    .segments
                    .iter()
                    .filter_map(|s| Some((s.detected_at_s?, s.segment)))
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .unwrap_or_else(|| panic!("{name} seed {seed}: method {m} detected nothing"))
            };
            let (t_fast, k_fast) = first(0);
            let (t_staged, k_staged) = first(1);
            fast_wrong += usize::from(k_fast != touched);
            assert_eq!(k_staged, touched, "{name} seed {seed}");
            assert!(
                t_staged <= t_fast + delay_s + 1e-9,
                "{name} seed {seed}: {t_staged} against {t_fast}"
            );
            let answer = t.methods[1].results.segments[touched - 1]
                .localization
                .as_ref()
                .unwrap_or_else(|| panic!("{name} seed {seed}: no localization"));
            assert!(
                answer.disk.abs_diff(disk) <= 1,
                "{name} seed {seed}: disk {}",
                answer.disk
            );
            // The force, 0.3 s after the detection, against the simulator's contact force then.
            let delivered_s = answer.available_s.expect("answered after the detection");
            assert!(delivered_s >= t_staged + 0.3 - 1e-9, "{name} seed {seed}");
            let (f_n, truth_n) = force_and_truth_n(&t, &scene, answer);
            assert!(
                (f_n / truth_n - 1.0).abs() <= 0.2,
                "{name} seed {seed}: {f_n} N against {truth_n} N"
            );
        }
    }
    assert!(fast_wrong > 0, "the fast alarm alone was right every time");
    let free = Catalogue::Embedded.load("free-motion").unwrap();
    let t = run_methods(&free, &methods[1..], 0, 1, &mut NoObserver).unwrap();
    assert!(t.methods[0].results.segments.iter().all(|s| !s.detected));
}

/// The method's model 30 % softer or stiffer than the robot (the simulator unchanged). With the
/// stiffness as given, the free-motion residual carries 30 % of the elastic force and the
/// calibrated level alarms in free motion; identified from the readings before any alarm (the
/// scene's pre-roll holds a bend), the same level stays quiet there, and a rod on segment 3 is
/// found, its disk within one and its force within 20 % of the simulator's.
#[test]
fn an_identified_stiffness_keeps_kastner_staged_right_with_its_model_30_percent_off() {
    let free = Catalogue::Embedded.load("free-motion").unwrap();
    let given = [method(
        "kastner-staged:stiffness_scale=0.7,identify_stiffness=false",
    )];
    let t = run_methods(&free, &given, 0, 1, &mut NoObserver).unwrap();
    assert!(
        t.methods[0].results.segments.iter().any(|s| s.detected),
        "the softer model alone raised no alarm in free motion"
    );
    let identified = [
        method("kastner-staged:stiffness_scale=0.7,identify_stiffness=true"),
        method("kastner-staged:stiffness_scale=1.3,identify_stiffness=true"),
    ];
    let t = run_methods(&free, &identified, 0, 1, &mut NoObserver).unwrap();
    for m in &t.methods {
        assert!(
            m.results.segments.iter().all(|s| !s.detected),
            "{}: an alarm in free motion",
            m.results.method.label
        );
    }
    let scene = Catalogue::Embedded.load("single-seg3").unwrap();
    let t = run_methods(&scene, &identified, 0, 1, &mut NoObserver).unwrap();
    for m in &t.methods {
        let label = &m.results.method.label;
        let answer = only_segment_within_one_disk(m, 3, 4);
        let (f_n, truth_n) = force_and_truth_n(&t, &scene, answer);
        assert!(
            (f_n / truth_n - 1.0).abs() <= 0.2,
            "{label}: {f_n} N against {truth_n} N"
        );
    }
}

/// The identified stiffness is known only to a few per cent (the load cells' bias is in the
/// fit), and at 2× the correction changes fast: its change across the alarm, taken as exact,
/// put a rod on segment 1 on segment 2 (disk 1) with the model's EI 30 % off, and segment 1 was
/// detected a second later. Taken as known to a tenth of itself (`stiffness_doubt`), the alarm
/// names segment 1 (calibration seed 308, rod at disk 4).
#[test]
fn the_identified_stiffness_s_doubt_keeps_a_fast_contact_on_its_segment() {
    let grid = GridPoint::parse_assignments(&["speed=2".into(), "hit_disk=4".into()]).unwrap();
    let scene = grid
        .apply(&Catalogue::Embedded.load("single-seg1").unwrap())
        .unwrap();
    let methods = [
        method("kastner-staged:stiffness_scale=0.7,stiffness_doubt=0"),
        method("kastner-staged:stiffness_scale=0.7"),
        method("kastner-staged"),
    ];
    let t = run_methods(&scene, &methods, 0, 308, &mut NoObserver).unwrap();
    let first = |m: &MethodResults| {
        let s = m.results.segments.iter();
        s.filter_map(|s| Some((s.detected_at_s?, s.segment)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, k)| k)
    };
    assert_eq!(first(&t.methods[0]), Some(2), "taken as exact");
    for m in &t.methods[1..] {
        only_segment_within_one_disk(m, 1, 4);
    }
    let at = |m: &MethodResults| m.results.segments[0].detected_at_s;
    assert_eq!(at(&t.methods[1]), at(&t.methods[2]));
}

/// Under the paper's tiered controller the actuators hold the corrected command, not the
/// desired ψ the samples carry; the load cells' readings carry that command, and the statics
/// read there keep `kastner` and `kastner-staged` quiet in free motion (at the desired ψ both
/// alarmed in every trial at 2×, seeds 1..10).
#[test]
fn under_the_tiered_controller_the_load_cells_read_the_corrected_command() {
    let fast = GridPoint::parse_assignments(&["speed=2".into()]).unwrap();
    let mut free = fast
        .apply(&Catalogue::Embedded.load("free-motion").unwrap())
        .unwrap();
    free.controller = ControllerConfig::Tiered(TieredGains::default());
    let methods = [method("kastner"), method("kastner-staged")];
    for seed in [1, 2] {
        let t = run_methods(&free, &methods, 0, seed, &mut NoObserver).unwrap();
        for m in &t.methods {
            let alarmed = detected_segments(m);
            assert!(alarmed.is_empty(), "seed {seed}: segments {alarmed:?}");
        }
    }
}

/// Lines that rub (the robot file's μ = 0.15): the ideal-line model takes the capstan loss for a
/// contact and alarms in free motion; the capstan model of the lines does not, and still finds
/// the rod on segment 1 quickly.
#[test]
fn the_capstan_model_keeps_rubbing_lines_from_alarming() {
    let rubbing = GridPoint::parse_assignments(&["line_friction=robot".into()]).unwrap();
    let free = rubbing
        .apply(&Catalogue::Embedded.load("free-motion").unwrap())
        .unwrap();
    let rod = rubbing
        .apply(&Catalogue::Embedded.load("single-seg1").unwrap())
        .unwrap();
    let methods = [method("kastner"), method("kastner:line_friction=robot")];
    let t = run_methods(&free, &methods, 0, 1, &mut NoObserver).unwrap();
    let alarms = |m: usize| t.methods[m].results.segments.iter().any(|s| s.detected);
    assert!(
        alarms(0),
        "the ideal-line model should alarm on rubbing lines"
    );
    assert!(!alarms(1), "the capstan model alarmed in free motion");
    let t = run_methods(&rod, &methods[1..], 0, 1, &mut NoObserver).unwrap();
    let seg1 = t.methods[0].latency_s.iter().find(|l| l.segment == 1);
    assert!(seg1.is_some_and(|l| l.latency_s < 0.5), "{seg1:?}");
}

#[test]
fn without_load_cells_kastner_says_what_it_needs() {
    let scene = Catalogue::Embedded.load("free-motion").unwrap();
    let scene = GridPoint::parse_assignments(&["load_cells=none".into()])
        .unwrap()
        .apply(&scene)
        .unwrap();
    let err = run_methods(&scene, &[method("kastner")], 0, 1, &mut NoObserver).unwrap_err();
    assert!(err.to_string().contains("load-cell"), "{err}");
    // A replayed log has no load cells either.
    let robot = robot();
    let log = read_log(
        &Path::new(ROOT).join("scenes/logs/bajo2012-seg2-disk4.csv"),
        robot.n_segments(),
    )
    .unwrap();
    let source = StreamSource {
        robot_file: "bajo2012.toml".into(),
        log_file: None,
        dropouts: 0,
    };
    let run = run_stream_observed(
        &robot,
        &log.samples,
        &PipelineConfig::default(),
        &[method("kastner")],
        source,
        |_| {},
        &mut NoObserver,
    );
    let Err(err) = run else {
        panic!("kastner ran on a log without load cells")
    };
    assert!(err.to_string().contains("load-cell"), "{err}");
}

#[test]
fn the_load_cells_change_no_other_method_s_results() {
    // The load cells draw from their own generators: the paper's and smd-cusum's documents are
    // the same with them and without.
    let scene = Catalogue::Embedded.load("single-seg2").unwrap();
    let without = GridPoint::parse_assignments(&["load_cells=none".into()])
        .unwrap()
        .apply(&scene)
        .unwrap();
    let methods = [method("paper"), method("smd-cusum")];
    let a = run_methods(&scene, &methods, 0, 3, &mut NoObserver).unwrap();
    let b = run_methods(&without, &methods, 0, 3, &mut NoObserver).unwrap();
    assert_eq!(
        serde_json::to_string(&a.methods.iter().map(|m| &m.results).collect::<Vec<_>>()).unwrap(),
        serde_json::to_string(&b.methods.iter().map(|m| &m.results).collect::<Vec<_>>()).unwrap()
    );
}

#[test]
fn the_wall_scenes_meet_the_tip_disk_head_on_at_their_speed_and_instant() {
    // Kastner's wall on the continuum robot: in each direction the first contact is the tip
    // disk's, at the planned instant (the simulated robot lags its free model by about a tenth
    // of a second), at the speed the free model's tip has there (the simulated tip arrives a
    // little slower: speculative contacts brake it in its last steps), with nothing touched
    // before; a heavier payload leaves the contact where it was.
    for (name, speed, payload_g) in [
        ("kastner-wall-x", 1.0, 2.0),
        ("kastner-wall-y", 1.0, 2.0),
        ("kastner-wall-z", 2.5, 20.0),
        ("kastner-wall-xyz", 1.0, 20.0),
    ] {
        let base = Catalogue::Embedded.load(name).unwrap();
        let point = GridPoint::parse_assignments(&[
            format!("speed={speed}"),
            format!("tip_payload_g={payload_g}"),
        ])
        .unwrap();
        let s = point.apply(&base).unwrap();
        let t = run_methods(&s, &[method("pose-residual")], 0, 1, &mut NoObserver).unwrap();
        assert_eq!(t.ground_truth.len(), 1, "{name}: one segment touched");
        let g = &t.ground_truth[0];
        assert_eq!((g.segment, g.disk), (3, 6), "{name}: the tip disk");
        let planned_s = 1.0 + 3.5 / speed;
        assert!(
            (g.first_contact_s - planned_s).abs() < 0.15,
            "{name}: first contact at {} s, planned {planned_s} s",
            g.first_contact_s
        );
        let tip = |t: f64| {
            disk_in_world(&robot(), &s.trajectory.at(t).0, 3, 6)
                .translation
                .vector
        };
        let model_mm_s = 1e3 * (tip(planned_s + 1e-4) - tip(planned_s - 1e-4)).norm() / 2e-4;
        assert!(
            (g.approach_speed_mm_s / model_mm_s - 1.0).abs() < 0.15,
            "{name}: {} mm/s against the model's {model_mm_s}",
            g.approach_speed_mm_s
        );
    }
}
