//! Positions in a text file as an editor shows them, for error messages.

/// 1-based (line, column) of byte offset `offset` in `text`; the column counts characters.
///
/// Offsets past the end are clamped to the end and offsets inside a multi-byte character
/// count that character, so this never panics whatever the parser reports.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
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
}
