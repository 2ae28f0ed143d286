//! Building footprints: rectangles, L, U (three-sided courtyard) and rings (closed courtyard),
//! as corner rings in a `w x h` box with its south-west corner at the origin.

use mavguide_core::Vec2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::params::{ShapeMix, MIN_ARM_M};

/// A side of a building (before any rotation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// Facing north.
    North,
    /// Facing east.
    East,
    /// Facing south.
    South,
    /// Facing west.
    West,
}

/// The shape of a generated building.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A rectangle.
    Rectangle,
    /// A rectangle with one corner cut away.
    L,
    /// A courtyard enclosed on three sides.
    U {
        /// The open side (before the building's rotation).
        open: Side,
        /// Width of the opening, metres (at least the street width plus twice the jitter).
        mouth_m: f64,
        /// Depth of the courtyard from the opening, metres.
        depth_m: f64,
        /// The centre of the courtyard (in the map frame, before jitter).
        courtyard: Vec2,
    },
    /// A rectangle with a closed inner courtyard (a hole).
    Ring,
}

/// Which shape kind to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Rectangle,
    L,
    U,
    Ring,
}

pub(crate) fn pick_kind(mix: &ShapeMix, rng: &mut ChaCha8Rng) -> Kind {
    let w = [mix.rectangle, mix.l_shape, mix.u_shape, mix.ring];
    let total: f64 = w.iter().sum();
    let mut x = rng.random::<f64>() * total;
    for (k, kind) in [Kind::Rectangle, Kind::L, Kind::U, Kind::Ring]
        .into_iter()
        .enumerate()
    {
        if x < w[k] {
            return kind;
        }
        x -= w[k];
    }
    Kind::Rectangle
}

/// A footprint in its own box: rings (0 = outer), and for a U its open side, mouth width,
/// depth and courtyard centre (box coordinates).
pub(crate) struct Footprint {
    pub rings: Vec<Vec<Vec2>>,
    pub u: Option<(Side, f64, f64, Vec2)>,
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Vec2> {
    vec![
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x0, y1),
    ]
}

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    if hi <= lo {
        lo
    } else {
        lo + (hi - lo) * rng.random::<f64>()
    }
}

/// Sizes that shape the courtyards.
pub(crate) struct Limits {
    /// Least opening of a U (street width + twice the jitter + a little).
    pub mouth_m: f64,
    /// Make the U's courtyard as large as the box allows (the forced env2 courtyard).
    pub big: bool,
}

/// Makes a footprint of `kind` in a `w x h` box, or a rectangle when the box is too small for
/// the kind. `open` forces a U's open side.
pub(crate) fn footprint(
    kind: Kind,
    w: f64,
    h: f64,
    open: Option<Side>,
    lim: &Limits,
    rng: &mut ChaCha8Rng,
) -> Footprint {
    let arm = MIN_ARM_M;
    let plain = || Footprint {
        rings: vec![rect(0.0, 0.0, w, h)],
        u: None,
    };
    match kind {
        Kind::Rectangle => plain(),
        Kind::L => {
            if w < 2.0 * arm || h < 2.0 * arm {
                return plain();
            }
            let cw = uniform(rng, (0.3 * w).max(arm), (0.6 * w).min(w - arm));
            let ch = uniform(rng, (0.3 * h).max(arm), (0.6 * h).min(h - arm));
            // Cut the north-east corner, then mirror to the chosen corner.
            let pts = vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(w, 0.0),
                Vec2::new(w, h - ch),
                Vec2::new(w - cw, h - ch),
                Vec2::new(w - cw, h),
                Vec2::new(0.0, h),
            ];
            let (mx, my) = (rng.random::<bool>(), rng.random::<bool>());
            let pts = pts
                .into_iter()
                .map(|p| {
                    Vec2::new(
                        if mx { w - p.east } else { p.east },
                        if my { h - p.north } else { p.north },
                    )
                })
                .collect();
            Footprint {
                rings: vec![pts],
                u: None,
            }
        }
        Kind::U => {
            let side = open.unwrap_or_else(|| {
                [Side::North, Side::East, Side::South, Side::West]
                    [rng.random_range(0..4u32) as usize]
            });
            // Canonical: open to the north in an `a` (across) x `d` (depth) box.
            let (a, d) = match side {
                Side::North | Side::South => (w, h),
                Side::East | Side::West => (h, w),
            };
            let mouth_min = lim.mouth_m;
            if a < mouth_min + 2.0 * arm || d < 2.0 * arm + 0.5 * mouth_min {
                return plain();
            }
            let (nw, nd) = if lim.big {
                (
                    (0.5 * a).clamp(mouth_min, a - 2.0 * arm),
                    (0.7 * d).clamp(0.5 * mouth_min, d - arm),
                )
            } else {
                (
                    uniform(rng, mouth_min, (0.6 * a).max(mouth_min).min(a - 2.0 * arm)),
                    uniform(rng, (0.4 * d).max(0.5 * mouth_min), d - arm),
                )
            };
            let x0 = uniform(rng, arm, a - arm - nw);
            let canon = [
                Vec2::new(0.0, 0.0),
                Vec2::new(a, 0.0),
                Vec2::new(a, d),
                Vec2::new(x0 + nw, d),
                Vec2::new(x0 + nw, d - nd),
                Vec2::new(x0, d - nd),
                Vec2::new(x0, d),
                Vec2::new(0.0, d),
            ];
            // Rotations (orientation-preserving) taking north to the open side.
            let to_box = |p: Vec2| match side {
                Side::North => p,
                Side::South => Vec2::new(a - p.east, d - p.north),
                Side::East => Vec2::new(p.north, a - p.east),
                Side::West => Vec2::new(d - p.north, p.east),
            };
            let centre = to_box(Vec2::new(x0 + nw / 2.0, d - nd / 2.0));
            Footprint {
                rings: vec![canon.into_iter().map(to_box).collect()],
                u: Some((side, nw, nd, centre)),
            }
        }
        Kind::Ring => {
            let hole_min = 2.0 * arm;
            if w < 2.0 * arm + hole_min || h < 2.0 * arm + hole_min {
                return plain();
            }
            let tw = uniform(rng, arm, ((w - hole_min) / 2.0).min(0.3 * w).max(arm));
            let th = uniform(rng, arm, ((h - hole_min) / 2.0).min(0.3 * h).max(arm));
            Footprint {
                rings: vec![rect(0.0, 0.0, w, h), rect(tw, th, w - tw, h - th)],
                u: None,
            }
        }
    }
}

/// The perimeter of all rings, metres.
pub(crate) fn perimeter(rings: &[Vec<Vec2>]) -> f64 {
    rings
        .iter()
        .map(|r| {
            (0..r.len())
                .map(|k| r[k].distance(r[(k + 1) % r.len()]))
                .sum::<f64>()
        })
        .sum()
}
