//! The streaming pipeline: samples in, events and per-segment outcomes out.

use super::channel::Channel;
use super::{PipelineConfig, PipelineError};
use crate::detect::{Detection, DetectorStep};
use crate::estimate::EstimatorConfig;
use crate::localize::{Aggregate, Localization};
use crate::robot::Robot;
use crate::sample::{Psi, PsiDot, Sample};

/// Something worth telling a user (or a viewer) the moment it happens.
#[derive(Debug, Clone, PartialEq)]
pub enum PipelineEvent {
    WindowStarted {
        segment: usize,
        t_s: f64,
    },
    WindowReset {
        segment: usize,
        t_s: f64,
    },
    Detected {
        segment: usize,
        detection: Detection,
    },
    Localized {
        segment: usize,
        localization: Localization,
    },
}

/// One detector step with the commanded values it used: one row of μ_k(t).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmdRecord {
    pub step: DetectorStep,
    pub psi: Psi,
    pub psi_dot: PsiDot,
}

/// What the pipeline found for one segment.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentOutcome {
    pub segment: usize,
    /// False when the segment's base or end disk is not tracked.
    pub monitored: bool,
    pub detection: Option<Detection>,
    pub localization: Option<Localization>,
}

/// The streaming pipeline over all segments.
pub struct Pipeline {
    channels: Vec<Channel>,
    aggregate: Aggregate,
    /// How much commanded history an estimate can reach back into, s.
    history_s: f64,
}

impl Pipeline {
    pub fn new(robot: &Robot, config: &PipelineConfig) -> Result<Self, PipelineError> {
        let n = robot.n_segments();
        if let Some(eps) = &config.epsilon_m {
            if eps.len() != n {
                return Err(PipelineError::EpsilonCount {
                    given: eps.len(),
                    segments: n,
                });
            }
        }
        if let Some(q_s) = config.window_q_s {
            if !(q_s.is_finite() && q_s >= 0.0) {
                return Err(PipelineError::BadWindow { q_s });
            }
        }
        // An option that would do nothing is refused rather than written into the results.
        if let (EstimatorConfig::Difference, Some(window_s)) =
            (config.estimator, config.localization_window_s)
        {
            return Err(PipelineError::LocalizationWindowUnused { window_s });
        }
        let channels = (1..=n)
            .map(|k| Channel::new(robot, k, config))
            .collect::<Result<Vec<_>, _>>()?;
        // Only the detector's estimates read the commanded history (the localization fit's are
        // matched to the detector's records, which carry their own ψ, ψ̇).
        let history_s = match config.estimator {
            EstimatorConfig::SavitzkyGolay { window_s, .. } => window_s + 1.0,
            EstimatorConfig::Difference => 1.0,
        };
        Ok(Self {
            channels,
            aggregate: config.aggregate,
            history_s,
        })
    }

    /// Feeds one sample (in time order) and returns what happened.
    pub fn push(&mut self, sample: &Sample) -> Result<Vec<PipelineEvent>, PipelineError> {
        if sample.psi.len() != self.channels.len() || sample.psi_dot.len() != self.channels.len() {
            return Err(PipelineError::SampleShape {
                t_s: sample.t_s,
                got: sample.psi.len().min(sample.psi_dot.len()),
                expected: self.channels.len(),
            });
        }
        let mut events = Vec::new();
        for ch in &mut self.channels {
            ch.push(sample, self.aggregate, self.history_s, &mut events)?;
        }
        Ok(events)
    }

    /// Each segment's μ_k(t) so far.
    pub fn records(&self, segment: usize) -> &[SmdRecord] {
        self.channels
            .get(segment.wrapping_sub(1))
            .map_or(&[], Channel::records)
    }

    pub fn outcomes(&self) -> Vec<SegmentOutcome> {
        self.channels.iter().map(Channel::outcome).collect()
    }

    /// The estimator's declared look-ahead at sample period `dt_s`.
    pub fn estimator_delay_s(&self, dt_s: f64) -> f64 {
        self.channels
            .first()
            .map_or(0.0, |c| c.estimator_delay_s(dt_s))
    }

    /// The detector's estimator, and Algorithm 2's when it scores another one.
    pub fn estimator_name(&self) -> String {
        self.channels
            .first()
            .map_or_else(String::new, Channel::estimator_name)
    }
}
