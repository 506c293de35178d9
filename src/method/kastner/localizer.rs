//! `attribution = change`'s localizer: the disk whose point force best explains the residual's
//! change across the alarm on the segment the detector chose, the same fit that chose it. A
//! force at a disk of segment k moves the 2k entries of Q_C of segments 1..k through its three
//! components, so beyond segment 1 the disks differ in what they explain; on segment 1 every
//! disk explains its two entries alike, and this localizer cannot say (`Ok(None)`). It gives no
//! force: the fit's force 75 ms into the contact was within 20 % of the true contact force in 2
//! of 54 segment-3 answers on report placements (docs/methods.md).

use nalgebra::DVector;

use super::change::ChangeAttribution;
use super::residual::LineResidual;
use crate::detect::Detection;
use crate::kinematics::point_force_fit_weighted;
use crate::localize::Localization;
use crate::method::Localizer;
use crate::pipeline::PipelineError;
use crate::robot::Robot;
use crate::sample::{Psi, Sample};

pub(super) struct ChangeLocalizer {
    robot: Robot,
    lines: LineResidual,
    change: ChangeAttribution,
    /// The commanded ψ and the mean residual of the last sample with readings.
    residual: Option<(Vec<Psi>, DVector<f64>)>,
}

impl ChangeLocalizer {
    pub fn new(robot: &Robot, lines: LineResidual, change: ChangeAttribution) -> Self {
        Self {
            robot: robot.clone(),
            lines,
            change,
            residual: None,
        }
    }
}

impl Localizer for ChangeLocalizer {
    fn push(&mut self, sample: &Sample) -> Result<(), PipelineError> {
        if let Some(mean) = self.lines.mean(&self.robot, sample) {
            self.change.push(sample.t_s, &mean);
            self.residual = Some((sample.psi.clone(), mean));
        }
        Ok(())
    }

    /// The detection's window starts at the alarm (kastner's change attribution).
    fn localize(
        &mut self,
        k: usize,
        detection: &Detection,
    ) -> Result<Option<Localization>, PipelineError> {
        // Segment 1: every disk explains its two entries alike.
        let Some(segment) = self.robot.segments.get(k.wrapping_sub(1)).filter(|_| k > 1) else {
            return Ok(None);
        };
        let Some((psi, q_c)) = &self.residual else {
            return Ok(None);
        };
        let Some(dq) = self.change.change(detection.window_start_t_s, q_c) else {
            return Ok(None);
        };
        let weights = Some(&self.change.weights);
        let best = (1..=segment.disks)
            .map(|j| {
                (
                    j,
                    point_force_fit_weighted(&self.robot, psi, &dq, k, j, weights).1,
                )
            })
            .filter(|(_, left)| left.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1));
        Ok(best.map(|(j, _)| Localization::at_disk(j, segment.sigma_of_disk_m(j))))
    }
}
