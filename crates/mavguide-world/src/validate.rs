//! Cleaning and validating the rings and lines of a map.
//!
//! Consecutive duplicate points (and a closing point equal to the first) are dropped silently;
//! everything else that would make a wall or a Voronoi vector ill-defined is an error.

use std::collections::{HashMap, HashSet};

use geo::kernels::{Kernel, Orientation, RobustKernel};
use geo::Coord;
use mavguide_core::Vec2;
use rstar::primitives::{GeomWithData, Line, Rectangle};
use rstar::{Envelope, RTree, RTreeObject, AABB};

use crate::voronoi::signed_area;

/// Edges shorter than this (but not exact duplicates, which are dropped) are errors, metres.
pub const MIN_EDGE_M: f64 = 1e-3;

/// Coordinates beyond this magnitude are errors, metres: far beyond any city, and small enough
/// that areas and normals cannot overflow.
pub const MAX_COORD_M: f64 = 1e8;

/// A polygon of one ring with at most this many edges is checked for self-intersection by
/// scanning its pairs of edges (no R-tree: a city's buildings have a dozen edges or so).
const SCAN_MAX_EDGES: usize = 32;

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

/// Exact orientation of `r` about the directed line `p` -> `q` (robust predicates, as GEOS
/// uses): `1` left (counter-clockwise), `-1` right, `0` collinear.
fn orient(p: Vec2, q: Vec2, r: Vec2) -> i8 {
    let c = |v: Vec2| Coord {
        x: v.east,
        y: v.north,
    };
    match RobustKernel::orient2d(c(p), c(q), c(r)) {
        Orientation::CounterClockwise => 1,
        Orientation::Clockwise => -1,
        Orientation::Collinear => 0,
    }
}

/// Lexicographic (east, then north) order: along a line, the order of its points.
fn lex_lt(a: Vec2, b: Vec2) -> bool {
    (a.east, a.north) < (b.east, b.north)
}

/// How two closed segments meet.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Meet {
    /// Their interiors cross at one point (approximate: for messages).
    Cross(Vec2),
    /// They share exactly one point, an endpoint of one of them (or of both).
    Touch(Vec2),
    /// They are collinear and share a piece of positive length, from one point to the other.
    Overlap(Vec2, Vec2),
}

/// How the segments `p0`-`p1` and `q0`-`q1` meet, if they do, decided with exact predicates.
fn meet(p0: Vec2, p1: Vec2, q0: Vec2, q1: Vec2) -> Option<Meet> {
    let (o1, o2) = (orient(p0, p1, q0), orient(p0, p1, q1));
    let (o3, o4) = (orient(q0, q1, p0), orient(q0, q1, p1));
    if o1 * o2 > 0 || o3 * o4 > 0 {
        return None;
    }
    if o1 == 0 && o2 == 0 {
        // Collinear: compare along the line.
        let (lp, hp) = if lex_lt(p1, p0) { (p1, p0) } else { (p0, p1) };
        let (lq, hq) = if lex_lt(q1, q0) { (q1, q0) } else { (q0, q1) };
        let lo = if lex_lt(lp, lq) { lq } else { lp };
        let hi = if lex_lt(hp, hq) { hp } else { hq };
        return if lex_lt(lo, hi) {
            Some(Meet::Overlap(lo, hi))
        } else if lo == hi {
            Some(Meet::Touch(lo))
        } else {
            None
        };
    }
    // Not collinear: they meet at one point, which is an endpoint if any orientation is 0.
    let at = if o1 == 0 {
        q0
    } else if o2 == 0 {
        q1
    } else if o3 == 0 {
        p0
    } else if o4 == 0 {
        p1
    } else {
        let (r, s) = (p1 - p0, q1 - q0);
        return Some(Meet::Cross(p0 + r * ((q0 - p0).cross(s) / r.cross(s))));
    };
    Some(Meet::Touch(at))
}

/// Whether the ray from `p` toward `x` lies strictly inside the sector swept counter-clockwise
/// from the ray toward `a1` to the ray toward `a2` (`x` on neither of those rays).
fn in_sector(p: Vec2, a1: Vec2, a2: Vec2, x: Vec2) -> bool {
    match orient(p, a1, a2) {
        1 => orient(p, a1, x) > 0 && orient(p, a2, x) < 0,
        -1 => !(orient(p, a2, x) > 0 && orient(p, a1, x) < 0),
        _ => orient(p, a1, x) > 0, // a straight angle: the half-plane on the left of p -> a1
    }
}

/// Where a touch point lies on one ring: at its vertex `i`, or inside its edge `k`.
#[derive(Clone, Copy, Debug)]
enum OnRing {
    Vertex(usize),
    Edge(usize),
}

/// Two rings meeting at exactly one point `at` (as far as these two edges go).
#[derive(Clone, Copy, Debug)]
struct Touch {
    at: Vec2,
    a: (usize, OnRing),
    b: (usize, OnRing),
}

/// A point's exact bits (-0 as +0), for sets of points.
fn key(p: Vec2) -> (u64, u64) {
    ((p.east + 0.0).to_bits(), (p.north + 0.0).to_bits())
}

fn fmt_points(pts: &[Vec2]) -> String {
    const SHOWN: usize = 6;
    let mut s: Vec<String> = pts.iter().take(SHOWN).map(|&p| fmt_point(p)).collect();
    if pts.len() > SHOWN {
        s.push(format!("and {} more", pts.len() - SHOWN));
    }
    s.join("; ")
}

fn find_root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Validates a polygon's cleaned rings (0 = outer, 1.. = holes) as OGC Simple Features (GEOS's
/// `is_valid`) does. Errors carry the ring index. Rejected:
/// - a ring folding back onto itself, or of zero area;
/// - a ring touching or crossing itself (edges found with an R-tree over all the polygon's
///   edges, so O(n log n) for ordinary rings; all predicates exact);
/// - two rings crossing (also through a vertex), or sharing a piece of wall of positive length;
/// - rings touching so that the interior is no longer connected: in the graph of rings and the
///   points where they touch, a cycle (a hole touching the shell at two points, or a chain of
///   holes touching each other and the shell at both ends, or a ring of holes);
/// - a hole not inside the outer ring, or inside another hole.
///
/// Accepted: rings touching at single points (a vertex on a vertex or on an edge), any number,
/// as long as the interior stays connected.
pub(crate) fn check_polygon(rings: &[Chain]) -> Result<(), (usize, String)> {
    check_polygon_scanning(rings, SCAN_MAX_EDGES)
}

/// [`check_polygon`], scanning the edge pairs of a single ring of at most `scan_max_edges`.
fn check_polygon_scanning(rings: &[Chain], scan_max_edges: usize) -> Result<(), (usize, String)> {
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

    // 1. Every pair of edges that meet: within a ring (unless adjacent) an error; between two
    //    rings an error if they cross or overlap, else a touch point, kept for 2-4.
    let mut edges: Vec<RingEdge> = Vec::with_capacity(rings.iter().map(|r| r.pts.len()).sum());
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
    // A ring alone collects no touch points (those are between rings), so the order its edge
    // pairs are met in changes nothing; a small one is scanned pair by pair, with the R-tree's
    // own envelope test, rather than given an R-tree of its own.
    // The scan meets only the pairs it uses (an edge and a later one), each edge's box computed
    // once.
    let tree =
        (rings.len() > 1 || edges.len() > scan_max_edges).then(|| RTree::bulk_load(edges.clone()));
    let boxes: Vec<AABB<[f64; 2]>> = match tree {
        Some(_) => Vec::new(),
        None => edges.iter().map(RTreeObject::envelope).collect(),
    };
    let mut candidates: Vec<(usize, usize)> = Vec::new();
    let seg = |(r, k): (usize, usize)| {
        let ring = &rings[r].pts;
        (ring[k], ring[(k + 1) % ring.len()])
    };
    let on_ring = |(r, k): (usize, usize), at: Vec2| {
        let n = rings[r].pts.len();
        if rings[r].pts[k] == at {
            OnRing::Vertex(k)
        } else if rings[r].pts[(k + 1) % n] == at {
            OnRing::Vertex((k + 1) % n)
        } else {
            OnRing::Edge(k)
        }
    };
    let mut touches: Vec<Touch> = Vec::new();
    for (i, e) in edges.iter().enumerate() {
        let (r1, k1) = e.data;
        let (p0, p1) = seg(e.data);
        let env = AABB::from_corners(e.geom().from, e.geom().to);
        let mut first: Option<((usize, usize), Meet)> = None;
        candidates.clear();
        match &tree {
            Some(tree) => {
                candidates.extend(tree.locate_in_envelope_intersecting(&env).map(|c| c.data))
            }
            None => candidates.extend(
                (i + 1..edges.len())
                    .filter(|&j| boxes[j].intersects(&env))
                    .map(|j| edges[j].data),
            ),
        }
        for &(r2, k2) in &candidates {
            if (r2, k2) <= (r1, k1) {
                continue;
            }
            if r1 == r2 {
                let n = rings[r1].pts.len();
                if k2 == k1 + 1 || (k1 == 0 && k2 == n - 1) {
                    continue; // adjacent edges share a vertex; fold-backs were checked above
                }
            }
            let (q0, q1) = seg((r2, k2));
            let Some(m) = meet(p0, p1, q0, q1) else {
                continue;
            };
            match m {
                Meet::Touch(at) if r1 != r2 => touches.push(Touch {
                    at,
                    a: (r1, on_ring(e.data, at)),
                    b: (r2, on_ring((r2, k2), at)),
                }),
                _ if first.is_none_or(|(f, _)| (r2, k2) < f) => first = Some(((r2, k2), m)),
                _ => {}
            }
        }
        if let Some(((r2, k2), m)) = first {
            let (e1, e2) = (rings[r1].orig[k1], rings[r2].orig[k2]);
            let (verb, at) = match m {
                Meet::Cross(at) => ("cross", fmt_point(at)),
                Meet::Touch(at) => ("touch", fmt_point(at)),
                Meet::Overlap(a, b) => (
                    "overlap",
                    format!("from {} to {}", fmt_point(a), fmt_point(b)),
                ),
            };
            if r1 == r2 {
                let at = if matches!(m, Meet::Overlap(..)) {
                    at
                } else {
                    format!("at {at}")
                };
                return Err((
                    r1,
                    format!("self-intersecting ring (edges {e1} and {e2} {verb} {at})"),
                ));
            }
            return Err((
                r2,
                match m {
                    Meet::Overlap(..) => format!(
                        "ring {r2} and ring {r1} share a piece of wall (edge {e2} of ring {r2} and edge {e1} of ring {r1} overlap {at}; rings may touch only at single points)"
                    ),
                    _ => format!(
                        "ring {r2} and ring {r1} {verb} (edge {e2} of ring {r2} and edge {e1} of ring {r1} at {at})"
                    ),
                },
            ));
        }
    }

    for (r, ring) in rings.iter().enumerate() {
        let area = signed_area(&ring.pts);
        if area.is_nan() || area.abs() < MIN_RING_AREA_M2 {
            return Err((r, format!("degenerate ring (zero area: {area:.1e} m2)")));
        }
    }

    // 2. Each touch once per pair of rings and point; rings meeting at a single point may still
    //    cross there (one passing through the other's vertex).
    let mut seen = HashSet::new();
    touches.retain(|t| seen.insert((key(t.at), t.a.0, t.b.0)));
    let around = |(r, on): (usize, OnRing)| {
        let pts = &rings[r].pts;
        let n = pts.len();
        match on {
            OnRing::Vertex(i) => (pts[(i + n - 1) % n], pts[(i + 1) % n]),
            OnRing::Edge(k) => (pts[k], pts[(k + 1) % n]),
        }
    };
    for t in &touches {
        let (a1, a2) = around(t.a);
        let (x1, x2) = around(t.b);
        if in_sector(t.at, a1, a2, x1) != in_sector(t.at, a1, a2, x2) {
            let (ra, rb) = (t.a.0.min(t.b.0), t.a.0.max(t.b.0));
            return Err((
                rb,
                format!(
                    "ring {rb} and ring {ra} cross at {} (one passes through a vertex of the other)",
                    fmt_point(t.at)
                ),
            ));
        }
    }

    // 3. The interior is connected unless the rings and their touch points make a cycle.
    //    Nodes: rings 0..R, then touch points; an edge joins a point to each ring through it.
    let nr = rings.len();
    let mut point_id: HashMap<(u64, u64), usize> = HashMap::new();
    let mut points: Vec<Vec2> = Vec::new();
    let mut parent: Vec<usize> = (0..nr).collect();
    let mut adjacent: Vec<Vec<usize>> = vec![Vec::new(); nr];
    let mut linked = HashSet::new();
    for t in &touches {
        let pid = *point_id.entry(key(t.at)).or_insert_with(|| {
            points.push(t.at);
            parent.push(parent.len());
            adjacent.push(Vec::new());
            parent.len() - 1
        });
        for ring in [t.a.0, t.b.0] {
            if !linked.insert((pid, ring)) {
                continue;
            }
            let (x, y) = (find_root(&mut parent, ring), find_root(&mut parent, pid));
            if x == y {
                return Err(disconnected(&adjacent, nr, &points, ring, pid));
            }
            parent[x] = y;
            adjacent[ring].push(pid);
            adjacent[pid].push(ring);
        }
    }

    // 4. Rings now meet at most once per pair, without crossing: one vertex away from that
    //    point tells which side of another ring a ring lies on.
    let mut touch_of: HashMap<(usize, usize), Vec2> = HashMap::new();
    for t in &touches {
        touch_of.insert((t.a.0.min(t.b.0), t.a.0.max(t.b.0)), t.at);
    }
    let probe = |h: usize, g: usize| {
        let pts = &rings[h].pts;
        match touch_of.get(&(h.min(g), h.max(g))) {
            Some(&at) if at == pts[0] => pts[1],
            _ => pts[0],
        }
    };
    // Point in ring by a ray to the east: the outer ring's edges from an R-tree of its own
    // (a query on all rings' edges would meet every hole on the ray: quadratic for a row of
    // holes), a hole's edges one by one (only holes whose box holds the point are asked).
    let crosses = |p: Vec2, a: Vec2, b: Vec2| {
        let (lo, hi) = if a.north <= b.north { (a, b) } else { (b, a) };
        lo.north <= p.north && p.north < hi.north && orient(lo, hi, p) > 0
    };
    if nr == 1 {
        return Ok(()); // no holes to place
    }
    let outer_tree = RTree::bulk_load(edges.iter().filter(|e| e.data.0 == 0).cloned().collect());
    let x_max = tree
        .as_ref()
        .expect("rings with holes have an R-tree")
        .root()
        .envelope()
        .upper()[0];
    let inside = |p: Vec2, r: usize| {
        let mut inside = false;
        if r == 0 {
            let ray = AABB::from_corners([p.east, p.north], [x_max, p.north]);
            for e in outer_tree.locate_in_envelope_intersecting(&ray) {
                let (a, b) = seg(e.data);
                if crosses(p, a, b) {
                    inside = !inside;
                }
            }
        } else {
            let pts = &rings[r].pts;
            for k in 0..pts.len() {
                if crosses(p, pts[k], pts[(k + 1) % pts.len()]) {
                    inside = !inside;
                }
            }
        }
        inside
    };
    let hole_boxes: RTree<GeomWithData<Rectangle<[f64; 2]>, usize>> = RTree::bulk_load(
        (1..nr)
            .map(|h| {
                let env = ring_box(&rings[h].pts);
                GeomWithData::new(Rectangle::from_aabb(env), h)
            })
            .collect(),
    );
    for (h, hole) in rings.iter().enumerate().skip(1) {
        if !inside(probe(h, 0), 0) {
            return Err((h, "hole is not inside the outer ring (ring 0)".to_string()));
        }
        let pts = &hole.pts;
        let mut around: Vec<usize> = [pts[0], pts[1]]
            .iter()
            .flat_map(|p| hole_boxes.locate_all_at_point(&[p.east, p.north]))
            .map(|b| b.data)
            .filter(|&g| g != h)
            .collect();
        around.sort_unstable();
        around.dedup();
        for g in around {
            if inside(probe(h, g), g) {
                return Err((h, format!("hole lies inside another hole (ring {g})")));
            }
        }
    }
    Ok(())
}

/// The bounding box of a ring's points.
fn ring_box(pts: &[Vec2]) -> AABB<[f64; 2]> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pts {
        lo = [lo[0].min(p.east), lo[1].min(p.north)];
        hi = [hi[0].max(p.east), hi[1].max(p.north)];
    }
    AABB::from_corners(lo, hi)
}

/// The error for the cycle closed by joining `ring` to touch point node `pid` (`adjacent`: the
/// forest so far; nodes below `nr` are rings, the rest touch points).
fn disconnected(
    adjacent: &[Vec<usize>],
    nr: usize,
    points: &[Vec2],
    ring: usize,
    pid: usize,
) -> (usize, String) {
    // The path from pid back to ring in the forest, by breadth-first search.
    let mut from = vec![usize::MAX; adjacent.len()];
    let mut queue = std::collections::VecDeque::from([pid]);
    from[pid] = pid;
    while let Some(u) = queue.pop_front() {
        if u == ring {
            break;
        }
        for &w in &adjacent[u] {
            if from[w] == usize::MAX {
                from[w] = u;
                queue.push_back(w);
            }
        }
    }
    let mut cycle = vec![ring];
    let mut u = ring;
    while u != pid && from[u] != usize::MAX {
        u = from[u];
        cycle.push(u);
    }
    let mut ring_ids: Vec<usize> = cycle.iter().copied().filter(|&u| u < nr).collect();
    let at: Vec<Vec2> = cycle
        .iter()
        .filter(|&&u| u >= nr)
        .map(|&u| points[u - nr])
        .collect();
    ring_ids.sort_unstable();
    ring_ids.dedup();
    let worst = *ring_ids.last().expect("a cycle has rings");
    let message = if ring_ids.len() == 2 {
        format!(
            "ring {} and ring {} touch at {} points ({}), which cuts the polygon's interior in two (rings may touch only where the interior stays connected)",
            ring_ids[1],
            ring_ids[0],
            at.len(),
            fmt_points(&at)
        )
    } else {
        let names: Vec<String> = ring_ids.iter().map(|r| r.to_string()).collect();
        format!(
            "rings {} touch one another in a closed chain (at {}), which cuts off part of the polygon's interior (rings may touch only where the interior stays connected)",
            names.join(", "),
            fmt_points(&at)
        )
    };
    (worst, message)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded stream of numbers in [0, 1) (no random crate in this one's dependencies).
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn scanning_a_small_ring_finds_what_its_r_tree_finds() {
        let mut state = 12;
        let mut refused = 0;
        for case in 0..2000 {
            let n = 3 + case % 30;
            // Points on a coarse grid: crossings, touches, overlaps and fold-backs all occur.
            let raw: Vec<Vec2> = (0..n)
                .map(|_| {
                    let grid = |s: &mut u64| (uniform(s) * 6.0).floor();
                    Vec2::new(grid(&mut state), grid(&mut state))
                })
                .collect();
            let Ok(ring) = clean_chain(&raw, true) else {
                continue;
            };
            let rings = [ring];
            let scanned = check_polygon_scanning(&rings, usize::MAX);
            assert_eq!(scanned, check_polygon_scanning(&rings, 0), "{raw:?}");
            refused += usize::from(scanned.is_err());
        }
        assert!(refused > 100, "{refused}");
    }
}
