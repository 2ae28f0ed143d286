//! The CSV reading both file readers share, on the `csv` crate (quoted cells, files saved by
//! spreadsheets): columns found by name, errors naming the file and the line.

use crate::InputError;
use std::path::Path;

/// A CSV file read into its header and its non-blank rows, cells trimmed.
pub(crate) struct Table<'a> {
    path: &'a Path,
    header: csv::StringRecord,
    /// `(line number, cells)` of every non-blank row after the header.
    pub(crate) rows: Vec<(usize, csv::StringRecord)>,
}

impl<'a> Table<'a> {
    /// Reads `path`, refusing more than `max_rows` rows.
    pub(crate) fn read(path: &'a Path, max_rows: usize) -> Result<Self, InputError> {
        let file = std::fs::File::open(path).map_err(|source| InputError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_reader(path, std::io::BufReader::new(file), max_rows)
    }

    /// Reads the CSV text `source`, `path` naming it in errors, refusing more than `max_rows`
    /// rows.
    pub(crate) fn from_reader(
        path: &'a Path,
        source: impl std::io::Read,
        max_rows: usize,
    ) -> Result<Self, InputError> {
        let mut reader = csv::ReaderBuilder::new()
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(source);
        let header = reader.headers().map_err(|e| csv_error(path, e))?.clone();
        if header.is_empty() || header.iter().all(str::is_empty) {
            return Err(error(path, 1, "empty file".into()));
        }
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| csv_error(path, e))?;
            if record.iter().all(str::is_empty) {
                continue;
            }
            let line = record.position().map_or(0, |p| p.line() as usize);
            if rows.len() == max_rows {
                return Err(error(
                    path,
                    line,
                    format!("more rows than such a file may have ({max_rows})"),
                ));
            }
            rows.push((line, record));
        }
        Ok(Table { path, header, rows })
    }

    /// The column called `name`, if there is one.
    pub(crate) fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The column called `name`, or an error saying it is missing.
    pub(crate) fn need(&self, name: &str) -> Result<usize, InputError> {
        self.col(name)
            .ok_or_else(|| self.error(1, format!("no `{name}` column")))
    }

    /// An error at `line` of the file.
    pub(crate) fn error(&self, line: usize, message: String) -> InputError {
        error(self.path, line, message)
    }
}

fn csv_error(path: &Path, e: csv::Error) -> InputError {
    let line = e.position().map_or(0, |p| p.line() as usize);
    let message = match e.kind() {
        csv::ErrorKind::Utf8 { .. } => "not UTF-8 text".to_owned(),
        csv::ErrorKind::Io(io) => io.to_string(),
        _ => e.to_string(),
    };
    error(path, line, message)
}

fn error(path: &Path, line: usize, message: String) -> InputError {
    InputError::Parse {
        path: path.to_owned(),
        message: format!("line {line}: {message}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_with_more_rows_than_allowed_is_refused_at_the_first_extra_row() {
        let dir = std::env::temp_dir().join(format!("mavguide-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("rows.csv");
        std::fs::write(&p, "a,b\n1,2\n3,4\n5,6\n").unwrap();
        assert_eq!(Table::read(&p, 3).unwrap().rows.len(), 3);
        let e = Table::read(&p, 2).err().unwrap().to_string();
        assert!(
            e.contains("rows.csv") && e.contains("line 4") && e.contains("(2)"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
