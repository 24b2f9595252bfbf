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

    /// The number `w` (the one rule of [`number`]), or an error saying it expected `what`.
    pub fn number(&self, w: Word<'_>, what: &str) -> Result<f64, ParseError> {
        number(w.text).ok_or_else(|| self.error(w.column, what, not_a_number(w.text)))
    }
}

/// What a word that is not a number is, for an error's "found".
pub(crate) fn not_a_number(text: &str) -> String {
    if number_len(|k| text.as_bytes().get(k).copied()) == text.len() && !text.is_empty() {
        format!("`{text}`, beyond the largest number (±1.8e308)")
    } else {
        format!("`{text}`")
    }
}

/// The number that `text` spells, under the one rule of every reader: an optional sign,
/// decimal digits with at most one point and at least one digit, and an optional exponent
/// (`[+-]? (D+ (. D*)? | . D+) ([eE] [+-]? D+)?`, ASCII digits only, a point never
/// followed by a second one), whose value rounds to
/// a finite `f64` (the nearest one; a value below the smallest subnormal reads as zero). The
/// words `nan`, `inf`, `infinity` are not numbers in any spelling; the one place a format
/// gives them a meaning (fuzzylite's `default: nan` and a `Binary` term's direction) reads
/// them itself.
pub fn number(text: &str) -> Option<f64> {
    let bytes = text.as_bytes();
    if text.is_empty() || number_len(|k| bytes.get(k).copied()) != bytes.len() {
        return None;
    }
    text.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// The length of the longest prefix of the text `at` reads (a byte, or a character mapped to
/// one, by position) that has the syntax of [`number`]; `0` if none. The FCL lexer's numbers
/// are these prefixes, the other readers' numbers whole words.
pub(crate) fn number_len(at: impl Fn(usize) -> Option<u8>) -> usize {
    let digits = |mut k: usize| {
        while at(k).is_some_and(|b| b.is_ascii_digit()) {
            k += 1;
        }
        k
    };
    let mut k = usize::from(matches!(at(0), Some(b'+' | b'-')));
    let int_end = digits(k);
    let mut end = int_end;
    // `..` is FCL's range symbol, never a decimal point: `0..1` is `0`, `..`, `1`.
    if at(end) == Some(b'.') && at(end + 1) != Some(b'.') {
        let frac_end = digits(end + 1);
        if frac_end > end + 1 || int_end > k {
            end = frac_end;
        }
    }
    if end == k {
        return 0;
    }
    k = end;
    if matches!(at(k), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(at(k + 1), Some(b'+' | b'-')));
        let exp_end = digits(k + 1 + sign);
        if exp_end > k + 1 + sign {
            end = exp_end;
        }
    }
    end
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

    /// The first parameter of the first input term, as each reader reads it from `slot`.
    fn first_parameter(slot: &str) -> [Option<u64>; 3] {
        let fis = format!(
            "[System]\nName='s'\n[Input1]\nName='x'\nRange=[0 1]\nMF1='a':'trimf',[{slot} 0 1]\n\
             [Output1]\nName='y'\nRange=[0 1]\nMF1='b':'trimf',[0 0.5 1]\n[Rules]\n1, 1 (1) : 1\n"
        );
        let fcl = format!(
            "FUNCTION_BLOCK s\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\n\
             FUZZIFY x TERM a := trian {slot} 0 1; RANGE := (0 .. 1); END_FUZZIFY\n\
             DEFUZZIFY y TERM b := trian 0 0.5 1; RANGE := (0 .. 1); END_DEFUZZIFY\n\
             RULEBLOCK r RULE 1 : IF x IS a THEN y IS b; END_RULEBLOCK\nEND_FUNCTION_BLOCK\n"
        );
        let fll = format!(
            "Engine: s\nInputVariable: x\n  range: 0 1\n  term: a Triangle {slot} 0 1\n\
             OutputVariable: y\n  range: 0 1\n  term: b Triangle 0 0.5 1\n\
             RuleBlock: r\n  rule: if x is a then y is b\n"
        );
        let first = |m: Result<crate::Model, ParseError>| {
            let m = m.ok()?;
            match m.inputs.first()?.terms.first()?.shape {
                crate::ShapeDef::Fixed(crate::Shape::Triangle(a, _, _)) => Some(a.to_bits()),
                _ => None,
            }
        };
        [
            first(crate::matlab::parse("t.fis", &fis)),
            first(crate::fcl::parse("t.fcl", &fcl)),
            first(crate::fll::parse("t.fll", &fll)),
        ]
    }

    #[test]
    fn the_three_readers_read_every_spelling_alike() {
        let read = [
            ("1", 1.0),
            ("-1", -1.0),
            ("+1", 1.0),
            ("-0", -0.0),
            (".5", 0.5),
            ("5.", 5.0),
            ("-.5", -0.5),
            ("00012", 12.0),
            ("1e3", 1e3),
            ("1E-3", 1e-3),
            ("+.5e+2", 50.0),
            ("1.7976931348623157e308", f64::MAX),
            ("4.9e-324", 4.9e-324),
            ("1e-400", 0.0),
            ("0.1000000000000000055511151231257827", 0.1),
        ];
        for (slot, value) in read {
            let want = Some(value.to_bits());
            assert_eq!(first_parameter(slot), [want; 3], "`{slot}`");
            assert_eq!(number(slot).map(f64::to_bits), want, "`{slot}`");
        }
        let refused = [
            "nan",
            "NaN",
            "-nan",
            "inf",
            "+inf",
            "-inf",
            "Inf",
            "-Inf",
            "infinity",
            "-Infinity",
            "1e999",
            "-1e999",
            "1e",
            "1e+",
            "e1",
            ".",
            "-",
            "+",
            "--1",
            "+-1",
            "1..2",
            "1.2.3",
            "0x10",
            "1_000",
            "1f",
            "١",
            "１",
        ];
        for slot in refused {
            assert_eq!(first_parameter(slot), [None; 3], "`{slot}`");
            assert_eq!(number(slot), None, "`{slot}`");
        }
    }

    #[test]
    fn an_overflowing_number_says_so() {
        let e = crate::fll::parse("t.fll", "InputVariable: x\n  range: 0 1e999\n").unwrap_err();
        assert_eq!((e.line, e.column), (2, 12), "{e}");
        assert!(e.found.contains("beyond the largest number"), "{e}");
        let e = crate::fll::parse("t.fll", "InputVariable: x\n  range: 0 inf\n").unwrap_err();
        assert_eq!(e.found, "`inf`", "{e}");
    }
}
