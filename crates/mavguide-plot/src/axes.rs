//! Linear axes: data-to-pixel mapping, "nice" ticks, the frame with its tick marks and labels.

use crate::scene::{rect_shape, Anchor, Attrs, Node, Rect, Rgb, Shape, Style, Text};

/// A data window mapped onto a pixel rectangle (y up in data, down on screen).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Frame {
    pub px: Rect,
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

impl Frame {
    pub fn x(&self, x: f64) -> f64 {
        self.px.x + (x - self.x0) / (self.x1 - self.x0) * self.px.w
    }
    pub fn y(&self, y: f64) -> f64 {
        self.px.y + self.px.h - (y - self.y0) / (self.y1 - self.y0) * self.px.h
    }
    pub fn pt(&self, x: f64, y: f64) -> (f64, f64) {
        (self.x(x), self.y(y))
    }
}

/// A tick step of 1, 2 or 5 times a power of ten giving about `n` intervals over `range`.
pub(crate) fn nice_step(range: f64, n: f64) -> f64 {
    if !(range.is_finite() && range > 0.0) {
        return 1.0;
    }
    let raw = range / n.max(1.0);
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let k = if norm < 1.5 {
        1.0
    } else if norm < 3.5 {
        2.0
    } else if norm < 7.5 {
        5.0
    } else {
        10.0
    };
    k * mag
}

/// Tick positions within `[lo, hi]` at multiples of `step`.
pub(crate) fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let mut v = Vec::new();
    if !(step > 0.0 && lo.is_finite() && hi.is_finite()) {
        return v;
    }
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    for i in first..=last.min(first + 1000) {
        v.push(i as f64 * step);
    }
    v
}

/// A tick label with as many decimals as the step needs.
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    let dec = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let s = format!("{:.*}", dec, v);
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        // "-0", "-0.0" -> "0", "0.0"
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// How to draw one frame's axes.
pub(crate) struct AxisSpec<'a> {
    pub x_title: Option<&'a str>,
    pub y_title: Option<&'a str>,
    pub x_labels: bool,
    /// Fixed y ticks with labels (e.g. state names) instead of numeric ones.
    pub y_named: Option<&'a [(f64, String)]>,
    pub x_step: f64,
    pub y_step: f64,
    pub grid: bool,
    pub font: f64,
}

const AXIS: Rgb = Rgb(0x20, 0x20, 0x20);
const GRID: Rgb = Rgb(0xe4, 0xe4, 0xe4);

/// Grid lines (to go under the data).
pub(crate) fn grid(f: &Frame, spec: &AxisSpec) -> Node {
    let mut sub = Vec::new();
    if spec.grid {
        for x in ticks(f.x0, f.x1, spec.x_step) {
            let px = f.x(x);
            sub.push(vec![(px, f.px.y), (px, f.px.y + f.px.h)]);
        }
        let ys: Vec<f64> = match spec.y_named {
            Some(n) => n.iter().map(|(v, _)| *v).collect(),
            None => ticks(f.y0, f.y1, spec.y_step),
        };
        for y in ys {
            let py = f.y(y);
            sub.push(vec![(f.px.x, py), (f.px.x + f.px.w, py)]);
        }
    }
    Node::shape(
        Attrs::class("grid"),
        Shape::Path {
            subpaths: sub,
            closed: false,
        },
        Style::stroke(GRID, 1.0),
    )
}

/// The frame, ticks, tick labels and axis titles.
pub(crate) fn axes(f: &Frame, spec: &AxisSpec, attrs: Attrs) -> Node {
    let mut nodes = vec![Node::shape(
        Attrs::class("frame"),
        rect_shape(f.px),
        Style::stroke(AXIS, 1.2),
    )];
    let tick = 6.0;
    let bottom = f.px.y + f.px.h;
    let mut marks = Vec::new();
    let mut labels = Vec::new();
    for x in ticks(f.x0, f.x1, spec.x_step) {
        let px = f.x(x);
        marks.push(vec![(px, bottom), (px, bottom - tick)]);
        marks.push(vec![(px, f.px.y), (px, f.px.y + tick)]);
        if spec.x_labels {
            labels.push(Node::text(
                Attrs::class("tick-label x"),
                Text::new(
                    px,
                    bottom + spec.font + 5.0,
                    tick_label(x, spec.x_step),
                    spec.font,
                    Anchor::Middle,
                ),
            ));
        }
    }
    let ys: Vec<(f64, String)> = match spec.y_named {
        Some(n) => n.to_vec(),
        None => ticks(f.y0, f.y1, spec.y_step)
            .into_iter()
            .map(|y| (y, tick_label(y, spec.y_step)))
            .collect(),
    };
    let max_w = ys
        .iter()
        .map(|(_, l)| crate::raster::text_width(l, spec.font))
        .fold(0.0, f64::max);
    for (y, label) in ys {
        let py = f.y(y);
        marks.push(vec![(f.px.x, py), (f.px.x + tick, py)]);
        marks.push(vec![(f.px.x + f.px.w, py), (f.px.x + f.px.w - tick, py)]);
        labels.push(Node::text(
            Attrs::class("tick-label y"),
            Text::new(
                f.px.x - 6.0,
                py + 0.36 * spec.font,
                label,
                spec.font,
                Anchor::End,
            ),
        ));
    }
    nodes.push(Node::shape(
        Attrs::class("ticks"),
        Shape::Path {
            subpaths: marks,
            closed: false,
        },
        Style::stroke(AXIS, 1.0),
    ));
    nodes.extend(labels);
    if let Some(t) = spec.x_title {
        nodes.push(Node::text(
            Attrs::class("axis-title x"),
            Text::new(
                f.px.x + f.px.w / 2.0,
                bottom + 2.0 * spec.font + 16.0,
                t,
                spec.font + 2.0,
                Anchor::Middle,
            ),
        ));
    }
    if let Some(t) = spec.y_title {
        let mut tx = Text::new(
            f.px.x - 6.0 - max_w - 10.0,
            f.px.y + f.px.h / 2.0,
            t,
            spec.font + 2.0,
            Anchor::Middle,
        );
        tx.rotate_deg = -90.0;
        nodes.push(Node::text(Attrs::class("axis-title y"), tx));
    }
    Node::group(attrs, nodes)
}
