//! `mavguide batch`: the thesis's protocol, random pairs, sweeps.

use super::outputs::{self, Output};
use super::{apply_flags, input, read_map, write_file, write_picture};
use crate::args::{BatchArgs, PlanArgs, ProtocolArg};
use crate::Failure;
use mavguide_experiments::BatchResult;
use mavguide_io::{BatchReport, BatchRows, ScenarioSource};
use mavguide_world::Bounds;
use std::path::Path;

/// The most values one `--sweep` may take.
const MAX_SWEEP_VALUES: usize = 100;

pub(super) fn batch(a: BatchArgs) -> Result<(), Failure> {
    check_plan_args(&a.plan)?;
    check_threads(a.threads)?;
    let source = match &a.scenario {
        Some(p) => ScenarioSource::read(p).map_err(input)?,
        None => ScenarioSource::default(),
    };
    let origin = a
        .scenario
        .as_ref()
        .map_or_else(|| "command line".to_owned(), |p| p.display().to_string());
    // One batch per sweep value, or one batch.
    let (sweep_param, sweep_values): (Option<String>, Vec<Option<String>>) = match &a.sweep {
        None => (None, vec![None]),
        Some(spec) => {
            let (param, values) = spec.split_once('=').ok_or_else(|| {
                Failure::Input(format!("--sweep: expected PARAM=v1,v2,..., got `{spec}`"))
            })?;
            let values: Vec<Option<String>> = values
                .split(',')
                .map(|v| v.trim())
                .filter(|v| !v.is_empty())
                .map(|v| Some(v.to_owned()))
                .collect();
            if values.is_empty() {
                return Err(Failure::Input(format!("--sweep {param}: no values given")));
            }
            if values.len() > MAX_SWEEP_VALUES {
                return Err(Failure::Input(format!(
                    "--sweep {param}: {} values; at most {MAX_SWEEP_VALUES}",
                    values.len()
                )));
            }
            (Some(param.trim().to_owned()), values)
        }
    };
    let mut templates = Vec::new();
    for value in &sweep_values {
        let mut src = source.clone();
        if let (Some(p), Some(v)) = (&sweep_param, value) {
            if p.starts_with("start.") || p.starts_with("target.") || p == "map" {
                return Err(Failure::Input(format!(
                    "--sweep {p}: the batch protocol sets starts, targets and the map"
                )));
            }
            src.set(p, v)
                .map_err(|e| Failure::Input(format!("--sweep {p}: {e}")))?;
        }
        let mut file = src.parse().map_err(input)?;
        if let Some(m) = &a.map {
            file.map = Some(m.clone());
        }
        apply_flags(&mut file, &a.flags)?;
        leave_to_protocol(&mut file);
        let label = match (&sweep_param, value) {
            (Some(p), Some(v)) => format!("{origin} with {p} = {v}"),
            _ => origin.clone(),
        };
        templates.push(file.build(&label).map_err(input)?);
    }
    let map_path = templates[0].map.clone();
    let mut inputs = vec![map_path.as_path()];
    inputs.extend(a.scenario.as_deref());
    outputs::check(
        &inputs,
        &[
            Output::file("--out", a.out.as_deref()),
            Output::picture("--plot", a.plot.as_deref()),
            Output::file("--report", a.report.as_deref()),
        ],
    )?;
    let map = read_map(&map_path, &a.map_args)?;
    let world = &map.world;
    let clearance = templates[0].scenario.sim.capture_radius_m;
    let (area, mut plan) = plan_runs(&map_path, &map, &a.plan, clearance)?;
    if let Some((k, n)) = a.shard {
        plan.keep_shard(k, n);
    }
    let threads = a.threads.unwrap_or(0);
    let total = (plan.runs.len() * templates.len()) as u64;
    let progress = progress_bar(total, a.json);
    let mut results = Vec::new();
    for t in &templates {
        let tick = || {
            if let Some(p) = &progress {
                p.inc(1);
            }
        };
        let r = mavguide_experiments::run_batch(world, &t.scenario, &plan, threads, &tick)
            .map_err(|e| Failure::Input(e.to_string()))?;
        results.push(r);
    }
    if let Some(p) = &progress {
        p.finish_and_clear();
    }
    if let Some(out) = &a.out {
        let rows: Vec<BatchRows> = results
            .iter()
            .zip(&sweep_values)
            .zip(&templates)
            .map(|((b, v), t)| BatchRows {
                labels: match (sweep_param.as_deref(), v.as_deref()) {
                    (Some(p), Some(v)) => vec![("sweep_param", p), ("sweep_value", v)],
                    _ => Vec::new(),
                },
                batch: b,
                scenario: Some(&t.resolved),
            })
            .collect();
        mavguide_io::write_runs(out, &rows).map_err(|e| Failure::Other(e.to_string()))?;
    }
    if let Some(path) = &a.plot {
        let runs = run_views(&results[0]);
        write_picture(path, &a.picture, |opts, format| {
            mavguide_plot::batch_map(world, &runs, opts, format)
        })?;
    }
    if let Some(path) = &a.report {
        let template = &templates[0].scenario;
        let flown = reflown_for_report(world, template, &results[0])?;
        let view = batch_view(
            &results[0],
            &flown,
            template,
            format!("mavguide batch: {}", map_path.display()),
        );
        write_file(path, mavguide_report::batch_report(world, &view).as_bytes())?;
    }
    let reports: Vec<BatchReport> = results.iter().map(BatchReport::new).collect();
    if a.json {
        let text = match &sweep_param {
            None => mavguide_io::to_json_pretty(&reports[0]),
            Some(p) => mavguide_io::to_json_pretty(&mavguide_io::SweepReport {
                sweep: mavguide_io::SweepBody {
                    param: p.clone(),
                    points: sweep_values
                        .iter()
                        .zip(&reports)
                        .map(|(v, r)| mavguide_io::SweepPoint {
                            report: r.clone(),
                            value: v.clone().unwrap_or_default(),
                        })
                        .collect(),
                },
            }),
        };
        outln!("{text}");
    } else {
        print_batch_table(
            &map_path,
            area,
            &plan,
            &sweep_param,
            &sweep_values,
            &results,
            &reports,
        );
    }
    Ok(())
}

/// The runs of `batch` as the pictures draw them.
pub(super) fn run_views(batch: &BatchResult) -> Vec<mavguide_plot::BatchRunView<'_>> {
    batch
        .runs
        .iter()
        .map(|r| mavguide_plot::BatchRunView {
            index: r.index,
            path: &r.path,
            start: r.start.position,
            target: r.target,
            outcome: r.verdict.outcome,
            collision: r.verdict.collision.map(|c| c.position),
        })
        .collect()
}

/// The first run and the first failures of `batch`, flown again with every step recorded, so
/// that a report's time slider works for them: the same flights as in the batch.
pub(super) fn reflown_for_report(
    world: &mavguide_world::World,
    template: &mavguide_scenario::Scenario,
    batch: &BatchResult,
) -> Result<Vec<(usize, mavguide_sim::FlightResult)>, Failure> {
    let chosen = mavguide_experiments::first_and_failures(
        &batch.runs,
        mavguide_report::EMBEDDED_FAILED_RUNS,
    );
    let mut flown = Vec::new();
    for r in batch.runs.iter().filter(|r| chosen.contains(&r.index)) {
        let planned = mavguide_experiments::PlannedRun {
            index: r.index,
            start: r.start,
            target: r.target,
        };
        let (_, f) = mavguide_experiments::fly_run(world, template, &planned)
            .map_err(|e| Failure::Other(e.to_string()))?;
        if let Some(f) = f {
            flown.push((r.index, f));
        }
    }
    Ok(flown)
}

/// The report's view of `batch` flown with `template`, with the trajectories of `flown`.
pub(super) fn batch_view<'a>(
    batch: &'a BatchResult,
    flown: &'a [(usize, mavguide_sim::FlightResult)],
    template: &mavguide_scenario::Scenario,
    title: String,
) -> mavguide_report::BatchView<'a> {
    let mut view = mavguide_report::BatchView::new(batch, title);
    view.sensor_range_m = template.sensor.range_m();
    view.states = template.guidance.mode().states();
    view.trajectories = flown
        .iter()
        .map(|(i, f)| mavguide_report::RunTrajectory {
            run: *i,
            samples: &f.trajectory,
            scans: f.scans.as_ref(),
        })
        .collect();
    view
}

/// Checks the protocol's numbers before any file is read.
pub(super) fn check_plan_args(p: &PlanArgs) -> Result<(), Failure> {
    if !(p.spacing.is_finite() && p.spacing > 0.0) {
        return Err(Failure::Input(format!(
            "--spacing must be a positive number of metres, got {}",
            p.spacing
        )));
    }
    if !(p.min_distance.is_finite() && p.min_distance >= 0.0) {
        return Err(Failure::Input(format!(
            "--min-distance must be >= 0, got {}",
            p.min_distance
        )));
    }
    Ok(())
}

/// Checks `--threads`.
pub(super) fn check_threads(threads: Option<usize>) -> Result<(), Failure> {
    match threads {
        Some(0) => Err(Failure::Input("--threads must be at least 1".into())),
        Some(n) if n > mavguide_experiments::MAX_THREADS => Err(Failure::Input(format!(
            "--threads {n}: at most {}",
            mavguide_experiments::MAX_THREADS
        ))),
        _ => Ok(()),
    }
}

/// A batch template's start and target are the protocol's, set per run.
pub(super) fn leave_to_protocol(file: &mut mavguide_io::ScenarioFile) {
    file.start = Default::default();
    file.target = mavguide_io::TargetSpec {
        position: Some([0.0, 0.0]),
        track: None,
    };
}

/// The batch area (`--area`, else the map's own, else its bounding box) and the planned runs
/// over it; starts within `clearance` of a wall are skipped.
pub(super) fn plan_runs(
    map_path: &Path,
    map: &mavguide_maps::LoadedMap,
    p: &PlanArgs,
    clearance: f64,
) -> Result<(Bounds, mavguide_experiments::Plan), Failure> {
    let world = &map.world;
    let area = match p.area {
        Some((w, s, e, n)) => Bounds {
            min: mavguide_core::Vec2::new(w, s),
            max: mavguide_core::Vec2::new(e, n),
        },
        None => map.area.unwrap_or_else(|| world.bounds()),
    };
    let plan = match p.protocol {
        ProtocolArg::Perimeter => {
            mavguide_experiments::perimeter(world, area, p.spacing, clearance)
        }
        ProtocolArg::Random => mavguide_experiments::random_pairs(
            world,
            area,
            p.runs,
            p.seed,
            p.min_distance,
            clearance,
        ),
    }
    .map_err(|e| Failure::Input(format!("{}: {e}", map_path.display())))?;
    Ok((area, plan))
}

pub(super) fn progress_bar(total: u64, quiet: bool) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {elapsed} elapsed, {eta} left",
        )
        .expect("template"),
    );
    Some(bar)
}

pub(super) fn fmt_m(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_owned(), |v| format!("{v:.2}"))
}

fn print_batch_table(
    map: &Path,
    area: Bounds,
    plan: &mavguide_experiments::Plan,
    sweep_param: &Option<String>,
    sweep_values: &[Option<String>],
    results: &[mavguide_experiments::BatchResult],
    reports: &[BatchReport],
) {
    outln!(
        "batch over {}: area east {:.1}..{:.1} m, north {:.1}..{:.1} m; {} runs planned, {} skipped",
        map.display(),
        area.min.east,
        area.max.east,
        area.min.north,
        area.max.north,
        plan.runs.len(),
        plan.skipped.len()
    );
    for k in &plan.skipped {
        outln!(
            "  skipped start {} at ({:.1}, {:.1}): {}",
            k.index,
            k.start.east,
            k.start.north,
            k.reason
        );
    }
    outln!("");
    let param = sweep_param.as_deref().unwrap_or("");
    outln!(
        "{:>12} {:>5} {:>5} {:>7} {:>8} {:>7} {:>17} {:>5} {:>9} {:>10} {:>6} {:>7} {:>8} {:>8}",
        if param.is_empty() { "" } else { "value" },
        "runs",
        "feas.",
        "reached",
        "collided",
        "timeout",
        "success (95% CI)",
        "SPL",
        "clear. m",
        "miss med m",
        "loops",
        "missed",
        "trans/s",
        "revers/s"
    );
    for (v, r) in sweep_values.iter().zip(reports) {
        outln!(
            "{:>12} {:>5} {:>5} {:>7} {:>8} {:>7} {:>5.1}% ({:>4.1}-{:>5.1}) {:>5} {:>9} {:>10} {:>6} {:>7} {:>8.3} {:>8.3}",
            v.as_deref().unwrap_or(""),
            r.runs,
            r.feasible,
            r.reached,
            r.collided,
            r.timeout,
            100.0 * r.success_rate,
            100.0 * r.success_ci95[0],
            100.0 * r.success_ci95[1],
            r.spl.map_or_else(|| "-".to_owned(), |x| format!("{x:.3}")),
            fmt_m(r.min_clearance_m),
            fmt_m(r.median_min_target_distance_m),
            r.loops,
            r.missed_corners,
            r.mean_transitions_per_s,
            r.mean_turn_reversals_per_s
        );
    }
    if !param.is_empty() {
        outln!("(sweep over {param})");
    }
    for (v, b) in sweep_values.iter().zip(results) {
        let failures: Vec<_> = b
            .runs
            .iter()
            .filter(|r| r.verdict.outcome != mavguide_sim::Outcome::Reached)
            .collect();
        // Infeasible runs are listed with their reason, among the failures.
        if failures.is_empty() {
            continue;
        }
        outln!("");
        match v {
            Some(v) => outln!("failures at {param} = {v}:"),
            None => outln!("failures:"),
        }
        for r in failures {
            let detail = match &r.infeasible {
                Some(why) => format!("not flown: {why}"),
                None => format!("after {:.1} s", r.verdict.time_s),
            };
            outln!(
                "  run {:>3}: ({:>7.1}, {:>7.1}) -> ({:>7.1}, {:>7.1})  {:<10} {:<22} {detail}",
                r.index,
                r.start.position.east,
                r.start.position.north,
                r.target.east,
                r.target.north,
                r.verdict.outcome.name(),
                r.class.name(),
            );
        }
    }
}
