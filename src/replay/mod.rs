//! Recorded tracker logs (CSV, SI): reading, writing.
//!
//! Format (docs/design.md, "Files and formats / Replay log"): a header naming the columns, in any
//! order: `t` (s, strictly increasing); per segment k = 1..=n `theta_l.k`, `delta.k`,
//! `theta_l_dot.k`, `delta_dot.k` (required); per sensor s = 0..=n, optionally, all 7 of
//! `sensor<s>.x`, `.y`, `.z` (m), `.qw`, `.qx`, `.qy`, `.qz` (unit quaternion). 7 empty cells
//! are a dropout. `#` lines are comments; cells are trimmed; unknown columns are reported in
//! [`ReplayLog::ignored_columns`].
//!
//! Errors name the 1-based file line as an editor shows it (header = line 1 when nothing
//! precedes it; comment and blank lines count). A log is read as a [`LogStream`], one sample at
//! a time in bounded memory; [`read_log`] collects one into a [`ReplayLog`].

mod error;
mod log_read;
mod log_write;

pub use error::LogError;
pub use log_read::{
    read_log, read_log_from, scan_log, scan_log_until, LogStream, LogSummary, ReplayLog,
    QUATERNION_NORM_TOLERANCE,
};
pub use log_write::{write_log, write_log_file};
