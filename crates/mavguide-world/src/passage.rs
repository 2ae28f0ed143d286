//! Measuring streets: the narrowest free passage between distinct buildings.

use crate::World;
use mavguide_core::geometry::{point_segment_distance, segments_intersect};
use mavguide_core::Vec2;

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
/// Uses the world's R-tree: for every wall, only the walls whose boxes come within a search
/// radius are measured (exactly, segment to segment). The radius starts at 32 m and doubles
/// until some pair of distinct features lies within it, so the result is the exact minimum
/// (ties: the lowest obstacle ids).
pub fn narrowest_passage(world: &World) -> Option<PassageReport> {
    let obstacles = world.obstacles();
    let size = world.bounds().size();
    let diagonal = size.norm().max(1.0);
    let mut radius = 32.0_f64;
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for (i, o) in obstacles.iter().enumerate() {
            let fi = world.obstacle_feature(mavguide_core::ObstacleId(i as u32));
            let centre = (o.a + o.b) * 0.5;
            let half = (o.b.east - o.a.east)
                .abs()
                .max((o.b.north - o.a.north).abs())
                / 2.0;
            for (id, q) in world.candidates_within(centre, half + radius) {
                let j = id.0 as usize;
                if j <= i || world.obstacle_feature(id) == fi {
                    continue;
                }
                let (d, _, _) = closest_points(o.a, o.b, q.a, q.b);
                if d <= radius && best.is_none_or(|(bd, _, _)| d < bd) {
                    best = Some((d, i, j));
                }
            }
        }
        if let Some((d, i, j)) = best {
            let (oi, oj) = (obstacles[i], obstacles[j]);
            let (_, pa, pb) = closest_points(oi.a, oi.b, oj.a, oj.b);
            let fi = world.obstacle_feature(mavguide_core::ObstacleId(i as u32));
            let fj = world.obstacle_feature(mavguide_core::ObstacleId(j as u32));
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
}
