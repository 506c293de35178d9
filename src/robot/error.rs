//! Errors of loading a robot file, each naming the file and, where the text is at fault, the
//! 1-based line and column of the offending key or value, like a compiler does.

use std::path::PathBuf;

/// Why a robot file could not be loaded.
///
/// Every variant carries the path of the file so that a message shown on its own still tells a
/// person where to look. Lines and columns are 1-based; a column counts characters (Unicode
/// scalar values), not bytes, from the start of the line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RobotError {
    /// The file could not be read (missing, unreadable, not UTF-8).
    #[error("{}: cannot read robot file", path.display())]
    Io {
        /// The file that was asked for.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },

    /// The text is not a robot description in the TOML format: a syntax error, a value of the
    /// wrong type, an unknown key (every table denies unknown keys, so typos do not pass
    /// silently) or a missing required key.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Parse {
        /// The file (or the name given to `from_toml_str`).
        path: PathBuf,
        /// 1-based line of the error (1 if the parser gave no position).
        line: usize,
        /// 1-based column, in characters (1 if the parser gave no position).
        column: usize,
        /// The TOML parser's message, without the source excerpt.
        message: String,
    },

    /// The file parses but describes a robot that cannot exist or cannot be used (a
    /// non-positive length, overlapping disks, too few actuators, ...).
    #[error("{}:{line}:{column}: {field}: {message}", path.display())]
    Invalid {
        /// The file (or the name given to `from_toml_str`).
        path: PathBuf,
        /// 1-based line of the offending value.
        line: usize,
        /// 1-based column of the offending value, in characters.
        column: usize,
        /// Dotted path of the offending key as written in the file, e.g.
        /// `segment[2].actuation.count`. Table-array indices are 1-based, counted as a person
        /// counts the `[[segment]]` / `[[sensor]]` tables from the top of the file (so
        /// `segment[2]` is segment k = 2 of the paper, and `sensor[1]` is the first `[[sensor]]`
        /// table whatever its `id`).
        field: String,
        /// What is wrong, with the value found in the file's units.
        message: String,
    },
}

pub(crate) use crate::text_pos::line_column;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_is_path_line_column_field_message() {
        let e = RobotError::Invalid {
            path: "scenes/robots/x.toml".into(),
            line: 12,
            column: 13,
            field: "segment[2].length_mm".into(),
            message: "must be positive, got -5".into(),
        };
        assert_eq!(
            e.to_string(),
            "scenes/robots/x.toml:12:13: segment[2].length_mm: must be positive, got -5"
        );
    }
}
