//! A replay log read one sample at a time, in memory bounded by a row, not by the log.
//!
//! [`LogStream`] is the one parser of the format: [`read_log`](super::read_log) collects it,
//! `axode replay` runs the methods on it as it reads (after a first pass, [`scan_log`], has
//! checked the whole file, so that a bad row late in an hour-long log is reported before any
//! work). What it keeps besides the current row is fixed by the header: the layout, the
//! previous `t`, counts.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use super::columns::{layout, Layout};
use super::lines::{map_csv_error, Counted};
use super::row::Row;
use crate::replay::error::LogError;
use crate::sample::Sample;

/// A log being read: its header's layout, then one [`Sample`] per data row in file order.
///
/// Yields `Err` once and then ends: on the first bad row, or [`LogError::NoSamples`] at the
/// end of a log without data rows.
pub struct LogStream<R: Read> {
    rdr: csv::Reader<Counted<R>>,
    header: csv::StringRecord,
    layout: Layout,
    source_name: String,
    n: usize,
    record: csv::StringRecord,
    previous_t: Option<f64>,
    /// What the log has held so far.
    summary: LogSummary,
    done: bool,
}

/// What a whole log holds, without its samples: [`scan_log`]'s answer.
#[derive(Debug, Clone, PartialEq)]
pub struct LogSummary {
    /// Data rows (samples).
    pub samples: usize,
    /// The sensors (0..=n) whose 7 columns are in the header, ascending.
    pub sensors_present: Vec<usize>,
    /// The sensors with a distortion-indicator column (`sensor<s>.indicator`), ascending.
    pub indicators_present: Vec<usize>,
    /// Header names the reader did not use, in header order, each once.
    pub ignored_columns: Vec<String>,
    /// (row, present sensor) pairs left empty.
    pub dropouts: usize,
}

impl LogStream<BufReader<File>> {
    /// Opens the log at `path` for `n_segments` segments and reads its header. Errors name the
    /// path as displayed.
    pub fn open(path: &Path, n_segments: usize) -> Result<Self, LogError> {
        let file = File::open(path).map_err(|source| LogError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::new(
            BufReader::new(file),
            &path.display().to_string(),
            n_segments,
        )
    }
}

impl<R: Read> LogStream<R> {
    /// Reads the header from `reader`; `source_name` is what errors call it.
    pub fn new(reader: R, source_name: &str, n_segments: usize) -> Result<Self, LogError> {
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .flexible(false)
            .from_reader(Counted::new(reader));
        let header = match rdr.headers() {
            Ok(h) => h.clone(),
            Err(e) => return Err(map_csv_error(e, source_name, &rdr.get_ref().lines)),
        };
        if header.is_empty() {
            return Err(LogError::NoSamples {
                source_name: source_name.to_owned(),
            });
        }
        let header_line = rdr
            .get_ref()
            .lines
            .of_position(header.position())
            .unwrap_or(1);
        let next = rdr.position().byte();
        rdr.get_mut().lines.settle(next);
        let (layout, ignored_columns) = layout(&header, header_line, source_name, n_segments)?;
        Ok(LogStream {
            rdr,
            summary: LogSummary {
                samples: 0,
                sensors_present: layout.sensors.iter().map(|(s, _)| *s).collect(),
                indicators_present: layout.indicators.iter().map(|(s, _)| *s).collect(),
                ignored_columns,
                dropouts: 0,
            },
            header,
            layout,
            source_name: source_name.to_owned(),
            n: n_segments,
            record: csv::StringRecord::new(),
            previous_t: None,
            done: false,
        })
    }

    /// The sensors (0..=n) whose 7 columns are in the header, ascending.
    pub fn sensors_present(&self) -> &[usize] {
        &self.summary.sensors_present
    }

    /// Header names the reader does not use, in header order, each once (the CLI warns).
    pub fn ignored_columns(&self) -> &[String] {
        &self.summary.ignored_columns
    }

    /// Sensor samples skipped so far: (row, present sensor) pairs left empty.
    pub fn dropouts(&self) -> usize {
        self.summary.dropouts
    }

    /// Samples yielded so far.
    pub fn samples(&self) -> usize {
        self.summary.samples
    }

    /// The next sample, `None` after the last (or after an error).
    pub fn next_sample(&mut self) -> Option<Result<Sample, LogError>> {
        if self.done {
            return None;
        }
        let sample = self.read_row();
        match &sample {
            Some(Ok(_)) => self.summary.samples += 1,
            Some(Err(_)) => self.done = true,
            None => {
                self.done = true;
                if self.summary.samples == 0 {
                    return Some(Err(LogError::NoSamples {
                        source_name: self.source_name.clone(),
                    }));
                }
            }
        }
        sample
    }

    /// Reads the rest of the log, checking every row, and says what it held.
    pub fn summary(self) -> Result<LogSummary, LogError> {
        let never = std::sync::atomic::AtomicBool::new(false);
        Ok(self
            .summary_until(&never)?
            .expect("a scan nobody stops ends"))
    }

    /// [`LogStream::summary`] that gives up, with `Ok(None)`, once `stop` is set.
    pub fn summary_until(
        mut self,
        stop: &std::sync::atomic::AtomicBool,
    ) -> Result<Option<LogSummary>, LogError> {
        while let Some(sample) = self.next_sample() {
            sample?;
            if stop.load(std::sync::atomic::Ordering::Relaxed) {
                return Ok(None);
            }
        }
        Ok(Some(self.summary))
    }

    fn read_row(&mut self) -> Option<Result<Sample, LogError>> {
        match self.rdr.read_record(&mut self.record) {
            Ok(true) => {}
            Ok(false) => return None,
            Err(e) => {
                return Some(Err(map_csv_error(
                    e,
                    &self.source_name,
                    &self.rdr.get_ref().lines,
                )))
            }
        }
        let lines = &self.rdr.get_ref().lines;
        let line = lines.of_position(self.record.position()).unwrap_or(0);
        let next = self.rdr.position().byte();
        self.rdr.get_mut().lines.settle(next);
        let row = Row {
            record: &self.record,
            header: &self.header,
            source_name: &self.source_name,
            line,
        };
        let t_s = match row.time(self.layout.t) {
            Ok(t_s) => t_s,
            Err(e) => return Some(Err(e)),
        };
        if let Some(previous_s) = self.previous_t.replace(t_s) {
            if t_s <= previous_s {
                return Some(Err(LogError::NonIncreasingTime {
                    source_name: self.source_name.clone(),
                    line,
                    previous_s,
                    t_s,
                }));
            }
        }
        Some(row.sample(t_s, &self.layout, self.n, &mut self.summary.dropouts))
    }
}

impl<R: Read> Iterator for LogStream<R> {
    type Item = Result<Sample, LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_sample()
    }
}

/// Reads the whole log at `path` for `n_segments` segments, checking every row and keeping no
/// sample: the first pass of `axode replay`.
pub fn scan_log(path: &Path, n_segments: usize) -> Result<LogSummary, LogError> {
    LogStream::open(path, n_segments)?.summary()
}

/// [`scan_log`] that gives up, with `Ok(None)`, once `stop` is set (Ctrl-C while a long log is
/// checked, before anything has run).
///
/// # Errors
/// As [`scan_log`].
pub fn scan_log_until(
    path: &Path,
    n_segments: usize,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<Option<LogSummary>, LogError> {
    LogStream::open(path, n_segments)?.summary_until(stop)
}
