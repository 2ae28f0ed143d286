//! OpenStreetMap through the binary: `import osm` on the shipped Helsinki extract, OSM files
//! read directly by `check` and `run`, and a corrupt file.

mod common;
use common::*;

use serde_json::Value;

fn extract() -> std::path::PathBuf {
    examples().join("osm/helsinki-centre.osm.pbf")
}

#[test]
fn import_osm_merges_the_extract_into_blocks_with_attribution() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("helsinki.geojson");
    let o = ok(&[
        "import",
        "osm",
        extract().to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("232 buildings found, 218 kept, merged into 62 blocks"),
        "{stderr}"
    );
    assert!(
        stderr.contains("enclosed courtyard"),
        "unreachable courtyards are reported: {stderr}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("OpenStreetMap contributors"));
    let v: Value = json(&["check", out.to_str().unwrap(), "--json"]);
    assert_eq!(v["buildings"], 62);
    assert!(v["holes"].as_u64().unwrap() >= 100, "{v:#}");
}

#[test]
fn check_and_run_read_osm_files_directly() {
    let v = json(&["check", extract().to_str().unwrap(), "--json"]);
    assert_eq!(v["buildings"], 62);
    assert_eq!(v["frame"]["kind"], "wgs84");
    // A bbox keeps fewer blocks.
    let v = json(&[
        "check",
        extract().to_str().unwrap(),
        "--bbox",
        "24.944,60.166,24.948,60.169",
        "--json",
    ]);
    let n = v["buildings"].as_u64().unwrap();
    assert!(n > 0 && n < 62, "{n}");
    // A bbox wider than the data (the whole world) keeps it all, projected about the data.
    let whole = json(&["check", extract().to_str().unwrap(), "--json"]);
    let v = json(&[
        "check",
        extract().to_str().unwrap(),
        "--bbox",
        "-180,-90,180,90",
        "--json",
    ]);
    assert_eq!(v["buildings"], 62);
    assert_eq!(v["holes"], whole["holes"]);
    assert_eq!(v["frame"], whole["frame"]);
    assert_eq!(v["bounds"], whole["bounds"]);
    // A short flight over the real city, in its local frame about the extract's centre.
    let v = json(&[
        "run",
        "--map",
        extract().to_str().unwrap(),
        "--start",
        "-381,0",
        "--heading",
        "90",
        "--target",
        "-300,0",
        "--range",
        "15",
        "--json",
    ]);
    assert!(v["outcome"].is_string());
}

#[test]
fn a_truncated_osm_file_exits_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(extract()).unwrap();
    let cut = dir.path().join("cut.osm.pbf");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out = mavguide(&["check", cut.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cut.osm.pbf") && !stderr.contains("panicked"),
        "{stderr}"
    );
    let bad = dir.path().join("bad.osm");
    std::fs::write(&bad, "<osm><node id=\"1\" lat=\"x\"").unwrap();
    let out = mavguide(&["check", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
}

/// A small OSM XML file: two 10 m houses near 60 N 25 E, one with a name beyond ASCII.
fn houses_xml() -> String {
    let mut body = String::new();
    for (w, east) in [(1, 0.0), (2, 30.0)] {
        let (lat, lon) = (60.0, 25.0 + east / 55_800.0);
        let (dlat, dlon) = (10.0 / 111_412.0, 10.0 / 55_800.0);
        let corners = [
            (lat, lon),
            (lat, lon + dlon),
            (lat + dlat, lon + dlon),
            (lat + dlat, lon),
        ];
        for (k, (la, lo)) in corners.iter().enumerate() {
            body += &format!(
                "  <node id=\"{}\" lat=\"{la:.7}\" lon=\"{lo:.7}\"/>\n",
                w * 10 + k + 1
            );
        }
        body += &format!("  <way id=\"{w}\">\n");
        for k in [1, 2, 3, 4, 1] {
            body += &format!("    <nd ref=\"{}\"/>\n", w * 10 + k);
        }
        body += "    <tag k=\"building\" v=\"yes\"/>\n    <tag k=\"name\" v=\"Talo 🏠 ä\"/>\n  </way>\n";
    }
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<osm version=\"0.6\">\n{body}</osm>\n")
}

fn utf16le_with_bom(text: &str) -> Vec<u8> {
    std::iter::once(0xFEFF_u16)
        .chain(text.encode_utf16())
        .flat_map(u16::to_le_bytes)
        .collect()
}

/// Runs `import osm FILE -o OUT`, expecting exit 2; returns stderr, and checks that `OUT` was
/// not written.
fn import_fails_with_2(file: &std::path::Path, dir: &std::path::Path) -> String {
    let out = dir.join("out.geojson");
    let o = mavguide(&[
        "import",
        "osm",
        file.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        stderr.contains(&file.display().to_string()),
        "names the file: {stderr}"
    );
    assert!(!out.exists());
    stderr
}

#[test]
fn import_osm_reads_utf16_xml_as_its_utf8_twin() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let text = houses_xml();
    let utf8 = a.path().join("houses.osm");
    std::fs::write(&utf8, &text).unwrap();
    let utf16 = b.path().join("houses.osm");
    std::fs::write(&utf16, utf16le_with_bom(&text.replace("UTF-8", "UTF-16"))).unwrap();
    let mut maps = Vec::new();
    for input in [&utf8, &utf16] {
        let out = input.with_extension("geojson");
        let o = ok(&[
            "import",
            "osm",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(stderr.contains("2 buildings found, 2 kept"), "{stderr}");
        maps.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(maps[0], maps[1], "the same map, byte for byte");
}

#[test]
fn osm_xml_in_an_encoding_it_cannot_read_exits_2_saying_how_to_convert() {
    let dir = tempfile::tempdir().unwrap();
    let text = houses_xml();
    let utf32 = dir.path().join("wide.osm");
    let bytes: Vec<u8> = text
        .chars()
        .flat_map(|c| u32::from(c).to_le_bytes())
        .collect();
    std::fs::write(&utf32, bytes).unwrap();
    let e = import_fails_with_2(&utf32, dir.path());
    assert!(
        e.contains("this is XML in UTF-32LE (UTF-32)")
            && e.contains("`iconv -f UTF-32LE -t UTF-8 wide.osm > wide-utf8.osm`"),
        "{e}"
    );
    let latin = dir.path().join("latin.osm");
    std::fs::write(&latin, text.replace("UTF-8", "ISO-8859-1")).unwrap();
    let e = import_fails_with_2(&latin, dir.path());
    assert!(
        e.contains("its XML declaration says encoding=\"ISO-8859-1\"") && e.contains("iconv"),
        "{e}"
    );
    // `check` reads OSM files too, with the same rules.
    let out = mavguide(&["check", latin.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn a_repeated_osm_id_or_a_second_osm_root_exits_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let text = houses_xml();
    let repeated = dir.path().join("repeated.osm");
    let node = text.lines().find(|l| l.contains("id=\"12\"")).unwrap();
    std::fs::write(
        &repeated,
        text.replace("</osm>", &format!("{node}\n</osm>")),
    )
    .unwrap();
    let e = import_fails_with_2(&repeated, dir.path());
    assert!(
        e.contains("node 12 appears twice (both times at 60, 25.0001792)"),
        "{e}"
    );
    let way = dir.path().join("way.osm");
    std::fs::write(&way, text.replace("<way id=\"2\">", "<way id=\"1\">")).unwrap();
    let e = import_fails_with_2(&way, dir.path());
    assert!(e.contains("way 1 appears twice"), "{e}");
    let joined = dir.path().join("joined.osm");
    std::fs::write(&joined, format!("{text}{text}")).unwrap();
    let e = import_fails_with_2(&joined, dir.path());
    assert!(e.contains("after the closing </osm> tag"), "{e}");
}
