//! What every detector on the SMD does for one segment before it decides: the segment's relative
//! pose (eqs 23–24), its twist estimate, the commanded ψ, ψ̇ at the instant the estimate
//! describes, and Algorithm 1's μ_k and gate (eq 25).

use super::poses::{CommandHistory, SegmentSensors};
use super::{PipelineError, SmdRecord};
use crate::detect::{SegmentDetector, SegmentObservation, SmdDetector};
use crate::estimate::{EstimatorConfig, TwistEstimator};
use crate::robot::Robot;
use crate::sample::Sample;

/// Segment k's way from samples to SMD steps.
pub struct SmdStage {
    sensors: SegmentSensors,
    estimator: Box<dyn TwistEstimator>,
    detector: SmdDetector,
    commanded: CommandHistory,
}

impl SmdStage {
    /// Segment `k` of `robot`, its twists from `estimator`, its steps from `detector`.
    pub fn new(
        robot: &Robot,
        k: usize,
        estimator: &EstimatorConfig,
        detector: SmdDetector,
    ) -> Result<Self, PipelineError> {
        Ok(Self::with_estimator(
            robot,
            k,
            estimator.build()?,
            CommandHistory::for_estimator(k, estimator),
            detector,
        ))
    }

    /// Segment `k` with an estimator built elsewhere (the reference refit, in the tests that
    /// compare the streaming fit with it) and its commanded history.
    pub fn with_estimator(
        robot: &Robot,
        k: usize,
        estimator: Box<dyn TwistEstimator>,
        commanded: CommandHistory,
        detector: SmdDetector,
    ) -> Self {
        Self {
            sensors: SegmentSensors::of(robot, k),
            estimator,
            detector,
            commanded,
        }
    }

    /// Takes the next sample; the detector's step on the estimate it gave, if it gave one (a
    /// dropout, a fit not yet full or an instant before the commanded history give none).
    pub fn step(&mut self, sample: &Sample) -> Option<SmdRecord> {
        self.commanded.push(sample);
        let (_, rel) = self.sensors.relative(sample)?;
        let sensed = self.estimator.push(&rel)?;
        let (psi, psi_dot) = self.commanded.at(sensed.t_s)?;
        let step = self.detector.observe(&SegmentObservation {
            psi,
            psi_dot,
            sensed,
        });
        Some(SmdRecord { step, psi, psi_dot })
    }

    pub fn sensors(&self) -> &SegmentSensors {
        &self.sensors
    }

    pub fn estimator(&self) -> &dyn TwistEstimator {
        self.estimator.as_ref()
    }

    pub fn detector(&self) -> &SmdDetector {
        &self.detector
    }
}
