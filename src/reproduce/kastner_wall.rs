//! Kastner et al.'s experiment (seed 004, Section 4.3) on the continuum robot: the trials of
//! `sweeps/kastner-wall.toml` (the tip driven head-on into a stiff wall, four directions, four
//! tip speeds, two payloads, ten seeds), every method on the same samples, read per cell the
//! way Kastner counts: a miss, a false alarm, the latency and the contact force when the robot
//! is first told to stop — beside his figures, transcribed below.

use std::collections::BTreeMap;
use std::path::Path;

use super::ReproduceError;
use crate::run::Progress;
use crate::scenario::Catalogue;
use crate::sweep::{latency_stats, plan_rows, LatencyStats, Plan, SweepSpec, TrialRow};

/// The sweep spec, as shipped (`axode sweep sweeps/kastner-wall.toml` runs the same trials).
pub const WALL_SPEC: &str = include_str!("../../sweeps/kastner-wall.toml");
/// Where [`WALL_SPEC`] lives in the checkout (named in errors and the report).
pub const WALL_SPEC_PATH: &str = "sweeps/kastner-wall.toml";

/// Kastner's own figures (seed 004, Section 4.3), transcribed; nothing here is measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct KastnerFigures {
    pub tip_speeds_mm_s: [f64; 4],
    pub payloads_kg: [f64; 2],
    pub trials_per_cell: usize,
    /// "false negatives (5 for X+)" at low speed and small payload.
    pub false_negatives_low_speed: usize,
    /// "and positives (3 for Y+)" in the same cells.
    pub false_positives_low_speed: usize,
    /// "Other than that, only one detection of over 300 failed."
    pub other_failures: usize,
    /// "The contact force – excluding impact peaks – always stayed below 20 N".
    pub max_force_n: f64,
    /// "(and mostly below 10 N for speeds below 150 mm/s)".
    pub typical_force_n: f64,
}

pub const KASTNER: KastnerFigures = KastnerFigures {
    tip_speeds_mm_s: [50.0, 100.0, 150.0, 250.0],
    payloads_kg: [0.5, 5.0],
    trials_per_cell: 10,
    false_negatives_low_speed: 5,
    false_positives_low_speed: 3,
    other_failures: 1,
    max_force_n: 20.0,
    typical_force_n: 10.0,
};

/// One method's trials of one cell (scene × speed × payload), or pooled over cells.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WallCounts {
    pub trials: usize,
    /// No detection, on any segment, from the first true contact to the trial's end.
    pub misses: usize,
    /// A detection, on any segment, before the first true contact.
    pub false_positives: usize,
    /// The first detection after the contact, with none before it, was of a touched segment.
    pub right_segment_first: usize,
    /// From the first true contact to the first detection's delivery, s.
    pub latency: LatencyStats,
    /// The robot's total contact force at the first detection's delivery, N.
    pub force_median_n: Option<f64>,
    pub force_max_n: Option<f64>,
    /// The touching disk's speed as it came into contact (median), mm/s.
    pub approach_speed_mm_s: Option<f64>,
}

/// A cell of the experiment for one method.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WallCell {
    pub method: String,
    pub scene: String,
    pub speed: f64,
    pub tip_payload_g: f64,
    #[serde(flatten)]
    pub counts: WallCounts,
}

/// One method over the experiment: all cells, and per speed (directions and payloads pooled).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WallMethod {
    pub method: String,
    pub all: WallCounts,
    pub per_speed: Vec<(f64, WallCounts)>,
}

/// The experiment, read.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WallSummary {
    pub spec: String,
    pub scenes: Vec<String>,
    pub seeds: Vec<u64>,
    pub speeds: Vec<f64>,
    pub tip_payloads_g: Vec<f64>,
    pub methods: Vec<WallMethod>,
    pub cells: Vec<WallCell>,
    pub kastner: KastnerFigures,
}

/// One trial of one method, as Kastner counts it.
struct TrialOutcome {
    missed: bool,
    false_positive: bool,
    right_first: bool,
    latency_s: Option<f64>,
    force_n: Option<f64>,
    approach_speed_mm_s: Option<f64>,
}

/// Runs the experiment (its first `trials` seeds, all ten by default) and reads it.
///
/// # Errors
/// A spec, scene or trial that fails.
pub fn run_wall(
    catalogue: &Catalogue,
    trials: Option<usize>,
    progress: bool,
) -> Result<WallSummary, ReproduceError> {
    let err = |source: crate::sweep::SweepError| ReproduceError::Sweep {
        spec: WALL_SPEC_PATH.into(),
        source: Box::new(source),
    };
    let mut spec = SweepSpec::from_toml_str(WALL_SPEC, Path::new(WALL_SPEC_PATH)).map_err(err)?;
    if let Some(n) = trials {
        spec.seeds.truncate(n.max(1));
    }
    let plan = Plan::new(&spec, Path::new(WALL_SPEC_PATH), catalogue).map_err(err)?;
    let bar = progress.then(|| Progress {
        prefix: "Kastner's wall".into(),
        unit: "trials",
    });
    let rows = plan_rows(&plan, bar).map_err(err)?;
    Ok(summarise(&plan, &spec, &rows))
}

/// The grid cell of a row, as numbers: (speed, payload g).
fn cell_of(plan: &Plan, row: &TrialRow) -> (f64, f64) {
    let value = |name: &str| {
        plan.grid_keys
            .iter()
            .position(|k| k.name() == name)
            .and_then(|i| row.grid.get(i).cloned().flatten())
            .and_then(|c| c.parse::<f64>().ok())
    };
    (
        value("speed").unwrap_or(1.0),
        value("tip_payload_g").unwrap_or(0.0),
    )
}

fn summarise(plan: &Plan, spec: &SweepSpec, rows: &[TrialRow]) -> WallSummary {
    // A trial's rows for one method configuration (its label as the command line writes it).
    let mut trials: BTreeMap<(String, usize), Vec<&TrialRow>> = BTreeMap::new();
    for r in rows {
        let label = if r.params.is_empty() {
            r.method.clone()
        } else {
            format!("{}:{}", r.method, r.params)
        };
        trials.entry((label, r.trial)).or_default().push(r);
    }
    let latency_of = |scene: &str| {
        plan.scenes
            .iter()
            .find(|s| s.name == scene)
            .map_or(0.0, |s| s.sensors.tracker.latency_s)
    };
    type Key = (String, String, u64, u64);
    let mut by_cell: BTreeMap<Key, Vec<TrialOutcome>> = BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    for ((label, _), rs) in &trials {
        if !order.contains(label) {
            order.push(label.clone());
        }
        let (speed, payload) = cell_of(plan, rs[0]);
        let key = (
            label.clone(),
            rs[0].scene.clone(),
            speed.to_bits(),
            payload.to_bits(),
        );
        by_cell
            .entry(key)
            .or_default()
            .push(outcome(rs, latency_of(&rs[0].scene)));
    }
    // Methods in the spec's order.
    order.sort_by_key(|l| spec.methods.iter().position(|m| m == l));
    let speeds = cell_values(plan, "speed", 1.0);
    let payloads = cell_values(plan, "tip_payload_g", 0.0);
    let mut cells: Vec<WallCell> = Vec::new();
    for label in &order {
        for scene in &spec.scenes {
            for &speed in &speeds {
                for &payload in &payloads {
                    let key = (
                        label.clone(),
                        scene.clone(),
                        speed.to_bits(),
                        payload.to_bits(),
                    );
                    if let Some(o) = by_cell.get(&key) {
                        cells.push(WallCell {
                            method: label.clone(),
                            scene: scene.clone(),
                            speed,
                            tip_payload_g: payload,
                            counts: counts(o.iter()),
                        });
                    }
                }
            }
        }
    }
    let methods = order
        .iter()
        .map(|label| {
            let of = |speed: Option<f64>| {
                counts(
                    by_cell
                        .iter()
                        .filter(|((l, _, s, _), _)| {
                            l == label && speed.is_none_or(|v| v.to_bits() == *s)
                        })
                        .flat_map(|(_, o)| o.iter()),
                )
            };
            WallMethod {
                method: label.clone(),
                all: of(None),
                per_speed: speeds.iter().map(|&s| (s, of(Some(s)))).collect(),
            }
        })
        .collect();
    WallSummary {
        spec: WALL_SPEC_PATH.into(),
        scenes: spec.scenes.clone(),
        seeds: spec.seeds.clone(),
        speeds,
        tip_payloads_g: payloads,
        methods,
        cells,
        kastner: KASTNER,
    }
}

/// The values of grid axis `name`, in the spec's order (`[absent]` without that axis).
fn cell_values(plan: &Plan, name: &str, absent: f64) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    for t in &plan.trials {
        for (k, value) in &t.point.0 {
            if k.name() == name {
                if let Ok(x) = value.to_cell().parse::<f64>() {
                    if !v.iter().any(|y| y.to_bits() == x.to_bits()) {
                        v.push(x);
                    }
                }
            }
        }
    }
    if v.is_empty() {
        v.push(absent);
    }
    v
}

/// One trial (its rows, one per segment) as Kastner counts it; `tracker_latency_s` turns a
/// detection's newest sample into its delivery.
fn outcome(rows: &[&TrialRow], tracker_latency_s: f64) -> TrialOutcome {
    let first_contact_s = rows
        .iter()
        .filter_map(|r| r.first_contact_s)
        .reduce(f64::min);
    let mut detections: Vec<&TrialRow> = rows.iter().copied().filter(|r| r.detected).collect();
    detections.sort_by(|a, b| {
        a.detected_at_s
            .unwrap_or(f64::INFINITY)
            .total_cmp(&b.detected_at_s.unwrap_or(f64::INFINITY))
    });
    let delivered = |r: &TrialRow| {
        r.detected_at_s
            .map_or(f64::INFINITY, |d| d + tracker_latency_s)
    };
    let approach_speed_mm_s = rows.iter().find_map(|r| r.approach_speed_mm_s);
    let Some(t_c) = first_contact_s else {
        // Never touched: any detection is a false positive.
        return TrialOutcome {
            missed: false,
            false_positive: !detections.is_empty(),
            right_first: false,
            latency_s: None,
            force_n: None,
            approach_speed_mm_s,
        };
    };
    let false_positive = detections.iter().any(|r| delivered(r) < t_c);
    let first_after = detections.iter().find(|r| delivered(r) >= t_c);
    TrialOutcome {
        missed: first_after.is_none(),
        false_positive,
        right_first: !false_positive && first_after.is_some_and(|r| r.touched),
        latency_s: first_after.map(|r| delivered(r) - t_c),
        force_n: first_after.and_then(|r| r.force_at_detection_n),
        approach_speed_mm_s,
    }
}

fn counts<'a>(outcomes: impl Iterator<Item = &'a TrialOutcome>) -> WallCounts {
    let outcomes: Vec<&TrialOutcome> = outcomes.collect();
    let mut forces: Vec<f64> = outcomes.iter().filter_map(|o| o.force_n).collect();
    forces.sort_by(f64::total_cmp);
    let mut speeds: Vec<f64> = outcomes
        .iter()
        .filter_map(|o| o.approach_speed_mm_s)
        .collect();
    speeds.sort_by(f64::total_cmp);
    WallCounts {
        trials: outcomes.len(),
        misses: outcomes.iter().filter(|o| o.missed).count(),
        false_positives: outcomes.iter().filter(|o| o.false_positive).count(),
        right_segment_first: outcomes.iter().filter(|o| o.right_first).count(),
        latency: latency_stats(outcomes.iter().filter_map(|o| o.latency_s).collect()),
        force_median_n: forces.get(forces.len() / 2).copied(),
        force_max_n: forces.last().copied(),
        approach_speed_mm_s: speeds.get(speeds.len() / 2).copied(),
    }
}

/// The cells as CSV (one row per method × scene × speed × payload), for the report directory.
pub fn cells_csv(summary: &WallSummary) -> String {
    let mut out = String::from(
        "method,scene,speed,tip_payload_g,trials,misses,false_positives,right_segment_first,\
         latency_median_s,latency_p95_s,force_median_n,force_max_n,approach_speed_mm_s\n",
    );
    let opt = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
    for c in &summary.cells {
        let n = &c.counts;
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            c.method,
            c.scene,
            c.speed,
            c.tip_payload_g,
            n.trials,
            n.misses,
            n.false_positives,
            n.right_segment_first,
            opt(n.latency.median_s),
            opt(n.latency.p95_s),
            opt(n.force_median_n),
            opt(n.force_max_n),
            opt(n.approach_speed_mm_s),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::TrialRow;

    fn row(segment: usize, touched: bool, detected_at_s: Option<f64>) -> TrialRow {
        TrialRow {
            trial: 0,
            scene: "kastner-wall-x".into(),
            seed: 1,
            grid: Vec::new(),
            method: "kastner".into(),
            params: String::new(),
            segment,
            length_mm: 50.0,
            touched,
            first_contact_s: touched.then_some(4.0),
            true_disk: touched.then_some(6),
            detected: detected_at_s.is_some(),
            detected_at_s,
            latency_s: None,
            false_alarm: false,
            localized_disk: None,
            error_disks: None,
            error_mm: None,
            localized_probability: None,
            no_contact_probability: None,
            segment_probability: None,
            monitored_motion_s: 0.0,
            approach_speed_mm_s: touched.then_some(20.0),
            force_at_detection_n: detected_at_s.map(|d| d - 4.0),
            peak_force_n: None,
            localized_force_n: None,
            force_at_localization_n: None,
            unmonitored_s: 0.0,
            contact_unmonitored: false,
        }
    }

    #[test]
    fn a_trial_is_counted_as_kastner_counts_it() {
        // The first detection after the contact is segment 2's: detected, wrong segment.
        let rs = [
            row(1, false, None),
            row(2, false, Some(4.2)),
            row(3, true, Some(4.3)),
        ];
        let refs: Vec<&TrialRow> = rs.iter().collect();
        let o = outcome(&refs, 0.01);
        assert!(!o.missed && !o.false_positive && !o.right_first);
        assert!((o.latency_s.unwrap() - 0.21).abs() < 1e-12);
        assert!(
            (o.force_n.unwrap() - 0.2).abs() < 1e-12,
            "the first detection's force"
        );
        // A detection delivered before the contact: a false positive, never right first.
        let rs = [row(1, false, Some(3.0)), row(3, true, Some(4.1))];
        let refs: Vec<&TrialRow> = rs.iter().collect();
        let o = outcome(&refs, 0.01);
        assert!(o.false_positive && !o.missed && !o.right_first);
        // Touched, nothing detected: a miss.
        let rs = [row(1, false, None), row(3, true, None)];
        let refs: Vec<&TrialRow> = rs.iter().collect();
        let o = outcome(&refs, 0.01);
        assert!(o.missed && !o.false_positive && o.latency_s.is_none());
        // The right segment first.
        let rs = [row(2, false, None), row(3, true, Some(4.1))];
        let refs: Vec<&TrialRow> = rs.iter().collect();
        let c = counts([outcome(&refs, 0.0)].iter());
        assert_eq!((c.trials, c.misses, c.right_segment_first), (1, 0, 1));
        assert_eq!(c.approach_speed_mm_s, Some(20.0));
    }
}
