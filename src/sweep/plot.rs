//! The sweep's pictures (plotters, SVG and PNG): latency distributions per method
//! configuration, and ROC curves from threshold lists.

use std::path::{Path, PathBuf};

use super::{Summary, SweepError, TrialRow};

/// The files [`write_plots`] wrote.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotFiles {
    pub files: Vec<PathBuf>,
}

/// Writes `latency.svg`/`.png` and `roc.svg`/`.png` into `dir`. `threshold_param(method)` names
/// the parameter of a method that is its detection threshold (the ROC's swept variable).
pub fn write_plots(
    dir: &Path,
    rows: &[TrialRow],
    summary: &Summary,
    threshold_param: &dyn Fn(&str) -> Option<&'static str>,
) -> Result<PlotFiles, SweepError> {
    todo!()
}
