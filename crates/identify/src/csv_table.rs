//! A numeric CSV table for an experiment: the columns of a file read by zerog's one CSV reader
//! ([`zerog_record::NumericCsv`]: the user-file protections, line numbers in every error),
//! picked by name from a header row or by 0-based index in a file without one.

use zerog_record::{NumericCsv, RecordError};

use crate::error::IdentifyError;

/// A column of a CSV table: by its header name, or by its 0-based position.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CsvColumn {
    /// The column with this header name.
    Name(String),
    /// The column at this 0-based position (the only way into a file without a header).
    Index(usize),
}

impl From<&str> for CsvColumn {
    fn from(name: &str) -> Self {
        Self::Name(name.to_string())
    }
}

impl From<String> for CsvColumn {
    fn from(name: String) -> Self {
        Self::Name(name)
    }
}

impl From<usize> for CsvColumn {
    fn from(index: usize) -> Self {
        Self::Index(index)
    }
}

/// The columns of a CSV file.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvTable {
    /// Where the table came from (for error messages).
    pub source: String,
    /// Column names, from the header; empty for a file without one.
    pub names: Vec<String>,
    /// `columns[c][k]`: column `c`, sample `k`.
    pub columns: Vec<Vec<f64>>,
}

/// The record crate's reading error in the identification's terms.
pub(crate) fn csv_error(e: RecordError) -> IdentifyError {
    match e {
        RecordError::Csv {
            path,
            line,
            message,
        } => IdentifyError::Csv {
            path,
            line,
            message,
        },
        RecordError::FileNotFound { path } => IdentifyError::Io {
            path,
            message: "no such file".into(),
        },
        RecordError::Io { path, message } => IdentifyError::Io { path, message },
        RecordError::NotAFile { path, kind } => IdentifyError::Io {
            path,
            message: format!("{kind}, not a regular file"),
        },
        other => IdentifyError::Io {
            path: String::new(),
            message: other.to_string(),
        },
    }
}

impl CsvTable {
    /// Reads a CSV file with a header row.
    pub fn read(path: impl AsRef<std::path::Path>) -> Result<Self, IdentifyError> {
        Self::read_with(path, true)
    }

    /// Reads a CSV file, with a header row when `header`.
    pub fn read_with(
        path: impl AsRef<std::path::Path>,
        header: bool,
    ) -> Result<Self, IdentifyError> {
        let path = path.as_ref();
        let table = NumericCsv::read(path, header).map_err(csv_error)?;
        Ok(Self::from_numeric(table, path.display().to_string()))
    }

    /// Parses CSV text with a header row; `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<Self, IdentifyError> {
        Self::parse_with(text, source, true)
    }

    /// Parses CSV text, with a header row when `header`.
    pub fn parse_with(text: &str, source: &str, header: bool) -> Result<Self, IdentifyError> {
        let table = NumericCsv::parse(text, source, header).map_err(csv_error)?;
        Ok(Self::from_numeric(table, source.to_string()))
    }

    fn from_numeric(table: NumericCsv, source: String) -> Self {
        Self {
            source,
            names: table.names.unwrap_or_default(),
            columns: table.columns,
        }
    }

    /// The number of rows (samples).
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// `true` when the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Result<&[f64], IdentifyError> {
        self.get(&CsvColumn::Name(name.to_string()))
    }

    /// The column `column` (by name or by index).
    pub fn get(&self, column: &CsvColumn) -> Result<&[f64], IdentifyError> {
        let index = match column {
            CsvColumn::Name(name) => {
                self.names.iter().position(|n| n == name).ok_or_else(|| {
                    IdentifyError::MissingColumn {
                        path: self.source.clone(),
                        column: name.clone(),
                        available: if self.names.is_empty() {
                            vec!["no header: name columns by their 0-based index".into()]
                        } else {
                            self.names.clone()
                        },
                    }
                })?
            }
            CsvColumn::Index(c) if *c < self.columns.len() => *c,
            CsvColumn::Index(c) => {
                return Err(IdentifyError::InvalidArgument {
                    what: format!("{}: column index", self.source),
                    value: c.to_string(),
                    expected: format!(
                        "an index below {} (0-based; the file has {} columns)",
                        self.columns.len(),
                        self.columns.len()
                    ),
                });
            }
        };
        Ok(self.columns[index].as_slice())
    }

    /// The columns called `names`, in that order.
    pub fn select(&self, names: &[&str]) -> Result<Vec<Vec<f64>>, IdentifyError> {
        names
            .iter()
            .map(|n| self.column(n).map(<[f64]>::to_vec))
            .collect()
    }

    /// The columns `columns` (by name or index), in that order.
    pub fn select_columns(&self, columns: &[CsvColumn]) -> Result<Vec<Vec<f64>>, IdentifyError> {
        columns
            .iter()
            .map(|c| self.get(c).map(<[f64]>::to_vec))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_header_and_numbers() {
        let t = CsvTable::parse("a, b\n1, 2.5\n3E-1,-4\n\n", "x").unwrap();
        assert_eq!(t.names, ["a", "b"]);
        assert_eq!(t.column("a").unwrap(), [1.0, 0.3]);
        assert_eq!(t.column("b").unwrap(), [2.5, -4.0]);
        assert_eq!(t.len(), 2);
    }

    #[test]
    fn a_headerless_table_by_index() {
        let t = CsvTable::parse_with("1,2\n3,4\n", "x", false).unwrap();
        assert_eq!(t.get(&CsvColumn::Index(1)).unwrap(), [2.0, 4.0]);
        let e = t.get(&CsvColumn::Index(2)).unwrap_err();
        assert!(e.to_string().contains("an index below 2"), "{e}");
        let e = t.column("a").unwrap_err();
        assert!(e.to_string().contains("no header"), "{e}");
    }

    #[test]
    fn names_the_line_and_column_of_bad_input() {
        let e = CsvTable::parse("a,b\n1,2\n3,x\n", "log.csv").unwrap_err();
        assert_eq!(
            e,
            IdentifyError::Csv {
                path: "log.csv".into(),
                line: 3,
                message: "column 'b': 'x' is not a number".into()
            }
        );
        let e = CsvTable::parse("a,b\n1,2,3\n", "log.csv").unwrap_err();
        assert!(
            e.to_string().contains("line 2: 3 fields, expected 2"),
            "{e}"
        );
        let e = CsvTable::parse("a,b\n1,2\n", "log.csv")
            .unwrap()
            .column("c")
            .unwrap_err();
        assert!(e.to_string().contains("no column named 'c'"), "{e}");
    }
}
