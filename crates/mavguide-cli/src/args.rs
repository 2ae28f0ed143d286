//! The command line, as DESIGN.md specifies it. Flags override the scenario file.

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
    /// Validate a map and print its statistics.
    Check(CheckArgs),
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
    /// Aircraft model.
    #[arg(long, value_enum)]
    pub vehicle: Option<VehicleArg>,
    /// Guidance.
    #[arg(long, value_enum)]
    pub guidance: Option<GuidanceArg>,
    /// Sensor detection range, metres.
    #[arg(long, value_name = "M")]
    pub range: Option<f64>,
    /// Sensor distance model.
    #[arg(long, value_enum)]
    pub sensor_model: Option<SensorModelArg>,
    /// Time limit, seconds.
    #[arg(long, value_name = "S")]
    pub max_time: Option<f64>,
    /// Print one JSON object (DESIGN.md `run --json`) instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Write every step to FILE.csv.
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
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
}

/// `--sensor-model`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SensorModelArg {
    /// The m-files' 5-point distance and ray test.
    Thesis,
    /// Exact distances and ray-segment intersections.
    Exact,
}

fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("expected two numbers separated by a comma, got `{s}`"))?;
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{}` is not a finite number", t.trim()))
    };
    Ok((num(a)?, num(b)?))
}
