//! Reading the raw OSM elements that matter for buildings from `.osm.pbf` and `.osm` XML.
//!
//! Only what building assembly needs is kept: every node's position, every way's node list with
//! whether it is tagged `building=*` (any value but `no`), and every multipolygon relation's way
//! members with their roles; for a PBF also what tells a truncated file (see
//! [`truncation_evidence`]). The whole file is held in memory (meant for city-sized extracts).
//! XML is read in UTF-8 or, through a streaming decoder, UTF-16 ([`sniff`]); ids that appear
//! twice are refused (see the crate docs).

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
    /// The id of every relation read (of any type), to refuse one that appears twice.
    pub relation_ids: HashSet<i64>,
    /// PBF only: node positions carried by ways ("locations on ways"), kept apart from the
    /// nodes themselves until the end so that a node appearing twice is told from a node that
    /// is also located on a way.
    pub way_locations: HashMap<i64, (f64, f64)>,
    /// PBF only: why the file looks truncated, if it does ([`truncation_evidence`]).
    pub truncated: Option<String>,
}

fn is_building(key: &str, value: &str) -> bool {
    key == "building" && value != "no"
}

/// The character encoding of an `.osm` XML file, as its first bytes show it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum XmlEncoding {
    /// UTF-8 (or plain ASCII); `bom`: it starts with the UTF-8 byte order mark.
    Utf8 { bom: bool },
    /// UTF-16, decoded as it is read; `bom`: it starts with a byte order mark (else its zero
    /// bytes tell it).
    Utf16 { big_endian: bool, bom: bool },
}

/// What the first bytes of a file say it is.
#[derive(Debug, PartialEq)]
enum Sniff {
    Pbf,
    Xml(XmlEncoding),
    /// XML in UTF-32 (not read): its name.
    Utf32(&'static str),
}

/// Tells XML from PBF, and XML's encoding, by the first bytes (the way XML 1.0 Appendix F
/// detects encodings). A PBF file starts with the 4-byte big-endian length of its first blob
/// header, at most 64 KiB (`00 00 xx xx`), followed by `0A`, so none of the UTF-16 and UTF-32
/// patterns below can be a PBF.
fn sniff(head: &[u8]) -> Sniff {
    let xml_start = |b: u8| b == b'<' || b.is_ascii_whitespace();
    match *head {
        [0x00, 0x00, 0xFE, 0xFF, ..] => Sniff::Utf32("UTF-32BE"),
        [0xFF, 0xFE, 0x00, 0x00, ..] => Sniff::Utf32("UTF-32LE"),
        [0x00, 0x00, 0x00, a, 0x00, 0x00, 0x00, _, ..] if xml_start(a) => Sniff::Utf32("UTF-32BE"),
        [a, 0x00, 0x00, 0x00, ..] if xml_start(a) => Sniff::Utf32("UTF-32LE"),
        [0xFE, 0xFF, ..] => Sniff::Xml(XmlEncoding::Utf16 {
            big_endian: true,
            bom: true,
        }),
        [0xFF, 0xFE, ..] => Sniff::Xml(XmlEncoding::Utf16 {
            big_endian: false,
            bom: true,
        }),
        [0x00, a, ..] if xml_start(a) => Sniff::Xml(XmlEncoding::Utf16 {
            big_endian: true,
            bom: false,
        }),
        [a, 0x00, ..] if xml_start(a) => Sniff::Xml(XmlEncoding::Utf16 {
            big_endian: false,
            bom: false,
        }),
        _ => {
            let first = head
                .iter()
                .copied()
                .find(|b| !b.is_ascii_whitespace() && !matches!(b, 0xEF | 0xBB | 0xBF));
            if first == Some(b'<') {
                Sniff::Xml(XmlEncoding::Utf8 {
                    bom: head.starts_with(&[0xEF, 0xBB, 0xBF]),
                })
            } else {
                Sniff::Pbf
            }
        }
    }
}

/// The error for an XML file in an encoding mavguide does not read, saying how to convert it.
fn unreadable_encoding(path: &Path, what: String, from: &str) -> OsmError {
    let name = path
        .file_name()
        .map_or_else(|| "map.osm".into(), |n| n.to_string_lossy());
    let stem = name.strip_suffix(".osm").unwrap_or(&name);
    OsmError::Encoding {
        path: path.to_path_buf(),
        message: format!(
            "{what}; mavguide reads OpenStreetMap XML in UTF-8 or UTF-16 only: convert it to UTF-8 (e.g. `iconv -f {from} -t UTF-8 {name} > {stem}-utf8.osm`) and make its XML declaration say encoding=\"UTF-8\""
        ),
    }
}

/// Reads `path`, telling XML (first non-blank character `<`, in UTF-8 or UTF-16) from PBF by
/// content, not by name.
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
    match xml_encoding(path, &head[..n])? {
        None => read_pbf(path, open()?),
        Some(encoding) => read_xml(path, open()?, encoding),
    }
}

/// Reads a whole file's `bytes` (`name` only labels errors), telling XML from PBF as
/// [`read_file`] does: the same readers on a slice, for callers that hold the file in memory.
pub(crate) fn read_bytes(name: &Path, bytes: &[u8]) -> Result<RawOsm, OsmError> {
    match xml_encoding(name, &bytes[..bytes.len().min(64)])? {
        None => read_pbf(name, bytes),
        Some(encoding) => read_xml(name, bytes, encoding),
    }
}

/// The encoding of a file starting with `head` if it is XML, `None` for PBF; an empty file and
/// UTF-32 XML are errors.
fn xml_encoding(path: &Path, head: &[u8]) -> Result<Option<XmlEncoding>, OsmError> {
    if head.is_empty() {
        return Err(OsmError::Empty {
            path: path.to_path_buf(),
            message: "the file is empty".into(),
        });
    }
    match sniff(head) {
        Sniff::Pbf => Ok(None),
        Sniff::Xml(encoding) => Ok(Some(encoding)),
        Sniff::Utf32(name) => Err(unreadable_encoding(
            path,
            format!("this is XML in {name} (UTF-32)"),
            name,
        )),
    }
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
    // A node's own position wins over one a way carries.
    for (id, at) in std::mem::take(&mut raw.way_locations) {
        raw.nodes.entry(id).or_insert(at);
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
    if let Some(first) = raw.nodes.insert(id, (lat, lon)) {
        bad.get_or_insert(twice("node", id, &node_positions(first, (lat, lon))));
        return;
    }
    if !tagged {
        raw.untagged_nodes.push(id);
    }
}

/// The message for an element id that appears twice.
fn twice(kind: &str, id: i64, detail: &str) -> String {
    format!(
        "{kind} {id} appears twice{detail}; an OSM file lists each element once (a broken merge of overlapping files? an OSM history file?)"
    )
}

/// Where a node that appears twice was, for [`twice`]: degrees to 9 decimals (0.1 mm), which
/// hides the binary noise of PBF's fixed-point coordinates.
fn node_positions(first: (f64, f64), again: (f64, f64)) -> String {
    let deg = |v: f64| {
        let s = format!("{v:.9}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    let at = |(lat, lon): (f64, f64)| format!("{}, {}", deg(lat), deg(lon));
    if first == again {
        format!(" (both times at {})", at(first))
    } else {
        format!(" (at {} and at {})", at(first), at(again))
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
                    raw.way_locations.entry(r).or_insert((lat, lon));
                }
            }
            let id = w.id();
            let way = RawWay {
                refs: w.refs().collect(),
                building,
                tagged,
            };
            if raw.ways.insert(id, way).is_some() {
                bad.get_or_insert(twice("way", id, ""));
                return;
            }
            raw.way_order.push(id);
        }
        Element::Relation(r) => {
            raw.relations_read += 1;
            if !raw.relation_ids.insert(r.id()) {
                bad.get_or_insert(twice("relation", r.id(), ""));
                return;
            }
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

/// Reads an `.osm` XML file with `quick-xml`, in UTF-8 or (decoded as it is read) UTF-16. The
/// file must be well-formed, have one `<osm>` root and nothing after it but comments, and end
/// with the closing `</osm>` tag, so that a truncated file is an error rather than a partial
/// city. Its XML declaration may name no encoding but UTF-8 or US-ASCII, unless a byte order
/// mark or UTF-16's zero bytes show what it is ([`check_declared_encoding`]).
fn read_xml(path: &Path, source: impl Read, encoding: XmlEncoding) -> Result<RawOsm, OsmError> {
    let io_err = |source| OsmError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut input = BufReader::new(source);
    match encoding {
        XmlEncoding::Utf8 { .. } => {
            xml_events(path, quick_xml::Reader::from_reader(input), encoding)
        }
        XmlEncoding::Utf16 { big_endian, bom } => {
            let mut offset = 0;
            if bom {
                input.read_exact(&mut [0u8; 2]).map_err(io_err)?;
                offset = 2;
            }
            let decoded = Utf16ToUtf8 {
                inner: input,
                big_endian,
                offset,
                pending: [0; 4],
                at: 0,
                len: 0,
            };
            xml_events(
                path,
                quick_xml::Reader::from_reader(BufReader::new(decoded)),
                encoding,
            )
        }
    }
}

/// UTF-16 (either byte order) read as UTF-8, streaming: a few bytes of state whatever the
/// file's size. A lone surrogate, or a file ending inside a character, is an
/// [`std::io::ErrorKind::InvalidData`] error naming the byte of the file.
struct Utf16ToUtf8<R> {
    inner: R,
    big_endian: bool,
    /// Offset in the file of the next byte to read.
    offset: u64,
    /// The UTF-8 bytes of the last character decoded; `pending[at..len]` are not handed out yet.
    pending: [u8; 4],
    at: usize,
    len: usize,
}

impl<R: Read> Utf16ToUtf8<R> {
    fn invalid(at: u64, what: &str) -> std::io::Error {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not valid UTF-16: {what} at byte {at}"),
        )
    }

    /// The next 16-bit unit, `None` at the end of the file.
    fn unit(&mut self) -> std::io::Result<Option<u16>> {
        let mut b = [0u8; 2];
        let mut got = 0;
        while got < 2 {
            match self.inner.read(&mut b[got..]) {
                Ok(0) => break,
                Ok(k) => got += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
        match got {
            0 => Ok(None),
            1 => Err(Self::invalid(
                self.offset,
                "the file ends in the middle of a character (an odd number of bytes)",
            )),
            _ => {
                self.offset += 2;
                Ok(Some(if self.big_endian {
                    u16::from_be_bytes(b)
                } else {
                    u16::from_le_bytes(b)
                }))
            }
        }
    }
}

impl<R: Read> Read for Utf16ToUtf8<R> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let mut n = 0;
        while n < out.len() {
            if self.at == self.len {
                let start = self.offset;
                let Some(first) = self.unit()? else { break };
                let units = if (0xD800..0xDC00).contains(&first) {
                    match self.unit()? {
                        Some(second) => [first, second],
                        None => return Err(Self::invalid(
                            start,
                            "the file ends in the middle of a character (half a surrogate pair)",
                        )),
                    }
                } else {
                    [first, 0]
                };
                let c = match char::decode_utf16(units).next() {
                    Some(Ok(c)) => c,
                    _ => return Err(Self::invalid(start, "a lone surrogate")),
                };
                self.len = c.encode_utf8(&mut self.pending).len();
                self.at = 0;
            }
            let k = (self.len - self.at).min(out.len() - n);
            out[n..n + k].copy_from_slice(&self.pending[self.at..self.at + k]);
            (self.at, n) = (self.at + k, n + k);
        }
        Ok(n)
    }
}

/// Refuses an XML declaration's encoding that could make reading the file as UTF-8 misread it.
///
/// A byte order mark, or UTF-16's zero bytes, show beyond doubt what a file is: they decide.
/// Otherwise the file's bytes are read as UTF-8, which is right for a declaration naming UTF-8
/// or US-ASCII, or a 16- or 32-bit encoding (which the first bytes, `<?xml` in ASCII, show to
/// be a leftover of a conversion such as `iconv`'s); any other encoding (ISO-8859-1,
/// windows-1252, Shift_JIS, ...) is refused, saying how to convert the file.
fn check_declared_encoding(
    path: &Path,
    encoding: XmlEncoding,
    declared: &str,
) -> Result<(), OsmError> {
    if matches!(
        encoding,
        XmlEncoding::Utf8 { bom: true } | XmlEncoding::Utf16 { .. }
    ) {
        return Ok(());
    }
    let name = declared.trim().to_ascii_lowercase();
    let readable = matches!(
        name.as_str(),
        "utf-8" | "utf8" | "us-ascii" | "ascii" | "ansi_x3.4-1968" | "iso646-us"
    ) || [
        "utf-16",
        "utf16",
        "utf-32",
        "utf32",
        "ucs-2",
        "ucs-4",
        "iso-10646-ucs",
    ]
    .iter()
    .any(|wide| name.starts_with(wide));
    if readable {
        return Ok(());
    }
    let shown: String = declared.chars().take(40).collect();
    Err(unreadable_encoding(
        path,
        format!("its XML declaration says encoding=\"{shown}\""),
        &shown,
    ))
}

/// The `<osm>` root opening (`closed`: after the root has closed).
fn xml_root(e: &BytesStart<'_>, closed: bool) -> Result<(), String> {
    let name = e.name().as_ref().chars().take(40).collect::<String>();
    if closed {
        return Err(format!(
            "<{name}> after the closing </osm> tag: an OSM XML file has one <osm> root element (two files joined together? merge OSM files with a tool such as `osmium merge`)"
        ));
    }
    if name != "osm" {
        return Err(format!(
            "the root element is <{name}>, not <osm>: not an OSM XML file"
        ));
    }
    Ok(())
}

/// Reads the XML events of an OSM file.
fn xml_events<R: std::io::BufRead>(
    path: &Path,
    mut reader: quick_xml::Reader<R>,
    encoding: XmlEncoding,
) -> Result<RawOsm, OsmError> {
    reader.config_mut().trim_text(true);
    // Positions are offsets in the UTF-8 text quick-xml reads: for UTF-16, the decoded text.
    let unit = match encoding {
        XmlEncoding::Utf8 { .. } => "",
        XmlEncoding::Utf16 { .. } => " (of its text decoded to UTF-8)",
    };
    let mut raw = RawOsm::default();
    let mut buf = Vec::new();
    let mut open = Open::None;
    let mut depth = 0usize;
    let mut saw_osm = false;
    let mut closed_osm = false;
    // Inside an Overpass API `<remark>` (it reports there a query that did not finish).
    let mut in_remark = false;
    loop {
        let pos = reader.buffer_position();
        let ev = reader.read_event_into(&mut buf).map_err(|e| match e {
            quick_xml::Error::Io(io) if io.kind() == std::io::ErrorKind::InvalidData => {
                corrupt(path, io.to_string())
            }
            quick_xml::Error::Encoding(e) => unreadable_encoding(
                path,
                format!("it is not valid UTF-8 near byte {pos} ({e}), and its XML declaration names no other encoding (is it ISO-8859-1? windows-1252?)"),
                "ISO-8859-1",
            ),
            e => corrupt(path, format!("malformed XML near byte {pos}{unit}: {e}")),
        })?;
        let at = |m: String| corrupt(path, format!("near byte {pos}{unit}: {m}"));
        let outside = || {
            at(if closed_osm {
                "text after the closing </osm> tag: an OSM XML file has nothing after its <osm> root element".into()
            } else {
                "text before the <osm> root element".into()
            })
        };
        match ev {
            Event::Decl(d) => {
                if let Some(declared) = d.encoding() {
                    let declared = declared.map_err(|e| at(format!("bad XML declaration: {e}")))?;
                    check_declared_encoding(path, encoding, &declared)?;
                }
            }
            Event::Start(e) => {
                depth += 1;
                if depth == 1 {
                    xml_root(&e, closed_osm).map_err(at)?;
                    saw_osm = true;
                } else {
                    in_remark = depth == 2 && e.name().as_ref() == "remark";
                    xml_open(&e, &mut open, &mut raw, depth).map_err(at)?;
                }
            }
            Event::Empty(e) => {
                if depth == 0 {
                    // `<osm/>`: a root with nothing in it.
                    xml_root(&e, closed_osm).map_err(at)?;
                    (saw_osm, closed_osm) = (true, true);
                } else {
                    xml_open(&e, &mut open, &mut raw, depth + 1).map_err(at)?;
                    if depth == 1 {
                        xml_close(&mut open, &mut raw).map_err(at)?;
                    }
                }
            }
            Event::End(_) => {
                if depth == 2 {
                    in_remark = false;
                    xml_close(&mut open, &mut raw).map_err(at)?;
                }
                if depth == 1 {
                    closed_osm = true;
                }
                depth = depth.saturating_sub(1);
            }
            Event::Text(t) if depth == 0 && !t.trim_ascii().is_empty() => {
                return Err(outside());
            }
            Event::Text(t) if in_remark => {
                let text = t.trim_ascii();
                if text.contains("runtime error") {
                    return Err(corrupt(
                        path,
                        format!(
                            "an incomplete Overpass API answer: its <remark> says \"{text}\"; \
                             the query did not finish, so buildings may be missing (ask for a \
                             smaller area or a longer [timeout:])"
                        ),
                    ));
                }
            }
            Event::CData(_) | Event::GeneralRef(_) if depth == 0 => return Err(outside()),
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
                if let Some(first) = raw.nodes.insert(id, (lat, lon)) {
                    return Err(twice("node", id, &node_positions(first, (lat, lon))));
                }
                Open::Node
            }
            "way" => Open::Way(num(e, "id")?, RawWay::default()),
            "relation" => {
                raw.relations_read += 1;
                let id = num(e, "id")?;
                if !raw.relation_ids.insert(id) {
                    return Err(twice("relation", id, ""));
                }
                Open::Relation(
                    RawRelation {
                        id,
                        ..RawRelation::default()
                    },
                    false,
                )
            }
            "nd" | "member" => {
                return Err(format!("<{}> outside a way or relation", name.as_ref()))
            }
            _ => Open::None,
        };
        return Ok(());
    }
    if matches!(name.as_ref(), "node" | "way" | "relation") {
        return Err(format!(
            "<{}> inside another element: OSM nodes, ways and relations are children of <osm>",
            name.as_ref()
        ));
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

fn xml_close(open: &mut Open, raw: &mut RawOsm) -> Result<(), String> {
    match std::mem::replace(open, Open::None) {
        Open::Way(id, w) => {
            if raw.ways.insert(id, w).is_some() {
                return Err(twice("way", id, ""));
            }
            raw.way_order.push(id);
        }
        Open::Relation(rel, true) => raw.multipolygons.push(rel),
        _ => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_bytes_tell_pbf_from_xml_and_its_encoding() {
        let utf16 = |big_endian, bom| Sniff::Xml(XmlEncoding::Utf16 { big_endian, bom });
        for (head, want) in [
            // PBF: the first blob header's length (big-endian, < 64 KiB), then field 1 (0A).
            (&[0, 0, 0, 0x0D, 0x0A, 9, b'O'][..], Sniff::Pbf),
            (&[0, 0, 0, 0x3C, 0x0A, 9, b'O', 0][..], Sniff::Pbf),
            (&[0, 0, 0, 0x20, 0x0A, 9, b'O', 0][..], Sniff::Pbf),
            (b"<?xml", Sniff::Xml(XmlEncoding::Utf8 { bom: false })),
            (b"\n  <osm", Sniff::Xml(XmlEncoding::Utf8 { bom: false })),
            (
                &[0xEF, 0xBB, 0xBF, b'<'][..],
                Sniff::Xml(XmlEncoding::Utf8 { bom: true }),
            ),
            (&[0xFE, 0xFF, 0, b'<'][..], utf16(true, true)),
            (&[0xFF, 0xFE, b'<', 0][..], utf16(false, true)),
            (&[0, b'<', 0, b'?'][..], utf16(true, false)),
            (&[b'<', 0, b'?', 0][..], utf16(false, false)),
            (&[b'\n', 0, b'<', 0][..], utf16(false, false)),
            (&[0, 0, 0xFE, 0xFF][..], Sniff::Utf32("UTF-32BE")),
            (&[0xFF, 0xFE, 0, 0][..], Sniff::Utf32("UTF-32LE")),
            (
                &[0, 0, 0, b'<', 0, 0, 0, b'?'][..],
                Sniff::Utf32("UTF-32BE"),
            ),
            (
                &[b'<', 0, 0, 0, b'?', 0, 0, 0][..],
                Sniff::Utf32("UTF-32LE"),
            ),
            (b"{\"type\"", Sniff::Pbf),
        ] {
            assert_eq!(sniff(head), want, "{head:?}");
        }
    }
}
