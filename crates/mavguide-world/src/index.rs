//! The R-tree over wall segments, and the queries the guidance and the simulator make of it.

use mavguide_core::geometry::{point_segment_distance, segment_segment_distance};
use mavguide_core::{Obstacle, ObstacleId, Vec2};
use rstar::primitives::{GeomWithData, Line};
use rstar::{RTree, AABB};

type Entry = GeomWithData<Line<[f64; 2]>, u32>;

/// A bulk-loaded R-tree of obstacle segments, tagged with their ids.
#[derive(Clone, Debug)]
pub(crate) struct WallIndex {
    tree: RTree<Entry>,
}

fn pt(v: Vec2) -> [f64; 2] {
    [v.east, v.north]
}

impl WallIndex {
    pub(crate) fn new(obstacles: &[Obstacle]) -> Self {
        let entries = obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| GeomWithData::new(Line::new(pt(o.a), pt(o.b)), i as u32))
            .collect();
        Self {
            tree: RTree::bulk_load(entries),
        }
    }

    /// Ids of the obstacles whose bounding box meets the square of half-side `radius` about
    /// `center`, in the tree's order (deterministic for a given map). Allocates nothing: the
    /// sensors call this twice per simulation step.
    pub(crate) fn candidates(&self, center: Vec2, radius: f64) -> impl Iterator<Item = u32> + '_ {
        let valid = !(radius.is_nan() || radius < 0.0 || !center.is_finite());
        let r = if valid { radius } else { 0.0 };
        let c = if valid { center } else { Vec2::default() };
        let half = Vec2::new(r, r);
        let env = AABB::from_corners(pt(c - half), pt(c + half));
        self.tree
            .locate_in_envelope_intersecting(&env)
            .filter(move |_| valid)
            .map(|e| e.data)
    }

    /// The nearest obstacle to `p` by exact distance (core's `point_segment_distance`), lowest
    /// id on ties.
    pub(crate) fn nearest(&self, obstacles: &[Obstacle], p: Vec2) -> Option<(ObstacleId, f64)> {
        if !p.is_finite() {
            return None;
        }
        let mut best: Option<(u32, f64)> = None;
        for (e, d2) in self.tree.nearest_neighbor_iter_with_distance_2(&pt(p)) {
            if let Some((_, bd)) = best {
                // rstar's distance may differ from core's by rounding: look a little further.
                let lim = bd + 1e-9 * (1.0 + bd);
                if d2 > lim * lim {
                    break;
                }
            }
            let o = &obstacles[e.data as usize];
            let d = point_segment_distance(p, o.a, o.b);
            if best.is_none_or(|(bid, bd)| d < bd || (d == bd && e.data < bid)) {
                best = Some((e.data, d));
            }
        }
        best.map(|(id, d)| (ObstacleId(id), d))
    }

    /// The obstacle with the least exact distance to the segment `p0`-`p1`, among those within
    /// `max_dist`; lowest id on ties.
    pub(crate) fn closest_to_segment(
        &self,
        obstacles: &[Obstacle],
        p0: Vec2,
        p1: Vec2,
        max_dist: f64,
    ) -> Option<(ObstacleId, f64)> {
        if max_dist.is_nan() || max_dist < 0.0 || !p0.is_finite() || !p1.is_finite() {
            return None;
        }
        let lo = Vec2::new(p0.east.min(p1.east), p0.north.min(p1.north));
        let hi = Vec2::new(p0.east.max(p1.east), p0.north.max(p1.north));
        let r = Vec2::new(max_dist, max_dist);
        let env = AABB::from_corners(pt(lo - r), pt(hi + r));
        let mut best: Option<(u32, f64)> = None;
        for e in self.tree.locate_in_envelope_intersecting(&env) {
            let o = &obstacles[e.data as usize];
            let d = segment_segment_distance(p0, p1, o.a, o.b);
            if d <= max_dist && best.is_none_or(|(bid, bd)| d < bd || (d == bd && e.data < bid)) {
                best = Some((e.data, d));
            }
        }
        best.map(|(id, d)| (ObstacleId(id), d))
    }
}
