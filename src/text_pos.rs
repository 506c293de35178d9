//! Positions in a text file as an editor shows them, and the value checks that report them.

use crate::math::Vec3;
use std::ops::Range;
use toml::Spanned;

/// Checks of spanned TOML values shared by the robot and scene loaders: each failure becomes
/// the loader's own error pointing at the value.
pub(crate) trait SpannedChecks {
    type Error;

    /// The loader's error for `field` at `span` (a byte range of the file).
    fn err(&self, span: Range<usize>, field: &str, message: String) -> Self::Error;

    /// `value` finite and > 0.
    fn positive(&self, v: &Spanned<f64>, field: &str) -> Result<f64, Self::Error> {
        let x = *v.get_ref();
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(
                v.span(),
                field,
                format!("must be positive, got {}", shown(x)),
            ))
        }
    }

    /// `value` finite and ≥ 0.
    fn non_negative(&self, v: &Spanned<f64>, field: &str) -> Result<f64, Self::Error> {
        let x = *v.get_ref();
        if x.is_finite() && x >= 0.0 {
            Ok(x)
        } else {
            Err(self.err(
                v.span(),
                field,
                format!("must be zero or positive, got {}", shown(x)),
            ))
        }
    }

    /// `value` in [0, 1].
    fn probability(&self, v: &Spanned<f64>, field: &str) -> Result<f64, Self::Error> {
        let x = *v.get_ref();
        if (0.0..=1.0).contains(&x) {
            Ok(x)
        } else {
            Err(self.err(
                v.span(),
                field,
                format!("must be a probability in [0, 1], got {}", shown(x)),
            ))
        }
    }

    fn finite(&self, v: &Spanned<f64>, field: &str) -> Result<f64, Self::Error> {
        let x = *v.get_ref();
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(
                v.span(),
                field,
                format!("must be a finite number, got {}", shown(x)),
            ))
        }
    }

    fn finite3(&self, v: &Spanned<[f64; 3]>, field: &str) -> Result<Vec3, Self::Error> {
        let a = *v.get_ref();
        if a.iter().all(|x| x.is_finite()) {
            Ok(Vec3::new(a[0], a[1], a[2]))
        } else {
            Err(self.err(
                v.span(),
                field,
                format!("must be three finite numbers, got {a:?}"),
            ))
        }
    }
}

/// `x` as an error message shows it: plain where plain is short, in e-notation where plain would
/// run to hundreds of digits (`1e308`, `1e-300`) — the message is about the number, not its digits.
pub(crate) fn shown(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-6..1e9).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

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
    fn shown_numbers_stay_short_and_exact() {
        assert_eq!(shown(45.5), "45.5");
        assert_eq!(shown(-0.001), "-0.001");
        assert_eq!(shown(0.0), "0");
        assert_eq!(shown(1e308), "1e308");
        assert_eq!(shown(-2.5e-300), "-2.5e-300");
        assert_eq!(shown(f64::NAN), "NaN");
        // e-notation loses no digits: it reads back to the same number.
        for x in [1e308, 1.2345678901234567e-7, 3e9] {
            assert_eq!(shown(x).parse::<f64>().unwrap(), x);
        }
    }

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
