//! Immutable robot descriptions loaded from `scenes/robots/*.toml`.
//!
//! A robot file is written by people: its keys carry their units (`length_mm`, `phase_deg`) and
//! are converted to SI on load. [`Robot::load`] parses it (unknown keys are errors), checks
//! every value against what a real robot can be, and returns an immutable [`Robot`] in m, rad,
//! s and N, or a [`RobotError`] naming the file, line, column and dotted key
//! (`segment[2].actuation.count`).
//!
//! ```
//! use axode::robot::Robot;
//! let text = r#"
//! name = "one"
//! [[segment]]
//! length_mm = 50.0
//! disks = 5
//! disk_height_mm = 3.0
//! disk_radius_mm = 4.0
//! bending_stiffness_n_m2 = 6.0e-4
//! [segment.actuation]
//! kind = "backbone"
//! count = 3
//! pitch_radius_mm = 3.0
//! phase_deg = 0.0
//! routing = "central"
//! drive = "push-pull"
//! [segment.detection]
//! epsilon_mm = 10.0
//! zeta_rad_s = 0.1
//! window_s = 0.5
//! "#;
//! let robot = Robot::from_toml_str(text, "one.toml".as_ref()).unwrap();
//! assert_eq!(robot.n_segments(), 1);
//! assert!((robot.segments[0].disk_pitch_m() - 0.010).abs() < 1e-15);
//! ```

mod error;
mod model;
mod schema;
mod validate;

pub use error::RobotError;
pub use model::{
    Actuation, ActuatorKind, BaseSpec, Detection, Drive, GuardSpec, Robot, Routing, Segment,
    SensorMount, Skeleton, DEFAULT_CREEP_BOUND_M, DEFAULT_TENDON_MAX_TENSION_N,
};
