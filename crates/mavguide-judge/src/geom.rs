//! Small plane-geometry helpers the path search needs beyond `mavguide_core::geometry`.

use mavguide_core::Vec2;

/// The unit vector at math angle `rad` (counter-clockwise from east), as (east, north).
pub(crate) fn radial(rad: f64) -> Vec2 {
    Vec2::new(rad.cos(), rad.sin())
}

/// Math angle (counter-clockwise from east) of `v`, in (-pi, pi].
pub(crate) fn math_angle(v: Vec2) -> f64 {
    v.north.atan2(v.east)
}

/// True when the segment `p`-`q` meets the closed box `lo`..`hi` (slab test). A conservative
/// pre-filter: callers test the exact geometry of what the box holds afterwards.
pub(crate) fn segment_meets_box(p: Vec2, q: Vec2, lo: [f64; 2], hi: [f64; 2]) -> bool {
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (s, e, l, h) in [
        (p.east, q.east - p.east, lo[0], hi[0]),
        (p.north, q.north - p.north, lo[1], hi[1]),
    ] {
        if e == 0.0 {
            if s < l || s > h {
                return false;
            }
            continue;
        }
        let (a, b) = ((l - s) / e, (h - s) / e);
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        t0 = t0.max(a);
        t1 = t1.min(b);
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// Distance from `p` to the closed box `lo`..`hi` (0 inside).
pub(crate) fn point_box_distance(p: Vec2, lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let de = (lo[0] - p.east).max(0.0).max(p.east - hi[0]);
    let dn = (lo[1] - p.north).max(0.0).max(p.north - hi[1]);
    (de * de + dn * dn).sqrt()
}

/// True when some corner of the box `lo`..`hi` satisfies `a . (x - o) >= 0`, give or take a
/// relative `1e-9`: the box meets that closed half-plane (leniently, as a pre-filter must).
pub(crate) fn box_meets_half_plane(lo: [f64; 2], hi: [f64; 2], o: Vec2, a: Vec2) -> bool {
    [
        Vec2::new(lo[0], lo[1]),
        Vec2::new(hi[0], lo[1]),
        Vec2::new(lo[0], hi[1]),
        Vec2::new(hi[0], hi[1]),
    ]
    .iter()
    .any(|&c| a.dot(c - o) >= -1e-9 * a.norm() * (c - o).norm())
}

/// Clips the segment `p`-`q` against the convex region `{x : n . x <= h for every (n, h)}`:
/// true when some point of the segment is in it (Cyrus-Beck).
pub(crate) fn segment_meets_convex(p: Vec2, q: Vec2, planes: &[(Vec2, f64)]) -> bool {
    let d = q - p;
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for &(n, h) in planes {
        let num = h - n.dot(p);
        let den = n.dot(d);
        if den == 0.0 {
            if num < 0.0 {
                return false;
            }
        } else if den > 0.0 {
            t1 = t1.min(num / den);
        } else {
            t0 = t0.max(num / den);
        }
        if t0 > t1 {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slab_test_meets_and_misses() {
        let (lo, hi) = ([0.0, 0.0], [1.0, 1.0]);
        assert!(segment_meets_box(
            Vec2::new(-1.0, 0.5),
            Vec2::new(2.0, 0.5),
            lo,
            hi
        ));
        assert!(!segment_meets_box(
            Vec2::new(-1.0, 2.0),
            Vec2::new(2.0, 1.5),
            lo,
            hi
        ));
        assert!(segment_meets_box(
            Vec2::new(0.5, 0.5),
            Vec2::new(0.5, 0.5),
            lo,
            hi
        ));
        assert!(!segment_meets_box(
            Vec2::new(1.5, -3.0),
            Vec2::new(1.5, 3.0),
            lo,
            hi
        ));
        assert_eq!(point_box_distance(Vec2::new(4.0, 5.0), lo, hi), 5.0);
    }

    #[test]
    fn cyrus_beck_clips_a_square() {
        let sq = [
            (Vec2::new(1.0, 0.0), 1.0),
            (Vec2::new(-1.0, 0.0), 0.0),
            (Vec2::new(0.0, 1.0), 1.0),
            (Vec2::new(0.0, -1.0), 0.0),
        ];
        assert!(segment_meets_convex(
            Vec2::new(-1.0, 0.5),
            Vec2::new(0.1, 0.5),
            &sq
        ));
        assert!(!segment_meets_convex(
            Vec2::new(-1.0, 0.5),
            Vec2::new(-0.1, 0.5),
            &sq
        ));
        assert!(!segment_meets_convex(
            Vec2::new(-1.0, 1.5),
            Vec2::new(0.5, 2.5),
            &sq
        ));
    }
}
