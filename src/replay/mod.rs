//! Recorded tracker logs (CSV, SI): reading, writing.
//!
//! The format is described in DESIGN.md ("Files and formats / Replay log") and in
//! [`log_read`]'s module doc. Errors name the 1-based file line, as an editor shows it.

mod error;
mod log_read;
mod log_write;

pub use error::LogError;
pub use log_read::{read_log, read_log_from, ReplayLog, QUATERNION_NORM_TOLERANCE};
pub use log_write::{write_log, write_log_file};
