//! Building footprints from raw OSM elements: closed `building=*` ways and multipolygon
//! relations, with rings assembled from member ways that share end nodes.

use std::collections::HashSet;

use crate::parse::{RawOsm, RawRelation};

/// A building as found in the file, in degrees (lat, lon); rings closed (last = first).
#[derive(Clone, Debug)]
pub(crate) struct Footprint {
    /// `way 123` or `relation 456`.
    pub source: String,
    /// Outer rings (one for a way, one or more for a relation).
    pub outers: Vec<Vec<(f64, f64)>>,
    /// Inner rings (holes) of a relation, not yet assigned to an outer.
    pub inners: Vec<Vec<(f64, f64)>>,
}

/// What was found: the footprints that could be assembled and how many buildings the file has
/// (assembled or not).
pub(crate) struct Found {
    pub footprints: Vec<Footprint>,
    pub buildings_found: usize,
}

/// Node positions of `refs`, or an error naming the missing nodes.
fn locate(raw: &RawOsm, refs: &[i64]) -> Result<Vec<(f64, f64)>, String> {
    let mut out = Vec::with_capacity(refs.len());
    let mut missing = Vec::new();
    for r in refs {
        match raw.nodes.get(r) {
            Some(&p) => out.push(p),
            None => missing.push(*r),
        }
    }
    if missing.is_empty() {
        Ok(out)
    } else {
        Err(format!(
            "{} of its {} node refs are not in the file (first: node {})",
            missing.len(),
            refs.len(),
            missing[0]
        ))
    }
}

/// Joins way node lists into closed rings (ways may run either way round); `Err` names a way
/// left dangling.
fn join_rings(mut parts: Vec<(i64, Vec<i64>)>) -> Result<Vec<Vec<i64>>, String> {
    let mut rings = Vec::new();
    parts.retain(|(_, r)| !r.is_empty());
    while let Some((way, mut ring)) = parts.first().cloned() {
        parts.remove(0);
        while ring.len() < 2 || ring.first() != ring.last() {
            let end = *ring.last().expect("non-empty");
            let next = parts
                .iter()
                .position(|(_, r)| r[0] == end || r[r.len() - 1] == end);
            match next {
                Some(k) => {
                    let (_, mut r) = parts.remove(k);
                    if r[0] != end {
                        r.reverse();
                    }
                    ring.extend_from_slice(&r[1..]);
                }
                None => {
                    return Err(format!(
                        "ring not closed: the chain through way {way} ends at node {end} and no other member way continues it"
                    ))
                }
            }
        }
        if ring.len() < 4 {
            return Err(format!(
                "degenerate ring through way {way} ({} nodes)",
                ring.len()
            ));
        }
        rings.push(ring);
    }
    Ok(rings)
}

/// Assembles a multipolygon relation that is a building, or says why not.
fn relation_footprint(raw: &RawOsm, rel: &RawRelation) -> Result<Footprint, String> {
    let mut outer = Vec::new();
    let mut inner = Vec::new();
    // A way listed again in the same role is the same ring: taken once (a crafted relation
    // listing one way 10^5 times would otherwise copy it 10^5 times).
    let mut seen: HashSet<(i64, bool)> = HashSet::new();
    for m in &rel.members {
        if !seen.insert((m.way, m.inner)) {
            continue;
        }
        let w = raw
            .ways
            .get(&m.way)
            .ok_or_else(|| format!("member way {} is not in the file", m.way))?;
        let part = (m.way, w.refs.clone());
        if m.inner {
            inner.push(part);
        } else {
            outer.push(part);
        }
    }
    if outer.is_empty() {
        return Err("no outer member ways".into());
    }
    let to_coords = |rings: Vec<Vec<i64>>| -> Result<Vec<Vec<(f64, f64)>>, String> {
        rings.iter().map(|r| locate(raw, r)).collect()
    };
    Ok(Footprint {
        source: format!("relation {}", rel.id),
        outers: to_coords(join_rings(outer)?)?,
        inners: to_coords(join_rings(inner)?)?,
    })
}

fn relation_is_building(raw: &RawOsm, rel: &RawRelation) -> bool {
    rel.building
        || rel
            .members
            .iter()
            .any(|m| !m.inner && raw.ways.get(&m.way).is_some_and(|w| w.building))
}

/// Finds every building; broken ones go to `skipped` with their OSM ids.
pub(crate) fn find_buildings(raw: &RawOsm, skipped: &mut Vec<String>) -> Found {
    let mut footprints = Vec::new();
    let mut found = 0;
    // Ways that are outer members of an assembled building relation are not buildings of
    // their own (old-style tagging puts building=* on both).
    let mut used_as_outer: HashSet<i64> = HashSet::new();
    let mut rel_prints = Vec::new();
    for rel in &raw.multipolygons {
        if !relation_is_building(raw, rel) {
            continue;
        }
        found += 1;
        match relation_footprint(raw, rel) {
            Ok(fp) => {
                used_as_outer.extend(rel.members.iter().filter(|m| !m.inner).map(|m| m.way));
                rel_prints.push(fp);
            }
            Err(why) => skipped.push(format!("relation {}: {why}", rel.id)),
        }
    }
    for id in &raw.way_order {
        let w = &raw.ways[id];
        if !w.building || used_as_outer.contains(id) {
            continue;
        }
        found += 1;
        if w.refs.len() < 2 || w.refs.first() != w.refs.last() {
            skipped.push(format!(
                "way {id}: building way is not closed ({} node refs)",
                w.refs.len()
            ));
            continue;
        }
        if w.refs.len() < 4 {
            skipped.push(format!(
                "way {id}: degenerate building ring ({} node refs)",
                w.refs.len()
            ));
            continue;
        }
        match locate(raw, &w.refs) {
            Ok(ring) => footprints.push(Footprint {
                source: format!("way {id}"),
                outers: vec![ring],
                inners: Vec::new(),
            }),
            Err(why) => skipped.push(format!("way {id}: {why}")),
        }
    }
    footprints.extend(rel_prints);
    Found {
        footprints,
        buildings_found: found,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_join_from_ways_in_any_direction() {
        let parts = vec![(1, vec![1, 2, 3]), (2, vec![5, 4, 3]), (3, vec![1, 6, 5])];
        let rings = join_rings(parts).unwrap();
        assert_eq!(rings, vec![vec![1, 2, 3, 4, 5, 6, 1]]);
    }

    #[test]
    fn a_dangling_way_is_an_error_naming_it() {
        let err = join_rings(vec![(7, vec![1, 2, 3]), (8, vec![3, 4])]).unwrap_err();
        assert!(err.contains("way 7") && err.contains("node 4"), "{err}");
    }
}
