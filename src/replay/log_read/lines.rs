//! File lines as an editor shows them, and csv errors turned into [`LogError`]s that name them.

use crate::replay::error::LogError;

/// Maps byte offsets to 1-based editor lines (line ends: LF, CRLF or a lone CR).
pub(super) struct Lines<'a> {
    data: &'a [u8],
    /// Byte offset at which each line starts; `starts[0] == 0`.
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    pub(super) fn new(data: &'a [u8]) -> Self {
        let mut starts = vec![0];
        let mut i = 0;
        while i < data.len() {
            match data[i] {
                b'\n' => starts.push(i + 1),
                b'\r' if data.get(i + 1) != Some(&b'\n') => starts.push(i + 1),
                _ => {}
            }
            i += 1;
        }
        Lines { data, starts }
    }

    /// The line of the record the csv reader started reading at byte `from`: skips what the
    /// reader skips before a record (a UTF-8 BOM at the start, line ends, `#` comment lines).
    pub(super) fn record_line(&self, from: u64) -> u64 {
        let data = self.data;
        let mut b = usize::try_from(from).unwrap_or(usize::MAX).min(data.len());
        if b == 0 && data.starts_with(b"\xEF\xBB\xBF") {
            b = 3;
        }
        loop {
            while b < data.len() && (data[b] == b'\n' || data[b] == b'\r') {
                b += 1;
            }
            if b < data.len() && data[b] == b'#' {
                while b < data.len() && data[b] != b'\n' && data[b] != b'\r' {
                    b += 1;
                }
            } else {
                break;
            }
        }
        self.starts.partition_point(|&s| s <= b) as u64
    }

    pub(super) fn of_position(&self, pos: Option<&csv::Position>) -> Option<u64> {
        pos.map(|p| self.record_line(p.byte()))
    }
}

/// `e`, raised while reading `source_name`, with the line it happened on.
pub(super) fn map_csv_error(e: csv::Error, source_name: &str, lines: &Lines) -> LogError {
    let line = lines.of_position(e.position());
    let message = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(source) => LogError::Io {
            path: source_name.into(),
            source,
        },
        csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => match lines.of_position(pos.as_ref()).or(line) {
            Some(line) => LogError::FieldCount {
                source_name: source_name.to_owned(),
                line,
                expected: expected_len,
                found: len,
            },
            None => LogError::Csv {
                source_name: source_name.to_owned(),
                line: None,
                message: format!("row has {len} fields, the header has {expected_len}"),
            },
        },
        csv::ErrorKind::Utf8 { err, .. } => LogError::Csv {
            source_name: source_name.to_owned(),
            line,
            message: format!("invalid UTF-8 in field {}", err.field() + 1),
        },
        _ => LogError::Csv {
            source_name: source_name.to_owned(),
            line,
            message,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_follow_the_editor() {
        let data = b"# c\r\nt,a\r\n\r\n# x\n1,2\r3,4\n";
        let l = Lines::new(data);
        assert_eq!(l.record_line(0), 2);
        assert_eq!(l.record_line(5), 2);
        // After the header's CRLF the reader resumes at the blank line (line 3).
        assert_eq!(l.record_line(10), 5);
        assert_eq!(l.record_line(data.len() as u64), 7);
        assert_eq!(l.record_line(u64::MAX), 7);
        let bom = b"\xEF\xBB\xBF#c\nt\n";
        assert_eq!(Lines::new(bom).record_line(0), 2);
    }
}
