//! Algorithm 2: estimation of the contact location along a segment that detected a collision.

use crate::kinematics::{ConstrainedSegment, KinematicsError};
use crate::math::Vec3;
use crate::sample::{Psi, PsiDot};
use crate::screw::isa;

/// How the SMDs of the detection window are summarised per candidate. Algorithm 2's text says
/// the arithmetic mean (the default), its comment the median.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Aggregate {
    #[default]
    Mean,
    Median,
}

/// One instant of the detection window as Algorithm 2 needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowSample {
    /// Commanded ψ and ψ̇ at the instant.
    pub psi: Psi,
    pub psi_dot: PsiDot,
    /// r̄_k: the sensed ISA's point closest to the origin of {B_k}, m.
    pub sensed_isa_point: Vec3,
}

/// One candidate σ = j·L/N: a column of the paper's Tables III–V.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Candidate {
    /// j: 0 is the base disk (no contact), N the end disk.
    pub disk: usize,
    pub sigma_m: f64,
    /// Mean SMD over the window, m (`None` when no instant had an expected ISA).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_smd_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub median_smd_m: Option<f64>,
}

impl Candidate {
    pub fn score(&self, aggregate: Aggregate) -> Option<f64> {
        match aggregate {
            Aggregate::Mean => self.mean_smd_m,
            Aggregate::Median => self.median_smd_m,
        }
    }
}

/// Algorithm 2's answer.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Localization {
    /// The disk with the smallest score and its arc length.
    pub disk: usize,
    pub sigma_m: f64,
    pub aggregate: Aggregate,
    /// Every candidate d_0 … d_N.
    pub candidates: Vec<Candidate>,
}

/// Algorithm 2 for a segment of `length_m` with `disks` = N: for every σ = j·L/N, j = 0..N, the
/// constrained model frozen at `psi_at_contact` (ψ(t_c)) predicts an ISA at each window instant;
/// the candidate whose predictions stay closest to the sensed ISAs wins.
///
/// `Ok(None)` when the window holds no instant with a defined score.
pub fn localize(
    length_m: f64,
    disks: usize,
    psi_at_contact: Psi,
    window: &[WindowSample],
    aggregate: Aggregate,
) -> Result<Option<Localization>, KinematicsError> {
    let mut candidates = Vec::with_capacity(disks + 1);
    for j in 0..=disks {
        // j·L/N, with the end disk exactly at L (no rounding past it).
        let sigma_m = if j == disks {
            length_m
        } else {
            j as f64 * length_m / disks as f64
        };
        let model = ConstrainedSegment::new(length_m, sigma_m, psi_at_contact)?;
        let mut smd: Vec<f64> = window
            .iter()
            .filter_map(|w| {
                let twist = model.twist(w.psi, w.psi_dot);
                let expected = isa(&model.end_disk(w.psi).p_g_in_b, &twist)?;
                Some((expected.point - w.sensed_isa_point).norm())
            })
            .collect();
        candidates.push(Candidate {
            disk: j,
            sigma_m,
            mean_smd_m: mean(&smd),
            median_smd_m: median(&mut smd),
        });
    }
    let best = candidates
        .iter()
        .filter_map(|c| c.score(aggregate).map(|s| (c, s)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(c, _)| *c);
    Ok(best.map(|b| Localization {
        disk: b.disk,
        sigma_m: b.sigma_m,
        aggregate,
        candidates,
    }))
}

fn mean(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64)
}

fn median(x: &mut [f64]) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    x.sort_by(f64::total_cmp);
    let n = x.len();
    Some(if n % 2 == 1 {
        x[n / 2]
    } else {
        0.5 * (x[n / 2 - 1] + x[n / 2])
    })
}
