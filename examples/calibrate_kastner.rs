//! Free-motion scales of `kastner` (src/method/kastner.rs, `CALIBRATION`): runs a scene
//! (default free-motion; its obstacles are taken out) on calibration seeds at several trajectory speeds with every criterion
//! uncalibrated, and prints each segment's largest value of each criterion with the gate open,
//! and the RMS of each entry of the residual's change over `CHANGE_SPAN_S` (`attribution =
//! change` weighs the change by it).
//!
//! `cargo run --release --no-default-features --example calibrate_kastner -- [SCENE]
//! [FIRST_SEED LAST_SEED [LINES]]` (defaults: free-motion 101 130 off; speeds 0.5, 1, 2). The
//! seeds must be ones no reported figure uses. LINES `robot` turns the scene's line friction on
//! and gives the method's model the same (`line_friction = robot`, `CALIBRATION_LINE_FRICTION`).

use axode::method::kastner::{LineResidual, ResidualHistory};
use axode::method::MethodConfig;
use axode::robot::Robot;
use axode::run::{run_scenario_observed, run_trials_with, RunObserver};
use axode::sample::Sample;
use axode::scenario::Catalogue;
use axode::sweep::GridPoint;
use nalgebra::DVector;

const SPEEDS: [&str; 3] = ["0.5", "1", "2"];
const CRITERIA: [&str; 3] = ["force", "derivative", "controller"];
/// `attribution = change`'s default baseline plus its delay, s.
const CHANGE_SPAN_S: f64 = 0.175;
/// kastner's default presliding length, m.
const PRESLIDING_M: f64 = 2e-4;

/// Sums the squares of each entry of the mean residual's change over `CHANGE_SPAN_S` (from the
/// last sample at or before that long ago), as `attribution = change` takes it.
struct ChangeNoise {
    robot: Robot,
    lines: LineResidual,
    history: ResidualHistory,
    sum_sq: DVector<f64>,
    count: usize,
}

impl RunObserver for ChangeNoise {
    fn pipeline_step(&mut self, sample: &Sample, _: &[(usize, axode::pipeline::SmdRecord)]) {
        let Some(q) = self.lines.mean(&self.robot, sample) else {
            return;
        };
        let t = sample.t_s;
        self.history.push(t, &q);
        if let Some(q0) = self.history.at_or_before(t - CHANGE_SPAN_S) {
            self.sum_sq += (&q - q0).map(|x| x * x);
            self.count += 1;
        }
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = args.first().map_or("free-motion", String::as_str);
    let first: u64 = args.get(1).map_or(Ok(101), |s| s.parse())?;
    let last: u64 = args.get(2).map_or(Ok(130), |s| s.parse())?;
    let lines = args.get(3).map_or("off", String::as_str);
    anyhow::ensure!(
        matches!(lines, "off" | "robot"),
        "LINES must be off or robot, not {lines:?}"
    );
    let base = Catalogue::Embedded.load(scene)?;
    let methods = CRITERIA
        .iter()
        .map(|c| {
            MethodConfig::parse(&format!(
                "kastner:criterion={c},calibrated=false,level=1e12,line_friction={lines}"
            ))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let n = base.robot.n_segments();
    let mut max = vec![vec![0.0f64; n]; CRITERIA.len()];
    let mut noise = ChangeNoise {
        robot: base.robot.clone(),
        lines: LineResidual::new(&base.robot, (lines == "robot").then_some(PRESLIDING_M)),
        history: ResidualHistory::new(CHANGE_SPAN_S),
        sum_sq: DVector::zeros(2 * n),
        count: 0,
    };
    for speed in SPEEDS {
        let point = GridPoint::parse_assignments(&[
            format!("speed={speed}"),
            format!("line_friction={lines}"),
        ])
        .map_err(anyhow::Error::msg)?;
        let mut scenario = point.apply(&base)?;
        // Free motion by definition: whatever the scene's obstacles, none here.
        scenario.obstacles.clear();
        let trials = run_trials_with(
            &scenario,
            &methods,
            first,
            0..(last - first + 1) as usize,
            true,
        )?;
        for (i, seed) in (first..=last).enumerate() {
            noise.lines =
                LineResidual::new(&base.robot, (lines == "robot").then_some(PRESLIDING_M));
            noise.history.clear();
            run_scenario_observed(&scenario, i, seed, &mut noise)?;
        }
        for t in &trials {
            for (c, m) in t.methods.iter().enumerate() {
                for s in &m.results.segments {
                    if let Some(v) = s.max_gated_smd_m {
                        max[c][s.segment - 1] = max[c][s.segment - 1].max(v);
                    }
                }
            }
        }
    }
    println!(
        "# {scene}, seeds {first}..{last}, speeds {}, lines {lines}, load cells {}: \
         examples/calibrate_kastner.rs",
        SPEEDS.join("/"),
        base.sensors
            .load_cells
            .as_ref()
            .map_or("none", |p| p.name.as_str())
    );
    for (c, name) in CRITERIA.iter().enumerate() {
        let v: Vec<String> = max[c].iter().map(|x| format!("{x:.4e}")).collect();
        println!("{name}: [{}]", v.join(", "));
    }
    let rms: Vec<String> = noise
        .sum_sq
        .iter()
        .map(|s| format!("{:.4e}", (s / noise.count as f64).sqrt()))
        .collect();
    println!(
        "residual_change ({} changes over {CHANGE_SPAN_S} s): [{}]",
        noise.count,
        rms.join(", ")
    );
    Ok(())
}
