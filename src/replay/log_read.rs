//! Reading a replay log (CSV, SI) into [`Sample`]s.
//!
//! The format (DESIGN.md, "Replay log"): one row per sample under a header naming the columns;
//! column order is free, matching is by exact name after trimming whitespace:
//!
//! * `t` (s), strictly increasing;
//! * for each segment k = 1..=n: `theta_l.k`, `delta.k` (rad), `theta_l_dot.k`, `delta_dot.k`
//!   (rad/s), all required;
//! * for each sensor s = 0..=n, optionally: `sensor<s>.x`, `.y`, `.z` (m), `.qw`, `.qx`, `.qy`,
//!   `.qz` (unit quaternion, tracker frame). A sensor is in the log when all 7 columns are in
//!   the header; a row leaving all 7 cells empty is a dropout.
//!
//! Lines starting with `#` are comments, blank lines are skipped, cells are trimmed. Unknown
//! columns are ignored and reported in [`ReplayLog::ignored_columns`].
//!
//! Line numbers in errors are 1-based file lines as an editor shows them (the header is line 1
//! when nothing precedes it; comment and blank lines count). They are computed from the byte
//! offset of each record rather than taken from `csv::Position::line()`, which reports the line
//! where the reader resumed (the first of any comment or blank lines before the record) and
//! is one short after CRLF line ends.

use std::collections::{HashMap, HashSet};
use std::io::Read;
use std::path::Path;

use super::error::LogError;
use crate::math::{Iso3, Quat};
use crate::sample::{Psi, PsiDot, Sample};

/// Largest accepted `| |q| − 1 |` of a logged quaternion; accepted ones are normalized.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

/// A quaternion whose norm is within this of 1 is kept bit-for-bit rather than divided by its
/// norm, so that a unit quaternion written by [`write_log`](super::write_log) reads back
/// identical (its computed norm may be 1 ± a few ulp).
const UNIT_TO_ROUNDING: f64 = 4.0 * f64::EPSILON;

/// The suffixes of a sensor's 7 columns, in the order they are written.
pub(crate) const SENSOR_FIELDS: [&str; 7] = ["x", "y", "z", "qw", "qx", "qy", "qz"];

/// The 4 commanded columns of segment `k` (1-based): θ_L, δ, θ̇_L, δ̇.
pub(crate) fn segment_columns(k: usize) -> [String; 4] {
    [
        format!("theta_l.{k}"),
        format!("delta.{k}"),
        format!("theta_l_dot.{k}"),
        format!("delta_dot.{k}"),
    ]
}

/// The 7 columns of sensor `s` (0 = base): x, y, z, qw, qx, qy, qz.
pub(crate) fn sensor_columns(s: usize) -> [String; 7] {
    SENSOR_FIELDS.map(|f| format!("sensor{s}.{f}"))
}

/// A log as read: the samples and what the header held.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayLog {
    /// One per data row, in file order. Each has `psi` and `psi_dot` of length `n_segments`
    /// and `sensors` of length `n_segments + 1`: `None` for a dropout or a sensor whose columns
    /// are not in the log.
    pub samples: Vec<Sample>,
    /// The n the log was read for.
    pub n_segments: usize,
    /// The sensors (0..=n) whose 7 columns are in the header, ascending.
    pub sensors_present: Vec<usize>,
    /// Header names the reader did not use, in header order, each once (the CLI warns).
    pub ignored_columns: Vec<String>,
    /// Number of (row, present sensor) pairs left empty: sensor samples skipped.
    pub dropouts: usize,
}

/// Reads the log at `path` for a robot of `n_segments` segments.
///
/// Errors name the path as displayed and the 1-based file line (see the module doc).
pub fn read_log(path: &Path, n_segments: usize) -> Result<ReplayLog, LogError> {
    let data = std::fs::read(path).map_err(|source| LogError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&data, &path.display().to_string(), n_segments)
}

/// Reads a log from `reader`; `source_name` is what errors call it (e.g. a file name).
///
/// The whole input is read first. Errors name the 1-based file line (see the module doc).
pub fn read_log_from<R: Read>(
    mut reader: R,
    source_name: &str,
    n_segments: usize,
) -> Result<ReplayLog, LogError> {
    let mut data = Vec::new();
    reader
        .read_to_end(&mut data)
        .map_err(|source| LogError::Io {
            path: source_name.into(),
            source,
        })?;
    parse(&data, source_name, n_segments)
}

/// Maps byte offsets to 1-based editor lines (line ends: LF, CRLF or a lone CR).
struct Lines<'a> {
    data: &'a [u8],
    /// Byte offset at which each line starts; `starts[0] == 0`.
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    fn new(data: &'a [u8]) -> Self {
        let mut starts = vec![0];
        let mut i = 0;
        while i < data.len() {
            match data[i] {
                b'\n' => starts.push(i + 1),
                b'\r' if data.get(i + 1) != Some(&b'\n') => starts.push(i + 1),
                _ => {}
            }
            i += 1;
        }
        Lines { data, starts }
    }

    /// The line of the record the csv reader started reading at byte `from`: skips what the
    /// reader skips before a record (a UTF-8 BOM at the start, line ends, `#` comment lines).
    fn record_line(&self, from: u64) -> u64 {
        let data = self.data;
        let mut b = usize::try_from(from).unwrap_or(usize::MAX).min(data.len());
        if b == 0 && data.starts_with(b"\xEF\xBB\xBF") {
            b = 3;
        }
        loop {
            while b < data.len() && (data[b] == b'\n' || data[b] == b'\r') {
                b += 1;
            }
            if b < data.len() && data[b] == b'#' {
                while b < data.len() && data[b] != b'\n' && data[b] != b'\r' {
                    b += 1;
                }
            } else {
                break;
            }
        }
        self.starts.partition_point(|&s| s <= b) as u64
    }

    fn of_position(&self, pos: Option<&csv::Position>) -> Option<u64> {
        pos.map(|p| self.record_line(p.byte()))
    }
}

/// Where each used column is in the header.
struct Layout {
    t: usize,
    /// Per segment: θ_L, δ, θ̇_L, δ̇.
    segments: Vec<[usize; 4]>,
    /// Per present sensor: its number and its 7 columns (x, y, z, qw, qx, qy, qz).
    sensors: Vec<(usize, [usize; 7])>,
}

fn map_csv_error(e: csv::Error, source_name: &str, lines: &Lines) -> LogError {
    let line = lines.of_position(e.position());
    let message = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(source) => LogError::Io {
            path: source_name.into(),
            source,
        },
        csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => match lines.of_position(pos.as_ref()).or(line) {
            Some(line) => LogError::FieldCount {
                source_name: source_name.to_owned(),
                line,
                expected: expected_len,
                found: len,
            },
            None => LogError::Csv {
                source_name: source_name.to_owned(),
                line: None,
                message: format!("row has {len} fields, the header has {expected_len}"),
            },
        },
        csv::ErrorKind::Utf8 { err, .. } => LogError::Csv {
            source_name: source_name.to_owned(),
            line,
            message: format!("invalid UTF-8 in field {}", err.field() + 1),
        },
        _ => LogError::Csv {
            source_name: source_name.to_owned(),
            line,
            message,
        },
    }
}

fn parse(data: &[u8], source_name: &str, n: usize) -> Result<ReplayLog, LogError> {
    let lines = Lines::new(data);
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(data);
    let header = rdr
        .headers()
        .map_err(|e| map_csv_error(e, source_name, &lines))?
        .clone();
    if header.is_empty() {
        return Err(LogError::NoSamples {
            source_name: source_name.to_owned(),
        });
    }
    let header_line = lines.of_position(header.position()).unwrap_or(1);
    let (layout, ignored_columns) = layout(&header, header_line, source_name, n)?;

    let mut samples = Vec::new();
    let mut dropouts = 0;
    let mut record = csv::StringRecord::new();
    let mut previous_t: Option<f64> = None;
    loop {
        match rdr.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => return Err(map_csv_error(e, source_name, &lines)),
        }
        let line = lines.of_position(record.position()).unwrap_or(0);
        let row = Row {
            record: &record,
            header: &header,
            source_name,
            line,
        };
        let t_s = row.required(layout.t)?;
        if let Some(previous_s) = previous_t {
            if t_s <= previous_s {
                return Err(LogError::NonIncreasingTime {
                    source_name: source_name.to_owned(),
                    line,
                    previous_s,
                    t_s,
                });
            }
        }
        previous_t = Some(t_s);

        let mut psi = Vec::with_capacity(n);
        let mut psi_dot = Vec::with_capacity(n);
        for cols in &layout.segments {
            psi.push(Psi {
                theta_l: row.required(cols[0])?,
                delta: row.required(cols[1])?,
            });
            psi_dot.push(PsiDot {
                theta_l_dot: row.required(cols[2])?,
                delta_dot: row.required(cols[3])?,
            });
        }

        let mut sensors = vec![None; n + 1];
        for (s, cols) in &layout.sensors {
            match row.sensor(*s, cols)? {
                Some(pose) => sensors[*s] = Some(pose),
                None => dropouts += 1,
            }
        }
        samples.push(Sample {
            t_s,
            psi,
            psi_dot,
            sensors,
        });
    }
    if samples.is_empty() {
        return Err(LogError::NoSamples {
            source_name: source_name.to_owned(),
        });
    }
    Ok(ReplayLog {
        samples,
        n_segments: n,
        sensors_present: layout.sensors.iter().map(|(s, _)| *s).collect(),
        ignored_columns,
        dropouts,
    })
}

/// Finds the used columns in the header; returns them and the ignored names.
fn layout(
    header: &csv::StringRecord,
    header_line: u64,
    source_name: &str,
    n: usize,
) -> Result<(Layout, Vec<String>), LogError> {
    let mut index: HashMap<&str, usize> = HashMap::new();
    let mut duplicated: HashSet<&str> = HashSet::new();
    for (i, name) in header.iter().enumerate() {
        if index.insert(name, i).is_some() {
            duplicated.insert(name);
        }
    }
    let mut used = vec![false; header.len()];
    let find = |name: &str, used: &mut Vec<bool>| -> Result<Option<usize>, LogError> {
        if duplicated.contains(name) {
            return Err(LogError::DuplicateColumn {
                source_name: source_name.to_owned(),
                line: header_line,
                column: name.to_owned(),
            });
        }
        Ok(index.get(name).map(|&i| {
            used[i] = true;
            i
        }))
    };
    let require = |name: &str, used: &mut Vec<bool>| -> Result<usize, LogError> {
        find(name, used)?.ok_or_else(|| LogError::MissingColumn {
            source_name: source_name.to_owned(),
            column: name.to_owned(),
        })
    };

    let t = require("t", &mut used)?;
    // Segments first: all 4n columns are required, so past this loop n < header.len() and
    // nothing below is sized by an unreasonable n.
    let mut segments = Vec::new();
    for k in 1..=n {
        let names = segment_columns(k);
        let mut cols = [0; 4];
        for (c, name) in cols.iter_mut().zip(&names) {
            *c = require(name, &mut used)?;
        }
        segments.push(cols);
    }
    let mut sensors = Vec::new();
    for s in 0..=n {
        let names = sensor_columns(s);
        let mut found = [None; 7];
        for (f, name) in found.iter_mut().zip(&names) {
            *f = find(name, &mut used)?;
        }
        let n_found = found.iter().filter(|f| f.is_some()).count();
        if n_found == 7 {
            sensors.push((s, found.map(|f| f.unwrap_or(0))));
        } else if n_found > 0 {
            let missing = names
                .iter()
                .zip(&found)
                .filter(|(_, f)| f.is_none())
                .map(|(name, _)| name.clone())
                .collect();
            return Err(LogError::IncompleteSensor {
                source_name: source_name.to_owned(),
                sensor: s,
                missing,
            });
        }
    }

    let mut ignored_columns: Vec<String> = Vec::new();
    let mut seen = HashSet::new();
    for (i, name) in header.iter().enumerate() {
        if !used[i] && seen.insert(name) {
            ignored_columns.push(name.to_owned());
        }
    }
    Ok((
        Layout {
            t,
            segments,
            sensors,
        },
        ignored_columns,
    ))
}

/// One data row being parsed.
struct Row<'a> {
    record: &'a csv::StringRecord,
    header: &'a csv::StringRecord,
    source_name: &'a str,
    line: u64,
}

/// Longest cell text quoted in an error message, in chars.
const MAX_QUOTED: usize = 40;

fn quoted(text: &str) -> String {
    if text.chars().count() <= MAX_QUOTED {
        format!("{text:?}")
    } else {
        let head: String = text.chars().take(MAX_QUOTED).collect();
        format!("{head:?}… ({} chars)", text.chars().count())
    }
}

impl Row<'_> {
    fn text(&self, col: usize) -> &str {
        self.record.get(col).unwrap_or("")
    }

    fn cell_error(&self, col: usize, message: String) -> LogError {
        LogError::Cell {
            source_name: self.source_name.to_owned(),
            line: self.line,
            column: self.header.get(col).unwrap_or("").to_owned(),
            message,
        }
    }

    /// A finite number (the cell is known to be non-empty or is reported as not a number).
    fn number(&self, col: usize) -> Result<f64, LogError> {
        let text = self.text(col);
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(self.cell_error(col, format!("not finite: {}", quoted(text)))),
            Err(_) => Err(self.cell_error(col, format!("not a number: {}", quoted(text)))),
        }
    }

    /// `t` or a commanded cell: must be present and a finite number.
    fn required(&self, col: usize) -> Result<f64, LogError> {
        if self.text(col).is_empty() {
            return Err(self.cell_error(
                col,
                "empty cell (only sensor cells may be empty, as a dropout)".to_owned(),
            ));
        }
        self.number(col)
    }

    /// Sensor `s`'s pose, `None` for a dropout (all 7 cells empty).
    fn sensor(&self, s: usize, cols: &[usize; 7]) -> Result<Option<Iso3>, LogError> {
        let empty: Vec<usize> = cols
            .iter()
            .copied()
            .filter(|&c| self.text(c).is_empty())
            .collect();
        if empty.len() == cols.len() {
            return Ok(None);
        }
        if !empty.is_empty() {
            return Err(LogError::PartialDropout {
                source_name: self.source_name.to_owned(),
                line: self.line,
                sensor: s,
                empty_columns: empty
                    .iter()
                    .map(|&c| self.header.get(c).unwrap_or("").to_owned())
                    .collect(),
            });
        }
        let mut v = [0.0; 7];
        for (x, &c) in v.iter_mut().zip(cols) {
            *x = self.number(c)?;
        }
        let [x, y, z, qw, qx, qy, qz] = v;
        let q = nalgebra::Quaternion::new(qw, qx, qy, qz);
        let norm = q.norm();
        // Finite cells give a finite or infinite norm, never NaN; infinite is rejected here.
        if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
            return Err(LogError::NonUnitQuaternion {
                source_name: self.source_name.to_owned(),
                line: self.line,
                sensor: s,
                norm,
            });
        }
        let q = if (norm - 1.0).abs() <= UNIT_TO_ROUNDING {
            Quat::new_unchecked(q)
        } else {
            Quat::new_unchecked(q / norm)
        };
        Ok(Some(Iso3::from_parts(
            nalgebra::Translation3::new(x, y, z),
            q,
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str, n: usize) -> Result<ReplayLog, LogError> {
        read_log_from(text.as_bytes(), "log.csv", n)
    }

    fn header(n: usize, sensors: &[usize]) -> String {
        let mut cols = vec!["t".to_owned()];
        for k in 1..=n {
            cols.extend(segment_columns(k));
        }
        for &s in sensors {
            cols.extend(sensor_columns(s));
        }
        cols.join(",")
    }

    #[test]
    fn lines_follow_the_editor() {
        let data = b"# c\r\nt,a\r\n\r\n# x\n1,2\r3,4\n";
        let l = Lines::new(data);
        assert_eq!(l.record_line(0), 2);
        assert_eq!(l.record_line(5), 2);
        // After the header's CRLF the reader resumes at the blank line (line 3).
        assert_eq!(l.record_line(10), 5);
        assert_eq!(l.record_line(data.len() as u64), 7);
        assert_eq!(l.record_line(u64::MAX), 7);
        let bom = b"\xEF\xBB\xBF#c\nt\n";
        assert_eq!(Lines::new(bom).record_line(0), 2);
    }

    #[test]
    fn minimal_log_zero_segments() {
        let log = read("t\n0\n0.5\n", 0).unwrap();
        assert_eq!(log.samples.len(), 2);
        assert_eq!(log.samples[1].t_s, 0.5);
        assert_eq!(log.samples[0].sensors, vec![None]);
        assert!(log.sensors_present.is_empty());
    }

    #[test]
    fn line_numbers_after_comments_and_crlf() {
        let h = header(1, &[]);
        let text = format!("# recorded\r\n{h}\r\n0,1,0,0,0\r\n# gap\r\n\r\n1,1,x,0,0\r\n");
        let e = read(&text, 1).unwrap_err();
        assert_eq!(e.line(), Some(6), "{e}");
        assert_eq!(e.column(), Some("delta.1"));
        assert_eq!(
            e.to_string(),
            "log.csv:6: column delta.1: not a number: \"x\""
        );
    }

    #[test]
    fn quaternion_is_normalized_but_unit_kept_exact() {
        let h = header(0, &[0]);
        let log = read(&format!("{h}\n0,1,2,3,1.0005,0,0,0\n1,1,2,3,1,0,0,0\n"), 0).unwrap();
        let q0 = log.samples[0].sensors[0].unwrap().rotation;
        assert_eq!(q0.w, 1.0);
        let q1 = log.samples[1].sensors[0].unwrap().rotation;
        assert_eq!(q1.w, 1.0);
        assert_eq!(
            log.samples[0].sensors[0].unwrap().translation.vector,
            crate::math::Vec3::new(1.0, 2.0, 3.0)
        );
    }

    #[test]
    fn huge_n_segments_is_an_error_not_a_panic() {
        let e = read("t\n0\n", usize::MAX).unwrap_err();
        assert!(matches!(e, LogError::MissingColumn { ref column, .. } if column == "theta_l.1"));
    }

    #[test]
    fn long_cell_text_is_shortened() {
        let long = "a".repeat(1000);
        let e = read(&format!("t\n{long}\n"), 0).unwrap_err();
        assert!(e.to_string().len() < 200, "{e}");
    }

    #[test]
    fn invalid_utf8_is_a_csv_error_with_line() {
        let mut data = b"t,extra\n0,a\n1,\xff\n".to_vec();
        data.extend_from_slice(b"2,b\n");
        let e = read_log_from(&data[..], "log.csv", 0).unwrap_err();
        assert!(matches!(e, LogError::Csv { line: Some(3), .. }), "{e:?}");
    }
}
