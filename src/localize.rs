//! Algorithm 2: estimation of the contact location along a segment that detected a collision.

use crate::kinematics::{expected_isa, ConstrainedSegment, KinematicsError};
use crate::math::{Iso3, Vec3};
use crate::sample::{Psi, PsiDot};
use crate::screw::{isa, smd, Isa, Twist};

/// How the SMDs of the detection window are summarised per candidate. Algorithm 2's text says
/// the arithmetic mean (the default), its comment the median.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum Aggregate {
    #[default]
    Mean,
    Median,
}

/// Where a candidate's contact frame {C_k} stays fixed after the contact (assumption A4).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum ContactAnchor {
    /// In the segment's own base frame {B_k}: eqs 1–12 as the paper writes them (the default).
    #[default]
    Base,
    /// In the robot's base frame {B_1} (the world, for a fixed robot and obstacle): the base of
    /// segment k may go on moving after the contact, as it does when the proximal segments keep
    /// following their commands; its sensed motion is taken out (docs/decisions.md).
    World,
}

/// The sensed motion of segment k's base {B_k} in the robot's base frame {B_1}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseMotion {
    /// Pose of {B_k} in {B_1}.
    pub pose_in_b1: Iso3,
    /// Twist of {B_k} in {B_1}: v of its origin and ω, both written in {B_1}.
    pub twist_in_b1: Twist,
}

/// One instant of the detection window as Algorithm 2 needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowSample {
    /// Commanded ψ and ψ̇ at the instant.
    pub psi: Psi,
    pub psi_dot: PsiDot,
    /// r̄_k: the sensed ISA's point closest to the origin of {B_k}, m.
    pub sensed_isa_point: Vec3,
    /// The base's sensed motion, needed by [`ContactAnchor::World`] (instants without it are
    /// skipped there); `None` for segment 1, whose base is {B_1}.
    pub base: Option<BaseMotion>,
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

/// A localizer's answer: where on the segment the contact is. Algorithm 2 fills the disk with
/// the smallest score, its arc length, how it aggregated and every candidate; other localizers
/// may add how sure they are and a force.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Localization {
    pub disk: usize,
    pub sigma_m: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aggregate: Option<Aggregate>,
    /// Algorithm 2's every candidate d_0 … d_N.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub candidates: Vec<Candidate>,
    /// The probability of `disk` (a localizer that keeps a posterior).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub probability: Option<f64>,
    /// The contact force, N, in the segment's base frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_n: Option<[f64; 3]>,
    /// The probability of every disk d_1 … d_N (a localizer that keeps a posterior).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub posterior: Vec<f64>,
    /// The probability that what was detected is no contact on this segment — none at all, or
    /// one elsewhere whose load reaches it (a localizer that weighs those hypotheses;
    /// `posterior` then sums to the rest).
    #[serde(
        rename = "no_contact_probability",
        skip_serializing_if = "Option::is_none"
    )]
    pub no_contact: Option<f64>,
    /// The probability of no contact on the arm (index 0) and of one on segment m (index m),
    /// one contact on the arm, from every segment's evidence over the same span (a localizer
    /// that weighs the whole arm; `beam`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub segment_posterior: Vec<f64>,
    /// When the answer was known (the newest sample behind it), s; the pipeline fills it for a
    /// localizer that answers after its detection.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub available_s: Option<f64>,
}

impl Localization {
    /// An answer of only a disk and its arc length.
    pub fn at_disk(disk: usize, sigma_m: f64) -> Self {
        Self {
            disk,
            sigma_m,
            aggregate: None,
            candidates: Vec::new(),
            probability: None,
            force_n: None,
            posterior: Vec::new(),
            no_contact: None,
            segment_posterior: Vec::new(),
            available_s: None,
        }
    }
}

/// Algorithm 2 for a segment of `length_m` with `disks` = N: for every σ = j·L/N, j = 0..N, the
/// constrained model frozen at `psi_at_contact` (ψ(t_c)) predicts an ISA at each window instant;
/// the candidate whose predictions stay closest to the sensed ISAs wins. The paper's form: the
/// contact fixed in {B_k} ([`localize_anchored`] with [`ContactAnchor::Base`]).
///
/// `Ok(None)` when the window holds no instant with a defined score.
pub fn localize(
    length_m: f64,
    disks: usize,
    psi_at_contact: Psi,
    window: &[WindowSample],
    aggregate: Aggregate,
) -> Result<Option<Localization>, KinematicsError> {
    localize_anchored(
        length_m,
        disks,
        psi_at_contact,
        window,
        aggregate,
        ContactAnchor::Base,
    )
}

/// Algorithm 2 with the contact frame fixed where `anchor` says. With [`ContactAnchor::World`]
/// the base's displacement since the window's first instant with base motion, ΔB = B(t_c)⁻¹·B(t), is taken out of
/// each candidate's end-disk motion: G(t) = ΔB⁻¹·G_model(ψ(t)) in {B_k(t)}. A segment whose
/// base does not move (segment 1, or a window without base motion) scores as with `Base`.
pub fn localize_anchored(
    length_m: f64,
    disks: usize,
    psi_at_contact: Psi,
    window: &[WindowSample],
    aggregate: Aggregate,
    anchor: ContactAnchor,
) -> Result<Option<Localization>, KinematicsError> {
    // The reference is the window's first instant with a base estimate (a dropout of the robot's
    // base sensor can leave the very first without one).
    let base_at_contact = window.iter().find_map(|w| w.base);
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
                let expected = match (anchor, base_at_contact, w.base) {
                    (ContactAnchor::World, Some(at_c), Some(now)) => {
                        world_anchored_isa(&model, w, &at_c, &now)
                    }
                    (ContactAnchor::World, Some(_), None) => None,
                    _ => expected_isa(&model, w.psi, w.psi_dot),
                }?;
                Some(smd(&expected.point, &w.sensed_isa_point))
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
        aggregate: Some(aggregate),
        candidates,
        ..Localization::at_disk(b.disk, b.sigma_m)
    }))
}

/// The candidate's ISA in {B_k(t)} when its contact frame is fixed in {B_1} and the base has
/// moved by ΔB = (R_Δ, p_Δ) since t_c: with the model's end disk p_m and twist (v_m, ω_m) in
/// {B_k(t_c)}, and the base's own twist (v_b, ω_b) written in {B_k(t)},
/// p = R_Δᵀ(p_m − p_Δ), ω = R_Δᵀω_m − ω_b, v = R_Δᵀv_m − v_b − ω_b × p.
fn world_anchored_isa(
    model: &ConstrainedSegment,
    w: &WindowSample,
    at_contact: &BaseMotion,
    now: &BaseMotion,
) -> Option<Isa> {
    let delta = at_contact.pose_in_b1.inverse() * now.pose_in_b1;
    let r_t = delta.rotation.inverse();
    let r_now_t = now.pose_in_b1.rotation.inverse();
    let v_b = r_now_t * now.twist_in_b1.v;
    let w_b = r_now_t * now.twist_in_b1.omega;
    let g = model.end_disk(w.psi);
    let t = model.twist(w.psi, w.psi_dot);
    let p = r_t * (g.p_g_in_b - delta.translation.vector);
    let omega = r_t * t.omega - w_b;
    let v = r_t * t.v - v_b - w_b.cross(&p);
    isa(&p, &Twist { v, omega })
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
