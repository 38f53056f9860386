//! Evidence that `#[pi_system]`-generated code can neither panic nor allocate.
//!
//! `no_panic` only proves anything in an optimised, LTO'd, `panic = "unwind"` build, which this
//! test profile is not, so the proof lives in the standalone crate `examples/no_panic_check/` and
//! this test builds and runs it (in its own target directory under `CARGO_TARGET_TMPDIR`):
//!
//! 1. its release build must link: every `#[no_panic]` wrapper of generated `control`,
//!    `try_control`, `dynamics` and the certificate methods (E1–E3 in f64, E2 in `scalar = f32`,
//!    the W2b chain and the damped FF2,
//!    pi-runtime without `std` as in firmware) was proven free of panic paths by the linker;
//! 2. running it must report zero heap allocations under a counting global allocator;
//! 3. with `--features must-fail` (one deliberately panicking `#[no_panic]` function added) the
//!    link must fail with `ERROR[no-panic]`: the check is not vacuous.
//!
//! The firmware (`examples/firmware`) adds the bare-metal half: it links for thumbv7em-none-eabihf
//! with no `alloc` crate and no global allocator at all.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cargo(args: &[&str]) -> Output {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let manifest = root.join("examples/no_panic_check/Cargo.toml");
    let target_dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no_panic_check");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    Command::new(cargo)
        .args(args)
        .arg("--release")
        .arg("--manifest-path")
        .arg(&manifest)
        .env("CARGO_TARGET_DIR", &target_dir)
        .output()
        .expect("cannot run cargo")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn generated_code_cannot_panic_or_allocate() {
    // 1 + 2: builds (link = no-panic proof) and runs (allocation count).
    let run = cargo(&["run", "--quiet"]);
    let out = text(&run);
    assert!(run.status.success(), "no-panic check failed (a panic path or an allocation in generated code?):\n{out}");
    assert!(out.contains("0 heap allocations"), "unexpected output:\n{out}");
    println!("{out}");

    // 3: the same check rejects a function that can panic.
    let bad = cargo(&["build", "--features", "must-fail"]);
    let out = text(&bad);
    assert!(!bad.status.success(), "a deliberately panicking #[no_panic] function linked: the check is vacuous");
    assert!(
        out.contains("ERROR[no-panic]: detected panic in function `deliberately_panicking`"),
        "the must-fail build failed for another reason:\n{out}"
    );
}
