//! Projection, bbox clipping, merging into blocks and clean-up (crate docs, steps 2-6).

use geo::{
    orient::Direction, unary_union, Area, BooleanOps, BoundingRect, Contains, Coord, Distance,
    Euclidean, InteriorPoint, Intersects, LineString, MultiPolygon, Orient, Polygon, Rect,
};
use mavguide_core::Vec2;
use mavguide_world::{BuildOptions, MapFeature, MapGeometry, World};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};

use crate::assemble::Footprint;
use crate::{ImportReport, OsmOptions, Projection};

/// Points closer than this to their neighbour are merged, metres (`World::build` rejects edges
/// shorter than 1 mm).
const MIN_EDGE_M: f64 = 1e-3;
/// Rings with less area than this are slivers and dropped, m².
const MIN_AREA_M2: f64 = 1.0;
/// Footprints this close count as touching whatever the merge gap, metres: rounding in the
/// booleans, and projected parallels being curves while OSM edges are chords (about 30 µm
/// off over 30 m in Helsinki).
const TOUCH_M: f64 = 1e-3;
/// The bbox edges are cut into pieces of at most this many degrees before projection.
const BBOX_STEP_DEG: f64 = 5e-4;

/// One footprint polygon (after clipping) and the building it came from.
struct Part {
    poly: Polygon<f64>,
    building: usize,
}

/// Steps 2-6: projected, clipped (to `clip`, W,S,E,N degrees), merged, cleaned blocks as map
/// features; fills in
/// `buildings_kept`, `block_sources`, `unreachable_courtyards` and `skipped`.
pub(crate) fn build_blocks(
    footprints: Vec<Footprint>,
    opts: &OsmOptions,
    clip: Option<(f64, f64, f64, f64)>,
    origin: (f64, f64),
    project: Projection<'_>,
    report: &mut ImportReport,
) -> Vec<MapFeature> {
    let to_local = |&(lat, lon): &(f64, f64)| {
        let v = project(lat, lon, origin.0, origin.1);
        Coord {
            x: v.east,
            y: v.north,
        }
    };
    let ring = |r: &Vec<(f64, f64)>| LineString::new(r.iter().map(to_local).collect());
    let bbox = clip.map(|b| bbox_polygon(b, &to_local));
    let bbox_rect = bbox.as_ref().and_then(|b| b.bounding_rect());

    let mut parts: Vec<Part> = Vec::new();
    let mut kept = vec![false; footprints.len()];
    for (bi, fp) in footprints.iter().enumerate() {
        let outers: Vec<LineString<f64>> = fp.outers.iter().map(ring).collect();
        let inners: Vec<LineString<f64>> = fp.inners.iter().map(ring).collect();
        if outers
            .iter()
            .chain(&inners)
            .flat_map(|r| r.0.iter())
            .any(|c| !(c.x.is_finite() && c.y.is_finite()))
        {
            report.skipped.push(format!(
                "{}: projection gave non-finite coordinates",
                fp.source
            ));
            continue;
        }
        let polys = attach_holes(&fp.source, outers, inners, &mut report.skipped);
        for poly in polys {
            // OSM rings run either way round; geo's booleans want outer rings counter-clockwise
            // and holes clockwise.
            let poly = poly.orient(Direction::Default);
            // Booleans snap coordinates to a grid of their own, so footprints are only put
            // through one here when the bbox cuts them: shared nodes must stay identical.
            let pieces: MultiPolygon<f64> = match (&bbox, &bbox_rect) {
                (Some(b), Some(r)) => match poly.bounding_rect() {
                    Some(pr) if pr.intersects(r) => {
                        if b.contains(&poly) {
                            MultiPolygon::new(vec![poly])
                        } else {
                            poly.intersection(b)
                        }
                    }
                    _ => continue,
                },
                _ => MultiPolygon::new(vec![poly]),
            };
            for piece in pieces {
                if piece.unsigned_area() >= MIN_AREA_M2 {
                    kept[bi] = true;
                    parts.push(Part {
                        poly: piece,
                        building: bi,
                    });
                }
            }
        }
    }
    report.buildings_kept = kept.iter().filter(|&&k| k).count();

    let groups = group_parts(&mut parts, opts.merge_gap_m);
    let mut features = Vec::new();
    for group in groups {
        let mut sources: Vec<usize> = group.iter().map(|&i| parts[i].building).collect();
        sources.sort_unstable();
        sources.dedup();
        let names: Vec<String> = sources
            .iter()
            .map(|&b| footprints[b].source.clone())
            .collect();
        let united = unary_union(group.iter().map(|&i| &parts[i].poly));
        for poly in united {
            let Some(rings) = clean_polygon(&poly) else {
                continue;
            };
            let index = features.len();
            let Some(rings) = validated(index, rings, &names, &mut report.skipped) else {
                continue;
            };
            for hole in &rings[1..] {
                report
                    .unreachable_courtyards
                    .push((index, ring_area(hole).abs()));
            }
            report.block_sources.push(names.clone());
            features.push(MapFeature {
                index,
                part: 0,
                geometry: MapGeometry::Polygon(rings),
            });
        }
    }
    features
}

/// The bbox as a polygon in local metres, its edges densified along parallels and meridians.
fn bbox_polygon(
    (w, s, e, n): (f64, f64, f64, f64),
    to_local: &dyn Fn(&(f64, f64)) -> Coord<f64>,
) -> Polygon<f64> {
    let steps = (((e - w).max(n - s) / BBOX_STEP_DEG).ceil() as usize).clamp(1, 2000);
    let mut pts = Vec::with_capacity(4 * steps + 1);
    let lerp = |a: f64, b: f64, k: usize| a + (b - a) * k as f64 / steps as f64;
    for k in 0..steps {
        pts.push((s, lerp(w, e, k)));
    }
    for k in 0..steps {
        pts.push((lerp(s, n, k), e));
    }
    for k in 0..steps {
        pts.push((n, lerp(e, w, k)));
    }
    for k in 0..steps {
        pts.push((lerp(n, s, k), w));
    }
    pts.push((s, w));
    Polygon::new(LineString::new(pts.iter().map(to_local).collect()), vec![])
        .orient(Direction::Default)
}

/// Polygons of one building: each outer ring with the inner rings whose interior point lies
/// in it (the smallest such outer); inner rings in no outer ring are dropped and reported.
fn attach_holes(
    source: &str,
    outers: Vec<LineString<f64>>,
    inners: Vec<LineString<f64>>,
    skipped: &mut Vec<String>,
) -> Vec<Polygon<f64>> {
    let shells: Vec<Polygon<f64>> = outers
        .into_iter()
        .map(|r| Polygon::new(r, vec![]))
        .collect();
    let areas: Vec<f64> = shells.iter().map(|p| p.unsigned_area()).collect();
    let mut holes: Vec<Vec<LineString<f64>>> = vec![Vec::new(); shells.len()];
    for (k, inner) in inners.into_iter().enumerate() {
        let probe = Polygon::new(inner.clone(), vec![]).interior_point();
        let home = probe.and_then(|p| {
            (0..shells.len())
                .filter(|&o| shells[o].contains(&p))
                .min_by(|&a, &b| areas[a].total_cmp(&areas[b]))
        });
        match home {
            Some(o) => holes[o].push(inner),
            None => skipped.push(format!(
                "{source}: inner ring {k} lies in no outer ring; dropped"
            )),
        }
    }
    shells
        .into_iter()
        .zip(holes)
        .map(|(shell, holes)| Polygon::new(shell.into_inner().0, holes))
        .collect()
}

fn rect_of(r: Rect<f64>, grow: f64) -> Rectangle<[f64; 2]> {
    Rectangle::from_corners(
        [r.min().x - grow, r.min().y - grow],
        [r.max().x + grow, r.max().y + grow],
    )
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Groups parts that overlap, touch or lie within `gap` of each other (transitively), snapping
/// the vertices of every such pair onto each other's boundary (crate docs, step 4): a pair
/// may touch at a shared node yet run a hair apart elsewhere.
/// Groups are returned in the order of their first part, parts in ascending order.
fn group_parts(parts: &mut [Part], gap: f64) -> Vec<Vec<usize>> {
    let n = parts.len();
    let grow = gap.max(TOUCH_M) / 2.0 + TOUCH_M;
    let entries: Vec<GeomWithData<Rectangle<[f64; 2]>, usize>> = parts
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            p.poly
                .bounding_rect()
                .map(|r| GeomWithData::new(rect_of(r, grow), i))
        })
        .collect();
    let tree = RTree::bulk_load(entries.clone());
    let mut parent: Vec<usize> = (0..n).collect();
    let mut near = Vec::new();
    for e in &entries {
        let i = e.data;
        let env = AABB::from_corners(e.geom().lower(), e.geom().upper());
        let mut cands: Vec<usize> = tree
            .locate_in_envelope_intersecting(&env)
            .map(|c| c.data)
            .filter(|&j| j > i)
            .collect();
        cands.sort_unstable();
        for j in cands {
            let d = Euclidean.distance(&parts[i].poly, &parts[j].poly);
            if d <= gap.max(TOUCH_M) {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a.max(b)] = a.min(b);
                near.push((i, j));
            }
        }
    }
    for (i, j) in near {
        let target = parts[i].poly.clone();
        snap(&mut parts[j].poly, &target, gap);
        let target = parts[j].poly.clone();
        snap(&mut parts[i].poly, &target, gap);
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut group_of = vec![usize::MAX; n];
    for i in 0..n {
        let root = find(&mut parent, i);
        if group_of[root] == usize::MAX {
            group_of[root] = groups.len();
            groups.push(Vec::new());
        }
        groups[group_of[root]].push(i);
    }
    groups
}

/// The closest point to `p` on segment `a`-`b`.
fn closest_on_segment(p: Coord<f64>, a: Coord<f64>, b: Coord<f64>) -> Coord<f64> {
    let ab = b - a;
    let len2 = ab.x * ab.x + ab.y * ab.y;
    if len2 == 0.0 {
        return a;
    }
    let t = (((p - a).x * ab.x + (p - a).y * ab.y) / len2).clamp(0.0, 1.0);
    a + ab * t
}

/// Moves every vertex of `moving` that lies outside `target` and within `gap` of its boundary
/// onto the closest point of that boundary.
fn snap(moving: &mut Polygon<f64>, target: &Polygon<f64>, gap: f64) {
    let segs: Vec<(Coord<f64>, Coord<f64>)> = std::iter::once(target.exterior())
        .chain(target.interiors())
        .flat_map(|r| r.lines().map(|l| (l.start, l.end)))
        .collect();
    let shift = |c: &mut Coord<f64>| {
        if target.contains(&geo::Point(*c)) {
            return;
        }
        let mut best: Option<(f64, Coord<f64>)> = None;
        for &(a, b) in &segs {
            let q = closest_on_segment(*c, a, b);
            let d = ((q.x - c.x).powi(2) + (q.y - c.y).powi(2)).sqrt();
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, q));
            }
        }
        if let Some((d, q)) = best {
            if d > 0.0 && d <= gap.max(TOUCH_M) {
                *c = q;
            }
        }
    };
    moving.exterior_mut(|r| r.0.iter_mut().for_each(shift));
    moving.interiors_mut(|rs| {
        for r in rs {
            r.0.iter_mut().for_each(shift);
        }
    });
}

fn ring_area(r: &[Vec2]) -> f64 {
    let n = r.len();
    (0..n).map(|k| r[k].cross(r[(k + 1) % n])).sum::<f64>() / 2.0
}

/// A ring without its closing point, near-duplicate points (< 1 mm apart) and spikes
/// (vertices where the ring folds back, the nearer neighbour less than 1 mm off the line of
/// the longer edge);
/// `None` if less than 1 m² is left.
fn clean_ring(ring: &LineString<f64>) -> Option<Vec<Vec2>> {
    let mut pts: Vec<Vec2> = ring.0.iter().map(|c| Vec2::new(c.x, c.y)).collect();
    if pts.len() > 1 && pts.first() == pts.last() {
        pts.pop();
    }
    loop {
        let n = pts.len();
        if n < 3 {
            return None;
        }
        let mut drop = None;
        for k in 0..n {
            let (p, v, q) = (pts[(k + n - 1) % n], pts[k], pts[(k + 1) % n]);
            if v.distance(p) < MIN_EDGE_M {
                drop = Some(k);
                break;
            }
            let (u, w) = (p - v, q - v);
            // How far the nearer neighbour lies off the line of the longer edge.
            let off_line = u.cross(w).abs() / u.norm().max(w.norm());
            if u.dot(w) > 0.0 && off_line < MIN_EDGE_M {
                drop = Some(k);
                break;
            }
        }
        match drop {
            Some(k) => {
                pts.remove(k);
            }
            None => break,
        }
    }
    (ring_area(&pts).abs() >= MIN_AREA_M2).then_some(pts)
}

/// The cleaned rings of a polygon (outer first), or `None` if its outer ring is a sliver.
fn clean_polygon(poly: &Polygon<f64>) -> Option<Vec<Vec<Vec2>>> {
    let mut rings = vec![clean_ring(poly.exterior())?];
    rings.extend(poly.interiors().iter().filter_map(clean_ring));
    Some(rings)
}

/// The block's rings if `World::build` accepts them; else without holes if that is accepted
/// (reported); else `None` (reported).
fn validated(
    index: usize,
    rings: Vec<Vec<Vec2>>,
    sources: &[String],
    skipped: &mut Vec<String>,
) -> Option<Vec<Vec<Vec2>>> {
    let check = |rings: &Vec<Vec<Vec2>>| {
        World::build(
            vec![MapFeature {
                index,
                part: 0,
                geometry: MapGeometry::Polygon(rings.clone()),
            }],
            &BuildOptions::default(),
        )
        .map(|_| ())
    };
    let who = sources.join(", ");
    match check(&rings) {
        Ok(()) => Some(rings),
        Err(e) if rings.len() > 1 => {
            let solid = vec![rings[0].clone()];
            match check(&solid) {
                Ok(()) => {
                    skipped.push(format!(
                        "block of {who}: its courtyards were rejected ({}); filled in",
                        e.problem
                    ));
                    Some(solid)
                }
                Err(e2) => {
                    skipped.push(format!(
                        "block of {who}: rejected ({}); left out",
                        e2.problem
                    ));
                    None
                }
            }
        }
        Err(e) => {
            skipped.push(format!(
                "block of {who}: rejected ({}); left out",
                e.problem
            ));
            None
        }
    }
}
