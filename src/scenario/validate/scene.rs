//! The top level of a scene: its description, robot, duration and counts, and the order in which
//! its tables are checked.

use std::path::{Path, PathBuf};

use crate::control::ControllerConfig;
use crate::pipeline::PipelineConfig;
use crate::robot::Robot;

use super::controller::controller;
use super::ctx::{not_applicable, Ctx};
use super::expect::expect;
use super::measure::measure;
use super::obstacle::obstacle;
use super::pipeline::{physics, pipeline};
use super::sensors::{sensors, with_mounts};
use super::trajectory::trajectory;
use crate::scenario::error::ScenarioError;
use crate::scenario::model::{
    Expect, Measure, ObstacleSpec, PhysicsSpec, Reaction, Scenario, SensorOverrides, SensorSpec,
    Trajectory, DEFAULT_SENSOR_PRESET, MAX_DURATION_S, MAX_TRIALS,
};
use crate::scenario::schema::RawScenario;
use crate::text_pos::SpannedChecks;

/// Where a scene's robot file is read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Files {
    Disk,
    /// The catalogue compiled into the binary ([`crate::scenario::catalogue::EMBEDDED`]).
    Embedded,
}

/// Validates `raw` (parsed from `text`, the scene file `path`) and converts it to SI.
pub(crate) fn build(
    raw: RawScenario,
    text: &str,
    path: &Path,
    files: Files,
) -> Result<Scenario, ScenarioError> {
    let cx = Ctx { text, path };
    let base_dir = path.parent().unwrap_or(Path::new(""));
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();

    let description = description(&cx, &raw)?;
    let (robot_file, robot) = robot(&cx, &raw, base_dir, files)?;
    let n = robot.n_segments();

    // duration, seed, trials, reaction
    let duration_s = match &raw.duration_s {
        Some(d) => {
            let v = cx.positive(d, "duration_s")?;
            if v > MAX_DURATION_S {
                return Err(cx.err(
                    d.span(),
                    "duration_s",
                    format!(
                        "must be at most {MAX_DURATION_S} s (24 h of simulated time, a day's \
                         soak), got {v}"
                    ),
                ));
            }
            v
        }
        None => return Err(cx.missing(0..0, "duration_s", " (simulated time of one trial, s)")),
    };
    let seed = match &raw.seed {
        Some(s) => cx.int_in(s, "seed", 0, usize::MAX, "zero or positive")? as u64,
        None => 0,
    };
    let trials = match &raw.trials {
        Some(t) => cx.int_in(
            t,
            "trials",
            1,
            MAX_TRIALS,
            &format!("from 1 to {MAX_TRIALS} (axode sweep runs more)"),
        )?,
        None => 1,
    };
    let reaction = raw
        .reaction
        .as_ref()
        .map_or(Reaction::None, |r| *r.get_ref());

    let (trajectory, base_path) =
        match &raw.trajectory {
            Some(t) => trajectory(&cx, t, &robot)?,
            None => return Err(cx.missing(
                0..0,
                "trajectory",
                " (a [trajectory] table with kind = \"quintic\", \"waypoints\" or \"task-space\")",
            )),
        };

    let mut obstacles: Vec<ObstacleSpec> = Vec::with_capacity(raw.obstacle.len());
    for (i, o) in raw.obstacle.iter().enumerate() {
        let spec = obstacle(&cx, o, i + 1, &robot, duration_s, base_dir, &obstacles)?;
        obstacles.push(spec);
    }

    let sensors = match &raw.sensors {
        Some(s) => sensors(&cx, s.get_ref(), &robot)?,
        None => SensorSpec::resolve(
            DEFAULT_SENSOR_PRESET,
            SensorOverrides::default(),
            Vec::new(),
            &robot,
        )
        .expect("the default preset is built in"),
    };
    let robot = with_mounts(robot, &sensors.add_mounts);
    let pipeline = match &raw.pipeline {
        Some(p) => pipeline(&cx, p.get_ref(), n)?,
        None => PipelineConfig::default(),
    };
    let physics = match &raw.physics {
        Some(p) => physics(&cx, p.get_ref())?,
        None => PhysicsSpec::default(),
    };
    let controller = match &raw.controller {
        Some(c) => controller(&cx, c.get_ref())?,
        None => ControllerConfig::default(),
    };
    if matches!(trajectory, Trajectory::TaskSpace(_)) {
        let ctx = "a task-space trajectory (its damped-least-squares controller commands ψ)";
        not_applicable(&cx, &raw.controller, "controller", ctx)?;
        if reaction != Reaction::None {
            let r = raw
                .reaction
                .as_ref()
                .expect("a reaction other than none was given");
            return Err(cx.err(
                r.span(),
                "reaction",
                "a task-space trajectory's controller does not react to detections; use \
                 reaction = \"none\""
                    .into(),
            ));
        }
    }
    if matches!(trajectory, Trajectory::TaskSpace(_)) {
        // Placement runs the scene's free path (ψ(t) on the commanded base), which a closed
        // loop has not: its commands depend on what the tip sensor measures.
        if let Some((i, _)) = raw
            .obstacle
            .iter()
            .enumerate()
            .find(|(_, o)| o.get_ref().hit.is_some())
        {
            let hit = raw.obstacle[i]
                .get_ref()
                .hit
                .as_ref()
                .expect("found by its hit");
            return Err(cx.err(
                hit.span(),
                &format!("obstacle[{}].hit", i + 1),
                "hit obstacles are placed on a joint-space trajectory's free path; a \
                 task-space trajectory's path depends on the tip sensor's feedback (its \
                 controller closes the loop on it), so give the obstacle's shape explicitly"
                    .into(),
            ));
        }
    }
    let measure = match &raw.measure {
        Some(m) => measure(&cx, m.get_ref(), &trajectory)?,
        None => Measure::default(),
    };
    let expect = match &raw.expect {
        Some(e) => expect(&cx, e.get_ref(), n)?,
        None => Expect::default(),
    };

    Ok(Scenario {
        name,
        description,
        robot_file,
        robot,
        trajectory,
        base_path,
        obstacles,
        sensors,
        pipeline,
        physics,
        controller,
        reaction,
        duration_s,
        seed,
        trials,
        measure,
        expect,
    })
}

/// The one-line `description`, trimmed.
fn description(cx: &Ctx<'_>, raw: &RawScenario) -> Result<String, ScenarioError> {
    let Some(d) = &raw.description else {
        return Err(cx.missing(0..0, "description", " (one line for `axode list`)"));
    };
    let s = d.get_ref();
    if s.trim().is_empty() {
        return Err(cx.err(
            d.span(),
            "description",
            "must not be empty (it is the scene's line in `axode list`)".into(),
        ));
    }
    if s.contains(['\n', '\r']) {
        return Err(cx.err(
            d.span(),
            "description",
            "must be one line (it is the scene's line in `axode list`)".into(),
        ));
    }
    Ok(s.trim().to_owned())
}

/// The robot file named by `robot` (relative to the scene's directory `base_dir`) and the robot
/// loaded from it, from disk or from the embedded catalogue.
fn robot(
    cx: &Ctx<'_>,
    raw: &RawScenario,
    base_dir: &Path,
    files: Files,
) -> Result<(PathBuf, Robot), ScenarioError> {
    let Some(robot_key) = &raw.robot else {
        return Err(cx.missing(
            0..0,
            "robot",
            " (the robot file, relative to the scene file)",
        ));
    };
    let robot_file = base_dir.join(robot_key.get_ref());
    let embedded = match files {
        Files::Disk => None,
        Files::Embedded => crate::scenario::catalogue::embedded_file(&robot_file),
    };
    let found = match files {
        Files::Disk => robot_file.is_file(),
        Files::Embedded => embedded.is_some(),
    };
    if !found {
        return Err(cx.err(
            robot_key.span(),
            "robot",
            format!(
                "no robot file {} (the path is relative to the scene file's directory)",
                robot_file.display()
            ),
        ));
    }
    let robot = match embedded {
        Some(text) => Robot::from_toml_str(text, &robot_file),
        None => Robot::load(&robot_file),
    }
    .map_err(|source| ScenarioError::Robot {
        path: cx.path.to_path_buf(),
        source,
    })?;
    Ok((robot_file, robot))
}
