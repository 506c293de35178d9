//! The tidy rows of a sweep: one per trial × method configuration × segment (trials.csv, and the
//! journal a running sweep appends to).

/// One row of trials.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialRow {
    /// The trial's index in the spec's plan (scene, grid point, seed order).
    pub trial: usize,
    pub scene: String,
    pub seed: u64,
    /// One cell per grid key of the spec, in the spec's key order; `None` where the key does not
    /// apply to the scene.
    pub grid: Vec<Option<String>>,
    /// The method's name and its parameters as written on the command line (`epsilon_mm=8`).
    pub method: String,
    pub params: String,
    pub segment: usize,
    /// The segment's arc length, mm (for errors in % of L).
    pub length_mm: f64,
    /// The segment was truly touched during the trial.
    pub touched: bool,
    pub first_contact_s: Option<f64>,
    pub true_disk: Option<usize>,
    pub detected: bool,
    /// When the detection was known, s.
    pub detected_at_s: Option<f64>,
    /// From the first true contact to the detection's delivery, s (touched and detected only).
    pub latency_s: Option<f64>,
    /// Detected with no true contact of the segment at or before the detection, and not read
    /// as the effect of a distal segment's earlier detection (the paper's A3 reading).
    pub false_alarm: bool,
    pub localized_disk: Option<usize>,
    /// |localized − true| in disks and along the arc in mm (touched and localized only).
    pub error_disks: Option<usize>,
    pub error_mm: Option<f64>,
    /// The localizer's probability of its disk, and of no contact (a localizer that keeps a
    /// posterior, `beam`).
    pub localized_probability: Option<f64>,
    pub no_contact_probability: Option<f64>,
    /// The localizer's probability that the trial's contact is on this segment, one contact
    /// on the arm (`beam`'s arm posterior, from the trial's first answer; every row has it,
    /// detected or not).
    pub segment_probability: Option<f64>,
    /// Time the robot was commanded to move while the segment was monitored and not yet
    /// touched, s: the exposure of false alarms per hour.
    pub monitored_motion_s: f64,
    /// The touching disk's speed as it came into contact, mm/s (touched only).
    pub approach_speed_mm_s: Option<f64>,
    /// The robot's total contact normal force when this segment's detection was delivered, N
    /// (detected only, touched or not: Kastner's force when the robot is told to stop).
    pub force_at_detection_n: Option<f64>,
    /// Its peak from the trial's first true contact to that delivery, N (detected at or after
    /// a contact only).
    pub peak_force_n: Option<f64>,
    /// The magnitude of the localizer's contact force estimate, N (where it gives one).
    pub localized_force_n: Option<f64>,
    /// The robot's total contact normal force when that estimate was delivered, N.
    pub force_at_localization_n: Option<f64>,
    /// Time a sensor fault kept the segment unwatched, s (the guard's masked intervals).
    pub unmonitored_s: f64,
    /// The segment was unwatched at some time between its first true contact and its
    /// detection (or the run's end): a contact the fault may have delayed or hidden, reported
    /// as such rather than silently missed.
    pub contact_unmonitored: bool,
}

use std::path::Path;

use super::SweepError;

/// The columns before the grid's.
const LEADING: [&str; 3] = ["trial", "scene", "seed"];
/// The columns after the grid's.
const TRAILING: [&str; 25] = [
    "method",
    "params",
    "segment",
    "length_mm",
    "touched",
    "first_contact_s",
    "true_disk",
    "detected",
    "detected_at_s",
    "latency_s",
    "false_alarm",
    "localized_disk",
    "error_disks",
    "error_mm",
    "localized_probability",
    "no_contact_probability",
    "segment_probability",
    "monitored_motion_s",
    "approach_speed_mm_s",
    "force_at_detection_n",
    "peak_force_n",
    "localized_force_n",
    "force_at_localization_n",
    "unmonitored_s",
    "contact_unmonitored",
];

/// The header of a rows file whose spec has the grid columns `grid_columns`: `trial, scene,
/// seed`, the grid columns in order, then `method, params, segment, length_mm, touched,
/// first_contact_s, true_disk, detected, detected_at_s, latency_s, false_alarm,
/// localized_disk, error_disks, error_mm, localized_probability, no_contact_probability,
/// segment_probability, monitored_motion_s, approach_speed_mm_s,
/// force_at_detection_n, peak_force_n, localized_force_n, force_at_localization_n,
/// unmonitored_s, contact_unmonitored`.
pub fn header(grid_columns: &[&str]) -> Vec<String> {
    LEADING
        .iter()
        .chain(grid_columns)
        .chain(TRAILING.iter())
        .map(|c| (*c).to_owned())
        .collect()
}

/// The row as CSV cells, in [`header`] order (floats in shortest round-trip form, so that
/// reading the file back gives the same values bit for bit).
///
/// Booleans are `true`/`false`, `None` is the empty cell, floats are the shortest decimal that
/// reads back as the same `f64`: Rust's `{}`, or `{:e}` below 1e-6 or from 1e16 in magnitude
/// (a probability of 1e-300 is one short cell, not 300 zeros); NaN and infinities as `NaN`,
/// `inf`, `-inf`, which [`read_rows`] reads back. A grid cell
/// `Some("")` cannot be told from `None` and reads back as `None`.
pub fn record(row: &TrialRow) -> Vec<String> {
    let mut cells = Vec::with_capacity(LEADING.len() + row.grid.len() + TRAILING.len());
    cells.push(row.trial.to_string());
    cells.push(row.scene.clone());
    cells.push(row.seed.to_string());
    cells.extend(row.grid.iter().map(|c| c.clone().unwrap_or_default()));
    cells.push(row.method.clone());
    cells.push(row.params.clone());
    cells.push(row.segment.to_string());
    cells.push(row.length_mm.to_string());
    cells.push(row.touched.to_string());
    cells.push(opt_float(row.first_contact_s));
    cells.push(opt(row.true_disk));
    cells.push(row.detected.to_string());
    cells.push(opt_float(row.detected_at_s));
    cells.push(opt_float(row.latency_s));
    cells.push(row.false_alarm.to_string());
    cells.push(opt(row.localized_disk));
    cells.push(opt(row.error_disks));
    cells.push(opt_float(row.error_mm));
    cells.push(opt_float(row.localized_probability));
    cells.push(opt_float(row.no_contact_probability));
    cells.push(opt_float(row.segment_probability));
    cells.push(float(row.monitored_motion_s));
    cells.push(opt_float(row.approach_speed_mm_s));
    cells.push(opt_float(row.force_at_detection_n));
    cells.push(opt_float(row.peak_force_n));
    cells.push(opt_float(row.localized_force_n));
    cells.push(opt_float(row.force_at_localization_n));
    cells.push(float(row.unmonitored_s));
    cells.push(row.contact_unmonitored.to_string());
    cells
}

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map_or_else(String::new, |v| v.to_string())
}

fn opt_float(v: Option<f64>) -> String {
    v.map_or_else(String::new, float)
}

fn float(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && a.is_finite() && !(1e-6..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// Writes `rows` with their header to `path` whole (a temporary file renamed into place).
///
/// # Errors
/// [`SweepError::Io`] naming `path`.
pub fn write_rows(path: &Path, grid_columns: &[&str], rows: &[TrialRow]) -> Result<(), SweepError> {
    let mut bytes = Vec::new();
    {
        let mut w = writer(&mut bytes);
        w.write_record(header(grid_columns))
            .expect("writing CSV to memory cannot fail");
        w.flush().expect("writing CSV to memory cannot fail");
    }
    append_rows(&mut bytes, rows);
    crate::results::write_atomic(path, &bytes).map_err(|e| SweepError::Io {
        path: path.to_path_buf(),
        source: e.into_io(),
    })
}

/// Appends `rows` (no header) as CSV text to `out`: one record per row, each ended by `\n`,
/// cells quoted where they hold a comma, a quote or a line break.
pub fn append_rows(out: &mut Vec<u8>, rows: &[TrialRow]) {
    let mut w = writer(out);
    for row in rows {
        w.write_record(record(row))
            .expect("writing CSV to memory cannot fail");
    }
    w.flush().expect("writing CSV to memory cannot fail");
}

fn writer(out: &mut Vec<u8>) -> csv::Writer<&mut Vec<u8>> {
    csv::WriterBuilder::new()
        .has_headers(false)
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(out)
}

/// Reads a rows file written by [`write_rows`], or a journal (header then appended rows). A
/// last line cut short (a crash mid-write) is dropped, not an error.
///
/// The header must equal [`header`]`(grid_columns)`. The last record is dropped when it has
/// fewer cells than the header or does not end with a line break: every row is written with
/// one, so a crash that cut the last number short of some of its digits is not read as data.
///
/// # Errors
/// [`SweepError::Io`] if the file cannot be read; [`SweepError::Rows`] for a header other than
/// the expected one (row 0) or a row, other than such a last one, with a wrong number of cells
/// or a cell that does not parse (its 1-based data row, the header not counted, and its
/// column).
pub fn read_rows(path: &Path, grid_columns: &[&str]) -> Result<Vec<TrialRow>, SweepError> {
    let data = std::fs::read(path).map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_rows(&data, grid_columns).map_err(|(row, message)| SweepError::Rows {
        path: path.to_path_buf(),
        row,
        message,
    })
}

/// [`read_rows`] on the file's bytes; errors are (row, message).
fn parse_rows(data: &[u8], grid_columns: &[&str]) -> Result<Vec<TrialRow>, (usize, String)> {
    let expected = header(grid_columns);
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(data);
    // Byte records, so that a last line cut inside a multi-byte character is a bad record
    // (dropped) rather than a reader error.
    let mut records = rdr.byte_records();
    let head = match records.next() {
        None => return Err((0, "empty file: no header".to_owned())),
        Some(r) => r.map_err(|e| (0, format!("header: {e}")))?,
    };
    let head =
        csv::StringRecord::from_byte_record(head).map_err(|e| (0, format!("header: {e}")))?;
    check_header(&head, &expected)?;
    let records: Vec<csv::ByteRecord> = records
        .enumerate()
        .map(|(i, r)| r.map_err(|e| (i + 1, e.to_string())))
        .collect::<Result<_, _>>()?;
    let terminated = matches!(data.last(), Some(b'\n' | b'\r'));
    let n_grid = grid_columns.len();
    let mut rows = Vec::with_capacity(records.len());
    for (i, rec) in records.iter().enumerate() {
        let last = i + 1 == records.len();
        if last && rec.len() < expected.len() {
            break;
        }
        let parsed = csv::StringRecord::from_byte_record(rec.clone())
            .map_err(|e| format!("not UTF-8: {e}"))
            .and_then(|rec| parse_row(&rec, &expected, n_grid));
        // Every row is written with its line break, so a last line without one was cut
        // short, even when what is left parses (a number missing its last digits).
        if last && !terminated {
            break;
        }
        match parsed {
            Ok(row) => rows.push(row),
            Err(message) => return Err((i + 1, message)),
        }
    }
    Ok(rows)
}

fn check_header(head: &csv::StringRecord, expected: &[String]) -> Result<(), (usize, String)> {
    for (i, want) in expected.iter().enumerate() {
        match head.get(i) {
            Some(got) if got == want => {}
            Some(got) => {
                return Err((
                    0,
                    format!("header column {} is `{got}`, expected `{want}`", i + 1),
                ))
            }
            None => {
                return Err((
                    0,
                    format!(
                        "header has {} columns, expected {}: `{want}` and after are missing",
                        head.len(),
                        expected.len()
                    ),
                ))
            }
        }
    }
    if head.len() > expected.len() {
        let extra: Vec<&str> = head.iter().skip(expected.len()).collect();
        return Err((
            0,
            format!(
                "header has {} columns, expected {}: unexpected `{}`",
                head.len(),
                expected.len(),
                extra.join(",")
            ),
        ));
    }
    Ok(())
}

/// The cells of one record, taken in header order; errors name the column.
struct Cells<'a> {
    rec: &'a csv::StringRecord,
    names: &'a [String],
    next: usize,
}

impl Cells<'_> {
    fn take(&mut self) -> (&str, &str) {
        let i = self.next;
        self.next += 1;
        (&self.names[i], self.rec.get(i).unwrap_or(""))
    }

    fn text(&mut self) -> String {
        self.take().1.to_owned()
    }

    fn opt_text(&mut self) -> Option<String> {
        Some(self.text()).filter(|s| !s.is_empty())
    }

    fn parse<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, String> {
        let (name, cell) = self.take();
        cell.parse()
            .map_err(|_| format!("column {name}: `{cell}` is not {what}"))
    }

    fn opt<T: std::str::FromStr>(&mut self, what: &str) -> Result<Option<T>, String> {
        let (name, cell) = self.take();
        if cell.is_empty() {
            return Ok(None);
        }
        cell.parse()
            .map(Some)
            .map_err(|_| format!("column {name}: `{cell}` is not {what} or empty"))
    }

    fn flag(&mut self) -> Result<bool, String> {
        let (name, cell) = self.take();
        match cell {
            "true" => Ok(true),
            "false" => Ok(false),
            _ => Err(format!("column {name}: `{cell}` is not true or false")),
        }
    }
}

const INT: &str = "a non-negative integer";
const FLOAT: &str = "a number";

fn parse_row(rec: &csv::StringRecord, names: &[String], n_grid: usize) -> Result<TrialRow, String> {
    if rec.len() != names.len() {
        return Err(format!(
            "{} cells, expected {} (header)",
            rec.len(),
            names.len()
        ));
    }
    let mut c = Cells {
        rec,
        names,
        next: 0,
    };
    Ok(TrialRow {
        trial: c.parse(INT)?,
        scene: c.text(),
        seed: c.parse(INT)?,
        grid: (0..n_grid).map(|_| c.opt_text()).collect(),
        method: c.text(),
        params: c.text(),
        segment: c.parse(INT)?,
        length_mm: c.parse(FLOAT)?,
        touched: c.flag()?,
        first_contact_s: c.opt(FLOAT)?,
        true_disk: c.opt(INT)?,
        detected: c.flag()?,
        detected_at_s: c.opt(FLOAT)?,
        latency_s: c.opt(FLOAT)?,
        false_alarm: c.flag()?,
        localized_disk: c.opt(INT)?,
        error_disks: c.opt(INT)?,
        error_mm: c.opt(FLOAT)?,
        localized_probability: c.opt(FLOAT)?,
        no_contact_probability: c.opt(FLOAT)?,
        segment_probability: c.opt(FLOAT)?,
        monitored_motion_s: c.parse(FLOAT)?,
        approach_speed_mm_s: c.opt(FLOAT)?,
        force_at_detection_n: c.opt(FLOAT)?,
        peak_force_n: c.opt(FLOAT)?,
        localized_force_n: c.opt(FLOAT)?,
        force_at_localization_n: c.opt(FLOAT)?,
        unmonitored_s: c.parse(FLOAT)?,
        contact_unmonitored: c.flag()?,
    })
}

#[cfg(test)]
pub(super) fn test_row(trial: usize, method: &str, params: &str) -> TrialRow {
    TrialRow {
        trial,
        scene: "single-seg2".into(),
        seed: 7,
        grid: Vec::new(),
        method: method.into(),
        params: params.into(),
        segment: 1,
        length_mm: 100.0,
        touched: false,
        first_contact_s: None,
        true_disk: None,
        detected: false,
        detected_at_s: None,
        latency_s: None,
        false_alarm: false,
        localized_disk: None,
        error_disks: None,
        error_mm: None,
        localized_probability: None,
        no_contact_probability: None,
        segment_probability: None,
        monitored_motion_s: 0.0,
        approach_speed_mm_s: None,
        force_at_detection_n: None,
        peak_force_n: None,
        localized_force_n: None,
        force_at_localization_n: None,
        unmonitored_s: 0.0,
        contact_unmonitored: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GRID: [&str; 2] = ["hit_disk", "speed"];

    fn rows() -> Vec<TrialRow> {
        let mut a = test_row(0, "paper", "epsilon_mm=8,q_s=0.2");
        a.scene = "odd, \"quoted\" scene".into();
        a.seed = u64::MAX;
        a.grid = vec![Some("3".into()), None];
        a.touched = true;
        a.first_contact_s = Some(0.1 + 0.2);
        a.true_disk = Some(3);
        a.detected = true;
        a.detected_at_s = Some(1e-300);
        a.latency_s = Some(12345.678901234567);
        a.localized_disk = Some(4);
        a.error_disks = Some(1);
        a.error_mm = Some(-0.0);
        a.monitored_motion_s = 5e-324;
        a.approach_speed_mm_s = Some(19.999999999999996);
        a.force_at_detection_n = Some(0.1 + 0.7);
        a.peak_force_n = Some(1e-17);
        a.localized_force_n = Some(0.3 - 0.1);
        a.force_at_localization_n = Some(2.0 / 3.0);
        a.unmonitored_s = 0.1 + 0.2;
        a.contact_unmonitored = true;
        let mut b = test_row(1, "norm", "");
        b.grid = vec![Some("a\nb".into()), Some("1.5".into())];
        b.segment = 2;
        b.length_mm = 1e300;
        b.detected = true;
        b.false_alarm = true;
        b.detected_at_s = Some(f64::MIN_POSITIVE);
        b.monitored_motion_s = 61.25;
        let mut c = test_row(2, "paper", "epsilon_mm=8,q_s=0.2");
        c.grid = vec![None, Some("2".into())];
        c.monitored_motion_s = 1.0 / 3.0;
        vec![a, b, c]
    }

    fn bits(rows: &[TrialRow]) -> Vec<Vec<u64>> {
        rows.iter()
            .map(|r| {
                [r.length_mm, r.monitored_motion_s, r.unmonitored_s]
                    .into_iter()
                    .chain(r.first_contact_s)
                    .chain(r.detected_at_s)
                    .chain(r.latency_s)
                    .chain(r.error_mm)
                    .chain(r.approach_speed_mm_s)
                    .chain(r.force_at_detection_n)
                    .chain(r.peak_force_n)
                    .chain(r.localized_force_n)
                    .chain(r.force_at_localization_n)
                    .map(f64::to_bits)
                    .collect()
            })
            .collect()
    }

    fn file_with(bytes: &[u8]) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trials.csv");
        std::fs::write(&path, bytes).unwrap();
        (dir, path)
    }

    fn csv_bytes(rows: &[TrialRow]) -> Vec<u8> {
        let mut out = header(&GRID).join(",").into_bytes();
        out.push(b'\n');
        append_rows(&mut out, rows);
        out
    }

    #[test]
    fn the_header_puts_the_grid_columns_between_seed_and_method() {
        let h = header(&GRID);
        assert_eq!(h.len(), 3 + 2 + 25);
        assert_eq!(
            &h[..6],
            ["trial", "scene", "seed", "hit_disk", "speed", "method"]
        );
        assert_eq!(h.last().unwrap(), "contact_unmonitored");
        assert_eq!(header(&[]).len(), 28);
    }

    #[test]
    fn a_record_writes_flags_as_words_and_none_as_an_empty_cell() {
        let r = &rows()[0];
        let cells = record(r);
        assert_eq!(cells.len(), header(&GRID).len());
        assert_eq!(cells[4], "", "grid None");
        assert_eq!(cells[7], "1", "segment");
        assert_eq!(cells[9], "true", "touched");
        assert_eq!(cells[10], "0.30000000000000004");
        assert_eq!(cells[14], "12345.678901234567");
        assert_eq!(cells[15], "false", "false_alarm");
        assert_eq!(record(&rows()[1])[10], "", "first_contact_s None");
    }

    #[test]
    fn rows_round_trip_through_a_file_bit_for_bit_with_commas_and_quotes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trials.csv");
        let rows = rows();
        write_rows(&path, &GRID, &rows).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("\"epsilon_mm=8,q_s=0.2\""), "{text}");
        assert!(text.contains("\"odd, \"\"quoted\"\" scene\""), "{text}");
        assert!(text.ends_with('\n'));
        assert!(
            text.contains(",1e-300,") && text.contains(",5e-324,"),
            "{text}"
        );
        let back = read_rows(&path, &GRID).unwrap();
        assert_eq!(back, rows);
        assert_eq!(bits(&back), bits(&rows));
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temporary"
        );
    }

    #[test]
    fn appended_rows_continue_a_journal() {
        let rows = rows();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("journal.csv");
        write_rows(&path, &GRID, &rows[..1]).unwrap();
        let mut bytes = std::fs::read(&path).unwrap();
        append_rows(&mut bytes, &rows[1..]);
        assert_eq!(bytes, csv_bytes(&rows));
        std::fs::write(&path, &bytes).unwrap();
        assert_eq!(read_rows(&path, &GRID).unwrap(), rows);
        let (_d, only_header) = file_with(&csv_bytes(&[]));
        assert_eq!(read_rows(&only_header, &GRID).unwrap(), []);
    }

    #[test]
    fn nan_and_infinities_are_written_as_words_and_read_back() {
        let mut r = test_row(0, "paper", "");
        r.length_mm = f64::INFINITY;
        r.latency_s = Some(f64::NEG_INFINITY);
        r.monitored_motion_s = f64::NAN;
        let cells = record(&r);
        assert_eq!(cells[6], "inf");
        assert_eq!(cells[12], "-inf");
        assert_eq!(cells[20], "NaN");
        let mut bytes = header(&[]).join(",").into_bytes();
        bytes.push(b'\n');
        append_rows(&mut bytes, &[r]);
        let (_d, path) = file_with(&bytes);
        let back = read_rows(&path, &[]).unwrap();
        assert_eq!(back[0].length_mm, f64::INFINITY);
        assert_eq!(back[0].latency_s, Some(f64::NEG_INFINITY));
        assert!(back[0].monitored_motion_s.is_nan());
    }

    #[test]
    fn a_last_line_cut_short_is_dropped() {
        let rows = rows();
        let full = csv_bytes(&rows);
        let last_start = full[..full.len() - 1]
            .iter()
            .rposition(|&b| b == b'\n')
            .unwrap()
            + 1;
        // Any cut before the last cell leaves a record with cells missing.
        let last_cell = full.len() - 1 - record(&rows[2]).last().unwrap().len();
        for cut in last_start..last_cell {
            let (_d, path) = file_with(&full[..cut]);
            let back = read_rows(&path, &GRID).unwrap_or_else(|e| panic!("cut {cut}: {e}"));
            assert_eq!(back, rows[..2], "cut at byte {cut}");
        }
        // Complete but without its line break: dropped (its last number may be cut short).
        let (_d, path) = file_with(&full[..full.len() - 1]);
        assert_eq!(read_rows(&path, &GRID).unwrap(), rows[..2]);
        // Cut inside a cell that then fails to parse, no line break: dropped.
        let mut bad = full[..full.len() - 1].to_vec();
        bad.extend_from_slice(b"e");
        let (_d, path) = file_with(&bad);
        assert_eq!(read_rows(&path, &GRID).unwrap(), rows[..2]);
        // Cut inside a multi-byte character of the scene.
        let mut cut_utf8 = csv_bytes(&rows[..2]);
        cut_utf8.extend_from_slice(b"2,sc\xC3");
        let (_d, path) = file_with(&cut_utf8);
        assert_eq!(read_rows(&path, &GRID).unwrap(), rows[..2]);
    }

    #[test]
    fn a_bad_row_is_an_error_naming_its_row_and_column() {
        let rows = rows();
        let text = String::from_utf8(csv_bytes(&rows)).unwrap();
        let bad = text.replacen(",true,", ",yes,", 1);
        let (_d, path) = file_with(bad.as_bytes());
        let msg = read_rows(&path, &GRID).unwrap_err().to_string();
        assert!(msg.contains("row 1:") && msg.contains("touched"), "{msg}");
        assert!(msg.contains("trials.csv"), "{msg}");

        let mut lines: Vec<&str> = text.lines().collect();
        lines[2] = "1,x,7";
        let (_d, path) = file_with((lines.join("\n") + "\n").as_bytes());
        let msg = read_rows(&path, &GRID).unwrap_err().to_string();
        assert!(msg.contains("row 2:") && msg.contains("3 cells"), "{msg}");

        // A complete last line (with its line break) whose cell is bad is not a crash's cut.
        let bad_last = text.replace(",0.3333333333333333,,,,,,0,false\n", ",0.3x,,,,,,0,false\n");
        assert_ne!(bad_last, text);
        let (_d, path) = file_with(bad_last.as_bytes());
        let msg = read_rows(&path, &GRID).unwrap_err().to_string();
        assert!(
            msg.contains("row 3:") && msg.contains("monitored_motion_s"),
            "{msg}"
        );
    }

    #[test]
    fn a_header_other_than_the_spec_s_is_an_error() {
        let (_d, path) = file_with(&csv_bytes(&rows()));
        let msg = read_rows(&path, &["hit_disk", "friction"])
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("row 0") && msg.contains("`speed`") && msg.contains("`friction`"),
            "{msg}"
        );
        let msg = read_rows(&path, &["hit_disk"]).unwrap_err().to_string();
        assert!(msg.contains("`speed`"), "{msg}");
        let (_d, empty) = file_with(b"");
        let msg = read_rows(&empty, &GRID).unwrap_err().to_string();
        assert!(msg.contains("no header"), "{msg}");
        let missing = std::path::Path::new("/no/such/trials.csv");
        assert!(matches!(
            read_rows(missing, &GRID),
            Err(SweepError::Io { .. })
        ));
    }
}
