//! mavguide-osm: OpenStreetMap buildings as a mavguide map.
//!
//! [`read_osm`] reads an `.osm.pbf` (via `osmpbf`) or `.osm` XML (via `quick-xml`) file — the
//! format is told from the content, not the name — and returns the city as
//! [`MapFeature`]s in local east/north metres, ready for [`mavguide_world::World::build`]:
//!
//! 1. **Buildings**: closed ways tagged `building=*` (any value but `no`) and `type=multipolygon`
//!    relations carrying `building=*` themselves or on an outer member way. Relation rings are
//!    assembled from member ways that share end nodes (either direction); holes (role `inner`)
//!    go to the smallest outer ring containing them. A way that is an outer member of an
//!    assembled building relation is not counted again on its own. Broken buildings (missing
//!    nodes or member ways, rings that do not close) are skipped and listed in
//!    [`ImportReport::skipped`] with their OSM ids.
//! 2. **Projection**: the caller supplies the projection (`mavguide-maps` passes its WGS84
//!    tangent-plane `geodetic_to_local`); this crate picks the origin: [`OsmOptions::origin`]
//!    if given, else the centre of the bbox, else the centre of the buildings' lat/lon bounds.
//!    It is returned in [`OsmCity::origin`].
//! 3. **Clipping** to [`OsmOptions::bbox`] with `geo`'s boolean intersection: buildings that
//!    meet the bbox are kept, cut to it (the bbox edges are densified to ≤ ~50 m pieces before
//!    projection, so they follow the parallels and meridians).
//! 4. **Merging** into blocks: footprints that overlap, touch (within 1 mm), or come within
//!    [`OsmOptions::merge_gap_m`] of each other are united (no aircraft flies between touching
//!    walls). Candidate pairs come from an R-tree over bounding boxes grown by the gap; a pair
//!    joins a group when its exact polygon distance (`geo`'s `Euclidean`) is ≤ the gap.
//!    Buffer-free: before the union, for every such pair the vertices of one footprint lying
//!    outside the other and within the gap of its boundary are snapped onto that boundary (and
//!    then the other way round), so a gap closes along the shared wall and no other wall moves
//!    (walls move by at most the gap). This also closes the µm-wide slits between walls drawn
//!    on the same parallel, which the projection bends while OSM edges stay chords. Each group
//!    is then united with `geo`'s `unary_union` (rings oriented first: OSM rings run either
//!    way). A gap bridged only at a single vertex can leave blocks touching at a point; they
//!    are then kept as separate blocks.
//! 5. **Clean-up**: points closer than 1 mm to their neighbour, and vertices where a ring folds
//!    back onto itself (spikes, < 1 mm off the line), are dropped; rings under 1 m² (slivers)
//!    are dropped. Every block is then checked with `World::build`; a block it still rejects
//!    is repaired by dropping its holes (making courtyards solid), else skipped and reported.
//! 6. **Courtyards**: every hole of a block is an enclosed courtyard the aircraft cannot reach
//!    from outside (and cannot leave if started there); they are listed in
//!    [`ImportReport::unreachable_courtyards`] with their areas.
//!
//! The output features are numbered `0..n` (part 0), one per block, in the order of the first
//! source building of each block (ways in file order, then relations).
//!
//! Limits: the whole file is held in memory (city-sized extracts, not countries); only
//! building footprints are read (no heights, no `building:part`, no walls or fences);
//! relations with members missing from the file are skipped rather than patched.
#![deny(missing_docs)]

mod assemble;
mod merge;
mod parse;

use std::path::{Path, PathBuf};

use mavguide_core::Vec2;
use mavguide_world::MapFeature;

/// How to import an OSM file.
#[derive(Clone, Debug, PartialEq)]
pub struct OsmOptions {
    /// Keep only what lies inside this box: (west, south, east, north), degrees of longitude
    /// and latitude. `None`: the whole file.
    pub bbox: Option<(f64, f64, f64, f64)>,
    /// Footprints closer than this are merged into one block, metres (default 0.5). Must be
    /// finite and ≥ 0; 0 merges only overlapping and touching footprints.
    pub merge_gap_m: f64,
    /// The local frame's origin (lat, lon), degrees. `None`: the bbox centre, or without a bbox
    /// the centre of the buildings' lat/lon bounds.
    pub origin: Option<(f64, f64)>,
}

impl Default for OsmOptions {
    fn default() -> Self {
        Self {
            bbox: None,
            merge_gap_m: 0.5,
            origin: None,
        }
    }
}

/// The projection from degrees to local metres: `(lat, lon, origin_lat, origin_lon) -> Vec2`.
/// `mavguide-maps` passes `&geodetic_to_local`.
pub type Projection<'a> = &'a dyn Fn(f64, f64, f64, f64) -> Vec2;

/// An imported city.
#[derive(Clone, Debug)]
pub struct OsmCity {
    /// The merged blocks in local east/north metres about [`OsmCity::origin`]: polygons, outer
    /// ring first then courtyards, rings not closed; feature `i` has index `i`, part 0.
    pub features: Vec<MapFeature>,
    /// The local frame's origin (lat, lon), degrees.
    pub origin: (f64, f64),
    /// What was read, kept, merged and skipped.
    pub report: ImportReport,
}

/// What an import did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImportReport {
    /// Ways in the file.
    pub ways_read: usize,
    /// Relations in the file (of any type).
    pub relations_read: usize,
    /// Buildings in the file (ways and relations, assembled or not).
    pub buildings_found: usize,
    /// Buildings assembled and (at least partly) inside the bbox.
    pub buildings_kept: usize,
    /// Blocks after merging: the number of features.
    pub blocks_after_merge: usize,
    /// Enclosed courtyards: (feature index, area m²), one per hole, by feature then hole.
    pub unreachable_courtyards: Vec<(usize, f64)>,
    /// The OSM sources of each feature (`way 123`, `relation 456`), by feature index.
    pub block_sources: Vec<Vec<String>>,
    /// Buildings and blocks left out or changed, and why, naming OSM ids.
    pub skipped: Vec<String>,
}

/// Why an OSM file could not be imported. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum OsmError {
    /// The file could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a readable OSM file (truncated, corrupt, or another format).
    #[error("{}: corrupt OSM file: {message}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Nothing to import: no buildings in the file, or none inside the bbox.
    #[error("{}: {message}", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
        /// What is missing.
        message: String,
    },
    /// The options are unusable (a bad bbox, origin or merge gap).
    #[error("{}: {message}", path.display())]
    Options {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

fn check_options(path: &Path, opts: &OsmOptions) -> Result<(), OsmError> {
    let bad = |message: String| OsmError::Options {
        path: path.to_path_buf(),
        message,
    };
    if !opts.merge_gap_m.is_finite() || opts.merge_gap_m < 0.0 {
        return Err(bad(format!(
            "merge gap must be a finite number of metres >= 0 (got {})",
            opts.merge_gap_m
        )));
    }
    if let Some((w, s, e, n)) = opts.bbox {
        let ok = [w, s, e, n].iter().all(|v| v.is_finite())
            && (-180.0..=180.0).contains(&w)
            && (-180.0..=180.0).contains(&e)
            && (-90.0..=90.0).contains(&s)
            && (-90.0..=90.0).contains(&n)
            && w < e
            && s < n;
        if !ok {
            return Err(bad(format!(
                "bbox must be W,S,E,N in degrees with W < E and S < N (got {w},{s},{e},{n})"
            )));
        }
    }
    if let Some((lat, lon)) = opts.origin {
        if !(lat.is_finite() && lon.is_finite() && lat.abs() <= 90.0 && lon.abs() <= 180.0) {
            return Err(bad(format!("origin {lat},{lon} is not a position")));
        }
    }
    Ok(())
}

/// Imports the buildings of the OSM file at `path` (`.osm.pbf` or `.osm` XML) as merged blocks
/// in local metres, projected with `project` about the origin described on
/// [`OsmOptions::origin`]. See the crate docs for each step.
///
/// Errors name the file: it cannot be read, is truncated or corrupt, the options are bad, or
/// no building is left (none in the file, or none inside the bbox). Never panics on bad input.
pub fn read_osm(
    path: &Path,
    opts: &OsmOptions,
    project: Projection<'_>,
) -> Result<OsmCity, OsmError> {
    check_options(path, opts)?;
    let raw = parse::read_file(path)?;
    let mut report = ImportReport {
        ways_read: raw.ways.len(),
        relations_read: raw.relations_read,
        ..ImportReport::default()
    };
    let found = assemble::find_buildings(&raw, &mut report.skipped);
    drop(raw);
    report.buildings_found = found.buildings_found;
    if found.footprints.is_empty() {
        return Err(OsmError::Empty {
            path: path.to_path_buf(),
            message: format!(
                "no usable buildings (ways or multipolygon relations tagged building=*): {} found, {} skipped",
                found.buildings_found,
                report.skipped.len()
            ),
        });
    }
    let origin = opts
        .origin
        .or_else(|| opts.bbox.map(|(w, s, e, n)| ((s + n) / 2.0, (w + e) / 2.0)))
        .unwrap_or_else(|| centre_of(&found.footprints));
    let city = merge::build_blocks(found.footprints, opts, origin, project, &mut report);
    if city.is_empty() {
        return Err(OsmError::Empty {
            path: path.to_path_buf(),
            message: match opts.bbox {
                Some((w, s, e, n)) => format!(
                    "none of the {} buildings lies inside the bbox {w},{s},{e},{n}",
                    report.buildings_found
                ),
                None => "no building survived clean-up".to_string(),
            },
        });
    }
    report.blocks_after_merge = city.len();
    Ok(OsmCity {
        features: city,
        origin,
        report,
    })
}

/// Centre of the lat/lon bounds of all footprint vertices.
fn centre_of(footprints: &[assemble::Footprint]) -> (f64, f64) {
    let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
    for p in footprints.iter().flat_map(|f| f.outers.iter().flatten()) {
        lo = (lo.0.min(p.0), lo.1.min(p.1));
        hi = (hi.0.max(p.0), hi.1.max(p.1));
    }
    ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0)
}
