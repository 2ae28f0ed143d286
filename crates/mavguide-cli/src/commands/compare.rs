//! `mavguide compare`: several guidance modes over the same runs of one or more maps.

use super::batch::{
    batch_view, check_plan_args, check_threads, fmt_m, leave_to_protocol, plan_runs,
    reflown_for_report, run_views,
};
use super::outputs::{self, Output};
use super::{apply_flight_flags, input, read_map, write_file, write_picture};
use crate::args::CompareArgs;
use crate::Failure;
use mavguide_experiments::{BatchResult, Plan};
use mavguide_io::{BatchReport, BatchRows, CompareEntry, CompareMap, ScenarioSource};
use mavguide_scenario::GuidanceMode;
use std::path::{Path, PathBuf};

/// One map's comparison: its runs, flown by every mode.
struct MapComparison {
    path: PathBuf,
    plan: Plan,
    /// One per mode, in the order asked for: the batch and the scenario it was flown with.
    flown: Vec<(GuidanceMode, BatchResult, mavguide_io::ScenarioBuild)>,
}

/// The modes named in `--guidance` (every mode without it), in the order given, each once.
pub(super) fn parse_modes(list: Option<&str>) -> Result<Vec<GuidanceMode>, Failure> {
    let Some(list) = list else {
        return Ok(GuidanceMode::ALL.to_vec());
    };
    let known = || {
        GuidanceMode::ALL
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut modes = Vec::new();
    for name in list.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        let mode = GuidanceMode::from_name(name).ok_or_else(|| {
            Failure::Input(format!(
                "--guidance: unknown guidance mode `{name}` (known: {})",
                known()
            ))
        })?;
        if modes.contains(&mode) {
            return Err(Failure::Input(format!(
                "--guidance: `{name}` is named twice"
            )));
        }
        modes.push(mode);
    }
    if modes.is_empty() {
        return Err(Failure::Input(format!(
            "--guidance: no guidance mode given (known: {})",
            known()
        )));
    }
    Ok(modes)
}

pub(super) fn compare(a: CompareArgs) -> Result<(), Failure> {
    check_plan_args(&a.plan)?;
    check_threads(a.threads)?;
    let modes = parse_modes(a.guidance.as_deref())?;
    let source = match &a.scenario {
        Some(p) => ScenarioSource::read(p).map_err(input)?,
        None => ScenarioSource::default(),
    };
    let origin = a
        .scenario
        .as_ref()
        .map_or_else(|| "command line".to_owned(), |p| p.display().to_string());
    let mut inputs: Vec<&Path> = a.map.iter().map(PathBuf::as_path).collect();
    inputs.extend(a.scenario.as_deref());
    outputs::check(
        &inputs,
        &[
            Output::file("--out", a.out.as_deref()),
            Output::picture("--plot", a.plot.as_deref()),
            Output::file("--report", a.report.as_deref()),
        ],
    )?;

    // Every scenario is built before any map is read or any run flown, so that a mode that
    // cannot fly these settings is reported at once.
    let mut templates = Vec::new();
    for path in &a.map {
        let mut per_mode = Vec::new();
        for &mode in &modes {
            let mut file = source.parse().map_err(input)?;
            file.map = Some(path.clone());
            file.guidance.mode = Some(mode);
            apply_flight_flags(&mut file, &a.flight)?;
            leave_to_protocol(&mut file);
            let label = format!("{origin} with guidance {}", mode.name());
            per_mode.push((mode, file.build(&label).map_err(input)?));
        }
        templates.push(per_mode);
    }

    let threads = a.threads.unwrap_or(0);
    let mut maps = Vec::new();
    // The pictures and the report show the first map.
    let mut first_map = None;
    for (path, per_mode) in a.map.iter().zip(templates) {
        let map = read_map(path, &a.map_args)?;
        let clearance = per_mode[0].1.scenario.sim.capture_radius_m;
        let (_, plan) = plan_runs(path, &map, &a.plan, clearance)?;
        let total = (plan.runs.len() * per_mode.len()) as u64;
        let progress = super::batch::progress_bar(total, a.json);
        let tick = || {
            if let Some(p) = &progress {
                p.inc(1);
            }
        };
        let mut flown = Vec::new();
        for (mode, built) in per_mode {
            let batch =
                mavguide_experiments::run_batch(&map.world, &built.scenario, &plan, threads, &tick)
                    .map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
            flown.push((mode, batch, built));
        }
        if let Some(p) = &progress {
            p.finish_and_clear();
        }
        maps.push(MapComparison {
            path: path.clone(),
            plan,
            flown,
        });
        if first_map.is_none() {
            first_map = Some(map);
        }
    }
    let first_map = first_map.expect("at least one map");

    if let Some(out) = &a.out {
        let names: Vec<String> = maps.iter().map(|m| m.path.display().to_string()).collect();
        let rows: Vec<BatchRows> = maps
            .iter()
            .zip(&names)
            .flat_map(|(m, name)| {
                m.flown.iter().map(move |(mode, batch, built)| BatchRows {
                    labels: vec![("map", name.as_str()), ("guidance", mode.name())],
                    batch,
                    scenario: Some(&built.resolved),
                })
            })
            .collect();
        mavguide_io::write_runs(out, &rows).map_err(|e| Failure::Other(e.to_string()))?;
    }
    if let Some(path) = &a.plot {
        draw(path, &a.picture, &first_map.world, &maps[0])?;
    }
    if let Some(path) = &a.report {
        let html = report_page(&first_map.world, &maps)?;
        write_file(path, html.as_bytes())?;
    }
    let report = mavguide_io::CompareReport {
        maps: maps
            .iter()
            .map(|m| CompareMap {
                map: m.path.display().to_string(),
                planned: m.plan.runs.len(),
                guidance: m
                    .flown
                    .iter()
                    .map(|(mode, batch, _)| CompareEntry {
                        mode: mode.name().to_owned(),
                        report: BatchReport::new(batch),
                    })
                    .collect(),
            })
            .collect(),
    };
    if a.json {
        outln!("{}", mavguide_io::to_json_pretty(&report));
    } else {
        print_table(&report);
    }
    Ok(())
}

/// One panel per mode, over `first`'s map, each titled with its numbers.
fn draw(
    path: &Path,
    picture: &crate::args::PictureArgs,
    world: &mavguide_world::World,
    first: &MapComparison,
) -> Result<(), Failure> {
    let views: Vec<_> = first.flown.iter().map(|(_, b, _)| run_views(b)).collect();
    let panels: Vec<mavguide_plot::ComparePanel> = first
        .flown
        .iter()
        .zip(&views)
        .map(|((mode, batch, _), runs)| {
            let s = mavguide_experiments::Summary::of(batch);
            let spl = if s.spl.is_finite() {
                format!(", SPL {:.2}", s.spl)
            } else {
                String::new()
            };
            mavguide_plot::ComparePanel {
                title: format!("{}: {}/{} reached{spl}", mode.name(), s.reached, s.feasible),
                runs,
            }
        })
        .collect();
    write_picture(path, picture, |opts, format| {
        mavguide_plot::compare_map(world, &panels, opts, format)
    })
}

/// The comparison page: every map's table rows, and the first map's runs for each mode (its
/// first run and first failures re-flown for their full trajectories).
fn report_page(world: &mavguide_world::World, maps: &[MapComparison]) -> Result<String, Failure> {
    let first = &maps[0];
    let mut flown = Vec::new();
    for (_, batch, built) in &first.flown {
        flown.push(reflown_for_report(world, &built.scenario, batch)?);
    }
    let table = maps
        .iter()
        .flat_map(|m| {
            m.flown
                .iter()
                .map(|(mode, batch, _)| mavguide_report::CompareRow {
                    map: m.path.display().to_string(),
                    mode: mode.name().to_owned(),
                    batch,
                })
        })
        .collect();
    let modes = first
        .flown
        .iter()
        .zip(&flown)
        .map(|((mode, batch, built), f)| mavguide_report::CompareMode {
            mode: mode.name().to_owned(),
            view: batch_view(
                batch,
                f,
                &built.scenario,
                format!("{} guidance over {}", mode.name(), first.path.display()),
            ),
        })
        .collect();
    let view = mavguide_report::CompareView {
        title: format!(
            "mavguide compare: {}",
            maps.iter()
                .map(|m| m.path.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        table,
        modes,
    };
    Ok(mavguide_report::compare_report(world, &view))
}

fn fmt_opt(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "-".to_owned(), |v| format!("{v:.digits$}"))
}

fn print_table(report: &mavguide_io::CompareReport) {
    for m in &report.maps {
        outln!("{}: {} runs planned", m.map, m.planned);
        outln!(
            "{:<12} {:>5} {:>5} {:>7} {:>8} {:>7} {:>17} {:>5} {:>11} {:>8} {:>8} {:>8}",
            "guidance",
            "runs",
            "feas.",
            "reached",
            "collided",
            "timeout",
            "success (95% CI)",
            "SPL",
            "ratio p50/90",
            "time s",
            "revers/s",
            "clear. m"
        );
        for g in &m.guidance {
            let r = &g.report;
            outln!(
                "{:<12} {:>5} {:>5} {:>7} {:>8} {:>7} {:>5.1}% ({:>4.1}-{:>5.1}) {:>5} {:>5}/{:<5} {:>8} {:>8.3} {:>8}",
                g.mode,
                r.runs,
                r.feasible,
                r.reached,
                r.collided,
                r.timeout,
                100.0 * r.success_rate,
                100.0 * r.success_ci95[0],
                100.0 * r.success_ci95[1],
                fmt_opt(r.spl, 3),
                fmt_opt(r.path_ratio_median, 2),
                fmt_opt(r.path_ratio_p90, 2),
                fmt_opt(r.median_time_reached_s, 1),
                r.mean_turn_reversals_per_s,
                fmt_m(r.min_clearance_m)
            );
        }
        outln!("");
    }
}
