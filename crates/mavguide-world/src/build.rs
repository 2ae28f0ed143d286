//! [`World::build`]: validation, splitting, Voronoi vectors, obstacles, indexes, statistics.

use geo::coordinate_position::CoordPos;
use geo::dimensions::Dimensions;
use geo::{Coord, LineString, Polygon, Relate};
use mavguide_core::{Corner, End, Heading, Obstacle, Vec2};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};
use std::borrow::Borrow;
use std::f64::consts::PI;

use crate::index::WallIndex;
use crate::validate::{check_line, check_polygon, clean_chain};
use crate::voronoi::{free_on_right, line_voronoi, ring_voronoi, split_chain};
use crate::{
    Bounds, BuildOptions, Building, MapError, MapFeature, MapGeometry, MapStats, Warning, World,
};

/// A validated part's points (cleaned: repeated points dropped, rings not closed).
enum Kind {
    Polygon(Vec<Vec<Vec2>>),
    Line(Vec<Vec2>),
}

struct Item {
    feature: usize,
    part: usize,
    kind: Kind,
}

fn err(feature: usize, part: usize, ring: Option<usize>, problem: String) -> MapError {
    MapError {
        feature: Some(feature),
        part,
        ring,
        problem,
    }
}

fn part_name(feature: usize, part: usize) -> String {
    if part > 0 {
        format!("feature {feature} part {part}")
    } else {
        format!("feature {feature}")
    }
}

/// The most wall segments a map may have (after splitting long walls).
pub const MAX_OBSTACLES: usize = 5_000_000;

pub(crate) fn build(
    features: Vec<MapFeature>,
    opts: &BuildOptions,
) -> Result<(World, Vec<Warning>), MapError> {
    let (walls, warnings, building_index) = validated_walls(features, opts)?;
    Ok((index_and_measure(walls, building_index), warnings))
}

/// An R-tree of the buildings' boxes (their outer rings'), each with its building's index.
type BuildingIndex = RTree<GeomWithData<Rectangle<[f64; 2]>, usize>>;

/// What [`build`] checks and warns of, without building the world's indexes.
pub(crate) fn check(
    features: &[MapFeature],
    opts: &BuildOptions,
) -> Result<Vec<Warning>, MapError> {
    validated_walls(features.iter().collect(), opts).map(|(_, warnings, _)| warnings)
}

/// The walls of a valid map (features consumed, or borrowed, in order), its warnings, and the
/// R-tree of its buildings' boxes.
fn validated_walls<F: Borrow<MapFeature>>(
    features: Vec<F>,
    opts: &BuildOptions,
) -> Result<(Walls, Vec<Warning>, BuildingIndex), MapError> {
    if let Some(m) = opts.max_segment_m {
        if !m.is_finite() || m <= 0.0 {
            return Err(MapError::whole_map(format!(
                "maximum segment length must be a positive number of metres (got {m})"
            )));
        }
    }
    if features.is_empty() {
        return Err(MapError::whole_map(
            "empty map: no buildings or walls".to_string(),
        ));
    }
    check_wall_count(&features, opts)?;
    let items = clean_and_validate(features)?;
    // Overlapping buildings: candidate pairs from an R-tree of bounding boxes, then geo's
    // relate (interiors intersecting). Buildings that merely share a wall do not warn.
    let (warnings, building_index) = overlap_warnings(&items);
    let walls = make_obstacles(items, opts)?;
    Ok((walls, warnings, building_index))
}

/// Refuses a map that would have more than [`MAX_OBSTACLES`] walls, counted before anything is
/// built on it.
fn check_wall_count<F: Borrow<MapFeature>>(
    features: &[F],
    opts: &BuildOptions,
) -> Result<(), MapError> {
    let mut segments = 0.0;
    for f in features {
        let f = f.borrow();
        let chains: Vec<(&[Vec2], bool)> = match &f.geometry {
            MapGeometry::Polygon(rings) => rings.iter().map(|r| (r.as_slice(), true)).collect(),
            MapGeometry::LineString(pts) => vec![(pts.as_slice(), false)],
        };
        for (pts, closed) in chains {
            let n = pts.len();
            let edges = if closed { n } else { n.saturating_sub(1) };
            for k in 0..edges {
                let len = pts[k].distance(pts[(k + 1) % n]);
                segments += match opts.max_segment_m {
                    Some(m) if len.is_finite() => (len / m).ceil().max(1.0),
                    _ => 1.0,
                };
            }
        }
    }
    if segments > MAX_OBSTACLES as f64 {
        return Err(MapError::whole_map(format!(
            "the map would have {} wall segments{}; at most {MAX_OBSTACLES}",
            mavguide_core::Num(segments),
            match opts.max_segment_m {
                Some(m) => format!(" split at {} m", mavguide_core::Num(m)),
                None => String::new(),
            }
        )));
    }
    Ok(())
}

/// Every part cleaned (repeated points dropped, rings closed) and validated. Each feature's
/// points are freed as soon as it is cleaned, and only the cleaned points are kept (not the
/// source indices the error messages need), so that a large map is not held twice.
fn clean_and_validate<F: Borrow<MapFeature>>(features: Vec<F>) -> Result<Vec<Item>, MapError> {
    let mut items = Vec::with_capacity(features.len());
    for f in features {
        let f = f.borrow();
        let kind = match &f.geometry {
            MapGeometry::Polygon(rings) => {
                if rings.is_empty() {
                    return Err(err(f.index, f.part, None, "polygon has no rings".into()));
                }
                let mut cleaned = Vec::with_capacity(rings.len());
                for (r, ring) in rings.iter().enumerate() {
                    cleaned.push(
                        clean_chain(ring, true).map_err(|p| err(f.index, f.part, Some(r), p))?,
                    );
                }
                check_polygon(&cleaned).map_err(|(r, p)| err(f.index, f.part, Some(r), p))?;
                Kind::Polygon(cleaned.into_iter().map(|c| c.pts).collect())
            }
            MapGeometry::LineString(pts) => {
                let line = clean_chain(pts, false).map_err(|p| err(f.index, f.part, None, p))?;
                check_line(&line).map_err(|p| err(f.index, f.part, None, p))?;
                Kind::Line(line.pts)
            }
        };
        items.push(Item {
            feature: f.index,
            part: f.part,
            kind,
        });
    }
    Ok(items)
}

/// The obstacles of every part (long walls split, Voronoi vectors at their ends), with the
/// buildings and what is counted on the way.
struct Walls {
    obstacles: Vec<Obstacle>,
    obstacle_feature: Vec<u32>,
    buildings: Vec<Building>,
    walls: usize,
    rings: usize,
    holes: usize,
    inside_corners: usize,
    outside_corners: usize,
}

/// The walls of `items`, which it consumes: the buildings keep the cleaned rings themselves.
fn make_obstacles(items: Vec<Item>, opts: &BuildOptions) -> Result<Walls, MapError> {
    // Exact when no wall is split; else grown as needed and trimmed below.
    let unsplit: usize = items
        .iter()
        .map(|it| match &it.kind {
            Kind::Polygon(rings) => rings.iter().map(Vec::len).sum(),
            Kind::Line(line) => line.len() - 1,
        })
        .sum();
    let buildings = items
        .iter()
        .filter(|it| matches!(it.kind, Kind::Polygon(_)))
        .count();
    let mut w = Walls {
        obstacles: Vec::with_capacity(unsplit),
        obstacle_feature: Vec::with_capacity(unsplit),
        buildings: Vec::with_capacity(buildings),
        walls: 0,
        rings: 0,
        holes: 0,
        inside_corners: 0,
        outside_corners: 0,
    };
    for item in items {
        if u32::try_from(item.feature).is_err() {
            return Err(err(
                item.feature,
                item.part,
                None,
                format!("too many features (at most {})", u32::MAX),
            ));
        }
        match item.kind {
            Kind::Polygon(rings) => w.add_polygon(item.feature, item.part, rings, opts)?,
            Kind::Line(line) => w.add_line(item.feature, &line, opts),
        }
    }
    if w.obstacles.len() > u32::MAX as usize {
        return Err(MapError::whole_map(format!(
            "too many wall segments ({})",
            w.obstacles.len()
        )));
    }
    w.obstacles.shrink_to_fit();
    w.obstacle_feature.shrink_to_fit();
    Ok(w)
}

impl Walls {
    /// Counts the corner at `end` of `o` (the statistics' inside and outside corners: below
    /// 120 deg and above 240 deg of free space).
    fn count_corner(&mut self, o: &Obstacle, end: End) {
        match o.corner(end, 2.0 * PI / 3.0, 4.0 * PI / 3.0) {
            Corner::Inside => self.inside_corners += 1,
            Corner::Outside => self.outside_corners += 1,
            Corner::Neither => {}
        }
    }

    /// `feature` fits a `u32` (checked by the caller).
    fn push(&mut self, o: Obstacle, feature: usize) {
        self.obstacles.push(o);
        self.obstacle_feature.push(feature as u32);
    }

    fn add_polygon(
        &mut self,
        feature: usize,
        part: usize,
        mut rings: Vec<Vec<Vec2>>,
        opts: &BuildOptions,
    ) -> Result<(), MapError> {
        for (r, ring) in rings.iter_mut().enumerate() {
            self.rings += 1;
            if r > 0 {
                self.holes += 1;
            }
            let split_pts = opts.max_segment_m.map(|m| split_chain(ring, true, m));
            let pts = split_pts.as_deref().unwrap_or(ring);
            let right = free_on_right(pts, r > 0);
            let v: Vec<Heading> = ring_voronoi(pts, right).map_err(|k| {
                err(
                    feature,
                    part,
                    Some(r),
                    format!(
                        "degenerate corner (no free-space bisector) at east {:.1}, north {:.1}",
                        pts[k].east, pts[k].north
                    ),
                )
            })?;
            let n = pts.len();
            for k in 0..n {
                let o = Obstacle {
                    a: pts[k],
                    b: pts[(k + 1) % n],
                    voronoi_a: v[k],
                    voronoi_b: v[(k + 1) % n],
                };
                self.count_corner(&o, End::A);
                self.push(o, feature);
            }
            ring.shrink_to_fit();
        }
        rings.shrink_to_fit(); // collected in place from the validation's larger chains
        self.buildings.push(Building { feature, rings });
        Ok(())
    }

    fn add_line(&mut self, feature: usize, line: &[Vec2], opts: &BuildOptions) {
        self.walls += 1;
        let split_pts = opts.max_segment_m.map(|m| split_chain(line, false, m));
        let pts = split_pts.as_deref().unwrap_or(line);
        let v = line_voronoi(pts);
        let n = pts.len();
        for k in 0..n - 1 {
            let o = Obstacle {
                a: pts[k],
                b: pts[k + 1],
                voronoi_a: v[k],
                voronoi_b: v[k + 1],
            };
            self.count_corner(&o, End::A);
            if k == n - 2 {
                self.count_corner(&o, End::B);
            }
            self.push(o, feature);
        }
    }
}

/// The world of `w`: its indexes and statistics. `building_index` is over the boxes of
/// `w`'s buildings, in order (the polygons' boxes [`overlap_warnings`] indexed: one building
/// per polygon, in order).
fn index_and_measure(w: Walls, building_index: BuildingIndex) -> World {
    let Walls {
        obstacles,
        obstacle_feature,
        buildings,
        walls,
        rings: rings_n,
        holes,
        inside_corners,
        outside_corners,
    } = w;
    let bounds = Bounds::of_points(obstacles.iter().flat_map(|o| [o.a, o.b]))
        .expect("a non-empty map has obstacles");
    let lengths = obstacles.iter().map(Obstacle::length);
    let min_segment_m = lengths.clone().fold(f64::INFINITY, f64::min);
    let max_segment_m = lengths.clone().fold(0.0, f64::max);
    let mean_segment_m = lengths.sum::<f64>() / obstacles.len() as f64;
    let stats = MapStats {
        obstacles: obstacles.len(),
        buildings: buildings.len(),
        walls,
        rings: rings_n,
        holes,
        min_segment_m,
        mean_segment_m,
        max_segment_m,
        bounds,
        inside_corners,
        outside_corners,
    };
    debug_assert_eq!(building_index.size(), buildings.len());
    let index = WallIndex::new(&obstacles);
    World {
        obstacles,
        obstacle_feature,
        index,
        buildings,
        building_index,
        stats,
    }
}

fn rect(ring: &[Vec2]) -> Rectangle<[f64; 2]> {
    let b = Bounds::of_points(ring.iter().copied()).expect("rings have points");
    Rectangle::from_aabb(AABB::from_corners(
        [b.min.east, b.min.north],
        [b.max.east, b.max.north],
    ))
}

fn geo_polygon(rings: &[Vec<Vec2>]) -> Polygon<f64> {
    let ls = |c: &Vec<Vec2>| {
        LineString::from(
            c.iter()
                .map(|p| Coord {
                    x: p.east,
                    y: p.north,
                })
                .collect::<Vec<_>>(),
        )
    };
    Polygon::new(ls(&rings[0]), rings[1..].iter().map(ls).collect())
}

/// Warnings of overlapping buildings, and the R-tree of the polygons' boxes it found the
/// candidate pairs with (the world's building index).
fn overlap_warnings(items: &[Item]) -> (Vec<Warning>, BuildingIndex) {
    let polys: Vec<(usize, usize, &[Vec<Vec2>])> = items
        .iter()
        .filter_map(|it| match &it.kind {
            Kind::Polygon(r) => Some((it.feature, it.part, r.as_slice())),
            Kind::Line(_) => None,
        })
        .collect();
    let boxes: Vec<Rectangle<[f64; 2]>> = polys.iter().map(|(_, _, r)| rect(&r[0])).collect();
    let tree = RTree::bulk_load(
        boxes
            .iter()
            .enumerate()
            .map(|(i, b)| GeomWithData::new(*b, i))
            .collect::<Vec<_>>(),
    );
    let mut geo_cache: Vec<Option<Polygon<f64>>> = vec![None; polys.len()];
    let mut warnings = Vec::new();
    for i in 0..polys.len() {
        let env = AABB::from_corners(boxes[i].lower(), boxes[i].upper());
        let mut cands: Vec<usize> = tree
            .locate_in_envelope_intersecting(&env)
            .map(|e| e.data)
            .filter(|&j| j > i)
            .collect();
        cands.sort_unstable();
        for j in cands {
            for k in [i, j] {
                if geo_cache[k].is_none() {
                    geo_cache[k] = Some(geo_polygon(polys[k].2));
                }
            }
            let (pi, pj) = (
                geo_cache[i].as_ref().expect("cached"),
                geo_cache[j].as_ref().expect("cached"),
            );
            let im = pi.relate(pj);
            if im.get(CoordPos::Inside, CoordPos::Inside) != Dimensions::Empty {
                let (fi, parti, _) = polys[i];
                let (fj, partj, _) = polys[j];
                warnings.push(Warning {
                    feature: Some(fi),
                    message: format!(
                        "buildings overlap: {} and {} (their interiors intersect)",
                        part_name(fi, parti),
                        part_name(fj, partj)
                    ),
                });
            }
        }
    }
    (warnings, tree)
}
