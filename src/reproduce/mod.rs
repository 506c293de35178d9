//! `axode reproduce`: the paper's Section VIII side by side with the simulator. Runs the scenes
//! behind Figs 4, 7–11 and Tables III–V (in parallel, deterministically), measures assumptions
//! A3/A4 against free-motion counterfactuals, and writes one self-contained report
//! (`report.md`, SVG and PNG figures, `summary.json`, each run's results document).
//!
//! - `paper.rs`: the paper's numbers, transcribed.
//! - `kastner_wall.rs`: Kastner et al.'s wall experiment (seed 004) with every method, beside
//!   his figures.
//! - `desectbot.rs`: DESectBot's decoupling test (seed 001, Table II), beside the seed's.
//! - `runs.rs`: which runs, and running them.
//! - `figures/`, `tables.rs`, `a3a4.rs`: what is read off the runs.
//! - `plot/`: the drawing (the only module that imports plotters).
//! - `report.rs` (and `report/`): what the report says, as data, and the files; the Markdown
//!   is rendered from `templates/`.

mod a3a4;
pub mod desectbot;
mod figures;
pub mod kastner_wall;
pub mod paper;
pub(crate) mod plot;
mod report;
mod runs;
mod tables;

pub use a3a4::{
    measure_scenario, A3A4Row, A4Verdict, Instant, A3_MOVED_DEG, A3_UNAFFECTED_DEG,
    A4_FAILS_FRACTION, A4_HOLDS_FRACTION, MIN_FREE_MOTION_DEG,
};
pub use figures::{AxodeStats, Repeatability, SegmentInstants};
pub use plot::PlotError;
pub use report::{reproduce, FigureSummary, Options, Summary, TableComparison};
pub use runs::{
    free_counterfactual, Variant, AXODE_SCENE, LOCALIZE_PREFIX, REPEATABILITY_SCENE,
    SMD_FIGURE_SCENES,
};
pub use tables::{OurRow, OurTable, TableSummary};

/// Why the report could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReproduceError {
    #[error("scenario {name}: {source}")]
    Scenario {
        name: String,
        source: Box<crate::scenario::ScenarioError>,
    },
    #[error("scenario {name}, trial {trial}: {source}")]
    Run {
        name: String,
        trial: usize,
        source: Box<crate::run::RunError>,
    },
    #[error("{spec}: {source}")]
    Sweep {
        spec: String,
        source: Box<crate::sweep::SweepError>,
    },
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("cannot write {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("interrupted (Ctrl-C): the report was not written (it needs every run)")]
    Interrupted,
}
