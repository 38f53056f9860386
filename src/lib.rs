//! pi-control's examples, tests and benchmarks live in this package; users depend on
//! `pi-runtime`. The paper's strict-feedback examples are declared once, in [`paper`], for all
//! of them.

pub mod paper;
