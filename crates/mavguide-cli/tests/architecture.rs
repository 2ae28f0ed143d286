//! ARCHITECTURE.md stays true: every path it names exists.

use std::path::PathBuf;

#[test]
fn every_path_named_in_architecture_md_exists() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap();
    let mut named = 0;
    for piece in text.split('`') {
        let looks_like_path =
            (piece.starts_with("crates/") || piece.starts_with("docs/")) && !piece.contains(' ');
        if looks_like_path {
            named += 1;
            assert!(
                root.join(piece).exists(),
                "ARCHITECTURE.md names {piece}, which does not exist"
            );
        }
    }
    assert!(
        named >= 8,
        "expected the code map to name the crates, found {named} paths"
    );
}

/// Each crate depends only on the mavguide crates its row of the code map allows, so the data
/// keeps flowing one way.
#[test]
fn crate_dependencies_follow_the_code_map() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap();
    let mut checked = 0;
    for line in text.lines().filter(|l| l.starts_with("| `crates/")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let krate = cells[1].trim_matches('`').trim_start_matches("crates/");
        let allowed = cells[cells.len() - 2];
        if allowed.contains("everything above") {
            continue;
        }
        let allowed: Vec<String> = allowed
            .split(',')
            .map(|t| t.split_whitespace().next().unwrap_or("").trim_matches('`'))
            .map(|t| format!("mavguide-{t}"))
            .collect();
        let manifest =
            std::fs::read_to_string(root.join("crates").join(krate).join("Cargo.toml")).unwrap();
        let deps = manifest
            .split("\n[")
            .find(|s| s.starts_with("dependencies]"))
            .unwrap_or("");
        for dep in deps.lines().filter_map(|l| l.split(['.', ' ', '=']).next()) {
            if dep.starts_with("mavguide-") {
                assert!(
                    allowed.iter().any(|a| a == dep),
                    "{krate} depends on {dep}, which ARCHITECTURE.md does not allow ({allowed:?})"
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 10, "checked only {checked} dependencies");
}
