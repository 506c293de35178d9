//! The methods a run drives: built from their configurations, fed in lockstep.

use crate::method::MethodConfig;
use crate::pipeline::{Pipeline, PipelineConfig, PipelineError, SmdRecord};
use crate::robot::Robot;

/// One pipeline per configuration of `methods`, in order; none given, the paper's method as
/// `base` (the scene's `[pipeline]` or replay's flags) configures it.
pub fn build_pipelines(
    robot: &Robot,
    methods: &[MethodConfig],
    base: &PipelineConfig,
) -> Result<Vec<Pipeline>, PipelineError> {
    if methods.is_empty() {
        return Ok(vec![Pipeline::new(robot, base)?]);
    }
    methods
        .iter()
        .map(|m| Pipeline::of_method(robot, m, base))
        .collect()
}

/// The records each segment appended since it had pushed `before[k − 1]` ([`RecordLog::total`]:
/// a long run's log thins its older records, never the newest).
///
/// [`RecordLog::total`]: crate::pipeline::RecordLog::total
pub(super) fn new_records(pipeline: &Pipeline, before: &[usize]) -> Vec<(usize, SmdRecord)> {
    before
        .iter()
        .enumerate()
        .flat_map(|(i, &n)| {
            let k = i + 1;
            pipeline.records(k).since(n).iter().map(move |r| (k, *r))
        })
        .collect()
}
