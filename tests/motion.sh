#!/usr/bin/env bash
# AO in motion (metrics/README.md, "In motion"): render --path and reference
# --path through the bundled room, judged by ssaoval motion. A still camera
# with the design's fixed tile reads flicker 0 exactly, and the tile drawn
# anew each frame flickers; a pan measures flicker above what the truth's
# own change leaves unresolved; a frame reproduces alone; and every join and
# path file is checked.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
room=$root/scenes/bundled/room.gltf
cat > "$tmp/still.json" <<'JSON'
{"keyframes": [{"t": 0, "look_from": [0, 1.6, 2.3], "look_at": [0, 1.0, 0]}], "frames": 3, "fps": 24}
JSON
cat > "$tmp/pan.json" <<'JSON'
{"keyframes": [{"t": 0, "look_from": [-0.6, 1.6, 2.3], "look_at": [-0.3, 1.0, 0]},
               {"t": 1, "look_from": [0.6, 1.6, 2.3], "look_at": [0.3, 1.0, 0]}],
 "frames": 6, "fps": 5, "interpolation": "catmull-rom"}
JSON
val() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }

# A still camera: one reference (the same camera, the same samples), the
# fixed tile draws the same image: 0 exactly; a tile per frame does not.
"$bin" reference "$room" --path "$tmp/still.json" --size 96x54 --spp 64 -o "$tmp/sref" > /dev/null 2>&1 \
  && "$bin" render "$room" --path "$tmp/still.json" --size 96x54 --blur off -o "$tmp/sfix" > /dev/null 2>&1 \
  && "$bin" render "$room" --path "$tmp/still.json" --size 96x54 --blur off --noise-per-frame -o "$tmp/snpf" > /dev/null 2>&1 \
  && "$bin" motion "$tmp/sfix" "$tmp/sref" --json "$tmp/sfix.json" > /dev/null \
  && "$bin" motion "$tmp/snpf" "$tmp/sref" --json "$tmp/snpf.json" > /dev/null && ok || bad "the still path did not run"
[ "$(val "$tmp/sfix.json" 'd["flicker"]["value"]')" = 0 ] && ok || bad "still camera, fixed tile: flicker $(val "$tmp/sfix.json" 'd["flicker"]')"
python3 - "$tmp/snpf.json" <<'PY' && ok || bad "still camera, a tile per frame: $(cat "$tmp/snpf.json")"
import json, sys
f = json.load(open(sys.argv[1]))["flicker"]
sys.exit(0 if f["value"] > 0.01 and len(f["pairs"]) == 2 else 1)
PY

# A pan: every frame scored, every pair of consecutive frames and of frames
# half the path apart; the truth's own change resolved below the flicker.
"$bin" reference "$room" --path "$tmp/pan.json" --size 96x54 --spp 128 -o "$tmp/ref" > /dev/null 2>&1 \
  && "$bin" render "$room" --path "$tmp/pan.json" --size 96x54 -o "$tmp/def" > /dev/null 2>&1 \
  && "$bin" motion "$tmp/def" "$tmp/ref" --json "$tmp/def.json" > "$tmp/def.out" && ok || bad "the pan did not run"
python3 - "$tmp/def.json" <<'PY' && ok || bad "pan: $(head -c 600 "$tmp/def.json")"
import json, sys
d = json.load(open(sys.argv[1]))
f, c = d["flicker"], d["consistency"]
ok = d["frames"] == 6 and len(d["per_frame"]) == 6 and len(f["pairs"]) == 5 and len(c["pairs"]) == 3
ok &= all(p["pixels"] > 1000 for p in f["pairs"]) and f["value"] > 0 and f["truth_excess"] < f["value"]
ok &= all(0 < e["rmse"] < 1 for e in d["per_frame"]) and d["error"]["worst_rmse"] >= d["error"]["mean_rmse"]
# The truth is view-independent within its error bars: a point's reference
# AO in two frames differs by more than 3 standard errors (plus 1/512) at
# about as many points as noise alone makes (0.27%; 0.3% measured), 1% at
# most with the room's creases at 96x54.
ok &= f["truth_rejected"] <= 0.01 and c["truth_rejected"] <= 0.01
sys.exit(0 if ok else 1)
PY
grep -q "^flicker  " "$tmp/def.out" && ok || bad "motion prints no flicker: $(cat "$tmp/def.out")"
# --gif: the frames playing, SSAO, reference and error side by side.
"$bin" motion "$tmp/def" "$tmp/ref" --gif "$tmp/def.gif" > /dev/null \
  && oiiotool --info "$tmp/def.gif" 2>/dev/null | grep -qE "288 x +54" \
  && [ "$(oiiotool --info -v "$tmp/def.gif" 2>/dev/null | grep -c '6 subimages')" = 1 ] && ok \
  || bad "--gif: $(oiiotool --info -v "$tmp/def.gif" 2>&1 | head -3)"
expect_error "GIF" "$tmp/x.png" "$bin" motion "$tmp/def" "$tmp/ref" --gif "$tmp/x.png"
# ... held in memory until written: a folder that says 100000 frames is
# refused before it takes 4 GiB.
for d in def ref; do
  cp -r "$tmp/$d" "$tmp/big$d"
  python3 -c "import json,sys; f=sys.argv[1]; d=json.load(open(f)); d['frames']=100000; json.dump(d, open(f,'w'))" "$tmp/big$d/frames.json"
done
expect_error "--gif: 100000 frames of 96x54 would hold" "$tmp/big.gif" "$bin" motion "$tmp/bigdef" "$tmp/bigref" --gif "$tmp/big.gif"
# A frame reproduces alone (its camera and its tile are in its record).
"$bin" render "$room" --path "$tmp/pan.json" --size 96x54 --noise-per-frame -o "$tmp/npf" > /dev/null 2>&1 \
  && "$bin" reproduce "$tmp/npf/frame-0004.exr" -o "$tmp/again.exr" > /dev/null 2>&1 && ok \
  || bad "a frame of --noise-per-frame does not reproduce"
"$bin" reproduce "$tmp/ref/frame-0002.exr" -o "$tmp/again_ref.exr" > /dev/null 2>&1 && ok || bad "a reference frame does not reproduce"

# Accumulation (off in the design): a tile per frame without blur
# flickers; blended with the last frame's result (weight 0.3 for this
# frame's) it flickers less, against a truth fine enough to resolve it (at
# 128 spp the truth's noise on a frame difference, 0.0085, is most of the
# accumulation's raw change, 0.0096: not measured; at 1024 spp it reads
# 0.0079, where 128 spp had taken off too much and read 0.0045). Its first frame reproduces; a later one, made
# from the frames before it, says it cannot alone.
"$bin" render "$room" --path "$tmp/pan.json" --size 96x54 --noise-per-frame --blur off -o "$tmp/raw" > /dev/null 2>&1 \
  && "$bin" render "$room" --path "$tmp/pan.json" --size 96x54 --noise-per-frame --blur off --accumulate 0.3 -o "$tmp/acc" > /dev/null 2>&1 \
  && "$bin" reference "$room" --path "$tmp/pan.json" --size 96x54 --spp 1024 -o "$tmp/ref1024" > /dev/null 2>&1 \
  && "$bin" motion "$tmp/raw" "$tmp/ref1024" --json "$tmp/raw.json" > /dev/null && "$bin" motion "$tmp/acc" "$tmp/ref1024" --json "$tmp/acc.json" > /dev/null \
  && ok || bad "accumulation did not run"
python3 - "$tmp/raw.json" "$tmp/acc.json" <<'PY' && ok || bad "accumulation does not lower flicker: $(grep -o '"flicker": {"value": [^,]*' "$tmp/raw.json" "$tmp/acc.json")"
import json, sys
raw, acc = (json.load(open(f))["flicker"]["value"] for f in sys.argv[1:])
sys.exit(0 if acc < 0.75 * raw else 1)
PY
"$bin" reproduce "$tmp/acc/frame-0000.exr" -o "$tmp/acc0.exr" > /dev/null 2>&1 && ok || bad "an accumulation's first frame does not reproduce"
expect_error "not a command this ssaoval re-runs" "$tmp/acc3.exr" "$bin" reproduce "$tmp/acc/frame-0003.exr" -o "$tmp/acc3.exr"
expect_error "--accumulate: 1.5 is not in (0, 1]" "$tmp/w" "$bin" render "$room" --path "$tmp/pan.json" --accumulate 1.5 -o "$tmp/w"

# A shader of one's own sees the frame and both frames' matrices: this one
# writes u_frame / 10, plus 0.05 where the camera moved since the last
# frame (on the first, the last frame's matrix is this frame's).
cat > "$tmp/frame.frag" <<'GLSL'
#version 450 core
uniform int u_frame;
uniform mat4 u_view_proj, u_prev_view_proj;
in vec2 v_uv;
layout(location = 0) out float o_ao;
void main() { o_ao = 0.1 * float(u_frame) + (u_view_proj == u_prev_view_proj ? 0.0 : 0.05); }
GLSL
sed "s|shader=ao ao=yes inputs=DepthBuffer output=AORaw:r32f|shader=ao ao=yes inputs=DepthBuffer output=AORaw:r32f fragment=$tmp/frame.frag|" \
  "$root/ssao/default.pipe" > "$tmp/frame.pipe"
"$bin" render "$room" --path "$tmp/pan.json" --size 32x18 --pipe "$tmp/frame.pipe" -o "$tmp/uf" > /dev/null 2>&1 \
  && python3 - "$tmp/uf" <<'PY' && ok || bad "u_frame and the matrices: $(oiiotool "$tmp/uf/frame-0002.exr" --ch ao --printstats 2>&1 | grep -i 'max')"
import re, subprocess, sys
for k, want in ((0, 0.0), (1, 0.15), (2, 0.25)):
    out = subprocess.run(["oiiotool", f"{sys.argv[1]}/frame-{k:04d}.exr", "--ch", "ao", "--printstats"],
                         capture_output=True, text=True).stdout
    lo = float(re.search(r"Stats Min: ([-0-9.e]+)", out).group(1))
    hi = float(re.search(r"Stats Max: ([-0-9.e]+)", out).group(1))
    if abs(lo - want) > 1e-6 or abs(hi - want) > 1e-6:
        sys.exit(1)
PY

# A glTF camera's own animation as the path (tests/views/gen_animated.py):
# its parent slides x from 0 to 2 over a second (LINEAR: 2t; CUBICSPLINE
# with flat tangents: a smoothstep, 2(3t^2 - 2t^3)) and it turns 90 degrees
# left at t = 0.5 (STEP); each frame records where the camera was.
printf '{"camera": "cam", "animation": 0, "frames": 5, "fps": 4}' > "$tmp/anim_path.json"
# With the turn LINEAR, it is slerped: 45 degrees at t = 0.25.
for interp in "LINEAR STEP" "CUBICSPLINE STEP" "LINEAR LINEAR"; do
  python3 "$root/tests/views/gen_animated.py" "$tmp/anim.gltf" $interp
  rm -rf "$tmp/anim"
  "$bin" render "$tmp/anim.gltf" --path "$tmp/anim_path.json" --size 32x18 --radius 0.3 -o "$tmp/anim" > /dev/null 2>&1 \
    && python3 - "$tmp/anim" $interp <<'PY' && ok || bad "the glTF animation's poses ($interp): $(cat "$tmp/anim/frame-0001.json" 2>/dev/null | head -c 300)"
import json, math, re, sys
d, interp, turn = sys.argv[1:]
for k in range(5):
    t = k / 4
    cam = json.load(open(f"{d}/frame-{k:04d}.json"))["ssaoval.camera"]
    eye = [float(x) for x in re.search(r"eye=([^ ]+)", cam).group(1).split(",")]
    fwd = [float(x) for x in re.search(r"forward=([^ ]+)", cam).group(1).split(",")]
    x = 2 * t if interp == "LINEAR" else 2 * (3 * t * t - 2 * t ** 3)
    a = (math.pi / 2) * (min(t / 0.5, 1) if turn == "LINEAR" else (0 if t < 0.5 else 1))
    want_fwd = [-math.sin(a), 0, -math.cos(a)]
    if abs(eye[0] - x) > 1e-9 or abs(eye[1] - 1.6) > 1e-9 or abs(eye[2] - 3) > 1e-9:
        sys.exit(1)
    # The file holds the turn's quaternion in float: sin 45 degrees to 6e-8.
    if max(abs(a - b) for a, b in zip(fwd, want_fwd)) > 1e-6:
        sys.exit(1)
PY
done
printf '{"camera": "cam", "animation": 3, "frames": 5, "fps": 4}' > "$tmp/anim3.json"
expect_error "animations: animation 3 does not exist" "$tmp/a3" "$bin" render "$tmp/anim.gltf" --path "$tmp/anim3.json" --radius 0.3 -o "$tmp/a3"
printf '{"camera": "nope", "animation": 0, "frames": 5, "fps": 4}' > "$tmp/anim4.json"
expect_error "has no camera named 'nope'" "$tmp/a4" "$bin" render "$tmp/anim.gltf" --path "$tmp/anim4.json" --radius 0.3 -o "$tmp/a4"

# Joins: a folder without its index, another path, a path file's fields.
mkdir -p "$tmp/half" && cp "$tmp/def/frame-0000.exr" "$tmp/half/"
expect_error "no frames.json" "$tmp/x.json" "$bin" motion "$tmp/half" "$tmp/ref" --json "$tmp/x.json"
expect_error "has 6 frames" "$tmp/x.json" "$bin" motion "$tmp/def" "$tmp/sref" --json "$tmp/x.json"
"$bin" render "$room" --path "$tmp/pan.json" --size 64x36 -o "$tmp/small" > /dev/null 2>&1
expect_error "the size differs" "$tmp/x.json" "$bin" motion "$tmp/small" "$tmp/ref" --json "$tmp/x.json"
cp -r "$tmp/def" "$tmp/other" && cp "$tmp/sref/frame-0000.exr" "$tmp/other/frame-0001.exr"
expect_error "camera differ" "$tmp/x.json" "$bin" motion "$tmp/other" "$tmp/ref" --json "$tmp/x.json"
printf '{"keyframes": [{"t": 0, "look_from": [0, 1.6, 2], "look_at": [0, 1, 0]}, {"t": 0, "look_from": [1, 1.6, 2], "look_at": [0, 1, 0]}], "frames": 2}' > "$tmp/walk.json"
expect_error "walk.json: path.keyframes[1].t: 0, not after" "$tmp/w" "$bin" render "$room" --path "$tmp/walk.json" -o "$tmp/w"
expect_error "no --camera, --look-from" "$tmp/w" "$bin" reference "$room" --path "$tmp/pan.json" --look-from 0,1,2 --look-at 0,1,0 -o "$tmp/w"
finish
