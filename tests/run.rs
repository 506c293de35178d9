//! Named scenarios end to end: determinism, ground truth, reactions, and the regression of
//! detection over the catalogue.

use axode::observe::NoObserver;
use axode::run::{
    check_methods, check_trial, run_methods, run_scenario, run_scenario_observed, trial_seed,
    RunObserver,
};
use axode::scenario::{Reaction, Scenario};
use std::process::Command;

fn scene(name: &str) -> Scenario {
    let path = format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::load(path.as_ref()).unwrap()
}

#[test]
fn the_same_seed_gives_byte_identical_json_and_another_seed_does_not() {
    let s = scene("single-seg3");
    let json = |seed| serde_json::to_string(&run_scenario(&s, 0, seed).unwrap()).unwrap();
    let (a, b, c) = (json(4), json(4), json(5));
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert!(a.contains("\"seed\":4"));
}

#[test]
fn a_trial_from_a_shared_pre_roll_is_the_trial_from_its_own() {
    // The trials of a scene on one thread start from a fork of the first one's pre-roll
    // (axode::run's preroll module); the seed enters only after it.
    for name in ["single-seg2", "desectbot-contact"] {
        let s = scene(name);
        let json = |seed| serde_json::to_string(&run_scenario(&s, 0, seed).unwrap()).unwrap();
        axode::run::forget_preroll();
        let own = json(4);
        axode::run::forget_preroll();
        let _ = json(5);
        assert_eq!(json(4), own, "{name}");
    }
}

/// Counts what the loop tells an observer.
#[derive(Default)]
struct Tally {
    started: usize,
    obstacles: usize,
    steps: usize,
    tracker_samples: usize,
    records: Vec<usize>,
    first_contacts: Vec<usize>,
    detections: Vec<usize>,
}

impl RunObserver for Tally {
    fn start(&mut self, robot: &axode::robot::Robot, obstacles: &[axode::sim::Obstacle]) {
        self.started += 1;
        self.obstacles = obstacles.len();
        self.records = vec![0; robot.n_segments()];
    }
    fn physics_step(&mut self, _: &axode::sim::Snapshot) {
        self.steps += 1;
    }
    fn first_contact(&mut self, truth: &axode::run::GroundTruth) {
        self.first_contacts.push(truth.segment);
    }
    fn tracker_sample(&mut self, _: &axode::sensors::TrackerSample) {
        self.tracker_samples += 1;
    }
    fn pipeline_step(
        &mut self,
        _: &axode::sample::Sample,
        records: &[(usize, axode::pipeline::SmdRecord)],
    ) {
        for (k, _) in records {
            self.records[k - 1] += 1;
        }
    }
    fn event(&mut self, e: &axode::pipeline::PipelineEvent) {
        if let axode::pipeline::PipelineEvent::Detected { segment, .. } = e {
            self.detections.push(*segment);
        }
    }
}

#[test]
fn an_observer_sees_every_step_sample_record_and_event_and_changes_nothing() {
    let s = scene("single-seg3");
    let plain = run_scenario(&s, 0, s.seed).unwrap();
    let mut tally = Tally::default();
    let watched = run_scenario_observed(&s, 0, s.seed, &mut tally).unwrap();
    assert_eq!(
        serde_json::to_string(&plain).unwrap(),
        serde_json::to_string(&watched).unwrap()
    );
    assert_eq!((tally.started, tally.obstacles), (1, s.obstacles.len()));
    let dt_s = s.physics.apply(axode::sim::SimConfig::default()).dt_s;
    assert_eq!(tally.steps, (s.duration_s / dt_s).round() as usize);
    assert_eq!(tally.tracker_samples, plain.results.source.samples);
    let lens: Vec<usize> = plain.mu.iter().map(Vec::len).collect();
    assert_eq!(tally.records, lens);
    let truth: Vec<usize> = plain.ground_truth.iter().map(|g| g.segment).collect();
    assert_eq!(tally.first_contacts, truth);
    let detected: Vec<usize> = plain
        .results
        .segments
        .iter()
        .filter(|r| r.detected_at_s.is_some())
        .map(|r| r.segment)
        .collect();
    let mut seen = tally.detections.clone();
    seen.sort();
    assert_eq!(seen, detected);
}

#[test]
fn mounts_a_scene_adds_are_tracked_and_let_every_segment_be_monitored() {
    // DESectBot as built tracks only its tip: no segment has both ends tracked.
    let mut s = scene("desectbot-contact");
    s.duration_s = 1.0;
    let r = run_scenario(&s, 0, s.seed).unwrap();
    assert!(r.mu.iter().all(|m| !m.is_empty()), "with ids 0 and 1 added");
    // The added mounts sample with the robot's own tip sensor: the Aurora preset's 40 Hz gives
    // way to the 25 Hz the robot file's mount names (seed 001's tracker).
    assert!((r.results.source.sample_period_s - 0.04).abs() < 1e-9);
    assert_eq!(s.sensors.tracker.rate_hz, 25.0);
    s.robot
        .sensors
        .retain(|m| !s.sensors.add_mounts.contains(&m.id));
    let r = run_scenario(&s, 0, s.seed).unwrap();
    assert!(r.mu.iter().all(Vec::is_empty), "tip sensor only");
}

#[test]
fn the_decoupling_test_measures_each_step_of_both_cases_in_the_results() {
    let s = scene("desectbot-decoupling");
    let steps = s
        .measure
        .decoupling
        .as_ref()
        .expect("the scene asks for it");
    assert_eq!(steps.len(), 12, "six 10° steps of each segment");
    let r = run_scenario(&s, 0, s.seed).unwrap();
    let d = r.decoupling.as_ref().expect("measured");
    assert_eq!(d.steps.len(), 12);
    for (i, step) in d.steps.iter().enumerate() {
        assert_eq!(step.segment, 1 + i / 6);
        assert!((step.commanded_bend_deg - 10.0 * (1 + i % 6) as f64).abs() < 1e-9);
        // The servo holds the calibrated lengths: the actuated segment reaches its command.
        assert!(
            (step.achieved_bend_deg - step.commanded_bend_deg).abs() < 1.0,
            "{step:?}"
        );
        // Ideal tendons compensated for the routing (seed eq 14): far below the seed's 1.15°.
        assert!(step.coupling_deg < 0.5, "{step:?}");
    }
    let max = d.steps.iter().map(|s| s.coupling_deg).fold(0.0, f64::max);
    assert_eq!(d.max_coupling_deg, max);
    let json: serde_json::Value = serde_json::to_value(&r).unwrap();
    assert!(json["decoupling"]["max_coupling_deg"].is_number());
    // A scene without the test writes no `decoupling`.
    let mut free = scene("desectbot-contact");
    free.duration_s = 0.2;
    let json = serde_json::to_value(run_scenario(&free, 0, 1).unwrap()).unwrap();
    assert!(json.get("decoupling").is_none());
}

#[test]
fn a_decoupling_test_on_a_trajectory_without_holds_is_refused_at_its_key() {
    let path = format!("{}/scenes/x.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(format!(
        "{}/scenes/desectbot-contact.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
        + "\n[measure]\ndecoupling = true\n";
    let e = Scenario::from_toml_str(&text, path.as_ref())
        .unwrap_err()
        .to_string();
    assert!(e.contains("measure.decoupling"), "{e}");
    assert!(e.contains("waypoints"), "{e}");
}

#[test]
fn a_scenes_own_rate_wins_over_the_robots_mounts() {
    // noisy-axode keeps the Aurora's 40 Hz on a robot whose mounts name 80 Hz.
    let mut s = scene("noisy-axode");
    s.duration_s = 0.5;
    let r = run_scenario(&s, 0, s.seed).unwrap();
    assert!((r.results.source.sample_period_s - 0.025).abs() < 1e-9);
    let s = scene("single-seg2");
    assert_eq!(s.sensors.tracker.rate_hz, 80.0);
}

#[test]
fn ground_truth_names_the_disk_the_rod_was_placed_for() {
    let s = scene("single-seg3");
    let r = run_scenario(&s, 0, s.seed).unwrap();
    let g = &r.ground_truth[0];
    assert_eq!((g.segment, g.disk), (3, 4));
    assert!(
        (g.first_contact_s - 3.0).abs() < 0.3,
        "{}",
        g.first_contact_s
    );
    let l = r.latency_s.iter().find(|l| l.segment == 3).unwrap();
    assert!(l.latency_s > 0.0 && l.latency_s < 1.0, "{}", l.latency_s);
}

/// A later hit is placed on the path the trial takes after the earlier contact and the stop it
/// causes, so its disk meets it at its instant, not before; on the free path (the model) it was
/// missed in half the seeds.
#[test]
fn a_later_hit_is_met_at_its_instant_on_the_path_the_earlier_contacts_leave() {
    let s = scene("multi-seg1-seg2");
    for trial in 0..2 {
        let r = run_scenario(&s, trial, trial_seed(s.seed, trial)).unwrap();
        let seg2 = r.ground_truth.iter().find(|g| g.segment == 2).unwrap();
        assert_eq!(seg2.disk, 7);
        assert!(
            (seg2.first_contact_s - 4.0).abs() < 0.05,
            "trial {trial}: rod 2 first touched at {} s, placed for 4.0 s",
            seg2.first_contact_s
        );
        // Segment 1 stopped before that: the placement saw the reaction.
        let seg1 = r.results.segments[0].detected_at_s.unwrap();
        assert!(seg1 < seg2.first_contact_s, "{seg1}");
    }
}

/// With segment 1 stopped by its own contact, segment 2's base still moves (segment 1 yields to
/// the second rod, A3), and the paper's candidates (contact fixed in {B_2}) miss disk 7; the
/// world anchor takes the sensed base motion out and lands within one disk (10 of 10 seeds
/// measured, docs/scenarios.md).
#[test]
fn the_world_anchor_localizes_segment_2_within_a_disk_when_segment_1_has_stopped() {
    let mut s = scene("multi-seg1-seg2");
    s.pipeline.contact_anchor = axode::localize::ContactAnchor::World;
    let r = run_scenario(&s, 0, s.seed).unwrap();
    let truth = r.ground_truth.iter().find(|g| g.segment == 2).unwrap();
    let loc = r.results.segments[1].localization.as_ref().unwrap();
    assert!(
        loc.disk.abs_diff(truth.disk) <= 1,
        "localized at disk {} for disk {}",
        loc.disk,
        truth.disk
    );
    // Segment 1's base is the robot's: the anchor changes nothing there.
    let paper = run_scenario(&scene("multi-seg1-seg2"), 0, s.seed).unwrap();
    assert_eq!(
        paper.results.segments[0].localization,
        r.results.segments[0].localization
    );
}

#[test]
fn stop_segment_freezes_the_command_of_the_segment_that_detected() {
    let mut s = scene("single-seg3");
    s.reaction = Reaction::StopSegment;
    let r = run_scenario(&s, 0, s.seed).unwrap();
    let detected = r.results.segments[2].detected_at_s.unwrap();
    // After the detection segment 3's commanded ψ stops changing; segment 2's keeps moving.
    let after: Vec<_> = r.mu[2]
        .iter()
        .filter(|m| m.step.t_s > detected + 0.1)
        .collect();
    assert!(after.len() > 10);
    assert!(after
        .iter()
        .all(|m| m.psi_dot.theta_l_dot == 0.0 && m.psi_dot.delta_dot == 0.0));
    assert!(after.windows(2).all(|w| w[0].psi == w[1].psi));
    let seg2_after = r.mu[1]
        .iter()
        .find(|m| m.step.t_s > detected + 0.1)
        .unwrap();
    assert!(seg2_after.psi_dot.theta_l_dot != 0.0);
}

/// The CI regression: a change that slows detection past a bound, adds a false detection or
/// loses a true one fails here. Every scene of the catalogue with an `[expect]` block runs its
/// first trials (its own seeds 1, 2, …); `cargo run --release -- check` runs them all, with every
/// trial the scenes name (about a minute).
#[test]
fn the_catalogue_meets_its_expectations() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes");
    let entries = axode::scenario::Catalogue::Dir(dir.into())
        .entries()
        .unwrap();
    let mut checked = 0;
    for entry in &entries {
        let name = &entry.name;
        let s = scene(name);
        if s.expect == axode::scenario::Expect::default() {
            continue;
        }
        // Free motion has the most to lose (a false detection anywhere): more seeds.
        let trials = if name == "free-motion" { 4 } else { 2 }.min(s.trials);
        let methods = check_methods(&s);
        for i in 0..trials {
            let r = run_methods(&s, &methods, i, trial_seed(s.seed, i), &mut NoObserver).unwrap();
            let v = check_trial(&s, &r);
            assert!(v.passed, "{name} trial {i}: {:?}", v.failures);
        }
        checked += 1;
    }
    // Every scene but the studies without expectations: noisy-axode, desectbot-contact, the
    // DESectBot scenes that report tracking or decoupling (docs/scenarios.md).
    let studies = [
        "desectbot-contact",
        "desectbot-decoupling",
        "desectbot-semicircle",
        "desectbot-square",
        "noisy-axode",
    ];
    let unchecked: Vec<&str> = entries
        .iter()
        .map(|e| e.name.as_str())
        .filter(|n| scene(n).expect == axode::scenario::Expect::default())
        .collect();
    assert_eq!(unchecked, studies, "{entries:?}");
    assert_eq!(checked, entries.len() - studies.len());
}

/// The bounds are the worst latency over 30 seeds plus 0.25 s, so a detector only half a second
/// slower than today's (Q = 1.0 s instead of 0.5 s) must already miss them, not just one slowed
/// to seconds.
#[test]
fn a_detector_half_a_second_slower_misses_the_single_contact_bounds() {
    for name in ["single-seg1", "single-seg2", "single-seg3"] {
        let mut s = scene(name);
        let methods = check_methods(&s);
        let r = run_methods(&s, &methods, 0, s.seed, &mut NoObserver).unwrap();
        assert!(check_trial(&s, &r).passed, "{name} passes as it is");
        s.pipeline.window_q_s = Some(1.0);
        let r = run_methods(&s, &methods, 0, s.seed, &mut NoObserver).unwrap();
        let v = check_trial(&s, &r);
        assert!(
            !v.passed,
            "{name}: Q = 1.0 s still passes: {:?}",
            r.latency_s
        );
    }
}

#[test]
fn the_cli_lists_runs_and_checks() {
    let bin = env!("CARGO_BIN_EXE_axode");
    let scenes = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes");
    let out = Command::new(bin)
        .args(["list", "--scenes", scenes])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("free-motion") && text.contains("single-seg3"),
        "{text}"
    );
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("r.json");
    let out = Command::new(bin)
        .args([
            "run",
            "single-seg3",
            "--scenes",
            scenes,
            "--seed",
            "2",
            "--trials",
            "1",
            "--json",
        ])
        .arg(&json)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text} {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("first true contact") && text.contains("latency"),
        "{text}"
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(doc["seed"], 2);
    assert_eq!(doc["ground_truth"][0]["segment"], 3);
    assert!(dir.path().join("single-seg3-trial0-mu.csv").exists());
    // A deliberately slowed detector (Q = 3 s) misses its latency bound: check exits non-zero.
    let slow = dir.path().join("slow.toml");
    let text = std::fs::read_to_string(format!("{scenes}/single-seg3.toml"))
        .unwrap()
        .replace(
            "robot = \"robots/bajo2012.toml\"",
            &format!("robot = \"{scenes}/robots/bajo2012.toml\""),
        )
        .replace("[sensors]", "[pipeline]\nwindow_q_s = 3.0\n\n[sensors]")
        .replace("trials = 10", "trials = 1");
    std::fs::write(&slow, text).unwrap();
    let out = Command::new(bin).arg("check").arg(&slow).output().unwrap();
    assert!(
        !out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("MISS"));
}

#[test]
fn the_shipped_catalogue_runs_from_any_directory() {
    // From a directory with no scenes/, the scenes built into the binary are used; the results
    // match a run from the checkout's own scenes/ (the robot file is named alike).
    let bin = env!("CARGO_BIN_EXE_axode");
    let elsewhere = tempfile::tempdir().unwrap();
    let run = |extra: &[&str], json: &std::path::Path| {
        let out = Command::new(bin)
            .current_dir(elsewhere.path())
            .env_remove("AXODE_SCENES")
            .args(["run", "single-seg1", "--trials", "1", "--json"])
            .arg(json)
            .args(extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read_to_string(json).unwrap()
    };
    let embedded = run(&[], &elsewhere.path().join("a.json"));
    let checkout = Command::new(bin)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "run",
            "single-seg1",
            "--trials",
            "1",
            "--scenes",
            "scenes",
            "--json",
        ])
        .arg(elsewhere.path().join("b.json"))
        .output()
        .unwrap();
    assert!(checkout.status.success());
    let from_dir = std::fs::read_to_string(elsewhere.path().join("b.json")).unwrap();
    assert_eq!(
        embedded, from_dir,
        "embedded and checkout scenes give the same bytes"
    );

    let out = Command::new(bin)
        .current_dir(elsewhere.path())
        .env_remove("AXODE_SCENES")
        .arg("list")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("embedded in the binary"), "{text}");
    assert!(
        text.contains("[embedded:scenes/single-seg2.toml]"),
        "{text}"
    );
    // An output that cannot be written is refused before the trial runs.
    let out = Command::new(bin)
        .current_dir(elsewhere.path())
        .args(["run", "single-seg1", "--json", "no/such/dir/r.json"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("no/such/dir/r.json"),
        "{err}"
    );
    assert!(!String::from_utf8_lossy(&out.stdout).contains("first true contact"));
}

/// A method's own bound catches a slower configuration: smd-cusum with a threshold ten times its
/// own, kastner with a level a hundred times its own, or kastner-staged choosing the segment a
/// second after its alarm instead of 75 ms, passes single-seg1's paper bounds but misses its own.
#[test]
fn a_methods_own_latency_bound_catches_a_slower_configuration() {
    let s = scene("single-seg1");
    let methods = check_methods(&s);
    assert_eq!(
        methods.len(),
        4,
        "single-seg1 expects smd-cusum, kastner and kastner-staged beside the paper"
    );
    let r = run_methods(&s, &methods, 0, s.seed, &mut NoObserver).unwrap();
    assert!(
        check_trial(&s, &r).passed,
        "{:?}",
        check_trial(&s, &r).failures
    );
    for (name, slower) in [
        ("smd-cusum", "smd-cusum:h=400"),
        ("kastner", "kastner:level=300"),
        ("kastner-staged", "kastner-staged:change_delay_s=1"),
    ] {
        let mut t = s.clone();
        let i = t
            .expect
            .methods
            .iter()
            .position(|m| m.label == name)
            .unwrap_or_else(|| panic!("single-seg1 expects {name}"));
        t.expect.methods[i].label = slower.to_string();
        let r = run_methods(&t, &check_methods(&t), 0, t.seed, &mut NoObserver).unwrap();
        let v = check_trial(&t, &r);
        let prefix = format!("{slower}: ");
        assert!(
            !v.passed && v.failures.iter().all(|f| f.starts_with(&prefix)),
            "{:?}",
            v.failures
        );
    }
}

/// A trial whose physics diverges stops with an error naming the scenario, the time on its
/// clock, the disk and the cause, and `axode run` exits non-zero without writing results. A
/// ball of 12 mm around segment 2's disk 4 of the straight robot holds that disk 13.75 mm
/// deep, past its 8 mm bound, at the first step.
#[test]
fn a_diverging_trial_stops_axode_run_with_the_scenario_time_disk_and_cause() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("ball.toml");
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/robots/bajo2012.toml");
    std::fs::write(
        &scene,
        format!(
            r#"description = "a ball around a disk of the straight robot"
robot = "{robot}"
duration_s = 0.5
seed = 1
trials = 1
reaction = "none"

[trajectory]
kind = "quintic"
psi_start_deg = [90, 0, 90, 0, 90, 0]
psi_end_deg = [90, 0, 90, 0, 90, 0]
t_start_s = 0.0
duration_s = 0.5

[[obstacle]]
name = "ball"
kind = "sphere"
center_mm = [0, 0, 78.571]
radius_mm = 12.0
"#
        ),
    )
    .unwrap();
    let json = dir.path().join("r.json");
    let out = Command::new(env!("CARGO_BIN_EXE_axode"))
        .arg("run")
        .arg(&scene)
        .args(["--trials", "1", "--json"])
        .arg(&json)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(
        lines[0].starts_with("axode: error: scenario ball: t = 0.0100 s: segment 2 disk 4: ")
            && lines[0].contains("diverged")
            && lines[0].contains("penetrates obstacle ball"),
        "{stderr}"
    );
    assert!(!json.exists());
}

/// Sets the stop flag once the run reaches `at_s` (what the binary's Ctrl-C handler does).
struct StopAt<'a> {
    at_s: f64,
    flag: &'a std::sync::atomic::AtomicBool,
}

impl RunObserver for StopAt<'_> {
    fn physics_step(&mut self, snap: &axode::sim::Snapshot) {
        if snap.t_s >= self.at_s {
            self.flag.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    }
}

#[test]
fn a_stopped_run_ends_where_it_is_with_what_it_saw_marked_incomplete() {
    use axode::results::{trials_json, trials_json_marked};
    use axode::run::{run_methods_until, run_trials_until};
    use std::sync::atomic::AtomicBool;
    let s = scene("single-seg3");
    let whole = run_scenario(&s, 0, s.seed).unwrap();
    assert!(!whole.incomplete);
    assert!(!trials_json(std::slice::from_ref(&whole)).contains("incomplete"));

    // Stopped while running: the samples up to then, scored as they stand.
    let flag = AtomicBool::new(false);
    let mut stop = StopAt {
        at_s: 1.0,
        flag: &flag,
    };
    let cut = run_methods_until(&s, &[], 0, s.seed, &mut stop, &flag).unwrap();
    assert!(cut.incomplete);
    assert!(
        cut.results.source.samples > 0 && cut.results.source.samples < whole.results.source.samples,
        "{} of {} samples",
        cut.results.source.samples,
        whole.results.source.samples
    );
    let doc: serde_json::Value =
        serde_json::from_str(&trials_json(std::slice::from_ref(&cut))).unwrap();
    assert_eq!(doc["incomplete"], true, "{doc}");

    // Stopped before: the trials not started are left out, the document says incomplete.
    let stopped = AtomicBool::new(true);
    let none = run_trials_until(&s, &[], s.seed, 0..3, false, &stopped).unwrap();
    assert!(none.is_empty());
    // Stopped in its pre-roll (a fine step makes it minutes long): it ends there, and the cut
    // pre-roll is not what the next trial starts from.
    axode::run::forget_preroll();
    let early = run_methods_until(&s, &[], 0, s.seed, &mut NoObserver, &stopped).unwrap();
    assert!(early.incomplete && early.results.source.samples == 0);
    let again = run_scenario(&s, 0, s.seed).unwrap();
    assert_eq!(
        serde_json::to_string(&again).unwrap(),
        serde_json::to_string(&whole).unwrap()
    );
    let doc: serde_json::Value =
        serde_json::from_str(&trials_json_marked(&[whole.clone(), whole], true)).unwrap();
    assert_eq!(doc["incomplete"], true);
}

#[test]
fn a_scene_asking_more_than_a_day_is_refused_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(format!(
        "{}/scenes/free-motion.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(
        "robot = \"robots/",
        &format!("robot = \"{}/scenes/robots/", env!("CARGO_MANIFEST_DIR")),
    )
    .replacen("duration_s = 7.0", "duration_s = 1e308", 1);
    let path = dir.path().join("forever.toml");
    std::fs::write(&path, text).unwrap();
    let msg = Scenario::load(&path).unwrap_err().to_string();
    assert!(
        msg.contains("forever.toml:3") && msg.contains("duration_s") && msg.contains("86400"),
        "{msg}"
    );
}

#[test]
fn an_unwritable_output_fails_before_the_run_starts() {
    let bin = env!("CARGO_BIN_EXE_axode");
    let scenes = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes");
    let dir = tempfile::tempdir().unwrap();
    // A file where the output directory should be: nothing can be made under it.
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, "").unwrap();
    for args in [
        vec!["run", "free-motion", "--trials", "1", "--out"],
        vec!["run", "free-motion", "--trials", "1", "--json"],
    ] {
        let started = std::time::Instant::now();
        let out = Command::new(bin)
            .args(&args)
            .arg(blocker.join("sub/out"))
            .args(["--scenes", scenes])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(!out.status.success(), "{args:?}: {stdout}");
        assert!(
            err.contains("cannot write") && err.contains("blocker/sub"),
            "{args:?}: {err}"
        );
        assert!(
            !stdout.contains("scenario free-motion"),
            "{args:?}: refused only after starting: {stdout}"
        );
        assert!(started.elapsed().as_secs() < 30);
    }
}
