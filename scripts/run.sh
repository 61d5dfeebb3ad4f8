#!/usr/bin/env bash
# The main job on the bundled default scenes: sets up, builds, and writes
# into out/ (or $1) the scene summary and a depth/normal preview of each.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
out=${1:-out}
mkdir -p "$out"
for scene in scenes/bundled/*.gltf; do
  name=$(basename "$scene" .gltf)
  build/ssaoval scene-info "$scene" > "$out/$name.info.txt"
  build/ssaoval preview "$scene" -o "$out/$name.preview.exr" --png "$out/$name.preview.png"
  echo "$name: $(sed -n 2p "$out/$name.info.txt")"
done
echo "wrote $out/"
