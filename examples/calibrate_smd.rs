//! Free-motion statistics of μ_k for `smd-cusum` (src/method/calibration.rs): runs a scene
//! (default free-motion) on calibration seeds with the paper's detector at the given fit window,
//! bins the gated μ_k of every segment by the model's ‖ω‖, and writes their mean and standard
//! deviation per bin as TOML.
//!
//! `cargo run --release --example calibrate_smd -- [SCENE] [FIRST_SEED LAST_SEED] [WINDOW_S] > FILE`
//! (defaults: free-motion 101 130 0.3). The seeds must be ones no reported figure uses.

use axode::method::{MethodConfig, SegmentStats, SmdCalibration};
use axode::run::run_trials_with;
use axode::scenario::Catalogue;

/// Lower edges of the ‖ω‖ bins, rad/s (the first is the gate ζ of the paper's robot).
const EDGES_RAD_S: [f64; 6] = [0.1, 0.2, 0.3, 0.5, 0.8, 1.2];
/// A bin with fewer samples is merged into the one below it.
const MIN_SAMPLES: usize = 50;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = args.first().map_or("free-motion", String::as_str);
    let first: u64 = args.get(1).map_or(Ok(101), |s| s.parse())?;
    let last: u64 = args.get(2).map_or(Ok(130), |s| s.parse())?;
    let window_s: f64 = args.get(3).map_or(Ok(0.3), |s| s.parse())?;
    let scenario = Catalogue::Embedded.load(scene)?;
    let method = MethodConfig::parse(&format!("paper:window_s={window_s}"))?;
    let n = (last - first + 1) as usize;
    let trials = run_trials_with(&scenario, &[method], first, 0..n, true)?;
    let segments = (1..=scenario.robot.n_segments())
        .map(|k| {
            let mut bins: Vec<Vec<f64>> = vec![Vec::new(); EDGES_RAD_S.len()];
            for t in &trials {
                for r in &t.mu[k - 1] {
                    if let (true, Some(mu)) = (r.step.gate_open, r.step.score) {
                        let w = r.step.omega_model_rad_s;
                        let i = EDGES_RAD_S.partition_point(|e| *e <= w).saturating_sub(1);
                        bins[i].push(mu);
                    }
                }
            }
            stats(k, bins)
        })
        .collect();
    let calibration = SmdCalibration {
        robot: scenario.robot.name.clone(),
        window_s,
        source: format!(
            "{scene}, seeds {first}..{last}, tracker {} at {} Hz: examples/calibrate_smd.rs",
            scenario.sensors.preset, scenario.sensors.tracker.rate_hz
        ),
        segments,
    };
    print!("{}", calibration.to_toml());
    Ok(())
}

/// Mean and standard deviation per bin, sparse bins merged downwards.
fn stats(segment: usize, bins: Vec<Vec<f64>>) -> SegmentStats {
    let mut edges = Vec::new();
    let mut merged: Vec<Vec<f64>> = Vec::new();
    for (i, bin) in bins.into_iter().enumerate() {
        match merged.last_mut() {
            Some(last) if bin.len() < MIN_SAMPLES => last.extend(bin),
            _ => {
                edges.push(EDGES_RAD_S[i]);
                merged.push(bin);
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let mean_m: Vec<f64> = merged.iter().map(|v| mean(v)).collect();
    let std_m = merged
        .iter()
        .zip(&mean_m)
        .map(|(v, m)| {
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len().max(2) as f64).sqrt()
        })
        .collect();
    SegmentStats {
        segment,
        omega_edges_rad_s: edges,
        mean_m,
        std_m,
        samples: merged.iter().map(Vec::len).collect(),
    }
}
