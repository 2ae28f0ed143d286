//! mavguide-osm: OpenStreetMap buildings as a mavguide map.
//!
//! [`read_osm`] (or [`read_osm_bytes`], from memory) reads an `.osm.pbf` (via `osmpbf`) or `.osm` XML (via `quick-xml`) file — the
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
//!    if given, else the centre of what is kept: the lat/lon bounds of the buildings, each cut
//!    to the bbox if there is one (not the bbox's centre: a bbox may be far wider than the data,
//!    up to the whole world). It is returned in [`OsmCity::origin`].
//! 3. **Clipping** to [`OsmOptions::bbox`] with `geo`'s boolean intersection: buildings that
//!    meet the bbox are kept, cut to it. The bbox is first cut down to the bounds of the
//!    buildings that meet it plus ~10 m ([`OsmCity::clip`]), so that only a city-sized box is
//!    projected; its edges are densified to ≤ ~50 m pieces before projection, so they follow
//!    the parallels and meridians.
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
//! **Truncated files.** An `.osm.pbf` cut mid-block fails to decode ([`OsmError::Corrupt`]),
//! and an `.osm` XML file must end with `</osm>`. A PBF cut exactly at a block boundary is still
//! a valid PBF: the format has no block count, no end marker and no checksum, and its header
//! (bbox, features, replication info) says nothing of how much follows. What is left is the
//! best evidence: elements come nodes, then ways, then relations, so a cut leaves behind the
//! elements that were only there for what came after it. Such a file is refused
//! ([`OsmError::Truncated`], unless [`OsmOptions::allow_truncated`]) when it has nodes and no
//! ways or relations at all, or when more than 1% of its untagged ways are used by no relation,
//! or more than 1% of its untagged nodes by no way or relation (real OSM data has a few such
//! orphans). Ways whose nodes are missing and relations whose members are missing are not taken
//! as evidence: a cut never removes what comes before, and an extract cut by area has them
//! (the shipped Helsinki sample references 14 buildings' worth of absent nodes); those
//! buildings are skipped and reported.
//!
//! **XML encodings and structure.** `.osm` XML is read in UTF-8 (with or without a byte order
//! mark) or UTF-16 (either byte order, told by its byte order mark or by its zero bytes),
//! decoded as it is read. UTF-32, an XML declaration naming an encoding other than UTF-8,
//! US-ASCII or UTF-16 (ISO-8859-1, windows-1252, ...: it could be misread as UTF-8), and bytes
//! that are not UTF-8 in a file that names no other encoding, are errors
//! ([`OsmError::Encoding`]) saying how to convert the file. A byte order mark decides over the
//! declaration, and a declaration naming UTF-16 or UTF-32 in a file whose first bytes are
//! `<?xml` in ASCII is the leftover of a conversion (`iconv` keeps it) and read as UTF-8. The
//! file has one `<osm>` root and nothing after it but comments; `<node>`, `<way>` and
//! `<relation>` are its children, `<nd>` and `<member>` theirs ([`OsmError::Corrupt`]
//! otherwise).
//!
//! **Ids.** A node, way or relation id that appears twice, in XML or PBF, is an error
//! ([`OsmError::Corrupt`]) naming it (and, for a node, both positions): OSM tools write each
//! element once, and a repeat means a broken merge of overlapping files or a history file,
//! whose versions would otherwise silently replace one another. The check is one hash-set
//! insertion per element. Deleted elements of a JOSM file are skipped and do not count; a node
//! position carried by a way ("locations on ways") is not a second appearance of the node.
//!
//! **Positions.** Nodes must lie within latitude [-90, 90] and longitude [-180, 180]. A
//! building spanning more than 180 degrees of longitude, or buildings kept on both sides of
//! longitude ±180 (more than 180 degrees apart), are an error ([`OsmError::Unsupported`]):
//! maps crossing the antimeridian cannot be projected onto one tangent plane here.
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
    /// The local frame's origin (lat, lon), degrees. `None`: the centre of the lat/lon bounds
    /// of the buildings kept (cut to the bbox, if there is one).
    pub origin: Option<(f64, f64)>,
    /// Read a `.osm.pbf` that looks truncated (see [`OsmError::Truncated`]) rather than
    /// refuse it; the evidence is then kept in [`ImportReport::truncated`].
    pub allow_truncated: bool,
}

impl Default for OsmOptions {
    fn default() -> Self {
        Self {
            bbox: None,
            merge_gap_m: 0.5,
            origin: None,
            allow_truncated: false,
        }
    }
}

/// A box `(west, south, east, north)` in degrees of longitude and latitude.
pub type Bbox = (f64, f64, f64, f64);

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
    /// The box the buildings were clipped to, `(west, south, east, north)` in degrees: the
    /// requested bbox, cut down to the bounds of the buildings that meet it (plus about 10 m)
    /// where it reaches beyond them. `None` without a bbox.
    pub clip: Option<(f64, f64, f64, f64)>,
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
    /// Why the file looks truncated, when it was read anyway ([`OsmOptions::allow_truncated`]).
    pub truncated: Option<String>,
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
    /// A `.osm.pbf` that reads without error but looks cut off at a block boundary: what is
    /// left of it was only there for elements that are missing (see the crate docs, "Truncated
    /// files"). [`OsmOptions::allow_truncated`] reads it anyway.
    #[error("{}: the file looks truncated: {message} (--allow-truncated reads what is there)", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// The evidence.
        message: String,
    },
    /// An `.osm` XML file in a character encoding mavguide does not read: UTF-32, one its XML
    /// declaration names other than UTF-8, US-ASCII or UTF-16 (UTF-16 is decoded), or bytes
    /// that are not UTF-8 in a file that names no other. Says the encoding and how to convert
    /// the file.
    #[error("{}: {message}", path.display())]
    Encoding {
        /// The file.
        path: PathBuf,
        /// The encoding, and what to do.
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
    /// The data cannot be one local map: it crosses the antimeridian (longitude ±180), or spans
    /// more than 180 degrees of longitude. Names the building(s).
    #[error("{}: {message}", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What is wrong.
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

impl OsmError {
    /// The message without the file's path (which [`std::fmt::Display`] puts first), for
    /// callers that name the file themselves.
    pub fn problem(&self) -> String {
        let full = self.to_string();
        let path = match self {
            OsmError::Io { path, .. }
            | OsmError::Corrupt { path, .. }
            | OsmError::Truncated { path, .. }
            | OsmError::Encoding { path, .. }
            | OsmError::Empty { path, .. }
            | OsmError::Unsupported { path, .. }
            | OsmError::Options { path, .. } => path,
        };
        let prefix = format!("{}: ", path.display());
        full.strip_prefix(&prefix).unwrap_or(&full).to_string()
    }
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
    import(path, raw, opts, project)
}

/// [`read_osm`] on a file already in memory: `bytes` is the whole file (`.osm.pbf` or `.osm`
/// XML, told by content) and `name` only labels the errors. The same checks and the same
/// result as reading the file; for callers (and the fuzzer) that hold the bytes.
pub fn read_osm_bytes(
    name: &Path,
    bytes: &[u8],
    opts: &OsmOptions,
    project: Projection<'_>,
) -> Result<OsmCity, OsmError> {
    check_options(name, opts)?;
    let raw = parse::read_bytes(name, bytes)?;
    import(name, raw, opts, project)
}

/// Everything after reading: buildings found, clipped, merged into blocks, reported.
fn import(
    path: &Path,
    raw: parse::RawOsm,
    opts: &OsmOptions,
    project: Projection<'_>,
) -> Result<OsmCity, OsmError> {
    let mut report = ImportReport {
        ways_read: raw.ways.len(),
        relations_read: raw.relations_read,
        ..ImportReport::default()
    };
    if let Some(why) = &raw.truncated {
        if !opts.allow_truncated {
            return Err(OsmError::Truncated {
                path: path.to_path_buf(),
                message: why.clone(),
            });
        }
        report.truncated = Some(why.clone());
    }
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
    check_longitudes(path, &found.footprints, opts.bbox)?;
    let (origin, clip) = match opts.bbox {
        None => (
            opts.origin
                .unwrap_or_else(|| centre_of(found.footprints.iter())),
            None,
        ),
        Some(bbox) => {
            let Some((centre, clip)) = kept_by_bbox(&found.footprints, bbox) else {
                return Err(none_in_bbox(path, bbox, report.buildings_found));
            };
            (opts.origin.unwrap_or(centre), Some(clip))
        }
    };
    let city = merge::build_blocks(found.footprints, opts, clip, origin, project, &mut report);
    if city.is_empty() {
        return Err(match opts.bbox {
            Some(bbox) => none_in_bbox(path, bbox, report.buildings_found),
            None => OsmError::Empty {
                path: path.to_path_buf(),
                message: "no building survived clean-up".to_string(),
            },
        });
    }
    report.blocks_after_merge = city.len();
    Ok(OsmCity {
        features: city,
        origin,
        clip,
        report,
    })
}

fn none_in_bbox(path: &Path, (w, s, e, n): (f64, f64, f64, f64), found: usize) -> OsmError {
    OsmError::Empty {
        path: path.to_path_buf(),
        message: format!("none of the {found} buildings lies inside the bbox {w},{s},{e},{n}"),
    }
}

/// The bbox is cut down to the buildings that meet it plus this margin, degrees, before it is
/// projected: a bbox far wider than the data (the whole world) cannot be projected onto one
/// tangent plane, and need not be.
const CLIP_MARGIN_DEG: f64 = 1e-4;

/// Lat/lon bounds `(south, west, north, east)` of a footprint (its outer rings).
fn bounds_of(f: &assemble::Footprint) -> [f64; 4] {
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for &(lat, lon) in f.outers.iter().flatten() {
        b = [b[0].min(lat), b[1].min(lon), b[2].max(lat), b[3].max(lon)];
    }
    b
}

/// For a bbox `(w, s, e, n)`: the centre (lat, lon) of what it keeps (the buildings' bounds
/// cut to the bbox) and the box to clip with (the bbox cut down to the bounds of the buildings
/// that meet it, grown by [`CLIP_MARGIN_DEG`]); `None` if no building's bounds meet the bbox.
fn kept_by_bbox(
    footprints: &[assemble::Footprint],
    (w, s, e, n): Bbox,
) -> Option<((f64, f64), Bbox)> {
    let mut kept: Option<[f64; 4]> = None;
    let mut reach: Option<[f64; 4]> = None;
    let union = |acc: &mut Option<[f64; 4]>, b: [f64; 4]| {
        let a = acc.get_or_insert(b);
        *a = [
            a[0].min(b[0]),
            a[1].min(b[1]),
            a[2].max(b[2]),
            a[3].max(b[3]),
        ];
    };
    for b in footprints.iter().map(bounds_of) {
        if b[0] <= n && b[2] >= s && b[1] <= e && b[3] >= w {
            union(
                &mut kept,
                [b[0].max(s), b[1].max(w), b[2].min(n), b[3].min(e)],
            );
            union(&mut reach, b);
        }
    }
    let (k, r) = (kept?, reach?);
    let m = CLIP_MARGIN_DEG;
    let clip = (
        w.max(r[1] - m),
        s.max(r[0] - m),
        e.min(r[3] + m),
        n.min(r[2] + m),
    );
    Some((((k[0] + k[2]) / 2.0, (k[1] + k[3]) / 2.0), clip))
}

/// Longitudes beyond this span are no city: the antimeridian (±180) lies between them.
const MAX_LON_SPAN_DEG: f64 = 180.0;

/// Among the buildings meeting the bbox (all without one), rejects one spanning more than
/// [`MAX_LON_SPAN_DEG`] of longitude, and any two that far apart: either crosses the
/// antimeridian.
fn check_longitudes(
    path: &Path,
    footprints: &[assemble::Footprint],
    bbox: Option<Bbox>,
) -> Result<(), OsmError> {
    let unsupported = |message: String| OsmError::Unsupported {
        path: path.to_path_buf(),
        message,
    };
    let mut west: Option<(f64, &str)> = None;
    let mut east: Option<(f64, &str)> = None;
    for f in footprints {
        let b = bounds_of(f);
        let meets = bbox
            .is_none_or(|(bw, bs, be, bn)| b[0] <= bn && b[2] >= bs && b[1] <= be && b[3] >= bw);
        if !meets {
            continue;
        }
        let (mut w, mut e) = (f64::INFINITY, f64::NEG_INFINITY);
        for &(_, lon) in f.outers.iter().chain(&f.inners).flatten() {
            (w, e) = (w.min(lon), e.max(lon));
        }
        if e - w > MAX_LON_SPAN_DEG {
            return Err(unsupported(format!(
                "{} spans {:.1} degrees of longitude (from {w} to {e}): it crosses the antimeridian (longitude ±180), which is not supported",
                f.source,
                e - w
            )));
        }
        if west.is_none_or(|(x, _)| w < x) {
            west = Some((w, &f.source));
        }
        if east.is_none_or(|(x, _)| e > x) {
            east = Some((e, &f.source));
        }
    }
    if let (Some((w, ws)), Some((e, es))) = (west, east) {
        if e - w > MAX_LON_SPAN_DEG {
            return Err(unsupported(format!(
                "the buildings span {:.1} degrees of longitude, from {w} ({ws}) to {e} ({es}): the map crosses the antimeridian (longitude ±180) or is wider than 180 degrees, which is not supported",
                e - w
            )));
        }
    }
    Ok(())
}

/// Centre of the lat/lon bounds of all footprint vertices.
fn centre_of<'a>(footprints: impl Iterator<Item = &'a assemble::Footprint>) -> (f64, f64) {
    let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
    for b in footprints.map(bounds_of) {
        lo = (lo.0.min(b[0]), lo.1.min(b[1]));
        hi = (hi.0.max(b[2]), hi.1.max(b[3]));
    }
    ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0)
}
