//! `mavguide check --json`: what a map holds, as one JSON object.

use serde::Serialize;

/// A map's statistics and warnings (`check --json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckReport {
    /// The map file, as given.
    pub map: String,
    /// How its coordinates were read.
    pub frame: CheckFrame,
    /// Wall segments.
    pub obstacles: usize,
    /// Buildings (polygon parts).
    pub buildings: usize,
    /// Free-standing walls (line strings).
    pub walls: usize,
    /// Closed rings, outer and holes.
    pub rings: usize,
    /// Holes (courtyards).
    pub holes: usize,
    /// Wall segment lengths, m.
    pub segment_length_m: SegmentLengths,
    /// The walls' bounding box, local metres.
    pub bounds: CheckBounds,
    /// Corners whose free-space angle makes them inside corners (thesis section 3.2).
    pub inside_corners: usize,
    /// ...and outside corners.
    pub outside_corners: usize,
    /// Geometries of other types, skipped.
    pub skipped_geometries: usize,
    /// The narrowest gap between distinct buildings, if there are two.
    pub narrowest_passage: Option<NarrowestPassage>,
    /// The area the map declares, `[west, south, east, north]`, if it does.
    pub area: Option<[f64; 4]>,
    /// Every warning, as printed.
    pub warnings: Vec<String>,
}

/// `frame`: `{"kind": "local"}` or `{"kind": "wgs84", "origin_lat_deg", "origin_lon_deg"}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum CheckFrame {
    /// Already east/north metres.
    Local,
    /// WGS84, projected about this point.
    Wgs84 {
        /// Degrees.
        origin_lat_deg: f64,
        /// Degrees.
        origin_lon_deg: f64,
    },
}

/// `segment_length_m`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SegmentLengths {
    /// Shortest, m.
    pub min: f64,
    /// Mean, m.
    pub mean: f64,
    /// Longest, m.
    pub max: f64,
}

/// `bounds`, local metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CheckBounds {
    /// Least east.
    pub west: f64,
    /// Least north.
    pub south: f64,
    /// Greatest east.
    pub east: f64,
    /// Greatest north.
    pub north: f64,
}

/// `narrowest_passage`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NarrowestPassage {
    /// The gap, m.
    pub width_m: f64,
    /// The two features' indices.
    pub between: [usize; 2],
    /// The closest points, `[[east, north], [east, north]]`.
    pub at: [[f64; 2]; 2],
    /// True when it is narrower than twice the aircraft's least turn radius.
    pub narrower_than_turn_m: bool,
}

/// Any record of this crate as indented JSON, as the CLI prints it.
pub fn to_json_pretty(value: &impl Serialize) -> String {
    serde_json::to_string_pretty(value).expect("mavguide's records always serialise")
}
