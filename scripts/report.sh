#!/usr/bin/env bash
# The evaluation report (README "Evaluation report"): installs what is missing, builds, runs
# the sweeps and writes docs/report/index.md with its plots (scripts/report/report.py).
#   scripts/report.sh            full report into docs/report (tens of minutes on 2 cores)
#   scripts/report.sh --small    the quick smoke version into out/report-small (what the tests run)
# Other arguments go to report.py (--sections synthesis,filtering, --no-run, --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
exec /usr/bin/python3 scripts/report/report.py "$@"
