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
    /// Detected with no true contact at or before the detection.
    pub false_alarm: bool,
    pub localized_disk: Option<usize>,
    /// |localized − true| in disks and along the arc in mm (touched and localized only).
    pub error_disks: Option<usize>,
    pub error_mm: Option<f64>,
    /// Time the robot was commanded to move while the segment was monitored and not yet
    /// touched, s: the exposure of false alarms per hour.
    pub monitored_motion_s: f64,
}

use std::path::Path;

use super::SweepError;

/// The header of a rows file whose spec has the grid columns `grid_columns`.
pub fn header(grid_columns: &[&str]) -> Vec<String> {
    todo!()
}

/// The row as CSV cells, in [`header`] order (floats in shortest round-trip form, so that
/// reading the file back gives the same values bit for bit).
pub fn record(row: &TrialRow) -> Vec<String> {
    todo!()
}

/// Writes `rows` with their header to `path` whole (a temporary file renamed into place).
pub fn write_rows(path: &Path, grid_columns: &[&str], rows: &[TrialRow]) -> Result<(), SweepError> {
    todo!()
}

/// Appends `rows` (no header) as CSV text to `out`.
pub fn append_rows(out: &mut Vec<u8>, rows: &[TrialRow]) {
    todo!()
}

/// Reads a rows file written by [`write_rows`], or a journal (header then appended rows). A
/// last line cut short (a crash mid-write) is dropped, not an error.
pub fn read_rows(path: &Path, grid_columns: &[&str]) -> Result<Vec<TrialRow>, SweepError> {
    todo!()
}
