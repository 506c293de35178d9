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

/// 1-based (line, column) of byte offset `offset` in `text`; the column counts characters.
///
/// Offsets past the end are clamped to the end and offsets inside a multi-byte character
/// count that character, so this never panics whatever the parser reports.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let bytes = text.as_bytes();
    let before = &bytes[..offset.min(bytes.len())];
    let line_start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    let line = 1 + before.iter().filter(|&&b| b == b'\n').count();
    let column = 1 + before[line_start..]
        .iter()
        .filter(|&&b| b & 0xC0 != 0x80)
        .count();
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_is_one_based_and_counts_characters() {
        let text = "a = 1\nbé = 2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        assert_eq!(line_column(text, 6 + 6), (2, 6));
        assert_eq!(line_column(text, 1000), (3, 1));
        assert_eq!(line_column(text, 8), (2, 3));
    }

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
