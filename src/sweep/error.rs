//! Why a sweep cannot be read, planned, run or merged.

use std::path::PathBuf;

/// Why a sweep cannot be read, planned, run or merged. Every variant names the file it is about.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// TOML syntax, a wrong type or an unknown key of a spec.
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },
    /// A value out of range, or a method configuration the registry refuses; `field` is the
    /// dotted key (`grid.hit_disk[2]`, `methods[1]`).
    #[error("{path}:{line}:{column}: {field}: {message}")]
    Invalid {
        path: PathBuf,
        field: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// A grid value that a scene cannot take (a hit on a disk its robot does not have).
    #[error("scene {scene}: grid {key} = {value}: {message}")]
    Grid {
        scene: String,
        key: String,
        value: String,
        message: String,
    },
    /// A rows file (trials.csv or journal.csv) that cannot be read back.
    #[error("{path}: row {row}: {message}")]
    Rows {
        path: PathBuf,
        row: usize,
        message: String,
    },
    /// A plot that could not be drawn or written.
    #[error("plot {path}: {message}")]
    Plot { path: PathBuf, message: String },
    /// A scene of the spec that does not load.
    #[error("{spec}: scenes: {source}")]
    Scene {
        spec: PathBuf,
        source: Box<crate::scenario::ScenarioError>,
    },
    /// A method of the spec that is not registered or not configured right (a spec read from
    /// text reports it as [`SweepError::Invalid`], with its line).
    #[error("{spec}: methods: {source}")]
    Method {
        spec: PathBuf,
        source: crate::method::MethodError,
    },
    /// A trial that could not run.
    #[error("trial {trial} ({scene}, seed {seed}): {source}")]
    Run {
        trial: usize,
        scene: String,
        seed: u64,
        source: Box<crate::run::RunError>,
    },
    #[error("{message}")]
    Other { message: String },
}
