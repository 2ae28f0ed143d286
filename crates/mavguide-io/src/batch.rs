//! `batch --out RUNS.csv` (one row per run) and `batch --json` (the summary).

use crate::InputError;
use mavguide_experiments::{BatchResult, RunRecord, Summary};
use serde::Serialize;
use std::path::Path;

/// Rust's shortest round-trip form of `x` (the bytes are the same whenever the value is).
fn num(x: f64) -> String {
    x.to_string()
}

fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

/// A column of the runs CSV: its name and how a run's cell is written.
type Column = (&'static str, fn(&RunRecord) -> String);

/// The runs CSV's columns, in order: the one definition of the file (the reader finds columns
/// by name). `start_heading_rad` is the heading exactly, so that `plot`/`report` can re-fly a
/// run bit for bit; `sweep_param,sweep_value` come first in a sweep's file, and `scenario`
/// last: on the first row of each batch, the scenario its runs were flown with, as one line of
/// JSON.
pub const RUN_COLUMNS: &[Column] = &[
    ("index", |r| r.index.to_string()),
    ("start_east_m", |r| num(r.start.position.east)),
    ("start_north_m", |r| num(r.start.position.north)),
    ("start_heading_deg", |r| num(r.start.heading.degrees())),
    ("target_east_m", |r| num(r.target.east)),
    ("target_north_m", |r| num(r.target.north)),
    ("outcome", |r| r.verdict.outcome.name().to_owned()),
    ("class", |r| r.class.name().to_owned()),
    ("time_s", |r| {
        num(mavguide_sim::round_micro(r.verdict.time_s))
    }),
    ("path_length_m", |r| num(r.verdict.path_length_m)),
    ("min_clearance_m", |r| num(r.verdict.min_clearance_m)),
    ("min_target_distance_m", |r| {
        num(r.verdict.min_target_distance_m)
    }),
    ("transitions", |r| r.transitions.to_string()),
    ("transitions_per_s", |r| num(r.transitions_per_s)),
    ("missed_corners", |r| r.missed_corners.to_string()),
    ("collision_east_m", |r| {
        opt(r.verdict.collision.map(|c| c.position.east))
    }),
    ("collision_north_m", |r| {
        opt(r.verdict.collision.map(|c| c.position.north))
    }),
    ("collision_obstacle", |r| {
        r.verdict
            .collision
            .map(|c| c.obstacle.0.to_string())
            .unwrap_or_default()
    }),
    ("start_heading_rad", |r| num(r.start.heading.radians())),
    ("turn_reversals_per_s", |r| num(r.turn_reversals_per_s)),
    ("optimal_length_m", |r| opt(r.optimal_length_m)),
    ("spl", |r| opt(r.spl)),
    ("infeasible_reason", |r| {
        r.infeasible.clone().unwrap_or_default()
    }),
];

/// One batch (or one point of a sweep) for the CSV writer.
pub struct BatchRows<'a> {
    /// Leading columns naming the batch among others in the file, as (column, value): a
    /// sweep's `sweep_param` and `sweep_value`, a comparison's `map` and `guidance`, or none.
    /// Every batch of one file has the same columns.
    pub labels: Vec<(&'static str, &'a str)>,
    /// The runs.
    pub batch: &'a BatchResult,
    /// The scenario they were flown with (every field filled in), recorded with them.
    pub scenario: Option<&'a crate::ScenarioFile>,
}

/// The format of a runs file (`--out`), chosen by its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunsFormat {
    /// `.parquet` (any case): typed columns, for big sweeps.
    Parquet,
    /// Any other name: the runs CSV.
    Csv,
}

impl RunsFormat {
    /// Parquet for a path ending `.parquet` (`.PARQUET` too), CSV for any other.
    pub fn of(path: &Path) -> Self {
        match path.extension() {
            Some(e) if e.eq_ignore_ascii_case("parquet") => RunsFormat::Parquet,
            _ => RunsFormat::Csv,
        }
    }
}

/// Writes the runs of `batches` to `path` in the format its extension names
/// ([`RunsFormat::of`]): the same columns and rows either way.
pub fn write_runs(path: &Path, batches: &[BatchRows<'_>]) -> Result<(), InputError> {
    match RunsFormat::of(path) {
        RunsFormat::Csv => write_runs_csv(path, batches),
        RunsFormat::Parquet => write_runs_parquet(path, batches),
    }
}

/// Writes the runs of `batches` to `path`, one row per run, numbers in Rust's shortest
/// round-trip form (so the bytes are the same whenever the results are).
pub fn write_runs_csv(path: &Path, batches: &[BatchRows<'_>]) -> Result<(), InputError> {
    let io = |source| InputError::Io {
        path: path.to_owned(),
        source,
    };
    let file = std::fs::File::create(path).map_err(io)?;
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(file));
    let csv_err = |e: csv::Error| io(e.into());
    w.write_record(runs_header(batches)).map_err(csv_err)?;
    for_each_run_row(batches, |row| w.write_record(row).map_err(csv_err))?;
    w.flush().map_err(io)
}

/// Writes the runs of `batches` to `path` as Parquet: the runs CSV's columns and cells, typed
/// (`docs/contract.md`), a row group at a time.
pub fn write_runs_parquet(path: &Path, batches: &[BatchRows<'_>]) -> Result<(), InputError> {
    let file = std::fs::File::create(path).map_err(|source| InputError::Io {
        path: path.to_owned(),
        source,
    })?;
    let header: Vec<String> = runs_header(batches)
        .into_iter()
        .map(str::to_owned)
        .collect();
    let mut w = crate::runs_parquet::RunsParquetWriter::new(path, file, &header)?;
    for_each_run_row(batches, |row| w.push(row))?;
    w.finish()
}

/// The runs file's column names: the first batch's labels, [`RUN_COLUMNS`], `scenario`.
fn runs_header<'a>(batches: &[BatchRows<'a>]) -> Vec<&'a str> {
    let mut header: Vec<&str> = Vec::new();
    if let Some(first) = batches.first() {
        header.extend(first.labels.iter().map(|(name, _)| *name));
    }
    header.extend(RUN_COLUMNS.iter().map(|(name, _)| *name));
    header.push("scenario");
    header
}

/// Gives `row` every run's cells, in file order: the one definition of the rows both formats
/// write.
fn for_each_run_row(
    batches: &[BatchRows<'_>],
    mut row: impl FnMut(&[String]) -> Result<(), InputError>,
) -> Result<(), InputError> {
    let label_count = batches.first().map_or(0, |b| b.labels.len());
    let mut cells: Vec<String> = Vec::new();
    for b in batches {
        let scenario = b.scenario.map(|f| f.to_json().to_string());
        for (k, r) in b.batch.runs.iter().enumerate() {
            cells.clear();
            cells.extend(b.labels.iter().map(|(_, v)| (*v).to_owned()));
            cells.resize(label_count, String::new());
            cells.extend(RUN_COLUMNS.iter().map(|(_, cell)| cell(r)));
            cells.push(match (&scenario, k) {
                (Some(text), 0) => text.clone(),
                _ => String::new(),
            });
            row(&cells)?;
        }
    }
    Ok(())
}

/// The `batch --json` object.
#[derive(Debug, Clone, Serialize)]
pub struct BatchReport {
    /// Runs flown.
    pub runs: usize,
    /// Reached.
    pub reached: usize,
    /// Collided.
    pub collided: usize,
    /// Timed out.
    pub timeout: usize,
    /// Judged infeasible, not flown (an extension: counted in `runs`, not in the rates).
    pub infeasible: usize,
    /// `runs` less `infeasible`: the runs the rates are over (an extension).
    pub feasible: usize,
    /// Starts skipped (inside or too near a building).
    pub skipped: usize,
    /// Closest approach to any wall over all runs, m.
    pub min_clearance_m: Option<f64>,
    /// Median closest approach to the target, m.
    pub median_min_target_distance_m: Option<f64>,
    /// reached / feasible.
    pub success_rate: f64,
    /// Success weighted by path length over the feasible runs (Anderson et al. 2018), or
    /// `null` with none (an extension).
    pub spl: Option<f64>,
    /// Median of flown over optimal path length among the runs that reached (an extension).
    pub path_ratio_median: Option<f64>,
    /// 90th percentile of it (an extension).
    pub path_ratio_p90: Option<f64>,
    /// Wilson 95 % interval of the success rate.
    pub success_ci95: [f64; 2],
    /// Closest approach to a wall among the runs that reached, m.
    pub min_clearance_reached_m: Option<f64>,
    /// Worst miss distance among the runs that reached, m.
    pub max_miss_reached_m: f64,
    /// Timeouts going round a loop.
    pub loops: usize,
    /// Collisions while heading away from the target.
    pub collisions_heading_away: usize,
    /// Collisions in a dead end (a pocket of the building hit).
    pub dead_ends: usize,
    /// HEAD_TO_CORNER exits heading away from the target.
    pub missed_corners: usize,
    /// Mean state changes per second.
    pub mean_transitions_per_s: f64,
    /// Mean changes of commanded turn direction per second (an extension).
    pub mean_turn_reversals_per_s: f64,
    /// Median flight time of the runs that reached, s (an extension).
    pub median_time_reached_s: Option<f64>,
    /// The runs that did not reach, with their class.
    pub failures: Vec<FailureReport>,
    /// The starts skipped and why.
    pub skipped_starts: Vec<SkippedReport>,
}

/// A failed run in the report.
#[derive(Debug, Clone, Serialize)]
pub struct FailureReport {
    /// Plan index.
    pub index: usize,
    /// `[east, north]`.
    pub start: [f64; 2],
    /// `[east, north]`.
    pub target: [f64; 2],
    /// Outcome.
    pub outcome: mavguide_sim::Outcome,
    /// Failure class.
    pub class: &'static str,
}

/// A skipped start in the report.
#[derive(Debug, Clone, Serialize)]
pub struct SkippedReport {
    /// Plan index.
    pub index: usize,
    /// `[east, north]`.
    pub start: [f64; 2],
    /// Why.
    pub reason: String,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl BatchReport {
    /// The report of `batch`.
    pub fn new(batch: &BatchResult) -> Self {
        let s = Summary::of(batch);
        BatchReport {
            runs: s.runs,
            reached: s.reached,
            collided: s.collided,
            timeout: s.timeout,
            infeasible: s.infeasible,
            feasible: s.feasible,
            skipped: s.skipped,
            min_clearance_m: finite(s.min_clearance_m),
            median_min_target_distance_m: finite(s.median_min_target_distance_m),
            success_rate: s.success_rate,
            spl: finite(s.spl),
            path_ratio_median: finite(s.path_ratio_median),
            path_ratio_p90: finite(s.path_ratio_p90),
            success_ci95: [s.success_ci95.0, s.success_ci95.1],
            min_clearance_reached_m: finite(s.min_clearance_reached_m),
            max_miss_reached_m: s.max_miss_reached_m,
            loops: s.loops,
            collisions_heading_away: s.collisions_heading_away,
            dead_ends: s.dead_ends,
            missed_corners: s.missed_corners,
            mean_transitions_per_s: s.mean_transitions_per_s,
            mean_turn_reversals_per_s: s.mean_turn_reversals_per_s,
            median_time_reached_s: finite(s.median_time_reached_s),
            failures: batch
                .runs
                .iter()
                .filter(|r| {
                    !matches!(
                        r.verdict.outcome,
                        mavguide_sim::Outcome::Reached | mavguide_sim::Outcome::Infeasible
                    )
                })
                .map(|r| FailureReport {
                    index: r.index,
                    start: [r.start.position.east, r.start.position.north],
                    target: [r.target.east, r.target.north],
                    outcome: r.verdict.outcome,
                    class: r.class.name(),
                })
                .collect(),
            skipped_starts: batch
                .skipped
                .iter()
                .map(|k| SkippedReport {
                    index: k.index,
                    start: [k.start.east, k.start.north],
                    reason: k.reason.clone(),
                })
                .collect(),
        }
    }
}

/// One row of a `batch --out` file, as much as re-flying it needs.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// The sweep's parameter and value, for a sweep's file.
    pub sweep: Option<(String, String)>,
    /// The map and guidance mode, for a comparison's file (`compare --out`).
    pub compared: Option<(String, String)>,
    /// Plan index.
    pub index: usize,
    /// Start position.
    pub start: mavguide_core::Vec2,
    /// Start heading.
    pub heading: mavguide_core::Heading,
    /// Target.
    pub target: mavguide_core::Vec2,
    /// Outcome name.
    pub outcome: String,
    /// Flight time, s (rounded to the microsecond, as written).
    pub time_s: f64,
    /// The scenario recorded on this row (the first of each batch), if any.
    pub scenario: Option<crate::ScenarioFile>,
}

/// True when `path` is a `batch --out` file: a Parquet file (its first bytes), or a CSV file
/// whose header is the runs file's (reads the first line only).
pub fn is_runs_csv(path: &Path) -> bool {
    use std::io::{BufRead, Read};
    let mut magic = [0u8; 4];
    let parquet = std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut magic))
        .is_ok_and(|()| crate::runs_parquet::is_parquet(&magic));
    let mut header = String::new();
    parquet
        || std::fs::File::open(path)
            .map(|f| std::io::BufReader::new(f).read_line(&mut header))
            .is_ok_and(|r| r.is_ok())
            && header.contains("start_east_m")
            && header.contains(",class,")
}

/// Reads a `batch --out` file back: the runs CSV, or the same table as Parquet.
pub fn read_runs_csv(path: &Path) -> Result<Vec<RunRow>, InputError> {
    let text = crate::read_runs_shard(path)?;
    parse_runs_csv(path, &text)
}

/// [`read_runs_csv`] on a file already in memory: `path` names it in errors, as the file's
/// own path would.
pub fn parse_runs_csv(path: &Path, bytes: &[u8]) -> Result<Vec<RunRow>, InputError> {
    let table = crate::csv::Table::from_reader(path, bytes, crate::MAX_RUNS_CSV_ROWS)?;
    runs_from(path, table)
}

fn runs_from(path: &Path, table: crate::csv::Table<'_>) -> Result<Vec<RunRow>, InputError> {
    let bad = |line: usize, message: String| table.error(line, message);
    let col = |name: &str| table.col(name);
    let need = |name: &str| table.need(name);
    let (ci, cse, csn, cte, ctn, co, ct) = (
        need("index")?,
        need("start_east_m")?,
        need("start_north_m")?,
        need("target_east_m")?,
        need("target_north_m")?,
        need("outcome")?,
        need("time_s")?,
    );
    let (chr, chd, cp, cv, csc) = (
        col("start_heading_rad"),
        need("start_heading_deg")?,
        col("sweep_param"),
        col("sweep_value"),
        col("scenario"),
    );
    let (cmap, cguidance) = (col("map"), col("guidance"));
    let mut rows = Vec::new();
    for (n, f) in &table.rows {
        let n = *n;
        let get = |c: usize| f.get(c).unwrap_or("");
        let num = |c: usize, name: &str| {
            get(c)
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(n, format!("`{name}` is not a finite number")))
        };
        let heading = match chr.map(get).filter(|s| !s.is_empty()) {
            Some(r) => mavguide_core::Heading::from_radians(
                r.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| bad(n, "`start_heading_rad` is not a finite number".into()))?,
            ),
            None => mavguide_core::Heading::from_degrees(num(chd, "start_heading_deg")?),
        };
        rows.push(RunRow {
            sweep: match (cp, cv) {
                (Some(p), Some(v)) => Some((get(p).to_owned(), get(v).to_owned())),
                _ => None,
            },
            compared: match (cmap, cguidance) {
                (Some(m), Some(g)) => Some((get(m).to_owned(), get(g).to_owned())),
                _ => None,
            },
            index: get(ci)
                .parse()
                .map_err(|_| bad(n, "`index` is not a run number".into()))?,
            start: mavguide_core::Vec2::new(num(cse, "start_east_m")?, num(csn, "start_north_m")?),
            heading,
            target: mavguide_core::Vec2::new(
                num(cte, "target_east_m")?,
                num(ctn, "target_north_m")?,
            ),
            outcome: get(co).to_owned(),
            time_s: num(ct, "time_s")?,
            scenario: match csc.map(get).filter(|t| !t.is_empty()) {
                None => None,
                Some(text) => {
                    let value: serde_json::Value = serde_json::from_str(text)
                        .map_err(|e| bad(n, format!("the `scenario` cell is not JSON: {e}")))?;
                    Some(crate::ScenarioFile::from_json(&value, path)?)
                }
            },
        });
    }
    if rows.is_empty() {
        return Err(bad(2, "no runs".into()));
    }
    Ok(rows)
}

/// `batch --sweep --json`: `{"sweep": {"param", "points": [...]}}`, one batch summary per value.
#[derive(Debug, Clone, Serialize)]
pub struct SweepReport {
    /// The sweep.
    pub sweep: SweepBody,
}

/// The body of a [`SweepReport`].
#[derive(Debug, Clone, Serialize)]
pub struct SweepBody {
    /// The parameter swept, by its dotted scenario name.
    pub param: String,
    /// One summary per value, in the order given.
    pub points: Vec<SweepPoint>,
}

/// One value's batch summary, with the value as given.
#[derive(Debug, Clone, Serialize)]
pub struct SweepPoint {
    /// The summary.
    #[serde(flatten)]
    pub report: BatchReport,
    /// The value, as given on the command line.
    pub value: String,
}

/// `compare --json`: for each map, every guidance mode's summary over the same runs.
#[derive(Debug, Clone, Serialize)]
pub struct CompareReport {
    /// One entry per map, in the order given.
    pub maps: Vec<CompareMap>,
}

/// One map of a [`CompareReport`].
#[derive(Debug, Clone, Serialize)]
pub struct CompareMap {
    /// The map file, as given.
    pub map: String,
    /// Runs planned (the same for every mode).
    pub planned: usize,
    /// One summary per guidance mode, in the order given.
    pub guidance: Vec<CompareEntry>,
}

/// One guidance mode's summary in a [`CompareMap`].
#[derive(Debug, Clone, Serialize)]
pub struct CompareEntry {
    /// The mode's name (or a Python guidance's, from the Python package).
    pub mode: String,
    /// Its batch summary, as `batch --json` gives it.
    #[serde(flatten)]
    pub report: BatchReport,
}

#[cfg(test)]
mod tests {
    use super::*;

    const RUNS: &str = "index,start_east_m,start_north_m,start_heading_deg,target_east_m,target_north_m,outcome,class,time_s\n\
        0,1,2,90,10,20,reached,reached,3.5\n\
        1,-1,2.5,180,10,20,collided,hit-wall,1.25\n";

    #[test]
    fn runs_in_memory_read_as_the_file_does() {
        let dir = std::env::temp_dir().join(format!("mavguide-runs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("runs.csv");
        std::fs::write(&p, RUNS).unwrap();
        let from_file = read_runs_csv(&p).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let from_bytes = parse_runs_csv(&p, RUNS.as_bytes()).unwrap();
        assert_eq!(from_bytes, from_file);
        assert_eq!(from_bytes.len(), 2);
        assert_eq!(from_bytes[1].outcome, "collided");
        // Found by the fuzzer: an infinite start heading was read as one.
        let header = RUNS.lines().next().unwrap();
        let inf = format!("{header},start_heading_rad\n0,1,2,90,10,20,reached,reached,3.5,-inf\n");
        let e = parse_runs_csv(&p, inf.as_bytes()).unwrap_err().to_string();
        assert!(
            e.contains("`start_heading_rad` is not a finite number"),
            "{e}"
        );
        let e = parse_runs_csv(Path::new("mem.csv"), b"index\n0\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("mem.csv") && e.contains("start_east_m"),
            "{e}"
        );
    }
}
