//! The sensor guard: in front of every method, it tells a sensor fault from a contact on the
//! samples alone, masks a faulty sensor (the methods see dropouts), reports the fault and when
//! it ended, and says which intervals each segment was not monitored.
//!
//! A contact cannot do what a fault does (docs/methods.md, "Sensor faults"):
//! - **invalid**: a pose with a non-finite value, a quaternion off the unit sphere, or a
//!   position beyond any tracker's volume is not a measurement;
//! - **motion**: a disk on an elastic backbone cannot leave the constant-velocity prediction
//!   from its last two accepted poses by more than an acceleration bound allows (a contact
//!   *stops* a disk: tens of mm/s lost over tens of ms, ≲ 2 m/s²), nor turn faster than a
//!   rate bound, beyond the tracker's jitter;
//! - **command**: a contact holds a disk back and does not push it on, so within one sample a
//!   sensor cannot move (or bend) more relative to the commanded model's move than that move
//!   itself, plus a dynamic allowance and the jitter (`SensorGuard::breaks_command`). At a low
//!   rate (25 Hz) the acceleration bound spans centimetres; this one still sees a reseated
//!   sensor;
//! - **rigid**: the two sensors of one segment sit on one inextensible backbone, so the end
//!   disk's position in the base disk's frame follows from its orientation (the arc of eqs
//!   4–5 through the sensed ψ, [`psi_from_end_disk`]); a contact bends the segment away from
//!   the arc by about a millimetre, a growing distortion moves one sensor's position without
//!   its orientation. The residual is taken against its own value at the start (the static
//!   distortion stays in it);
//! - **creep**: a sensor that slid on the disk two segments share moves the first segment's end
//!   off its arc by as much as the second's, the other way; a contact bends one segment, or
//!   both one way (`creep.rs`). The tip's sensor starts no segment: its slide is what a contact
//!   on the last segment does, to any kinematic check;
//! - **silence**: no sample of a mounted sensor for [`GuardConfig::dropout_fault_s`]. A pose
//!   repeated to the bit while the command has moved its model on by more than
//!   [`STALE_MOVE_M`] or [`STALE_TURN_RAD`] is no sample either: it is stale (a frozen sensor,
//!   a driver repeating its last value, a log upsampled by holding). A measurement carries the
//!   tracker's jitter and a moving disk moves, so neither repeats a pose; a disk held by an
//!   obstacle is what a frozen sensor looks like to every method (free motion with a sensor
//!   frozen for 2 s was a contact to `paper`, `pose-residual`, `smd-cusum` and `smd-glr`). A
//!   sensor that has read two different poses under one command is noisy, and any repeat of
//!   its is stale, moving or not: a frozen base sensor changed `smd-glr`'s statistics enough
//!   for a false detection;
//! - **the tracker's own word**: a sensor's distortion indicator (trakSTAR's quality number,
//!   Aurora's indicator value; `Sample::indicators`) over [`GuardConfig::indicator_bound_m`]. A
//!   growing distortion is smooth, so the motion check cannot see it, and one sensor per
//!   segment end cannot tell it from a contact's deflection by kinematics; the tracker sees the
//!   field's misfit to its model, which a contact does not cause.
//!
//! A fault ends once the sensor's samples are valid and mutually consistent (for a rigid
//! fault, once the segment agrees with its arc again) for [`GuardConfig::resume_s`]. A sensor
//! that moved impossibly and comes back onto its commanded course within [`SPIKE_RETURN_S`]
//! had a spike, whose fault ends so too. A sensor that jumped keeps its new offset: it is not
//! re-registered, because a contact that slips
//! along an obstacle under load moves a disk as suddenly (the `kastner-wall-*` scenes at half
//! speed), and re-registering a real motion would corrupt every later sample. The methods
//! read relative motion over windows shorter than the masked stretch, so an offset that stays
//! is a change of the static distortion to them.

use crate::kinematics::{psi_from_end_disk, ConstrainedSegment};
use crate::math::{so3_log, Iso3, Mat3, Vec3};
use crate::robot::Robot;
use crate::sample::{BaseJoints, Psi, Sample};
use crate::sensors::TrackerPreset;

use super::creep::{creep_bound, Creep};
use super::SegmentSensors;

/// The guard's bounds. The noise figures are the tracker's datasheet jitter (what the robot's
/// computer knows of its tracker), the others physical bounds on the robot's motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardConfig {
    /// Per-axis standard deviation of the tracker's position jitter, m.
    pub jitter_position_m: f64,
    /// Per-axis standard deviation of its rotation jitter, rad.
    pub jitter_rotation_rad: f64,
    /// A disk's largest acceleration, m/s².
    pub accel_max_m_s2: f64,
    /// A disk's largest speed (used when only one earlier pose is known), m/s.
    pub speed_max_m_s: f64,
    /// A disk's largest angular rate, rad/s.
    pub rate_max_rad_s: f64,
    /// Positions farther than this from the tracker's origin are out of range, m.
    pub range_m: f64,
    /// A mounted sensor silent this long is at fault, s.
    pub dropout_fault_s: f64,
    /// Largest change of a segment's rigid residual, m.
    pub rigid_tolerance_m: f64,
    /// Check the base sensor: on a fixed base it must stay put, on an actuated base (insertion,
    /// roll) it must follow the commanded base motion.
    pub base_fixed: bool,
    /// Largest movement of the base sensor from where it started, m.
    pub base_tolerance_m: f64,
    /// A fault ends after this long of consistent samples, s.
    pub resume_s: f64,
    /// A distortion indicator over this is a distorted field, m.
    pub indicator_bound_m: f64,
}

impl Default for GuardConfig {
    /// The bounds for a trakSTAR-class tracker (0.1 mm, 0.05° jitter).
    fn default() -> Self {
        Self {
            jitter_position_m: 0.1e-3,
            jitter_rotation_rad: 0.05f64.to_radians(),
            accel_max_m_s2: ACCEL_MAX_M_S2,
            speed_max_m_s: 0.5,
            rate_max_rad_s: 20.0,
            range_m: 3.0,
            dropout_fault_s: 0.1,
            rigid_tolerance_m: RIGID_TOLERANCE_M,
            base_fixed: true,
            base_tolerance_m: BASE_TOLERANCE_M,
            resume_s: RESUME_S,
            indicator_bound_m: indicator_bound(0.1e-3),
        }
    }
}

/// The finest distortion indicator reading the guard acts on, m: an indicator is a coarse
/// figure (a real one also moves with the robot's own metal), so even a noise-free one is not
/// read finer than this.
const INDICATOR_FLOOR_M: f64 = 0.25e-3;

/// The indicator's bound for a noise of `noise_m` per axis: 5√3σ (its floor reading is the norm
/// of a 3-vector of that noise, which exceeds 5√3σ with probability ~1e-15), at least
/// [`INDICATOR_FLOOR_M`].
fn indicator_bound(noise_m: f64) -> f64 {
    (K_SIGMA * 3f64.sqrt() * noise_m).max(INDICATOR_FLOOR_M)
}

/// Acceleration bound, m/s². A contact stopping a disk moving at 40 mm/s within 20 ms is
/// 2 m/s²; the catalogue's runs stay below it (docs/methods.md, "Sensor faults").
const ACCEL_MAX_M_S2: f64 = 10.0;

/// Rigid-residual bound, m: above the 0.1–1.9 mm a point load moves a segment's disks off
/// the arc (examples/pinned_beam.rs) and the change of the static distortion's difference
/// between two sensors over a run, below what a metal object near the robot brings.
const RIGID_TOLERANCE_M: f64 = 5e-3;

/// Base-stillness bound, m: the catalogue's base sensors stay within 0.41 mm of where they
/// started under trakSTAR jitter (1.22 mm under the 0.3 mm of `noisy-axode`, hence
/// [`GuardConfig::for_tracker`]'s 8√3·σ for noisier trackers).
const BASE_TOLERANCE_M: f64 = 1.5e-3;

/// Steady time before a fault ends, s: longer than the longest fit window of the catalogue's
/// methods (the default twist fit's 0.6 s), so that no fit spans the fault and a sensor that
/// jumped comes back as a sensor with another static offset (0.25 s let the paper's fit
/// straddle a 5 mm jump: 4 false detections in 102 segment-trials of `sweeps/faults.toml`).
const RESUME_S: f64 = 0.75;

/// Standard deviations of jitter a noise bound allows (per axis, so the norm's bound is this
/// times √3 times the combination's gain).
pub(super) const K_SIGMA: f64 = 5.0;

/// A consistency check's reference is the mean of its first this many values.
pub(super) const REFERENCE_SAMPLES: usize = 8;

/// The mean of a check's first [`REFERENCE_SAMPLES`] values, which it is read against (the
/// static distortion and the robot's own shape stay in it).
#[derive(Debug, Clone, Default)]
pub(super) struct Reference {
    sum: Vec3,
    n: usize,
}

impl Reference {
    /// Takes `x` while the reference is still gathered (`None`); the reference once it is.
    pub(super) fn or_take(&mut self, x: Vec3) -> Option<Vec3> {
        if self.n < REFERENCE_SAMPLES {
            self.sum += x;
            self.n += 1;
            return None;
        }
        Some(self.sum / self.n as f64)
    }
}

/// Gaps longer than this leave nothing to predict from, s.
const MAX_PREDICTION_GAP_S: f64 = 0.5;

/// What a motion fault's cause says of a sensor not trusted again.
const LOST: &str = "its registration is lost: masked to the end";

/// How soon after its last good pose a sensor lost to a motion fault may come back on its
/// course for the fault to be a spike (a few wild readings) and end, s: the next sample at
/// 25 Hz, up to seven at 80 Hz; within the gap the command check judges. A reseated sensor
/// keeps its offset and a slipping disk does not come back, so both stay lost.
pub const SPIKE_RETURN_S: f64 = 0.1;

/// How far the command must have moved a sensor's model since its pose was first reported for
/// a bit-identical repeat of that pose to be stale, m: a hundredth of the millimetres a contact's
/// deviation must reach before any method reads it (4 mm for `pose-residual`, ε_k for `paper`),
/// and far above what rounding moves a noise-free simulated disk that is commanded to move.
pub const STALE_MOVE_M: f64 = 0.1e-3;

/// The same for the model's turn, rad (0.1°).
pub const STALE_TURN_RAD: f64 = 0.1 * std::f64::consts::PI / 180.0;

impl GuardConfig {
    /// The defaults, with a tracker's datasheet figures: its jitter (a noisier tracker widens
    /// the base's bound) and its distortion indicator's noise.
    pub fn for_tracker(preset: &TrackerPreset) -> Self {
        Self {
            jitter_position_m: preset.jitter_position_m,
            jitter_rotation_rad: preset.jitter_rotation_rad,
            base_tolerance_m: BASE_TOLERANCE_M.max(8.0 * 3f64.sqrt() * preset.jitter_position_m),
            indicator_bound_m: indicator_bound(preset.indicator_noise_m),
            ..Self::default()
        }
    }
}

/// One fault the guard found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SensorFault {
    /// The sensors masked for it.
    pub sensors: Vec<usize>,
    /// The segment whose two sensors disagreed (rigid faults).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub segment: Option<usize>,
    /// The first sample it showed in, s.
    pub since_s: f64,
    /// When the guard said so, s.
    pub detected_s: f64,
    /// When the masked sensors were trusted again, s (`None`: not within the stream).
    pub resumed_s: Option<f64>,
    pub cause: String,
}

/// What the guard keeps of one sensor.
#[derive(Debug, Clone, Default)]
struct Track {
    /// Its last two accepted poses, oldest first.
    accepted: Vec<(f64, Iso3)>,
    missing_since_s: Option<f64>,
    /// The open fault (index into the guard's list) and its recovery.
    fault: Option<usize>,
    recovering: Vec<(f64, Iso3)>,
    steady_since_s: Option<f64>,
    /// Its last pose the command check compares with, and the command then.
    last_commanded: Option<Commanded>,
    /// The pose it last reported that differed from the one before, when it first came and
    /// the command then: a pose repeated since is stale once the command has moved it on.
    first_of_pose: Option<Commanded>,
    /// When that pose was first repeated.
    repeated_since_s: Option<f64>,
    /// Its last accepted pose and the command then, kept when a motion fault opens: a spike's
    /// next readings come back to the course from there.
    before_fault: Option<Commanded>,
    /// It has read two different poses under one command: its readings carry noise, so any
    /// repeat of one is stale, moving or not (a frozen sensor at rest, or on a fixed base).
    noisy: bool,
    /// It moved as no disk can, so its fault never ends: reseated, swapped or turned in its
    /// holder, its registration to the robot is lost. Trusted again with its new offset, a
    /// jump of 5–30 mm of a sensor 0.5 s into free motion was a contact to `paper` (5 mm: 3 of
    /// 20 trials, 7 mm 3 of 10), `smd-cusum`, `smd-glr` and `pose-residual`, which read the
    /// poses against the commanded model (docs/methods.md). Re-registering from
    /// the jump was tried and dropped (docs/methods.md, "Sensor faults"): a disk slipping
    /// along a wall under load moves as suddenly, and the guard cannot tell how much of a jump
    /// was the sensor's; so a wall's slip masks its sensor to the end too. Unless it comes back
    /// at once ([`SensorGuard::back_on_course`]): then the fault was a spike.
    lost: bool,
}

/// What the guard keeps of one consistency check (a segment's rigid distance, or the base's
/// stillness).
#[derive(Debug, Clone, Default)]
struct Rigid {
    reference: Reference,
    check: FieldCheck,
}

/// What the guard keeps of a sensor two segments share.
#[derive(Debug, Clone, Default)]
struct SharedSensor {
    creep: Creep,
    check: FieldCheck,
}

/// One check whose cause is a distorted field (a segment's rigid distance, the base's
/// stillness, a shared sensor's creep, the distortion indicators): its open fault, of every
/// mounted sensor, and its recovery.
#[derive(Debug, Clone, Default)]
struct FieldCheck {
    fault: Option<usize>,
    steady_since_s: Option<f64>,
}

/// Which [`FieldCheck`] of the guard.
#[derive(Debug, Clone, Copy)]
enum Field {
    /// Segment idx + 1's rigid distance, or the base's stillness for the last.
    Rigid(usize),
    /// Sensor j + 1's creep.
    Shared(usize),
    Indicator,
}

/// The guard of one stream.
#[derive(Debug, Clone)]
pub struct SensorGuard {
    config: GuardConfig,
    robot: Robot,
    segments: Vec<SegmentSensors>,
    mounted: Vec<bool>,
    tracks: Vec<Track>,
    rigid: Vec<Rigid>,
    indicator: FieldCheck,
    faults: Vec<SensorFault>,
    last_t_s: Option<f64>,
    /// Each segment's free arc, and each sensor slot's mounting offset and its disk's axis in
    /// the sensor's frame.
    arcs: Vec<Option<ConstrainedSegment>>,
    mounts: Vec<Option<(Frame, Vec3)>>,
    /// One per sensor two segments share (sensor j for j = 1..n−1, at j − 1).
    shared: Vec<SharedSensor>,
    /// Each segment's [`ArcFit`] on the sample being checked (kept to reuse its room).
    fits: Vec<Option<ArcFit>>,
}

/// Where a segment's end disk stands off the arc through its sensed orientation.
#[derive(Debug, Clone, Copy)]
struct ArcFit {
    /// The two disks' distance less the arc's chord, m.
    chord_excess_m: f64,
    /// The end disk's position less the arc's end, in the world (tracker) frame, m.
    off_arc_m: Vec3,
}

impl SensorGuard {
    pub fn new(robot: &Robot, config: GuardConfig) -> Self {
        let slots = robot.n_segments() + 1;
        let mounted = (0..slots).map(|id| robot.sensor(id).is_some()).collect();
        Self {
            config,
            robot: robot.clone(),
            segments: (1..=robot.n_segments())
                .map(|k| SegmentSensors::of(robot, k))
                .collect(),
            mounted,
            tracks: vec![Track::default(); slots],
            // One per segment, and the base's.
            rigid: vec![Rigid::default(); robot.n_segments() + 1],
            indicator: FieldCheck::default(),
            faults: Vec::new(),
            last_t_s: None,
            arcs: robot
                .segments
                .iter()
                .map(|seg| ConstrainedSegment::free(seg.length_m).ok())
                .collect(),
            mounts: (0..slots)
                .map(|id| {
                    robot.sensor(id).map(|m| {
                        let axis = m.offset.rotation.inverse() * Vec3::z();
                        (Frame::of(&m.offset), axis)
                    })
                })
                .collect(),
            shared: vec![SharedSensor::default(); robot.n_segments().saturating_sub(1)],
            fits: Vec::new(),
        }
    }

    /// Every fault so far, in the order found.
    pub fn faults(&self) -> &[SensorFault] {
        &self.faults
    }

    /// Checks `sample` (in time order): the sample the methods see (faulty sensors masked)
    /// and the faults that opened (`true`) or closed (`false`)
    /// on it, by index into [`Self::faults`].
    pub fn check(&mut self, sample: &Sample) -> (Sample, Vec<(usize, bool)>) {
        let mut out = sample.clone();
        let changes = self.check_into(sample, &mut out);
        (out, changes)
    }

    /// [`Self::check`] into `out`, whose vectors are reused (a stream's samples all have one
    /// shape, so after the first nothing is allocated).
    pub fn check_into(&mut self, sample: &Sample, out: &mut Sample) -> Vec<(usize, bool)> {
        // Every field, by name, so that a field added to `Sample` cannot be left stale here (the
        // base joints were, until 2026-12-18: a moving base read as a distorted field).
        let Sample {
            t_s,
            psi,
            psi_dot,
            base,
            base_dot,
            sensors,
            indicators,
            load_cells,
        } = sample;
        let t = *t_s;
        out.t_s = t;
        out.psi.clone_from(psi);
        out.psi_dot.clone_from(psi_dot);
        out.base = *base;
        out.base_dot = *base_dot;
        out.sensors.clone_from(sensors);
        out.indicators.clone_from(indicators);
        out.load_cells.clone_from(load_cells);
        let mut changes = Vec::new();
        if !t.is_finite() || self.last_t_s.is_some_and(|last| t <= last) {
            // No time to judge motion by: the methods decide what to do with it.
            return changes;
        }
        self.last_t_s = Some(t);
        for id in 0..self.tracks.len().min(out.sensors.len()) {
            if !self.mounted[id] {
                continue;
            }
            let command = (psi.as_slice(), base);
            out.sensors[id] = self.check_sensor(id, t, sample.sensors[id], command, &mut changes);
        }
        let mut fits = std::mem::take(&mut self.fits);
        fits.clear();
        fits.extend(self.segments.iter().map(|seg| self.arc_fit(seg, out)));
        self.fits = fits;
        for idx in 0..self.rigid.len() {
            self.check_consistency(idx, out, &mut changes);
        }
        for j in 1..=self.shared.len() {
            self.check_creep(j, t, &mut changes);
        }
        self.check_indicators(t, sample, &mut changes);
        let field_faults = self
            .rigid
            .iter()
            .map(|r| r.check.fault)
            .chain(self.shared.iter().map(|c| c.check.fault))
            .chain([self.indicator.fault]);
        for i in field_faults.flatten() {
            for &id in &self.faults[i].sensors {
                if let Some(s) = out.sensors.get_mut(id) {
                    *s = None;
                }
            }
        }
        changes
    }

    /// The intervals segment `k` was not monitored because of a fault, up to `end_s` for one
    /// still open.
    pub fn unmonitored(&self, k: usize, end_s: f64) -> Vec<[f64; 2]> {
        let Some(seg) = self.segments.get(k.wrapping_sub(1)) else {
            return Vec::new();
        };
        let ids: Vec<usize> = [seg.base, seg.end].iter().flatten().map(|m| m.0).collect();
        let mut spans: Vec<[f64; 2]> = self
            .faults
            .iter()
            .filter(|f| f.sensors.iter().any(|s| ids.contains(s)))
            .map(|f| [f.since_s, f.resumed_s.unwrap_or(end_s).max(f.since_s)])
            .collect();
        spans.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let mut merged: Vec<[f64; 2]> = Vec::new();
        for s in spans {
            match merged.last_mut() {
                Some(last) if s[0] <= last[1] => last[1] = last[1].max(s[1]),
                _ => merged.push(s),
            }
        }
        merged
    }

    fn open(&mut self, fault: SensorFault, changes: &mut Vec<(usize, bool)>) -> usize {
        self.faults.push(fault);
        let i = self.faults.len() - 1;
        changes.push((i, true));
        i
    }

    /// Opens a fault of sensor `id` alone, first seen at `since_s`, found at `t_s`.
    fn open_on_sensor(
        &mut self,
        id: usize,
        since_s: f64,
        t_s: f64,
        why: &str,
        changes: &mut Vec<(usize, bool)>,
    ) {
        let i = self.open(
            SensorFault {
                sensors: vec![id],
                segment: None,
                since_s,
                detected_s: t_s,
                resumed_s: None,
                cause: format!("sensor {id}: {why}"),
            },
            changes,
        );
        self.tracks[id].fault = Some(i);
    }

    fn close(&mut self, i: usize, t_s: f64, changes: &mut Vec<(usize, bool)>) {
        self.faults[i].resumed_s = Some(t_s);
        changes.push((i, false));
    }

    /// Where the constant-curvature model puts sensor `id` for the commanded ψ and base, if
    /// ψ is one per segment and the sensor sits on a disk.
    fn model_sensor_pose(&self, id: usize, psi: &[Psi], base: &BaseJoints) -> Option<Frame> {
        if psi.len() != self.arcs.len() {
            return None;
        }
        let (offset, _) = self.mounts.get(id)?.as_ref()?;
        let mut pose = Frame::of(&base.pose());
        for (arc, &p) in self.arcs.iter().zip(psi).take(id) {
            let end = arc.as_ref()?.end_disk(p);
            pose = pose.then(&Frame {
                r: end.r_g_in_b,
                p: end.p_g_in_b,
            });
        }
        Some(pose.then(offset))
    }

    /// How far `pose` is off the course the command gives sensor `id` from `last`: its move
    /// relative to the model's (each in its own body frame, which the tracker's registration
    /// does not change), in position and in bending, beside the model's own move in each.
    /// `None` where the model cannot be worked out.
    fn off_course(
        &self,
        id: usize,
        last: &Commanded,
        pose: &Iso3,
        (psi, base): (&[Psi], &BaseJoints),
    ) -> Option<OffCourse> {
        let moved = last.pose.inverse() * pose;
        let then = self.model_sensor_pose(id, &last.psi, &last.base)?;
        let commanded = then.to(&self.model_sensor_pose(id, psi, base)?);
        let off = commanded.to(&Frame::of(&moved));
        // Bending only: the model's frames carry a torsion convention about the disk's axis
        // that a real disk need not follow (see tip-twist), and the backbone is softest in
        // torsion. (sin θ·n from the skew part: within 1.2 % of θ·n up to 15°, never over it.)
        let axis = self.mounts[id].map_or(Vec3::z(), |(_, axis)| axis);
        let r = off.r;
        let w = 0.5
            * Vec3::new(
                r[(2, 1)] - r[(1, 2)],
                r[(0, 2)] - r[(2, 0)],
                r[(1, 0)] - r[(0, 1)],
            );
        Some(OffCourse {
            off_m: off.p.norm(),
            cmd_m: commanded.p.norm(),
            off_rad: (w - axis * axis.dot(&w)).norm(),
            cmd_rad: so3_log(&commanded.r).norm(),
        })
    }

    /// The jitter of two poses' difference, position and rotation (6√2σ of the datasheet's).
    fn jitter_of_two(&self) -> (f64, f64) {
        let c = &self.config;
        (
            K_NORM * 2f64.sqrt() * c.jitter_position_m,
            K_NORM * 2f64.sqrt() * c.jitter_rotation_rad,
        )
    }

    /// Why `pose` at `t` cannot follow sensor `id`'s last pose under the command that moved
    /// the model between them, if it cannot: a contact holds a disk back, so over one sample
    /// the sensor's move relative to the model's is at most the model's move, plus what
    /// dynamics add and the jitter of two poses.
    fn breaks_command(
        &self,
        id: usize,
        t: f64,
        pose: &Iso3,
        command: (&[Psi], &BaseJoints),
    ) -> Option<String> {
        let c = &self.config;
        let last = self.tracks[id].last_commanded.as_ref()?;
        let dt = t - last.t_s;
        // Over a longer gap the lag between command and disk can change by more than the
        // bound (and a gap that long is a fault of its own).
        if dt > c.dropout_fault_s + 1e-9 || dt <= 0.0 {
            return None;
        }
        let moved = last.pose.inverse() * pose;
        let (jit_m, jit_rad) = self.jitter_of_two();
        // |off| ≤ |moved| + |commanded| for either part, so a sensor that moved less than the
        // allowances cannot break the bound, whatever the model did: the model is worked out
        // only for the few samples that could.
        if moved.translation.vector.norm() <= A_DYN_M + jit_m
            && moved.rotation.angle() <= B_DYN_RAD + jit_rad
        {
            return None;
        }
        let o = self.off_course(id, last, pose, command)?;
        let bound_m = o.cmd_m + A_DYN_M + jit_m;
        if o.off_m > bound_m {
            return Some(format!(
                "moved {:.2} mm off the commanded motion in {:.1} ms (bound {:.2} mm)",
                o.off_m * 1e3,
                dt * 1e3,
                bound_m * 1e3
            ));
        }
        let bound_rad = o.cmd_rad + B_DYN_RAD + jit_rad;
        (o.off_rad > bound_rad).then(|| {
            format!(
                "turned {:.2}° off the commanded motion in {:.1} ms (bound {:.2}°)",
                o.off_rad.to_degrees(),
                dt * 1e3,
                bound_rad.to_degrees()
            )
        })
    }

    /// Whether sensor `id`, lost to a motion fault at most [`SPIKE_RETURN_S`] ago, is back on
    /// the course the command gives it from its last pose before the fault, within what
    /// dynamics and the jitter allow over one sample: the fault was one wild reading (a
    /// spike), not a sensor that moved in its holder, whose offset stays.
    fn back_on_course(
        &self,
        id: usize,
        t: f64,
        pose: &Iso3,
        command: (&[Psi], &BaseJoints),
    ) -> bool {
        let Some(before) = self.tracks[id].before_fault.as_ref() else {
            return false;
        };
        if t - before.t_s > SPIKE_RETURN_S + 1e-9 {
            return false;
        }
        let (jit_m, jit_rad) = self.jitter_of_two();
        self.off_course(id, before, pose, command)
            .is_some_and(|o| o.off_m <= A_DYN_M + jit_m && o.off_rad <= B_DYN_RAD + jit_rad)
    }

    /// Sensor `id` gave no new sample at `t` (`what`), silent since `first_s` unless it was
    /// already: the methods see a dropout, and a silence of [`GuardConfig::dropout_fault_s`]
    /// is a fault.
    fn missing(
        &mut self,
        id: usize,
        first_s: f64,
        t: f64,
        what: &str,
        changes: &mut Vec<(usize, bool)>,
    ) {
        let c = self.config;
        let track = &mut self.tracks[id];
        let since = *track.missing_since_s.get_or_insert(first_s);
        track.steady_since_s = None;
        track.recovering.clear();
        if track.fault.is_none() && t - since >= c.dropout_fault_s - 1e-9 {
            let why = format!("{what} for {:.3} s", t - since);
            self.open_on_sensor(id, since, t, &why, changes);
        }
    }

    /// Whether `pose` at `t` repeats, to the bit, the pose sensor `id` first reported, and
    /// either the sensor is known to be noisy or the command has since moved its model by more
    /// than [`STALE_MOVE_M`] or [`STALE_TURN_RAD`]. A new pose becomes the one later samples are
    /// compared with; one that came under the same command as the last is the sensor's noise.
    fn is_stale(
        &mut self,
        id: usize,
        t: f64,
        pose: &Iso3,
        (psi, base): (&[Psi], &BaseJoints),
    ) -> bool {
        let repeated = self.tracks[id]
            .first_of_pose
            .as_ref()
            .is_some_and(|first| first.pose == *pose);
        if !repeated {
            let track = &mut self.tracks[id];
            track.repeated_since_s = None;
            // Its model depends on the base and the segments below it only.
            track.noisy |= track
                .first_of_pose
                .as_ref()
                .is_some_and(|first| first.base == *base && first.psi.get(..id) == psi.get(..id));
            Commanded::record(&mut track.first_of_pose, t, *pose, (psi, base));
            return false;
        }
        self.tracks[id].repeated_since_s.get_or_insert(t);
        if self.tracks[id].noisy {
            return true;
        }
        let first = self.tracks[id].first_of_pose.as_ref().expect("repeated");
        self.off_course(id, first, pose, (psi, base))
            .is_some_and(|o| o.cmd_m > STALE_MOVE_M || o.cmd_rad > STALE_TURN_RAD)
    }

    fn check_sensor(
        &mut self,
        id: usize,
        t: f64,
        measured: Option<Iso3>,
        command: (&[Psi], &BaseJoints),
        changes: &mut Vec<(usize, bool)>,
    ) -> Option<Iso3> {
        let c = self.config;
        let Some(pose) = measured else {
            self.missing(id, t, t, "no samples", changes);
            return None;
        };
        if self.is_stale(id, t, &pose, command) {
            // Silent from its first repeat: the samples before the command moved on were
            // passed on as a robot at rest.
            let since = self.tracks[id].repeated_since_s.unwrap_or(t);
            let what = "the same pose to the bit (a frozen sensor)";
            self.missing(id, since, t, what, changes);
            return None;
        }
        self.tracks[id].missing_since_s = None;
        if let Some(why) = invalid(&pose, c.range_m) {
            let track = &mut self.tracks[id];
            track.steady_since_s = None;
            track.recovering.clear();
            if track.fault.is_none() {
                self.open_on_sensor(id, t, t, &why, changes);
            }
            return None;
        }
        let off_command = self.breaks_command(id, t, &pose, command);
        let track = &mut self.tracks[id];
        // What a fault opening on this sample keeps of the last good one (a clone only then).
        let motion = match track.fault {
            None => breaks_motion(&c, &track.accepted, t, &pose).or(off_command.clone()),
            Some(_) => None,
        };
        if motion.is_some() {
            track.before_fault = track.last_commanded.clone();
        }
        Commanded::record(&mut track.last_commanded, t, pose, command);
        let Some(i) = track.fault else {
            return match motion {
                None => {
                    push2(&mut track.accepted, (t, pose));
                    Some(pose)
                }
                Some(why) => {
                    // `Track::lost`: not trusted again.
                    let why = format!("{why}; {LOST}");
                    self.open_on_sensor(id, t, t, &why, changes);
                    let track = &mut self.tracks[id];
                    track.lost = true;
                    track.recovering = vec![(t, pose)];
                    track.steady_since_s = None;
                    None
                }
            };
        };
        if track.lost {
            if !self.back_on_course(id, t, &pose, command) {
                return None;
            }
            // A spike: trusted again after the steady stretch, from here.
            let track = &mut self.tracks[id];
            track.lost = false;
            track.before_fault = None;
            track.recovering = vec![(t, pose)];
            track.steady_since_s = None;
            let cause = &mut self.faults[i].cause;
            *cause = cause.replace(LOST, "back on its course at once: a spike");
            return None;
        }
        // Trusted again after a steady stretch.
        let steady =
            breaks_motion(&c, &track.recovering, t, &pose).is_none() && off_command.is_none();
        push2(&mut track.recovering, (t, pose));
        if !steady || track.recovering.len() < 2 {
            track.steady_since_s = None;
            if track.recovering.len() == 2 {
                track.steady_since_s = Some(t);
            }
            return None;
        }
        let since = *track.steady_since_s.get_or_insert(t);
        if t - since >= c.resume_s - 1e-9 {
            track.accepted = std::mem::take(&mut track.recovering);
            track.fault = None;
            track.steady_since_s = None;
            self.close(i, t, changes);
            return Some(pose);
        }
        None
    }

    /// Consistency check `idx` (segment `idx + 1`'s rigid distance, or the base's stillness
    /// for the last) on the sample as masked so far. Either breaks under a distortion of the
    /// field, which reaches every sensor near its source: all sensors are masked.
    fn check_consistency(&mut self, idx: usize, out: &Sample, changes: &mut Vec<(usize, bool)>) {
        let base = idx == self.segments.len();
        let residual = if base {
            self.base_position(out)
        } else {
            self.fits[idx].map(|f| Vec3::new(f.chord_excess_m, 0.0, 0.0))
        };
        let Some(residual) = residual else {
            return;
        };
        let c = self.config;
        let tolerance = if base {
            c.base_tolerance_m
        } else {
            c.rigid_tolerance_m
        };
        let t = out.t_s;
        let r = &mut self.rigid[idx];
        let Some(reference) = r.reference.or_take(residual) else {
            return;
        };
        let change = (residual - reference).norm();
        let on_base = self.robot.base.is_some();
        let cause = || {
            if base {
                format!(
                    "the base sensor moved {:.2} mm {} (bound {:.2} mm): a distorted field",
                    change * 1e3,
                    if on_base {
                        "off its commanded motion"
                    } else {
                        "on a fixed base"
                    },
                    tolerance * 1e3
                )
            } else {
                format!(
                    "segment {}: its sensors are {:.2} mm off one inextensible backbone's \
                     distance (bound {:.2} mm): a distorted field",
                    idx + 1,
                    change * 1e3,
                    tolerance * 1e3
                )
            }
        };
        let segment = (!base).then_some(idx + 1);
        let (trips, quiet) = (change > tolerance, change <= 0.5 * tolerance);
        self.judge_field(
            Field::Rigid(idx),
            t,
            (trips, quiet),
            segment,
            cause,
            changes,
        );
    }

    /// The tracker's distortion indicators of the mounted sensors: one over the bound is a
    /// distorted field, which reaches every sensor near its source, so all are masked; the
    /// fault ends once every indicator has stayed under half the bound for
    /// [`GuardConfig::resume_s`].
    fn check_indicators(&mut self, t: f64, sample: &Sample, changes: &mut Vec<(usize, bool)>) {
        let bound = self.config.indicator_bound_m;
        let highest = sample
            .indicators
            .iter()
            .enumerate()
            .filter(|(id, _)| self.mounted.get(*id).copied().unwrap_or(false))
            .filter_map(|(id, q)| q.filter(|q| q.is_finite()).map(|q| (id, q)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let Some((id, q)) = highest else {
            return;
        };
        let cause = || {
            format!(
                "sensor {id}: the tracker's distortion indicator reads {:.2} mm (bound {:.2} \
                 mm): a distorted field",
                q * 1e3,
                bound * 1e3
            )
        };
        let (trips, quiet) = (q > bound, q <= 0.5 * bound);
        self.judge_field(Field::Indicator, t, (trips, quiet), None, cause, changes);
    }

    /// The segment's end disk against the arc through its sensed orientation; `None` unless
    /// both disks were measured (segment 1 without a base sensor takes the commanded base).
    fn arc_fit(&self, seg: &SegmentSensors, sample: &Sample) -> Option<ArcFit> {
        seg.end?;
        let (base, rel) = seg.relative(sample)?;
        let sensed = psi_from_end_disk(&rel.r_g_in_b).or_delta(0.0);
        // The arc's end-disk position alone (`end_disk_in_base`'s translation, without the
        // iterative fit of its rotation to a quaternion, which was an eighth of a pipeline's
        // time).
        let arc = self.arcs[seg.segment - 1].as_ref()?.end_disk(sensed);
        Some(ArcFit {
            chord_excess_m: rel.p_g_in_b.norm() - arc.p_g_in_b.norm(),
            off_arc_m: base.rotation * (rel.p_g_in_b - arc.p_g_in_b),
        })
    }

    /// The creep check of sensor `j`, shared by segments j and j + 1 (`creep.rs`): the two
    /// segments' ends moving off their arcs equally and oppositely is the shared sensor moving
    /// on its disk, or the field at it distorted; as that reaches every sensor near it, all
    /// are masked. It ends once the shared part has stayed under half the bound for
    /// [`GuardConfig::resume_s`].
    fn check_creep(&mut self, j: usize, t: f64, changes: &mut Vec<(usize, bool)>) {
        let (Some(u), Some(v)) = (self.fits[j - 1], self.fits[j]) else {
            return;
        };
        let c = self.config;
        let Some(reading) = self.shared[j - 1].creep.push(t, u.off_arc_m, v.off_arc_m) else {
            return;
        };
        let length_m = self.robot.segments[j - 1]
            .length_m
            .max(self.robot.segments[j].length_m);
        let bound = creep_bound(
            self.robot.guard.creep_bound_m,
            c.jitter_position_m,
            c.jitter_rotation_rad,
            length_m,
            reading.n_window,
        );
        let cause = || {
            format!(
                "sensor {j}: segments {j} and {} moved {:.2} mm off their arcs equally and \
                 oppositely (bound {:.2} mm; {:.2} mm not opposite): it slid on its disk, or the \
                 field at it is distorted",
                j + 1,
                reading.e_m * 1e3,
                bound * 1e3,
                reading.s_m * 1e3
            )
        };
        let (trips, quiet) = (reading.slid(bound), reading.e_m <= 0.5 * bound);
        self.judge_field(
            Field::Shared(j - 1),
            t,
            (trips, quiet),
            None,
            cause,
            changes,
        );
    }

    fn field_mut(&mut self, field: Field) -> &mut FieldCheck {
        match field {
            Field::Rigid(idx) => &mut self.rigid[idx].check,
            Field::Shared(i) => &mut self.shared[i].check,
            Field::Indicator => &mut self.indicator,
        }
    }

    /// One sample of a field check at `t`: `trips`, its measure is over its bound, `quiet`,
    /// under half of it. Tripping opens a fault of every mounted sensor (a distorted field
    /// reaches every sensor near its source), which ends once the check has stayed quiet for
    /// [`GuardConfig::resume_s`].
    fn judge_field(
        &mut self,
        field: Field,
        t: f64,
        (trips, quiet): (bool, bool),
        segment: Option<usize>,
        cause: impl FnOnce() -> String,
        changes: &mut Vec<(usize, bool)>,
    ) {
        let resume_s = self.config.resume_s;
        let check = self.field_mut(field);
        match check.fault {
            None if trips => {
                let sensors = (0..self.mounted.len())
                    .filter(|&i| self.mounted[i])
                    .collect();
                let fault = SensorFault {
                    sensors,
                    segment,
                    since_s: t,
                    detected_s: t,
                    resumed_s: None,
                    cause: cause(),
                };
                let i = self.open(fault, changes);
                self.field_mut(field).fault = Some(i);
            }
            Some(i) => {
                if !quiet {
                    check.steady_since_s = None;
                    return;
                }
                let since = *check.steady_since_s.get_or_insert(t);
                if t - since >= resume_s - 1e-9 {
                    *check = FieldCheck::default();
                    self.close(i, t, changes);
                }
            }
            None => {}
        }
    }

    /// The base sensor's position, when the check is on and the sensor measured: on a fixed
    /// base the position itself, on an actuated base (`[base]`: insertion, roll) its distance
    /// from where the commanded base motion puts it, Tz(d)·Rz(φ)·offset. Either stays put
    /// unless the field is distorted (or the base slips against its command).
    fn base_position(&self, sample: &Sample) -> Option<Vec3> {
        if !self.config.base_fixed || !self.mounted.first().copied().unwrap_or(false) {
            return None;
        }
        let p = sample
            .sensors
            .first()
            .copied()
            .flatten()?
            .translation
            .vector;
        if self.robot.base.is_none() {
            return Some(p);
        }
        let offset = self.robot.sensor(0).map_or(Iso3::identity(), |m| m.offset);
        Some(p - (sample.base.pose() * offset).translation.vector)
    }
}

/// Why a pose is not a measurement, if it is not.
fn invalid(pose: &Iso3, range_m: f64) -> Option<String> {
    let p = pose.translation.vector;
    let q = pose.rotation.into_inner();
    if !(p.iter().all(|x| x.is_finite()) && q.coords.iter().all(|x| x.is_finite())) {
        return Some("a non-finite pose".into());
    }
    if (q.norm() - 1.0).abs() > 1e-6 {
        return Some(format!(
            "a quaternion of norm {:.6}, not a rotation",
            q.norm()
        ));
    }
    if p.norm() > range_m {
        return Some(format!(
            "a position {:.3} m from the tracker, beyond its range ({range_m} m)",
            p.norm()
        ));
    }
    None
}

/// The bound on a position's departure from the constant-velocity prediction `dt` after the
/// last accepted pose, which came `dt1` after the one before it: the acceleration's reach
/// plus the jitter of three positions combined with gains 1, 1 + ρ and ρ (ρ = dt / dt1).
fn position_bound(c: &GuardConfig, dt: f64, dt1: f64) -> f64 {
    let rho = dt / dt1;
    let gain = (1.0 + (1.0 + rho).powi(2) + rho * rho).sqrt();
    0.5 * c.accel_max_m_s2 * dt * (dt + dt1) + K_SIGMA * c.jitter_position_m * 3f64.sqrt() * gain
}

/// The bound on a rotation `dt` after the last accepted one.
fn rotation_bound(c: &GuardConfig, dt: f64) -> f64 {
    c.rate_max_rad_s * dt + K_SIGMA * c.jitter_rotation_rad * 6f64.sqrt()
}

/// Why `pose` at `t` cannot follow the accepted poses `track` (oldest first), if it cannot.
fn breaks_motion(c: &GuardConfig, track: &[(f64, Iso3)], t: f64, pose: &Iso3) -> Option<String> {
    let (t_last, last) = *track.last()?;
    let dt = t - t_last;
    if dt > MAX_PREDICTION_GAP_S || dt <= 0.0 {
        return None;
    }
    let turned = last.rotation.angle_to(&pose.rotation);
    if turned > rotation_bound(c, dt) {
        return Some(format!(
            "turned {:.2}° in {:.1} ms, beyond {:.1} rad/s",
            turned.to_degrees(),
            dt * 1e3,
            c.rate_max_rad_s
        ));
    }
    let p = pose.translation.vector;
    let (miss, bound) = match track {
        [(t0, first), _] if t_last - t0 <= MAX_PREDICTION_GAP_S => {
            let dt1 = t_last - t0;
            let v = (last.translation.vector - first.translation.vector) / dt1;
            let predicted = last.translation.vector + v * dt;
            ((p - predicted).norm(), position_bound(c, dt, dt1))
        }
        _ => (
            (p - last.translation.vector).norm(),
            c.speed_max_m_s * dt + K_SIGMA * c.jitter_position_m * 6f64.sqrt(),
        ),
    };
    (miss > bound).then(|| {
        format!(
            "moved {:.2} mm off its course in {:.1} ms (bound {:.2} mm)",
            miss * 1e3,
            dt * 1e3,
            bound * 1e3
        )
    })
}

/// Norm bound on a 3-vector of independent normals of unit variance: exceeded with
/// probability ~6e-8 (the χ distribution with 3 degrees of freedom).
const K_NORM: f64 = 6.0;

/// How far a disk may move beyond its commanded move within one sample (springing back from
/// an impact, a lagging disk catching up), m: twice the largest excess in fault-free runs of
/// the catalogue (seeds 101..103 at 0.5, 1 and 2×: 0.48 mm, bajo2012's disks rebounding from
/// their obstacles at 80 Hz; DESectBot's closed loops 0.19 mm at 25 Hz), outside
/// `kastner-wall-x`'s slip at 2×, which the motion check already reports.
const A_DYN_M: f64 = 1.0e-3;

/// How far a disk may bend beyond its commanded bend within one sample, rad. It stops a sensor
/// turned in its holder; a reseated sensor's jump is told by its position. The fault-free runs
/// of the same seeds bend at most 1.2° beyond their command (`kastner-wall-x`'s slips 2.7°);
/// a bound near that would catch few more jumps and mask more slips (docs/methods.md,
/// "Sensor faults").
const B_DYN_RAD: f64 = 9.0 * std::f64::consts::PI / 180.0;

/// [`SensorGuard::off_course`]'s measures, m and rad.
#[derive(Debug, Clone, Copy)]
struct OffCourse {
    off_m: f64,
    cmd_m: f64,
    off_rad: f64,
    cmd_rad: f64,
}

/// A sensor's last pose the command check compares with, and the command at it.
#[derive(Debug, Clone)]
struct Commanded {
    t_s: f64,
    pose: Iso3,
    psi: Vec<Psi>,
    base: BaseJoints,
}

impl Commanded {
    /// Puts `pose` at `t` under `command` in `slot`, in place: a stream's commands all have one
    /// length, so after the first nothing is allocated.
    fn record(slot: &mut Option<Self>, t: f64, pose: Iso3, (psi, base): (&[Psi], &BaseJoints)) {
        let c = slot.get_or_insert_with(|| Self {
            t_s: t,
            pose,
            psi: Vec::new(),
            base: *base,
        });
        c.t_s = t;
        c.pose = pose;
        c.psi.clear();
        c.psi.extend_from_slice(psi);
        c.base = *base;
    }
}

/// A rigid pose as a rotation matrix and a translation, as the constant-curvature model gives
/// it: fitting each of its rotations to a quaternion (what an `Iso3` needs) cost the guard
/// more than all its other checks together.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Frame {
    r: Mat3,
    p: Vec3,
}

impl Frame {
    fn of(pose: &Iso3) -> Self {
        Self {
            r: pose.rotation.to_rotation_matrix().into_inner(),
            p: pose.translation.vector,
        }
    }

    /// `self · other`.
    fn then(&self, other: &Frame) -> Frame {
        Frame {
            r: self.r * other.r,
            p: self.p + self.r * other.p,
        }
    }

    /// `self⁻¹ · other`: `other` in this frame.
    fn to(&self, other: &Frame) -> Frame {
        let rt = self.r.transpose();
        Frame {
            r: rt * other.r,
            p: rt * (other.p - self.p),
        }
    }
}

/// Keeps the last two.
fn push2(track: &mut Vec<(f64, Iso3)>, item: (f64, Iso3)) {
    if track.len() == 2 {
        track.remove(0);
    }
    track.push(item);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::end_disks_in_world;
    use crate::math::THETA_0;
    use crate::sample::{Psi, PsiDot};

    const DT_S: f64 = 1.0 / 80.0;

    fn robot() -> Robot {
        Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap()
    }

    /// The robot bending smoothly at 10°/s per segment, its sensors where the arcs put them.
    fn sample(robot: &Robot, i: usize) -> Sample {
        sample_bending(robot, i as f64 * DT_S, 10.0)
    }

    /// The robot at `t_s` bending at `deg_s` per segment, its sensors where the arcs put them.
    fn sample_bending(robot: &Robot, t_s: f64, deg_s: f64) -> Sample {
        let psi: Vec<Psi> = (0..robot.n_segments())
            .map(|k| Psi {
                theta_l: THETA_0 - (deg_s * t_s).to_radians(),
                delta: 0.3 * k as f64,
            })
            .collect();
        let ends = end_disks_in_world(robot, &psi);
        let sensors = (0..=robot.n_segments())
            .map(|id| {
                let disk = if id == 0 {
                    Iso3::identity()
                } else {
                    ends[id - 1]
                };
                robot.sensor(id).map(|m| disk * m.offset)
            })
            .collect();
        Sample {
            t_s,
            psi_dot: vec![PsiDot::default(); psi.len()],
            psi,
            base: Default::default(),
            base_dot: Default::default(),
            sensors,
            indicators: Vec::new(),
            load_cells: Vec::new(),
        }
    }

    /// Runs `n` samples through a guard, `fault` changing each before it; the guard's faults
    /// and, per sample, which sensors it masked.
    fn run(n: usize, fault: impl Fn(usize, &mut Sample)) -> (Vec<SensorFault>, Vec<Vec<usize>>) {
        let robot = robot();
        let mut guard = SensorGuard::new(&robot, GuardConfig::default());
        let mut masked = Vec::new();
        for i in 0..n {
            let mut s = sample(&robot, i);
            fault(i, &mut s);
            let (out, _) = guard.check(&s);
            masked.push(
                (0..out.sensors.len())
                    .filter(|&id| s.sensors[id].is_some() && out.sensors[id].is_none())
                    .collect(),
            );
            if out
                .sensors
                .iter()
                .zip(&s.sensors)
                .all(|(o, s)| o.is_some() == s.is_some())
            {
                assert_eq!(out, s, "an unmasked sample passes unchanged");
            }
        }
        (guard.faults().to_vec(), masked)
    }

    #[test]
    fn a_frozen_sensor_is_silent_from_its_first_repeat_and_a_still_one_is_not() {
        // Sensor 2 repeats its pose of sample 100 to the bit for 60 samples while the command
        // bends on at 10°/s: stale from its first repeat, a fault 0.1 s of silence later, and
        // trusted again after the steady stretch once it moves.
        let robot = robot();
        let frozen = sample(&robot, 100).sensors[2];
        let (faults, masked) = run(300, |i, s| {
            if (100..160).contains(&i) {
                s.sensors[2] = frozen;
            }
        });
        assert_eq!(faults.len(), 1, "{faults:?}");
        let f = &faults[0];
        assert_eq!(f.sensors, [2]);
        assert!(f.cause.contains("the same pose to the bit"), "{}", f.cause);
        assert!((f.since_s - 101.0 * DT_S).abs() < 1e-9, "{}", f.since_s);
        assert!(f.resumed_s.is_some_and(|r| r > 160.0 * DT_S), "{f:?}");
        assert!(masked[100].is_empty() && masked[101] == [2] && masked[159] == [2]);
        // The robot at rest: every sensor repeats its pose, none is stale (the base sensor, on
        // a fixed base, repeats throughout the moving run above too).
        let mut guard = SensorGuard::new(&robot, GuardConfig::default());
        let still = sample(&robot, 40);
        for i in 0..100 {
            let s = Sample {
                t_s: i as f64 * DT_S,
                ..still.clone()
            };
            let (out, _) = guard.check(&s);
            assert_eq!(out.sensors, s.sensors, "sample {i}");
        }
        assert!(guard.faults().is_empty(), "{:?}", guard.faults());
        // A noisy sensor at rest (the base's, on a fixed base) repeats no reading: once one
        // repeats for 0.1 s it is frozen.
        let mut guard = SensorGuard::new(&robot, GuardConfig::default());
        for i in 0..100 {
            let mut s = sample(&robot, i);
            let p = s.sensors[0].as_mut().unwrap();
            p.translation.vector.y += 1e-5 * (i.min(50) % 7) as f64;
            guard.check(&s);
        }
        let f = guard.faults();
        assert_eq!(f.len(), 1, "{f:?}");
        assert_eq!(f[0].sensors, [0]);
        assert!(
            (f[0].since_s - 51.0 * DT_S).abs() < 1e-9,
            "{}",
            f[0].since_s
        );
    }

    #[test]
    fn a_spike_ends_once_the_sensor_is_back_on_its_course_and_a_jump_does_not() {
        // One reading 5 mm off (a spike), then back: found, masked for the steady stretch,
        // trusted again. The same 5 mm kept (a reseated sensor): lost to the end.
        let kick = |i: usize, s: &mut Sample, from: usize, to: usize| {
            if (from..to).contains(&i) {
                let p = s.sensors[2].as_mut().unwrap();
                p.translation.vector += Vec3::new(3.0, 4.0, 0.0) * 1e-3;
            }
        };
        let (faults, masked) = run(300, |i, s| kick(i, s, 100, 101));
        assert_eq!(faults.len(), 1, "{faults:?}");
        let f = &faults[0];
        assert!(f.cause.contains("a spike"), "{}", f.cause);
        assert!(!f.cause.contains("masked to the end"), "{}", f.cause);
        let resumed = f.resumed_s.expect("a spike ends");
        let back_s = 101.0 * DT_S + RESUME_S;
        assert!(
            (back_s - 1e-9..back_s + 2.0 * DT_S).contains(&resumed),
            "{resumed}"
        );
        assert!(masked[99].is_empty() && masked[100] == [2] && masked[299].is_empty());
        // Three wild readings are a spike too; a kept offset is not.
        let (faults, _) = run(300, |i, s| kick(i, s, 100, 103));
        assert!(faults[0].resumed_s.is_some() && faults[0].cause.contains("a spike"));
        let (faults, _) = run(300, |i, s| kick(i, s, 100, 300));
        assert_eq!(faults[0].resumed_s, None);
        assert!(
            faults[0].cause.contains("masked to the end"),
            "{}",
            faults[0].cause
        );
    }

    #[test]
    fn smooth_motion_raises_nothing() {
        let (faults, masked) = run(400, |_, _| {});
        assert!(faults.is_empty(), "{faults:?}");
        assert!(masked.iter().all(Vec::is_empty));
    }

    #[test]
    fn a_nan_stretch_is_masked_and_resumes_after_the_steady_time() {
        let (faults, masked) = run(200, |i, s| {
            if (80..90).contains(&i) {
                s.sensors[2].as_mut().unwrap().translation.vector.x = f64::NAN;
            }
        });
        assert_eq!(faults.len(), 1, "{faults:?}");
        let f = &faults[0];
        assert_eq!((f.sensors.as_slice(), f.since_s), (&[2][..], 80.0 * DT_S));
        assert!(f.cause.contains("non-finite"), "{}", f.cause);
        // Steady again from sample 90: two samples give a course, then RESUME_S.
        let resumed = f.resumed_s.unwrap();
        assert!(
            (resumed - (91.0 * DT_S + RESUME_S)).abs() < 1e-9,
            "{resumed}"
        );
        assert!(masked[85] == [2] && masked[140] == [2] && masked[170].is_empty());
    }

    #[test]
    fn a_jump_is_a_motion_fault_and_the_sensor_is_not_trusted_again() {
        let (faults, _) = run(300, |i, s| {
            if i >= 100 {
                s.sensors[3].as_mut().unwrap().translation.vector.y += 5e-3;
            }
        });
        assert_eq!(faults.len(), 1, "{faults:?}");
        assert_eq!(faults[0].since_s, 100.0 * DT_S);
        assert!(
            faults[0].cause.contains("off its course"),
            "{}",
            faults[0].cause
        );
        // Its offset stays, its registration is lost: masked to the end.
        assert!(faults[0].cause.contains("registration is lost"));
        assert_eq!(faults[0].resumed_s, None);
    }

    /// At 25 Hz (DESectBot's Aurora) a reseated sensor's 5 mm is inside what the motion check
    /// allows for an impact (its acceleration's reach alone is 16 mm), but not inside what the
    /// command allows: the disk moved 5 mm more than commanded within one sample. A robot that
    /// stops short of its command (held back, as by a contact) is no fault.
    #[test]
    fn a_jump_at_25_hz_is_off_the_commanded_motion_and_falling_behind_is_not() {
        let robot = robot();
        let dt_s = 1.0 / 25.0;
        let c = GuardConfig::for_tracker(&TrackerPreset::aurora());
        assert!(position_bound(&c, dt_s, dt_s) > 5e-3);
        let guarded = |change: &dyn Fn(usize, &mut Sample)| {
            let mut guard = SensorGuard::new(&robot, c);
            for i in 0..150 {
                let mut s = sample_bending(&robot, i as f64 * dt_s, 10.0);
                change(i, &mut s);
                guard.check(&s);
            }
            guard.faults().to_vec()
        };
        assert!(guarded(&|_, _| {}).is_empty());
        let jumped = guarded(&|i, s| {
            if i >= 60 {
                let p = s.sensors[3].as_mut().unwrap();
                p.translation.vector += Vec3::new(3.0, -4.0, 0.0) * 1e-3;
            }
        });
        assert_eq!(jumped.len(), 1, "{jumped:?}");
        assert_eq!(jumped[0].since_s, 60.0 * dt_s);
        assert!(
            jumped[0].cause.contains("off the commanded motion"),
            "{}",
            jumped[0].cause
        );
        assert_eq!(
            jumped[0].resumed_s, None,
            "its offset stays: not trusted again"
        );
        // Every sensor stops where it was at sample 60 while the command goes on, each reading
        // carrying the tracker's jitter (a micrometre here: a stopped disk read to the bit is
        // a frozen sensor, `a_frozen_sensor_is_silent_from_its_first_repeat_…`).
        let stopped = guarded(&|i, s| {
            if i >= 60 {
                let held = sample_bending(&robot, 60.0 * dt_s, 10.0);
                s.sensors = held.sensors;
                let jitter = if i % 2 == 0 { 1e-6 } else { -1e-6 };
                for p in s.sensors.iter_mut().flatten() {
                    p.translation.vector.x += jitter;
                }
            }
        });
        assert!(stopped.is_empty(), "{stopped:?}");
        // Fast enough that the model's every move is over the allowances (the check then
        // works the model out): following it is still no fault.
        let mut guard = SensorGuard::new(&robot, c);
        for i in 0..50 {
            guard.check(&sample_bending(&robot, i as f64 * dt_s, 60.0));
        }
        assert!(guard.faults().is_empty(), "{:?}", guard.faults());
    }

    #[test]
    fn a_silent_sensor_is_at_fault_from_its_first_missing_sample() {
        let (faults, _) = run(200, |i, s| {
            if (50..100).contains(&i) {
                s.sensors[1] = None;
            }
        });
        assert_eq!(faults.len(), 1, "{faults:?}");
        assert_eq!(faults[0].since_s, 50.0 * DT_S);
        assert_eq!(faults[0].detected_s, 58.0 * DT_S, "0.1 s of silence");
        // A lone dropout is not a fault.
        let (faults, _) = run(200, |i, s| {
            if i % 7 == 0 {
                s.sensors[1] = None;
            }
        });
        assert!(faults.is_empty(), "{faults:?}");
    }

    #[test]
    fn a_slowly_growing_distortion_breaks_the_backbone_and_masks_every_sensor() {
        // One sensor drifts along its segment's chord at 5 mm/s: smooth enough for the motion
        // check, not for one inextensible backbone.
        let robot = robot();
        let (faults, masked) = run(400, |i, s| {
            let t = i as f64 * DT_S;
            if t > 1.0 {
                let chord = s.sensors[3].unwrap().translation.vector
                    - s.sensors[2].unwrap().translation.vector;
                s.sensors[3].as_mut().unwrap().translation.vector +=
                    chord.normalize() * 5e-3 * (t - 1.0);
            }
        });
        assert_eq!(faults.len(), 1, "{faults:?}");
        let f = &faults[0];
        assert_eq!(f.segment, Some(3));
        assert!(
            (f.since_s - 2.0).abs() < 0.05,
            "5 mm after 1 s: {}",
            f.since_s
        );
        assert_eq!(f.resumed_s, None);
        let all: Vec<usize> = robot.sensors.iter().map(|m| m.id).collect();
        assert_eq!(masked.last().unwrap(), &all);
    }

    /// Slides sensor `id` (and, with `carried`, every sensor distal to it by the same world
    /// vector, as a contact deflecting its disk would carry them) along its disk's x axis at
    /// 2.5 mm/s from 1 s, for 2 s.
    fn slide(id: usize, carried: bool) -> (Vec<SensorFault>, Vec<Vec<usize>>) {
        run(240, |i, s| {
            let t = i as f64 * DT_S;
            let d = 2.5e-3 * (t - 1.0).max(0.0);
            let shift = s.sensors[id].unwrap().rotation * Vec3::new(d, 0.0, 0.0);
            let last = if carried { s.sensors.len() - 1 } else { id };
            for p in s.sensors[id..=last].iter_mut().flatten() {
                p.translation.vector += shift;
            }
        })
    }

    #[test]
    fn a_sensor_sliding_on_its_disk_is_found_at_a_millimetre_and_a_deflected_disk_is_not() {
        let robot = robot();
        let all: Vec<usize> = robot.sensors.iter().map(|m| m.id).collect();
        for id in [1, 2] {
            let (faults, masked) = slide(id, false);
            assert_eq!(faults.len(), 1, "{faults:?}");
            let f = &faults[0];
            assert!(f.cause.starts_with(&format!("sensor {id}:")), "{}", f.cause);
            assert!(f.cause.contains("equally and oppositely"), "{}", f.cause);
            // 1 mm (the floor) at 1.4 s, plus half the 0.1 s window's lag.
            assert!(
                f.since_s > 1.4 && f.since_s < 1.5,
                "{id}: found at {}",
                f.since_s
            );
            assert_eq!(f.resumed_s, None, "it stays off its disk");
            assert_eq!(masked.last().unwrap(), &all);
        }
        // The same motion carried by every distal disk moves only segment `id` off its arc:
        // what a contact on it does. No fault of any kind.
        for id in [1, 2] {
            let (faults, _) = slide(id, true);
            assert!(faults.is_empty(), "{id}: {faults:?}");
        }
    }

    #[test]
    fn a_distortion_indicator_over_its_bound_masks_every_sensor_until_it_settles() {
        // The field distorts sensor 2 without any kinematic sign (its pose is left alone): the
        // indicator alone tells. It rises over 0.5 s, stays 0.4 s, then falls back to its floor.
        let robot = robot();
        let bound = GuardConfig::default().indicator_bound_m;
        let reading = |t: f64| {
            let ramp = ((t - 1.0) / 0.5).clamp(0.0, 1.0) - ((t - 1.9) / 0.5).clamp(0.0, 1.0);
            0.1e-3 + 2.0 * bound * ramp
        };
        let (faults, masked) = run(400, |i, s| {
            s.indicators = vec![Some(0.1e-3); s.sensors.len()];
            s.indicators[2] = Some(reading(i as f64 * DT_S));
        });
        assert_eq!(faults.len(), 1, "{faults:?}");
        let f = &faults[0];
        // Over the bound from the first sample past 1 + 0.5·(bound − floor)/(2·bound) s, under
        // half of it again on the way down: trusted again RESUME_S after that.
        let first_over = (0..400)
            .find(|&i| reading(i as f64 * DT_S) > bound)
            .unwrap();
        assert_eq!(f.since_s, first_over as f64 * DT_S);
        let crossing_s = 1.0 + 0.5 * (bound - 0.1e-3) / (2.0 * bound);
        assert!(
            f.since_s >= crossing_s && f.since_s < crossing_s + DT_S,
            "{}",
            f.since_s
        );
        assert!(f.cause.contains("distortion indicator"), "{}", f.cause);
        let first_settled = (first_over..400)
            .find(|&i| reading(i as f64 * DT_S) <= 0.5 * bound)
            .unwrap();
        let resumed = f.resumed_s.expect("it settles within the stream");
        assert!(
            (resumed - (first_settled as f64 * DT_S + RESUME_S)).abs() < 1e-9,
            "{resumed}"
        );
        let all: Vec<usize> = robot.sensors.iter().map(|m| m.id).collect();
        assert_eq!(masked[first_over], all);
        assert!(masked[first_over - 1].is_empty() && masked[399].is_empty());
        // Indicators at their floor raise nothing; neither does a sensor without one.
        let (faults, _) = run(200, |_, s| {
            s.indicators = vec![Some(0.1e-3); s.sensors.len()];
            s.indicators[1] = None;
        });
        assert!(faults.is_empty(), "{faults:?}");
    }

    /// On an actuated base (insertion, roll) the base sensor is judged against the commanded base
    /// motion: the whole robot inserted 10 mm and rolled 0.8 rad as commanded is no fault, the
    /// same motion with the command at rest is (the field, or a slipping base), and a sensor
    /// that drifts off the commanded motion is.
    #[test]
    fn an_actuated_base_sensor_must_follow_the_commanded_base_motion() {
        let text = std::fs::read_to_string("scenes/robots/bajo2012.toml").unwrap();
        let text = format!("{text}\n[base]\ninsertion_mm = [0.0, 50.0]\nroll = true\n");
        let robot = Robot::from_toml_str(&text, "bajo2012+base.toml".as_ref()).unwrap();
        let guarded = |commanded: bool, drift_m_s: f64| {
            let mut guard = SensorGuard::new(&robot, GuardConfig::default());
            for i in 0..300 {
                let t = i as f64 * DT_S;
                let mut s = sample(&robot, i);
                let base = crate::sample::BaseJoints {
                    insertion_m: 0.01 * (t / 3.75),
                    roll_rad: 0.8 * (t / 3.75),
                };
                let pose = base.pose();
                for p in s.sensors.iter_mut().flatten() {
                    *p = pose * *p;
                }
                s.sensors[0].as_mut().unwrap().translation.vector.y += drift_m_s * t;
                if commanded {
                    s.base = base;
                }
                guard.check(&s);
            }
            guard.faults().to_vec()
        };
        assert!(guarded(true, 0.0).is_empty(), "{:?}", guarded(true, 0.0));
        let resting = guarded(false, 0.0);
        assert!(!resting.is_empty());
        let drifting = guarded(true, 2e-3);
        assert!(!drifting.is_empty());
        let text = format!("{drifting:?}");
        assert!(text.contains("off its commanded motion"), "{text}");
    }

    /// The guarded sample is written into the one the pipeline keeps (`check_into`): every
    /// field of the new sample must reach it, the base joints too (a stale commanded base made
    /// `desectbot-insert-roll`'s moving base read as a distorted field).
    #[test]
    fn checking_into_a_kept_sample_carries_every_field() {
        let text = std::fs::read_to_string("scenes/robots/bajo2012.toml").unwrap();
        let text = format!("{text}\n[base]\ninsertion_mm = [0.0, 50.0]\nroll = true\n");
        let robot = Robot::from_toml_str(&text, "bajo2012+base.toml".as_ref()).unwrap();
        let mut guard = SensorGuard::new(&robot, GuardConfig::default());
        let mut kept = sample(&robot, 0);
        for i in 0..300 {
            let t = i as f64 * DT_S;
            let mut s = sample(&robot, i);
            s.base = crate::sample::BaseJoints {
                insertion_m: 0.01 * (t / 3.75),
                roll_rad: 0.8 * (t / 3.75),
            };
            s.base_dot = crate::sample::BaseRates {
                insertion_m_s: 0.01 / 3.75,
                roll_rad_s: 0.8 / 3.75,
            };
            let pose = s.base.pose();
            for p in s.sensors.iter_mut().flatten() {
                *p = pose * *p;
            }
            s.indicators = vec![Some(1e-4 + 1e-7 * i as f64); s.sensors.len()];
            guard.check_into(&s, &mut kept);
            assert_eq!(kept, s, "sample {i}");
        }
        assert!(guard.faults().is_empty(), "{:?}", guard.faults());
    }

    #[test]
    fn a_base_that_moves_is_a_distorted_field() {
        let (faults, _) = run(300, |i, s| {
            let t = i as f64 * DT_S;
            if t > 1.0 {
                s.sensors[0].as_mut().unwrap().translation.vector.x += 2e-3 * (t - 1.0);
            }
        });
        assert_eq!(faults.len(), 1, "{faults:?}");
        assert!(
            faults[0].cause.contains("base sensor"),
            "{}",
            faults[0].cause
        );
        assert!(
            (faults[0].since_s - 1.75).abs() < 0.05,
            "{}",
            faults[0].since_s
        );
    }

    #[test]
    fn unmonitored_intervals_merge_per_segment() {
        let robot = robot();
        let mut guard = SensorGuard::new(&robot, GuardConfig::default());
        for i in 0..300 {
            let mut s = sample(&robot, i);
            if (50..60).contains(&i) || (55..70).contains(&i) {
                s.sensors[2].as_mut().unwrap().translation.vector.z = f64::INFINITY;
            }
            guard.check(&s);
        }
        // Sensor 2 serves segments 2 (its end) and 3 (its base), not segment 1.
        assert!(guard.unmonitored(1, 10.0).is_empty());
        let u = guard.unmonitored(2, 10.0);
        assert_eq!(u, guard.unmonitored(3, 10.0));
        assert_eq!(u.len(), 1);
        assert_eq!(u[0][0], 50.0 * DT_S);
    }
}
