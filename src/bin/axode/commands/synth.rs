//! `axode synth`: a synthetic tracker log from the constant-curvature model.

use anyhow::{bail, Result};
use axode::replay::write_log_file;
use axode::robot::Robot;
use axode::synth::{synthesize, SynthConfig};

use crate::args::SynthArgs;

pub fn synth(args: SynthArgs) -> Result<()> {
    axode::results::check_file_writable(&args.out)?;
    let robot = Robot::load(&args.robot)?;
    let mut config = SynthConfig::paper(&robot, args.rate_hz);
    config.trajectory.t_start_s = args.start_s;
    config.duration_s = args.duration_s;
    config.contacts = args.contact.clone();
    config.noise.position_m = args.jitter_mm * 1e-3;
    config.noise.rotation_rad = args.jitter_deg.to_radians();
    config.noise.dropout_probability = args.dropout;
    config.seed = args.seed;
    if robot.sensors.is_empty() {
        bail!("{}: the robot mounts no sensor", args.robot.display());
    }
    let samples = synthesize(&robot, &config)?;
    write_log_file(&args.out, &samples, robot.n_segments())?;
    let contacts = if args.contact.is_empty() {
        "none".to_string()
    } else {
        args.contact
            .iter()
            .map(|c| format!("segment {} disk {} from {} s", c.segment, c.disk, c.at_s))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!(
        "wrote {} samples at {} Hz to {} (contacts: {contacts}; jitter {} mm / {}°; dropout {}; seed {} for ChaCha8)",
        samples.len(),
        args.rate_hz,
        args.out.display(),
        args.jitter_mm,
        args.jitter_deg,
        args.dropout,
        args.seed
    );
    Ok(())
}
