#!/usr/bin/env bash
# The main job on the bundled default scenes: sets up, builds, runs the
# default sweep (reports/sweeps/default.json: the design's settings and a
# grid around them, on the bundled scenes that measure SSAO quality and the
# real scenes of scenes/real/) and
# writes its report, then judges a camera path through the room in motion.
# Output in out/ (or $1): index.html (open it in a browser, offline),
# results.csv, results.json, points/, report/, motion/ (frames, flicker,
# and each setting's frames playing beside the reference's: motion/*.gif).
# References are cached in out/cache by content hash: a rerun re-renders
# every SSAO setting but no reference.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
export MESA_SHADER_CACHE_DIR=${MESA_SHADER_CACHE_DIR:-$PWD/build/mesa-cache}
out=${1:-out}
build/ssaoval sweep reports/sweeps/default.json -o "$out"
build/ssaoval report "$out"
# AO in motion (metrics/README.md, "In motion"): a walk past the room's
# blocks (scenes/paths/room_walk.json, 24 frames at 224x126), the design
# default and a tile per frame with accumulation against the truth along it.
room=scenes/bundled/room.gltf walk=scenes/paths/room_walk.json m=$out/motion
build/ssaoval reference "$room" --path "$walk" --size 224x126 --spp 512 -o "$m/reference" 2> /dev/null
build/ssaoval render "$room" --path "$walk" --size 224x126 -o "$m/default" 2> /dev/null
build/ssaoval render "$room" --path "$walk" --size 224x126 --noise-per-frame --accumulate 0.2 -o "$m/accumulate" 2> /dev/null
for s in default accumulate; do
  echo "motion: $s"
  build/ssaoval motion "$m/$s" "$m/reference" --json "$m/$s.json" --gif "$m/$s.gif"
done
echo "open $out/index.html"
