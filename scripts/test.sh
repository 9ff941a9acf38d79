#!/usr/bin/env bash
# The README's test command: install what is missing, build, run the whole test suite.
# Extra arguments go to ctest (e.g. -L unit, -R Lighting).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build --output-on-failure -j "$jobs" "$@"
