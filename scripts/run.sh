#!/usr/bin/env bash
# The main job on the bundled default scenes: sets up, builds, then for each
# scene writes into out/ (or $1): the scene summary, a depth/normal preview,
# the ray-traced reference, the SSAO at the design's defaults (with the Phong
# composite on and off), and their comparison (JSON, heatmap), plus
# out/summary.csv with one row per scene.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
export MESA_SHADER_CACHE_DIR=${MESA_SHADER_CACHE_DIR:-$PWD/build/mesa-cache}
out=${1:-out}
mkdir -p "$out"
bin=build/ssaoval
echo "scene,valid_pixels,rmse,bias,ssim,banding,noise,ref_noise,rmse_corrected,ssao_frame_seconds" > "$out/summary.csv.tmp"
for scene in scenes/bundled/*.gltf; do
  name=$(basename "$scene" .gltf)
  $bin scene-info "$scene" > "$out/$name.info.txt"
  $bin preview "$scene" -o "$out/$name.preview.exr" --png "$out/$name.preview.png"
  $bin reference "$scene" --stderr 0.01 --max-spp 1024 -o "$out/$name.reference.exr" --png "$out/$name.reference.png"
  $bin render "$scene" --repeat 3 --phong-png "$out/$name.phong.png" -o "$out/$name.ssao.exr" --png "$out/$name.ssao.png"
  $bin compare "$out/$name.ssao.exr" "$out/$name.reference.exr" --json "$out/$name.compare.json" \
    --heatmap "$out/$name.heatmap.png" > "$out/$name.compare.txt"
  python3 - "$name" "$out/$name.compare.json" "$out/$name.ssao.json" >> "$out/summary.csv.tmp" <<'PY'
import json, sys
c = json.load(open(sys.argv[2])); s = json.load(open(sys.argv[3]))
keys = ["valid_pixels", "rmse", "bias", "ssim", "banding", "noise", "ref_noise", "rmse_corrected"]
print(",".join([sys.argv[1]] + ["" if c[k] is None else f"{c[k]:.6g}" for k in keys] + [s["ssaoval.timing.frame_seconds"]]))
PY
  echo "$name: $(sed -n 2p "$out/$name.compare.txt")"
done
mv "$out/summary.csv.tmp" "$out/summary.csv"
echo "wrote $out/ (summary.csv, per scene: info, preview, reference, ssao, phong, compare, heatmap)"
