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

    /// The commanded ψ at `reading` (from the sample's ψ and ψ̇) and Q_C there. Readings must
    /// come in time order: the lines' friction state moves with them.
    pub fn at(
        &mut self,
        robot: &Robot,
        sample: &Sample,
        reading: &LoadCellReading,
    ) -> (Vec<Psi>, DVector<f64>) {
        let dt = reading.t_s - sample.t_s;
        let psi: Vec<Psi> = sample
            .psi
            .iter()
            .zip(&sample.psi_dot)
            .map(|(p, d)| Psi {
                theta_l: p.theta_l + d.theta_l_dot * dt,
                delta: p.delta + d.delta_dot * dt,
            })
            .collect();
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
