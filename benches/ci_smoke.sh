#!/usr/bin/env bash
# CI: compile every bench (`cargo bench --no-run`), run the numerical cross-checks of all the
# compared implementations, and a quick smoke of the derivation timing (chain-1..12, one run
# each).  The full measurement is benches/report.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench --no-run
cargo bench --bench derive -- --smoke
cargo bench --bench compare -- --check
