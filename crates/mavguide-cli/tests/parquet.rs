//! `--out RUNS.parquet` (batch, compare, merge): the runs CSV's columns, names, order and rows,
//! typed, every cell the CSV's exactly (read back with the `parquet` crate's own record reader);
//! shards in either format merged into either; the same bytes at any thread count; errors as
//! the CSV's.

mod common;
use common::*;

use parquet::basic::{Repetition, Type as Physical};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use std::path::{Path, PathBuf};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A generated city with the thesis's character, in `dir`.
fn city(dir: &Path) -> PathBuf {
    let map = dir.join("city.geojson");
    ok(&[
        "gen",
        "city",
        "--preset",
        "thesis-env1",
        "--seed",
        "1",
        "-o",
        s(&map),
    ]);
    map
}

/// A small batch over `map` with collisions (nulls and values in the collision columns) and
/// faults.
fn batch(map: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "batch",
        "--map",
        s(map),
        "--protocol",
        "random",
        "--runs",
        "12",
        "--seed",
        "3",
        "--max-time",
        "40",
        "--fault",
        "range_noise_m=0.2",
    ];
    args.extend_from_slice(extra);
    mavguide(&args)
}

fn succeeded(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The columns' names, physical types and nullability, and the rows, read with the parquet
/// crate's record API.
struct ParquetTable {
    columns: Vec<(String, Physical, bool)>,
    rows: Vec<Vec<Field>>,
}

fn read_parquet(path: &Path) -> ParquetTable {
    let reader = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    let schema = reader.metadata().file_metadata().schema_descr();
    let columns = schema
        .columns()
        .iter()
        .map(|c| {
            let nullable = c.self_type().get_basic_info().repetition() == Repetition::OPTIONAL;
            (c.name().to_owned(), c.physical_type(), nullable)
        })
        .collect();
    let rows = reader
        .get_row_iter(None)
        .unwrap()
        .map(|r| {
            r.unwrap()
                .get_column_iter()
                .map(|(_, f)| f.clone())
                .collect()
        })
        .collect();
    ParquetTable { columns, rows }
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(str::to_owned).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(str::to_owned).collect())
        .collect();
    (header, rows)
}

/// Asserts that the Parquet file holds the CSV's columns in order and every cell exactly (a
/// float bit for bit the one the CSV's text parses to), typed as docs/contract.md says.
fn assert_same_table(parquet: &Path, csv: &Path) -> ParquetTable {
    let table = read_parquet(parquet);
    let (header, rows) = read_csv(csv);
    let names: Vec<&str> = table.columns.iter().map(|(n, _, _)| n.as_str()).collect();
    assert_eq!(names, header);
    assert_eq!(table.rows.len(), rows.len());
    assert!(!rows.is_empty());
    for (name, physical, nullable) in &table.columns {
        let expected = match name.as_str() {
            "index" | "transitions" | "missed_corners" | "collision_obstacle" => Physical::INT64,
            "outcome" | "class" | "infeasible_reason" | "scenario" | "sweep_param"
            | "sweep_value" | "map" | "guidance" => Physical::BYTE_ARRAY,
            _ => Physical::DOUBLE,
        };
        assert_eq!(*physical, expected, "column {name}");
        let may_be_empty = matches!(
            name.as_str(),
            "collision_obstacle"
                | "collision_east_m"
                | "collision_north_m"
                | "optimal_length_m"
                | "spl"
                | "infeasible_reason"
                | "scenario"
                | "sweep_param"
                | "sweep_value"
                | "map"
                | "guidance"
        );
        assert_eq!(*nullable, may_be_empty, "column {name}");
    }
    for (n, (prow, crow)) in table.rows.iter().zip(&rows).enumerate() {
        assert_eq!(prow.len(), crow.len(), "row {n}");
        for ((field, cell), name) in prow.iter().zip(crow).zip(&header) {
            let same = match field {
                Field::Null => cell.is_empty(),
                Field::Long(v) => cell.parse::<i64>() == Ok(*v),
                Field::Double(v) => cell.parse::<f64>().map(f64::to_bits) == Ok(v.to_bits()),
                Field::Str(v) => v == cell && !cell.is_empty(),
                other => panic!("row {n}, {name}: a {other:?}"),
            };
            assert!(same, "row {n}, {name}: Parquet {field:?}, CSV `{cell}`");
        }
    }
    table
}

fn column<'a>(t: &'a ParquetTable, name: &str) -> impl Iterator<Item = &'a Field> {
    let k = t.columns.iter().position(|(n, _, _)| n == name).unwrap();
    t.rows.iter().map(move |r| &r[k])
}

#[test]
fn a_batch_and_a_sweep_in_parquet_hold_the_csvs_columns_and_cells() {
    let dir = tempfile::tempdir().unwrap();
    let map = city(dir.path());
    for sweep in [None, Some("sensor.range_m=10,20")] {
        let sweep_args: Vec<&str> = sweep.map_or(vec![], |v| vec!["--sweep", v]);
        let csv = dir.path().join("runs.csv");
        let pq = dir.path().join("runs.parquet");
        for out in [&csv, &pq] {
            let mut args = sweep_args.clone();
            args.extend(["--out", s(out)]);
            succeeded(&batch(&map, &args));
        }
        assert!(std::fs::read(&pq).unwrap().starts_with(b"PAR1"));
        let t = assert_same_table(&pq, &csv);
        // The file has both kinds of cell where the CSV has empty ones.
        let obstacles: Vec<&Field> = column(&t, "collision_obstacle").collect();
        assert!(
            obstacles.iter().any(|f| matches!(f, Field::Long(_))),
            "{obstacles:?}"
        );
        assert!(
            obstacles.iter().any(|f| matches!(f, Field::Null)),
            "{obstacles:?}"
        );
        let scenarios = column(&t, "scenario").filter(|f| matches!(f, Field::Str(_)));
        assert_eq!(scenarios.count(), if sweep.is_some() { 2 } else { 1 });
        if sweep.is_some() {
            let values: Vec<&Field> = column(&t, "sweep_value").collect();
            assert_eq!(values[0], &Field::Str("10".into()));
        }
    }
}

#[test]
fn a_comparison_in_parquet_holds_the_csvs_columns_and_cells() {
    let dir = tempfile::tempdir().unwrap();
    let map = examples().join("single-building.geojson");
    let (csv, pq) = (dir.path().join("c.csv"), dir.path().join("c.PARQUET"));
    for out in [&csv, &pq] {
        ok(&[
            "compare",
            "--map",
            s(&map),
            "--guidance",
            "thesis,bug2",
            "--area",
            "-100,-20,100,220",
            "--spacing",
            "80",
            "--out",
            s(out),
        ]);
    }
    let t = assert_same_table(&pq, &csv);
    assert_eq!(t.columns[0].0, "map");
    assert_eq!(t.columns[1].0, "guidance");
}

#[test]
fn parquet_bytes_are_identical_at_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let map = city(dir.path());
    let files: Vec<PathBuf> = ["1", "2"]
        .iter()
        .map(|threads| {
            let p = dir.path().join(format!("runs-{threads}.parquet"));
            succeeded(&batch(&map, &["--threads", threads, "--out", s(&p)]));
            p
        })
        .collect();
    assert_eq!(
        std::fs::read(&files[0]).unwrap(),
        std::fs::read(&files[1]).unwrap()
    );
}

#[test]
fn shards_in_either_format_merge_into_either_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    let map = city(dir.path());
    let sweep = ["--sweep", "faults.range_noise_m=0,0.3"];
    let (all_csv, all_pq) = (p("all.csv"), p("all.parquet"));
    for out in [&all_csv, &all_pq] {
        succeeded(&batch(&map, &[sweep[0], sweep[1], "--out", s(out)]));
    }
    let mut shards = Vec::new();
    for k in 1..=3 {
        // Shards 1 and 3 in Parquet, 2 in CSV.
        let shard = p(&format!(
            "shard-{k}.{}",
            if k == 2 { "csv" } else { "parquet" }
        ));
        let slice = format!("{k}/3");
        succeeded(&batch(
            &map,
            &[sweep[0], sweep[1], "--shard", &slice, "--out", s(&shard)],
        ));
        shards.push(shard);
    }
    let (merged_csv, merged_pq) = (p("merged.csv"), p("merged.parquet"));
    let mut summaries = Vec::new();
    for out in [&merged_csv, &merged_pq] {
        let o = ok(&[
            "merge",
            s(&shards[2]),
            s(&shards[0]),
            s(&shards[1]),
            "--out",
            s(out),
            "--json",
        ]);
        summaries.push(o.stdout);
    }
    assert_eq!(
        std::fs::read(&merged_csv).unwrap(),
        std::fs::read(&all_csv).unwrap()
    );
    assert_eq!(
        std::fs::read(&merged_pq).unwrap(),
        std::fs::read(&all_pq).unwrap()
    );
    assert_eq!(summaries[0], summaries[1]);
    // A Parquet shard is told by its content, whatever its name.
    let renamed = p("shard-1-parquet.csv");
    std::fs::copy(&shards[0], &renamed).unwrap();
    let again = p("again.csv");
    ok(&[
        "merge",
        s(&renamed),
        s(&shards[1]),
        s(&shards[2]),
        "--out",
        s(&again),
    ]);
    assert_eq!(
        std::fs::read(&again).unwrap(),
        std::fs::read(&all_csv).unwrap()
    );
}

#[test]
fn parquet_errors_are_the_csvs_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    let map = city(dir.path());
    // An output in a folder that does not exist: the same exit code as the CSV's, the path named.
    let codes: Vec<Option<i32>> = ["runs.csv", "runs.parquet"]
        .iter()
        .map(|name| {
            let out_path = p("no-such-folder").join(name);
            let out = batch(&map, &["--out", s(&out_path)]);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(stderr.contains(s(&out_path)), "{stderr}");
            out.status.code()
        })
        .collect();
    assert_eq!(codes[0], codes[1]);
    assert_ne!(codes[0], Some(0));
    // A merge never writes onto one of its shards.
    let shard = p("shard-1.parquet");
    succeeded(&batch(&map, &["--shard", "1/2", "--out", s(&shard)]));
    let before = std::fs::read(&shard).unwrap();
    let out = mavguide(&["merge", s(&shard), "--out", s(&shard)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("refusing to overwrite"));
    assert_eq!(std::fs::read(&shard).unwrap(), before);
    // A damaged Parquet shard is bad input naming it.
    let cut = p("cut.parquet");
    std::fs::write(&cut, &before[..before.len() / 2]).unwrap();
    let out = mavguide(&["merge", s(&cut), "--json"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(s(&cut)) && stderr.contains("Parquet"),
        "{stderr}"
    );
}

/// `plot` and `report` read a Parquet runs file as they read the CSV: the same picture and
/// the same report, byte for byte.
#[test]
fn plot_and_report_read_a_parquet_runs_file_as_the_csv() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    let map = city(dir.path());
    for out in ["runs.csv", "runs.parquet"] {
        succeeded(&batch(&map, &["--out", s(&p(out))]));
    }
    for (command, ext) in [("plot", "svg"), ("report", "html")] {
        let mut outputs = Vec::new();
        for runs in ["runs.csv", "runs.parquet"] {
            let out = p(&format!("{runs}.{ext}"));
            ok(&[command, s(&p(runs)), "-o", s(&out)]);
            outputs.push(std::fs::read(&out).unwrap());
        }
        // The report names its input file; nothing else may differ.
        let text = |b: &[u8], name: &str| String::from_utf8_lossy(b).replace(s(&p(name)), "RUNS");
        assert_eq!(
            text(&outputs[0], "runs.csv"),
            text(&outputs[1], "runs.parquet"),
            "{command}"
        );
    }
}
