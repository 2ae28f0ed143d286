//! `mavguide analyze`: the 6-DOF aircraft's trim, step response, turn capability, modes and
//! loops.

use super::outputs::{self, Output};
use super::{print_json, write_picture};
use crate::args::{AircraftArgs, AnalyzeArgs, AnalyzeWhat, PictureArgs};
use crate::Failure;
use std::path::Path;

fn aircraft_params(a: &AircraftArgs) -> Result<mavguide_mav6dof::MavParams, Failure> {
    match &a.params {
        None => Ok(mavguide_mav6dof::MavParams::default()),
        Some(path) => {
            mavguide_io::read_aircraft_params(path).map_err(|e| Failure::Input(e.to_string()))
        }
    }
}

pub(super) fn analyze(a: AnalyzeArgs) -> Result<(), Failure> {
    use mavguide_mav6dof::analysis;
    let bad = |e: mavguide_mav6dof::Mav6DofError| Failure::Input(e.to_string());
    match a.what {
        AnalyzeWhat::Trim { speed, aircraft } => {
            let p = aircraft_params(&aircraft)?;
            let t = analysis::trim_level(&p, speed).map_err(bad)?;
            if aircraft.json {
                print_json(&t);
            } else {
                outln!("level trim at {:.2} m/s:", t.speed_mps);
                outln!("  alpha     {:8.3} deg", t.alpha_deg);
                outln!("  elevator  {:8.3} deg", t.elevator_deg);
                outln!("  throttle  {:8.4}", t.throttle);
                outln!("  thrust    {:8.4} N", t.thrust_n);
                outln!("  CL        {:8.4}", t.cl);
                outln!("  CD        {:8.4}", t.cd);
            }
        }
        AnalyzeWhat::Step {
            yaw_rate,
            duration,
            plot,
            aircraft,
        } => {
            let p = aircraft_params(&aircraft)?;
            let r = analysis::step_response(&p, yaw_rate, duration).map_err(bad)?;
            if let Some(path) = &plot {
                write_step_plot(path, &r)?;
            }
            if aircraft.json {
                print_json(&r);
            } else {
                let ms =
                    |x: Option<f64>| x.map_or("never".to_owned(), |s| format!("{:.1} ms", s * 1e3));
                outln!(
                    "heading-rate step to {:.3} rad/s from level trim:",
                    r.command_rps
                );
                outln!("  rise to 90 % (heading rate) {}", ms(r.rise_time_90_s));
                outln!(
                    "  rise to 90 % (body yaw rate) {}",
                    ms(r.yaw_rate_rise_time_90_s)
                );
                outln!(
                    "  rise to 90 % (course rate)  {}",
                    ms(r.course_rate_rise_time_90_s)
                );
                outln!(
                    "  overshoot                   {:.1} %",
                    100.0 * r.overshoot_frac
                );
                outln!("  max bank                    {:.1} deg", r.max_bank_deg);
                outln!("  max rudder                  {:.1} deg", r.max_rudder_deg);
                outln!(
                    "  altitude band               {:.2} to {:.2} m",
                    r.altitude_min_m,
                    r.altitude_max_m
                );
                outln!("  steady: heading rate {:.3} rad/s, bank {:.1} deg, alpha {:.2} deg, elevator {:.2} deg, airspeed {:.2} m/s",
                    r.final_heading_rate_rps, r.final_bank_deg, r.final_alpha_deg, r.final_elevator_deg, r.final_airspeed_mps);
            }
        }
        AnalyzeWhat::TurnCapability {
            speeds,
            plot,
            aircraft,
        } => {
            let p = aircraft_params(&aircraft)?;
            let rows = analysis::turn_capability(&p, &speeds).map_err(bad)?;
            if let Some(path) = &plot {
                write_turn_plot(path, &rows, &turn_notes(&p, &rows))?;
            }
            if aircraft.json {
                print_json(&analysis::TurnCapabilityReport { rows });
            } else {
                outln!(
                    "turn capability (Figure 4.2.1; formula with the 1/2 of the dynamic pressure):"
                );
                outln!(
                    "{:>9} {:>12} {:>14} {:>12} {:>16}",
                    "speed m/s",
                    "n max",
                    "max rate rad/s",
                    "min radius m",
                    "sustained rad/s"
                );
                for r in rows {
                    outln!(
                        "{:>9.1} {:>12.2} {:>14.2} {:>12.2} {:>16.2}",
                        r.speed_mps,
                        r.load_factor_max,
                        r.max_turn_rate_rps,
                        r.min_radius_m,
                        r.sustained_turn_rate_rps
                    );
                }
            }
        }
        AnalyzeWhat::Modes { speed, aircraft } => {
            let p = aircraft_params(&aircraft)?;
            let modes = analysis::modes(&p, speed).map_err(bad)?;
            if aircraft.json {
                print_json(&analysis::ModesReport {
                    speed_mps: speed,
                    modes,
                });
            } else {
                outln!("open-loop modes about level trim at {speed:.2} m/s:");
                for m in modes {
                    outln!("  {:<16} {:>9.3} {:>+9.3}i", m.name, m.re, m.im);
                }
            }
        }
        AnalyzeWhat::Loops {
            plot,
            size,
            aircraft,
        } => {
            let inputs: Vec<&Path> = aircraft.params.iter().map(|p| p.as_path()).collect();
            if let Some(path) = &plot {
                outputs::check(&inputs, &[Output::picture("--plot", Some(path))])?;
            }
            let p = aircraft_params(&aircraft)?;
            let r = mavguide_mav6dof::loops(&p).map_err(bad)?;
            if let Some(path) = &plot {
                write_loops_plot(path, &r, size)?;
            }
            if aircraft.json {
                print_json(&r);
            } else {
                print_loops(&r);
            }
        }
    }
    Ok(())
}

/// The step response against time: heading rate (commanded and flown), bank, altitude.
fn write_step_plot(path: &Path, r: &mavguide_mav6dof::StepReport) -> Result<(), Failure> {
    use mavguide_plot::{Chart, ChartLine, ChartPanel};
    // (t, heading rate, bank deg, altitude), as `StepReport::series` has them.
    type Point = (f64, f64, f64, f64);
    let line = |name: &str, f: &dyn Fn(&Point) -> f64| ChartLine {
        name: name.to_owned(),
        points: r.series.iter().map(|p| (p.0, f(p))).collect(),
        markers: false,
    };
    let chart = Chart {
        title: Some(format!(
            "Heading-rate step to {:.2} rad/s from level trim",
            r.command_rps
        )),
        x_title: "Time (s)".into(),
        panels: vec![
            ChartPanel {
                title: "Heading rate (rad/s)".into(),
                lines: vec![
                    line("commanded", &|_| r.command_rps),
                    line("heading rate", &|p| p.1),
                ],
                note: None,
            },
            ChartPanel {
                title: "Bank (deg)".into(),
                lines: vec![line("bank", &|p| p.2)],
                note: None,
            },
            ChartPanel {
                title: "Altitude (m)".into(),
                lines: vec![line("altitude", &|p| p.3)],
                note: None,
            },
        ],
    };
    write_picture(path, &PictureArgs::default(), |opts, format| {
        mavguide_plot::chart(&chart, opts, format)
    })
}

/// What the turn-capability picture says about its samples without an answer: per panel, the
/// caption line for its hollow circles, if it has any. The sustained rate has none where it is
/// 0 (`sustained_turn_rate` returns 0 when the aircraft cannot trim level at the speed, or
/// when not even straight flight passes the criterion); the formula's radius none where it is
/// infinite (n_max <= 1).
#[derive(Debug, Default, PartialEq)]
struct TurnNotes {
    rate: Option<String>,
    radius: Option<String>,
}

fn turn_notes(p: &mavguide_mav6dof::MavParams, rows: &[mavguide_mav6dof::TurnRow]) -> TurnNotes {
    use mavguide_mav6dof::analysis::trim_level;
    let list = |v: &[f64]| {
        v.iter()
            .map(|s| format!("{s}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let none: Vec<f64> = rows
        .iter()
        .filter(|r| {
            r.sustained_turn_rate_rps.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        })
        .map(|r| r.speed_mps)
        .collect();
    let rate = (!none.is_empty()).then(|| {
        let untrimmed: Vec<f64> = none
            .iter()
            .copied()
            .filter(|&s| trim_level(p, s).is_err())
            .collect();
        let mut why = Vec::new();
        if let Some(&first) = untrimmed.first() {
            let detail = match trim_level(p, first) {
                Err(mavguide_mav6dof::Mav6DofError::Trim(
                    mavguide_mav6dof::trim::TrimError::ThrottleOutOfRange { throttle, .. },
                )) if throttle > 1.0 => {
                    format!("at {first} m/s level flight needs throttle {throttle:.2}, full is 1")
                }
                Err(e) => e.to_string(),
                Ok(_) => unreachable!("filtered on a failed trim"),
            };
            // Where the level trim ends, when a slower sample has one: bisection.
            let below = rows
                .iter()
                .map(|r| r.speed_mps)
                .filter(|&s| s < first && trim_level(p, s).is_ok())
                .fold(f64::NAN, f64::max);
            let edge = if below.is_finite() {
                let (mut lo, mut hi) = (below, first);
                while hi - lo > 0.01 {
                    let mid = 0.5 * (lo + hi);
                    if trim_level(p, mid).is_ok() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                format!(" above {:.1} m/s", (lo * 10.0).floor() / 10.0)
            } else {
                String::new()
            };
            why.push(format!("no level trim{edge} ({detail})"));
        }
        let untested: Vec<f64> = none
            .iter()
            .copied()
            .filter(|s| !untrimmed.contains(s))
            .collect();
        if !untested.is_empty() {
            why.push(format!(
                "at {} m/s not even straight flight holds the sustained-turn criterion",
                list(&untested)
            ));
        }
        format!(
            "no sustained turn at {} m/s: {}",
            list(&none),
            why.join("; ")
        )
    });
    let infinite: Vec<f64> = rows
        .iter()
        .filter(|r| !r.min_radius_m.is_finite())
        .map(|r| r.speed_mps)
        .collect();
    let radius = (!infinite.is_empty()).then(|| {
        format!(
            "no turn by the formula at {} m/s: n_max <= 1 (lift cannot exceed the weight)",
            list(&infinite)
        )
    });
    TurnNotes { rate, radius }
}

/// Figure 4.2.1: turn rate and radius against speed, every computed speed marked; a hollow
/// circle on the axis where a quantity has no answer, explained by `notes`.
fn write_turn_plot(
    path: &Path,
    rows: &[mavguide_mav6dof::TurnRow],
    notes: &TurnNotes,
) -> Result<(), Failure> {
    use mavguide_plot::{Chart, ChartLine, ChartPanel};
    let line = |name: &str, f: &dyn Fn(&mavguide_mav6dof::TurnRow) -> f64| ChartLine {
        name: name.to_owned(),
        points: rows.iter().map(|r| (r.speed_mps, f(r))).collect(),
        markers: true,
    };
    let chart = Chart {
        title: Some("Turn capability (thesis Figure 4.2.1)".into()),
        x_title: "Speed (m/s)".into(),
        panels: vec![
            ChartPanel {
                title: "Turn rate (rad/s)".into(),
                lines: vec![
                    line("max (formula)", &|r| r.max_turn_rate_rps),
                    // 0 is the analysis's "no sustained turn": no answer, not a rate.
                    line("sustained (simulated)", &|r| {
                        if r.sustained_turn_rate_rps > 0.0 {
                            r.sustained_turn_rate_rps
                        } else {
                            f64::NAN
                        }
                    }),
                ],
                note: notes.rate.clone(),
            },
            ChartPanel {
                title: "Minimum turn radius (m)".into(),
                lines: vec![line("min radius", &|r| r.min_radius_m)],
                note: notes.radius.clone(),
            },
        ],
    };
    write_picture(path, &PictureArgs::default(), |opts, format| {
        mavguide_plot::chart(&chart, opts, format)
    })
}

/// `analyze loops` without `--json`: per loop its break point, margins and poles.
fn print_loops(r: &mavguide_mav6dof::LoopsReport) {
    let pole = |p: &mavguide_mav6dof::linear::Pole| {
        if p.im == 0.0 {
            format!("{:.3}", p.re)
        } else {
            format!("{:.3}{:+.3}i", p.re, p.im)
        }
    };
    // One of each conjugate pair (im >= 0).
    let poles = |v: &[mavguide_mav6dof::linear::Pole]| {
        v.iter()
            .filter(|p| p.im >= 0.0)
            .map(pole)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let opt = |v: Option<f64>, unit: &str, w: Option<f64>| match (v, w) {
        (Some(v), Some(w)) => format!("{v:.1} {unit} at {w:.3} rad/s"),
        _ => "infinite (no crossover)".to_owned(),
    };
    outln!(
        "loops about level trim at {:.2} m/s (conjugate pairs shown once):",
        r.speed_mps
    );
    for l in &r.loops {
        outln!(
            "{} (Figure {}): broken at {}, output {}",
            l.name.title(),
            l.figure,
            l.break_point,
            l.output
        );
        outln!(
            "  controller      {}, gain {} {}",
            l.controller,
            l.gain,
            l.gain_units
        );
        let m = &l.margins;
        outln!(
            "  gain margin     {}",
            opt(m.gain_margin_db, "dB", m.phase_crossover_rps)
        );
        outln!(
            "  phase margin    {}",
            opt(m.phase_margin_deg, "deg", m.gain_crossover_rps)
        );
        outln!("  open-loop poles   {}", poles(&l.open_loop_poles));
        outln!("  closed-loop poles {}", poles(&l.closed_loop_poles));
    }
    outln!("all four loops closed: {}", poles(&r.closed_loop_poles));
}

/// Figures 4.1.2-4.1.5: per loop, Bode diagram, root locus and its close-up.
fn write_loops_plot(
    path: &Path,
    r: &mavguide_mav6dof::LoopsReport,
    size: Option<(u32, u32)>,
) -> Result<(), Failure> {
    use mavguide_plot::{LoopView, LoopsFigure};
    let bode = |v: &[mavguide_mav6dof::linear::FrequencyPoint]| {
        v.iter()
            .map(|p| (p.omega_rps, p.magnitude_db, p.phase_deg))
            .collect()
    };
    let pts = |v: &[mavguide_mav6dof::linear::Pole]| v.iter().map(|p| (p.re, p.im)).collect();
    let figure = LoopsFigure {
        title: Some(format!(
            "Loops about level trim at {:.0} m/s (thesis Figures 4.1.2-4.1.5)",
            r.speed_mps
        )),
        loops: r
            .loops
            .iter()
            .map(|l| LoopView {
                title: format!(
                    "{} (Figure {}): L from {} to {}, gain {} {}",
                    l.name.title(),
                    l.figure,
                    l.break_point,
                    l.output,
                    l.gain,
                    l.gain_units
                ),
                open_loop: bode(&l.frequency_response),
                closed_loop: bode(&l.closed_loop_response),
                gain_margin: l.margins.phase_crossover_rps.zip(l.margins.gain_margin_db),
                phase_margin: l.margins.gain_crossover_rps.zip(l.margins.phase_margin_deg),
                open_loop_poles: pts(&l.open_loop_poles),
                closed_loop_poles: pts(&l.closed_loop_poles),
                locus: l.root_locus.branches.clone(),
            })
            .collect(),
    };
    let picture = PictureArgs {
        size: Some(size.unwrap_or((1500, 1800))),
        ..PictureArgs::default()
    };
    write_picture(path, &picture, |opts, format| {
        mavguide_plot::loops_figure(&figure, opts, format)
    })
}
