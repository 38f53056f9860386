#!/usr/bin/env bash
# The staged-law measurements of BENCHMARKS.md (issue 12), in one run: per-call op counts per
# staging level, callgrind instructions of hand / generated / staged laws (E1–E3, chain-9 against
# SymPy), the firmware under QEMU (generated / hand / staged on the Cortex-M4F), and the build
# time of a crate holding chain-12; then benches/report_staged.py writes the section.
#   benches/staged.sh            (needs valgrind, qemu-system-arm, the thumbv7em-none-eabihf target)
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-/tmp/tgt-bench}
R=benches/results
mkdir -p "$R"

cargo bench --bench compare --bench derive --no-run
cargo bench --bench derive -- --staged --write "$R/staged_ops.tsv"
cargo bench --bench compare -- --check
benches/callgrind.sh "$R/staged_callgrind.tsv" '^(E[123]/|chain/(sympy|pi-control|staged)/9$)'
cargo run --release --manifest-path examples/firmware/Cargo.toml | tee "$R/firmware.txt"
# tests/theorem1.rs declares chain-12 (and E1–E3, chain-7): its rebuild is the macro's compile cost.
cargo build --test theorem1 >/dev/null 2>&1
touch tests/theorem1.rs
start=$(date +%s.%N)
cargo build --test theorem1 >/dev/null 2>&1
python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f} s (tests/theorem1.rs, debug)')" "$start" "$(date +%s.%N)" >"$R/staged_build.txt"
cat "$R/staged_build.txt"
python3 benches/report_staged.py
