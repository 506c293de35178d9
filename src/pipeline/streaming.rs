//! The streaming pipeline: one method's detector and localizer driven over a stream of samples,
//! its events and per-segment outcomes out.

use super::guard::{SensorFault, SensorGuard};
use super::{PipelineConfig, PipelineError, RecordLog};
use crate::detect::{Detection, DetectorStep};
use crate::localize::Localization;
use crate::method::{BuildContext, Detector, Localizer, MethodConfig, MethodId};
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
    /// The sensor guard found a fault: its sensors are masked from now on.
    SensorFault {
        fault: SensorFault,
    },
    /// A fault ended: its sensors are trusted again from this sample on.
    SensorResumed {
        fault: SensorFault,
    },
}

/// One detector step with the commanded values it used: one row of a detector's score over
/// time (for the paper's, μ_k(t)).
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
    /// A detected segment whose answer was still pending when the stream ended: its
    /// localizer's posterior on the evidence so far ([`Localizer::belief`]; not an answer).
    pub pending: Option<Localization>,
    /// The detector's threshold on this segment, in its score's units.
    pub threshold: Option<f64>,
    /// When a sensor fault kept the segment unwatched, s ([start, end] each).
    pub unmonitored_s: Vec<[f64; 2]>,
}

/// One method run over a stream: its detector on every sample, its localizer told of every
/// detection.
pub struct Pipeline {
    method: MethodId,
    config: Option<PipelineConfig>,
    detector: Box<dyn Detector>,
    localizer: Option<Box<dyn Localizer>>,
    localizations: Vec<Option<Localization>>,
    /// Segments that detected and whose localizer has not answered yet: asked again after
    /// every sample ([`Localizer::poll`]).
    pending: Vec<bool>,
    /// In front of the method: what it sees is the guard's masked sample.
    guard: SensorGuard,
    /// The last sample as the guard passed it on.
    guarded: Option<Sample>,
    /// The robot's actuation lines: the tensions of every load-cell reading.
    lines: usize,
}

impl Pipeline {
    /// The paper's Algorithms 1 and 2 as `config` says (the `paper` method with no parameters
    /// on top of `config`).
    pub fn new(robot: &Robot, config: &PipelineConfig) -> Result<Self, PipelineError> {
        Self::of_method(
            robot,
            &MethodConfig::default_of(&crate::method::paper::PAPER),
            config,
        )
    }

    /// The method `method` on `robot`; `base` is how the scene (or replay's flags) configures
    /// the paper's pipeline, which `paper` starts from.
    pub fn of_method(
        robot: &Robot,
        method: &MethodConfig,
        base: &PipelineConfig,
    ) -> Result<Self, PipelineError> {
        let built = (method.info.build)(
            &BuildContext {
                robot,
                pipeline: base,
            },
            &method.params,
        )?;
        Ok(Self {
            method: method.id(),
            config: built.pipeline,
            detector: built.detector,
            localizer: built.localizer,
            localizations: vec![None; robot.n_segments()],
            pending: vec![false; robot.n_segments()],
            guard: SensorGuard::new(robot, base.guard),
            guarded: None,
            lines: robot.segments.iter().map(|s| s.actuation.count).sum(),
        })
    }

    /// Which method this is.
    pub fn method(&self) -> &MethodId {
        &self.method
    }

    /// The paper's pipeline configuration, when the method is the paper's.
    pub fn config(&self) -> Option<&PipelineConfig> {
        self.config.as_ref()
    }

    /// Feeds one sample (in time order) and returns what happened; a localization follows the
    /// detection it answers.
    pub fn push(&mut self, sample: &Sample) -> Result<Vec<PipelineEvent>, PipelineError> {
        let n = self.localizations.len();
        if sample.psi.len() != n || sample.psi_dot.len() != n {
            return Err(PipelineError::SampleShape {
                t_s: sample.t_s,
                got: sample.psi.len().min(sample.psi_dot.len()),
                expected: n,
            });
        }
        if let Some(r) = sample
            .load_cells
            .iter()
            .find(|r| r.tension_n.len() != self.lines)
        {
            return Err(PipelineError::LoadCellShape {
                t_s: sample.t_s,
                got: r.tension_n.len(),
                expected: self.lines,
            });
        }
        let guarded = match &mut self.guarded {
            Some(g) => g,
            None => self.guarded.insert(sample.clone()),
        };
        let changes = self.guard.check_into(sample, guarded);
        let mut events: Vec<PipelineEvent> = changes
            .into_iter()
            .map(|(i, opened)| {
                let fault = self.guard.faults()[i].clone();
                if opened {
                    PipelineEvent::SensorFault { fault }
                } else {
                    PipelineEvent::SensorResumed { fault }
                }
            })
            .collect();
        let Some(sample) = self.guarded.as_ref() else {
            unreachable!("the guarded sample was just written");
        };
        if let Some(loc) = &mut self.localizer {
            loc.push(sample)?;
            for slot in 0..n {
                if !self.pending[slot] {
                    continue;
                }
                if let Some(mut localization) = loc.poll(slot + 1)? {
                    localization.available_s.get_or_insert(sample.t_s);
                    self.pending[slot] = false;
                    self.localizations[slot] = Some(localization.clone());
                    events.push(PipelineEvent::Localized {
                        segment: slot + 1,
                        localization,
                    });
                }
            }
        }
        let mut found = Vec::new();
        self.detector.push(sample, &mut found)?;
        for event in found {
            let detected = match &event {
                PipelineEvent::Detected { segment, detection } => Some((*segment, *detection)),
                _ => None,
            };
            events.push(event);
            let (Some((segment, detection)), Some(loc)) = (detected, self.localizer.as_mut())
            else {
                continue;
            };
            let slot = segment.wrapping_sub(1);
            if slot >= n || self.localizations[slot].is_some() || self.pending[slot] {
                continue;
            }
            match loc.localize(segment, &detection)? {
                Some(localization) => {
                    self.localizations[slot] = Some(localization.clone());
                    events.push(PipelineEvent::Localized {
                        segment,
                        localization,
                    });
                }
                None => self.pending[slot] = true,
            }
        }
        Ok(events)
    }

    /// Every segment whose answer is pending and its localizer's posterior so far
    /// ([`Localizer::belief`]), as (segment, belief): for viewers, computed only when asked.
    pub fn beliefs(&self) -> Result<Vec<(usize, Localization)>, PipelineError> {
        let mut beliefs = Vec::new();
        for k in 1..=self.pending.len() {
            if let Some(b) = self.pending_belief(k)? {
                beliefs.push((k, b));
            }
        }
        Ok(beliefs)
    }

    /// Segment `k`'s belief if its answer is pending.
    fn pending_belief(&self, k: usize) -> Result<Option<Localization>, PipelineError> {
        match (&self.localizer, self.pending[k - 1]) {
            (Some(loc), true) => loc.belief(k),
            _ => Ok(None),
        }
    }

    /// Each segment's score over time so far.
    pub fn records(&self, segment: usize) -> &RecordLog {
        self.detector.records(segment)
    }

    pub fn outcomes(&self) -> Vec<SegmentOutcome> {
        let end_s = self.guarded.as_ref().map_or(0.0, |s| s.t_s);
        (1..=self.localizations.len())
            .map(|k| SegmentOutcome {
                segment: k,
                monitored: self.detector.monitored(k),
                detection: self.detector.detection(k),
                localization: self.localizations[k - 1].clone(),
                pending: self.pending_belief(k).ok().flatten(),
                threshold: self.detector.threshold(k),
                unmonitored_s: self.guard.unmonitored(k, end_s),
            })
            .collect()
    }

    /// The sensor faults the guard found, in order.
    pub fn sensor_faults(&self) -> &[SensorFault] {
        self.guard.faults()
    }

    /// The last sample as the method saw it (faulty sensors masked): what a controller on the
    /// same computer should read.
    pub fn guarded(&self) -> Option<&Sample> {
        self.guarded.as_ref()
    }

    /// The detector's estimates' look-ahead at sample period `dt_s`.
    pub fn estimator_delay_s(&self, dt_s: f64) -> f64 {
        self.detector.delay_s(dt_s)
    }

    /// How the method estimates: for the paper's, the detector's estimator, and Algorithm 2's
    /// when it scores another one.
    pub fn estimator_name(&self) -> String {
        let detector = self.detector.describe();
        match &self.config {
            Some(c) if c.localization_estimator() != c.estimator => format!(
                "{detector} for detection, {} for localization",
                c.localization_estimator()
                    .build()
                    .map(|e| e.describe())
                    .unwrap_or_default()
            ),
            _ => detector,
        }
    }
}
