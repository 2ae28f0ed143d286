//! The scanning range sensor: for each wall near the aircraft, only the rays whose direction
//! falls inside the angle the wall subtends are tested, found by binary search over the rays'
//! pseudo-angles; the test itself is the exact ray-segment intersection.

use mavguide_core::geometry::{point_segment_distance, ray_segment_hit_along};
use mavguide_core::{ray_direction, Angle, Heading, ScanGeometry, Vec2};
use mavguide_world::World;

/// A scanning range sensor over one world.
#[derive(Clone, Debug)]
pub struct ScanSensor<'w> {
    world: &'w World,
    geometry: ScanGeometry,
    /// (sin, cos) of each ray's offset from the heading.
    offsets: Vec<(f64, f64)>,
    /// Each ray's pseudo-angle from the heading (see [`pseudo_angle`]), increasing with the ray
    /// index.
    pseudo: Vec<f64>,
}

/// A number that grows monotonically with the clockwise angle of the body-frame direction
/// (`right`, `forward`) from straight ahead, in (-2, 2] (the "diamond angle"): cheaper than
/// `atan2`, and only its order matters here.
fn pseudo_angle(right: f64, forward: f64) -> f64 {
    let sum = right.abs() + forward.abs();
    if sum == 0.0 {
        return 0.0;
    }
    let q = right / sum;
    if forward >= 0.0 {
        q
    } else if right >= 0.0 {
        2.0 - q
    } else {
        -2.0 - q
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

impl<'w> ScanSensor<'w> {
    /// A scan of `geometry` over `world` (a ray count outside [1, MAX_RAYS] is clamped).
    pub fn new(world: &'w World, geometry: ScanGeometry) -> Self {
        let geometry = clamped(geometry);
        let offsets: Vec<_> = (0..geometry.rays as usize)
            .map(|i| geometry.offset_sin_cos(i))
            .collect();
        let pseudo = offsets.iter().map(|&(s, c)| pseudo_angle(s, c)).collect();
        Self {
            world,
            geometry,
            offsets,
            pseudo,
        }
    }

    /// The geometry in use.
    pub fn geometry(&self) -> ScanGeometry {
        self.geometry
    }

    /// Writes the scan from `position` with `heading` into `ranges` (one per ray; extra
    /// elements are left alone): the distance to the first wall along each ray, or infinity.
    /// Allocates nothing.
    pub fn scan_into(&self, position: Vec2, heading: Heading, ranges: &mut [f64]) {
        let n = self.offsets.len().min(ranges.len());
        let ranges = &mut ranges[..n];
        ranges.fill(f64::INFINITY);
        if !position.is_finite() || !heading.radians().is_finite() {
            return;
        }
        let range = self.geometry.range_m;
        let hsc = sin_cos(heading);
        // Body frame: right = (cos h, -sin h), forward = (sin h, cos h) in (east, north).
        let to_body = |v: Vec2| {
            (
                v.east * hsc.1 - v.north * hsc.0,
                v.east * hsc.0 + v.north * hsc.1,
            )
        };
        for (_, o) in self.world.candidates_within(position, range) {
            let (ra, rb) = (o.a - position, o.b - position);
            let mut test = |lo: usize, hi: usize| {
                for (i, r) in ranges.iter_mut().enumerate().take(hi.min(n)).skip(lo) {
                    let d = direction(hsc, &self.offsets, i);
                    if let Some(t) = ray_segment_hit_along(o.a, o.b, position, d) {
                        if t < range && t < *r {
                            *r = t;
                        }
                    }
                }
            };
            if point_segment_distance(position, o.a, o.b) < 1e-9 {
                test(0, n);
                continue;
            }
            // The wall subtends the wedge from its counter-clockwise-most end, w1, clockwise to
            // w2 (less than 180 deg: the wall does not pass through the aircraft).
            let (w1, w2) = if ra.cross(rb) <= 0.0 {
                (ra, rb)
            } else {
                (rb, ra)
            };
            let (p1, p2) = (
                pseudo_angle(to_body(w1).0, to_body(w1).1),
                pseudo_angle(to_body(w2).0, to_body(w2).1),
            );
            let back = Vec2::new(-hsc.0, -hsc.1);
            let crosses_back = w1.cross(back) <= 0.0 && back.cross(w2) <= 0.0;
            // Rays are in increasing pseudo-angle; one extra ray each side absorbs rounding.
            let first_at_or_after = |p: f64| self.pseudo.partition_point(|&q| q < p);
            let last_before_or_at = |p: f64| self.pseudo.partition_point(|&q| q <= p);
            if crosses_back {
                test(first_at_or_after(p1).saturating_sub(1), n);
                test(0, last_before_or_at(p2) + 1);
            } else {
                test(
                    first_at_or_after(p1).saturating_sub(1),
                    last_before_or_at(p2) + 1,
                );
            }
        }
    }

    /// The angle of ray `i` from the heading.
    pub fn offset(&self, i: usize) -> Angle {
        self.geometry.offset(i)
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
