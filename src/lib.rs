//! The paper's example systems, declared once in [`paper`] for the gallery (`examples/`), the tests,
//! the benchmarks, the no-panic check and the firmware; and the gallery's runs, tables and figures
//! in [`gallery`] (the default `gallery` feature). This library belongs to the gallery package
//! (examples/Cargo.toml); users depend on `pi-runtime`.
//!
//! `no_std` without the `gallery` feature, so that the firmware and the no-panic check build the
//! same declarations as the gallery (`default-features = false`).
// The README's snippets are doctests (below): they must compile without a single warning.
#![doc(test(attr(deny(warnings))))]
#![no_std]

#[cfg(feature = "gallery")]
extern crate std;

#[cfg(feature = "gallery")]
pub mod gallery;
pub mod paper;

/// The README's Rust snippets, compiled and run by `cargo test --workspace` so they stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
