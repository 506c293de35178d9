//! Assumptions A3 and A4 measured on the simulated robot, from the true disk poses of a contact
//! run and of its free-motion counterfactual (the same scene without obstacles or reaction) at
//! the same instants.
//!
//! Definitions (segment k touched first at disk j at t_c; t_0 is the last physics step before
//! t_c; t_1 the evaluation instant; G_i the rotation across gap i of segment k, from disk i to
//! disk i + 1, i = 0..N−1; β_i its bending angle; c and f the contact and free runs):
//! - proximal-gap motion (A4: 0): m_i = ∠(G_i^c(t_0)⁻¹ G_i^c(t_1)) for the gaps i < j between
//!   the base and the touched disk; mean and max over them, and the fraction Σm_i / Σf_i of the
//!   free run's motion of the same gaps over the same interval (0: frozen as A4 says,
//!   1: moved as if nothing touched).
//! - distal extra bend: e_i = β_i^c(t_1) − β_i^f(t_1) for the gaps i ≥ j; mean and max. A4's
//!   expectation: the proximal gaps frozen and the segment's total bend held by its backbones,
//!   the distal gaps take the proximal gaps' free increase, Σ_{i<j}(β_i^f(t_1) − β_i^f(t_0)),
//!   shared over the N − j distal gaps.
//! - touched disk in {B_k} (A4: fixed): the change of disk j's pose relative to the segment's
//!   base disk from t_0 to t_1 (mm, °), beside the free run's.
//! - A3, proximal segments 1..k−1: the largest ∠(G^f(t_1)⁻¹ G^c(t_1)) over their gaps, and how
//!   far the constrained segment's base disk is from its free pose at t_1 (mm, °). A3 says a
//!   distal constraint moves them.
//! - A3, distal segments k+1..n: the largest ∠(G^f(t_1)⁻¹ G^c(t_1)) over their gaps. A3 says a
//!   proximal constraint does not move them.
//!
//! Segments touched themselves before t_1 are left out of the other segments' A3 measures.
//! With a reaction (`stop-segment`, `hold-all`) the command departs from the free run's at the
//! first detection; t_1 is then clamped to that instant.

use super::runs::{PoseTrace, Run, Runs, Variant};
use crate::math::Iso3;
use crate::run::run_scenario_observed;
use crate::scenario::{Reaction, Scenario};
use crate::sim::gap_angles_rad;

/// A4 holds when the touched segment's proximal gaps moved at most this fraction of their free
/// motion after contact.
pub const A4_HOLDS_FRACTION: f64 = 0.2;
/// A4 fails when they moved at least this fraction of it.
pub const A4_FAILS_FRACTION: f64 = 0.5;
/// Below this free motion of the proximal gaps (sum over them, °) the fraction is not judged.
pub const MIN_FREE_MOTION_DEG: f64 = 0.5;
/// A3: proximal segments count as moved by a distal constraint above this gap change, °.
pub const A3_MOVED_DEG: f64 = 0.5;
/// A3: distal segments count as unaffected by a proximal constraint below this gap change, °.
pub const A3_UNAFFECTED_DEG: f64 = 0.1;

/// When t_1 is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Instant {
    /// The touched segment's detection (t_f, the end of Algorithm 2's window).
    AtDetection,
    /// The end of the commanded motion.
    EndOfMotion,
}

impl Instant {
    pub fn label(self) -> &'static str {
        match self {
            Self::AtDetection => "at detection",
            Self::EndOfMotion => "end of motion",
        }
    }
}

/// One touched segment of one contact scene at one instant.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct A3A4Row {
    pub scene: String,
    pub segment: usize,
    pub disk: usize,
    pub contact_s: f64,
    pub instant: Instant,
    pub t1_s: f64,
    /// t_1 was clamped to the first reaction.
    pub clamped_by_reaction: bool,
    pub proximal_moved_mean_deg: Option<f64>,
    pub proximal_moved_max_deg: Option<f64>,
    pub proximal_free_mean_deg: Option<f64>,
    pub proximal_fraction_of_free: Option<f64>,
    pub distal_extra_mean_deg: Option<f64>,
    pub distal_extra_max_deg: Option<f64>,
    pub distal_a4_expected_deg: Option<f64>,
    pub disk_moved_mm: f64,
    pub disk_turned_deg: f64,
    pub disk_free_moved_mm: f64,
    pub disk_free_turned_deg: f64,
    pub base_off_free_mm: Option<f64>,
    pub base_off_free_deg: Option<f64>,
    pub proximal_segments_max_deg: Option<f64>,
    pub distal_segments_max_deg: Option<f64>,
}

/// How A4 fares in a row, by the thresholds above.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum A4Verdict {
    Holds,
    Partly,
    Fails,
    /// The free motion of the proximal gaps is too small to compare with.
    NotJudged,
}

impl A3A4Row {
    pub fn a4(&self) -> A4Verdict {
        match (self.proximal_fraction_of_free, self.proximal_free_mean_deg) {
            (Some(f), Some(free)) if free * self.disk as f64 >= MIN_FREE_MOTION_DEG => {
                if f <= A4_HOLDS_FRACTION {
                    A4Verdict::Holds
                } else if f >= A4_FAILS_FRACTION {
                    A4Verdict::Fails
                } else {
                    A4Verdict::Partly
                }
            }
            _ => A4Verdict::NotJudged,
        }
    }
}

fn deg(a: f64) -> f64 {
    a.to_degrees()
}

fn gap_rotations(disks: &[Iso3]) -> Vec<crate::math::Quat> {
    disks
        .windows(2)
        .map(|w| w[0].rotation.inverse() * w[1].rotation)
        .collect()
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn max(v: &[f64]) -> Option<f64> {
    v.iter()
        .cloned()
        .fold(None, |m, x| Some(m.map_or(x, |m: f64| m.max(x))))
}

/// The rows of one contact run (every touched segment, both instants).
pub fn measure(scenario: &Scenario, run: &Run, free: &Run) -> Vec<A3A4Row> {
    let (Some(tc), Some(tf)) = (&run.trace, &free.trace) else {
        return Vec::new();
    };
    let trial = &run.trial;
    let reaction_s = (scenario.reaction != Reaction::None)
        .then(|| {
            trial
                .results
                .segments
                .iter()
                .filter_map(|s| s.detected_at_s)
                .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.min(t))))
                .map(|t| t + trial.tracker_latency_s)
        })
        .flatten();
    let instants = super::figures::instants(trial);
    let end_s = scenario.trajectory.end_s().min(scenario.duration_s);
    let mut rows = Vec::new();
    for g in &trial.ground_truth {
        let k = g.segment;
        let detected = instants
            .iter()
            .find(|s| s.segment == k)
            .and_then(|s| s.detected_s);
        for (instant, t) in [
            (Instant::AtDetection, detected),
            (Instant::EndOfMotion, Some(end_s)),
        ] {
            let Some(mut t1) = t else { continue };
            let mut clamped = false;
            if let Some(r) = reaction_s {
                if t1 > r {
                    t1 = r;
                    clamped = true;
                }
            }
            // A clamped end of motion that falls on the detection says nothing new.
            let repeats = rows
                .last()
                .is_some_and(|r: &A3A4Row| r.segment == k && clamped && (r.t1_s - t1).abs() < 0.05);
            if repeats {
                continue;
            }
            if let Some(row) = measure_one(trial, g, instant, t1, clamped, tc, tf) {
                rows.push(row);
            }
        }
    }
    rows
}

fn measure_one(
    trial: &crate::run::TrialResult,
    g: &crate::run::GroundTruth,
    instant: Instant,
    t1: f64,
    clamped: bool,
    tc: &PoseTrace,
    tf: &PoseTrace,
) -> Option<A3A4Row> {
    let (k, j) = (g.segment, g.disk);
    let contact_idx = tc.index_at(g.first_contact_s)?;
    let t0 = tc.snapshots[contact_idx.saturating_sub(1)].t_s;
    if t1 <= t0 {
        return None;
    }
    let (c0, c1) = (
        &tc.snapshots[tc.index_at(t0)?],
        &tc.snapshots[tc.index_at(t1)?],
    );
    let (f0, f1) = (
        &tf.snapshots[tf.index_at(t0)?],
        &tf.snapshots[tf.index_at(t1)?],
    );
    let n_seg = c1.disks.len();
    let (gc0, gc1) = (
        gap_rotations(&c0.disks[k - 1]),
        gap_rotations(&c1.disks[k - 1]),
    );
    let (gf0, gf1) = (
        gap_rotations(&f0.disks[k - 1]),
        gap_rotations(&f1.disks[k - 1]),
    );
    let n = gc0.len();
    let moved: Vec<f64> = (0..j.min(n))
        .map(|i| deg(gc0[i].angle_to(&gc1[i])))
        .collect();
    let free_moved: Vec<f64> = (0..j.min(n))
        .map(|i| deg(gf0[i].angle_to(&gf1[i])))
        .collect();
    let free_sum: f64 = free_moved.iter().sum();
    let fraction = (free_sum > 0.0).then(|| moved.iter().sum::<f64>() / free_sum);
    let (bc1, bf0, bf1) = (gap_angles_rad(c1), gap_angles_rad(f0), gap_angles_rad(f1));
    let extra: Vec<f64> = (j..n).map(|i| deg(bc1[k - 1][i] - bf1[k - 1][i])).collect();
    let a4_expected = (j < n).then(|| {
        let inc: f64 = (0..j).map(|i| bf1[k - 1][i] - bf0[k - 1][i]).sum();
        deg(inc) / (n - j) as f64
    });
    let rel = |s: &crate::sim::Snapshot| s.disks[k - 1][0].inverse() * s.disks[k - 1][j];
    let change = |a: Iso3, b: Iso3| {
        (
            (b.translation.vector - a.translation.vector).norm() * 1e3,
            deg(a.rotation.angle_to(&b.rotation)),
        )
    };
    let (disk_mm, disk_deg) = change(rel(c0), rel(c1));
    let (free_mm, free_deg) = change(rel(f0), rel(f1));
    let touched_by = |s: usize| {
        trial
            .ground_truth
            .iter()
            .any(|h| h.segment == s && h.first_contact_s <= t1)
    };
    let seg_off_free = |s: usize| -> f64 {
        let (a, b) = (
            gap_rotations(&c1.disks[s - 1]),
            gap_rotations(&f1.disks[s - 1]),
        );
        a.iter()
            .zip(&b)
            .map(|(x, y)| deg(x.angle_to(y)))
            .fold(0.0, f64::max)
    };
    let proximal: Vec<f64> = (1..k)
        .filter(|&s| !touched_by(s))
        .map(seg_off_free)
        .collect();
    let distal: Vec<f64> = (k + 1..=n_seg)
        .filter(|&s| !touched_by(s))
        .map(seg_off_free)
        .collect();
    let (base_mm, base_deg) = if k > 1 {
        let (a, b) = change(c1.disks[k - 1][0], f1.disks[k - 1][0]);
        (Some(a), Some(b))
    } else {
        (None, None)
    };
    Some(A3A4Row {
        scene: trial.scenario.clone(),
        segment: k,
        disk: j,
        contact_s: g.first_contact_s,
        instant,
        t1_s: t1,
        clamped_by_reaction: clamped,
        proximal_moved_mean_deg: mean(&moved),
        proximal_moved_max_deg: max(&moved),
        proximal_free_mean_deg: mean(&free_moved),
        proximal_fraction_of_free: fraction,
        distal_extra_mean_deg: mean(&extra),
        distal_extra_max_deg: max(&extra),
        distal_a4_expected_deg: a4_expected,
        disk_moved_mm: disk_mm,
        disk_turned_deg: disk_deg,
        disk_free_moved_mm: free_mm,
        disk_free_turned_deg: free_deg,
        base_off_free_mm: base_mm,
        base_off_free_deg: base_deg,
        proximal_segments_max_deg: max(&proximal),
        distal_segments_max_deg: max(&distal),
    })
}

/// Runs trial 0 of `scenario` (with its own seed) and its free counterfactual
/// ([`super::free_counterfactual`]), recording the true disk poses, and measures A3 and A4 on
/// them: [`measure`] for one scene outside the report (`examples/a3a4.rs`).
pub fn measure_scenario(scenario: &Scenario) -> Result<Vec<A3A4Row>, crate::run::RunError> {
    let recorded = |s: &Scenario, variant: Variant| {
        let mut trace = PoseTrace::default();
        run_scenario_observed(s, 0, s.seed, &mut trace).map(|trial| Run {
            scene: s.name.clone(),
            variant,
            trial,
            trace: Some(trace),
        })
    };
    let run = recorded(scenario, Variant::AsScene)?;
    let free = recorded(&super::free_counterfactual(scenario), Variant::Free)?;
    Ok(measure(scenario, &run, &free))
}

/// Every contact scene of the report, in the order given.
pub fn measure_all(runs: &Runs, scenes: &[String]) -> Vec<A3A4Row> {
    let mut rows = Vec::new();
    for name in scenes {
        let (Some(run), Some(free), Some(s)) =
            (runs.first(name), runs.free(name), runs.scenes.get(name))
        else {
            continue;
        };
        rows.extend(measure(s, run, free));
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(fraction: Option<f64>, free_mean: Option<f64>, disk: usize) -> A3A4Row {
        A3A4Row {
            scene: "s".into(),
            segment: 2,
            disk,
            contact_s: 1.0,
            instant: Instant::EndOfMotion,
            t1_s: 2.0,
            clamped_by_reaction: false,
            proximal_moved_mean_deg: None,
            proximal_moved_max_deg: None,
            proximal_free_mean_deg: free_mean,
            proximal_fraction_of_free: fraction,
            distal_extra_mean_deg: None,
            distal_extra_max_deg: None,
            distal_a4_expected_deg: None,
            disk_moved_mm: 0.0,
            disk_turned_deg: 0.0,
            disk_free_moved_mm: 0.0,
            disk_free_turned_deg: 0.0,
            base_off_free_mm: None,
            base_off_free_deg: None,
            proximal_segments_max_deg: None,
            distal_segments_max_deg: None,
        }
    }

    #[test]
    fn the_a4_verdict_follows_the_stated_thresholds() {
        assert_eq!(row(Some(0.1), Some(1.0), 3).a4(), A4Verdict::Holds);
        assert_eq!(row(Some(0.3), Some(1.0), 3).a4(), A4Verdict::Partly);
        assert_eq!(row(Some(0.8), Some(1.0), 3).a4(), A4Verdict::Fails);
        // Three gaps of 0.1° free motion: 0.3° < 0.5°, too little to judge.
        assert_eq!(row(Some(0.8), Some(0.1), 3).a4(), A4Verdict::NotJudged);
    }
}
