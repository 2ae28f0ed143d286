//! The command line, as docs/contract.md specifies it. Flags override the scenario file.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Reactive guidance of a small fixed-wing aircraft through a city, after Dailey (MIT, 2002).
#[derive(Debug, Parser)]
#[command(name = "mavguide", version, about, long_about = None)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// mavguide's commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Fly one scenario and judge it (reached / collided / timeout).
    Run(RunArgs),
    /// Fly many runs over one map (the thesis's perimeter protocol, random pairs, sweeps).
    Batch(BatchArgs),
    /// Fly several guidance modes over the same runs of one or more maps, side by side.
    Compare(CompareArgs),
    /// Validate a map and print its statistics.
    Check(CheckArgs),
    /// Analyse the 6-DOF aircraft: trim, yaw-rate step, turn capability, open-loop modes, loops.
    Analyze(AnalyzeArgs),
    /// Generate maps.
    Gen(GenArgs),
    /// Draw a flight or a batch (a trajectory CSV, a run JSON or a runs CSV or Parquet file) over its map, or a flight's time series.
    Plot(PlotArgs),
    /// Write an interactive HTML report of a flight or a batch (a trajectory CSV, a run JSON or a runs CSV or Parquet file).
    Report(ReportArgs),
    /// Convert maps from other formats.
    Import(ImportArgs),
    /// Join the runs files of a batch's shards (`batch --shard K/N`) into the unsharded batch's.
    Merge(MergeArgs),
}

/// `mavguide merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shards' runs files (`batch --shard K/N --out SHARD.csv`, or `SHARD.parquet`: told by
    /// their content), in any order, in either format.
    #[arg(required = true, value_name = "SHARD.csv|SHARD.parquet")]
    pub shards: Vec<PathBuf>,
    /// The merged runs file: byte for byte the file the unsharded batch writes; Parquet for a
    /// name ending `.parquet`, CSV for any other.
    #[arg(long, value_name = "ALL.csv|ALL.parquet")]
    pub out: Option<PathBuf>,
    /// Print the merged batch's summary as `batch --json` does (a sweep's per value, a
    /// comparison's per map and mode); skipped starts are not in runs CSVs and are not counted.
    #[arg(long)]
    pub json: bool,
}

/// `K/N`: the K-th of N slices, 1-based.
fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected K/N (the K-th of N shards), got `{s}`"))?;
    let k: usize = k
        .trim()
        .parse()
        .map_err(|_| format!("`{k}` is not a shard number"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("`{n}` is not a shard count"))?;
    if n == 0 || n > MAX_SHARD_COUNT || k == 0 || k > n {
        return Err(format!(
            "shard {k} of {n}: K must be 1 to N, N 1 to {MAX_SHARD_COUNT}"
        ));
    }
    Ok((k, n))
}

/// The most shards a batch may be cut into.
pub const MAX_SHARD_COUNT: usize = 10_000;

/// `mavguide import`.
#[derive(Debug, Args)]
pub struct ImportArgs {
    /// The format.
    #[command(subcommand)]
    pub what: ImportWhat,
}

/// Formats `import` reads.
#[derive(Debug, Subcommand)]
pub enum ImportWhat {
    /// OpenStreetMap (`.osm` XML or `.osm.pbf`): buildings, merged into blocks, to local-frame
    /// GeoJSON. The data is (c) OpenStreetMap contributors, ODbL: keep the attribution.
    Osm(OsmArgs),
}

/// `mavguide import osm`.
#[derive(Debug, Args)]
pub struct OsmArgs {
    /// The OpenStreetMap file.
    pub input: PathBuf,
    /// Output GeoJSON (local frame, metres).
    #[arg(short = 'o', long = "output", value_name = "MAP.geojson")]
    pub output: PathBuf,
    /// Print no warnings, only the summary line.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Map reading (`--bbox`, `--merge-gap`, `--origin`, `--max-segment`).
    #[command(flatten)]
    pub map_args: MapArgs,
}

/// `mavguide report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A trajectory CSV (`run --trajectory`), a run's JSON (`run --json`, re-flown from the
    /// scenario it records), or a batch's runs file (`batch --out`, CSV or Parquet, whose runs are re-flown);
    /// re-flown runs are checked to reproduce.
    pub input: PathBuf,
    /// The scenario file the flights used, instead of the one the input records (files written
    /// by older versions record none).
    #[arg(long, value_name = "FILE.toml")]
    pub scenario: Option<PathBuf>,
    /// The map the flight flew over, instead of the one its scenario names.
    #[arg(long, value_name = "MAP")]
    pub map: Option<PathBuf>,
    /// Output HTML file (self-contained: open it in a browser, no network needed).
    #[arg(short = 'o', long = "output", value_name = "REPORT.html")]
    pub output: PathBuf,
    /// Map reading.
    #[command(flatten)]
    pub map_args: MapArgs,
}

/// `mavguide analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// What to analyse.
    #[command(subcommand)]
    pub what: AnalyzeWhat,
}

/// Options shared by the analyses.
#[derive(Debug, Args, Clone)]
pub struct AircraftArgs {
    /// A TOML file of 6-DOF aircraft parameters (default: the thesis's MAV).
    #[arg(long, value_name = "FILE.toml")]
    pub params: Option<PathBuf>,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// The analyses.
#[derive(Debug, Subcommand)]
pub enum AnalyzeWhat {
    /// Level-flight trim at a speed: alpha, elevator, throttle, thrust, CL, CD.
    Trim {
        /// Airspeed, m/s.
        #[arg(long, default_value_t = 10.0)]
        speed: f64,
        /// Aircraft.
        #[command(flatten)]
        aircraft: AircraftArgs,
    },
    /// The closed-loop response to a heading-rate step from trimmed level flight.
    Step {
        /// Commanded heading rate, rad/s (positive = right).
        #[arg(long, default_value_t = 1.25, allow_hyphen_values = true)]
        yaw_rate: f64,
        /// Simulated time, s.
        #[arg(long, default_value_t = 5.0)]
        duration: f64,
        /// Also draw the response against time to FILE.svg/.png.
        #[arg(long, value_name = "FILE")]
        plot: Option<PathBuf>,
        /// Aircraft.
        #[command(flatten)]
        aircraft: AircraftArgs,
    },
    /// Figure 4.2.1: maximum turn rate and minimum radius against speed, and the turn rate the
    /// simulated aircraft sustains.
    TurnCapability {
        /// Speeds, m/s.
        #[arg(long, value_delimiter = ',', default_value = "4,6,8,10,12,14,16")]
        speeds: Vec<f64>,
        /// Also draw the curves to FILE.svg/.png.
        #[arg(long, value_name = "FILE")]
        plot: Option<PathBuf>,
        /// Aircraft.
        #[command(flatten)]
        aircraft: AircraftArgs,
    },
    /// Open-loop eigenvalues about level trim.
    Modes {
        /// Airspeed, m/s.
        #[arg(long, default_value_t = 10.0)]
        speed: f64,
        /// Aircraft.
        #[command(flatten)]
        aircraft: AircraftArgs,
    },
    /// Figures 4.1.2-4.1.5: the flight-path-angle, altitude, speed and yaw-rate loops
    /// linearised about level trim at the speed set-point: open- and closed-loop poles, gain
    /// and phase margins (frequency responses and root loci with --plot).
    Loops {
        /// Also draw the Bode diagrams and root loci to FILE.svg/.png.
        #[arg(long, value_name = "FILE")]
        plot: Option<PathBuf>,
        /// The picture's size WxH in pixels (default 1500x1800).
        #[arg(long, value_name = "WxH", value_parser = parse_size, requires = "plot")]
        size: Option<(u32, u32)>,
        /// Aircraft.
        #[command(flatten)]
        aircraft: AircraftArgs,
    },
}

/// `mavguide gen`.
#[derive(Debug, Args)]
pub struct GenArgs {
    /// What to generate.
    #[command(subcommand)]
    pub what: GenWhat,
}

/// Generators.
#[derive(Debug, Subcommand)]
pub enum GenWhat {
    /// A city with the thesis's character (section 5.1), reproducible from its seed.
    City(CityArgs),
}

/// `mavguide gen city`.
#[derive(Debug, Args)]
pub struct CityArgs {
    /// `thesis-env1`, `thesis-env2` or `harvard-like`.
    #[arg(long, default_value = "thesis-env1")]
    pub preset: String,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output GeoJSON (local frame).
    #[arg(short = 'o', long = "output", value_name = "MAP.geojson")]
    pub output: PathBuf,
    /// Area W,H in metres (overrides the preset).
    #[arg(long, value_name = "W,H", value_parser = parse_pair)]
    pub area_size: Option<(f64, f64)>,
    /// Least street width (free passage between buildings), metres.
    #[arg(long, value_name = "M")]
    pub street_width: Option<f64>,
    /// Number of wall segments to aim for.
    #[arg(long, value_name = "N")]
    pub obstacles: Option<usize>,
    /// Wall segment lengths MIN,MEAN,MAX in metres.
    #[arg(long, value_name = "MIN,MEAN,MAX", value_parser = parse_triple)]
    pub segments: Option<(f64, f64, f64)>,
    /// Vertex jitter, metres.
    #[arg(long, value_name = "M")]
    pub jitter: Option<f64>,
}

/// `mavguide plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A trajectory CSV (`run --trajectory`), a run's JSON (`run --json`, re-flown from the
    /// scenario it records), or a batch's runs file (`batch --out`, CSV or Parquet, whose runs are re-flown);
    /// re-flown runs are checked to reproduce.
    pub input: PathBuf,
    /// The scenario file the flights used, instead of the one the input records (files written
    /// by older versions record none).
    #[arg(long, value_name = "FILE.toml")]
    pub scenario: Option<PathBuf>,
    /// The map the flight flew over, instead of the one its scenario names.
    #[arg(long, value_name = "MAP")]
    pub map: Option<PathBuf>,
    /// Output picture: .svg or .png.
    #[arg(short = 'o', long = "output", value_name = "FIG.svg|FIG.png")]
    pub output: PathBuf,
    /// Which picture.
    #[arg(long, value_enum, default_value = "map")]
    pub kind: PlotKind,
    /// Picture options.
    #[command(flatten)]
    pub picture: PictureArgs,
    /// Map reading.
    #[command(flatten)]
    pub map_args: MapArgs,
}

/// Options of every picture.
#[derive(Debug, Args, Clone, Default)]
pub struct PictureArgs {
    /// Show only this window W,S,E,N in metres (for close-ups like Figures 5.2.2b, 5.2.3b).
    #[arg(long, value_name = "W,S,E,N", value_parser = parse_area, allow_hyphen_values = true)]
    pub zoom: Option<(f64, f64, f64, f64)>,
    /// Mark wall segment endpoints (Figure 5.1.1).
    #[arg(long)]
    pub endpoints: bool,
    /// Picture size WxH in pixels.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Title.
    #[arg(long)]
    pub title: Option<String>,
}

/// `plot --kind`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum PlotKind {
    /// The map and the flight, like Figure 3.4.6.
    Map,
    /// Time series: heading, yaw rates, state, clearance (and altitude, speed, bank for 6-DOF).
    Series,
}

/// How map files are read.
#[derive(Debug, Args, Clone, Default)]
pub struct MapArgs {
    /// Project WGS84 maps about this point instead of the map's centre: LAT,LON in degrees.
    #[arg(long, value_name = "LAT,LON", value_parser = parse_pair)]
    pub origin: Option<(f64, f64)>,
    /// Split walls longer than M metres into equal sensor-sized segments.
    #[arg(long, value_name = "M")]
    pub max_segment: Option<f64>,
    /// OpenStreetMap maps: keep the buildings in this box, W,S,E,N in degrees (lon, lat).
    #[arg(long, value_name = "W,S,E,N", value_parser = parse_area, allow_hyphen_values = true)]
    pub bbox: Option<(f64, f64, f64, f64)>,
    /// OpenStreetMap maps: merge buildings closer than M metres into blocks (default 0.5).
    #[arg(long, value_name = "M")]
    pub merge_gap: Option<f64>,
    /// OpenStreetMap .osm.pbf maps: read one that looks truncated (cut at a block boundary),
    /// with a warning, instead of refusing it.
    #[arg(long)]
    pub allow_truncated: bool,
}

/// `mavguide run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (TOML); flags override its fields.
    pub scenario: Option<PathBuf>,
    /// Map file (GeoJSON).
    #[arg(long, value_name = "MAP")]
    pub map: Option<PathBuf>,
    /// Start position E,N in metres.
    #[arg(long, value_name = "E,N", value_parser = parse_pair, allow_hyphen_values = true)]
    pub start: Option<(f64, f64)>,
    /// Initial heading, degrees from north, clockwise.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub heading: Option<f64>,
    /// Stationary target E,N in metres.
    #[arg(long, value_name = "E,N", value_parser = parse_pair, allow_hyphen_values = true)]
    pub target: Option<(f64, f64)>,
    /// Scenario settings.
    #[command(flatten)]
    pub flags: ScenarioFlags,
    /// Print one JSON object (docs/contract.md `run --json`) instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Write every step to FILE.csv.
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
    /// Draw the flight over the map to FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Picture options for `--plot`.
    #[command(flatten)]
    pub picture: PictureArgs,
    /// Write an interactive HTML report of the flight to FILE.html.
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
    /// Map reading.
    #[command(flatten)]
    pub map_args: MapArgs,
}

/// Settings shared by `run` and `batch`; they override the scenario file.
#[derive(Debug, Args, Clone, Default)]
pub struct ScenarioFlags {
    /// Guidance.
    #[arg(long, value_enum)]
    pub guidance: Option<GuidanceArg>,
    /// The rest.
    #[command(flatten)]
    pub flight: FlightFlags,
}

/// Flags that override a scenario's aircraft, sensor and time limit (every command that flies).
#[derive(Debug, Args, Clone, Default)]
pub struct FlightFlags {
    /// Aircraft model.
    #[arg(long, value_enum)]
    pub vehicle: Option<VehicleArg>,
    /// Sensor: the thesis's two rays or a scan (default: the guidance's own).
    #[arg(long, value_enum)]
    pub sensor: Option<SensorKindArg>,
    /// Sensor detection range, metres.
    #[arg(long, value_name = "M")]
    pub range: Option<f64>,
    /// Sensor distance model.
    #[arg(long, value_enum)]
    pub sensor_model: Option<SensorModelArg>,
    /// Time limit, seconds.
    #[arg(long, value_name = "S")]
    pub max_time: Option<f64>,
    /// A fault, as the scenario's `[faults]` table names it (repeatable): `wind_mps=3:0`,
    /// `turbulence=moderate`, `dropout_probability=0.1`, ... (docs/faults.md).
    #[arg(long = "fault", value_name = "NAME=VALUE")]
    pub faults: Vec<String>,
}

/// Where a batch's starts and targets come from (`batch` and `compare`).
#[derive(Debug, Args, Clone)]
pub struct PlanArgs {
    /// Where starts and targets come from.
    #[arg(long, value_enum, default_value = "perimeter")]
    pub protocol: ProtocolArg,
    /// Perimeter protocol: metres between starts along the edge.
    #[arg(long, value_name = "M", default_value_t = 25.0)]
    pub spacing: f64,
    /// The batch area W,S,E,N in metres (default: the map's bounding box).
    #[arg(long, value_name = "W,S,E,N", value_parser = parse_area, allow_hyphen_values = true)]
    pub area: Option<(f64, f64, f64, f64)>,
    /// Random protocol: number of runs.
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub runs: usize,
    /// Random protocol: seed.
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// Random protocol: least distance between a start and its target, metres.
    #[arg(long, value_name = "M", default_value_t = 100.0)]
    pub min_distance: f64,
}

/// `mavguide batch`.
#[derive(Debug, Args)]
pub struct BatchArgs {
    /// Scenario file (TOML) for the sensors, guidance, vehicle and sim settings; its start and
    /// target are replaced by the protocol's.
    #[arg(long, value_name = "FILE.toml")]
    pub scenario: Option<PathBuf>,
    /// Map file (GeoJSON); overrides the scenario's.
    #[arg(long, value_name = "MAP")]
    pub map: Option<PathBuf>,
    /// Starts and targets.
    #[command(flatten)]
    pub plan: PlanArgs,
    /// Sweep one scenario parameter: PARAM=v1,v2,... (e.g. sensor.range_m=10,15,20,25,30).
    #[arg(long, value_name = "PARAM=V1,V2,...")]
    pub sweep: Option<String>,
    /// Fly only the K-th of N deterministic slices of the planned runs (run i is in slice
    /// i mod N + 1), for schedulers that run one process per slice; `mavguide merge` joins the
    /// slices' `--out` files into the unsharded batch's.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Worker threads (default: all cores). Results are identical at any count.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Scenario settings.
    #[command(flatten)]
    pub flags: ScenarioFlags,
    /// Print one JSON summary object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write one row per run: Parquet (typed columns) for a name ending `.parquet`, CSV for any
    /// other.
    #[arg(long, value_name = "RUNS.csv|RUNS.parquet")]
    pub out: Option<PathBuf>,
    /// Draw every trajectory over the map to FILE.svg or FILE.png (Figures 5.1.2, 5.1.4); for a
    /// sweep, the first value's batch.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Picture options for `--plot`.
    #[command(flatten)]
    pub picture: PictureArgs,
    /// Write an interactive HTML report of the batch to FILE.html (for a sweep, the first
    /// value's batch); the failed runs (and the first) are re-flown to embed full trajectories.
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
    /// Map reading.
    #[command(flatten)]
    pub map_args: MapArgs,
}

/// `--protocol`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ProtocolArg {
    /// The thesis's: starts every `--spacing` m around the area's edge, target opposite.
    Perimeter,
    /// `--runs` random start/target pairs in free space, `--seed`ed.
    Random,
}

/// `mavguide compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// A map to fly over (GeoJSON or OpenStreetMap); repeat for several.
    #[arg(long, value_name = "MAP", required = true)]
    pub map: Vec<PathBuf>,
    /// Scenario file (TOML) for the sensor, aircraft and sim settings; its start, target, map
    /// and guidance mode are replaced.
    #[arg(long, value_name = "FILE.toml")]
    pub scenario: Option<PathBuf>,
    /// The guidance modes to fly, comma-separated (default: every mode).
    #[arg(long, value_name = "MODE,MODE,...")]
    pub guidance: Option<String>,
    /// Starts and targets.
    #[command(flatten)]
    pub plan: PlanArgs,
    /// Worker threads (default: all cores). Results are identical at any count.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Aircraft, sensor and time limit, for every mode.
    #[command(flatten)]
    pub flight: FlightFlags,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write one row per run and guidance mode (with `map` and `guidance` columns): Parquet for
    /// a name ending `.parquet`, CSV for any other.
    #[arg(long, value_name = "RUNS.csv|RUNS.parquet")]
    pub out: Option<PathBuf>,
    /// Draw the runs over the (first) map to FILE.svg or FILE.png, one panel per mode.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Picture options for `--plot`.
    #[command(flatten)]
    pub picture: PictureArgs,
    /// Write an interactive HTML page to FILE.html: the table, and the (first) map's runs with
    /// a selector of the mode shown.
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
    /// Map reading.
    #[command(flatten)]
    pub map_args: MapArgs,
}

/// `mavguide check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Map file (GeoJSON).
    pub map: PathBuf,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Map reading.
    #[command(flatten)]
    pub map_args: MapArgs,
}

/// `--vehicle`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum VehicleArg {
    /// Constant speed, first-order yaw-rate lag.
    Kinematic,
    /// The thesis's 6-DOF MAV.
    Mav6dof,
}

/// `--guidance`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum GuidanceArg {
    /// The thesis's automaton, as its m-files implement it.
    Thesis,
    /// Guidance beyond the thesis.
    Enhanced,
    /// Bug2 (Lumelsky and Stepanov 1987), adapted to a fixed-wing.
    #[value(name = "bug2")]
    Bug2,
    /// TangentBug (Kamon, Rivlin and Rimon 1998), adapted to a fixed-wing.
    #[value(name = "tangent-bug")]
    TangentBug,
    /// VFH+ (Ulrich and Borenstein 1998), adapted to a fixed-wing.
    #[value(name = "vfh-plus")]
    VfhPlus,
}

/// `--sensor`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SensorKindArg {
    /// The thesis's two rays (direct path, line of sight), reporting wall segments.
    Rays,
    /// A fan of range returns over a field of view, as a scanning lidar.
    Scan,
}

/// `--sensor-model`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SensorModelArg {
    /// The m-files' 5-point distance and ray test.
    Thesis,
    /// Exact distances and ray-segment intersections.
    Exact,
}

/// One finite number of a comma-separated list.
fn finite(t: &str) -> Result<f64, String> {
    t.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("`{}` is not a finite number", t.trim()))
}

fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("expected two numbers separated by a comma, got `{s}`"))?;
    Ok((finite(a)?, finite(b)?))
}

fn parse_triple(s: &str) -> Result<(f64, f64, f64), String> {
    let v: Vec<&str> = s.split(',').collect();
    let [a, b, c] = v.as_slice() else {
        return Err(format!(
            "expected three numbers separated by commas, got `{s}`"
        ));
    };
    Ok((finite(a)?, finite(b)?, finite(c)?))
}

fn parse_area(s: &str) -> Result<(f64, f64, f64, f64), String> {
    let v: Vec<f64> = s.split(',').map(finite).collect::<Result<_, _>>()?;
    match v[..] {
        [w, s, e, n] if w < e && s < n => Ok((w, s, e, n)),
        [_, _, _, _] => Err("expected W < E and S < N".into()),
        _ => Err(format!("expected four numbers W,S,E,N, got `{s}`")),
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WxH in pixels, got `{s}`"))?;
    let px = |t: &str| {
        t.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (16..=10_000).contains(v))
            .ok_or_else(|| format!("`{t}` is not a size between 16 and 10000 pixels"))
    };
    Ok((px(w)?, px(h)?))
}
