//! The data of Figs 4, 7–11 read off the runs: μ_k(t), the instants the paper marks, and the
//! axodes. Plain numbers; `plot/` draws them. `smd.rs` holds Figs 7–10 (one trial's μ_k),
//! `repeatability.rs` Fig 11 (every trial's μ_k overlaid), `axode.rs` Fig 4.

mod axode;
mod repeatability;
mod smd;

use crate::pipeline::SmdRecord;

pub use axode::{axode_figure, AxodeStats};
pub use repeatability::{repeatability_figure, Repeatability};
pub use smd::{instants, smd_figure, SegmentInstants};

const SUB: [&str; 10] = ["₀", "₁", "₂", "₃", "₄", "₅", "₆", "₇", "₈", "₉"];

/// k as a subscript (μ₁).
pub fn sub(k: usize) -> String {
    k.to_string()
        .chars()
        .map(|c| SUB[c.to_digit(10).unwrap_or(0) as usize])
        .collect()
}

/// The (t s, μ mm, gate open) points of a segment's records that carry an estimate.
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
