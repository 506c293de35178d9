//! Method plug-ins end to end: `axode methods` lists the registry, `MethodConfig::parse` gives
//! one canonical label per configuration and refuses what is not one, the `paper` method is the
//! scene's default pipeline, its ε override reaches every segment, the example `pose-residual`
//! detects a rod and stays quiet in free motion, and several methods in one run (or replay)
//! watch the same samples.

use axode::method::{MethodConfig, MethodError, ParamValue, METHODS};
use axode::observe::NoObserver;
use axode::pipeline::{Pipeline, PipelineConfig, PipelineError};
use axode::replay::read_log;
use axode::robot::Robot;
use axode::run::{
    run_methods, run_stream_observed, run_stream_until, StreamRun, StreamSource, TrialResult,
};
use axode::scenario::{Catalogue, Scenario};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const ROBOT: &str = "scenes/robots/bajo2012.toml";
const LOG: &str = "scenes/logs/bajo2012-seg2-disk4.csv";

/// `axode ARGS` run from the repository root, with the embedded scene catalogue.
fn axode(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_axode"))
        .current_dir(ROOT)
        .env_remove("AXODE_SCENES")
        .args(args)
        .output()
        .expect("the axode binary runs")
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `axode ARGS`, which must succeed.
fn axode_ok(args: &[&str]) -> Output {
    let out = axode(args);
    assert!(
        out.status.success(),
        "axode {args:?} failed:\n{}\n{}",
        stdout(&out),
        stderr(&out)
    );
    out
}

fn s(p: &Path) -> &str {
    p.to_str().expect("temp paths are UTF-8")
}

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn robot() -> Robot {
    Robot::load(&Path::new(ROOT).join(ROBOT)).unwrap()
}

fn scene(name: &str) -> Scenario {
    Catalogue::Embedded.load(name).unwrap()
}

fn parse(text: &str) -> MethodConfig {
    MethodConfig::parse(text).unwrap_or_else(|e| panic!("{text:?}: {e}"))
}

fn parse_err(text: &str) -> MethodError {
    match MethodConfig::parse(text) {
        Ok(m) => panic!("{text:?} parsed as {}", m.label()),
        Err(e) => e,
    }
}

/// `Pipeline::of_method` on the bajo2012 robot with the default base, which must fail.
fn build_err(method: &MethodConfig) -> PipelineError {
    match Pipeline::of_method(&robot(), method, &PipelineConfig::default()) {
        Ok(_) => panic!("{} built", method.label()),
        Err(e) => e,
    }
}

/// The example log replayed by `methods` (in-process).
fn replay(methods: &[MethodConfig]) -> StreamRun {
    let robot = robot();
    let log = read_log(&Path::new(ROOT).join(LOG), robot.n_segments()).unwrap();
    let source = StreamSource {
        robot_file: ROBOT.to_string(),
        log_file: Some(LOG.to_string()),
        dropouts: log.dropouts,
    };
    run_stream_observed(
        &robot,
        &log.samples,
        &PipelineConfig::default(),
        methods,
        source,
        |_| {},
        &mut NoObserver,
    )
    .unwrap()
}

/// Sets its flag once it has seen `after` samples go through the first method (as Ctrl-C would).
struct StopAfter<'a> {
    after: usize,
    seen: usize,
    flag: &'a std::sync::atomic::AtomicBool,
}

impl axode::observe::RunObserver for StopAfter<'_> {
    fn pipeline_step(
        &mut self,
        _sample: &axode::sample::Sample,
        _records: &[(usize, axode::pipeline::SmdRecord)],
    ) {
        self.seen += 1;
        if self.seen == self.after {
            self.flag.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    }
}

#[test]
fn a_stopped_replay_scores_the_samples_it_saw_and_says_incomplete() {
    let whole = replay(&[]);
    assert!(!whole.incomplete);
    assert!(!whole.to_json().contains("incomplete"));

    let robot = robot();
    let log = read_log(&Path::new(ROOT).join(LOG), robot.n_segments()).unwrap();
    let flag = std::sync::atomic::AtomicBool::new(false);
    let mut stop = StopAfter {
        after: 100,
        seen: 0,
        flag: &flag,
    };
    let source = StreamSource {
        robot_file: ROBOT.to_string(),
        log_file: Some(LOG.to_string()),
        dropouts: log.dropouts,
    };
    let cut = run_stream_until(
        &robot,
        &log.samples,
        &PipelineConfig::default(),
        &[],
        source,
        |_| {},
        &mut stop,
        &flag,
    )
    .unwrap();
    assert!(cut.incomplete);
    assert_eq!(cut.results.source.samples, 100, "stopped before sample 101");
    assert!(log.samples.len() > 100);
    let doc: Value = serde_json::from_str(&cut.to_json()).unwrap();
    assert_eq!(doc["incomplete"], true, "{doc}");
    // What it saw is scored as the whole pass scored it up to then: the same records.
    for k in 1..=robot.n_segments() {
        let (a, b) = (
            cut.pipeline.records(k).since(0),
            whole.pipeline.records(k).since(0),
        );
        assert!(!a.is_empty() && a.len() < b.len(), "segment {k}");
        assert!(a == &b[..a.len()], "segment {k}: the records differ");
    }
}

fn one_trial(name: &str, methods: &[MethodConfig], seed: u64) -> TrialResult {
    run_methods(&scene(name), methods, 0, seed, &mut NoObserver).unwrap()
}

#[test]
fn axode_methods_lists_every_method_with_every_parameter_and_default() {
    let out = axode_ok(&["methods"]);
    let text = stdout(&out);
    let names: Vec<&str> = METHODS.iter().map(|m| m.name).collect();
    assert!(names.contains(&"paper") && names.contains(&"pose-residual"));
    for m in METHODS {
        let head = text
            .lines()
            .position(|l| l.starts_with(&format!("{}  ", m.name)))
            .unwrap_or_else(|| panic!("no line for method {}:\n{text}", m.name));
        if let Some(t) = m.threshold {
            assert!(
                text.contains(&format!("threshold (swept for ROC curves): {t}")),
                "{}: threshold {t} not listed:\n{text}",
                m.name
            );
        }
        // Each parameter on its own line after the method's, with its default and its values.
        let lines: Vec<&str> = text.lines().skip(head + 1).collect();
        for p in m.params {
            let line = lines
                .iter()
                .find(|l| l.trim_start().starts_with(&format!("{} ", p.name)))
                .unwrap_or_else(|| panic!("{}: parameter {} not listed:\n{text}", m.name, p.name));
            assert!(
                line.contains(&format!("[default: {}]", p.default)),
                "{}.{}: default {:?} not on its line {line:?}",
                m.name,
                p.name,
                p.default
            );
            assert!(line.contains(&p.describe_kind()), "{line:?}");
        }
    }
}

#[test]
fn a_configuration_has_one_canonical_label() {
    let m = parse("paper:q_s=0.25,epsilon_mm=8.0");
    assert_eq!(m.label(), "paper:epsilon_mm=8,q_s=0.25");
    // Every way of writing it gives the same label, and the same configuration.
    for text in [
        "paper:epsilon_mm=8,q_s=0.25",
        " PAPER : q_s = .25 , epsilon_mm = 8.000 ",
        "Paper:epsilon_mm=8e0,q_s=2.5e-1",
    ] {
        let other = parse(text);
        assert_eq!(other.label(), m.label(), "{text:?}");
        assert_eq!(other, m, "{text:?}");
    }
    assert_eq!(parse("paper").label(), "paper");
    assert_eq!(parse("paper:").label(), "paper");
    assert_eq!(parse("pose-residual").label(), "pose-residual");
    assert_eq!(
        parse("pose-residual:hold_s=0.2,threshold_mm=4").label(),
        "pose-residual:threshold_mm=4,hold_s=0.2"
    );
    assert_eq!(
        parse("paper:aggregate=MEDIAN,centred=true,estimator=savitzky-golay,order=3").label(),
        "paper:estimator=savitzky-golay,order=3,centred=true,aggregate=median"
    );
    // The id a results document carries.
    let id = m.id();
    assert_eq!(id.name, "paper");
    assert_eq!(id.label, "paper:epsilon_mm=8,q_s=0.25");
    assert_eq!(
        Value::Object(id.params),
        serde_json::json!({"epsilon_mm": [8.0], "q_s": 0.25})
    );
}

#[test]
fn a_per_segment_parameter_takes_one_value_or_one_per_segment() {
    let m = parse("paper:epsilon_mm=8/10/10");
    assert_eq!(m.label(), "paper:epsilon_mm=8/10/10");
    assert_eq!(
        m.params.get("epsilon_mm"),
        Some(&ParamValue::FloatList(vec![8.0, 10.0, 10.0]))
    );
    assert_eq!(
        parse("paper:epsilon_mm=9").params.f64_list("epsilon_mm"),
        Some(&[9.0][..])
    );
    assert_eq!(
        parse("paper:zeta_deg_s=0/1.5/2").label(),
        "paper:zeta_deg_s=0/1.5/2"
    );
    // One value out of range refuses the list.
    assert!(matches!(
        parse_err("paper:epsilon_mm=8/-1/10"),
        MethodError::BadValue { .. }
    ));
    assert!(matches!(
        parse_err("paper:epsilon_mm=8//10"),
        MethodError::BadValue { .. }
    ));
}

#[test]
fn an_unknown_method_is_refused_naming_the_known_ones() {
    let e = parse_err("nosuch:q_s=1");
    assert!(matches!(&e, MethodError::UnknownMethod { name, .. } if name == "nosuch"));
    let msg = e.to_string();
    assert!(msg.contains("\"nosuch\""), "{msg}");
    for m in METHODS {
        assert!(msg.contains(m.name), "{msg} does not list {}", m.name);
    }
}

#[test]
fn unknown_and_repeated_parameters_are_refused() {
    let e = parse_err("paper:q_s=0.2,bogus=1");
    assert!(matches!(&e, MethodError::UnknownParam { key, .. } if key == "bogus"));
    let msg = e.to_string();
    assert!(msg.contains("\"bogus\""), "{msg}");
    for p in METHODS[0].params {
        assert!(msg.contains(p.name), "{msg} does not list {}", p.name);
    }
    // A parameter of another method is unknown here.
    assert!(matches!(
        parse_err("paper:threshold_mm=6"),
        MethodError::UnknownParam { .. }
    ));

    let e = parse_err("paper:q_s=0.2,epsilon_mm=8,q_s=0.3");
    assert!(matches!(&e, MethodError::DuplicateParam { key, .. } if key == "q_s"));
    assert!(e.to_string().contains("q_s given twice"), "{e}");
    // The same value twice is still twice.
    assert!(matches!(
        parse_err("pose-residual:hold_s=0.1,hold_s=0.1"),
        MethodError::DuplicateParam { .. }
    ));
}

#[test]
fn values_out_of_range_are_refused_with_what_is_expected() {
    for (text, key, expected) in [
        ("paper:q_s=-1", "q_s", "a number ≥ 0"),
        ("paper:q_s=nan", "q_s", "a number ≥ 0"),
        ("paper:q_s=inf", "q_s", "a number ≥ 0"),
        ("paper:q_s=abc", "q_s", "a number ≥ 0"),
        ("paper:epsilon_mm=0", "epsilon_mm", "a number > 0"),
        ("paper:window_s=-0.6", "window_s", "a number > 0"),
        ("paper:order=0", "order", "a whole number 1..=4"),
        ("paper:order=5", "order", "a whole number 1..=4"),
        ("paper:order=2.5", "order", "a whole number 1..=4"),
        ("paper:centred=yes", "centred", "true or false"),
        (
            "paper:estimator=kalman",
            "estimator",
            "savitzky-golay | difference",
        ),
        ("paper:aggregate=max", "aggregate", "mean | median"),
        (
            "pose-residual:threshold_mm=0",
            "threshold_mm",
            "a number > 0",
        ),
        ("pose-residual:hold_s=-0.1", "hold_s", "a number ≥ 0"),
        // Above the range: values no experiment uses, which ran for minutes or without end.
        ("paper:window_s=61", "window_s", "a number > 0 and ≤ 60"),
        ("beam:evidence_s=1e308", "evidence_s", "≤ 60"),
        ("beam:force_n=1001", "force_n", "≤ 100"),
        (
            "beam:angle_deg=1e-9",
            "angle_deg",
            "a number ≥ 0.001 and ≤ 90",
        ),
        ("beam:angle_deg=0.2/1e-9/0.5", "angle_deg", "≥ 0.001"),
        (
            "kastner-staged:stiffness_scale=0.05",
            "stiffness_scale",
            "≥ 0.1",
        ),
        ("kastner:stiffness_scale=11", "stiffness_scale", "≤ 10"),
    ] {
        let e = parse_err(text);
        assert!(
            matches!(&e, MethodError::BadValue { key: k, .. } if k == key),
            "{text:?}: {e:?}"
        );
        let msg = e.to_string();
        assert!(msg.contains(expected), "{text:?}: {msg}");
    }
    // The bounds themselves are in range.
    parse("paper:q_s=0,order=1,zeta_deg_s=0");
    parse("paper:order=4");
    parse("pose-residual:hold_s=0");
    parse("paper:window_s=60,localization_window_s=60");
    parse("beam:angle_deg=0.001/90/0.001,force_n=100,evidence_s=60");
}

/// Every number a method takes is bounded above as well as below, and each default written as
/// a number lies in its range: a probe of absurd values finds an error, never a run of minutes.
#[test]
fn every_number_a_method_takes_is_bounded_and_its_default_is_in_range() {
    for info in METHODS {
        for spec in info.params {
            let (axode::method::ParamKind::Float(bound)
            | axode::method::ParamKind::FloatPerSegment(bound)) = spec.kind
            else {
                continue;
            };
            let name = format!("{}:{}", info.name, spec.name);
            assert!(!bound.admits(f64::MAX), "{name} admits f64::MAX");
            assert!(!bound.admits(-f64::MAX), "{name} admits -f64::MAX");
            let numbers: Option<Vec<f64>> = spec
                .default
                .split('/')
                .map(|s| s.trim().parse().ok())
                .collect();
            if let Some(numbers) = numbers {
                for x in numbers {
                    assert!(bound.admits(x), "{name}'s default {x} is outside its range");
                }
                parse(&format!("{}:{}={}", info.name, spec.name, spec.default));
            }
        }
    }
}

#[test]
fn malformed_text_is_a_syntax_error() {
    for text in [
        "paper:q_s",
        ":x=1",
        "",
        "  ",
        ":",
        "paper:=1",
        "paper:q_s=",
        "paper:q_s=0.2,",
        "paper:q_s=0.2,,epsilon_mm=8",
    ] {
        let e = parse_err(text);
        assert!(matches!(&e, MethodError::Syntax { .. }), "{text:?}: {e:?}");
        assert!(
            e.to_string().contains("expected NAME or NAME:key=value"),
            "{e}"
        );
    }
}

#[test]
fn difference_with_a_savitzky_golay_parameter_is_refused_when_the_pipeline_is_built() {
    let robot = robot();
    let base = PipelineConfig::default();
    for sg in [
        "window_s=0.5",
        "order=3",
        "centred=true",
        "localization_window_s=0.3",
    ] {
        let m = parse(&format!("paper:estimator=difference,{sg}"));
        let e = build_err(&m);
        let key = sg.split('=').next().unwrap();
        match &e {
            PipelineError::Method(MethodError::Invalid { method, message }) => {
                assert_eq!(method, "paper");
                assert!(message.contains(key), "{message}");
            }
            other => panic!(
                "{}: expected MethodError::Invalid, got {other:?}",
                m.label()
            ),
        }
    }
    // Alone, backward differences build (and leave the localization window unset).
    let p = Pipeline::of_method(&robot, &parse("paper:estimator=difference"), &base).unwrap();
    assert_eq!(p.config().unwrap().localization_window_s, None);
}

#[test]
fn the_paper_method_without_parameters_is_the_scenes_default_pipeline() {
    let s = scene("single-seg1");
    let default = one_trial("single-seg1", &[], s.seed);
    let paper = one_trial("single-seg1", &[parse("paper")], s.seed);
    let results = |r: &TrialResult| serde_json::to_value(&r.results).unwrap();
    assert_eq!(results(&default), results(&paper));
    assert_eq!(default.ground_truth, paper.ground_truth);
    assert_eq!(default.latency_s, paper.latency_s);
    // It detected the rod at all (the comparison is not of two empty documents).
    assert!(default.results.segments[0].detected);
    assert!(default.results.segments[0].localization.is_some());
    // Named, its document is also in `methods`; the default run has none.
    assert!(default.methods.is_empty());
    assert_eq!(paper.methods.len(), 1);
    assert_eq!(
        serde_json::to_value(&paper.methods[0].results).unwrap(),
        results(&paper)
    );
}

#[test]
fn epsilon_mm_sets_epsilon_on_every_segment_or_per_segment() {
    let robot = robot();
    let file: Vec<f64> = robot
        .segments
        .iter()
        .map(|s| s.detection.epsilon_m)
        .collect();
    let run = replay(&[
        parse("paper"),
        parse("paper:epsilon_mm=9"),
        parse("paper:epsilon_mm=7/11/13"),
    ]);
    assert_eq!(run.methods.len(), 3);
    let eps = |i: usize| -> Vec<f64> {
        run.methods[i]
            .segments
            .iter()
            .map(|s| s.epsilon_m.expect("the paper's detector has a threshold"))
            .collect()
    };
    let close = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    };
    assert_eq!(eps(0), file, "without epsilon_mm, the robot file's ε_k");
    assert!(close(&eps(1), &[0.009; 3]), "{:?}", eps(1));
    assert!(close(&eps(2), &[0.007, 0.011, 0.013]), "{:?}", eps(2));
    assert_ne!(eps(1), file);
    // The pipeline the document reports carries the override too.
    let reported = run.methods[2].pipeline.as_ref().unwrap();
    assert!(close(
        reported.config.epsilon_m.as_deref().unwrap(),
        &[0.007, 0.011, 0.013]
    ));
    assert_eq!(run.methods[2].method.label, "paper:epsilon_mm=7/11/13");
}

/// `beam`'s per-segment scales follow the same rule as `paper`'s overrides: one value for all,
/// or one per segment; any other count is refused, not cut or stretched to fit.
#[test]
fn beam_scales_with_the_wrong_count_are_refused_naming_the_count() {
    for text in ["beam:position_mm=0.2/0.5", "beam:normal_span_s=0.5/0.5/1/1"] {
        let e = build_err(&parse(text));
        assert!(
            matches!(e, PipelineError::PerSegmentCount { segments: 3, .. }),
            "{text}: {e:?}"
        );
    }
}

#[test]
fn epsilon_mm_with_the_wrong_count_is_refused_naming_the_count() {
    let m = parse("paper:epsilon_mm=8/10");
    let e = build_err(&m);
    assert!(
        matches!(
            e,
            PipelineError::PerSegmentCount {
                given: 2,
                segments: 3,
                ..
            }
        ),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("2 values") && msg.contains("3 segments"),
        "{msg}"
    );
    let m4 = parse("paper:zeta_deg_s=1/1/1/1");
    let msg = build_err(&m4).to_string();
    assert!(
        msg.contains("4 values") && msg.contains("3 segments"),
        "{msg}"
    );
    // The command line says the same, before any output is written.
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("r.json");
    let out = axode(&[
        "replay",
        "--robot",
        ROBOT,
        "--log",
        LOG,
        "--method",
        "paper:epsilon_mm=8/10",
        "--json",
        s(&json),
    ]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("2 values") && err.contains("3 segments"),
        "{err}"
    );
    assert!(!json.exists());
}

#[test]
fn pose_residual_detects_the_rod_and_not_free_motion() {
    let m = parse("pose-residual");
    let rod = scene("single-seg1");
    let hit = one_trial("single-seg1", std::slice::from_ref(&m), rod.seed);
    let doc = &hit.methods[0];
    assert_eq!(doc.results.method.name, "pose-residual");
    let seg1 = &doc.results.segments[0];
    assert!(
        seg1.detected,
        "pose-residual missed the rod on single-seg1 (seed {}): max score {:?} m, threshold {:?} m",
        rod.seed, seg1.max_gated_smd_m, seg1.epsilon_m
    );
    let latency = doc
        .latency_s
        .iter()
        .find(|l| l.segment == 1)
        .expect("segment 1 was touched");
    assert!(
        latency.latency_s >= 0.0,
        "detected before the contact: {latency:?}"
    );
    assert!(
        doc.results.segments[1..].iter().all(|s| !s.detected),
        "{:?}",
        doc.results.segments
    );

    let free = scene("free-motion");
    let quiet = one_trial("free-motion", std::slice::from_ref(&m), free.seed);
    assert!(quiet.ground_truth.is_empty());
    for s in &quiet.methods[0].results.segments {
        assert!(
            !s.detected,
            "pose-residual false alarm in free-motion (seed {}): segment {} at {:?} s, max score \
             {:?} m, threshold {:?} m",
            free.seed, s.segment, s.detected_at_s, s.max_gated_smd_m, s.epsilon_m
        );
    }
}

/// Every key of `part` holds the same value in `whole`.
fn assert_part_of(part: &Value, whole: &Value, what: &str) {
    let part = part.as_object().unwrap();
    assert!(!part.is_empty());
    for (k, v) in part {
        assert_eq!(whole.get(k), Some(v), "{what}: key {k}");
    }
}

#[test]
fn several_methods_in_one_run_see_the_same_samples() {
    let dir = tempfile::tempdir().unwrap();
    let both = dir.path().join("both.json");
    axode_ok(&[
        "run",
        "single-seg1",
        "--trials",
        "1",
        "--method",
        "paper",
        "--method",
        "paper:epsilon_mm=12",
        "--json",
        s(&both),
    ]);
    let doc = read_json(&both);
    let methods = doc["methods"].as_array().expect("methods");
    assert_eq!(methods.len(), 2);
    assert_eq!(methods[0]["segments"], doc["segments"]);
    assert_part_of(&methods[0], &doc, "methods[0] vs the top level");
    assert_eq!(methods[0]["method"]["label"], "paper");
    assert_eq!(methods[1]["method"]["label"], "paper:epsilon_mm=12");
    assert_eq!(
        methods[1]["method"]["params"],
        serde_json::json!({"epsilon_mm": [12.0]})
    );
    // The samples are the same: the same count, and the second method's ε on every segment.
    assert_eq!(methods[0]["source"], methods[1]["source"]);
    for seg in methods[1]["segments"].as_array().unwrap() {
        assert!((seg["epsilon_m"].as_f64().unwrap() - 0.012).abs() < 1e-12);
    }

    // The scene has no reaction: the second method alone sees the same samples and finds the
    // same.
    assert_eq!(
        scene("single-seg1").reaction,
        axode::scenario::Reaction::None
    );
    let alone = dir.path().join("alone.json");
    let seed = doc["seed"].to_string();
    axode_ok(&[
        "run",
        "single-seg1",
        "--trials",
        "1",
        "--seed",
        &seed,
        "--method",
        "paper:epsilon_mm=12",
        "--json",
        s(&alone),
    ]);
    let alone = read_json(&alone);
    let alone_methods = alone["methods"].as_array().unwrap();
    assert_eq!(alone_methods.len(), 1);
    assert_eq!(methods[1], alone_methods[0]);
    assert_eq!(doc["ground_truth"], alone["ground_truth"]);
}

#[test]
fn replay_runs_several_methods_on_one_log() {
    let dir = tempfile::tempdir().unwrap();
    let json: PathBuf = dir.path().join("replay.json");
    let out = axode_ok(&[
        "replay",
        "--robot",
        ROBOT,
        "--log",
        LOG,
        "--method",
        "paper",
        "--method",
        "pose-residual",
        "--json",
        s(&json),
    ]);
    let text = stdout(&out);
    assert!(text.contains("=== method paper"), "{text}");
    assert!(text.contains("=== method pose-residual"), "{text}");
    let doc = read_json(&json);
    let methods = doc["methods"].as_array().expect("methods");
    let names: Vec<&str> = methods
        .iter()
        .map(|m| m["method"]["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["paper", "pose-residual"]);
    assert_part_of(&methods[0], &doc, "methods[0] vs the top level");
    // The paper's document reports its pipeline; the example has none and localizes nothing.
    assert!(methods[0].get("pipeline").is_some());
    assert!(methods[1].get("pipeline").is_none());
    assert_eq!(methods[0]["source"], methods[1]["source"]);
    assert_eq!(methods[0]["source"]["log_file"], LOG);
    for seg in methods[1]["segments"].as_array().unwrap() {
        assert!(seg.get("localization").is_none(), "{seg}");
    }
    // The paper's method finds the log's contact (segment 2, disk 4) as it does alone.
    let seg2 = &methods[0]["segments"][1];
    assert_eq!(seg2["detected"], true, "{seg2}");
}

/// Both sequential tests detect a rod sooner than the paper's method and stay quiet in free
/// motion: smd-cusum on segment 1's rod, smd-glr (whose threshold misses most of segment 1's
/// rods, docs/methods.md) on segment 3's.
#[test]
fn the_sequential_tests_detect_a_rod_sooner_than_the_paper_and_not_free_motion() {
    for (name, method, k) in [
        ("single-seg1", "smd-cusum", 1),
        ("single-seg3", "smd-glr", 3),
    ] {
        let rod = scene(name);
        let hit = one_trial(name, &[parse("paper"), parse(method)], rod.seed);
        let latency = |i: usize| {
            hit.methods[i]
                .latency_s
                .iter()
                .find(|l| l.segment == k)
                .map(|l| l.latency_s)
        };
        let paper = latency(0).expect("paper detects");
        let t = latency(1).unwrap_or_else(|| panic!("{method} missed the rod on {name}"));
        assert!((0.0..paper).contains(&t), "{method} {t} s, paper {paper} s");
    }
    let free = scene("free-motion");
    let quiet = one_trial(
        "free-motion",
        &[parse("smd-cusum"), parse("smd-glr")],
        free.seed,
    );
    for m in &quiet.methods {
        assert!(
            m.results.segments.iter().all(|s| !s.detected),
            "{}: {:?}",
            m.results.method.label,
            m.results.segments
        );
    }
}

#[test]
fn smd_cusum_needs_a_calibration_of_the_robot_and_the_window() {
    let desectbot =
        Robot::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/robots/desectbot.toml"))
            .unwrap();
    for (robot, text) in [
        (&desectbot, "smd-cusum"),
        (&robot(), "smd-cusum:window_s=0.45"),
    ] {
        let err = Pipeline::of_method(robot, &parse(text), &PipelineConfig::default())
            .err()
            .unwrap_or_else(|| panic!("{text} built without a calibration"));
        assert!(
            err.to_string().contains("no free-motion calibration"),
            "{text}: {err}"
        );
    }
    let cal = axode::method::SmdCalibration::embedded("bajo2012", 0.3).expect("shipped");
    assert_eq!(cal.segments.len(), 3);
    for s in &cal.segments {
        // The bins hold free motion's μ: positive spreads, the first bin at the gate ζ.
        assert!(s.std_m.iter().all(|&x| x > 0.0), "{s:?}");
        assert_eq!(s.omega_edges_rad_s[0], 0.1);
        assert_eq!(s.at(0.0), (s.mean_m[0], s.std_m[0]));
        let last = s.mean_m.len() - 1;
        assert_eq!(s.at(10.0), (s.mean_m[last], s.std_m[last]));
    }
}

#[test]
fn tip_twist_sees_a_distal_contact_with_the_tip_sensor_alone_and_names_the_distal_segment() {
    // DESectBot as built: one sensor, at the tip. At twice the trajectory's speed a rod at
    // segment 2 moves the tip off its commanded twist well past the free-motion envelope
    // (20 of 20 report seeds, docs/methods.md); the paper's Algorithm 1 monitors nothing.
    let methods = [parse("tip-twist"), parse("paper")];
    let fast = axode::sweep::GridPoint::parse_assignments(&["speed=2".to_string()]).unwrap();
    let s = fast.apply(&scene("desectbot-rod-seg2")).unwrap();
    let r = run_methods(&s, &methods, 0, 1, &mut NoObserver).unwrap();
    let tip = &r.methods[0].results.segments;
    assert!(tip[1].detected, "segment 2: {tip:?}");
    assert!(!tip[0].detected, "the blame is the distal segment's");
    let contact_s = r.ground_truth[0].first_contact_s;
    assert!(tip[1].detected_at_s.unwrap() > contact_s);
    assert!(r.methods[1].results.segments.iter().all(|s| !s.monitored));
    // Without a calibration of the robot it refuses to build, naming the example to run.
    let err = Pipeline::of_method(&robot(), &parse("tip-twist"), &PipelineConfig::default())
        .err()
        .expect("bajo2012 is not calibrated for tip-twist");
    assert!(err.to_string().contains("calibrate_tip_twist"), "{err}");
}
