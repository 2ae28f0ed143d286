//! The little CSV reading both file readers share: columns found by name, errors naming the
//! file and the line. mavguide's CSV files hold numbers and names only (no quoting).

use crate::InputError;
use std::path::Path;

/// Reads `path` as text.
pub(crate) fn read_text(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path).map_err(|source| InputError::Io {
        path: path.to_owned(),
        source,
    })
}

/// A CSV file split into its header and its non-blank rows, cells trimmed.
pub(crate) struct Table<'a> {
    path: &'a Path,
    header: Vec<&'a str>,
    /// `(line number, cells)` of every non-blank row after the header.
    pub(crate) rows: Vec<(usize, Vec<&'a str>)>,
}

impl<'a> Table<'a> {
    /// Splits `text`, read from `path`.
    pub(crate) fn parse(path: &'a Path, text: &'a str) -> Result<Self, InputError> {
        let mut lines = text.lines();
        let split = |l: &'a str| l.split(',').map(str::trim).collect::<Vec<_>>();
        let header = split(
            lines
                .next()
                .ok_or_else(|| error(path, 1, "empty file".into()))?,
        );
        let rows = lines
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(i, l)| (i + 2, split(l)))
            .collect();
        Ok(Table { path, header, rows })
    }

    /// The column called `name`, if there is one.
    pub(crate) fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| *h == name)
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

fn error(path: &Path, line: usize, message: String) -> InputError {
    InputError::Parse {
        path: path.to_owned(),
        message: format!("line {line}: {message}"),
    }
}
