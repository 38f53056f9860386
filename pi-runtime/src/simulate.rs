//! Closed-loop simulation (issue 3).
