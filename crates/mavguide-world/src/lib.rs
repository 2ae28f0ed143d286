//! mavguide-world: maps as the guidance sees them.
//!
//! A map is a list of [`MapFeature`]s — buildings (polygons, possibly with courtyards) and
//! free-standing walls (open lines) in local east/north metres. [`World::build`] validates them
//! (see [`MapError`] for what is rejected), optionally splits long walls, and turns every ring
//! edge and line edge into a core [`Obstacle`] carrying the Voronoi vector heading at each end
//! (thesis section 3.2, `ret_obs.m`; ring orientation is worked out from signed areas, see the
//! `voronoi` module docs). Obstacles go into a uniform grid for the queries the guidance and
//! the simulator need (candidates near a point, the nearest wall, the closest wall to a path
//! segment), the buildings' boxes into an R-tree for whether a point is inside a building.
//!
//! Obstacle ids are deterministic: features in the given order, then rings (outer first, then
//! holes) or lines, then edges in vertex order (a ring's last edge runs from its last vertex back
//! to its first). `ObstacleId(i)` is `world.obstacles()[i]`.
//!
//! No file formats live here; `mavguide-maps` reads GeoJSON into [`MapFeature`]s.
#![deny(missing_docs)]

mod build;
mod error;
mod index;
mod nearby;
mod passage;
mod stats;
mod validate;
mod voronoi;

use mavguide_core::{Obstacle, ObstacleId, Vec2};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::RTree;

pub use build::MAX_OBSTACLES;
pub use error::{MapError, Warning};
pub use nearby::{Meeting, NearbyWalls, NEARBY_CAPACITY};
pub use passage::{narrowest_passage, PassageReport};
pub use stats::{Bounds, MapStats};
pub use validate::{MAX_COORD_M, MIN_EDGE_M, MIN_RING_AREA_M2};

/// The geometry of one map feature part, in local east/north metres.
#[derive(Clone, Debug, PartialEq)]
pub enum MapGeometry {
    /// A building: the first ring is the outer boundary, the rest are holes (courtyards). Rings
    /// may be given closed (first point repeated at the end) or not, in either orientation.
    Polygon(Vec<Vec<Vec2>>),
    /// A free-standing open wall.
    LineString(Vec<Vec2>),
}

/// One part of a feature of a source map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapFeature {
    /// Index of the feature in the source file (0-based); errors and warnings name it.
    pub index: usize,
    /// Polygon index within a MultiPolygon, line index within a MultiLineString, else 0.
    pub part: usize,
    /// The geometry.
    pub geometry: MapGeometry,
}

/// How to build a [`World`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BuildOptions {
    /// Split walls longer than this into `ceil(len / max)` equal parts, metres (`None`: keep
    /// walls as given). Must be positive.
    pub max_segment_m: Option<f64>,
}

#[derive(Clone, Debug)]
struct Building {
    feature: usize,
    /// Cleaned rings, 0 = outer, 1.. = holes.
    rings: Vec<Vec<Vec2>>,
}

/// A validated map: obstacles with Voronoi vectors, a spatial index over them, and the
/// buildings' footprints.
#[derive(Clone, Debug)]
pub struct World {
    obstacles: Vec<Obstacle>,
    /// Each obstacle's source feature index (a `u32`: a map has far fewer features).
    obstacle_feature: Vec<u32>,
    index: index::WallIndex,
    buildings: Vec<Building>,
    building_index: RTree<GeomWithData<Rectangle<[f64; 2]>, usize>>,
    stats: MapStats,
}

impl World {
    /// Validates `features` and builds the world, with any warnings (e.g. overlapping
    /// buildings). Errors name the feature, part and ring at fault; an empty map is an error.
    pub fn build(
        features: Vec<MapFeature>,
        opts: &BuildOptions,
    ) -> Result<(World, Vec<Warning>), MapError> {
        build::build(features, opts)
    }

    /// What [`World::build`] would refuse or warn of, without building the world (no
    /// indexes, no statistics): for a caller that only needs to know the map is valid.
    pub fn check(features: &[MapFeature], opts: &BuildOptions) -> Result<Vec<Warning>, MapError> {
        build::check(features, opts)
    }

    /// All obstacles; `ObstacleId(i)` is element `i`.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The obstacle `id`. Panics if `id` is not of this world.
    pub fn obstacle(&self, id: ObstacleId) -> &Obstacle {
        &self.obstacles[id.0 as usize]
    }

    /// The source feature index of obstacle `id`. Panics if `id` is not of this world.
    pub fn obstacle_feature(&self, id: ObstacleId) -> usize {
        self.obstacle_feature[id.0 as usize] as usize
    }

    /// Every obstacle whose bounding box meets the square of half-side `radius` about `center`
    /// (the walls an R-tree envelope query gives, each once, answered by the grid): a superset
    /// of the obstacles within exact distance `radius`. Yielded in the grid's order, the same
    /// every time for a given map; allocates nothing.
    /// Callers that need an order sort, or break ties by id as `closest_on_ray` does.
    pub fn candidates_within(
        &self,
        center: Vec2,
        radius: f64,
    ) -> impl Iterator<Item = (ObstacleId, Obstacle)> + '_ {
        self.index
            .candidates(&self.obstacles, center, radius)
            .map(move |i| (ObstacleId(i), self.obstacles[i as usize]))
    }

    /// The wall nearest `p` and its exact distance, metres (lowest id on ties). `None` only for
    /// a non-finite `p`.
    pub fn nearest_wall(&self, p: Vec2) -> Option<(ObstacleId, f64)> {
        self.index.nearest(&self.obstacles, p)
    }

    /// Among the walls within `max_dist` of the segment `p0`-`p1` (exact segment-segment
    /// distance), the closest, with its distance; lowest id on ties.
    pub fn closest_wall_to_segment(
        &self,
        p0: Vec2,
        p1: Vec2,
        max_dist: f64,
    ) -> Option<(ObstacleId, f64)> {
        self.index
            .closest_to_segment(&self.obstacles, p0, p1, max_dist)
    }

    /// The feature index of the building `p` is inside (inside its outer ring and not inside
    /// one of its holes), the lowest if buildings overlap. Free-standing walls contain nothing.
    /// Points exactly on a wall may go either way.
    pub fn contains(&self, p: Vec2) -> Option<usize> {
        if !p.is_finite() {
            return None;
        }
        let mut hits: Vec<usize> = self
            .building_index
            .locate_all_at_point(&[p.east, p.north])
            .map(|e| e.data)
            .collect();
        hits.sort_unstable();
        hits.into_iter().find_map(|b| {
            let rings = &self.buildings[b].rings;
            let inside = validate::point_in_ring(p, &rings[0])
                && !rings[1..].iter().any(|h| validate::point_in_ring(p, h));
            inside.then_some(self.buildings[b].feature)
        })
    }

    /// Every building footprint: its source feature index and its cleaned rings (outer first,
    /// then courtyards; not closed, duplicate points dropped), in build order. For drawing maps.
    pub fn footprints(&self) -> impl Iterator<Item = (usize, &[Vec<Vec2>])> + '_ {
        self.buildings
            .iter()
            .map(|b| (b.feature, b.rings.as_slice()))
    }

    /// Counts and measures of the map.
    pub fn stats(&self) -> MapStats {
        self.stats
    }

    /// Bounding box of all walls.
    pub fn bounds(&self) -> Bounds {
        self.stats.bounds
    }
}

#[cfg(test)]
mod tests;
