//! mavguide's file formats other than maps: scenario files (TOML), run reports (JSON),
//! trajectories (CSV) and runs files (CSV or Parquet), as docs/contract.md specifies them. Only
//! this crate (and `mavguide-maps` for map files) serializes; the simulator works on plain Rust
//! types.
#![deny(missing_docs)]

mod batch;
mod check;
mod csv;
mod limits;
mod merge;
mod report;
mod runs_parquet;
mod scenario;
mod trajectory;

pub use batch::{
    is_runs_csv, parse_runs_csv, read_runs_csv, write_runs, write_runs_csv, write_runs_parquet,
    BatchReport, BatchRows, CompareEntry, CompareMap, CompareReport, FailureReport, RunRow,
    RunsFormat, SkippedReport, SweepBody, SweepPoint, SweepReport, RUN_COLUMNS,
};
pub use check::{
    to_json_pretty, CheckBounds, CheckFrame, CheckReport, NarrowestPassage, SegmentLengths,
};
pub use limits::{
    MAX_RUNS_CSV_BYTES, MAX_RUNS_CSV_ROWS, MAX_RUN_JSON_BYTES, MAX_TOML_BYTES, MAX_TRAJECTORY_ROWS,
};
pub use merge::{merge_runs_csv, read_runs_csv_bytes, read_runs_shard, Merged, MAX_SHARDS};
pub use report::{read_run_json, RunJsonFile, RunReport};
pub use runs_parquet::ROW_GROUP_ROWS;
pub use scenario::{
    read_aircraft_params, GuidanceSpec, ScenarioBuild, ScenarioFile, ScenarioSource, SensorSpec,
    SimSpec, StartSpec, TargetSpec, VehicleSpec,
};
pub use trajectory::{
    parse_trajectory_csv, read_trajectory_csv, trajectory_columns, write_trajectory_csv, Column,
    TrajectoryFile, AIRCRAFT_COLUMNS, BASE_COLUMNS, EXTRA_COLUMNS,
};

use std::path::PathBuf;

/// A problem with an input file or value, naming the file and the field.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not valid TOML, or a field has the wrong type or an unknown name.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A field has a value that cannot be used.
    #[error("{origin}: {field}: {problem}")]
    Field {
        /// The file, or "command line".
        origin: String,
        /// The field, e.g. `start.position`.
        field: String,
        /// What is wrong.
        problem: String,
    },
}
