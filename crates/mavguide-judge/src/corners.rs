//! Convex corners, and the polygonal caps that stand in for the clearance disc around them.
//!
//! Where walls meet at a point (or a wall ends), the directions of the walls leaving it split
//! the turn around it into gaps. A gap wider than a half-turn is a *convex* corner seen from
//! that side: the set of points within the clearance of the walls has a circular arc there, of
//! angle `gap - pi`, between the two walls' outward normals (and nowhere else: around a corner
//! of gap `<= pi`, every point within the clearance of the corner is within the clearance of
//! one of its walls' straight sides). A [`Cap`] replaces that arc by the circumscribed polygon
//! of `k = ceil(arc / MAX_CAP_STEP_RAD)` equal pieces; its `k` outer vertices are where a
//! shortest path may bend.

use core::f64::consts::PI;

use mavguide_core::{Obstacle, Vec2};

use crate::geom::{math_angle, radial};

/// The largest angle of arc one cap piece replaces, radians (30 deg). Smaller is closer to the
/// true arc (see the crate docs for the error bound) but gives more vertices.
pub const MAX_CAP_STEP_RAD: f64 = PI / 6.0;

/// Gaps within this of a half-turn are treated as straight (no cap), radians: the arc left out
/// bulges `r (1 - cos(1e-6 / 2))`, about `1e-13 r`, far below the slack of the tests.
pub(crate) const FLAT_TOL_RAD: f64 = 1e-6;

/// The polygonal cap at one convex corner: the circumscribed polygon of the arc of radius `r`
/// about `corner` from math angle `start_rad` counter-clockwise through `span_rad`, closed
/// through the corner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Cap {
    /// The wall endpoint.
    pub corner: Vec2,
    /// Math angle (counter-clockwise from east) of the first wall's outward normal.
    pub start_rad: f64,
    /// Angle of the arc, `gap - pi`, in `(0, pi]`.
    pub span_rad: f64,
    /// Number of polygon pieces.
    pub pieces: usize,
}

impl Cap {
    fn new(corner: Vec2, start_rad: f64, span_rad: f64) -> Self {
        // Less a hair so that exact multiples (a right angle is three 30 deg pieces) are not
        // rounded up to one piece more.
        let pieces = ((span_rad / MAX_CAP_STEP_RAD - 1e-9).ceil() as usize).max(1);
        Self {
            corner,
            start_rad,
            span_rad,
            pieces,
        }
    }

    /// Angle each piece replaces, radians.
    pub fn step_rad(&self) -> f64 {
        self.span_rad / self.pieces as f64
    }

    /// The outer vertices of the cap whose tangent circle has radius `r`, in counter-clockwise
    /// order: `corner + r / cos(step / 2)` along the middle of each piece.
    pub fn vertices(&self, r: f64) -> impl Iterator<Item = Vec2> + '_ {
        let step = self.step_rad();
        let dist = r / (step / 2.0).cos();
        (0..self.pieces)
            .map(move |j| self.corner + radial(self.start_rad + (j as f64 + 0.5) * step) * dist)
    }

    /// The cap as half-planes `(n, h)`, inside where `n . x <= h` for all: one tangent line of
    /// the circle of radius `r` per piece boundary, and the two wall normals through the
    /// corner that close it. The normals are exact unit vectors from angles, not differences of
    /// nearby points, so thin caps stay accurate.
    pub fn planes(&self, r: f64, out: &mut Vec<(Vec2, f64)>) {
        let step = self.step_rad();
        for j in 0..=self.pieces {
            let n = radial(self.start_rad + j as f64 * step);
            out.push((n, n.dot(self.corner) + r));
        }
        for n in [
            radial(self.start_rad - PI / 2.0),
            radial(self.start_rad + self.span_rad + PI / 2.0),
        ] {
            out.push((n, n.dot(self.corner)));
        }
    }

    /// Bounding box of the cap of tangent radius `r`.
    pub fn envelope(&self, r: f64) -> ([f64; 2], [f64; 2]) {
        let ends = [
            self.corner,
            self.corner + radial(self.start_rad) * r,
            self.corner + radial(self.start_rad + self.span_rad) * r,
        ];
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in ends.into_iter().chain(self.vertices(r)) {
            lo = [lo[0].min(p.east), lo[1].min(p.north)];
            hi = [hi[0].max(p.east), hi[1].max(p.north)];
        }
        (lo, hi)
    }
}

/// The directions of the walls leaving each distinct endpoint, as math angles sorted
/// ascending, endpoints in (east, north) order: deterministic, whatever the obstacle order.
fn wall_fans(obstacles: &[Obstacle]) -> Vec<(Vec2, Vec<f64>)> {
    let mut ends: Vec<(Vec2, f64)> = obstacles
        .iter()
        .flat_map(|o| [(o.a, math_angle(o.b - o.a)), (o.b, math_angle(o.a - o.b))])
        .collect();
    ends.sort_by(|x, y| {
        x.0.east
            .total_cmp(&y.0.east)
            .then(x.0.north.total_cmp(&y.0.north))
            .then(x.1.total_cmp(&y.1))
    });
    let mut fans: Vec<(Vec2, Vec<f64>)> = Vec::new();
    for (p, a) in ends {
        match fans.last_mut() {
            Some((q, angles)) if *q == p => {
                if angles.last() != Some(&a) {
                    angles.push(a);
                }
            }
            _ => fans.push((p, vec![a])),
        }
    }
    fans
}

/// The gaps around one endpoint: `(first wall angle, gap)` counter-clockwise, for each pair of
/// consecutive walls (one gap of a full turn at a wall's free end).
fn gaps(angles: &[f64]) -> impl Iterator<Item = (f64, f64)> + '_ {
    (0..angles.len()).map(move |i| {
        let next = if i + 1 < angles.len() {
            angles[i + 1]
        } else {
            angles[0] + 2.0 * PI
        };
        (angles[i], next - angles[i])
    })
}

/// A cap for every gap wider than a half-turn at every wall endpoint of the map (convex
/// corners facing free space, and also those facing a building's interior, whose vertices the
/// caller drops as inside the building).
pub(crate) fn caps(obstacles: &[Obstacle]) -> Vec<Cap> {
    let mut out = Vec::new();
    for (p, angles) in wall_fans(obstacles) {
        for (first, gap) in gaps(&angles) {
            if gap > PI + FLAT_TOL_RAD {
                out.push(Cap::new(p, first + PI / 2.0, gap - PI));
            }
        }
    }
    out
}

/// For the brute-force reference only: the offset point of every *non-convex* gap (the
/// meeting point of the two walls' offset lines at distance `r`, on the gap's bisector), so
/// that the reference also tries bending where, by the theory, a shortest path never does.
pub(crate) fn concave_offsets(obstacles: &[Obstacle], r: f64) -> Vec<Vec2> {
    let mut out = Vec::new();
    for (p, angles) in wall_fans(obstacles) {
        for (first, gap) in gaps(&angles) {
            if gap > 1e-3 && gap <= PI + FLAT_TOL_RAD {
                out.push(p + radial(first + gap / 2.0) * (r / (gap / 2.0).sin()));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavguide_core::geometry::point_segment_distance;
    use mavguide_core::Heading;

    fn wall(a: Vec2, b: Vec2) -> Obstacle {
        Obstacle {
            a,
            b,
            voronoi_a: Heading::NORTH,
            voronoi_b: Heading::NORTH,
        }
    }

    #[test]
    fn a_square_has_four_quarter_caps_outside_and_four_offsets_inside() {
        let p = [
            Vec2::new(0.0, 0.0),
            Vec2::new(10.0, 0.0),
            Vec2::new(10.0, 10.0),
            Vec2::new(0.0, 10.0),
        ];
        let obs: Vec<_> = (0..4).map(|i| wall(p[i], p[(i + 1) % 4])).collect();
        let caps = caps(&obs);
        assert_eq!(caps.len(), 4, "{caps:?}");
        for c in &caps {
            assert!((c.span_rad - PI / 2.0).abs() < 1e-12);
            assert_eq!(c.pieces, 3);
            // Every vertex is outside the square, at more than r from both walls.
            for v in c.vertices(1.0) {
                let d = obs
                    .iter()
                    .map(|o| point_segment_distance(v, o.a, o.b))
                    .fold(f64::INFINITY, f64::min);
                assert!(d > 1.0 - 1e-12, "{v:?} {d}");
                assert!(v.east < 0.0 || v.east > 10.0 || v.north < 0.0 || v.north > 10.0);
            }
        }
        // The concave offsets are the inner corners of the inset square, 1 m in.
        let inner = concave_offsets(&obs, 1.0);
        assert_eq!(inner.len(), 4);
        assert!(inner
            .iter()
            .any(|q| q.distance(Vec2::new(1.0, 1.0)) < 1e-12));
    }

    #[test]
    fn a_free_wall_end_is_a_half_turn_cap_covering_the_disc() {
        let obs = [wall(Vec2::new(0.0, 0.0), Vec2::new(5.0, 0.0))];
        let caps = caps(&obs);
        assert_eq!(caps.len(), 2);
        for c in &caps {
            assert!((c.span_rad - PI).abs() < 1e-12);
            let mut planes = Vec::new();
            c.planes(1.0, &mut planes);
            // Points of the clearance disc on the cap's side are inside the cap polygon.
            for i in 0..=36 {
                let q = c.corner + radial(c.start_rad + c.span_rad * i as f64 / 36.0) * 0.999;
                assert!(planes.iter().all(|&(n, h)| n.dot(q) <= h + 1e-12), "{q:?}");
            }
            // The vertices are on the polygon boundary.
            for v in c.vertices(1.0) {
                let worst = planes
                    .iter()
                    .map(|&(n, h)| n.dot(v) - h)
                    .fold(f64::NEG_INFINITY, f64::max);
                assert!(worst.abs() < 1e-12, "{worst}");
            }
        }
    }
}
