#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite: once as a normal build, once
# under AddressSanitizer + UndefinedBehaviorSanitizer, then a short libFuzzer
# run of every reader of outside input (scripts/fuzz.sh; SSAOVAL_FUZZ_SECONDS,
# default 15 each; 0 skips it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh runtime tests engines
export MESA_SHADER_CACHE_DISABLE=true SSAOVAL_PROGRESS=0
# Each test ends "N passed, N failed, N skipped": the skips (a check whose
# tool is missing, allowed only with SSAOVAL_ALLOW_SKIP=1) are summed here.
skips() {
  awk '/^[0-9]+ passed, [0-9]+ failed, [0-9]+ skipped$/ { s += $5 } END { print s + 0 }' \
    "$1/Testing/Temporary/LastTest.log"
}
BUILD_DIR=build bash scripts/build.sh
(cd build && ctest --output-on-failure -j2)
echo "build: $(skips build) checks skipped"
if [ "${SSAOVAL_SKIP_SANITIZE:-0}" != 1 ]; then
  BUILD_DIR=build-asan SANITIZE=1 bash scripts/build.sh
  (cd build-asan && ctest --output-on-failure -j2)
  echo "build-asan: $(skips build-asan) checks skipped"
fi
if [ "${SSAOVAL_FUZZ_SECONDS:-15}" != 0 ]; then
  bash scripts/fuzz.sh "${SSAOVAL_FUZZ_SECONDS:-15}"
fi
