//! Stability checks (issue 3).
