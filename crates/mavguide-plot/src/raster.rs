//! The scene as a PNG: tiny-skia draws the same primitives the SVG writer prints, anti-aliased;
//! text is filled from DejaVu Sans glyph outlines (embedded, no system fonts).

use crate::scene::{Anchor, Node, Rgb, Scene, Shape, Style, Text};
use crate::PlotError;
use ab_glyph::{Font, FontRef, OutlineCurve};
use std::sync::OnceLock;
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Mask, Paint, Path, PathBuilder, Pixmap, Stroke, StrokeDash,
    Transform,
};

/// DejaVu Sans, parsed once.
pub(crate) fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| {
        FontRef::try_from_slice(dejavu::sans::regular()).expect("the embedded DejaVu Sans parses")
    })
}

/// Advance width of `text` at `size` px per em.
pub(crate) fn text_width(text: &str, size: f64) -> f64 {
    let f = font();
    let upem = f.units_per_em().unwrap_or(2048.0) as f64;
    let mut w = 0.0;
    let mut prev = None;
    for ch in text.chars() {
        let id = f.glyph_id(ch);
        if let Some(p) = prev {
            w += f.kern_unscaled(p, id) as f64;
        }
        w += f.h_advance_unscaled(id) as f64;
        prev = Some(id);
    }
    w * size / upem
}

pub(crate) fn render(scene: &Scene) -> Result<Vec<u8>, PlotError> {
    let mut pm = Pixmap::new(scene.width, scene.height).ok_or(PlotError::InvalidSize {
        width: scene.width,
        height: scene.height,
    })?;
    pm.fill(Color::WHITE);
    let masks: Vec<Option<Mask>> = scene
        .clips
        .iter()
        .map(|r| {
            let mut m = Mask::new(scene.width, scene.height)?;
            let rect = tiny_skia::Rect::from_xywh(r.x as f32, r.y as f32, r.w as f32, r.h as f32)?;
            m.fill_path(
                &PathBuilder::from_rect(rect),
                FillRule::Winding,
                false,
                Transform::identity(),
            );
            Some(m)
        })
        .collect();
    for n in &scene.nodes {
        draw(&mut pm, n, &masks, None);
    }
    pm.encode_png()
        .map_err(|e| PlotError::Encode(format!("PNG encoding failed: {e}")))
}

fn draw(pm: &mut Pixmap, n: &Node, masks: &[Option<Mask>], clip: Option<&Mask>) {
    match n {
        Node::Group {
            clip: c, children, ..
        } => {
            let m = match c {
                Some(i) => masks.get(*i).and_then(|m| m.as_ref()),
                None => clip,
            };
            for ch in children {
                draw(pm, ch, masks, m);
            }
        }
        Node::Shape { shape, style, .. } => {
            if let Some(path) = shape_path(shape) {
                paint_path(pm, &path, style, clip, Transform::identity());
            }
        }
        Node::Text { text, .. } => draw_text(pm, text, clip),
    }
}

fn color(c: Rgb) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(c.0, c.1, c.2, 255);
    p.anti_alias = true;
    p
}

fn shape_path(shape: &Shape) -> Option<Path> {
    match shape {
        Shape::Circle { cx, cy, r } => PathBuilder::from_circle(*cx as f32, *cy as f32, *r as f32),
        Shape::Path { subpaths, closed } => {
            let mut pb = PathBuilder::new();
            for sp in subpaths {
                let mut pts = sp.iter().filter(|p| p.0.is_finite() && p.1.is_finite());
                let Some(&(x0, y0)) = pts.next() else {
                    continue;
                };
                pb.move_to(x0 as f32, y0 as f32);
                for &(x, y) in pts {
                    pb.line_to(x as f32, y as f32);
                }
                if *closed {
                    pb.close();
                }
            }
            pb.finish()
        }
    }
}

fn paint_path(pm: &mut Pixmap, path: &Path, st: &Style, clip: Option<&Mask>, tf: Transform) {
    if let Some(c) = st.fill {
        let rule = if st.evenodd {
            FillRule::EvenOdd
        } else {
            FillRule::Winding
        };
        pm.fill_path(path, &color(c), rule, tf, clip);
    }
    if let Some(c) = st.stroke {
        let stroke = Stroke {
            width: st.width as f32,
            line_cap: LineCap::Round,
            line_join: LineJoin::Round,
            dash: st
                .dash
                .as_ref()
                .and_then(|d| StrokeDash::new(d.iter().map(|x| *x as f32).collect(), 0.0)),
            ..Stroke::default()
        };
        pm.stroke_path(path, &color(c), &stroke, tf, clip);
    }
}

/// The glyph outlines of `t` as one path, in pixels relative to the anchor point.
fn text_path(t: &Text) -> Option<Path> {
    let f = font();
    let upem = f.units_per_em().unwrap_or(2048.0);
    let k = t.size as f32 / upem;
    let width = text_width(&t.text, t.size) as f32;
    let mut pen = match t.anchor {
        Anchor::Start => 0.0,
        Anchor::Middle => -width / 2.0,
        Anchor::End => -width,
    };
    let mut pb = PathBuilder::new();
    let mut prev = None;
    for ch in t.text.chars() {
        let id = f.glyph_id(ch);
        if let Some(p) = prev {
            pen += f.kern_unscaled(p, id) * k;
        }
        if let Some(outline) = f.outline(id) {
            let tp = |p: ab_glyph::Point| (pen + p.x * k, -p.y * k);
            let mut last: Option<(f32, f32)> = None;
            for c in &outline.curves {
                let (start, end) = match c {
                    OutlineCurve::Line(a, b) => (*a, *b),
                    OutlineCurve::Quad(a, _, b) => (*a, *b),
                    OutlineCurve::Cubic(a, _, _, b) => (*a, *b),
                };
                let s = tp(start);
                let joined =
                    last.is_some_and(|l| (l.0 - s.0).abs() < 1e-3 && (l.1 - s.1).abs() < 1e-3);
                if !joined {
                    if last.is_some() {
                        pb.close();
                    }
                    pb.move_to(s.0, s.1);
                }
                match c {
                    OutlineCurve::Line(_, b) => {
                        let b = tp(*b);
                        pb.line_to(b.0, b.1);
                    }
                    OutlineCurve::Quad(_, c1, b) => {
                        let (c1, b) = (tp(*c1), tp(*b));
                        pb.quad_to(c1.0, c1.1, b.0, b.1);
                    }
                    OutlineCurve::Cubic(_, c1, c2, b) => {
                        let (c1, c2, b) = (tp(*c1), tp(*c2), tp(*b));
                        pb.cubic_to(c1.0, c1.1, c2.0, c2.1, b.0, b.1);
                    }
                }
                last = Some(tp(end));
            }
            if last.is_some() {
                pb.close();
            }
        }
        pen += f.h_advance_unscaled(id) * k;
        prev = Some(id);
    }
    pb.finish()
}

fn draw_text(pm: &mut Pixmap, t: &Text, clip: Option<&Mask>) {
    let Some(path) = text_path(t) else {
        return;
    };
    let tf = Transform::from_translate(t.x as f32, t.y as f32)
        .pre_concat(Transform::from_rotate(t.rotate_deg as f32));
    if t.halo {
        let halo = Style::stroke(Rgb::WHITE, 3.0);
        paint_path(pm, &path, &halo, clip, tf);
    }
    pm.fill_path(&path, &color(t.color), FillRule::Winding, tf, clip);
}
