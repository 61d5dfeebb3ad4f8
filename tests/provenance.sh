#!/usr/bin/env bash
# Provenance and integrity: every output says what produced it, a render
# and a reference re-made from their own record are the same pixels, and
# every command that joins outputs refuses what does not belong together,
# with one line and exit 2 and nothing written.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
scenes=$root/scenes/bundled

meta() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$@"; }

# ---- the record, and re-making an image from it ---------------------------
"$bin" render "$scenes/room.gltf" --size 96x54 --kernel 16 --noise off --reproducible -o "$tmp/a.exr" 2>/dev/null \
  && ok || bad "render failed"
# The camera is recorded in world coordinates: the room's camera is at y = 1.6.
case "$(meta "$tmp/a.json" ssaoval.camera)" in *"eye=0,1.6"*) ok ;; *) bad "camera not in world coordinates: $(meta "$tmp/a.json" ssaoval.camera)" ;; esac
for k in ssaoval.version ssaoval.scene_hash ssaoval.shader_hash ssaoval.gl_renderer ssaoval.kernel ssaoval.reproduce; do
  [ -n "$(meta "$tmp/a.json" "$k" 2>/dev/null)" ] && ok || bad "render record lacks $k"
done
cmd=$(meta "$tmp/a.json" ssaoval.reproduce)
eval "\"$bin\" ${cmd#ssaoval } --reproducible -o \"$tmp/b.exr\"" 2>/dev/null && idiff -q "$tmp/a.exr" "$tmp/b.exr" >/dev/null \
  && ok || bad "render from its own record differs: $cmd"
"$bin" compare "$tmp/a.exr" "$tmp/b.exr" > /dev/null && ok || bad "compare refuses an image re-made from its record"

"$bin" reference "$scenes/corner.gltf" --size 48x27 --stderr 0.05 --max-spp 256 --reproducible -o "$tmp/r1.exr" 2>/dev/null \
  && ok || bad "reference failed"
cmd=$(iinfo -v "$tmp/r1.exr" | sed -n 's/^ *ssaoval.reproduce: "\(.*\)"$/\1/p')
[ -n "$cmd" ] && eval "\"$bin\" ${cmd#ssaoval } --reproducible -o \"$tmp/r2.exr\"" 2>/dev/null && idiff -q "$tmp/r1.exr" "$tmp/r2.exr" >/dev/null \
  && ok || bad "reference from its own record differs: $cmd"

# ---- compare checks what it joins -----------------------------------------
"$bin" reference "$scenes/room.gltf" --size 96x54 --spp 32 --auto-camera -o "$tmp/other.exr" 2>/dev/null
expect_error "camera differ" "$tmp/c.json" "$bin" compare "$tmp/a.exr" "$tmp/other.exr" --json "$tmp/c.json"
"$bin" compare "$tmp/a.exr" "$tmp/other.exr" --force > /dev/null 2>&1 && ok || bad "--force does not compare anyway"
"$bin" reference "$scenes/room.gltf" --size 96x54 --spp 32 --radius 0.25 -o "$tmp/r025.exr" 2>/dev/null
expect_error "radius" "$tmp/c.json" "$bin" compare "$tmp/a.exr" "$tmp/r025.exr" --json "$tmp/c.json"
"$bin" reference "$scenes/corner.gltf" --size 96x54 --spp 32 -o "$tmp/corner.exr" 2>/dev/null
expect_error "scene files" "$tmp/c.json" "$bin" compare "$tmp/a.exr" "$tmp/corner.exr" --json "$tmp/c.json"
# A channel that is not AO (a preview's mask) is no comparison: exit 2 and
# no JSON. (No valid pixel at all: tests/verdicts.sh.)
"$bin" preview "$scenes/room.gltf" --size 96x54 --look-from 0,50,0 --look-at 0,100,0 --up 0,0,1 -o "$tmp/sky.exr" 2>/dev/null
expect_error "channel 'mask' is not AO" "$tmp/sky.json" "$bin" compare "$tmp/sky.exr" "$tmp/sky.exr" --json "$tmp/sky.json" --channel mask --ref-channel mask
# A bad heatmap path writes no JSON either.
expect_error "no folder" "$tmp/j.json" "$bin" compare "$tmp/a.exr" "$tmp/b.exr" --json "$tmp/j.json" --heatmap /nonexistent/h.png

# ---- images from other engines: sRGB PNGs, inverted AO, missing channels ---
"$bin" reference "$scenes/corner.gltf" --size 48x27 --spp 256 -o "$tmp/cref.exr" 2>/dev/null
iinfo -v "$tmp/cref.exr" > /dev/null || bad "no reference"
# An 8-bit PNG as another engine writes it: the AO sRGB-encoded, no colour
# space said; and one that stores occlusion instead of visibility.
python3 - "$tmp/cref.exr" "$tmp" <<'PY'
import subprocess, sys, struct, zlib
ref, tmp = sys.argv[1], sys.argv[2]
# The reference's ao channel as text, through OpenImageIO's tools.
out = subprocess.run(["oiiotool", ref, "--ch", "ao", "-o", tmp + "/ao.txt.exr"], capture_output=True)
vals = subprocess.run(["oiiotool", "--dumpdata:empty=1", tmp + "/ao.txt.exr"], capture_output=True, text=True).stdout
px = [float(l.split(":")[-1]) for l in vals.splitlines() if l.strip().startswith("Pixel")]
def srgb(v):
    return 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055
def png(path, values, w=48, h=27):
    raw = b"".join(b"\0" + bytes(int(round(255 * min(1, max(0, values[y * w + x])))) for x in range(w)) for y in range(h))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) +
                           chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
png(tmp + "/engine.png", [srgb(v) for v in px])
png(tmp + "/inverted.png", [srgb(1 - v) for v in px])
PY
out=$("$bin" compare "$tmp/engine.png" "$tmp/cref.exr" 2>&1)
echo "$out" | grep >/dev/null "sRGB to linear" && ok || bad "compare did not say it decodes sRGB: $out"
rmse=$(echo "$out" | sed -n 's/.*rmse \([0-9.]*\) .*/\1/p' | head -1)
lin=$("$bin" compare "$tmp/engine.png" "$tmp/cref.exr" --decode linear 2>&1 | sed -n 's/.*rmse \([0-9.]*\) .*/\1/p' | head -1)
python3 -c "import sys; a, b = float('$rmse'), float('$lin'); sys.exit(0 if a < 0.01 and b > 3 * a else 1)" \
  && ok || bad "sRGB decoding: rmse $rmse decoded, $lin as stored (want < 0.01 and far more)"
"$bin" compare "$tmp/inverted.png" "$tmp/cref.exr" 2>&1 >/dev/null | grep -q "looks inverted" && ok || bad "no warning for an inverted image"
expect_error "(it has " "" "$bin" compare "$tmp/a.exr" "$tmp/b.exr" --channel occlusion

# ---- values are used or refused -------------------------------------------
expect_error "--yfov" "$tmp/y.exr" "$bin" preview "$scenes/room.gltf" --look-from 0,1,2 --look-at 0,1,0 --yfov 0 -o "$tmp/y.exr"
expect_error "must end in .exr" "$tmp/a.txt" "$bin" render "$scenes/room.gltf" -o "$tmp/a.txt"
expect_error "must end in .png" "$tmp/q.exr" "$bin" reference "$scenes/corner.gltf" --size 8x8 --png "$tmp/q.jpg" -o "$tmp/q.exr"
msg=$("$bin" reference "$scenes/corner.gltf" --size 16x9 --stderr 0.1 --max-spp 100 -o "$tmp/m.exr" 2>&1 >/dev/null)
echo "$msg" | grep >/dev/null -- "--max-spp 100 is used as 64" && ok || bad "--max-spp rounding not announced: $msg"

# ---- extras are validated -------------------------------------------------
python3 - "$scenes/corner.gltf" "$tmp/big.gltf" <<'PY'
import json, sys, shutil, os
d = json.load(open(sys.argv[1]))
d["scenes"][0]["extras"]["ssaoval"]["ao_radius"] = "big"
shutil.copy(os.path.join(os.path.dirname(sys.argv[1]), d["buffers"][0]["uri"]),
            os.path.join(os.path.dirname(sys.argv[2]), "big.bin"))
d["buffers"][0]["uri"] = "big.bin"
json.dump(d, open(sys.argv[2], "w"))
PY
expect_error "scenes[0].extras.ssaoval.ao_radius" "$tmp/big.exr" "$bin" render "$tmp/big.gltf" -o "$tmp/big.exr"

# ---- sweeps: everything checked before anything is written ----------------
cat > "$tmp/s.json" <<JSON
{"size": [48, 27], "scenes": [{"file": "$scenes/corner.gltf"}, {"file": "$scenes/room.gltf", "camera": "nope"}],
 "ssao": {"kernel": [8], "noise": [4], "blur": [4], "repeat": 1, "seed": [1, 2, 3, 4]},
 "reference": {"stderr": 0.05, "max_spp": 64}, "converged": {"kernel": 64}}
JSON
expect_error "s.json: scenes[1].camera" "$tmp/sw" "$bin" sweep "$tmp/s.json" -o "$tmp/sw"
sed 's/, "camera": "nope"//' "$tmp/s.json" > "$tmp/ok.json"
"$bin" sweep "$tmp/ok.json" -o "$tmp/sw" > /dev/null 2>&1 && ok || bad "sweep failed"
python3 - "$tmp/sw" <<'PY' && ok || bad "plan.json or results.json rows lack their provenance"
import json, sys
p = json.load(open(sys.argv[1] + "/plan.json"))
r = json.load(open(sys.argv[1] + "/results.json"))["rows"]
ok = all(s["scene_hash"] and "eye=" in s["camera_world"] for s in p["scenes"]) and p["version"]
ok = ok and all(x["provenance"]["scene_hash"] and x["provenance"]["shader_hash"] and
                x["provenance"]["reference"]["stderr_rule"] for x in r)
sys.exit(0 if ok else 1)
PY
# --resume refuses a plan that differs in anything that changes results.
sed 's/\[48, 27\]/[32, 18]/' "$tmp/ok.json" > "$tmp/size.json"
expect_error "size: 32x18 here, 48x27 there" "" "$bin" sweep "$tmp/size.json" -o "$tmp/sw" --resume
sed 's/"seed": \[1, 2, 3, 4\]/"seed": 7/' "$tmp/ok.json" > "$tmp/seed.json"
expect_error "ssao.seed" "" "$bin" sweep "$tmp/seed.json" -o "$tmp/sw" --resume
sed 's/"stderr": 0.05/"stderr": 0.04/' "$tmp/ok.json" > "$tmp/ref.json"
expect_error "reference: stderr" "" "$bin" sweep "$tmp/ref.json" -o "$tmp/sw" --resume
"$bin" sweep "$tmp/ok.json" -o "$tmp/sw" --resume > "$tmp/res.out" 2>&1 && grep -q "0 rendered" "$tmp/res.out" \
  && ok || bad "a resume of the same plan redid points: $(cat "$tmp/res.out")"

# --merge refuses shards of different sweeps and counts what is missing.
"$bin" sweep "$tmp/ok.json" -o "$tmp/s1" --shard 1/2 --cache "$tmp/sw/cache" > /dev/null 2>&1
"$bin" sweep "$tmp/size.json" -o "$tmp/s2" --shard 2/2 --cache "$tmp/sw/cache" > /dev/null 2>&1
expect_error "not the plan of" "$tmp/m" "$bin" sweep --merge "$tmp/s1" "$tmp/s2" -o "$tmp/m"
msg=$("$bin" sweep --merge "$tmp/s1" -o "$tmp/m1" 2>&1 >/dev/null)
echo "$msg" | grep >/dev/null "planned points are missing" && ok || bad "merge of one shard says nothing: $msg"
# report refuses a folder with missing points, and writes nothing.
expect_error "points are missing" "$tmp/m1/index.html" "$bin" report "$tmp/m1"
[ ! -e "$tmp/m1/report" ] && ok || bad "report left report/ behind"

# gate --baseline refuses a baseline of another plan, and a missing point.
printf '{"gates": [{"regression": {"rmse": {"relative": 0.1}}}]}' > "$tmp/g.json"
"$bin" sweep "$tmp/size.json" -o "$tmp/sz" --cache "$tmp/sw/cache" > /dev/null 2>&1
expect_error "the baseline comes from another plan" "" "$bin" gate "$tmp/g.json" "$tmp/sz" --baseline "$tmp/sw"
mkdir -p "$tmp/lack" && cp "$tmp/sw/plan.json" "$tmp/lack/"
python3 - "$tmp/sw/results.json" "$tmp/lack/results.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
default = {r["id"] for r in d["rows"] if r["is_default"]}  # the default's setting, every seed
d["rows"] = [r for r in d["rows"] if r["seeds"]["of"] not in default]
json.dump(d, open(sys.argv[2], "w"))
PY
expect_error "no point" "" "$bin" gate "$tmp/g.json" "$tmp/sw" --baseline "$tmp/lack"
# A results.json whose rows lack their scene is bad input, not a crash.
mkdir -p "$tmp/noscene" && cp "$tmp/sw/plan.json" "$tmp/noscene/"
python3 - "$tmp/sw/results.json" "$tmp/noscene/results.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for r in d["rows"]: r.pop("scene")
json.dump(d, open(sys.argv[2], "w"))
PY
printf '{"gates": [{"max": {"rmse": 1}}]}' > "$tmp/g2.json"
expect_error "rows[0]: expected an object with a scene and an id" "" "$bin" gate "$tmp/g2.json" "$tmp/noscene"

# The EGL backend in a sweep file gives the same numbers (both llvmpipe);
# a report refuses points timed on two renderers on one front.
if "$bin" gl-info | grep -q -- '--gl egl --gpu 0 .*llvmpipe'; then
  sed 's/"size": \[48, 27\],/"size": [48, 27], "gl": "egl", "gpu": 0,/' "$tmp/ok.json" > "$tmp/egl.json"
  "$bin" sweep "$tmp/egl.json" -o "$tmp/egl" --cache "$tmp/sw/cache" > /dev/null 2>&1 && ok || bad "egl sweep failed"
  python3 - "$tmp/sw" "$tmp/egl" <<'PY' && ok || bad "egl sweep metrics differ from osmesa's"
import json, sys
a, b = (sorted(json.load(open(d + "/results.json"))["rows"], key=lambda r: (r["scene"], r["id"])) for d in sys.argv[1:])
sys.exit(0 if [r["metrics"] for r in a] == [r["metrics"] for r in b] and
         all(r["gl_backend"] == "egl device 0" for r in b) else 1)
PY
else
  skip "no EGL device (Mesa's, libegl-mesa0): the EGL sweep is not checked"
fi
mkdir -p "$tmp/mixed" && cp -r "$tmp/sw/plan.json" "$tmp/sw/points" "$tmp/mixed/"
python3 - "$tmp/sw/results.json" "$tmp/mixed/results.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); d["rows"][-1]["gl_renderer"] = "NVIDIA H100/PCIe/SSE2"
json.dump(d, open(sys.argv[2], "w"))
PY
expect_error "one Pareto front of times needs one renderer" "$tmp/mixed/index.html" "$bin" report "$tmp/mixed"
expect_error "--gpu 9" "$tmp/g9.exr" "$bin" render "$scenes/corner.gltf" --gl egl --gpu 9 -o "$tmp/g9.exr"

# A sweep of one setting: a report without one-point plots, and nothing
# from gnuplot on the terminal (its log is in report/).
sed 's/"kernel": \[8\]/"kernel": [20]/' "$tmp/ok.json" > "$tmp/one.json"
"$bin" sweep "$tmp/one.json" -o "$tmp/one" --cache "$tmp/sw/cache" > /dev/null 2>&1
out=$("$bin" report "$tmp/one" 2>&1); rc=$?
[ $rc = 0 ] && [ "$(echo "$out" | wc -l)" = 1 ] && [ -e "$tmp/one/report/gnuplot.log" ] \
  && ok || bad "report of one setting: exit $rc: $out"
! ls "$tmp"/one/report/*-time.png "$tmp/one/report/all-time.png" >/dev/null 2>&1 && ok || bad "a plot of one point was drawn"

# Banding 0 at every setting (the open plane has no contours to band): the
# page says so, and gnuplot draws the panel without an "empty y range".
cat > "$tmp/flat.json" <<EOF
{"size": [64, 36], "scenes": [{"file": "$scenes/open_plane.gltf", "metrics": ["mae", "banding", "noise"]}],
 "ssao": {"kernel": [8, 20], "noise": [4], "blur": [4], "seed": 1, "repeat": 1},
 "reference": {"stderr": 0.05, "max_spp": 16}, "converged": {"kernel": 16}}
EOF
"$bin" sweep "$tmp/flat.json" -o "$tmp/flat" > /dev/null 2>&1 && "$bin" report "$tmp/flat" > /dev/null 2>&1 \
  && grep -q "Banding: 0 at every setting" "$tmp/flat/index.html" && [ -e "$tmp/flat/report/open_plane-kernel.png" ] \
  && ! grep -qi "empty y range" "$tmp/flat/report/gnuplot.log" && ok \
  || bad "banding 0 everywhere: the page or the plot: $(grep -i empty "$tmp/flat/report/gnuplot.log")"

# No nan or inf in anything a user reads.
"$bin" report "$tmp/sw" > /dev/null 2>&1 && ok || bad "report failed"
! grep -qiw "nan\|inf" "$tmp/sw/index.html" "$tmp/sw/results.csv" && ok || bad "nan/inf in the report or CSV"
! grep -q "NaN\|Infinity" "$tmp/sw/results.json" && ok || bad "NaN in results.json"
finish
