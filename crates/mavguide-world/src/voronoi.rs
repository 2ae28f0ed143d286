//! Voronoi vectors (thesis section 3.2, `ret_obs.m`): at each wall endpoint, the heading of the
//! bisector of the free-space angle between the walls meeting there, pointing away from the
//! building.
//!
//! `ret_obs.m` needs the user to say which way each building's vertices run (`dir`). Here the
//! orientation is worked out from each ring's signed area: an outer ring has free space outside,
//! a hole (courtyard) has free space inside. The bisector is built robustly as the normalised
//! sum of the unit normals of the incoming and outgoing edges, each pointing into free space;
//! this is exact for every corner angle, including straight continuations (where it is the
//! common normal) and reflex corners, and is only undefined for a fold-back (a zero-width spike),
//! which validation rejects.

use mavguide_core::{Heading, Vec2};

/// Twice-signed-area / 2 of a ring (shoelace about the first vertex): positive when the ring
/// runs counter-clockwise in the (east, north) plane.
pub(crate) fn signed_area(pts: &[Vec2]) -> f64 {
    let o = pts[0];
    let n = pts.len();
    let mut s = 0.0;
    for k in 0..n {
        s += (pts[k] - o).cross(pts[(k + 1) % n] - o);
    }
    s / 2.0
}

fn unit(v: Vec2) -> Vec2 {
    v * (1.0 / v.norm())
}

/// The unit normal of the direction `d`, on its right (`right = true`) or left.
fn normal(d: Vec2, right: bool) -> Vec2 {
    let n = if right {
        Vec2::new(d.north, -d.east)
    } else {
        Vec2::new(-d.north, d.east)
    };
    unit(n)
}

/// Voronoi headings at each vertex of a closed ring whose free space lies on the right of the
/// direction of travel when `free_on_right`. `Err(k)` if vertex `k` is degenerate (the two
/// normals cancel: a fold-back).
pub(crate) fn ring_voronoi(pts: &[Vec2], free_on_right: bool) -> Result<Vec<Heading>, usize> {
    let n = pts.len();
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let (p, v, q) = (pts[(k + n - 1) % n], pts[k], pts[(k + 1) % n]);
        let s = normal(v - p, free_on_right) + normal(q - v, free_on_right);
        let len = s.norm();
        if len.is_nan() || len < 1e-9 {
            return Err(k);
        }
        out.push(Heading::of(s));
    }
    Ok(out)
}

/// Whether a ring's free space is on the right of its direction of travel: an outer ring
/// running counter-clockwise (interior on the left), or a hole running clockwise.
pub(crate) fn free_on_right(pts: &[Vec2], is_hole: bool) -> bool {
    let ccw = signed_area(pts) > 0.0;
    ccw != is_hole
}

/// Voronoi headings at each vertex of a free-standing wall (an open chain, free space on both
/// sides). Choices, since the thesis only has closed buildings:
/// - at the two chain ends the vector points straight out along the wall's extension (360 deg of
///   free space: an outside corner);
/// - at an interior bend it bisects the reflex (larger, > 180 deg) angle, i.e. points away from
///   the bend's inner side;
/// - at a straight continuation it is the left normal of the direction of travel.
pub(crate) fn line_voronoi(pts: &[Vec2]) -> Vec<Heading> {
    let n = pts.len();
    let mut out = Vec::with_capacity(n);
    out.push(Heading::of(pts[0] - pts[1]));
    for k in 1..n - 1 {
        let (p, v, q) = (pts[k - 1], pts[k], pts[k + 1]);
        let s = unit(p - v) + unit(q - v);
        if s.norm() < 1e-9 {
            out.push(Heading::of(normal(v - p, false)));
        } else {
            out.push(Heading::of(-s));
        }
    }
    out.push(Heading::of(pts[n - 1] - pts[n - 2]));
    out
}

/// Splits every edge longer than `max` into `ceil(len / max)` equal parts (the new vertices are
/// straight continuations). `closed`: also split the edge from the last point to the first.
pub(crate) fn split_chain(pts: &[Vec2], closed: bool, max: f64) -> Vec<Vec2> {
    let n = pts.len();
    let edges = if closed { n } else { n - 1 };
    let mut out = Vec::with_capacity(n);
    for k in 0..edges {
        let (a, b) = (pts[k], pts[(k + 1) % n]);
        out.push(a);
        let len = a.distance(b);
        if len > max {
            let parts = (len / max).ceil() as usize;
            for i in 1..parts {
                out.push(a + (b - a) * (i as f64 / parts as f64));
            }
        }
    }
    if !closed {
        out.push(pts[n - 1]);
    }
    out
}
