//! Cleaning and validating the rings and lines of a map.
//!
//! Consecutive duplicate points (and a closing point equal to the first) are dropped silently;
//! everything else that would make a wall or a Voronoi vector ill-defined is an error.

use mavguide_core::geometry::{point_segment_distance, segments_intersect};
use mavguide_core::Vec2;
use rstar::primitives::{GeomWithData, Line};
use rstar::{RTree, AABB};

use crate::voronoi::signed_area;

/// Edges shorter than this (but not exact duplicates, which are dropped) are errors, metres.
pub const MIN_EDGE_M: f64 = 1e-3;

/// Coordinates beyond this magnitude are errors, metres: far beyond any city, and small enough
/// that areas and normals cannot overflow.
pub const MAX_COORD_M: f64 = 1e8;

/// Rings with less area than this are errors (degenerate), square metres.
pub const MIN_RING_AREA_M2: f64 = 1e-6;

/// An edge of a polygon ring in an R-tree, tagged (ring, edge index).
type RingEdge = GeomWithData<Line<[f64; 2]>, (usize, usize)>;

/// A chain of distinct points, with each point's index in the source.
#[derive(Clone, Debug)]
pub(crate) struct Chain {
    pub pts: Vec<Vec2>,
    pub orig: Vec<usize>,
}

fn fmt_point(p: Vec2) -> String {
    format!("east {:.1}, north {:.1}", p.east, p.north)
}

/// Checks coordinates, drops repeated points and checks the point count and edge lengths.
/// `closed`: a ring (edge from the last point back to the first) rather than an open line.
pub(crate) fn clean_chain(raw: &[Vec2], closed: bool) -> Result<Chain, String> {
    let mut chain = Chain {
        pts: Vec::with_capacity(raw.len()),
        orig: Vec::with_capacity(raw.len()),
    };
    for (i, &p) in raw.iter().enumerate() {
        if !p.is_finite() {
            return Err(format!(
                "non-finite coordinate at vertex {i} (east {}, north {})",
                p.east, p.north
            ));
        }
        if p.east.abs() > MAX_COORD_M || p.north.abs() > MAX_COORD_M {
            return Err(format!(
                "coordinate out of range at vertex {i} (east {}, north {}; limit {MAX_COORD_M} m)",
                p.east, p.north
            ));
        }
        if chain.pts.last() != Some(&p) {
            chain.pts.push(p);
            chain.orig.push(i);
        }
    }
    if closed {
        while chain.pts.len() > 1 && chain.pts.last() == chain.pts.first() {
            chain.pts.pop();
            chain.orig.pop();
        }
        if chain.pts.len() < 3 {
            return Err(format!(
                "ring has fewer than 3 distinct points ({})",
                chain.pts.len()
            ));
        }
    } else if chain.pts.len() < 2 {
        return Err(format!(
            "line has fewer than 2 distinct points ({})",
            chain.pts.len()
        ));
    }
    let n = chain.pts.len();
    let edges = if closed { n } else { n - 1 };
    for k in 0..edges {
        let (a, b) = (chain.pts[k], chain.pts[(k + 1) % n]);
        let len = a.distance(b);
        if len < MIN_EDGE_M {
            return Err(format!(
                "zero-length edge {} (from vertex {} to vertex {}, {:.1e} m long, at {})",
                chain.orig[k],
                chain.orig[k],
                chain.orig[(k + 1) % n],
                len,
                fmt_point(a)
            ));
        }
    }
    Ok(chain)
}

/// True when the edges `v - p` and `q - v` fold back onto each other at `v` (collinear, the
/// chain reversing direction).
fn folds_back(p: Vec2, v: Vec2, q: Vec2) -> bool {
    let (u, w) = (p - v, q - v);
    u.cross(w).abs() <= 1e-12 * u.norm() * w.norm() && u.dot(w) > 0.0
}

/// A point where two intersecting segments meet (the crossing point, or a touching endpoint).
fn meeting_point(p0: Vec2, p1: Vec2, q0: Vec2, q1: Vec2) -> (Vec2, bool) {
    let (r, s) = (p1 - p0, q1 - q0);
    let denom = r.cross(s);
    if denom != 0.0 {
        let t = (q0 - p0).cross(s) / denom;
        let u = (q0 - p0).cross(r) / denom;
        if t > 0.0 && t < 1.0 && u > 0.0 && u < 1.0 {
            return (p0 + r * t, true);
        }
    }
    for (c, a, b) in [(q0, p0, p1), (q1, p0, p1), (p0, q0, q1), (p1, q0, q1)] {
        if point_segment_distance(c, a, b) == 0.0 {
            return (c, false);
        }
    }
    (p0 + r * 0.5, false)
}

/// Crossing-number point-in-ring test (points exactly on the boundary may go either way).
pub(crate) fn point_in_ring(p: Vec2, ring: &[Vec2]) -> bool {
    let mut inside = false;
    let n = ring.len();
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (ring[i], ring[j]);
        if (a.north > p.north) != (b.north > p.north) {
            let x = a.east + (p.north - a.north) / (b.north - a.north) * (b.east - a.east);
            if p.east < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Validates a polygon's cleaned rings (0 = outer, 1.. = holes): no fold-backs, no zero area,
/// no edge of any ring touching or crossing a non-adjacent edge of any ring (found with an
/// R-tree over all the polygon's edges, so O(n log n) for ordinary rings), every hole inside the
/// outer ring and outside every other hole. Errors carry the ring index.
pub(crate) fn check_polygon(rings: &[Chain]) -> Result<(), (usize, String)> {
    for (r, ring) in rings.iter().enumerate() {
        let n = ring.pts.len();
        for k in 0..n {
            let (p, v, q) = (
                ring.pts[(k + n - 1) % n],
                ring.pts[k],
                ring.pts[(k + 1) % n],
            );
            if folds_back(p, v, q) {
                return Err((
                    r,
                    format!(
                        "self-intersecting ring (edges {} and {} fold back onto each other at vertex {}, {})",
                        ring.orig[(k + n - 1) % n],
                        ring.orig[k],
                        ring.orig[k],
                        fmt_point(v)
                    ),
                ));
            }
        }
    }

    // (ring, edge index in the cleaned ring)
    let mut edges: Vec<RingEdge> = Vec::new();
    for (r, ring) in rings.iter().enumerate() {
        let n = ring.pts.len();
        for k in 0..n {
            let (a, b) = (ring.pts[k], ring.pts[(k + 1) % n]);
            edges.push(GeomWithData::new(
                Line::new([a.east, a.north], [b.east, b.north]),
                (r, k),
            ));
        }
    }
    let tree = RTree::bulk_load(edges.clone());
    let seg = |(r, k): (usize, usize)| {
        let ring = &rings[r].pts;
        (ring[k], ring[(k + 1) % ring.len()])
    };
    for e in &edges {
        let (r1, k1) = e.data;
        let (p0, p1) = seg(e.data);
        let env = AABB::from_corners(e.geom().from, e.geom().to);
        let mut first: Option<(usize, usize)> = None;
        for c in tree.locate_in_envelope_intersecting(&env) {
            let (r2, k2) = c.data;
            if (r2, k2) <= (r1, k1) {
                continue;
            }
            if r1 == r2 {
                let n = rings[r1].pts.len();
                if k2 == k1 + 1 || (k1 == 0 && k2 == n - 1) {
                    continue; // adjacent edges share a vertex; fold-backs were checked above
                }
            }
            let (q0, q1) = seg(c.data);
            if segments_intersect(p0, p1, q0, q1) && first.is_none_or(|f| (r2, k2) < f) {
                first = Some((r2, k2));
            }
        }
        if let Some((r2, k2)) = first {
            let (q0, q1) = seg((r2, k2));
            let (at, crossing) = meeting_point(p0, p1, q0, q1);
            let verb = if crossing { "cross" } else { "touch" };
            let (e1, e2) = (rings[r1].orig[k1], rings[r2].orig[k2]);
            if r1 == r2 {
                return Err((
                    r1,
                    format!(
                        "self-intersecting ring (edges {e1} and {e2} {verb} at {})",
                        fmt_point(at)
                    ),
                ));
            }
            return Err((
                r2,
                format!(
                    "ring {r2} and ring {r1} {verb} (edge {e2} of ring {r2} and edge {e1} of ring {r1} at {})",
                    fmt_point(at)
                ),
            ));
        }
    }

    for (r, ring) in rings.iter().enumerate() {
        let area = signed_area(&ring.pts);
        if area.is_nan() || area.abs() < MIN_RING_AREA_M2 {
            return Err((r, format!("degenerate ring (zero area: {area:.1e} m2)")));
        }
    }

    // Rings no longer meet, so one vertex tells which side of another ring a ring lies on.
    for h in 1..rings.len() {
        let p = rings[h].pts[0];
        if !point_in_ring(p, &rings[0].pts) {
            return Err((h, "hole is not inside the outer ring (ring 0)".to_string()));
        }
        for (g, other) in rings.iter().enumerate().skip(1) {
            if g != h && point_in_ring(p, &other.pts) {
                return Err((h, format!("hole lies inside another hole (ring {g})")));
            }
        }
    }
    Ok(())
}

/// Validates a cleaned free-standing wall: no interior vertex where it folds back on itself.
pub(crate) fn check_line(line: &Chain) -> Result<(), String> {
    for k in 1..line.pts.len().saturating_sub(1) {
        let (p, v, q) = (line.pts[k - 1], line.pts[k], line.pts[k + 1]);
        if folds_back(p, v, q) {
            return Err(format!(
                "wall folds back onto itself at vertex {} ({})",
                line.orig[k],
                fmt_point(v)
            ));
        }
    }
    Ok(())
}
