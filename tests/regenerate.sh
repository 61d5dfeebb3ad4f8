#!/usr/bin/env bash
# The bundled scenes are exactly what the generator writes: regenerate them
# into a fresh folder and compare byte for byte.
set -euo pipefail
gen=$1 bundled=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$gen" "$out" >/dev/null
fail=0
for f in "$out"/*; do
  if ! cmp -s "$f" "$bundled/$(basename "$f")"; then
    echo "FAIL: $(basename "$f") differs from the committed scene (run ssaoval-gen-scenes scenes/bundled)"
    fail=$((fail + 1))
  fi
done
n=$(ls "$out" | wc -l)
echo "$((n - fail)) passed, $fail failed"
[ "$fail" -eq 0 ]
