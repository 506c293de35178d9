//! Every method's score, threshold and events under its own name, when a run has more than one
//! method (`--method` given twice or more), so that the methods can be compared side by side:
//!
//! - `methods/<label>/seg{k}/score`: the score with the gate open, NaN (a gap) with it closed
//!   or undefined, one value per record, as `plots/smd/seg{k}`;
//! - `methods/<label>/seg{k}/gated`: the score with the gate closed (not in the default view);
//! - `methods/<label>/seg{k}/threshold`;
//! - `methods/<label>/events`: detections (WARN, when known) and localizations (INFO, with the
//!   disk, at the detection's instant);
//! - `methods/<label>/events/windows`: every window start and reset (DEBUG; not in the default
//!   view, as `events/windows`).
//!
//! `<label>` is the method's label as `--method` names it (`paper`, `paper:epsilon_mm=8`), as
//! one entity path part escaped the way Rerun escapes (`methods/paper\:epsilon_mm\=8/…`): the
//! viewer's entity tree shows the label itself. The score and threshold series are both named
//! by the label (the threshold is drawn thinner in a paler shade of the method's colour), and
//! the events' texts start with it. The same label given twice gets `#n` (its place among the
//! methods, from 1) from its second use on.
//!
//! With a single method (no `--method`, or one) nothing is logged here: its score already is
//! `plots/smd/seg{k}`, and the recording stays as it was. The sink learns how many methods there
//! are from the calls themselves: every sample calls `method_step` for each method in order, so
//! the second sample settles it (a second method's call, or the first method's second call);
//! until then what the first method gave (one sample's records and events) is held back.
//! A method that first appears after the count was settled at one is not logged.

use super::layout;
use super::series::Series;
use super::style::{self, Rgba};
use super::RerunError;
use crate::pipeline::{PipelineEvent, SmdRecord};
use ::rerun::RecordingStream;

fn err(e: impl std::fmt::Display) -> RerunError {
    RerunError::log(e)
}

/// A method the recording shows: its place, its label and its entity path part.
#[derive(Debug, Clone, PartialEq)]
pub struct Shown {
    pub index: usize,
    /// As `--method` names it (with `#n` for a label given before).
    pub label: String,
    pub part: String,
}

/// One method's series and what it found.
#[derive(Debug)]
struct Track {
    shown: Shown,
    score: Vec<Series>,
    gated: Vec<Series>,
    threshold: Vec<Series>,
    /// When each segment's latest detection was known: a localization is logged there.
    last_detection_s: Vec<Option<f64>>,
    /// The newest record's instant, s.
    last_t_s: f64,
    /// Events seen before the sink knew whether to log methods.
    pending: Vec<PipelineEvent>,
}

impl Track {
    fn new(shown: Shown, n_segments: usize) -> Self {
        let part = &shown.part;
        let series = |path: fn(&str, usize) -> String| {
            (1..=n_segments)
                .map(|k| Series::new(path(part, k)))
                .collect()
        };
        Self {
            score: series(layout::method_score_path),
            gated: series(layout::method_gated_path),
            threshold: series(layout::method_threshold_path),
            last_detection_s: vec![None; n_segments],
            last_t_s: 0.0,
            pending: Vec::new(),
            shown,
        }
    }

    /// The series' names and colours, and what the method found before it was known to be
    /// logged.
    fn begin(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        let Shown {
            index, label, part, ..
        } = &self.shown;
        let line = |name: String, colour: Rgba, width: f32| {
            ::rerun::SeriesLines::new()
                .with_names([name])
                .with_colors([colour])
                .with_widths([width])
        };
        for k in 1..=self.score.len() {
            let score = line(
                label.clone(),
                style::method_colour(*index),
                style::METHOD_SCORE_WIDTH,
            );
            rec.log_static(layout::method_score_path(part, k), &score)
                .map_err(err)?;
            // Named as the score: the plot's legend (egui's) gives items of one name one
            // entry, so it lists each method once, not twice as wide with "…: threshold".
            let threshold = line(
                label.clone(),
                style::method_threshold_colour(*index),
                style::METHOD_THRESHOLD_WIDTH,
            );
            rec.log_static(layout::method_threshold_path(part, k), &threshold)
                .map_err(err)?;
            let gated = line(
                format!("{label}: gate closed"),
                style::GATED_SERIES,
                style::METHOD_THRESHOLD_WIDTH,
            );
            rec.log_static(layout::method_gated_path(part, k), &gated)
                .map_err(err)?;
        }
        for event in std::mem::take(&mut self.pending) {
            self.log_event(rec, &event)?;
        }
        Ok(())
    }

    fn push(
        &mut self,
        rec: &RecordingStream,
        records: &[(usize, SmdRecord)],
        send: bool,
    ) -> Result<(), RerunError> {
        for (k, r) in records {
            let i = k.wrapping_sub(1);
            if i >= self.score.len() {
                continue;
            }
            let step = &r.step;
            let score = step.score.unwrap_or(f64::NAN);
            self.score[i].push(step.t_s, if step.gate_open { score } else { f64::NAN });
            if !step.gate_open && step.score.is_some() {
                self.gated[i].push(step.t_s, score);
            }
            self.threshold[i].push(step.t_s, step.threshold);
            self.last_t_s = step.t_s;
            if send {
                for s in [
                    &mut self.score[i],
                    &mut self.gated[i],
                    &mut self.threshold[i],
                ] {
                    s.flush_if_full(rec)?;
                }
            }
        }
        Ok(())
    }

    fn flush(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        let all = self
            .score
            .iter_mut()
            .chain(&mut self.gated)
            .chain(&mut self.threshold);
        for s in all {
            s.flush(rec)?;
        }
        Ok(())
    }

    fn log_event(
        &mut self,
        rec: &RecordingStream,
        event: &PipelineEvent,
    ) -> Result<(), RerunError> {
        let label = &self.shown.label;
        let events = layout::method_events_path(&self.shown.part);
        let windows = layout::method_window_events_path(&self.shown.part);
        let (path, t_s, level, text) = match event {
            PipelineEvent::WindowStarted { segment, t_s } => (
                windows,
                *t_s,
                "DEBUG",
                format!("{label}: segment {segment}: detection window started"),
            ),
            PipelineEvent::WindowReset { segment, t_s } => (
                windows,
                *t_s,
                "DEBUG",
                format!("{label}: segment {segment}: detection window reset"),
            ),
            PipelineEvent::Detected { segment, detection } => {
                let t_s = detection.detected_available_s;
                if let Some(last) = self.last_detection_s.get_mut(segment.wrapping_sub(1)) {
                    *last = Some(t_s);
                }
                let text = format!(
                    "{label}: segment {segment}: contact DETECTED at {t_s:.3} s (window from \
                     {:.3} s)",
                    detection.window_start_available_s
                );
                (events, t_s, "WARN", text)
            }
            PipelineEvent::SensorFault { fault } => (
                events,
                fault.detected_s,
                "ERROR",
                format!(
                    "{label}: SENSOR FAULT: {}",
                    super::pipeline::describe_fault(fault)
                ),
            ),
            PipelineEvent::SensorResumed { fault } => (
                events,
                fault.resumed_s.unwrap_or(fault.detected_s),
                "INFO",
                format!("{label}: sensor(s) {:?} trusted again", fault.sensors),
            ),
            PipelineEvent::Localized {
                segment,
                localization,
            } => {
                // A localization answers the detection, at its instant, or when it was known.
                let t_s = localization.available_s.unwrap_or_else(|| {
                    self.last_detection_s
                        .get(segment.wrapping_sub(1))
                        .copied()
                        .flatten()
                        .unwrap_or(self.last_t_s)
                });
                let text = format!(
                    "{label}: segment {segment}: {}",
                    super::pipeline::describe_localization(localization)
                );
                (events, t_s, "INFO", text)
            }
        };
        style::set_time(rec, t_s);
        rec.log(
            path,
            &::rerun::TextLog::new(text).with_level(level.to_string()),
        )
        .map_err(err)
    }
}

/// Every method's track, by place (see the module docs).
#[derive(Debug, Default)]
pub struct Methods {
    n_segments: usize,
    tracks: Vec<Option<Track>>,
    /// Whether the first method has been called once.
    seen_first: bool,
    /// Several methods (logged), one (nothing logged), or not known yet.
    several: Option<bool>,
}

impl Methods {
    pub fn new(n_segments: usize) -> Self {
        Self {
            n_segments,
            ..Self::default()
        }
    }

    /// Method `index` appended `records`. True when this call settled how many methods there
    /// are (the blueprint can be sent).
    pub fn step(
        &mut self,
        rec: &RecordingStream,
        index: usize,
        label: &str,
        records: &[(usize, SmdRecord)],
    ) -> Result<bool, RerunError> {
        let settled = self.note(rec, index)?;
        let send = match self.several {
            Some(false) => return Ok(settled),
            Some(true) => true,
            None => false,
        };
        self.track(rec, index, label)?.push(rec, records, send)?;
        Ok(settled)
    }

    /// Method `index` found `event`.
    pub fn event(
        &mut self,
        rec: &RecordingStream,
        index: usize,
        label: &str,
        event: &PipelineEvent,
    ) -> Result<(), RerunError> {
        let now = match self.several {
            Some(false) => return Ok(()),
            Some(true) => true,
            None => false,
        };
        let track = self.track(rec, index, label)?;
        if now {
            track.log_event(rec, event)
        } else {
            track.pending.push(event.clone());
            Ok(())
        }
    }

    /// Settles the count if no call did (at most one sample was seen: one method). True when
    /// this call settled it.
    pub fn settle(&mut self) -> bool {
        if self.several.is_some() {
            return false;
        }
        self.several = Some(false);
        self.tracks.clear();
        true
    }

    /// The methods shown under `methods/` (none with a single method).
    pub fn shown(&self) -> Vec<Shown> {
        if self.several != Some(true) {
            return Vec::new();
        }
        self.tracks
            .iter()
            .flatten()
            .map(|t| t.shown.clone())
            .collect()
    }

    /// Sends what is buffered.
    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        if self.several != Some(true) {
            return Ok(());
        }
        for t in self.tracks.iter_mut().flatten() {
            t.flush(rec)?;
        }
        Ok(())
    }

    /// What a call of method `index` says about how many methods there are; true when it
    /// settles that.
    fn note(&mut self, rec: &RecordingStream, index: usize) -> Result<bool, RerunError> {
        if self.several.is_some() {
            return Ok(false);
        }
        if index > 0 {
            self.several = Some(true);
            for t in self.tracks.iter_mut().flatten() {
                t.begin(rec)?;
            }
            return Ok(true);
        }
        if self.seen_first {
            self.several = Some(false);
            self.tracks.clear();
            return Ok(true);
        }
        self.seen_first = true;
        Ok(false)
    }

    /// Method `index`'s track, made at its first call (and begun if methods are being logged).
    fn track(
        &mut self,
        rec: &RecordingStream,
        index: usize,
        label: &str,
    ) -> Result<&mut Track, RerunError> {
        if self.tracks.len() <= index {
            self.tracks.resize_with(index + 1, || None);
        }
        if self.tracks[index].is_none() {
            let taken = |l: &str| self.tracks.iter().flatten().any(|t| t.shown.label == l);
            let label = if taken(label) {
                format!("{label}#{}", index + 1)
            } else {
                label.to_string()
            };
            let shown = Shown {
                index,
                part: layout::method_part(&label),
                label,
            };
            let mut track = Track::new(shown, self.n_segments);
            if self.several == Some(true) {
                track.begin(rec)?;
            }
            self.tracks[index] = Some(track);
        }
        self.tracks[index]
            .as_mut()
            .ok_or_else(|| err("no such method"))
    }
}
