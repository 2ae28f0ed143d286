//! The scene as SVG 1.1 text: one element per scene node, ids, classes and `data-*` attributes
//! kept, numbers printed with two decimals so the same scene always gives the same bytes.

use crate::scene::{Anchor, Attrs, Node, Scene, Shape, Style, Text};
use std::fmt::Write;

/// Font family named in the SVG (the PNG renderer embeds DejaVu Sans).
const FONT_FAMILY: &str = "DejaVu Sans, Verdana, Arial, sans-serif";

pub(crate) fn render(scene: &Scene) -> Vec<u8> {
    let mut s = String::with_capacity(64 * 1024);
    let _ = write!(
        s,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" \
         version=\"1.1\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
         font-family=\"{FONT_FAMILY}\">\n",
        w = scene.width,
        h = scene.height
    );
    if !scene.clips.is_empty() {
        s.push_str("<defs>\n");
        for (i, r) in scene.clips.iter().enumerate() {
            let _ = writeln!(
                s,
                "<clipPath id=\"clip{i}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>",
                num(r.x),
                num(r.y),
                num(r.w),
                num(r.h)
            );
        }
        s.push_str("</defs>\n");
    }
    let _ = writeln!(
        s,
        "<rect id=\"background\" x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
        scene.width, scene.height
    );
    for n in &scene.nodes {
        node(&mut s, n, 0);
    }
    s.push_str("</svg>\n");
    s.into_bytes()
}

fn node(s: &mut String, n: &Node, depth: usize) {
    for _ in 0..depth {
        s.push(' ');
    }
    match n {
        Node::Group {
            attrs,
            clip,
            children,
        } => {
            s.push_str("<g");
            attributes(s, attrs);
            if let Some(c) = clip {
                let _ = write!(s, " clip-path=\"url(#clip{c})\"");
            }
            s.push_str(">\n");
            for c in children {
                node(s, c, depth + 1);
            }
            for _ in 0..depth {
                s.push(' ');
            }
            s.push_str("</g>\n");
        }
        Node::Shape {
            attrs,
            shape,
            style,
        } => {
            match shape {
                Shape::Circle { cx, cy, r } => {
                    let _ = write!(
                        s,
                        "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"",
                        num(*cx),
                        num(*cy),
                        num(*r)
                    );
                }
                Shape::Path { subpaths, closed } => {
                    s.push_str("<path d=\"");
                    path_data(s, subpaths, *closed);
                    s.push('"');
                }
            }
            attributes(s, attrs);
            paint(s, style);
            s.push_str("/>\n");
        }
        Node::Text { attrs, text } => text_element(s, attrs, text),
    }
}

fn path_data(s: &mut String, subpaths: &[Vec<(f64, f64)>], closed: bool) {
    let mut first = true;
    for sp in subpaths {
        for (i, &(x, y)) in sp.iter().enumerate() {
            if !first {
                s.push(' ');
            }
            first = false;
            s.push(if i == 0 { 'M' } else { 'L' });
            s.push_str(&num(x));
            s.push(',');
            s.push_str(&num(y));
        }
        if closed && !sp.is_empty() {
            s.push_str(" Z");
        }
    }
}

fn paint(s: &mut String, st: &Style) {
    match st.fill {
        Some(c) => {
            let _ = write!(s, " fill=\"{}\"", c.hex());
        }
        None => s.push_str(" fill=\"none\""),
    }
    if st.evenodd {
        s.push_str(" fill-rule=\"evenodd\"");
    }
    if let Some(c) = st.stroke {
        let _ = write!(
            s,
            " stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\" stroke-linecap=\"round\"",
            c.hex(),
            num(st.width)
        );
        if let Some(d) = &st.dash {
            let v: Vec<String> = d.iter().map(|x| num(*x)).collect();
            let _ = write!(s, " stroke-dasharray=\"{}\"", v.join(","));
        }
    }
}

fn text_element(s: &mut String, attrs: &Attrs, t: &Text) {
    let _ = write!(
        s,
        "<text x=\"{}\" y=\"{}\" font-size=\"{}\" fill=\"{}\"",
        num(t.x),
        num(t.y),
        num(t.size),
        t.color.hex()
    );
    match t.anchor {
        Anchor::Start => {}
        Anchor::Middle => s.push_str(" text-anchor=\"middle\""),
        Anchor::End => s.push_str(" text-anchor=\"end\""),
    }
    if t.rotate_deg != 0.0 {
        let _ = write!(
            s,
            " transform=\"rotate({} {} {})\"",
            num(t.rotate_deg),
            num(t.x),
            num(t.y)
        );
    }
    if t.halo {
        s.push_str(" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\" stroke-linejoin=\"round\"");
    }
    attributes(s, attrs);
    s.push('>');
    s.push_str(&escape(&t.text));
    s.push_str("</text>\n");
}

fn attributes(s: &mut String, a: &Attrs) {
    if let Some(id) = &a.id {
        let _ = write!(s, " id=\"{}\"", escape(id));
    }
    if let Some(c) = &a.class {
        let _ = write!(s, " class=\"{}\"", escape(c));
    }
    for (k, v) in &a.data {
        let _ = write!(s, " data-{}=\"{}\"", k, escape(v));
    }
}

/// XML-escapes text and attribute values.
pub(crate) fn escape(t: &str) -> String {
    let mut o = String::with_capacity(t.len());
    for ch in t.chars() {
        match ch {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' && c != '\r' => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// A pixel coordinate with two decimals, trailing zeros dropped, never `-0`.
pub(crate) fn num(x: f64) -> String {
    if !x.is_finite() {
        return "0".to_string();
    }
    let mut t = format!("{:.2}", x);
    if t.contains('.') {
        while t.ends_with('0') {
            t.pop();
        }
        if t.ends_with('.') {
            t.pop();
        }
    }
    if t == "-0" {
        t = "0".to_string();
    }
    t
}
