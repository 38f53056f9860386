//! The package layout the README's first command relies on: every `examples/NAME.rs` is an
//! `[[example]]` of the gallery package (examples/Cargo.toml), which has no dev-dependencies, so
//! `cargo run --release --example NAME` compiles only what the gallery uses.

use std::path::Path;

fn gallery_manifest() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/Cargo.toml");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The `path = "..."` of each `[[example]]` table, in order.
fn declared_example_paths(manifest: &str) -> Vec<String> {
    let mut paths = Vec::new();
    let mut in_example = false;
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            in_example = line == "[[example]]";
        } else if let Some(value) = line.strip_prefix("path").map(str::trim_start) {
            if in_example {
                if let Some(value) = value.strip_prefix('=') {
                    paths.push(value.trim().trim_matches('"').to_string());
                }
            }
        }
    }
    paths
}

#[test]
fn every_example_file_is_declared_in_the_gallery_manifest() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .expect("examples/")
        .filter_map(|entry| entry.ok()?.file_name().into_string().ok())
        .filter(|name| name.ends_with(".rs"))
        .collect();
    files.sort();
    let mut declared = declared_example_paths(&gallery_manifest());
    declared.sort();
    assert!(files.len() >= 9, "expected the gallery's files, found {files:?}");
    assert_eq!(
        files, declared,
        "every examples/NAME.rs needs an [[example]] entry (name = \"NAME\", path = \"NAME.rs\") in \
         examples/Cargo.toml, and every entry a file"
    );
}

#[test]
fn the_gallery_has_no_dev_dependencies() {
    // Any dev-dependency would be compiled for every example, which is what the split avoids.
    let manifest = gallery_manifest();
    assert!(!manifest.lines().any(|l| l.trim().starts_with("[dev-dependencies")), "move it to the root Cargo.toml");
}

#[test]
fn the_manifest_parser_reads_example_tables_only() {
    let manifest = "[lib]\npath = \"../src/lib.rs\"\n[[example]]\nname = \"a\"\npath = \"a.rs\"\n[dependencies]\n";
    assert_eq!(declared_example_paths(manifest), ["a.rs"]);
}
