#!/usr/bin/env bash
# compare reads TEST against REF's view as the convention check reads a
# command renderer's image (metrics/metric_conventions.h): as drawn it
# passes and says so; upside down, mirrored, or drawn with yfov as the
# horizontal field of view it is exit 2 with the reason (--force compares
# it anyway, warning); a TEST with no ssaoval record of its view is warned
# about. Every image here is the room at 160x90, where the flipped rmse
# is a number that looks like any other.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
s=$root/scenes/bundled/room.gltf
"$bin" reference "$s" --size 160x90 --spp 128 -o "$tmp/ref.exr" > /dev/null 2>&1 || bad "the reference"
"$bin" render "$s" --size 160x90 -o "$tmp/t.exr" > /dev/null 2>&1 || bad "the render"
# The narrower vertical field of view a renderer taking yfov (65) as the
# horizontal one draws at 160x90: 2 atan(tan(32.5 deg) * 90 / 160).
fov=$(python3 -c "import math; print(math.degrees(2 * math.atan(math.tan(math.radians(32.5)) * 90 / 160)))")
"$bin" render "$s" --size 160x90 --yfov "$fov" -o "$tmp/fov.exr" > /dev/null 2>&1 || bad "the render at the other axis"
oiiotool "$tmp/t.exr" --flip -o "$tmp/flip.exr" && oiiotool "$tmp/t.exr" --flop -o "$tmp/flop.exr" \
  && oiiotool "$tmp/t.exr" --eraseattrib "ssaoval.*" -o "$tmp/bare.exr" \
  && oiiotool "$tmp/fov.exr" --eraseattrib "ssaoval.*" -o "$tmp/fovbare.exr" || bad "oiiotool"

"$bin" compare "$tmp/t.exr" "$tmp/ref.exr" > "$tmp/ok.out" 2> "$tmp/ok.err" \
  && grep -q "^view     as drawn (gradient fit" "$tmp/ok.out" && [ ! -s "$tmp/ok.err" ] \
  && ok || bad "the render as drawn: $(cat "$tmp/ok.out" "$tmp/ok.err")"
expect_error "flip.exr is upside down" "" "$bin" compare "$tmp/flip.exr" "$tmp/ref.exr"
expect_error "flop.exr is mirrored left to right" "" "$bin" compare "$tmp/flop.exr" "$tmp/ref.exr"
expect_error "fovbare.exr is drawn with yfov as the horizontal field of view" "" \
  "$bin" compare "$tmp/fovbare.exr" "$tmp/ref.exr"
# Nothing written on a refusal; --force writes, and warns.
"$bin" compare "$tmp/flip.exr" "$tmp/ref.exr" --json "$tmp/flip.json" > /dev/null 2>&1
[ ! -e "$tmp/flip.json" ] && ok || bad "a refused compare wrote its JSON"
"$bin" compare "$tmp/flip.exr" "$tmp/ref.exr" --force --json "$tmp/flip.json" > /dev/null 2> "$tmp/force.err" \
  && [ -s "$tmp/flip.json" ] && grep -q "warning: .*flip.exr looks upside down" "$tmp/force.err" \
  && ok || bad "--force: $(cat "$tmp/force.err")"
# No record of what drew it: a warning, then the same numbers.
"$bin" compare "$tmp/bare.exr" "$tmp/ref.exr" > "$tmp/bare.out" 2> "$tmp/bare.err" \
  && grep -q "warning: .*bare.exr has no ssaoval record of the scene, camera and radius" "$tmp/bare.err" \
  && [ "$(grep '^error' "$tmp/bare.out")" = "$(grep '^error' "$tmp/ok.out")" ] \
  && ok || bad "a test image with no record: $(cat "$tmp/bare.err")"
finish
