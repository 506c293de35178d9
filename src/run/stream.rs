//! The pipeline over a finished stream of samples (a replayed log).

use super::scenario::new_records;
use crate::observe::{NoObserver, RunObserver};
use crate::pipeline::{Pipeline, PipelineConfig, PipelineError, PipelineEvent};
use crate::results::{PipelineInfo, Results, SourceInfo};
use crate::robot::Robot;
use crate::sample::Sample;

/// Where the samples came from, for the results document.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamSource {
    pub robot_file: String,
    pub log_file: Option<String>,
    pub dropouts: usize,
}

/// A finished pass over a stream: the pipeline (with every μ_k(t)) and the results document.
pub struct StreamRun {
    pub pipeline: Pipeline,
    pub results: Results,
}

/// Runs the pipeline over `samples` in order; `on_event` sees each event as it happens.
pub fn run_stream(
    robot: &Robot,
    samples: &[Sample],
    config: &PipelineConfig,
    source: StreamSource,
    on_event: impl FnMut(&PipelineEvent),
) -> Result<StreamRun, PipelineError> {
    run_stream_observed(robot, samples, config, source, on_event, &mut NoObserver)
}

/// [`run_stream`], telling `observer` about every sample, record and event as well.
pub fn run_stream_observed(
    robot: &Robot,
    samples: &[Sample],
    config: &PipelineConfig,
    source: StreamSource,
    mut on_event: impl FnMut(&PipelineEvent),
    observer: &mut dyn RunObserver,
) -> Result<StreamRun, PipelineError> {
    let mut pipeline = Pipeline::new(robot, config)?;
    observer.start(robot, &[]);
    for sample in samples {
        let before: Vec<usize> = (1..=robot.n_segments())
            .map(|k| pipeline.records(k).len())
            .collect();
        let events = pipeline.push(sample)?;
        observer.pipeline_step(sample, &new_records(&pipeline, &before));
        for event in &events {
            observer.event(event);
            on_event(event);
        }
    }
    let dt_s = median_period_s(samples);
    let info = PipelineInfo {
        config: config.clone(),
        estimator_name: pipeline.estimator_name(),
        estimator_delay_s: pipeline.estimator_delay_s(dt_s),
    };
    let src = SourceInfo {
        robot: robot.name.clone(),
        robot_file: source.robot_file,
        log_file: source.log_file,
        samples: samples.len(),
        dropouts: source.dropouts,
        sample_period_s: dt_s,
    };
    let outcomes = pipeline.outcomes();
    let results = Results::new(robot, &outcomes, |k| pipeline.records(k), info, src);
    Ok(StreamRun { pipeline, results })
}

/// The median spacing of sample times (0 for fewer than two samples).
pub fn median_period_s(samples: &[Sample]) -> f64 {
    let times: Vec<f64> = samples.iter().map(|s| s.t_s).collect();
    median_spacing_s(&times)
}

/// The median spacing of increasing instants (0 for fewer than two).
pub fn median_spacing_s(times: &[f64]) -> f64 {
    let mut dt: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    if dt.is_empty() {
        return 0.0;
    }
    dt.sort_by(f64::total_cmp);
    dt[dt.len() / 2]
}
