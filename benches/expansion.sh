#!/usr/bin/env bash
# The size and build cost of the generated code, two commits side by side in one run: for the
# 10-state system with a reference (benches/fixtures/ten_state.rs) and chain-12,
#   - the expansion: bytes and `let`s of `pi_codegen::expand`'s output, and its time (release
#     build of pi-codegen, `cargo bench --bench derive -- --expansion`);
#   - a clean `cargo build` (debug, CARGO_INCREMENTAL=0) of a throwaway crate outside the
#     repository whose library is only that system, dependencies prebuilt: the time of that
#     crate alone (wall and CPU, best of BUILD_RUNS);
#   - instructions per call of `control`, the staged law's `control` and, for the 10-state
#     system, `track` and the staged `track` (callgrind, as benches/callgrind.sh counts them:
#     the difference of two runs of LO and HI passes over the points, so set-up cancels);
# then benches/report_expansion.py writes the section of BENCHMARKS.md.
#
#   benches/expansion.sh BEFORE [AFTER]      (commits; AFTER defaults to HEAD)
set -euo pipefail
cd "$(dirname "$0")/.."
BEFORE=${1:?usage: benches/expansion.sh BEFORE [AFTER]}
AFTER=${2:-HEAD}
R=benches/results
mkdir -p "$R"
WORK=$(mktemp -d /tmp/pi-expansion.XXXXXX)
LO=${CALLGRIND_LO:-20}
HI=${CALLGRIND_HI:-60}
BUILD_RUNS=${BUILD_RUNS:-3}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-/tmp/tgt-bench}

# The caller of each system's laws (one crate per system and commit; benches/expansion_caller.py).
caller() { # CRATE N STRUCT INIT TRACKS
  python3 benches/expansion_caller.py "$@"
}

measure() { # LABEL REV
  local label=$1 rev=$2
  local src=$WORK/src-$label
  mkdir -p "$src"
  git archive "$rev" | tar -x -C "$src"
  # git archive dates every file at its commit: without this, cargo would take the artifacts of
  # a later commit built in the same target directory for up to date.
  find "$src" -type f -exec touch {} +
  # The same measuring code and fixture for both commits: only the generator differs.
  cp benches/derive.rs "$src/benches/derive.rs"
  mkdir -p "$src/benches/fixtures" && cp benches/fixtures/* "$src/benches/fixtures/"
  echo "== $label: $(git rev-parse --short "$rev")"
  (cd "$src" && cargo bench --bench derive -- --expansion --write "$WORK/expansion-$label.tsv" --sources "$WORK")
  local target=$WORK/target-$label
  printf 'system\tbuild_wall_s\tbuild_cpu_s\tcase\tinstructions_per_call\n' >"$WORK/build-$label.tsv"
  for sys in ten-state chain-12; do
    local crate=$WORK/crate-$label-$sys
    mkdir -p "$crate/src/bin"
    cat >"$crate/Cargo.toml" <<EOF
[package]
name = "$sys"
version = "0.0.0"
edition = "2021"
publish = false
[dependencies]
pi-runtime = { path = "$src/pi-runtime" }
[workspace]
EOF
    cp "$WORK/$sys.rs" "$crate/src/lib.rs"
    case $sys in
      ten-state) caller "$sys" 10 TenState "TenState { k: 0.5, c: 0.3, alpha: [2.0; 10] }" 1 ;;
      chain-12) caller "$sys" 12 Chain12 "Chain12 { alpha: [2.0; 12] }" 0 ;;
    esac >"$crate/src/bin/calls.rs"
    # Dependencies first; then only this crate, from clean, BUILD_RUNS times.
    (cd "$crate" && CARGO_TARGET_DIR=$target cargo build --lib -q)
    local best_wall=1e9 best_cpu=1e9
    for _ in $(seq "$BUILD_RUNS"); do
      (cd "$crate" && CARGO_TARGET_DIR=$target cargo clean -q -p "$sys")
      local t
      t=$( { cd "$crate" && CARGO_TARGET_DIR=$target CARGO_INCREMENTAL=0 /usr/bin/time -f '%e %U %S' cargo build --lib -q; } 2>&1 | tail -n 1)
      read -r wall user sys_s <<<"$t"
      best_wall=$(python3 -c "print(min($best_wall, $wall))")
      best_cpu=$(python3 -c "print(min($best_cpu, $user + $sys_s))")
    done
    echo "$label $sys: clean build ${best_wall} s wall, ${best_cpu} s CPU"
    (cd "$crate" && CARGO_TARGET_DIR=$target cargo build --release -q --bin calls)
    local bin=$target/release/calls
    local cases="empty control staged"
    [ "$sys" = ten-state ] && cases="$cases track staged_track"
    for c in $cases; do
      a=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "$c" "$LO" 2>&1 | sed -n 's/.*Collected : \([0-9][0-9]*\).*/\1/p')
      b=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "$c" "$HI" 2>&1 | sed -n 's/.*Collected : \([0-9][0-9]*\).*/\1/p')
      per=$(python3 -c "print(f'{($b - $a) / (($HI - $LO) * 8):.1f}')")
      echo "$label $sys $c: $per instructions/call"
      printf '%s\t%s\t%s\t%s\t%s\n' "$sys" "$best_wall" "$best_cpu" "$c" "$per" >>"$WORK/build-$label.tsv"
    done
  done
}

{
  echo "date:      $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "before:    $(git rev-parse --short "$BEFORE")"
  echo "after:     $(git rev-parse --short "$AFTER")"
  echo "cpu:       $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) vCPU, shared)"
  echo "rustc:     $(rustc -V)"
  echo "valgrind:  $(valgrind --version)"
  echo "load avg:  $(cut -d' ' -f1-3 /proc/loadavg) (at start)"
} >"$WORK/machine.txt"
measure before "$BEFORE"
measure after "$AFTER"
echo "load avg:  $(cut -d' ' -f1-3 /proc/loadavg) (at the end)" >>"$WORK/machine.txt"
for f in machine.txt expansion-before.tsv expansion-after.tsv build-before.tsv build-after.tsv; do
  cp "$WORK/$f" "$R/expansion-$f"
done
python3 benches/report_expansion.py
rm -rf "$WORK"
echo "done: BENCHMARKS.md (expansion section), $R/expansion-*"
