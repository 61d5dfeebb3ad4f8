#!/usr/bin/env bash
# The design's chain on a real scene (scenes/real/: the FZK house's kitchen
# and bedroom, 640x360, radius 1.5 m, where the walls darken), against the
# ray-traced reference: the metrics must order it as a person sees the
# images (metrics/README.md, "On real scenes"). Kernel 20:
#   no rotation, no blur   stripes on every wall: banding clearly above 0;
#   no rotation, blur 4    the same stripes, softened: at least a third of it;
#   rotation 4, blur off   grain instead of stripes: noise the highest;
#   rotation 4, blur 4     smooth: banding a tenth of the first at most, and
#                          noise below half of the grain's.
# A definition that only works on the bundled room fails here: the one that
# subtracted the reference's own banding read 0 for all four.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
house=$root/scenes/real/fzk_haus.glb

chain() { # NAME camera-flags...
  local name=$1; shift
  "$bin" reference "$house" "$@" --size 640x360 --radius 1.5 --spp 256 -o "$tmp/$name.ref.exr" > /dev/null 2>&1 \
    || { bad "$name: the reference failed"; return; }
  for v in "plain off off" "blur off 4" "grain 4 off" "smooth 4 4"; do
    set -- $v "$@"; local tag=$1 noise=$2 blur=$3; shift 3
    "$bin" render "$house" "$@" --size 640x360 --radius 1.5 --kernel 20 --noise "$noise" --blur "$blur" \
      -o "$tmp/$name.$tag.exr" > /dev/null 2>&1 \
      && "$bin" compare "$tmp/$name.$tag.exr" "$tmp/$name.ref.exr" --json "$tmp/$name.$tag.json" > /dev/null 2>&1 \
      || { bad "$name $tag: render or compare failed"; return; }
  done
  python3 - "$tmp/$name" "$name" <<'PY' && ok || bad "$name: the metrics do not follow the images (above)"
import json, sys
base, name = sys.argv[1:]
m = {t: json.load(open(f"{base}.{t}.json")) for t in ("plain", "blur", "grain", "smooth")}
b = {t: m[t]["banding"] for t in m}
n = {t: m[t]["noise"] for t in m}
p = {t: m[t]["periodic_noise"] for t in m}
print(name, "banding", {t: round(v, 4) for t, v in b.items()}, "noise", {t: round(v, 4) for t, v in n.items()})
checks = [
    (b["plain"] > 0.1, "stripes on the walls read as banding above 0.1"),
    (b["blur"] >= b["plain"] / 3, "blur alone keeps a third of the banding (the stripes stay)"),
    (b["smooth"] <= 0.1 * b["plain"], "rotation and blur: banding a tenth of the stripes' at most"),
    (b["grain"] <= 0.1 * b["plain"], "rotation alone breaks the stripes into grain"),
    (n["grain"] > max(n["plain"], n["blur"], n["smooth"]), "the grain is the noisiest"),
    (n["smooth"] < 0.5 * n["grain"], "the blur removes at least half the grain's noise"),
    (p["grain"] > 2 * max(p["plain"], p["blur"], p["smooth"]), "the grain is the rotation tile's period"),
]
bad = [why for good, why in checks if not good]
for why in bad:
    print(f"  {name}: not so: {why}")
sys.exit(1 if bad else 0)
PY
}

chain kitchen --look-from 1.5,1.6,-1.5 --look-at 9,1.0,-8 --yfov 75
chain bedroom --look-from 11,1.6,-9 --look-at 3,0.8,-3 --yfov 75
finish
