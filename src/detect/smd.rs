//! Algorithm 1: detection by the screw motion deviation μ_k (eq 25).

use super::{Detection, DetectionWindow, DetectorStep, SegmentDetector, SegmentObservation};
#[cfg(doc)]
use crate::kinematics::expected_isa;
use crate::kinematics::{ConstrainedSegment, KinematicsError};
use crate::screw::{isa, smd};

/// Algorithm 1 for one segment: μ_k = ‖r_k(σ = 0) − r̄_k‖ against ε_k, gated by the model's
/// ‖ω‖ > ζ_k (optionally the sensed ‖ω̄‖ too), over a window of Q seconds.
#[derive(Debug, Clone)]
pub struct SmdDetector {
    model: ConstrainedSegment,
    epsilon_m: f64,
    zeta_rad_s: f64,
    gate_on_sensed: bool,
    window: DetectionWindow,
}

impl SmdDetector {
    pub fn new(
        length_m: f64,
        epsilon_m: f64,
        zeta_rad_s: f64,
        q_s: f64,
        gate_on_sensed: bool,
    ) -> Result<Self, KinematicsError> {
        Ok(Self {
            model: ConstrainedSegment::free(length_m)?,
            epsilon_m,
            zeta_rad_s,
            gate_on_sensed,
            window: DetectionWindow::new(q_s),
        })
    }

    /// ε_k, m.
    pub fn epsilon_m(&self) -> f64 {
        self.epsilon_m
    }
}

impl SegmentDetector for SmdDetector {
    fn observe(&mut self, obs: &SegmentObservation) -> DetectorStep {
        // `expected_isa`'s own twist, computed once for the gate and the axis.
        let twist_model = self.model.twist(obs.psi, obs.psi_dot);
        let omega_model = twist_model.omega.norm();
        let isa_expected = isa(&self.model.end_disk(obs.psi).p_g_in_b, &twist_model);
        let isa_sensed = isa(&obs.sensed.p_g_in_b, &obs.sensed.twist);
        let score = isa_expected
            .zip(isa_sensed)
            .map(|(e, s)| smd(&e.point, &s.point));
        let gate_open = omega_model > self.zeta_rad_s
            && (!self.gate_on_sensed || obs.sensed.twist.omega.norm() > self.zeta_rad_s);
        let over = score.filter(|_| gate_open).map(|mu| mu > self.epsilon_m);
        let event = self
            .window
            .step(obs.sensed.t_s, obs.sensed.available_s, over);
        DetectorStep {
            t_s: obs.sensed.t_s,
            available_s: obs.sensed.available_s,
            score,
            threshold: self.epsilon_m,
            gate_open,
            omega_model_rad_s: omega_model,
            isa_expected,
            isa_sensed,
            event,
        }
    }

    fn detection(&self) -> Option<Detection> {
        self.window.detection()
    }
}
