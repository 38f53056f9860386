//! What `examples/adaptive_motor.rs` runs: E3 with an unknown load torque and viscous friction,
//! tracking a rest-to-rest move (the study lives in [`super::adaptive`]).

pub use super::adaptive::{motor, motor_reference, MotorLoad, MotorStudy};
