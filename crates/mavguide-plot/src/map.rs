//! Map pictures: one flight (Figure 3.4.6) and a batch (Figures 5.1.2 / 5.1.4).

use crate::axes::{axes, nice_step, AxisSpec, Frame};
use crate::scene::{
    cross, decimate, polyline, star, Anchor, Attrs, Node, Rect, Rgb, Scene, Shape, Style, Text,
};
use crate::{check_size, BatchRunView, FlightView, PlotError, PlotOptions};
use mavguide_core::Vec2;
use mavguide_sim::{Outcome, TargetTrack};
use mavguide_world::World;

const BUILDING_FILL: Rgb = Rgb(0xd6, 0xd6, 0xd6);
const WALL: Rgb = Rgb(0x1a, 0x1a, 0x1a);
const TRAJECTORY: Rgb = Rgb(0x1f, 0x4e, 0xb4);
const TARGET_FILL: Rgb = Rgb(0xf2, 0xb7, 0x05);
const TRACK: Rgb = Rgb(0x8a, 0x5a, 0x00);
const COLLISION: Rgb = Rgb(0xd6, 0x1e, 0x1e);
const REACHED: Rgb = Rgb(0x1f, 0x6f, 0xc8);
const TIMEOUT: Rgb = Rgb(0xff, 0x8c, 0x00);
/// Starts the judge found infeasible (not flown).
const INFEASIBLE: Rgb = Rgb(0x9c, 0xa3, 0xaf);
const FONT: f64 = 13.0;

/// Extent W, S, E, N of some points, with a margin of 5 % of the larger side (at least 2 m).
fn extent_of(points: impl IntoIterator<Item = Vec2>) -> (f64, f64, f64, f64) {
    let mut e = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for p in points.into_iter().filter(|p| p.is_finite()) {
        e.0 = e.0.min(p.east);
        e.1 = e.1.min(p.north);
        e.2 = e.2.max(p.east);
        e.3 = e.3.max(p.north);
    }
    if !e.0.is_finite() {
        return (-50.0, -50.0, 50.0, 50.0);
    }
    let m = (0.05 * (e.2 - e.0).max(e.3 - e.1)).max(2.0);
    (e.0 - m, e.1 - m, e.2 + m, e.3 + m)
}

fn world_points(world: &World) -> [Vec2; 2] {
    let b = world.bounds();
    [b.min, b.max]
}

/// The frame for an extent inside the picture, padded to equal aspect, with `top` pixels kept
/// for the title and key lines.
fn map_frame(size: (f64, f64), top: f64, ext: (f64, f64, f64, f64)) -> Result<Frame, PlotError> {
    let (w, h) = size;
    let (left, right, bottom) = (88.0, 28.0, 70.0);
    let px = Rect {
        x: left,
        y: top,
        w: (w - left - right).max(10.0),
        h: (h - top - bottom).max(10.0),
    };
    let (mut x0, mut y0, mut x1, mut y1) = ext;
    let (dx, dy) = (x1 - x0, y1 - y0);
    if !(dx > 0.0 && dy > 0.0 && dx.is_finite() && dy.is_finite()) {
        return Err(PlotError::InvalidZoom);
    }
    // Equal aspect: metres per pixel the same on both axes; pad the shorter range.
    let mpp = (dx / px.w).max(dy / px.h);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    x0 = cx - mpp * px.w / 2.0;
    x1 = cx + mpp * px.w / 2.0;
    y0 = cy - mpp * px.h / 2.0;
    y1 = cy + mpp * px.h / 2.0;
    Ok(Frame { px, x0, x1, y0, y1 })
}

fn extent_attr(f: &Frame) -> String {
    format!("{:.3},{:.3},{:.3},{:.3}", f.x0, f.y0, f.x1, f.y1)
}

fn zoom_or(
    opts: &PlotOptions,
    default: (f64, f64, f64, f64),
) -> Result<(f64, f64, f64, f64), PlotError> {
    match opts.zoom {
        None => Ok(default),
        Some(z) => {
            let ok = [z.0, z.1, z.2, z.3].iter().all(|v| v.is_finite()) && z.0 < z.2 && z.1 < z.3;
            if ok {
                Ok(z)
            } else {
                Err(PlotError::InvalidZoom)
            }
        }
    }
}

fn pt(f: &Frame, p: Vec2) -> (f64, f64) {
    f.pt(p.east, p.north)
}

/// Buildings, walls and (optionally) segment endpoints.
fn map_layers(world: &World, f: &Frame, show_endpoints: bool) -> Vec<Node> {
    let mut buildings = Vec::new();
    for (feature, rings) in world.footprints() {
        let subpaths: Vec<Vec<(f64, f64)>> = rings
            .iter()
            .map(|r| r.iter().map(|p| pt(f, *p)).collect())
            .collect();
        buildings.push(Node::shape(
            Attrs::class("building")
                .data("feature", feature.to_string())
                .data("rings", rings.len().to_string()),
            Shape::Path {
                subpaths,
                closed: true,
            },
            Style::fill(BUILDING_FILL).evenodd(),
        ));
    }
    let walls: Vec<Node> = world
        .obstacles()
        .iter()
        .enumerate()
        .map(|(i, o)| {
            Node::shape(
                Attrs::class("wall").data("obstacle", i.to_string()),
                polyline(vec![pt(f, o.a), pt(f, o.b)]),
                Style::stroke(WALL, 1.8),
            )
        })
        .collect();
    let mut out = vec![
        Node::group(Attrs::id("buildings"), buildings),
        Node::group(Attrs::id("walls"), walls),
    ];
    if show_endpoints {
        let mut pts: Vec<(u64, u64, Vec2)> = world
            .obstacles()
            .iter()
            .flat_map(|o| [o.a, o.b])
            .map(|p| (p.east.to_bits(), p.north.to_bits(), p))
            .collect();
        pts.sort_by_key(|a| (a.0, a.1));
        pts.dedup_by(|a, b| a.0 == b.0 && a.1 == b.1);
        let circles = pts
            .into_iter()
            .map(|(_, _, p)| {
                let (x, y) = pt(f, p);
                Node::shape(
                    Attrs::class("endpoint"),
                    Shape::Circle {
                        cx: x,
                        cy: y,
                        r: 3.0,
                    },
                    Style::fill(Rgb::WHITE).with_stroke(WALL, 1.1),
                )
            })
            .collect();
        out.push(Node::group(Attrs::id("endpoints"), circles));
    }
    out
}

fn title_node(opts: &PlotOptions, width: f64) -> Option<Node> {
    opts.title.as_ref().map(|t| {
        Node::text(
            Attrs::id("title"),
            Text::new(width / 2.0, 28.0, t.clone(), 17.0, Anchor::Middle),
        )
    })
}

fn axis_spec(f: &Frame) -> AxisSpec<'static> {
    let step = nice_step((f.x1 - f.x0).max(f.y1 - f.y0), 8.0);
    AxisSpec {
        x_title: Some("Position East (m)"),
        y_title: Some("Position North (m)"),
        x_labels: true,
        y_named: None,
        x_step: step,
        y_step: step,
        grid: false,
        font: FONT,
    }
}

/// A key line: swatches and words, left to right from `x` at baseline `y`.
fn key_line(items: Vec<(Option<Node>, String, &str)>, x: f64, y: f64) -> Vec<Node> {
    let mut out = Vec::new();
    let mut cx = x;
    for (swatch, text, class) in items {
        if let Some(mut s) = swatch {
            translate(&mut s, cx, y - 4.5);
            out.push(s);
            cx += 26.0;
        }
        let w = crate::raster::text_width(&text, FONT - 1.0);
        out.push(Node::text(
            Attrs::class(format!("key {class}")),
            Text::new(cx, y, text, FONT - 1.0, Anchor::Start),
        ));
        cx += w + 14.0;
    }
    out
}

/// Moves a swatch drawn about the origin to `(dx, dy)`.
fn translate(n: &mut Node, dx: f64, dy: f64) {
    match n {
        Node::Shape { shape, .. } => match shape {
            Shape::Circle { cx, cy, .. } => {
                *cx += dx;
                *cy += dy;
            }
            Shape::Path { subpaths, .. } => {
                for sp in subpaths {
                    for p in sp {
                        p.0 += dx;
                        p.1 += dy;
                    }
                }
            }
        },
        Node::Text { text, .. } => {
            text.x += dx;
            text.y += dy;
        }
        Node::Group { children, .. } => {
            for c in children {
                translate(c, dx, dy);
            }
        }
    }
}

fn line_swatch(c: Rgb, width: f64) -> Node {
    Node::shape(
        Attrs::class("swatch"),
        polyline(vec![(0.0, 0.0), (20.0, 0.0)]),
        Style::stroke(c, width),
    )
}

/// Where the flight started: the first sample, else the first transition.
fn start_of(flight: &FlightView) -> Option<Vec2> {
    flight
        .samples
        .first()
        .map(|s| s.position)
        .or_else(|| flight.transitions.first().map(|t| t.position))
}

/// The target's path over the flight and where it was at the end.
fn target_path(flight: &FlightView) -> (Vec<Vec2>, Vec2) {
    match flight.target {
        TargetTrack::Fixed(p) => (vec![], *p),
        TargetTrack::Track(pts) => {
            if flight.samples.is_empty() {
                let v: Vec<Vec2> = pts.iter().map(|&(_, p)| p).collect();
                let end = v.last().copied().unwrap_or_default();
                (v, end)
            } else {
                let mut v: Vec<Vec2> = flight.samples.iter().map(|s| s.target).collect();
                v.dedup();
                let end = flight.samples[flight.samples.len() - 1].target;
                (v, end)
            }
        }
    }
}

fn fmt_m(v: f64) -> String {
    format!("{v:.3}")
}

pub(crate) fn flight_scene(
    world: &World,
    flight: &FlightView,
    opts: &PlotOptions,
) -> Result<Scene, PlotError> {
    let size = check_size(opts)?;
    let start = start_of(flight);
    let (track, target_end) = target_path(flight);
    let default = extent_of(
        world_points(world)
            .into_iter()
            .chain(flight.samples.iter().map(|s| s.position))
            .chain(start)
            .chain(track.iter().copied())
            .chain([target_end])
            .chain(flight.collision.map(|c| c.position)),
    );
    let ext = zoom_or(opts, default)?;
    let top = if opts.title.is_some() { 72.0 } else { 46.0 };
    let f = map_frame(size, top, ext)?;
    let mut scene = Scene::new(opts.size_px.0, opts.size_px.1);
    let clip = scene.add_clip(f.px);

    let mut layers = map_layers(world, &f, opts.show_endpoints);
    if track.len() > 1 {
        layers.push(Node::shape(
            Attrs::id("target-track"),
            polyline(decimate(
                &track.iter().map(|p| pt(&f, *p)).collect::<Vec<_>>(),
                0.5,
            )),
            Style::stroke(TRACK, 1.2).dashed(vec![6.0, 4.0]),
        ));
    }
    let traj: Vec<(f64, f64)> = flight
        .samples
        .iter()
        .filter(|s| s.position.is_finite())
        .map(|s| pt(&f, s.position))
        .collect();
    layers.push(Node::shape(
        Attrs::id("trajectory")
            .with_class("trajectory")
            .data("samples", flight.samples.len().to_string()),
        polyline(decimate(&traj, 0.5)),
        Style::stroke(TRAJECTORY, 1.6),
    ));

    // State numbers at every transition (Figure 3.4.6), beside the path on its left.
    let mut labels = Vec::new();
    let mut placed: Vec<(f64, f64)> = Vec::new();
    for tr in flight.transitions {
        let (x, y) = pt(&f, tr.position);
        let h = tr.heading.radians();
        let (nx, ny) = (-h.cos(), -h.sin());
        let size = 15.0;
        // Beside the path on its left; pushed further out while it would cover a label
        // already placed (transitions a step or two apart).
        let mut off = 13.0;
        let (mut cx, mut cy) = (x + off * nx, y + off * ny);
        for _ in 0..4 {
            if !placed
                .iter()
                .any(|&(px, py): &(f64, f64)| (px - cx).abs() < 10.0 && (py - cy).abs() < 13.0)
            {
                break;
            }
            off += 12.0;
            (cx, cy) = (x + off * nx, y + off * ny);
        }
        placed.push((cx, cy));
        let (lx, ly) = (cx, cy + 0.36 * size);
        labels.push(Node::shape(
            Attrs::class("transition-point"),
            Shape::Circle {
                cx: x,
                cy: y,
                r: 2.2,
            },
            Style::fill(Rgb::BLACK),
        ));
        let mut t = Text::new(lx, ly, tr.to.number.to_string(), size, Anchor::Middle);
        t.halo = true;
        labels.push(Node::text(
            Attrs::class("state-label")
                .data("state", tr.to.name)
                .data("from", tr.from.map(|s| s.name).unwrap_or(""))
                .data("t", format!("{:.3}", tr.t_s))
                .data("east", fmt_m(tr.position.east))
                .data("north", fmt_m(tr.position.north)),
            t,
        ));
    }
    layers.push(Node::group(Attrs::id("transitions"), labels));

    if let Some(s) = start {
        let (x, y) = pt(&f, s);
        layers.push(Node::shape(
            Attrs::id("start")
                .with_class("start")
                .data("east", fmt_m(s.east))
                .data("north", fmt_m(s.north)),
            Shape::Circle {
                cx: x,
                cy: y,
                r: 6.0,
            },
            Style::stroke(Rgb::BLACK, 1.6),
        ));
    }
    let (tx, ty) = pt(&f, target_end);
    layers.push(Node::shape(
        Attrs::id("target")
            .with_class("target")
            .data("east", fmt_m(target_end.east))
            .data("north", fmt_m(target_end.north)),
        star(tx, ty, 10.0),
        Style::fill(TARGET_FILL).with_stroke(Rgb::BLACK, 1.1),
    ));
    if let Some(c) = flight.collision {
        let (x, y) = pt(&f, c.position);
        layers.push(Node::shape(
            Attrs::id("collision")
                .with_class("collision")
                .data("t", format!("{:.3}", c.t_s))
                .data("east", fmt_m(c.position.east))
                .data("north", fmt_m(c.position.north))
                .data("obstacle", c.obstacle.0.to_string()),
            cross(x, y, 7.0),
            Style::stroke(COLLISION, 2.6),
        ));
    }
    scene.nodes.push(Node::clipped(
        Attrs::id("plot-area").data("extent", extent_attr(&f)),
        clip,
        layers,
    ));
    scene
        .nodes
        .push(axes(&f, &axis_spec(&f), Attrs::id("axes")));
    if let Some(t) = title_node(opts, size.0) {
        scene.nodes.push(t);
    }
    // Key line: the flight, then Table 3.4.1's state numbers.
    let mut items: Vec<(Option<Node>, String, &str)> = Vec::new();
    if let Some(l) = &flight.label {
        items.push((Some(line_swatch(TRAJECTORY, 1.6)), l.clone(), "flight"));
    }
    items.push((None, "States:".into(), "state-key"));
    let mut shown: Vec<mavguide_core::StateLabel> = flight.states.to_vec();
    if shown.is_empty() {
        shown = flight.transitions.iter().map(|t| t.to).collect();
        shown.sort_by_key(|s| s.number);
        shown.dedup();
    }
    for st in shown {
        items.push((None, format!("{} {}", st.number, st.name), "state-key"));
    }
    scene.nodes.push(Node::group(
        Attrs::id("key"),
        key_line(items, f.px.x, top - 12.0),
    ));
    Ok(scene)
}

fn outcome_style(o: Outcome) -> (Rgb, f64, &'static str) {
    match o {
        Outcome::Reached => (REACHED, 1.0, "reached"),
        Outcome::Collided => (COLLISION, 1.4, "collided"),
        Outcome::Timeout => (TIMEOUT, 1.2, "timeout"),
        Outcome::Infeasible => (INFEASIBLE, 1.0, "infeasible"),
    }
}

pub(crate) fn batch_scene(
    world: &World,
    runs: &[BatchRunView],
    opts: &PlotOptions,
) -> Result<Scene, PlotError> {
    let size = check_size(opts)?;
    let default = extent_of(
        world_points(world).into_iter().chain(
            runs.iter()
                .flat_map(|r| r.path.iter().copied().chain([r.start, r.target])),
        ),
    );
    let ext = zoom_or(opts, default)?;
    let top = if opts.title.is_some() { 72.0 } else { 46.0 };
    let f = map_frame(size, top, ext)?;
    let mut scene = Scene::new(opts.size_px.0, opts.size_px.1);
    let clip = scene.add_clip(f.px);
    let mut layers = map_layers(world, &f, opts.show_endpoints);

    let mut paths = Vec::new();
    let mut xs = Vec::new();
    let mut starts = Vec::new();
    // Reached runs first, failures over them.
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.sort_by_key(|&i| match runs[i].outcome {
        Outcome::Infeasible => 0,
        Outcome::Reached => 1,
        Outcome::Timeout => 2,
        Outcome::Collided => 3,
    });
    for &i in &order {
        let r = &runs[i];
        let (c, w, name) = outcome_style(r.outcome);
        let pts: Vec<(f64, f64)> = r
            .path
            .iter()
            .filter(|p| p.is_finite())
            .map(|p| pt(&f, *p))
            .collect();
        paths.push(Node::shape(
            Attrs::class(format!("run {name}"))
                .data("run", i.to_string())
                .data("outcome", name),
            polyline(decimate(&pts, 0.5)),
            Style::stroke(c, w),
        ));
        let hit = match (r.outcome, r.collision) {
            (_, Some(p)) => Some(p),
            (Outcome::Collided, None) => r.path.last().copied(),
            _ => None,
        };
        if let Some(p) = hit {
            let (x, y) = pt(&f, p);
            xs.push(Node::shape(
                Attrs::class("collision")
                    .data("run", i.to_string())
                    .data("east", fmt_m(p.east))
                    .data("north", fmt_m(p.north)),
                cross(x, y, 6.0),
                Style::stroke(COLLISION, 2.4),
            ));
        }
    }
    for (i, r) in runs.iter().enumerate() {
        let (x, y) = pt(&f, r.start);
        let infeasible = r.outcome == Outcome::Infeasible;
        starts.push(Node::shape(
            Attrs::class(if infeasible {
                "start infeasible"
            } else {
                "start"
            })
            .data("run", i.to_string())
            .data("east", fmt_m(r.start.east))
            .data("north", fmt_m(r.start.north)),
            star(x, y, 6.0),
            Style::fill(if infeasible { INFEASIBLE } else { Rgb::BLACK }),
        ));
    }
    layers.push(Node::group(Attrs::id("runs"), paths));
    layers.push(Node::group(Attrs::id("starts"), starts));
    layers.push(Node::group(Attrs::id("collisions"), xs));
    scene.nodes.push(Node::clipped(
        Attrs::id("plot-area").data("extent", extent_attr(&f)),
        clip,
        layers,
    ));
    scene
        .nodes
        .push(axes(&f, &axis_spec(&f), Attrs::id("axes")));
    if let Some(t) = title_node(opts, size.0) {
        scene.nodes.push(t);
    }
    let count = |o: Outcome| runs.iter().filter(|r| r.outcome == o).count();
    let mut items = vec![
        (
            Some(line_swatch(REACHED, 2.0)),
            format!("reached ({})", count(Outcome::Reached)),
            "reached",
        ),
        (
            Some(Node::group(
                Attrs::default(),
                vec![
                    line_swatch(COLLISION, 2.0),
                    Node::shape(
                        Attrs::class("swatch"),
                        cross(10.0, 0.0, 4.5),
                        Style::stroke(COLLISION, 2.2),
                    ),
                ],
            )),
            format!("collided ({})", count(Outcome::Collided)),
            "collided",
        ),
        (
            Some(line_swatch(TIMEOUT, 2.0)),
            format!("timeout ({})", count(Outcome::Timeout)),
            "timeout",
        ),
        (
            Some(Node::shape(
                Attrs::class("swatch"),
                star(10.0, 0.0, 6.0),
                Style::fill(Rgb::BLACK),
            )),
            "start".to_string(),
            "start",
        ),
    ];
    let infeasible = count(Outcome::Infeasible);
    if infeasible > 0 {
        items.push((
            Some(Node::shape(
                Attrs::class("swatch"),
                star(10.0, 0.0, 6.0),
                Style::fill(INFEASIBLE),
            )),
            format!("infeasible start, not flown ({infeasible})"),
            "infeasible",
        ));
    }
    scene.nodes.push(Node::group(
        Attrs::id("legend").data("runs", runs.len().to_string()),
        key_line(items, f.px.x, top - 12.0),
    ));
    Ok(scene)
}
