//! E2 (magnetic levitation): the control law `#[pi_system]` derived, written out step by step as
//! text and as LaTeX. Prints both and writes `target/derivation/maglev.tex`, a standalone LaTeX
//! document (`pdflatex maglev.tex` turns it into a PDF; the body alone goes into a report that
//! loads `amsmath`).
//!
//! `cargo run --example derivation`

use std::path::PathBuf;

/// Declared once for the gallery, tests and benchmarks: see `pi_control::paper`.
pub use pi_control::paper::MagLev;

/// A standalone LaTeX document around a `derivation_latex()` body.
pub fn document(title: &str, body: &str) -> String {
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

pub fn main() -> std::io::Result<()> {
    println!("{}", MagLev::derivation());
    println!("---- the same as LaTeX ----\n");
    println!("{}", MagLev::derivation_latex());
    let path = tex_path();
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&path, document("Magnetic levitation: the derived control law", MagLev::derivation_latex()))?;
    println!("wrote {}", path.display());
    Ok(())
}
