//! Replay log (CSV): round trips, column order, comments, ignored columns, dropouts, and every
//! error case with its variant, line and column.

use axode::math::{Iso3, Quat, Vec3};
use axode::replay::{
    read_log, read_log_from, scan_log, write_log, write_log_file, LogError, LogStream, ReplayLog,
};
use axode::sample::{BaseJoints, BaseRates, Psi, PsiDot, Sample};
use proptest::prelude::*;

fn read(text: &str, n: usize) -> Result<ReplayLog, LogError> {
    read_log_from(text.as_bytes(), "log.csv", n)
}

fn pose(p: [f64; 3], axis: [f64; 3], angle: f64) -> Iso3 {
    let axis = nalgebra::Unit::new_normalize(Vec3::new(axis[0], axis[1], axis[2]));
    Iso3::from_parts(
        nalgebra::Translation3::new(p[0], p[1], p[2]),
        Quat::from_axis_angle(&axis, angle),
    )
}

/// Two segments, sensors 0 and 2 tracked, sensor 1 never; sensor 2 drops out in sample 1.
fn samples() -> Vec<Sample> {
    (0..4)
        .map(|i| {
            let t = 0.04 * i as f64 + 0.1;
            let dropout = i == 1;
            Sample {
                t_s: t,
                psi: vec![
                    Psi {
                        theta_l: std::f64::consts::FRAC_PI_2 - 0.1 * t,
                        delta: 1.0 / 3.0,
                    },
                    Psi {
                        theta_l: 1.2345678901234567,
                        delta: -0.0,
                    },
                ],
                psi_dot: vec![
                    PsiDot {
                        theta_l_dot: -0.1,
                        delta_dot: 0.0,
                    },
                    PsiDot {
                        theta_l_dot: 1e-300,
                        delta_dot: 5e-324,
                    },
                ],
                base: Default::default(),
                base_dot: Default::default(),
                sensors: vec![
                    Some(pose([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.0)),
                    None,
                    if dropout {
                        None
                    } else {
                        Some(pose(
                            [0.01 * t, -0.2, 0.123456789],
                            [1.0, 2.0, 3.0],
                            0.7 + t,
                        ))
                    },
                ],
                indicators: Vec::new(),
                load_cells: Vec::new(),
            }
        })
        .collect()
}

/// Every f64 of a sample, as bits, so that -0.0 vs 0.0 and last-ulp changes are caught.
fn bits(s: &Sample) -> Vec<u64> {
    let mut v = vec![s.t_s.to_bits()];
    for (p, d) in s.psi.iter().zip(&s.psi_dot) {
        v.extend(
            [p.theta_l, p.delta, d.theta_l_dot, d.delta_dot]
                .iter()
                .map(|x| x.to_bits()),
        );
    }
    for pose in &s.sensors {
        match pose {
            None => v.push(u64::MAX), // not the bits of any finite f64 written
            Some(p) => {
                let (t, q) = (p.translation.vector, p.rotation);
                v.extend(
                    [t.x, t.y, t.z, q.w, q.i, q.j, q.k]
                        .iter()
                        .map(|x| x.to_bits()),
                );
            }
        }
    }
    v
}

fn assert_same(a: &[Sample], b: &[Sample]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.psi.len(), y.psi.len());
        assert_eq!(x.sensors.len(), y.sensors.len());
        assert_eq!(bits(x), bits(y), "{x:?}\n{y:?}");
    }
}

fn to_text(samples: &[Sample], n: usize) -> String {
    let mut out = Vec::new();
    write_log(&mut out, samples, n).unwrap();
    String::from_utf8(out).unwrap()
}

/// The header for `n` segments and the given sensors, in the writer's order.
fn header(n: usize, sensors: &[usize]) -> Vec<String> {
    let mut cols = vec!["t".to_owned()];
    for k in 1..=n {
        for c in ["theta_l", "delta", "theta_l_dot", "delta_dot"] {
            cols.push(format!("{c}.{k}"));
        }
    }
    for &s in sensors {
        for f in ["x", "y", "z", "qw", "qx", "qy", "qz"] {
            cols.push(format!("sensor{s}.{f}"));
        }
    }
    cols
}

/// A valid log text for 1 segment and sensor 1: header (line 1), then one line per row given.
fn log1(rows: &[&str]) -> String {
    let mut s = header(1, &[1]).join(",");
    s.push('\n');
    for r in rows {
        s.push_str(r);
        s.push('\n');
    }
    s
}

const ROW0: &str = "0,1.5,0,0,0,0.1,0.2,0.3,1,0,0,0";
const ROW1: &str = "0.04,1.5,0,0,0,0.1,0.2,0.3,0,1,0,0";

fn expect_cell(e: LogError, line: u64, column: &str, contains: &str) {
    match &e {
        LogError::Cell {
            line: l,
            column: c,
            message,
            source_name,
        } => {
            assert_eq!(*l, line, "{e}");
            assert_eq!(c, column, "{e}");
            assert!(message.contains(contains), "{e}");
            assert_eq!(source_name, "log.csv");
        }
        _ => panic!("expected a Cell error, got {e:?}"),
    }
}

#[test]
fn round_trip_is_bit_exact_with_dropouts() {
    let s = samples();
    let text = to_text(&s, 2);
    let log = read(&text, 2).unwrap();
    assert_same(&log.samples, &s);
    assert_eq!(log.n_segments, 2);
    // Sensor 1 is absent in every sample: omitted from the header.
    assert_eq!(log.sensors_present, vec![0, 2]);
    assert!(!text.contains("sensor1."));
    assert_eq!(log.dropouts, 1);
    assert!(log.ignored_columns.is_empty());
    // A dropout is 7 empty cells.
    assert!(text.lines().nth(2).unwrap().ends_with(",,,,,,,"), "{text}");
}

/// The base joints (seed 001's d, φ) round-trip bit for bit in their four columns, which a
/// fixed-base log leaves out; three of the four are an error naming the fourth.
#[test]
fn base_joints_round_trip_and_a_fixed_base_writes_none() {
    let mut s = samples();
    assert!(!to_text(&s, 2).contains("base."));
    for (i, x) in s.iter_mut().enumerate() {
        x.base = BaseJoints {
            insertion_m: 0.001 * i as f64 + 1.0 / 3.0e2,
            roll_rad: -0.1 * i as f64,
        };
        x.base_dot = BaseRates {
            insertion_m_s: 1e-300,
            roll_rad_s: -0.1,
        };
    }
    let text = to_text(&s, 2);
    let first = text.lines().next().unwrap();
    assert!(first.contains("base.insertion,base.roll,base.insertion_dot,base.roll_dot"));
    let log = read(&text, 2).unwrap();
    assert_same(&log.samples, &s);
    for (a, b) in log.samples.iter().zip(&s) {
        assert_eq!(a.base, b.base);
        assert_eq!(a.base_dot, b.base_dot);
    }
    let cut = text.replace(",base.roll_dot", ",something_else");
    match read(&cut, 2) {
        Err(LogError::MissingColumn { column, .. }) => assert_eq!(column, "base.roll_dot"),
        other => panic!("{other:?}"),
    }
}

/// The tracker's distortion indicators round-trip bit for bit in one optional column per
/// sensor that has one (an empty cell is none that row); a negative or non-numeric one is an
/// error naming its line and column.
#[test]
fn distortion_indicators_round_trip_and_are_checked() {
    let mut s = samples();
    assert!(!to_text(&s, 2).contains("indicator"));
    for (i, x) in s.iter_mut().enumerate() {
        // Sensor 0 always, sensor 2 except where it dropped out, sensor 1 never.
        x.indicators = vec![
            Some(1e-4 * i as f64 + 1.0 / 3.0e4),
            None,
            x.sensors[2].map(|_| 2.5e-6 * (i + 1) as f64),
        ];
    }
    let text = to_text(&s, 2);
    let first = text.lines().next().unwrap();
    assert!(
        first.ends_with(",sensor0.indicator,sensor2.indicator"),
        "{first}"
    );
    let log = read(&text, 2).unwrap();
    assert_same(&log.samples, &s);
    for (a, b) in log.samples.iter().zip(&s) {
        let bits = |v: &[Option<f64>]| v.iter().map(|q| q.map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(&a.indicators), bits(&b.indicators));
    }
    assert!(log.ignored_columns.is_empty());

    let mut text = header(1, &[1]).join(",");
    text.push_str(",sensor1.indicator\n");
    text.push_str(&format!("{ROW0},0.0002\n{ROW1},\n"));
    let log = read(&text, 1).unwrap();
    assert_eq!(log.samples[0].indicators, vec![None, Some(0.0002)]);
    assert_eq!(log.samples[1].indicators, vec![None, None]);
    let bad = text.replace(",0.0002", ",-0.0002");
    expect_cell(read(&bad, 1).unwrap_err(), 2, "sensor1.indicator", "≥ 0");
    let bad = text.replace(",0.0002", ",much");
    expect_cell(
        read(&bad, 1).unwrap_err(),
        2,
        "sensor1.indicator",
        "not a number",
    );
    // The writer refuses what would not read back.
    let mut s = samples();
    s[1].indicators = vec![Some(f64::NAN)];
    assert!(matches!(
        write_log(Vec::new(), &s, 2),
        Err(LogError::InvalidSample { index: 1, .. })
    ));
}

#[test]
fn round_trip_through_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    let s = samples();
    write_log_file(&path, &s, 2).unwrap();
    let log = read_log(&path, 2).unwrap();
    assert_same(&log.samples, &s);
}

/// The stream yields the rows one at a time as `read_log` collects them; the first pass of
/// `axode replay` counts what `read_log` counts; a bad last row comes after every good sample,
/// with its line, and ends the stream.
#[test]
fn the_stream_gives_the_samples_one_by_one_and_a_late_error_last() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    let s = samples();
    write_log_file(&path, &s, 2).unwrap();
    let log = read_log(&path, 2).unwrap();
    let summary = scan_log(&path, 2).unwrap();
    assert_eq!(summary.samples, s.len());
    assert_eq!(summary.dropouts, log.dropouts);
    assert_eq!(summary.dropouts, 1, "sensor 2 in sample 1");
    assert_eq!(summary.sensors_present, log.sensors_present);
    assert_eq!(summary.ignored_columns, log.ignored_columns);

    let mut text = std::fs::read_to_string(&path).unwrap();
    let header = text.lines().next().unwrap().to_owned();
    text.push_str("# a comment\n\n");
    text.push_str(&format!(
        "9{}\n",
        ",x".repeat(header.split(',').count() - 1)
    ));
    let mut stream = LogStream::new(text.as_bytes(), "late.csv", 2).unwrap();
    let mut read = Vec::new();
    let mut errors = 0;
    for sample in stream.by_ref() {
        match sample {
            Ok(sample) => read.push(sample),
            Err(e) => {
                errors += 1;
                // Header, 4 rows, the comment and the blank line: the bad row is line 8.
                assert_eq!(e.line(), Some(8), "{e}");
                assert_eq!(read.len(), s.len(), "every good row came first");
                assert!(e.to_string().starts_with("late.csv:8: column "), "{e}");
            }
        }
    }
    assert_eq!(errors, 1);
    assert_same(&read, &s);
    assert_eq!(stream.samples(), s.len());
    assert!(stream.next().is_none(), "the stream ends after its error");
    assert!(matches!(
        LogStream::new(text.as_bytes(), "late.csv", 2)
            .unwrap()
            .summary(),
        Err(LogError::Cell { line: 8, .. })
    ));
}

#[test]
fn missing_file_is_io_error_naming_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nope.csv");
    let e = read_log(&path, 1).unwrap_err();
    assert!(
        matches!(&e, LogError::Io { path: p, .. } if *p == path),
        "{e:?}"
    );
    assert!(e.to_string().contains("nope.csv"));
}

/// Rewrites a CSV text with its columns in the order `perm` (indices into the old header).
fn permute(text: &str, perm: &[usize]) -> String {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(text.as_bytes());
    let mut wtr = csv::Writer::from_writer(Vec::new());
    for rec in rdr.records() {
        let rec = rec.unwrap();
        wtr.write_record(perm.iter().map(|&i| &rec[i])).unwrap();
    }
    String::from_utf8(wtr.into_inner().unwrap()).unwrap()
}

#[test]
fn shuffled_columns_read_the_same() {
    let s = samples();
    let text = to_text(&s, 2);
    let ncols = text.lines().next().unwrap().split(',').count();
    let reversed: Vec<usize> = (0..ncols).rev().collect();
    // A fixed scramble: multiplication by a unit mod ncols (ncols = 1 + 8 + 14 = 23, prime).
    let scrambled: Vec<usize> = (0..ncols).map(|i| (i * 7 + 3) % ncols).collect();
    for perm in [reversed, scrambled] {
        let shuffled = permute(&text, &perm);
        assert_ne!(shuffled, text);
        let log = read(&shuffled, 2).unwrap();
        assert_same(&log.samples, &s);
        assert_eq!(log.sensors_present, vec![0, 2]);
    }
}

#[test]
fn comments_blank_lines_whitespace_and_ignored_columns() {
    let mut h = header(1, &[1]);
    h.insert(2, "temperature".to_owned());
    h.push("note".to_owned());
    h.push("sensor7.x".to_owned()); // a sensor beyond n: not ours, ignored
    let text = format!(
        "# recorded on the bench\n# units: SI\n{}\n\
         0 , 1.5 ,21.5, 0,0,0, 0.1,0.2,0.3, 1,0,0,0 , hello, 3\n\
         # a comment between rows\n\
         \n\
         0.04,1.5,21.6,0,0,0,,,,,,,, ,\n",
        h.join(" , ")
    );
    let log = read(&text, 1).unwrap();
    assert_eq!(log.samples.len(), 2);
    assert_eq!(
        log.ignored_columns,
        vec!["temperature", "note", "sensor7.x"]
    );
    assert_eq!(log.sensors_present, vec![1]);
    assert_eq!(log.dropouts, 1);
    let s0 = &log.samples[0];
    assert_eq!(s0.psi[0].theta_l, 1.5);
    assert_eq!(s0.sensors.len(), 2);
    assert_eq!(s0.sensors[0], None);
    let p = s0.sensors[1].unwrap();
    assert_eq!(p.translation.vector, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(log.samples[1].sensors[1], None);
}

#[test]
fn dropouts_are_counted_per_sensor_sample() {
    let h = header(1, &[0, 1]).join(",");
    let e7 = ",,,,,,";
    let full = "0,0,0,1,0,0,0";
    let text = format!(
        "{h}\n0,1,0,0,0,{full},{full}\n1,1,0,0,0,{e7},{full}\n2,1,0,0,0,{e7},{e7}\n3,1,0,0,0,{full},{e7}\n"
    );
    let log = read(&text, 1).unwrap();
    assert_eq!(log.dropouts, 4);
    let present: Vec<Vec<bool>> = log
        .samples
        .iter()
        .map(|s| s.sensors.iter().map(Option::is_some).collect())
        .collect();
    assert_eq!(
        present,
        vec![
            vec![true, true],
            vec![false, true],
            vec![false, false],
            vec![true, false]
        ]
    );
}

#[test]
fn quaternions_are_normalized_within_tolerance() {
    let log = read(&log1(&["0,1.5,0,0,0,0,0,0,0.0006,0.0006,0,1"]), 1).unwrap();
    let q = log.samples[0].sensors[1].unwrap().rotation;
    assert!((q.quaternion().norm() - 1.0).abs() < 1e-15);
}

#[test]
fn missing_commanded_column_is_named() {
    for missing in ["t", "theta_l.2", "delta.1", "theta_l_dot.2", "delta_dot.2"] {
        let h: Vec<String> = header(2, &[])
            .into_iter()
            .filter(|c| c != missing)
            .collect();
        let text = format!("{}\n{}\n", h.join(","), vec!["0"; h.len()].join(","));
        let e = read(&text, 2).unwrap_err();
        assert!(
            matches!(&e, LogError::MissingColumn { column, .. } if column == missing),
            "{missing}: {e:?}"
        );
        assert!(e.to_string().contains(missing));
    }
}

#[test]
fn incomplete_sensor_names_missing_columns() {
    let h: Vec<String> = header(1, &[1])
        .into_iter()
        .filter(|c| c != "sensor1.qx" && c != "sensor1.z")
        .collect();
    let text = format!("{}\n{}\n", h.join(","), vec!["0"; h.len()].join(","));
    let e = read(&text, 1).unwrap_err();
    match &e {
        LogError::IncompleteSensor {
            sensor, missing, ..
        } => {
            assert_eq!(*sensor, 1);
            assert_eq!(missing, &["sensor1.z", "sensor1.qx"]);
        }
        _ => panic!("{e:?}"),
    }
    assert!(e.to_string().contains("sensor1.qx"), "{e}");
}

#[test]
fn duplicate_used_column_is_an_error() {
    let mut h = header(1, &[]);
    h.push("delta.1".to_owned());
    let text = format!("{}\n0,1,2,3,4,5\n", h.join(","));
    let e = read(&text, 1).unwrap_err();
    assert!(
        matches!(&e, LogError::DuplicateColumn { column, line: 1, .. } if column == "delta.1"),
        "{e:?}"
    );
    // A duplicated unknown column is only ignored, and reported once.
    let mut h = header(1, &[]);
    h.push("x".to_owned());
    h.push("x".to_owned());
    let log = read(&format!("{}\n0,1,2,3,4,5,6\n", h.join(",")), 1).unwrap();
    assert_eq!(log.ignored_columns, vec!["x"]);
}

#[test]
fn partial_dropout_names_row_and_columns() {
    let e = read(&log1(&[ROW0, "0.04,1.5,0,0,0,0.1,0.2,0.3,,,0,0"]), 1).unwrap_err();
    match &e {
        LogError::PartialDropout {
            line,
            sensor,
            empty_columns,
            ..
        } => {
            assert_eq!(*line, 3);
            assert_eq!(*sensor, 1);
            assert_eq!(empty_columns, &["sensor1.qw", "sensor1.qx"]);
        }
        _ => panic!("{e:?}"),
    }
    assert_eq!(e.line(), Some(3));
    assert!(e.to_string().starts_with("log.csv:3: sensor 1:"), "{e}");
}

#[test]
fn non_increasing_time_names_row_and_both_times() {
    for t in ["0.04", "0.03"] {
        let row2 = format!("{t}{}", &ROW1[4..]);
        let e = read(&log1(&[ROW0, ROW1, &row2]), 1).unwrap_err();
        match e {
            LogError::NonIncreasingTime {
                line,
                previous_s,
                t_s,
                ..
            } => {
                assert_eq!(line, 4);
                assert_eq!(previous_s, 0.04);
                assert_eq!(t_s, t.parse::<f64>().unwrap());
            }
            _ => panic!("{e:?}"),
        }
    }
}

#[test]
fn bad_numbers_name_row_column_and_text() {
    let cases = [
        (
            "0.04,1.5,0,0,0,0.1,0.2,0.3,0,abc,0,1",
            "sensor1.qx",
            "not a number: \"abc\"",
        ),
        (
            "0.04,1.5,0,0,0,NaN,0.2,0.3,0,1,0,0",
            "sensor1.x",
            "not finite: \"NaN\"",
        ),
        (
            "0.04,inf,0,0,0,0.1,0.2,0.3,0,1,0,0",
            "theta_l.1",
            "not finite: \"inf\"",
        ),
        (
            "0.04,1.5,0,-infinity,0,0.1,0.2,0.3,0,1,0,0",
            "theta_l_dot.1",
            "not finite",
        ),
        (
            "0.04,1.5,0,0,1e999,0.1,0.2,0.3,0,1,0,0",
            "delta_dot.1",
            "not finite",
        ),
        ("nan,1.5,0,0,0,0.1,0.2,0.3,0,1,0,0", "t", "not finite"),
        (
            "0.04,1.5,0x1,0,0,0.1,0.2,0.3,0,1,0,0",
            "delta.1",
            "not a number",
        ),
        (
            "0.04,1.5,0,0,0,0.1,0.2,0.3,0,1,0,\"0 0\"",
            "sensor1.qz",
            "not a number",
        ),
    ];
    for (row, column, message) in cases {
        let e = read(&log1(&[ROW0, row]), 1).unwrap_err();
        expect_cell(e, 3, column, message);
    }
    let e = read(&log1(&[ROW0, cases[0].0]), 1).unwrap_err();
    assert_eq!(
        e.to_string(),
        "log.csv:3: column sensor1.qx: not a number: \"abc\""
    );
}

#[test]
fn finite_but_absurd_quantities_are_refused_and_clock_times_are_not() {
    // A commanded 1e308 rad is finite but no command; every robot quantity is bounded.
    let cases = [
        ("0.04,1e308,0,0,0,0.1,0.2,0.3,0,1,0,0", "theta_l.1"),
        ("0.04,1.5,0,-2e6,0,0.1,0.2,0.3,0,1,0,0", "theta_l_dot.1"),
        ("0.04,1.5,0,0,0,0.1,3e7,0.3,0,1,0,0", "sensor1.y"),
    ];
    for (row, column) in cases {
        let e = read(&log1(&[ROW0, row]), 1).unwrap_err();
        expect_cell(e, 3, column, "is beyond ±1e6");
    }
    // 1e6 itself is admitted; a Unix-epoch clock (≈ 1.8e9 s) is a time, not a quantity.
    read(&log1(&[ROW0, "0.04,1e6,0,0,0,0.1,0.2,0.3,0,1,0,0"]), 1).unwrap();
    let epoch = [
        "1766636000.00,1.5,0,0,0,0.1,0.2,0.3,1,0,0,0",
        "1766636000.04,1.5,0,0,0,0.1,0.2,0.3,0,1,0,0",
    ];
    read(&log1(&epoch), 1).unwrap();
    // The writer refuses what the reader would.
    let mut s = samples();
    s[1].psi[0].theta_l = 1e308;
    assert!(matches!(
        write_log(Vec::new(), &s, 2),
        Err(LogError::InvalidSample { index: 1, .. })
    ));
}

#[test]
fn empty_commanded_or_time_cell_is_an_error() {
    let e = read(&log1(&[ROW0, "0.04,1.5,,0,0,0.1,0.2,0.3,0,1,0,0"]), 1).unwrap_err();
    expect_cell(e, 3, "delta.1", "empty");
    let e = read(&log1(&[",1.5,0,0,0,0.1,0.2,0.3,0,1,0,0"]), 1).unwrap_err();
    expect_cell(e, 2, "t", "empty");
    // Whitespace-only is empty after trimming.
    let e = read(&log1(&[ROW0, "0.04,1.5,0,0,  ,0.1,0.2,0.3,0,1,0,0"]), 1).unwrap_err();
    expect_cell(e, 3, "delta_dot.1", "empty");
}

#[test]
fn non_unit_quaternion_names_row_sensor_and_norm() {
    let e = read(&log1(&[ROW0, "0.04,1.5,0,0,0,0.1,0.2,0.3,0,1.01,0,0"]), 1).unwrap_err();
    match e {
        LogError::NonUnitQuaternion {
            line, sensor, norm, ..
        } => {
            assert_eq!(line, 3);
            assert_eq!(sensor, 1);
            assert!((norm - 1.01).abs() < 1e-12, "{norm}");
        }
        _ => panic!("{e:?}"),
    }
    let e = read(&log1(&["0,1.5,0,0,0,0.1,0.2,0.3,0,0,0,0"]), 1).unwrap_err();
    assert!(
        matches!(e, LogError::NonUnitQuaternion { line: 2, norm, .. } if norm == 0.0),
        "{e:?}"
    );
}

#[test]
fn wrong_field_count_names_row() {
    for row in [
        "0.04,1.5,0,0,0,0.1,0.2,0.3,0,1,0",
        "0.04,1.5,0,0,0,0.1,0.2,0.3,0,1,0,0,9",
    ] {
        let text = format!("# c\n{}", log1(&[ROW0, "# c", row]));
        let e = read(&text, 1).unwrap_err();
        match e {
            LogError::FieldCount {
                line,
                expected,
                found,
                ..
            } => {
                assert_eq!(line, 5);
                assert_eq!(expected, 12);
                assert_eq!(found, row.split(',').count() as u64);
            }
            _ => panic!("{e:?}"),
        }
    }
}

#[test]
fn empty_or_header_only_is_no_samples() {
    for text in [
        String::new(),
        "\n\n".to_owned(),
        "# only a comment\n".to_owned(),
        log1(&[]),
        format!("{}# trailing comment\n\n", log1(&[])),
    ] {
        let e = read(&text, 1).unwrap_err();
        assert!(matches!(e, LogError::NoSamples { .. }), "{text:?}: {e:?}");
        assert_eq!(
            e.to_string(),
            "log.csv: no samples (the log has no data rows)"
        );
    }
}

#[test]
fn crlf_and_no_final_newline() {
    let text = log1(&[ROW0, ROW1]).replace('\n', "\r\n");
    let log = read(text.trim_end(), 1).unwrap();
    assert_eq!(log.samples.len(), 2);
    let bad = log1(&[ROW0, ROW1, "0.08,x,0,0,0,,,,,,,"]).replace('\n', "\r\n");
    expect_cell(read(&bad, 1).unwrap_err(), 4, "theta_l.1", "not a number");
}

#[test]
fn unbalanced_quote_does_not_panic() {
    let text = log1(&[ROW0, "0.04,\"1.5,0,0,0,0.1,0.2,0.3,0,1,0,0", ROW1]);
    assert!(read(&text, 1).is_err());
}

#[test]
fn writer_rejects_samples_that_would_not_read_back() {
    let good = samples();
    let mut out = Vec::new();

    let mut s = good.clone();
    s[2].t_s = s[1].t_s;
    let e = write_log(&mut out, &s, 2).unwrap_err();
    assert!(
        matches!(e, LogError::InvalidSample { index: 2, .. }),
        "{e:?}"
    );

    let mut s = good.clone();
    s[0].psi_dot[1].delta_dot = f64::NAN;
    let e = write_log(&mut out, &s, 2).unwrap_err();
    assert!(
        matches!(e, LogError::InvalidSample { index: 0, .. }),
        "{e:?}"
    );

    let e = write_log(&mut out, &good, 1).unwrap_err();
    assert!(
        matches!(e, LogError::InvalidSample { index: 0, .. }),
        "{e:?}"
    );

    let mut s = good.clone();
    s[3].sensors.push(None);
    let e = write_log(&mut out, &s, 2).unwrap_err();
    assert!(
        matches!(e, LogError::InvalidSample { index: 3, .. }),
        "{e:?}"
    );

    assert!(out.is_empty(), "nothing is written for invalid samples");

    // Fewer sensors than n + 1 is fine: the missing ones are absent.
    let mut s = good;
    for x in &mut s {
        x.sensors.truncate(1);
    }
    let log = read(&to_text(&s, 2), 2).unwrap();
    assert_eq!(log.sensors_present, vec![0]);
    assert_eq!(log.samples[0].sensors.len(), 3);
}

// ---- property: any finite samples round-trip bit for bit ----

/// Any finite number a log's quantity may be: every bit pattern within ±1e6 (the reader's bound;
/// a larger one is folded in by `%`, which is exact).
fn finite() -> impl Strategy<Value = f64> {
    use proptest::num::f64::{NEGATIVE, NORMAL, POSITIVE, SUBNORMAL, ZERO};
    (POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO).prop_map(|x| {
        if x.abs() > 1e6 {
            x % 1e6
        } else {
            x
        }
    })
}

fn pose_strategy() -> impl Strategy<Value = Option<Iso3>> {
    let q = (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("non-degenerate quaternion", |(w, i, j, k)| {
            w * w + i * i + j * j + k * k > 1e-6
        });
    prop::option::weighted(0.8, ([finite(), finite(), finite()], q)).prop_map(|o| {
        o.map(|(p, (w, i, j, k))| {
            Iso3::from_parts(
                nalgebra::Translation3::new(p[0], p[1], p[2]),
                Quat::from_quaternion(nalgebra::Quaternion::new(w, i, j, k)),
            )
        })
    })
}

fn log_strategy() -> impl Strategy<Value = (usize, Vec<Sample>)> {
    (0usize..4).prop_flat_map(|n| {
        let row = (
            1e-3..10.0f64,
            prop::collection::vec((finite(), finite(), finite(), finite()), n),
            prop::collection::vec(pose_strategy(), n + 1),
        );
        (-1e3..1e3f64, prop::collection::vec(row, 1..8)).prop_map(move |(t0, rows)| {
            let mut t = t0;
            let samples = rows
                .into_iter()
                .map(|(dt, cmd, sensors)| {
                    t += dt;
                    Sample {
                        t_s: t,
                        psi: cmd
                            .iter()
                            .map(|&(theta_l, delta, _, _)| Psi { theta_l, delta })
                            .collect(),
                        psi_dot: cmd
                            .iter()
                            .map(|&(_, _, theta_l_dot, delta_dot)| PsiDot {
                                theta_l_dot,
                                delta_dot,
                            })
                            .collect(),
                        base: Default::default(),
                        base_dot: Default::default(),
                        sensors,
                        indicators: Vec::new(),
                        load_cells: Vec::new(),
                    }
                })
                .collect();
            (n, samples)
        })
    })
}

proptest! {
    #[test]
    fn prop_round_trip_bit_exact((n, samples) in log_strategy()) {
        let text = to_text(&samples, n);
        let log = read(&text, n).unwrap();
        assert_same(&log.samples, &samples);
        let dropouts: usize = log.sensors_present.iter()
            .map(|&s| samples.iter().filter(|x| x.sensors[s].is_none()).count())
            .sum();
        prop_assert_eq!(log.dropouts, dropouts);
        for s in 0..=n {
            let any = samples.iter().any(|x| x.sensors[s].is_some());
            prop_assert_eq!(log.sensors_present.contains(&s), any);
        }
    }

    #[test]
    fn prop_arbitrary_text_never_panics(text in "(t|theta_l\\.1|delta\\.1|,|[0-9.eE+-]|\n|#|\"| |nan|sensor0\\.q[wxyz])*") {
        let _ = read(&text, 1);
    }
}
