//! Scoring a trial against its scenario's `[expect]` block.

use crate::method::MethodConfig;
use crate::results::{Latency, Results, TrialResult};
use crate::scenario::{Expect, Scenario};

/// Whether a trial met its expectations, and every way it did not.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Verdict {
    pub scenario: String,
    pub trial: usize,
    pub seed: u64,
    pub passed: bool,
    pub failures: Vec<String>,
}

/// Checks one trial: the paper's method (the document at its top) against the scene's
/// `[expect]`, and every method of `[expect.method."…"]` against its own document (the trial
/// must have run them: [`check_methods`]). A detection is false when its segment was never truly
/// touched before it detected, unless it is a distal contact's effect (A3,
/// [`Results::distal_effect`](crate::results::Results::distal_effect)).
pub fn check_trial(scenario: &Scenario, trial: &TrialResult) -> Verdict {
    let mut failures = check_document(&scenario.expect, &trial.results, &trial.latency_s, trial);
    for m in &scenario.expect.methods {
        match trial
            .methods
            .iter()
            .find(|d| d.results.method.label == m.label)
        {
            Some(doc) => failures.extend(
                check_document(&m.expect, &doc.results, &doc.latency_s, trial)
                    .into_iter()
                    .map(|f| format!("{}: {f}", m.label)),
            ),
            None => failures.push(format!("{}: the trial did not run it", m.label)),
        }
    }
    Verdict {
        scenario: scenario.name.clone(),
        trial: trial.trial,
        seed: trial.seed,
        passed: failures.is_empty(),
        failures,
    }
}

/// The methods a trial must run for [`check_trial`]: none when the scene expects nothing of
/// other methods, else the paper's (the scene's own pipeline, first) and each expected one.
pub fn check_methods(scenario: &Scenario) -> Vec<MethodConfig> {
    if scenario.expect.methods.is_empty() {
        return Vec::new();
    }
    let paper = MethodConfig::default_of(&crate::method::paper::PAPER);
    std::iter::once(paper)
        .chain(
            scenario
                .expect
                .methods
                .iter()
                .map(|m| MethodConfig::parse(&m.label).expect("checked when the scene loaded")),
        )
        .collect()
}

/// What of `e` one method's document `r` (with its latencies) misses.
fn check_document(
    e: &Expect,
    r: &Results,
    latency_s: &[Latency],
    trial: &TrialResult,
) -> Vec<String> {
    let mut failures = Vec::new();
    let seg = |k: usize| r.segments.iter().find(|s| s.segment == k);
    let truth = |k: usize| trial.ground_truth.iter().find(|g| g.segment == k);
    for &k in &e.detect {
        if !seg(k).is_some_and(|s| s.detected) {
            failures.push(format!("segment {k} did not detect"));
        }
    }
    for &(k, bound) in &e.max_latency_s {
        match latency_s.iter().find(|l| l.segment == k) {
            Some(l) if l.latency_s <= bound => {}
            Some(l) => failures.push(format!(
                "segment {k}: latency {:.3} s over the bound {bound:.3} s",
                l.latency_s
            )),
            None => failures.push(format!(
                "segment {k}: no latency (no detection or no true contact)"
            )),
        }
    }
    if let Some(tol) = e.localization_tolerance_disks {
        for &k in &e.detect {
            let (Some(s), Some(g)) = (seg(k), truth(k)) else {
                continue;
            };
            match &s.localization {
                Some(loc) if loc.disk.abs_diff(g.disk) <= tol => {}
                Some(loc) => failures.push(format!(
                    "segment {k}: localized at disk {}, truly touched at disk {} (tolerance {tol})",
                    loc.disk, g.disk
                )),
                None if s.detected => {
                    failures.push(format!("segment {k}: detected but not localized"))
                }
                None => {}
            }
        }
    }
    if e.no_false_detections {
        for s in r.segments.iter().filter(|s| s.detected) {
            let touched_before = truth(s.segment)
                .zip(s.detected_at_s)
                .is_some_and(|(g, d)| g.first_contact_s <= d + trial.tracker_latency_s);
            let explained = s
                .detected_at_s
                .is_some_and(|d| r.distal_effect(s.segment, d, &trial.ground_truth));
            if !touched_before && !explained {
                failures.push(format!("segment {}: false detection", s.segment));
            }
        }
    }
    failures
}
