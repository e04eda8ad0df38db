#!/usr/bin/env bash
# The main job: set up what is missing, build the release preset, and drive the default course
# (config/courses/open_field.toml) three times in closed loop against the simulator, each run
# after the first starting from what the run before saved (docs/main-job.md). Prints progress,
# then where the report is (runs/open_field/report.md). Extra arguments go to `traverse run`
# (try: toolchain/main.sh --help, or --course trap, or --suite).
set -euo pipefail
cd "$(dirname "$0")/.."
bash toolchain/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target traverse
exec build/release/tools/traverse run --course open_field --runs 3 --fresh \
  --out runs "$@"
