//! Measuring streets: the narrowest free passage between distinct buildings.

use crate::World;
use mavguide_core::geometry::{point_segment_distance, segments_intersect};
use mavguide_core::Vec2;
use rstar::primitives::{GeomWithData, Line, Rectangle};
use rstar::{RTree, RTreeObject, AABB};
use std::collections::BTreeMap;

/// The narrowest gap between walls of two distinct features of a map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassageReport {
    /// The gap, metres (0 if walls of two features touch or cross).
    pub narrowest_m: f64,
    /// The two features' indices (the lower first).
    pub between: (usize, usize),
    /// The closest points, on the first and the second feature's wall.
    pub at: (Vec2, Vec2),
}

/// The closest points of two segments and their distance.
fn closest_points(p0: Vec2, p1: Vec2, q0: Vec2, q1: Vec2) -> (f64, Vec2, Vec2) {
    if segments_intersect(p0, p1, q0, q1) {
        let (r, s) = (p1 - p0, q1 - q0);
        let denom = r.cross(s);
        let x = if denom != 0.0 {
            p0 + r * ((q0 - p0).cross(s) / denom)
        } else {
            // Collinear overlap: any shared endpoint.
            [p0, p1, q0, q1]
                .into_iter()
                .find(|&c| {
                    point_segment_distance(c, p0, p1) == 0.0
                        && point_segment_distance(c, q0, q1) == 0.0
                })
                .unwrap_or(p0)
        };
        return (0.0, x, x);
    }
    let project = |c: Vec2, a: Vec2, b: Vec2| {
        let e = b - a;
        let len2 = e.dot(e);
        let t = if len2 == 0.0 {
            0.0
        } else {
            ((c - a).dot(e) / len2).clamp(0.0, 1.0)
        };
        a + e * t
    };
    let cands = [
        (p0, project(p0, q0, q1)),
        (p1, project(p1, q0, q1)),
        (project(q0, p0, p1), q0),
        (project(q1, p0, p1), q1),
    ];
    let mut best = (f64::INFINITY, p0, q0);
    for (a, b) in cands {
        let d = a.distance(b);
        if d < best.0 {
            best = (d, a, b);
        }
    }
    best
}

/// The least distance between walls of distinct features (buildings or free-standing walls) of
/// `world`, or `None` when the map has fewer than two features.
///
/// Feature by feature: an R-tree of each feature's walls and one of the features' boxes, so
/// that only pairs of features whose boxes come within the search radius are measured, and only
/// the walls of one near each wall of the other (exactly, segment to segment); the walls of one
/// feature are never compared with each other, however many it has. The radius starts at 32 m,
/// shrinks to the best gap found so far, and doubles until some pair lies within it, so the
/// result is the exact minimum (ties: the lowest obstacle ids).
pub fn narrowest_passage(world: &World) -> Option<PassageReport> {
    let obstacles = world.obstacles();
    let feature_of = |i: usize| world.obstacle_feature(mavguide_core::ObstacleId(i as u32));
    let mut by_feature: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for i in 0..obstacles.len() {
        by_feature.entry(feature_of(i)).or_default().push(i);
    }
    if by_feature.len() < 2 {
        return None;
    }
    let line = |i: usize| {
        let o = &obstacles[i];
        GeomWithData::new(Line::new([o.a.east, o.a.north], [o.b.east, o.b.north]), i)
    };
    // (feature, its walls' tree, its box), in feature order.
    let features: Vec<(usize, RTree<Wall>, AABB<[f64; 2]>)> = by_feature
        .into_iter()
        .map(|(f, walls)| {
            let tree = RTree::bulk_load(walls.into_iter().map(line).collect());
            let env = tree.root().envelope();
            (f, tree, env)
        })
        .collect();
    let boxes: RTree<GeomWithData<Rectangle<[f64; 2]>, usize>> = RTree::bulk_load(
        features
            .iter()
            .enumerate()
            .map(|(k, (_, _, env))| GeomWithData::new(Rectangle::from_aabb(*env), k))
            .collect(),
    );
    let diagonal = world.bounds().size().norm().max(1.0);
    let grow = |env: &AABB<[f64; 2]>, r: f64| {
        let (lo, hi) = (env.lower(), env.upper());
        AABB::from_corners([lo[0] - r, lo[1] - r], [hi[0] + r, hi[1] + r])
    };
    let mut radius = 32.0_f64;
    loop {
        // (gap, lower obstacle id, higher obstacle id)
        let mut best: Option<(f64, usize, usize)> = None;
        let better = |d: f64, i: usize, j: usize, best: &Option<(f64, usize, usize)>| {
            let (i, j) = (i.min(j), i.max(j));
            best.is_none_or(|(bd, bi, bj)| d < bd || (d == bd && (i, j) < (bi, bj)))
        };
        for (a, (_, ta, ea)) in features.iter().enumerate() {
            for cand in boxes.locate_in_envelope_intersecting(&grow(ea, radius)) {
                let b = cand.data;
                if b <= a {
                    continue;
                }
                let tb = &features[b].1;
                // Each wall of the feature with fewer walls against the other's near it.
                let (small, large) = if ta.size() <= tb.size() {
                    (ta, tb)
                } else {
                    (tb, ta)
                };
                for w in small.iter() {
                    let r = best.map_or(radius, |(d, _, _)| d.min(radius));
                    let env = grow(&w.geom().envelope(), r);
                    let (p0, p1) = (obstacles[w.data].a, obstacles[w.data].b);
                    for q in large.locate_in_envelope_intersecting(&env) {
                        let (q0, q1) = (obstacles[q.data].a, obstacles[q.data].b);
                        let (d, _, _) = closest_points(p0, p1, q0, q1);
                        if d <= radius && better(d, w.data, q.data, &best) {
                            best = Some((d, w.data.min(q.data), w.data.max(q.data)));
                        }
                    }
                }
            }
        }
        if let Some((d, i, j)) = best {
            let (oi, oj) = (obstacles[i], obstacles[j]);
            let (_, pa, pb) = closest_points(oi.a, oi.b, oj.a, oj.b);
            let (fi, fj) = (feature_of(i), feature_of(j));
            let (between, at) = if fi <= fj {
                ((fi, fj), (pa, pb))
            } else {
                ((fj, fi), (pb, pa))
            };
            return Some(PassageReport {
                narrowest_m: d,
                between,
                at,
            });
        }
        if radius > 2.0 * diagonal {
            return None;
        }
        radius *= 2.0;
    }
}

/// A wall in a feature's R-tree, with its obstacle id.
type Wall = GeomWithData<Line<[f64; 2]>, usize>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BuildOptions, MapFeature, MapGeometry};

    fn square(index: usize, x: f64, y: f64, w: f64, h: f64) -> MapFeature {
        MapFeature {
            index,
            part: 0,
            geometry: MapGeometry::Polygon(vec![vec![
                Vec2::new(x, y),
                Vec2::new(x + w, y),
                Vec2::new(x + w, y + h),
                Vec2::new(x, y + h),
            ]]),
        }
    }

    #[test]
    fn two_buildings_with_a_known_gap() {
        // Building 0: 0..40 east; building 1 starts at 63.5 east, overlapping in north: gap 23.5.
        let features = vec![
            square(0, 0.0, 0.0, 40.0, 30.0),
            square(1, 63.5, 10.0, 20.0, 50.0),
        ];
        let (world, warnings) = World::build(features, &BuildOptions::default()).unwrap();
        assert!(warnings.is_empty());
        let r = narrowest_passage(&world).unwrap();
        assert!((r.narrowest_m - 23.5).abs() < 1e-9, "{r:?}");
        assert_eq!(r.between, (0, 1));
        assert!((r.at.0.east - 40.0).abs() < 1e-9 && (r.at.1.east - 63.5).abs() < 1e-9);
        assert!((r.at.0.distance(r.at.1) - 23.5).abs() < 1e-9);
    }

    #[test]
    fn far_apart_buildings_and_a_diagonal_gap() {
        // Corner to corner: (10,10) to (110,110) is 141.42 m, beyond the first search radius.
        let features = vec![
            square(0, 0.0, 0.0, 10.0, 10.0),
            square(1, 110.0, 110.0, 10.0, 10.0),
        ];
        let (world, _) = World::build(features, &BuildOptions::default()).unwrap();
        let r = narrowest_passage(&world).unwrap();
        assert!((r.narrowest_m - 100.0 * 2f64.sqrt()).abs() < 1e-9, "{r:?}");
        assert_eq!(r.at.0, Vec2::new(10.0, 10.0));
    }

    #[test]
    fn a_single_building_has_no_passage() {
        let (world, _) = World::build(
            vec![square(0, 0.0, 0.0, 10.0, 10.0)],
            &BuildOptions::default(),
        )
        .unwrap();
        assert_eq!(narrowest_passage(&world), None);
    }

    /// Every pair of walls of distinct features: the definition.
    fn brute_force(world: &World) -> Option<f64> {
        let obs = world.obstacles();
        let f = |i: usize| world.obstacle_feature(mavguide_core::ObstacleId(i as u32));
        let mut best: Option<f64> = None;
        for i in 0..obs.len() {
            for j in i + 1..obs.len() {
                if f(i) != f(j) {
                    let (d, _, _) = closest_points(obs[i].a, obs[i].b, obs[j].a, obs[j].b);
                    best = Some(best.map_or(d, |b| b.min(d)));
                }
            }
        }
        best
    }

    #[test]
    fn the_narrowest_passage_is_the_brute_force_minimum() {
        // Seeded layouts of squares and slanted walls, near and far, including gaps beyond the
        // first search radius.
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..40 {
            let spread = if case % 4 == 0 { 400.0 } else { 60.0 };
            let mut features = Vec::new();
            let n = 2 + (rnd() * 6.0) as usize;
            let mut placed: Vec<(f64, f64, f64)> = Vec::new();
            while features.len() < n {
                let (x, y, w) = (rnd() * spread, rnd() * spread, 2.0 + rnd() * 10.0);
                // Squares that do not overlap (a map's buildings may touch, not overlap).
                if placed.iter().any(|&(px, py, pw)| {
                    x < px + pw + 0.1 && px < x + w + 0.1 && y < py + pw + 0.1 && py < y + w + 0.1
                }) {
                    continue;
                }
                placed.push((x, y, w));
                features.push(square(features.len(), x, y, w, w));
            }
            let (world, _) = World::build(features, &BuildOptions::default()).unwrap();
            let got = narrowest_passage(&world).map(|p| p.narrowest_m);
            let want = brute_force(&world);
            match (got, want) {
                (Some(g), Some(w)) => assert!((g - w).abs() < 1e-9, "case {case}: {g} vs {w}"),
                (g, w) => assert_eq!(g, w, "case {case}"),
            }
        }
    }

    #[test]
    fn one_building_of_many_walls_is_not_compared_with_itself() {
        // A many-sided building beside a small one: the answer is the gap between them.
        let ring: Vec<Vec2> = (0..20_000)
            .map(|k| {
                let a = k as f64 / 20_000.0 * core::f64::consts::TAU;
                Vec2::new(50.0 * a.cos(), 50.0 * a.sin())
            })
            .collect();
        let features = vec![
            MapFeature {
                index: 0,
                part: 0,
                geometry: MapGeometry::Polygon(vec![ring]),
            },
            square(1, 53.0, -1.0, 2.0, 2.0),
        ];
        let (world, _) = World::build(features, &BuildOptions::default()).unwrap();
        let p = narrowest_passage(&world).unwrap();
        assert_eq!(p.between, (0, 1));
        assert!((p.narrowest_m - 3.0).abs() < 1e-3, "{p:?}");
    }
}
