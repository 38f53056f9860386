//! Placeholder until `#[pi_system]` lands.
pub fn check(out: &mut String) { out.push_str("pi-control: not yet available\n"); }
