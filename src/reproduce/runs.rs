//! Which runs the report needs, and running them: one flat list of jobs in a fixed order, run
//! on the machine's cores (rayon) and collected in that order, so the report is the same
//! whatever the number of cores. Seeds are the scenes' own (trial i of a scene with seed s
//! uses s + i, as `axode run`).

use super::ReproduceError;
use crate::control::{ControllerConfig, TieredGains};
use crate::method::MethodConfig;
use crate::observe::NoObserver;
use crate::run::{par_map_progress, run_methods, trial_seed, Progress, RunObserver, TrialResult};
use crate::scenario::{Catalogue, Reaction, Scenario, SensorOverrides, SensorSpec};
use crate::sim::Snapshot;
use std::collections::BTreeMap;

/// The scenario behind each of Figs 7–10, in figure order.
pub const SMD_FIGURE_SCENES: [&str; 4] = [
    "single-seg1",
    "single-seg2",
    "single-seg3",
    "multi-seg1-seg2",
];
/// Fig 11.
pub const REPEATABILITY_SCENE: &str = "repeatability-seg2";
/// Fig 4.
pub const AXODE_SCENE: &str = "noisy-axode";
/// Tables III–V: every scene whose name starts with this.
pub const LOCALIZE_PREFIX: &str = "localize-seg";

/// How a job changes its scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Variant {
    /// The scene as written.
    AsScene,
    /// The scene with the `ideal` tracker preset and no overrides (Fig 4(a)).
    IdealSensor,
    /// The scene without obstacles and without reaction: the free-motion counterfactual of
    /// the A3/A4 measurements.
    Free,
    /// The scene with the paper's tiered controller on (Section VII; the scene's own gains if
    /// it names the tiered controller, else the defaults): the figures and tables again, as
    /// the paper's experiments ran.
    Tiered,
}

impl Variant {
    /// What the variant adds to a run's file name (`runs/NAME-tiered-trial0.json`).
    pub fn suffix(self) -> &'static str {
        match self {
            Variant::AsScene => "",
            Variant::IdealSensor => "-ideal",
            Variant::Free => "-free",
            Variant::Tiered => "-tiered",
        }
    }
}

/// `s` with the tiered controller on: its own gains if it names the tiered controller, else
/// the defaults.
pub fn with_tiered(s: &Scenario) -> Scenario {
    let mut t = s.clone();
    if t.controller.tiered().is_none() {
        t.controller = ControllerConfig::Tiered(TieredGains::default());
    }
    t
}

/// Every physics step of a run (true disk poses in {W}).
#[derive(Debug, Clone, Default)]
pub struct PoseTrace {
    pub snapshots: Vec<Snapshot>,
}

impl RunObserver for PoseTrace {
    fn physics_step(&mut self, snapshot: &Snapshot) {
        self.snapshots.push(snapshot.clone());
    }
}

impl PoseTrace {
    /// The index of the step nearest `t_s`.
    pub fn index_at(&self, t_s: f64) -> Option<usize> {
        if self.snapshots.is_empty() {
            return None;
        }
        let i = self.snapshots.partition_point(|s| s.t_s < t_s);
        let candidates = [i.saturating_sub(1), i.min(self.snapshots.len() - 1)];
        candidates.into_iter().min_by(|&a, &b| {
            (self.snapshots[a].t_s - t_s)
                .abs()
                .total_cmp(&(self.snapshots[b].t_s - t_s).abs())
        })
    }
}

/// One finished job.
#[derive(Debug, Clone)]
pub struct Run {
    /// The scene's name (also for the free counterfactual, whose `trial.scenario` says the
    /// same).
    pub scene: String,
    pub variant: Variant,
    pub trial: TrialResult,
    /// Recorded for trial 0 of every scene and for the counterfactuals.
    pub trace: Option<PoseTrace>,
}

/// Everything the report is made of.
#[derive(Debug, Clone)]
pub struct Runs {
    /// Scenes by name as loaded.
    pub scenes: BTreeMap<String, Scenario>,
    /// The localization scenes in name order.
    pub localize_scenes: Vec<String>,
    pub runs: Vec<Run>,
    /// Free counterfactual of each recorded scene: scene name → index into `runs`.
    pub free_of: BTreeMap<String, usize>,
    /// Trials of the repeating scenes as run (after `--trials`).
    pub trials: BTreeMap<String, usize>,
}

impl Runs {
    /// The runs of one scene and variant, in trial order.
    pub fn of(&self, scene: &str, variant: Variant) -> Vec<&Run> {
        self.runs
            .iter()
            .filter(|r| r.scene == scene && r.variant == variant)
            .collect()
    }

    /// Trial 0 of a scene as written.
    pub fn first(&self, scene: &str) -> Option<&Run> {
        self.first_of(scene, Variant::AsScene)
    }

    /// Trial 0 of a scene in one variant.
    pub fn first_of(&self, scene: &str, variant: Variant) -> Option<&Run> {
        self.of(scene, variant).into_iter().next()
    }

    /// Whether the tiered runs were made.
    pub fn has_tiered(&self) -> bool {
        self.runs.iter().any(|r| r.variant == Variant::Tiered)
    }

    /// The free-motion counterfactual of `scene`.
    pub fn free(&self, scene: &str) -> Option<&Run> {
        self.free_of.get(scene).map(|&i| &self.runs[i])
    }
}

struct Job {
    scene: String,
    scenario: Scenario,
    variant: Variant,
    trial: usize,
    seed: u64,
    record: bool,
    /// The methods that watch (none: the scene's paper method alone).
    methods: Vec<MethodConfig>,
}

/// The localizers Tables III–V compare on the same trials: the paper's Algorithm 2 (the scene's
/// configuration, first, so the tables' rows are its), world-anchored, `beam`, and
/// `kastner-staged` (the load cells' fit beyond segment 1, `beam`'s answer on it).
pub const LOCALIZERS: [&str; 4] = [
    "paper",
    "paper:contact_anchor=world",
    "beam",
    "kastner-staged",
];

fn localizers() -> Vec<MethodConfig> {
    LOCALIZERS
        .iter()
        .map(|m| MethodConfig::parse(m).expect("a registered method"))
        .collect()
}

/// The free counterfactual of a scene: no obstacles, no reaction, same robot, trajectory,
/// physics and duration.
pub fn free_counterfactual(s: &Scenario) -> Scenario {
    let mut free = s.clone();
    free.obstacles.clear();
    free.reaction = Reaction::None;
    free
}

/// The key under which scenes share one counterfactual (the simulation does not depend on the
/// trackers or the seed when nothing reacts).
fn physics_key(s: &Scenario) -> String {
    serde_json::to_string(&(&s.robot_file, &s.trajectory, &s.physics, s.duration_s))
        .expect("plain data")
}

fn load(name: &str, scenes: &Catalogue) -> Result<Scenario, ReproduceError> {
    scenes
        .load(name)
        .map_err(|source| ReproduceError::Scenario {
            name: name.to_string(),
            source: Box::new(source),
        })
}

/// Loads the scenes, plans the jobs and runs them (in parallel, collected in plan order).
pub fn run_all(
    catalogue: &Catalogue,
    trials_override: Option<usize>,
    tiered: bool,
    progress: bool,
    stop: Option<&std::sync::atomic::AtomicBool>,
) -> Result<Runs, ReproduceError> {
    let (scenes, localize_scenes) = load_scenes(catalogue)?;
    let plan = plan(&scenes, &localize_scenes, trials_override, tiered);
    let bar = progress.then(|| Progress {
        prefix: "reproduce".into(),
        unit: "runs",
    });
    // Once stopped, the runs not started are skipped (the report needs them all).
    let stopped = || stop.is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed));
    let results: Vec<Result<Run, ReproduceError>> = par_map_progress(&plan.jobs, bar, |job| {
        if stopped() {
            Err(ReproduceError::Interrupted)
        } else {
            run_job(job)
        }
    });
    let runs = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(Runs {
        scenes,
        localize_scenes,
        runs,
        free_of: plan.free_of,
        trials: plan.trials,
    })
}

/// The scenes the report needs by name, and the names of the localization scenes in
/// catalogue order.
fn load_scenes(
    catalogue: &Catalogue,
) -> Result<(BTreeMap<String, Scenario>, Vec<String>), ReproduceError> {
    let entries = catalogue
        .entries()
        .map_err(|source| ReproduceError::Scenario {
            name: catalogue.describe(),
            source: Box::new(source),
        })?;
    let localize_scenes: Vec<String> = entries
        .iter()
        .map(|e| e.name.clone())
        .filter(|n| n.starts_with(LOCALIZE_PREFIX))
        .collect();
    let mut scenes = BTreeMap::new();
    for name in SMD_FIGURE_SCENES
        .iter()
        .chain([&REPEATABILITY_SCENE, &AXODE_SCENE])
        .map(|s| s.to_string())
        .chain(localize_scenes.iter().cloned())
    {
        let s = load(&name, catalogue)?;
        scenes.insert(name, s);
    }
    Ok((scenes, localize_scenes))
}

/// The jobs in run order, with what [`Runs`] needs to find them again.
struct Plan {
    jobs: Vec<Job>,
    /// Trials of the repeating scenes (after `--trials`).
    trials: BTreeMap<String, usize>,
    /// Scene name → index of its free counterfactual in `jobs` (and so in the runs).
    free_of: BTreeMap<String, usize>,
}

/// Plans every run: the figure scenes once, the repeating scenes `trials_override` (or their
/// own) times, Fig 4's scene with its own and the ideal tracker, then the free counterfactuals,
/// then (if `tiered`) the figure and repeating scenes again with the tiered controller, the
/// same trials and seeds.
fn plan(
    scenes: &BTreeMap<String, Scenario>,
    localize_scenes: &[String],
    trials_override: Option<usize>,
    tiered: bool,
) -> Plan {
    let mut jobs = Vec::new();
    let mut trials = BTreeMap::new();
    let push_scene = |jobs: &mut Vec<Job>, name: &str, s: &Scenario, n: usize| {
        let methods = if localize_scenes.iter().any(|l| l == name) {
            localizers()
        } else {
            Vec::new()
        };
        for i in 0..n {
            jobs.push(Job {
                scene: name.to_string(),
                scenario: s.clone(),
                variant: Variant::AsScene,
                trial: i,
                seed: trial_seed(s.seed, i),
                record: i == 0,
                methods: methods.clone(),
            });
        }
    };
    for name in SMD_FIGURE_SCENES {
        push_scene(&mut jobs, name, &scenes[name], 1);
    }
    let repeat = &scenes[REPEATABILITY_SCENE];
    let n_repeat = trials_override.unwrap_or(repeat.trials).max(1);
    trials.insert(REPEATABILITY_SCENE.to_string(), n_repeat);
    push_scene(&mut jobs, REPEATABILITY_SCENE, repeat, n_repeat);
    for name in localize_scenes {
        let s = &scenes[name];
        let n = trials_override.unwrap_or(s.trials).max(1);
        trials.insert(name.clone(), n);
        push_scene(&mut jobs, name, s, n);
    }
    // The open-loop jobs come first and keep their order: what they give does not depend on
    // whether the tiered ones are run.
    let axode = &scenes[AXODE_SCENE];
    push_scene(&mut jobs, AXODE_SCENE, axode, 1);
    let mut ideal = axode.clone();
    ideal.sensors = SensorSpec::resolve(
        "ideal",
        SensorOverrides::default(),
        axode.sensors.add_mounts.clone(),
        &axode.robot,
    )
    .expect("a built-in preset");
    jobs.push(Job {
        scene: AXODE_SCENE.to_string(),
        scenario: ideal,
        variant: Variant::IdealSensor,
        trial: 0,
        seed: axode.seed,
        record: true,
        methods: Vec::new(),
    });
    let free_of = push_free_counterfactuals(&mut jobs, scenes);
    if tiered {
        let figure_scenes = SMD_FIGURE_SCENES.iter().map(|n| (n.to_string(), 1));
        let repeating = std::iter::once(REPEATABILITY_SCENE.to_string())
            .chain(localize_scenes.iter().cloned())
            .map(|n| {
                let t = trials[&n];
                (n, t)
            });
        for (name, n) in figure_scenes.chain(repeating) {
            let s = with_tiered(&scenes[&name]);
            let methods = if localize_scenes.contains(&name) {
                localizers()
            } else {
                Vec::new()
            };
            for i in 0..n {
                jobs.push(Job {
                    scene: name.clone(),
                    seed: trial_seed(s.seed, i),
                    scenario: s.clone(),
                    variant: Variant::Tiered,
                    trial: i,
                    record: false,
                    methods: methods.clone(),
                });
            }
        }
    }
    Plan {
        jobs,
        trials,
        free_of,
    }
}

/// One free counterfactual per distinct physics among the scenes with obstacles, appended to
/// `jobs`; returns each such scene's counterfactual as an index into `jobs`.
fn push_free_counterfactuals(
    jobs: &mut Vec<Job>,
    scenes: &BTreeMap<String, Scenario>,
) -> BTreeMap<String, usize> {
    let mut free_jobs: BTreeMap<String, usize> = BTreeMap::new();
    let mut free_of = BTreeMap::new();
    for (name, s) in scenes.iter().filter(|(_, s)| !s.obstacles.is_empty()) {
        let key = physics_key(s);
        let index = *free_jobs.entry(key).or_insert_with(|| {
            jobs.push(Job {
                scene: name.clone(),
                scenario: free_counterfactual(s),
                variant: Variant::Free,
                trial: 0,
                seed: s.seed,
                record: true,
                methods: Vec::new(),
            });
            jobs.len() - 1
        });
        free_of.insert(name.clone(), index);
    }
    free_of
}

/// Runs one job, recording its pose trace when the plan asks.
fn run_job(job: &Job) -> Result<Run, ReproduceError> {
    let outcome = if job.record {
        let mut trace = PoseTrace::default();
        run_methods(&job.scenario, &job.methods, job.trial, job.seed, &mut trace)
            .map(|t| (t, Some(trace)))
    } else {
        run_methods(
            &job.scenario,
            &job.methods,
            job.trial,
            job.seed,
            &mut NoObserver,
        )
        .map(|t| (t, None))
    };
    let (trial, trace) = outcome.map_err(|source| ReproduceError::Run {
        name: job.scene.clone(),
        trial: job.trial,
        source: Box::new(source),
    })?;
    Ok(Run {
        scene: job.scene.clone(),
        variant: job.variant,
        trial,
        trace,
    })
}
