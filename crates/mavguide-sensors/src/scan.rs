//! The scanning range sensor: for each wall near the aircraft, only the rays whose direction
//! falls inside the angle the wall subtends are tested, found from the rays' pseudo-angles by a
//! lookup table; the test itself is the exact ray-segment intersection, run over a wedge's rays
//! without branches (the compiler tests two rays at once). Every wall's wedge is found before
//! any ray is tested, so that the walls' arithmetic overlaps. A flight's scans find the walls
//! near the aircraft through a caller-owned [`NearbyWalls`], which walks the world's index only
//! every few steps; the index's own answer is tested nearest wall first, the order that
//! decides between -0 and +0 when the aircraft is on a wall.
//! Every answer is the one testing every ray of every wall's wedge gives, bit for bit
//! (`tests/scan_reference.rs`).

use mavguide_core::geometry::{point_segment_distance, ray_segment_hit_along};
use mavguide_core::{ray_direction, Angle, Heading, ScanGeometry, Vec2};
use mavguide_world::{NearbyWalls, World};
use std::sync::Arc;

/// A scanning range sensor over one world.
#[derive(Clone, Debug)]
pub struct ScanSensor<'w> {
    world: &'w World,
    geometry: ScanGeometry,
    /// Its rays' tables, shared by its clones.
    fan: Arc<Fan>,
}

/// What the scan needs of its rays' directions, worked out once per field of view and ray
/// count.
#[derive(Debug)]
struct Fan {
    /// (sin, cos) of each ray's offset from the heading.
    offsets: Vec<(f64, f64)>,
    /// Each ray's pseudo-angle from the heading (see [`pseudo_angle`]), increasing with the ray
    /// index, then infinity (so that a search never runs off the end).
    pseudo: Vec<f64>,
    /// A lookup table over pseudo-angles in [-2, 2], which finds a wedge's rays without a
    /// binary search: `bins[b]` is the number of rays below the edge `-2 + b / bin_scale`.
    bins: Vec<u16>,
    /// Bins per unit of pseudo-angle, a power of two.
    bin_scale: f64,
    /// At least the most rays in any three consecutive bins: how far on from a bin's count a
    /// search can have to go (taken as steps without branches).
    steps: usize,
}

impl Fan {
    fn new(geometry: ScanGeometry) -> Fan {
        let offsets: Vec<_> = (0..geometry.rays as usize)
            .map(|i| geometry.offset_sin_cos(i))
            .collect();
        let mut pseudo: Vec<f64> = offsets.iter().map(|&(s, c)| pseudo_angle(s, c)).collect();
        // A power of two, so that the bins' edges are exact.
        let bins = (4 * offsets.len()).next_power_of_two().max(MIN_BINS);
        let bin_scale = bins as f64 / 4.0;
        let bins: Vec<u16> = (0..=bins)
            .map(|b| {
                let edge = -2.0 + b as f64 / bin_scale;
                pseudo.partition_point(|&q| q < edge) as u16
            })
            .collect();
        let steps = (0..bins.len())
            .map(|b| usize::from(bins[(b + 3).min(bins.len() - 1)] - bins[b]))
            .max()
            .unwrap_or(0)
            + 1;
        pseudo.push(f64::INFINITY);
        Fan {
            offsets,
            pseudo,
            bins,
            bin_scale,
            steps,
        }
    }
}

/// A number that grows monotonically with the clockwise angle of the body-frame direction
/// (`right`, `forward`) from straight ahead, in (-2, 2] (the "diamond angle"): cheaper than
/// `atan2`, and only its order matters here.
fn pseudo_angle(right: f64, forward: f64) -> f64 {
    let sum = right.abs() + forward.abs();
    let q = right / sum;
    // Selects, not branches: which quadrant a wall's end lies in is hard to predict.
    let two = if right >= 0.0 { 2.0 } else { -2.0 };
    let p = if forward >= 0.0 { q } else { two - q };
    if sum == 0.0 {
        0.0
    } else {
        p
    }
}

/// The geometry of `geometry` with an out-of-bounds ray count clamped to [1, MAX_RAYS].
fn clamped(geometry: ScanGeometry) -> ScanGeometry {
    ScanGeometry {
        rays: geometry.rays.clamp(1, ScanGeometry::MAX_RAYS),
        ..geometry
    }
}

/// Ray `i`'s direction in the local frame, for an aircraft whose heading has (sin, cos) `hsc`.
fn direction(hsc: (f64, f64), offsets: &[(f64, f64)], i: usize) -> Vec2 {
    ray_direction(hsc, offsets[i])
}

/// Every ray of `geometry` from `position` with `heading` against every wall of `world`, no
/// index: the reference the indexed sensor is tested against. Allocates.
pub fn brute_force_scan(
    world: &World,
    geometry: ScanGeometry,
    position: Vec2,
    heading: Heading,
) -> Vec<f64> {
    let geometry = clamped(geometry);
    let offsets: Vec<_> = (0..geometry.rays as usize)
        .map(|i| geometry.offset_sin_cos(i))
        .collect();
    let hsc = sin_cos(heading);
    (0..offsets.len())
        .map(|i| {
            let d = direction(hsc, &offsets, i);
            world
                .obstacles()
                .iter()
                .filter_map(|o| ray_segment_hit_along(o.a, o.b, position, d))
                .filter(|&t| t < geometry.range_m)
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

fn sin_cos(h: Heading) -> (f64, f64) {
    let r = h.radians();
    (r.sin(), r.cos())
}

/// The most walls [`ScanSensor::scan_into`] sorts on the stack (a power of two); the rest of
/// a crowded map's are tested after them, unsorted.
const NEAREST_MAX: usize = 32;

/// Below this distance, metres, walls are sorted as if the aircraft were on them.
const ON_IT_ORDER_M: f64 = 1e-6;

/// [`Wall::bounded`] works a wall's distance out exactly when its bounding box is nearer than
/// this, metres (twice [`ON_IT_ORDER_M`]).
const EXACT_BELOW_M: f64 = 2e-6;

/// Where one scan looks from.
struct View {
    position: Vec2,
    /// (sin, cos) of the heading.
    hsc: (f64, f64),
    range: f64,
    /// The rays scanned: the fan's, or fewer if the caller gave fewer ranges.
    rays: usize,
    /// A wall's bounding box at least the square root of this away is out of range, with
    /// room for [`Wall::nearest_hit`]'s allowance: `(range (1 + 1e-6) + 1e-6)^2`.
    in_range_below_sq: f64,
}

/// A wall near the aircraft, as the scan tests it.
#[derive(Clone, Copy, Default)]
struct Wall {
    a: Vec2,
    b: Vec2,
    /// Its distance from the aircraft, metres (from [`Wall::bounded`], far from it: a lower
    /// bound, at least [`EXACT_BELOW_M`]).
    distance: f64,
    /// No ray's hit on this wall, as `ray_segment_hit_along` computes it, is less than this
    /// (minus infinity when the aircraft is so close to the wall's line that rounding could
    /// bring a grazing ray's hit much nearer than the wall): at the range or beyond, the
    /// wall is not tested.
    nearest_hit: f64,
}

impl Wall {
    fn new(view: &View, a: Vec2, b: Vec2) -> Self {
        let distance = point_segment_distance(view.position, a, b);
        Wall {
            a,
            b,
            distance,
            nearest_hit: if far_from_line(view, a, b) {
                distance * (1.0 - 1e-9) - 1e-9
            } else {
                f64::NEG_INFINITY
            },
        }
    }

    /// A wall for a scan that tests its walls in any order: cheaper than [`Wall::new`], with
    /// its numbers where they decide anything. Its distance is exact only within
    /// [`EXACT_BELOW_M`] of its bounding box; and of the walls [`Wall::new`] finds out of
    /// range (those whose rays cannot hit within range), only those whose bounding box is out
    /// of range too are found so.
    fn bounded(view: &View, a: Vec2, b: Vec2) -> Self {
        let p = view.position;
        let dx = (a.east.min(b.east) - p.east).max(p.east - a.east.max(b.east));
        let dy = (a.north.min(b.north) - p.north).max(p.north - a.north.max(b.north));
        let (dx, dy) = (dx.max(0.0), dy.max(0.0));
        let box_sq = dx * dx + dy * dy;
        if box_sq < EXACT_BELOW_M * EXACT_BELOW_M {
            return Wall::new(view, a, b);
        }
        // Out of range: its distance d, at least the box's, gives d (1 - 1e-9) - 1e-9 at
        // least the range, so [`Wall::new`]'s bound is the range or more.
        let out = box_sq >= view.in_range_below_sq && far_from_line(view, a, b);
        Wall {
            a,
            b,
            distance: EXACT_BELOW_M,
            nearest_hit: if out { view.range } else { f64::NEG_INFINITY },
        }
    }

    /// Where the `k`th wall met goes in the order walls are tested: by distance (never
    /// negative, so its bits sort as integers; the lowest bits, far below a micrometre, give
    /// way to `k`), the walls the aircraft is on (distance 0 here) first, in the order met.
    fn order(&self, k: usize) -> u64 {
        let d = if self.distance < ON_IT_ORDER_M {
            0.0
        } else {
            self.distance
        };
        (d.to_bits() & !(NEAREST_MAX as u64 - 1)) | k as u64
    }
}

/// Up to [`NEAREST_MAX`] walls, on the stack, to be tested nearest first (ties in the order
/// they were met).
struct Nearest {
    walls: [Wall; NEAREST_MAX],
    order: [u64; NEAREST_MAX],
    count: usize,
}

impl Nearest {
    fn new() -> Self {
        Nearest {
            walls: [Wall::default(); NEAREST_MAX],
            order: [0; NEAREST_MAX],
            count: 0,
        }
    }

    fn is_full(&self) -> bool {
        self.count == NEAREST_MAX
    }

    /// Adds `wall` (there must be room).
    fn push(&mut self, wall: Wall) {
        self.walls[self.count] = wall;
        self.order[self.count] = wall.order(self.count);
        self.count += 1;
    }

    /// Tests each wall's wedge with `sensor`, nearest first (ties in the order met): the
    /// order that decides between a hit at -0 and one at +0 as the index's order does.
    fn test_nearest_first(&mut self, sensor: &ScanSensor<'_>, view: &View, ranges: &mut [f64]) {
        let order = &mut self.order[..self.count];
        order.sort_unstable();
        let mask = NEAREST_MAX as u64 - 1;
        let ks = order.iter().map(|&key| (key & mask) as usize);
        test_in(&self.walls, ks, sensor, view, ranges);
    }

    /// Tests each wall's wedge with `sensor` in the order met: the same numbers when no hit
    /// can be at 0 (every ray keeps the least of its hits, whatever their order).
    fn test_as_met(&self, sensor: &ScanSensor<'_>, view: &View, ranges: &mut [f64]) {
        test_in(&self.walls, 0..self.count, sensor, view, ranges);
    }
}

/// Tests the wedges of `walls[k]` for each `k` of `ks` (at most [`NEAREST_MAX`]), in that
/// order. Every wedge's rays are found first: that work does not depend on the rays' ranges,
/// so the processor overlaps the walls' (long) chains of arithmetic.
fn test_in(
    walls: &[Wall],
    ks: impl Iterator<Item = usize> + Clone,
    sensor: &ScanSensor<'_>,
    view: &View,
    ranges: &mut [f64],
) {
    let mut spans = [Spans::default(); NEAREST_MAX];
    for (spans, k) in spans.iter_mut().zip(ks.clone()) {
        *spans = sensor.wedge(view, &walls[k], ranges.len());
    }
    for (spans, k) in spans.iter().zip(ks) {
        sensor.test_rays(view, &walls[k], *spans, ranges);
    }
}

/// True when the aircraft is at least 1e-4 of `S` from the line of the wall `a`-`b`, where `S`
/// bounds the distances involved (the wall's length, the aircraft's to `a`, the range). Then a
/// ray's hit, the ratio of two cross products, is computed to a relative error of some
/// `1e-16 * S / h` (h the distance to the line), far below the 1e-9 [`Wall::nearest_hit`]
/// allows; nearer the line (a ray grazing the wall end on) no bound is claimed.
fn far_from_line(view: &View, a: Vec2, b: Vec2) -> bool {
    let (w, e) = (a - view.position, b - a);
    let cross = w.cross(e);
    let s = w.east.abs() + w.north.abs() + e.east.abs() + e.north.abs() + view.range;
    cross * cross >= 1e-8 * e.dot(e) * s * s
}

/// The least number of bins of the pseudo-angle lookup table ([`ScanSensor::bins`]).
const MIN_BINS: usize = 256;

impl<'w> ScanSensor<'w> {
    /// A scan of `geometry` over `world` (a ray count outside [1, MAX_RAYS] is clamped).
    pub fn new(world: &'w World, geometry: ScanGeometry) -> Self {
        let geometry = clamped(geometry);
        Self {
            world,
            geometry,
            fan: Arc::new(Fan::new(geometry)),
        }
    }

    /// The geometry in use.
    pub fn geometry(&self) -> ScanGeometry {
        self.geometry
    }

    /// The world it scans.
    pub fn world(&self) -> &'w World {
        self.world
    }

    /// Writes the scan from `position` with `heading` into `ranges` (one per ray; extra
    /// elements are left alone): the distance to the first wall along each ray, or infinity.
    /// Allocates nothing.
    ///
    /// Each wall is tested against the rays of the wedge it subtends, nearest wall first; a
    /// wall no ray can meet within range is not tested: the
    /// numbers testing every ray of every wedge gives, with far fewer tests.
    pub fn scan_into(&self, position: Vec2, heading: Heading, ranges: &mut [f64]) {
        if let Some(view) = self.view(position, heading, ranges) {
            self.scan_looked_up(&view, &mut ranges[..view.rays]);
        }
    }

    /// [`Self::scan_into`] (the same numbers) with the walls near the aircraft found through
    /// `nearby`, kept between a flight's scans, so that the index is walked every few steps.
    pub fn scan_into_near(
        &self,
        nearby: &mut NearbyWalls,
        position: Vec2,
        heading: Heading,
        ranges: &mut [f64],
    ) {
        if let Some(view) = self.view(position, heading, ranges) {
            let ranges = &mut ranges[..view.rays];
            if !self.scan_nearby(nearby, &view, ranges) {
                self.scan_looked_up(&view, ranges);
            }
        }
    }

    /// Fills the rays of `ranges` (cut to the fan) with infinity, and says where the scan looks
    /// from, if it can look at all.
    fn view(&self, position: Vec2, heading: Heading, ranges: &mut [f64]) -> Option<View> {
        let n = self.fan.offsets.len().min(ranges.len());
        ranges[..n].fill(f64::INFINITY);
        (position.is_finite() && heading.radians().is_finite()).then(|| View {
            position,
            hsc: sin_cos(heading),
            range: self.geometry.range_m,
            rays: n,
            in_range_below_sq: {
                let r = self.geometry.range_m * (1.0 + 1e-6) + 1e-6;
                r * r
            },
        })
    }

    /// The scan from the walls `nearby` gives (the index's candidates, in another order).
    /// False, `ranges` untouched, when they cannot give the looked-up scan's numbers for
    /// certain: more walls than are sorted, or the aircraft on one (where the index's order
    /// decides between -0 and +0).
    fn scan_nearby(&self, nearby: &mut NearbyWalls, view: &View, ranges: &mut [f64]) -> bool {
        let mut nearest = Nearest::new();
        for (_, a, b) in self.world.walls_near(nearby, view.position, view.range) {
            let wall = Wall::bounded(view, a, b);
            if wall.distance < ON_IT_ORDER_M || nearest.is_full() {
                return false;
            }
            if wall.nearest_hit < view.range {
                nearest.push(wall);
            }
        }
        nearest.test_as_met(self, view, ranges);
        true
    }

    /// The scan from the walls the index yields.
    fn scan_looked_up(&self, view: &View, ranges: &mut [f64]) {
        let mut nearest = Nearest::new();
        let mut candidates = self.world.candidates_within(view.position, view.range);
        for (_, o) in candidates.by_ref() {
            let wall = Wall::new(view, o.a, o.b);
            if wall.nearest_hit >= view.range {
                continue;
            }
            nearest.push(wall);
            if nearest.is_full() {
                break;
            }
        }
        // Ties in the index's order: a hit at t = 0 may be -0 or +0, and the first one met is
        // kept.
        nearest.test_nearest_first(self, view, ranges);
        // A crowded map: the rest in the index's order (the walls the aircraft is on among
        // them came after those among the first in that order too).
        for (_, o) in candidates {
            let wall = Wall::new(view, o.a, o.b);
            if wall.nearest_hit < view.range {
                let spans = self.wedge(view, &wall, ranges.len());
                self.test_rays(view, &wall, spans, ranges);
            }
        }
    }

    /// The rays of the wedge `wall` subtends, of `n` rays (all of them if the aircraft is on
    /// it).
    fn wedge(&self, view: &View, wall: &Wall, n: usize) -> Spans {
        if wall.distance < 1e-9 {
            return Spans([(0, n as u16), (0, 0)]);
        }
        let hsc = view.hsc;
        let (ra, rb) = (wall.a - view.position, wall.b - view.position);
        // Body frame: right = (cos h, -sin h), forward = (sin h, cos h) in (east, north).
        let to_body = |v: Vec2| {
            (
                v.east * hsc.1 - v.north * hsc.0,
                v.east * hsc.0 + v.north * hsc.1,
            )
        };
        // The wall subtends the wedge from its counter-clockwise-most end, w1, clockwise to
        // w2 (less than 180 deg: the wall does not pass through the aircraft).
        let (w1, w2) = if ra.cross(rb) <= 0.0 {
            (ra, rb)
        } else {
            (rb, ra)
        };
        let (b1, b2) = (to_body(w1), to_body(w2));
        let (p1, p2) = (pseudo_angle(b1.0, b1.1), pseudo_angle(b2.0, b2.1));
        let back = Vec2::new(-hsc.0, -hsc.1);
        let crosses_back = (w1.cross(back) <= 0.0) & (back.cross(w2) <= 0.0);
        // Rays are in increasing pseudo-angle; one extra ray each side absorbs rounding.
        let first = self.first_at_or_after(p1).saturating_sub(1) as u16;
        let last = (self.last_before_or_at(p2) + 1).min(n) as u16;
        let n = n as u16;
        Spans(if crosses_back {
            [(first, n), (0, last)]
        } else {
            [(first, last), (0, 0)]
        })
    }

    /// Tests the rays of `spans` against `wall`.
    fn test_rays(&self, view: &View, wall: &Wall, spans: Spans, ranges: &mut [f64]) {
        let hit = Hit::new(view, wall);
        let n = ranges.len();
        for (lo, hi) in spans.0 {
            let (lo, hi) = (usize::from(lo), usize::from(hi).min(n));
            if lo >= hi {
                continue;
            }
            let (ranges, offsets) = (&mut ranges[lo..hi], &self.fan.offsets[lo..hi]);
            if hit.test_all(view.hsc, offsets, ranges) {
                for (r, &offset) in ranges.iter_mut().zip(offsets) {
                    let d = ray_direction(view.hsc, offset);
                    if d.cross(hit.e) == 0.0 {
                        hit.test_parallel(d, r);
                    }
                }
            }
        }
    }

    /// The first ray whose pseudo-angle is at least `p` (the number of rays below it).
    fn first_at_or_after(&self, p: f64) -> usize {
        self.count_from_bin(p, |q| q < p)
    }

    /// The number of rays whose pseudo-angle is at most `p`.
    fn last_before_or_at(&self, p: f64) -> usize {
        self.count_from_bin(p, |q| q <= p)
    }

    /// The number of rays whose pseudo-angle passes `below` (true for a first run of rays),
    /// counted on from the lookup table's count for `p`.
    fn count_from_bin(&self, p: f64, below: impl Fn(f64) -> bool) -> usize {
        let pseudo = &self.fan.pseudo;
        let mut i = self.no_later_than(p);
        for _ in 0..self.fan.steps {
            i += usize::from(below(pseudo[i]));
        }
        // Never taken, by the bound: the count stands on the comparisons alone.
        while below(pseudo[i]) {
            i += 1;
        }
        i
    }

    /// A number of rays, all of pseudo-angle below `p`: those below the edge of the bin before
    /// `p`'s (whatever the rounding of `p`'s bin).
    fn no_later_than(&self, p: f64) -> usize {
        // The bin before p's; NaN gives bin 0 (`as` saturates).
        let before = ((p + 2.0) * self.fan.bin_scale - 1.0).max(0.0) as u32 as usize;
        usize::from(self.fan.bins[before.min(self.fan.bins.len() - 1)])
    }

    /// The angle of ray `i` from the heading.
    pub fn offset(&self, i: usize) -> Angle {
        self.geometry.offset(i)
    }
}

/// The rays a wall's wedge covers: up to two spans of ray indices, `lo..hi` (two when the
/// wedge straddles the fan's break behind the aircraft), first then second.
#[derive(Clone, Copy, Default)]
struct Spans([(u16, u16); 2]);

/// One wall's ray test with what does not depend on the ray worked out once: the numbers
/// [`ray_segment_hit_along`] gives, by the same operations (`tests/scan_reference.rs` checks
/// them bit for bit).
struct Hit {
    a: Vec2,
    b: Vec2,
    position: Vec2,
    range: f64,
    /// From the aircraft to `a`.
    w: Vec2,
    /// From `a` to `b`.
    e: Vec2,
    /// `w x e`.
    w_cross_e: f64,
}

impl Hit {
    fn new(view: &View, wall: &Wall) -> Self {
        let (w, e) = (wall.a - view.position, wall.b - wall.a);
        Hit {
            a: wall.a,
            b: wall.b,
            position: view.position,
            range: view.range,
            w,
            e,
            w_cross_e: w.cross(e),
        }
    }

    /// The exact ray test for every ray of `offsets` (for a heading with (sin, cos) `hsc`) but
    /// those parallel to the wall, which it leaves alone and says there are. Straight-line
    /// code: the compiler tests several rays at once.
    #[inline]
    fn test_all(&self, hsc: (f64, f64), offsets: &[(f64, f64)], ranges: &mut [f64]) -> bool {
        let mut parallel = false;
        for (r, &offset) in ranges.iter_mut().zip(offsets) {
            let d = ray_direction(hsc, offset);
            let denom = d.cross(self.e);
            // A parallel ray's quotients are infinite or NaN: no hit here.
            parallel |= denom == 0.0;
            let t = self.w_cross_e / denom;
            let s = self.w.cross(d) / denom;
            let hit = (t >= 0.0) & (t < self.range) & (t < *r) & (0.0..=1.0).contains(&s);
            *r = if hit { t } else { *r };
        }
        parallel
    }

    /// Lowers `r` to the hit along the ray of unit direction `d`, parallel to the wall, if it
    /// is nearer and within range: the general test, for the rays [`Self::test_all`] leaves.
    fn test_parallel(&self, d: Vec2, r: &mut f64) {
        if let Some(t) = ray_segment_hit_along(self.a, self.b, self.position, d) {
            if t < self.range && t < *r {
                *r = t;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::pseudo_angle;

    #[test]
    fn pseudo_angle_grows_with_the_clockwise_angle() {
        let mut last = f64::NEG_INFINITY;
        for k in -179..=180 {
            let a = (k as f64).to_radians();
            let p = pseudo_angle(a.sin(), a.cos());
            assert!(p > last, "{k}: {p} <= {last}");
            last = p;
        }
    }
}
