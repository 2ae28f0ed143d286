//! Shortest paths with clearance: the caps' vertices, an index over them, and a windowed A*
//! with lazy edge checks (see the crate docs for the definitions and why it is exact).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use mavguide_core::Vec2;
use mavguide_world::World;
use rstar::primitives::GeomWithData;
use rstar::{RTree, SelectionFunction, AABB};

use crate::geom::{box_meets_half_plane, point_box_distance};
use crate::obstruction::Obstruction;

/// The first window is the ellipse of paths up to `INITIAL_WINDOW_RATIO x` the straight
/// distance plus [`INITIAL_WINDOW_PAD_M`]; each failed window doubles. Tuning only: the answer
/// is the same for any values.
pub const INITIAL_WINDOW_RATIO: f64 = 1.25;
/// See [`INITIAL_WINDOW_RATIO`], metres.
pub const INITIAL_WINDOW_PAD_M: f64 = 25.0;
/// The search from the target side takes one step for this many of the search from the start:
/// enough to notice quickly that a target is shut in (an enclosed courtyard), little enough to
/// cost a fraction of the work otherwise.
const PROBE_EVERY: usize = 4;
/// Relative tolerance of the turn-direction test at a vertex (lenient: only speed depends on it).
const TURN_TOL: f64 = 1e-9;

/// A shortest path: its length and its corners, `from` first and `to` last.
#[derive(Clone, Debug, PartialEq)]
pub struct OptimalPath {
    /// Length, metres.
    pub length_m: f64,
    /// `from`, the bends (offset corner vertices), `to`.
    pub waypoints: Vec<Vec2>,
}

/// What one [`ShortestPaths::shortest_with_stats`] query did, for benchmarks and reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SearchStats {
    /// Windows tried (1 when the first ellipse held the path; 0 when answered before any).
    pub windows: usize,
    /// Edges taken off the queues (both searches).
    pub pops: usize,
    /// Edges pushed onto the queues.
    pub pushes: usize,
    /// Visibility tests of edges against the inflated map (the expensive part).
    pub visibility_checks: usize,
}

/// A path vertex: an outer vertex of a convex corner's cap, and the corner it bends around.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Vertex {
    p: Vec2,
    corner: Vec2,
}

/// Everything per map for shortest-path queries with one clearance: the inflated map and its
/// index, the usable bend vertices and theirs. Build once, query many times; queries take
/// `&self`, so threads may share it.
#[derive(Clone, Debug)]
pub struct ShortestPaths<'w> {
    world: &'w World,
    obs: Obstruction,
    vertices: Vec<Vertex>,
    tree: RTree<GeomWithData<[f64; 2], u32>>,
    /// Bounding box of the vertices (`lo`, `hi`); inverted when there are none.
    bbox: ([f64; 2], [f64; 2]),
}

impl<'w> ShortestPaths<'w> {
    /// Precomputes the caps of `world`'s convex corners for `clearance_m` (negative or
    /// non-finite is taken as 0), keeps the cap vertices that are in free space (outside every
    /// building and the inflated map), and indexes them.
    pub fn new(world: &'w World, clearance_m: f64) -> Self {
        let clearance_m = if clearance_m.is_finite() && clearance_m > 0.0 {
            clearance_m
        } else {
            0.0
        };
        let obs = Obstruction::new(world, clearance_m);
        let r = obs.vertex_radius_m;
        let vertices: Vec<Vertex> = obs
            .caps()
            .iter()
            .flat_map(|c| {
                c.vertices(r).map(move |p| Vertex {
                    p,
                    corner: c.corner,
                })
            })
            .filter(|v| !obs.point_blocked(v.p) && world.contains(v.p).is_none())
            .collect();
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for v in &vertices {
            lo = [lo[0].min(v.p.east), lo[1].min(v.p.north)];
            hi = [hi[0].max(v.p.east), hi[1].max(v.p.north)];
        }
        let tree = RTree::bulk_load(
            vertices
                .iter()
                .enumerate()
                .map(|(i, v)| GeomWithData::new([v.p.east, v.p.north], i as u32))
                .collect(),
        );
        Self {
            world,
            obs,
            vertices,
            tree,
            bbox: (lo, hi),
        }
    }

    /// The clearance the paths keep, metres (as given to [`Self::new`], or 0).
    pub fn clearance_m(&self) -> f64 {
        self.obs.clearance_m
    }

    /// Number of usable bend vertices.
    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    /// True when `p` can be an end of a path: finite, outside every building, farther than
    /// the clearance from every wall and outside every corner's cap.
    pub fn is_free(&self, p: Vec2) -> bool {
        p.is_finite() && self.world.contains(p).is_none() && !self.obs.point_blocked(p)
    }

    /// The shortest path from `from` to `to` keeping more than the clearance from every wall,
    /// or `None` when there is none: an end not [free](Self::is_free) (non-finite, inside a
    /// building, within the clearance of a wall), or no way through (an enclosed courtyard).
    pub fn shortest(&self, from: Vec2, to: Vec2) -> Option<OptimalPath> {
        self.shortest_with_stats(from, to).0
    }

    /// [`Self::shortest`], with what the search did.
    pub fn shortest_with_stats(&self, from: Vec2, to: Vec2) -> (Option<OptimalPath>, SearchStats) {
        let mut stats = SearchStats::default();
        if !self.is_free(from) || !self.is_free(to) {
            return (None, stats);
        }
        stats.visibility_checks += 1;
        if !self.obs.segment_blocked(from, to) {
            let path = OptimalPath {
                length_m: from.distance(to),
                waypoints: vec![from, to],
            };
            return (Some(path), stats);
        }
        let direct = from.distance(to);
        let widest = self.widest_window(from, to);
        let mut limit = direct * INITIAL_WINDOW_RATIO + INITIAL_WINDOW_PAD_M;
        loop {
            if limit >= widest {
                limit = f64::INFINITY;
            }
            stats.windows += 1;
            match self.windowed(from, to, limit, &mut stats) {
                Some(path) => return (Some(path), stats),
                None if limit == f64::INFINITY => return (None, stats),
                None => limit *= 2.0,
            }
        }
    }

    /// The smallest window sum that holds every vertex: beyond it, windows only cut edges, so
    /// the last window is unbounded.
    fn widest_window(&self, from: Vec2, to: Vec2) -> f64 {
        let (lo, hi) = self.bbox;
        if lo[0] > hi[0] {
            return 0.0;
        }
        [
            (lo[0], lo[1]),
            (lo[0], hi[1]),
            (hi[0], lo[1]),
            (hi[0], hi[1]),
        ]
        .iter()
        .map(|&(e, n)| {
            let c = Vec2::new(e, n);
            from.distance(c) + c.distance(to)
        })
        .fold(0.0, f64::max)
    }

    /// One window: the search from `from` and, a step for every [`PROBE_EVERY`], the search
    /// from `to`; the first to reach its goal answers, the first to run dry proves there is no
    /// path within `limit`.
    fn windowed(
        &self,
        from: Vec2,
        to: Vec2,
        limit: f64,
        stats: &mut SearchStats,
    ) -> Option<OptimalPath> {
        let mut forward = Search::new(self, from, to, limit);
        let mut probe = Search::new(self, to, from, limit);
        let outcome = 'run: loop {
            for _ in 0..PROBE_EVERY {
                match forward.step() {
                    Step::Continue => {}
                    Step::Found => break 'run Some(forward.path()),
                    Step::Exhausted => break 'run None,
                }
            }
            match probe.step() {
                Step::Continue => {}
                Step::Found => {
                    let mut p = probe.path();
                    p.waypoints.reverse();
                    break 'run Some(p);
                }
                Step::Exhausted => break 'run None,
            }
        };
        for s in [&forward, &probe] {
            stats.pops += s.stats.pops;
            stats.pushes += s.stats.pushes;
            stats.visibility_checks += s.stats.visibility_checks;
        }
        outcome
    }
}

/// A queued edge `parent -> node` reaching `node` with path length `g`, `f = g + |node - goal|`.
#[derive(Clone, Copy, Debug)]
struct Entry {
    f: f64,
    g: f64,
    node: u32,
    parent: u32,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    /// Reversed, so that the max-heap pops the least `f` first; ties to the lowest node, then
    /// the lowest parent: no order depends on anything but the map and the query.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then(other.node.cmp(&self.node))
            .then(other.parent.cmp(&self.parent))
            .then(other.g.total_cmp(&self.g))
    }
}

const NONE: u32 = u32::MAX;

enum Step {
    Continue,
    Found,
    Exhausted,
}

/// One A* over the vertices plus the two ends (`n` = origin, `n + 1` = goal), pruning edges
/// whose `f` exceeds `limit`, checking an edge's visibility only when it is popped for a node
/// not yet settled.
struct Search<'a, 'w> {
    sp: &'a ShortestPaths<'w>,
    origin: Vec2,
    goal: Vec2,
    limit: f64,
    heap: BinaryHeap<Entry>,
    /// Settled nodes: their `g` and parent (`NONE` for the origin); `g` is NaN until settled.
    g: Vec<f64>,
    parent: Vec<u32>,
    stats: SearchStats,
}

impl<'a, 'w> Search<'a, 'w> {
    fn new(sp: &'a ShortestPaths<'w>, origin: Vec2, goal: Vec2, limit: f64) -> Self {
        let n = sp.vertices.len();
        let mut heap = BinaryHeap::new();
        heap.push(Entry {
            f: origin.distance(goal),
            g: 0.0,
            node: n as u32,
            parent: NONE,
        });
        Self {
            sp,
            origin,
            goal,
            limit,
            heap,
            g: vec![f64::NAN; n + 2],
            parent: vec![NONE; n + 2],
            stats: SearchStats::default(),
        }
    }

    fn origin_id(&self) -> u32 {
        self.sp.vertices.len() as u32
    }

    fn goal_id(&self) -> u32 {
        self.sp.vertices.len() as u32 + 1
    }

    fn pos(&self, node: u32) -> Vec2 {
        match self.sp.vertices.get(node as usize) {
            Some(v) => v.p,
            None if node == self.origin_id() => self.origin,
            None => self.goal,
        }
    }

    fn settled(&self, node: u32) -> bool {
        !self.g[node as usize].is_nan()
    }

    fn step(&mut self) -> Step {
        let Some(e) = self.heap.pop() else {
            return Step::Exhausted;
        };
        self.stats.pops += 1;
        if self.settled(e.node) {
            return Step::Continue;
        }
        if e.parent != NONE {
            self.stats.visibility_checks += 1;
            if self
                .sp
                .obs
                .segment_blocked(self.pos(e.parent), self.pos(e.node))
            {
                return Step::Continue;
            }
        }
        self.g[e.node as usize] = e.g;
        self.parent[e.node as usize] = e.parent;
        if e.node == self.goal_id() {
            return Step::Found;
        }
        self.expand(e.node, e.g);
        Step::Continue
    }

    /// The path to the goal, once found.
    fn path(&self) -> OptimalPath {
        let mut waypoints = Vec::new();
        let mut node = self.goal_id();
        while node != NONE {
            waypoints.push(self.pos(node));
            node = self.parent[node as usize];
        }
        waypoints.reverse();
        OptimalPath {
            length_m: self.g[self.goal_id() as usize],
            waypoints,
        }
    }

    /// How a path that reached vertex `u` may leave it: the side its corner is on (+1 left of
    /// the arrival direction, -1 right) and the unit arrival direction. `None` at the origin
    /// (any direction).
    fn arrival(&self, u: u32) -> Option<(f64, Vec2, Vec2)> {
        let v = self.sp.vertices.get(u as usize)?;
        let p = self.pos(self.parent[u as usize]);
        let e = v.p - p;
        let e = e * (1.0 / e.norm());
        let c = v.corner - v.p;
        Some((e.cross(c).signum(), e, c))
    }

    fn expand(&mut self, u: u32, g_u: f64) {
        let pu = self.pos(u);
        let exit = self.arrival(u);
        // The tangency tests accept lines that keep the clearance itself from the corner,
        // a little less than the vertex radius: lenient, so that rounding never prunes an
        // edge of a shortest path.
        let r = self.sp.obs.clearance_m;
        let exits_ok = |d: Vec2, len: f64| match exit {
            None => true,
            Some((side, e, c)) => {
                side * d.cross(c) >= r * len && side * e.cross(d) >= -TURN_TOL * len
            }
        };
        let goal_d = self.goal - pu;
        let goal_len = goal_d.norm();
        if exits_ok(goal_d, goal_len) && g_u + goal_len <= self.limit {
            self.push(self.goal_id(), u, g_u + goal_len, g_u + goal_len);
        }
        let window = Window {
            u: pu,
            g_u,
            goal: self.goal,
            limit: self.limit,
            half_planes: exit.map(|(side, e, c)| {
                [
                    Vec2::new(-e.north, e.east) * side,
                    Vec2::new(c.north, -c.east) * side,
                ]
            }),
        };
        let mut found = Vec::new();
        for item in self.sp.tree.locate_with_selection_function(window) {
            let w = item.data;
            if w != u && !self.settled(w) {
                found.push(w);
            }
        }
        found.sort_unstable();
        for w in found {
            let vw = self.sp.vertices[w as usize];
            let d = vw.p - pu;
            let len = d.norm();
            if len == 0.0 || !exits_ok(d, len) || d.cross(vw.corner - vw.p).abs() < r * len {
                continue;
            }
            let g = g_u + len;
            let f = g + vw.p.distance(self.goal);
            if f <= self.limit {
                self.push(w, u, g, f);
            }
        }
    }

    fn push(&mut self, node: u32, parent: u32, g: f64, f: f64) {
        self.stats.pushes += 1;
        self.heap.push(Entry { f, g, node, parent });
    }
}

/// Selects the vertices an expansion of `u` may reach: inside the window (`g_u + |u - w| +
/// |w - goal| <= limit`, by box distances for the tree's nodes) and on the side of the two
/// half-planes through `u` a bend there allows.
struct Window {
    u: Vec2,
    g_u: f64,
    goal: Vec2,
    limit: f64,
    half_planes: Option<[Vec2; 2]>,
}

impl Window {
    fn admits(&self, lo: [f64; 2], hi: [f64; 2]) -> bool {
        self.g_u + point_box_distance(self.u, lo, hi) + point_box_distance(self.goal, lo, hi)
            <= self.limit
            && self
                .half_planes
                .is_none_or(|hp| hp.iter().all(|&a| box_meets_half_plane(lo, hi, self.u, a)))
    }
}

impl SelectionFunction<GeomWithData<[f64; 2], u32>> for Window {
    fn should_unpack_parent(&self, envelope: &AABB<[f64; 2]>) -> bool {
        self.admits(envelope.lower(), envelope.upper())
    }
    fn should_unpack_leaf(&self, leaf: &GeomWithData<[f64; 2], u32>) -> bool {
        let p = *leaf.geom();
        self.admits(p, p)
    }
}
