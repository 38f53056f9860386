#!/usr/bin/env bash
# Runs benches/report.sh on a clean export of a commit (default HEAD), so that uncommitted edits
# in a shared working tree cannot leak into the measurement, then copies BENCHMARKS.md and
# benches/results/ back.   benches/report_clean.sh [COMMIT]
set -euo pipefail
cd "$(dirname "$0")/.."
REV=${1:-HEAD}
SRC=$(mktemp -d /tmp/pi-bench-src.XXXXXX)
git archive "$REV" | tar -x -C "$SRC"
BENCH_COMMIT=$(git rev-parse --short "$REV") "$SRC/benches/report.sh"
cp "$SRC/BENCHMARKS.md" BENCHMARKS.md
mkdir -p benches/results
cp "$SRC"/benches/results/* benches/results/
rm -rf "$SRC"
echo "copied BENCHMARKS.md and benches/results/ from the export of $REV"
