//! The free-motion model's residual at a load-cell reading: what `kastner` scores, and what its
//! calibration (`examples/calibrate_kastner.rs`) measures the noise of.

use nalgebra::DVector;

use crate::kinematics::{contact_residual, elastic_gradient, CapstanLines};
use crate::robot::Robot;
use crate::sample::{LoadCellReading, Psi, Sample};

/// Q_C of eq 5, quasi-statically: the generalized force the measured tensions leave unexplained
/// by the robot file's statics at the commanded ψ (2n entries, N·m/rad), over ideal lines or
/// over lines whose friction the commanded motion moves along (`line_friction = robot`).
pub struct LineResidual {
    friction: Option<CapstanLines>,
}

impl LineResidual {
    /// Ideal lines with `presliding_m` `None`; else the capstan model with that presliding
    /// length, m.
    pub fn new(robot: &Robot, presliding_m: Option<f64>) -> Self {
        Self {
            friction: presliding_m.map(|x_s| CapstanLines::new(robot, x_s)),
        }
    }

    /// The commanded ψ at `reading` ([`commanded_at`]) and Q_C there. Readings must
    /// come in time order: the lines' friction state moves with them.
    pub fn at(
        &mut self,
        robot: &Robot,
        sample: &Sample,
        reading: &LoadCellReading,
    ) -> (Vec<Psi>, DVector<f64>) {
        let psi = commanded_at(sample, reading);
        let q_c = match &mut self.friction {
            None => contact_residual(robot, &psi, &reading.tension_n, &[]),
            Some(lines) => {
                lines.slide_to(robot, &psi);
                elastic_gradient(robot, &psi, &[])
                    + lines.generalized_force(robot, &psi, &sample.psi_dot, &reading.tension_n)
            }
        };
        (psi, q_c)
    }

    /// The mean Q_C over the sample's readings (`None` without any).
    pub fn mean(&mut self, robot: &Robot, sample: &Sample) -> Option<DVector<f64>> {
        let readings: Vec<DVector<f64>> = sample
            .load_cells
            .iter()
            .map(|r| self.at(robot, sample, r).1)
            .collect();
        mean_of(readings.iter())
    }
}

/// The ψ the actuators held at `reading`: the command it carries where a controller corrected
/// the desired ψ, else the sample's ψ moved on by its ψ̇ to the reading's instant.
fn commanded_at(sample: &Sample, reading: &LoadCellReading) -> Vec<Psi> {
    if !reading.psi_actuated.is_empty() {
        return reading.psi_actuated.clone();
    }
    let dt = reading.t_s - sample.t_s;
    sample
        .psi
        .iter()
        .zip(&sample.psi_dot)
        .map(|(p, d)| Psi {
            theta_l: p.theta_l + d.theta_l_dot * dt,
            delta: p.delta + d.delta_dot * dt,
        })
        .collect()
}

/// The mean of residuals (`None` of none).
pub(super) fn mean_of<'a>(
    q_c: impl ExactSizeIterator<Item = &'a DVector<f64>>,
) -> Option<DVector<f64>> {
    let n = q_c.len();
    let sum = q_c.fold(None, |s: Option<DVector<f64>>, q| {
        Some(s.map_or_else(|| q.clone(), |s| s + q))
    })?;
    Some(sum / n as f64)
}

#[cfg(test)]
mod tests {
    use super::super::fit::bent_bajo2012;
    use super::*;
    use crate::kinematics::jacobian_q_psi;
    use crate::sample::PsiDot;

    /// Under a controller that corrects ψ_d the lines hold the corrected command, which the
    /// reading carries: the tensions that hold it leave no residual there, and would leave one
    /// at the sample's desired ψ.
    #[test]
    fn a_reading_s_own_command_is_where_the_lines_are() {
        let (robot, psi_cmd) = bent_bajo2012();
        let j = jacobian_q_psi(&robot, &psi_cmd);
        let pinv = j.transpose().pseudo_inverse(1e-12).unwrap();
        let tau = &pinv * (-elastic_gradient(&robot, &psi_cmd, &[]));
        let psi_d: Vec<Psi> = psi_cmd
            .iter()
            .map(|p| Psi {
                theta_l: p.theta_l + 0.03,
                delta: p.delta,
            })
            .collect();
        let mut reading = LoadCellReading {
            t_s: 1.0,
            tension_n: tau.as_slice().to_vec(),
            psi_actuated: psi_cmd.clone(),
        };
        let sample = Sample {
            t_s: 1.0,
            psi_dot: vec![PsiDot::default(); psi_d.len()],
            psi: psi_d,
            base: Default::default(),
            base_dot: Default::default(),
            sensors: Vec::new(),
            indicators: Vec::new(),
            load_cells: Vec::new(),
        };
        let mut lines = LineResidual::new(&robot, None);
        let (psi, q_c) = lines.at(&robot, &sample, &reading);
        assert_eq!(psi, psi_cmd);
        assert!(q_c.norm() < 1e-12, "{q_c}");
        reading.psi_actuated.clear();
        let (psi, q_c) = lines.at(&robot, &sample, &reading);
        assert_eq!(psi, sample.psi);
        assert!(q_c.norm() > 1e-3, "{q_c}");
    }
}
