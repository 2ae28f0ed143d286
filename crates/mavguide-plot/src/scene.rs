//! A tiny retained scene in pixel coordinates (y down), rendered to SVG by [`crate::svg`] and
//! to PNG by [`crate::raster`]. Every figure is built once as a scene, so both formats draw the
//! same primitives, and the SVG carries the scene's ids, classes and data attributes.

/// An opaque RGB colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    pub const WHITE: Rgb = Rgb(255, 255, 255);
    pub const BLACK: Rgb = Rgb(0, 0, 0);

    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// How a shape is painted.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Style {
    pub fill: Option<Rgb>,
    pub stroke: Option<Rgb>,
    pub width: f64,
    pub dash: Option<Vec<f64>>,
    /// Even-odd fill rule (holes), else non-zero.
    pub evenodd: bool,
}

impl Style {
    pub fn stroke(c: Rgb, width: f64) -> Self {
        Style {
            fill: None,
            stroke: Some(c),
            width,
            dash: None,
            evenodd: false,
        }
    }
    pub fn fill(c: Rgb) -> Self {
        Style {
            fill: Some(c),
            stroke: None,
            width: 0.0,
            dash: None,
            evenodd: false,
        }
    }
    pub fn with_stroke(mut self, c: Rgb, width: f64) -> Self {
        self.stroke = Some(c);
        self.width = width;
        self
    }
    pub fn dashed(mut self, dash: Vec<f64>) -> Self {
        self.dash = Some(dash);
        self
    }
    pub fn evenodd(mut self) -> Self {
        self.evenodd = true;
        self
    }
}

/// A shape in pixels.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Shape {
    /// Sub-paths of straight segments; `closed` closes every sub-path.
    Path {
        subpaths: Vec<Vec<(f64, f64)>>,
        closed: bool,
    },
    /// A circle.
    Circle { cx: f64, cy: f64, r: f64 },
}

/// Horizontal anchoring of a text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Anchor {
    Start,
    Middle,
    End,
}

/// A line of text; `(x, y)` is the anchor point on the baseline.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Text {
    pub x: f64,
    pub y: f64,
    pub text: String,
    pub size: f64,
    pub anchor: Anchor,
    /// Rotation about `(x, y)`, degrees, positive clockwise on screen.
    pub rotate_deg: f64,
    pub color: Rgb,
    /// A white outline under the glyphs (labels over lines).
    pub halo: bool,
}

impl Text {
    pub fn new(x: f64, y: f64, text: impl Into<String>, size: f64, anchor: Anchor) -> Self {
        Text {
            x,
            y,
            text: text.into(),
            size,
            anchor,
            rotate_deg: 0.0,
            color: Rgb::BLACK,
            halo: false,
        }
    }
}

/// Identification carried into the SVG.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Attrs {
    pub id: Option<String>,
    pub class: Option<String>,
    /// `data-*` attributes (name without the prefix, value).
    pub data: Vec<(String, String)>,
}

impl Attrs {
    pub fn id(id: impl Into<String>) -> Self {
        Attrs {
            id: Some(id.into()),
            ..Attrs::default()
        }
    }
    pub fn class(class: impl Into<String>) -> Self {
        Attrs {
            class: Some(class.into()),
            ..Attrs::default()
        }
    }
    pub fn with_class(mut self, class: impl Into<String>) -> Self {
        self.class = Some(class.into());
        self
    }
    pub fn data(mut self, name: &str, value: impl Into<String>) -> Self {
        self.data.push((name.to_string(), value.into()));
        self
    }
}

/// A node of the scene.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Node {
    Group {
        attrs: Attrs,
        /// Index into [`Scene::clips`].
        clip: Option<usize>,
        children: Vec<Node>,
    },
    Shape {
        attrs: Attrs,
        shape: Shape,
        style: Style,
    },
    Text {
        attrs: Attrs,
        text: Text,
    },
}

impl Node {
    pub fn group(attrs: Attrs, children: Vec<Node>) -> Node {
        Node::Group {
            attrs,
            clip: None,
            children,
        }
    }
    pub fn clipped(attrs: Attrs, clip: usize, children: Vec<Node>) -> Node {
        Node::Group {
            attrs,
            clip: Some(clip),
            children,
        }
    }
    pub fn shape(attrs: Attrs, shape: Shape, style: Style) -> Node {
        Node::Shape {
            attrs,
            shape,
            style,
        }
    }
    pub fn text(attrs: Attrs, text: Text) -> Node {
        Node::Text { attrs, text }
    }
}

/// An axis-aligned rectangle in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rect {
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
}

/// A whole picture.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Scene {
    pub width: u32,
    pub height: u32,
    pub clips: Vec<Rect>,
    pub nodes: Vec<Node>,
}

impl Scene {
    pub fn new(width: u32, height: u32) -> Self {
        Scene {
            width,
            height,
            clips: Vec::new(),
            nodes: Vec::new(),
        }
    }
    pub fn add_clip(&mut self, r: Rect) -> usize {
        self.clips.push(r);
        self.clips.len() - 1
    }
}

/// Shape helpers.
pub(crate) fn polyline(points: Vec<(f64, f64)>) -> Shape {
    Shape::Path {
        subpaths: vec![points],
        closed: false,
    }
}

pub(crate) fn rect_shape(r: Rect) -> Shape {
    Shape::Path {
        subpaths: vec![vec![
            (r.x, r.y),
            (r.x + r.w, r.y),
            (r.x + r.w, r.y + r.h),
            (r.x, r.y + r.h),
        ]],
        closed: true,
    }
}

/// A five-pointed star of outer radius `r` about `(cx, cy)`.
pub(crate) fn star(cx: f64, cy: f64, r: f64) -> Shape {
    let inner = r * 0.42;
    let pts = (0..10)
        .map(|i| {
            let a = core::f64::consts::PI * i as f64 / 5.0;
            let rr = if i % 2 == 0 { r } else { inner };
            (cx + rr * a.sin(), cy - rr * a.cos())
        })
        .collect();
    Shape::Path {
        subpaths: vec![pts],
        closed: true,
    }
}

/// An "x" of half-size `r` about `(cx, cy)`: two strokes.
pub(crate) fn cross(cx: f64, cy: f64, r: f64) -> Shape {
    Shape::Path {
        subpaths: vec![
            vec![(cx - r, cy - r), (cx + r, cy + r)],
            vec![(cx - r, cy + r), (cx + r, cy - r)],
        ],
        closed: false,
    }
}

/// Drops points closer than `tol` pixels to the last kept one (the last point is always kept),
/// so long flights stay small without visible change.
pub(crate) fn decimate(points: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(points.len().min(4096));
    for (i, &p) in points.iter().enumerate() {
        let keep = match out.last() {
            None => true,
            Some(&q) => {
                i + 1 == points.len() || (p.0 - q.0).abs() >= tol || (p.1 - q.1).abs() >= tol
            }
        };
        if keep {
            out.push(p);
        }
    }
    out
}
