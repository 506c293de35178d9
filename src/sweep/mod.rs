//! Monte Carlo studies (`axode sweep`): a spec names scenes, seeds, method configurations and a
//! grid of scene variations; every trial is simulated once and every method configuration
//! evaluated on its samples; one tidy row per trial × method × segment, a summary per method
//! configuration, and plots. docs/sweeps.md is the user's guide.

mod error;
mod execute;
mod grid;
mod plan;
mod plot;
mod rows;
mod spec;
mod summary;

pub use error::SweepError;
pub use execute::{merge, plan_rows, run_sweep, run_sweep_until, SweepOptions, SweepOutcome};
pub use grid::{points_for, GridAxis, GridKey, GridPoint, GridValue};
pub use plan::{Plan, PlannedTrial, Shard};
pub use plot::{write_plots, PlotFiles};
pub use rows::{append_rows, header, read_rows, record, write_rows, TrialRow};
pub use spec::{SpecPosition, SweepSpec};
pub use summary::{
    latency_stats, ConfigSummary, FalseAlarmStats, Figures, LatencyStats, LocalizationStats,
    SceneSummary, Summary,
};
