//! What `examples/derivation.rs` writes: E2's derived law as a standalone LaTeX document.

use std::prelude::rust_2021::*;
use std::path::PathBuf;

/// Declared once for the gallery, tests and benchmarks: see `pi_control::paper`.
pub use crate::paper::MagLev;

/// A standalone LaTeX document around a `derivation_latex()` body.
pub fn document(title: &str, body: impl core::fmt::Display) -> String {
    format!(
        "\\documentclass{{article}}\n\\usepackage{{amsmath}}\n\\usepackage[margin=2cm]{{geometry}}\n\
         \\begin{{document}}\n\\section*{{{title}}}\n{body}\\end{{document}}\n"
    )
}

/// Where the example writes the document: `<workspace>/target/derivation/maglev.tex`.
pub fn tex_path() -> PathBuf {
    // The gallery's manifest is examples/Cargo.toml, the tests' the root one: the workspace root
    // is the nearest directory with the lock file.
    let manifest_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = manifest_dir.ancestors().find(|d| d.join("Cargo.lock").is_file()).unwrap_or(manifest_dir);
    root.join("target/derivation/maglev.tex")
}

/// Writes E2's derivation as a standalone document to [`tex_path`] (its directory is created).
pub fn write_document() -> std::io::Result<PathBuf> {
    let path = tex_path();
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&path, document("Magnetic levitation: the derived control law", MagLev::derivation_latex()))?;
    Ok(path)
}
