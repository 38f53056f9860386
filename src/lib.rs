//! The paper's example systems, declared once in [`paper`] for the gallery (`examples/`), the tests
//! and the benchmarks. This library belongs to the gallery package (examples/Cargo.toml); users
//! depend on `pi-runtime`.
// The README's snippets are doctests (below): they must compile without a single warning.
#![doc(test(attr(deny(warnings))))]

pub mod adaptive_gallery;
pub mod paper;

/// The README's Rust snippets, compiled and run by `cargo test --workspace` so they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
