#!/usr/bin/env bash
# Deterministic instruction counts per call (valgrind/callgrind), for every case of the
# `compare` bench: each case is run for LO and for HI passes over its POINTS points, and
#   instructions/call = (Ir(HI) − Ir(LO)) / ((HI − LO) · POINTS),
# so start-up and set-up cancel exactly.  Writes a TSV (default benches/results/callgrind.tsv).
#
#   benches/callgrind.sh [OUT.tsv] [FILTER-REGEX]     (BENCH=multi_input for that bench's cases)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-benches/results/callgrind.tsv}
FILTER=${2:-.}
LO=${CALLGRIND_LO:-10}
HI=${CALLGRIND_HI:-30}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-/tmp/tgt-bench}

BENCH=${BENCH:-compare}
BIN=$(cargo bench --bench "$BENCH" --no-run --message-format=json 2>/dev/null |
  python3 -c 'import sys, json
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"] == sys.argv[1]:
        print(m["executable"])' "$BENCH")
[ -x "$BIN" ] || { echo "could not build the $BENCH bench" >&2; exit 1; }
POINTS=$("$BIN" --points)

ir() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$BIN" --callgrind "$1" "$2" 2>&1 |
    sed -n 's/.*Collected : \([0-9][0-9]*\).*/\1/p'
}

mkdir -p "$(dirname "$OUT")"
TMP=$(mktemp)
printf 'case\tinstructions_per_call\n' >"$TMP"
for name in $("$BIN" --list | grep -E -- "$FILTER"); do
  a=$(ir "$name" "$LO")
  b=$(ir "$name" "$HI")
  per=$(python3 -c "print(f'{($b - $a) / (($HI - $LO) * $POINTS):.1f}')")
  printf '%s\t%s\n' "$name" "$per" | tee -a "$TMP"
done
mv "$TMP" "$OUT"
echo "wrote $OUT ($(valgrind --version))"
