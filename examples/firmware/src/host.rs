//! Host side of this package: a launcher.
//!
//! Cargo reads `.cargo/config.toml` from the *current directory* upwards, not from the manifest's
//! directory, so `cargo run --release --manifest-path examples/firmware/Cargo.toml` issued from the
//! repository root would build this package for the host. When that happens this launcher re-runs
//! cargo inside `examples/firmware/`, where `.cargo/config.toml` selects `thumbv7em-none-eabihf`
//! and the QEMU runner, prints the firmware's flash/RAM footprint, and exits with QEMU's status
//! (which the firmware sets through semihosting: 0 only if every closed loop converged).

use std::path::{Path, PathBuf};
use std::process::{exit, Command};

const TARGET: &str = "thumbv7em-none-eabihf";

pub fn main() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let release = cfg!(not(debug_assertions));
    let profile = if release { "release" } else { "debug" };
    let extra: Vec<String> = std::env::args().skip(1).collect();

    let mut build = Command::new(&cargo);
    build.current_dir(&dir).arg("build");
    if release {
        build.arg("--release");
    }
    run_or_exit(&mut build, "cargo build (firmware)");

    let target_dir = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|p| if p.is_absolute() { p } else { dir.join(p) })
        .unwrap_or_else(|| dir.join("target"));
    let elf = target_dir.join(TARGET).join(profile).join(env!("CARGO_PKG_NAME"));
    match footprint(&elf) {
        Ok((flash, ram)) => eprintln!(
            "firmware {}: flash {} bytes (.vector_table+.text+.rodata+.data image), static RAM {} bytes (.data+.bss+.uninit; the stack takes the rest of RAM)",
            elf.display(), flash, ram
        ),
        Err(e) => eprintln!("could not read the firmware's size from {}: {e}", elf.display()),
    }

    let mut run = Command::new(&cargo);
    run.current_dir(&dir).arg("run");
    if release {
        run.arg("--release");
    }
    if !extra.is_empty() {
        run.arg("--").args(&extra);
    }
    let status = run.status().unwrap_or_else(|e| {
        eprintln!("cannot start cargo: {e}");
        exit(2)
    });
    exit(status.code().unwrap_or(1));
}

fn run_or_exit(cmd: &mut Command, what: &str) {
    match cmd.status() {
        Ok(s) if s.success() => {}
        Ok(s) => {
            eprintln!("{what} failed: {s}");
            exit(s.code().unwrap_or(1))
        }
        Err(e) => {
            eprintln!("{what}: cannot start: {e}");
            exit(2)
        }
    }
}

/// (flash, static RAM) in bytes, from the ELF32 section headers: flash holds every allocated
/// section with contents (PROGBITS: vectors, code, read-only data and the load image of .data);
/// RAM holds the allocated sections placed at 0x2000_0000 and above (.data, .bss, .uninit).
fn footprint(elf: &Path) -> Result<(u64, u64), String> {
    let b = std::fs::read(elf).map_err(|e| e.to_string())?;
    if b.len() < 52 || &b[..4] != b"\x7fELF" || b[4] != 1 || b[5] != 1 {
        return Err("not a little-endian ELF32 file".into());
    }
    let u16_at = |o: usize| u16::from_le_bytes([b[o], b[o + 1]]) as usize;
    let u32_at = |o: usize| u32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]) as u64;
    let (shoff, shentsize, shnum) = (u32_at(32) as usize, u16_at(46), u16_at(48));
    let (mut flash, mut ram) = (0, 0);
    for i in 0..shnum {
        let h = shoff + i * shentsize;
        if h + 40 > b.len() {
            return Err("truncated section header table".into());
        }
        let (kind, flags, addr, size) = (u32_at(h + 4), u32_at(h + 8), u32_at(h + 12), u32_at(h + 20));
        const SHF_ALLOC: u64 = 2;
        const SHT_PROGBITS: u64 = 1;
        if flags & SHF_ALLOC == 0 || size == 0 {
            continue;
        }
        if kind == SHT_PROGBITS {
            flash += size;
        }
        if addr >= 0x2000_0000 {
            ram += size;
        }
    }
    Ok((flash, ram))
}
