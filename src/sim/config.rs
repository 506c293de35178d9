//! Simulation settings, with defaults that were measured to work on the paper's robot.

/// How the physics is stepped and how stiff its actuators and joints are.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SimConfig {
    /// Physics step, s.
    pub dt_s: f64,
    /// Rapier solver iterations per step.
    pub solver_iterations: usize,
    /// Disk density, kg/m³ (stainless steel).
    pub density_kg_m3: f64,
    /// Proportional gain of each actuator's length servo, as a multiple of its segment's
    /// stiffness seen along one actuator, k_len = (EI/L)/r² (N/m). Scaling by the segment keeps
    /// a stiff tendon robot and a soft backbone robot equally well servoed.
    pub actuator_gain: f64,
    /// Integral gain of the servo, as a multiple of k_len per second: the actuator holds its
    /// commanded length in steady state whatever the load, as a position-controlled stage on a
    /// stiff wire does.
    pub actuator_integral_per_s: f64,
    /// Damping of the servo on the rate of the path length, as a multiple of k_len, s.
    pub actuator_damping_s: f64,
    /// Compliant actuation lines: `Some(c)` makes each actuator yield to loads beyond those of
    /// free motion like a spring of stiffness c·k_len, while following its command in free
    /// motion exactly as the stiff servo does. `None` (the default): the stiff servo alone. See
    /// `Simulator` ("compliant actuation") for how.
    pub actuation_yield: Option<f64>,
    /// Twist stiffness of each gap as a multiple of its bending stiffness (twist is locked in
    /// the real robot by the backbones; a stiff spring holds it here).
    pub twist_stiffness_factor: f64,
    /// Damping of each gap's joint, as a time constant times its stiffness, s.
    pub gap_damping_s: f64,
    /// Reflected inertia added to each joint degree of freedom, as k_gap·τ² with this τ (s).
    /// The actuator forces are explicit; without it the lightest distal disks (I ≈ 5e-9 kg·m²
    /// about their joint) put the chain's stiffest mode beyond what a millisecond step can
    /// follow. τ = 3.4 ms gives 1e-6 kg·m² on the paper's segments 1–2 (about 200× a distal
    /// disk's own inertia about its joint); the robot's motions are seconds long, so the
    /// added inertia changes quasi-static shapes by nothing measurable.
    pub armature_time_s: f64,
    /// Rapier's `normalized_max_corrective_velocity` (in length units per second).
    pub contact_max_corrective_velocity: f64,
    /// Natural frequency of the contact constraints, Hz.
    pub contact_frequency_hz: f64,
    /// How far ahead contacts are predicted (speculative contacts), m.
    pub contact_prediction_m: f64,
    /// Speed above which a disk is taken as running away, m/s.
    pub max_speed_m_s: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt_s: 0.01,
            solver_iterations: 1,
            density_kg_m3: 7900.0,
            actuator_gain: 1.5,
            actuator_integral_per_s: 7.5,
            actuator_damping_s: 0.0,
            actuation_yield: None,
            twist_stiffness_factor: 100.0,
            gap_damping_s: 0.1,
            armature_time_s: 3.4e-3,
            max_speed_m_s: 5.0,
            contact_max_corrective_velocity: 1000.0,
            contact_frequency_hz: 3000.0,
            contact_prediction_m: 2e-4,
        }
    }
}
