//! One trial of a named scenario: the simulated robot follows its trajectory into its
//! obstacles, virtual trackers sample it, the pipeline watches the samples, the reaction acts on
//! detections, and ground truth is kept for scoring.

use super::decoupling::DecouplingProbe;
use super::methods::{build_pipelines, new_records};
use super::preroll::{prerolled, PREROLL_HOLD_S, PREROLL_RAMP_S};
use super::stream::SpacingMedian;
use crate::control::ControlLoop;
use crate::dls::TrackingTally;
use crate::math::Iso3;
use crate::method::MethodConfig;
use crate::observe::{NoObserver, RunObserver};
use crate::pipeline::{GuardConfig, Pipeline, PipelineError, PipelineEvent, SegmentSensors};
use crate::results::{
    ContactLog, GroundTruth, Latency, MethodResults, Results, SourceInfo, TrialResult,
};
use crate::sample::{BaseRates, LoadCellReading, Psi, PsiDot, Sample};
use crate::scenario::{Reaction, Scenario, Trajectory};
use crate::sensors::{
    FaultInjector, InjectedFault, LoadCellSample, LoadCellSystem, SensorError, TrackerSample,
    TrackerSystem,
};
use crate::sim::{ContactTruth, Obstacle, ObstacleError, SimConfig, SimError, Simulator, Snapshot};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};

/// The stop flag of a run nobody interrupts.
pub(super) static NEVER: AtomicBool = AtomicBool::new(false);

/// Why a trial cannot run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    #[error("scenario {scenario}: {source}")]
    Sim { scenario: String, source: SimError },
    #[error("scenario {scenario}: {source}")]
    Obstacle {
        scenario: String,
        source: ObstacleError,
    },
    #[error("scenario {scenario}: {source}")]
    Sensors {
        scenario: String,
        source: SensorError,
    },
    #[error("scenario {scenario}: {source}")]
    Pipeline {
        scenario: String,
        source: PipelineError,
    },
    /// A hit obstacle cannot be placed where only its disk meets it.
    #[error("scenario {scenario}: obstacle {obstacle:?}: {message}")]
    Placement {
        scenario: String,
        obstacle: String,
        message: String,
    },
}

/// The seed of trial `trial` of a scenario whose seed is `seed`: consecutive seeds, so trial 0
/// is the scenario's own seed and `--seed N --trials 1` reproduces trial N − seed exactly.
pub fn trial_seed(seed: u64, trial: usize) -> u64 {
    seed.wrapping_add(trial as u64)
}

/// The commanded ψ with the reaction applied: segment k frozen from `frozen[k]`'s instant on.
struct Command<'a> {
    scenario: &'a Scenario,
    frozen: Vec<Option<(f64, Psi)>>,
}

impl Command<'_> {
    fn at(&self, t_s: f64) -> (Vec<Psi>, Vec<PsiDot>) {
        let (mut psi, mut psi_dot) = self.scenario.trajectory.at(t_s);
        for (k, f) in self.frozen.iter().enumerate() {
            if let Some((t_f, held)) = f {
                if t_s >= *t_f {
                    psi[k] = *held;
                    psi_dot[k] = PsiDot::default();
                }
            }
        }
        (psi, psi_dot)
    }

    fn freeze(&mut self, segment: usize, t_s: f64) {
        if self.frozen[segment - 1].is_none() {
            let psi = self.at(t_s).0[segment - 1];
            self.frozen[segment - 1] = Some((t_s, psi));
        }
    }
}

/// Runs trial `trial` of `scenario` with `seed`, watched by the paper's method as the scene
/// configures it.
pub fn run_scenario(scenario: &Scenario, trial: usize, seed: u64) -> Result<TrialResult, RunError> {
    run_scenario_observed(scenario, trial, seed, &mut NoObserver)
}

/// Runs trial `trial` of `scenario` with `seed`, telling `observer` what happens as it
/// happens. The observer cannot change the run: the result is the same with any observer.
pub fn run_scenario_observed(
    scenario: &Scenario,
    trial: usize,
    seed: u64,
    observer: &mut dyn RunObserver,
) -> Result<TrialResult, RunError> {
    run_methods(scenario, &[], trial, seed, observer)
}

/// Runs trial `trial` of `scenario` with `seed`, every method of `methods` watching the same
/// samples (none: the paper's method as the scene configures it). The first method is the one
/// the scene's reaction acts on; the others only watch. Every method's document is in the
/// result's `methods`, the first's also at its top.
pub fn run_methods(
    scenario: &Scenario,
    methods: &[MethodConfig],
    trial: usize,
    seed: u64,
    observer: &mut dyn RunObserver,
) -> Result<TrialResult, RunError> {
    run_methods_until(scenario, methods, trial, seed, observer, &NEVER)
}

/// [`run_methods`], stopping at the first physics step that finds `stop` set (the binary sets
/// it on Ctrl-C; the library only reads it): the result then holds what the trial saw so far,
/// scored as it stands, and is marked [`TrialResult::incomplete`].
pub fn run_methods_until(
    scenario: &Scenario,
    methods: &[MethodConfig],
    trial: usize,
    seed: u64,
    observer: &mut dyn RunObserver,
    stop: &AtomicBool,
) -> Result<TrialResult, RunError> {
    let robot = &scenario.robot;
    let placed = super::placement::place_obstacles(scenario, robot, methods, trial, seed)?;
    run_trial(
        &Trial {
            scenario,
            methods,
            trial,
            seed,
            stop,
        },
        &placed,
        observer,
        scenario.duration_s,
    )
}

/// Which trial, watched by which methods.
pub(super) struct Trial<'a> {
    pub scenario: &'a Scenario,
    pub methods: &'a [MethodConfig],
    pub trial: usize,
    pub seed: u64,
    /// Set: the trial stops where it is ([`run_methods_until`]).
    pub stop: &'a AtomicBool,
}

/// One trial among `obstacles` (already placed), up to scenario time `until_s` (the scenario's
/// duration, or less for a placement's look-ahead).
pub(super) fn run_trial(
    plan: &Trial<'_>,
    obstacles: &[Obstacle],
    observer: &mut dyn RunObserver,
    until_s: f64,
) -> Result<TrialResult, RunError> {
    let scenario = plan.scenario;
    let robot = &scenario.robot;
    let seed = plan.seed;
    let name = scenario.name.clone();
    let sim_err = |source| RunError::Sim {
        scenario: name.clone(),
        source,
    };
    let config = scenario.physics.apply(SimConfig::default());
    let dt_s = config.dt_s;
    // A divergence is reported on the scenario's clock (negative: in the pre-roll).
    let mut sim = prerolled(scenario, config, plan.stop)
        .map_err(|e| sim_err(e.on_clock_from(PREROLL_RAMP_S + PREROLL_HOLD_S)))?;
    let t0 = sim.t_s();

    for obstacle in obstacles {
        sim.add_obstacle(obstacle)
            .map_err(|source| RunError::Obstacle {
                scenario: name.clone(),
                source,
            })?;
    }
    observer.start(robot, obstacles);
    if let Trajectory::TaskSpace(path) = &scenario.trajectory {
        observer.task_path(path);
    }

    let preset = &scenario.sensors.tracker;
    let mut trackers =
        TrackerSystem::new(robot, preset, seed).map_err(|source| RunError::Sensors {
            scenario: name.clone(),
            source,
        })?;
    let mut load_cells = match &scenario.sensors.load_cells {
        Some(preset) => Some(
            LoadCellSystem::new(preset, sim.snapshot().actuators.len(), seed).map_err(
                |source| RunError::Sensors {
                    scenario: name.clone(),
                    source,
                },
            )?,
        ),
        None => None,
    };
    let pipe_err = |source| RunError::Pipeline {
        scenario: name.clone(),
        source,
    };
    // The guard knows the tracker's datasheet jitter, as the robot's computer would.
    let mut base = scenario.pipeline.clone();
    base.guard = GuardConfig::for_tracker(preset);
    let mut pipelines = build_pipelines(robot, plan.methods, &base).map_err(pipe_err)?;
    let mounted: Vec<usize> = robot.sensors.iter().map(|m| m.id).collect();
    let mut faults = FaultInjector::new(
        &scenario.sensors.faults,
        seed,
        scenario.duration_s,
        &mounted,
    );

    let sensors: Vec<SegmentSensors> = (1..=robot.n_segments())
        .map(|k| SegmentSensors::of(robot, k))
        .collect();
    let mut command = Command {
        scenario,
        frozen: vec![None; robot.n_segments()],
    };
    let mut control = match &scenario.trajectory {
        Trajectory::TaskSpace(path) => ControlLoop::task_space(robot, path),
        _ => ControlLoop::new(&scenario.controller, robot, &command.at(0.0).0),
    };
    let mut queue: VecDeque<TrackerSample> = VecDeque::new();
    // (a reading, the ψ the actuators were commanded to then where a controller corrects ψ_d)
    let mut force_queue: VecDeque<(LoadCellSample, Vec<Psi>)> = VecDeque::new();
    let mut truth: Vec<Option<GroundTruth>> = vec![None; robot.n_segments()];
    let mut tally = Tally::default();
    let mut t = 0.0;
    // The disks' poses over the last steps, for the approach speed of a first contact.
    let mut recent: VecDeque<Vec<Vec<Iso3>>> = VecDeque::from([sim.snapshot().disks]);
    let mut decoupling = scenario
        .measure
        .decoupling
        .as_deref()
        .map(DecouplingProbe::new);
    let mut incomplete = false;
    let mut tracking = TrackingTally::default();
    while t < until_s.min(scenario.duration_s) - 0.5 * dt_s {
        if plan.stop.load(Ordering::Relaxed) {
            incomplete = true;
            break;
        }
        let (psi_cmd, base_cmd) =
            control.command_at(t, &command.at(t).0, scenario.base_path.at(t).0);
        sim.set_command(&psi_cmd).map_err(sim_err)?;
        sim.set_base(&base_cmd).map_err(sim_err)?;
        sim.step().map_err(|e| sim_err(e.on_clock_from(t0)))?;
        t = sim.t_s() - t0;
        let mut snap = sim.snapshot();
        snap.t_s = t;
        record_first_contacts(&sim, &snap, &recent, t0, &mut truth, observer);
        observer.physics_step(&snap);
        if let Some(probe) = &mut decoupling {
            probe.observe(&snap);
        }
        for mut s in trackers.observe(&snap) {
            faults.apply(&mut s);
            tally.touching(s.t_s, &snap.contacts);
            queue.push_back(s);
        }
        if let Some(cells) = &mut load_cells {
            let actuated = match control.corrects_psi() {
                true => psi_cmd.clone(),
                false => Vec::new(),
            };
            force_queue.extend(
                cells
                    .observe(&snap)
                    .into_iter()
                    .map(|f| (f, actuated.clone())),
            );
        }
        // The snapshot's last use: its poses move into the window (no copy per step).
        if recent.len() > APPROACH_STEPS {
            recent.pop_front();
        }
        recent.push_back(std::mem::take(&mut snap.disks));
        while queue.front().is_some_and(|s| s.delivered_s <= t + 1e-12) {
            let s = queue.pop_front().expect("checked");
            let (psi, psi_dot) = command.at(s.t_s);
            let (base, base_dot) = scenario.base_path.at(s.t_s);
            let (psi, psi_dot, base, base_dot) =
                control.sample_command(s.t_s, (psi, psi_dot, base, base_dot));
            tally.count(&s);
            observer.tracker_sample(&s);
            let mut readings = Vec::new();
            while force_queue
                .front()
                .is_some_and(|(f, _)| f.delivered_s <= s.delivered_s + 1e-12)
            {
                let (f, psi_actuated) = force_queue.pop_front().expect("checked");
                readings.push(LoadCellReading {
                    t_s: f.t_s,
                    tension_n: f.tension_n,
                    psi_actuated,
                });
            }
            let sample = Sample {
                t_s: s.t_s,
                psi,
                psi_dot,
                base,
                base_dot,
                sensors: s.poses,
                indicators: s.indicators,
                load_cells: readings,
            };
            for (i, pipeline) in pipelines.iter_mut().enumerate() {
                let before: Vec<usize> = (1..=robot.n_segments())
                    .map(|k| pipeline.records(k).total())
                    .collect();
                let events = pipeline.push(&sample).map_err(pipe_err)?;
                let records = new_records(pipeline, &before);
                let label = &pipeline.method().label;
                observer.method_step(i, label, &records);
                for e in &events {
                    observer.method_event(i, label, e);
                }
                if i > 0 {
                    continue;
                }
                observer.pipeline_step(&sample, &records);
                for e in &events {
                    observer.event(e);
                    if let PipelineEvent::Detected { segment, .. } = e {
                        react(&mut command, *segment, t, robot.n_segments());
                    }
                }
                crate::observe::pass_beliefs(observer, pipeline, sample.t_s).map_err(pipe_err)?;
            }
            // The controller and the exposure read what the first method saw: faulty sensors
            // masked.
            let seen = pipelines[0].guarded().unwrap_or(&sample);
            control.observe(seen);
            let tip = robot.n_segments();
            if let (Trajectory::TaskSpace(path), Some(Some(truth))) =
                (&scenario.trajectory, s.truth.get(tip))
            {
                let sensed = seen.sensors.get(tip).copied().flatten();
                let sensed = sensed.as_ref().map(|p| &p.translation.vector);
                tracking.push(path, seen.t_s, sensed, &truth.translation.vector);
            }
            tally.count_motion(seen, &sensors, &truth);
        }
    }
    let mut result = trial_result(plan, &pipelines, truth, tally, faults.faults());
    result.incomplete = incomplete;
    result.decoupling = decoupling.and_then(|p| p.finish(robot.n_segments()));
    result.tracking = tracking.result();
    Ok(result)
}

/// Steps over which a first contact's approach speed is measured (ending the step before it):
/// 50 ms at the default step, short against the motion, long against the disks' vibration.
const APPROACH_STEPS: usize = 5;

/// Records the first true contact of every segment that has just had one (scenario time, from
/// the simulator time `t0` at which the scenario started).
fn record_first_contacts(
    sim: &Simulator,
    snap: &Snapshot,
    recent: &VecDeque<Vec<Vec<Iso3>>>,
    t0: f64,
    truth: &mut [Option<GroundTruth>],
    observer: &mut dyn RunObserver,
) {
    for (k, first) in sim.first_contact_s().iter().enumerate() {
        if let (Some(t_c), None) = (first, &truth[k]) {
            if let Some(c) = snap.contacts.iter().find(|c| c.segment == k + 1) {
                let centre = |disks: &Vec<Vec<Iso3>>| {
                    disks
                        .get(k)
                        .and_then(|d| d.get(c.disk))
                        .map(|p| p.translation.vector)
                };
                // Over the steps before this one: speculative contacts already slow a disk in
                // the step before it touches.
                let span_s = sim.config().dt_s * (recent.len().saturating_sub(1)) as f64;
                let approach_speed_mm_s = match (
                    recent.front().and_then(centre),
                    recent.back().and_then(centre),
                ) {
                    (Some(before), Some(now)) if span_s > 0.0 => {
                        1e3 * (now - before).norm() / span_s
                    }
                    _ => 0.0,
                };
                let g = GroundTruth {
                    segment: k + 1,
                    first_contact_s: t_c - t0,
                    disk: c.disk,
                    sigma_m: c.sigma_m,
                    approach_speed_mm_s,
                };
                observer.first_contact(&g);
                truth[k] = Some(g);
            }
        }
    }
}

/// The scenario's reaction to a detection on `segment` at `t_s`.
fn react(command: &mut Command<'_>, segment: usize, t_s: f64, n_segments: usize) {
    match command.scenario.reaction {
        Reaction::None => {}
        Reaction::StopSegment => command.freeze(segment, t_s),
        Reaction::HoldAll => {
            for k in 1..=n_segments {
                command.freeze(k, t_s);
            }
        }
    }
}

/// What the loop counts of the delivered samples, for the results document: in memory that does
/// not grow with free motion (a day-long soak runs in the memory of a minute's).
#[derive(Default)]
struct Tally {
    samples: usize,
    /// Sensor samples missing where the sensor truly existed.
    dropouts: usize,
    sample_period: SpacingMedian,
    /// The touching contacts at the tracker sample instants, in bounded memory.
    contacts: ContactLog,
    /// Per segment, the time the robot was commanded to move while the segment was monitored
    /// (both its poses measured) and not yet touched, s, summed as the samples come.
    moving: Vec<f64>,
    last_t_s: Option<f64>,
}

impl Tally {
    fn count(&mut self, s: &TrackerSample) {
        self.dropouts += s
            .poses
            .iter()
            .zip(&s.truth)
            .filter(|(p, t)| p.is_none() && t.is_some())
            .count();
        self.samples += 1;
        self.sample_period.push(s.t_s);
    }

    /// Notes the touching contacts at tracker sample instant `t_s`.
    fn touching(&mut self, t_s: f64, contacts: &[ContactTruth]) {
        self.contacts.touching(t_s, contacts);
    }

    /// Counts the interval up to `sample` as monitored motion of the segments it applies to,
    /// up to each one's first true contact in `truth`. A segment's first contact is in `truth`
    /// from the physics step it happens in, and a delivered sample is never newer than the
    /// current step, so a segment not yet in `truth` is untouched at the sample's instant.
    fn count_motion(
        &mut self,
        sample: &Sample,
        sensors: &[SegmentSensors],
        truth: &[Option<GroundTruth>],
    ) {
        let dt = self.last_t_s.map_or(0.0, |t0| sample.t_s - t0);
        self.last_t_s = Some(sample.t_s);
        let n = sample.psi.len();
        // Starting from the neutral element of `f64`'s `Sum`, as the sum over a list did.
        self.moving.resize(n, std::iter::empty::<f64>().sum());
        let moving = sample
            .psi_dot
            .iter()
            .any(|d| d.theta_l_dot != 0.0 || d.delta_dot != 0.0)
            || sample.base_dot != BaseRates::default();
        if !moving || dt <= 0.0 {
            return;
        }
        for (k, s) in sensors.iter().enumerate().take(n) {
            let untouched = truth
                .get(k)
                .and_then(Option::as_ref)
                .is_none_or(|g| sample.t_s <= g.first_contact_s);
            if untouched && s.relative(sample).is_some() {
                self.moving[k] += dt;
            }
        }
    }
}

/// The trial's results documents, ground truth and latencies.
fn trial_result(
    plan: &Trial<'_>,
    pipelines: &[Pipeline],
    truth: Vec<Option<GroundTruth>>,
    tally: Tally,
    injected: &[InjectedFault],
) -> TrialResult {
    let scenario = plan.scenario;
    let robot = &scenario.robot;
    let tracker_latency_s = scenario.sensors.tracker.latency_s;
    let source = SourceInfo {
        robot: robot.name.clone(),
        robot_file: scenario.robot_file.display().to_string(),
        log_file: None,
        samples: tally.samples,
        dropouts: tally.dropouts,
        sample_period_s: tally.sample_period.median_s(),
    };
    let ground_truth: Vec<GroundTruth> = truth.into_iter().flatten().collect();
    let scored: Vec<MethodResults> = pipelines
        .iter()
        .map(|p| {
            let results = Results::of_pipeline(p, source.clone());
            let latency_s = latencies(&results, &ground_truth, tracker_latency_s, &tally.contacts);
            MethodResults { results, latency_s }
        })
        .collect();
    let monitored_motion_s = (1..=robot.n_segments())
        .map(|k| tally.moving.get(k - 1).copied().unwrap_or(0.0))
        .collect();
    let first = scored[0].clone();
    TrialResult {
        scenario: scenario.name.clone(),
        trial: plan.trial,
        seed: plan.seed,
        results: first.results,
        ground_truth,
        latency_s: first.latency_s,
        tracker_latency_s,
        controller: scenario.controller.tiered().map(|_| scenario.controller),
        methods: if plan.methods.is_empty() {
            Vec::new()
        } else {
            scored
        },
        mu: (1..=robot.n_segments())
            .map(|k| pipelines[0].records(k).to_vec())
            .collect(),
        mu_stride: (1..=robot.n_segments())
            .map(|k| pipelines[0].records(k).stride())
            .max()
            .unwrap_or(1),
        contacts_stride: tally.contacts.stride(),
        contacts: tally.contacts,
        monitored_motion_s,
        injected_faults: injected.to_vec(),
        decoupling: None,
        tracking: None,
        incomplete: false,
    }
}

/// The latency of every segment that detected and was truly touched: the detection's delivery
/// (its newest sample plus the tracker's latency) minus the first true contact; with the
/// contact forces then, from `contacts` (the touching contacts at every sample instant).
fn latencies(
    results: &Results,
    truth: &[GroundTruth],
    tracker_latency_s: f64,
    contacts: &ContactLog,
) -> Vec<Latency> {
    results
        .segments
        .iter()
        .filter_map(|s| {
            let d = s.detected_at_s?;
            let g = truth.iter().find(|g| g.segment == s.segment)?;
            let delivered_s = d + tracker_latency_s;
            Some(Latency {
                segment: s.segment,
                latency_s: delivered_s - g.first_contact_s,
                force_at_detection_n: contacts.force_at_n(delivered_s),
                peak_force_n: contacts.peak_force_n(g.first_contact_s, delivered_s),
            })
        })
        .collect()
}
