//! Synthetic tracker logs from the project's own forward model: the commanded quintic of the
//! paper's Section VIII, contacts held at a disk per assumption A4, white jitter, dropouts.
//!
//! This is how axode makes its own test data and the example log until the simulator replaces
//! it; every random draw comes from one ChaCha8 generator seeded with `seed`.

use crate::kinematics::{ConstrainedSegment, KinematicsError};
use crate::math::{so3_exp, Iso3, Quat, Rot3, Vec3};
use crate::robot::Robot;
use crate::sample::{Psi, PsiDot, Sample};
use crate::sensors::MAX_RATE_HZ;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// A quintic in configuration space from ψ_s to ψ_f over `duration_s` from `t_start_s`, with
/// zero velocity and acceleration at both ends; constant outside.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct QuinticTrajectory {
    pub psi_start: Vec<Psi>,
    pub psi_end: Vec<Psi>,
    pub t_start_s: f64,
    pub duration_s: f64,
}

/// Section VIII's trajectory: ψ_s → ψ_f (θ_L1, δ1, θ_L2, …, degrees) by a quintic in 5 s
/// (docs/design.md: the text lists five of ψ_f's six values; the sixth is taken as 45°).
pub const PAPER_PSI_START_DEG: [f64; 6] = [72.0, 0.0, 72.0, 0.0, 72.0, 45.0];
pub const PAPER_PSI_END_DEG: [f64; 6] = [45.0, 45.0, 45.0, -45.0, 45.0, 45.0];
pub const PAPER_DURATION_S: f64 = 5.0;

impl QuinticTrajectory {
    /// Section VIII: [`PAPER_PSI_START_DEG`] to [`PAPER_PSI_END_DEG`] in
    /// [`PAPER_DURATION_S`], for the first `n` segments (segment 3's values beyond the third).
    pub fn paper(n_segments: usize, t_start_s: f64) -> Self {
        let pick = |deg: &[f64]| {
            let v = Psi::from_deg_pairs(deg);
            (0..n_segments).map(|i| v[i.min(2)]).collect()
        };
        Self {
            psi_start: pick(&PAPER_PSI_START_DEG),
            psi_end: pick(&PAPER_PSI_END_DEG),
            t_start_s,
            duration_s: PAPER_DURATION_S,
        }
    }

    /// Only segment `segment` bends, from straight to `bend_rad` in the x–z plane (δ = 0); the
    /// other `n_segments − 1` are commanded straight throughout.
    pub fn bend_one(
        n_segments: usize,
        segment: usize,
        bend_rad: f64,
        t_start_s: f64,
        duration_s: f64,
    ) -> Self {
        let straight = Psi {
            theta_l: crate::math::THETA_0,
            delta: 0.0,
        };
        let mut end = vec![straight; n_segments];
        end[segment - 1].theta_l = crate::math::THETA_0 - bend_rad;
        Self {
            psi_start: vec![straight; n_segments],
            psi_end: end,
            t_start_s,
            duration_s,
        }
    }

    /// ψ(t) and ψ̇(t).
    pub fn at(&self, t_s: f64) -> (Vec<Psi>, Vec<PsiDot>) {
        quintic_blend(
            &self.psi_start,
            &self.psi_end,
            self.t_start_s,
            self.duration_s,
            t_s,
        )
    }
}

/// ψ(t) and ψ̇(t) of the quintic from `psi_start` at `t_start_s` to `psi_end` `duration_s` later,
/// zero velocity and acceleration at both ends, constant outside (the blend every trajectory
/// kind is made of).
pub fn quintic_blend(
    psi_start: &[Psi],
    psi_end: &[Psi],
    t_start_s: f64,
    duration_s: f64,
    t_s: f64,
) -> (Vec<Psi>, Vec<PsiDot>) {
    let (s, s_dot) = quintic_profile(t_start_s, duration_s, t_s);
    psi_start
        .iter()
        .zip(psi_end)
        .map(|(a, b)| {
            (
                Psi {
                    theta_l: a.theta_l + s * (b.theta_l - a.theta_l),
                    delta: a.delta + s * (b.delta - a.delta),
                },
                PsiDot {
                    theta_l_dot: s_dot * (b.theta_l - a.theta_l),
                    delta_dot: s_dot * (b.delta - a.delta),
                },
            )
        })
        .unzip()
}

/// The quintic's fraction s(t) of the way from `t_start_s` over `duration_s` and its rate ṡ,
/// 1/s: s = 10τ³ − 15τ⁴ + 6τ⁵, τ clamped to [0, 1].
pub fn quintic_profile(t_start_s: f64, duration_s: f64, t_s: f64) -> (f64, f64) {
    let tau = ((t_s - t_start_s) / duration_s).clamp(0.0, 1.0);
    let s = tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    let s_dot = 30.0 * tau * tau * (1.0 - tau).powi(2) / duration_s;
    (s, s_dot)
}

/// A contact that holds disk `disk` of segment `segment` from `at_s` on (assumption A4).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ContactSpec {
    pub segment: usize,
    pub disk: usize,
    pub at_s: f64,
}

/// White tracker noise and dropouts.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct NoiseSpec {
    /// Standard deviation of each position coordinate, m.
    pub position_m: f64,
    /// Standard deviation of each component of a rotation-vector perturbation, rad.
    pub rotation_rad: f64,
    /// Probability that a sensor's sample is missing.
    pub dropout_probability: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SynthConfig {
    pub trajectory: QuinticTrajectory,
    pub contacts: Vec<ContactSpec>,
    pub rate_hz: f64,
    pub duration_s: f64,
    pub noise: NoiseSpec,
    pub seed: u64,
    /// Where the robot's base sits in the tracker frame (tests that only relative motion counts).
    pub base_in_tracker: Iso3,
}

impl SynthConfig {
    /// The paper's trajectory starting at 1 s, 7 s at `rate_hz`, the base tilted and offset in
    /// the tracker frame.
    pub fn paper(robot: &Robot, rate_hz: f64) -> Self {
        Self {
            trajectory: QuinticTrajectory::paper(robot.n_segments(), 1.0),
            contacts: Vec::new(),
            rate_hz,
            duration_s: 7.0,
            noise: NoiseSpec::default(),
            seed: 0,
            base_in_tracker: Iso3::from_parts(
                Vec3::new(0.12, -0.04, 0.21).into(),
                Quat::from_scaled_axis(Vec3::new(0.3, -0.2, 0.5)),
            ),
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SynthError {
    #[error("contact on segment {segment}: the robot has {segments} segments")]
    NoSuchSegment { segment: usize, segments: usize },
    #[error("contact on segment {segment} at disk {disk}: the segment has disks 1..={disks}")]
    NoSuchDisk {
        segment: usize,
        disk: usize,
        disks: usize,
    },
    #[error("segment {segment} has more than one contact; A4 describes one per segment")]
    TwoContacts { segment: usize },
    #[error("trajectory has {got} segments, the robot {expected}")]
    TrajectoryShape { got: usize, expected: usize },
    #[error("{field} must be positive and finite, got {value}")]
    NotPositive { field: &'static str, value: f64 },
    #[error(
        "rate_hz must be at most {max} Hz (as a scene's tracker: every sample is kept), got {value}"
    )]
    RateTooHigh { value: f64, max: f64 },
    #[error(
        "duration_s × rate_hz = {duration_s:e} s × {rate_hz} Hz asks for more than {max} samples, \
         the most a log holds (it is kept in memory before it is written)"
    )]
    TooLong {
        duration_s: f64,
        rate_hz: f64,
        max: usize,
    },
    #[error("noise {field} must be finite and ≥ 0 (a probability ≤ 1), got {value}")]
    BadNoise { field: &'static str, value: f64 },
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
}

/// The samples of a synthetic log: commanded ψ, ψ̇ and every mounted sensor's pose.
pub fn synthesize(robot: &Robot, config: &SynthConfig) -> Result<Vec<Sample>, SynthError> {
    let n = robot.n_segments();
    validate(robot, config)?;
    let mut contacts: Vec<Option<(f64, usize)>> = vec![None; n];
    for c in &config.contacts {
        contacts[c.segment - 1] = Some((c.at_s, c.disk));
    }
    // The constrained models are frozen at the commanded ψ of the contact instant.
    let mut models = Vec::with_capacity(n);
    for (i, seg) in robot.segments.iter().enumerate() {
        let free = ConstrainedSegment::free(seg.length_m)?;
        let held = match contacts[i] {
            Some((at_s, disk)) => {
                let psi_c = config.trajectory.at(at_s).0[i];
                Some((
                    at_s,
                    ConstrainedSegment::new(seg.length_m, seg.sigma_of_disk_m(disk), psi_c)?,
                ))
            }
            None => None,
        };
        models.push((free, held));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let pos_noise = Normal::new(0.0, config.noise.position_m).expect("validated");
    let rot_noise = Normal::new(0.0, config.noise.rotation_rad).expect("validated");
    let count = (config.duration_s * config.rate_hz).floor() as usize + 1;
    let mut samples = Vec::with_capacity(count);
    for i in 0..count {
        let t_s = i as f64 / config.rate_hz;
        let (psi, psi_dot) = config.trajectory.at(t_s);
        let mut disk_in_tracker = vec![config.base_in_tracker];
        for (k, (free, held)) in models.iter().enumerate() {
            let model = match held {
                Some((at_s, m)) if t_s >= *at_s => m,
                _ => free,
            };
            let pose = model.end_disk(psi[k]);
            let rel = Iso3::from_parts(
                pose.p_g_in_b.into(),
                Quat::from_rotation_matrix(&Rot3::from_matrix_unchecked(pose.r_g_in_b)),
            );
            disk_in_tracker.push(disk_in_tracker[k] * rel);
        }
        let mut sensors = vec![None; n + 1];
        for mount in &robot.sensors {
            // Draw every variate whether or not the sample drops out, so that the noise of one
            // sensor does not depend on another's dropouts.
            let jitter = Vec3::from_fn(|_, _| pos_noise.sample(&mut rng));
            let tilt = Vec3::from_fn(|_, _| rot_noise.sample(&mut rng));
            let dropped = rng.random_bool(config.noise.dropout_probability);
            let truth = disk_in_tracker[mount.id] * mount.offset;
            let rotation =
                Rot3::from_matrix_unchecked(so3_exp(&tilt)) * truth.rotation.to_rotation_matrix();
            let noisy = Iso3::from_parts(
                (truth.translation.vector + jitter).into(),
                Quat::from_rotation_matrix(&rotation),
            );
            sensors[mount.id] = (!dropped).then_some(noisy);
        }
        samples.push(Sample {
            t_s,
            psi,
            psi_dot,
            base: Default::default(),
            base_dot: Default::default(),
            sensors,
            indicators: Vec::new(),
            load_cells: Vec::new(),
        });
    }
    Ok(samples)
}

/// The most samples a synthetic log holds: 1000 s at the 1000 Hz limit, 3.5 h at 80 Hz (a few
/// hundred MB in memory).
pub const MAX_SAMPLES: usize = 1_000_000;

fn validate(robot: &Robot, config: &SynthConfig) -> Result<(), SynthError> {
    let n = robot.n_segments();
    let tr = &config.trajectory;
    if tr.psi_start.len() != n || tr.psi_end.len() != n {
        return Err(SynthError::TrajectoryShape {
            got: tr.psi_start.len().min(tr.psi_end.len()),
            expected: n,
        });
    }
    for (field, value) in [
        ("rate_hz", config.rate_hz),
        ("duration_s", config.duration_s),
        ("trajectory duration_s", tr.duration_s),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(SynthError::NotPositive { field, value });
        }
    }
    if config.rate_hz > MAX_RATE_HZ {
        return Err(SynthError::RateTooHigh {
            value: config.rate_hz,
            max: MAX_RATE_HZ,
        });
    }
    let samples = (config.duration_s * config.rate_hz).floor() + 1.0;
    if samples > MAX_SAMPLES as f64 {
        return Err(SynthError::TooLong {
            duration_s: config.duration_s,
            rate_hz: config.rate_hz,
            max: MAX_SAMPLES,
        });
    }
    let nz = &config.noise;
    for (field, value) in [
        ("position_m", nz.position_m),
        ("rotation_rad", nz.rotation_rad),
        ("dropout_probability", nz.dropout_probability),
    ] {
        if !(value.is_finite() && value >= 0.0) || (field == "dropout_probability" && value > 1.0) {
            return Err(SynthError::BadNoise { field, value });
        }
    }
    let mut seen = vec![false; n];
    for c in &config.contacts {
        if c.segment == 0 || c.segment > n {
            return Err(SynthError::NoSuchSegment {
                segment: c.segment,
                segments: n,
            });
        }
        let disks = robot.segments[c.segment - 1].disks;
        if c.disk == 0 || c.disk > disks {
            return Err(SynthError::NoSuchDisk {
                segment: c.segment,
                disk: c.disk,
                disks,
            });
        }
        if std::mem::replace(&mut seen[c.segment - 1], true) {
            return Err(SynthError::TwoContacts { segment: c.segment });
        }
    }
    Ok(())
}
