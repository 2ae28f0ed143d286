//! Stacked time panels of one flight, sharing the time axis.

use crate::axes::{axes, grid, nice_step, AxisSpec, Frame};
use crate::scene::{decimate, polyline, Anchor, Attrs, Node, Rect, Rgb, Scene, Shape, Style, Text};
use crate::{check_size, FlightView, PlotError, PlotOptions};
use mavguide_core::State;
use mavguide_sim::Sample;
use mavguide_world::World;

const FONT: f64 = 12.0;
const MAIN: Rgb = Rgb(0x1f, 0x4e, 0xb4);
const SECOND: Rgb = Rgb(0xd6, 0x5f, 0x00);

/// One series: points `(t, value)`, `None` breaks the line.
struct Series {
    name: String,
    color: Rgb,
    width: f64,
    points: Vec<(f64, Option<f64>)>,
    /// Break the line where the value jumps by more than this (heading wrap-around).
    wrap_break: Option<f64>,
    /// Draw as a step plot (the state).
    step: bool,
}

struct Panel {
    id: String,
    title: String,
    series: Vec<Series>,
    /// Fixed y range.
    y_range: Option<(f64, f64)>,
    y_step: Option<f64>,
    named: Option<Vec<(f64, String)>>,
}

fn col(samples: &[Sample], f: impl Fn(&Sample) -> Option<f64>) -> Vec<(f64, Option<f64>)> {
    samples
        .iter()
        .map(|s| (s.t_s, f(s).filter(|v| v.is_finite())))
        .collect()
}

fn series(name: &str, color: Rgb, points: Vec<(f64, Option<f64>)>) -> Series {
    Series {
        name: name.to_owned(),
        color,
        width: 1.4,
        points,
        wrap_break: None,
        step: false,
    }
}

/// Panel id, title, series name, and how to read the value.
type TelemetryPanel = (
    &'static str,
    &'static str,
    &'static str,
    fn(&Sample) -> Option<f64>,
);

fn panels(flight: &FlightView, world: Option<&World>) -> Vec<Panel> {
    let s = flight.samples;
    let mut out = Vec::new();
    let mut heading = series("heading", MAIN, col(s, |x| Some(x.heading.degrees())));
    heading.wrap_break = Some(180.0);
    let mut commanded = series(
        "commanded",
        SECOND,
        col(s, |x| x.heading_cmd.map(|h| h.degrees())),
    );
    commanded.wrap_break = Some(180.0);
    let mut heading_series = vec![heading];
    let title: String = if s.iter().any(|x| x.heading_cmd.is_some()) {
        heading_series.insert(0, commanded);
        "Heading (deg): commanded, actual".into()
    } else {
        "Heading (deg)".into()
    };
    out.push(Panel {
        id: "panel-heading".into(),
        title,
        series: heading_series,
        y_range: Some((-180.0, 180.0)),
        y_step: Some(90.0),
        named: None,
    });
    out.push(Panel {
        id: "panel-yaw-rate".into(),
        title: "Yaw rate (rad/s): commanded, actual".into(),
        series: vec![
            series("commanded", SECOND, col(s, |x| Some(x.yaw_rate_cmd.rps()))),
            series("actual", MAIN, col(s, |x| Some(x.yaw_rate.rps()))),
        ],
        y_range: None,
        y_step: None,
        named: None,
    });
    let mut state = series("state", MAIN, col(s, |x| Some(f64::from(x.state.number))));
    state.step = true;
    out.push(Panel {
        id: "panel-state".into(),
        title: "State".into(),
        series: vec![state],
        y_range: Some((-0.5, 4.5)),
        y_step: Some(1.0),
        named: Some(
            [
                State::Straight,
                State::TargetHold,
                State::MaxTurn,
                State::HoldAlongObs,
                State::HeadToCorner,
            ]
            .iter()
            .map(|st| (st.number() as f64, format!("{} {}", st.number(), st.name())))
            .collect(),
        ),
    });
    if let Some(w) = world {
        out.push(Panel {
            id: "panel-clearance".into(),
            title: "Clearance to the nearest wall (m)".into(),
            series: vec![series(
                "clearance",
                MAIN,
                col(s, |x| w.nearest_wall(x.position).map(|(_, d)| d)),
            )],
            y_range: None,
            y_step: None,
            named: None,
        });
    }
    let telemetry: [TelemetryPanel; 3] = [
        ("panel-altitude", "Altitude (m)", "altitude", |x| {
            x.telemetry.altitude_m
        }),
        ("panel-airspeed", "Airspeed (m/s)", "airspeed", |x| {
            x.telemetry.airspeed_mps
        }),
        ("panel-bank", "Bank (deg)", "bank", |x| {
            x.telemetry.bank_rad.map(f64::to_degrees)
        }),
    ];
    for (id, title, name, get) in telemetry {
        let pts = col(s, get);
        if pts.iter().any(|(_, v)| v.is_some()) {
            out.push(Panel {
                id: id.into(),
                title: title.into(),
                series: vec![series(name, MAIN, pts)],
                y_range: None,
                y_step: None,
                named: None,
            });
        }
    }
    out
}

fn auto_range(p: &Panel) -> (f64, f64, f64) {
    if let Some((lo, hi)) = p.y_range {
        return (lo, hi, p.y_step.unwrap_or_else(|| nice_step(hi - lo, 4.0)));
    }
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in &p.series {
        for v in s.points.iter().filter_map(|(_, v)| *v) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return (-1.0, 1.0, 0.5);
    }
    if hi - lo < 1e-9 {
        let d = (lo.abs() * 0.1).max(0.5);
        lo -= d;
        hi += d;
    }
    let pad = 0.08 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    (lo, hi, nice_step(hi - lo, 4.0))
}

/// Pixel polylines of a series (split where the value is absent or wraps).
fn lines(f: &Frame, s: &Series) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut last: Option<f64> = None;
    for &(t, v) in &s.points {
        match v {
            None => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
                last = None;
            }
            Some(v) => {
                if let (Some(lv), Some(b)) = (last, s.wrap_break) {
                    if (v - lv).abs() > b && !cur.is_empty() {
                        out.push(std::mem::take(&mut cur));
                    }
                }
                if s.step {
                    if let Some(lv) = last {
                        if lv != v {
                            cur.push(f.pt(t, lv));
                        }
                    }
                }
                cur.push(f.pt(t, v));
                last = Some(v);
            }
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out.into_iter()
        .map(|l| if s.step { l } else { decimate(&l, 0.5) })
        .collect()
}

pub(crate) fn scene(
    flight: &FlightView,
    world: Option<&World>,
    opts: &PlotOptions,
) -> Result<Scene, PlotError> {
    if flight.samples.is_empty() {
        return Err(PlotError::NoSamples);
    }
    let panels = panels(flight, world);
    let t0 = flight.samples[0].t_s;
    let t1 = flight.samples[flight.samples.len() - 1].t_s;
    let title = opts.title.clone().or_else(|| flight.label.clone());
    stacked(&panels, (t0, t1), "Time (s)", title, opts)
}

/// A picture of stacked panels sharing one x axis (`chart`): each panel one or more named lines.
#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    /// The picture's title.
    pub title: Option<String>,
    /// The shared x axis's title, e.g. `Speed (m/s)`.
    pub x_title: String,
    /// Panels, top to bottom.
    pub panels: Vec<ChartPanel>,
}

/// One panel of a [`Chart`].
#[derive(Clone, Debug, PartialEq)]
pub struct ChartPanel {
    /// Title above the panel (with units).
    pub title: String,
    /// Its lines; a legend names them when there are several.
    pub lines: Vec<ChartLine>,
}

/// One line of a [`ChartPanel`]: points `(x, y)` in increasing x.
#[derive(Clone, Debug, PartialEq)]
pub struct ChartLine {
    /// Legend name (also the SVG class `series NAME`).
    pub name: String,
    /// The points; a non-finite y breaks the line.
    pub points: Vec<(f64, f64)>,
}

const PALETTE: [Rgb; 3] = [MAIN, SECOND, Rgb(0x2a, 0x9d, 0x3f)];

pub(crate) fn chart_scene(chart: &Chart, opts: &PlotOptions) -> Result<Scene, PlotError> {
    let xs = chart
        .panels
        .iter()
        .flat_map(|p| p.lines.iter())
        .flat_map(|l| l.points.iter().map(|&(x, _)| x))
        .filter(|x| x.is_finite());
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    });
    if !x0.is_finite() {
        return Err(PlotError::NoSamples);
    }
    let panels: Vec<Panel> = chart
        .panels
        .iter()
        .enumerate()
        .map(|(i, p)| Panel {
            id: format!("panel-{i}"),
            title: p.title.clone(),
            series: p
                .lines
                .iter()
                .enumerate()
                .map(|(k, l)| {
                    series(
                        &l.name,
                        PALETTE[k % PALETTE.len()],
                        l.points
                            .iter()
                            .map(|&(x, y)| (x, Some(y).filter(|v| v.is_finite())))
                            .collect(),
                    )
                })
                .collect(),
            y_range: None,
            y_step: None,
            named: None,
        })
        .collect();
    let title = opts.title.clone().or_else(|| chart.title.clone());
    stacked(&panels, (x0, x1), &chart.x_title, title, opts)
}

fn stacked(
    panels: &[Panel],
    (t0, mut t1): (f64, f64),
    x_title: &str,
    title: Option<String>,
    opts: &PlotOptions,
) -> Result<Scene, PlotError> {
    let (w, h) = check_size(opts)?;
    if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
        t1 = t0 + 1.0;
    }
    let (left, right, bottom) = (140.0, 24.0, 56.0);
    let top = if title.is_some() { 44.0 } else { 10.0 };
    let gap = 26.0; // room for each panel's title
    let n = panels.len() as f64;
    let ph = ((h - top - bottom - gap * n) / n).max(20.0);
    let mut scene = Scene::new(opts.size_px.0, opts.size_px.1);
    let x_step = nice_step(t1 - t0, 10.0);
    for (i, p) in panels.iter().enumerate() {
        let y = top + gap * (i as f64 + 1.0) + ph * i as f64;
        let (y0, y1, y_step) = auto_range(p);
        let f = Frame {
            px: Rect {
                x: left,
                y,
                w: (w - left - right).max(20.0),
                h: ph,
            },
            x0: t0,
            x1: t1,
            y0,
            y1,
        };
        let last = i + 1 == panels.len();
        let spec = AxisSpec {
            x_title: last.then_some(x_title),
            y_title: None,
            x_labels: last,
            y_named: p.named.as_deref(),
            x_step,
            y_step,
            grid: true,
            font: FONT,
        };
        let clip = scene.add_clip(f.px);
        let mut data = vec![grid(&f, &spec)];
        for s in &p.series {
            data.push(Node::shape(
                Attrs::class(format!("series {}", s.name)).data("series", &s.name),
                Shape::Path {
                    subpaths: lines(&f, s),
                    closed: false,
                },
                Style::stroke(s.color, s.width),
            ));
        }
        let mut children = vec![
            Node::clipped(Attrs::class("data"), clip, data),
            axes(&f, &spec, Attrs::class("axes")),
            Node::text(
                Attrs::class("panel-title"),
                Text::new(left, y - 8.0, &p.title, FONT + 1.0, Anchor::Start),
            ),
        ];
        if p.series.len() > 1 {
            // A small legend at the panel's top right.
            let mut x = left + f.px.w;
            for s in p.series.iter().rev() {
                let tw = crate::raster::text_width(&s.name, FONT);
                x -= tw;
                children.push(Node::text(
                    Attrs::class("legend"),
                    Text::new(x, y - 8.0, &s.name, FONT, Anchor::Start),
                ));
                x -= 26.0;
                children.push(Node::shape(
                    Attrs::class("swatch"),
                    polyline(vec![(x, y - 12.0), (x + 20.0, y - 12.0)]),
                    Style::stroke(s.color, 2.0),
                ));
                x -= 14.0;
            }
        }
        scene
            .nodes
            .push(Node::group(Attrs::id(&p.id).with_class("panel"), children));
    }
    if let Some(t) = title {
        scene.nodes.push(Node::text(
            Attrs::id("title"),
            Text::new(w / 2.0, 28.0, t, 17.0, Anchor::Middle),
        ));
    }
    Ok(scene)
}
