#!/usr/bin/env bash
# Fuzzes the readers of outside input (glTF, .pipe, sweep, gate and results files,
# camera paths, an image's record for reproduce)
# and the escapes of the strings the report, CSV and reproduce write
# with libFuzzer, SECONDS each (default 15; CI runs the default, a longer
# run is e.g. `bash scripts/fuzz.sh 3600`). Seeds: tests/fuzz/NAME/, plus
# Debian's assimp glTF 2.0 test models for the glTF reader. The corpus grows
# in build-fuzz/corpus/NAME/; a crash lands in build-fuzz/crashes/ and fails
# the run: copy it into tests/fuzz/NAME/ (the test suite replays that folder)
# and fix the reader.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-15}
build=build-fuzz
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSSAOVAL_FUZZ=ON \
  -DBUILD_TESTING=OFF > /dev/null
cmake --build "$build" -j"$(nproc)" --target fuzz_gltf fuzz_pipe fuzz_sweep fuzz_gate fuzz_results fuzz_escape fuzz_path fuzz_record > /dev/null
mkdir -p "$build/crashes"
export ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp SSAOVAL_PROGRESS=0
status=0
for t in gltf pipe sweep gate results escape path record; do
  corpus=$build/corpus/$t
  mkdir -p "$corpus"
  seeds=(tests/fuzz/$t)
  if [ "$t" = gltf ] && [ -d /usr/share/assimp/models/glTF2 ]; then
    extra=$build/seeds-gltf
    mkdir -p "$extra"
    find /usr/share/assimp/models/glTF2 -name '*.gltf' -o -name '*.glb' | head -200 |
      while read -r f; do cp -f "$f" "$extra/$(echo "$f" | md5sum | cut -c1-12)-$(basename "$f")"; done
    seeds+=("$extra" tests/gltf_cases)
  fi
  echo "fuzz_$t: ${seconds}s"
  if ! "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 \
       -artifact_prefix="$build/crashes/$t-" "$corpus" "${seeds[@]}" > "$build/fuzz_$t.log" 2>&1; then
    echo "fuzz_$t: FAILED; see $build/fuzz_$t.log and $build/crashes/"
    tail -30 "$build/fuzz_$t.log"
    status=1
  else
    grep -E '^#[0-9]+.*(DONE|pulse)' "$build/fuzz_$t.log" | tail -1 || true
  fi
done
exit $status
