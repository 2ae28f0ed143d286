//! The city plan: bands of blocks separated by streets, blocks divided into lots by alleys,
//! one building per lot, added until the walls reach the target length.
//!
//! Every lot is separated from every other by at least the street width, and a building stays
//! inside its lot shrunk by the jitter, so no later jitter can narrow a street below the width.

use mavguide_core::Vec2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::params::{CityParams, MIN_ARM_M};
use crate::shapes::{footprint, perimeter, pick_kind, Kind, Limits, Shape, Side};

/// An axis-aligned rectangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    fn w(&self) -> f64 {
        self.x1 - self.x0
    }
    fn h(&self) -> f64 {
        self.y1 - self.y0
    }
    fn inset(&self, d: f64) -> Rect {
        Rect {
            x0: self.x0 + d,
            y0: self.y0 + d,
            x1: self.x1 - d,
            y1: self.y1 - d,
        }
    }
}

/// A placed building, corners in the map frame, before segmenting and jitter.
#[derive(Clone, Debug)]
pub(crate) struct Placed {
    pub rings: Vec<Vec<Vec2>>,
    pub shape: Shape,
    pub rotation_deg: f64,
}

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    if hi <= lo {
        lo
    } else {
        lo + (hi - lo) * rng.random::<f64>()
    }
}

/// Splits `[lo, hi]` into spans of about `size` separated by gaps within `gap`, filling it
/// end to end: the number of spans is the one that fits the mean sizes best, the drawn sizes
/// are then scaled to fill. The first span is exactly `first` long when given.
fn split_1d(
    rng: &mut ChaCha8Rng,
    lo: f64,
    hi: f64,
    size: (f64, f64),
    gap: (f64, f64),
    first: Option<f64>,
) -> Vec<(f64, f64)> {
    let len = hi - lo;
    if len < size.0 {
        return Vec::new();
    }
    let (sm, gm) = ((size.0 + size.1) / 2.0, (gap.0 + gap.1) / 2.0);
    let k = (((len + gm) / (sm + gm)).round() as usize).max(1);
    let gaps: Vec<f64> = (1..k).map(|_| uniform(rng, gap.0, gap.1)).collect();
    let mut sizes: Vec<f64> = (0..k).map(|_| uniform(rng, size.0, size.1)).collect();
    let room = len - gaps.iter().sum::<f64>();
    match first {
        Some(f) if k > 1 && f < room => {
            sizes[0] = f;
            let rest: f64 = sizes[1..].iter().sum();
            for s in &mut sizes[1..] {
                *s *= (room - f) / rest;
            }
        }
        _ => {
            let total: f64 = sizes.iter().sum();
            for s in &mut sizes {
                *s *= room / total;
            }
        }
    }
    let mut out = Vec::with_capacity(k);
    let mut x = lo;
    for (i, s) in sizes.iter().enumerate() {
        out.push((x, x + s));
        x += s + gaps.get(i).copied().unwrap_or(0.0);
    }
    out
}

/// Divides a block into lots (binary splits along the longer side) separated by alleys.
fn split_lots(
    rng: &mut ChaCha8Rng,
    r: Rect,
    lot: (f64, f64),
    alley: (f64, f64),
    out: &mut Vec<Rect>,
) {
    let (w, h) = (r.w(), r.h());
    let along_x = w >= h;
    let len = if along_x { w } else { h };
    if len <= lot.1 || len < 2.0 * lot.0 + alley.1 {
        out.push(r);
        return;
    }
    let gap = uniform(rng, alley.0, alley.1);
    let cut = uniform(rng, lot.0, len - lot.0 - gap);
    let (a, b) = if along_x {
        (
            Rect {
                x1: r.x0 + cut,
                ..r
            },
            Rect {
                x0: r.x0 + cut + gap,
                ..r
            },
        )
    } else {
        (
            Rect {
                y1: r.y0 + cut,
                ..r
            },
            Rect {
                y0: r.y0 + cut + gap,
                ..r
            },
        )
    };
    split_lots(rng, a, lot, alley, out);
    split_lots(rng, b, lot, alley, out);
}

/// The lots of the city, and which one (if any) holds the forced courtyard.
fn lots(p: &CityParams, rng: &mut ChaCha8Rng) -> (Vec<Rect>, Option<usize>) {
    let [west, south, east, north] = p.area_bounds();
    let m = p.margin_m;
    let sw = p.street_width_m;
    let street = (sw, 1.5 * sw);
    let alley = (sw, 1.15 * sw);
    let first = p.courtyard_three_sided.then_some(p.block_size_m.1);
    let lot = (
        p.building_size_m.0 + 2.0 * p.jitter_m,
        p.building_size_m.1 + 2.0 * p.jitter_m,
    );
    let mut lots = Vec::new();
    let mut forced = None;
    for (bi, (y0, y1)) in split_1d(rng, south + m, north - m, p.block_size_m, street, first)
        .into_iter()
        .enumerate()
    {
        let first_col = if bi == 0 { first } else { None };
        for (ci, (x0, x1)) in split_1d(rng, west + m, east - m, p.block_size_m, street, first_col)
            .into_iter()
            .enumerate()
        {
            let block = Rect { x0, y0, x1, y1 };
            if bi == 0 && ci == 0 && first.is_some() {
                forced = Some(lots.len());
                lots.push(block);
            } else {
                split_lots(rng, block, lot, alley, &mut lots);
            }
        }
    }
    (lots, forced)
}

fn rotate(p: Vec2, c: f64, s: f64) -> Vec2 {
    Vec2::new(c * p.east - s * p.north, s * p.east + c * p.north)
}

/// Places buildings on lots until their walls add up to `target_m` (see the module docs).
pub(crate) fn place(p: &CityParams, target_m: f64, rng: &mut ChaCha8Rng) -> Vec<Placed> {
    let (lots, forced) = lots(p, rng);
    let smin = p.segment_length_m.0;
    let lim = Limits {
        mouth_m: p.street_width_m + 2.0 * p.jitter_m + 2.0,
        big: false,
    };

    // Order: the forced courtyard, then the lot with the longest side (it carries the longest
    // wall), then the rest shuffled.
    let mut order: Vec<usize> = (0..lots.len()).collect();
    for i in (1..order.len()).rev() {
        let j = rng.random_range(0..=i as u32) as usize;
        order.swap(i, j);
    }
    let longest = (0..lots.len())
        .filter(|&i| Some(i) != forced)
        .max_by(|&a, &b| {
            let la = lots[a].w().max(lots[a].h());
            let lb = lots[b].w().max(lots[b].h());
            la.total_cmp(&lb).then(b.cmp(&a))
        });
    for special in [longest, forced].into_iter().flatten() {
        let k = order.iter().position(|&i| i == special).expect("in order");
        let i = order.remove(k);
        order.insert(0, i);
    }

    let (bmin, bmax) = p.building_size_m;
    let mut placed = Vec::new();
    let mut total = 0.0;
    for (n, &li) in order.iter().enumerate() {
        let avail = lots[li].inset(p.jitter_m);
        if avail.w() < MIN_ARM_M || avail.h() < MIN_ARM_M {
            continue;
        }
        let is_forced = Some(li) == forced;
        let is_longest = Some(li) == longest;
        let gap = target_m - total;
        if gap < 2.0 * bmin.max(2.0 * MIN_ARM_M) {
            break;
        }
        let theta = if is_forced || is_longest || p.rotation_deg == 0.0 {
            0.0
        } else {
            uniform(rng, -p.rotation_deg, p.rotation_deg)
        };
        let (c, s) = (theta.to_radians().cos(), theta.to_radians().sin());
        let (mut w, mut h) = if is_forced {
            (avail.w(), avail.h())
        } else {
            (
                uniform(rng, bmin, bmax).min(avail.w()),
                uniform(rng, bmin, bmax).min(avail.h()),
            )
        };
        if is_longest {
            if avail.w() >= avail.h() {
                w = avail.w();
            } else {
                h = avail.h();
            }
        }
        // Shrink to fit the lot once turned.
        let (bw, bh) = (w * c.abs() + h * s.abs(), w * s.abs() + h * c.abs());
        let fit = (avail.w() / bw).min(avail.h() / bh).min(1.0);
        w *= fit;
        h *= fit;
        let mut kind = if is_forced {
            Kind::U
        } else {
            pick_kind(&p.shapes, rng)
        };
        let mut fp = footprint(
            kind,
            w,
            h,
            is_forced.then_some(Side::East),
            &Limits {
                big: is_forced,
                ..lim
            },
            rng,
        );
        let mut per = perimeter(&fp.rings);
        if per > gap && !is_forced && n > 0 {
            // The last building: a rectangle with just the walls still wanted.
            // Both sides at least half the least building size (no tiny huts).
            let side_min = (0.5 * bmin).max(MIN_ARM_M).max(1.5 * smin);
            let half = gap / 2.0;
            let hh = (half / 2.0).clamp(side_min.min(avail.h()), avail.h());
            let ww = half - hh;
            let (tw, th) = (ww * c.abs() + hh * s.abs(), ww * s.abs() + hh * c.abs());
            if hh < side_min || ww < side_min || tw > avail.w() || th > avail.h() {
                continue;
            }
            w = ww;
            h = hh;
            kind = Kind::Rectangle;
            fp = footprint(kind, w, h, None, &lim, rng);
            per = perimeter(&fp.rings);
        }
        // Turn about the box centre, then place at random inside the lot.
        let centre = Vec2::new(w / 2.0, h / 2.0);
        let turned = |q: Vec2| rotate(q - centre, c, s);
        let (bw, bh) = (w * c.abs() + h * s.abs(), w * s.abs() + h * c.abs());
        let ox = uniform(rng, avail.x0 + bw / 2.0, avail.x1 - bw / 2.0);
        let oy = uniform(rng, avail.y0 + bh / 2.0, avail.y1 - bh / 2.0);
        let to_map = |q: Vec2| turned(q) + Vec2::new(ox, oy);
        let rings: Vec<Vec<Vec2>> = fp
            .rings
            .iter()
            .map(|r| r.iter().map(|&q| to_map(q)).collect())
            .collect();
        let shape = match fp.u {
            Some((open, mouth_m, depth_m, courtyard)) => Shape::U {
                open,
                mouth_m,
                depth_m,
                courtyard: to_map(courtyard),
            },
            None => match kind {
                Kind::Rectangle | Kind::U => Shape::Rectangle,
                Kind::L if fp.rings[0].len() == 6 => Shape::L,
                Kind::Ring if fp.rings.len() == 2 => Shape::Ring,
                _ => Shape::Rectangle,
            },
        };
        total += per;
        placed.push(Placed {
            rings,
            shape,
            rotation_deg: theta,
        });
    }
    placed
}
