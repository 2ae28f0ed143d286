//! `mavguide merge`: the runs files of a batch's shards (`batch --shard K/N`, CSV or Parquet)
//! joined into the file the unsharded batch writes, byte for byte, and each batch of it read
//! back as runs for its summary.

use crate::InputError;
use mavguide_core::{Heading, ObstacleId, Vec2};
use mavguide_experiments::{BatchResult, FailureClass, RunRecord};
use mavguide_sim::{Collision, Outcome, Verdict};
use mavguide_vehicle::Pose;
use std::path::{Path, PathBuf};

/// The most shard files one merge takes.
pub const MAX_SHARDS: usize = 10_000;

/// A shard's runs CSV, read whole (refused past [`crate::MAX_RUNS_CSV_BYTES`]).
pub fn read_runs_csv_bytes(path: &Path) -> Result<Vec<u8>, InputError> {
    Ok(crate::limits::read_text(path, crate::MAX_RUNS_CSV_BYTES, "runs CSV")?.into_bytes())
}

/// A shard's runs file as the runs CSV text it holds: a CSV file as it is, a Parquet file (told
/// by its first bytes, `PAR1`, whatever its name) converted cell for cell. Either is refused
/// past [`crate::MAX_RUNS_CSV_BYTES`] (the Parquet file, and the text it holds).
pub fn read_runs_shard(path: &Path) -> Result<Vec<u8>, InputError> {
    use std::io::Read;
    let io = |source| InputError::Io {
        path: path.to_owned(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(io)?;
    let mut magic = [0u8; 4];
    let got = file.read(&mut magic).map_err(io)?;
    if !crate::runs_parquet::is_parquet(&magic[..got]) {
        return read_runs_csv_bytes(path);
    }
    let size = file.metadata().map_err(io)?.len();
    if size > crate::MAX_RUNS_CSV_BYTES {
        return Err(InputError::Parse {
            path: path.to_owned(),
            message: format!(
                "{size} bytes: a runs file may have at most {}",
                crate::MAX_RUNS_CSV_BYTES
            ),
        });
    }
    crate::runs_parquet::parquet_to_csv(path, file, crate::MAX_RUNS_CSV_ROWS)
}

/// The shards joined.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The runs file's columns.
    pub header: Vec<String>,
    /// Its rows, in the unsharded batch's order, as CSV cells.
    pub rows: Vec<Vec<String>>,
    /// The columns naming each batch among the others, before `index`: `sweep_param,
    /// sweep_value` for a sweep, `map, guidance` for a comparison, none for one batch.
    pub label_columns: Vec<String>,
    /// Each batch of it (a sweep's values, a comparison's maps and modes, or the one batch):
    /// its label cells (`sweep_param`, `sweep_value` or `map`, `guidance`; none for a plain
    /// batch) and its runs, read back from the rows.
    pub batches: Vec<(Vec<String>, BatchResult)>,
}

struct Block {
    labels: Vec<String>,
    scenario: Option<(PathBuf, String)>,
    rows: Vec<(usize, Vec<String>, PathBuf)>,
}

/// Joins the runs CSVs `shards` (path, bytes), in any order: the same header in every file,
/// batches in the order they first appear, runs by index within each, the scenario on the first
/// row of each batch. A run in two files, files with other columns, or shards flown with other
/// scenarios are errors naming the files.
pub fn merge_runs_csv(shards: &[(PathBuf, Vec<u8>)]) -> Result<Merged, InputError> {
    let parse = |path: &Path, message: String| InputError::Parse {
        path: path.to_owned(),
        message,
    };
    let mut header: Option<(PathBuf, Vec<String>)> = None;
    let mut blocks: Vec<Block> = Vec::new();
    let mut rows_total = 0usize;
    let mut bytes_total = 0usize;
    for (path, bytes) in shards {
        bytes_total += bytes.len();
        if bytes_total as u64 > crate::MAX_RUNS_CSV_BYTES {
            return Err(parse(
                path,
                format!(
                    "the shards hold more than {} bytes in all: more than one runs CSV may",
                    crate::MAX_RUNS_CSV_BYTES
                ),
            ));
        }
        let mut r = csv::Reader::from_reader(bytes.as_slice());
        let h: Vec<String> = r
            .headers()
            .map_err(|e| parse(path, e.to_string()))?
            .iter()
            .map(str::to_owned)
            .collect();
        let index_col = h
            .iter()
            .position(|c| c == "index")
            .ok_or_else(|| parse(path, "no `index` column: not a runs CSV".into()))?;
        match &header {
            None => header = Some((path.clone(), h.clone())),
            Some((first, known)) if *known != h => {
                return Err(parse(
                    path,
                    format!(
                        "its columns are not those of {}: shards of one batch have the same",
                        first.display()
                    ),
                ))
            }
            Some(_) => {}
        }
        let scenario_col = h.iter().position(|c| c == "scenario");
        for (line, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| parse(path, e.to_string()))?;
            rows_total += 1;
            if rows_total > crate::MAX_RUNS_CSV_ROWS {
                return Err(parse(
                    path,
                    format!("more than {} runs in all", crate::MAX_RUNS_CSV_ROWS),
                ));
            }
            let mut cells: Vec<String> = rec.iter().map(str::to_owned).collect();
            cells.resize(h.len(), String::new());
            let labels = cells[..index_col].to_vec();
            let index: usize = cells[index_col].parse().map_err(|_| {
                parse(
                    path,
                    format!("line {}: `index` is not a run number", line + 2),
                )
            })?;
            let block = match blocks.iter_mut().position(|b| b.labels == labels) {
                Some(k) => &mut blocks[k],
                None => {
                    blocks.push(Block {
                        labels: labels.clone(),
                        scenario: None,
                        rows: Vec::new(),
                    });
                    blocks.last_mut().expect("just pushed")
                }
            };
            if let Some(c) = scenario_col {
                let text = std::mem::take(&mut cells[c]);
                if !text.is_empty() {
                    match &block.scenario {
                        Some((other, known)) if *known != text => {
                            return Err(parse(
                                path,
                                format!(
                                    "run {index} was flown with another scenario than the runs of {}: not shards of one batch",
                                    other.display()
                                ),
                            ))
                        }
                        Some(_) => {}
                        None => block.scenario = Some((path.clone(), text)),
                    }
                }
            }
            block.rows.push((index, cells, path.clone()));
        }
    }
    let (_, header) = header.ok_or_else(|| InputError::Parse {
        path: PathBuf::from("merge"),
        message: "no shard files given".into(),
    })?;
    let scenario_col = header.iter().position(|c| c == "scenario");
    let index_col = header.iter().position(|c| c == "index").unwrap_or(0);
    let label_columns = header[..index_col].to_vec();
    let mut rows = Vec::with_capacity(rows_total);
    let mut batches = Vec::new();
    for mut b in blocks {
        b.rows.sort_by_key(|(i, _, _)| *i);
        if let Some(pair) = b.rows.windows(2).find(|p| p[0].0 == p[1].0) {
            return Err(parse(
                &pair[1].2,
                format!(
                    "run {} is also in {}: shards of one batch share no run",
                    pair[1].0,
                    pair[0].2.display()
                ),
            ));
        }
        let mut runs = Vec::with_capacity(b.rows.len());
        for (k, (_, mut cells, path)) in b.rows.into_iter().enumerate() {
            if let (Some(c), Some((_, text)), 0) = (scenario_col, &b.scenario, k) {
                cells[c] = text.clone();
            }
            runs.push(record(&header, &cells, &path)?);
            rows.push(cells);
        }
        batches.push((
            b.labels,
            BatchResult {
                runs,
                skipped: Vec::new(),
            },
        ));
    }
    Ok(Merged {
        header,
        rows,
        label_columns,
        batches,
    })
}

impl Merged {
    /// The runs CSV, as the unsharded batch writes it.
    pub fn to_csv(&self) -> Result<Vec<u8>, InputError> {
        let fail = |message: String| InputError::Parse {
            path: PathBuf::from("merge"),
            message,
        };
        let mut w = csv::Writer::from_writer(Vec::new());
        for cells in std::iter::once(&self.header).chain(&self.rows) {
            w.write_record(cells).map_err(|e| fail(e.to_string()))?;
        }
        w.into_inner().map_err(|e| fail(e.to_string()))
    }

    /// Writes the merged runs to `path`, in the format its extension names
    /// ([`crate::RunsFormat::of`]): byte for byte the unsharded batch's file.
    pub fn write(&self, path: &Path) -> Result<(), InputError> {
        match crate::RunsFormat::of(path) {
            crate::RunsFormat::Csv => {
                std::fs::write(path, self.to_csv()?).map_err(|source| InputError::Io {
                    path: path.to_owned(),
                    source,
                })
            }
            crate::RunsFormat::Parquet => {
                let file = std::fs::File::create(path).map_err(|source| InputError::Io {
                    path: path.to_owned(),
                    source,
                })?;
                let mut w = crate::runs_parquet::RunsParquetWriter::new(path, file, &self.header)?;
                for r in &self.rows {
                    w.push(r)?;
                }
                w.finish()
            }
        }
    }
}

/// A row read back as the run it records (no path: the file keeps none).
fn record(header: &[String], cells: &[String], path: &Path) -> Result<RunRecord, InputError> {
    let index = cells[header.iter().position(|c| c == "index").unwrap_or(0)].clone();
    let bad = |what: &str| InputError::Parse {
        path: path.to_owned(),
        message: format!("run {index}: `{what}` is missing or not valid"),
    };
    let cell = |name: &str| -> Result<&str, InputError> {
        header
            .iter()
            .position(|c| c == name)
            .map(|i| cells[i].as_str())
            .ok_or_else(|| bad(name))
    };
    let num = |name: &str| -> Result<f64, InputError> {
        cell(name)?.parse::<f64>().map_err(|_| bad(name))
    };
    let opt = |name: &str| -> Result<Option<f64>, InputError> {
        let c = cell(name)?;
        if c.is_empty() {
            Ok(None)
        } else {
            c.parse::<f64>().map(Some).map_err(|_| bad(name))
        }
    };
    let count = |name: &str| -> Result<usize, InputError> {
        cell(name)?.parse::<usize>().map_err(|_| bad(name))
    };
    let outcome = Outcome::from_name(cell("outcome")?).ok_or_else(|| bad("outcome"))?;
    let time_s = num("time_s")?;
    let collision = match (opt("collision_east_m")?, opt("collision_north_m")?) {
        (Some(e), Some(n)) => Some(Collision {
            t_s: time_s,
            position: Vec2::new(e, n),
            obstacle: ObstacleId(
                cell("collision_obstacle")?
                    .parse()
                    .map_err(|_| bad("collision_obstacle"))?,
            ),
        }),
        _ => None,
    };
    let reversals_per_s = num("turn_reversals_per_s")?;
    let infeasible = cell("infeasible_reason")?;
    Ok(RunRecord {
        index: count("index")?,
        start: Pose {
            position: Vec2::new(num("start_east_m")?, num("start_north_m")?),
            heading: Heading::from_radians(num("start_heading_rad")?),
        },
        target: Vec2::new(num("target_east_m")?, num("target_north_m")?),
        verdict: Verdict {
            outcome,
            time_s,
            path_length_m: num("path_length_m")?,
            min_clearance_m: num("min_clearance_m")?,
            min_target_distance_m: num("min_target_distance_m")?,
            collision,
        },
        transitions: count("transitions")?,
        transitions_per_s: num("transitions_per_s")?,
        turn_reversals: (reversals_per_s * time_s).round() as usize,
        turn_reversals_per_s: reversals_per_s,
        missed_corners: count("missed_corners")?,
        class: FailureClass::from_name(cell("class")?).ok_or_else(|| bad("class"))?,
        optimal_length_m: opt("optimal_length_m")?,
        spl: opt("spl")?,
        infeasible: (!infeasible.is_empty()).then(|| infeasible.to_owned()),
        path: Vec::new(),
    })
}
