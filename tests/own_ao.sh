#!/usr/bin/env bash
# Bring your own AO (reports/README.md, "Your own AO"): a user shader swept
# over a uniform end to end (report, gate); a typo'd uniform refused; an
# edited shader rendered again on resume; an external renderer that is a
# small wrapper script; one that flips, mirrors, shifts or takes the other
# field-of-view axis, or draws another view (its field of view in other
# units or halved, looking away, a constant, another scene), refused by the
# convention check; one that fails,
# hangs, draws the wrong size or infinities, reported (exit 1, naming the
# point and its last line of stderr) and timed out.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
# These sweep files are ours: their commands run with consent.
export SSAOVAL_ALLOW_COMMANDS=1
corner=$root/scenes/bundled/corner.gltf
wrapper=$root/tests/engines/ssao_wrapper.sh
cp "$root/ssao/examples/ao_minimal.frag" "$tmp/mine.frag"

# ---- a user shader, a uniform as an axis -----------------------------------
cat > "$tmp/own.json" <<JSON
{"size": [64, 36], "scenes": [{"file": "$corner"}],
 "reference": {"stderr": 0.05, "max_spp": 64},
 "ssao": {"method": ["ssao", "mine"], "kernel": [8], "noise": [4], "blur": [4], "repeat": 2, "seed": 1,
   "custom": {"mine": {"fragment": "mine.frag", "uniforms": {"u_strength": [0.5, 1, 2]},
                       "converged": {"u_strength": 1}}}}}
JSON
"$bin" sweep "$tmp/own.json" -o "$tmp/own" > /dev/null 2> "$tmp/own.err" && ok || bad "own shader sweep: $(cat "$tmp/own.err")"
python3 - "$tmp/own/results.json" <<'PY' && ok || bad "own shader rows"
import json, sys
rows = {r["id"]: r for r in json.load(open(sys.argv[1]))["rows"]}
mine = [r for r in rows.values() if r["settings"]["method"] == "mine"]
# three strengths and the converged point, each its own image and metrics
assert sorted(r["settings"]["params"]["u_strength"] for r in mine) == [0.5, 1, 1, 2], mine
assert "mine-converged-rs1" in rows
strong = rows["mine-rs1-k20-n4-b4-u_strength2"]["metrics"]["bias"]
weak = rows["mine-rs1-k20-n4-b4-u_strength0.5"]["metrics"]["bias"]
assert strong < weak, (strong, weak)          # more strength, darker
split = rows["mine-rs1-k20-n4-b4-u_strength1"]["error_split"]
assert split["method_rmse"] == rows["mine-converged-rs1"]["metrics"]["rmse"]
assert rows["mine-rs1-k20-n4-b4-u_strength1"]["renderer_hash"]
assert rows["mine-rs1-k20-n4-b4-u_strength1"]["fetches_per_pixel"] is None  # unknown, not guessed
PY
"$bin" report "$tmp/own" > /dev/null 2>&1 && grep -q 'mine u_strength=2' "$tmp/own/index.html" && ok \
  || bad "the report lacks the user method"
cat > "$tmp/gate.json" <<'JSON'
{"gates": [{"name": "mine", "select": {"method": "mine", "params": {"u_strength": 2}}, "max": {"rmse": 0.01}}]}
JSON
out=$("$bin" gate "$tmp/gate.json" "$tmp/own" 2>&1); rc=$?
[ $rc = 1 ] && printf '%s' "$out" | grep -q 'mine-rs1-k20-n4-b4-u_strength2.*FAIL' \
  && [ "$(printf '%s\n' "$out" | grep -c 'rmse <=')" = 1 ] && ok || bad "gate on the user method: exit $rc: $out"

# Its image says what made it; reproduce, which re-runs render's flags, refuses it.
expect_error "none recorded: made by the shader of ssao.custom mine" "$tmp/rep.exr" \
  "$bin" reproduce "$tmp/own/points/corner/mine-rs1-k20-n4-b4-u_strength1.exr" -o "$tmp/rep.exr"

# A typo'd uniform: exit 2 naming it, and the method.
sed 's/"u_strength": \[0.5, 1, 2\]/"u_strenght": [1]/; s/"converged": {"u_strength": 1}/"converged": {"u_strenght": 1}/' \
  "$tmp/own.json" > "$tmp/typo.json"
expect_error "ssao.custom.mine: the pipe: pass AOPass: uniform.u_strenght" "" "$bin" sweep "$tmp/typo.json" -o "$tmp/typo"
# A converged setting of a uniform that is not listed: refused before anything runs.
sed 's/"converged": {"u_strength": 1}/"converged": {"u_strong": 1}/' "$tmp/own.json" > "$tmp/conv.json"
expect_error "ssao.custom.mine.converged.u_strong: not one of its uniforms" "$tmp/conv" "$bin" sweep "$tmp/conv.json" -o "$tmp/conv"
# Two values one id would not tell apart (ids say 6 digits): refused, not overwritten.
sed 's/"u_strength": \[0.5, 1, 2\]/"u_strength": [0.1234567, 0.1234568]/' "$tmp/own.json" > "$tmp/clash.json"
expect_error "ssao.custom.mine.uniforms.u_strength[1]: 0.1234568 and 0.1234567" "$tmp/clash" "$bin" sweep "$tmp/clash.json" -o "$tmp/clash"
# A method declared and not listed.
sed 's/"method": \["ssao", "mine"\]/"method": ["ssao"]/' "$tmp/own.json" > "$tmp/unlisted.json"
expect_error "ssao.custom.mine: a method that ssao.method does not list" "$tmp/unlisted" "$bin" sweep "$tmp/unlisted.json" -o "$tmp/unlisted"

# An edited shader: its points (and only its) rendered again on resume, and
# the converged one never taken from the cache.
before=$(python3 -c "import json; print(json.load(open('$tmp/own/points/corner/mine-rs1-k20-n4-b4-u_strength1.json'))['metrics']['rmse'])")
sed -i 's/o_ao = clamp(1.0 - u_strength \* occ \/ 4.0, 0.0, 1.0);/o_ao = clamp(1.0 - u_strength * occ \/ 2.0, 0.0, 1.0);/' "$tmp/mine.frag"
"$bin" sweep "$tmp/own.json" -o "$tmp/own" --resume > "$tmp/resume.out" 2> "$tmp/resume.err"; rc=$?
after=$(python3 -c "import json; print(json.load(open('$tmp/own/points/corner/mine-rs1-k20-n4-b4-u_strength1.json'))['metrics']['rmse'])")
[ $rc = 0 ] && grep -q '4 point files were not made for this plan (the first, corner/mine-.*made_for.renderer_hash' "$tmp/resume.err" \
  && grep -q 'points: 4 rendered, 3 already done' "$tmp/resume.out" \
  && grep -q 'converged points: 1 rendered, 0 from the cache' "$tmp/resume.out" && [ "$before" != "$after" ] && ok \
  || bad "resume after an edit: exit $rc, rmse $before -> $after: $(cat "$tmp/resume.out" "$tmp/resume.err")"
# A merge of shards from two versions of the shader is refused.
mkdir -p "$tmp/m1" && cp "$tmp/own/plan.json" "$tmp/m1/" && sed -i 's/"source_hash":\t"[0-9a-f]*"/"source_hash":\t"0000000000000000"/' "$tmp/m1/plan.json"
expect_error "mine: its sources differ" "$tmp/merged" "$bin" sweep --merge "$tmp/own" "$tmp/m1" -o "$tmp/merged"

# ---- an external renderer: a wrapper script --------------------------------
ext_sweep() { # MODE FILE
  cat > "$2" <<JSON
{"size": [64, 36], "scenes": [{"file": "$corner"}], "reference": {"stderr": 0.05, "max_spp": 64},
 "ssao": {"method": ["ssao", "wrapped"], "kernel": [8], "noise": [4], "blur": [4], "repeat": 1, "seed": 1},
 "renderers": {"wrapped": {"command": ["$wrapper", "$1", "$bin", "{scene}", "{out}", "{look_from}",
    "{look_at}", "{up}", "{yfov_deg}", "{near}", "{far}", "{width}", "{height}", "{radius}", "{kernel}", "{camera}"],
    "channel": "ao", "params": {"kernel": [8, 32]}, "converged": {"kernel": 256}, "timeout": 120}}}
JSON
}
ext_sweep ok "$tmp/ext.json"
# Timed by its CPU time (its children's: the render it runs), in 3 rounds
# interleaved with the other settings', for its spread.
sed -i 's/"repeat": 1,/"repeat": 3,/; s/"timeout": 120/"timeout": 120, "timing": "cpu"/' "$tmp/ext.json"
"$bin" sweep "$tmp/ext.json" -o "$tmp/ext" --jobs 2 > /dev/null 2> "$tmp/ext.err" && ok || bad "external sweep: $(cat "$tmp/ext.err")"
python3 - "$tmp/ext/results.json" <<'PY' && ok || bad "external rows"
import json, sys
rows = {r["id"]: r for r in json.load(open(sys.argv[1]))["rows"]}
w = rows["wrapped-rs1-kernel8"]
b = rows["k8-rs1-n4-b4-smooth-d0.025"]
# The same renderer through the command: the same pixels, the same metrics.
assert abs(w["metrics"]["rmse"] - b["metrics"]["rmse"]) < 1e-6, (w["metrics"]["rmse"], b["metrics"]["rmse"])
t = w["timing"]
assert t["clock"] == "cpu" and t["rounds"] == 3 and 0 < t["frame_q1"] <= t["frame_seconds"] <= t["frame_q3"], t
assert t["order"].startswith("interleaved over") and t["wall_frame_seconds"] > 0, t
assert rows["wrapped-converged-rs1"]["timing"]["rounds"] == 1
assert rows["wrapped-rs1-kernel32"]["error_split"]["sampling_rmse"] >= 0
assert w["provenance"]["renderer"] == "wrapped" and "ssao_wrapper.sh" in w["provenance"]["command"]
# A command's image is scored on the reference's mask, and its row says so.
assert w["mask"] == "reference" and b["mask"] == "own", (w.get("mask"), b.get("mask"))
PY
"$bin" report "$tmp/ext" > /dev/null 2>&1 && grep -q 'wrapped kernel=32' "$tmp/ext/index.html" \
  && grep -q 'wrapped: cpu' "$tmp/ext/index.html" && ok || bad "report of an external renderer"
# Its clock (cpu) is not the built-in one's (process-cpu): a front of its
# own, no budget pick, not "least error", and the page says so.
python3 - "$tmp/ext/report/verdicts.json" <<'PY' && grep -q 'Clocks: 2 settings are timed by another clock' "$tmp/ext/index.html" \
  && ok || bad "two clocks shared a front or a budget"
import json, sys
v = json.load(open(sys.argv[1]))["scenes"]["corner"]
clocks = {e["id"]: e["clock"] for e in v["front"]}
assert any(c == "cpu" for c in clocks.values()) and any(c == "process-cpu" for c in clocks.values()), clocks
assert all(b["pick"] is None or not b["pick"].startswith("wrapped") for b in v["budgets"]), v["budgets"]
PY
# The point's camera is recorded in world coordinates, as the reference's:
# compare joins the sweep's own files.
"$bin" compare "$tmp/ext/points/corner/wrapped-rs1-kernel8.exr" "$tmp/ext/points/corner/reference.exr" \
  > /dev/null 2> "$tmp/cmp.err" && ok || bad "compare of a command's point and its reference: $(cat "$tmp/cmp.err")"
# Its converged twin is cached like the built-in ones: another folder on the
# same cache runs the command for its settings, not for the yardstick.
"$bin" sweep "$tmp/ext.json" -o "$tmp/ext2" --cache "$tmp/ext/cache" > "$tmp/ext2.out" 2>&1 \
  && grep -q 'converged points: 0 rendered, 2 from the cache' "$tmp/ext2.out" \
  && cmp -s <(python3 -c "import json; print([r['metrics'] for r in json.load(open('$tmp/ext/results.json'))['rows'] if r['id'] == 'wrapped-converged-rs1'])") \
            <(python3 -c "import json; print([r['metrics'] for r in json.load(open('$tmp/ext2/results.json'))['rows'] if r['id'] == 'wrapped-converged-rs1'])") \
  && ok || bad "a command's converged twin rendered again: $(cat "$tmp/ext2.out")"

# A command that returns its depth ("depth": its channel) is scored on its
# own first surfaces: where they are not the reference's (a block of 16
# pixels, "fin"), the pixels are counted and not scored, as for the
# built-in renderer.
for mode in ok fin; do
  ext_sweep "$mode" "$tmp/dz-$mode.json"
  sed -i 's/"channel": "ao",/"channel": "ao", "depth": "depth",/; s/"kernel": \[8, 32\]/"kernel": [8]/' "$tmp/dz-$mode.json"
  "$bin" sweep "$tmp/dz-$mode.json" -o "$tmp/dz-$mode" --cache "$tmp/ext/cache" > /dev/null 2> "$tmp/dz.err" \
    || bad "a command with its depth ($mode): $(cat "$tmp/dz.err")"
done
python3 - "$tmp/dz-ok/results.json" "$tmp/dz-fin/results.json" "$tmp/ext/results.json" <<'PY' && ok || bad "a command's own depth"
import json, sys
row = lambda f, i: next(r for r in json.load(open(f))["rows"] if r["id"] == i)
ok, fin, ref = (row(f, "wrapped-rs1-kernel8") for f in sys.argv[1:])
b = row(sys.argv[3], "k8-rs1-n4-b4-smooth-d0.025")
assert ok["mask"] == "own" and fin["mask"] == "own" and ref["mask"] == "reference"
# The built-in SSAO's depth through the command: what the built-in renderer
# itself measures on its own mask.
assert ok["metrics"]["mask_disagree"] == b["metrics"]["mask_disagree"], (ok["metrics"], b["metrics"])
assert abs(ok["metrics"]["rmse"] - b["metrics"]["rmse"]) < 1e-6
m, f = ok["metrics"], fin["metrics"]
assert f["mask_disagree"] == m["mask_disagree"] + 16 and f["valid_pixels"] < m["valid_pixels"], (m, f)
PY

# A cached verdict proves itself: the passing one copied over a flipped
# renderer's name is not taken, and the flipped one is refused again.
ext_sweep flip "$tmp/cf.json"
"$bin" sweep "$tmp/cf.json" -o "$tmp/cf" > /dev/null 2>&1 # refused, its plan written
flip_hash=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['renderers'][0]['source_hash'])" "$tmp/cf/plan.json")
# (ext's cache holds a verdict for each of its sources: the first will do.)
passed=$(ls "$tmp"/ext/cache/conventions-wrapped-*.json | head -1)
cp "$passed" "$tmp/cf/cache/conventions-wrapped-$flip_hash.json" && ok || bad "no passing verdict to plant"
expect_error "renderers.wrapped: its image of the bundled room is upside down" "$tmp/cf/points/corner/wrapped" \
  "$bin" sweep "$tmp/cf.json" -o "$tmp/cf"
# A hand-written verdict (its name and sources right, scores and checksum
# left out) is checked again too.
printf '{"renderer": "wrapped", "source_hash": "%s"}\n' "$flip_hash" > "$tmp/cf/cache/conventions-wrapped-$flip_hash.json"
expect_error "renderers.wrapped: its image of the bundled room is upside down" "$tmp/cf/points/corner/wrapped" \
  "$bin" sweep "$tmp/cf.json" -o "$tmp/cf"

# A file the command reads that no word names: listed in "inputs", an edit
# of it is another renderer (its points rendered again on resume; a merge
# across the edit refused).
python3 - "$tmp/ext.json" "$tmp/in.json" "$tmp" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["renderers"]["wrapped"]["inputs"] = [sys.argv[3] + "/helper.conf"]
s["renderers"]["wrapped"]["params"] = {"kernel": [8]}
s["renderers"]["wrapped"].pop("converged", None)
s["ssao"]["method"] = ["wrapped"]
json.dump(s, open(sys.argv[2], "w"))
PY
echo "a = 1" > "$tmp/helper.conf"
"$bin" sweep "$tmp/in.json" -o "$tmp/in" > /dev/null 2>&1 && ok || bad "a sweep with inputs"
h1=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['renderers'][0]['source_hash'])" "$tmp/in/plan.json")
echo "a = 2" > "$tmp/helper.conf"
"$bin" sweep "$tmp/in.json" -o "$tmp/in" --resume > "$tmp/in.out" 2>&1
h2=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['renderers'][0]['source_hash'])" "$tmp/in/plan.json")
[ "$h1" != "$h2" ] && grep -q 'points: 1 rendered, 0 already done' "$tmp/in.out" && ok \
  || bad "an edited input was not seen: $h1 $h2 $(cat "$tmp/in.out")"
sed 's|helper.conf"|missing.conf"|' "$tmp/in.json" > "$tmp/in2.json"
expect_error "renderers.wrapped.inputs[0]: $tmp/missing.conf: no such file or folder" "$tmp/in2" \
  "$bin" sweep "$tmp/in2.json" -o "$tmp/in2"

# The convention check refuses a renderer with the wrong camera, naming it.
for case in "flip:upside down" "mirror:mirrored left to right" "shift:one pixel to the right" \
            "fov:drawn with yfov as the horizontal field of view"; do
  ext_sweep "${case%%:*}" "$tmp/c.json"
  expect_error "renderers.wrapped: its image of the bundled room is ${case#*:}" "$tmp/c/points" "$bin" sweep "$tmp/c.json" -o "$tmp/c"
  rm -rf "$tmp/c"
done
# ... and one that draws something other than the view: it fits none of the
# readings, and its agreement with the reference is under the floors.
for case in "degrees:it fits no reading\|constant over" "half:it fits no reading" \
            "away:it fits no reading\|constant over" "constant:constant over the surface" \
            "scene:it fits no reading"; do
  ext_sweep "${case%%:*}" "$tmp/c.json"
  "$bin" sweep "$tmp/c.json" -o "$tmp/c" > /dev/null 2> "$tmp/c.err"; rc=$?
  [ $rc = 2 ] && grep -q "renderers.wrapped: its image of the bundled room is not the view it was given: \(${case#*:}\)" "$tmp/c.err" \
    && [ -z "$(ls "$tmp/c/points/corner" 2>/dev/null)" ] && ok || bad "${case%%:*}: exit $rc: $(cat "$tmp/c.err")"
  rm -rf "$tmp/c"
done

# Failures: exit 1, the point, the command's last line of stderr; a hang is
# killed at its timeout; a wrong size and infinities are refused.
fails() { # MODE NEEDLE
  ext_sweep "$1" "$tmp/f.json"
  # A hang is killed at its timeout: short, but room for the renders before
  # it (under ASan, on a busy machine).
  sed -i 's/"timeout": 120/"timeout": 15/' "$tmp/f.json"
  local t0=$SECONDS msg rc
  msg=$("$bin" sweep "$tmp/f.json" -o "$tmp/f" 2>&1 >/dev/null); rc=$?
  [ $rc = 1 ] && printf '%s' "$msg" | grep -q "wrapped-rs1-kernel32" && printf '%s' "$msg" | grep -q "$2" \
    && [ $((SECONDS - t0)) -lt 150 ] && [ ! -e "$tmp/f/points/corner/wrapped-rs1-kernel32.json" ] && ok \
    || bad "$1: exit $rc: $msg"
  rm -rf "$tmp/f"
}
fails fail "wrapped failed (exit 3): wrapper: the engine could not load"
fails hang "wrapped timed out after 15 s"
ext_sweep size "$tmp/s.json"
expect_error_1() { local msg rc; msg=$("$@" 2>&1 >/dev/null); rc=$?; [ $rc = 1 ] && printf '%s' "$msg" | grep -q "$needle" && ok || bad "$*: exit $rc: $msg"; }
needle="is 121x80, not the 120x80" expect_error_1 "$bin" sweep "$tmp/s.json" -o "$tmp/s"
ext_sweep inf "$tmp/i.json"
needle="values not finite" expect_error_1 "$bin" sweep "$tmp/i.json" -o "$tmp/i"
# Ctrl-C (SIGINT) takes the command along: its process group is killed.
ext_sweep hang "$tmp/h.json"
WRAPPER_PIDFILE=$tmp/hang.pid "$bin" sweep "$tmp/h.json" -o "$tmp/h" > /dev/null 2>&1 &
sweeper=$!
for _ in $(seq 1 900); do [ -s "$tmp/hang.pid" ] && break; sleep 0.1; done
kill -INT $sweeper; wait $sweeper; rc=$?
sleep 0.2
hung=$(cat "$tmp/hang.pid" 2>/dev/null)
# gone, or a zombie its new parent has yet to reap: not running either way
alive() { local st; st=$(ps -o stat= -p "$1" 2>/dev/null); [ -n "$st" ] && [ "${st#Z}" = "$st" ]; }
[ -n "$hung" ] && [ $rc = 130 ] && ! alive "$hung" && ok \
  || { bad "after SIGINT: exit $rc, the command's process ${hung:-?} still runs"; kill "$hung" 2>/dev/null; }
# A kill -9 of the sweep takes its command along too (a parent-death
# signal), and a process the command left in a session of its own dies
# with the command.
rm -f "$tmp/hang.pid"
ext_sweep hang "$tmp/h9.json"
WRAPPER_PIDFILE=$tmp/hang.pid "$bin" sweep "$tmp/h9.json" -o "$tmp/h9" > /dev/null 2>&1 &
sweeper=$!
for _ in $(seq 1 900); do [ -s "$tmp/hang.pid" ] && break; sleep 0.1; done
kill -9 $sweeper; wait $sweeper 2>/dev/null
sleep 0.3
hung=$(cat "$tmp/hang.pid" 2>/dev/null)
[ -n "$hung" ] && ! alive "$hung" && ok || { bad "after kill -9 of the sweep, its command ${hung:-?} still runs"; kill "$hung" 2>/dev/null; }
rm -f "$tmp/hang.pid"
ext_sweep orphan "$tmp/or.json"
WRAPPER_PIDFILE=$tmp/hang.pid "$bin" sweep "$tmp/or.json" -o "$tmp/or" > /dev/null 2>&1 && ok || bad "a sweep whose command leaves a process"
orphan=$(cat "$tmp/hang.pid" 2>/dev/null)
[ -n "$orphan" ] && ! alive "$orphan" && ok || { bad "a command's setsid child ${orphan:-?} outlived it"; kill "$orphan" 2>/dev/null; }
# Links and FIFOs planted in a point's work folder: a link at the folder
# is replaced (the folder it points at keeps its files), a FIFO at its
# stderr is replaced (never waited on past the timeout).
ext_sweep ok "$tmp/w.json"
mkdir -p "$tmp/w/points/corner" "$tmp/victim"
for f in stdout.txt stderr.txt camera.json; do echo keep > "$tmp/victim/$f"; done
ln -s "$tmp/victim" "$tmp/w/points/corner/wrapped-rs1-kernel8.work"
mkdir -p "$tmp/w/points/corner/wrapped-rs1-kernel32.work"
mkfifo "$tmp/w/points/corner/wrapped-rs1-kernel32.work/stderr.txt"
timeout 100 "$bin" sweep "$tmp/w.json" -o "$tmp/w" > /dev/null 2> "$tmp/w.err" && ok || bad "a sweep over planted links: $(cat "$tmp/w.err")"
[ "$(cat "$tmp/victim/stdout.txt" "$tmp/victim/stderr.txt" "$tmp/victim/camera.json")" = "$(printf 'keep\nkeep\nkeep')" ] \
  && ok || bad "a planted work-folder link's target was written or deleted: $(ls -l "$tmp/victim")"
# The image is read from the point's own folder and removed after: an
# output elsewhere is refused.
ext_sweep ok "$tmp/o.json" && sed -i 's|"channel": "ao",|"channel": "ao", "output": "{out}/../../../victim.exr",|' "$tmp/o.json"
expect_error "renderers.wrapped.output: expected {out} and an ending" "$tmp/o" "$bin" sweep "$tmp/o.json" -o "$tmp/o"
# A placeholder that is not one: refused at plan time.
ext_sweep ok "$tmp/p.json" && sed -i 's/{kernel}"/{kernle}"/' "$tmp/p.json"
expect_error "renderers.wrapped.command: {kernle}: not a placeholder" "$tmp/p" "$bin" sweep "$tmp/p.json" -o "$tmp/p"
# ---- integer uniforms: an int sample count swept, set as an int -----------
sed -e 's/^uniform float u_strength;.*/uniform float u_strength;\nuniform int u_taps;                               \/\/ its own: a sample count, an int/' \
    -e 's/for (int i = 0; i < 4; i++) {/for (int i = 0; i < u_taps; i++) {/' \
    -e 's/dirs\[i\] \* step/dirs[i % 4] * float(1 + i \/ 4) * step/' \
    -e 's/u_strength \* occ \/ 4.0/u_strength * occ \/ float(u_taps)/' "$tmp/mine.frag" > "$tmp/taps.frag"
grep -q 'uniform int u_taps' "$tmp/taps.frag" && grep -q 'i < u_taps' "$tmp/taps.frag" || bad "the int shader was not made"
cat > "$tmp/taps.json" <<JSON
{"size": [64, 36], "scenes": [{"file": "$corner"}], "reference": {"stderr": 0.05, "max_spp": 64},
 "ssao": {"method": ["taps"], "noise": [4], "blur": [4], "repeat": 1, "seed": 1,
   "custom": {"taps": {"fragment": "taps.frag", "uniforms": {"u_strength": [1], "u_taps": [2, 8]},
                       "converged": {"u_taps": 64}}}}}
JSON
"$bin" sweep "$tmp/taps.json" -o "$tmp/taps" > /dev/null 2> "$tmp/taps.err" && ok || bad "int uniform sweep: $(cat "$tmp/taps.err")"
python3 - "$tmp/taps/results.json" <<'PY' && ok || bad "int uniform rows"
import json, sys
rows = {r["settings"]["params"]["u_taps"]: r for r in json.load(open(sys.argv[1]))["rows"] if not r["converged"]}
# 2 and 8 taps: set as ints (set as a float, an int uniform stays 0: no taps,
# AO 1 in both, the same numbers)
assert sorted(rows) == [2, 8], sorted(rows)
two, eight = rows[2]["metrics"], rows[8]["metrics"]
assert two["rmse"] != eight["rmse"], (two, eight)
PY
sed 's/"u_taps": \[2, 8\]/"u_taps": [2.5]/' "$tmp/taps.json" > "$tmp/taps25.json"
expect_error "uniform.u_taps: 2.5: $tmp/taps.frag declares it an int: a whole number" "$tmp/taps25" \
  "$bin" sweep "$tmp/taps25.json" -o "$tmp/taps25"

finish
