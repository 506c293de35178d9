//! Structure-aware fuzzing of what people and trackers hand axode: scene files, robot files,
//! replay logs, and the sample stream the pipeline consumes.
//!
//! Every target starts from real inputs (the scenes in `scenes/`, the robots in
//! `scenes/robots/`, the shipped replay log and that log rewritten by the project's own writer)
//! and breaks them the way a person or a faulty recorder would: a TOML key dropped or moved to
//! another table, a value replaced by NaN, ±inf, −1, 1e308, a huge integer, an empty string or
//! a value of another type, an array grown long, a section duplicated, lines truncated,
//! dropped, repeated or swapped, CSV columns dropped, swapped or repeated, cells replaced by
//! absurd text, random bytes. The sample stream takes windows of the shipped log and repeats,
//! reverses and hugely gaps its times, makes them NaN or infinite, pushes quaternions off the
//! unit sphere, empties or removes sensors, gives ψ / ψ̇ NaN entries or the wrong length and
//! load cells absurd readings, then feeds it to every registered method built with its
//! defaults.
//!
//! The property is the same everywhere: no panic, no hang. A parser returns either a value
//! that holds its documented invariants or an error that names the input and, where the text
//! is at fault, a line (and column) inside it; `Pipeline::push` returns `Ok` or `Err`. Parsed
//! scenes are never run: their duration may be absurd, and only parsing is under test.
//!
//! The normal test run tries a few hundred cases; the `#[ignore]`d `long_*` tests try
//! `AXODE_FUZZ_CASES` in total (default 100 000), shared between the targets:
//! `cargo test --release --test fuzz -- --ignored`. Crashes found so far are kept below as
//! named regression tests (and proptest keeps its seeds in `tests/fuzz.proptest-regressions`).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use axode::math::Iso3;
use axode::method::{MethodConfig, METHODS};
use axode::pipeline::{Pipeline, PipelineConfig, PipelineError, PipelineEvent};
use axode::replay::{read_log, read_log_from, write_log, LogError};
use axode::robot::{Robot, RobotError};
use axode::sample::{LoadCellReading, Sample};
use axode::scenario::{Scenario, ScenarioError};
use nalgebra::{Quaternion, Translation3, UnitQuaternion};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use toml::{Table, Value};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const ROBOT: &str = "scenes/robots/bajo2012.toml";
const LOG: &str = "scenes/logs/bajo2012-seg2-disk4.csv";

/// Cases of each target in the normal test run (a few hundred in all, well under a minute).
const CI_CASES: u32 = 64;

/// Cases of one long target: its `share` (percent) of `AXODE_FUZZ_CASES` (default 100 000).
fn long_cases(share: u32) -> u32 {
    let total: u64 = std::env::var("AXODE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(100_000);
    u32::try_from(total * u64::from(share) / 100)
        .unwrap_or(u32::MAX)
        .max(1)
}

// ---- the real inputs ----

/// A file the fuzzing starts from: where it lives (scenes resolve their robot against it) and
/// its text.
#[derive(Debug)]
struct Seed {
    path: PathBuf,
    text: String,
    /// The text parsed as TOML (every shipped file parses).
    table: Table,
}

fn seeds_in(dir: &str) -> Vec<Seed> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path).unwrap();
            let table = text
                .parse::<Table>()
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            Seed { path, text, table }
        })
        .collect()
}

fn scene_seeds() -> &'static [Seed] {
    static SEEDS: OnceLock<Vec<Seed>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let s = seeds_in("scenes");
        assert!(
            s.len() >= 10,
            "the scenes directory holds the shipped scenes"
        );
        s
    })
}

fn robot_seeds() -> &'static [Seed] {
    static SEEDS: OnceLock<Vec<Seed>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let s = seeds_in("scenes/robots");
        assert!(s.len() >= 2, "bajo2012 and desectbot");
        s
    })
}

/// Every key of every table in `table`, recursively: what a key moved to the wrong table is
/// called.
fn keys_of(table: &Table, out: &mut Vec<String>) {
    for (k, v) in table {
        out.push(k.clone());
        match v {
            Value::Table(t) => keys_of(t, out),
            Value::Array(a) => a.iter().for_each(|x| {
                if let Value::Table(t) = x {
                    keys_of(t, out)
                }
            }),
            _ => {}
        }
    }
}

fn key_pool() -> &'static [String] {
    static KEYS: OnceLock<Vec<String>> = OnceLock::new();
    KEYS.get_or_init(|| {
        let mut keys = vec!["bogus".to_owned(), String::new()];
        for s in scene_seeds().iter().chain(robot_seeds()) {
            keys_of(&s.table, &mut keys);
        }
        keys.sort();
        keys.dedup();
        keys
    })
}

fn robot() -> &'static Robot {
    static ROBOT_: OnceLock<Robot> = OnceLock::new();
    ROBOT_.get_or_init(|| Robot::load(&Path::new(ROOT).join(ROBOT)).unwrap())
}

/// The shipped log's samples, each given one plausible load-cell reading (every line at 1 N)
/// so that the methods that read load cells run on them.
fn log_samples() -> &'static [Sample] {
    static SAMPLES: OnceLock<Vec<Sample>> = OnceLock::new();
    SAMPLES.get_or_init(|| {
        let robot = robot();
        let lines: usize = robot.segments.iter().map(|s| s.actuation.count).sum();
        let mut samples = read_log(&Path::new(ROOT).join(LOG), robot.n_segments())
            .unwrap()
            .samples;
        for s in &mut samples {
            s.load_cells = vec![LoadCellReading {
                t_s: s.t_s,
                tension_n: vec![1.0; lines],
                psi_actuated: Vec::new(),
            }];
        }
        assert!(samples.len() > 200);
        samples
    })
}

// ---- TOML mutations ----

/// One step of a path into a TOML document.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// A change to a TOML document at the structure level. `pick` chooses the key or array element
/// it acts on (modulo their number), so that the strategy need not know the document.
#[derive(Debug, Clone)]
enum TomlEdit {
    /// Drop the key (or array element).
    Remove { pick: usize },
    /// Replace its value by `value`.
    Replace { pick: usize, value: Value },
    /// Replace its value by one of another type made from it (a number becomes a string, ...).
    WrongType { pick: usize },
    /// Add key number `key` of the pool (a key of some shipped file, or a bogus one) to a table.
    Insert {
        pick: usize,
        key: usize,
        value: Value,
    },
    /// Grow an array to `len` elements by repeating its own.
    Grow { pick: usize, len: usize },
}

/// A change to the text itself.
#[derive(Debug, Clone)]
enum TextEdit {
    /// Keep the first `at` (modulo the length) characters.
    Truncate {
        at: usize,
    },
    DropLine {
        line: usize,
    },
    DuplicateLine {
        line: usize,
    },
    SwapLines {
        a: usize,
        b: usize,
    },
    /// Cut one line short.
    TruncateLine {
        line: usize,
        at: usize,
    },
    /// Append a copy of a `[section]` or `[[section]]` (its header to the next header).
    DuplicateSection {
        pick: usize,
    },
    /// Overwrite bytes at `at` (modulo the length) by `bytes` (the text is then read as UTF-8
    /// with replacement characters).
    Bytes {
        at: usize,
        bytes: Vec<u8>,
    },
}

fn absurd_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(-1.0),
        Just(0.0),
        Just(-0.0),
        Just(1e308),
        Just(-1e308),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(1e-300),
        any::<f64>(),
    ]
}

fn absurd_value() -> impl Strategy<Value = Value> {
    prop_oneof![
        4 => absurd_f64().prop_map(Value::Float),
        3 => prop_oneof![
            Just(i64::MAX),
            Just(i64::MIN),
            Just(-1i64),
            Just(0),
            Just(1 << 40),
            Just(u32::MAX as i64 + 1),
            any::<i64>(),
        ]
        .prop_map(Value::Integer),
        2 => prop_oneof![
            Just(String::new()),
            Just("x".repeat(10_000)),
            Just("robots/missing.toml".to_owned()),
            Just("..".to_owned()),
            Just("/".to_owned()),
            "[a-z./-]{0,12}",
            "\\PC{0,8}",
        ]
        .prop_map(Value::String),
        1 => any::<bool>().prop_map(Value::Boolean),
        1 => prop_oneof![
            Just(Vec::new()),
            (0usize..2000).prop_map(|n| vec![Value::Float(1.0); n]),
            (0usize..40).prop_map(|n| vec![Value::Integer(-1); n]),
            prop::collection::vec(absurd_f64().prop_map(Value::Float), 0..8),
        ]
        .prop_map(Value::Array),
        1 => Just(Value::Table(Table::new())),
    ]
}

fn toml_edit() -> impl Strategy<Value = TomlEdit> {
    prop_oneof![
        2 => any::<usize>().prop_map(|pick| TomlEdit::Remove { pick }),
        4 => (any::<usize>(), absurd_value()).prop_map(|(pick, value)| TomlEdit::Replace { pick, value }),
        1 => any::<usize>().prop_map(|pick| TomlEdit::WrongType { pick }),
        2 => (any::<usize>(), any::<usize>(), absurd_value())
            .prop_map(|(pick, key, value)| TomlEdit::Insert { pick, key, value }),
        1 => (any::<usize>(), 0usize..600).prop_map(|(pick, len)| TomlEdit::Grow { pick, len }),
    ]
}

fn text_edit() -> impl Strategy<Value = TextEdit> {
    prop_oneof![
        any::<usize>().prop_map(|at| TextEdit::Truncate { at }),
        any::<usize>().prop_map(|line| TextEdit::DropLine { line }),
        any::<usize>().prop_map(|line| TextEdit::DuplicateLine { line }),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| TextEdit::SwapLines { a, b }),
        (any::<usize>(), any::<usize>()).prop_map(|(line, at)| TextEdit::TruncateLine { line, at }),
        any::<usize>().prop_map(|pick| TextEdit::DuplicateSection { pick }),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(at, bytes)| TextEdit::Bytes { at, bytes }),
    ]
}

/// A fuzzed TOML file: which seed, its structural edits, then its text edits.
#[derive(Debug, Clone)]
struct TomlCase {
    seed: usize,
    toml: Vec<TomlEdit>,
    text: Vec<TextEdit>,
}

fn toml_case() -> impl Strategy<Value = TomlCase> {
    (
        any::<usize>(),
        prop::collection::vec(toml_edit(), 0..4),
        prop::collection::vec(text_edit(), 0..3),
    )
        .prop_map(|(seed, toml, text)| TomlCase { seed, toml, text })
}

fn paths(v: &Value, prefix: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    let children: Vec<(Step, &Value)> = match v {
        Value::Table(t) => t.iter().map(|(k, x)| (Step::Key(k.clone()), x)).collect(),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .map(|(i, x)| (Step::Index(i), x))
            .collect(),
        _ => return,
    };
    for (step, x) in children {
        prefix.push(step);
        out.push(prefix.clone());
        paths(x, prefix, out);
        prefix.pop();
    }
}

fn get<'a>(v: &'a Value, path: &[Step]) -> Option<&'a Value> {
    let mut cur = v;
    for step in path {
        cur = match (step, cur) {
            (Step::Key(k), Value::Table(t)) => t.get(k)?,
            (Step::Index(i), Value::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn get_mut<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    let mut cur = v;
    for step in path {
        cur = match (step, cur) {
            (Step::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Step::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// The paths of `doc` whose value satisfies `keep` (the root is the empty path).
fn paths_where(doc: &Value, keep: impl Fn(&Value) -> bool) -> Vec<Vec<Step>> {
    let mut all = vec![Vec::new()];
    paths(doc, &mut Vec::new(), &mut all);
    all.into_iter()
        .filter(|p| get(doc, p).is_some_and(&keep))
        .collect()
}

fn wrong_type(v: &Value) -> Value {
    match v {
        Value::Float(x) => Value::String(x.to_string()),
        Value::Integer(x) => Value::String(x.to_string()),
        Value::String(_) => Value::Integer(1),
        Value::Boolean(_) => Value::Integer(1),
        Value::Array(_) => Value::Table(Table::new()),
        Value::Table(_) => Value::Array(vec![Value::Integer(1)]),
        Value::Datetime(_) => Value::Float(1.0),
    }
}

fn apply_toml(doc: &mut Value, edit: &TomlEdit) {
    let pick_of = |paths: &[Vec<Step>], pick: usize| paths[pick % paths.len()].clone();
    match edit {
        TomlEdit::Remove { pick } => {
            let mut all = Vec::new();
            paths(doc, &mut Vec::new(), &mut all);
            if all.is_empty() {
                return;
            }
            let path = pick_of(&all, *pick);
            let (last, parent) = path.split_last().unwrap();
            match (get_mut(doc, parent), last) {
                (Some(Value::Table(t)), Step::Key(k)) => {
                    t.remove(k);
                }
                (Some(Value::Array(a)), Step::Index(i)) if *i < a.len() => {
                    a.remove(*i);
                }
                _ => {}
            }
        }
        TomlEdit::Replace { pick, .. } | TomlEdit::WrongType { pick } => {
            let mut all = Vec::new();
            paths(doc, &mut Vec::new(), &mut all);
            if all.is_empty() {
                return;
            }
            let path = pick_of(&all, *pick);
            if let Some(v) = get_mut(doc, &path) {
                *v = match edit {
                    TomlEdit::Replace { value, .. } => value.clone(),
                    _ => wrong_type(v),
                };
            }
        }
        TomlEdit::Insert { pick, key, value } => {
            let tables = paths_where(doc, |v| v.is_table());
            let path = pick_of(&tables, *pick);
            let pool = key_pool();
            if let Some(Value::Table(t)) = get_mut(doc, &path) {
                t.insert(pool[key % pool.len()].clone(), value.clone());
            }
        }
        TomlEdit::Grow { pick, len } => {
            let arrays = paths_where(doc, |v| v.is_array());
            if arrays.is_empty() {
                return;
            }
            let path = pick_of(&arrays, *pick);
            if let Some(Value::Array(a)) = get_mut(doc, &path) {
                if a.is_empty() {
                    a.push(Value::Integer(1));
                }
                let own = a.clone();
                a.extend(
                    own.iter()
                        .cycle()
                        .take(len.saturating_sub(own.len()))
                        .cloned(),
                );
            }
        }
    }
}

fn apply_text(text: &str, edit: &TextEdit) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let n = lines.len().max(1);
    match edit {
        TextEdit::Truncate { at } => {
            let chars: Vec<char> = text.chars().collect();
            return chars[..at % (chars.len() + 1)].iter().collect();
        }
        TextEdit::Bytes { at, bytes } => {
            let mut b = text.as_bytes().to_vec();
            let at = at % (b.len() + 1);
            for (i, x) in bytes.iter().enumerate() {
                match b.get_mut(at + i) {
                    Some(slot) => *slot = *x,
                    None => b.push(*x),
                }
            }
            return String::from_utf8_lossy(&b).into_owned();
        }
        TextEdit::DropLine { line } if !lines.is_empty() => {
            lines.remove(line % n);
        }
        TextEdit::DuplicateLine { line } if !lines.is_empty() => {
            let l = lines[line % n].clone();
            lines.insert(line % n, l);
        }
        TextEdit::SwapLines { a, b } if !lines.is_empty() => lines.swap(a % n, b % n),
        TextEdit::TruncateLine { line, at } if !lines.is_empty() => {
            let l = &mut lines[line % n];
            *l = l.chars().take(at % (l.chars().count() + 1)).collect();
        }
        TextEdit::DuplicateSection { pick } => {
            let headers: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].trim_start().starts_with('['))
                .collect();
            if let Some(&start) = headers.get(pick % headers.len().max(1)) {
                let end = headers
                    .iter()
                    .copied()
                    .find(|&h| h > start)
                    .unwrap_or(lines.len());
                let block = lines[start..end].to_vec();
                lines.extend(block);
            }
        }
        _ => {}
    }
    lines.join("\n") + "\n"
}

/// The text of `case` applied to `seeds`, and the seed's path.
fn mutate_toml(case: &TomlCase, seeds: &[Seed]) -> (String, PathBuf) {
    let seed = &seeds[case.seed % seeds.len()];
    let mut text = if case.toml.is_empty() {
        seed.text.clone()
    } else {
        let mut doc = Value::Table(seed.table.clone());
        for e in &case.toml {
            apply_toml(&mut doc, e);
        }
        // The writer refuses some documents (a table inside an array of values, ...); the
        // seed's text is then fuzzed by the text edits alone.
        toml::to_string(&doc).unwrap_or_else(|_| seed.text.clone())
    };
    for e in &case.text {
        text = apply_text(&text, e);
    }
    (text, seed.path.clone())
}

// ---- properties of the TOML loaders ----

/// `(line, column)` lies inside `text` (or just past its end), 1-based, the column counting
/// characters.
fn located(text: &str, line: usize, column: usize) -> Result<(), TestCaseError> {
    let n_lines = text.split('\n').count();
    prop_assert!(
        (1..=n_lines).contains(&line),
        "line {line} of a text of {n_lines} lines"
    );
    let chars = text.split('\n').nth(line - 1).unwrap().chars().count();
    prop_assert!(
        (1..=chars + 1).contains(&column),
        "column {column} of line {line}, which has {chars} characters"
    );
    Ok(())
}

/// A robot error is located in `text` when `text` is the robot file's (None: another file).
fn check_robot_error(e: &RobotError, text: Option<&str>, path: &Path) -> Result<(), TestCaseError> {
    let shown = e.to_string();
    prop_assert!(
        shown.starts_with(&path.display().to_string()),
        "{shown:?} does not name {}",
        path.display()
    );
    match e {
        RobotError::Parse { line, column, .. } => {
            if let Some(text) = text {
                located(text, *line, *column)?;
            }
        }
        RobotError::Invalid {
            line,
            column,
            field,
            ..
        } => {
            prop_assert!(!field.is_empty(), "{shown}");
            if let Some(text) = text {
                located(text, *line, *column)?;
            }
        }
        RobotError::Io { .. } => prop_assert!(text.is_none(), "{shown}"),
        _ => {}
    }
    Ok(())
}

fn check_robot(text: &str, path: &Path) -> Result<(), TestCaseError> {
    match Robot::from_toml_str(text, path) {
        Ok(r) => {
            prop_assert!(r.n_segments() >= 1);
            prop_assert!(r.total_length_m().is_finite() && r.total_length_m() > 0.0);
            for s in &r.segments {
                prop_assert!(s.disks >= 1 && s.length_m > 0.0 && s.length_m.is_finite());
                prop_assert!(s.actuation.count >= 1);
            }
            Ok(())
        }
        Err(e) => check_robot_error(&e, Some(text), path),
    }
}

fn check_scene(text: &str, path: &Path) -> Result<(), TestCaseError> {
    match Scenario::from_toml_str(text, path) {
        Ok(s) => {
            prop_assert_eq!(
                Some(s.name.as_str()),
                path.file_stem().and_then(|x| x.to_str())
            );
            prop_assert!(
                s.duration_s.is_finite() && s.duration_s > 0.0,
                "{}",
                s.duration_s
            );
            prop_assert!(s.trials >= 1);
            prop_assert_eq!(s.trajectory.n_segments(), s.robot.n_segments());
            // Parsing only: the trajectory is evaluated at its ends, never run.
            for t in [0.0, s.trajectory.end_s(), s.duration_s] {
                let (psi, psi_dot) = s.trajectory.at(t);
                prop_assert_eq!(psi.len(), s.robot.n_segments());
                prop_assert_eq!(psi_dot.len(), s.robot.n_segments());
            }
            Ok(())
        }
        Err(e) => {
            let shown = e.to_string();
            prop_assert!(
                shown.starts_with(&path.display().to_string()),
                "{shown:?} does not name {}",
                path.display()
            );
            match &e {
                ScenarioError::Parse { line, column, .. } => located(text, *line, *column)?,
                ScenarioError::Invalid {
                    line,
                    column,
                    field,
                    ..
                } => {
                    prop_assert!(!field.is_empty(), "{shown}");
                    located(text, *line, *column)?;
                }
                ScenarioError::Robot { source, .. } => {
                    let robot_path = match source {
                        RobotError::Io { path, .. }
                        | RobotError::Parse { path, .. }
                        | RobotError::Invalid { path, .. } => path.clone(),
                        _ => PathBuf::new(),
                    };
                    // The robot file is a shipped one (or another file the mutated `robot`
                    // names): it is not this text, so only its naming is checked.
                    check_robot_error(source, None, &robot_path)?;
                }
                _ => {}
            }
            Ok(())
        }
    }
}

// ---- CSV mutations ----

/// A change to a log at the CSV level; indices are taken modulo what there is.
#[derive(Debug, Clone)]
enum CsvEdit {
    /// Remove column `col` from every line (the header included).
    DropColumn {
        col: usize,
    },
    /// Swap two columns in the header only (mislabelled data) or in every line.
    SwapColumns {
        a: usize,
        b: usize,
        header_only: bool,
    },
    /// Repeat a header name (and its cells) at the end of every line.
    RepeatColumn {
        col: usize,
    },
    SetCell {
        line: usize,
        col: usize,
        text: String,
    },
    TruncateLine {
        line: usize,
        at: usize,
    },
    DropLine {
        line: usize,
    },
    DuplicateLine {
        line: usize,
    },
    SwapLines {
        a: usize,
        b: usize,
    },
    InsertLine {
        at: usize,
        text: String,
    },
    Crlf,
    Bytes {
        at: usize,
        bytes: Vec<u8>,
    },
}

fn absurd_cell() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => prop_oneof![
            Just("NaN"), Just("nan"), Just("inf"), Just("-inf"), Just("infinity"), Just("-1"),
            Just("1e308"), Just("1e309"), Just("-1e309"), Just("1e-400"), Just("5e-324"),
            Just(""), Just(" "), Just("abc"), Just("99999999999999999999999999"), Just("0x10"),
            Just("\"1\""), Just("\""), Just("\"a,b\""), Just("-0"), Just("\u{feff}1"), Just("1_000"),
        ]
        .prop_map(str::to_owned),
        2 => "[0-9eE.+-]{0,30}",
        1 => "\\PC{0,20}",
        1 => Just("9".repeat(5000)),
    ]
}

fn inserted_line() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        Just("# a comment".to_owned()),
        Just("#".to_owned()),
        Just("t".to_owned()),
        Just(",,,,,,".to_owned()),
        Just("\"".to_owned()),
        "[0-9,.eE-]{0,60}",
    ]
}

fn csv_edit() -> impl Strategy<Value = CsvEdit> {
    prop_oneof![
        1 => any::<usize>().prop_map(|col| CsvEdit::DropColumn { col }),
        1 => (any::<usize>(), any::<usize>(), any::<bool>())
            .prop_map(|(a, b, header_only)| CsvEdit::SwapColumns { a, b, header_only }),
        1 => any::<usize>().prop_map(|col| CsvEdit::RepeatColumn { col }),
        5 => (any::<usize>(), any::<usize>(), absurd_cell())
            .prop_map(|(line, col, text)| CsvEdit::SetCell { line, col, text }),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(line, at)| CsvEdit::TruncateLine { line, at }),
        1 => any::<usize>().prop_map(|line| CsvEdit::DropLine { line }),
        1 => any::<usize>().prop_map(|line| CsvEdit::DuplicateLine { line }),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| CsvEdit::SwapLines { a, b }),
        1 => (any::<usize>(), inserted_line()).prop_map(|(at, text)| CsvEdit::InsertLine { at, text }),
        1 => Just(CsvEdit::Crlf),
        1 => (any::<usize>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(at, bytes)| CsvEdit::Bytes { at, bytes }),
    ]
}

/// A fuzzed log: `rows` rows of the shipped log from `start`, as shipped or rewritten by
/// `write_log` for `n_written` segments, edited, then read for `n_read` segments.
#[derive(Debug, Clone)]
struct LogCase {
    start: usize,
    rows: usize,
    rewritten: bool,
    n_written: usize,
    n_read: usize,
    edits: Vec<CsvEdit>,
}

fn log_case() -> impl Strategy<Value = LogCase> {
    (
        0usize..260,
        0usize..24,
        any::<bool>(),
        0usize..=3,
        prop_oneof![4 => Just(None), 1 => (0usize..6).prop_map(Some)],
        prop::collection::vec(csv_edit(), 0..5),
    )
        .prop_map(
            |(start, rows, rewritten, n_written, n_read, edits)| LogCase {
                start,
                rows,
                rewritten,
                n_written,
                n_read: n_read.unwrap_or(if rewritten { n_written } else { 3 }),
                edits,
            },
        )
}

fn shipped_log_lines() -> &'static [String] {
    static LINES: OnceLock<Vec<String>> = OnceLock::new();
    LINES.get_or_init(|| {
        std::fs::read_to_string(Path::new(ROOT).join(LOG))
            .unwrap()
            .lines()
            .map(str::to_owned)
            .collect()
    })
}

fn apply_csv(lines: &mut Vec<String>, edit: &CsvEdit) {
    let n = lines.len().max(1);
    let cells = |l: &str| -> Vec<String> { l.split(',').map(str::to_owned).collect() };
    let width = lines.first().map_or(1, |h| cells(h).len()).max(1);
    let per_line = |lines: &mut Vec<String>, f: &dyn Fn(usize, &mut Vec<String>)| {
        for (i, l) in lines.iter_mut().enumerate() {
            let mut c = cells(l);
            f(i, &mut c);
            *l = c.join(",");
        }
    };
    match edit {
        CsvEdit::DropColumn { col } => per_line(lines, &|_, c| {
            if col % width < c.len() {
                c.remove(col % width);
            }
        }),
        CsvEdit::SwapColumns { a, b, header_only } => per_line(lines, &|i, c| {
            let (a, b) = (a % width, b % width);
            if (i == 0 || !header_only) && a < c.len() && b < c.len() {
                c.swap(a, b);
            }
        }),
        CsvEdit::RepeatColumn { col } => per_line(lines, &|_, c| {
            if let Some(x) = c.get(col % width).cloned() {
                c.push(x);
            }
        }),
        CsvEdit::SetCell { line, col, text } => {
            if let Some(l) = lines.get_mut(line % n) {
                let mut c = cells(l);
                let k = col % c.len();
                c[k] = text.clone();
                *l = c.join(",");
            }
        }
        CsvEdit::TruncateLine { line, at } => {
            if let Some(l) = lines.get_mut(line % n) {
                *l = l.chars().take(at % (l.chars().count() + 1)).collect();
            }
        }
        CsvEdit::DropLine { line } if !lines.is_empty() => {
            lines.remove(line % n);
        }
        CsvEdit::DuplicateLine { line } if !lines.is_empty() => {
            let l = lines[line % n].clone();
            lines.insert(line % n, l);
        }
        CsvEdit::SwapLines { a, b } if !lines.is_empty() => lines.swap(a % n, b % n),
        CsvEdit::InsertLine { at, text } => lines.insert(at % (lines.len() + 1), text.clone()),
        _ => {}
    }
}

/// The bytes of `case`.
fn mutate_log(case: &LogCase) -> Vec<u8> {
    let mut lines: Vec<String> = if case.rewritten {
        let end = (case.start + case.rows).min(log_samples().len());
        let samples: Vec<Sample> = log_samples()[case.start..end]
            .iter()
            .map(|s| {
                let mut s = s.clone();
                s.psi.truncate(case.n_written);
                s.psi_dot.truncate(case.n_written);
                s.sensors.truncate(case.n_written + 1);
                s.load_cells.clear();
                s
            })
            .collect();
        let mut out = Vec::new();
        write_log(&mut out, &samples, case.n_written).expect("the shipped samples are writable");
        String::from_utf8(out)
            .unwrap()
            .lines()
            .map(str::to_owned)
            .collect()
    } else {
        let all = shipped_log_lines();
        let body = &all[(1 + case.start).min(all.len())..];
        std::iter::once(all[0].clone())
            .chain(body.iter().take(case.rows).cloned())
            .collect()
    };
    for e in &case.edits {
        apply_csv(&mut lines, e);
    }
    let crlf = case.edits.iter().any(|e| matches!(e, CsvEdit::Crlf));
    let mut bytes = lines.join(if crlf { "\r\n" } else { "\n" }).into_bytes();
    bytes.push(b'\n');
    for e in &case.edits {
        if let CsvEdit::Bytes { at, bytes: b } = e {
            let at = at % (bytes.len() + 1);
            for (i, x) in b.iter().enumerate() {
                match bytes.get_mut(at + i) {
                    Some(slot) => *slot = *x,
                    None => bytes.push(*x),
                }
            }
        }
    }
    bytes
}

/// Hands out its data 5 bytes at a time (past a BOM's 3, which csv strips from a first read
/// only when the read holds all of it).
struct FiveBytes<'a>(&'a [u8]);

impl std::io::Read for FiveBytes<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = buf.len().min(self.0.len()).min(5);
        buf[..n].copy_from_slice(&self.0[..n]);
        self.0 = &self.0[n..];
        Ok(n)
    }
}

fn check_log(data: &[u8], n: usize) -> Result<(), TestCaseError> {
    // The reader streams: read 5 bytes at a time, the log gives the same samples or error.
    let whole = read_log_from(data, "fuzz.csv", n);
    let streamed = read_log_from(FiveBytes(data), "fuzz.csv", n);
    match (&whole, &streamed) {
        (Ok(a), Ok(b)) => prop_assert!(a == b, "the samples differ"),
        (Err(a), Err(b)) => prop_assert_eq!(a.to_string(), b.to_string()),
        _ => prop_assert!(
            false,
            "{:?} but in pieces {:?}",
            whole.is_ok(),
            streamed.is_ok()
        ),
    }
    match whole {
        Ok(log) => {
            prop_assert!(!log.samples.is_empty());
            prop_assert_eq!(log.n_segments, n);
            let mut previous = f64::NEG_INFINITY;
            for s in &log.samples {
                prop_assert!(s.t_s.is_finite() && s.t_s > previous, "t = {}", s.t_s);
                previous = s.t_s;
                prop_assert_eq!(s.psi.len(), n);
                prop_assert_eq!(s.psi_dot.len(), n);
                prop_assert_eq!(s.sensors.len(), n + 1);
                prop_assert!(s.load_cells.is_empty());
                for p in &s.psi {
                    prop_assert!(p.theta_l.is_finite() && p.delta.is_finite());
                }
                for p in &s.psi_dot {
                    prop_assert!(p.theta_l_dot.is_finite() && p.delta_dot.is_finite());
                }
                for pose in s.sensors.iter().flatten() {
                    prop_assert!(pose.translation.vector.iter().all(|x| x.is_finite()));
                    let norm = pose.rotation.quaternion().norm();
                    prop_assert!((norm - 1.0).abs() < 1e-9, "|q| = {norm}");
                }
            }
            Ok(())
        }
        Err(e) => {
            let shown = e.to_string();
            prop_assert!(shown.starts_with("fuzz.csv"), "{shown:?}");
            let io_or_writing = matches!(e, LogError::Io { .. } | LogError::InvalidSample { .. });
            prop_assert!(!io_or_writing, "{}", shown);
            if let Some(line) = e.line() {
                // Line ends are LF, CRLF or a lone CR, as the reader counts them.
                let lone_cr = data
                    .windows(2)
                    .filter(|w| w[0] == b'\r' && w[1] != b'\n')
                    .count()
                    + usize::from(data.last() == Some(&b'\r'));
                let n_lines = data.iter().filter(|&&b| b == b'\n').count() + lone_cr + 1;
                prop_assert!(
                    (1..=n_lines as u64).contains(&line),
                    "{shown}: line {line} of {n_lines}"
                );
            }
            Ok(())
        }
    }
}

// ---- the sample stream ----

#[derive(Debug, Clone)]
enum TimeEdit {
    Keep,
    /// The previous sample's time again.
    Repeat,
    /// Before the previous sample's time by this much.
    Back(f64),
    /// This sample and every later one this much later.
    Gap(f64),
    Set(f64),
}

#[derive(Debug, Clone)]
enum PoseEdit {
    Keep,
    Dropout,
    Position(f64),
    /// The quaternion scaled by this (off the unit sphere), built unchecked.
    Scale(f64),
    /// An arbitrary quaternion, built unchecked.
    Quaternion([f64; 4]),
}

#[derive(Debug, Clone)]
enum VecEdit {
    Keep,
    /// Entry `i` (modulo the length) becomes `x` in its first or second field.
    Entry {
        i: usize,
        second: bool,
        x: f64,
    },
    Len(usize),
}

#[derive(Debug, Clone)]
enum CellsEdit {
    Keep,
    None,
    Tension {
        i: usize,
        x: f64,
    },
    Len(usize),
    Time(f64),
    /// This many readings in this sample.
    Many(usize),
}

#[derive(Debug, Clone)]
struct SampleEdit {
    time: TimeEdit,
    poses: Vec<(usize, PoseEdit)>,
    /// The sensors vector cut to (or padded with dropouts to) this length.
    sensors_len: Option<usize>,
    psi: VecEdit,
    psi_dot: VecEdit,
    cells: CellsEdit,
    /// The tracker's distortion indicators replaced by these (any length, any value).
    indicators: Option<Vec<Option<f64>>>,
}

fn time_edit() -> impl Strategy<Value = TimeEdit> {
    prop_oneof![
        20 => Just(TimeEdit::Keep),
        2 => Just(TimeEdit::Repeat),
        1 => prop_oneof![Just(1e-9), Just(0.1), Just(10.0), Just(1e300)].prop_map(TimeEdit::Back),
        1 => prop_oneof![Just(1.0), Just(1e6), Just(1e12), Just(1e300)].prop_map(TimeEdit::Gap),
        1 => absurd_f64().prop_map(TimeEdit::Set),
    ]
}

fn pose_edit() -> impl Strategy<Value = PoseEdit> {
    prop_oneof![
        4 => Just(PoseEdit::Dropout),
        2 => absurd_f64().prop_map(PoseEdit::Position),
        2 => prop_oneof![Just(0.0), Just(2.0), Just(1e6), Just(1e-200), Just(-1.0), absurd_f64()]
            .prop_map(PoseEdit::Scale),
        1 => [absurd_f64(), absurd_f64(), absurd_f64(), absurd_f64()].prop_map(PoseEdit::Quaternion),
        1 => Just(PoseEdit::Keep),
    ]
}

fn vec_edit() -> impl Strategy<Value = VecEdit> {
    prop_oneof![
        30 => Just(VecEdit::Keep),
        2 => (any::<usize>(), any::<bool>(), absurd_f64())
            .prop_map(|(i, second, x)| VecEdit::Entry { i, second, x }),
        1 => (0usize..6).prop_map(VecEdit::Len),
    ]
}

fn cells_edit() -> impl Strategy<Value = CellsEdit> {
    prop_oneof![
        20 => Just(CellsEdit::Keep),
        2 => Just(CellsEdit::None),
        2 => (any::<usize>(), absurd_f64()).prop_map(|(i, x)| CellsEdit::Tension { i, x }),
        1 => (0usize..20).prop_map(CellsEdit::Len),
        1 => absurd_f64().prop_map(CellsEdit::Time),
        1 => (0usize..50).prop_map(CellsEdit::Many),
    ]
}

fn sample_edit() -> impl Strategy<Value = SampleEdit> {
    (
        time_edit(),
        prop_oneof![
            12 => Just(Vec::new()),
            1 => prop::collection::vec((0usize..4, pose_edit()), 1..3),
        ],
        prop_oneof![20 => Just(None), 1 => (0usize..7).prop_map(Some)],
        vec_edit(),
        vec_edit(),
        cells_edit(),
        prop_oneof![
            20 => Just(None),
            1 => prop::collection::vec(prop::option::of(absurd_f64()), 0..7).prop_map(Some),
        ],
    )
        .prop_map(
            |(time, poses, sensors_len, psi, psi_dot, cells, indicators)| SampleEdit {
                time,
                poses,
                sensors_len,
                psi,
                psi_dot,
                cells,
                indicators,
            },
        )
}

/// A fuzzed stream: the shipped log's samples from `start`, one edit each.
#[derive(Debug, Clone)]
struct StreamCase {
    start: usize,
    edits: Vec<SampleEdit>,
}

fn stream_case() -> impl Strategy<Value = StreamCase> {
    (0usize..200, prop::collection::vec(sample_edit(), 1..60))
        .prop_map(|(start, edits)| StreamCase { start, edits })
}

fn edit_pose(pose: &mut Option<Iso3>, edit: &PoseEdit) {
    let Some(p) = pose else { return };
    match edit {
        PoseEdit::Keep => {}
        PoseEdit::Dropout => *pose = None,
        PoseEdit::Position(x) => p.translation = Translation3::new(*x, p.translation.y, *x),
        PoseEdit::Scale(k) => {
            p.rotation = UnitQuaternion::new_unchecked(p.rotation.quaternion() * *k);
        }
        PoseEdit::Quaternion([w, i, j, k]) => {
            p.rotation = UnitQuaternion::new_unchecked(Quaternion::new(*w, *i, *j, *k));
        }
    }
}

fn edit_pairs<T: Copy>(v: &mut Vec<T>, edit: &VecEdit, set: impl Fn(&mut T, bool, f64), fill: T) {
    match edit {
        VecEdit::Keep => {}
        VecEdit::Entry { i, second, x } => {
            if !v.is_empty() {
                let n = v.len();
                set(&mut v[i % n], *second, *x);
            }
        }
        VecEdit::Len(n) => v.resize(*n, fill),
    }
}

fn stream_samples(case: &StreamCase) -> Vec<Sample> {
    let base = log_samples();
    let mut offset = 0.0;
    let mut previous_t = f64::NAN;
    let mut out: Vec<Sample> = Vec::with_capacity(case.edits.len());
    for (i, e) in case.edits.iter().enumerate() {
        let mut s = base[(case.start + i) % base.len()].clone();
        s.t_s = match e.time {
            TimeEdit::Keep => s.t_s + offset,
            TimeEdit::Repeat => previous_t,
            TimeEdit::Back(d) => previous_t - d,
            TimeEdit::Gap(g) => {
                offset += g;
                s.t_s + offset
            }
            TimeEdit::Set(t) => t,
        };
        if s.t_s.is_nan() && i == 0 {
            s.t_s = base[case.start % base.len()].t_s;
        }
        previous_t = s.t_s;
        for (k, p) in &e.poses {
            if let Some(pose) = s.sensors.get_mut(*k) {
                edit_pose(pose, p);
            }
        }
        if let Some(n) = e.sensors_len {
            s.sensors.resize(n, None);
        }
        if let Some(q) = &e.indicators {
            s.indicators.clone_from(q);
        }
        edit_pairs(
            &mut s.psi,
            &e.psi,
            |p, second, x| {
                if second {
                    p.delta = x
                } else {
                    p.theta_l = x
                }
            },
            axode::sample::Psi {
                theta_l: std::f64::consts::FRAC_PI_2,
                delta: 0.0,
            },
        );
        edit_pairs(
            &mut s.psi_dot,
            &e.psi_dot,
            |p, second, x| {
                if second {
                    p.delta_dot = x
                } else {
                    p.theta_l_dot = x
                }
            },
            Default::default(),
        );
        for r in &mut s.load_cells {
            r.t_s = s.t_s;
        }
        match &e.cells {
            CellsEdit::Keep => {}
            CellsEdit::None => s.load_cells.clear(),
            CellsEdit::Tension { i, x } => {
                let t = &mut s.load_cells[0].tension_n;
                let n = t.len();
                t[i % n] = *x;
            }
            CellsEdit::Len(n) => s.load_cells[0].tension_n.resize(*n, 1.0),
            CellsEdit::Time(t) => s.load_cells[0].t_s = *t,
            CellsEdit::Many(n) => {
                let r = s.load_cells[0].clone();
                s.load_cells = vec![r; *n];
            }
        }
        out.push(s);
    }
    out
}

/// Every registered method, built with its defaults on the bajo2012 robot (uncalibrated, for
/// a method calibrated only for other robots, such as `tip-twist` for DESectBot).
fn pipelines() -> Vec<Pipeline> {
    METHODS
        .iter()
        .map(|info| {
            let build =
                |m: &MethodConfig| Pipeline::of_method(robot(), m, &PipelineConfig::default());
            build(&MethodConfig::default_of(info))
                .or_else(
                    |e| match e.to_string().contains("no free-motion calibration") {
                        true => build(
                            &MethodConfig::parse(&format!("{}:calibrated=false", info.name))
                                .expect("a method without a calibration takes calibrated=false"),
                        ),
                        false => Err(e),
                    },
                )
                .unwrap_or_else(|e| panic!("{} does not build with its defaults: {e}", info.name))
        })
        .collect()
}

/// Feeds `samples` to every method: each push is `Ok` (with events about segments the robot
/// has) or `Err`, and the outcomes stay readable. A method that refused a sample is fed the
/// next ones too, as a viewer that shows the error and carries on would.
fn check_stream(samples: &[Sample]) -> Result<(), TestCaseError> {
    let n = robot().n_segments();
    for mut p in pipelines() {
        for s in samples {
            match p.push(s) {
                Ok(events) => {
                    for e in events {
                        let segment = match e {
                            PipelineEvent::WindowStarted { segment, .. }
                            | PipelineEvent::WindowReset { segment, .. }
                            | PipelineEvent::Detected { segment, .. }
                            | PipelineEvent::Localized { segment, .. } => segment,
                            // A guard's fault names mounted sensors (0..=n) and, for a
                            // backbone's distance, a segment the robot has.
                            PipelineEvent::SensorFault { fault }
                            | PipelineEvent::SensorResumed { fault } => {
                                prop_assert!(fault.sensors.iter().all(|&id| id <= n));
                                fault.segment.unwrap_or(1)
                            }
                        };
                        prop_assert!((1..=n).contains(&segment), "{}", p.method().name);
                    }
                }
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }
        prop_assert_eq!(p.outcomes().len(), n);
        for k in 1..=n {
            let _ = p.records(k);
        }
    }
    Ok(())
}

// ---- the targets ----

proptest! {
    #![proptest_config(ProptestConfig::with_cases(CI_CASES))]

    #[test]
    fn scenes_parse_or_point_at_the_error(case in toml_case()) {
        let (text, path) = mutate_toml(&case, scene_seeds());
        check_scene(&text, &path)?;
    }

    #[test]
    fn robots_parse_or_point_at_the_error(case in toml_case()) {
        let (text, path) = mutate_toml(&case, robot_seeds());
        check_robot(&text, &path)?;
    }

    #[test]
    fn logs_read_or_point_at_the_line(case in log_case()) {
        check_log(&mutate_log(&case), case.n_read)?;
    }

    #[test]
    fn arbitrary_bytes_never_panic_a_parser(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        check_scene(&text, &Path::new(ROOT).join("scenes/fuzz.toml"))?;
        check_robot(&text, Path::new("fuzz-robot.toml"))?;
        check_log(&bytes, 3)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(CI_CASES / 2))]

    #[test]
    fn every_method_takes_any_sample_stream(case in stream_case()) {
        check_stream(&stream_samples(&case))?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(long_cases(30)))]

    #[test]
    #[ignore = "long fuzzing run: cargo test --release --test fuzz -- --ignored"]
    fn long_scenes(case in toml_case()) {
        let (text, path) = mutate_toml(&case, scene_seeds());
        check_scene(&text, &path)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(long_cases(25)))]

    #[test]
    #[ignore = "long fuzzing run: cargo test --release --test fuzz -- --ignored"]
    fn long_robots(case in toml_case()) {
        let (text, path) = mutate_toml(&case, robot_seeds());
        check_robot(&text, &path)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(long_cases(30)))]

    #[test]
    #[ignore = "long fuzzing run: cargo test --release --test fuzz -- --ignored"]
    fn long_logs(case in log_case()) {
        check_log(&mutate_log(&case), case.n_read)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(long_cases(10)))]

    #[test]
    #[ignore = "long fuzzing run: cargo test --release --test fuzz -- --ignored"]
    fn long_bytes(bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
        let text = String::from_utf8_lossy(&bytes);
        check_scene(&text, &Path::new(ROOT).join("scenes/fuzz.toml"))?;
        check_robot(&text, Path::new("fuzz-robot.toml"))?;
        check_log(&bytes, 3)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(long_cases(5)))]

    #[test]
    #[ignore = "long fuzzing run: cargo test --release --test fuzz -- --ignored"]
    fn long_streams(case in stream_case()) {
        check_stream(&stream_samples(&case))?;
    }
}

// ---- crashes found, kept ----

/// Found by `every_method_takes_any_sample_stream`: a load-cell reading with fewer tensions
/// than the robot has lines indexed past its end in the statics (`contact_residual`) of
/// `kastner`, `fused` and `beam`. The pipeline now refuses it, naming the sample.
#[test]
fn regression_load_cell_reading_of_the_wrong_length_is_an_error() {
    for len in [0, 1, 8, 10] {
        let mut sample = log_samples()[0].clone();
        sample.load_cells[0].tension_n.truncate(len);
        sample.load_cells[0].tension_n.resize(len, 1.0);
        for mut p in pipelines() {
            let err = p.push(&sample).expect_err(&p.method().name);
            assert!(
                matches!(err, PipelineError::LoadCellShape { got, expected: 9, .. } if got == len),
                "{}: {err}",
                p.method().name
            );
        }
    }
    // The right length still runs.
    for mut p in pipelines() {
        let events = p.push(&log_samples()[0]).unwrap();
        assert!(events.len() <= robot().n_segments(), "{events:?}");
    }
}

/// Found by `every_method_takes_any_sample_stream`: a NaN ψ made the pose of a segment's end
/// disk from a NaN rotation matrix, and nalgebra's `UnitQuaternion::from_matrix` iterates until
/// it converges, which NaN never does: `pose-residual` hung. `math::iso3` bounds the iterations.
#[test]
fn regression_nan_psi_does_not_hang_the_pose_fit() {
    let q = axode::math::iso3(
        &axode::math::Vec3::zeros(),
        &axode::math::Mat3::from_element(f64::NAN),
    );
    assert!(q.rotation.quaternion().coords.iter().all(|x| x.is_nan()));
    let r = axode::math::iso3(&axode::math::Vec3::zeros(), &axode::math::Mat3::identity());
    assert_eq!(r.rotation, UnitQuaternion::identity());
    for x in [f64::NAN, f64::INFINITY, 1e308] {
        let mut samples = log_samples()[..5].to_vec();
        for s in &mut samples {
            s.psi[1].theta_l = x;
        }
        for mut p in pipelines() {
            for s in &samples {
                // Ok or Err, but an answer.
                let _ = p.push(s);
            }
            assert_eq!(p.outcomes().len(), robot().n_segments());
        }
    }
}

// ---- the mutators do what they say ----

#[test]
fn mutators_change_the_seed_as_described() {
    let seeds = scene_seeds();
    let unchanged = TomlCase {
        seed: 0,
        toml: vec![],
        text: vec![],
    };
    assert_eq!(mutate_toml(&unchanged, seeds).0, seeds[0].text);
    // Replacing every value in turn reaches `duration_s` of the first scene.
    let nan_duration = (0..200).find_map(|pick| {
        let case = TomlCase {
            seed: 0,
            toml: vec![TomlEdit::Replace {
                pick,
                value: Value::Float(f64::NAN),
            }],
            text: vec![],
        };
        let (text, _) = mutate_toml(&case, seeds);
        text.contains("duration_s = nan").then_some(text)
    });
    assert!(nan_duration.is_some());
    let log = mutate_log(&LogCase {
        start: 0,
        rows: 3,
        rewritten: true,
        n_written: 1,
        n_read: 1,
        edits: vec![CsvEdit::DuplicateLine { line: 2 }],
    });
    let text = String::from_utf8(log).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 5, "{text}");
    assert_eq!(lines[2], lines[3]);
    assert!(matches!(
        read_log_from(text.as_bytes(), "fuzz.csv", 1),
        Err(LogError::NonIncreasingTime { line: 4, .. })
    ));
}
