//! Reading a replay log (CSV, SI) into [`Sample`]s.
//!
//! The format (docs/design.md, "Replay log"): one row per sample under a header naming the columns;
//! column order is free, matching is by exact name after trimming whitespace:
//!
//! * `t` (s), strictly increasing;
//! * for each segment k = 1..=n: `theta_l.k`, `delta.k` (rad), `theta_l_dot.k`, `delta_dot.k`
//!   (rad/s), all required;
//! * optionally, as a group: `base.insertion`, `base.roll` (m, rad), `base.insertion_dot`,
//!   `base.roll_dot` (m/s, rad/s), the commanded base joints (zero without them);
//! * for each sensor s = 0..=n, optionally: `sensor<s>.x`, `.y`, `.z` (m), `.qw`, `.qx`, `.qy`,
//!   `.qz` (unit quaternion, tracker frame). A sensor is in the log when all 7 columns are in
//!   the header; a row leaving all 7 cells empty is a dropout;
//! * for each sensor s, optionally: `sensor<s>.indicator` (m, ≥ 0), the tracker's distortion
//!   indicator as an equivalent position error (docs/design.md); an empty cell is none.
//!
//! Lines starting with `#` are comments, blank lines are skipped, cells are trimmed. Unknown
//! columns are ignored and reported in [`ReplayLog::ignored_columns`].
//!
//! Line numbers in errors are 1-based file lines as an editor shows them (the header is line 1
//! when nothing precedes it; comment and blank lines count). They are counted from the bytes
//! as they stream past (`lines.rs`) rather than taken from `csv::Position::line()`, which
//! reports the line where the reader resumed (the first of any comment or blank lines before
//! the record) and is one short after CRLF line ends.
//!
//! The reader is [`LogStream`], one sample at a time in memory bounded by a row (`stream.rs`);
//! [`read_log`] and [`read_log_from`] collect it.

mod columns;
mod lines;
mod row;
mod stream;

use std::io::Read;
use std::path::Path;

use super::error::LogError;
use crate::sample::Sample;

pub(crate) use columns::{indicator_column, segment_columns, sensor_columns, BASE_COLUMNS};
pub use stream::{scan_log, scan_log_until, LogStream, LogSummary};

/// The largest magnitude of a log's robot quantity (commanded ψ and ψ̇, base joints and rates,
/// pose cells), in its SI unit. No robot's value comes near a million m, rad or rad/s; beyond it
/// a cell is a corrupt write, not a reading (a commanded 1e308 rad is as finite as 0 but no
/// command). Time is not bounded: a clock may count from the Unix epoch.
pub const MAX_ABS_VALUE: f64 = 1e6;

/// Largest accepted `| |q| − 1 |` of a logged quaternion; accepted ones are normalized.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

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

/// Reads the log at `path` for a robot of `n_segments` segments, all its samples in memory
/// (a long log is better read as a [`LogStream`]).
///
/// Errors name the path as displayed and the 1-based file line (see the module doc).
pub fn read_log(path: &Path, n_segments: usize) -> Result<ReplayLog, LogError> {
    collect(LogStream::open(path, n_segments)?, n_segments)
}

/// Reads a log from `reader`; `source_name` is what errors call it.
///
/// Errors name the 1-based file line (see the module doc); the first error in file order is
/// the one reported (a read failure after a bad row reports the row).
pub fn read_log_from<R: Read>(
    reader: R,
    source_name: &str,
    n_segments: usize,
) -> Result<ReplayLog, LogError> {
    collect(LogStream::new(reader, source_name, n_segments)?, n_segments)
}

/// Every sample of `stream`, and what its header held.
fn collect<R: Read>(mut stream: LogStream<R>, n: usize) -> Result<ReplayLog, LogError> {
    let samples = stream.by_ref().collect::<Result<Vec<_>, _>>()?;
    Ok(ReplayLog {
        samples,
        n_segments: n,
        sensors_present: stream.sensors_present().to_vec(),
        ignored_columns: stream.ignored_columns().to_vec(),
        dropouts: stream.dropouts(),
    })
}

#[cfg(test)]
mod tests {
    use super::columns::{segment_columns, sensor_columns};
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
