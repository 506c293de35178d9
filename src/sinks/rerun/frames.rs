//! The segment base frames {B_k} in {W}, to draw the ISAs (which the pipeline expresses in
//! {B_k}) in the world: in a run the true base disks from the simulator, in a replay the
//! measured ones, composed with the sensor mounts exactly as the pipeline composes them.

use crate::estimate::disk_pose_from_sensor;
use crate::kinematics::disk_in_base;
use crate::math::Iso3;
use crate::robot::{Robot, Segment};
use crate::sample::{BaseJoints, Psi, Sample};
use std::collections::VecDeque;

/// How far back an estimate's instant can lie behind the newest sample, s (a centred fit looks
/// ahead by half its window; windows are well under a second).
const HISTORY_S: f64 = 3.0;

/// Recent {B_k} poses by instant: `bases[k − 1]`, `None` where unknown (a dropout).
#[derive(Debug, Default)]
pub struct BaseFrames {
    history: VecDeque<(f64, Vec<Option<Iso3>>)>,
}

impl BaseFrames {
    pub fn push(&mut self, t_s: f64, bases: Vec<Option<Iso3>>) {
        self.history.push_back((t_s, bases));
        while self
            .history
            .front()
            .is_some_and(|(t, _)| *t < t_s - HISTORY_S)
        {
            self.history.pop_front();
        }
    }

    /// The bases at the recorded instant nearest to `t_s`.
    pub fn at(&self, t_s: f64) -> Option<&Vec<Option<Iso3>>> {
        // Instants increase: the nearest is next to the first one at or after t_s.
        let i = self.history.partition_point(|(t, _)| *t < t_s);
        let candidates = [i.checked_sub(1), Some(i)];
        candidates
            .into_iter()
            .flatten()
            .filter_map(|i| self.history.get(i))
            .min_by(|a, b| (a.0 - t_s).abs().total_cmp(&(b.0 - t_s).abs()))
            .map(|(_, b)| b)
    }
}

/// The tracker frame in {W}: the first measured base-disk pose (sensor 0 with its mount) is
/// put where that sample commands the base, T_1b^w = Tz(d)·Rz(φ) ([`BaseJoints::pose`]), so a
/// replayed robot stands where a simulated one does (a fixed base: at the origin, {W} = {B_1});
/// identity when the robot has no base sensor (the pipeline then takes the tracker frame as
/// {W} and segment 1's base where it is commanded) or this sample lacks it (the next samples
/// are not consulted: the frame must not jump).
pub fn world_from_tracker(robot: &Robot, sample: &Sample) -> Iso3 {
    robot
        .sensor(0)
        .and_then(|m| {
            let s = sample.sensors.first().copied().flatten()?;
            Some(
                sample
                    .base
                    .carry(disk_pose_from_sensor(&s, &m.offset).inverse()),
            )
        })
        .unwrap_or_else(Iso3::identity)
}

/// The disk each sensor sits on, in {W}, by sensor id (`None`: no sensor or a dropout).
pub fn measured_disks(robot: &Robot, sample: &Sample, w_t: &Iso3) -> Vec<Option<Iso3>> {
    (0..=robot.n_segments())
        .map(|s| {
            let m = robot.sensor(s)?;
            let p = sample.sensors.get(s).copied().flatten()?;
            Some(w_t * disk_pose_from_sensor(&p, &m.offset))
        })
        .collect()
}

/// {B_k} for every segment from the measured disks: the disk of sensor k − 1, or for segment 1
/// without a base sensor the commanded base pose `base` in the tracker frame (the identity for
/// a fixed base), as the pipeline does.
pub fn bases_from_measured(
    robot: &Robot,
    disks: &[Option<Iso3>],
    base: &BaseJoints,
) -> Vec<Option<Iso3>> {
    (1..=robot.n_segments())
        .map(|k| match disks.get(k - 1).copied().flatten() {
            Some(p) => Some(p),
            None if k == 1 && robot.sensor(0).is_none() => Some(base.pose()),
            None => None,
        })
        .collect()
}

/// Disk j's pose in {B_k} on the constant-curvature model at ψ (j = 0: {B_k} itself), by
/// [`disk_in_base`]; `None` for a disk the segment does not have (j > N).
pub fn model_disk_in_base(seg: &Segment, psi: Psi, j: usize) -> Option<Iso3> {
    (j <= seg.disks).then(|| disk_in_base(seg, psi, j))
}

/// The model's backbone in a replay: for each segment whose base was measured, its arc at the
/// commanded ψ through every disk, drawn from that base. Where the measured end disk leaves the
/// arc's end, the segment does not move as commanded.
pub fn model_backbone(robot: &Robot, bases: &[Option<Iso3>], psi: &[Psi]) -> Vec<Vec<[f32; 3]>> {
    robot
        .segments
        .iter()
        .zip(bases)
        .zip(psi)
        .filter_map(|((seg, base), psi)| {
            let base = (*base)?;
            (0..=seg.disks)
                .map(|j| {
                    model_disk_in_base(seg, *psi, j)
                        .map(|l| super::style::v3(&(base * l).translation.vector))
                })
                .collect::<Option<Vec<_>>>()
        })
        .collect()
}
