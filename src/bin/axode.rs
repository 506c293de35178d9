//! The axode command line: parses arguments into a validated configuration, then calls the
//! library. anyhow lives only here.

use anyhow::{bail, Context, Result};
use axode::estimate::{self, EstimatorConfig, FitMode};
use axode::localize::{Aggregate, ContactAnchor};
use axode::pipeline::{self, PipelineConfig, PipelineEvent};
use axode::replay::{read_log, write_log_file};
use axode::robot::Robot;
use axode::run::{run_stream, run_stream_observed, StreamSource};
use axode::synth::{synthesize, ContactSpec, SynthConfig};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "axode",
    version,
    about = "Contact detection and localization on multi-segment continuum robots (Bajo & Simaan 2012)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run detection (Algorithm 1) and localization (Algorithm 2) on a recorded tracker log.
    Replay(ReplayArgs),
    /// List the named scenarios (scenes/*.toml) with their descriptions.
    List(ListArgs),
    /// Run a named scenario (or a scene file): simulate, sense, detect, localize, score.
    Run(RunArgs),
    /// Run scenarios against their [expect] blocks; exit non-zero on any miss.
    Check(CheckArgs),
    /// Drive the simulated robot to a static command, let it settle, and compare each end disk
    /// with the constant-curvature model.
    Shape(ShapeArgs),
    /// Write a synthetic tracker log from the constant-curvature model: the paper's quintic,
    /// contacts held per assumption A4, white jitter and dropouts from a seeded generator.
    Synth(SynthArgs),
    /// Reproduce the paper's Section VIII side by side: Figs 4, 7–11 as plots, Tables III–V
    /// beside the paper's numbers, A3/A4 measured; writes DIR/report.md with its images.
    Reproduce(ReproduceArgs),
}

#[derive(Args)]
struct ReproduceArgs {
    /// Directory for report.md, the figures (SVG, PNG), summary.json and runs/.
    #[arg(long, default_value = "target/reproduce")]
    out: PathBuf,
    /// Trials of the repeating scenes (Fig 11, Tables III–V; default: each scene's own).
    #[arg(long)]
    trials: Option<usize>,
    /// Directory of scene files.
    #[arg(long, default_value = "scenes")]
    scenes: PathBuf,
}

#[derive(Args)]
struct ReplayArgs {
    /// Robot description (scenes/robots/*.toml).
    #[arg(long)]
    robot: PathBuf,
    /// Tracker log (CSV, SI; see DESIGN.md "Replay log").
    #[arg(long)]
    log: PathBuf,
    /// Write the results document (JSON) here.
    #[arg(long)]
    json: Option<PathBuf>,
    #[command(flatten)]
    pipeline: PipelineArgs,
    #[command(flatten)]
    rerun: RerunArgs,
}

/// A Rerun recording of the run, with the flags Rerun's own tools use.
#[derive(Args)]
#[command(next_help_heading = "Rerun recording (run: trial 0 only)")]
struct RerunArgs {
    /// Save a Rerun recording here; open it with `rerun FILE.rrd` (viewer: pip install
    /// rerun-sdk==0.36.3).
    #[arg(long, value_name = "FILE.rrd")]
    save: Option<PathBuf>,
    /// Start a Rerun viewer (`rerun` on PATH) and stream to it; without one, say how to
    /// install it and go on without a viewer.
    #[arg(long, conflicts_with = "connect")]
    spawn: bool,
    /// Stream to a running Rerun viewer (default URL rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL", num_args = 0..=1,
          default_missing_value = "rerun+http://127.0.0.1:9876/proxy")]
    connect: Option<String>,
}

#[derive(Clone, Copy, ValueEnum)]
enum EstimatorKind {
    /// Local polynomial fit on SE(3) (the default).
    #[value(alias = "sg")]
    SavitzkyGolay,
    /// The paper's plain backward difference of consecutive samples.
    #[value(alias = "diff")]
    Difference,
}

#[derive(Clone, Copy, ValueEnum)]
enum AggregateKind {
    Mean,
    Median,
}

#[derive(Args)]
struct PipelineArgs {
    /// Twist estimator.
    #[arg(long, value_enum, default_value = "savitzky-golay")]
    estimator: EstimatorKind,
    /// Savitzky–Golay window, s.
    #[arg(long, default_value_t = estimate::DEFAULT_WINDOW_S)]
    window_s: f64,
    /// Savitzky–Golay window of the twists Algorithm 2 scores, s (detection uses --window-s).
    #[arg(long, default_value_t = pipeline::DEFAULT_LOCALIZATION_WINDOW_S)]
    localization_window_s: f64,
    /// Savitzky–Golay polynomial order (1–4).
    #[arg(long, default_value_t = estimate::DEFAULT_ORDER)]
    order: usize,
    /// Evaluate the fit at the window's centre (look-ahead of half the window) instead of at the
    /// newest sample.
    #[arg(long)]
    centred: bool,
    /// How Algorithm 2 summarises the SMDs of the window.
    #[arg(long, value_enum, default_value = "mean")]
    aggregate: AggregateKind,
    /// Also require the sensed ‖ω̄‖ > ζ_k to enable detection.
    #[arg(long)]
    gate_sensed: bool,
    /// Detection window Q for every segment, s (default: the robot file's).
    #[arg(long)]
    q_s: Option<f64>,
    /// Thresholds ε_k, mm, one per segment, comma-separated (default: the robot file's).
    #[arg(long, value_delimiter = ',')]
    epsilon_mm: Option<Vec<f64>>,
    /// Where Algorithm 2 holds the contact frame: in the segment's base (the paper) or in the
    /// robot's base, with the segment base's sensed motion taken out.
    #[arg(long, value_enum, default_value = "base")]
    contact_anchor: AnchorKind,
}

#[derive(Clone, Copy, ValueEnum)]
enum AnchorKind {
    Base,
    World,
}

impl PipelineArgs {
    fn config(&self) -> PipelineConfig {
        PipelineConfig {
            estimator: match self.estimator {
                EstimatorKind::Difference => EstimatorConfig::Difference,
                EstimatorKind::SavitzkyGolay => EstimatorConfig::SavitzkyGolay {
                    window_s: self.window_s,
                    order: self.order,
                    mode: if self.centred {
                        FitMode::Centred
                    } else {
                        FitMode::Causal
                    },
                },
            },
            localization_window_s: match self.estimator {
                EstimatorKind::Difference => None,
                EstimatorKind::SavitzkyGolay => Some(self.localization_window_s),
            },
            aggregate: match self.aggregate {
                AggregateKind::Mean => Aggregate::Mean,
                AggregateKind::Median => Aggregate::Median,
            },
            gate_on_sensed: self.gate_sensed,
            window_q_s: self.q_s,
            epsilon_m: self
                .epsilon_mm
                .as_ref()
                .map(|v| v.iter().map(|e| e * 1e-3).collect()),
            contact_anchor: match self.contact_anchor {
                AnchorKind::Base => ContactAnchor::Base,
                AnchorKind::World => ContactAnchor::World,
            },
        }
    }
}

#[derive(Args)]
struct SynthArgs {
    /// Robot description (scenes/robots/*.toml).
    #[arg(long)]
    robot: PathBuf,
    /// Where to write the CSV log.
    #[arg(long)]
    out: PathBuf,
    /// A contact SEGMENT:DISK@TIME_S, e.g. 2:4@3.0 (repeatable, one per segment).
    #[arg(long, value_parser = parse_contact)]
    contact: Vec<ContactSpec>,
    /// Sample rate, Hz.
    #[arg(long, default_value_t = 40.0)]
    rate_hz: f64,
    /// Log duration, s (the quintic runs 5 s from --start-s).
    #[arg(long, default_value_t = 7.0)]
    duration_s: f64,
    /// Start of the quintic, s.
    #[arg(long, default_value_t = 1.0)]
    start_s: f64,
    /// White position jitter per axis (standard deviation), mm.
    #[arg(long, default_value_t = 0.0)]
    jitter_mm: f64,
    /// White orientation jitter per axis (standard deviation), degrees.
    #[arg(long, default_value_t = 0.0)]
    jitter_deg: f64,
    /// Probability that a sensor sample drops out.
    #[arg(long, default_value_t = 0.0)]
    dropout: f64,
    /// Seed of the ChaCha8 generator behind every random draw.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Args)]
struct ListArgs {
    /// Directory of scene files.
    #[arg(long, default_value = "scenes")]
    scenes: PathBuf,
}

#[derive(Args)]
struct RunArgs {
    /// A scenario name (scenes/NAME.toml) or a path to a scene file.
    scenario: String,
    /// Seed of the first trial (default: the scene's); trial i uses seed + i.
    #[arg(long)]
    seed: Option<u64>,
    /// Number of trials (default: the scene's); --save/--spawn/--connect record trial 0 only.
    #[arg(long)]
    trials: Option<usize>,
    /// Write the results document (JSON) here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write μ_k(t) and ground-truth CSVs (one pair per trial) into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Directory of scene files, for names.
    #[arg(long, default_value = "scenes")]
    scenes: PathBuf,
    #[command(flatten)]
    rerun: RerunArgs,
}

#[derive(Args)]
struct CheckArgs {
    /// Scenario names or scene files (default: every scenario in the catalogue).
    scenarios: Vec<String>,
    /// Run at most this many trials of each scenario.
    #[arg(long)]
    max_trials: Option<usize>,
    /// Directory of scene files.
    #[arg(long, default_value = "scenes")]
    scenes: PathBuf,
}

#[derive(Args)]
struct ShapeArgs {
    /// Robot description (scenes/robots/*.toml).
    #[arg(long)]
    robot: PathBuf,
    /// The command θ_L1,δ1,θ_L2,δ2,… in degrees (the paper's convention: 90 is straight).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    psi_deg: Vec<f64>,
    /// Write the shape (JSON) here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Physics step, s.
    #[arg(long, default_value_t = axode::sim::SimConfig::default().dt_s)]
    dt_s: f64,
    /// Time over which the command ramps from straight, s.
    #[arg(long, default_value_t = 1.0)]
    ramp_s: f64,
    /// Time the command is held before the shape is read, s.
    #[arg(long, default_value_t = 2.0)]
    hold_s: f64,
    /// An obstacle, repeatable (mm): rod:AX,AY,AZ,BX,BY,BZ,R  sphere:CX,CY,CZ,R
    /// box:CX,CY,CZ,HX,HY,HZ  plane:PX,PY,PZ,NX,NY,NZ  mesh:FILE (OBJ/STL in mm).
    #[arg(long, value_parser = parse_obstacle)]
    obstacle: Vec<axode::sim::Obstacle>,
}

fn parse_obstacle(text: &str) -> Result<axode::sim::Obstacle, String> {
    use axode::math::Vec3;
    use axode::sim::{Obstacle, ObstacleShape};
    let (kind, rest) = text.split_once(':').ok_or_else(|| {
        format!("expected KIND:VALUES (rod, sphere, box, plane, mesh), got {text:?}")
    })?;
    let numbers = |n: usize| -> Result<Vec<f64>, String> {
        let v: Vec<f64> = rest
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("{kind}: expected {n} comma-separated numbers, got {rest:?}"))?;
        if v.len() != n || v.iter().any(|x| !x.is_finite()) {
            return Err(format!("{kind}: expected {n} finite numbers, got {rest:?}"));
        }
        Ok(v)
    };
    let mm = |v: &[f64]| Vec3::new(v[0], v[1], v[2]) * 1e-3;
    let shape = match kind {
        "rod" => {
            let v = numbers(7)?;
            ObstacleShape::Rod {
                a_m: mm(&v[0..3]),
                b_m: mm(&v[3..6]),
                radius_m: v[6] * 1e-3,
            }
        }
        "sphere" => {
            let v = numbers(4)?;
            ObstacleShape::Sphere {
                center_m: mm(&v[0..3]),
                radius_m: v[3] * 1e-3,
            }
        }
        "box" => {
            let v = numbers(6)?;
            ObstacleShape::Box {
                center_m: mm(&v[0..3]),
                half_extents_m: mm(&v[3..6]),
                rotation_rad: Vec3::zeros(),
            }
        }
        "plane" => {
            let v = numbers(6)?;
            ObstacleShape::HalfSpace {
                point_m: mm(&v[0..3]),
                normal: Vec3::new(v[3], v[4], v[5]),
            }
        }
        "mesh" => ObstacleShape::Mesh {
            path: rest.into(),
            position_m: Vec3::zeros(),
            rotation_rad: Vec3::zeros(),
            scale: 1e-3,
        },
        other => {
            return Err(format!(
                "unknown obstacle kind {other:?} (rod, sphere, box, plane, mesh)"
            ))
        }
    };
    Ok(Obstacle {
        name: text.to_string(),
        shape,
        friction: 0.5,
        compliance: None,
    })
}

fn parse_contact(text: &str) -> Result<ContactSpec, String> {
    let bad = || format!("expected SEGMENT:DISK@TIME_S such as 2:4@3.0, got {text:?}");
    let (seg_disk, at) = text.split_once('@').ok_or_else(bad)?;
    let (seg, disk) = seg_disk.split_once(':').ok_or_else(bad)?;
    let at_s: f64 = at.trim().parse().map_err(|_| bad())?;
    if !at_s.is_finite() {
        return Err(bad());
    }
    Ok(ContactSpec {
        segment: seg.trim().parse().map_err(|_| bad())?,
        disk: disk.trim().parse().map_err(|_| bad())?,
        at_s,
    })
}

fn main() {
    if let Err(err) = run(Cli::parse()) {
        eprintln!("axode: error: {err:#}");
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Replay(args) => replay(args),
        Command::Synth(args) => synth(args),
        Command::Shape(args) => shape(args),
        Command::List(args) => list(args),
        Command::Run(args) => run_named(args),
        Command::Check(args) => check(args),
        Command::Reproduce(args) => reproduce(args),
    }
}

fn reproduce(args: ReproduceArgs) -> Result<()> {
    if args.trials == Some(0) {
        bail!("--trials must be at least 1");
    }
    let options = axode::reproduce::Options {
        out_dir: args.out.clone(),
        scenes_dir: args.scenes,
        trials: args.trials,
        progress: true,
    };
    let summary = axode::reproduce::reproduce(&options)?;
    println!(
        "report written to {} ({} runs, {} images)",
        args.out.join("report.md").display(),
        summary.runs,
        summary.images.len()
    );
    Ok(())
}

fn load_robot(path: &Path) -> Result<Robot> {
    Ok(Robot::load(path)?)
}

/// What records a run for the viewer: a Rerun sink, or (built without Rerun) nothing.
#[cfg(feature = "rerun")]
type Recorder = axode::sinks::rerun::RerunSink;
#[cfg(not(feature = "rerun"))]
type Recorder = axode::run::NoObserver;

/// The recording the flags ask for, named `name` in the viewer; `None` when none is asked for
/// or `--spawn` found no viewer (after saying so).
#[cfg(feature = "rerun")]
fn open_recording(args: &RerunArgs, name: &str) -> Result<Option<Recorder>> {
    let target = axode::sinks::rerun::RerunTarget {
        save: args.save.clone(),
        spawn: args.spawn,
        connect: args.connect.clone(),
    };
    if target.is_empty() {
        return Ok(None);
    }
    let opened = axode::sinks::rerun::open(name, &target)?;
    for w in &opened.warnings {
        eprintln!("axode: warning: {w}");
    }
    Ok(opened.sink)
}

#[cfg(not(feature = "rerun"))]
fn open_recording(args: &RerunArgs, _name: &str) -> Result<Option<Recorder>> {
    if args.save.is_some() || args.spawn || args.connect.is_some() {
        bail!(
            "--save/--spawn/--connect: axode was built without Rerun support \
             (rebuild with the default `rerun` feature)"
        );
    }
    Ok(None)
}

/// Flushes the recording (waiting for a viewer to take it) and says where it went.
#[cfg(feature = "rerun")]
fn finish_recording(recorder: Option<Recorder>, args: &RerunArgs) -> Result<()> {
    let Some(mut sink) = recorder else {
        return Ok(());
    };
    sink.finish(std::time::Duration::from_secs(30))?;
    if let Some(path) = &args.save {
        println!(
            "Rerun recording written to {} (open it with `rerun {}`)",
            path.display(),
            path.display()
        );
    }
    Ok(())
}

#[cfg(not(feature = "rerun"))]
fn finish_recording(_recorder: Option<Recorder>, _args: &RerunArgs) -> Result<()> {
    Ok(())
}

fn replay(args: ReplayArgs) -> Result<()> {
    let robot = load_robot(&args.robot)?;
    let log = read_log(&args.log, robot.n_segments())?;
    for col in &log.ignored_columns {
        eprintln!(
            "axode: warning: {}: ignoring unknown column {col:?}",
            args.log.display()
        );
    }
    for k in 1..=robot.n_segments() {
        let missing: Vec<usize> = [k - 1, k]
            .into_iter()
            .filter(|&s| robot.sensor(s).is_some() && !log.sensors_present.contains(&s))
            .collect();
        if !missing.is_empty() {
            eprintln!(
                "axode: warning: {}: no columns for sensor(s) {missing:?}: segment {k} cannot be monitored",
                args.log.display()
            );
        }
    }
    let config = args.pipeline.config();
    let source = StreamSource {
        robot_file: args.robot.display().to_string(),
        log_file: Some(args.log.display().to_string()),
        dropouts: log.dropouts,
    };
    let on_event = |event: &PipelineEvent| {
        if let PipelineEvent::Detected { segment, detection } = event {
            eprintln!(
                "axode: segment {segment}: contact detected at {:.3} s",
                detection.detected_available_s
            );
        }
    };
    let mut recorder = open_recording(&args.rerun, &format!("replay {}", args.log.display()))?;
    let run = match recorder.as_mut() {
        Some(r) => run_stream_observed(&robot, &log.samples, &config, source, on_event, r)?,
        None => run_stream(&robot, &log.samples, &config, source, on_event)?,
    };
    print!("{}", run.results.to_text());
    finish_recording(recorder, &args.rerun)?;
    if let Some(path) = &args.json {
        std::fs::write(path, run.results.to_json())
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("results written to {}", path.display());
    }
    Ok(())
}

fn synth(args: SynthArgs) -> Result<()> {
    let robot = load_robot(&args.robot)?;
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

fn shape(args: ShapeArgs) -> Result<()> {
    use axode::sample::Psi;
    use axode::sim::{settle_shape, SimConfig};
    let robot = load_robot(&args.robot)?;
    let n = robot.n_segments();
    if args.psi_deg.len() != 2 * n {
        bail!(
            "--psi-deg needs θ_L,δ for each of the robot's {n} segments ({} numbers), got {}",
            2 * n,
            args.psi_deg.len()
        );
    }
    if let Some(bad) = args.psi_deg.iter().find(|v| !v.is_finite()) {
        bail!("--psi-deg: {bad} is not a finite angle");
    }
    let psi: Vec<Psi> = args
        .psi_deg
        .chunks(2)
        .map(|c| Psi {
            theta_l: c[0].to_radians(),
            delta: c[1].to_radians(),
        })
        .collect();
    let config = SimConfig {
        dt_s: args.dt_s,
        ..SimConfig::default()
    };
    let report = settle_shape(
        &robot,
        &psi,
        config,
        args.ramp_s,
        args.hold_s,
        &args.obstacle,
    )?;
    println!(
        "robot {} settled for {:.2} s (ramp {:.2} s) at dt {} ms; world = robot base, mm",
        robot.name,
        args.ramp_s + args.hold_s,
        args.ramp_s,
        args.dt_s * 1e3
    );
    for s in &report.segments {
        let mm = |p: [f64; 3]| {
            format!(
                "({:8.3}, {:8.3}, {:8.3})",
                p[0] * 1e3,
                p[1] * 1e3,
                p[2] * 1e3
            )
        };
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
    if let Some(path) = &args.json {
        let mut text = serde_json::to_string_pretty(&report).expect("plain data");
        text.push('\n');
        std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))?;
        println!("shape written to {}", path.display());
    }
    Ok(())
}

fn list(args: ListArgs) -> Result<()> {
    let entries = axode::scenario::catalogue(&args.scenes)?;
    let width = entries.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
    for (name, description) in entries {
        println!("{name:width$}  {description}");
    }
    Ok(())
}

fn load_scenario(name: &str, scenes: &Path) -> Result<axode::scenario::Scenario> {
    let path = axode::scenario::resolve(name, scenes);
    Ok(axode::scenario::Scenario::load(&path)?)
}

/// Runs `trials` trials from `seed` on the machine's cores (rayon), in trial order.
fn run_trials(
    scenario: &axode::scenario::Scenario,
    seed: u64,
    trials: usize,
) -> Result<Vec<axode::run::TrialResult>> {
    run_trial_range(scenario, seed, 0..trials)
}

/// Runs trials `range` from `seed` on the machine's cores (rayon), in trial order.
fn run_trial_range(
    scenario: &axode::scenario::Scenario,
    seed: u64,
    range: std::ops::Range<usize>,
) -> Result<Vec<axode::run::TrialResult>> {
    use indicatif::{ProgressBar, ProgressStyle};
    use rayon::prelude::*;
    let bar = if range.len() > 1 {
        let b = ProgressBar::new(range.len() as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{msg} [{bar:30}] {pos}/{len} trials, {elapsed} (eta {eta})",
            )
            .expect("valid template"),
        );
        b.set_message(scenario.name.clone());
        b
    } else {
        ProgressBar::hidden()
    };
    let results: Vec<_> = range
        .into_par_iter()
        .map(|i| {
            let r = axode::run::run_scenario(scenario, i, axode::run::trial_seed(seed, i));
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    Ok(results.into_iter().collect::<Result<Vec<_>, _>>()?)
}

fn run_named(args: RunArgs) -> Result<()> {
    let scenario = load_scenario(&args.scenario, &args.scenes)?;
    let seed = args.seed.unwrap_or(scenario.seed);
    let trials = args.trials.unwrap_or(scenario.trials);
    if trials == 0 {
        bail!("--trials must be at least 1");
    }
    println!(
        "scenario {}: {} ({} trial(s), seeds {}..{}, ChaCha8 per sensor)",
        scenario.name,
        scenario.description,
        trials,
        seed,
        seed + trials as u64 - 1
    );
    let name = format!("{} trial 0 (seed {seed})", scenario.name);
    let mut recorder = open_recording(&args.rerun, &name)?;
    let results = match recorder.as_mut() {
        // The recorded trial runs alone (an observer sees one trial); the others in parallel.
        Some(r) => {
            let first = axode::run::run_scenario_observed(
                &scenario,
                0,
                axode::run::trial_seed(seed, 0),
                r,
            )?;
            let mut all = vec![first];
            all.extend(run_trial_range(&scenario, seed, 1..trials)?);
            all
        }
        None => run_trials(&scenario, seed, trials)?,
    };
    for r in &results {
        if trials > 1 {
            println!("--- trial {} (seed {})", r.trial, r.seed);
        }
        for g in &r.ground_truth {
            println!(
                "segment {}: first true contact at {:.3} s, disk {} (σ = {:.1} mm)",
                g.segment,
                g.first_contact_s,
                g.disk,
                g.sigma_m * 1e3
            );
        }
        print!("{}", r.results.to_text());
        for l in &r.latency_s {
            println!("segment {}: latency {:.3} s", l.segment, l.latency_s);
        }
        let v = axode::run::check_trial(&scenario, r);
        if !v.passed {
            println!("expectations missed: {}", v.failures.join("; "));
        }
    }
    finish_recording(recorder, &args.rerun)?;
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        for r in &results {
            write_csvs(dir, r)?;
        }
        println!("CSVs written to {}", dir.display());
    }
    if let Some(path) = &args.json {
        let text = if results.len() == 1 {
            serde_json::to_string_pretty(&results[0])
        } else {
            serde_json::to_string_pretty(&serde_json::json!({
                "trials": results,
                "summary": summary(&results),
            }))
        }
        .expect("plain data");
        std::fs::write(path, text + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("results written to {}", path.display());
    }
    Ok(())
}

/// Per segment over trials: detections, and the spread of the detection instants and latencies.
fn summary(results: &[axode::run::TrialResult]) -> serde_json::Value {
    let n = results.first().map_or(0, |r| r.results.segments.len());
    let segments: Vec<serde_json::Value> = (1..=n)
        .map(|k| {
            let detected: Vec<f64> = results
                .iter()
                .filter_map(|r| {
                    r.results
                        .segments
                        .iter()
                        .find(|s| s.segment == k)?
                        .detected_at_s
                })
                .collect();
            let mut latencies: Vec<f64> = results
                .iter()
                .filter_map(|r| {
                    r.latency_s
                        .iter()
                        .find(|l| l.segment == k)
                        .map(|l| l.latency_s)
                })
                .collect();
            latencies.sort_by(f64::total_cmp);
            let spread = detected.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - detected.iter().cloned().fold(f64::INFINITY, f64::min);
            serde_json::json!({
                "segment": k,
                "detections": detected.len(),
                "detection_spread_s": if detected.is_empty() { None } else { Some(spread) },
                "median_latency_s": latencies.get(latencies.len() / 2),
                "max_latency_s": latencies.last(),
            })
        })
        .collect();
    serde_json::json!({ "trials": results.len(), "segments": segments })
}

fn write_csvs(dir: &Path, r: &axode::run::TrialResult) -> Result<()> {
    use std::fmt::Write as _;
    let mut mu =
        String::from("t_s,available_s,segment,mu_m,epsilon_m,gate_open,omega_model_rad_s\n");
    for (k, recs) in r.mu.iter().enumerate() {
        for rec in recs {
            let s = &rec.step;
            let _ = writeln!(
                mu,
                "{},{},{},{},{},{},{}",
                s.t_s,
                s.available_s,
                k + 1,
                s.score.map_or(String::new(), |m| m.to_string()),
                s.threshold,
                s.gate_open as u8,
                s.omega_model_rad_s
            );
        }
    }
    let mut truth = String::from("t_s,segment,disk,obstacle,sigma_m,normal_force_n,distance_m\n");
    for (t, contacts) in &r.contacts {
        for c in contacts {
            let _ = writeln!(
                truth,
                "{t},{},{},{},{},{},{}",
                c.segment, c.disk, c.obstacle, c.sigma_m, c.normal_force_n, c.distance_m
            );
        }
    }
    let stem = format!("{}-trial{}", r.scenario, r.trial);
    for (name, text) in [
        (format!("{stem}-mu.csv"), mu),
        (format!("{stem}-ground-truth.csv"), truth),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

fn check(args: CheckArgs) -> Result<()> {
    let names: Vec<String> = if args.scenarios.is_empty() {
        axode::scenario::catalogue(&args.scenes)?
            .into_iter()
            .map(|(n, _)| n)
            .collect()
    } else {
        args.scenarios.clone()
    };
    let mut missed = 0;
    println!("{:<22} {:>6} {:>6}  result", "scenario", "trial", "seed");
    for name in &names {
        let scenario = load_scenario(name, &args.scenes)?;
        let trials = args
            .max_trials
            .map_or(scenario.trials, |m| m.min(scenario.trials));
        for r in run_trials(&scenario, scenario.seed, trials)? {
            let v = axode::run::check_trial(&scenario, &r);
            if !v.passed {
                missed += 1;
            }
            println!(
                "{:<22} {:>6} {:>6}  {}",
                scenario.name,
                v.trial,
                v.seed,
                if v.passed {
                    "pass".to_string()
                } else {
                    format!("MISS: {}", v.failures.join("; "))
                }
            );
        }
    }
    if missed > 0 {
        bail!("{missed} trial(s) missed their expectations");
    }
    println!("all expectations met");
    Ok(())
}
