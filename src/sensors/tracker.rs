//! The tracker system: all sensors of one electromagnetic tracker, sampled together at the
//! tracker's rate from the simulator's snapshots.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::math::{so3_log, Iso3, Quat, Vec3};
use crate::robot::Robot;
use crate::sim::Snapshot;

use super::distortion::{DistortionField, Workspace};
use super::error::SensorError;
use super::preset::TrackerPreset;

/// An acquisition instant that falls this close after a snapshot's time is taken at that
/// snapshot (simulator clocks accumulate dt and drift by a few ulps), s.
const TIME_TOLERANCE_S: f64 = 1e-9;

/// What the tracker reports at one acquisition instant, for every sensor at once.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TrackerSample {
    /// Acquisition instant, s: a multiple k / rate_hz of the tracker period, counted from 0.
    pub t_s: f64,
    /// When the sample reaches the user: `t_s + latency_s`, s.
    pub delivered_s: f64,
    /// Measured pose of sensor s at index s (0 = base, k = end disk of segment k), in the
    /// tracker (world) frame; `None` for a dropout or an id without a sensor.
    pub poses: Vec<Option<Iso3>>,
    /// The noise-free sensor poses at `t_s`, same indexing (`None` only where no sensor is
    /// mounted or the snapshot lacks the disk); for the viewer and for scoring.
    pub truth: Vec<Option<Iso3>>,
    /// The tracker's distortion indicator of sensor s, as an equivalent position error, m
    /// (trakSTAR's quality number, Aurora's indicator value): its noise floor, plus what an
    /// unmapped distortion adds (`FaultInjector`); `None` where `poses` has none.
    pub indicators: Vec<Option<f64>>,
}

/// The seed of sensor `id`'s distortion-indicator noise for scenario `seed`: a generator of its
/// own, so that the poses' draws are what they were before trackers had an indicator.
pub fn indicator_seed(seed: u64, id: usize) -> u64 {
    sensor_seed(seed, id) ^ 0x1D1C_A702_5EED_0001
}

/// The seed of sensor `id`'s noise generator for scenario `seed`.
pub fn sensor_seed(seed: u64, id: usize) -> u64 {
    seed ^ 0x9E37_79B9_7F4A_7C15u64.wrapping_mul(id as u64 + 1)
}

/// A virtual 6-DOF electromagnetic tracker watching every sensor mount of a robot.
///
/// The system has one rate for all its sensors (the preset's, or [`TrackerSystem::with_rate_hz`]),
/// because a real tracker samples all its sensors together. A scenario resolves the rate its
/// robot's mounts name into the preset it passes here
/// (`scenario::SensorSpec::tracker`).
///
/// The reported pose of a sensor truly at (p, R) is, in this order: distortion
/// p + d(p), exp(r(p))·R ([`DistortionField`]); white jitter p + n, exp(η)·R with
/// n, η ~ N(0, σ²I); quantization of each coordinate of p and of the rotation vector of R;
/// dropout (`None`) with the preset's probability. Each sensor's draws (3 + 3 standard
/// normals and 1 uniform per sample, in that order, whether or not the sample drops out or the
/// truth is missing) come from its own ChaCha8 generator seeded with
/// [`sensor_seed`]`(seed, id)`, so one sensor's noise never depends on another's, and sample k's
/// noise does not depend on the physics step.
#[derive(Debug, Clone)]
pub struct TrackerSystem {
    preset: TrackerPreset,
    rate_hz: f64,
    seed: u64,
    /// Mount offset of sensor id at index id; `None` where no sensor is mounted.
    offsets: Vec<Option<Iso3>>,
    rngs: Vec<Option<ChaCha8Rng>>,
    /// The distortion indicator's noise generator of each mounted sensor.
    indicator_rngs: Vec<Option<ChaCha8Rng>>,
    field: DistortionField,
    /// Index k of the next acquisition instant k / rate_hz to emit; `None` before the first
    /// snapshot.
    next_index: Option<u64>,
    /// Time and true sensor poses of the previous snapshot.
    previous: Option<(f64, Vec<Option<Iso3>>)>,
}

impl TrackerSystem {
    /// A tracker of model `preset` on every sensor mount of `robot`, with the noise of scenario
    /// `seed`. The distortion is normalized over [`Workspace::for_robot`].
    ///
    /// # Errors
    /// [`SensorError::InvalidPreset`] if a preset value is out of range.
    pub fn new(robot: &Robot, preset: &TrackerPreset, seed: u64) -> Result<Self, SensorError> {
        Self::with_workspace(robot, preset, seed, &Workspace::for_robot(robot))
    }

    /// As [`TrackerSystem::new`], with the distortion normalized over `workspace`.
    ///
    /// # Errors
    /// [`SensorError::InvalidPreset`] if a preset value is out of range.
    pub fn with_workspace(
        robot: &Robot,
        preset: &TrackerPreset,
        seed: u64,
        workspace: &Workspace,
    ) -> Result<Self, SensorError> {
        preset.validate()?;
        let slots = robot.segments.len() + 1;
        let mut offsets = vec![None; slots];
        let mut rngs = vec![None; slots];
        let mut indicator_rngs = vec![None; slots];
        for mount in &robot.sensors {
            if mount.id < slots {
                offsets[mount.id] = Some(mount.offset);
                rngs[mount.id] = Some(ChaCha8Rng::seed_from_u64(sensor_seed(seed, mount.id)));
                indicator_rngs[mount.id] =
                    Some(ChaCha8Rng::seed_from_u64(indicator_seed(seed, mount.id)));
            }
        }
        Ok(TrackerSystem {
            field: DistortionField::new(preset, seed, workspace),
            preset: preset.clone(),
            rate_hz: preset.rate_hz,
            seed,
            offsets,
            rngs,
            indicator_rngs,
            next_index: None,
            previous: None,
        })
    }

    /// Overrides the preset's rate for the whole system. Meant right after construction: it
    /// restarts the sampling schedule (the next snapshot is treated as the first).
    ///
    /// # Errors
    /// [`SensorError::InvalidPreset`] (field `rate_hz`) unless the rate is finite, > 0 and at most
    /// [`MAX_RATE_HZ`](super::preset::MAX_RATE_HZ).
    pub fn with_rate_hz(mut self, rate_hz: f64) -> Result<Self, SensorError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= super::preset::MAX_RATE_HZ) {
            return Err(SensorError::InvalidPreset {
                preset: self.preset.name.clone(),
                field: "rate_hz",
                value: rate_hz,
                reason: "must be finite, > 0 and at most 1000 Hz",
            });
        }
        self.rate_hz = rate_hz;
        self.next_index = None;
        self.previous = None;
        Ok(self)
    }

    /// The sampling rate of the system, Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// The tracker model.
    pub fn preset(&self) -> &TrackerPreset {
        &self.preset
    }

    /// The scenario seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The static distortion field (for the viewer, or to correct it in a calibration study).
    pub fn distortion(&self) -> &DistortionField {
        &self.field
    }

    /// Number of sensor slots (segments + 1), the length of every pose vector.
    pub fn slots(&self) -> usize {
        self.offsets.len()
    }

    /// Acquisition instant k, s.
    pub fn instant_s(&self, k: u64) -> f64 {
        k as f64 / self.rate_hz
    }

    /// The true sensor poses in `snapshot`: the base disk (`disks[0][0]`) or the end disk of
    /// segment k, times the mount offset; `None` where no sensor is mounted or the snapshot
    /// lacks the disk.
    pub fn sensor_poses(&self, snapshot: &Snapshot) -> Vec<Option<Iso3>> {
        self.offsets
            .iter()
            .enumerate()
            .map(|(id, offset)| {
                let offset = offset.as_ref()?;
                let disk = if id == 0 {
                    snapshot.disks.first()?.first()?
                } else {
                    snapshot.end_disk(id)?
                };
                Some(disk * offset)
            })
            .collect()
    }

    /// Feeds the snapshot of one physics step; returns the samples whose acquisition instants
    /// fall in (previous snapshot's time, this snapshot's time], in order, with the true poses
    /// interpolated between the two snapshots (positions linearly, rotations by slerp).
    ///
    /// The first snapshot yields only an instant that coincides with its time (to 1 ns);
    /// earlier instants cannot be interpolated and are skipped. A snapshot whose time is not
    /// finite or not after the previous one yields nothing and is otherwise ignored.
    pub fn observe(&mut self, snapshot: &Snapshot) -> Vec<TrackerSample> {
        let t_now = snapshot.t_s;
        if !t_now.is_finite() {
            return Vec::new();
        }
        if let Some((t_prev, _)) = &self.previous {
            if t_now <= *t_prev {
                return Vec::new();
            }
        }
        let current = self.sensor_poses(snapshot);
        let mut k = match self.next_index {
            Some(k) => k,
            None => self.first_index_at_or_after(t_now - TIME_TOLERANCE_S),
        };
        let mut out = Vec::new();
        loop {
            let t_k = self.instant_s(k);
            if t_k > t_now + TIME_TOLERANCE_S {
                break;
            }
            let truth: Vec<Option<Iso3>> = match &self.previous {
                Some((t_prev, prev)) if t_k < t_now => {
                    let w = ((t_k - t_prev) / (t_now - t_prev)).clamp(0.0, 1.0);
                    current
                        .iter()
                        .zip(prev)
                        .map(|(c, p)| match (p, c) {
                            (Some(p), Some(c)) => Some(interpolate(p, c, w)),
                            (_, c) => *c,
                        })
                        .collect()
                }
                _ => current.clone(),
            };
            out.push(self.measure(t_k, &truth));
            k += 1;
        }
        self.next_index = Some(k);
        self.previous = Some((t_now, current));
        out
    }

    /// Smallest k with k / rate ≥ t (0 for t ≤ 0).
    fn first_index_at_or_after(&self, t: f64) -> u64 {
        if t <= 0.0 {
            return 0;
        }
        let mut k = (t * self.rate_hz).ceil() as u64;
        while k > 0 && self.instant_s(k - 1) >= t {
            k -= 1;
        }
        while self.instant_s(k) < t {
            k += 1;
        }
        k
    }

    /// Measures the true sensor poses `truth` (index = sensor id, mount offsets already
    /// applied, tracker frame) at instant `t_s`: the building block of
    /// [`TrackerSystem::observe`], public so that tests and other drivers can feed poses
    /// without a simulator. Entries past the end of `truth` count as missing; entries for ids
    /// without a sensor are ignored. Advances every sensor's generator by one sample.
    pub fn measure(&mut self, t_s: f64, truth: &[Option<Iso3>]) -> TrackerSample {
        let slots = self.slots();
        let mut poses = vec![None; slots];
        let mut truths = vec![None; slots];
        let mut indicators = vec![None; slots];
        let p = &self.preset;
        for id in 0..slots {
            let Some(rng) = self.rngs[id].as_mut() else {
                continue;
            };
            // Three standard normals a sample, drawn whether or not the sample is lost.
            let z_indicator: Vec3 = match self.indicator_rngs[id].as_mut() {
                Some(rng) => Vec3::from_fn(|_, _| StandardNormal.sample(rng)),
                None => Vec3::zeros(),
            };
            let z_pos: Vec3 = Vec3::from_fn(|_, _| StandardNormal.sample(rng));
            let z_rot: Vec3 = Vec3::from_fn(|_, _| StandardNormal.sample(rng));
            let u: f64 = rng.random::<f64>();
            let Some(true_pose) = truth.get(id).copied().flatten() else {
                continue;
            };
            truths[id] = Some(true_pose);
            let mut pose = self.field.apply(&true_pose);
            let n = z_pos * p.jitter_position_m;
            if n != Vec3::zeros() {
                pose.translation.vector += n;
            }
            let eta = z_rot * p.jitter_rotation_rad;
            if eta != Vec3::zeros() {
                pose.rotation = Quat::from_scaled_axis(eta) * pose.rotation;
            }
            quantize(
                &mut pose,
                p.quantization_position_m,
                p.quantization_rotation_rad,
            );
            if u >= p.dropout_probability {
                poses[id] = Some(pose);
                indicators[id] = Some((z_indicator * p.indicator_noise_m).norm());
            }
        }
        TrackerSample {
            t_s,
            delivered_s: t_s + self.preset.latency_s,
            poses,
            truth: truths,
            indicators,
        }
    }
}

/// Pose between `a` (w = 0) and `b` (w = 1): positions linearly, rotations along the shortest
/// geodesic at constant rate.
fn interpolate(a: &Iso3, b: &Iso3, w: f64) -> Iso3 {
    if w <= 0.0 {
        return *a;
    }
    if w >= 1.0 {
        return *b;
    }
    let pa = a.translation.vector;
    let pb = b.translation.vector;
    let rel = a.rotation.inverse() * b.rotation;
    let phi = so3_log(rel.to_rotation_matrix().matrix());
    Iso3::from_parts(
        (pa + (pb - pa) * w).into(),
        a.rotation * Quat::from_scaled_axis(phi * w),
    )
}

/// Snaps each coordinate of the position to a multiple of `qp` and each component of the
/// rotation vector to a multiple of `qr` (0 = leave alone).
fn quantize(pose: &mut Iso3, qp: f64, qr: f64) {
    if qp > 0.0 {
        pose.translation.vector = pose.translation.vector.map(|x| (x / qp).round() * qp);
    }
    if qr > 0.0 {
        let phi = so3_log(pose.rotation.to_rotation_matrix().matrix());
        pose.rotation = Quat::from_scaled_axis(phi.map(|x| (x / qr).round() * qr));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_ends_are_exact_and_midpoint_is_halfway() {
        let a = Iso3::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.2));
        let b = Iso3::new(Vec3::new(0.02, 0.0, 0.04), Vec3::new(0.0, 0.0, 0.6));
        assert_eq!(interpolate(&a, &b, 0.0), a);
        assert_eq!(interpolate(&a, &b, 1.0), b);
        let m = interpolate(&a, &b, 0.5);
        assert!((m.translation.vector - Vec3::new(0.01, 0.0, 0.02)).norm() < 1e-15);
        assert!((m.rotation.scaled_axis() - Vec3::new(0.0, 0.0, 0.4)).norm() < 1e-14);
    }

    #[test]
    fn interpolation_takes_the_short_way_for_negated_quaternions() {
        let a = Iso3::new(Vec3::zeros(), Vec3::new(0.1, 0.0, 0.0));
        let mut b = Iso3::new(Vec3::zeros(), Vec3::new(0.3, 0.0, 0.0));
        b.rotation = Quat::new_unchecked(-b.rotation.into_inner());
        let m = interpolate(&a, &b, 0.5);
        assert!(
            m.rotation
                .angle_to(&Quat::from_scaled_axis(Vec3::new(0.2, 0.0, 0.0)))
                < 1e-14
        );
    }

    #[test]
    fn quantization_snaps() {
        let mut pose = Iso3::new(
            Vec3::new(0.01234, -0.0456, 0.1),
            Vec3::new(0.123, -0.2, 0.05),
        );
        quantize(&mut pose, 1e-3, 0.01);
        let v = pose.translation.vector;
        assert!((v - Vec3::new(0.012, -0.046, 0.1)).norm() < 1e-15);
        let phi = so3_log(pose.rotation.to_rotation_matrix().matrix());
        assert!((phi - Vec3::new(0.12, -0.2, 0.05)).norm() < 1e-12);
    }

    #[test]
    fn sensor_seeds_differ() {
        let s: Vec<u64> = (0..4).map(|id| sensor_seed(7, id)).collect();
        for i in 0..4 {
            for j in 0..i {
                assert_ne!(s[i], s[j]);
            }
        }
    }
}
