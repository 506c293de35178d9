//! `axode shape`: drive the robot to a static command, let it settle, and compare each end disk
//! with the constant-curvature model.

use super::config::SimConfig;
use super::contacts::ContactTruth;
use super::error::SimError;
use super::obstacle::Obstacle;
use super::simulator::{gap_angles_rad, Simulator};
use crate::kinematics::preroll_psi;
use crate::math::Iso3;
use crate::robot::Robot;
use crate::sample::Psi;

/// A pose as the JSON of `axode shape` writes it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PoseOut {
    pub position_m: [f64; 3],
    pub quaternion_wxyz: [f64; 4],
}

impl From<&Iso3> for PoseOut {
    fn from(p: &Iso3) -> Self {
        let t = p.translation.vector;
        let q = p.rotation.quaternion();
        Self {
            position_m: [t.x, t.y, t.z],
            quaternion_wxyz: [q.w, q.i, q.j, q.k],
        }
    }
}

/// One segment of the settled shape.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ShapeSegment {
    pub segment: usize,
    /// Commanded ψ, degrees, for people.
    pub theta_l_deg: f64,
    pub delta_deg: f64,
    /// World pose (world = robot base) of the simulated end disk and of the model's.
    pub end_disk: PoseOut,
    pub model_end_disk: PoseOut,
    pub position_error_mm: f64,
    pub angle_error_deg: f64,
    /// Bending angle of each gap, base to end disk, rad.
    pub gap_angles_rad: Vec<f64>,
}

/// The settled shape.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ShapeReport {
    pub segments: Vec<ShapeSegment>,
    /// Obstacles in the scene and the contacts touching at the end.
    pub obstacles: Vec<Obstacle>,
    pub contacts: Vec<ContactTruth>,
    /// Simulated time to reach the command (a linear ramp in θ_L and δ from straight, as a
    /// scene's pre-roll) and to hold it, s.
    pub ramp_s: f64,
    pub hold_s: f64,
    pub sim: SimConfig,
}

/// The world poses of the model's end disks for ψ (eqs 4–5 with σ = 0, composed): the
/// kinematics' [`end_disks_in_world`], under the name the simulator's callers know.
use crate::kinematics::end_disks_in_world;

/// The longest ramp or hold [`settle_shape`] takes, s: a shape settles in a few seconds, and
/// 1e308 s would step until the heat death of the machine.
pub const MAX_SETTLE_S: f64 = 100.0;

/// Ramps the command from straight to ψ over `ramp_s` (the pre-roll of a scene,
/// [`preroll_psi`]), holds it for `hold_s`, and reports;
/// `obstacles` are in place from the start.
pub fn settle_shape(
    robot: &Robot,
    psi: &[Psi],
    config: SimConfig,
    ramp_s: f64,
    hold_s: f64,
    obstacles: &[Obstacle],
) -> Result<ShapeReport, SimError> {
    if psi.len() != robot.n_segments() {
        return Err(SimError::CommandShape {
            got: psi.len(),
            expected: robot.n_segments(),
        });
    }
    for (field, v) in [("ramp_s", ramp_s), ("hold_s", hold_s)] {
        if !(0.0..=MAX_SETTLE_S).contains(&v) {
            return Err(SimError::Config {
                field,
                message: format!(
                    "must be within [0, {MAX_SETTLE_S}] s (a settle is seconds long), got {}",
                    crate::text_pos::shown(v)
                ),
            });
        }
    }
    let mut sim = Simulator::new(robot, config.clone())?;
    for o in obstacles {
        sim.add_obstacle(o).map_err(|e| SimError::Obstacle {
            message: e.to_string(),
        })?;
    }
    let total = ramp_s + hold_s;
    while sim.t_s() < total - 0.5 * config.dt_s {
        sim.set_command(&preroll_psi(psi, sim.t_s(), ramp_s))?;
        sim.step()?;
    }
    let snap = sim.snapshot();
    let gaps = gap_angles_rad(&snap);
    let models = end_disks_in_world(robot, psi);
    let segments = (1..=robot.n_segments())
        .map(|k| {
            let got = snap.end_disk(k).copied().unwrap_or_else(Iso3::identity);
            let want = models[k - 1];
            ShapeSegment {
                segment: k,
                theta_l_deg: psi[k - 1].theta_l.to_degrees(),
                delta_deg: psi[k - 1].delta.to_degrees(),
                end_disk: PoseOut::from(&got),
                model_end_disk: PoseOut::from(&want),
                position_error_mm: (got.translation.vector - want.translation.vector).norm() * 1e3,
                angle_error_deg: got.rotation.angle_to(&want.rotation).to_degrees(),
                gap_angles_rad: gaps[k - 1].clone(),
            }
        })
        .collect();
    Ok(ShapeReport {
        segments,
        obstacles: obstacles.to_vec(),
        contacts: snap.contacts.clone(),
        ramp_s,
        hold_s,
        sim: config,
    })
}
