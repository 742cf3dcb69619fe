//! A numeric CSV table: one header line of column names, then one line of numbers per sample,
//! comma separated (no quoting: experiment logs are numbers). Values stay column by column,
//! the layout the signal processing works on.

use crate::error::IdentifyError;

/// The columns of a CSV file, by name.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvTable {
    /// Where the table came from (for error messages).
    pub source: String,
    /// Column names, from the header.
    pub names: Vec<String>,
    /// `columns[c][k]`: column `c`, sample `k`.
    pub columns: Vec<Vec<f64>>,
}

impl CsvTable {
    /// Reads a CSV file.
    pub fn read(path: impl AsRef<std::path::Path>) -> Result<Self, IdentifyError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| IdentifyError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses CSV text; `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<Self, IdentifyError> {
        let csv_error = |line: usize, message: String| IdentifyError::Csv {
            path: source.to_string(),
            line,
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines
            .next()
            .ok_or_else(|| csv_error(1, "empty file, expected a header line".into()))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        let mut columns = vec![Vec::new(); names.len()];
        for (i, line) in lines {
            let mut count = 0;
            for (c, field) in line.split(',').enumerate() {
                let field = field.trim();
                if c >= names.len() {
                    count = c + 1;
                    continue;
                }
                let value: f64 = field.parse().map_err(|_| {
                    csv_error(
                        i + 1,
                        format!("column '{}': '{field}' is not a number", names[c]),
                    )
                })?;
                columns[c].push(value);
                count = c + 1;
            }
            if count != names.len() {
                return Err(csv_error(
                    i + 1,
                    format!("{count} fields, expected {} as in the header", names.len()),
                ));
            }
        }
        Ok(Self {
            source: source.to_string(),
            names,
            columns,
        })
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
        self.names
            .iter()
            .position(|n| n == name)
            .map(|c| self.columns[c].as_slice())
            .ok_or_else(|| IdentifyError::MissingColumn {
                path: self.source.clone(),
                column: name.to_string(),
                available: self.names.clone(),
            })
    }

    /// The columns called `names`, in that order.
    pub fn select(&self, names: &[&str]) -> Result<Vec<Vec<f64>>, IdentifyError> {
        names
            .iter()
            .map(|n| self.column(n).map(<[f64]>::to_vec))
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
