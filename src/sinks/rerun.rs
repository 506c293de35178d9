//! Rerun recordings of a run or a replay: the robot, the obstacles, the sensors, the true and
//! localized contacts, the axodes (each sample's expected and sensed screw axis) and μ_k(t)
//! against ε_k, on one timeline `sim_time` (s), everything in {W} = {B_1} in metres.
//!
//! The only module that imports `rerun`. [`RerunSink`] is a [`RunObserver`]: it never changes a
//! run, and it writes to a [`::rerun::RecordingStream`] it is given ([`open`] builds one from
//! the command line's `--save`, `--spawn`, `--connect`). Entity paths and visual choices are in
//! `docs/decisions.md` ("Rerun recordings").

mod axode;
mod frames;
mod layout;
mod open;
mod series;
mod shapes;
mod style;

pub use open::{open, Opened, RerunTarget, DEFAULT_CONNECT_URL, VIEWER_INSTALL_HINT};

use crate::math::Iso3;
use crate::pipeline::{PipelineEvent, SmdRecord};
use crate::robot::Robot;
use crate::run::{GroundTruth, RunObserver};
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
    /// The tracker frame in {W}: identity in a run; in a replay, the inverse of the first
    /// measured base-disk pose, so that {W} = {B_1} as everywhere else.
    world_from_tracker: Option<Iso3>,
    frames: BaseFrames,
    last_robot_t_s: Option<f64>,
    /// Last snapshot's disk poses, for the localized-disk highlight in a run.
    disks: Vec<Vec<Iso3>>,
    contacts_shown: bool,
    once: layout::StaticOnce,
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
    /// The first logging error; reported by [`RerunSink::finish`] (observers cannot fail).
    error: Option<RerunError>,
    finished: bool,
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
            expected: Vec::new(),
            sensed: Vec::new(),
            mu: Vec::new(),
            gated: Vec::new(),
            epsilon: Vec::new(),
            localized: Vec::new(),
            psi: Vec::new(),
            last_detection_s: 0.0,
            error: None,
            finished: false,
        }
    }

    /// The stream this sink writes into.
    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    /// Sends what is still buffered (the last μ_k and ε_k columns) and flushes the stream,
    /// waiting up to `timeout` for a viewer to take it. Reports the first error of the run.
    pub fn finish(&mut self, timeout: std::time::Duration) -> Result<(), RerunError> {
        if !self.finished {
            self.finished = true;
            let all = self.mu.iter_mut().chain(&mut self.gated).chain(&mut self.epsilon);
            for s in all {
                if let Err(e) = s.flush(&self.rec) {
                    self.error.get_or_insert(e);
                }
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

    /// Logs the robot's true disks and backbone, throttled to [`ROBOT_PERIOD_S`].
    fn log_snapshot(&mut self, snap: &Snapshot) -> Result<(), RerunError> {
        let due = self
            .last_robot_t_s
            .is_none_or(|t| snap.t_s - t >= ROBOT_PERIOD_S - 1e-9);
        let touching = !snap.contacts.is_empty();
        if !due && !(touching || self.contacts_shown) {
            return Ok(());
        }
        self.set_time(snap.t_s);
        if due {
            self.last_robot_t_s = Some(snap.t_s);
            let Some(robot) = &self.robot else {
                return Ok(());
            };
            for (i, disks) in snap.disks.iter().enumerate() {
                let k = i + 1;
                // disks[k−1][0] is the previous segment's end disk: drawn once, by segment k−1
                // (or, for segment 1, as the robot's base).
                let first = if k == 1 { 0 } else { 1 };
                for (j, pose) in disks.iter().enumerate().skip(first) {
                    self.once.disk(&self.rec, robot, k, j)?;
                    shapes::log_pose(&self.rec, &layout::disk_path(k, j), pose)?;
                }
            }
            let centres: Vec<[f32; 3]> = snap
                .disks
                .iter()
                .enumerate()
                .flat_map(|(i, d)| d.iter().skip(if i == 0 { 0 } else { 1 }))
                .map(|p| style::v3(&p.translation.vector))
                .collect();
            shapes::log_backbone(&self.rec, [centres])?;
            self.disks = snap.disks.clone();
            for l in self.localized.clone() {
                if let Some(pose) = self.disks.get(l.segment - 1).and_then(|d| d.get(l.disk)) {
                    shapes::log_pose(&self.rec, layout::ESTIMATE, pose)?;
                }
            }
        }
        if touching || self.contacts_shown {
            shapes::log_contacts(&self.rec, &snap.contacts)?;
            self.contacts_shown = touching;
        }
        Ok(())
    }

    /// In a replay: the measured disks, the model backbone, the sensors, the base frames.
    fn log_measured(&mut self, sample: &Sample) -> Result<(), RerunError> {
        let Some(robot) = self.robot.clone() else {
            return Ok(());
        };
        let w_t = *self
            .world_from_tracker
            .get_or_insert_with(|| frames::world_from_tracker(&robot, sample));
        let disks = frames::measured_disks(&robot, sample, &w_t);
        let bases = frames::bases_from_measured(&robot, &disks);
        self.frames.push(sample.t_s, bases.clone());
        self.set_time(sample.t_s);
        for (s, pose) in disks.iter().enumerate() {
            let Some(pose) = pose else { continue };
            // Sensor s sits on the end disk of segment s (s = 0: the robot's base).
            let (k, j) = match s {
                0 => (1, 0),
                s => (s, robot.segments[s - 1].disks),
            };
            self.once.disk(&self.rec, &robot, k, j)?;
            shapes::log_pose(&self.rec, &layout::disk_path(k, j), pose)?;
        }
        for (s, pose) in sample.sensors.iter().enumerate() {
            if let Some(p) = pose {
                shapes::log_sensor(
                    &self.rec,
                    &mut self.once,
                    &layout::sensor_path(s),
                    &(w_t * p),
                )?;
            }
        }
        let strips = frames::model_backbone(&robot, &bases, &sample.psi);
        shapes::log_backbone(&self.rec, strips)?;
        for l in self.localized.clone() {
            let seg = &robot.segments[l.segment - 1];
            let base = bases.get(l.segment - 1).copied().flatten();
            let psi = sample.psi.get(l.segment - 1).copied();
            if let (Some(base), Some(psi)) = (base, psi) {
                if let Some(local) = frames::model_disk_in_base(seg, psi, l.disk) {
                    shapes::log_pose(&self.rec, layout::ESTIMATE, &(base * local))?;
                }
            }
        }
        Ok(())
    }

    fn log_records(&mut self, records: &[(usize, SmdRecord)]) -> Result<(), RerunError> {
        let Some(robot) = &self.robot else {
            return Ok(());
        };
        for (k, r) in records {
            let i = k - 1;
            let step = &r.step;
            let mu = step.score.unwrap_or(f64::NAN);
            // Near rest the sensed axis is noise and μ runs to decimetres: with the gate
            // closed it goes to its own series, so the plot's scale shows μ_k against ε_k.
            self.mu[i].push(step.t_s, if step.gate_open { mu } else { f64::NAN });
            if !step.gate_open && step.score.is_some() {
                self.gated[i].push(step.t_s, mu);
            }
            self.epsilon[i].push(step.t_s, step.threshold);
            for s in [&mut self.mu[i], &mut self.gated[i], &mut self.epsilon[i]] {
                s.flush_if_full(&self.rec)?;
            }
            let Some(base) = self
                .frames
                .at(step.t_s)
                .and_then(|b| b.get(i).copied().flatten())
            else {
                continue;
            };
            let half = 0.5 * robot.segments[i].length_m;
            let reach = axode::reach_m(robot);
            self.set_time(step.t_s);
            // Without commanded motion there is no expected axis, and the sensed one is tracker
            // noise pointing anywhere: such samples are not drawn (their μ is still plotted).
            let Some(expected) = &step.isa_expected else {
                continue;
            };
            self.expected[i].push(&self.rec, &base, expected, half, reach, step.gate_open)?;
            if let Some(isa) = &step.isa_sensed {
                self.sensed[i].push(&self.rec, &base, isa, half, reach, step.gate_open)?;
            }
        }
        Ok(())
    }

    fn log_event(&mut self, event: &PipelineEvent) {
        match event {
            PipelineEvent::WindowStarted { segment, t_s } => self.log_text(
                layout::WINDOW_EVENTS,
                *t_s,
                "DEBUG",
                format!("segment {segment}: μ over ε, detection window started"),
            ),
            PipelineEvent::WindowReset { segment, t_s } => self.log_text(
                layout::WINDOW_EVENTS,
                *t_s,
                "DEBUG",
                format!("segment {segment}: detection window reset"),
            ),
            PipelineEvent::Detected { segment, detection } => {
                self.last_detection_s = detection.detected_available_s;
                // Noise starts and resets windows all the time; the main log shows the one
                // window that led to the detection, at its start.
                self.log_text(
                    layout::EVENTS,
                    detection.window_start_available_s,
                    "INFO",
                    format!(
                        "segment {segment}: detection window started (μ_{segment} > ε_{segment} \
                         with the gate open from here to the detection)"
                    ),
                );
                self.log_text(
                    layout::EVENTS,
                    detection.detected_available_s,
                    "WARN",
                    format!(
                        "segment {segment}: contact DETECTED at {:.3} s (window from {:.3} s)",
                        detection.detected_available_s, detection.window_start_available_s
                    ),
                );
            }
            PipelineEvent::Localized {
                segment,
                localization,
            } => {
                let t_s = self.last_detection_s;
                self.log_text(
                    layout::EVENTS,
                    t_s,
                    "WARN",
                    format!(
                        "segment {segment}: localized at disk {} (σ = {:.1} mm)",
                        localization.disk,
                        localization.sigma_m * 1e3
                    ),
                );
                self.localized.push(Localized {
                    segment: *segment,
                    disk: localization.disk,
                });
                let r = self.log_estimate_shape(t_s, *segment, localization.disk);
                self.keep(r);
            }
        }
    }

    /// The highlight of the localized disk: its shape now, its pose at once (from the last
    /// snapshot in a run, from the model at the newest ψ in a replay) and with every pose after.
    fn log_estimate_shape(
        &mut self,
        t_s: f64,
        segment: usize,
        disk: usize,
    ) -> Result<(), RerunError> {
        let Some(robot) = &self.robot else {
            return Ok(());
        };
        self.set_time(t_s);
        shapes::log_estimate(&self.rec, robot, segment, disk)?;
        let pose = if self.simulated {
            self.disks
                .get(segment - 1)
                .and_then(|d| d.get(disk))
                .copied()
        } else {
            let base = self
                .frames
                .at(t_s)
                .and_then(|b| b.get(segment - 1).copied().flatten());
            let psi = self.psi.get(segment - 1).copied();
            match (base, psi) {
                (Some(b), Some(p)) => {
                    frames::model_disk_in_base(&robot.segments[segment - 1], p, disk).map(|l| b * l)
                }
                _ => None,
            }
        };
        if let Some(pose) = pose {
            shapes::log_pose(&self.rec, layout::ESTIMATE, &pose)?;
        }
        Ok(())
    }
}

impl RunObserver for RerunSink {
    fn start(&mut self, robot: &Robot, obstacles: &[Obstacle]) {
        let n = robot.n_segments();
        self.expected = (1..=n).map(|k| AxodeTrail::expected(k)).collect();
        self.sensed = (1..=n).map(|k| AxodeTrail::sensed(k)).collect();
        self.mu = (1..=n).map(|k| Series::new(layout::smd_path(k))).collect();
        self.gated = (1..=n)
            .map(|k| Series::new(layout::gated_path(k)))
            .collect();
        self.epsilon = (1..=n)
            .map(|k| Series::new(layout::epsilon_path(k)))
            .collect();
        self.robot = Some(robot.clone());
        let r = layout::send_blueprint(&self.rec, n)
            .and_then(|()| layout::log_static(&self.rec, robot))
            .and_then(|()| shapes::log_obstacles(&self.rec, obstacles));
        self.keep(r);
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
        // Logged at the acquisition instant, beside the truth at that instant.
        self.set_time(sample.t_s);
        let mut r = Ok(());
        for (s, (measured, truth)) in sample.poses.iter().zip(&sample.truth).enumerate() {
            if let Some(p) = measured {
                r = r.and(shapes::log_sensor(
                    &self.rec,
                    &mut self.once,
                    &layout::sensor_path(s),
                    p,
                ));
            }
            if let Some(p) = truth {
                r = r.and(shapes::log_sensor(
                    &self.rec,
                    &mut self.once,
                    &layout::sensor_truth_path(s),
                    p,
                ));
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
