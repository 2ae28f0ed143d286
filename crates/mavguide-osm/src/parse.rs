//! Reading the raw OSM elements that matter for buildings from `.osm.pbf` and `.osm` XML.
//!
//! Only what building assembly needs is kept: every node's position, every way's node list with
//! whether it is tagged `building=*` (any value but `no`), and every multipolygon relation's way
//! members with their roles; for a PBF also what tells a truncated file (see
//! [`truncation_evidence`]). The whole file is held in memory (meant for city-sized extracts).

use std::collections::{HashMap, HashSet};
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use quick_xml::events::{BytesStart, Event};

use crate::OsmError;

/// A way as read: its node refs and whether it carries a building tag.
#[derive(Clone, Debug, Default)]
pub(crate) struct RawWay {
    pub refs: Vec<i64>,
    pub building: bool,
    /// Whether it has any tag at all (read for PBF files only).
    pub tagged: bool,
}

/// A member of a multipolygon relation that is a way.
#[derive(Clone, Debug)]
pub(crate) struct RawMember {
    pub way: i64,
    /// `true` for role `inner`; `outer` and an empty role are outer.
    pub inner: bool,
}

/// A relation tagged `type=multipolygon`.
#[derive(Clone, Debug, Default)]
pub(crate) struct RawRelation {
    pub id: i64,
    pub building: bool,
    pub members: Vec<RawMember>,
    /// Way members with roles other than outer/inner/empty, and non-way members: ignored.
    pub ignored_members: usize,
}

/// Everything read from a file.
#[derive(Debug, Default)]
pub(crate) struct RawOsm {
    /// Node id -> (lat, lon), degrees.
    pub nodes: HashMap<i64, (f64, f64)>,
    pub ways: HashMap<i64, RawWay>,
    /// Way ids in file order (so that results do not depend on hash order).
    pub way_order: Vec<i64>,
    pub multipolygons: Vec<RawRelation>,
    pub relations_read: usize,
    /// PBF only: nodes without tags, by id.
    pub untagged_nodes: Vec<i64>,
    /// PBF only: the way and node members of every relation (of any type).
    pub relation_ways: HashSet<i64>,
    pub relation_nodes: HashSet<i64>,
    /// PBF only: why the file looks truncated, if it does ([`truncation_evidence`]).
    pub truncated: Option<String>,
}

fn is_building(key: &str, value: &str) -> bool {
    key == "building" && value != "no"
}

/// Reads `path`, telling XML (first non-blank byte `<`) from PBF by content, not by name.
pub(crate) fn read_file(path: &Path) -> Result<RawOsm, OsmError> {
    let io_err = |source| OsmError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut head = [0u8; 64];
    let n = {
        let mut f = File::open(path).map_err(io_err)?;
        let mut n = 0;
        loop {
            let k = f.read(&mut head[n..]).map_err(io_err)?;
            if k == 0 {
                break;
            }
            n += k;
            if n == head.len() {
                break;
            }
        }
        n
    };
    let open = || File::open(path).map(BufReader::new).map_err(io_err);
    if is_xml(path, &head[..n])? {
        let mut reader = quick_xml::Reader::from_reader(open()?);
        read_xml(path, &mut reader)
    } else {
        read_pbf(path, open()?)
    }
}

/// Reads a whole file's `bytes` (`name` only labels errors), telling XML from PBF as
/// [`read_file`] does: the same readers on a slice, for callers that hold the file in memory.
pub(crate) fn read_bytes(name: &Path, bytes: &[u8]) -> Result<RawOsm, OsmError> {
    let head = &bytes[..bytes.len().min(64)];
    if is_xml(name, head)? {
        read_xml(name, &mut quick_xml::Reader::from_reader(bytes))
    } else {
        read_pbf(name, bytes)
    }
}

/// Whether a file starting with `head` is XML (first non-blank byte `<`, after any UTF-8
/// byte-order mark); an empty file is an error.
fn is_xml(path: &Path, head: &[u8]) -> Result<bool, OsmError> {
    if head.is_empty() {
        return Err(OsmError::Empty {
            path: path.to_path_buf(),
            message: "the file is empty".into(),
        });
    }
    let first = head
        .iter()
        .copied()
        .find(|b| !b.is_ascii_whitespace() && !matches!(b, 0xEF | 0xBB | 0xBF));
    Ok(first == Some(b'<'))
}

fn corrupt(path: &Path, message: impl Into<String>) -> OsmError {
    OsmError::Corrupt {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Reads an `.osm.pbf` file with `osmpbf`. Decoding runs under `catch_unwind`: `osmpbf` is not
/// panic-free on corrupt input (e.g. an out-of-range member type), and a bad file must be an
/// error, not a crash.
fn read_pbf(path: &Path, source: impl Read + Send) -> Result<RawOsm, OsmError> {
    let reader = osmpbf::ElementReader::new(source);
    let mut raw = RawOsm::default();
    let mut bad: Option<String> = None;
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        reader.for_each(|element| pbf_element(element, &mut raw, &mut bad))
    }));
    match result {
        Ok(Ok(())) => {}
        Ok(Err(e)) => return Err(corrupt(path, format!("not a readable OSM PBF file: {e}"))),
        Err(_) => {
            return Err(corrupt(
                path,
                "not a readable OSM PBF file: the decoder failed on malformed data",
            ))
        }
    }
    if let Some(e) = bad {
        return Err(corrupt(path, e));
    }
    raw.truncated = truncation_evidence(&raw);
    Ok(raw)
}

/// Keeps a node's position, or sets `bad` if it is no position on Earth.
fn pbf_node(raw: &mut RawOsm, bad: &mut Option<String>, id: i64, lat: f64, lon: f64, tagged: bool) {
    if !(lat.is_finite() && lon.is_finite() && lat.abs() <= 90.0 && lon.abs() <= 180.0) {
        bad.get_or_insert(format!(
            "node {id} with an impossible position {lat}, {lon} (latitude must be within [-90, 90], longitude within [-180, 180])"
        ));
        return;
    }
    raw.nodes.insert(id, (lat, lon));
    if !tagged {
        raw.untagged_nodes.push(id);
    }
}

/// Below this share of its kind, unused untagged ways or nodes are taken for the odd orphan that
/// real OSM data has, not for a cut: 1%.
const ORPHAN_SHARE: f64 = 0.01;

/// Why a PBF file looks truncated, if it does.
///
/// A PBF has no block count, no end marker and no checksum, so a file cut exactly at a block
/// (blob) boundary is a valid PBF, and nothing in it says for sure that it is complete. Its
/// elements come nodes, then ways, then relations (as OSM tools write them), so a cut drops
/// what comes after it, and leaves behind what was only there for it:
/// - nodes and nothing after them: no ways and no relations at all;
/// - untagged ways that no relation uses (members of relations that were cut off);
/// - untagged nodes that no way or relation uses (nodes of ways that were cut off).
///
/// OSM data has a few such orphans of its own, so more than [`ORPHAN_SHARE`] of the untagged
/// ways (or nodes) is needed. Ways whose nodes are missing, and relations whose members are
/// missing, are no evidence: a cut never removes what comes before it, and an extract cut by
/// area has them (the shipped Helsinki sample has 14).
pub(crate) fn truncation_evidence(raw: &RawOsm) -> Option<String> {
    if raw.ways.is_empty() && raw.relations_read == 0 {
        return Some(if raw.nodes.is_empty() {
            "it has no OSM data after its header".to_string()
        } else {
            format!(
                "it has {} nodes but no ways and no relations, as if cut off after (or among) its nodes",
                raw.nodes.len()
            )
        });
    }
    let too_many =
        |orphans: usize, of: usize| orphans > 0 && orphans as f64 > ORPHAN_SHARE * of as f64;
    let untagged_ways: Vec<i64> = raw
        .way_order
        .iter()
        .copied()
        .filter(|id| !raw.ways[id].tagged)
        .collect();
    let orphan_ways: Vec<i64> = untagged_ways
        .iter()
        .copied()
        .filter(|id| !raw.relation_ways.contains(id))
        .collect();
    if too_many(orphan_ways.len(), untagged_ways.len()) {
        return Some(format!(
            "{} of its {} ways without tags are used by no relation (first: way {}), as if the relations after them were cut off",
            orphan_ways.len(),
            untagged_ways.len(),
            orphan_ways[0]
        ));
    }
    let used: HashSet<i64> = raw
        .ways
        .values()
        .flat_map(|w| w.refs.iter().copied())
        .collect();
    let orphan_nodes: Vec<i64> = raw
        .untagged_nodes
        .iter()
        .copied()
        .filter(|id| !used.contains(id) && !raw.relation_nodes.contains(id))
        .collect();
    if too_many(orphan_nodes.len(), raw.untagged_nodes.len()) {
        return Some(format!(
            "{} of its {} nodes without tags are used by no way or relation (first: node {}), as if the ways after them were cut off",
            orphan_nodes.len(),
            raw.untagged_nodes.len(),
            orphan_nodes[0]
        ));
    }
    None
}

fn pbf_element(element: osmpbf::Element<'_>, raw: &mut RawOsm, bad: &mut Option<String>) {
    use osmpbf::{Element, RelMemberType};
    match element {
        Element::Node(n) => {
            let tagged = n.tags().next().is_some();
            pbf_node(raw, bad, n.id(), n.lat(), n.lon(), tagged);
        }
        Element::DenseNode(n) => {
            let tagged = n.tags().next().is_some();
            pbf_node(raw, bad, n.id(), n.lat(), n.lon(), tagged);
        }
        Element::Way(w) => {
            let (mut building, mut tagged) = (false, false);
            for (k, v) in w.tags() {
                tagged = true;
                building |= is_building(k, v);
            }
            // Files written with "locations on ways" carry node positions in the way.
            for (r, loc) in w.refs().zip(w.node_locations()) {
                let (lat, lon) = (loc.lat(), loc.lon());
                if lat.abs() > 90.0 || lon.abs() > 180.0 || !(lat.is_finite() && lon.is_finite()) {
                    bad.get_or_insert(format!(
                        "way {}: node {r} with an impossible position {lat}, {lon}",
                        w.id()
                    ));
                } else if lat != 0.0 || lon != 0.0 {
                    raw.nodes.entry(r).or_insert((lat, lon));
                }
            }
            let id = w.id();
            raw.way_order.push(id);
            raw.ways.insert(
                id,
                RawWay {
                    refs: w.refs().collect(),
                    building,
                    tagged,
                },
            );
        }
        Element::Relation(r) => {
            raw.relations_read += 1;
            for m in r.members() {
                match m.member_type {
                    RelMemberType::Way => raw.relation_ways.insert(m.member_id),
                    RelMemberType::Node => raw.relation_nodes.insert(m.member_id),
                    RelMemberType::Relation => false,
                };
            }
            let mut multipolygon = false;
            let mut building = false;
            for (k, v) in r.tags() {
                multipolygon |= k == "type" && v == "multipolygon";
                building |= is_building(k, v);
            }
            if !multipolygon {
                return;
            }
            let mut rel = RawRelation {
                id: r.id(),
                building,
                ..RawRelation::default()
            };
            for m in r.members() {
                let role = match m.role() {
                    Ok(role) => role,
                    Err(e) => {
                        bad.get_or_insert(format!(
                            "relation {}: unreadable member role: {e}",
                            r.id()
                        ));
                        continue;
                    }
                };
                push_member(
                    &mut rel,
                    m.member_type == RelMemberType::Way,
                    m.member_id,
                    role,
                );
            }
            raw.multipolygons.push(rel);
        }
    }
}

fn push_member(rel: &mut RawRelation, is_way: bool, id: i64, role: &str) {
    match (is_way, role) {
        (true, "outer" | "") => rel.members.push(RawMember {
            way: id,
            inner: false,
        }),
        (true, "inner") => rel.members.push(RawMember {
            way: id,
            inner: true,
        }),
        _ => rel.ignored_members += 1,
    }
}

/// The element being read in the XML file (tags and refs go to it).
enum Open {
    None,
    Node,
    Way(i64, RawWay),
    Relation(RawRelation, bool),
    /// A deleted or invisible element (JOSM `action="delete"`, `visible="false"`): skipped.
    Skipped,
}

/// Reads an `.osm` XML file with `quick-xml`. The file must be well-formed and end with the
/// closing `</osm>` tag, so that a truncated file is an error rather than a partial city.
fn read_xml<R: std::io::BufRead>(
    path: &Path,
    reader: &mut quick_xml::Reader<R>,
) -> Result<RawOsm, OsmError> {
    reader.config_mut().trim_text(true);
    let mut raw = RawOsm::default();
    let mut buf = Vec::new();
    let mut open = Open::None;
    let mut depth = 0usize;
    let mut saw_osm = false;
    let mut closed_osm = false;
    loop {
        let pos = reader.buffer_position();
        let ev = reader
            .read_event_into(&mut buf)
            .map_err(|e| corrupt(path, format!("malformed XML near byte {pos}: {e}")))?;
        let at = |m: String| corrupt(path, format!("near byte {pos}: {m}"));
        match ev {
            Event::Start(e) => {
                depth += 1;
                if depth == 1 {
                    if e.name().as_ref() != "osm" {
                        return Err(at("the root element is not <osm>".into()));
                    }
                    saw_osm = true;
                } else {
                    xml_open(&e, &mut open, &mut raw, depth).map_err(at)?;
                }
            }
            Event::Empty(e) => {
                if depth == 0 {
                    return Err(at("the root element is not <osm>".into()));
                }
                xml_open(&e, &mut open, &mut raw, depth + 1).map_err(at)?;
                if depth == 1 {
                    xml_close(&mut open, &mut raw);
                }
            }
            Event::End(_) => {
                if depth == 2 {
                    xml_close(&mut open, &mut raw);
                }
                if depth == 1 {
                    closed_osm = true;
                }
                depth = depth.saturating_sub(1);
            }
            Event::Eof => break,
            _ => {}
        }
        buf.clear();
    }
    if !saw_osm {
        return Err(corrupt(path, "not an OSM XML file: no <osm> element"));
    }
    if !closed_osm {
        return Err(corrupt(
            path,
            "the file ends before the closing </osm> tag (truncated?)",
        ));
    }
    Ok(raw)
}

fn attr(e: &BytesStart<'_>, name: &str) -> Result<Option<String>, String> {
    for a in e.attributes() {
        let a = a.map_err(|err| format!("bad attribute: {err}"))?;
        if a.key.as_ref() == name {
            let v = a
                .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                .map_err(|err| format!("bad attribute value: {err}"))?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn num<T: std::str::FromStr>(e: &BytesStart<'_>, name: &str) -> Result<T, String> {
    let el = e.name().as_ref().to_string();
    let v = attr(e, name)?.ok_or_else(|| format!("<{el}> without {name}"))?;
    v.trim()
        .parse()
        .map_err(|_| format!("<{el}> with a bad {name} \"{v}\""))
}

fn deleted(e: &BytesStart<'_>) -> Result<bool, String> {
    Ok(attr(e, "action")?.as_deref() == Some("delete")
        || attr(e, "visible")?.as_deref() == Some("false"))
}

/// An element opening at `depth` (2 = child of `<osm>`, 3 = a way's `<nd>`, ...).
fn xml_open(
    e: &BytesStart<'_>,
    open: &mut Open,
    raw: &mut RawOsm,
    depth: usize,
) -> Result<(), String> {
    let name = e.name();
    if depth == 2 {
        *open = match name.as_ref() {
            "node" | "way" | "relation" if deleted(e)? => Open::Skipped,
            "node" => {
                let id: i64 = num(e, "id")?;
                let lat: f64 = num(e, "lat")?;
                let lon: f64 = num(e, "lon")?;
                if !(lat.is_finite() && lon.is_finite() && lat.abs() <= 90.0 && lon.abs() <= 180.0)
                {
                    return Err(format!(
                        "node {id} with an impossible position {lat}, {lon}"
                    ));
                }
                raw.nodes.insert(id, (lat, lon));
                Open::Node
            }
            "way" => Open::Way(num(e, "id")?, RawWay::default()),
            "relation" => {
                raw.relations_read += 1;
                Open::Relation(
                    RawRelation {
                        id: num(e, "id")?,
                        ..RawRelation::default()
                    },
                    false,
                )
            }
            _ => Open::None,
        };
        return Ok(());
    }
    if depth != 3 {
        return Ok(());
    }
    match (open, name.as_ref()) {
        (Open::Way(_, w), "nd") => w.refs.push(num(e, "ref")?),
        (Open::Way(_, w), "tag") => {
            let (k, v) = (attr(e, "k")?, attr(e, "v")?);
            w.building |= is_building(k.as_deref().unwrap_or(""), v.as_deref().unwrap_or(""));
        }
        (Open::Relation(rel, mp), "tag") => {
            let (k, v) = (attr(e, "k")?, attr(e, "v")?);
            let (k, v) = (k.as_deref().unwrap_or(""), v.as_deref().unwrap_or(""));
            rel.building |= is_building(k, v);
            *mp |= k == "type" && v == "multipolygon";
        }
        (Open::Relation(rel, _), "member") => {
            let kind = attr(e, "type")?.unwrap_or_default();
            let id: i64 = num(e, "ref")?;
            let role = attr(e, "role")?.unwrap_or_default();
            push_member(rel, kind == "way", id, &role);
        }
        _ => {}
    }
    Ok(())
}

fn xml_close(open: &mut Open, raw: &mut RawOsm) {
    match std::mem::replace(open, Open::None) {
        Open::Way(id, w) => {
            raw.way_order.push(id);
            raw.ways.insert(id, w);
        }
        Open::Relation(rel, true) => raw.multipolygons.push(rel),
        _ => {}
    }
}
