//! `axode shape`: the simulated robot settled at a static command, beside the model.

use anyhow::{bail, Result};
use axode::robot::Robot;
use axode::sample::Psi;
use axode::sim::{settle_shape, ShapeReport, SimConfig};

use super::{check_outputs, warn_unsimulated, write_output};
use crate::args::ShapeArgs;

pub fn shape(args: ShapeArgs) -> Result<()> {
    check_outputs([&args.json])?;
    let robot = Robot::load(&args.robot)?;
    warn_unsimulated(&robot);
    let n = robot.n_segments();
    if args.psi_deg.len() != 2 * n {
        bail!(
            "--psi-deg needs θ_L,δ for each of the robot's {n} segments ({} numbers), got {}",
            2 * n,
            args.psi_deg.len()
        );
    }
    if let Some(why) =
        (args.psi_deg.iter().enumerate()).find_map(|(i, &d)| Psi::deg_pair_problem(i, d))
    {
        bail!("--psi-deg: {why}");
    }
    let psi = Psi::from_deg_pairs(&args.psi_deg);
    let obstacles = axode::scenario::inline_obstacles(&args.obstacle, &robot)?;
    let config = SimConfig {
        dt_s: args.dt_s,
        ..SimConfig::default()
    };
    let report = settle_shape(&robot, &psi, config, args.ramp_s, args.hold_s, &obstacles)?;
    println!(
        "robot {} settled for {:.2} s (ramp {:.2} s) at dt {} ms; world = robot base, mm",
        robot.name,
        args.ramp_s + args.hold_s,
        args.ramp_s,
        args.dt_s * 1e3
    );
    print_report(&report);
    if let Some(path) = &args.json {
        let mut text = serde_json::to_string_pretty(&report).expect("plain data");
        text.push('\n');
        write_output(path, &text, "shape")?;
    }
    Ok(())
}

fn print_report(report: &ShapeReport) {
    let mm = |p: [f64; 3]| {
        format!(
            "({:8.3}, {:8.3}, {:8.3})",
            p[0] * 1e3,
            p[1] * 1e3,
            p[2] * 1e3
        )
    };
    for s in &report.segments {
        println!(
            "segment {} (θ_L {:.1}°, δ {:.1}°): end disk {} model {} error {:.3} mm, {:.3}°",
            s.segment,
            s.theta_l_deg,
            s.delta_deg,
            mm(s.end_disk.position_m),
            mm(s.model_end_disk.position_m),
            s.position_error_mm,
            s.angle_error_deg
        );
        let gaps: Vec<String> = s
            .gap_angles_rad
            .iter()
            .map(|g| format!("{:.3}", g.to_degrees()))
            .collect();
        println!("  gap angles [deg]: {}", gaps.join(" "));
    }
    for c in &report.contacts {
        println!(
            "contact: segment {} disk {} touches {} at σ = {:.2} mm ({:.3} N, distance {:.4} mm)",
            c.segment,
            c.disk,
            c.obstacle,
            c.sigma_m * 1e3,
            c.normal_force_n,
            c.distance_m * 1e3
        );
    }
}
