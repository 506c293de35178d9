//! Scene files: `scenes/<name>.toml`, one named scenario each (the file stem is the name).
//!
//! A scene is written by people: its keys carry their units (`radius_mm`, `psi_start_deg`) and
//! are converted to SI on load. [`Scenario::load`] parses it (unknown keys and unknown choices
//! are errors), loads the robot it names, checks every value against that robot and returns a
//! [`Scenario`] in m, rad, s and N, or a [`ScenarioError`] naming the file, line, column and
//! dotted key (`obstacle[1].hit.disk`, `trajectory.waypoint[2].t_s`). [`catalogue`] lists the
//! scenes of a directory for `axode list`; [`resolve`] turns a command-line argument into a
//! scene file.
//!
//! # The format
//!
//! A full example, every key shown (only `description`, `robot`, `duration_s` and
//! `[trajectory]` are required):
//!
//! ```toml
//! description = "A rod stops disk 4 of segment 2 during the paper's quintic (Fig 8)."
//! robot = "robots/bajo2012.toml"   # relative to this file's directory (or absolute)
//! duration_s = 8.0                 # simulated time of one trial, > 0 and ≤ 86400 (24 h)
//! seed = 1                         # default 0; seed of trial 0
//! trials = 1                       # default 1, >= 1
//! reaction = "none"                # "none" (default) | "stop-segment" | "hold-all"
//!
//! [trajectory]
//! kind = "quintic"
//! psi_start_deg = [72, 0, 72, 0, 72, 45]   # θ_L1, δ1, θ_L2, δ2, …: 2 numbers per segment
//! psi_end_deg = [45, 45, 45, -45, 45, 45]
//! t_start_s = 1.0                  # default 0, >= 0
//! duration_s = 5.0                 # > 0
//!
//! [[obstacle]]
//! name = "rod"                     # default "obstacle-<i>"; unique
//! hit = { segment = 2, disk = 4, at_s = 3.0 }
//! radius_mm = 3.0                  # hit rods only: default 3 mm
//! length_mm = 60.0                 # hit rods only: default 60 mm
//! friction = 0.8                   # any obstacle: default 0.5, >= 0
//! compliance = { stiffness_n_m = 200.0, damping_n_s_m = 0.5 }   # any obstacle: optional
//!
//! [[obstacle]]
//! kind = "wall"                    # a hit wall: a square plate facing the disk's motion, its
//! hit = { segment = 3, disk = 6, at_s = 4.0 }  # face where the disk's rim leads at at_s
//! length_mm = 80.0                 # the face's side, default 80 mm (the plate is 10 mm thick)
//!
//! [[obstacle]]
//! kind = "rod"
//! a_mm = [20, -30, 60]
//! b_mm = [20, 30, 60]
//! radius_mm = 3.0                  # default 3 mm
//!
//! [[obstacle]]
//! kind = "box"
//! center_mm = [0, 0, 200]
//! half_extents_mm = [50, 50, 5]    # each > 0
//! rotation_deg = [0, 0, 30]        # rotation vector (axis × angle), default 0, |r| <= 360°
//!
//! [[obstacle]]
//! kind = "sphere"
//! center_mm = [-40, 0, 80]
//! radius_mm = 10.0                 # required
//!
//! [[obstacle]]
//! kind = "half-space"
//! point_mm = [0, 0, -5]
//! normal = [0, 0, 1]               # the solid's outward normal (towards free space): the
//!                                  # solid is z < -5 mm; unitless, normalized on load
//!
//! [[obstacle]]
//! kind = "mesh"
//! path = "../assets/vessel.stl"    # .obj or .stl, relative to this file's directory; must exist
//! position_mm = [0, 0, 0]          # default 0
//! rotation_deg = [0, 0, 0]         # default 0
//! scale = 0.001                    # file units to metres, default 0.001 (files in mm)
//!
//! [sensors]                        # optional
//! preset = "trakstar"              # "trakstar" (default) | "aurora" | "ideal"
//! rate_hz = 80.0                   # every override is optional: None keeps the preset's value
//! jitter_position_mm = 0.05
//! jitter_rotation_deg = 0.05
//! accuracy_position_mm = 1.0
//! accuracy_rotation_deg = 0.4
//! latency_s = 0.01
//! dropout_probability = 0.01       # in [0, 1]
//! quantization_position_mm = 0.01  # 0 = none
//! quantization_rotation_deg = 0.01
//!
//! [pipeline]                       # optional; defaults are PipelineConfig::default()
//! estimator = "savitzky-golay"     # (default) | "difference"
//! window_s = 0.6                   # savitzky-golay only: default 0.6
//! order = 2                        # savitzky-golay only: 1..=4, default 2
//! localization_window_s = 0.4      # savitzky-golay only: the fit Algorithm 2 scores, default 0.4
//! mode = "causal"                  # savitzky-golay only: "causal" (default) | "centred"
//! aggregate = "mean"               # "mean" (default) | "median"
//! gate_on_sensed = false
//! window_q_s = 0.5                 # optional: overrides the robot's detection window Q, >= 0
//! epsilon_mm = [10, 8, 8]          # optional: overrides ε_k, one per segment, each > 0
//! contact_anchor = "base"          # Algorithm 2's contact frame: "base" ({B_k}, the paper,
//!                                  # default) | "world" ({B_1}: the base's sensed motion out)
//!
//! [physics]                        # optional overrides of SimConfig
//! dt_s = 0.002                     # > 0
//! solver_iterations = 1            # >= 1
//! actuation_yield = 0.3            # optional: compliant actuation lines, × k_len, > 0
//! line_friction = "robot"         # optional: "off" (ideal lines, default) | "robot" (the robot
//!                                  # file's line_friction, line_viscous_n_s_m) | μ in [0, 1]
//! tip_payload_g = 20.0             # optional: a payload on the last disk, g, >= 0 (default 0;
//!                                  # mass and inertia only: gravity is off, assumption A1)
//!
//! [controller]                     # optional: how ψ_d becomes the actuation unit's command
//! kind = "tiered"                  # "open-loop" (default) | "tiered" (Section VII, eqs 29–31)
//! kp_per_s = 5.0                   # tiered only: K_p, 1/s, > 0
//! kd = 0.0                         # tiered only: K_d, >= 0
//! kappa = 1.0                      # tiered only: κ, > 0
//! max_correction_deg = 5.0         # tiered only: bound on the correction, (0, 180]
//!
//! [expect]                         # optional; empty expects nothing
//! detect = [2]                     # segments that must detect
//! max_latency_s = { 2 = 1.0 }      # segment = bound (s, > 0); each segment also in `detect`
//! localization_tolerance_disks = 1 # localized disk within this many of the true one
//! no_false_detections = true       # default false
//! ```
//!
//! A waypoint trajectory replaces the quintic's keys by `[[trajectory.waypoint]]` tables (at
//! least one, times ≥ 0 and strictly increasing); between consecutive waypoints ψ follows a
//! quintic blend with zero velocity and acceleration at both, and it is constant before the
//! first and after the last:
//!
//! ```toml
//! [trajectory]
//! kind = "waypoints"
//! [[trajectory.waypoint]]
//! t_s = 0.0
//! psi_deg = [90, 0, 90, 0, 90, 0]
//! [[trajectory.waypoint]]
//! t_s = 3.0
//! psi_deg = [60, 0, 90, 0, 90, 0]
//! ```
//!
//! An obstacle is either a *hit* (`hit = { segment, disk, at_s }`: a rod, or with
//! `kind = "wall"` a plate, that the run loop
//! places where that disk will be at `at_s`, so that the motion runs into it then: the first hit
//! on the free, contact-free path, a later one on the path the trial takes after the earlier
//! contacts and reactions) or an explicit shape (`kind = ...`, world frame {W} = {B_1}); giving both
//! (other than a wall), or
//! a key of another shape (`center_mm` on a rod), is an error at that key. Keys that belong to
//! the other trajectory kind or estimator are errors the same way.
//!
//! `max_latency_s` is a table keyed by segment number (`{ 2 = 1.0, 3 = 0.8 }`; TOML allows
//! bare digit keys) rather than an array of tables: one line per scene, and the key's position
//! is kept for errors.
//!
//! ```
//! use std::path::Path;
//! use axode::scenario::{ObstacleSpec, Scenario, Trajectory};
//! let text = r#"
//! description = "A rod in the way of segment 2."
//! robot = "robots/bajo2012.toml"
//! duration_s = 8.0
//! [trajectory]
//! kind = "quintic"
//! psi_start_deg = [72, 0, 72, 0, 72, 45]
//! psi_end_deg = [45, 45, 45, -45, 45, 45]
//! t_start_s = 1.0
//! duration_s = 5.0
//! [[obstacle]]
//! hit = { segment = 2, disk = 4, at_s = 3.0 }
//! "#;
//! // The path only names the scene: its stem, and the directory that `robot` is relative to.
//! let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/rod.toml"));
//! let s = Scenario::from_toml_str(text, path).unwrap();
//! assert_eq!(s.name, "rod");
//! assert!(matches!(s.obstacles[0], ObstacleSpec::Hit { segment: 2, disk: 4, .. }));
//! let (psi, _) = s.trajectory.at(0.0);
//! assert!((psi[2].delta - 45f64.to_radians()).abs() < 1e-15);
//! ```

mod catalogue;
mod decoupling;
mod error;
mod model;
mod schema;
mod validate;

pub(crate) use validate::load_cells;

pub use catalogue::{Catalogue, Entry, EMBEDDED, EMBEDDED_ROOT, SCENES_ENV};
pub use decoupling::{decoupling_steps, DecouplingStep};
pub use error::ScenarioError;
pub use model::{
    inline_obstacles, Expect, HitShape, Measure, MethodExpect, ObstacleSpec, PhysicsSpec, Reaction,
    Scenario, SensorOverrides, SensorSpec, Trajectory, DEFAULT_SENSOR_PRESET, MAX_DURATION_S,
    MAX_TRIALS,
};
