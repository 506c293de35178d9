//! The axode command line: parses arguments into a validated configuration, then calls the
//! library. anyhow lives only here; each command is one small function in `commands/`.

mod args;
mod commands;
mod interrupt;
mod recording;

use clap::Parser;

use args::Cli;

fn main() {
    if let Err(err) = commands::dispatch(Cli::parse()) {
        eprintln!("axode: error: {}", message(&err));
        std::process::exit(1);
    }
}

/// The error and its causes, each once: the library's errors often print their source inside
/// their own message (`scenario X: <source>`), which anyhow's `{:#}` would repeat.
fn message(err: &anyhow::Error) -> String {
    let mut text = err.to_string();
    for cause in err.chain().skip(1) {
        let cause = cause.to_string();
        if !text.contains(&cause) {
            text.push_str(": ");
            text.push_str(&cause);
        }
    }
    text
}
