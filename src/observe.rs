//! What a viewer, a recorder or a measurement sees of a run while it happens. The loop calls
//! these in time order; every method defaults to doing nothing, so an observer implements only
//! what it needs. The core knows nothing of who listens (Rerun, a report, a test).

use crate::dls::TaskPath;
use crate::localize::Localization;
use crate::pipeline::{Pipeline, PipelineError, PipelineEvent, SmdRecord};
use crate::results::GroundTruth;
use crate::robot::Robot;
use crate::sample::Sample;
use crate::sensors::TrackerSample;
use crate::sim::{Obstacle, Snapshot};

/// A listener to one trial of a scenario or one replayed stream.
#[allow(unused_variables)]
pub trait RunObserver {
    /// Before the first step (scenario time 0): the robot and the obstacles as placed (empty
    /// for a replay).
    fn start(&mut self, robot: &Robot, obstacles: &[Obstacle]) {}
    /// Right after `start`, in a scene with a task-space trajectory: the tip target's path.
    fn task_path(&mut self, path: &TaskPath) {}
    /// After every physics step; `snapshot.t_s` is scenario time, the disk poses are true
    /// poses in {W}. Never called in a replay.
    fn physics_step(&mut self, snapshot: &Snapshot) {}
    /// A segment's first true contact, at the step that found it.
    fn first_contact(&mut self, truth: &GroundTruth) {}
    /// A tracker sample at the moment it is delivered to the pipeline (measured poses beside
    /// the true ones). Never called in a replay.
    fn tracker_sample(&mut self, sample: &TrackerSample) {}
    /// After the first method consumed `sample`: the records it appended, as (segment, record).
    fn pipeline_step(&mut self, sample: &Sample, records: &[(usize, SmdRecord)]) {}
    /// Something the first method found, right after the `pipeline_step` that produced it.
    fn event(&mut self, event: &PipelineEvent) {}
    /// Whether it draws the first method's posteriors while they gather ([`Self::beliefs`]);
    /// they are computed only for an observer that does.
    fn wants_beliefs(&self) -> bool {
        false
    }
    /// After the first method's events of a sample at `t_s`: every pending segment's posterior
    /// on the evidence so far, as (segment, belief) ([`crate::pipeline::Pipeline::beliefs`]).
    fn beliefs(&mut self, t_s: f64, beliefs: &[(usize, Localization)]) {}
    /// After method `index` (labelled `label`, as `--method` names it) consumed a sample: the
    /// records it appended. Called for every method, the first included, before
    /// `pipeline_step`.
    fn method_step(&mut self, index: usize, label: &str, records: &[(usize, SmdRecord)]) {}
    /// Something method `index` found.
    fn method_event(&mut self, index: usize, label: &str, event: &PipelineEvent) {}
}

/// Listens to nothing.
pub struct NoObserver;

impl RunObserver for NoObserver {}

/// After the first method's events of a sample at `t_s`: hands `observer` the posteriors that
/// `pipeline` is gathering, if it draws them.
pub fn pass_beliefs(
    observer: &mut dyn RunObserver,
    pipeline: &Pipeline,
    t_s: f64,
) -> Result<(), PipelineError> {
    if observer.wants_beliefs() {
        let beliefs = pipeline.beliefs()?;
        if !beliefs.is_empty() {
            observer.beliefs(t_s, &beliefs);
        }
    }
    Ok(())
}
