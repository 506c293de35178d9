//! `axode sweep` and `axode merge` end to end on a small study (two scenes, two seeds, three
//! method configurations, a two-value grid: 6 trials): a whole run and a sharded run merged
//! write the same bytes; trials.csv and summary.json agree with the same trials run one by one
//! with `axode run`; an interrupted run resumes from its journal; refusals name what is wrong;
//! and every registered method builds and runs with its defaults.

use axode::method::{MethodConfig, METHODS};
use axode::pipeline::{Pipeline, PipelineConfig};
use axode::replay::read_log;
use axode::robot::Robot;
use axode::scenario::Catalogue;
use axode::sweep::{run_sweep, Plan, SweepOptions, SweepOutcome, SweepSpec};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The study: single-seg1 at two hit disks and free-motion (the grid does not apply to it),
/// two seeds each, scored by three configurations.
const SPEC: &str = r#"# A small study for the tests.
scenes = ["single-seg1", "free-motion"]
seeds = "1..2"
methods = [{ name = "paper", epsilon_mm = [8, 12] }, "pose-residual"]

[grid]
hit_disk = [4, 5]
"#;

/// The configurations in the spec's order, as trials.csv writes them.
const CONFIGS: [(&str, &str); 3] = [
    ("paper", "epsilon_mm=8"),
    ("paper", "epsilon_mm=12"),
    ("pose-residual", ""),
];

const TRIALS: usize = 6;
const SEGMENTS: usize = 3;
const OUTPUTS: [&str; 7] = [
    "latency.png",
    "latency.svg",
    "roc.png",
    "roc.svg",
    "spec.toml",
    "summary.json",
    "trials.csv",
];

fn label(method: &str, params: &str) -> String {
    if params.is_empty() {
        method.to_string()
    } else {
        format!("{method}:{params}")
    }
}

/// `axode ARGS` with the embedded scene catalogue and the given environment.
fn axode_cmd(args: &[&str], env: &[(&str, &str)]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_axode"));
    cmd.current_dir(ROOT).env_remove("AXODE_SCENES").args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd
}

fn axode(args: &[&str]) -> Output {
    axode_cmd(args, &[])
        .output()
        .expect("the axode binary runs")
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn check_ok(args: &[&str], out: &Output) {
    assert!(
        out.status.success(),
        "axode {args:?} failed:\n{}\n{}",
        stdout(out),
        stderr(out)
    );
}

fn axode_ok(args: &[&str]) -> Output {
    let out = axode(args);
    check_ok(args, &out);
    out
}

/// `axode ARGS`, which must fail; its standard error.
fn axode_err(args: &[&str]) -> String {
    let out = axode(args);
    assert!(
        !out.status.success(),
        "axode {args:?} succeeded:\n{}",
        stdout(&out)
    );
    stderr(&out)
}

fn s(p: &Path) -> &str {
    p.to_str().expect("test paths are UTF-8")
}

/// Every file directly in `dir` (there are no subdirectories), by name.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            assert!(e.file_type().unwrap().is_file(), "{:?}", e.path());
            let name = e.file_name().into_string().unwrap();
            (name, std::fs::read(e.path()).unwrap())
        })
        .collect()
}

/// The two directories hold the same file names with the same bytes.
fn assert_same_files(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    let names = |f: &BTreeMap<String, Vec<u8>>| f.keys().cloned().collect::<Vec<_>>();
    assert_eq!(
        names(&fa),
        names(&fb),
        "{} and {}",
        a.display(),
        b.display()
    );
    for (name, bytes) in &fa {
        let other = &fb[name];
        if bytes != other {
            let at = bytes
                .iter()
                .zip(other.iter())
                .position(|(x, y)| x != y)
                .unwrap_or(bytes.len().min(other.len()));
            panic!(
                "{name} differs between {} ({} bytes) and {} ({} bytes), from byte {at}",
                a.display(),
                bytes.len(),
                b.display(),
                other.len()
            );
        }
    }
}

/// The whole study run once in-process, three shards run as separate processes and merged.
struct Fixture {
    root: PathBuf,
    spec: PathBuf,
    whole: PathBuf,
    outcome: SweepOutcome,
    shards: Vec<PathBuf>,
    shard_stdout: Vec<String>,
    merged: PathBuf,
    merge_stdout: String,
}

fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        // A fixed place under target/, emptied first, so that runs do not pile up.
        let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("sweep-tests");
        match std::fs::remove_dir_all(&root) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => panic!("{}: {e}", root.display()),
        }
        std::fs::create_dir_all(&root).unwrap();
        let spec = root.join("study.toml");
        std::fs::write(&spec, SPEC).unwrap();

        // The shards in separate processes, each with its own thread count.
        let shards: Vec<PathBuf> = (1..=3).map(|i| root.join(format!("shard-{i}"))).collect();
        let children: Vec<_> = shards
            .iter()
            .enumerate()
            .map(|(i, dir)| {
                let (shard, threads) = (format!("{}/3", i + 1), (i + 1).to_string());
                let args = ["sweep", s(&spec), "--out", s(dir), "--shard", &shard];
                let child = axode_cmd(&args, &[("RAYON_NUM_THREADS", &threads)])
                    .stdout(std::process::Stdio::piped())
                    .stderr(std::process::Stdio::piped())
                    .spawn()
                    .expect("the axode binary runs");
                (args.map(String::from), child)
            })
            .collect();

        let whole = root.join("whole");
        let outcome = run_sweep(
            &spec,
            &Catalogue::Embedded,
            &SweepOptions {
                out_dir: whole.clone(),
                shard: None,
                progress: false,
            },
        )
        .unwrap();

        let mut shard_stdout = Vec::new();
        for (args, child) in children {
            let out = child.wait_with_output().unwrap();
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            check_ok(&args, &out);
            shard_stdout.push(stdout(&out));
        }
        let merged = root.join("merged");
        let mut args = vec!["merge"];
        args.extend(shards.iter().map(|d| s(d)));
        args.extend(["--out", s(&merged)]);
        let merge_stdout = stdout(&axode_ok(&args));
        Fixture {
            root,
            spec,
            whole,
            outcome,
            shards,
            shard_stdout,
            merged,
            merge_stdout,
        }
    })
}

/// trials.csv as one map per row, column → cell.
fn csv_rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let mut rdr = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    rdr.records()
        .map(|r| {
            let r = r.unwrap();
            assert_eq!(r.len(), header.len());
            header
                .iter()
                .cloned()
                .zip(r.iter().map(String::from))
                .collect()
        })
        .collect()
}

fn cell_f64(row: &BTreeMap<String, String>, col: &str) -> Option<f64> {
    let c = &row[col];
    (!c.is_empty()).then(|| c.parse().unwrap_or_else(|_| panic!("{col}: {c:?}")))
}

fn cell_usize(row: &BTreeMap<String, String>, col: &str) -> Option<usize> {
    let c = &row[col];
    (!c.is_empty()).then(|| c.parse().unwrap_or_else(|_| panic!("{col}: {c:?}")))
}

fn cell_bool(row: &BTreeMap<String, String>, col: &str) -> bool {
    match row[col].as_str() {
        "true" => true,
        "false" => false,
        c => panic!("{col}: {c:?}"),
    }
}

/// JSON text with every number turned into a string of its own digits, so that it is read
/// back exactly with `str::parse` (serde_json's own float parsing is best-effort without its
/// `float_roundtrip` feature).
fn quote_numbers(json: &str) -> String {
    let mut out = String::with_capacity(json.len() + json.len() / 4);
    let mut chars = json.chars().peekable();
    let (mut in_string, mut escaped) = (false, false);
    while let Some(c) = chars.next() {
        if in_string {
            out.push(c);
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_string = false;
            }
        } else if c == '"' {
            in_string = true;
            out.push(c);
        } else if c == '-' || c.is_ascii_digit() {
            out.push('"');
            out.push(c);
            while let Some(&d) = chars.peek() {
                if d.is_ascii_digit() || matches!(d, '.' | 'e' | 'E' | '+' | '-') {
                    out.push(d);
                    chars.next();
                } else {
                    break;
                }
            }
            out.push('"');
        } else {
            out.push(c);
        }
    }
    out
}

/// A JSON file read with its numbers exact (see [`quote_numbers`]).
fn read_exact_json(path: &Path) -> Value {
    serde_json::from_str(&quote_numbers(&std::fs::read_to_string(path).unwrap())).unwrap()
}

/// A number of [`read_exact_json`]'s document; `None` for a missing key or null.
fn num<T: std::str::FromStr>(v: Option<&Value>) -> Option<T> {
    match v? {
        Value::Null => None,
        Value::String(text) => Some(
            text.parse()
                .unwrap_or_else(|_| panic!("{text:?} is not a number")),
        ),
        other => panic!("{other} is not a number"),
    }
}

#[test]
fn a_sweep_run_whole_and_in_shards_merged_writes_the_same_bytes() {
    let f = fixture();
    assert_eq!(f.outcome.trials, TRIALS);
    assert_eq!((f.outcome.ran, f.outcome.resumed), (TRIALS, 0));
    assert_eq!(f.outcome.summary.trials, TRIALS);
    assert_eq!(f.outcome.files[0], f.whole.join("trials.csv"));

    let listing: Vec<String> = files(&f.whole).into_keys().collect();
    assert_eq!(listing, OUTPUTS, "no journal is left");
    assert_eq!(
        std::fs::read_to_string(f.whole.join("spec.toml")).unwrap(),
        SPEC
    );
    let rows = csv_rows(&f.whole.join("trials.csv"));
    assert_eq!(rows.len(), TRIALS * CONFIGS.len() * SEGMENTS);
    // The plan's order: scene × grid point × seed; the grid cell empty where it does not apply.
    let trial_of = |t: usize| &rows[t * CONFIGS.len() * SEGMENTS];
    let plan: Vec<(String, String, String)> = (0..TRIALS)
        .map(|t| {
            let r = trial_of(t);
            (r["scene"].clone(), r["hit_disk"].clone(), r["seed"].clone())
        })
        .collect();
    let p = |a: &str, b: &str, c: &str| (a.to_string(), b.to_string(), c.to_string());
    assert_eq!(
        plan,
        [
            p("single-seg1", "4", "1"),
            p("single-seg1", "4", "2"),
            p("single-seg1", "5", "1"),
            p("single-seg1", "5", "2"),
            p("free-motion", "", "1"),
            p("free-motion", "", "2"),
        ]
    );

    // Each shard holds every third trial, and says so.
    for (i, dir) in f.shards.iter().enumerate() {
        let held: BTreeSet<usize> = csv_rows(&dir.join("trials.csv"))
            .iter()
            .map(|r| cell_usize(r, "trial").unwrap())
            .collect();
        assert_eq!(held, BTreeSet::from([i, i + 3]), "{}", dir.display());
        let out = &f.shard_stdout[i];
        assert!(
            out.contains(&format!(
                "shard {}/3: 2 trials (2 run now, 0 done before)",
                i + 1
            )),
            "{out}"
        );
    }
    assert!(
        f.merge_stdout.contains("merged 3 directories: 6 trials"),
        "{}",
        f.merge_stdout
    );
    assert_same_files(&f.whole, &f.merged);
}

#[test]
fn the_summary_agrees_with_the_trials_run_one_by_one() {
    let f = fixture();
    let rows = csv_rows(&f.whole.join("trials.csv"));
    let dir = tempfile::tempdir().unwrap();

    // single-seg1 with its rod on disk 5, seed 2; free-motion, seed 1.
    for (trial, scene, seed, hit_disk) in [
        (3, "single-seg1", "2", Some("5")),
        (4, "free-motion", "1", None),
    ] {
        for (method, params) in CONFIGS {
            let mine: Vec<&BTreeMap<String, String>> = rows
                .iter()
                .filter(|r| {
                    r["trial"] == trial.to_string()
                        && r["method"] == method
                        && r["params"] == params
                })
                .collect();
            assert_eq!(mine.len(), SEGMENTS);
            let config = label(method, params);
            let json = dir.path().join(format!("{trial}-{config}.json"));
            let set = hit_disk.map(|d| format!("hit_disk={d}"));
            let mut args = vec![
                "run", scene, "--trials", "1", "--seed", seed, "--method", &config, "--json",
            ];
            args.push(s(&json));
            if let Some(set) = &set {
                args.extend(["--set", set]);
            }
            axode_ok(&args);
            let doc = read_exact_json(&json);
            let m = &doc["methods"][0];
            assert_eq!(m["method"]["label"], Value::String(config.clone()));
            let truth = doc["ground_truth"].as_array().unwrap();
            for row in mine {
                assert_eq!(row["scene"], scene);
                assert_eq!(row["seed"], seed);
                assert_eq!(row["hit_disk"], hit_disk.unwrap_or(""));
                let k = cell_usize(row, "segment").unwrap();
                let what = format!("trial {trial} {config} segment {k}");
                let seg = &m["segments"][k - 1];
                assert_eq!(num::<usize>(seg.get("segment")), Some(k));
                assert_eq!(
                    seg["detected"].as_bool().unwrap(),
                    cell_bool(row, "detected"),
                    "{what}"
                );
                assert_eq!(
                    num::<f64>(seg.get("detected_at_s")),
                    cell_f64(row, "detected_at_s"),
                    "{what}: detected_at_s"
                );
                let latency = m["latency_s"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|l| num::<usize>(l.get("segment")) == Some(k))
                    .and_then(|l| num::<f64>(l.get("latency_s")))
                    .filter(|l| *l >= 0.0);
                assert_eq!(latency, cell_f64(row, "latency_s"), "{what}: latency_s");
                assert_eq!(
                    num::<usize>(seg.get("localization").and_then(|l| l.get("disk"))),
                    cell_usize(row, "localized_disk"),
                    "{what}: localized disk"
                );
                let g = truth
                    .iter()
                    .find(|g| num::<usize>(g.get("segment")) == Some(k));
                assert_eq!(g.is_some(), cell_bool(row, "touched"), "{what}");
                assert_eq!(
                    g.and_then(|g| num::<f64>(g.get("first_contact_s"))),
                    cell_f64(row, "first_contact_s"),
                    "{what}: first contact"
                );
                assert_eq!(
                    g.and_then(|g| num::<usize>(g.get("disk"))),
                    cell_usize(row, "true_disk"),
                    "{what}: true disk"
                );
            }
        }
    }
    // The rod of trial 3 really was on disk 5, and the paper's method found it.
    let hit = rows
        .iter()
        .find(|r| r["trial"] == "3" && r["params"] == "epsilon_mm=8" && r["segment"] == "1")
        .unwrap();
    assert_eq!(cell_usize(hit, "true_disk"), Some(5));
    assert!(cell_bool(hit, "detected"));

    // The summary's figures, recomputed by hand from trials.csv.
    let summary = read_exact_json(&f.whole.join("summary.json"));
    assert_eq!(num::<usize>(summary.get("trials")), Some(TRIALS));
    let configs = summary["configs"].as_array().unwrap();
    assert_eq!(configs.len(), CONFIGS.len());
    for ((method, params), c) in CONFIGS.iter().zip(configs) {
        let config = label(method, params);
        assert_eq!(c["label"], Value::String(config.clone()));
        let mine: Vec<&BTreeMap<String, String>> = rows
            .iter()
            .filter(|r| r["method"] == *method && r["params"] == *params)
            .collect();
        let scenes = [None, Some("single-seg1"), Some("free-motion")];
        for (i, scene) in scenes.into_iter().enumerate() {
            let (these, figures): (Vec<_>, &Value) = match scene {
                None => (mine.clone(), c),
                Some(name) => (
                    mine.iter()
                        .copied()
                        .filter(|r| r["scene"] == name)
                        .collect(),
                    &c["scenes"][i - 1],
                ),
            };
            if let Some(name) = scene {
                assert_eq!(figures["scene"], name);
            }
            let what = format!("{config} {}", scene.unwrap_or("(all scenes)"));
            let trials: BTreeSet<&str> = these.iter().map(|r| r["trial"].as_str()).collect();
            let touched = these.iter().filter(|r| cell_bool(r, "touched")).count();
            let mut latencies: Vec<f64> = these
                .iter()
                .filter(|r| cell_bool(r, "touched") && cell_bool(r, "detected"))
                .filter_map(|r| cell_f64(r, "latency_s"))
                .collect();
            latencies.sort_by(f64::total_cmp);
            let detected = latencies.len();
            let rate = (touched > 0).then(|| detected as f64 / touched as f64);
            let false_alarms = these.iter().filter(|r| cell_bool(r, "false_alarm")).count();
            assert_eq!(
                num::<usize>(figures.get("trials")),
                Some(trials.len()),
                "{what}"
            );
            assert_eq!(
                num::<usize>(figures.get("touched")),
                Some(touched),
                "{what}"
            );
            assert_eq!(
                num::<usize>(figures.get("detected")),
                Some(detected),
                "{what}"
            );
            assert_eq!(num::<f64>(figures.get("detection_rate")), rate, "{what}");
            let lat = &figures["latency"];
            assert_eq!(num::<usize>(lat.get("count")), Some(detected), "{what}");
            assert_eq!(
                num::<f64>(lat.get("median_s")),
                latencies.get(detected / 2).copied(),
                "{what}: upper median"
            );
            assert_eq!(
                num::<f64>(lat.get("max_s")),
                latencies.last().copied(),
                "{what}"
            );
            assert_eq!(
                num::<usize>(figures["false_alarms"].get("count")),
                Some(false_alarms),
                "{what}"
            );
        }
    }
    // The figures are not all trivial: ε = 8 mm detected every touched segment.
    assert_eq!(num::<f64>(configs[0].get("detection_rate")), Some(1.0));
    assert_eq!(num::<usize>(configs[0].get("touched")), Some(4));
}

#[test]
fn an_interrupted_sweep_resumes_from_its_journal() {
    let f = fixture();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("resumed");
    std::fs::create_dir(&out).unwrap();
    let spec = out.join("spec.toml");
    std::fs::copy(f.whole.join("spec.toml"), &spec).unwrap();

    // What a run killed during its third trial leaves: the first two trials whole, a few rows
    // of the third, and a line cut short.
    let text = std::fs::read_to_string(f.whole.join("trials.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let per_trial = CONFIGS.len() * SEGMENTS;
    let mut journal = String::new();
    for line in &lines[..1 + 2 * per_trial + 4] {
        journal.push_str(line);
        journal.push('\n');
    }
    let cut = lines[1 + 2 * per_trial + 4];
    assert!(cut.starts_with("2,"), "{cut}");
    journal.push_str(&cut[..cut.len() / 2]);
    std::fs::write(out.join("journal.csv"), &journal).unwrap();

    let args = ["sweep", s(&spec), "--out", s(&out)];
    let run = axode_cmd(&args, &[("RAYON_NUM_THREADS", "2")])
        .output()
        .unwrap();
    check_ok(&args, &run);
    let said = stdout(&run);
    assert!(
        said.contains("6 trials (4 run now, 2 done before)"),
        "{said}"
    );
    assert_same_files(&f.whole, &out);
}

#[test]
fn a_directory_of_another_spec_is_refused() {
    let f = fixture();
    let dir = tempfile::tempdir().unwrap();
    let held = dir.path().join("held");
    std::fs::create_dir(&held).unwrap();
    std::fs::copy(&f.spec, held.join("spec.toml")).unwrap();
    let other = dir.path().join("other.toml");
    std::fs::write(&other, SPEC.replace("1..2", "1..3")).unwrap();
    let err = axode_err(&["sweep", s(&other), "--out", s(&held)]);
    assert!(
        err.contains(&format!(
            "{} holds another spec",
            held.join("spec.toml").display()
        )),
        "{err}"
    );
    // Nothing was run or written there.
    assert_eq!(files(&held).into_keys().collect::<Vec<_>>(), ["spec.toml"]);
    assert_eq!(
        std::fs::read_to_string(held.join("spec.toml")).unwrap(),
        SPEC
    );

    // Nor do parts of two specs merge.
    let part = dir.path().join("part");
    std::fs::create_dir(&part).unwrap();
    std::fs::copy(&other, part.join("spec.toml")).unwrap();
    let merged = dir.path().join("merged");
    let err = axode_err(&["merge", s(&f.shards[0]), s(&part), "--out", s(&merged)]);
    assert!(err.contains("hold different specs"), "{err}");
    assert!(!merged.exists());
}

#[test]
fn a_merge_missing_a_shard_is_refused_counting_the_missing_trials() {
    let f = fixture();
    let dir = tempfile::tempdir().unwrap();
    let merged = dir.path().join("merged");
    let err = axode_err(&[
        "merge",
        s(&f.shards[0]),
        s(&f.shards[1]),
        "--out",
        s(&merged),
    ]);
    assert!(
        err.contains("2 of 6 trials are in none of the parts (trials 2, 5)"),
        "{err}"
    );
    assert!(!merged.join("trials.csv").exists());
    // The missing shard's own directory is not enough alone either.
    let err = axode_err(&["merge", s(&f.shards[2]), "--out", s(&merged)]);
    assert!(
        err.contains("4 of 6 trials are in none of the parts"),
        "{err}"
    );
    assert!(f.root.exists());
}

#[test]
fn a_spec_error_names_the_file_and_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let cases = [
        (
            "unknown-method.toml",
            "scenes = [\"single-seg1\"]\nseeds = [1]\nmethods = [\n  \"paper\",\n  \"nosuch:x=1\",\n]\n",
            5,
            "no method named \"nosuch\"",
        ),
        (
            "unknown-param.toml",
            "scenes = [\"single-seg1\"]\nseeds = [1]\nmethods = [\n  \"paper\",\n  { name = \"paper\", bogus = [1, 2] },\n]\n",
            5,
            "no parameter \"bogus\"",
        ),
        (
            "unknown-grid-key.toml",
            "scenes = [\"single-seg1\"]\nseeds = [1]\nmethods = [\"paper\"]\n\n[grid]\nhit_disc = [4]\n",
            6,
            "grid.hit_disc: unknown key",
        ),
    ];
    for (name, text, line, message) in cases {
        let spec = write(name, text);
        let out = dir.path().join(format!("{name}.out"));
        let err = axode_err(&["sweep", s(&spec), "--out", s(&out)]);
        assert!(
            err.contains(&format!("{}:{line}:", spec.display())),
            "{name}: the file and line {line} are not named: {err}"
        );
        assert!(err.contains(message), "{name}: {err}");
        assert!(!out.exists(), "{name}: {} was created", out.display());
    }
}

#[test]
fn every_registered_method_builds_with_its_defaults_and_runs_a_log() {
    let robot = Robot::load(&Path::new(ROOT).join("scenes/robots/bajo2012.toml")).unwrap();
    let log = read_log(
        &Path::new(ROOT).join("scenes/logs/bajo2012-seg2-disk4.csv"),
        robot.n_segments(),
    )
    .unwrap();
    assert!(!log.samples.is_empty());
    for info in METHODS {
        let config = MethodConfig::default_of(info);
        assert_eq!(MethodConfig::parse(info.name).unwrap(), config);
        assert_eq!(config.label(), info.name);
        if let Some(t) = info.threshold {
            assert!(
                info.params.iter().any(|p| p.name == t),
                "{}: threshold {t} is not one of its parameters",
                info.name
            );
        }
        // A method calibrated only for other robots (tip-twist: DESectBot) runs uncalibrated.
        let build = |m: &MethodConfig| Pipeline::of_method(&robot, m, &PipelineConfig::default());
        let mut p = build(&config)
            .or_else(
                |e| match e.to_string().contains("no free-motion calibration") {
                    true => build(
                        &MethodConfig::parse(&format!("{}:calibrated=false", info.name)).unwrap(),
                    ),
                    false => Err(e),
                },
            )
            .unwrap_or_else(|e| panic!("{} does not build with its defaults: {e}", info.name));
        assert_eq!(p.method().name, info.name);
        if info.needs_load_cells {
            // A log has no load cells: the method must say so, not run blind.
            let err = log.samples.iter().find_map(|s| p.push(s).err());
            let err =
                err.unwrap_or_else(|| panic!("{} ran on a log without load cells", info.name));
            assert!(
                err.to_string().contains("load-cell"),
                "{}: {err}",
                info.name
            );
            continue;
        }
        for sample in &log.samples {
            p.push(sample)
                .unwrap_or_else(|e| panic!("{} at t = {} s: {e}", info.name, sample.t_s));
        }
        let outcomes = p.outcomes();
        assert_eq!(outcomes.len(), robot.n_segments(), "{}", info.name);
        assert!(outcomes.iter().all(|o| o.monitored), "{}", info.name);
        for k in 1..=robot.n_segments() {
            assert!(
                !p.records(k).is_empty(),
                "{}: no score on segment {k}",
                info.name
            );
        }
    }
    // And a sweep takes every one of them by name.
    let names: Vec<String> = METHODS.iter().map(|m| format!("{:?}", m.name)).collect();
    let text = format!(
        "scenes = [\"single-seg1\"]\nseeds = [1]\nmethods = [{}]\n",
        names.join(", ")
    );
    let path = Path::new("all-methods.toml");
    let spec = SweepSpec::from_toml_str(&text, path).unwrap();
    let plan = Plan::new(&spec, path, &Catalogue::Embedded).unwrap();
    let configs: Vec<String> = plan.configs().into_iter().map(|(m, _)| m).collect();
    let expected: Vec<&str> = METHODS.iter().map(|m| m.name).collect();
    assert_eq!(configs, expected);
    assert_eq!(plan.rows_per_trial(0), METHODS.len() * robot.n_segments());
}

/// A sweep stopped (the flag the binary's Ctrl-C sets) writes what it has, marked incomplete,
/// and the same sweep run again goes on from there to the whole.
#[test]
fn a_stopped_sweep_writes_what_it_has_marked_incomplete_and_goes_on_later() {
    use std::sync::atomic::AtomicBool;
    let root = tempfile::tempdir().unwrap();
    let spec = root.path().join("tiny.toml");
    std::fs::write(
        &spec,
        "scenes = [\"free-motion\"]\nseeds = \"1..1\"\nmethods = [\"pose-residual\"]\n",
    )
    .unwrap();
    let out = root.path().join("out");
    let options = SweepOptions {
        out_dir: out.clone(),
        shard: None,
        progress: false,
    };
    let stopped = AtomicBool::new(true);
    let cut =
        axode::sweep::run_sweep_until(&spec, &Catalogue::Embedded, &options, &stopped).unwrap();
    assert!(cut.incomplete);
    assert_eq!((cut.trials, cut.ran), (1, 0));
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["incomplete"], true, "{summary}");
    assert_eq!(summary["trials"], 0);

    let whole = run_sweep(&spec, &Catalogue::Embedded, &options).unwrap();
    assert!(!whole.incomplete);
    assert_eq!((whole.trials, whole.ran), (1, 1));
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(!summary.contains("incomplete"), "{summary}");
    assert!(!out.join("journal.csv").exists());
}

#[test]
fn an_unwritable_out_is_refused_before_any_trial_and_a_bad_spec_leaves_no_directory() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("s.toml");
    std::fs::write(&spec, SPEC).unwrap();
    // A file where the output directory should be: nothing can be made under it.
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, "").unwrap();
    let err = axode_err(&["sweep", s(&spec), "--out", s(&blocker.join("sub"))]);
    assert!(
        err.contains("cannot write") && err.contains("blocker"),
        "{err}"
    );
    assert!(!err.contains("trials"), "refused before any trial: {err}");
}
