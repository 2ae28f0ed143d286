//! `.osm.pbf` files that read without a decoding error but must not be taken at face value:
//! cut at a block boundary (truncated), with impossible node positions, or across the
//! antimeridian. Small PBF files are written here by a minimal encoder (raw, uncompressed
//! blobs; plain `Node`s), and the shipped Helsinki extract is cut at its blob boundaries.

use std::path::{Path, PathBuf};

use mavguide_core::Vec2;
use mavguide_osm::{read_osm, OsmCity, OsmError, OsmOptions};

/// A flat projection (metres per degree at 60 N) is enough here.
fn flat(lat: f64, lon: f64, lat0: f64, lon0: f64) -> Vec2 {
    Vec2::new((lon - lon0) * 55_800.0, (lat - lat0) * 111_412.0)
}

fn read(path: &Path, opts: &OsmOptions) -> Result<OsmCity, OsmError> {
    read_osm(path, opts, &flat)
}

fn allow() -> OsmOptions {
    OsmOptions {
        allow_truncated: true,
        ..OsmOptions::default()
    }
}

// --- A minimal protobuf / OSM PBF writer -----------------------------------------------------

fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn zigzag(v: i64) -> u64 {
    ((v << 1) ^ (v >> 63)) as u64
}

fn field_varint(out: &mut Vec<u8>, field: u32, v: u64) {
    varint(out, u64::from(field) << 3);
    varint(out, v);
}

fn field_bytes(out: &mut Vec<u8>, field: u32, bytes: &[u8]) {
    varint(out, (u64::from(field) << 3) | 2);
    varint(out, bytes.len() as u64);
    out.extend_from_slice(bytes);
}

fn packed(values: impl IntoIterator<Item = u64>) -> Vec<u8> {
    let mut out = Vec::new();
    for v in values {
        varint(&mut out, v);
    }
    out
}

/// Delta-coded, zigzagged.
fn packed_delta(values: &[i64]) -> Vec<u8> {
    let mut last = 0;
    packed(values.iter().map(|&v| {
        let d = v - last;
        last = v;
        zigzag(d)
    }))
}

type Tags = Vec<(&'static str, &'static str)>;
/// (id, lat, lon, tags).
type Node = (i64, f64, f64, Tags);
/// (id, node refs, tags).
type Way = (i64, Vec<i64>, Tags);
/// (id, members as (type: 0 node, 1 way, 2 relation; id; role), tags).
type Relation = (i64, Vec<(u64, i64, &'static str)>, Tags);

/// A way carrying its nodes' positions ("locations on ways", as `osmium add-locations-to-ways`
/// writes): (id, (node ref, lat, lon)..., tags).
type LocatedWay = (i64, Vec<(i64, f64, f64)>, Tags);

/// One block's elements.
#[derive(Default)]
struct Block {
    nodes: Vec<Node>,
    ways: Vec<Way>,
    located_ways: Vec<LocatedWay>,
    relations: Vec<Relation>,
}

struct Strings(Vec<String>);
impl Strings {
    fn id(&mut self, s: &str) -> u64 {
        match self.0.iter().position(|x| x == s) {
            Some(i) => i as u64,
            None => {
                self.0.push(s.to_string());
                self.0.len() as u64 - 1
            }
        }
    }
}

impl Block {
    fn encode(&self) -> Vec<u8> {
        let mut st = Strings(vec![String::new()]);
        let mut group = Vec::new();
        let tags = |st: &mut Strings, msg: &mut Vec<u8>, tags: &[(&str, &str)]| {
            if !tags.is_empty() {
                let keys: Vec<u64> = tags.iter().map(|(k, _)| st.id(k)).collect();
                let vals: Vec<u64> = tags.iter().map(|(_, v)| st.id(v)).collect();
                field_bytes(msg, 2, &packed(keys));
                field_bytes(msg, 3, &packed(vals));
            }
        };
        for (id, lat, lon, t) in &self.nodes {
            let mut m = Vec::new();
            field_varint(&mut m, 1, zigzag(*id));
            tags(&mut st, &mut m, t);
            // Granularity 100 nanodegrees: 1e-7 degree units.
            field_varint(&mut m, 8, zigzag((lat * 1e7).round() as i64));
            field_varint(&mut m, 9, zigzag((lon * 1e7).round() as i64));
            field_bytes(&mut group, 1, &m);
        }
        for (id, refs, t) in &self.ways {
            let mut m = Vec::new();
            field_varint(&mut m, 1, *id as u64);
            tags(&mut st, &mut m, t);
            field_bytes(&mut m, 8, &packed_delta(refs));
            field_bytes(&mut group, 3, &m);
        }
        for (id, located, t) in &self.located_ways {
            let mut m = Vec::new();
            field_varint(&mut m, 1, *id as u64);
            tags(&mut st, &mut m, t);
            let units = |f: fn(&(i64, f64, f64)) -> f64| -> Vec<i64> {
                located
                    .iter()
                    .map(|n| (f(n) * 1e7).round() as i64)
                    .collect()
            };
            let refs: Vec<i64> = located.iter().map(|n| n.0).collect();
            field_bytes(&mut m, 8, &packed_delta(&refs));
            field_bytes(&mut m, 9, &packed_delta(&units(|n| n.1)));
            field_bytes(&mut m, 10, &packed_delta(&units(|n| n.2)));
            field_bytes(&mut group, 3, &m);
        }
        for (id, members, t) in &self.relations {
            let mut m = Vec::new();
            field_varint(&mut m, 1, *id as u64);
            tags(&mut st, &mut m, t);
            let roles: Vec<u64> = members.iter().map(|(_, _, r)| st.id(r)).collect();
            let ids: Vec<i64> = members.iter().map(|&(_, id, _)| id).collect();
            field_bytes(&mut m, 8, &packed(roles));
            field_bytes(&mut m, 9, &packed_delta(&ids));
            field_bytes(&mut m, 10, &packed(members.iter().map(|&(k, _, _)| k)));
            field_bytes(&mut group, 4, &m);
        }
        let mut table = Vec::new();
        for s in &st.0 {
            field_bytes(&mut table, 1, s.as_bytes());
        }
        let mut block = Vec::new();
        field_bytes(&mut block, 1, &table);
        field_bytes(&mut block, 2, &group);
        block
    }
}

/// A file blob: BlobHeader length, BlobHeader, Blob (raw).
fn blob(kind: &str, data: &[u8]) -> Vec<u8> {
    let mut b = Vec::new();
    field_bytes(&mut b, 1, data);
    field_varint(&mut b, 2, data.len() as u64);
    let mut h = Vec::new();
    field_bytes(&mut h, 1, kind.as_bytes());
    field_varint(&mut h, 3, b.len() as u64);
    let mut out = (h.len() as u32).to_be_bytes().to_vec();
    out.extend(h);
    out.extend(b);
    out
}

/// A PBF file of these blocks, with an `OSMHeader` first.
fn pbf(blocks: &[Block]) -> Vec<u8> {
    let mut header = Vec::new();
    field_bytes(&mut header, 4, b"OsmSchema-V0.6");
    let mut out = blob("OSMHeader", &header);
    for b in blocks {
        out.extend(blob("OSMData", &b.encode()));
    }
    out
}

const B: &[(&str, &str)] = &[("building", "yes")];

/// Nodes of a 10 m square near (60 N, 25 E), ids `base + 1..=4`, `east` metres east.
fn square_nodes(base: i64, east: f64) -> Vec<Node> {
    let (lat, lon) = (60.0, 25.0 + east / 55_800.0);
    let (dlat, dlon) = (10.0 / 111_412.0, 10.0 / 55_800.0);
    vec![
        (base + 1, lat, lon, vec![]),
        (base + 2, lat, lon + dlon, vec![]),
        (base + 3, lat + dlat, lon + dlon, vec![]),
        (base + 4, lat + dlat, lon, vec![]),
    ]
}

fn ring(base: i64) -> Vec<i64> {
    vec![base + 1, base + 2, base + 3, base + 4, base + 1]
}

/// A town in the order OSM tools write it, one block per stage: nodes; the ways of houses 1-3;
/// the ways of houses 4-6; a multipolygon (its outer ring an untagged way of block 3, its
/// courtyard one too); then a relation that is no building (a route using house 1's way).
fn town() -> Vec<Block> {
    let mut nodes = Vec::new();
    for k in 0..8 {
        nodes.extend(square_nodes(k * 10, k as f64 * 30.0));
    }
    // A tagged POI node that no way uses: not an orphan.
    nodes.push((900, 60.001, 25.001, vec![("amenity", "bench")]));
    let ways1 = (0..3)
        .map(|k| (100 + k, ring(k * 10), B.to_vec()))
        .collect();
    let ways2 = (3..6)
        .map(|k| (100 + k, ring(k * 10), B.to_vec()))
        .collect();
    let mut ways2: Vec<_> = ways2;
    ways2.push((106, ring(60), vec![]));
    ways2.push((107, ring(70), vec![]));
    vec![
        Block {
            nodes,
            ..Block::default()
        },
        Block {
            ways: ways1,
            ..Block::default()
        },
        Block {
            ways: ways2,
            ..Block::default()
        },
        Block {
            relations: vec![(
                200,
                vec![(1, 106, "outer")],
                vec![("type", "multipolygon"), ("building", "yes")],
            )],
            ..Block::default()
        },
        Block {
            relations: vec![(
                201,
                vec![(1, 107, "outer")],
                vec![("type", "multipolygon"), ("building", "yes")],
            )],
            ..Block::default()
        },
    ]
}

fn write(dir: &tempfile::TempDir, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn the_small_writer_makes_files_that_read_in_full() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(&dir, "town.osm.pbf", &pbf(&town()));
    let city = read(&path, &OsmOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let r = &city.report;
    assert_eq!((r.ways_read, r.relations_read), (8, 2));
    assert_eq!((r.buildings_found, r.buildings_kept), (8, 8));
    assert_eq!(r.truncated, None);
    assert!(r.skipped.is_empty(), "{:?}", r.skipped);
}

#[test]
fn a_pbf_cut_at_a_block_boundary_is_an_error_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let blocks = town();
    // (blocks kept, words of the evidence)
    for (kept, words) in [
        (0, "no OSM data after its header"),
        (1, "has 33 nodes but no ways and no relations"),
        (
            2,
            "20 of its 32 nodes without tags are used by no way or relation (first: node 31)",
        ),
        (
            3,
            "2 of its 2 ways without tags are used by no relation (first: way 106)",
        ),
        (
            4,
            "1 of its 2 ways without tags are used by no relation (first: way 107)",
        ),
    ] {
        let name = format!("town-{kept}.osm.pbf");
        let path = write(&dir, &name, &pbf(&blocks[..kept]));
        let err = read(&path, &OsmOptions::default()).unwrap_err();
        assert!(matches!(err, OsmError::Truncated { .. }), "{kept}: {err}");
        let msg = err.to_string();
        assert!(
            msg.starts_with(&format!("{}: the file looks truncated: ", path.display())),
            "{msg}"
        );
        assert!(msg.contains(words), "{kept}: {msg}");
        assert!(msg.contains("--allow-truncated"), "{msg}");
        assert_eq!(err.problem(), msg[path.display().to_string().len() + 2..]);
        // Asked to, it reads what is there (when that has buildings), keeping the evidence.
        match read(&path, &allow()) {
            Ok(city) => {
                assert!(kept >= 2, "{kept}");
                assert!(city.report.truncated.as_deref().unwrap().contains(words));
                assert!(city.report.buildings_kept < 8);
            }
            Err(e) => {
                assert!(kept < 2, "{kept}: {e}");
                assert!(matches!(e, OsmError::Empty { .. }), "{e}");
            }
        }
    }
}

#[test]
fn missing_nodes_and_members_and_rare_orphans_are_no_evidence_of_a_cut() {
    let dir = tempfile::tempdir().unwrap();
    let mut blocks = town();
    // An extract cut by area: a house whose far nodes are not in the file, a relation whose
    // member way is not, and one orphan untagged way among many that are used.
    blocks[2]
        .ways
        .push((108, vec![1, 2, 9991, 9992, 1], B.to_vec()));
    blocks[4].relations.push((
        202,
        vec![(1, 9999, "outer")],
        vec![("type", "multipolygon"), ("building", "yes")],
    ));
    let path = write(&dir, "extract.osm.pbf", &pbf(&blocks));
    let city = read(&path, &OsmOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(city.report.truncated, None);
    assert_eq!(city.report.skipped.len(), 2, "{:?}", city.report.skipped);

    // 1 orphan among 103 untagged ways is within the 1% that real data has...
    let mut blocks = town();
    let mut nodes = Vec::new();
    let mut members = Vec::new();
    for k in 0..101 {
        let base = 1000 + 10 * k;
        nodes.extend(square_nodes(base, 300.0 + 30.0 * k as f64));
        blocks[2].ways.push((1000 + k, ring(base), vec![]));
        if k > 0 {
            members.push((1, 1000 + k, "outer"));
        }
    }
    blocks[0].nodes.extend(nodes);
    blocks[4].relations.push((
        203,
        members,
        vec![("type", "multipolygon"), ("building", "yes")],
    ));
    let path = write(&dir, "orphan.osm.pbf", &pbf(&blocks));
    let city = read(&path, &OsmOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(city.report.truncated, None);
    // ... 2 are not.
    blocks[4].relations[1].1.pop();
    let path = write(&dir, "orphans.osm.pbf", &pbf(&blocks));
    let err = read(&path, &OsmOptions::default()).unwrap_err();
    assert!(
        err.to_string()
            .contains("2 of its 103 ways without tags are used by no relation"),
        "{err}"
    );
}

/// (offset, length) of each blob of a PBF file.
fn blobs(bytes: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        let hlen = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let header = &bytes[at + 4..at + 4 + hlen];
        // BlobHeader: find field 3 (datasize, varint).
        let (mut i, mut datasize) = (0, 0usize);
        while i < header.len() {
            let key = header[i];
            i += 1;
            let read_varint = |i: &mut usize| {
                let (mut v, mut shift) = (0usize, 0);
                loop {
                    let b = header[*i];
                    *i += 1;
                    v |= ((b & 0x7f) as usize) << shift;
                    shift += 7;
                    if b < 0x80 {
                        return v;
                    }
                }
            };
            match key & 7 {
                0 => {
                    let v = read_varint(&mut i);
                    if key >> 3 == 3 {
                        datasize = v;
                    }
                }
                2 => {
                    let n = read_varint(&mut i);
                    i += n;
                }
                _ => panic!("unexpected wire type in BlobHeader"),
            }
        }
        let len = 4 + hlen + datasize;
        out.push((at, len));
        at += len;
    }
    out
}

#[test]
fn the_helsinki_extract_loads_but_cut_at_any_blob_boundary_it_is_refused() {
    let sample =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/osm/helsinki-centre.osm.pbf");
    let bytes = std::fs::read(&sample).unwrap();
    // Its 14 buildings with missing nodes (cut by area from a bigger extract) are no evidence.
    let city = read(&sample, &OsmOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(city.report.truncated, None);
    assert_eq!(city.report.skipped.len(), 14);
    // Header, nodes, ways, relations.
    let parts = blobs(&bytes);
    assert_eq!(parts.len(), 4, "{parts:?}");
    assert_eq!(parts.last().map(|&(a, n)| a + n), Some(bytes.len()));
    let dir = tempfile::tempdir().unwrap();
    for &(end, _) in &parts[1..] {
        let name = format!("helsinki-{end}.osm.pbf");
        let path = write(&dir, &name, &bytes[..end]);
        let err = read(&path, &OsmOptions::default()).unwrap_err();
        assert!(matches!(err, OsmError::Truncated { .. }), "{end}: {err}");
        assert!(err.to_string().contains(&name), "{err}");
    }
    // Without its relations it would be a smaller city: refused, or read when asked to.
    let (cut, _) = parts[3];
    let path = write(&dir, "no-relations.osm.pbf", &bytes[..cut]);
    let err = read(&path, &OsmOptions::default()).unwrap_err();
    assert!(
        err.to_string().contains("84 of its 84 ways without tags"),
        "{err}"
    );
    let city = read(&path, &allow()).unwrap();
    assert!(city.report.truncated.is_some());
    assert!(city.report.buildings_kept < 218);
}

#[test]
fn impossible_node_positions_in_a_pbf_are_errors_naming_the_node() {
    let dir = tempfile::tempdir().unwrap();
    for (lat, lon) in [(90.5, 25.0), (-91.0, 25.0), (60.0, 180.5), (60.0, -200.0)] {
        let mut blocks = town();
        blocks[0].nodes[5].1 = lat;
        blocks[0].nodes[5].2 = lon;
        let path = write(&dir, "bad-node.osm.pbf", &pbf(&blocks));
        let err = read(&path, &allow()).unwrap_err();
        assert!(matches!(err, OsmError::Corrupt { .. }), "{err}");
        let msg = err.to_string();
        assert!(
            msg.contains("bad-node.osm.pbf") && msg.contains("node 12"),
            "{msg}"
        );
        assert!(msg.contains("impossible position"), "{msg}");
    }
}

#[test]
fn an_element_id_appearing_twice_in_a_pbf_is_an_error_naming_the_id() {
    let dir = tempfile::tempdir().unwrap();
    type Edit = fn(&mut Vec<Block>);
    let cases: [(&str, Edit, &str); 5] = [
        (
            "same-node",
            |b| {
                let again = b[0].nodes[5].clone();
                b[0].nodes.push(again);
            },
            "node 12 appears twice (both times at 60, 25.0007168)",
        ),
        (
            "moved-node-next-block",
            |b| {
                let mut again = b[0].nodes[5].clone();
                again.1 += 0.001;
                b.insert(
                    1,
                    Block {
                        nodes: vec![again],
                        ..Block::default()
                    },
                );
            },
            "node 12 appears twice (at 60, 25.0007168 and at 60.001, 25.0007168)",
        ),
        (
            "way",
            |b| b[2].ways.push((101, ring(0), B.to_vec())),
            "way 101 appears twice",
        ),
        (
            "relation",
            |b| {
                let again = b[3].relations[0].clone();
                b[4].relations.push(again);
            },
            "relation 200 appears twice",
        ),
        (
            "other-relation",
            |b| {
                b[4].relations
                    .push((300, vec![(1, 100, "")], vec![("type", "route")]));
                b[4].relations
                    .push((300, vec![(1, 101, "")], vec![("type", "route")]));
            },
            "relation 300 appears twice",
        ),
    ];
    for (name, edit, words) in cases {
        let mut blocks = town();
        edit(&mut blocks);
        let file = format!("{name}.osm.pbf");
        let path = write(&dir, &file, &pbf(&blocks));
        let err = read(&path, &allow()).unwrap_err();
        assert!(matches!(err, OsmError::Corrupt { .. }), "{name}: {err}");
        let msg = err.to_string();
        assert!(msg.starts_with(&path.display().to_string()), "{msg}");
        assert!(msg.contains(words), "{name}: {msg}");
        assert!(msg.contains("an OSM file lists each element once"), "{msg}");
    }
}

#[test]
fn positions_carried_by_ways_are_no_second_appearance_of_their_nodes() {
    let dir = tempfile::tempdir().unwrap();
    // Two houses whose ways carry their nodes' positions; house 2's nodes also come as nodes,
    // after the ways (an unsorted file): no node appears twice.
    let located = |base: i64, east: f64| -> LocatedWay {
        let nodes = square_nodes(base, east);
        let mut located: Vec<(i64, f64, f64)> = nodes.iter().map(|n| (n.0, n.1, n.2)).collect();
        located.push(located[0]);
        (100 + base, located, B.to_vec())
    };
    let blocks = vec![
        Block {
            located_ways: vec![located(0, 0.0), located(10, 30.0)],
            ..Block::default()
        },
        Block {
            nodes: square_nodes(10, 30.0),
            ..Block::default()
        },
    ];
    let path = write(&dir, "located.osm.pbf", &pbf(&blocks));
    let city = read(&path, &allow()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(city.report.buildings_kept, 2, "{:?}", city.report.skipped);
    // But a node given twice as a node still is.
    let mut blocks = blocks;
    blocks.push(Block {
        nodes: square_nodes(10, 30.0)[..1].to_vec(),
        ..Block::default()
    });
    let path = write(&dir, "twice.osm.pbf", &pbf(&blocks));
    let err = read(&path, &allow()).unwrap_err();
    assert!(err.to_string().contains("node 11 appears twice"), "{err}");
}
