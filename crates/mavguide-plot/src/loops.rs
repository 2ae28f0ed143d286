//! Loop analyses (thesis Figures 4.1.2–4.1.5): per loop, a row of a Bode diagram (magnitude
//! over phase against log frequency, the open loop dashed, the closed loop solid, the margins
//! marked), its root locus (open-loop poles as x, closed-loop poles at the chosen gains as
//! stars) and a close-up of the locus about the origin. The locus panel's extent holds the
//! poles the loop moves (all of them if it moves none): poles that stay put, like the short
//! period under the speed loop, would squeeze the rest into a corner.

use crate::axes::{axes, grid, nice_step, AxisSpec, Frame};
use crate::scene::{cross, star, Anchor, Attrs, Node, Rect, Rgb, Scene, Shape, Style, Text};
use crate::{check_size, PlotError, PlotOptions};

const FONT: f64 = 12.0;
const OPEN: Rgb = Rgb(0x1f, 0x4e, 0xb4);
const CLOSED: Rgb = Rgb(0xd6, 0x5f, 0x00);
const MARGIN: Rgb = Rgb(0x2a, 0x9d, 0x3f);
const REFERENCE: Rgb = Rgb(0x80, 0x80, 0x80);
const BRANCH: Rgb = Rgb(0x6b, 0x7a, 0x99);
const POLE: Rgb = Rgb(0x10, 0x10, 0x10);

/// The loops to draw, one row each.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopsFigure {
    /// The picture's title.
    pub title: Option<String>,
    /// The rows, top to bottom.
    pub loops: Vec<LoopView>,
}

/// One loop: its frequency responses, margins and root locus.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopView {
    /// Row title, e.g. `Flight-path angle (Figure 4.1.2)`.
    pub title: String,
    /// The loop transfer function L(iω): (ω rad/s, magnitude dB, phase deg), increasing ω.
    pub open_loop: Vec<(f64, f64, f64)>,
    /// The closed loop L/(1 + L), the same way.
    pub closed_loop: Vec<(f64, f64, f64)>,
    /// Gain margin: (phase-crossover frequency rad/s, margin dB), if there is one.
    pub gain_margin: Option<(f64, f64)>,
    /// Phase margin: (gain-crossover frequency rad/s, margin deg), if there is one.
    pub phase_margin: Option<(f64, f64)>,
    /// Open-loop poles (re, im): drawn as x.
    pub open_loop_poles: Vec<(f64, f64)>,
    /// Closed-loop poles at the chosen gains: drawn as stars.
    pub closed_loop_poles: Vec<(f64, f64)>,
    /// Root-locus branches, each a polyline of (re, im).
    pub locus: Vec<Vec<(f64, f64)>>,
}

/// Half-width of the close-up about the origin, 1/s (the thesis's close-ups span ±1).
const CLOSEUP: f64 = 1.0;

fn log_frame(px: Rect, w0: f64, w1: f64, y0: f64, y1: f64) -> Frame {
    Frame {
        px,
        x0: w0.log10(),
        x1: w1.log10(),
        y0,
        y1,
    }
}

/// A y range and tick step holding `values` (and `must`), padded.
fn range(
    values: impl Iterator<Item = f64>,
    must: &[f64],
    step_of: fn(f64) -> f64,
) -> (f64, f64, f64) {
    let (mut lo, mut hi) = values
        .chain(must.iter().copied())
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    if hi - lo < 1e-9 {
        lo -= 1.0;
        hi += 1.0;
    }
    let step = step_of(hi - lo);
    ((lo / step).floor() * step, (hi / step).ceil() * step, step)
}

fn db_step(r: f64) -> f64 {
    let s = nice_step(r, 5.0);
    if s < 10.0 {
        s
    } else {
        (s / 10.0).ceil() * 10.0
    }
}

fn phase_step(r: f64) -> f64 {
    if r > 540.0 {
        180.0
    } else if r > 270.0 {
        90.0
    } else {
        45.0
    }
}

/// Decade labels under a log-frequency frame.
fn decade_labels(f: &Frame) -> Vec<Node> {
    let mut out = Vec::new();
    let (a, b) = (f.x0.ceil() as i32, f.x1.floor() as i32);
    for k in a..=b {
        let label = if k >= 0 {
            format!("{}", 10f64.powi(k))
        } else {
            format!("{:.*}", (-k) as usize, 10f64.powi(k))
        };
        out.push(Node::text(
            Attrs::class("tick-label x"),
            Text::new(
                f.x(f64::from(k)),
                f.px.y + f.px.h + FONT + 5.0,
                label,
                FONT,
                Anchor::Middle,
            ),
        ));
    }
    out
}

fn series_path(f: &Frame, pts: &[(f64, f64)]) -> Shape {
    Shape::Path {
        subpaths: vec![pts
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|&(x, y)| f.pt(x, y))
            .collect()],
        closed: false,
    }
}

fn log_spec(y_step: f64) -> AxisSpec<'static> {
    // The decades are labelled by `decade_labels`.
    AxisSpec {
        x_title: None,
        y_title: None,
        x_labels: false,
        y_named: None,
        x_step: 1.0,
        y_step,
        grid: true,
        font: FONT,
    }
}

/// The open loop's phase at `w`, interpolated in log ω.
fn phase_at(pts: &[(f64, f64, f64)], w: f64) -> Option<f64> {
    let i = pts.windows(2).position(|p| p[0].0 <= w && w <= p[1].0)?;
    let (a, b) = (pts[i], pts[i + 1]);
    let t = (w.ln() - a.0.ln()) / (b.0.ln() - a.0.ln());
    Some(a.2 + t * (b.2 - a.2))
}

fn label(x: f64, y: f64, text: impl Into<String>, anchor: Anchor, class: &str) -> Node {
    let mut t = Text::new(x, y, text, FONT, anchor);
    t.halo = true;
    Node::text(Attrs::class(class.to_owned()), t)
}

/// One Bode panel (magnitude or phase).
#[allow(clippy::too_many_arguments)]
fn bode_panel(
    scene: &mut Scene,
    id: String,
    px: Rect,
    title: &str,
    view: &LoopView,
    pick: fn(&(f64, f64, f64)) -> f64,
    phase: bool,
    x_title: bool,
) -> Node {
    let all = view.open_loop.iter().chain(&view.closed_loop);
    let w0 = all.clone().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let w1 = all.clone().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    let (w0, w1) = if w0.is_finite() && w1 > w0 {
        (w0, w1)
    } else {
        (1e-2, 1e2)
    };
    let reference = if phase { -180.0 } else { 0.0 };
    let (y0, y1, y_step) = range(
        all.map(pick),
        &[reference],
        if phase { phase_step } else { db_step },
    );
    let f = log_frame(px, w0, w1, y0, y1);
    let sp = log_spec(y_step);
    let clip = scene.add_clip(f.px);
    let mut data = vec![grid(&f, &sp)];
    data.push(Node::shape(
        Attrs::class("reference"),
        series_path(&f, &[(f.x0, reference), (f.x1, reference)]),
        Style::stroke(REFERENCE, 1.0).dashed(vec![2.0, 3.0]),
    ));
    for (name, pts, color, dash) in [
        ("open-loop", &view.open_loop, OPEN, Some(vec![6.0, 4.0])),
        ("closed-loop", &view.closed_loop, CLOSED, None),
    ] {
        let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.0.log10(), pick(p))).collect();
        let mut style = Style::stroke(color, 1.6);
        if let Some(d) = dash {
            style = style.dashed(d);
        }
        data.push(Node::shape(
            Attrs::class(format!("series {name}")).data("series", name),
            series_path(&f, &line),
            style,
        ));
    }
    // The margin: a vertical bar from the reference to the open loop's curve at its crossover.
    // (ω, from, to, label, class).
    let marked = if phase {
        view.phase_margin.and_then(|(w, m)| {
            let y = phase_at(&view.open_loop, w)?;
            Some((
                w,
                y - m,
                y,
                format!("PM {m:.1}° at {}", freq(w)),
                "margin phase",
            ))
        })
    } else {
        view.gain_margin.map(|(w, m)| {
            (
                w,
                0.0,
                -m,
                format!("GM {m:.1} dB at {}", freq(w)),
                "margin gain",
            )
        })
    };
    let mut labels = Vec::new();
    if let Some((w, from, y, text, class)) = marked {
        let x = w.log10();
        data.push(Node::shape(
            Attrs::class(class.to_owned()).data("omega", format!("{w:.4}")),
            series_path(&f, &[(x, from), (x, y)]),
            Style::stroke(MARGIN, 2.4),
        ));
        let (px_x, _) = f.pt(x, y);
        let right = px_x < f.px.x + 0.6 * f.px.w;
        labels.push(label(
            if right { px_x + 6.0 } else { px_x - 6.0 },
            f.px.y + FONT + 4.0,
            text,
            if right { Anchor::Start } else { Anchor::End },
            "margin-label",
        ));
    }
    let mut children = vec![
        Node::clipped(Attrs::class("data"), clip, data),
        axes(&f, &sp, Attrs::class("axes")),
        Node::text(
            Attrs::class("panel-title"),
            Text::new(f.px.x, f.px.y - 8.0, title, FONT + 1.0, Anchor::Start),
        ),
    ];
    children.extend(labels);
    // The magnitude shares the phase panel's decades, labelled there.
    if x_title {
        children.extend(decade_labels(&f));
        children.push(Node::text(
            Attrs::class("axis-title x"),
            Text::new(
                f.px.x + f.px.w / 2.0,
                f.px.y + f.px.h + 2.0 * FONT + 14.0,
                "Frequency (rad/s)",
                FONT + 1.0,
                Anchor::Middle,
            ),
        ));
    }
    Node::group(Attrs::id(id).with_class("panel"), children)
}

fn freq(w: f64) -> String {
    if w >= 10.0 {
        format!("{w:.0} rad/s")
    } else if w >= 0.1 {
        format!("{w:.2} rad/s")
    } else {
        format!("{w:.3} rad/s")
    }
}

/// A root-locus panel over the box `(re0, re1, im0, im1)`, padded to equal aspect.
fn locus_panel(
    scene: &mut Scene,
    id: String,
    px: Rect,
    title: &str,
    view: &LoopView,
    (re0, re1, im0, im1): (f64, f64, f64, f64),
) -> Node {
    let per_px = ((re1 - re0) / px.w).max((im1 - im0) / px.h);
    let (cx, cy) = (0.5 * (re0 + re1), 0.5 * (im0 + im1));
    let f = Frame {
        px,
        x0: cx - per_px * px.w / 2.0,
        x1: cx + per_px * px.w / 2.0,
        y0: cy - per_px * px.h / 2.0,
        y1: cy + per_px * px.h / 2.0,
    };
    let step = nice_step((f.x1 - f.x0).max(f.y1 - f.y0), 6.0);
    let sp = AxisSpec {
        x_title: Some("Real axis (1/s)"),
        y_title: Some("Imaginary axis (rad/s)"),
        x_labels: true,
        y_named: None,
        x_step: step,
        y_step: step,
        grid: true,
        font: FONT,
    };
    let clip = scene.add_clip(f.px);
    let mut data = vec![grid(&f, &sp)];
    data.push(Node::shape(
        Attrs::class("imaginary-axis"),
        series_path(&f, &[(0.0, f.y0), (0.0, f.y1)]),
        Style::stroke(REFERENCE, 1.0),
    ));
    data.push(Node::shape(
        Attrs::class("branches"),
        Shape::Path {
            subpaths: view
                .locus
                .iter()
                .map(|b| b.iter().map(|&(x, y)| f.pt(x, y)).collect())
                .collect(),
            closed: false,
        },
        Style::stroke(BRANCH, 1.2),
    ));
    let mut ol = Vec::new();
    for &(x, y) in &view.open_loop_poles {
        let (px_x, px_y) = f.pt(x, y);
        ol.push(Node::shape(
            Attrs::class("pole open-loop")
                .data("re", format!("{x:.4}"))
                .data("im", format!("{y:.4}")),
            cross(px_x, px_y, 5.0),
            Style::stroke(POLE, 1.8),
        ));
    }
    data.push(Node::group(Attrs::class("open-loop-poles"), ol));
    let mut cl = Vec::new();
    for &(x, y) in &view.closed_loop_poles {
        let (px_x, px_y) = f.pt(x, y);
        cl.push(Node::shape(
            Attrs::class("pole closed-loop")
                .data("re", format!("{x:.4}"))
                .data("im", format!("{y:.4}")),
            star(px_x, px_y, 7.0),
            Style::fill(CLOSED).with_stroke(POLE, 0.8),
        ));
    }
    data.push(Node::group(Attrs::class("closed-loop-poles"), cl));
    Node::group(
        Attrs::id(id).with_class("panel"),
        vec![
            Node::clipped(Attrs::class("data"), clip, data),
            axes(&f, &sp, Attrs::class("axes")),
            Node::text(
                Attrs::class("panel-title"),
                Text::new(f.px.x, f.px.y - 8.0, title, FONT + 1.0, Anchor::Start),
            ),
        ],
    )
}

/// Whether `p` has no point of `others` within 1 % of its size (plus 10⁻³): a pole the loop
/// moves.
fn moved(p: (f64, f64), others: &[(f64, f64)]) -> bool {
    let tol = 0.01 * p.0.hypot(p.1) + 1e-3;
    others.iter().all(|q| (p.0 - q.0).hypot(p.1 - q.1) > tol)
}

/// The box holding the poles the loop moves (open and closed loop; all of them if it moves
/// none) and the origin, padded. Poles that stay put (e.g. the short period under the speed
/// loop) would only squeeze the part that matters into a corner.
fn pole_box(view: &LoopView) -> (f64, f64, f64, f64) {
    let (ol, cl) = (&view.open_loop_poles, &view.closed_loop_poles);
    let mut pts: Vec<(f64, f64)> = ol
        .iter()
        .filter(|p| moved(**p, cl))
        .chain(cl.iter().filter(|p| moved(**p, ol)))
        .copied()
        .collect();
    if pts.is_empty() {
        pts = ol.iter().chain(cl).copied().collect();
    }
    let (mut re0, mut re1, mut im) = (0.0f64, 0.0f64, 0.0f64);
    for (x, y) in pts
        .into_iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
    {
        re0 = re0.min(x);
        re1 = re1.max(x);
        im = im.max(y.abs());
    }
    let span = (re1 - re0).max(2.0 * im).max(1e-3);
    let pad = 0.12 * span;
    (re0 - pad, re1 + pad, -im - pad, im + pad)
}

pub(crate) fn scene(fig: &LoopsFigure, opts: &PlotOptions) -> Result<Scene, PlotError> {
    let (w, h) = check_size(opts)?;
    if fig.loops.is_empty() {
        return Err(PlotError::NoSamples);
    }
    let title = opts.title.clone().or_else(|| fig.title.clone());
    let top = if title.is_some() { 44.0 } else { 8.0 };
    let (left, gap_x, right) = (70.0, 64.0, 20.0);
    let row_title = 24.0;
    let n = fig.loops.len() as f64;
    let row_h = ((h - top) / n).max(120.0);
    let mut scene = Scene::new(opts.size_px.0, opts.size_px.1);
    // Columns: Bode 44 %, locus and close-up the rest, equally.
    let usable = (w - left - right - 2.0 * gap_x).max(60.0);
    let bode_w = 0.44 * usable;
    let locus_w = 0.28 * usable;
    for (i, v) in fig.loops.iter().enumerate() {
        let y = top + row_h * i as f64;
        let inner_top = y + row_title + 28.0;
        let bottom_room = 44.0;
        let bode_h = ((row_h - row_title - 28.0 - bottom_room - 26.0) / 2.0).max(20.0);
        let mag = Rect {
            x: left,
            y: inner_top,
            w: bode_w,
            h: bode_h,
        };
        let ph = Rect {
            y: inner_top + bode_h + 26.0,
            ..mag
        };
        let locus_h = (row_h - row_title - 28.0 - bottom_room).max(20.0);
        let loc = Rect {
            x: left + bode_w + gap_x,
            y: inner_top,
            w: locus_w,
            h: locus_h,
        };
        let close = Rect {
            x: loc.x + locus_w + gap_x,
            ..loc
        };
        let mut children = vec![Node::text(
            Attrs::class("loop-title"),
            Text::new(left, y + row_title, &v.title, FONT + 3.0, Anchor::Start),
        )];
        children.push(bode_panel(
            &mut scene,
            format!("loop-{i}-magnitude"),
            mag,
            "Magnitude (dB): open loop L dashed, closed loop L/(1+L) solid",
            v,
            |p| p.1,
            false,
            false,
        ));
        children.push(bode_panel(
            &mut scene,
            format!("loop-{i}-phase"),
            ph,
            "Phase (deg)",
            v,
            |p| p.2,
            true,
            true,
        ));
        children.push(locus_panel(
            &mut scene,
            format!("loop-{i}-locus"),
            loc,
            "Root locus: x open loop, * chosen gains",
            v,
            pole_box(v),
        ));
        children.push(locus_panel(
            &mut scene,
            format!("loop-{i}-closeup"),
            close,
            "Close-up about the origin",
            v,
            (-CLOSEUP, CLOSEUP, -CLOSEUP, CLOSEUP),
        ));
        scene.nodes.push(Node::group(
            Attrs::id(format!("loop-{i}")).with_class("loop"),
            children,
        ));
    }
    if let Some(t) = title {
        scene.nodes.push(Node::text(
            Attrs::id("title"),
            Text::new(w / 2.0, 28.0, t, 17.0, Anchor::Middle),
        ));
    }
    Ok(scene)
}
