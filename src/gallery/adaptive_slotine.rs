//! What `examples/adaptive_slotine.rs` runs: M5 with all four θ unknown, from θ̂(0) = 0 and from
//! the paper's wrong θ, and ST's tracking on a θ-free manifold (the study lives in
//! [`super::adaptive`]).

pub use super::adaptive::{
    slotine, slotine_tracking, SlotineRun, SlotineTrackingRun, SlotineTrackingUnknown, SlotineUnknown, SLOTINE_STARTS,
    SLOTINE_X0,
};
