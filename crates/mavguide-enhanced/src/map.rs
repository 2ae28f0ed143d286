//! The remembered local map: every place a scan return has marked as a wall, on a grid of
//! half-metre cells, kept in fixed-capacity storage the caller owns.
//!
//! The grid is stored sparsely, as 8 m x 8 m chunks of 16 x 16 cells (a bit each) in an
//! open-addressing hash table: walls are lines, so the chunks they touch are few, and a whole
//! city flight fits in a few thousand. Two layers per chunk: `hit`, the cells a return fell in
//! (or that lie on the short gap between neighbouring returns on one surface), and `near`, the
//! cells within the guard's margin of a hit, kept up to date as hits arrive, so that "is this
//! point clear?" is one bit.
//!
//! When the table is full, new places are not remembered (the flight goes on with what it
//! knows and what it sees) and [`LocalMap::is_full`] says so.

use mavguide_core::Vec2;

/// Side of a cell, metres.
pub const CELL_M: f64 = 0.5;
/// Two points in cells whose centres are `d` apart are at least `d` less this apart: the two
/// cells' half diagonals.
pub const CELL_QUANTISATION_M: f64 = CELL_M * core::f64::consts::SQRT_2;
/// Cells per chunk side.
const CHUNK: i32 = 16;
/// Widest dilation the `near` layer supports, cells (a 4 m margin).
const MAX_DILATION: usize = 8;

/// One chunk: 16 x 16 cells, row `y` (north) a bit mask over `x` (east).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Chunk {
    key: (i32, i32),
    used: bool,
    hit: [u16; 16],
    near: [u16; 16],
}

impl Chunk {
    /// An empty slot: what the caller fills its storage with.
    pub const EMPTY: Chunk = Chunk {
        key: (0, 0),
        used: false,
        hit: [0; 16],
        near: [0; 16],
    };
}

/// A cell's integer coordinates (east, north), `CELL_M` apart.
pub type CellIx = (i32, i32);

/// The cell holding `p`.
pub fn cell_of(p: Vec2) -> CellIx {
    (
        libm::floor(p.east / CELL_M) as i32,
        libm::floor(p.north / CELL_M) as i32,
    )
}

/// The centre of cell `c`.
pub fn cell_centre(c: CellIx) -> Vec2 {
    Vec2::new(
        (f64::from(c.0) + 0.5) * CELL_M,
        (f64::from(c.1) + 0.5) * CELL_M,
    )
}

/// The remembered walls.
pub struct LocalMap<'a> {
    slots: &'a mut [Chunk],
    used: usize,
    full: bool,
    /// Half-widths of the dilation disc, by row offset from -r to r.
    disc: [i32; 2 * MAX_DILATION + 1],
    radius_cells: i32,
    /// The last slot looked up, to skip the hash on runs of lookups in one chunk.
    last: core::cell::Cell<Option<usize>>,
}

fn split(c: CellIx) -> ((i32, i32), (usize, usize)) {
    let key = (c.0.div_euclid(CHUNK), c.1.div_euclid(CHUNK));
    let local = (
        c.0.rem_euclid(CHUNK) as usize,
        c.1.rem_euclid(CHUNK) as usize,
    );
    (key, local)
}

fn hash(key: (i32, i32)) -> u64 {
    let k = (u64::from(key.0 as u32) << 32) | u64::from(key.1 as u32);
    // SplitMix64's finaliser: a well-mixed, deterministic hash.
    let mut z = k.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl<'a> LocalMap<'a> {
    /// A map in `slots` (its length must be a power of two; they are cleared), whose `near`
    /// layer marks cells within `margin_m` of a hit (at most 4 m).
    pub fn new(slots: &'a mut [Chunk], margin_m: f64) -> Self {
        debug_assert!(slots.len().is_power_of_two());
        slots.fill(Chunk::EMPTY);
        let r = libm::ceil(margin_m / CELL_M).clamp(0.0, MAX_DILATION as f64) as i32;
        let mut disc = [-1; 2 * MAX_DILATION + 1];
        let lim = (margin_m / CELL_M) * (margin_m / CELL_M);
        for dy in -r..=r {
            // Cells whose centres are within the margin of the hit cell's centre.
            let mut w = -1;
            for dx in 0..=r {
                if f64::from(dx * dx + dy * dy) <= lim + 1e-9 {
                    w = dx;
                }
            }
            disc[(dy + MAX_DILATION as i32) as usize] = w;
        }
        LocalMap {
            slots,
            used: 0,
            full: false,
            disc,
            radius_cells: r,
            last: core::cell::Cell::new(None),
        }
    }

    /// True once a new place could not be stored.
    pub fn is_full(&self) -> bool {
        self.full
    }

    /// Chunks in use.
    pub fn chunks_used(&self) -> usize {
        self.used
    }

    fn find(&self, key: (i32, i32)) -> Option<usize> {
        if let Some(i) = self.last.get() {
            if self.slots[i].used && self.slots[i].key == key {
                return Some(i);
            }
        }
        let mask = self.slots.len() - 1;
        let mut i = (hash(key) as usize) & mask;
        for _ in 0..self.slots.len() {
            let s = &self.slots[i];
            if !s.used {
                return None;
            }
            if s.key == key {
                self.last.set(Some(i));
                return Some(i);
            }
            i = (i + 1) & mask;
        }
        None
    }

    fn find_or_insert(&mut self, key: (i32, i32)) -> Option<usize> {
        if let Some(i) = self.find(key) {
            return Some(i);
        }
        // Keep the table at most 7/8 full so that probes stay short.
        if (self.used + 1) * 8 > self.slots.len() * 7 {
            self.full = true;
            return None;
        }
        let mask = self.slots.len() - 1;
        let mut i = (hash(key) as usize) & mask;
        while self.slots[i].used {
            i = (i + 1) & mask;
        }
        self.slots[i] = Chunk {
            key,
            used: true,
            ..Chunk::EMPTY
        };
        self.used += 1;
        self.last.set(Some(i));
        Some(i)
    }

    /// True when cell `c` holds a hit.
    pub fn is_hit(&self, c: CellIx) -> bool {
        let (key, (x, y)) = split(c);
        self.find(key)
            .is_some_and(|i| self.slots[i].hit[y] & (1 << x) != 0)
    }

    /// True when cell `c` is within the margin of a hit.
    pub fn is_near(&self, c: CellIx) -> bool {
        let (key, (x, y)) = split(c);
        self.find(key)
            .is_some_and(|i| self.slots[i].near[y] & (1 << x) != 0)
    }

    /// True when the point `p` is within the margin of a hit (by its cell).
    pub fn is_near_point(&self, p: Vec2) -> bool {
        self.is_near(cell_of(p))
    }

    /// Marks cell `c` as a hit and its surroundings as near. Returns true if it was new.
    pub fn mark(&mut self, c: CellIx) -> bool {
        let (key, (x, y)) = split(c);
        let Some(i) = self.find_or_insert(key) else {
            return false;
        };
        if self.slots[i].hit[y] & (1 << x) != 0 {
            return false;
        }
        self.slots[i].hit[y] |= 1 << x;
        self.dilate(c);
        true
    }

    fn dilate(&mut self, c: CellIx) {
        let r = self.radius_cells;
        for dy in -r..=r {
            let w = self.disc[(dy + MAX_DILATION as i32) as usize];
            if w < 0 {
                continue;
            }
            let row = c.1 + dy;
            let (x0, x1) = (c.0 - w, c.0 + w);
            // The row's span may cross into the next chunk east.
            let mut x = x0;
            while x <= x1 {
                let (key, (lx, ly)) = split((x, row));
                let end = (x - lx as i32 + CHUNK - 1).min(x1);
                let width = (end - x + 1) as u32;
                let bits = if width >= 16 {
                    u16::MAX
                } else {
                    (((1u32 << width) - 1) << lx) as u16
                };
                if let Some(i) = self.find_or_insert(key) {
                    self.slots[i].near[ly] |= bits;
                }
                x = end + 1;
            }
        }
    }

    /// Marks the cells along the segment `a`-`b` (sampled every quarter cell), calling
    /// `fresh` with each cell newly marked; returns how many were.
    pub fn mark_segment(&mut self, a: Vec2, b: Vec2, mut fresh: impl FnMut(CellIx)) -> usize {
        let len = a.distance(b);
        let n = libm::ceil(len / (CELL_M / 4.0)).max(1.0) as usize;
        let mut new = 0;
        let mut prev = None;
        for k in 0..=n {
            let p = a + (b - a) * (k as f64 / n as f64);
            let c = cell_of(p);
            if prev != Some(c) {
                if self.mark(c) {
                    fresh(c);
                    new += 1;
                }
                prev = Some(c);
            }
        }
        new
    }

    /// Calls `f` with every hit cell in the box of cells `[lo, hi]` (inclusive), chunk by
    /// chunk, in a fixed order.
    pub fn for_each_hit_in(&self, lo: CellIx, hi: CellIx, mut f: impl FnMut(CellIx)) {
        let (klo, _) = split(lo);
        let (khi, _) = split(hi);
        for ky in klo.1..=khi.1 {
            for kx in klo.0..=khi.0 {
                let Some(i) = self.find((kx, ky)) else {
                    continue;
                };
                let ch = &self.slots[i];
                for (ly, &row) in ch.hit.iter().enumerate() {
                    let mut bits = row;
                    while bits != 0 {
                        let lx = bits.trailing_zeros() as i32;
                        bits &= bits - 1;
                        let c = (kx * CHUNK + lx, ky * CHUNK + ly as i32);
                        if c.0 >= lo.0 && c.0 <= hi.0 && c.1 >= lo.1 && c.1 <= hi.1 {
                            f(c);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_are_remembered_and_dilated_across_chunks() {
        let mut slots = [Chunk::EMPTY; 64];
        let mut m = LocalMap::new(&mut slots, 1.0);
        // Cell (15, 0) is at the east edge of chunk (0, 0): its margin spills into chunk (1, 0).
        assert!(m.mark((15, 0)));
        assert!(!m.mark((15, 0)));
        assert!(m.is_hit((15, 0)) && !m.is_hit((16, 0)));
        assert!(m.is_near((17, 0)) && !m.is_near((18, 0)));
        assert!(m.is_near((15, -2)) && !m.is_near((15, -3)));
        assert!(m.is_near((14, 1)) && !m.is_near((13, 2)));
        let mut seen = 0;
        m.for_each_hit_in((-100, -100), (100, 100), |c| {
            assert_eq!(c, (15, 0));
            seen += 1;
        });
        assert_eq!(seen, 1);
    }

    #[test]
    fn a_full_map_says_so_and_keeps_what_it_has() {
        let mut slots = [Chunk::EMPTY; 8];
        let mut m = LocalMap::new(&mut slots, 0.0);
        let mut stored = 0;
        for k in 0..20 {
            stored += usize::from(m.mark((k * 16, 0)));
        }
        assert_eq!(stored, 7, "7 of 8 slots, then full");
        assert!(m.is_full());
        assert!(m.is_hit((0, 0)) && m.is_hit((96, 0)) && !m.is_hit((112, 0)));
    }
}
