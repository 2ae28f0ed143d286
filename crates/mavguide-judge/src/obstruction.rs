//! The inflated map the path search must keep out of, and its index.
//!
//! `Q` is the set of points within `test_radius_m` of a wall, together with every convex
//! corner's [`Cap`] polygon (built at `vertex_radius_m`, shrunk by `slack_m`). Path vertices
//! are the caps' outer vertices at `vertex_radius_m = clearance + 2 slack`, so they sit
//! `slack_m` outside `Q`, and an edge that runs along a cap or parallel to a wall at the vertex
//! radius passes the test despite rounding; anything that passes keeps more than
//! `clearance + slack` from every wall.

use mavguide_core::geometry::segment_segment_distance;
use mavguide_core::Vec2;
use mavguide_world::World;
use rstar::{RTree, RTreeObject, SelectionFunction, AABB};

use crate::corners::{caps, Cap};
use crate::geom::{segment_meets_box, segment_meets_convex};

/// One thing a path segment may not meet: a wall (within the test radius) or a cap.
#[derive(Clone, Copy, Debug)]
struct Blocker {
    lo: [f64; 2],
    hi: [f64; 2],
    /// Index into the walls, or the number of walls plus the index of a cap.
    item: u32,
}

impl RTreeObject for Blocker {
    type Envelope = AABB<[f64; 2]>;
    fn envelope(&self) -> Self::Envelope {
        AABB::from_corners(self.lo, self.hi)
    }
}

/// The inflated map: walls, caps, and an R-tree over both.
#[derive(Clone, Debug)]
pub(crate) struct Obstruction {
    /// The clearance asked for, metres.
    pub clearance_m: f64,
    /// Radius of the caps' tangent circles, where path vertices are: clearance + 2 slack.
    pub vertex_radius_m: f64,
    /// A segment is blocked when within this of a wall: clearance + slack.
    pub test_radius_m: f64,
    walls: Vec<(Vec2, Vec2)>,
    caps: Vec<Cap>,
    /// Half-planes of every cap shrunk by the slack; cap `i` is `planes[start[i]..start[i+1]]`.
    planes: Vec<(Vec2, f64)>,
    start: Vec<usize>,
    tree: RTree<Blocker>,
}

/// Visits the blockers whose boxes the segment meets and yields those it really meets.
struct SegmentProbe<'a> {
    obs: &'a Obstruction,
    p: Vec2,
    q: Vec2,
}

impl SelectionFunction<Blocker> for SegmentProbe<'_> {
    fn should_unpack_parent(&self, envelope: &AABB<[f64; 2]>) -> bool {
        segment_meets_box(self.p, self.q, envelope.lower(), envelope.upper())
    }
    fn should_unpack_leaf(&self, leaf: &Blocker) -> bool {
        segment_meets_box(self.p, self.q, leaf.lo, leaf.hi)
            && self.obs.item_blocks(leaf.item as usize, self.p, self.q)
    }
}

impl Obstruction {
    /// The inflated map of `world` for `clearance_m` (finite, not negative: checked by the
    /// caller).
    pub fn new(world: &World, clearance_m: f64) -> Self {
        let b = world.bounds();
        let extent = [b.min.east, b.min.north, b.max.east, b.max.north]
            .iter()
            .fold(0.0_f64, |m, x| m.max(x.abs()));
        // Rounding allowance: `1e-9 m + 1e-14 x` the largest coordinate of the map.
        let slack_m = 1e-9 + 1e-14 * extent;
        let vertex_radius_m = clearance_m + 2.0 * slack_m;
        let test_radius_m = clearance_m + slack_m;
        let walls: Vec<(Vec2, Vec2)> = world.obstacles().iter().map(|o| (o.a, o.b)).collect();
        let caps = caps(world.obstacles());
        let mut planes = Vec::new();
        let mut start = vec![0];
        for c in &caps {
            let first = planes.len();
            c.planes(vertex_radius_m, &mut planes);
            // Shrink the tangent lines (not the two closing normals, which lie in the walls'
            // own clearance band) by the slack.
            for (_, h) in &mut planes[first..first + c.pieces + 1] {
                *h -= slack_m;
            }
            start.push(planes.len());
        }
        let pad = test_radius_m + slack_m;
        let mut items: Vec<Blocker> = walls
            .iter()
            .enumerate()
            .map(|(i, &(a, b))| Blocker {
                lo: [a.east.min(b.east) - pad, a.north.min(b.north) - pad],
                hi: [a.east.max(b.east) + pad, a.north.max(b.north) + pad],
                item: i as u32,
            })
            .collect();
        items.extend(caps.iter().enumerate().map(|(i, c)| {
            let (lo, hi) = c.envelope(vertex_radius_m);
            Blocker {
                lo: [lo[0] - slack_m, lo[1] - slack_m],
                hi: [hi[0] + slack_m, hi[1] + slack_m],
                item: (walls.len() + i) as u32,
            }
        }));
        Self {
            clearance_m,
            vertex_radius_m,
            test_radius_m,
            walls,
            caps,
            planes,
            start,
            tree: RTree::bulk_load(items),
        }
    }

    /// Every cap, in a deterministic order.
    pub fn caps(&self) -> &[Cap] {
        &self.caps
    }

    /// Does blocker `item` (a wall index, or walls + cap index) meet the segment `p`-`q`?
    fn item_blocks(&self, item: usize, p: Vec2, q: Vec2) -> bool {
        match self.walls.get(item) {
            Some(&(a, b)) => segment_segment_distance(p, q, a, b) <= self.test_radius_m,
            None => {
                let c = item - self.walls.len();
                segment_meets_convex(p, q, &self.planes[self.start[c]..self.start[c + 1]])
            }
        }
    }

    /// True when the segment `p`-`q` meets `Q`: comes within the test radius of a wall or
    /// into a cap. An R-tree query, stopping at the first blocker found.
    pub fn segment_blocked(&self, p: Vec2, q: Vec2) -> bool {
        self.first_blocker(p, q).is_some()
    }

    /// The first blocker [`Self::segment_blocked`] finds, as an id for [`Self::blocks`].
    pub fn first_blocker(&self, p: Vec2, q: Vec2) -> Option<u32> {
        self.tree
            .locate_with_selection_function(SegmentProbe { obs: self, p, q })
            .next()
            .map(|b| b.item)
    }

    /// Does blocker `id` (from [`Self::first_blocker`]) meet the segment `p`-`q`? One exact
    /// test: a cheap first try with the blocker of a neighbouring edge.
    pub fn blocks(&self, id: u32, p: Vec2, q: Vec2) -> bool {
        self.item_blocks(id as usize, p, q)
    }

    /// True when the point `p` is in `Q`.
    pub fn point_blocked(&self, p: Vec2) -> bool {
        self.segment_blocked(p, p)
    }

    /// [`Self::segment_blocked`] by a scan of every wall and every cap, for the reference.
    pub fn segment_blocked_scan(&self, p: Vec2, q: Vec2) -> bool {
        (0..self.walls.len() + self.caps.len()).any(|i| self.item_blocks(i, p, q))
    }
}
