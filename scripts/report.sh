#!/usr/bin/env bash
# Regenerates every figure and every generated number of the report: the figures
# (figures.sh) and the tables of docs/reproduction.md (reproduce.py, 100 s runs, so that the 40 r/min stick-slip is settled in the second half). About ten
# minutes on 2 cores. Run it after any change to the model's results, then update the few
# numbers quoted in README.md and docs/fmu.md from the new tables.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/figures.sh
python3 scripts/reproduce.py --duration 100 --write docs/reproduction.md
