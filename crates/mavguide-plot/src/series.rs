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
    /// Mark every point: a dot where it has a value, a hollow circle on the x axis where not.
    markers: bool,
}

struct Panel {
    id: String,
    title: String,
    series: Vec<Series>,
    /// Fixed y range.
    y_range: Option<(f64, f64)>,
    y_step: Option<f64>,
    named: Option<Vec<(f64, String)>>,
    /// The least span of an automatic y range, so that a flat line is seen as flat.
    min_span: f64,
    /// A caption line under the title, after a hollow circle: what the points without a value
    /// mean.
    note: Option<String>,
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
        markers: false,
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
    let mut commanded = series(
        "commanded",
        SECOND,
        col(s, |x| x.heading_cmd.map(|h| h.degrees())),
    );
    let (y_range, y_step, named) = heading_axis(&mut heading, &mut commanded);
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
        y_range: Some(y_range),
        y_step: Some(y_step),
        named,
        min_span: HEADING_MIN_SPAN_DEG,
        note: None,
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
        min_span: 0.2,
        note: None,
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
        min_span: 0.0,
        note: None,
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
            min_span: 2.0,
            note: None,
        });
    }
    let telemetry: [(TelemetryPanel, f64); 3] = [
        (
            ("panel-altitude", "Altitude (m)", "altitude", |x| {
                x.telemetry.altitude_m
            }),
            2.0,
        ),
        (
            ("panel-airspeed", "Airspeed (m/s)", "airspeed", |x| {
                x.telemetry.airspeed_mps
            }),
            1.0,
        ),
        (
            ("panel-bank", "Bank (deg)", "bank", |x| {
                x.telemetry.bank_rad.map(f64::to_degrees)
            }),
            10.0,
        ),
    ];
    for ((id, title, name, get), min_span) in telemetry {
        let pts = col(s, get);
        if pts.iter().any(|(_, v)| v.is_some()) {
            out.push(Panel {
                id: id.into(),
                title: title.into(),
                series: vec![series(name, MAIN, pts)],
                y_range: None,
                y_step: None,
                named: None,
                min_span,
                note: None,
            });
        }
    }
    out
}

/// The heading panel's y axis never spans less than this, degrees.
const HEADING_MIN_SPAN_DEG: f64 = 20.0;

/// `deg` wrapped into (-180, 180].
fn wrap_deg(deg: f64) -> f64 {
    let w = deg - 360.0 * (deg / 360.0).round();
    if w <= -180.0 {
        w + 360.0
    } else {
        w
    }
}

/// The heading panel's axis, from the data: the headings (in (-180, 180]) are unwrapped into
/// one continuous line, the commanded heading onto the branch of the actual one, and the axis
/// spans what they cover (padded, at least [`HEADING_MIN_SPAN_DEG`]), ticks at degree-friendly
/// steps labelled as headings (a tick at 190 reads -170). A flight whose headings cover a whole
/// turn or more keeps the fixed -180..180 axis, its lines broken where they wrap. Returns the
/// range, the tick step and the labelled ticks.
#[allow(clippy::type_complexity)]
fn heading_axis(
    heading: &mut Series,
    commanded: &mut Series,
) -> ((f64, f64), f64, Option<Vec<(f64, String)>>) {
    let wrapped = (heading.points.clone(), commanded.points.clone());
    let mut last: Option<f64> = None;
    for (_, v) in heading.points.iter_mut() {
        if let Some(x) = v {
            let u = match last {
                Some(l) => l + wrap_deg(*x - l),
                None => *x,
            };
            *x = u;
            last = Some(u);
        }
    }
    let mut last_cmd: Option<f64> = None;
    for (k, (_, v)) in commanded.points.iter_mut().enumerate() {
        if let Some(x) = v {
            let reference = heading
                .points
                .get(k)
                .and_then(|&(_, h)| h)
                .or(last_cmd)
                .or(last);
            let u = match reference {
                Some(r) => r + wrap_deg(*x - r),
                None => *x,
            };
            *x = u;
            last_cmd = Some(u);
        }
    }
    let values = || {
        heading
            .points
            .iter()
            .chain(&commanded.points)
            .filter_map(|&(_, v)| v)
    };
    let (lo, hi) = values().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let mut fixed = || {
        (heading.points, commanded.points) = wrapped.clone();
        heading.wrap_break = Some(180.0);
        commanded.wrap_break = Some(180.0);
        ((-180.0, 180.0), 90.0, None)
    };
    if !(lo.is_finite() && hi.is_finite()) {
        return fixed();
    }
    // The middle of the range within (-180, 180].
    let shift = 360.0 * (0.5 * (lo + hi) / 360.0).round();
    let (mut lo, mut hi) = (lo - shift, hi - shift);
    if hi - lo < HEADING_MIN_SPAN_DEG {
        let mid = 0.5 * (lo + hi);
        (lo, hi) = (
            mid - 0.5 * HEADING_MIN_SPAN_DEG,
            mid + 0.5 * HEADING_MIN_SPAN_DEG,
        );
    }
    let pad = 0.08 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    if hi - lo > 360.0 {
        return fixed();
    }
    for s in [&mut *heading, &mut *commanded] {
        for (_, v) in s.points.iter_mut() {
            if let Some(x) = v {
                *x -= shift;
            }
        }
    }
    let step = [1.0, 2.0, 5.0, 10.0, 15.0, 30.0, 45.0, 90.0]
        .into_iter()
        .find(|&st| (hi - lo) / st <= 6.0)
        .unwrap_or(90.0);
    let named = crate::axes::ticks(lo, hi, step)
        .into_iter()
        .map(|v| (v, crate::axes::tick_label(wrap_deg(v), step)))
        .collect();
    ((lo, hi), step, Some(named))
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
    if hi - lo < p.min_span {
        let mid = 0.5 * (lo + hi);
        (lo, hi) = (mid - 0.5 * p.min_span, mid + 0.5 * p.min_span);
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
    /// A caption line under the title, after a hollow circle (`text.note`): what the marked
    /// points without an answer mean, e.g. why there is none.
    pub note: Option<String>,
}

/// One line of a [`ChartPanel`]: points `(x, y)` in increasing x.
#[derive(Clone, Debug, PartialEq)]
pub struct ChartLine {
    /// Legend name (also the SVG class `series NAME`).
    pub name: String,
    /// The points; a non-finite y breaks the line (a sample with no answer).
    pub points: Vec<(f64, f64)>,
    /// Mark every point (computed samples, not a continuous curve): a dot (`circle.sample`)
    /// where y is finite, a hollow circle on the x axis (`circle.no-answer`) where it is not.
    pub markers: bool,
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
                    let mut s = series(
                        &l.name,
                        PALETTE[k % PALETTE.len()],
                        l.points
                            .iter()
                            .map(|&(x, y)| (x, Some(y).filter(|v| v.is_finite())))
                            .collect(),
                    );
                    s.markers = l.markers;
                    s
                })
                .collect(),
            y_range: None,
            y_step: None,
            named: None,
            min_span: 0.0,
            note: p.note.clone(),
        })
        .collect();
    let title = opts.title.clone().or_else(|| chart.title.clone());
    stacked(&panels, (x0, x1), &chart.x_title, title, opts)
}

const MARKER_R: f64 = 3.2;

/// A hollow circle: a sample without an answer.
fn no_answer_marker(attrs: Attrs, cx: f64, cy: f64, c: Rgb) -> Node {
    Node::shape(
        attrs,
        Shape::Circle {
            cx,
            cy,
            r: MARKER_R,
        },
        Style::fill(Rgb::WHITE).with_stroke(c, 1.4),
    )
}

/// A series' points as marks: a dot at each value, a hollow circle on the x axis (the frame's
/// bottom) where there is none.
fn markers(f: &Frame, s: &Series) -> Vec<Node> {
    let bottom = f.px.y + f.px.h;
    s.points
        .iter()
        .filter(|(x, _)| x.is_finite())
        .map(|&(x, v)| {
            let attrs = |class: &str| {
                Attrs::class(class)
                    .data("series", &s.name)
                    .data("x", format!("{x}"))
            };
            match v {
                Some(v) => Node::shape(
                    attrs("sample").data("y", format!("{v}")),
                    Shape::Circle {
                        cx: f.x(x),
                        cy: f.y(v).clamp(f.px.y, bottom),
                        r: MARKER_R,
                    },
                    Style::fill(s.color),
                ),
                None => no_answer_marker(attrs("no-answer"), f.x(x), bottom, s.color),
            }
        })
        .collect()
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
    // Room above each panel for its title, and its note's line if it has one.
    let note_h = 17.0;
    let gap = |p: &Panel| 26.0 + if p.note.is_some() { note_h } else { 0.0 };
    let n = panels.len() as f64;
    let gaps: f64 = panels.iter().map(gap).sum();
    let ph = ((h - top - bottom - gaps) / n).max(20.0);
    let mut scene = Scene::new(opts.size_px.0, opts.size_px.1);
    let x_step = nice_step(t1 - t0, 10.0);
    let mut y = top;
    for (i, p) in panels.iter().enumerate() {
        y += gap(p);
        // The title's baseline; the note's is under it.
        let ty = y - 8.0 - if p.note.is_some() { note_h } else { 0.0 };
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
                Text::new(left, ty, &p.title, FONT + 1.0, Anchor::Start),
            ),
        ];
        if p.series.iter().any(|s| s.markers) {
            // Over the frame, unclipped: the hollow circles sit on the x axis.
            children.push(Node::group(
                Attrs::class("markers"),
                p.series
                    .iter()
                    .filter(|s| s.markers)
                    .flat_map(|s| markers(&f, s))
                    .collect(),
            ));
        }
        if let Some(note) = &p.note {
            let ny = y - 8.0;
            // In the colour of the (first) line with no-answer samples.
            let colour = p
                .series
                .iter()
                .find(|s| s.markers && s.points.iter().any(|(_, v)| v.is_none()))
                .map_or(Rgb::BLACK, |s| s.color);
            children.push(no_answer_marker(
                Attrs::class("swatch"),
                left + 5.0,
                ny - 4.0,
                colour,
            ));
            children.push(Node::text(
                Attrs::class("note"),
                Text::new(left + 15.0, ny, note, FONT, Anchor::Start),
            ));
        }
        if p.series.len() > 1 {
            // A small legend at the panel's top right.
            let mut x = left + f.px.w;
            for s in p.series.iter().rev() {
                let tw = crate::raster::text_width(&s.name, FONT);
                x -= tw;
                children.push(Node::text(
                    Attrs::class("legend"),
                    Text::new(x, ty, &s.name, FONT, Anchor::Start),
                ));
                x -= 26.0;
                children.push(Node::shape(
                    Attrs::class("swatch"),
                    polyline(vec![(x, ty - 4.0), (x + 20.0, ty - 4.0)]),
                    Style::stroke(s.color, 2.0),
                ));
                if s.markers {
                    children.push(Node::shape(
                        Attrs::class("swatch"),
                        Shape::Circle {
                            cx: x + 10.0,
                            cy: ty - 4.0,
                            r: MARKER_R,
                        },
                        Style::fill(s.color),
                    ));
                }
                x -= 14.0;
            }
        }
        scene
            .nodes
            .push(Node::group(Attrs::id(&p.id).with_class("panel"), children));
        y += ph;
    }
    if let Some(t) = title {
        scene.nodes.push(Node::text(
            Attrs::id("title"),
            Text::new(w / 2.0, 28.0, t, 17.0, Anchor::Middle),
        ));
    }
    Ok(scene)
}
