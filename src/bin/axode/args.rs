//! The command line's argument types (clap), and their conversion into the library's
//! configurations.

mod pipeline;

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

pub use pipeline::PipelineArgs;

#[derive(Parser)]
#[command(
    name = "axode",
    version,
    about = "Contact detection and localization on multi-segment continuum robots (Bajo & Simaan 2012)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Run detection (Algorithm 1) and localization (Algorithm 2) on a recorded tracker log.
    Replay(ReplayArgs),
    /// List the named scenarios with their descriptions and where each came from.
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
    /// List the detection and localization methods with their parameters and defaults.
    Methods,
    /// Run a Monte Carlo study: scenes × grid × seeds, every method configuration scored on
    /// each simulated trial; writes DIR/trials.csv, summary.json and latency/ROC plots.
    Sweep(SweepArgs),
    /// Combine the directories of a sweep's shards into the files a single run writes.
    Merge(MergeArgs),
    /// Reproduce the paper's Section VIII side by side: Figs 4, 7–11 as plots, Tables III–V
    /// beside the paper's numbers, A3/A4 measured; writes DIR/report.md with its images.
    Reproduce(ReproduceArgs),
}

/// The methods a run or replay drives.
#[derive(Args)]
#[command(next_help_heading = "Methods")]
pub struct MethodArgs {
    /// A method to run, NAME or NAME:KEY=VALUE,… (repeatable; see `axode methods`): every one
    /// watches the same samples; the first is the one the scene's reaction acts on. Without
    /// it, the paper's method as the scene (or replay's flags) configures it.
    #[arg(long = "method", value_name = "NAME[:KEY=VALUE,…]", value_parser = parse_method)]
    pub methods: Vec<axode::method::MethodConfig>,
}

fn parse_method(text: &str) -> Result<axode::method::MethodConfig, String> {
    axode::method::MethodConfig::parse(text).map_err(|e| e.to_string())
}

/// Where named scenes come from.
#[derive(Args)]
pub struct ScenesArg {
    /// Directory of scene files (default: $AXODE_SCENES, else the catalogue built into axode).
    #[arg(long, value_name = "DIR")]
    pub scenes: Option<PathBuf>,
}

impl ScenesArg {
    pub fn catalogue(&self) -> axode::scenario::Catalogue {
        axode::scenario::Catalogue::choose(self.scenes.clone())
    }
}

#[derive(Args)]
pub struct ReproduceArgs {
    /// Directory for report.md, the figures (SVG, PNG), summary.json and runs/.
    #[arg(long, default_value = "target/reproduce")]
    pub out: PathBuf,
    /// Trials of the repeating scenes (Fig 11, Tables III–V; default: each scene's own), 1 to
    /// 1000.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=axode::scenario::MAX_TRIALS as u64))]
    pub trials: Option<u64>,
    /// Skip the second set of runs with the paper's tiered controller (Section VII) on: open
    /// loop only, in half the time.
    #[arg(long)]
    pub open_loop_only: bool,
    /// Skip Kastner et al.'s wall experiment (seed 004; `sweeps/kastner-wall.toml`, every method,
    /// `--trials` seeds per cell, default ten: 320 trials, about 2½ minutes on 2 cores).
    #[arg(long)]
    pub no_kastner_wall: bool,
    /// Skip DESectBot's decoupling test and trajectory following (seed 001; 22 runs, about
    /// 10 s on 2 cores in a release build).
    #[arg(long)]
    pub no_desectbot: bool,
    #[command(flatten)]
    pub scenes: ScenesArg,
}

#[derive(Args)]
pub struct ReplayArgs {
    /// Robot description (scenes/robots/*.toml).
    #[arg(long)]
    pub robot: PathBuf,
    /// Tracker log (CSV, SI; see docs/design.md "Replay log").
    #[arg(long)]
    pub log: PathBuf,
    /// Write the results document (JSON) here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub rerun: RerunArgs,
}

/// A Rerun recording of the run, with the flags Rerun's own tools use.
#[derive(Args)]
#[command(next_help_heading = "Rerun recording (run: trial 0 only)")]
pub struct RerunArgs {
    /// Save a Rerun recording here; open it with `rerun FILE.rrd` (viewer: pip install
    /// rerun-sdk==0.36.3).
    #[arg(long, value_name = "FILE.rrd")]
    pub save: Option<PathBuf>,
    /// Start a Rerun viewer (`rerun` on PATH) and stream to it; without one, say how to
    /// install it and go on without a viewer.
    #[arg(long, conflicts_with = "connect")]
    pub spawn: bool,
    /// Stream to a running Rerun viewer (default URL rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL", num_args = 0..=1,
          default_missing_value = "rerun+http://127.0.0.1:9876/proxy")]
    pub connect: Option<String>,
}

#[derive(Args)]
pub struct SynthArgs {
    /// Robot description (scenes/robots/*.toml).
    #[arg(long)]
    pub robot: PathBuf,
    /// Where to write the CSV log.
    #[arg(long)]
    pub out: PathBuf,
    /// A contact SEGMENT:DISK@TIME_S, e.g. 2:4@3.0 (repeatable, one per segment).
    #[arg(long, value_parser = parse_contact)]
    pub contact: Vec<axode::synth::ContactSpec>,
    /// Sample rate, Hz.
    #[arg(long, default_value_t = 40.0)]
    pub rate_hz: f64,
    /// Log duration, s (the quintic runs 5 s from --start-s).
    #[arg(long, default_value_t = 7.0)]
    pub duration_s: f64,
    /// Start of the quintic, s.
    #[arg(long, default_value_t = 1.0)]
    pub start_s: f64,
    /// White position jitter per axis (standard deviation), mm.
    #[arg(long, default_value_t = 0.0)]
    pub jitter_mm: f64,
    /// White orientation jitter per axis (standard deviation), degrees.
    #[arg(long, default_value_t = 0.0)]
    pub jitter_deg: f64,
    /// Probability that a sensor sample drops out.
    #[arg(long, default_value_t = 0.0)]
    pub dropout: f64,
    /// Seed of the ChaCha8 generator behind every random draw.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

#[derive(Args)]
pub struct ListArgs {
    #[command(flatten)]
    pub scenes: ScenesArg,
}

#[derive(Args)]
pub struct RunArgs {
    /// A scenario name (see `axode list`) or a path to a scene file.
    pub scenario: String,
    /// Seed of the first trial (default: the scene's); trial i uses seed + i.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Number of trials, 1 to 1000 (default: the scene's; `axode sweep` runs more);
    /// --save/--spawn/--connect record trial 0 only.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=axode::scenario::MAX_TRIALS as u64))]
    pub trials: Option<u64>,
    /// Write the results document (JSON) here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write μ_k(t) and ground-truth CSVs (one pair per trial) into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Change the scene as a sweep's grid would, KEY=VALUE (repeatable): hit_segment,
    /// hit_disk, hit_at_s, speed, preset, jitter_mm, jitter_deg, friction, compliance,
    /// load_cells, line_friction, controller (open-loop | tiered), tip_payload_g, fault (none |
    /// dropout-burst | metal | jump | nan | out-of-range | non-unit | frozen | creep, or several
    /// joined by +: jump+dropout-burst), fault_mm,
    /// fault_deg (the size of a jump, metal or creep fault).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub scenes: ScenesArg,
    #[command(flatten)]
    pub rerun: RerunArgs,
}

#[derive(Args)]
pub struct SweepArgs {
    /// The study (TOML: scenes, seeds, methods, [grid]; see docs/sweeps.md).
    pub spec: PathBuf,
    /// Directory for spec.toml, trials.csv, summary.json and the plots; a directory left by an
    /// interrupted run of the same spec is resumed.
    #[arg(long)]
    pub out: PathBuf,
    /// Run only the I-th of N disjoint parts of the trials (1 ≤ I ≤ N); `axode merge` combines
    /// the parts.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    pub shard: Option<axode::sweep::Shard>,
    #[command(flatten)]
    pub scenes: ScenesArg,
}

fn parse_shard(text: &str) -> Result<axode::sweep::Shard, String> {
    axode::sweep::Shard::parse(text)
}

#[derive(Args)]
pub struct MergeArgs {
    /// The shards' directories (each written by `axode sweep --shard`).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Directory for the merged files.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub scenes: ScenesArg,
}

#[derive(Args)]
pub struct CheckArgs {
    /// Scenario names or scene files (default: every scenario in the catalogue).
    pub scenarios: Vec<String>,
    /// Run at most this many trials of each scenario.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_trials: Option<u64>,
    #[command(flatten)]
    pub scenes: ScenesArg,
}

#[derive(Args)]
pub struct ShapeArgs {
    /// Robot description (scenes/robots/*.toml).
    #[arg(long)]
    pub robot: PathBuf,
    /// The command θ_L1,δ1,θ_L2,δ2,… in degrees (the paper's convention: 90 is straight).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub psi_deg: Vec<f64>,
    /// Write the shape (JSON) here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Physics step, s.
    #[arg(long, default_value_t = axode::sim::SimConfig::default().dt_s)]
    pub dt_s: f64,
    /// Time over which the command ramps from straight, s.
    #[arg(long, default_value_t = 1.0)]
    pub ramp_s: f64,
    /// Time the command is held before the shape is read, s.
    #[arg(long, default_value_t = 2.0)]
    pub hold_s: f64,
    /// An obstacle, repeatable: the keys of a scene's [[obstacle]] as an inline table, e.g.
    /// 'kind = "rod", a_mm = [-30, 8, 45], b_mm = [30, 8, 45]' (kinds rod, box, sphere,
    /// half-space, mesh; the scene's defaults: friction 0.5, a rod's radius 3 mm).
    #[arg(long, value_name = "TABLE")]
    pub obstacle: Vec<String>,
}

fn parse_contact(text: &str) -> Result<axode::synth::ContactSpec, String> {
    let bad = || format!("expected SEGMENT:DISK@TIME_S such as 2:4@3.0, got {text:?}");
    let (seg_disk, at) = text.split_once('@').ok_or_else(bad)?;
    let (seg, disk) = seg_disk.split_once(':').ok_or_else(bad)?;
    let at_s: f64 = at.trim().parse().map_err(|_| bad())?;
    if !at_s.is_finite() {
        return Err(bad());
    }
    Ok(axode::synth::ContactSpec {
        segment: seg.trim().parse().map_err(|_| bad())?,
        disk: disk.trim().parse().map_err(|_| bad())?,
        at_s,
    })
}
