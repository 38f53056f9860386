//! pi-control on an emulated Cortex-M4: see README.md in this directory.
#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod adaptive;
#[cfg(target_os = "none")]
mod arm;
#[cfg(target_os = "none")]
mod count;
#[cfg(target_os = "none")]
mod firmware;
#[cfg(target_os = "none")]
mod reference;
#[cfg(target_os = "none")]
mod sim;
#[cfg(target_os = "none")]
mod tracking;

#[cfg(not(target_os = "none"))]
mod host;

#[cfg(not(target_os = "none"))]
fn main() {
    host::main()
}
