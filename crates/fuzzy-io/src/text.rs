//! Positions in a text and the error every reader reports.

use std::fmt;

/// A reader's error: where (file, 1-based line and column) and what was expected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    /// The file (as given to the reader).
    pub file: String,
    /// Line, from 1.
    pub line: usize,
    /// Column (in characters), from 1.
    pub column: usize,
    /// What the reader expected there.
    pub expected: String,
    /// What it found.
    pub found: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: expected {}, found {}",
            self.file, self.line, self.column, self.expected, self.found
        )
    }
}

impl std::error::Error for ParseError {}

/// A word of a line and where it starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Word<'t> {
    pub text: &'t str,
    /// Column, from 1.
    pub column: usize,
}

/// Splits `line` at whitespace, keeping the columns (in characters).
pub(crate) fn words(line: &str) -> Vec<Word<'_>> {
    let mut out = Vec::new();
    let mut start = None;
    let mut col = 0usize;
    let mut start_col = 0usize;
    for (i, ch) in line.char_indices() {
        col += 1;
        if ch.is_whitespace() {
            if let Some(s) = start.take() {
                out.push(Word {
                    text: &line[s..i],
                    column: start_col,
                });
            }
        } else if start.is_none() {
            start = Some(i);
            start_col = col;
        }
    }
    if let Some(s) = start {
        out.push(Word {
            text: &line[s..],
            column: start_col,
        });
    }
    out
}

/// Builds [`ParseError`]s for one file.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Here<'f> {
    pub file: &'f str,
    pub line: usize,
}

impl Here<'_> {
    pub fn error(
        &self,
        column: usize,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> ParseError {
        ParseError {
            file: self.file.to_string(),
            line: self.line,
            column,
            expected: expected.into(),
            found: found.into(),
        }
    }

    /// A number (`nan`, `inf`, `-inf` spelled out are accepted).
    pub fn number(&self, w: Word<'_>, what: &str) -> Result<f64, ParseError> {
        match w.text {
            "nan" | "NaN" => Ok(f64::NAN),
            "inf" | "+inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            t => t
                .parse::<f64>()
                .ok()
                .filter(|_| !t.eq_ignore_ascii_case("infinity") && !t.eq_ignore_ascii_case("nan"))
                .ok_or_else(|| self.error(w.column, what, format!("`{t}`"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_keep_their_columns() {
        let w = words("  range: 0.0  1");
        let cols: Vec<_> = w.iter().map(|w| (w.text, w.column)).collect();
        assert_eq!(cols, [("range:", 3), ("0.0", 10), ("1", 15)]);
    }
}
