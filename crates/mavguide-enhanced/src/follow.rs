//! Pure pursuit (Coulter 1992): steer toward the point a lookahead distance ahead along the
//! path, at the yaw rate of the circular arc through it, `2 V sin(eta) / L`.

use crate::plan::Path;
use mavguide_core::geometry::point_segment_distance;
use mavguide_core::{Heading, Vec2, YawRate};

/// Where the follower is on its path.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Progress {
    /// Index of the path segment the aircraft is nearest.
    pub segment: usize,
}

/// The point `lookahead_m` along `path` beyond the point of segment `from` nearest `position`
/// (searching forward from `progress`, which it advances), or the path's end.
pub fn lookahead_point(
    path: &Path,
    progress: &mut Progress,
    position: Vec2,
    lookahead_m: f64,
) -> Option<Vec2> {
    let pts = path.points();
    if pts.len() < 2 {
        return pts.first().copied();
    }
    // The nearest segment from here on (a few ahead suffice: the path is re-planned often).
    let from = progress.segment.min(pts.len() - 2);
    let mut best = from;
    let mut best_d = f64::INFINITY;
    for k in from..(from + 4).min(pts.len() - 1) {
        let d = point_segment_distance(position, pts[k], pts[k + 1]);
        if d < best_d {
            best_d = d;
            best = k;
        }
    }
    progress.segment = best;
    // The projection on that segment, then walk `lookahead_m` on.
    let (a, b) = (pts[best], pts[best + 1]);
    let e = b - a;
    let len2 = e.dot(e);
    let s = if len2 > 0.0 {
        ((position - a).dot(e) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut here = a + e * s;
    let mut left = lookahead_m;
    let mut k = best;
    loop {
        let next = pts[k + 1];
        let d = here.distance(next);
        if d >= left {
            return Some(here + (next - here) * (left / d));
        }
        left -= d;
        here = next;
        k += 1;
        if k + 1 >= pts.len() {
            return Some(here);
        }
    }
}

/// The pure-pursuit yaw rate toward `aim` from `position` with `heading` at `speed_mps`,
/// limited to `limit_rps`.
pub fn pursue(
    position: Vec2,
    heading: Heading,
    aim: Vec2,
    speed_mps: f64,
    limit_rps: f64,
) -> YawRate {
    let l = position.distance(aim);
    if l < 1e-9 {
        return YawRate::ZERO;
    }
    let eta = heading.turn_to(Heading::bearing(position, aim)).radians();
    // Behind the aircraft (|eta| > 90 deg) turn at the limit, the shorter way.
    let rate = if libm::fabs(eta) > core::f64::consts::FRAC_PI_2 {
        limit_rps * eta.signum()
    } else {
        2.0 * speed_mps * libm::sin(eta) / l
    };
    YawRate::from_rps(rate).clamped(limit_rps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pursues_toward_the_lookahead_point() {
        let r = pursue(
            Vec2::new(0.0, 0.0),
            Heading::NORTH,
            Vec2::new(8.0, 8.0),
            10.0,
            2.0,
        );
        // eta = 45 deg, L = 8 sqrt 2: 2 * 10 * sin 45 / 11.3 = 1.25 rad/s, to the right.
        assert!((r.rps() - 1.25).abs() < 1e-9, "{r:?}");
        let behind = pursue(
            Vec2::new(0.0, 0.0),
            Heading::NORTH,
            Vec2::new(-1.0, -8.0),
            10.0,
            1.5,
        );
        assert_eq!(behind.rps(), -1.5);
    }
}
