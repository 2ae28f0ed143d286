//! The spatial index over wall segments, and the queries the guidance and the simulator make
//! of it: a uniform grid ([`Grid`]) answers the box queries (the sensors' candidates, the
//! simulator's collision and clearance checks) and the nearest-wall query.
//!
//! The grid answers a box query with exactly the walls an R-tree's envelope query gave (each
//! wall's bounding box meets the box, the same closed comparisons), each once, so every result
//! built on it is the R-tree's, bit for bit; only the order differs, and every caller breaks
//! ties by id. The nearest wall is the least exact distance, lowest id on ties, searched ring
//! by ring of cells outward until no wall further out can be as near.

use mavguide_core::geometry::{point_segment_distance, segment_segment_distance};
use mavguide_core::{Obstacle, ObstacleId, Vec2};

/// The walls' spatial index: a uniform grid.
#[derive(Clone, Debug)]
pub(crate) struct WallIndex {
    grid: Grid,
}

impl WallIndex {
    pub(crate) fn new(obstacles: &[Obstacle]) -> Self {
        Self {
            grid: Grid::new(obstacles),
        }
    }

    /// Ids of the obstacles whose bounding box meets the square of half-side `radius` about
    /// `center`, each once, in the grid's order (deterministic for a given map). Allocates
    /// nothing: the sensors call this every simulation step.
    pub(crate) fn candidates<'a>(
        &'a self,
        obstacles: &'a [Obstacle],
        center: Vec2,
        radius: f64,
    ) -> Candidates<'a> {
        let valid = !(radius.is_nan() || radius < 0.0 || !center.is_finite());
        self.grid
            .query(obstacles, Aabb::around(center, radius), valid)
    }

    /// Ids of the obstacles whose bounding box meets `b`, each once, in the grid's order.
    pub(crate) fn in_box<'a>(&'a self, obstacles: &'a [Obstacle], b: Aabb) -> Candidates<'a> {
        self.grid.query(obstacles, b, true)
    }

    /// The nearest obstacle to `p` by exact distance (core's `point_segment_distance`), lowest
    /// id on ties. `None` for a non-finite `p` or no obstacles.
    pub(crate) fn nearest(&self, obstacles: &[Obstacle], p: Vec2) -> Option<(ObstacleId, f64)> {
        if !p.is_finite() {
            return None;
        }
        self.grid
            .nearest(obstacles, p)
            .map(|(id, d)| (ObstacleId(id), d))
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
        let env = Aabb::around_segment(p0, p1, max_dist);
        let walls = self.grid.query(obstacles, env, true).map(|id| {
            let o = &obstacles[id as usize];
            (id, o.a, o.b)
        });
        closest_among(walls, p0, p1, max_dist)
    }
}

/// Among `walls` (id and ends), the one with the least exact distance to the segment
/// `p0`-`p1` within `max_dist`, lowest id on ties (so their order does not matter).
#[inline]
pub(crate) fn closest_among(
    walls: impl Iterator<Item = (u32, Vec2, Vec2)>,
    p0: Vec2,
    p1: Vec2,
    max_dist: f64,
) -> Option<(ObstacleId, f64)> {
    let mut best: Option<(u32, f64)> = None;
    for (id, a, b) in walls {
        let d = segment_segment_distance(p0, p1, a, b);
        if d <= max_dist && best.is_none_or(|(bid, bd)| d < bd || (d == bd && id < bid)) {
            best = Some((id, d));
        }
    }
    best.map(|(id, d)| (ObstacleId(id), d))
}

/// A closed axis-aligned box, as rstar's `AABB::from_corners` makes it and its
/// `intersects` compares it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Aabb {
    lo: Vec2,
    hi: Vec2,
}

impl Aabb {
    pub(crate) fn from_corners(p: Vec2, q: Vec2) -> Self {
        let lower = |a: f64, b: f64| if a < b { a } else { b };
        let upper = |a: f64, b: f64| if a > b { a } else { b };
        Aabb {
            lo: Vec2::new(lower(p.east, q.east), lower(p.north, q.north)),
            hi: Vec2::new(upper(p.east, q.east), upper(p.north, q.north)),
        }
    }

    pub(crate) fn of(o: &Obstacle) -> Self {
        Aabb::from_corners(o.a, o.b)
    }

    /// True when the bounding box of the segment `a`-`b` meets this box (the comparisons of
    /// `Aabb::from_corners(a, b).intersects(self)`).
    #[inline]
    pub(crate) fn met_by(&self, a: Vec2, b: Vec2) -> bool {
        Aabb::from_corners(a, b).intersects(self)
    }

    /// The square of half-side `radius` about `center`.
    pub(crate) fn around(center: Vec2, radius: f64) -> Self {
        let half = Vec2::new(radius, radius);
        Aabb::from_corners(center - half, center + half)
    }

    /// The box of the segment `p0`-`p1` grown by `r` on every side.
    pub(crate) fn around_segment(p0: Vec2, p1: Vec2, r: f64) -> Self {
        let lo = Vec2::new(p0.east.min(p1.east), p0.north.min(p1.north));
        let hi = Vec2::new(p0.east.max(p1.east), p0.north.max(p1.north));
        let r = Vec2::new(r, r);
        Aabb::from_corners(lo - r, hi + r)
    }

    /// This box grown by `m` on every side.
    pub(crate) fn grown(&self, m: f64) -> Self {
        let m = Vec2::new(m, m);
        Aabb::from_corners(self.lo - m, self.hi + m)
    }

    /// True when `other` lies within this box (closed).
    pub(crate) fn contains(&self, other: &Aabb) -> bool {
        self.lo.east <= other.lo.east
            && self.lo.north <= other.lo.north
            && other.hi.east <= self.hi.east
            && other.hi.north <= self.hi.north
    }

    pub(crate) fn intersects(&self, other: &Aabb) -> bool {
        self.lo.east <= other.hi.east
            && self.lo.north <= other.hi.north
            && self.hi.east >= other.lo.east
            && self.hi.north >= other.lo.north
    }
}

/// Cells per wall on average the grid aims at: its cell side is the square root of the area
/// per wall times this.
const CELL_SIDE_FACTOR: f64 = 1.0;

/// A wall whose bounding box covers more cells than this is kept in one list that every query
/// checks, so that a few very long walls cannot blow the grid up.
const MAX_CELLS_PER_WALL: u64 = 64;

/// The bit of a grid entry saying the wall's bounding box starts in this cell's column.
const FIRST_COLUMN: u32 = 1 << 31;
/// The bit of a grid entry saying the wall's bounding box starts in this cell's row.
const FIRST_ROW: u32 = 1 << 30;
/// The id part of a grid entry.
const ID_BITS: u32 = FIRST_ROW - 1;

/// A uniform grid over the walls' bounding box. Each cell lists, in one flat array indexed by
/// `starts` (compressed sparse rows), the ids of the walls whose bounding box meets it, in id
/// order, with two flag bits ([`FIRST_COLUMN`], [`FIRST_ROW`]) that let a query report each wall
/// once without recomputing where its box starts; walls spanning more than [`MAX_CELLS_PER_WALL`] cells are in `oversize` instead.
/// Memory: 4 bytes per cell (about one per wall) plus 4 per (wall, cell) pair.
#[derive(Clone, Debug)]
struct Grid {
    origin: Vec2,
    /// The walls' bounding box's upper corner (`origin` is its lower).
    top: Vec2,
    side: f64,
    inv_cell: f64,
    nx: u32,
    ny: u32,
    starts: Vec<u32>,
    ids: Vec<u32>,
    oversize: Vec<u32>,
}

impl Grid {
    fn new(obstacles: &[Obstacle]) -> Self {
        assert!(
            obstacles.len() <= ID_BITS as usize,
            "the grid holds at most 2^30 walls (the world at most {})",
            crate::MAX_OBSTACLES
        );
        let n = obstacles.len().max(1) as f64;
        let mut lo = Vec2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for o in obstacles {
            let b = Aabb::of(o);
            lo = Vec2::new(lo.east.min(b.lo.east), lo.north.min(b.lo.north));
            hi = Vec2::new(hi.east.max(b.hi.east), hi.north.max(b.hi.north));
        }
        if obstacles.is_empty() {
            lo = Vec2::default();
            hi = Vec2::default();
        }
        let (w, h) = (hi.east - lo.east, hi.north - lo.north);
        let mut side = ((w * h) / n).sqrt() * CELL_SIDE_FACTOR;
        if !(side > 0.0 && side.is_finite()) {
            side = (w.max(h) / n).max(1.0);
        }
        // At most about four cells per wall.
        let max_cells = 4.0 * n + 16.0;
        while (w / side).ceil().max(1.0) * (h / side).ceil().max(1.0) > max_cells {
            side *= 2.0;
        }
        let nx = (w / side).ceil().max(1.0) as u32;
        let ny = (h / side).ceil().max(1.0) as u32;
        let mut grid = Grid {
            origin: lo,
            top: hi,
            side,
            inv_cell: 1.0 / side,
            nx,
            ny,
            starts: vec![0; (nx as usize) * (ny as usize) + 1],
            ids: Vec::new(),
            oversize: Vec::new(),
        };
        grid.fill(obstacles);
        grid
    }

    /// Counts, then writes, each wall's id into every cell its bounding box meets.
    fn fill(&mut self, obstacles: &[Obstacle]) {
        let mut counts = vec![0u32; self.starts.len()];
        let mut spans = Vec::with_capacity(obstacles.len());
        for (i, o) in obstacles.iter().enumerate() {
            let span = self.span(&Aabb::of(o));
            let cells = (span.2 - span.0 + 1) as u64 * (span.3 - span.1 + 1) as u64;
            if cells > MAX_CELLS_PER_WALL {
                self.oversize.push(i as u32);
                spans.push(None);
                continue;
            }
            for iy in span.1..=span.3 {
                for ix in span.0..=span.2 {
                    counts[self.cell(ix, iy)] += 1;
                }
            }
            spans.push(Some(span));
        }
        let mut total = 0u32;
        for (start, count) in self.starts.iter_mut().zip(&counts) {
            *start = total;
            total += count;
        }
        *self.starts.last_mut().expect("one more start than cells") = total;
        let mut next: Vec<u32> = self.starts[..self.starts.len() - 1].to_vec();
        self.ids = vec![0; total as usize];
        for (i, span) in spans.into_iter().enumerate() {
            let Some((x0, y0, x1, y1)) = span else {
                continue;
            };
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    let c = self.cell(ix, iy);
                    let flags = if ix == x0 { FIRST_COLUMN } else { 0 }
                        | if iy == y0 { FIRST_ROW } else { 0 };
                    self.ids[next[c] as usize] = i as u32 | flags;
                    next[c] += 1;
                }
            }
        }
    }

    fn cell(&self, ix: u32, iy: u32) -> usize {
        iy as usize * self.nx as usize + ix as usize
    }

    /// The column of east coordinate `x`, clamped to the grid. Monotone in `x`, which is all
    /// the exactness of the queries rests on.
    fn col(&self, x: f64) -> u32 {
        (((x - self.origin.east) * self.inv_cell).max(0.0) as u32).min(self.nx - 1)
    }

    fn row(&self, y: f64) -> u32 {
        (((y - self.origin.north) * self.inv_cell).max(0.0) as u32).min(self.ny - 1)
    }

    /// The cells (first column, first row, last column, last row) the box `b` meets.
    fn span(&self, b: &Aabb) -> (u32, u32, u32, u32) {
        (
            self.col(b.lo.east),
            self.row(b.lo.north),
            self.col(b.hi.east),
            self.row(b.hi.north),
        )
    }

    /// The wall nearest the finite point `p` by exact distance, lowest id on ties: the
    /// oversize walls, then the cells ring by ring about `p`'s, until every wall not yet seen
    /// (wholly outside the rings searched) is provably further than the best found.
    fn nearest(&self, obstacles: &[Obstacle], p: Vec2) -> Option<(u32, f64)> {
        let mut best = None;
        for &id in &self.oversize {
            keep_nearer(&mut best, obstacles, p, id);
        }
        let (cx, cy) = (i64::from(self.col(p.east)), i64::from(self.row(p.north)));
        let (nx, ny) = (i64::from(self.nx), i64::from(self.ny));
        for k in 0.. {
            let block = CellBlock {
                x0: (cx - k).max(0),
                y0: (cy - k).max(0),
                x1: (cx + k).min(nx - 1),
                y1: (cy + k).min(ny - 1),
            };
            for iy in block.y0..=block.y1 {
                let on_edge_row = iy == cy - k || iy == cy + k;
                let mut visit = |ix: i64| {
                    let c = self.cell(ix as u32, iy as u32);
                    let entries = &self.ids[self.starts[c] as usize..self.starts[c + 1] as usize];
                    for &e in entries {
                        keep_nearer(&mut best, obstacles, p, e & ID_BITS);
                    }
                };
                if on_edge_row {
                    (block.x0..=block.x1).for_each(&mut visit);
                } else {
                    [cx - k, cx + k]
                        .into_iter()
                        .filter(|&ix| (0..nx).contains(&ix))
                        .for_each(&mut visit);
                }
            }
            let whole = block.x0 == 0 && block.y0 == 0 && block.x1 == nx - 1 && block.y1 == ny - 1;
            if whole || best.is_some_and(|(_, bd)| bd < self.distance_beyond(p, &block)) {
                break;
            }
        }
        best
    }

    /// A lower bound on the exact distance from `p` to any wall not listed in the cells of
    /// `block`: such a wall's box lies wholly beyond one of the block's sides (the cell
    /// functions are monotone), inside the walls' bounding box. Rounding is allowed for
    /// generously (a bound a little low only searches one ring more).
    fn distance_beyond(&self, p: Vec2, block: &CellBlock) -> f64 {
        let (lo, hi) = (self.origin, self.top);
        let scale = 1.0 + abs_max(lo).max(abs_max(hi)).max(abs_max(p));
        let slack = 1e-9 * scale;
        let edge_e = |ix: i64| lo.east + ix as f64 * self.side;
        let edge_n = |iy: i64| lo.north + iy as f64 * self.side;
        let (nx, ny) = (i64::from(self.nx), i64::from(self.ny));
        let mut beyond = f64::INFINITY;
        let mut region = |a: Vec2, b: Vec2| {
            let de = (a.east - slack - p.east)
                .max(p.east - b.east - slack)
                .max(0.0);
            let dn = (a.north - slack - p.north)
                .max(p.north - b.north - slack)
                .max(0.0);
            beyond = beyond.min(de.hypot(dn));
        };
        if block.x0 > 0 {
            region(lo, Vec2::new(edge_e(block.x0), hi.north));
        }
        if block.x1 < nx - 1 {
            region(Vec2::new(edge_e(block.x1 + 1), lo.north), hi);
        }
        if block.y0 > 0 {
            region(lo, Vec2::new(hi.east, edge_n(block.y0)));
        }
        if block.y1 < ny - 1 {
            region(Vec2::new(lo.east, edge_n(block.y1 + 1)), hi);
        }
        beyond * (1.0 - 1e-9) - slack
    }

    /// The walls whose bounding box meets `b` (closed), each once: a wall is reported in the
    /// first cell of the query its box meets. Nothing when `valid` is false.
    fn query<'a>(&'a self, obstacles: &'a [Obstacle], b: Aabb, valid: bool) -> Candidates<'a> {
        let (x0, y0, x1, y1) = self.span(&b);
        let mut it = Candidates {
            grid: self,
            obstacles,
            b,
            x0,
            x1,
            y0,
            y1,
            ix: x0,
            iy: y0,
            pos: 0,
            end: 0,
            oversize: 0,
        };
        if valid {
            it.enter_cell();
        } else {
            it.iy = y1 + 1;
            it.oversize = self.oversize.len();
        }
        it
    }
}

/// Cells `x0..=x1` by `y0..=y1`, within the grid.
#[derive(Clone, Copy, Debug)]
struct CellBlock {
    x0: i64,
    y0: i64,
    x1: i64,
    y1: i64,
}

fn abs_max(v: Vec2) -> f64 {
    v.east.abs().max(v.north.abs())
}

/// Makes `best` wall `id` if it is nearer `p` than `best`, or as near with a lower id.
fn keep_nearer(best: &mut Option<(u32, f64)>, obstacles: &[Obstacle], p: Vec2, id: u32) {
    let o = &obstacles[id as usize];
    let d = point_segment_distance(p, o.a, o.b);
    if best.is_none_or(|(bid, bd)| d < bd || (d == bd && id < bid)) {
        *best = Some((id, d));
    }
}

/// The answer of a grid query, walked cell by cell, then the oversize walls.
pub(crate) struct Candidates<'a> {
    grid: &'a Grid,
    obstacles: &'a [Obstacle],
    b: Aabb,
    x0: u32,
    x1: u32,
    y0: u32,
    y1: u32,
    ix: u32,
    iy: u32,
    pos: usize,
    end: usize,
    oversize: usize,
}

impl Candidates<'_> {
    fn enter_cell(&mut self) {
        let c = self.grid.cell(self.ix, self.iy);
        self.pos = self.grid.starts[c] as usize;
        self.end = self.grid.starts[c + 1] as usize;
    }

    /// The wall of grid entry `entry` of the current cell, if it is reported here: its box
    /// meets the query's (always so in a cell inside the query's span: the cell functions are
    /// monotone), and this is the first cell of the query its box meets (the first of its
    /// cells, or the query's first column or row).
    fn reported_here(&self, entry: u32) -> Option<u32> {
        let first_col = entry & FIRST_COLUMN != 0 || self.ix == self.x0;
        let first_row = entry & FIRST_ROW != 0 || self.iy == self.y0;
        let id = entry & ID_BITS;
        let inside =
            self.x0 < self.ix && self.ix < self.x1 && self.y0 < self.iy && self.iy < self.y1;
        (first_col
            && first_row
            && (inside || Aabb::of(&self.obstacles[id as usize]).intersects(&self.b)))
        .then_some(id)
    }
}

impl Iterator for Candidates<'_> {
    type Item = u32;

    fn next(&mut self) -> Option<u32> {
        while self.iy <= self.y1 {
            while self.pos < self.end {
                let entry = self.grid.ids[self.pos];
                self.pos += 1;
                if let Some(id) = self.reported_here(entry) {
                    return Some(id);
                }
            }
            if self.ix < self.x1 {
                self.ix += 1;
            } else {
                self.ix = self.x0;
                self.iy += 1;
                if self.iy > self.y1 {
                    break;
                }
            }
            self.enter_cell();
        }
        while let Some(&id) = self.grid.oversize.get(self.oversize) {
            self.oversize += 1;
            if Aabb::of(&self.obstacles[id as usize]).intersects(&self.b) {
                return Some(id);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rstar::AABB;

    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn wall(a: Vec2, b: Vec2) -> Obstacle {
        Obstacle {
            a,
            b,
            voronoi_a: mavguide_core::Heading::NORTH,
            voronoi_b: mavguide_core::Heading::NORTH,
        }
    }

    /// Short walls on a 500 m square, walls on exact cell edges, and a few long diagonal ones
    /// (the oversize list).
    fn walls(rng: &mut Lcg) -> Vec<Obstacle> {
        let mut w = Vec::new();
        for _ in 0..3000 {
            let a = Vec2::new(rng.next() * 500.0, rng.next() * 500.0);
            let d = Vec2::new(rng.next() * 40.0 - 20.0, rng.next() * 40.0 - 20.0);
            w.push(wall(a, a + d));
        }
        for k in 0..50 {
            let x = k as f64 * 10.0;
            w.push(wall(Vec2::new(x, 0.0), Vec2::new(x, 500.0)));
        }
        w.push(wall(Vec2::new(0.0, 0.0), Vec2::new(500.0, 500.0)));
        w.push(wall(Vec2::new(500.0, 0.0), Vec2::new(0.0, 500.0)));
        w
    }

    #[test]
    fn the_grid_answers_a_box_query_exactly_as_the_r_tree_does() {
        let mut rng = Lcg(99);
        let obstacles = walls(&mut rng);
        let index = WallIndex::new(&obstacles);
        assert!(
            !index.grid.oversize.is_empty(),
            "the test needs oversize walls"
        );
        let tree = r_tree(&obstacles);
        for k in 0..3000 {
            let c = Vec2::new(rng.next() * 600.0 - 50.0, rng.next() * 600.0 - 50.0);
            // Some queries exactly on wall coordinates, where the closed comparisons matter.
            let c = if k % 7 == 0 { obstacles[k].a } else { c };
            let r = [0.0, 0.14, 3.0, 20.0, 80.0, 1e9][k % 6];
            let mut grid: Vec<u32> = index.candidates(&obstacles, c, r).collect();
            let n = grid.len();
            grid.sort_unstable();
            grid.dedup();
            assert_eq!(grid.len(), n, "repeats at {c:?} r {r}");
            let h = [r, r];
            let env = AABB::from_corners(
                [c.east - h[0], c.north - h[1]],
                [c.east + h[0], c.north + h[1]],
            );
            let mut tree: Vec<u32> = tree
                .locate_in_envelope_intersecting(&env)
                .map(|e| e.data)
                .collect();
            tree.sort_unstable();
            assert_eq!(grid, tree, "at {c:?} r {r}");
        }
    }

    type Tree =
        rstar::RTree<rstar::primitives::GeomWithData<rstar::primitives::Line<[f64; 2]>, u32>>;

    /// The R-tree of the walls the index kept before the grid answered the nearest wall.
    fn r_tree(obstacles: &[Obstacle]) -> Tree {
        use rstar::primitives::{GeomWithData, Line};
        rstar::RTree::bulk_load(
            obstacles
                .iter()
                .enumerate()
                .map(|(i, o)| {
                    GeomWithData::new(
                        Line::new([o.a.east, o.a.north], [o.b.east, o.b.north]),
                        i as u32,
                    )
                })
                .collect(),
        )
    }

    /// The nearest wall as the index answered it with an R-tree before the grid did: rstar's
    /// nearest-neighbour walk, confirmed by the exact distance.
    fn nearest_by_r_tree(tree: &Tree, obstacles: &[Obstacle], p: Vec2) -> Option<(u32, f64)> {
        let mut best: Option<(u32, f64)> = None;
        for (e, d2) in tree.nearest_neighbor_iter_with_distance_2(&[p.east, p.north]) {
            if let Some((_, bd)) = best {
                let lim = bd + 1e-9 * (1.0 + bd);
                if d2 > lim * lim {
                    break;
                }
            }
            keep_nearer(&mut best, obstacles, p, e.data);
        }
        best
    }

    /// Every wall in id order, the first of the least distance kept.
    fn nearest_by_scan(obstacles: &[Obstacle], p: Vec2) -> Option<(u32, f64)> {
        let mut best: Option<(u32, f64)> = None;
        for (id, o) in obstacles.iter().enumerate() {
            let d = point_segment_distance(p, o.a, o.b);
            if best.is_none_or(|(_, bd)| d < bd) {
                best = Some((id as u32, d));
            }
        }
        best
    }

    /// Query points: anywhere about the walls, far from all of them, on their end points
    /// (shared by the walls of a closed ring: a tie at distance 0), halfway between the
    /// parallel walls (a tie at 5 m), on cell edges.
    fn nearest_queries(rng: &mut Lcg, obstacles: &[Obstacle], n: usize) -> Vec<Vec2> {
        (0..n)
            .map(|k| match k % 8 {
                0 | 1 => Vec2::new(rng.next() * 700.0 - 100.0, rng.next() * 700.0 - 100.0),
                2 => {
                    let far = [1e3, 1e4, 1e6][k % 3];
                    let a = rng.next() * std::f64::consts::TAU;
                    Vec2::new(250.0 + far * a.cos(), 250.0 + far * a.sin())
                }
                3 => obstacles[k % obstacles.len()].a,
                4 => obstacles[k % obstacles.len()].b,
                5 => Vec2::new(5.0 + 10.0 * (k % 50) as f64, rng.next() * 500.0),
                6 => Vec2::new((k % 50) as f64 * 10.0, (k % 37) as f64 * 10.0),
                _ => {
                    let o = &obstacles[k % obstacles.len()];
                    o.a + (o.b - o.a) * 0.5
                }
            })
            .collect()
    }

    /// Walls as [`walls`] gives, and closed rings whose walls share their end points.
    fn walls_and_rings(rng: &mut Lcg) -> Vec<Obstacle> {
        let mut w = walls(rng);
        for _ in 0..200 {
            let c = Vec2::new(rng.next() * 500.0, rng.next() * 500.0);
            let n = 3 + (rng.next() * 6.0) as usize;
            let corner = |i: usize| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                c + Vec2::new(8.0 * a.cos(), 8.0 * a.sin())
            };
            w.extend((0..n).map(|i| wall(corner(i), corner((i + 1) % n))));
        }
        w
    }

    #[test]
    fn the_nearest_wall_is_the_r_tree_s_and_the_scan_s() {
        let mut rng = Lcg(2024);
        let obstacles = walls_and_rings(&mut rng);
        let index = WallIndex::new(&obstacles);
        assert!(
            !index.grid.oversize.is_empty(),
            "the test needs oversize walls"
        );
        let tree = r_tree(&obstacles);
        let mut ties = 0;
        for p in nearest_queries(&mut rng, &obstacles, 4000) {
            let grid = index.nearest(&obstacles, p).map(|(id, d)| (id.0, d));
            let scan = nearest_by_scan(&obstacles, p);
            assert_eq!(grid, scan, "at {p:?}");
            assert_eq!(grid, nearest_by_r_tree(&tree, &obstacles, p), "at {p:?}");
            let (id, d) = scan.expect("walls");
            let tied = obstacles
                .iter()
                .filter(|o| point_segment_distance(p, o.a, o.b) == d)
                .count();
            ties += usize::from(tied > 1);
            assert!(id < obstacles.len() as u32);
        }
        assert!(ties > 300, "the test needs ties, had {ties}");
    }

    #[test]
    fn the_nearest_wall_on_sparse_and_degenerate_maps() {
        let mut rng = Lcg(7);
        let maps: Vec<Vec<Obstacle>> = vec![
            vec![wall(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0))],
            vec![wall(Vec2::new(3.0, 3.0), Vec2::new(3.0, 3.0 + 1e-3))],
            (0..100)
                .map(|i| wall(Vec2::new(i as f64, 5.0), Vec2::new(i as f64 + 1.0, 5.0)))
                .collect(),
            // Two clusters far apart: most cells empty.
            (0..400)
                .map(|i| {
                    let base = if i % 2 == 0 { 0.0 } else { 20_000.0 };
                    let a = Vec2::new(base + rng.next() * 50.0, base + rng.next() * 50.0);
                    wall(a, a + Vec2::new(1.0, 2.0))
                })
                .collect(),
        ];
        for obstacles in maps {
            let index = WallIndex::new(&obstacles);
            for p in nearest_queries(&mut rng, &obstacles, 800) {
                let grid = index.nearest(&obstacles, p).map(|(id, d)| (id.0, d));
                assert_eq!(grid, nearest_by_scan(&obstacles, p), "at {p:?}");
            }
            assert_eq!(index.nearest(&obstacles, Vec2::new(f64::NAN, 0.0)), None);
        }
        assert_eq!(WallIndex::new(&[]).nearest(&[], Vec2::new(1.0, 1.0)), None);
    }

    #[test]
    fn invalid_box_queries_find_nothing() {
        let mut rng = Lcg(5);
        let obstacles = walls(&mut rng);
        let index = WallIndex::new(&obstacles);
        let c = Vec2::new(250.0, 250.0);
        assert_eq!(index.candidates(&obstacles, c, f64::NAN).count(), 0);
        assert_eq!(index.candidates(&obstacles, c, -1.0).count(), 0);
        let nan = Vec2::new(f64::NAN, 0.0);
        assert_eq!(index.candidates(&obstacles, nan, 5.0).count(), 0);
        assert!(index.candidates(&obstacles, c, f64::INFINITY).count() == obstacles.len());
    }

    #[test]
    fn a_grid_over_one_wall_or_a_line_of_walls_works() {
        for obstacles in [
            vec![wall(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0))],
            (0..100)
                .map(|i| wall(Vec2::new(i as f64, 5.0), Vec2::new(i as f64 + 1.0, 5.0)))
                .collect(),
        ] {
            let index = WallIndex::new(&obstacles);
            let near: Vec<u32> = index
                .candidates(&obstacles, Vec2::new(5.0, 5.0), 5.0)
                .collect();
            assert!(near.contains(&0), "{near:?}");
        }
    }
}
