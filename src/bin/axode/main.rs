//! The axode command line: parses arguments into a validated configuration, then calls the
//! library. anyhow lives only here; each command is one small function in `commands/`.

mod args;
mod commands;
mod recording;

use clap::Parser;

use args::Cli;

fn main() {
    if let Err(err) = commands::dispatch(Cli::parse()) {
        eprintln!("axode: error: {err:#}");
        std::process::exit(1);
    }
}
