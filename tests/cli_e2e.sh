#!/usr/bin/env bash
# The CLI as a user runs it: help and version, the render -> reference ->
# compare chain on a bundled scene, and bad input: a one-line error naming
# the file and the field, exit 2, and no output file left behind.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"

# A check that needs a tool setup installs fails without it, unless
# SSAOVAL_ALLOW_SKIP=1; then it is counted, and the count printed.
lib=$(dirname "$0")/lib.sh
out=$(SSAOVAL_ALLOW_SKIP=0 bash -c ". '$lib'; skip 'a tool is missing'; finish")
rc=$?
[ $rc != 0 ] && echo "$out" | grep >/dev/null '0 passed, 1 failed, 0 skipped' && ok || bad "a missing tool passed: $out"
out=$(SSAOVAL_ALLOW_SKIP=1 bash -c ". '$lib'; skip 'a tool is missing'; finish")
rc=$?
[ $rc = 0 ] && echo "$out" | grep >/dev/null '0 passed, 0 failed, 1 skipped' && ok || bad "SSAOVAL_ALLOW_SKIP=1 did not skip: $out"

"$bin" --version | grep -q '^ssaoval ' && ok || bad "--version"
"$bin" help | grep -q 'render' && ok || bad "help"
for c in scene-info preview reference render compare sweep report gate stability gl-info; do
  "$bin" "$c" --help | grep -q "usage: ssaoval $c" && ok || bad "$c --help"
done

scene=$root/scenes/bundled/room.gltf
"$bin" render "$scene" --size 96x54 -o "$tmp/s.exr" --png "$tmp/s.png" --phong-png "$tmp/p.png" 2>/dev/null \
  && [ -s "$tmp/s.exr" ] && [ -s "$tmp/s.json" ] && [ -s "$tmp/p.png" ] && ok || bad "render"
"$bin" reference "$scene" --size 96x54 --spp 64 -o "$tmp/r.exr" 2>/dev/null && [ -s "$tmp/r.exr" ] && ok || bad "reference"
"$bin" compare "$tmp/s.exr" "$tmp/r.exr" --json "$tmp/c.json" --heatmap "$tmp/h.png" >/dev/null \
  && python3 -c "import json,sys; d=json.load(open('$tmp/c.json')); sys.exit(0 if d['valid_pixels'] > 1000 and 0 < d['rmse'] < 0.5 and d['ref_noise'] > 0 else 1)" \
  && [ -s "$tmp/h.png" ] && ok || bad "compare"
# A PNG as the test image: any engine's AO buffer compares the same way.
"$bin" compare "$tmp/s.png" "$tmp/r.exr" --channel Y >/dev/null && ok || bad "compare a PNG"
# Identical images: psnr is null in JSON.
"$bin" compare "$tmp/r.exr" "$tmp/r.exr" --json "$tmp/i.json" >/dev/null \
  && python3 -c "import json,sys; d=json.load(open('$tmp/i.json')); sys.exit(0 if d['psnr'] is None and d['rmse'] == 0 and d['ssim'] == 1 else 1)" \
  && ok || bad "identical compare"

# Same seed, same bytes (--reproducible leaves out the timings).
"$bin" reference "$scene" --size 64x36 --spp 32 --threads 1 --reproducible -o "$tmp/a.exr" 2>/dev/null
"$bin" reference "$scene" --size 64x36 --spp 32 --threads 2 --reproducible -o "$tmp/b.exr" 2>/dev/null
cmp -s "$tmp/a.exr" "$tmp/b.exr" && ok || bad "reference bytes differ between 1 and 2 threads"
# The progress bar: on a terminal (script(1) gives one) it shows tiles,
# rays/s and time left; with stderr not a terminal it draws nothing (the
# one-line summary stays, for logs).
if command -v script >/dev/null; then
  env -u SSAOVAL_PROGRESS script -qec "'$bin' reference '$scene' --size 96x54 --spp 64 -o '$tmp/tty.exr'" /dev/null > "$tmp/tty.txt" 2>&1
  grep -q 'reference' "$tmp/tty.txt" && grep -q 'Mrays/s' "$tmp/tty.txt" && grep -q 'left' "$tmp/tty.txt" \
    && ok || bad "no progress bar on a terminal: $(tr '\r' '\n' < "$tmp/tty.txt" | tail -2)"
  # render and preview show theirs too, each under its own name.
  env -u SSAOVAL_PROGRESS script -qec "'$bin' render '$scene' --size 96x54 -o '$tmp/tty_r.exr'" /dev/null > "$tmp/tty_r.txt" 2>&1
  grep -q "$(printf '\rrender')" "$tmp/tty_r.txt" && [ -s "$tmp/tty_r.exr" ] \
    && ok || bad "render: no progress line on a terminal: $(tr '\r' '\n' < "$tmp/tty_r.txt" | tail -2)"
  env -u SSAOVAL_PROGRESS script -qec "'$bin' preview '$scene' --size 96x54 -o '$tmp/tty_p.exr'" /dev/null > "$tmp/tty_p.txt" 2>&1
  grep -q "$(printf '\rpreview')" "$tmp/tty_p.txt" && [ -s "$tmp/tty_p.exr" ] \
    && ok || bad "preview: no progress line on a terminal: $(tr '\r' '\n' < "$tmp/tty_p.txt" | tail -2)"
  env -u SSAOVAL_PROGRESS "$bin" preview "$scene" --size 96x54 -o "$tmp/notty_p.exr" 2> "$tmp/notty_p.txt"
  [ ! -s "$tmp/notty_p.txt" ] && ok || bad "preview wrote to a non-terminal: $(head -c 200 "$tmp/notty_p.txt")"
  env -u SSAOVAL_PROGRESS "$bin" reference "$scene" --size 96x54 --spp 64 -o "$tmp/notty.exr" 2> "$tmp/notty.txt"
  # Two summary lines (rays; what the error bars rest on), no progress.
  ! grep -q "$(printf '\r')\|left" "$tmp/notty.txt" && [ "$(wc -l < "$tmp/notty.txt")" -le 2 ] \
    && grep -q 'pixel-radii exact' "$tmp/notty.txt" \
    && ok || bad "progress written to a non-terminal: $(head -c 200 "$tmp/notty.txt")"
else
  skip "script(1) is missing (util-linux)"
fi
"$bin" render "$scene" --size 64x36 --reproducible -o "$tmp/c.exr" && "$bin" render "$scene" --size 64x36 --reproducible -o "$tmp/d.exr" \
  && cmp -s "$tmp/c.exr" "$tmp/d.exr" && ok || bad "render bytes differ for the same seed"

# Bad input.
printf '{"asset": ' > "$tmp/broken.gltf"
expect_error "broken.gltf" "$tmp/x1.exr" "$bin" render "$tmp/broken.gltf" -o "$tmp/x1.exr"
expect_error "missing.gltf: cannot open" "$tmp/x2.exr" "$bin" reference "$tmp/missing.gltf" --radius 1 -o "$tmp/x2.exr"
expect_error "--camera" "$tmp/x3.exr" "$bin" preview "$scene" --camera 9 -o "$tmp/x3.exr"
expect_error "--radius" "$tmp/x4.exr" "$bin" render "$scene" --radius 0 -o "$tmp/x4.exr"
expect_error "--size" "$tmp/x5.exr" "$bin" reference "$scene" --size 10 -o "$tmp/x5.exr"
# The estimators' settings: each refused with its flag, one line, no output.
expect_error "--method: 'vxao'" "$tmp/m1.exr" "$bin" render "$scene" --method vxao -o "$tmp/m1.exr"
expect_error "--slices: not a setting of --method hbao" "$tmp/m2.exr" "$bin" render "$scene" --method hbao --slices 4 -o "$tmp/m2.exr"
expect_error "--angle-bias: only for --method hbao" "$tmp/m3.exr" "$bin" render "$scene" --angle-bias 0.2 -o "$tmp/m3.exr"
expect_error "--steps: '0' is not an integer in 1..256" "$tmp/m4.exr" "$bin" render "$scene" --method gtao --steps 0 -o "$tmp/m4.exr"
expect_error "--bias-depth, --normal-offset: only for --method ssao" "$tmp/m5.exr" "$bin" render "$scene" --method gtao --normal-offset 0.1 -o "$tmp/m5.exr"
# Each method's image says what made it, and its record makes it again.
"$bin" render "$scene" --size 64x36 --method gtao --slices 2 --reproducible -o "$tmp/g.exr" 2>/dev/null
python3 -c "import json,sys; d=json.load(open('$tmp/g.json')); sys.exit(not (d['ssaoval.method'] == 'gtao' and d['ssaoval.slices'] == '2' and '--method gtao --slices 2' in d['ssaoval.settings_flags']))" \
  && ok || bad "gtao: OUT.json does not record the method, its slices and the flags"
# A method of the table's, its settings by its keys: Alchemy AO.
"$bin" render "$scene" --size 64x36 --method alchemy --samples 6 --sigma 1.5 --reproducible -o "$tmp/al.exr" 2>/dev/null
python3 -c "import json,sys; d=json.load(open('$tmp/al.json')); sys.exit(not (d['ssaoval.method'] == 'alchemy' and d['ssaoval.samples'] == '6' and d['ssaoval.sigma'] == '1.5' and '--method alchemy --samples 6 --sigma 1.5 ' in d['ssaoval.settings_flags']))" \
  && ok || bad "alchemy: OUT.json does not record the method and its settings"
expect_error "--samples: '0' is not an integer in 1..1024" "$tmp/al2.exr" "$bin" render "$scene" --method alchemy --samples 0 -o "$tmp/al2.exr"
expect_error "--sigma: only for --method alchemy" "$tmp/al3.exr" "$bin" render "$scene" --sigma 2 -o "$tmp/al3.exr"
printf 'pass A shader=depth inputs=entities:ssao output=D:depth sparkle=1\n' > "$tmp/bad.pipe"
expect_error "bad.pipe:1: key 'sparkle' is unknown" "$tmp/x6.exr" "$bin" render "$scene" --pipe "$tmp/bad.pipe" -o "$tmp/x6.exr"
"$bin" reference "$scene" --size 32x18 --spp 16 -o "$tmp/small.exr" 2>/dev/null
expect_error "differs" "$tmp/x7.json" "$bin" compare "$tmp/r.exr" "$tmp/small.exr" --json "$tmp/x7.json"
expect_error "no channel 'nope'" "$tmp/x8.json" "$bin" compare "$tmp/r.exr" "$tmp/r.exr" --channel nope --json "$tmp/x8.json"
expect_error "not a command" "" "$bin" frobnicate
expect_error "nowhere/plan.json: cannot open" "$tmp/nowhere" "$bin" report "$tmp/nowhere"
expect_error "--size: '3x3'" "$tmp/st" "$bin" stability -o "$tmp/st" --size 3x3
expect_error "nowhere/plan.json: cannot open" "$tmp/merged" "$bin" sweep --merge "$tmp/nowhere" -o "$tmp/merged"
# gl-info lists OSMesa, and Mesa's EGL software device where EGL is there.
out=$("$bin" gl-info)
echo "$out" | grep >/dev/null -- '--gl osmesa .*llvmpipe.*4\.5' && ok || bad "gl-info: no OSMesa line: $out"
if ldconfig -p | grep -q 'libEGL_mesa'; then
  echo "$out" | grep >/dev/null -- '--gl egl --gpu 0 .*llvmpipe' && echo "$out" | grep >/dev/null -- '--gl egl --gpu surfaceless .*llvmpipe' \
    && ok || bad "gl-info: Mesa's EGL device or surfaceless platform missing: $out"
else
  skip "libEGL_mesa is missing (libegl-mesa0): gl-info's EGL lines are not checked"
fi
"$bin" gl-info --json | python3 -c "import json,sys; d=json.load(sys.stdin); sys.exit(0 if d and d[0]['renderer'] else 1)" \
  && ok || bad "gl-info --json"
expect_error "--gl: 'vulkan'" "$tmp/v.exr" "$bin" render "$scene" --gl vulkan -o "$tmp/v.exr"

# A failed write keeps the file the user had.
echo keep > "$tmp/keep.exr"
"$bin" render "$tmp/broken.gltf" -o "$tmp/keep.exr" 2>/dev/null
[ "$(cat "$tmp/keep.exr")" = keep ] && ok || bad "an existing output was overwritten by a failed run"

finish
