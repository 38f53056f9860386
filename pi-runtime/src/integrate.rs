//! Fixed-step integrators (issue 3).
