//! Rerun recordings of a run or a replay: the robot, the obstacles, the sensors, the true and
//! localized contacts, the axodes (each sample's expected and sensed screw axis) and μ_k(t)
//! against ε_k (and, in a task-space scene, the target and sensed tip paths: `task.rs`), on one
//! timeline `sim_time` (s), everything in {W} in metres ({W} = {B_1} for a fixed base; a moving
//! base's {B_1} is where its joints are commanded, Tz(d)·Rz(φ)).
//!
//! The only module that imports `rerun`. [`RerunSink`] is a [`RunObserver`]: it never changes a
//! run, and it writes to a [`::rerun::RecordingStream`] it is given ([`open`] builds one from
//! the command line's `--save`, `--spawn`, `--connect`). Entity paths and visual choices are in
//! `docs/decisions.md` ("Rerun recordings").
//!
//! The first method (the only one without `--method`) is what `plots/smd`, `events` and the
//! 3-D view show. With several methods, every method, the first included, also has its score,
//! threshold and events under `methods/<label>/…` and the layout gains a "methods" column: one
//! plot per segment with every method's score against its threshold, and their events
//! (`methods.rs`). A run with a single method logs nothing under `methods/`, and its layout
//! is as without methods. The blueprint is sent once the number of methods is known: at the
//! second sample (or at [`RerunSink::finish`]).

mod axode;
mod blueprint;
mod columns;
mod frames;
mod layout;
mod methods;
mod open;
mod pipeline;
mod series;
mod shapes;
mod style;
mod task;
mod viewer;
mod world;

pub use open::{open, Opened, RerunTarget, DEFAULT_CONNECT_URL, VIEWER_INSTALL_HINT};

use crate::dls::TaskPath;
use crate::math::Iso3;
use crate::observe::RunObserver;
use crate::pipeline::{PipelineEvent, SmdRecord};
use crate::results::GroundTruth;
use crate::robot::Robot;
use crate::sample::{Psi, Sample};
use crate::sensors::TrackerSample;
use crate::sim::{Obstacle, Snapshot};
use ::rerun::RecordingStream;
use axode::AxodeTrail;
use frames::BaseFrames;
use series::Series;

/// Why a recording cannot be opened or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RerunError {
    #[error("cannot save the Rerun recording to {}: {message}", path.display())]
    Save {
        path: std::path::PathBuf,
        message: String,
    },
    #[error("cannot connect to a Rerun viewer at {url}: {message}")]
    Connect { url: String, message: String },
    #[error("cannot start a Rerun viewer: {message}")]
    Spawn { message: String },
    #[error("Rerun recording: {message}")]
    Log { message: String },
}

impl RerunError {
    fn log(err: impl std::fmt::Display) -> Self {
        RerunError::Log {
            message: err.to_string(),
        }
    }
}

/// Robot poses are logged at most this often, s: a 2 ms physics step would otherwise log 500
/// poses per disk per simulated second for a viewer that shows ~60 frames a second.
const ROBOT_PERIOD_S: f64 = 0.01;

/// The localized disk, highlighted from its localization on.
#[derive(Debug, Clone, Copy)]
struct Localized {
    segment: usize,
    disk: usize,
}

/// Streams one run or replay into a Rerun recording (see the module docs).
pub struct RerunSink {
    rec: RecordingStream,
    robot: Option<Robot>,
    /// Whether the simulator reports (a run); a replay only has measured samples.
    simulated: bool,
    /// The tracker frame in {W}: identity in a run; in a replay, the first measured base-disk
    /// pose put where its sample commands the base (`frames::world_from_tracker`).
    world_from_tracker: Option<Iso3>,
    frames: BaseFrames,
    last_robot_t_s: Option<f64>,
    /// Last snapshot's disk poses, for the localized-disk highlight in a run.
    disks: Vec<Vec<Iso3>>,
    contacts_shown: bool,
    once: layout::StaticOnce,
    /// Disk, sensor and highlight poses and the backbone, sent as columns.
    tracks: columns::Tracks,
    expected: Vec<AxodeTrail>,
    sensed: Vec<AxodeTrail>,
    /// μ_k with the gate open (NaN elsewhere), μ_k with it closed, ε_k.
    mu: Vec<Series>,
    gated: Vec<Series>,
    epsilon: Vec<Series>,
    localized: Vec<Localized>,
    /// Commanded ψ of the newest sample (replay highlight and backbone).
    psi: Vec<Psi>,
    /// When the latest detection became known, s: Algorithm 2 answers at that instant.
    last_detection_s: f64,
    /// Every method's score and events, when there are several (`methods.rs`).
    methods: methods::Methods,
    /// Whether the blueprint was sent: once the methods are known (see `methods.rs`).
    blueprint_sent: bool,
    /// The first method's label, when the run named it: its score is what the μ plots show.
    first_method: Option<String>,
    /// The first logging error; reported by [`RerunSink::finish`] (observers cannot fail).
    error: Option<RerunError>,
    finished: bool,
    /// The viewer streamed to, if any: it may go away without failing the recording.
    viewer: Option<viewer::ViewerLink>,
    /// A task-space scene's target and sensed tip paths (`task.rs`).
    task: Option<task::TaskPaths>,
}

impl RerunSink {
    /// A sink writing into `rec`, which the caller built (never a global stream).
    pub fn new(rec: RecordingStream) -> Self {
        Self {
            rec,
            robot: None,
            simulated: false,
            world_from_tracker: None,
            frames: BaseFrames::default(),
            last_robot_t_s: None,
            disks: Vec::new(),
            contacts_shown: false,
            once: layout::StaticOnce::default(),
            tracks: columns::Tracks::default(),
            expected: Vec::new(),
            sensed: Vec::new(),
            mu: Vec::new(),
            gated: Vec::new(),
            epsilon: Vec::new(),
            localized: Vec::new(),
            psi: Vec::new(),
            last_detection_s: 0.0,
            methods: methods::Methods::default(),
            blueprint_sent: false,
            first_method: None,
            error: None,
            finished: false,
            viewer: None,
            task: None,
        }
    }

    /// Why the viewer stopped getting the recording, if it did (not there after all, closed
    /// mid-run, or not taking the rest at [`RerunSink::finish`]): one warning, not an error,
    /// since the run and its results do not depend on it. Read after `finish`.
    pub fn viewer_warning(&self) -> Option<String> {
        self.viewer.as_ref()?.lost()
    }

    /// The stream this sink writes into.
    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    /// Sends the blueprint if no sample made the methods known, what is still buffered (the
    /// last columns of poses, axodes, μ_k, ε_k and the methods' scores) and flushes the stream,
    /// waiting up to `timeout` for a viewer to take it. Reports the first error of the run.
    pub fn finish(&mut self, timeout: std::time::Duration) -> Result<(), RerunError> {
        if !self.finished {
            self.finished = true;
            if self.methods.settle() {
                self.send_blueprint();
            }
            if let Err(e) = self.methods.flush(&self.rec) {
                self.error.get_or_insert(e);
            }
            let all = self
                .mu
                .iter_mut()
                .chain(&mut self.gated)
                .chain(&mut self.epsilon);
            for s in all {
                if let Err(e) = s.flush(&self.rec) {
                    self.error.get_or_insert(e);
                }
            }
            let trails = self.expected.iter_mut().chain(&mut self.sensed);
            for a in trails {
                if let Err(e) = a.flush(&self.rec) {
                    self.error.get_or_insert(e);
                }
            }
            if let Err(e) = self.tracks.flush(&self.rec) {
                self.error.get_or_insert(e);
            }
            if let Err(e) = self.rec.flush_with_timeout(timeout) {
                self.error.get_or_insert(RerunError::log(e));
            }
        }
        match self.error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    fn keep(&mut self, result: Result<(), RerunError>) {
        if let Err(e) = result {
            self.error.get_or_insert(e);
        }
    }

    /// The layout (`blueprint.rs`), with a methods view if several methods are logged; sent
    /// once, when the methods are known (the second sample, or [`RerunSink::finish`]).
    fn send_blueprint(&mut self) {
        if self.blueprint_sent {
            return;
        }
        let Some(robot) = &self.robot else {
            return;
        };
        self.blueprint_sent = true;
        let r = blueprint::send(
            &self.rec,
            robot,
            &self.methods.shown(),
            self.first_method.as_deref(),
            self.task.is_some(),
        );
        self.keep(r);
    }

    fn set_time(&self, t_s: f64) {
        style::set_time(&self.rec, t_s);
    }

    /// A line of the event log at `path` (`events`, or `events/windows` for every window
    /// start and reset).
    fn log_text(&mut self, path: &str, t_s: f64, level: &str, text: String) {
        self.set_time(t_s);
        let r = self
            .rec
            .log(
                path,
                &::rerun::TextLog::new(text).with_level(level.to_string()),
            )
            .map_err(RerunError::log);
        self.keep(r);
    }
}

impl RunObserver for RerunSink {
    fn start(&mut self, robot: &Robot, obstacles: &[Obstacle]) {
        let n = robot.n_segments();
        self.expected = (1..=n).map(AxodeTrail::expected).collect();
        self.sensed = (1..=n).map(AxodeTrail::sensed).collect();
        self.mu = (1..=n).map(|k| Series::new(layout::smd_path(k))).collect();
        self.gated = (1..=n)
            .map(|k| Series::new(layout::gated_path(k)))
            .collect();
        self.epsilon = (1..=n)
            .map(|k| Series::new(layout::epsilon_path(k)))
            .collect();
        self.methods = methods::Methods::new(n);
        self.robot = Some(robot.clone());
        let r = layout::log_static(&self.rec, robot)
            .and_then(|()| shapes::log_obstacles(&self.rec, obstacles));
        self.keep(r);
    }

    fn task_path(&mut self, path: &TaskPath) {
        let Some(robot) = &self.robot else {
            return;
        };
        // The tip sensor sits on the last segment's end disk: its id, and its index in a
        // tracker sample, is that segment's.
        let tip = robot.n_segments();
        if !robot.sensors.iter().any(|m| m.id == tip) {
            return;
        }
        match task::TaskPaths::start(&self.rec, path, tip) {
            Ok(t) => self.task = Some(t),
            Err(e) => self.keep(Err(e)),
        }
    }

    fn physics_step(&mut self, snapshot: &Snapshot) {
        if !self.simulated {
            self.simulated = true;
            self.world_from_tracker = Some(Iso3::identity());
        }
        self.frames.push(
            snapshot.t_s,
            snapshot.disks.iter().map(|d| d.first().copied()).collect(),
        );
        let r = self.log_snapshot(snapshot);
        self.keep(r);
    }

    fn first_contact(&mut self, truth: &GroundTruth) {
        self.log_text(
            layout::EVENTS,
            truth.first_contact_s,
            "WARN",
            format!(
                "segment {}: first true contact, disk {} (σ = {:.1} mm)",
                truth.segment,
                truth.disk,
                truth.sigma_m * 1e3
            ),
        );
    }

    fn tracker_sample(&mut self, sample: &TrackerSample) {
        // At the acquisition instant, beside the truth at that instant.
        let mut r = Ok(());
        for (s, (measured, truth)) in sample.poses.iter().zip(&sample.truth).enumerate() {
            let paths = [layout::sensor_path(s), layout::sensor_truth_path(s)];
            for (path, pose) in paths.iter().zip([measured, truth]) {
                if let Some(p) = pose {
                    r = r
                        .and_then(|()| self.once.axes(&self.rec, path))
                        .and_then(|()| self.tracks.pose(&self.rec, path, sample.t_s, p));
                }
            }
        }
        r = r.and_then(|()| world::log_indicators(&self.rec, sample.t_s, &sample.indicators));
        if let Some(task) = &mut self.task {
            if let Some(Some(p)) = sample.poses.get(task.tip_sensor()) {
                r = r.and_then(|()| task.tip(&self.rec, sample.t_s, &p.translation.vector));
            }
        }
        self.keep(r);
    }

    fn pipeline_step(&mut self, sample: &Sample, records: &[(usize, SmdRecord)]) {
        self.psi.clone_from(&sample.psi);
        if !self.simulated {
            let r = self.log_measured(sample);
            self.keep(r);
        }
        let r = self.log_records(records);
        self.keep(r);
    }

    fn event(&mut self, event: &PipelineEvent) {
        self.log_event(event);
    }

    fn wants_beliefs(&self) -> bool {
        true
    }

    fn beliefs(&mut self, t_s: f64, beliefs: &[(usize, crate::localize::Localization)]) {
        let r = self.log_beliefs(t_s, beliefs);
        self.keep(r);
    }

    fn method_step(&mut self, index: usize, label: &str, records: &[(usize, SmdRecord)]) {
        if index == 0 && self.first_method.is_none() {
            self.first_method = Some(label.to_string());
        }
        match self.methods.step(&self.rec, index, label, records) {
            Ok(true) => self.send_blueprint(),
            Ok(false) => {}
            Err(e) => self.keep(Err(e)),
        }
    }

    fn method_event(&mut self, index: usize, label: &str, event: &PipelineEvent) {
        let r = self.methods.event(&self.rec, index, label, event);
        self.keep(r);
    }
}

impl Drop for RerunSink {
    /// A sink dropped without [`RerunSink::finish`] (an error cut the run short) still sends
    /// what it buffered, so the recording shows the run up to where it stopped.
    fn drop(&mut self) {
        if !self.finished {
            let _ = self.finish(std::time::Duration::from_secs(5));
        }
    }
}
