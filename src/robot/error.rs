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
    // Count UTF-8 lead bytes (not continuation bytes 10xxxxxx) between line start and offset.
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
        assert_eq!(line_column(text, 4), (1, 5));
        assert_eq!(line_column(text, 6), (2, 1));
        // "bé = " is 6 bytes but 5 characters: the value starts at column 6.
        assert_eq!(line_column(text, 6 + 6), (2, 6));
        // Past the end: clamped, no panic.
        assert_eq!(line_column(text, 1000), (3, 1));
        // Inside the two-byte 'é': still no panic.
        assert_eq!(line_column(text, 8), (2, 3));
    }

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
