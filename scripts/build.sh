#!/usr/bin/env bash
# Configures and builds ssaoval into BUILD_DIR (default build/).
#   bash scripts/build.sh [TARGET...]   (no target: everything, tests and
#                                        benchmarks included)
#   SANITIZE=1  builds with -fsanitize=address,undefined
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${BUILD_DIR:-build}
extra=()
[ "${SANITIZE:-0}" = 1 ] && extra+=(-DSSAOVAL_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug)
cmake -S . -B "$dir" -DSSAOVAL_WERROR=ON "${extra[@]}" >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$dir" -j"$(nproc)" "${targets[@]}"
