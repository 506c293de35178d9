//! Figs 7–10: μ_1, μ_2, μ_3 of one trial, with ε_k and the instants the paper marks.

use super::{mu_points, sub, y_max};
use crate::detect::WindowEvent;
use crate::pipeline::SmdRecord;
use crate::reproduce::plot::{Mark, MarkKind, TimeFigure, TimePanel, Trace};
use crate::run::TrialResult;

/// What the paper's Figs 7–10 mark on one segment's μ_k(t), from one trial.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SegmentInstants {
    pub segment: usize,
    pub epsilon_mm: f64,
    /// ‖ω‖ crossing ζ upwards ("detection enabled") and downwards ("disabled"), s (the instant
    /// the estimate describes).
    pub gate_on_s: Vec<f64>,
    pub gate_off_s: Vec<f64>,
    /// First true contact (s) and the disk touched.
    pub first_contact_s: Option<f64>,
    pub contact_disk: Option<usize>,
    /// First instant μ_k > ε_k with the gate open, s.
    pub first_over_s: Option<f64>,
    /// The detection window [t_c, t_f] that detected, in estimate time, s.
    pub window_start_s: Option<f64>,
    pub detected_s: Option<f64>,
    /// When the detection was known (newest sample behind it), s: `Results.detected_at_s`.
    pub detected_available_s: Option<f64>,
    pub latency_s: Option<f64>,
    pub localized_disk: Option<usize>,
    /// Largest μ_k with the gate open, mm.
    pub max_gated_mu_mm: Option<f64>,
}

/// The instants of every segment of a trial.
pub fn instants(trial: &TrialResult) -> Vec<SegmentInstants> {
    trial
        .results
        .segments
        .iter()
        .map(|seg| {
            let k = seg.segment;
            let recs: &[SmdRecord] = trial.mu.get(k - 1).map_or(&[], |v| v.as_slice());
            let (mut on, mut off) = (Vec::new(), Vec::new());
            let mut prev = None;
            for r in recs {
                let open = r.step.gate_open;
                if prev.is_some_and(|p| p != open) || (prev.is_none() && open) {
                    if open {
                        on.push(r.step.t_s);
                    } else {
                        off.push(r.step.t_s);
                    }
                }
                prev = Some(open);
            }
            let detection = recs.iter().find_map(|r| match r.step.event {
                Some(WindowEvent::Detected(d)) => Some(d),
                _ => None,
            });
            let truth = trial.ground_truth.iter().find(|g| g.segment == k);
            let first_over_s = recs
                .iter()
                .find(|r| r.step.gate_open && r.step.score.is_some_and(|m| m > r.step.threshold))
                .map(|r| r.step.t_s);
            SegmentInstants {
                segment: k,
                epsilon_mm: seg.epsilon_m.unwrap_or(f64::NAN) * 1e3,
                gate_on_s: on,
                gate_off_s: off,
                first_contact_s: truth.map(|g| g.first_contact_s),
                contact_disk: truth.map(|g| g.disk),
                first_over_s,
                window_start_s: detection.map(|d| d.window_start_t_s),
                detected_s: detection.map(|d| d.detected_t_s),
                detected_available_s: seg.detected_at_s,
                latency_s: trial
                    .latency_s
                    .iter()
                    .find(|l| l.segment == k)
                    .map(|l| l.latency_s),
                localized_disk: seg.localization.as_ref().map(|l| l.disk),
                max_gated_mu_mm: seg.max_gated_smd_m.map(|m| m * 1e3),
            }
        })
        .collect()
}

/// The "detection enabled/disabled" instants (‖ω‖ crossing ζ) of a segment, as marks.
pub(super) fn gate_marks(ins: &SegmentInstants) -> Vec<Mark> {
    let on = ins.gate_on_s.iter().map(|&t| Mark {
        t_s: t,
        kind: MarkKind::GateOn,
        label: format!("detection enabled {t:.2} s"),
        color: 0,
    });
    let off = ins.gate_off_s.iter().map(|&t| Mark {
        t_s: t,
        kind: MarkKind::GateOff,
        label: format!("detection disabled {t:.2} s"),
        color: 0,
    });
    on.chain(off).collect()
}

/// Figs 7–10: μ_1, μ_2, μ_3 of one trial with ε_k and the marked instants.
pub fn smd_figure(title: &str, trial: &TrialResult, duration_s: f64) -> TimeFigure {
    let panels = instants(trial)
        .into_iter()
        .map(|ins| {
            let k = ins.segment;
            let recs: &[SmdRecord] = trial.mu.get(k - 1).map_or(&[], |v| v.as_slice());
            let mut marks = gate_marks(&ins);
            let contact = ins.first_contact_s.zip(ins.contact_disk);
            let instants = [
                contact.map(|(t, d)| (t, MarkKind::Contact, format!("contact {t:.2} s, d{d}"))),
                ins.window_start_s
                    .map(|t| (t, MarkKind::WindowStart, format!("window {t:.2} s"))),
                ins.detected_s
                    .map(|t| (t, MarkKind::Detected, format!("detected {t:.2} s"))),
            ];
            marks.extend(
                instants
                    .into_iter()
                    .flatten()
                    .map(|(t_s, kind, label)| Mark {
                        t_s,
                        kind,
                        label,
                        color: 0,
                    }),
            );
            marks.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
            let note = match (ins.detected_s, ins.localized_disk) {
                (Some(_), loc) => Some(format!(
                    "segment {k}: detected{}{}",
                    ins.latency_s
                        .map_or(String::new(), |l| format!(", latency {l:.2} s")),
                    loc.map_or(String::new(), |d| format!(", localized at disk {d}"))
                )),
                (None, _) => Some(format!(
                    "segment {k}: no detection (max gated μ{} {} mm)",
                    sub(k),
                    ins.max_gated_mu_mm
                        .map_or("–".to_string(), |m| format!("{m:.1}"))
                )),
            };
            TimePanel {
                title: format!(
                    "({}) μ{} of segment {k}",
                    (b'a' + (k - 1) as u8) as char,
                    sub(k)
                ),
                y_desc: format!("μ{} [mm]", sub(k)),
                traces: vec![Trace {
                    label: format!("μ{} (detection enabled)", sub(k)),
                    color: k - 1,
                    points: mu_points(recs),
                    grey_when_closed: true,
                }],
                threshold: Some((
                    ins.epsilon_mm,
                    format!("ε{} = {:.0} mm", sub(k), ins.epsilon_mm),
                )),
                marks,
                t_range_s: (0.0, duration_s),
                y_max: y_max(ins.max_gated_mu_mm, ins.epsilon_mm),
                note,
            }
        })
        .collect();
    TimeFigure {
        title: title.to_string(),
        panels,
    }
}
