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
    /// Proportional gain of each actuator's length servo, N/m.
    pub actuator_stiffness_n_m: f64,
    /// Integral gain of the length servo, N/(m·s): the actuator holds its commanded length in
    /// steady state whatever the load, as a position-controlled stage on a stiff wire does.
    pub actuator_integral_n_m_s: f64,
    /// Damping of the length servo on the rate of the path length, N·s/m.
    pub actuator_damping_n_s_m: f64,
    /// Twist stiffness of each gap as a multiple of its bending stiffness (twist is locked in
    /// the real robot by the backbones; a stiff spring holds it here).
    pub twist_stiffness_factor: f64,
    /// Damping of each gap's joint, as a time constant times its stiffness, s.
    pub gap_damping_s: f64,
    /// Reflected inertia added to each joint degree of freedom, kg·m². The actuator forces are
    /// explicit; without it the lightest distal disks (I ≈ 5e-9 kg·m² about their joint) put the
    /// chain's stiffest mode beyond what a millisecond step can follow.
    pub armature_kg_m2: f64,
    /// Speed above which a disk is taken as running away, m/s.
    pub max_speed_m_s: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt_s: 0.002,
            solver_iterations: 1,
            density_kg_m3: 7900.0,
            actuator_stiffness_n_m: 2000.0,
            actuator_integral_n_m_s: 10000.0,
            actuator_damping_n_s_m: 0.0,
            twist_stiffness_factor: 100.0,
            gap_damping_s: 0.1,
            armature_kg_m2: 1e-6,
            max_speed_m_s: 5.0,
        }
    }
}
