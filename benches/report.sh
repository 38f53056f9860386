#!/usr/bin/env bash
# Regenerates BENCHMARKS.md and benches/results/ (tables, chart) from a full measurement run:
# derivation table, paired ratios, criterion, callgrind, then the report and the SVG chart.
# About 10 minutes on 2 cores (plus the build).  REPORT_QUICK=1: criterion --quick (a rough look).
# In a shared working tree, measure a clean export of a commit instead (benches/report_clean.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-/tmp/tgt-bench}
R=benches/results
mkdir -p "$R"

cargo bench --bench compare --bench derive --bench chart --no-run

{
  echo "date:      $(date -u '+%Y-%m-%d %H:%M UTC')"
  if [ -n "${BENCH_COMMIT:-}" ]; then
    echo "commit:    $BENCH_COMMIT (clean export)"
  else
    echo "commit:    $(git rev-parse --short HEAD) $(git diff --quiet -- pi-codegen pi-runtime pi-macros || echo '(codegen/runtime with uncommitted changes)')"
  fi
  echo "cpu:       $(lscpu | sed -n 's/^Model name: *//p') ($(nproc) vCPU, KVM guest, shared)"
  echo "memory:    $(free -g | awk '/Mem:/ {print $2}') GiB"
  echo "os:        $(uname -sr)"
  echo "rustc:     $(rustc -V)"
  echo "profile:   bench (opt-level 3, debug = true), default target x86-64 (no target-cpu)"
  echo "valgrind:  $(valgrind --version)"
  echo "python:    $(python3 -V 2>&1), SymPy $(python3 -c 'import sympy; print(sympy.__version__)')"
  echo "load avg:  $(cut -d' ' -f1-3 /proc/loadavg) (at start)"
} >"$R/machine.txt"
cat "$R/machine.txt"

cargo bench --bench derive -- --write "$R/derive.tsv"
cargo bench --bench compare -- --paired --write "$R/paired.tsv"
if [ "${REPORT_QUICK:-0}" = 1 ]; then
  echo "criterion: --quick (REPORT_QUICK=1)" >>"$R/machine.txt"
  cargo bench --bench compare -- --quick
else
  echo "criterion: warm-up 0.5 s, measurement 2 s, 40 samples per case" >>"$R/machine.txt"
  cargo bench --bench compare
fi
echo "load avg:  $(cut -d' ' -f1-3 /proc/loadavg) (after criterion)" >>"$R/machine.txt"
benches/callgrind.sh "$R/callgrind.tsv"
python3 benches/report.py
benches/staged.sh # the staged-law section (issue 12); report.py rewrites the file, so it runs after
cargo bench --bench chart -- "$R/summary.tsv" "$R/chart.svg"
echo "done: BENCHMARKS.md, $R/"
