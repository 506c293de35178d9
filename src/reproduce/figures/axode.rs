//! Fig 4: the expected and sensed axodes of one segment in its base frame, ideal sensor beside
//! a noisy one.

use super::sub;
use crate::math::Iso3;
use crate::pipeline::SmdRecord;
use crate::reproduce::plot::{AxodeFigure, AxodePanel, Line3};
use crate::reproduce::runs::{PoseTrace, Run};
use crate::scenario::Scenario;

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
    let view = View::new(scenario, k, ideal);
    let mut panels = Vec::new();
    let mut stats = Vec::new();
    for (run, name, letter) in [(ideal, "ideal", 'a'), (noisy, noisy_label, 'b')] {
        let (panel, st) = axode_panel(scenario, k, &view, run, name, letter);
        panels.push(panel);
        stats.push(st);
    }
    (
        AxodeFigure {
            title: title.to_string(),
            panels,
            azimuth_deg: view.azimuth_deg,
            elevation_deg: view.elevation_deg,
            half_width_mm: view.half_width_mm,
            center_mm: view.center_mm,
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

/// Where Fig 4 looks from and what it shows, shared by both panels.
struct View {
    /// Mid-motion, s: the instant the view is chosen at.
    mid_s: f64,
    azimuth_deg: f64,
    elevation_deg: f64,
    /// The segment's backbone centroid at mid-motion, mm in {B_k}.
    center_mm: [f64; 3],
    /// Half-width of the square view, mm (the segment's length).
    half_width_mm: f64,
    /// Half-length of each ISA segment drawn, mm.
    half_len_mm: f64,
}

impl View {
    /// The view of segment k, sized by its length in the ideal run's first snapshot.
    fn new(scenario: &Scenario, k: usize, ideal: &Run) -> Self {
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
        let center_mm = mid_backbone
            .as_ref()
            .map(|b| {
                let n = b.len() as f64;
                let c = b
                    .iter()
                    .fold([0.0; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]);
                [c[0] / n, c[1] / n, c[2] / n]
            })
            .unwrap_or([0.0, 0.0, 0.5 * robot_len_mm]);
        View {
            mid_s: mid,
            azimuth_deg,
            elevation_deg,
            center_mm,
            half_width_mm: robot_len_mm,
            half_len_mm: 0.4 * robot_len_mm,
        }
    }
}

/// The panel of one run (`name` sensor, panel `letter`) and its numbers.
fn axode_panel(
    scenario: &Scenario,
    k: usize,
    view: &View,
    run: &Run,
    name: &str,
    letter: char,
) -> (AxodePanel, AxodeStats) {
    let recs: &[SmdRecord] = run.trial.mu.get(k - 1).map_or(&[], |v| v.as_slice());
    let (lines, sensed, outside) = isa_lines(recs, view);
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
        for t in [0.0, view.mid_s, scenario.trajectory.end_s()] {
            if let Some(b) = backbone(tr, k, t) {
                polylines.push(b);
            }
        }
    }
    let panel = AxodePanel {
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
    };
    (panel, st)
}

/// The sensed ISAs of every second record, then the expected ones on top, as segments of
/// 2 × `half_len_mm` about their points; with how many sensed ISAs were drawn and how many of
/// them pass entirely outside the view.
fn isa_lines(recs: &[SmdRecord], view: &View) -> (Vec<Line3>, usize, usize) {
    let half_len = view.half_len_mm;
    let center = view.center_mm;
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
            let dist =
                (isa.point * 1e3 - crate::math::Vec3::new(center[0], center[1], center[2])).norm();
            if dist > view.half_width_mm * 3f64.sqrt() + half_len {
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
    (lines, sensed, outside)
}
