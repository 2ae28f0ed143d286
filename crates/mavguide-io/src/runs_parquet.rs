//! Runs files in Parquet (`--out RUNS.parquet`): the runs CSV's columns, in its order, with its
//! names and its rows, each column given its natural type so that pandas and polars read typed
//! columns. A cell is the CSV's text parsed back (Rust's shortest round-trip form of an `f64`
//! parses to the same `f64`), so every value is the CSV's exactly; an empty cell is null.
//! Written with the `parquet` crate's column writer (no Arrow), Snappy-compressed pages, in row
//! groups of at most [`ROW_GROUP_ROWS`] rows; read back (`merge`'s shards) into the CSV's text.

use crate::InputError;
use parquet::basic::{Compression, LogicalType, Repetition, Type as Physical};
use parquet::column::reader::ColumnReader;
use parquet::column::writer::ColumnWriter;
use parquet::data_type::ByteArray;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The most rows one row group holds: the rows a writer keeps in memory at once.
pub const ROW_GROUP_ROWS: usize = 65_536;

/// How a column's cells are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    /// INT64.
    Int,
    /// DOUBLE.
    Float,
    /// BYTE_ARRAY annotated UTF8 (pandas' and polars' strings).
    Text,
}

/// A column's type: its kind, and whether a cell may be empty (null).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct ColumnType {
    kind: Kind,
    nullable: bool,
}

/// The type of the runs file's column `name`, or `None` for a column this version does not
/// write (kept as nullable text).
fn known_column_type(name: &str) -> Option<ColumnType> {
    let (kind, nullable) = match name {
        "index" | "transitions" | "missed_corners" => (Kind::Int, false),
        "collision_obstacle" => (Kind::Int, true),
        "start_east_m"
        | "start_north_m"
        | "start_heading_deg"
        | "target_east_m"
        | "target_north_m"
        | "time_s"
        | "path_length_m"
        | "min_clearance_m"
        | "min_target_distance_m"
        | "transitions_per_s"
        | "start_heading_rad"
        | "turn_reversals_per_s" => (Kind::Float, false),
        "collision_east_m" | "collision_north_m" | "optimal_length_m" | "spl" => {
            (Kind::Float, true)
        }
        "outcome" | "class" => (Kind::Text, false),
        "infeasible_reason" | "scenario" | "sweep_param" | "sweep_value" | "map" | "guidance" => {
            (Kind::Text, true)
        }
        _ => return None,
    };
    Some(ColumnType { kind, nullable })
}

fn column_type(name: &str) -> ColumnType {
    known_column_type(name).unwrap_or(ColumnType {
        kind: Kind::Text,
        nullable: true,
    })
}

/// The file's schema: one flat, primitive column per CSV column, in order.
fn schema(header: &[String]) -> parquet::errors::Result<Type> {
    let mut fields = Vec::with_capacity(header.len());
    for name in header {
        let t = column_type(name);
        let (physical, logical) = match t.kind {
            Kind::Int => (Physical::INT64, None),
            Kind::Float => (Physical::DOUBLE, None),
            Kind::Text => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
        };
        let repetition = if t.nullable {
            Repetition::OPTIONAL
        } else {
            Repetition::REQUIRED
        };
        fields.push(Arc::new(
            Type::primitive_type_builder(name, physical)
                .with_repetition(repetition)
                .with_logical_type(logical)
                .build()?,
        ));
    }
    Type::group_type_builder("runs").with_fields(fields).build()
}

/// One column's cells of the row group being gathered.
enum Values {
    Int(Vec<i64>),
    Float(Vec<f64>),
    Text(Vec<ByteArray>),
}

struct Column {
    name: String,
    kind: ColumnType,
    values: Values,
    /// 1 for a value, 0 for a null (nullable columns only).
    defined: Vec<i16>,
}

/// Writes a runs file row by row, as the CSV writer does, a row group at a time.
pub(crate) struct RunsParquetWriter<W: Write + Send> {
    path: PathBuf,
    file: SerializedFileWriter<W>,
    columns: Vec<Column>,
    buffered: usize,
    rows_written: usize,
    rows_per_group: usize,
}

impl<W: Write + Send> RunsParquetWriter<W> {
    /// A writer of the columns `header` onto `sink`; `path` names it in errors.
    pub(crate) fn new(path: &Path, sink: W, header: &[String]) -> Result<Self, InputError> {
        Self::with_row_groups(path, sink, header, ROW_GROUP_ROWS)
    }

    fn with_row_groups(
        path: &Path,
        sink: W,
        header: &[String],
        rows_per_group: usize,
    ) -> Result<Self, InputError> {
        let fail = |e: parquet::errors::ParquetError| write_error(path, e);
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .build();
        let file = SerializedFileWriter::new(sink, Arc::new(schema(header).map_err(fail)?), {
            Arc::new(props)
        })
        .map_err(fail)?;
        let columns = header
            .iter()
            .map(|name| {
                let kind = column_type(name);
                Column {
                    name: name.clone(),
                    kind,
                    values: match kind.kind {
                        Kind::Int => Values::Int(Vec::new()),
                        Kind::Float => Values::Float(Vec::new()),
                        Kind::Text => Values::Text(Vec::new()),
                    },
                    defined: Vec::new(),
                }
            })
            .collect();
        Ok(RunsParquetWriter {
            path: path.to_owned(),
            file,
            columns,
            buffered: 0,
            rows_written: 0,
            rows_per_group: rows_per_group.max(1),
        })
    }

    /// Adds one row of CSV cells (missing cells are empty). After an error the row is partly
    /// added: the writer is then good only for dropping (both callers stop at the error).
    pub(crate) fn push(&mut self, cells: &[String]) -> Result<(), InputError> {
        let row = self.rows_written + self.buffered + 1;
        for (k, c) in self.columns.iter_mut().enumerate() {
            let cell = cells.get(k).map_or("", String::as_str);
            let bad = |what: &str| InputError::Parse {
                path: self.path.clone(),
                message: format!("row {row}: `{}`: {what}", c.name),
            };
            if cell.is_empty() {
                if !c.kind.nullable {
                    return Err(bad("empty, but the column has a value on every row"));
                }
                c.defined.push(0);
                continue;
            }
            match &mut c.values {
                Values::Int(v) => v.push(cell.parse().map_err(|_| bad("not an integer"))?),
                Values::Float(v) => v.push(cell.parse().map_err(|_| bad("not a number"))?),
                Values::Text(v) => v.push(ByteArray::from(cell.as_bytes().to_vec())),
            }
            if c.kind.nullable {
                c.defined.push(1);
            }
        }
        self.buffered += 1;
        if self.buffered == self.rows_per_group {
            self.flush_row_group()?;
        }
        Ok(())
    }

    fn flush_row_group(&mut self) -> Result<(), InputError> {
        if self.buffered == 0 {
            return Ok(());
        }
        let fail = |e| write_error(&self.path, e);
        let mut group = self.file.next_row_group().map_err(fail)?;
        for c in &mut self.columns {
            let mut out = group.next_column().map_err(fail)?.ok_or_else(|| {
                write_error(&self.path, general("fewer columns than the schema's"))
            })?;
            let defined = c.kind.nullable.then_some(c.defined.as_slice());
            let written = match (out.untyped(), &c.values) {
                (ColumnWriter::Int64ColumnWriter(w), Values::Int(v)) => {
                    w.write_batch(v, defined, None)
                }
                (ColumnWriter::DoubleColumnWriter(w), Values::Float(v)) => {
                    w.write_batch(v, defined, None)
                }
                (ColumnWriter::ByteArrayColumnWriter(w), Values::Text(v)) => {
                    w.write_batch(v, defined, None)
                }
                _ => return Err(write_error(&self.path, general("a column of another type"))),
            };
            written.map_err(fail)?;
            out.close().map_err(fail)?;
            match &mut c.values {
                Values::Int(v) => v.clear(),
                Values::Float(v) => v.clear(),
                Values::Text(v) => v.clear(),
            }
            c.defined.clear();
        }
        group.close().map_err(fail)?;
        self.rows_written += self.buffered;
        self.buffered = 0;
        Ok(())
    }

    /// Writes the last row group and the footer, and flushes them into the sink (so that a
    /// full disk is the I/O error it is).
    pub(crate) fn finish(mut self) -> Result<(), InputError> {
        self.flush_row_group()?;
        self.file
            .finish()
            .map(drop)
            .map_err(|e| write_error(&self.path, e))
    }
}

fn general(message: &str) -> parquet::errors::ParquetError {
    parquet::errors::ParquetError::General(message.to_owned())
}

/// A writer's error as the CSV writer's are: an I/O error as such, naming the file.
fn write_error(path: &Path, e: parquet::errors::ParquetError) -> InputError {
    match e {
        parquet::errors::ParquetError::External(inner) => {
            match inner.downcast::<std::io::Error>() {
                Ok(io) => InputError::Io {
                    path: path.to_owned(),
                    source: *io,
                },
                Err(other) => InputError::Parse {
                    path: path.to_owned(),
                    message: format!("writing Parquet: {other}"),
                },
            }
        }
        other => InputError::Parse {
            path: path.to_owned(),
            message: format!("writing Parquet: {other}"),
        },
    }
}

/// True when `bytes` begin as a Parquet file does (`PAR1`).
pub(crate) fn is_parquet(bytes: &[u8]) -> bool {
    bytes.starts_with(b"PAR1")
}

/// The Parquet runs file `file` (at `path`) as the runs CSV it holds, cell for cell: integers
/// and floats in Rust's shortest round-trip form (the CSV writer's), nulls as empty cells.
/// A file of more than `max_rows` rows, with nested or repeated columns, or with columns of
/// other types than a runs file's (INT64, DOUBLE, UTF8) is refused, naming the file.
pub(crate) fn parquet_to_csv(
    path: &Path,
    file: std::fs::File,
    max_rows: usize,
) -> Result<Vec<u8>, InputError> {
    // The parquet crate's decoders can panic on a damaged file (a slice index past a page's
    // end, found by flipping bytes): such a file is bad input, reported as any other.
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        decode_to_csv(path, file, max_rows)
    }))
    .unwrap_or_else(|payload| {
        let why = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(InputError::Parse {
            path: path.to_owned(),
            message: format!("a damaged Parquet file (its reader failed: {why})"),
        })
    })
}

fn decode_to_csv(path: &Path, file: std::fs::File, max_rows: usize) -> Result<Vec<u8>, InputError> {
    let bad = |message: String| InputError::Parse {
        path: path.to_owned(),
        message,
    };
    let reader = SerializedFileReader::new(file)
        .map_err(|e| bad(format!("not a readable Parquet file: {e}")))?;
    let meta = reader.metadata();
    let rows = meta.file_metadata().num_rows();
    if usize::try_from(rows).map_or(true, |n| n > max_rows) {
        return Err(bad(format!(
            "{rows} rows: more than such a file may have ({max_rows})"
        )));
    }
    let schema = meta.file_metadata().schema_descr();
    let mut header = Vec::with_capacity(schema.num_columns());
    for c in schema.columns() {
        let flat = c.path().parts().len() == 1 && c.max_rep_level() == 0 && c.max_def_level() <= 1;
        let typed = matches!(
            c.physical_type(),
            Physical::INT64 | Physical::DOUBLE | Physical::BYTE_ARRAY
        );
        if !(flat && typed) {
            return Err(bad(format!(
                "column `{}` is not one a runs file has (flat INT64, DOUBLE or UTF8)",
                c.name()
            )));
        }
        header.push(c.name().to_owned());
    }
    if header.is_empty() {
        return Err(bad("no columns: not a runs file".into()));
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    let csv_err = |e: csv::Error| bad(e.to_string());
    w.write_record(&header).map_err(csv_err)?;
    for g in 0..reader.num_row_groups() {
        let group = reader
            .get_row_group(g)
            .map_err(|e| bad(format!("row group {g}: {e}")))?;
        let n = usize::try_from(group.metadata().num_rows())
            .ok()
            .filter(|&n| n <= max_rows)
            .ok_or_else(|| bad(format!("row group {g}: a row count past the file's")))?;
        let mut cells: Vec<Vec<String>> = Vec::with_capacity(header.len());
        for (k, name) in header.iter().enumerate() {
            let column = group
                .get_column_reader(k)
                .map_err(|e| bad(format!("column `{name}`: {e}")))?;
            let text = column_text(column, n, schema.column(k).max_def_level() == 1)
                .map_err(|e| bad(format!("row group {g}, column `{name}`: {e}")))?;
            cells.push(text);
        }
        for r in 0..n {
            w.write_record(cells.iter().map(|c| c[r].as_str()))
                .map_err(csv_err)?;
        }
    }
    w.into_inner().map_err(|e| bad(e.to_string()))
}

/// A column chunk's `n` cells as CSV text.
fn column_text(column: ColumnReader, n: usize, nullable: bool) -> Result<Vec<String>, String> {
    fn read<T: parquet::data_type::DataType>(
        mut r: parquet::column::reader::ColumnReaderImpl<T>,
        n: usize,
        nullable: bool,
        text: impl Fn(&T::T) -> Result<String, String>,
    ) -> Result<Vec<String>, String>
    where
        T::T: Clone,
    {
        let mut values = Vec::new();
        let mut defined = Vec::new();
        let mut records = 0;
        while records < n {
            let (got, _, _) = r
                .read_records(
                    n - records,
                    nullable.then_some(&mut defined),
                    None,
                    &mut values,
                )
                .map_err(|e| e.to_string())?;
            if got == 0 {
                return Err(format!("{records} values of {n}"));
            }
            records += got;
        }
        let mut values = values.iter();
        let mut cells = Vec::with_capacity(n);
        for k in 0..n {
            if nullable && defined.get(k) != Some(&1) {
                cells.push(String::new());
                continue;
            }
            let v = values.next().ok_or("fewer values than rows")?;
            cells.push(text(v)?);
        }
        Ok(cells)
    }
    match column {
        ColumnReader::Int64ColumnReader(r) => read(r, n, nullable, |v| Ok(v.to_string())),
        ColumnReader::DoubleColumnReader(r) => read(r, n, nullable, |v| Ok(v.to_string())),
        ColumnReader::ByteArrayColumnReader(r) => read(r, n, nullable, |v| {
            v.as_utf8()
                .map(str::to_owned)
                .map_err(|_| "not UTF-8 text".to_owned())
        }),
        _ => Err("not INT64, DOUBLE or UTF8".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(cells: &[&str]) -> Vec<String> {
        cells.iter().map(|s| (*s).to_owned()).collect()
    }

    fn round_trip(header: &[String], rows: &[Vec<String>], per_group: usize) -> Vec<u8> {
        let dir = tempdir();
        let p = dir.join("t.parquet");
        let file = std::fs::File::create(&p).unwrap();
        let mut w = RunsParquetWriter::with_row_groups(&p, file, header, per_group).unwrap();
        for r in rows {
            w.push(r).unwrap();
        }
        w.finish().unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert!(is_parquet(&bytes));
        let csv = parquet_to_csv(&p, std::fs::File::open(&p).unwrap(), 100).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        csv
    }

    fn tempdir() -> PathBuf {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static N: AtomicUsize = AtomicUsize::new(0);
        let d = std::env::temp_dir().join(format!(
            "mavguide-parquet-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn every_column_the_runs_csv_writes_has_its_own_type() {
        for (name, _) in crate::RUN_COLUMNS {
            assert!(known_column_type(name).is_some(), "{name}");
        }
        for name in ["scenario", "sweep_param", "sweep_value", "map", "guidance"] {
            assert_eq!(known_column_type(name).map(|t| t.kind), Some(Kind::Text));
        }
        assert_eq!(column_type("index").kind, Kind::Int);
        assert_eq!(column_type("spl").kind, Kind::Float);
        assert!(column_type("a column of a later version").nullable);
    }

    #[test]
    fn cells_read_back_as_the_csv_text_they_were_across_row_groups() {
        let header = strings(&[
            "sweep_value",
            "index",
            "time_s",
            "spl",
            "collision_obstacle",
            "outcome",
            "scenario",
        ]);
        let rows: Vec<Vec<String>> = (0..7)
            .map(|i| {
                let third = f64::from(i) / 3.0;
                strings(&[
                    "10",
                    &i.to_string(),
                    &third.to_string(),
                    if i % 2 == 0 { "" } else { "0.1" },
                    if i == 3 { "12" } else { "" },
                    "reached",
                    if i == 0 { "{\"a\": \"b,c\"}" } else { "" },
                ])
            })
            .chain([strings(&["", "7", "-0", "NaN", "", "timeout", ""])])
            .chain([strings(&[
                "x",
                "8",
                "inf",
                &1e-300f64.to_string(),
                "-1",
                "collided",
                "",
            ])])
            .collect();
        let mut expected = csv::Writer::from_writer(Vec::new());
        expected.write_record(&header).unwrap();
        for r in &rows {
            expected.write_record(r).unwrap();
        }
        let expected = expected.into_inner().unwrap();
        for per_group in [1, 3, 100] {
            let back = round_trip(&header, &rows, per_group);
            assert_eq!(
                String::from_utf8(back).unwrap(),
                String::from_utf8(expected.clone()).unwrap(),
                "{per_group} rows per group"
            );
        }
    }

    #[test]
    fn a_cell_that_is_not_of_its_columns_type_is_an_error_naming_the_row_and_column() {
        let dir = tempdir();
        let p = dir.join("bad.parquet");
        let header = strings(&["index", "outcome"]);
        let mut w = RunsParquetWriter::new(&p, Vec::new(), &header).unwrap();
        w.push(&strings(&["0", "reached"])).unwrap();
        let e = w
            .push(&strings(&["1.5", "reached"]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bad.parquet") && e.contains("row 2") && e.contains("`index`"),
            "{e}"
        );
        let mut w = RunsParquetWriter::new(&p, Vec::new(), &header).unwrap();
        let e = w.push(&strings(&["2", ""])).unwrap_err().to_string();
        assert!(e.contains("`outcome`") && e.contains("empty"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_damaged_file_is_an_error_never_a_panic() {
        let header = strings(&["index", "time_s", "outcome", "scenario"]);
        let dir = tempdir();
        let p = dir.join("good.parquet");
        let file = std::fs::File::create(&p).unwrap();
        let mut w = RunsParquetWriter::new(&p, file, &header).unwrap();
        for i in 0..20 {
            let t = (f64::from(i) * 0.37).to_string();
            w.push(&strings(&[
                &i.to_string(),
                &t,
                "reached",
                if i == 0 { "{}" } else { "" },
            ]))
            .unwrap();
        }
        w.finish().unwrap();
        let good = std::fs::read(&p).unwrap();
        let q = dir.join("damaged.parquet");
        let read = |bytes: &[u8]| {
            std::fs::write(&q, bytes).unwrap();
            parquet_to_csv(&q, std::fs::File::open(&q).unwrap(), 1000)
        };
        assert!(read(&good).is_ok());
        // Every prefix, and every byte flipped: an answer (an error naming the file, or rows),
        // never a panic (the crate's own, on 3 of these, are caught).
        let mut errors = 0;
        for cut in 0..good.len() {
            errors += usize::from(read(&good[..cut]).is_err());
        }
        assert_eq!(errors, good.len(), "every truncated file is refused");
        let mut refused = 0;
        for k in 0..good.len() {
            let mut bytes = good.clone();
            bytes[k] ^= 0x5a;
            if let Err(e) = read(&bytes) {
                let e = e.to_string();
                assert!(e.starts_with(q.to_str().unwrap()), "{e}");
                refused += 1;
            }
        }
        // About half are refused; the rest decode to other values (pages have no checksum).
        assert!(refused > good.len() / 4, "{refused} of {}", good.len());
        let e = read(b"index,time_s\n0,1\n").unwrap_err().to_string();
        assert!(e.contains("not a readable Parquet file"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
