//! Why a simulation cannot be built or had to stop.

/// A simulation error names the time, the body and the quantity.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    #[error("invalid simulation setting {field}: {message}")]
    Config {
        field: &'static str,
        message: String,
    },
    #[error("command has {got} segments, the robot {expected}")]
    CommandShape { got: usize, expected: usize },
    #[error(
        "base command d = {:.2} mm, φ = {:.2}° is beyond the robot's [base] (a joint it lacks must stay 0)",
        insertion_m * 1e3,
        roll_rad.to_degrees()
    )]
    BaseCommand { insertion_m: f64, roll_rad: f64 },
    /// A step left the physics (docs/physics.md, "Divergence"): the trial stops here rather
    /// than hand NaN or a runaway state to the sensors and the pipeline.
    #[error("t = {t_s:.4} s: segment {segment} disk {disk}: the simulation diverged: {cause}")]
    Diverged {
        t_s: f64,
        segment: usize,
        disk: usize,
        cause: Divergence,
    },
    #[error("segment {segment}: {message}")]
    Robot { segment: usize, message: String },
    #[error("{message}")]
    Obstacle { message: String },
}

impl SimError {
    /// The error with its time on a clock that starts at simulator time `t0_s` (a scenario's
    /// clock starts after its pre-roll).
    pub fn on_clock_from(self, t0_s: f64) -> Self {
        match self {
            SimError::Diverged {
                t_s,
                segment,
                disk,
                cause,
            } => SimError::Diverged {
                t_s: t_s - t0_s,
                segment,
                disk,
                cause,
            },
            other => other,
        }
    }
}

/// What of a disk showed that a step diverged, with the value and the bound it broke.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Divergence {
    #[error("its {quantity} is not finite")]
    NonFinite { quantity: &'static str },
    #[error("it moves at {speed_m_s:.3e} m/s, beyond the bound of {bound_m_s} m/s")]
    Speed { speed_m_s: f64, bound_m_s: f64 },
    #[error("it turns at {rate_rad_s:.3e} rad/s, beyond the bound of {bound_rad_s:.0} rad/s")]
    AngularSpeed { rate_rad_s: f64, bound_rad_s: f64 },
    #[error("the joint below it separated by {separation_m:.3e} m (bound {bound_m:.0e} m)")]
    JointSeparated { separation_m: f64, bound_m: f64 },
    #[error(
        "it penetrates obstacle {obstacle} by {depth_m:.3e} m, beyond the bound of {bound_m:.3e} m"
    )]
    Penetration {
        obstacle: String,
        depth_m: f64,
        bound_m: f64,
    },
}
