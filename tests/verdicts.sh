#!/usr/bin/env bash
# Verdicts you can bet on: no gate or report passes on incomplete, mixed or
# impossible results. Missing points, rows outside the plan, impossible
# values, regression limits with no baseline, a view that sees nothing, two
# sweeps in one folder, a reference channel of another radius, a cache
# entry copied over another's.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
corner=$root/scenes/bundled/corner.gltf

cat > "$tmp/toy.json" <<JSON
{"size": [48, 27], "scenes": [{"file": "$corner"}],
 "ssao": {"kernel": [8, 20], "noise": [4], "blur": [4], "repeat": 1, "seed": 1},
 "reference": {"stderr": 0.05, "max_spp": 32}, "converged": {"kernel": 32}}
JSON
"$bin" sweep "$tmp/toy.json" -o "$tmp/r" > /dev/null 2>&1 || bad "sweep failed"
printf '{"gates": [{"max": {"rmse": 1}}]}' > "$tmp/max.json"
"$bin" gate "$tmp/max.json" "$tmp/r" > /dev/null && ok || bad "a complete sweep does not pass"

# edited DIR PYTHON [FILE]: a copy of $tmp/r as DIR, its FILE (results.json)
# changed by the Python statements (d is the document).
edited() {
  rm -rf "$1"; cp -r "$tmp/r" "$1"
  python3 - "$1/${3:-results.json}" "$2" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
exec(sys.argv[2])
json.dump(d, open(sys.argv[1], "w"))
PY
}

# ---- complete or refused ----------------------------------------------------
edited "$tmp/gone" 'del d["rows"][1]'
expect_error "1 of 3 planned points have no result" "" "$bin" gate "$tmp/max.json" "$tmp/gone"
expect_error "1 of 3 planned points are missing" "" "$bin" report "$tmp/gone"
out=$("$bin" gate "$tmp/max.json" "$tmp/gone" --allow-missing --junit "$tmp/gone.xml"); rc=$?
[ $rc = 1 ] && echo "$out" | grep >/dev/null 'measured.*FAIL' && grep -q '<failure' "$tmp/gone.xml" && ok \
  || bad "--allow-missing: a missing point is not a failed check (exit $rc)"
edited "$tmp/extra" 'r = dict(d["rows"][0]); r["id"] = "k99-not-planned"; d["rows"].append(r)'
expect_error "k99-not-planned is not in plan.json" "" "$bin" gate "$tmp/max.json" "$tmp/extra"
expect_error "k99-not-planned is not in plan.json" "" "$bin" report "$tmp/extra"
edited "$tmp/dup" 'd["rows"].append(d["rows"][0])'
expect_error "appears twice" "" "$bin" gate "$tmp/max.json" "$tmp/dup"
# A setting's numbers over its seeds are its rows': an edited spread (which
# would widen a regression's allowance) is refused, by report and gate.
edited "$tmp/spread" 'd["rows"][1]["seeds"]["stderr"]["rmse"] = 1'
expect_error "rows[1].seeds (" "" "$bin" gate "$tmp/max.json" "$tmp/spread"
expect_error "not its setting's numbers over its seeds' rows" "" "$bin" report "$tmp/spread"
# A shard's half merged alone: merge writes and says so; gate refuses it.
"$bin" sweep "$tmp/toy.json" -o "$tmp/s1" --shard 1/2 > /dev/null 2>&1
"$bin" sweep --merge "$tmp/s1" -o "$tmp/m" > /dev/null 2> "$tmp/merge.err"
grep -q "planned points are missing" "$tmp/merge.err" && ok || bad "merge of one shard did not say points are missing"
expect_error "planned points have no result" "" "$bin" gate "$tmp/max.json" "$tmp/m"

# ---- another build is another experiment ----------------------------------------------
# A folder swept by another build (its plan records another build id): no
# resume into it, no merge with it; rows of two builds in one results set
# are refused.
rm -rf "$tmp/old"; cp -r "$tmp/r" "$tmp/old"
python3 - "$tmp/old/plan.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); d["build"] = "0123456789abcdef"; json.dump(d, open(sys.argv[1], "w"))
PY
expect_error "build: " "" "$bin" sweep "$tmp/toy.json" -o "$tmp/old" --resume
expect_error "build: " "$tmp/mixed" "$bin" sweep --merge "$tmp/r" "$tmp/old" -o "$tmp/mixed"
edited "$tmp/twobuilds" 'd["rows"][1]["provenance"]["build"] = "0123456789abcdef"'
expect_error "rows[1].provenance.build: 0123456789abcdef" "" "$bin" gate "$tmp/max.json" "$tmp/twobuilds"
grep -q '"build"' "$tmp/r/plan.json" && iinfo -v "$(ls "$tmp"/r/points/*/*.exr | head -1)" | grep -q 'ssaoval.build:' \
  && ok || bad "the build id is not recorded in plan.json and the EXR headers"

# ---- values checked on read ---------------------------------------------------
edited "$tmp/v1" 'd["rows"][0]["metrics"]["rmse"] = -0.5'
expect_error "rows[0].metrics.rmse: negative" "" "$bin" gate "$tmp/max.json" "$tmp/v1"
edited "$tmp/v2" 'd["rows"][0]["metrics"]["rmse"] = -1e308'
expect_error "rows[0].metrics.rmse: negative" "" "$bin" gate "$tmp/max.json" "$tmp/v2"
edited "$tmp/v3" 'd["rows"][0]["metrics"]["ssim"] = 1.5'
expect_error "rows[0].metrics.ssim: outside [-1, 1]" "" "$bin" gate "$tmp/max.json" "$tmp/v3"
edited "$tmp/v4" 'd["rows"][0]["metrics"]["valid_pixels"] = 10.5'
expect_error "rows[0].metrics.valid_pixels: not a non-negative integer" "" "$bin" gate "$tmp/max.json" "$tmp/v4"
edited "$tmp/v5" 'd["rows"][0]["fetches_per_pixel"] = "many"'
expect_error "rows[0].fetches_per_pixel: expected a non-negative number" "" "$bin" gate "$tmp/max.json" "$tmp/v5"
edited "$tmp/v6" 'd["points_missing"] = -5'
expect_error "points_missing: expected a non-negative integer" "" "$bin" gate "$tmp/max.json" "$tmp/v6"
edited "$tmp/v7" 'd["rows"][0]["metrics"] = None'
expect_error "rows[0].metrics: expected an object" "" "$bin" gate "$tmp/max.json" "$tmp/v7"
rm -rf "$tmp/v8"; cp -r "$tmp/r" "$tmp/v8"; printf '{"rows": []}' >> "$tmp/v8/results.json"
expect_error "text after the JSON document" "" "$bin" gate "$tmp/max.json" "$tmp/v8"

# plan.json is checked on read too: names safe as folder names (a merge
# writes points/NAME/), every point's settings through the flags' check.
plan_edited() { edited "$1" "$2" plan.json; }
plan_edited "$tmp/p1" 'd["scenes"][0]["name"] = ".."'
expect_error "scenes[0].name: not a file name" "" "$bin" gate "$tmp/max.json" "$tmp/p1"
plan_edited "$tmp/p2" 'd["points"][1]["noise"] = 999'
expect_error "--noise: 999 is outside 1..64" "" "$bin" report "$tmp/p2"
plan_edited "$tmp/p4" 'd["points"][1]["params"][0] = 0'
expect_error "--kernel: 0 is not an integer in 1..65536" "" "$bin" gate "$tmp/max.json" "$tmp/p4"
# A setting's value as given (20.5, not "20"); a plan of another format
# (before the method table, settings by field) refused by name.
plan_edited "$tmp/p5" 'd["points"][1]["params"][0] = 20.5'
expect_error "--kernel: 20.5 is not an integer in 1..65536" "" "$bin" report "$tmp/p5"
plan_edited "$tmp/p6" 'del d["format"]'
expect_error "plan.json: format: none, not 3" "" "$bin" gate "$tmp/max.json" "$tmp/p6"
expect_error "plan.json: format: none, not 3" "$tmp/p6r" "$bin" sweep --resume "$tmp/toy.json" -o "$tmp/p6"
# Format 2 (one converged twin per method, settings at its defaults) by its number.
plan_edited "$tmp/p7" 'd["format"] = 2'
expect_error "plan.json: format: 2, not 3" "" "$bin" report "$tmp/p7"
plan_edited "$tmp/p3" 'd["scenes"][0]["width"] = 100000'
expect_error "scenes[0].width, height: outside 1..16384" "$tmp/p3m" "$bin" sweep --merge "$tmp/p3" -o "$tmp/p3m"

# One table of limits (scene.h) for a flag and a sweep key: a yfov render
# takes, a sweep's view takes too (and at 179.95 degrees the two renderers
# then disagree on what is surface: refused as such, not scored).
"$bin" render "$corner" --look-from 1,1,1 --look-at 0,0,0 --yfov 179.95 --size 32x18 -o "$tmp/wide.exr" > /dev/null 2>&1 \
  && ok || bad "render refused --yfov 179.95"
cat > "$tmp/wide.json" <<JSON
{"size": [32, 18], "scenes": [{"file": "$corner", "views": [{"name": "w", "look_from": [1, 1, 1], "look_at": [0, 0, 0], "yfov": 179.95}]}],
 "ssao": {"kernel": [8], "repeat": 1, "seed": 1}, "reference": {"stderr": 0.1, "max_spp": 16}, "converged": {"kernel": 16}}
JSON
expect_error "disagree on what is surface" "" "$bin" sweep "$tmp/wide.json" -o "$tmp/wide"

# ---- no silent skips ------------------------------------------------------------
printf '{"gates": [{"max": {"rmse": 1}, "regression": {"rmse": {"relative": 0.05}}}]}' > "$tmp/reg.json"
expect_error "has regression or stable limits and no --baseline" "" "$bin" gate "$tmp/reg.json" "$tmp/r"
"$bin" gate "$tmp/reg.json" "$tmp/r" --skip-regression --junit "$tmp/skip.xml" > "$tmp/skip.out"; rc=$?
[ $rc = 0 ] && grep -q 'skipped' "$tmp/skip.out" && grep -q '<skipped message=' "$tmp/skip.xml" \
  && python3 -c "import xml.dom.minidom as m; m.parse('$tmp/skip.xml')" && ok \
  || bad "--skip-regression: no JUnit <skipped> (exit $rc)"

# JUnit: names without values (the same after a baseline update), unique,
# valid XML whatever a gate's name holds, a time on every testcase.
mkdir -p "$tmp/b1" "$tmp/b2"
for b in b1 b2; do cp "$tmp/r/plan.json" "$tmp/$b/"; done
edited "$tmp/b1" 'pass'; rm -rf "$tmp/b1/points"
cp "$tmp/r/results.json" "$tmp/b1/results.json"
# Every point's rmse 1% higher, collected again (a merge of the edited
# points): its seeds blocks are its rows' numbers.
cp -r "$tmp/r" "$tmp/b2src"
python3 - "$tmp/b2src" <<'PY'
import glob, json, sys
for f in glob.glob(sys.argv[1] + "/points/*/*.json"):
    r = json.load(open(f)); r["metrics"]["rmse"] *= 1.01; json.dump(r, open(f, "w"))
PY
rm -rf "$tmp/b2"; "$bin" sweep --merge "$tmp/b2src" -o "$tmp/b2" > /dev/null 2>&1 || bad "merge of the edited points"
python3 -c 'import json, sys; json.dump({"gates": [{"name": "ctl\x01<&>\"", "max": {"rmse": 1}, "regression": {"rmse": {"relative": 0.5}}}]}, open(sys.argv[1], "w"))' "$tmp/j.json"
"$bin" gate "$tmp/j.json" "$tmp/r" --baseline "$tmp/b1" --junit "$tmp/j1.xml" > /dev/null
"$bin" gate "$tmp/j.json" "$tmp/r" --baseline "$tmp/b2" --junit "$tmp/j2.xml" > /dev/null
python3 - "$tmp/j1.xml" "$tmp/j2.xml" <<'PY' && ok || bad "JUnit names hold values, repeat, or the XML is invalid"
import sys, xml.etree.ElementTree as E
names = []
for f in sys.argv[1:]:
    cases = E.parse(f).getroot().iter("testcase")
    names.append([(c.get("classname"), c.get("name")) for c in cases if c.get("time") is not None])
a, b = names
sys.exit(0 if a and a == b and len(set(a)) == len(a) else 1)
PY

# A baseline measured under other metric definitions (before banding saw
# blurred edges: no provenance.metrics) is not compared with.
mkdir -p "$tmp/b3"; cp "$tmp/r/plan.json" "$tmp/b3/"
python3 - "$tmp/r/results.json" "$tmp/b3/results.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for r in d["rows"]:
    del r["provenance"]["metrics"]
json.dump(d, open(sys.argv[2], "w"))
PY
expect_error "metrics follow definitions version 1" "" "$bin" gate "$tmp/j.json" "$tmp/r" --baseline "$tmp/b3"
edited "$tmp/twodefs" 'd["rows"][1]["provenance"]["metrics"] = 1'
expect_error "rows[1].provenance.metrics: 1, rows[0] has 3" "" "$bin" gate "$tmp/max.json" "$tmp/twodefs"

# Timing gates: the allowance comes from the two runs' spreads; times of
# another renderer or clock are not compared; a slow frame names no heatmap.
printf '{"gates": [{"regression": {"frame_seconds": {"relative": 0, "sigmas": 3}}}]}' > "$tmp/tg.json"
mkdir -p "$tmp/tb"; cp "$tmp/r/plan.json" "$tmp/tb/"
spread() { # FILE SCALE: each time times SCALE, its quartiles 10% either side over 5 rounds
  python3 - "$tmp/r/results.json" "$1" "$2" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for r in d["rows"]:
    t = r["timing"]; f = t["frame_seconds"] * float(sys.argv[3])
    t.update(frame_seconds=f, frame_q1=0.9 * f, frame_q3=1.1 * f, rounds=5)
json.dump(d, open(sys.argv[2], "w"))
PY
}
spread "$tmp/tb/results.json" 1.0
edited "$tmp/t3" 'pass'; spread "$tmp/t3/results.json" 1.03
"$bin" gate "$tmp/tg.json" "$tmp/t3" --baseline "$tmp/tb" > "$tmp/t3.out" && ok \
  || bad "3% slower within a 20% interquartile spread failed: $(grep FAIL "$tmp/t3.out" | head -1)"
# Beyond the rounds' spread and the run-to-run movement (0.15 of a time
# each side: reports/gate.h): 1.5x is within what identical runs do here,
# 2.5x is not.
edited "$tmp/t4" 'pass'; spread "$tmp/t4/results.json" 1.5
"$bin" gate "$tmp/tg.json" "$tmp/t4" --baseline "$tmp/tb" > "$tmp/t4.out" && ok \
  || bad "1.5x slower failed, though identical runs move that much: $(grep FAIL "$tmp/t4.out" | head -1)"
edited "$tmp/t4" 'pass'; spread "$tmp/t4/results.json" 2.5
"$bin" gate "$tmp/tg.json" "$tmp/t4" --baseline "$tmp/tb" > "$tmp/t4.out"; rc=$?
[ $rc = 1 ] && grep -q 'FAIL' "$tmp/t4.out" && grep -q 'frame time (process-cpu clock)' "$tmp/t4.out" && [ ! -d "$tmp/t4/gate" ] && ok \
  || bad "2.5x slower: exit $rc, or a heatmap named for a time"
edited "$tmp/t5" 'pass'
python3 - "$tmp/tb/results.json" "$tmp/tb2.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for r in d["rows"]:
    r["gl_renderer"] = "NVIDIA H100/PCIe/SSE2"
json.dump(d, open(sys.argv[2], "w"))
PY
mkdir -p "$tmp/tb2"; cp "$tmp/r/plan.json" "$tmp/tb2/"; mv "$tmp/tb2.json" "$tmp/tb2/results.json"
expect_error "times measured with gl_renderer" "" "$bin" gate "$tmp/tg.json" "$tmp/t5" --baseline "$tmp/tb2"
python3 - "$tmp/tb/results.json" "$tmp/tb3.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for r in d["rows"]:
    r["timing"]["clock"] = "glfinish-wall"
json.dump(d, open(sys.argv[2], "w"))
PY
mkdir -p "$tmp/tb3"; cp "$tmp/r/plan.json" "$tmp/tb3/"; mv "$tmp/tb3.json" "$tmp/tb3/results.json"
expect_error "times measured with timing.clock 'process-cpu', the baseline's with 'glfinish-wall'" "" \
  "$bin" gate "$tmp/tg.json" "$tmp/t5" --baseline "$tmp/tb3"
# One point of another machine (a merge of shards) is enough.
python3 - "$tmp/tb/results.json" "$tmp/tb4.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
timed = [r for r in d["rows"] if not r["converged"]]
timed[-1]["gl_renderer"] = "NVIDIA H100/PCIe/SSE2"
json.dump(d, open(sys.argv[2], "w"))
PY
mkdir -p "$tmp/tb4"; cp "$tmp/r/plan.json" "$tmp/tb4/"; mv "$tmp/tb4.json" "$tmp/tb4/results.json"
expect_error "times measured with gl_renderer" "" "$bin" gate "$tmp/tg.json" "$tmp/t5" --baseline "$tmp/tb4"
# The same baseline for an error limit alone is fine: only times need one clock.
"$bin" gate "$tmp/j.json" "$tmp/r" --baseline "$tmp/tb3" > /dev/null && ok || bad "an rmse gate refused a baseline of another clock"

# --update-baseline writes a baseline another machine can read: no absolute
# path of this one in it; and the update made is exit 0.
"$bin" gate "$tmp/max.json" "$tmp/r" --baseline "$tmp/newbase" --update-baseline > /dev/null; rc=$?
python3 - "$tmp/newbase" <<'PY' && [ $rc = 0 ] && ok || bad "the baseline holds absolute paths (exit $rc)"
import json, os, sys
plan = json.load(open(sys.argv[1] + "/plan.json"))
rows = json.load(open(sys.argv[1] + "/results.json"))["rows"]
paths = [s["path"] for s in plan["scenes"]] + [r["reference"] for r in rows] \
      + [r["provenance"]["reference"]["path"] for r in rows]
ok = all(not p.startswith("/") for p in paths)
# and the scene paths resolve from the baseline's folder
ok = ok and all(os.path.exists(os.path.join(sys.argv[1], s["path"])) for s in plan["scenes"])
sys.exit(0 if ok else 1)
PY

# ---- nothing measured, nothing passed ---------------------------------------------
cat > "$tmp/sky.json" <<JSON
{"size": [48, 27], "scenes": [{"file": "$corner", "views": [{"name": "sky", "look_from": [0, 1, 0], "look_at": [0, 50, 0.01]}]}],
 "ssao": {"kernel": [8], "repeat": 1, "seed": 1}, "reference": {"stderr": 0.05, "max_spp": 16}, "converged": {"kernel": 16}}
JSON
expect_error "view 'sky' sees surface at" "" "$bin" sweep "$tmp/sky.json" -o "$tmp/sky"
[ -z "$(ls "$tmp/sky/points"/*/*.json 2>/dev/null)" ] && ok || bad "a view that sees nothing was scored"
# compare of two images with no valid pixel: no number at all.
"$bin" render "$corner" --look-from 0,1,0 --look-at 0,50,0.01 --size 32x18 -o "$tmp/sky_s.exr" > /dev/null 2>&1
"$bin" reference "$corner" --look-from 0,1,0 --look-at 0,50,0.01 --size 32x18 --spp 4 -o "$tmp/sky_r.exr" > /dev/null 2>&1
expect_error "no valid pixel to compare" "" "$bin" compare "$tmp/sky_s.exr" "$tmp/sky_r.exr"

# ---- one writer per folder ----------------------------------------------------------
# Another writer holds the folder's lock (flock(1) -o stands in for a sweep in
# flight, deterministically): a sweep there is refused, naming its pid.
command -v flock > /dev/null || skip "flock(1) (util-linux) is missing"
mkdir -p "$tmp/busy"; echo 4242 > "$tmp/busy/.ssaoval.lock"
flock -o "$tmp/busy/.ssaoval.lock" sleep 30 &
holder=$!
for _ in $(seq 50); do flock -n "$tmp/busy/.ssaoval.lock" true 2>/dev/null || break; sleep 0.1; done
expect_error "another ssaoval (pid 4242) is writing this folder" "" "$bin" sweep "$tmp/toy.json" -o "$tmp/busy"
[ ! -e "$tmp/busy/plan.json" ] && ok || bad "a refused sweep wrote plan.json"
# The holder killed (SIGKILL): the kernel drops the lock, nothing is stale.
kill -9 $holder; wait $holder 2>/dev/null
"$bin" sweep "$tmp/toy.json" -o "$tmp/busy" > /dev/null 2>&1 && grep -qx "[0-9]* sweep" "$tmp/busy/.ssaoval.lock" && ok \
  || bad "a killed writer's lock was stale"

# ---- ssaoval reproduce ----------------------------------------------------------------
# A sweep point's EXR records its command (absolute paths, any folder);
# reproduce re-runs it and finds the same pixels; a changed pixel is exit
# 1; a changed scene file is exit 2 before anything runs.
pt=$(ls "$tmp"/r/points/corner/k8-*.exr | head -1)
(cd / && "$bin" reproduce "$pt" -o "$tmp/again.exr" > "$tmp/rep.out" 2>"$tmp/rep.err") && grep -q '^identical' "$tmp/rep.out" \
  && ok || bad "reproduce of a sweep point: $(cat "$tmp/rep.out" "$tmp/rep.err")"
oiiotool "$pt" --addc 0.001 -o "$tmp/tampered.exr"
"$bin" reproduce "$tmp/tampered.exr" -o "$tmp/again2.exr" > "$tmp/rep2.out" 2>/dev/null; rc=$?
[ $rc = 1 ] && grep -q '^differs: channel ao' "$tmp/rep2.out" && ok || bad "reproduce missed a changed pixel (exit $rc)"
mkdir -p "$tmp/sc"; cp "$corner" "$root/scenes/bundled/corner.bin" "$tmp/sc/"
"$bin" reference "$tmp/sc/corner.gltf" --size 32x18 --spp 8 -o "$tmp/sc.exr" 2>/dev/null
"$bin" reproduce "$tmp/sc.exr" -o "$tmp/sc2.exr" > /dev/null 2>&1 && ok || bad "reproduce of a reference"
printf ' ' >> "$tmp/sc/corner.gltf"
expect_error "the scene's files changed since" "$tmp/sc3.exr" "$bin" reproduce "$tmp/sc.exr" -o "$tmp/sc3.exr"

# One default seed: a render without --seed is a sweep point without "seed".
"$bin" render "$corner" --size 32x18 -o "$tmp/seed.exr" > /dev/null 2>&1
"$bin" reference "$corner" --size 32x18 --spp 8 -o "$tmp/rseed.exr" > /dev/null 2>&1
[ "$(iinfo -v "$tmp/seed.exr" | sed -n 's/.*ssaoval.seed: "\(.*\)"/\1/p')" = \
  "$(python3 -c "import json; print(json.load(open('$tmp/r/plan.json'))['seeds'][0])")" ] \
  && [ "$(iinfo -v "$tmp/rseed.exr" | sed -n 's/.*ssaoval.seed: "\(.*\)"/\1/p')" = \
       "$(python3 -c "import json; print(json.load(open('$tmp/r/plan.json'))['ref_seed'])")" ] \
  && ok || bad "render's or reference's default seed is not the sweep's"

# ---- compare: the radius and the channel ----------------------------------------------
"$bin" reference "$corner" --size 32x18 --spp 8 --radius 0.375,0.75 -o "$tmp/two.exr" > /dev/null 2>&1
"$bin" render "$corner" --size 32x18 --radius 0.75 -o "$tmp/t75.exr" > /dev/null 2>&1
expect_error "the test's radius is 0.75, channel 'ao_r0.375'" "" "$bin" compare "$tmp/t75.exr" "$tmp/two.exr" --ref-channel ao_r0.375
expect_error "channel 'stderr_r0.75' is not AO" "" "$bin" compare "$tmp/t75.exr" "$tmp/two.exr" --ref-channel stderr_r0.75
"$bin" compare "$tmp/t75.exr" "$tmp/two.exr" --ref-channel ao_r0.75 > /dev/null && ok || bad "compare of the right radius refused"

# ---- cache entries prove themselves ---------------------------------------------------
cat > "$tmp/two_scenes.json" <<JSON
{"size": [48, 27], "scenes": [{"file": "$corner"}, {"file": "$root/scenes/bundled/room.gltf"}],
 "ssao": {"kernel": [8], "repeat": 1, "seed": 1}, "reference": {"stderr": 0.05, "max_spp": 16}, "converged": {"kernel": 16}}
JSON
"$bin" sweep "$tmp/two_scenes.json" -o "$tmp/c1" > /dev/null 2>&1
a=$(ls "$tmp/c1/cache"/ref-corner-*.exr) b=$(ls "$tmp/c1/cache"/ref-room-*.exr)
cp "$b" "$a"
a=$(ls "$tmp/c1/cache"/conv-corner-*.exr) b=$(ls "$tmp/c1/cache"/conv-room-*.exr)
cp "$b" "$a"
"$bin" sweep "$tmp/two_scenes.json" -o "$tmp/c2" --cache "$tmp/c1/cache" > "$tmp/c2.out" 2> "$tmp/c2.err"
grep -q 'references: 1 rendered' "$tmp/c2.out" && grep -q 'recorded another key' "$tmp/c2.err" \
  && grep -q 'converged points: 1 rendered, 1 from the cache' "$tmp/c2.out" && ok \
  || bad "a cache entry copied over another's was used: $(cat "$tmp/c2.out" "$tmp/c2.err")"

finish
