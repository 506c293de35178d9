//! The data of Figs 4, 7–11 read off the runs: μ_k(t), the instants the paper marks, and the
//! axodes. Plain numbers; `plot.rs` draws them.

use super::plot::{AxodeFigure, AxodePanel, Line3, Mark, MarkKind, TimeFigure, TimePanel, Trace};
use super::runs::{PoseTrace, Run};
use crate::detect::WindowEvent;
use crate::math::Iso3;
use crate::pipeline::SmdRecord;
use crate::run::TrialResult;
use crate::scenario::Scenario;

const SUB: [&str; 10] = ["₀", "₁", "₂", "₃", "₄", "₅", "₆", "₇", "₈", "₉"];

/// k as a subscript (μ₁).
pub fn sub(k: usize) -> String {
    k.to_string()
        .chars()
        .map(|c| SUB[c.to_digit(10).unwrap_or(0) as usize])
        .collect()
}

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
                epsilon_mm: seg.epsilon_m * 1e3,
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
fn gate_marks(ins: &SegmentInstants) -> Vec<Mark> {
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

fn mu_points(recs: &[SmdRecord]) -> Vec<(f64, f64, bool)> {
    recs.iter()
        .filter_map(|r| {
            r.step
                .score
                .map(|m| (r.step.t_s, m * 1e3, r.step.gate_open))
        })
        .collect()
}

/// The y range of a μ panel: room above the larger of the gated peak and ε, at least 2ε, at
/// most 6ε (gate-closed noise is drawn at the top edge beyond it).
fn y_max(max_gated_mm: Option<f64>, epsilon_mm: f64) -> f64 {
    let top = max_gated_mm.unwrap_or(0.0).max(epsilon_mm) * 1.25;
    top.clamp(2.0 * epsilon_mm, 6.0 * epsilon_mm)
}

/// Figs 7–10: μ_1, μ_2, μ_3 of one trial with ε_k and the marked instants.
pub fn smd_figure(title: &str, trial: &TrialResult, duration_s: f64) -> TimeFigure {
    let panels = instants(trial)
        .into_iter()
        .map(|ins| {
            let k = ins.segment;
            let recs: &[SmdRecord] = trial.mu.get(k - 1).map_or(&[], |v| v.as_slice());
            let mut marks = gate_marks(&ins);
            if let (Some(t), Some(d)) = (ins.first_contact_s, ins.contact_disk) {
                marks.push(Mark {
                    t_s: t,
                    kind: MarkKind::Contact,
                    label: format!("contact {t:.2} s, d{d}"),
                    color: 0,
                });
            }
            if let Some(t) = ins.window_start_s {
                marks.push(Mark {
                    t_s: t,
                    kind: MarkKind::WindowStart,
                    label: format!("window {t:.2} s"),
                    color: 0,
                });
            }
            if let Some(t) = ins.detected_s {
                marks.push(Mark {
                    t_s: t,
                    kind: MarkKind::Detected,
                    label: format!("detected {t:.2} s"),
                    color: 0,
                });
            }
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
    let mut traces = Vec::new();
    let mut ticks = Vec::new();
    let mut detected = Vec::new();
    let mut latencies = Vec::new();
    let mut other_first = 0;
    let mut max_gated: Option<f64> = None;
    let mut eps = 0.0;
    for (i, t) in trials.iter().enumerate() {
        let ins = instants(t);
        let Some(me) = ins.iter().find(|s| s.segment == k) else {
            continue;
        };
        eps = me.epsilon_mm;
        max_gated = match (max_gated, me.max_gated_mu_mm) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        let recs: &[SmdRecord] = t.mu.get(k - 1).map_or(&[], |v| v.as_slice());
        traces.push(Trace {
            label: format!("trial {} (seed {})", t.trial, t.seed),
            color: i,
            points: mu_points(recs),
            grey_when_closed: false,
        });
        if let Some(d) = me.detected_s {
            ticks.push(Mark {
                t_s: d,
                kind: MarkKind::Tick,
                label: String::new(),
                color: i,
            });
        }
        if let Some(d) = me.detected_available_s {
            detected.push(d);
            if t.results.detection_order.first().is_some_and(|&f| f != k) {
                other_first += 1;
            }
        }
        if let Some(l) = me.latency_s {
            latencies.push(l);
        }
    }
    let spread_s = (detected.len() >= 2).then(|| {
        detected.iter().cloned().fold(f64::MIN, f64::max)
            - detected.iter().cloned().fold(f64::MAX, f64::min)
    });
    let stats = Repeatability {
        segment: k,
        trials: trials.len(),
        detected_at_s: detected.clone(),
        spread_s,
        latency_s: latencies,
        other_first,
    };
    let first = trials.first().map(|t| instants(t));
    let mut marks = Vec::new();
    if let Some(me) = first
        .as_ref()
        .and_then(|v| v.iter().find(|s| s.segment == k).cloned())
    {
        marks.extend(gate_marks(&me));
        if let Some(t) = me.first_contact_s {
            marks.push(Mark {
                t_s: t,
                kind: MarkKind::Contact,
                label: format!("contact {t:.2} s"),
                color: 0,
            });
        }
    }
    let spread_text = match spread_s {
        Some(s) => format!(
            "detection instants {:.2}–{:.2} s: spread {s:.3} s over {} detecting trials (paper: {:.2} s over {})",
            detected.iter().cloned().fold(f64::MAX, f64::min),
            detected.iter().cloned().fold(f64::MIN, f64::max),
            detected.len(),
            super::paper::FIG_11_SPREAD_S,
            super::paper::FIG_11_TRIALS
        ),
        None => format!(
            "{} of {} trials detected: no spread (paper: {:.2} s over {})",
            detected.len(),
            trials.len(),
            super::paper::FIG_11_SPREAD_S,
            super::paper::FIG_11_TRIALS
        ),
    };
    let ymax = y_max(max_gated, eps);
    let mut all_marks = marks.clone();
    all_marks.extend(ticks.iter().cloned());
    let full = TimePanel {
        title: format!(
            "(a) μ{} of segment {k}, {} trials overlaid",
            sub(k),
            trials.len()
        ),
        y_desc: format!("μ{} [mm]", sub(k)),
        traces: traces.clone(),
        threshold: Some((eps, format!("ε{} = {eps:.0} mm", sub(k)))),
        marks: all_marks,
        t_range_s: (0.0, duration_s),
        y_max: ymax,
        note: None,
    };
    let (z0, z1) = if detected.is_empty() {
        (0.0, duration_s)
    } else {
        let lo = detected.iter().cloned().fold(f64::MAX, f64::min);
        let hi = detected.iter().cloned().fold(f64::MIN, f64::max);
        // From just before the first contact (or 1 s before the first detection) to just after
        // the last detection.
        let contact = first
            .as_ref()
            .and_then(|v| v.iter().find(|s| s.segment == k))
            .and_then(|s| s.first_contact_s)
            .unwrap_or(lo - 0.8);
        (
            (contact - 0.2).min(lo - 0.5).max(0.0),
            (hi + 0.5).min(duration_s),
        )
    };
    let mut zoom_marks: Vec<Mark> = marks
        .into_iter()
        .filter(|m| m.t_s >= z0 && m.t_s <= z1)
        .collect();
    zoom_marks.extend(ticks);
    let zoom = TimePanel {
        title: format!("(b) the same, {z0:.1}–{z1:.1} s; ticks at the top: each trial's detection"),
        y_desc: format!("μ{} [mm]", sub(k)),
        traces: traces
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
        note: Some(spread_text),
    };
    (
        TimeFigure {
            title: title.to_string(),
            panels: vec![full, zoom],
        },
        stats,
    )
}

/// Fig 4's numbers, per sensor.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AxodeStats {
    pub sensor: String,
    pub segment: usize,
    /// Median μ_k with the gate open and with it closed, mm.
    pub median_mu_gate_open_mm: Option<f64>,
    pub median_mu_gate_closed_mm: Option<f64>,
    /// Sensed ISAs drawn, and how many of them pass entirely outside the view.
    pub sensed_isas: usize,
    pub sensed_outside_view: usize,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

/// Segment k's disks in its base frame {B_k}, mm, at the step nearest `t_s`.
fn backbone(trace: &PoseTrace, k: usize, t_s: f64) -> Option<Vec<[f64; 3]>> {
    let snap = &trace.snapshots[trace.index_at(t_s)?];
    let disks = snap.disks.get(k - 1)?;
    let base: Iso3 = *disks.first()?;
    Some(
        disks
            .iter()
            .map(|d| {
                let p = (base.inverse() * d).translation.vector * 1e3;
                [p.x, p.y, p.z]
            })
            .collect(),
    )
}

/// Fig 4: the expected and sensed axodes of segment k in {B_k}, ideal sensor beside noisy one.
pub fn axode_figure(
    title: &str,
    scenario: &Scenario,
    segment: usize,
    ideal: &Run,
    noisy: &Run,
    noisy_label: &str,
) -> (AxodeFigure, Vec<AxodeStats>) {
    let k = segment;
    let robot_len_mm = ideal
        .trace
        .as_ref()
        .and_then(|tr| backbone(tr, k, 0.0))
        .map(|b| {
            b.windows(2)
                .map(|w| {
                    let d = [w[1][0] - w[0][0], w[1][1] - w[0][1], w[1][2] - w[0][2]];
                    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                })
                .sum::<f64>()
        })
        .unwrap_or(50.0);
    // Look at the bending plane face-on at mid-motion: the plane's in-plane direction
    // Rz(−δ)x̂ points right.
    let mid = 0.5 * scenario.trajectory.end_s();
    let delta = scenario.trajectory.at(mid).0[k - 1].delta;
    let dir = (delta.cos(), -delta.sin());
    // Face-on to that plane, turned 40° about z and raised 25° so that the axes, which lie
    // across the plane, show their spread.
    let azimuth_deg = (-dir.0).atan2(dir.1).to_degrees() - 40.0;
    let elevation_deg = 25.0;
    let mid_backbone = ideal.trace.as_ref().and_then(|tr| backbone(tr, k, mid));
    let center = mid_backbone
        .as_ref()
        .map(|b| {
            let n = b.len() as f64;
            let c = b
                .iter()
                .fold([0.0; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]);
            [c[0] / n, c[1] / n, c[2] / n]
        })
        .unwrap_or([0.0, 0.0, 0.5 * robot_len_mm]);
    let half_width_mm = robot_len_mm;
    let half_len = 0.4 * robot_len_mm;
    let mut panels = Vec::new();
    let mut stats = Vec::new();
    for (run, name, letter) in [(ideal, "ideal", 'a'), (noisy, noisy_label, 'b')] {
        let recs: &[SmdRecord] = run.trial.mu.get(k - 1).map_or(&[], |v| v.as_slice());
        let mut lines = Vec::new();
        let mut expected_lines = Vec::new();
        let mut sensed = 0;
        let mut outside = 0;
        let line = |isa: &crate::screw::Isa| {
            let p = isa.point * 1e3;
            let d = isa.direction * half_len;
            (
                [p.x - d.x, p.y - d.y, p.z - d.z],
                [p.x + d.x, p.y + d.y, p.z + d.z],
            )
        };
        // Every second estimate keeps the figure legible (40 axes per second at 80 Hz).
        for r in recs.iter().step_by(2) {
            let faint = !r.step.gate_open;
            if let Some(isa) = &r.step.isa_expected {
                let (a, b) = line(isa);
                expected_lines.push(Line3 {
                    a,
                    b,
                    color: 0,
                    faint,
                });
            }
            if let Some(isa) = &r.step.isa_sensed {
                let (a, b) = line(isa);
                sensed += 1;
                let dist = (isa.point * 1e3
                    - crate::math::Vec3::new(center[0], center[1], center[2]))
                .norm();
                if dist > half_width_mm * 3f64.sqrt() + half_len {
                    outside += 1;
                }
                lines.push(Line3 {
                    a,
                    b,
                    color: 1,
                    faint,
                });
            }
        }
        // The expected axode on top of the sensed one.
        lines.extend(expected_lines);
        let gated: Vec<f64> = recs
            .iter()
            .filter(|r| r.step.gate_open)
            .filter_map(|r| r.step.score.map(|m| m * 1e3))
            .collect();
        let closed: Vec<f64> = recs
            .iter()
            .filter(|r| !r.step.gate_open)
            .filter_map(|r| r.step.score.map(|m| m * 1e3))
            .collect();
        let st = AxodeStats {
            sensor: name.to_string(),
            segment: k,
            median_mu_gate_open_mm: median(gated),
            median_mu_gate_closed_mm: median(closed),
            sensed_isas: sensed,
            sensed_outside_view: outside,
        };
        let mut polylines = Vec::new();
        if let Some(tr) = &run.trace {
            for t in [0.0, mid, scenario.trajectory.end_s()] {
                if let Some(b) = backbone(tr, k, t) {
                    polylines.push(b);
                }
            }
        }
        panels.push(AxodePanel {
            title: format!("({letter}) {name} sensor"),
            lines,
            polylines,
            note: Some(format!(
                "median μ{}: {} mm with ‖ω‖ > ζ, {} mm with ‖ω‖ ≤ ζ\n{} of {} sensed ISAs pass outside the view",
                sub(k),
                st.median_mu_gate_open_mm
                    .map_or("–".into(), |m| format!("{m:.1}")),
                st.median_mu_gate_closed_mm
                    .map_or("–".into(), |m| format!("{m:.1}")),
                st.sensed_outside_view,
                st.sensed_isas
            )),
        });
        stats.push(st);
    }
    (
        AxodeFigure {
            title: title.to_string(),
            panels,
            azimuth_deg,
            elevation_deg,
            half_width_mm,
            center_mm: center,
            legend: vec![
                (0, "expected ISA (model, commanded dψ/dt)".to_string()),
                (1, "sensed ISA (tracker)".to_string()),
                (
                    7,
                    "light: ‖ω‖ ≤ ζ = 0.1 rad/s (the paper's dashed)".to_string(),
                ),
            ],
        },
        stats,
    )
}
