//! `axode replay`: the pipeline on a recorded tracker log, in memory bounded whatever its length.
//!
//! Two passes over the file: the first checks every row and counts (nothing is kept), so a
//! bad row late in an hour-long log is reported before any work and no result is written; the
//! second streams the samples through the methods. The second parse costs about as much as the
//! first (docs/measurements.md, "Memory of long runs").

use anyhow::{Context, Result};
use axode::observe::{NoObserver, RunObserver};
use axode::pipeline::PipelineEvent;
use axode::replay::{scan_log_until, LogError, LogStream};
use axode::robot::Robot;
use axode::run::{run_stream_until, StreamSource};

use super::{check_outputs, write_output};
use crate::args::ReplayArgs;
use crate::recording;

pub fn replay(args: ReplayArgs) -> Result<()> {
    let config = args.pipeline.config()?;
    check_outputs([&args.json])?;
    recording::check_target(&args.rerun)?;
    let robot = Robot::load(&args.robot)?;
    let stop = crate::interrupt::on_ctrl_c()?;
    let Some(log) = scan_log_until(&args.log, robot.n_segments(), &stop)? else {
        anyhow::bail!(
            "interrupted while checking {}: nothing replayed, nothing written",
            args.log.display()
        );
    };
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
    if !log.sensors_present.is_empty() && log.indicators_present.is_empty() {
        eprintln!(
            "axode: note: {}: no distortion-indicator columns (sensor<s>.indicator): a metal \
             object brought near reads as a contact to the guard and to every method \
             (docs/methods.md, \"Sensor faults\")",
            args.log.display()
        );
    }
    let source = StreamSource {
        robot_file: args.robot.display().to_string(),
        log_file: Some(args.log.display().to_string()),
        dropouts: log.dropouts,
    };
    let on_event = |event: &PipelineEvent| match event {
        PipelineEvent::Detected { segment, detection } => eprintln!(
            "axode: segment {segment}: contact detected at {:.3} s",
            detection.detected_available_s
        ),
        PipelineEvent::SensorFault { fault } => eprintln!(
            "axode: {:.3} s: sensor fault, not a contact: {}; sensor(s) {:?} masked",
            fault.detected_s, fault.cause, fault.sensors
        ),
        PipelineEvent::SensorResumed { fault } => eprintln!(
            "axode: {:.3} s: sensor(s) {:?} trusted again",
            fault.resumed_s.unwrap_or(fault.detected_s),
            fault.sensors
        ),
        _ => {}
    };
    let mut recorder = recording::open(&args.rerun, &format!("replay {}", args.log.display()))?;
    let mut no_viewer = NoObserver;
    let observer: &mut dyn RunObserver = match recorder.as_mut() {
        Some(r) => r,
        None => &mut no_viewer,
    };
    let mut late: Option<LogError> = None;
    let samples = LogStream::open(&args.log, robot.n_segments())?
        .map_while(|sample| sample.map_err(|e| late = Some(e)).ok());
    let run = run_stream_until(
        &robot,
        samples,
        &config,
        &args.methods.methods,
        source,
        on_event,
        observer,
        &stop,
    )?;
    // Checked whole a moment ago: a bad or missing row now is a file changed under us.
    let changed = || {
        format!(
            "{}: the log changed while it was replayed; no results written",
            args.log.display()
        )
    };
    if let Some(e) = late {
        return Err(e).with_context(changed);
    }
    if !run.incomplete && run.results.source.samples != log.samples {
        anyhow::bail!("{}", changed());
    }
    let interrupted = crate::interrupt::interrupted(&stop) && run.incomplete;
    if run.methods.is_empty() {
        print!("{}", run.results.to_text());
    }
    for m in &run.methods {
        println!("=== method {}", m.method.label);
        print!("{}", m.to_text());
    }
    // The results first: a recording that fails to finish leaves them written.
    if let Some(path) = &args.json {
        write_output(path, &run.to_json(), "results")?;
    }
    if interrupted {
        anyhow::bail!(
            "interrupted: {} of {} samples replayed; what was done is written, marked incomplete",
            run.results.source.samples,
            log.samples
        );
    }
    recording::finish(recorder, &args.rerun)
}
