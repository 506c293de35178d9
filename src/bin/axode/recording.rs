//! The Rerun recording a run's flags ask for (`--save`, `--spawn`, `--connect`), or nothing when
//! axode is built without the `rerun` feature.

use anyhow::Result;

use crate::args::RerunArgs;

/// What records a run for the viewer: a Rerun sink, or (built without Rerun) nothing.
#[cfg(feature = "rerun")]
pub type Recorder = axode::sinks::rerun::RerunSink;
#[cfg(not(feature = "rerun"))]
pub type Recorder = axode::observe::NoObserver;

/// The recording the flags ask for, named `name` in the viewer; `None` when none is asked for
/// or `--spawn` found no viewer (after saying so).
#[cfg(feature = "rerun")]
pub fn open(args: &RerunArgs, name: &str) -> Result<Option<Recorder>> {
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
pub fn open(args: &RerunArgs, _name: &str) -> Result<Option<Recorder>> {
    if args.save.is_some() || args.spawn || args.connect.is_some() {
        anyhow::bail!(
            "--save/--spawn/--connect: axode was built without Rerun support \
             (rebuild with the default `rerun` feature)"
        );
    }
    Ok(None)
}

/// Flushes the recording (waiting for a viewer to take it) and says where it went. A viewer
/// that went away is one warning: the run's results do not depend on it.
#[cfg(feature = "rerun")]
pub fn finish(recorder: Option<Recorder>, args: &RerunArgs) -> Result<()> {
    let Some(mut sink) = recorder else {
        return Ok(());
    };
    let finished = sink.finish(std::time::Duration::from_secs(30));
    if let Some(w) = sink.viewer_warning() {
        eprintln!("axode: warning: {w}");
    }
    finished?;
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
pub fn finish(_recorder: Option<Recorder>, _args: &RerunArgs) -> Result<()> {
    Ok(())
}

/// Checks, before the run, that `--save` can write its file.
pub fn check_target(args: &RerunArgs) -> Result<()> {
    if let Some(path) = &args.save {
        axode::results::check_file_writable(path)?;
    }
    Ok(())
}
