//! `attribution = change`'s localizer: the disk whose point force best explains the residual's
//! change across the alarm on the segment the detector chose, the same fit that chose it. A
//! force at a disk of segment k moves the 2k entries of Q_C of segments 1..k through its three
//! components, so beyond segment 1 the disks differ in what they explain; on segment 1 every
//! disk explains its two entries alike, and this localizer cannot say (`Ok(None)`).
//!
//! The force comes later than the disk: 75 ms into a contact the load is still building and the
//! impact's transient is in the lines (the fit's force then was within 20 % of the true contact
//! force in 2 of 54 segment-3 answers on report placements). The answer waits `force_delay_s`
//! after the detection and gives, at the disk chosen then, the point force whose virtual work
//! explains the newest reading's residual Q_C: the intrinsic wrench estimation of Xu & Simaan
//! (2010) for a point force, normal to the backbone at the disk by default (`force_fit`: a rod
//! pushes on the rim, and the direction the residual sees least next to a segment's base is
//! near the backbone; docs/methods.md, "`kastner-staged`'s force"). On segment 1 the disk is
//! another localizer's (`kastner-staged`: `beam`'s) and the force this one's; its two entries
//! fix the normal force's two components (the free fit leaves a third to the least-norm
//! answer).

use nalgebra::DVector;

use super::change::ChangeAttribution;
use super::residual::{mean_of, LineResidual};
use crate::detect::Detection;
use crate::kinematics::{
    disk_in_world, normal_force_fit, point_force_fit, point_force_fit_weighted,
};
use crate::localize::Localization;
use crate::method::Localizer;
use crate::pipeline::PipelineError;
use crate::robot::Robot;
use crate::sample::{Psi, Sample};

pub(super) struct ChangeLocalizer {
    robot: Robot,
    lines: LineResidual,
    change: ChangeAttribution,
    /// How long after its detection a segment's answer (with the force) is given, s.
    force_delay_s: f64,
    /// The force normal to the backbone at the disk, else in any direction.
    normal_force: bool,
    /// The commanded ψ and the mean residual of the last sample with readings.
    residual: Option<(Vec<Psi>, DVector<f64>)>,
    /// The commanded ψ at the newest reading and its residual as a force is read off it.
    newest: Option<(Vec<Psi>, DVector<f64>)>,
    /// Per segment: the answer waiting for its force.
    pending: Vec<Option<Pending>>,
    /// Segment 1's disk, where another localizer gives it (`kastner-staged`: `beam`'s), and
    /// segment 1's detection while that answer is still to come.
    segment_1: Option<Box<dyn Localizer>>,
    segment_1_detection: Option<Detection>,
    now_s: f64,
}

/// A disk chosen, its force still to come.
struct Pending {
    /// The answer but its force.
    answer: Localization,
    due_s: f64,
}

impl ChangeLocalizer {
    pub fn new(
        robot: &Robot,
        lines: LineResidual,
        change: ChangeAttribution,
        force_delay_s: f64,
        normal_force: bool,
        segment_1: Option<Box<dyn Localizer>>,
    ) -> Self {
        Self {
            robot: robot.clone(),
            lines,
            change,
            force_delay_s,
            normal_force,
            residual: None,
            newest: None,
            pending: (0..robot.n_segments()).map(|_| None).collect(),
            segment_1,
            segment_1_detection: None,
            now_s: f64::NEG_INFINITY,
        }
    }

    /// `p`'s answer for segment `k` with the point force at its disk, in {B_k}, whose virtual
    /// work explains the newest reading's residual (no force before any reading). The newest
    /// reading, not a mean: the force grows while the robot presses on, and a mean over the last
    /// 50 ms lagged it (the estimate's ratio to the truth rose with the delay; the change since
    /// before the alarm, weighed by its noise, did no better).
    fn answer(&self, k: usize, p: Pending) -> Localization {
        let Some((psi, q_c)) = self.newest.as_ref() else {
            return p.answer;
        };
        let f_in_b1 = match self.normal_force {
            true => normal_force_fit(&self.robot, psi, q_c, k, p.answer.disk),
            false => point_force_fit(&self.robot, psi, q_c, k, p.answer.disk).0,
        };
        let r_bk_in_b1 = disk_in_world(&self.robot, psi, k, 0).rotation;
        let f_in_bk = r_bk_in_b1.inverse() * f_in_b1;
        Localization {
            force_n: Some([f_in_bk.x, f_in_bk.y, f_in_bk.z]),
            ..p.answer
        }
    }

    /// Holds `answer` for segment `k` until its force is due, `force_delay_s` after the
    /// detection (or answers now, when it is).
    fn hold(
        &mut self,
        k: usize,
        answer: Localization,
        detection: &Detection,
    ) -> Option<Localization> {
        let pending = Pending {
            answer,
            due_s: detection.detected_available_s + self.force_delay_s,
        };
        if self.now_s >= pending.due_s - 1e-9 {
            return Some(self.answer(k, pending));
        }
        self.pending[k - 1] = Some(pending);
        None
    }
}

impl Localizer for ChangeLocalizer {
    fn push(&mut self, sample: &Sample) -> Result<(), PipelineError> {
        self.now_s = sample.t_s;
        if let Some(l) = &mut self.segment_1 {
            l.push(sample)?;
        }
        let each: Vec<(Vec<Psi>, DVector<f64>)> = sample
            .load_cells
            .iter()
            .map(|r| self.lines.at(&self.robot, sample, r))
            .collect();
        if let Some(mean) = mean_of(each.iter().map(|(_, q)| q)) {
            self.change.push(sample.t_s, &mean, None);
            self.residual = Some((sample.psi.clone(), mean));
        }
        if let Some((psi, q_c)) = each.into_iter().last() {
            let q_force = self.lines.for_force(&q_c);
            self.newest = Some((psi, q_force));
        }
        Ok(())
    }

    /// The detection's window starts at the alarm (kastner's change attribution). The disk is
    /// chosen now (on segment 1, by `segment_1` when it answers); the answer comes with its
    /// force `force_delay_s` after the detection (from `poll`).
    fn localize(
        &mut self,
        k: usize,
        detection: &Detection,
    ) -> Result<Option<Localization>, PipelineError> {
        // The stiffness identified before the alarm stands for the contact's force.
        self.lines.hold_at(detection.window_start_t_s);
        if k == 1 {
            let Some(l) = self.segment_1.as_mut() else {
                // Every disk of segment 1 explains its two entries alike.
                return Ok(None);
            };
            return Ok(match l.localize(1, detection)? {
                Some(answer) => self.hold(1, answer, detection),
                None => {
                    self.segment_1_detection = Some(*detection);
                    None
                }
            });
        }
        let Some(segment) = self.robot.segments.get(k.wrapping_sub(1)) else {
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
        let Some((disk, _)) = best else {
            return Ok(None);
        };
        let answer = Localization::at_disk(disk, segment.sigma_of_disk_m(disk));
        Ok(self.hold(k, answer, detection))
    }

    fn poll(&mut self, k: usize) -> Result<Option<Localization>, PipelineError> {
        if k == 1 {
            if let (Some(detection), Some(l)) = (self.segment_1_detection, self.segment_1.as_mut())
            {
                if let Some(answer) = l.poll(1)? {
                    self.segment_1_detection = None;
                    return Ok(self.hold(1, answer, &detection));
                }
            }
        }
        let due = self
            .pending
            .get(k.wrapping_sub(1))
            .and_then(|p| p.as_ref())
            .is_some_and(|p| self.now_s >= p.due_s - 1e-9);
        if !due {
            return Ok(None);
        }
        let p = self.pending[k - 1].take().expect("due");
        Ok(Some(self.answer(k, p)))
    }

    fn belief(&self, k: usize) -> Result<Option<Localization>, PipelineError> {
        match (k, &self.segment_1) {
            (1, Some(l)) => l.belief(1),
            _ => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::change::ChangeSettings;
    use super::super::fit::bent_bajo2012;
    use super::*;
    use crate::kinematics::{disk_position_jacobian, end_disks_in_world};
    use crate::math::Vec3;

    /// The answer waits for its force, and the force is the point force whose virtual work the
    /// residual is, turned into {B_k}: given Q_C = Jᵀ F for a force F (in {W}) at disk 4 of
    /// segment 3, it returns F in the frame of segment 2's end disk.
    #[test]
    fn the_force_is_the_point_force_behind_the_residual_in_the_segment_s_base() {
        let (robot, psi) = bent_bajo2012();
        let settings = ChangeSettings {
            baseline_s: 0.1,
            delay_s: 0.075,
            margin: 9.0,
            evidence: 16.0,
            stiffness_doubt: 0.0,
        };
        let change = ChangeAttribution::new(settings, &[1e-4; 6]);
        let mut l = ChangeLocalizer::new(
            &robot,
            LineResidual::new(&robot, None),
            change,
            0.3,
            false,
            None,
        );
        let f_in_w = Vec3::new(0.12, -0.3, 0.05);
        let j = disk_position_jacobian(&robot, &psi, 3, 4);
        let q_c = j.transpose() * DVector::from_column_slice(f_in_w.as_slice());
        l.newest = Some((psi.clone(), q_c));
        l.now_s = 3.2;
        let detection = Detection {
            window_start_t_s: 3.0,
            window_start_available_s: 3.0,
            detected_t_s: 3.075,
            detected_available_s: 3.075,
        };
        let answer = Localization::at_disk(4, robot.segments[2].sigma_of_disk_m(4));
        assert!(
            l.hold(3, answer, &detection).is_none(),
            "not due before 3.375 s"
        );
        assert!(l.poll(3).unwrap().is_none());
        l.now_s = 3.375;
        let got = l.poll(3).unwrap().expect("due");
        assert_eq!(got.disk, 4);
        let r_b3_in_w = end_disks_in_world(&robot, &psi)[1].rotation;
        let f = Vec3::from(got.force_n.unwrap());
        assert!(
            (r_b3_in_w * f - f_in_w).norm() < 1e-6 * f_in_w.norm(),
            "{f}"
        );
        assert!(l.poll(3).unwrap().is_none(), "one answer");
    }
}
