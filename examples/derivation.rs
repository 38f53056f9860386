//! E2 (magnetic levitation): the control law `#[pi_system]` derived, written out step by step as
//! text and as LaTeX. Prints both and writes `target/derivation/maglev.tex`, a standalone LaTeX
//! document (`pdflatex maglev.tex` turns it into a PDF; the body alone goes into a report that
//! loads `amsmath`).
//!
//! `cargo run --example derivation`

use pi_control::gallery::derivation::write_document;
use pi_control::paper::MagLev;

fn main() -> std::io::Result<()> {
    println!("{}", MagLev::derivation());
    println!("---- the same as LaTeX ----\n");
    println!("{}", MagLev::derivation_latex());
    let path = write_document()?;
    println!("wrote {}", path.display());
    Ok(())
}
