//! DESectBot (seed 001) beside its paper: the decoupling test of Section IV-B (Table II) and the
//! trajectory following of Section IV-C (eq 15), each with ideal tendons and with the robot
//! file's friction along the tendons' paths (what the seed names as its next limit).

use rayon::prelude::*;

use super::ReproduceError;
use crate::results::Decoupling;
use crate::run::run_scenario;
use crate::scenario::{Catalogue, Scenario};
use crate::sim::LineFriction;

/// The scene of the decoupling test.
pub const DECOUPLING_SCENE: &str = "desectbot-decoupling";
/// The trajectory-following scenes (Section IV-C) and the seed's mean and max error by eq 15,
/// mm.
pub const TRACKING_SCENES: [(&str, f64, f64); 2] = [
    ("desectbot-square", 1.9, 2.4),
    ("desectbot-semicircle", 1.5, 2.1),
];
/// Seeds of the tracking runs (the seed ran each path once).
pub const TRACKING_SEEDS: std::ops::RangeInclusive<u64> = 1..=5;

/// The seed's own figures (seed 001, Table II and Section IV-C), transcribed; nothing here is
/// measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SeedFigures {
    /// The commanded bends of Table II, degrees.
    pub bends_deg: [f64; 6],
    /// Coupling error with the proximal segment actuated (case 1), degrees.
    pub coupling_case1_deg: [f64; 6],
    /// Coupling error with the distal segment actuated (case 2), degrees.
    pub coupling_case2_deg: [f64; 6],
    /// "the average coupling error for the proximal and distal decoupling experiments is 0.98°
    /// and 1.04°".
    pub mean_coupling_deg: [f64; 2],
    /// "with a maximum variation of 1.15 degrees" (the abstract).
    pub max_coupling_deg: f64,
}

pub const SEED: SeedFigures = SeedFigures {
    bends_deg: [10.0, 20.0, 30.0, 40.0, 50.0, 60.0],
    coupling_case1_deg: [0.76, 0.87, 1.05, 1.15, 0.98, 1.09],
    coupling_case2_deg: [0.81, 0.90, 0.63, 1.05, 1.15, 1.07],
    mean_coupling_deg: [0.98, 1.04],
    max_coupling_deg: 1.15,
};

/// The test as one run measured it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DecouplingRun {
    /// How the tendons were simulated: `"ideal"` or `"robot"` (the robot file's friction).
    pub line_friction: String,
    pub seed: u64,
    pub decoupling: Decoupling,
}

/// One path of Section IV-C as the seed and axode's runs followed it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TrackingRow {
    pub scene: String,
    pub seed_mean_error_mm: f64,
    pub seed_max_error_mm: f64,
    /// `"ideal"` or `"robot"` (the robot file's friction along the tendons).
    pub line_friction: String,
    pub seeds: Vec<u64>,
    /// Eq 15 on the sensed tip (as the seed measured it): the mean over seeds of each run's
    /// mean, and the largest max.
    pub mean_error_mm: f64,
    pub max_error_mm: f64,
    /// The same on the simulated tip (what the tracker's distortion hides from eq 15).
    pub true_mean_error_mm: f64,
    pub true_max_error_mm: f64,
}

/// One row of Table II beside axode's runs: the coupling at one commanded bend, degrees, each
/// case (proximal actuated, distal actuated) as the seed and each run measured it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CouplingRow {
    pub bend_deg: f64,
    pub seed_deg: [f64; 2],
    /// One pair per run of [`DesectbotSummary::decoupling`], in its order; `None` where the
    /// run has no such step.
    pub runs_deg: Vec<[Option<f64>; 2]>,
}

/// The DESectBot section of the report.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DesectbotSummary {
    pub seed_figures: SeedFigures,
    pub scene: String,
    /// Ideal tendons first, then with friction.
    pub decoupling: Vec<DecouplingRun>,
    /// Table II row by row.
    pub rows: Vec<CouplingRow>,
    /// The square and the semicircle, each with ideal tendons and with friction.
    pub tracking: Vec<TrackingRow>,
}

fn run_tracking(catalogue: &Catalogue) -> Result<Vec<TrackingRow>, ReproduceError> {
    let mut rows = Vec::new();
    for (name, seed_mean, seed_max) in TRACKING_SCENES {
        let scene = load(catalogue, name)?;
        for (label, friction) in FRICTIONS {
            let mut s = scene.clone();
            s.physics.line_friction = Some(friction);
            let seeds: Vec<u64> = TRACKING_SEEDS.collect();
            // In parallel, collected in seed order: the same bytes on any number of threads.
            let runs: Vec<crate::dls::Tracking> = seeds
                .par_iter()
                .map(|&seed| {
                    let r = run_scenario(&s, 0, seed).map_err(|source| ReproduceError::Run {
                        name: s.name.clone(),
                        trial: 0,
                        source: Box::new(source),
                    })?;
                    Ok(r.tracking)
                })
                .collect::<Result<Vec<_>, ReproduceError>>()?
                .into_iter()
                .flatten()
                .collect();
            let n = runs.len().max(1) as f64;
            rows.push(TrackingRow {
                scene: name.into(),
                seed_mean_error_mm: seed_mean,
                seed_max_error_mm: seed_max,
                line_friction: label.into(),
                seeds: TRACKING_SEEDS.collect(),
                mean_error_mm: runs.iter().map(|t| t.mean_error_mm).sum::<f64>() / n,
                max_error_mm: runs.iter().map(|t| t.max_error_mm).fold(0.0, f64::max),
                true_mean_error_mm: runs.iter().map(|t| t.true_mean_error_mm).sum::<f64>() / n,
                true_max_error_mm: runs.iter().map(|t| t.true_max_error_mm).fold(0.0, f64::max),
            });
        }
    }
    Ok(rows)
}

/// Ideal tendons, then the robot file's friction along their paths.
const FRICTIONS: [(&str, LineFriction); 2] =
    [("ideal", LineFriction::Off), ("robot", LineFriction::Robot)];

/// Table II's rows with each run's coupling at the same bend and case.
fn coupling_rows(runs: &[DecouplingRun]) -> Vec<CouplingRow> {
    let at = |d: &Decoupling, segment: usize, bend_deg: f64| {
        d.steps
            .iter()
            .find(|s| s.segment == segment && (s.commanded_bend_deg - bend_deg).abs() < 1e-6)
            .map(|s| s.coupling_deg)
    };
    SEED.bends_deg
        .iter()
        .enumerate()
        .map(|(i, &bend_deg)| CouplingRow {
            bend_deg,
            seed_deg: [SEED.coupling_case1_deg[i], SEED.coupling_case2_deg[i]],
            runs_deg: runs
                .iter()
                .map(|r| {
                    [
                        at(&r.decoupling, 1, bend_deg),
                        at(&r.decoupling, 2, bend_deg),
                    ]
                })
                .collect(),
        })
        .collect()
}

/// Runs the decoupling test with ideal tendons and with the robot file's line friction.
pub fn run_desectbot(catalogue: &Catalogue) -> Result<DesectbotSummary, ReproduceError> {
    let scene = load(catalogue, DECOUPLING_SCENE)?;
    let mut decoupling = Vec::new();
    for (name, friction) in FRICTIONS {
        let mut s = scene.clone();
        s.physics.line_friction = Some(friction);
        let r = run_scenario(&s, 0, s.seed).map_err(|source| ReproduceError::Run {
            name: s.name.clone(),
            trial: 0,
            source: Box::new(source),
        })?;
        if let Some(d) = r.decoupling {
            decoupling.push(DecouplingRun {
                line_friction: name.into(),
                seed: s.seed,
                decoupling: d,
            });
        }
    }
    Ok(DesectbotSummary {
        seed_figures: SEED,
        scene: DECOUPLING_SCENE.into(),
        rows: coupling_rows(&decoupling),
        decoupling,
        tracking: run_tracking(catalogue)?,
    })
}

fn load(catalogue: &Catalogue, name: &str) -> Result<Scenario, ReproduceError> {
    catalogue
        .load(name)
        .map_err(|source| ReproduceError::Scenario {
            name: name.into(),
            source: Box::new(source),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_transcribed_means_and_maximum_are_those_of_table_ii() {
        let mean = |c: &[f64; 6]| c.iter().sum::<f64>() / 6.0;
        // The seed rounds to two decimals: 0.983 and 0.935 — its case-2 mean of 1.04° is not
        // the mean of its own row (docs/design.md, "Slips in seed 001").
        assert!((mean(&SEED.coupling_case1_deg) - SEED.mean_coupling_deg[0]).abs() < 0.005);
        assert!((mean(&SEED.coupling_case2_deg) - 0.935).abs() < 0.001);
        let max = SEED
            .coupling_case1_deg
            .iter()
            .chain(&SEED.coupling_case2_deg)
            .copied()
            .fold(0.0, f64::max);
        assert_eq!(max, SEED.max_coupling_deg);
    }
}
