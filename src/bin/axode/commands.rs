//! One function per command: each takes its parsed arguments, calls the library and prints.

mod methods;
mod replay;
mod reproduce;
mod scenes;
mod shape;
mod sweep;
mod synth;

use std::path::Path;

use anyhow::{Context, Result};

use crate::args::{Cli, Command};

pub fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Replay(args) => replay::replay(args),
        Command::Synth(args) => synth::synth(args),
        Command::Shape(args) => shape::shape(args),
        Command::List(args) => scenes::list(args),
        Command::Run(args) => scenes::run(args),
        Command::Check(args) => scenes::check(args),
        Command::Methods => methods::methods(),
        Command::Sweep(args) => sweep::sweep(args),
        Command::Merge(args) => sweep::merge(args),
        Command::Reproduce(args) => reproduce::reproduce(args),
    }
}

/// Says what of `robot` the simulator ignores (before a simulated run).
fn warn_unsimulated(robot: &axode::robot::Robot) {
    for w in axode::sim::ignored_by_simulator(robot) {
        eprintln!("axode: warning: {w}");
    }
}

/// Checks before any work that each output file the command will write can be written.
fn check_outputs<'a>(
    files: impl IntoIterator<Item = &'a Option<std::path::PathBuf>>,
) -> Result<()> {
    for path in files.into_iter().flatten() {
        axode::results::check_file_writable(path)?;
    }
    Ok(())
}

/// Writes `text` to `path` whole (a temporary file renamed into place) and says so.
fn write_output(path: &Path, text: &str, what: &str) -> Result<()> {
    axode::results::write_atomic(path, text.as_bytes())
        .with_context(|| format!("writing the {what}"))?;
    println!("{what} written to {}", path.display());
    Ok(())
}
