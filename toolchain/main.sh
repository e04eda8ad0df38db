#!/usr/bin/env bash
# The main job: set up what is missing, build the release preset, and run the controller.
# Until the simulator exists this is the demo controller (a few nodes at 50, 10 and 5 Hz over
# local and shared-memory channels) for a fixed time, with the live hierarchy and a timing summary.
# Extra arguments go to `traverse demo` (try: toolchain/main.sh --help).
set -euo pipefail
cd "$(dirname "$0")/.."
bash toolchain/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target traverse
exec build/release/firmware_like/boards/traverse demo --config config/demo/channels.toml "$@"
