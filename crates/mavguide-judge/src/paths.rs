//! Shortest paths with clearance: the caps' vertices, an index over them, and a windowed A*
//! with lazy edge checks (see the crate docs for the definitions and why it is exact).

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::FRAC_PI_2;

use mavguide_core::Vec2;
use mavguide_world::World;
use rstar::primitives::GeomWithData;
use rstar::{RTree, SelectionFunction, AABB};

use crate::geom::{box_meets_half_plane, point_box_distance};
use crate::obstruction::Obstruction;

/// The first window holds paths up to the straight distance plus an excess of
/// `INITIAL_EXCESS_RATIO x` the straight distance plus [`INITIAL_EXCESS_M`]; each failed window
/// multiplies the excess by [`EXCESS_GROWTH`] (which about doubles the ellipse's area). Tuning
/// only: the answer is the same for any values.
pub const INITIAL_EXCESS_RATIO: f64 = 0.05;
/// See [`INITIAL_EXCESS_RATIO`], metres.
pub const INITIAL_EXCESS_M: f64 = 25.0;
/// See [`INITIAL_EXCESS_RATIO`].
pub const EXCESS_GROWTH: f64 = 4.0;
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
    /// Of those, the edges found blocked.
    pub blocked: usize,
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
        let mut excess = direct * INITIAL_EXCESS_RATIO + INITIAL_EXCESS_M;
        loop {
            let limit = if direct + excess >= widest {
                f64::INFINITY
            } else {
                direct + excess
            };
            stats.windows += 1;
            match self.windowed(from, to, limit, &mut stats) {
                Some(path) => return (Some(path), stats),
                None if limit == f64::INFINITY => return (None, stats),
                None => excess *= EXCESS_GROWTH,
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
            stats.blocked += s.stats.blocked;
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
    /// The last two blockers found for edges at each node (`NONE`: none yet).
    recent: Vec<[u32; 2]>,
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
            recent: vec![[NONE; 2]; n + 2],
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
        if e.parent != NONE && self.edge_blocked(e.parent, e.node) {
            return Step::Continue;
        }
        self.g[e.node as usize] = e.g;
        self.parent[e.node as usize] = e.parent;
        if e.node == self.goal_id() {
            return Step::Found;
        }
        self.expand(e.node, e.g);
        Step::Continue
    }

    /// Is the edge `a`-`b` blocked? First tried against the blockers last found for edges at
    /// either end (edges fanning out of one vertex are mostly blocked by the same few
    /// buildings), then by an index query; the answer is the same either way.
    fn edge_blocked(&mut self, a: u32, b: u32) -> bool {
        self.stats.visibility_checks += 1;
        let (pa, pb) = (self.pos(a), self.pos(b));
        let obs = &self.sp.obs;
        let seen = [self.recent[a as usize], self.recent[b as usize]];
        let hit = seen
            .iter()
            .flatten()
            .find(|&&id| id != NONE && obs.blocks(id, pa, pb))
            .copied()
            .or_else(|| obs.first_blocker(pa, pb));
        let Some(id) = hit else {
            return false;
        };
        self.stats.blocked += 1;
        for n in [a, b] {
            let r = &mut self.recent[n as usize];
            if r[0] != id {
                *r = [id, r[0]];
            }
        }
        true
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

    /// How a path that reached vertex `u` may leave it (see [`Exit`]); `None` at the origin
    /// (any direction).
    fn arrival(&self, u: u32) -> Option<Exit> {
        let v = self.sp.vertices.get(u as usize)?;
        let e = v.p - self.pos(self.parent[u as usize]);
        let e = e * (1.0 / e.norm());
        let c = v.corner - v.p;
        Some(Exit {
            side: e.cross(c).signum(),
            e,
            c,
        })
    }

    fn expand(&mut self, u: u32, g_u: f64) {
        let pu = self.pos(u);
        let exit = self.arrival(u);
        // The tangency tests accept lines that keep the clearance itself from the corner,
        // a little less than the vertex radius: lenient, so that rounding never prunes an
        // edge of a shortest path.
        let r = self.sp.obs.clearance_m;
        let goal_d = self.goal - pu;
        let goal_len = goal_d.norm();
        if exit.is_none_or(|x| x.allows(goal_d, goal_len, r)) && g_u + goal_len <= self.limit {
            self.push(self.goal_id(), u, g_u + goal_len, g_u + goal_len);
        }
        let sp = self.sp;
        let window = Window {
            vertices: &sp.vertices,
            u,
            pu,
            g_u,
            goal: self.goal,
            limit: self.limit,
            r,
            exit,
            planes: exit.map(|x| x.half_planes(r)),
        };
        for item in sp.tree.locate_with_selection_function(window) {
            let w = item.data;
            if !self.settled(w) {
                let p = sp.vertices[w as usize].p;
                let g = g_u + pu.distance(p);
                self.push(w, u, g, g + p.distance(self.goal));
            }
        }
    }

    fn push(&mut self, node: u32, parent: u32, g: f64, f: f64) {
        self.stats.pushes += 1;
        self.heap.push(Entry { f, g, node, parent });
    }
}

/// How a taut path may leave the vertex it reached along unit direction `e`: the corner
/// (at `c` from the vertex) is on `side` (+1 left, -1 right) of the arrival; the path must turn
/// towards it (or go straight on), along a line that keeps the radius from the corner on the
/// same side.
#[derive(Clone, Copy, Debug)]
struct Exit {
    side: f64,
    e: Vec2,
    c: Vec2,
}

impl Exit {
    /// May the path leave along `d` (of length `len`), keeping `r` from the corner?
    fn allows(&self, d: Vec2, len: f64, r: f64) -> bool {
        self.side * d.cross(self.c) >= r * len && self.side * self.e.cross(d) >= -TURN_TOL * len
    }

    /// Three half-planes through the vertex (normals `a`, `a . (x - u) >= 0`) whose
    /// intersection holds every allowed exit: the turn towards the corner, and the wedge of
    /// lines keeping `r` from it, of half-angle `pi / 2 - asin(r / |c|)` about the
    /// perpendicular to `c` on the corner's side.
    fn half_planes(&self, r: f64) -> [Vec2; 3] {
        let rot = |v: Vec2, a: f64| {
            let (s, c) = a.sin_cos();
            Vec2::new(v.east * c - v.north * s, v.east * s + v.north * c)
        };
        let perp = |v: Vec2| Vec2::new(-v.north, v.east);
        let c_len = self.c.norm();
        let m = rot(self.c * (1.0 / c_len), -self.side * FRAC_PI_2);
        // Widened a little (1e-6 rad): a pre-filter must never cut an allowed exit.
        let half = FRAC_PI_2 - (r / c_len).min(1.0).asin() + 1e-6;
        [
            perp(self.e) * self.side,
            perp(rot(m, -half)),
            -perp(rot(m, half)),
        ]
    }
}

/// Selects the vertices an expansion of `u` may reach: for the tree's nodes, inside the window
/// (`g_u + |u - w| + |w - goal| <= limit`, by box distances) and meeting the exit half-planes;
/// for vertices, exactly: in the window, an allowed exit from `u`, tangent at the vertex.
struct Window<'a> {
    vertices: &'a [Vertex],
    u: u32,
    pu: Vec2,
    g_u: f64,
    goal: Vec2,
    limit: f64,
    r: f64,
    exit: Option<Exit>,
    planes: Option<[Vec2; 3]>,
}

impl Window<'_> {
    fn admits_box(&self, lo: [f64; 2], hi: [f64; 2]) -> bool {
        self.g_u + point_box_distance(self.pu, lo, hi) + point_box_distance(self.goal, lo, hi)
            <= self.limit
            && self
                .planes
                .is_none_or(|hp| hp.iter().all(|&a| box_meets_half_plane(lo, hi, self.pu, a)))
    }

    fn admits_vertex(&self, w: u32) -> bool {
        if w == self.u {
            return false;
        }
        let v = &self.vertices[w as usize];
        let d = v.p - self.pu;
        let len = d.norm();
        len > 0.0
            && self.exit.is_none_or(|x| x.allows(d, len, self.r))
            && d.cross(v.corner - v.p).abs() >= self.r * len
            && self.g_u + len + v.p.distance(self.goal) <= self.limit
    }
}

impl SelectionFunction<GeomWithData<[f64; 2], u32>> for Window<'_> {
    fn should_unpack_parent(&self, envelope: &AABB<[f64; 2]>) -> bool {
        self.admits_box(envelope.lower(), envelope.upper())
    }
    fn should_unpack_leaf(&self, leaf: &GeomWithData<[f64; 2], u32>) -> bool {
        self.admits_vertex(leaf.data)
    }
}
