//! Map statistics and bounds.

use mavguide_core::Vec2;

/// An axis-aligned bounding box, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// South-west corner (least east, least north).
    pub min: Vec2,
    /// North-east corner (greatest east, greatest north).
    pub max: Vec2,
}

impl Bounds {
    /// The smallest box holding all `points`, or `None` if there are none.
    pub fn of_points(points: impl IntoIterator<Item = Vec2>) -> Option<Bounds> {
        let mut it = points.into_iter();
        let first = it.next()?;
        let mut b = Bounds {
            min: first,
            max: first,
        };
        for p in it {
            b.min.east = b.min.east.min(p.east);
            b.min.north = b.min.north.min(p.north);
            b.max.east = b.max.east.max(p.east);
            b.max.north = b.max.north.max(p.north);
        }
        Some(b)
    }

    /// The centre of the box.
    pub fn center(&self) -> Vec2 {
        (self.min + self.max) * 0.5
    }

    /// Width (east extent) and height (north extent), metres.
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }
}

/// Counts and measures of a built map (after any `max_segment_m` splitting).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapStats {
    /// Number of obstacles (wall segments).
    pub obstacles: usize,
    /// Number of buildings (polygon parts: each polygon of a MultiPolygon counts).
    pub buildings: usize,
    /// Number of free-standing walls (line parts: each line of a MultiLineString counts).
    pub walls: usize,
    /// Number of rings, outer rings and holes together.
    pub rings: usize,
    /// Number of holes (courtyards).
    pub holes: usize,
    /// Shortest segment, metres.
    pub min_segment_m: f64,
    /// Mean segment length, metres.
    pub mean_segment_m: f64,
    /// Longest segment, metres.
    pub max_segment_m: f64,
    /// Bounding box of all walls.
    pub bounds: Bounds,
    /// Vertices with less than 120 deg of free space (core's `Corner::Inside`), each vertex of
    /// every ring and wall counted once.
    pub inside_corners: usize,
    /// Vertices with more than 240 deg of free space (core's `Corner::Outside`; the two ends of
    /// a free-standing wall are outside corners), each vertex counted once.
    pub outside_corners: usize,
}
