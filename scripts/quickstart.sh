#!/usr/bin/env bash
# The main job: installs what is missing, builds the `tendril` command into build/ and runs the
# default scenario. Extra arguments go to `tendril run` (e.g. --out DIR, --seed N).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/setup.sh

launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >/dev/null
cmake --build build --target tendril

build/tendril run "$@"
