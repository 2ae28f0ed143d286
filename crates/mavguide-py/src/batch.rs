//! `batch(...)` and `compare(...)`: the thesis's perimeter protocol or random pairs over a map
//! (for `compare`, over each map, flown by several guidance modes), flown in parallel without
//! the GIL, recorded as the runs CSV `mavguide batch --out` (`compare --out`) writes.
//!
//! The planning below is the CLI's call sequence (`crates/mavguide-cli/src/commands/batch.rs`
//! and `compare.rs`: `check_plan_args`, `check_threads`, `leave_to_protocol`, `plan_runs`,
//! `parse_modes`) on the same library functions, with the same checks; it belongs in a
//! library crate both can call.

use crate::errors::{check_window, error, guarded, Kind};
use crate::flight::{map_of, scenario_file};
use crate::map::World;
use mavguide_core::Vec2;
use mavguide_io::{
    BatchReport, BatchRows, CompareEntry, CompareMap, CompareReport, ScenarioFile, TargetSpec,
};
use mavguide_scenario::GuidanceMode;
use mavguide_world::Bounds;
use pyo3::prelude::*;
use std::path::PathBuf;

/// The most worker threads a batch may use.
#[pyfunction]
pub fn max_threads() -> usize {
    mavguide_experiments::MAX_THREADS
}

/// Where starts and targets come from, as `batch`'s flags give them.
struct PlanArgs {
    protocol: String,
    spacing: f64,
    area: Option<(f64, f64, f64, f64)>,
    runs: usize,
    seed: u64,
    min_distance: f64,
}

fn check_plan_args(p: &PlanArgs) -> PyResult<()> {
    check_window("area", p.area)?;
    if p.protocol != "perimeter" && p.protocol != "random" {
        return Err(error(
            Kind::Input,
            format!(
                "protocol: unknown protocol `{}`; expected one of: `perimeter`, `random`",
                p.protocol
            ),
        ));
    }
    if !(p.spacing.is_finite() && p.spacing > 0.0) {
        return Err(error(
            Kind::Input,
            format!(
                "spacing must be a positive number of metres, got {}",
                p.spacing
            ),
        ));
    }
    if !(p.min_distance.is_finite() && p.min_distance >= 0.0) {
        return Err(error(
            Kind::Input,
            format!("min_distance must be >= 0, got {}", p.min_distance),
        ));
    }
    Ok(())
}

fn check_threads(threads: Option<usize>) -> PyResult<()> {
    match threads {
        Some(0) => Err(error(Kind::Input, "threads must be at least 1")),
        Some(n) if n > mavguide_experiments::MAX_THREADS => Err(error(
            Kind::Input,
            format!("threads {n}: at most {}", mavguide_experiments::MAX_THREADS),
        )),
        _ => Ok(()),
    }
}

/// A batch template's start and target are the protocol's, set per run.
pub(crate) fn leave_to_protocol(file: &mut ScenarioFile) {
    file.start = Default::default();
    file.target = TargetSpec {
        position: Some([0.0, 0.0]),
        track: None,
    };
}

/// The batch area (`area`, else the map's own, else its bounding box) and the planned runs.
fn plan_runs(
    map_label: &std::path::Path,
    map: &mavguide_maps::LoadedMap,
    p: &PlanArgs,
    clearance: f64,
) -> PyResult<mavguide_experiments::Plan> {
    let world = &map.world;
    let area = match p.area {
        Some((w, s, e, n)) => Bounds {
            min: Vec2::new(w, s),
            max: Vec2::new(e, n),
        },
        None => map.area.unwrap_or_else(|| world.bounds()),
    };
    match p.protocol.as_str() {
        "perimeter" => mavguide_experiments::perimeter(world, area, p.spacing, clearance),
        _ => mavguide_experiments::random_pairs(
            world,
            area,
            p.runs,
            p.seed,
            p.min_distance,
            clearance,
        ),
    }
    .map_err(|e| error(Kind::Input, format!("{}: {e}", map_label.display())))
}

/// Tells `progress` (if any) how many runs there are, and gives the closure that ticks it.
fn progress_ticks<'a>(
    py: Python<'_>,
    progress: &'a Option<Py<PyAny>>,
    total: usize,
) -> PyResult<impl Fn() + Sync + 'a> {
    if let Some(p) = progress {
        p.call_method1(py, "start", (total,))?;
    }
    Ok(move || {
        if let Some(p) = progress {
            // A progress bar that fails must not stop the batch.
            Python::attach(|py| p.call_method0(py, "tick").map(drop).unwrap_or(()));
        }
    })
}

/// Flies a batch with the scenario `table` as template and writes its runs CSV to `out`;
/// returns the summary (`mavguide batch --json`'s object). `progress`, if given, is told
/// `start(total)` and then `tick()` after each run (from the worker threads, with the GIL).
#[pyfunction]
#[pyo3(signature = (table, origin, world, out, *, protocol, spacing, area, runs, seed, min_distance, threads, progress=None, agent=None, shard=None))]
#[allow(clippy::too_many_arguments)]
pub fn batch<'py>(
    py: Python<'py>,
    table: &Bound<'py, PyAny>,
    origin: String,
    world: Option<&Bound<'py, World>>,
    out: PathBuf,
    protocol: String,
    spacing: f64,
    area: Option<(f64, f64, f64, f64)>,
    runs: usize,
    seed: u64,
    min_distance: f64,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    agent: Option<Bound<'py, PyAny>>,
    shard: Option<(usize, usize)>,
) -> PyResult<Bound<'py, PyAny>> {
    guarded(|| {
        let plan_args = PlanArgs {
            protocol,
            spacing,
            area,
            runs,
            seed,
            min_distance,
        };
        check_plan_args(&plan_args)?;
        check_threads(threads)?;
        check_shard(shard)?;
        let mut file = scenario_file(table, &origin)?;
        leave_to_protocol(&mut file);
        if agent.is_some() {
            crate::agent::for_agent(&mut file);
        }
        let template = file.build(&origin).map_err(|e| error(Kind::Scenario, e))?;
        let map = map_of(world.map(|w| w.get()), &template)?;
        let clearance = template.scenario.sim.capture_radius_m;
        let mut plan = plan_runs(&template.map, &map, &plan_args, clearance)?;
        if let Some((k, n)) = shard {
            plan.keep_shard(k, n);
        }
        let tick = progress_ticks(py, &progress, plan.runs.len())?;
        let flier = match &agent {
            None => Flier::Mode,
            Some(a) => Flier::Agent(a.clone()),
        };
        let result = fly_batch(
            py,
            &map,
            &template.scenario,
            &plan,
            &flier,
            threads,
            &tick,
            &origin,
        )
        .map_err(|e| e.labelled(None))?;
        let rows = [BatchRows {
            labels: Vec::new(),
            batch: &result,
            scenario: agent.is_none().then_some(&template.resolved),
        }];
        mavguide_io::write_runs_csv(&out, &rows).map_err(|e| error(Kind::Output, e))?;
        pythonize::pythonize(py, &BatchReport::new(&result)).map_err(|e| error(Kind::Internal, e))
    })
}

/// Who flies a batch: the scenario's guidance mode, or a Python guidance.
enum Flier<'py> {
    Mode,
    Agent(Bound<'py, PyAny>),
}

/// One entry of a comparison: a built-in mode, or a named Python guidance.
enum Entry<'py> {
    Mode(GuidanceMode),
    Agent(String, Bound<'py, PyAny>),
}

impl Entry<'_> {
    fn name(&self) -> &str {
        match self {
            Entry::Mode(m) => m.name(),
            Entry::Agent(name, _) => name,
        }
    }
}

/// The comparison's entries (every built-in mode when none is given), in the order given, each
/// once: a mode's name, or a (name, guidance) pair for a Python guidance.
fn parse_entries<'py>(given: Option<Vec<Bound<'py, PyAny>>>) -> PyResult<Vec<Entry<'py>>> {
    let Some(given) = given else {
        return Ok(GuidanceMode::ALL.into_iter().map(Entry::Mode).collect());
    };
    let known = || {
        GuidanceMode::ALL
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut entries: Vec<Entry> = Vec::new();
    for item in given {
        let entry = if let Ok(name) = item.extract::<String>() {
            let mode = GuidanceMode::from_name(&name).ok_or_else(|| {
                error(
                    Kind::Input,
                    format!(
                        "guidance: unknown guidance mode `{name}` (known: {})",
                        known()
                    ),
                )
            })?;
            Entry::Mode(mode)
        } else {
            let (name, agent): (String, Bound<'py, PyAny>) = item.extract().map_err(|_| {
                error(
                    Kind::Input,
                    "guidance: expected a mode's name or a (name, guidance) pair",
                )
            })?;
            if GuidanceMode::from_name(&name).is_some() || name.is_empty() {
                return Err(error(
                    Kind::Input,
                    format!(
                        "guidance: `{name}` cannot name a Python guidance: give a name that is not empty nor a built-in mode's ({})",
                        known()
                    ),
                ));
            }
            Entry::Agent(name, agent)
        };
        if entries.iter().any(|e| e.name() == entry.name()) {
            return Err(error(
                Kind::Input,
                format!("guidance: `{}` is named twice", entry.name()),
            ));
        }
        entries.push(entry);
    }
    if entries.is_empty() {
        return Err(error(
            Kind::Input,
            format!("guidance: no guidance mode given (known: {})", known()),
        ));
    }
    Ok(entries)
}

/// Why a batch stopped: the agent's own exception, or mavguide's message.
enum Stop {
    Raised(PyErr),
    Message(String),
}

impl Stop {
    /// The exception, mavguide's message prefixed by `label` (the map) if given.
    fn labelled(self, label: Option<&std::path::Path>) -> PyErr {
        match (self, label) {
            (Stop::Raised(e), _) => e,
            (Stop::Message(m), Some(l)) => error(Kind::Input, format!("{}: {m}", l.display())),
            (Stop::Message(m), None) => error(Kind::Input, m),
        }
    }
}

/// Flies `plan` over `map` with `scenario` as template, by `flier`: a built-in mode in
/// parallel without the GIL, a Python guidance one run after another with it.
#[allow(clippy::too_many_arguments)]
fn fly_batch(
    py: Python<'_>,
    map: &mavguide_maps::LoadedMap,
    scenario: &mavguide_scenario::Scenario,
    plan: &mavguide_experiments::Plan,
    flier: &Flier<'_>,
    threads: Option<usize>,
    tick: &(dyn Fn() + Sync),
    origin: &str,
) -> Result<mavguide_experiments::BatchResult, Stop> {
    match flier {
        Flier::Mode => py
            .detach(|| {
                mavguide_experiments::run_batch(
                    &map.world,
                    scenario,
                    plan,
                    threads.unwrap_or(0),
                    tick,
                )
            })
            .map_err(|e| Stop::Message(e.to_string())),
        Flier::Agent(agent) => {
            let prepared = scenario
                .prepare_agent()
                .map_err(|e| Stop::Raised(error(Kind::Scenario, format!("{origin}: {e}"))))?;
            let mut agent =
                crate::agent::agent_for(agent, &prepared, origin).map_err(Stop::Raised)?;
            mavguide_experiments::run_batch_agent(&map.world, &prepared, plan, &mut agent, tick)
                .map_err(|e| match agent.take_failure() {
                    Some(raised) if e.0 == crate::agent::AGENT_FAILED => Stop::Raised(raised),
                    _ => Stop::Message(e.to_string()),
                })
        }
    }
}

/// A shard `(k, n)` as `batch --shard K/N` takes it: 1 <= k <= n.
fn check_shard(shard: Option<(usize, usize)>) -> PyResult<()> {
    match shard {
        Some((k, n)) if !(1..=n).contains(&k) => Err(error(
            Kind::Input,
            format!("shard: expected K/N with 1 <= K <= N, got {k}/{n}"),
        )),
        _ => Ok(()),
    }
}

/// Flies the same runs of each map with each of `guidance`'s modes (every mode if `None`),
/// as `mavguide compare` does, and writes the runs CSV (`compare --out`, with `map` and
/// `guidance` columns first) to `out`; returns the summary (`compare --json`'s object).
/// `maps` are the maps' labels (their paths) with the `World` to fly over, if already read.
#[pyfunction]
#[pyo3(signature = (table, origin, maps, out, *, guidance, protocol, spacing, area, runs, seed, min_distance, threads, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn compare<'py>(
    py: Python<'py>,
    table: &Bound<'py, PyAny>,
    origin: String,
    maps: Vec<(PathBuf, Option<Bound<'py, World>>)>,
    out: PathBuf,
    guidance: Option<Vec<Bound<'py, PyAny>>>,
    protocol: String,
    spacing: f64,
    area: Option<(f64, f64, f64, f64)>,
    runs: usize,
    seed: u64,
    min_distance: f64,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    guarded(|| {
        let plan_args = PlanArgs {
            protocol,
            spacing,
            area,
            runs,
            seed,
            min_distance,
        };
        check_plan_args(&plan_args)?;
        check_threads(threads)?;
        let entries = parse_entries(guidance)?;
        if maps.is_empty() {
            return Err(error(Kind::Input, "map: no map given"));
        }
        // Every scenario is built before any map is read or any run flown, so that a mode
        // that cannot fly these settings is reported at once.
        let mut templates = Vec::new();
        for (path, _) in &maps {
            let mut per_mode = Vec::new();
            for entry in &entries {
                let mut file = scenario_file(table, &origin)?;
                file.map = Some(path.clone());
                let flier = match entry {
                    Entry::Mode(mode) => {
                        file.guidance.mode = Some(*mode);
                        Flier::Mode
                    }
                    Entry::Agent(_, agent) => {
                        crate::agent::for_agent(&mut file);
                        Flier::Agent(agent.clone())
                    }
                };
                leave_to_protocol(&mut file);
                let label = format!("{origin} with guidance {}", entry.name());
                let built = file.build(&label).map_err(|e| error(Kind::Scenario, e))?;
                per_mode.push((flier, entry.name().to_owned(), built));
            }
            templates.push(per_mode);
        }
        let mut flown = Vec::new();
        for ((path, world), per_mode) in maps.iter().zip(templates) {
            let map = map_of(world.as_ref().map(|w| w.get()), &per_mode[0].2)?;
            let clearance = per_mode[0].2.scenario.sim.capture_radius_m;
            let plan = plan_runs(path, &map, &plan_args, clearance)?;
            let tick = progress_ticks(py, &progress, plan.runs.len() * per_mode.len())?;
            let mut batches = Vec::new();
            for (flier, name, built) in per_mode {
                let label = format!("{origin} with guidance {name}");
                let batch = fly_batch(
                    py,
                    &map,
                    &built.scenario,
                    &plan,
                    &flier,
                    threads,
                    &tick,
                    &label,
                )
                .map_err(|e| e.labelled(Some(path)))?;
                let recorded = matches!(flier, Flier::Mode);
                batches.push((name, batch, built, recorded));
            }
            flown.push((path.display().to_string(), plan.runs.len(), batches));
        }
        let rows: Vec<BatchRows> = flown
            .iter()
            .flat_map(|(name, _, batches)| {
                batches
                    .iter()
                    .map(move |(mode, batch, built, recorded)| BatchRows {
                        labels: vec![("map", name.as_str()), ("guidance", mode.as_str())],
                        batch,
                        scenario: recorded.then_some(&built.resolved),
                    })
            })
            .collect();
        mavguide_io::write_runs_csv(&out, &rows).map_err(|e| error(Kind::Output, e))?;
        let report = CompareReport {
            maps: flown
                .iter()
                .map(|(name, planned, batches)| CompareMap {
                    map: name.clone(),
                    planned: *planned,
                    guidance: batches
                        .iter()
                        .map(|(mode, batch, _, _)| CompareEntry {
                            mode: mode.clone(),
                            report: BatchReport::new(batch),
                        })
                        .collect(),
                })
                .collect(),
        };
        pythonize::pythonize(py, &report).map_err(|e| error(Kind::Internal, e))
    })
}
