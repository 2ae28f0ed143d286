//! The walls near a moving point, kept between queries: caller-owned scratch for a flight's
//! sensors and collision checks, which ask about nearly the same box every step.
//!
//! A [`NearbyWalls`] holds the grid's answer for a box a margin larger than the one asked.
//! While later boxes lie inside it, they are answered from it: the held walls whose bounding
//! box meets the asked box, by the grid's own closed comparisons, so the answer is exactly the
//! walls the grid would give (every wall whose box meets the asked box meets the held one),
//! only in another order; every caller breaks ties by id. An aircraft at 10 m/s moves 0.1 m a
//! step: with a 2 m margin the index is walked about once every 20 steps instead of every
//! step. Nothing is allocated: the held walls (ids and ends) live in fixed arrays; a neighbourhood with more
//! walls than it holds is answered by the grid every time.

use crate::index::{closest_among, Aabb};
use crate::World;
use mavguide_core::{Obstacle, ObstacleId, Vec2};

/// The most walls a [`NearbyWalls`] holds.
pub const NEARBY_CAPACITY: usize = 192;

/// Walls near a moving point, for [`World::walls_near`] and
/// [`World::closest_wall_to_segment_near`]. One per sequence of queries (per flight and kind
/// of query); for one world only.
#[derive(Clone, Debug)]
pub struct NearbyWalls {
    margin_m: f64,
    /// The box the held walls answer, if any.
    held: Option<Aabb>,
    /// More walls meet `held` than the arrays hold: ask the grid.
    overflow: bool,
    len: usize,
    ids: [u32; NEARBY_CAPACITY],
    /// Each held wall's ends, beside its id: the queries read these, not the world's walls.
    ends: [(Vec2, Vec2); NEARBY_CAPACITY],
}

impl NearbyWalls {
    /// The margin a flight's sensors and checks gather with, metres: an aircraft at 10 m/s
    /// (0.1 m a step) walks the index about once every 20 steps.
    pub const FLIGHT_MARGIN_M: f64 = 2.0;

    /// An empty cache with the [`Self::FLIGHT_MARGIN_M`] margin.
    pub fn for_flight() -> Self {
        Self::new(Self::FLIGHT_MARGIN_M)
    }

    /// An empty cache that gathers a box `margin_m` larger on every side than the one asked
    /// (a margin that is not a finite number >= 0 is taken as 0).
    pub fn new(margin_m: f64) -> Self {
        NearbyWalls {
            margin_m: if margin_m.is_finite() && margin_m >= 0.0 {
                margin_m
            } else {
                0.0
            },
            held: None,
            overflow: false,
            len: 0,
            ids: [0; NEARBY_CAPACITY],
            ends: [(Vec2::default(), Vec2::default()); NEARBY_CAPACITY],
        }
    }

    /// Forgets the held walls, as if new (the next query walks the grid): for a cache reused
    /// by another flight, whose queries then get their answers in a new cache's order.
    pub fn clear(&mut self) {
        self.held = None;
        self.overflow = false;
        self.len = 0;
    }

    /// Makes the held walls cover `b`, walking the grid if they do not.
    fn cover(&mut self, world: &World, b: Aabb) {
        if self.held.is_some_and(|h| h.contains(&b)) {
            return;
        }
        let held = b.grown(self.margin_m);
        self.len = 0;
        self.overflow = false;
        for id in world.index.in_box(&world.obstacles, held) {
            if self.len == NEARBY_CAPACITY {
                self.overflow = true;
                break;
            }
            let o = &world.obstacles[id as usize];
            self.ids[self.len] = id;
            self.ends[self.len] = (o.a, o.b);
            self.len += 1;
        }
        self.held = Some(held);
    }

    /// The walls (id, ends) whose bounding box meets `b` (which [`Self::cover`] covered).
    fn meeting<'a>(&'a self, world: &'a World, b: Aabb) -> Meeting<'a> {
        let from = if self.overflow {
            From::Grid(world.index.in_box(&world.obstacles, b), &world.obstacles)
        } else {
            From::Held {
                ids: &self.ids[..self.len],
                ends: &self.ends[..self.len],
                next: 0,
                b,
            }
        };
        Meeting { from }
    }
}

/// The walls meeting a box: from the held walls, or from the grid.
pub struct Meeting<'a> {
    from: From<'a>,
}

enum From<'a> {
    Held {
        ids: &'a [u32],
        ends: &'a [(Vec2, Vec2)],
        next: usize,
        b: Aabb,
    },
    Grid(crate::index::Candidates<'a>, &'a [Obstacle]),
    Nothing,
}

impl Iterator for Meeting<'_> {
    type Item = (ObstacleId, Vec2, Vec2);

    #[inline]
    fn next(&mut self) -> Option<(ObstacleId, Vec2, Vec2)> {
        match &mut self.from {
            From::Held { ids, ends, next, b } => {
                while *next < ends.len() {
                    let k = *next;
                    *next += 1;
                    let (a, e) = ends[k];
                    if b.met_by(a, e) {
                        return Some((ObstacleId(ids[k]), a, e));
                    }
                }
                None
            }
            From::Grid(g, obstacles) => g.next().map(|id| {
                let o = &obstacles[id as usize];
                (ObstacleId(id), o.a, o.b)
            }),
            From::Nothing => None,
        }
    }
}

impl World {
    /// The walls [`World::candidates_within`] gives (the same walls, in another order), as
    /// (id, one end, the other), answered through `near`, which keeps the walls around the
    /// last queries.
    pub fn walls_near<'a>(
        &'a self,
        near: &'a mut NearbyWalls,
        center: Vec2,
        radius: f64,
    ) -> Meeting<'a> {
        let valid = !(radius.is_nan() || radius < 0.0 || !center.is_finite());
        if !valid {
            return Meeting {
                from: From::Nothing,
            };
        }
        let b = Aabb::around(center, radius);
        near.cover(self, b);
        near.meeting(self, b)
    }

    /// [`World::closest_wall_to_segment`] (the same answer) through `near`.
    pub fn closest_wall_to_segment_near(
        &self,
        near: &mut NearbyWalls,
        p0: Vec2,
        p1: Vec2,
        max_dist: f64,
    ) -> Option<(ObstacleId, f64)> {
        if max_dist.is_nan() || max_dist < 0.0 || !p0.is_finite() || !p1.is_finite() {
            return None;
        }
        let b = Aabb::around_segment(p0, p1, max_dist);
        near.cover(self, b);
        let walls = near.meeting(self, b).map(|(id, a, e)| (id.0, a, e));
        closest_among(walls, p0, p1, max_dist)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BuildOptions, MapFeature, MapGeometry};

    /// `n` square buildings, 30 m apart, eight to a row.
    fn blocks(n: u32) -> World {
        let features = (0..n)
            .map(|i| {
                let (x, y) = (f64::from(i % 8) * 30.0, f64::from(i / 8) * 30.0);
                let ring = vec![
                    Vec2::new(x, y),
                    Vec2::new(x + 12.0, y),
                    Vec2::new(x + 12.0, y + 12.0),
                    Vec2::new(x, y + 12.0),
                ];
                MapFeature {
                    index: i as usize,
                    part: 0,
                    geometry: MapGeometry::Polygon(vec![ring]),
                }
            })
            .collect();
        World::build(features, &BuildOptions::default()).unwrap().0
    }

    fn sorted(mut v: Vec<(u32, Vec2, Vec2)>) -> Vec<(u32, Vec2, Vec2)> {
        v.sort_unstable_by_key(|w| w.0);
        v
    }

    /// Along a winding path, with radii small and large, each answer is the grid's walls and
    /// its closest wall; also with a cache too small to hold them.
    #[test]
    fn answers_are_the_grids_along_a_path() {
        let world = blocks(40);
        for margin in [0.0, 0.5, 2.0, 50.0] {
            let mut near = NearbyWalls::new(margin);
            let mut seg = NearbyWalls::new(margin);
            for k in 0..3000u32 {
                let t = f64::from(k) * 0.1;
                let p = Vec2::new(
                    100.0 + 90.0 * (t * 0.05).sin(),
                    70.0 + 60.0 * (t * 0.031).cos(),
                );
                let q = p + Vec2::new(0.07, -0.05);
                let r = [0.0, 0.5, 3.0, 20.0, 45.0][(k % 5) as usize];
                let via: Vec<(u32, Vec2, Vec2)> = world
                    .walls_near(&mut near, p, r)
                    .map(|(i, a, b)| (i.0, a, b))
                    .collect();
                let direct: Vec<(u32, Vec2, Vec2)> = world
                    .candidates_within(p, r)
                    .map(|(i, o)| (i.0, o.a, o.b))
                    .collect();
                assert_eq!(sorted(via), sorted(direct), "margin {margin}, step {k}");
                assert_eq!(
                    world.closest_wall_to_segment_near(&mut seg, p, q, r),
                    world.closest_wall_to_segment(p, q, r),
                    "margin {margin}, step {k}"
                );
            }
        }
    }

    #[test]
    fn a_full_cache_asks_the_grid() {
        let world = blocks(64);
        let mut near = NearbyWalls::new(1000.0);
        let p = Vec2::new(100.0, 60.0);
        let via: Vec<(u32, Vec2, Vec2)> = world
            .walls_near(&mut near, p, 10.0)
            .map(|(i, a, b)| (i.0, a, b))
            .collect();
        assert!(
            near.overflow,
            "256 walls within 1 km: more than the cache holds"
        );
        let direct: Vec<(u32, Vec2, Vec2)> = world
            .candidates_within(p, 10.0)
            .map(|(i, o)| (i.0, o.a, o.b))
            .collect();
        assert_eq!(sorted(via), sorted(direct));
        assert!(world
            .walls_near(&mut near, Vec2::new(f64::NAN, 0.0), 10.0)
            .next()
            .is_none());
    }
}
