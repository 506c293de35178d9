//! Errors of loading a scene file, each naming the file and, where the text is at fault, the
//! 1-based line and column of the offending key or value, like a compiler does.

use std::path::PathBuf;

use crate::robot::RobotError;

/// Why a scene file could not be loaded.
///
/// Every variant carries the path of the scene file so that a message shown on its own still
/// tells a person where to look. Lines and columns are 1-based; a column counts characters
/// (Unicode scalar values), not bytes, from the start of the line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// A file or directory could not be read (missing, unreadable, not UTF-8).
    #[error("{}: cannot read", path.display())]
    Io {
        /// The file (or, for [`catalogue`](super::catalogue), the directory) that was asked for.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },

    /// The text is not a scene in the TOML format: a syntax error, a value of the wrong type,
    /// an unknown key (every table denies unknown keys, so typos do not pass silently), an
    /// unknown choice (`reaction = "stop"`) or a missing required key inside a table.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Parse {
        /// The scene file (or the name given to `from_toml_str`).
        path: PathBuf,
        /// 1-based line of the error (1 if the parser gave no position).
        line: usize,
        /// 1-based column, in characters (1 if the parser gave no position).
        column: usize,
        /// The TOML parser's message, without the source excerpt.
        message: String,
    },

    /// The file parses but describes a scene that cannot be run: a value out of range, a ψ
    /// vector of the wrong length for the robot, a contact on a disk the robot does not have,
    /// a missing robot or mesh file, ...
    #[error("{}:{line}:{column}: {field}: {message}", path.display())]
    Invalid {
        /// The scene file (or the name given to `from_toml_str`).
        path: PathBuf,
        /// 1-based line of the offending value (of the table, for a key that is missing).
        line: usize,
        /// 1-based column of the offending value, in characters.
        column: usize,
        /// Dotted path of the offending key as written in the file, e.g. `obstacle[2].hit.disk`
        /// or `trajectory.waypoint[3].t_s`. Table-array indices are 1-based, counted from the
        /// top of the file; indices into a value array are 1-based too (`pipeline.epsilon_mm[2]`
        /// is ε of segment 2).
        field: String,
        /// What is wrong, with the value found in the file's units.
        message: String,
    },

    /// The scene's robot file exists but does not load.
    #[error("{}: robot file: {source}", path.display())]
    Robot {
        /// The scene file that names the robot.
        path: PathBuf,
        /// Why the robot file did not load (it names the robot file, line and column).
        source: RobotError,
    },
}

pub(crate) use crate::text_pos::line_column;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_is_path_line_column_field_message() {
        let e = ScenarioError::Invalid {
            path: "scenes/x.toml".into(),
            line: 3,
            column: 9,
            field: "obstacle[1].hit.disk".into(),
            message: "must be 1 to 7, got 9".into(),
        };
        assert_eq!(
            e.to_string(),
            "scenes/x.toml:3:9: obstacle[1].hit.disk: must be 1 to 7, got 9"
        );
    }
}
