//! The seam every method plugs into: a [`Detector`] watches the stream and says when a segment
//! is in contact; a [`Localizer`] watches the same stream and, told of a detection, says where.
//!
//! Both see only what a real robot's computer sees (docs/methods.md): the [`Sample`]s, in time
//! order — the commanded ψ and ψ̇ and every mounted sensor's measured pose or dropout — and,
//! when they are built, the robot file. Never ground truth or simulator state: the stream is the
//! same type whether it comes from the simulator's virtual trackers or a recorded log.

use crate::detect::Detection;
use crate::localize::Localization;
use crate::pipeline::{PipelineError, PipelineEvent, RecordLog, NO_RECORDS};
use crate::sample::Sample;

/// A streaming contact detector over the whole robot. It may watch one segment at a time (as
/// the paper's Algorithm 1 does) or the whole arm; either way it reports its detections per
/// segment, latched (the first detection of a segment stands).
pub trait Detector: Send {
    /// Takes the next sample (in time order), appending what it found to `events`: detections
    /// ([`PipelineEvent::Detected`]) and, if it has such a notion, window starts and resets.
    fn push(
        &mut self,
        sample: &Sample,
        events: &mut Vec<PipelineEvent>,
    ) -> Result<(), PipelineError>;

    /// Segment `k`'s first detection so far.
    fn detection(&self, k: usize) -> Option<Detection>;

    /// Whether segment `k` can be watched at all with the robot's sensors.
    fn monitored(&self, k: usize) -> bool;

    /// Segment `k`'s score over time so far: one row per estimate, with its threshold and
    /// whether the detector was enabled (what plots and viewers draw). Empty for a detector
    /// that keeps no score.
    fn records(&self, _k: usize) -> &RecordLog {
        &NO_RECORDS
    }

    /// The threshold segment `k`'s score is compared with, in the score's units.
    fn threshold(&self, _k: usize) -> Option<f64> {
        None
    }

    /// How it estimates, for people (the paper's: its twist estimators).
    fn describe(&self) -> String {
        String::new()
    }

    /// How far its estimates look ahead of the newest sample at sample period `dt_s`, s.
    fn delay_s(&self, _dt_s: f64) -> f64 {
        0.0
    }
}

/// A contact localizer. It sees every sample, as the detector does, so that it can keep what
/// it needs; when a segment detects, it is told when (the detection's window and instant) and
/// answers where: the disk, its arc length σ, and optionally a force.
pub trait Localizer: Send {
    /// Takes the next sample (in time order), before the detector's verdict on it.
    fn push(&mut self, sample: &Sample) -> Result<(), PipelineError>;

    /// Where segment `k`'s contact is, given its detection; `Ok(None)` when it cannot say yet
    /// (a localizer that gathers evidence after the detection answers from [`Self::poll`]).
    fn localize(
        &mut self,
        k: usize,
        detection: &Detection,
    ) -> Result<Option<Localization>, PipelineError>;

    /// Asked after every sample while segment `k` has detected and has no answer: the answer,
    /// once there is one. By default there is none (the answer comes from `localize` or never).
    fn poll(&mut self, _k: usize) -> Result<Option<Localization>, PipelineError> {
        Ok(None)
    }

    /// While segment `k`'s answer is pending: its posterior on the evidence so far, for a
    /// viewer to draw as it sharpens; it does not change the answer. `Ok(None)` from a
    /// localizer that keeps no posterior (the default).
    fn belief(&self, _k: usize) -> Result<Option<Localization>, PipelineError> {
        Ok(None)
    }
}
