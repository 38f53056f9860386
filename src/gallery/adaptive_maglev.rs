//! What `examples/adaptive_maglev.rs` runs: E2 carrying a payload of unknown weight, the fixed law
//! built for the empty ball next to the adaptive one (the study lives in [`super::adaptive`], which
//! the three adaptive examples share).

pub use super::adaptive::{maglev, LevLoad, MaglevStudy, MAGLEV_X0};
