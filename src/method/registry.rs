//! The named methods: each is one file beside this one, registered by one line in [`METHODS`].

use super::{MethodError, ParamSpec, Params};
use crate::method::{Detector, Localizer};
use crate::pipeline::{PipelineConfig, PipelineError};
use crate::robot::Robot;

/// Every method axode knows, in the order `axode methods` lists them: one line each.
#[rustfmt::skip]
pub static METHODS: &[&MethodInfo] = &[
    &super::paper::PAPER,
    &super::pose_residual::POSE_RESIDUAL,
    &super::smd_cusum::SMD_CUSUM,
    &super::smd_cusum::SMD_GLR,
    &super::kastner::KASTNER,
    &super::kastner_staged::KASTNER_STAGED,
    &super::fused::FUSED,
    &super::beam::BEAM,
    &super::tip_twist::TIP_TWIST,
];

/// A method as the registry knows it: its name, its parameters and how to build it.
#[derive(Debug)]
pub struct MethodInfo {
    /// What `--method` names (lower case, hyphens).
    pub name: &'static str,
    /// One line for people.
    pub summary: &'static str,
    pub params: &'static [ParamSpec],
    /// The parameter that is its detection threshold, if any: what a sweep's ROC varies.
    pub threshold: Option<&'static str>,
    /// Whether it reads the load cells (`Sample::load_cells`): it cannot run on a replayed log.
    pub needs_load_cells: bool,
    pub build: fn(&BuildContext<'_>, &Params) -> Result<Built, PipelineError>,
}

impl PartialEq for MethodInfo {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

/// What a method is built from: only what a real robot's computer has.
pub struct BuildContext<'a> {
    /// The robot file (with any sensor mounts the scene adds).
    pub robot: &'a Robot,
    /// How the scene (or `axode replay`'s flags) configures the paper's pipeline; `paper`
    /// starts from it, other methods may ignore it.
    pub pipeline: &'a PipelineConfig,
}

/// A built method: its detector, its localizer if it has one, and (for the paper's method) the
/// pipeline configuration it runs, which its results document reports.
pub struct Built {
    pub detector: Box<dyn Detector>,
    pub localizer: Option<Box<dyn Localizer>>,
    pub pipeline: Option<PipelineConfig>,
}

/// The method named `name` (ASCII case ignored).
///
/// # Errors
/// [`MethodError::UnknownMethod`] listing the known ones.
pub fn find(name: &str) -> Result<&'static MethodInfo, MethodError> {
    METHODS
        .iter()
        .copied()
        .find(|m| m.name.eq_ignore_ascii_case(name))
        .ok_or_else(|| MethodError::UnknownMethod {
            name: name.to_string(),
            known: METHODS
                .iter()
                .map(|m| m.name)
                .collect::<Vec<_>>()
                .join(", "),
        })
}
