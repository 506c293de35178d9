//! End-to-end tests of the `axode` binary: `synth` writes a tracker log, `replay` reads it and
//! reports detection (Algorithm 1) and localization (Algorithm 2) as text and JSON; malformed
//! logs and robot files fail with messages that name the file, the line and the column.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ROBOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/robots/bajo2012.toml");

fn axode(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_axode"))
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

fn s(p: &Path) -> &str {
    p.to_str().expect("temp paths are UTF-8")
}

/// `axode synth --robot ROBOT --out <dir>/<name> <extra>`; panics unless it succeeds.
fn synth(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let out_path = dir.join(name);
    let mut args = vec!["synth", "--robot", ROBOT, "--out", s(&out_path)];
    args.extend_from_slice(extra);
    let out = axode(&args);
    assert!(
        out.status.success(),
        "synth {extra:?} failed: {}",
        stderr(&out)
    );
    assert!(
        stdout(&out).contains("wrote "),
        "synth stdout: {}",
        stdout(&out)
    );
    out_path
}

/// `axode replay --robot ROBOT --log LOG --json <log>.json <extra>`, without checking success.
fn replay_raw(log: &Path, json: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "replay",
        "--robot",
        ROBOT,
        "--log",
        s(log),
        "--json",
        s(json),
    ];
    args.extend_from_slice(extra);
    axode(&args)
}

/// A successful replay: (the results document, stdout).
fn replay(log: &Path, extra: &[&str]) -> (Value, String) {
    let tag: String = extra
        .join("_")
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect();
    let json = log.with_extension(format!("{tag}.json").trim_start_matches('.'));
    let out = replay_raw(log, &json, extra);
    assert!(
        out.status.success(),
        "replay {extra:?} of {} failed: {}",
        log.display(),
        stderr(&out)
    );
    let text = std::fs::read_to_string(&json).expect("replay writes the JSON file");
    let doc: Value = serde_json::from_str(&text).expect("the results document is JSON");
    (doc, stdout(&out))
}

/// Segment `k`'s row of the results document.
fn segment(doc: &Value, k: u64) -> &Value {
    let rows = doc["segments"].as_array().expect("segments is an array");
    assert_eq!(rows.len(), 3, "bajo2012 has 3 segments: {doc}");
    let row = rows
        .iter()
        .find(|r| r["segment"] == k)
        .unwrap_or_else(|| panic!("no row for segment {k}"));
    assert_eq!(row["monitored"], true, "segment {k} is monitored");
    row
}

fn detected(doc: &Value) -> Vec<u64> {
    doc["segments"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["detected"] == true)
        .map(|r| r["segment"].as_u64().unwrap())
        .collect()
}

fn disk(doc: &Value, k: u64) -> u64 {
    segment(doc, k)["localization"]["disk"]
        .as_u64()
        .unwrap_or_else(|| panic!("segment {k} has no localization: {doc}"))
}

/// The localized disk of segment `k` has the smallest score among the candidates.
fn assert_disk_is_minimum(doc: &Value, k: u64, key: &str) {
    let loc = &segment(doc, k)["localization"];
    let best = loc["disk"].as_u64().unwrap();
    let cands = loc["candidates"].as_array().unwrap();
    let score = |d: u64| {
        cands
            .iter()
            .find(|c| c["disk"] == d)
            .and_then(|c| c[key].as_f64())
            .unwrap()
    };
    let min = cands
        .iter()
        .filter_map(|c| c[key].as_f64())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(score(best), min, "disk {best} is not the minimum {key}");
}

/// A CSV log split into header and rows of cells (the logs synth writes quote nothing).
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(path: &Path) -> Self {
        let text = std::fs::read_to_string(path).unwrap();
        assert!(!text.contains('"'), "synth logs quote nothing");
        let mut lines = text.lines();
        let split = |l: &str| l.split(',').map(str::to_owned).collect::<Vec<_>>();
        let header = split(lines.next().unwrap());
        let rows: Vec<Vec<String>> = lines.map(split).collect();
        assert!(rows.iter().all(|r| r.len() == header.len()));
        assert!(rows.len() > 100, "a 7 s log at 40 Hz");
        Csv { header, rows }
    }

    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }

    fn write(&self, path: &Path) {
        let mut text = self.header.join(",");
        text.push('\n');
        for r in &self.rows {
            text.push_str(&r.join(","));
            text.push('\n');
        }
        std::fs::write(path, text).unwrap();
    }

    /// Keeps only the columns at `order`, in that order.
    fn select(&self, order: &[usize]) -> Self {
        Csv {
            header: order.iter().map(|&i| self.header[i].clone()).collect(),
            rows: self
                .rows
                .iter()
                .map(|r| order.iter().map(|&i| r[i].clone()).collect())
                .collect(),
        }
    }
}

/// Data row `i` (0-based) is file line `i + 2`: the header is line 1.
fn line_of_row(i: usize) -> usize {
    i + 2
}

// 1 ---------------------------------------------------------------------------------------------

#[test]
fn noise_free_contact_on_segment_2_is_detected_and_localized() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(
        dir.path(),
        "contact.csv",
        &["--contact", "2:4@3.0", "--rate-hz", "40"],
    );
    let json = dir.path().join("contact.json");
    let out = replay_raw(&log, &json, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(out.status.code(), Some(0));
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();

    assert_eq!(segment(&doc, 1)["detected"], false);
    assert_eq!(segment(&doc, 3)["detected"], false);
    let s2 = segment(&doc, 2);
    assert_eq!(s2["detected"], true);
    assert_eq!(disk(&doc, 2), 4);
    assert_disk_is_minimum(&doc, 2, "mean_smd_m");
    assert!(segment(&doc, 1).get("localization").is_none());
    assert!(segment(&doc, 3).get("localization").is_none());
    let at = s2["detected_at_s"].as_f64().unwrap();
    assert!(at > 3.0 && at <= 4.0, "detected at {at} s");
    let start = s2["window_start_s"].as_f64().unwrap();
    assert!(start >= 3.0 && start <= at, "window from {start} s");
    assert_eq!(doc["detection_order"], serde_json::json!([2]));
    assert_eq!(doc["reading"]["contacts"], serde_json::json!([2]));
    assert_eq!(doc["reading"]["text"], "one contact, at segment 2");
    assert_eq!(doc["source"]["dropouts"], 0);
    assert_eq!(doc["source"]["log_file"], s(&log));
    let period = doc["source"]["sample_period_s"].as_f64().unwrap();
    assert!((period - 0.025).abs() < 1e-9, "{period}");

    let text = stdout(&out);
    let lines: Vec<&str> = text.lines().collect();
    let i2 = lines
        .iter()
        .position(|l| l.starts_with("segment 2: DETECTED"))
        .unwrap_or_else(|| panic!("no DETECTED line for segment 2:\n{text}"));
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("segment 1: no detection")),
        "{text}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("segment 3: no detection")),
        "{text}"
    );
    assert!(!lines
        .iter()
        .any(|l| l.starts_with("segment 1: DETECTED") || l.starts_with("segment 3: DETECTED")));
    assert!(lines[i2 + 1].contains("localized at disk 4"), "{text}");
    let head: Vec<&str> = lines[i2 + 2].split_whitespace().collect();
    let row: Vec<&str> = lines[i2 + 3].split_whitespace().collect();
    assert_eq!(head[0], "disk", "{text}");
    assert_eq!(&row[..2], &["SMD", "[mm]"], "{text}");
    // head: "disk d0 … d7", row: "SMD [mm] v0 … v7".
    let heads = &head[1..];
    let cells = &row[2..];
    assert_eq!(heads.len(), 8, "d0..d7: {text}");
    assert_eq!(cells.len(), 8, "{text}");
    let marked: Vec<usize> = (0..cells.len())
        .filter(|&i| cells[i].starts_with('[') && cells[i].ends_with(']'))
        .collect();
    assert_eq!(marked.len(), 1, "exactly one minimum marked: {text}");
    assert_eq!(heads[marked[0]], "d4", "{text}");
    let values: Vec<f64> = cells
        .iter()
        .map(|c| c.trim_matches(['[', ']']).parse().unwrap())
        .collect();
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(values[marked[0]], min, "{text}");
    assert!(
        lines.contains(&"reading: one contact, at segment 2"),
        "{text}"
    );
    assert!(text.contains(&format!("results written to {}", s(&json))));
    assert!(stderr(&out).contains("segment 2: contact detected"));
}

// 2 ---------------------------------------------------------------------------------------------

#[test]
fn free_motion_with_jitter_detects_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(
        dir.path(),
        "free.csv",
        &["--jitter-mm", "0.03", "--jitter-deg", "0.03", "--seed", "5"],
    );
    let (doc, text) = replay(&log, &[]);
    assert_eq!(detected(&doc), Vec::<u64>::new(), "{text}");
    for k in 1..=3 {
        let row = segment(&doc, k);
        assert!(row.get("localization").is_none());
        let peak = row["max_gated_smd_m"].as_f64().unwrap();
        let eps = row["epsilon_m"].as_f64().unwrap();
        // The jitter does reach the estimator (μ well above the noise-free ~0.1 mm) …
        assert!(peak > 1e-3, "segment {k}: max μ {peak} m");
        // … but stays under ε_k.
        assert!(peak < eps, "segment {k}: max μ {peak} m ≥ ε {eps} m");
    }
    assert_eq!(doc["reading"]["text"], "no contact detected");
    assert!(text.contains("reading: no contact detected"), "{text}");
    assert!(!text.contains("DETECTED"), "{text}");
}

/// A log without any distortion-indicator column is replayed with a note that a metal object
/// brought near cannot be told from a contact (docs/methods.md, "Sensor faults"); one with a
/// column is not.
#[test]
fn a_log_without_indicators_says_what_the_guard_cannot_see() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "free.csv", &["--duration-s", "1"]);
    let json = dir.path().join("r.json");
    let note = "no distortion-indicator columns";
    let out = replay_raw(&log, &json, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains(note), "{}", stderr(&out));
    // The same log with sensor 1's indicator, at zero.
    let text = std::fs::read_to_string(&log).unwrap();
    let mut lines = text.lines();
    let mut with = format!("{},sensor1.indicator\n", lines.next().unwrap());
    for l in lines {
        with.push_str(&format!("{l},0\n"));
    }
    let log2 = dir.path().join("with.csv");
    std::fs::write(&log2, with).unwrap();
    let out = replay_raw(&log2, &json, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains(note), "{}", stderr(&out));
}

// 3 ---------------------------------------------------------------------------------------------

#[test]
fn jittered_contact_on_segment_1_is_detected_and_localized_near_disk_4() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(
        dir.path(),
        "jitter.csv",
        &[
            "--jitter-mm",
            "0.03",
            "--jitter-deg",
            "0.03",
            "--seed",
            "5",
            "--contact",
            "1:4@3.0",
        ],
    );
    let (doc, text) = replay(&log, &[]);
    assert_eq!(detected(&doc), vec![1], "{text}");
    let d = disk(&doc, 1);
    assert!((3..=5).contains(&d), "localized at disk {d}");
    let at = segment(&doc, 1)["detected_at_s"].as_f64().unwrap();
    assert!(at > 3.0 && at <= 4.0, "detected at {at} s");
    assert_eq!(doc["reading"]["contacts"], serde_json::json!([1]));
}

// 4 ---------------------------------------------------------------------------------------------

#[test]
fn same_seed_gives_identical_logs_and_results() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "--contact",
        "2:4@3.0",
        "--jitter-mm",
        "0.03",
        "--jitter-deg",
        "0.03",
        "--dropout",
        "0.02",
        "--seed",
        "11",
    ];
    let a = synth(dir.path(), "a.csv", &args);
    let b = synth(dir.path(), "b.csv", &args);
    let bytes_a = std::fs::read(&a).unwrap();
    assert_eq!(bytes_a, std::fs::read(&b).unwrap(), "same seed, same CSV");

    // The seed matters: another seed gives another log.
    let mut other = args.to_vec();
    *other.last_mut().unwrap() = "12";
    let c = synth(dir.path(), "c.csv", &other);
    assert_ne!(
        bytes_a,
        std::fs::read(&c).unwrap(),
        "another seed, same CSV"
    );

    let run = |json: &Path| {
        let out = replay_raw(&a, json, &[]);
        assert!(out.status.success(), "{}", stderr(&out));
        (std::fs::read(json).unwrap(), out.stdout)
    };
    let (json1, text1) = run(&dir.path().join("1.json"));
    let (json2, text2) = run(&dir.path().join("2.json"));
    assert_eq!(json1, json2, "same log, same JSON bytes");
    // The text report names no output path, so it is the same too.
    assert_eq!(
        String::from_utf8_lossy(&text1).replace("1.json", "N.json"),
        String::from_utf8_lossy(&text2).replace("2.json", "N.json")
    );

    // Replaying the copy gives the same document but for the log's name.
    let (mut doc_a, _) = replay(&a, &[]);
    let (mut doc_b, _) = replay(&b, &[]);
    doc_a["source"]["log_file"] = Value::Null;
    doc_b["source"]["log_file"] = Value::Null;
    assert_eq!(doc_a, doc_b);
}

// 5 ---------------------------------------------------------------------------------------------

#[test]
fn dropouts_are_survived_and_counted() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(
        dir.path(),
        "drop.csv",
        &["--contact", "2:4@3.0", "--dropout", "0.05", "--seed", "3"],
    );
    // Count the dropouts in the file: a dropout leaves all 7 cells of a sensor empty.
    let csv = Csv::read(&log);
    let mut expected = 0;
    for sensor in 0..=3 {
        let cols: Vec<usize> = ["x", "y", "z", "qw", "qx", "qy", "qz"]
            .iter()
            .map(|f| csv.col(&format!("sensor{sensor}.{f}")))
            .collect();
        for r in &csv.rows {
            let empty = cols.iter().filter(|&&c| r[c].is_empty()).count();
            assert!(empty == 0 || empty == 7, "a dropout empties all 7 cells");
            expected += usize::from(empty == 7);
        }
    }
    assert!(expected > 0, "a 5 % dropout rate drops something");

    let (doc, text) = replay(&log, &[]);
    let dropouts = doc["source"]["dropouts"].as_u64().unwrap();
    assert!(dropouts > 0);
    assert_eq!(dropouts as usize, expected);
    assert_eq!(
        doc["source"]["samples"].as_u64().unwrap() as usize,
        csv.rows.len()
    );
    assert!(
        text.contains(&format!("{dropouts} sensor dropouts")),
        "{text}"
    );
    assert_eq!(detected(&doc), vec![2], "{text}");
    let d = disk(&doc, 2);
    assert!((3..=5).contains(&d), "localized at disk {d}");
}

// 6 ---------------------------------------------------------------------------------------------

/// A noise-free log with a contact, as rows to break.
fn base_log(dir: &Path) -> Csv {
    Csv::read(&synth(dir, "base.csv", &["--contact", "2:4@3.0"]))
}

/// Writes `csv` to `<dir>/<name>`, replays it and returns stderr; asserts failure, that the file
/// is named and that nothing was written as results.
fn replay_fails(dir: &Path, name: &str, csv: &Csv) -> (PathBuf, String) {
    let path = dir.join(name);
    csv.write(&path);
    let json = dir.join(format!("{name}.json"));
    let out = replay_raw(&path, &json, &[]);
    let err = stderr(&out);
    assert!(
        !out.status.success(),
        "{name} was accepted: {}",
        stdout(&out)
    );
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains(s(&path)), "{name}: file not named: {err}");
    assert!(!json.exists(), "{name}: results written for a bad log");
    (path, err)
}

#[test]
fn missing_sensor_column_names_file_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let csv = base_log(dir.path());
    let drop = csv.col("sensor2.qw");
    let keep: Vec<usize> = (0..csv.header.len()).filter(|&i| i != drop).collect();
    let broken = csv.select(&keep);
    assert!(!broken.header.iter().any(|h| h == "sensor2.qw"));
    let (_, err) = replay_fails(dir.path(), "no_qw.csv", &broken);
    assert!(err.contains("sensor2.qw"), "{err}");
    assert!(err.contains("sensor 2"), "{err}");
}

#[test]
fn missing_commanded_column_names_file_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let csv = base_log(dir.path());
    let drop = csv.col("delta.2");
    let keep: Vec<usize> = (0..csv.header.len()).filter(|&i| i != drop).collect();
    let (path, err) = replay_fails(dir.path(), "no_delta2.csv", &csv.select(&keep));
    assert!(
        err.contains(&format!("{}: missing required column delta.2", s(&path))),
        "{err}"
    );
}

#[test]
fn non_increasing_time_names_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = base_log(dir.path());
    let t = csv.col("t");
    let row = 30;
    csv.rows[row][t] = csv.rows[row - 1][t].clone();
    let (path, err) = replay_fails(dir.path(), "time.csv", &csv);
    let at = format!("{}:{}: ", s(&path), line_of_row(row));
    assert!(err.contains(&at), "expected {at:?} in {err}");
    assert!(err.contains("t = "), "{err}");
    assert!(err.contains("strictly increasing"), "{err}");
}

#[test]
fn non_unit_quaternion_names_the_line_and_sensor() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = base_log(dir.path());
    let qw = csv.col("sensor2.qw");
    let row = 57;
    let v: f64 = csv.rows[row][qw].parse().unwrap();
    assert!(v.abs() > 0.1, "qw {v} is large enough to matter");
    csv.rows[row][qw] = format!("{}", v * 1.5);
    let (path, err) = replay_fails(dir.path(), "quat.csv", &csv);
    let at = format!("{}:{}: ", s(&path), line_of_row(row));
    assert!(err.contains(&at), "expected {at:?} in {err}");
    assert!(err.contains("sensor 2"), "{err}");
    assert!(err.contains("quaternion"), "{err}");
}

#[test]
fn nan_cell_names_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = base_log(dir.path());
    let col = csv.col("sensor1.y");
    let row = 10;
    csv.rows[row][col] = "NaN".to_owned();
    let (path, err) = replay_fails(dir.path(), "nan.csv", &csv);
    let at = format!("{}:{}: column sensor1.y: ", s(&path), line_of_row(row));
    assert!(err.contains(&at), "expected {at:?} in {err}");
    assert!(err.contains("NaN"), "{err}");
}

#[test]
fn text_cell_names_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = base_log(dir.path());
    let col = csv.col("theta_l.3");
    let row = 123;
    csv.rows[row][col] = "abc".to_owned();
    let (path, err) = replay_fails(dir.path(), "text.csv", &csv);
    let at = format!("{}:{}: column theta_l.3: ", s(&path), line_of_row(row));
    assert!(err.contains(&at), "expected {at:?} in {err}");
    assert!(err.contains("not a number"), "{err}");
    assert!(err.contains("\"abc\""), "{err}");
}

/// The whole log is checked before any sample is replayed: a bad last row fails the replay
/// before the contact earlier in the log is detected, and nothing is written.
#[test]
fn a_bad_last_row_is_reported_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = base_log(dir.path());
    assert!(detected(
        &replay(
            &synth(dir.path(), "whole.csv", &["--contact", "2:4@3.0"]),
            &[]
        )
        .0
    )
    .contains(&2));
    let row = csv.rows.len() - 1;
    let col = csv.col("delta_dot.1");
    csv.rows[row][col] = "x".to_owned();
    let (path, err) = replay_fails(dir.path(), "late.csv", &csv);
    let at = format!("{}:{}: column delta_dot.1: ", s(&path), line_of_row(row));
    assert!(err.contains(&at), "expected {at:?} in {err}");
    assert!(
        !err.contains("contact detected"),
        "work done before the error: {err}"
    );
}

#[test]
fn missing_log_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("does_not_exist.csv");
    let json = dir.path().join("out.json");
    let out = replay_raw(&path, &json, &[]);
    let err = stderr(&out);
    assert!(!out.status.success());
    assert!(err.contains(s(&path)), "{err}");
    assert!(err.to_lowercase().contains("no such file"), "{err}");
    assert!(!json.exists());
}

#[test]
fn robot_file_with_unknown_key_names_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "ok.csv", &[]);
    let text = std::fs::read_to_string(ROBOT).unwrap();
    // Insert an unknown key as the first line after the first `[segment.detection]` header.
    let mut lines: Vec<&str> = text.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.trim() == "[segment.detection]")
        .expect("the robot file has a detection table")
        + 1;
    lines.insert(at, "bogus_key = 3");
    let robot = dir.path().join("bad_robot.toml");
    std::fs::write(&robot, lines.join("\n") + "\n").unwrap();
    let line = at + 1; // 1-based line of the inserted key

    for cmd in ["replay", "synth"] {
        let args: Vec<&str> = match cmd {
            "replay" => vec!["replay", "--robot", s(&robot), "--log", s(&log)],
            _ => vec!["synth", "--robot", s(&robot), "--out", "/dev/null"],
        };
        let out = axode(&args);
        let err = stderr(&out);
        assert!(!out.status.success(), "{cmd} accepted the robot");
        let want = format!("{}:{line}:1: ", s(&robot));
        assert!(err.contains(&want), "{cmd}: expected {want:?} in {err}");
        assert!(err.contains("bogus_key"), "{err}");
    }
}

// 7 ---------------------------------------------------------------------------------------------

#[test]
fn difference_estimator_detects_and_localizes_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "c.csv", &["--contact", "2:4@3.0"]);
    let (doc, text) = replay(&log, &["--estimator", "difference"]);
    assert_eq!(doc["pipeline"]["estimator"]["kind"], "difference", "{doc}");
    assert!(text.contains("twist estimator "), "{text}");
    assert_eq!(detected(&doc), vec![2], "{text}");
    assert_eq!(disk(&doc, 2), 4);
    assert_disk_is_minimum(&doc, 2, "mean_smd_m");
    let at = segment(&doc, 2)["detected_at_s"].as_f64().unwrap();
    assert!(at > 3.0 && at <= 4.0, "detected at {at} s");

    // The alias gives the same run.
    let (alias, _) = replay(&log, &["--estimator", "diff"]);
    assert_eq!(alias["segments"], doc["segments"]);
}

#[test]
fn median_aggregate_localizes_by_the_median() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "c.csv", &["--contact", "2:4@3.0"]);
    let (doc, text) = replay(&log, &["--aggregate", "median"]);
    assert_eq!(doc["pipeline"]["aggregate"], "median");
    assert_eq!(segment(&doc, 2)["localization"]["aggregate"], "median");
    assert!(text.contains("localization by the median SMD"), "{text}");
    assert_eq!(detected(&doc), vec![2], "{text}");
    assert_eq!(disk(&doc, 2), 4);
    assert_disk_is_minimum(&doc, 2, "median_smd_m");
}

#[test]
fn epsilon_override_count_is_checked() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "c.csv", &["--contact", "2:4@3.0"]);
    let json = dir.path().join("eps.json");
    for bad in ["10,8", "10,8,8,8"] {
        let out = replay_raw(&log, &json, &["--epsilon-mm", bad]);
        let err = stderr(&out);
        assert!(!out.status.success(), "--epsilon-mm {bad} accepted");
        let n = bad.split(',').count();
        assert!(err.contains("epsilon"), "{err}");
        assert!(err.contains(&format!("{n} values")), "{err}");
        assert!(err.contains("3 segments"), "{err}");
        assert!(!json.exists());
    }
    // The right count is used: a huge ε on segment 2 hides its contact.
    let (doc, text) = replay(&log, &["--epsilon-mm", "10,1000,8"]);
    assert_eq!(
        doc["pipeline"]["epsilon_m"],
        serde_json::json!([0.01, 1.0, 0.008])
    );
    assert_eq!(segment(&doc, 2)["epsilon_m"], 1.0);
    assert_eq!(detected(&doc), Vec::<u64>::new(), "{text}");
}

#[test]
fn savitzky_golay_flags_with_the_difference_estimator_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(dir.path(), "d.csv", &[]);
    let json = dir.path().join("d.json");
    for flag in [
        &["--window-s", "0.5"][..],
        &["--localization-window-s", "0.3"],
        &["--order", "3"],
        &["--centred"],
    ] {
        let mut args = vec!["--estimator", "difference"];
        args.extend_from_slice(flag);
        let out = replay_raw(&log, &json, &args);
        let err = stderr(&out);
        assert!(!out.status.success(), "{flag:?} accepted");
        assert!(err.contains(flag[0]) && err.contains("Savitzky"), "{err}");
        assert!(!json.exists());
    }
    // Without them the document says no localization window is used.
    let (doc, _) = replay(&log, &["--estimator", "difference"]);
    assert_eq!(doc["pipeline"]["localization_window_s"], Value::Null);
}

// 8 ---------------------------------------------------------------------------------------------

#[test]
fn shuffled_columns_give_the_same_results() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth(
        dir.path(),
        "orig.csv",
        &[
            "--contact",
            "2:4@3.0",
            "--jitter-mm",
            "0.01",
            "--jitter-deg",
            "0.01",
            "--dropout",
            "0.02",
            "--seed",
            "9",
        ],
    );
    let csv = Csv::read(&log);
    // A fixed permutation that moves every column: reverse, then interleave halves.
    let n = csv.header.len();
    let rev: Vec<usize> = (0..n).rev().collect();
    let mut order: Vec<usize> = rev.iter().step_by(2).copied().collect();
    order.extend(rev.iter().skip(1).step_by(2));
    assert_eq!(order.len(), n);
    assert!(order.iter().enumerate().any(|(i, &c)| i != c));
    let shuffled = csv.select(&order);
    assert_ne!(shuffled.header, csv.header);
    assert_ne!(shuffled.header[0], "t");
    let path = dir.path().join("shuffled.csv");
    shuffled.write(&path);

    let (mut a, _) = replay(&log, &[]);
    let (mut b, text) = replay(&path, &[]);
    assert_eq!(a["source"]["log_file"], s(&log));
    assert_eq!(b["source"]["log_file"], s(&path));
    a["source"]
        .as_object_mut()
        .unwrap()
        .remove("log_file")
        .unwrap();
    b["source"]
        .as_object_mut()
        .unwrap()
        .remove("log_file")
        .unwrap();
    assert_eq!(a, b);
    assert_eq!(detected(&b), vec![2], "{text}");
}
