//! The one CSV reader of zerog: a user's file read with the user-file protections (a regular
//! file only, at most [`MAX_CSV_BYTES`]), tokenised by the `csv` crate (quoting, CRLF, a BOM
//! are its business, not ours), every field trimmed and every blank line skipped, each row
//! handed on with its 1-based line number so every error names the line. The record CSV
//! ([`read_csv`](crate::read_csv)) and the numeric tables of the identification
//! ([`NumericCsv`]) are both read through it.

use std::path::Path;

use crate::error::RecordError;

/// The largest CSV file read (bytes): the whole text is held while its numbers are parsed.
/// A 17-minute log at 1 kHz of 20 columns is about 0.3 GB.
pub const MAX_CSV_BYTES: u64 = 8 << 30;

/// The text of the CSV file at `path`.
pub(crate) fn read_text(path: &Path) -> Result<String, RecordError> {
    let bytes = zerog_user_file::read_regular_file(path, MAX_CSV_BYTES)
        .map_err(|e| crate::reader::user_file_error(path, e))?;
    String::from_utf8(bytes).map_err(|e| RecordError::Io {
        path: path.display().to_string(),
        message: format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
    })
}

/// Calls `row(line, fields)` for every non-blank row of `text`, the header (if any) too.
pub(crate) fn for_each_row(
    text: &str,
    source: &str,
    mut row: impl FnMut(usize, &::csv::StringRecord) -> Result<(), RecordError>,
) -> Result<(), RecordError> {
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut record = ::csv::StringRecord::new();
    // The tokeniser's own line count leaves out the blank lines it skips, and a record's
    // position is where its read began (before those blank lines): the physical line is
    // counted here from the first byte that is no line end, incrementally.
    let (mut counted_to, mut line) = (0usize, 1usize);
    let bytes = text.as_bytes();
    let mut line_at = |byte: u64| {
        let mut byte = (byte as usize).min(text.len());
        while byte < bytes.len() && (bytes[byte] == b'\n' || bytes[byte] == b'\r') {
            byte += 1;
        }
        if byte > counted_to {
            line += bytes[counted_to..byte]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            counted_to = byte;
        }
        line
    };
    loop {
        match reader.read_record(&mut record) {
            Ok(false) => return Ok(()),
            Ok(true) => {
                // A line of blanks only (the tokeniser skips empty lines, not spaces).
                if record.len() == 1 && record[0].is_empty() {
                    continue;
                }
                let line = record.position().map_or(0, |p| line_at(p.byte()));
                row(line, &record)?;
            }
            Err(e) => {
                return Err(RecordError::Csv {
                    path: source.to_string(),
                    line: e.position().map_or(0, |p| line_at(p.byte())),
                    message: e.to_string(),
                });
            }
        }
    }
}

/// A table of numbers, column by column (the layout the signal processing works on).
#[derive(Clone, Debug, PartialEq)]
pub struct NumericCsv {
    /// The column names, when the file has a header row.
    pub names: Option<Vec<String>>,
    /// `columns[c][k]`: column `c`, row `k`.
    pub columns: Vec<Vec<f64>>,
}

impl NumericCsv {
    /// Reads a CSV file of numbers, its first row a header of names when `header`.
    pub fn read(path: impl AsRef<Path>, header: bool) -> Result<Self, RecordError> {
        let path = path.as_ref();
        Self::parse(&read_text(path)?, &path.display().to_string(), header)
    }

    /// Parses CSV text of numbers; `source` names it in errors.
    pub fn parse(text: &str, source: &str, header: bool) -> Result<Self, RecordError> {
        let error = |line: usize, message: String| RecordError::Csv {
            path: source.to_string(),
            line,
            message,
        };
        let mut names: Option<Vec<String>> = None;
        let mut columns: Vec<Vec<f64>> = Vec::new();
        let mut first = true;
        for_each_row(text, source, |line, fields| {
            if first {
                first = false;
                columns = vec![Vec::new(); fields.len()];
                if header {
                    names = Some(fields.iter().map(str::to_string).collect());
                    return Ok(());
                }
            }
            if fields.len() != columns.len() {
                let against = if header {
                    "as in the header"
                } else {
                    "as in the first row"
                };
                return Err(error(
                    line,
                    format!(
                        "{} fields, expected {} {against}",
                        fields.len(),
                        columns.len()
                    ),
                ));
            }
            for (c, field) in fields.iter().enumerate() {
                let value: f64 = field.parse().map_err(|_| {
                    let column = match &names {
                        Some(n) => format!("column '{}'", n[c]),
                        None => format!("column {c}"),
                    };
                    error(line, format!("{column}: '{field}' is not a number"))
                })?;
                columns[c].push(value);
            }
            Ok(())
        })?;
        if first {
            let expected = if header {
                "a header line"
            } else {
                "rows of numbers"
            };
            return Err(error(1, format!("empty file, expected {expected}")));
        }
        Ok(Self { names, columns })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_or_not_blank_lines_and_quotes() {
        let t = NumericCsv::parse("a,\"b\"\r\n1, 2.5\n\n   \n3E-1,-4\n", "x", true).unwrap();
        assert_eq!(
            t.names.as_deref(),
            Some(&["a".to_string(), "b".to_string()][..])
        );
        assert_eq!(t.columns, [vec![1.0, 0.3], vec![2.5, -4.0]]);
        let t = NumericCsv::parse("1,2\n3,4\n", "x", false).unwrap();
        assert_eq!(t.names, None);
        assert_eq!(t.columns, [vec![1.0, 3.0], vec![2.0, 4.0]]);
    }

    #[test]
    fn names_the_line_and_column_of_bad_input() {
        let e = NumericCsv::parse("a,b\n1,2\n\n3,x\n", "log.csv", true).unwrap_err();
        assert_eq!(
            e.to_string(),
            "\"log.csv\" line 4: column 'b': 'x' is not a number"
        );
        let e = NumericCsv::parse("1,2\n3,x\n", "log.csv", false).unwrap_err();
        assert!(e.to_string().contains("line 2: column 1: 'x'"), "{e}");
        let e = NumericCsv::parse("1,2\n3\n", "log.csv", false).unwrap_err();
        assert!(
            e.to_string()
                .contains("line 2: 1 fields, expected 2 as in the first row"),
            "{e}"
        );
        assert!(NumericCsv::parse("\n\n", "log.csv", true).is_err());
    }
}
