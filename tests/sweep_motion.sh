#!/usr/bin/env bash
# A sweep's camera paths (reports/README.md, "The sweep file";
# metrics/README.md, "In motion"): path views of the bundled room, their points
# drawn along the path by the built-in renderer and by a command, scored
# frame by frame against references of their own. A still path with the
# fixed tile reads flicker 0 exactly, a tile per frame flickers, the blur
# and accumulation lower the flicker, a command told each frame's camera
# reads what the built-in renderer reads; the rows, results.csv, the gate,
# the report, resume and every bad input are checked.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0 SSAOVAL_ALLOW_COMMANDS=1 # the wrapper is ours
room=$root/scenes/bundled/room.gltf
wrapper=$root/tests/engines/ssao_wrapper.sh
cat > "$tmp/still.json" <<'JSON'
{"keyframes": [{"t": 0, "look_from": [0, 1.6, 2.3], "look_at": [0, 1.0, 0]}], "frames": 3, "fps": 24}
JSON
cat > "$tmp/pan.json" <<'JSON'
{"keyframes": [{"t": 0.5, "look_from": [-0.6, 1.6, 2.3], "look_at": [-0.3, 1.0, 0]},
               {"t": 1.5, "look_from": [0.6, 1.6, 2.3], "look_at": [0.3, 1.0, 0]}],
 "frames": 8, "fps": 7, "interpolation": "catmull-rom"}
JSON
sweep_file() { # FILE [EXTRA VIEW JSON]
  cat > "$1" <<JSON
{"size": [96, 54],
 "scenes": [{"file": "$room", "name": "room", "params": ["blur", "noise_per_frame", "accumulate"],
             "views": [{"name": "still", "path": "$tmp/still.json"}, {"name": "pan", "path": "$tmp/pan.json"}$2]},
            {"file": "$root/scenes/bundled/corner.gltf", "params": ["blur"]}],
 "ssao": {"kernel": [20], "noise": [4], "blur": [4, "off"], "noise_per_frame": [false, true],
          "accumulate": ["off", 0.2], "grid": ["blur", "noise_per_frame", "accumulate"],
          "repeat": 1, "seed": [1, 2], "method": ["ssao", "wrapped"]},
 "renderers": {"wrapped": {"command": ["$wrapper", "ok", "$bin", "{scene}", "{out}", "{look_from}",
    "{look_at}", "{up}", "{yfov_deg}", "{near}", "{far}", "{width}", "{height}", "{radius}", "{kernel}",
    "{camera}"], "channel": "ao", "params": {"kernel": [20]}, "timeout": 120}},
 "reference": {"stderr": 0.02, "max_spp": 256, "path_stderr": 0.004, "path_max_spp": 2048}}
JSON
}
sweep_file "$tmp/s.json" ""
export WRAPPER_FRAMELOG=$tmp/frames.log
"$bin" sweep "$tmp/s.json" -o "$tmp/out" > /dev/null 2> "$tmp/err" && ok || bad "the sweep of paths: $(cat "$tmp/err")"
unset WRAPPER_FRAMELOG
python3 - "$tmp/out/results.json" "$tmp/frames.log" <<'PY' && ok || bad "the path views' rows"
import json, sys
rows = {(r["scene"], r["id"]): r for r in json.load(open(sys.argv[1]))["rows"]}
def m(scene, id, key="flicker"):
    return rows[(scene, id)]["metrics"][key]
D = "k20-rs1-n4-b4-smooth-d0.025"
# Still camera: one reference image per camera, the fixed tile the same
# image each frame: 0 exactly; a tile drawn each frame is not.
assert m("room-still", D) == 0 and m("room-still", "k20-rs1-n4-boff-smooth-d0.025") == 0
assert m("room-still", "k20-rs1-n4-boff-npf-smooth-d0.025") > 0.01
# The pan: the truth's noise on a frame difference under the flicker
# measured, and the flicker resolved above the truth's own change.
f = rows[("room-pan", D)]["motion"]["flicker"]
assert f["truth_noise"] < 0.5 * f["value"] and f["truth_excess"] < 0.5 * f["value"], f
# Over both seeds: no blur flickers more than the blur; accumulation takes
# a tile per frame's flicker down, and the fixed tile's.
def s(id):
    return rows[("room-pan", id)]["seeds"]["mean"]["flicker"]
assert s("k20-rs1-n4-boff-smooth-d0.025") > 1.3 * s(D), (s("k20-rs1-n4-boff-smooth-d0.025"), s(D))
assert s("k20-rs1-n4-boff-npf-acc0.2-smooth-d0.025") < 0.7 * s("k20-rs1-n4-boff-npf-smooth-d0.025")
assert s("k20-rs1-n4-b4-acc0.2-smooth-d0.025") < s(D)
# Every path row: its curves, its settings, every frame scored.
for (scene, id), r in rows.items():
    if scene == "corner":
        assert "motion" not in r and "flicker" not in r["metrics"] and "accumulate" not in r["settings"], id
        continue
    mo = r["motion"]
    n = 3 if scene == "room-still" else 8
    assert mo["frames"] == n and len(mo["per_frame_rmse"]) == n and len(mo["per_pair_flicker"]) == n - 1, id
    assert abs(r["metrics"]["path_rmse"] - sum(mo["per_frame_rmse"]) / n) < 1e-12, id
    assert r["metrics"]["path_rmse_worst"] == max(mo["per_frame_rmse"]), id
    assert " path=" in r["made_for"]["camera"] and "path_stderr=0.004" in r["made_for"]["reference"], id
    if not r["converged"] and not id.startswith("wrapped"):
        acc = 0.2 if "-acc0.2" in id else "off"
        assert r["settings"]["accumulate"] == acc and r["settings"]["noise_per_frame"] == ("-npf" in id), id
# The command, told each frame's camera: the same pixels as the built-in
# renderer's, so the same flicker; run once per frame (the convention
# check's one run aside), {frame} and {time} as the path has them.
for v in ("room-still", "room-pan"):
    w, b = rows[(v, "wrapped-rs1-kernel20")]["metrics"], rows[(v, D)]["metrics"]
    for k in ("flicker", "consistency", "path_rmse", "rmse"):
        if b[k] is not None:
            assert abs(w[k] - b[k]) < 1e-6, (v, k, w[k], b[k])
# (It reads {camera}: each of the two seeds runs the path.)
runs = [(int(f), float(t)) for f, t in (l.split() for l in open(sys.argv[2]))]
pan = [r for r in runs if r[1] >= 0.5 - 1e-9]
want = [(k, 0.5 + k / 7) for k in range(8)] * 2
assert [f for f, _ in pan] == [f for f, _ in want] and all(abs(a[1] - b[1]) < 1e-12 for a, b in zip(pan, want)), pan
assert sorted(r for r in runs if 0 < r[1] < 0.5) == [(1, 1 / 24)] * 2 + [(2, 2 / 24)] * 2, runs
PY
# results.csv: the motion columns, filled on a path's rows, empty on a still view's.
python3 - "$tmp/out/results.csv" <<'PY' && ok || bad "results.csv's motion columns"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for k in ("flicker", "consistency", "path_rmse", "path_rmse_worst", "accumulate", "noise_per_frame"):
    assert k in rows[0], k
assert all(r["flicker"] == "" for r in rows if r["scene"] == "corner")
assert all(r["flicker"] != "" for r in rows if r["scene"] == "room-pan")
PY
# Each setting's first seed keeps its frames (what the report plays).
python3 - "$tmp/out" <<'PY' && ok || bad "the frames of the design default"
import re, subprocess, sys
d = sys.argv[1] + "/points/room-pan/"
info = subprocess.run(["oiiotool", "--info", "-v", d + "k20-rs1-n4-b4-smooth-d0.025.frames.exr"],
                      capture_output=True, text=True).stdout
size = re.search(r":\s*(\d+)\s*x\s*(\d+), 3 channel", info)
assert size and size.groups() == ("96", "432") and 'ssaoval.frames: "8"' in info, info
PY
[ ! -e "$tmp/out/points/room-pan/k20-rs1-n4-b4-smooth-d0.025-s2.frames.exr" ] && ok || bad "a further seed's frames"

# The gate: flicker a metric like any, measured on path views alone.
cat > "$tmp/g.json" <<'JSON'
{"gates": [{"name": "flicker", "scene": "room-pan", "select": {"is_default": true}, "max": {"flicker": 0.5}},
           {"name": "accumulated", "scene": "room-pan", "select": {"accumulate": 0.2, "noise_per_frame": true}, "max": {"consistency": 0.5}}]}
JSON
"$bin" gate "$tmp/g.json" "$tmp/out" > "$tmp/gate.out" 2>&1 && ok || bad "gate on flicker: $(cat "$tmp/gate.out")"
sed -i 's/"flicker": 0.5/"flicker": 0.0001/' "$tmp/g.json"
"$bin" gate "$tmp/g.json" "$tmp/out" > "$tmp/gate.out" 2>&1; [ $? = 1 ] && ok || bad "a flicker over its limit passed: $(cat "$tmp/gate.out")"
cat > "$tmp/g2.json" <<'JSON'
{"gates": [{"name": "still view", "scene": "corner", "max": {"flicker": 1}}]}
JSON
"$bin" gate "$tmp/g2.json" "$tmp/out" > "$tmp/gate.out" 2>&1; [ $? != 0 ] && ok || bad "flicker on a still view passed"

# The report: its motion section, the frames playing, the curves.
"$bin" report "$tmp/out" > /dev/null 2>&1 && grep -q "In motion" "$tmp/out/index.html" \
  && grep -q 'report/room-pan-k20-rs1-n4-b4-smooth-d0.025-motion.gif' "$tmp/out/index.html" \
  && [ "$(head -c 6 "$tmp/out/report/room-pan-k20-rs1-n4-b4-smooth-d0.025-motion.gif")" = GIF89a ] \
  && grep -q "flicker per pair of frames" "$tmp/out/index.html" && ok || bad "the report's motion section"

# From the cache (the references of every frame, the converged twin's
# frames): the same numbers, every one.
"$bin" sweep "$tmp/s.json" -o "$tmp/again" --cache "$tmp/out/cache" > /dev/null 2>&1 && python3 - "$tmp/out" "$tmp/again" <<'PY' && ok || bad "a path view from the cache differs"
import json, sys
rows = [{(r["scene"], r["id"]): (r["metrics"], r.get("motion")) for r in json.load(open(d + "/results.json"))["rows"]}
        for d in sys.argv[1:]]
assert rows[0] == rows[1]
PY

# Shards merged: the frames come along, and the merged report plays them;
# a folder without a point's frames says so and plays no older GIF.
for k in 1 2; do
  "$bin" sweep "$tmp/s.json" -o "$tmp/sh$k" --shard $k/2 --cache "$tmp/out/cache" > /dev/null 2>&1 || bad "shard $k"
done
"$bin" sweep --merge "$tmp/sh1" "$tmp/sh2" -o "$tmp/merged" > /dev/null 2>&1 \
  && "$bin" report "$tmp/merged" > /dev/null 2>&1 \
  && [ -s "$tmp/merged/report/room-pan-k20-rs1-n4-b4-smooth-d0.025-motion.gif" ] && ok || bad "merged shards' frames"
rm "$tmp/merged/points/room-pan/k20-rs1-n4-b4-smooth-d0.025.frames.exr"
"$bin" report "$tmp/merged" > /dev/null 2>&1 && grep -q "its frames are not in this folder" "$tmp/merged/index.html" \
  && [ ! -e "$tmp/merged/report/room-pan-k20-rs1-n4-b4-smooth-d0.025-motion.gif" ] && ok || bad "frames missing: not said, or an old GIF kept"

# Resume: nothing again; another path is another plan.
"$bin" sweep "$tmp/s.json" -o "$tmp/out" --resume > "$tmp/resume.out" 2>&1 \
  && grep -q "0 rendered" "$tmp/resume.out" && ok || bad "resume: $(cat "$tmp/resume.out")"
sed -i 's/"frames": 8/"frames": 9/' "$tmp/pan.json"
expect_error "the camera path differs" "" "$bin" sweep "$tmp/s.json" -o "$tmp/out" --resume

# Bad input: named, one line, exit 2, nothing written.
sweep_file "$tmp/b1.json" ', {"name": "both", "path": "'"$tmp/still.json"'", "look_from": [0, 1, 2]}'
expect_error "scenes[0].views[2].look_from: a path view has a name and a path only" "$tmp/b1" \
  "$bin" sweep "$tmp/b1.json" -o "$tmp/b1"
sweep_file "$tmp/b2.json" ', {"path": "'"$tmp/still.json"'"}'
expect_error "scenes[0].views[2].name: a path view needs a name" "$tmp/b2" "$bin" sweep "$tmp/b2.json" -o "$tmp/b2"
echo '{"keyframes": [{"t": 1, "look_from": [0, 1, 2], "look_at": [0, 1, 0]}, {"t": 0, "look_from": [0, 1, 2], "look_at": [0, 1, 0]}], "frames": 2, "fps": 2}' > "$tmp/back.json"
sweep_file "$tmp/b3.json" ', {"name": "back", "path": "'"$tmp/back.json"'"}'
expect_error "back.json: path.keyframes[1].t" "$tmp/b3" "$bin" sweep "$tmp/b3.json" -o "$tmp/b3"
sweep_file "$tmp/b4.json" ""
sed -i 's/"accumulate": \["off", 0.2\]/"accumulate": [2]/' "$tmp/b4.json"
expect_error "ssao.accumulate[0]" "$tmp/b4" "$bin" sweep "$tmp/b4.json" -o "$tmp/b4"
sweep_file "$tmp/b5.json" ""
sed -i 's/"noise_per_frame": \[false, true\]/"noise_per_frame": [0]/' "$tmp/b5.json"
expect_error "ssao.noise_per_frame[0]: expected true or false" "$tmp/b5" "$bin" sweep "$tmp/b5.json" -o "$tmp/b5"

# A glTF camera's own animation as a path view (tests/views/gen_animated.py:
# its parent slides x from 0 to 2 over a second, and it turns 90 degrees
# left at half a second): the view's still camera is the last frame's.
python3 "$root/tests/views/gen_animated.py" "$tmp/anim.gltf" LINEAR STEP
cat > "$tmp/anim.json" <<JSON
{"size": [48, 27], "scenes": [{"file": "$tmp/anim.gltf", "radius": 0.3, "params": ["blur"],
  "views": [{"name": "rig", "path": {"camera": "cam", "animation": 0, "frames": 5, "fps": 4}}]}],
 "ssao": {"kernel": [8], "noise": [4], "blur": [4], "repeat": 1, "seed": 1},
 "reference": {"stderr": 0.05, "max_spp": 64, "path_stderr": 0.004, "path_max_spp": 2048}}
JSON
"$bin" sweep "$tmp/anim.json" -o "$tmp/anim" > /dev/null 2> "$tmp/err" && python3 - "$tmp/anim" <<'PY' && ok || bad "a glTF animation as a path view: $(cat "$tmp/err")"
import json, re, sys
plan = json.load(open(sys.argv[1] + "/plan.json"))
sc = plan["scenes"][0]
f = [float(x) for x in re.search(r"from=([^ ]+)", sc["pose"]).group(1).split(",")]
a = [float(x) for x in re.search(r"at=([^ ]+)", sc["pose"]).group(1).split(",")]
assert sc["frames"] == 5 and max(abs(x - y) for x, y in zip(f, [2, 1.6, 3])) < 1e-6, sc["pose"]
assert max(abs(x - y) for x, y in zip(a, [1, 1.6, 3])) < 1e-6, sc["pose"]  # facing -x: turned left
rows = json.load(open(sys.argv[1] + "/results.json"))["rows"]
assert all(r["motion"]["frames"] == 5 for r in rows)
PY
# One seed: the page says the flicker's spread is not measured.
"$bin" report "$tmp/anim" > /dev/null 2>&1 && grep -q "<b>one seed</b>: the flicker's spread over seeds is not measured" \
  "$tmp/anim/index.html" && ok || bad "one seed's flicker pick not qualified"
finish
