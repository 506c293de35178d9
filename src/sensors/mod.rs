//! Virtual 6-DOF electromagnetic trackers: they read the simulator's plain [`Snapshot`]s and
//! produce what a real tracker log holds — samples at the tracker's own rate, with a static,
//! position-dependent distortion, white jitter, quantization, latency and dropouts. Virtual
//! in-line load cells read each actuation line's tension the same way.
//!
//! [`Snapshot`]: crate::sim::Snapshot

mod distortion;
mod error;
mod faults;
mod load_cell;
mod preset;
mod tracker;

pub use distortion::{DistortionField, Workspace, DISTORTION_FEATURES};
pub use error::SensorError;
pub use faults::{fault_seed, FaultInjector, FaultKind, FaultSpec, InjectedFault};
pub use load_cell::{LoadCellPreset, LoadCellSample, LoadCellSystem};
pub use preset::{MetalSource, TrackerPreset, MAX_RATE_HZ};
pub use tracker::{sensor_seed, TrackerSample, TrackerSystem};
