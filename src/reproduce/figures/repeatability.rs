//! Fig 11: segment k's μ_k of every trial overlaid, with how far apart the detections fall.

use super::smd::{gate_marks, instants};
use super::{mu_points, sub, y_max};
use crate::pipeline::SmdRecord;
use crate::reproduce::paper;
use crate::reproduce::plot::{Mark, MarkKind, TimeFigure, TimePanel, Trace};
use crate::run::TrialResult;

/// Fig 11's numbers.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Repeatability {
    pub segment: usize,
    pub trials: usize,
    /// Detection instants (`detected_at_s`) of the trials that detected, trial order.
    pub detected_at_s: Vec<f64>,
    /// max − min of those, s (None with fewer than two).
    pub spread_s: Option<f64>,
    pub latency_s: Vec<f64>,
    /// Trials in which another segment detected before `segment`.
    pub other_first: usize,
}

/// Fig 11: μ_k of every trial overlaid, each trial's detection instant ticked, and a zoom on
/// the detections.
pub fn repeatability_figure(
    title: &str,
    trials: &[&TrialResult],
    segment: usize,
    duration_s: f64,
) -> (TimeFigure, Repeatability) {
    let k = segment;
    let o = overlay(trials, k);
    let detected = &o.detected;
    let spread_s = (detected.len() >= 2).then(|| {
        detected.iter().cloned().fold(f64::MIN, f64::max)
            - detected.iter().cloned().fold(f64::MAX, f64::min)
    });
    let stats = Repeatability {
        segment: k,
        trials: trials.len(),
        detected_at_s: detected.clone(),
        spread_s,
        latency_s: o.latencies,
        other_first: o.other_first,
    };
    // The first trial's gate and contact instants stand for all (the trials differ in noise).
    let first = trials
        .first()
        .and_then(|t| instants(t).into_iter().find(|s| s.segment == k));
    let mut marks = Vec::new();
    if let Some(me) = &first {
        marks.extend(gate_marks(me));
        if let Some(t) = me.first_contact_s {
            marks.push(Mark {
                t_s: t,
                kind: MarkKind::Contact,
                label: format!("contact {t:.2} s"),
                color: 0,
            });
        }
    }
    let (eps, ymax) = (o.eps, y_max(o.max_gated, o.eps));
    let mut all_marks = marks.clone();
    all_marks.extend(o.ticks.iter().cloned());
    let full = TimePanel {
        title: format!(
            "(a) μ{} of segment {k}, {} trials overlaid",
            sub(k),
            trials.len()
        ),
        y_desc: format!("μ{} [mm]", sub(k)),
        traces: o.traces.clone(),
        threshold: Some((eps, format!("ε{} = {eps:.0} mm", sub(k)))),
        marks: all_marks,
        t_range_s: (0.0, duration_s),
        y_max: ymax,
        note: None,
    };
    let (z0, z1) = zoom_range_s(
        detected,
        first.as_ref().and_then(|s| s.first_contact_s),
        duration_s,
    );
    let mut zoom_marks: Vec<Mark> = marks
        .into_iter()
        .filter(|m| m.t_s >= z0 && m.t_s <= z1)
        .collect();
    zoom_marks.extend(o.ticks);
    let zoom = TimePanel {
        title: format!("(b) the same, {z0:.1}–{z1:.1} s; ticks at the top: each trial's detection"),
        y_desc: format!("μ{} [mm]", sub(k)),
        traces: o
            .traces
            .into_iter()
            .map(|mut t| {
                t.points.retain(|p| p.0 >= z0 && p.0 <= z1);
                t.label.clear();
                t
            })
            .collect(),
        threshold: Some((eps, format!("ε{} = {eps:.0} mm", sub(k)))),
        marks: zoom_marks,
        t_range_s: (z0, z1),
        y_max: ymax,
        note: Some(spread_text(spread_s, detected, trials.len())),
    };
    (
        TimeFigure {
            title: title.to_string(),
            panels: vec![full, zoom],
        },
        stats,
    )
}

/// Segment k across the trials: each trial's μ_k trace and detection tick, and what Fig 11
/// counts.
struct Overlay {
    traces: Vec<Trace>,
    ticks: Vec<Mark>,
    /// `detected_at_s` of the trials that detected, trial order.
    detected: Vec<f64>,
    latencies: Vec<f64>,
    /// Trials in which another segment detected first.
    other_first: usize,
    /// Largest μ_k with the gate open over all trials, mm.
    max_gated: Option<f64>,
    /// ε_k, mm (the same in every trial).
    eps: f64,
}

fn overlay(trials: &[&TrialResult], k: usize) -> Overlay {
    let mut o = Overlay {
        traces: Vec::new(),
        ticks: Vec::new(),
        detected: Vec::new(),
        latencies: Vec::new(),
        other_first: 0,
        max_gated: None,
        eps: 0.0,
    };
    for (i, t) in trials.iter().enumerate() {
        let ins = instants(t);
        let Some(me) = ins.iter().find(|s| s.segment == k) else {
            continue;
        };
        o.eps = me.epsilon_mm;
        o.max_gated = match (o.max_gated, me.max_gated_mu_mm) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        let recs: &[SmdRecord] = t.mu.get(k - 1).map_or(&[], |v| v.as_slice());
        o.traces.push(Trace {
            label: format!("trial {} (seed {})", t.trial, t.seed),
            color: i,
            points: mu_points(recs),
            grey_when_closed: false,
        });
        if let Some(d) = me.detected_s {
            o.ticks.push(Mark {
                t_s: d,
                kind: MarkKind::Tick,
                label: String::new(),
                color: i,
            });
        }
        if let Some(d) = me.detected_available_s {
            o.detected.push(d);
            if t.results.detection_order.first().is_some_and(|&f| f != k) {
                o.other_first += 1;
            }
        }
        if let Some(l) = me.latency_s {
            o.latencies.push(l);
        }
    }
    o
}

/// The zoomed panel's time range, s: from just before the first contact (or 1 s before the
/// first detection) to just after the last detection; the whole run when nothing detected.
fn zoom_range_s(detected: &[f64], first_contact_s: Option<f64>, duration_s: f64) -> (f64, f64) {
    if detected.is_empty() {
        return (0.0, duration_s);
    }
    let lo = detected.iter().cloned().fold(f64::MAX, f64::min);
    let hi = detected.iter().cloned().fold(f64::MIN, f64::max);
    let contact = first_contact_s.unwrap_or(lo - 0.8);
    (
        (contact - 0.2).min(lo - 0.5).max(0.0),
        (hi + 0.5).min(duration_s),
    )
}

/// The zoomed panel's note: the spread of the detection instants against the paper's.
fn spread_text(spread_s: Option<f64>, detected: &[f64], trials: usize) -> String {
    match spread_s {
        Some(s) => format!(
            "detection instants {:.2}–{:.2} s: spread {s:.3} s over {} detecting trials (paper: {:.2} s over {})",
            detected.iter().cloned().fold(f64::MAX, f64::min),
            detected.iter().cloned().fold(f64::MIN, f64::max),
            detected.len(),
            paper::FIG_11_SPREAD_S,
            paper::FIG_11_TRIALS
        ),
        None => format!(
            "{} of {trials} trials detected: no spread (paper: {:.2} s over {})",
            detected.len(),
            paper::FIG_11_SPREAD_S,
            paper::FIG_11_TRIALS
        ),
    }
}
