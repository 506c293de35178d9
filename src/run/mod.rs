//! The loop: step the simulator, sample the virtual trackers, run the pipeline, apply the
//! reaction, collect ground truth, hand results to sinks. Replayed logs go through
//! [`run_stream`]; named scenarios through [`run_scenario`].

mod decoupling;
mod expect;
mod methods;
mod parallel;
mod placement;
mod preroll;
mod scenario;
mod stream;

pub use crate::observe::{NoObserver, RunObserver};
pub use crate::results::{GroundTruth, Latency, TrialResult};
pub use decoupling::segment_bend_rad;
pub use expect::{check_methods, check_trial, Verdict};
pub use methods::build_pipelines;
pub use parallel::{par_map_progress, run_trials, run_trials_until, run_trials_with, Progress};
pub use preroll::forget_preroll;
pub use scenario::{
    run_methods, run_methods_until, run_scenario, run_scenario_observed, trial_seed, RunError,
};
pub use stream::{run_stream, run_stream_observed, run_stream_until, StreamRun, StreamSource};
