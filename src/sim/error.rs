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
    #[error("t = {t_s:.4} s: {quantity} of segment {segment} disk {disk} is not finite")]
    NonFinite {
        t_s: f64,
        segment: usize,
        disk: usize,
        quantity: &'static str,
    },
    #[error(
        "t = {t_s:.4} s: the joint below segment {segment} disk {disk} separated by {separation_m:.3e} m"
    )]
    JointSeparated {
        t_s: f64,
        segment: usize,
        disk: usize,
        separation_m: f64,
    },
    #[error(
        "t = {t_s:.4} s: segment {segment} disk {disk} moves at {speed_m_s:.3} m/s: the simulation is running away"
    )]
    Runaway {
        t_s: f64,
        segment: usize,
        disk: usize,
        speed_m_s: f64,
    },
    #[error("segment {segment}: {message}")]
    Robot { segment: usize, message: String },
    #[error("{message}")]
    Obstacle { message: String },
}
