//! axode: a testbed for contact detection and localization on multi-segment continuum robots,
//! after Bajo & Simaan, *Kinematics-Based Detection and Localization of Contacts Along
//! Multisegment Continuum Robots* (IEEE T-RO 2012).
//!
//! The core (robot, kinematics, screw, estimate, detect, localize, pipeline) is independent of
//! any simulator or viewer: it runs the same on a log recorded from a real tracker.

pub mod control;
pub mod detect;
pub mod dls;
pub mod estimate;
pub mod kinematics;
pub mod localize;
pub mod math;
pub mod method;
pub mod observe;
pub mod pipeline;
pub mod replay;
pub mod reproduce;
pub mod results;
pub mod robot;
pub mod run;
pub mod sample;
pub mod scenario;
pub mod screw;
pub mod sensors;
pub mod sim;
pub mod sinks;
pub mod sweep;
pub mod synth;
pub(crate) mod text_pos;
