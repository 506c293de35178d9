//! Per-segment contact detectors on sensed twists. [`SmdDetector`] is Algorithm 1 of Bajo &
//! Simaan (2012) for one segment; the stream-level seam every method plugs into is
//! [`crate::method::Detector`].

mod smd;
mod window;

pub use smd::SmdDetector;
pub use window::{Detection, DetectionWindow, WindowEvent};

use crate::estimate::SensedTwist;
use crate::sample::{Psi, PsiDot};
use crate::screw::Isa;

/// What a detector sees of one segment at one sensed-twist estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentObservation {
    /// Commanded ψ_k and ψ̇_k at the instant the estimate describes (`sensed.t_s`).
    pub psi: Psi,
    pub psi_dot: PsiDot,
    pub sensed: SensedTwist,
}

/// A detector's verdict on one observation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DetectorStep {
    /// The instant the observation describes, s.
    pub t_s: f64,
    /// When the observation became available, s.
    pub available_s: f64,
    /// The monitored quantity (for the SMD detector μ_k, m); `None` where undefined.
    pub score: Option<f64>,
    /// The threshold the score is compared with (ε_k, m).
    pub threshold: f64,
    /// Whether the detector was enabled at this instant (for SMD: ‖ω‖ > ζ_k).
    pub gate_open: bool,
    /// ‖ω‖ of the model's twist that the gate compares with ζ_k, rad/s.
    pub omega_model_rad_s: f64,
    /// Expected and sensed ISAs, for detectors that use them.
    pub isa_expected: Option<Isa>,
    pub isa_sensed: Option<Isa>,
    pub event: Option<WindowEvent>,
}

/// A streaming contact detector for one segment, fed twist estimates.
pub trait SegmentDetector: Send {
    /// Takes the next observation (in time order) and says what it made of it.
    fn observe(&mut self, obs: &SegmentObservation) -> DetectorStep;
    /// The first detection so far, if any (detections latch).
    fn detection(&self) -> Option<Detection>;
}
