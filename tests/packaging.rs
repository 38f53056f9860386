//! The package layout the README's first command relies on: every `examples/NAME.rs` is an
//! `[[example]]` of the gallery package (examples/Cargo.toml), which has no dev-dependencies, so
//! `cargo run --release --example NAME` compiles only what the gallery uses. What an example runs
//! is the library module `pi_control::gallery::NAME` (src/gallery/NAME.rs), which the tests call:
//! no file includes another by `#[path]`.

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

/// The `.rs` files directly in `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|entry| Some(entry.ok()?.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    files.sort();
    files
}

/// The lines of `source` that include a module from another file by `#[path = ...]`.
fn path_includes(source: &str) -> Vec<&str> {
    source.lines().filter(|l| l.trim_start().starts_with("#[path")).collect()
}

#[test]
fn every_example_runs_its_gallery_module() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for example in rust_files(&root.join("examples")) {
        let name = example.file_stem().unwrap().to_str().unwrap();
        let module = root.join("src/gallery").join(format!("{name}.rs"));
        assert!(module.is_file(), "examples/{name}.rs: what it runs belongs in src/gallery/{name}.rs");
        let source = std::fs::read_to_string(&example).unwrap();
        assert!(
            source.contains(&format!("pi_control::gallery::{name}::")),
            "examples/{name}.rs should print and plot what pi_control::gallery::{name} runs"
        );
    }
}

#[test]
fn no_file_includes_another_by_path() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for dir in ["examples", "tests", "benches", "src", "src/gallery"] {
        for file in rust_files(&root.join(dir)) {
            let source = std::fs::read_to_string(&file).unwrap();
            assert!(path_includes(&source).is_empty(), "{}: {:?}", file.display(), path_includes(&source));
        }
    }
}

#[test]
fn the_path_include_scan_finds_one() {
    let source = "//! doc\n#[allow(dead_code)]\n  #[path = \"../examples/m1.rs\"]\nmod m1;\n";
    assert_eq!(path_includes(source), ["  #[path = \"../examples/m1.rs\"]"]);
    assert!(path_includes("use pi_control::gallery::m1;\n").is_empty());
}
