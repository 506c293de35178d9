//! What every per-segment method reads of a sample: the segment's base and end-disk poses from
//! their sensors, their relative pose (eqs 23–24), and the commanded ψ, ψ̇ at an instant.

#[cfg(doc)]
use crate::estimate::disk_pose_from_sensor;
use crate::estimate::{relative_pose, EstimatorConfig, RelativePose};
use crate::math::Iso3;
use crate::robot::Robot;
use crate::sample::{Psi, PsiDot, Sample};
use std::collections::VecDeque;

/// The sensors segment k is tracked with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentSensors {
    pub segment: usize,
    /// Sensor k − 1 (the base disk) and k (the end disk), each with the inverse of its mount
    /// offset (the disk's pose in the sensor's frame: T_disk = T_sensor · offset⁻¹, inverted
    /// once here rather than on every sample).
    pub base: Option<(usize, Iso3)>,
    pub end: Option<(usize, Iso3)>,
    /// Sensor 0, on the robot's base.
    pub robot_base: Option<(usize, Iso3)>,
}

impl SegmentSensors {
    pub fn of(robot: &Robot, k: usize) -> Self {
        let mount = |id: usize| robot.sensor(id).map(|m| (id, m.offset.inverse()));
        Self {
            segment: k,
            base: mount(k - 1),
            end: mount(k),
            robot_base: mount(0),
        }
    }

    /// The whole robot as one segment: from its base (sensor 0, or the commanded base pose) to
    /// its tip (the end disk of the last segment), what a robot tracked at the tip alone sees.
    pub fn whole_robot(robot: &Robot) -> Self {
        let tip = Self::of(robot, robot.n_segments());
        let base = Self::of(robot, 1);
        Self {
            segment: 1,
            base: base.base,
            end: tip.end,
            robot_base: base.robot_base,
        }
    }

    /// Both ends tracked (segment 1 may take the tracker frame as its base).
    pub fn monitored(&self) -> bool {
        self.end.is_some() && (self.segment == 1 || self.base.is_some())
    }

    /// The base disk's pose in the tracker frame, or `None` on a dropout. Segment 1 without a
    /// base sensor takes the commanded base pose Tz(d)·Rz(φ) in the tracker frame (the tracker
    /// frame itself for a fixed base).
    pub fn base_pose(&self, sample: &Sample) -> Option<Iso3> {
        match self.base {
            None if self.segment > 1 => None,
            mount => mounted_pose_or_commanded(sample, mount),
        }
    }

    /// The end disk's pose in the tracker frame, or `None` on a dropout.
    pub fn end_pose(&self, sample: &Sample) -> Option<Iso3> {
        let (id, offset_inverse) = self.end?;
        sensor_disk_pose(sample, id, &offset_inverse)
    }

    /// The robot base's pose in the tracker frame (without sensor 0, the commanded base pose:
    /// the tracker frame itself for a fixed base).
    pub fn robot_base_pose(&self, sample: &Sample) -> Option<Iso3> {
        mounted_pose_or_commanded(sample, self.robot_base)
    }

    /// The base and the end disk's relative pose at the sample, if both were measured.
    pub fn relative(&self, sample: &Sample) -> Option<(Iso3, RelativePose)> {
        let base = self.base_pose(sample)?;
        let end = self.end_pose(sample)?;
        Some((base, relative_pose(sample.t_s, &base, &end)))
    }
}

/// The pose of the disk at `mount`, or, when nothing is mounted, the robot's base where it was
/// commanded (the tracker frame is the world {W}; a fixed base is its origin); `None` on a
/// dropout.
fn mounted_pose_or_commanded(sample: &Sample, mount: Option<(usize, Iso3)>) -> Option<Iso3> {
    match mount {
        Some((id, offset_inverse)) => sensor_disk_pose(sample, id, &offset_inverse),
        None => Some(sample.base.pose()),
    }
}

/// [`disk_pose_from_sensor`] with the offset's inverse given: the same product.
fn sensor_disk_pose(sample: &Sample, id: usize, offset_inverse: &Iso3) -> Option<Iso3> {
    sample
        .sensors
        .get(id)
        .copied()
        .flatten()
        .map(|s| s * offset_inverse)
}

/// Recent commanded (t, ψ_k, ψ̇_k) of one segment, to read them at the instant an estimate
/// describes (which a fit places before the newest sample).
#[derive(Debug, Clone)]
pub struct CommandHistory {
    segment: usize,
    history_s: f64,
    buf: VecDeque<(f64, Psi, PsiDot)>,
    /// NaN instants and adjacent pairs out of order in `buf`: while there are none, [`Self::at`]
    /// finds its instant by bisection, otherwise by the scan whose answer bisection reproduces.
    irregular: usize,
}

/// Whether `b` may follow `a` in a bisectable history (neither NaN, not earlier).
fn in_order(a: f64, b: f64) -> bool {
    a <= b
}

impl CommandHistory {
    /// Segment `k`'s history, reaching `history_s` back.
    pub fn new(k: usize, history_s: f64) -> Self {
        Self {
            segment: k,
            history_s,
            buf: VecDeque::new(),
            irregular: 0,
        }
    }

    /// Segment `k`'s history for `estimator`'s estimates, which describe an instant at most a
    /// window back (with a second to spare).
    pub fn for_estimator(k: usize, estimator: &EstimatorConfig) -> Self {
        let history_s = match estimator {
            EstimatorConfig::SavitzkyGolay { window_s, .. } => window_s + 1.0,
            EstimatorConfig::Difference => 1.0,
        };
        Self::new(k, history_s)
    }

    pub fn push(&mut self, sample: &Sample) {
        let i = self.segment - 1;
        let t = sample.t_s;
        self.irregular += usize::from(t.is_nan());
        if let Some(back) = self.buf.back() {
            self.irregular += usize::from(!in_order(back.0, t));
        }
        self.buf.push_back((t, sample.psi[i], sample.psi_dot[i]));
        while self
            .buf
            .front()
            .is_some_and(|c| c.0 < sample.t_s - self.history_s)
        {
            let Some((gone, ..)) = self.buf.pop_front() else {
                break;
            };
            self.irregular -= usize::from(gone.is_nan());
            if let Some(next) = self.buf.front() {
                self.irregular -= usize::from(!in_order(gone, next.0));
            }
        }
    }

    /// Commanded ψ, ψ̇ at `t_s` by linear interpolation (exact at a sample).
    pub fn at(&self, t_s: f64) -> Option<(Psi, PsiDot)> {
        let buf = &self.buf;
        let after = if self.irregular == 0 && !t_s.is_nan() {
            let n = buf.len();
            // A causal fit asks for the newest instant: answered without a search.
            let newest_first = n > 0 && buf[n - 1].0 == t_s && (n == 1 || buf[n - 2].0 < t_s);
            if newest_first {
                Some(n - 1)
            } else {
                Some(buf.partition_point(|c| c.0 < t_s)).filter(|&i| i < n)
            }
        } else {
            buf.iter().position(|c| c.0 >= t_s)
        }?;
        let (t1, p1, d1) = buf[after];
        if t1 == t_s || after == 0 {
            return (t1 - t_s <= 1e-12).then_some((p1, d1));
        }
        let (t0, p0, d0) = buf[after - 1];
        let a = (t_s - t0) / (t1 - t0);
        let lerp = |x: f64, y: f64| x + a * (y - x);
        Some((
            Psi {
                theta_l: lerp(p0.theta_l, p1.theta_l),
                delta: lerp(p0.delta, p1.delta),
            },
            PsiDot {
                theta_l_dot: lerp(d0.theta_l_dot, d1.theta_l_dot),
                delta_dot: lerp(d0.delta_dot, d1.delta_dot),
            },
        ))
    }
}

/// The entry of a time-ordered track nearest to `t_s`, if it is within half the track's local
/// sample spacing. Causal fits of any window estimate at the newest sample's instant, so their
/// tracks share instants exactly. A centred fit estimates half its window back, which for
/// another window, or irregular samples, falls between the other track's instants; the nearest
/// estimate is then at most half a sample period away. An instant outside the track (the
/// other fit not yet full, or a dropout gap) finds nothing and its record is skipped.
pub fn nearest_instant<T>(track: &[(f64, T)], t_s: f64) -> Option<&T> {
    const EXACT_S: f64 = 1e-9;
    let i = track.partition_point(|(t, _)| *t < t_s);
    let j = match (i.checked_sub(1), track.get(i)) {
        (Some(a), Some((tb, _))) if t_s - track[a].0 < tb - t_s => a,
        (_, Some(_)) => i,
        (Some(a), None) => a,
        (None, None) => return None,
    };
    let t_j = track[j].0;
    let spacing = [j.checked_sub(1), Some(j + 1)]
        .into_iter()
        .flatten()
        .filter_map(|n| track.get(n))
        .map(|(t, _)| (t - t_j).abs())
        .fold(f64::INFINITY, f64::min);
    let tolerance = if spacing.is_finite() {
        0.5 * spacing + EXACT_S
    } else {
        EXACT_S
    };
    ((t_j - t_s).abs() <= tolerance).then(|| &track[j].1)
}
