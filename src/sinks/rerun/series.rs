//! μ_k(t) and ε_k(t), buffered and sent as columns (one chunk per [`BATCH`] values) instead of
//! one log call per value: a fraction of the cost, and a spawned viewer still sees the plot
//! grow while the run goes on.

use super::style::TIMELINE;
use super::RerunError;
use ::rerun::{RecordingStream, Scalars, TimeColumn};

/// Values per chunk.
const BATCH: usize = 64;

/// One scalar time series at one entity path.
#[derive(Debug)]
pub struct Series {
    path: String,
    times_s: Vec<f64>,
    values: Vec<f64>,
}

impl Series {
    pub fn new(path: String) -> Self {
        Self {
            path,
            times_s: Vec::with_capacity(BATCH),
            values: Vec::with_capacity(BATCH),
        }
    }

    /// Adds one value (NaN where μ is undefined, so that there is one value per record and the
    /// line breaks there).
    pub fn push(&mut self, t_s: f64, value: f64) {
        self.times_s.push(t_s);
        self.values.push(value);
    }

    pub fn flush_if_full(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        if self.values.len() >= BATCH {
            self.flush(rec)
        } else {
            Ok(())
        }
    }

    /// Sends what is buffered.
    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        if self.values.is_empty() {
            return Ok(());
        }
        let times = TimeColumn::new_duration_secs(TIMELINE, self.times_s.drain(..));
        let columns = Scalars::new(self.values.drain(..))
            .columns_of_unit_batches()
            .map_err(RerunError::log)?;
        rec.send_columns(self.path.as_str(), [times], columns)
            .map_err(RerunError::log)
    }
}
