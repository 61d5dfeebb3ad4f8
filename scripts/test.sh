#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite: once as a normal build, once
# under AddressSanitizer + UndefinedBehaviorSanitizer, then a short libFuzzer
# run of every reader of outside input (scripts/fuzz.sh; SSAOVAL_FUZZ_SECONDS,
# default 15 each; 0 skips it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --engines
export MESA_SHADER_CACHE_DISABLE=true SSAOVAL_PROGRESS=0
BUILD_DIR=build bash scripts/build.sh
(cd build && ctest --output-on-failure -j2)
if [ "${SSAOVAL_SKIP_SANITIZE:-0}" != 1 ]; then
  BUILD_DIR=build-asan SANITIZE=1 bash scripts/build.sh
  (cd build-asan && ctest --output-on-failure -j2)
fi
if [ "${SSAOVAL_FUZZ_SECONDS:-15}" != 0 ]; then
  bash scripts/fuzz.sh "${SSAOVAL_FUZZ_SECONDS:-15}"
fi
