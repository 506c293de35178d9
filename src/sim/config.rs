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
    /// Speed above which a disk is taken as running away, m/s; with `dt_s` and each disk's
    /// radius it also bounds the angular speed (docs/physics.md, "Divergence").
    pub max_speed_m_s: f64,
    /// Friction of the actuation lines where they slide through the disks' holes and the
    /// proximal segments' central tube (docs/physics.md, "Line friction"). Off by default: the
    /// ideal line that every scene before it was measured with.
    pub line_friction: LineFriction,
    /// How far a line slides at a bend before its Coulomb friction there has turned round
    /// (1 − 1/e of the way), m: Dahl's presliding length, which regularises the sign of the
    /// friction so that it follows the sliding displacement, not its speed (docs/physics.md,
    /// "Line friction"). Measured: 10 µm and 50 µm give the same hysteresis loop, 200 µm a 15 %
    /// narrower one; below about 0.1 µm the state starts to flip with the step-to-step jitter
    /// of the sliding. 50 µm is 3 % of the 1.4 mm a line of segment 1 slides in the paper's
    /// quintic.
    pub line_presliding_m: f64,
    /// A payload carried by the robot's last disk, kg: a solid sphere of the disk's radius at
    /// its centre, so it adds mass and inertia (gravity stays off, assumption A1, so it has no
    /// weight). 0 by default.
    pub tip_payload_kg: f64,
}

/// Which friction coefficients the actuation lines get.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LineFriction {
    /// Ideal lines: one tension along the whole path.
    #[default]
    Off,
    /// Each segment's `line_friction` and `line_viscous_n_s_m` from the robot file.
    Robot,
    /// This Coulomb coefficient on every line, with the robot file's viscous coefficients.
    Coulomb(f64),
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
            line_friction: LineFriction::Off,
            line_presliding_m: 5e-5,
            tip_payload_kg: 0.0,
        }
    }
}
