#!/usr/bin/env bash
# The main job on the bundled default scenes: sets up, builds, runs the
# default sweep (reports/sweeps/default.json: the design's settings and a
# grid around them, on the bundled scenes that measure SSAO quality and the
# real scenes of scenes/real/) and
# writes its report; one of its views is a camera path through the room
# (room_motion-walk: flicker and view consistency, the frames playing).
# Output in out/ (or $1): index.html (open it in a browser, offline),
# results.csv, results.json, points/, report/.
# References are cached in out/cache by content hash: a rerun re-renders
# every SSAO setting but no reference.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh runtime
bash scripts/build.sh ssaoval  # the tool alone: the test command builds the rest
export MESA_SHADER_CACHE_DIR=${MESA_SHADER_CACHE_DIR:-$PWD/build/mesa-cache}
out=${1:-out}
build/ssaoval sweep reports/sweeps/default.json -o "$out"
build/ssaoval report "$out"
echo "open $out/index.html"
