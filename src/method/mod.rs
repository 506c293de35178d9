//! Contact detection and localization methods as plug-ins: the [`Detector`] and [`Localizer`]
//! traits, typed parameters, and the registry of named methods (`axode methods`). A method is
//! one file here and one line in [`METHODS`]; docs/methods.md shows how.

mod calibration;
mod config;
mod error;
mod force_filter;
mod params;
mod registry;
mod traits;

pub mod beam;
pub mod fused;
pub mod kastner;
pub mod kastner_staged;
pub mod paper;
pub mod pose_residual;
pub mod smd_cusum;
pub mod tip_twist;

pub use calibration::{SegmentStats, SmdCalibration};
pub use config::{MethodConfig, MethodId};
pub use error::MethodError;
pub use force_filter::ForceDerivative;
pub use params::{Bound, ParamKind, ParamSpec, ParamValue, Params, MAX_SPAN_S};
pub use registry::{find, BuildContext, Built, MethodInfo, METHODS};
pub use traits::{Detector, Localizer};
