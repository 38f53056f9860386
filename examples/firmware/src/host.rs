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
    match inspect(&elf) {
        Ok(info) => {
            eprintln!(
                "firmware {}: flash {} bytes (.vector_table+.text+.rodata+.data image), static RAM {} bytes (.data+.bss+.uninit; the stack takes the rest of RAM)",
                elf.display(), info.flash, info.ram
            );
            if !info.allocator_symbols.is_empty() {
                eprintln!("the firmware links a heap allocator: {:?}", info.allocator_symbols);
                exit(1);
            }
            eprintln!("firmware links no heap allocator (no __rust_alloc / __rg_alloc / __rdl_alloc symbols)");
        }
        Err(e) => {
            eprintln!("could not read {}: {e}", elf.display());
            exit(1)
        }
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

struct ElfInfo {
    flash: u64,
    ram: u64,
    /// Symbols of Rust's global-allocator machinery found in the symbol table (must be none).
    allocator_symbols: Vec<String>,
}

/// Reads the ELF32 section headers and symbol table. Flash holds every allocated section with
/// contents (PROGBITS: vectors, code, read-only data and the load image of .data); RAM holds the
/// allocated sections placed at 0x2000_0000 and above (.data, .bss, .uninit).
fn inspect(elf: &Path) -> Result<ElfInfo, String> {
    let b = std::fs::read(elf).map_err(|e| e.to_string())?;
    if b.len() < 52 || &b[..4] != b"\x7fELF" || b[4] != 1 || b[5] != 1 {
        return Err("not a little-endian ELF32 file".into());
    }
    let get = |o: usize, n: usize| b.get(o..o + n).ok_or_else(|| "truncated ELF file".to_string());
    let u16_at = |o: usize| get(o, 2).map(|s| u16::from_le_bytes([s[0], s[1]]) as usize);
    let u32_at = |o: usize| get(o, 4).map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]) as u64);
    let (shoff, shentsize, shnum) = (u32_at(32)? as usize, u16_at(46)?, u16_at(48)?);
    const SHT_PROGBITS: u64 = 1;
    const SHT_SYMTAB: u64 = 2;
    const SHF_ALLOC: u64 = 2;
    let section = |i: usize| -> Result<(u64, u64, u64, u64, u64, u64), String> {
        let h = shoff + i * shentsize;
        // (type, flags, addr, offset, size, link)
        Ok((u32_at(h + 4)?, u32_at(h + 8)?, u32_at(h + 12)?, u32_at(h + 16)?, u32_at(h + 20)?, u32_at(h + 24)?))
    };
    let (mut flash, mut ram, mut allocator_symbols) = (0, 0, Vec::new());
    for i in 0..shnum {
        let (kind, flags, addr, offset, size, link) = section(i)?;
        if kind == SHT_SYMTAB {
            let (_, _, _, str_off, str_size, _) = section(link as usize)?;
            let strtab = get(str_off as usize, str_size as usize)?;
            for k in 0..(size / 16) as usize {
                let name_off = u32_at(offset as usize + 16 * k)? as usize;
                let name = strtab.get(name_off..).unwrap_or(&[]);
                let name = &name[..name.iter().position(|&c| c == 0).unwrap_or(name.len())];
                let name = String::from_utf8_lossy(name);
                if ["__rust_alloc", "__rust_realloc", "__rg_alloc", "__rdl_alloc", "__rust_alloc_error_handler"]
                    .iter()
                    .any(|p| name.contains(p))
                {
                    allocator_symbols.push(name.into_owned());
                }
            }
        }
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
    Ok(ElfInfo { flash, ram, allocator_symbols })
}
