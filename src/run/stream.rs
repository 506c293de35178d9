//! The methods over a finished stream of samples (a replayed log).

use super::methods::{build_pipelines, new_records};
use crate::method::MethodConfig;
use crate::observe::{NoObserver, RunObserver};
use crate::pipeline::{Decimated, Pipeline, PipelineConfig, PipelineError, PipelineEvent};
use crate::results::{Results, SourceInfo};
use crate::robot::Robot;
use crate::sample::Sample;
use std::borrow::Borrow;
use std::sync::atomic::{AtomicBool, Ordering};

/// Where the samples came from, for the results document.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamSource {
    pub robot_file: String,
    pub log_file: Option<String>,
    pub dropouts: usize,
}

/// A finished pass over a stream: the first method's pipeline (with every μ_k(t)) and results
/// document, and every method's document when methods were named.
pub struct StreamRun {
    pub pipeline: Pipeline,
    pub results: Results,
    pub methods: Vec<Results>,
    /// Stopped before the stream's end ([`run_stream_until`]): the results are of the samples
    /// up to then (`results.source.samples` of them).
    pub incomplete: bool,
}

impl StreamRun {
    /// The results document: the first method's, with `methods: [...]` when methods were named.
    /// A stopped pass says so (`"incomplete": true`); a whole one has no such key.
    pub fn to_json(&self) -> String {
        if self.methods.is_empty() && !self.incomplete {
            return self.results.to_json();
        }
        let mut doc = serde_json::to_value(&self.results).expect("results are plain data");
        if !self.methods.is_empty() {
            doc["methods"] = serde_json::to_value(&self.methods).expect("results are plain data");
        }
        if self.incomplete {
            doc["incomplete"] = serde_json::Value::Bool(true);
        }
        let mut s = serde_json::to_string_pretty(&doc).expect("results are plain data");
        s.push('\n');
        s
    }
}

/// Runs the paper's method as `config` says over `samples` in order; `on_event` sees each event
/// as it happens.
pub fn run_stream(
    robot: &Robot,
    samples: &[Sample],
    config: &PipelineConfig,
    source: StreamSource,
    on_event: impl FnMut(&PipelineEvent),
) -> Result<StreamRun, PipelineError> {
    run_stream_observed(
        robot,
        samples,
        config,
        &[],
        source,
        on_event,
        &mut NoObserver,
    )
}

/// Runs every method of `methods` (none: the paper's as `config` says) over `samples`, telling
/// `observer` about every sample, record and event as well; `on_event` sees the first method's
/// events.
pub fn run_stream_observed(
    robot: &Robot,
    samples: &[Sample],
    config: &PipelineConfig,
    methods: &[MethodConfig],
    source: StreamSource,
    on_event: impl FnMut(&PipelineEvent),
    observer: &mut dyn RunObserver,
) -> Result<StreamRun, PipelineError> {
    let never = AtomicBool::new(false);
    run_stream_until(
        robot, samples, config, methods, source, on_event, observer, &never,
    )
}

/// [`run_stream_observed`] over any stream of samples (a [`LogStream`](crate::replay::LogStream)
/// read as it goes, so that a log of any length replays in bounded memory) that stops before
/// the next sample once `stop` is set (Ctrl-C in `axode replay`): the results are of the samples
/// consumed, the run marked incomplete. The sample period in the results is
/// `SpacingMedian`'s, the exact median up to 13.6 min at 80 Hz.
#[allow(clippy::too_many_arguments)]
pub fn run_stream_until<S: Borrow<Sample>>(
    robot: &Robot,
    samples: impl IntoIterator<Item = S>,
    config: &PipelineConfig,
    methods: &[MethodConfig],
    source: StreamSource,
    mut on_event: impl FnMut(&PipelineEvent),
    observer: &mut dyn RunObserver,
    stop: &AtomicBool,
) -> Result<StreamRun, PipelineError> {
    let mut pipelines = build_pipelines(robot, methods, config)?;
    observer.start(robot, &[]);
    let mut consumed = 0;
    let mut period = SpacingMedian::default();
    let mut incomplete = false;
    for sample in samples {
        // Checked with a sample at hand: a stop after the last one leaves the run whole.
        if stop.load(Ordering::Relaxed) {
            incomplete = true;
            break;
        }
        let sample = sample.borrow();
        consumed += 1;
        period.push(sample.t_s);
        for (i, pipeline) in pipelines.iter_mut().enumerate() {
            let before: Vec<usize> = (1..=robot.n_segments())
                .map(|k| pipeline.records(k).total())
                .collect();
            let events = pipeline.push(sample)?;
            let records = new_records(pipeline, &before);
            let label = &pipeline.method().label;
            observer.method_step(i, label, &records);
            for event in &events {
                observer.method_event(i, label, event);
            }
            if i == 0 {
                observer.pipeline_step(sample, &records);
                for event in &events {
                    observer.event(event);
                    on_event(event);
                }
                crate::observe::pass_beliefs(observer, pipeline, sample.t_s)?;
            }
        }
    }
    let src = SourceInfo {
        robot: robot.name.clone(),
        robot_file: source.robot_file,
        log_file: source.log_file,
        samples: consumed,
        dropouts: source.dropouts,
        sample_period_s: period.median_s(),
    };
    let all: Vec<Results> = pipelines
        .iter()
        .map(|p| Results::of_pipeline(p, src.clone()))
        .collect();
    let results = all[0].clone();
    let pipeline = pipelines.swap_remove(0);
    Ok(StreamRun {
        pipeline,
        results,
        methods: if methods.is_empty() { Vec::new() } else { all },
        incomplete,
    })
}

/// Spacings kept by [`SpacingMedian`] before it thins them: 13.6 min of samples at 80 Hz.
const KEPT_SPACINGS: usize = (1 << 16) - 1;

/// The median spacing of increasing instants fed one at a time, in bounded memory: exactly
/// the median of all of them up to [`KEPT_SPACINGS`] spacings; past that the median of
/// the spacings a [`Decimated`] series keeps (every `stride`-th and the newest), a systematic
/// sample of at least half of [`KEPT_SPACINGS`] spacings spread over the whole run. A tracker's
/// spacings are its period with jitter and the odd dropout, so the two medians differ by less
/// than the jitter.
#[derive(Debug, Clone)]
pub struct SpacingMedian {
    spacings: Decimated<f64>,
    last_s: Option<f64>,
}

impl Default for SpacingMedian {
    fn default() -> Self {
        Self {
            spacings: Decimated::with_capacity(KEPT_SPACINGS),
            last_s: None,
        }
    }
}

impl SpacingMedian {
    /// Takes the next instant, s.
    pub fn push(&mut self, t_s: f64) {
        if let Some(last) = self.last_s.replace(t_s) {
            self.spacings.push(t_s - last, |_, _| {});
        }
    }

    /// The median spacing so far (0 for fewer than two instants).
    pub fn median_s(&self) -> f64 {
        median_s(self.spacings.kept().to_vec())
    }
}

/// The upper median of `values` (0 for none).
fn median_s(mut values: Vec<f64>) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The median spacing of increasing instants (0 for fewer than two).
    fn median_spacing_s(times: &[f64]) -> f64 {
        median_s(times.windows(2).map(|w| w[1] - w[0]).collect())
    }

    #[test]
    fn the_running_median_is_the_exact_one_until_it_thins_and_stays_bounded_after() {
        // 80 Hz with a dropout every 7th sample (a spacing of two periods).
        let times: Vec<f64> = (0..200_000u32)
            .filter(|i| i % 7 != 3)
            .map(|i| f64::from(i) / 80.0)
            .collect();
        let mut m = SpacingMedian::default();
        for (i, &t) in times.iter().enumerate() {
            m.push(t);
            if i == 1_000 {
                assert_eq!(
                    m.median_s().to_bits(),
                    median_spacing_s(&times[..=i]).to_bits()
                );
            }
        }
        assert!(m.spacings.kept().len() <= KEPT_SPACINGS);
        assert!(m.spacings.stride() > 1);
        assert!((m.median_s() - median_spacing_s(&times)).abs() < 1e-9);
    }
}
