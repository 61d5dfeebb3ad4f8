#!/usr/bin/env bash
# Why a setting is wrong, as a user runs it: the screen-space truth in the
# reference (its channels and its bad flags), converged twins that keep a
# setting's non-sample parameters, every row's error split in results.json
# and CSV (terms that add up, compare --twin giving the same numbers), the
# view's reference copy checked before it splits anything, and a gate that
# limits a term.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"

# The reference: H's channels, named in the header; T the same bytes.
"$bin" reference "$root/scenes/bundled/corner.gltf" --size 48x27 --spp 32 --guard-band 0,10 \
  --layers 1,2 -o "$tmp/h.exr" > /dev/null 2>&1 && ok || bad "reference --screen-space failed"
"$bin" reference "$root/scenes/bundled/corner.gltf" --size 48x27 --spp 32 -o "$tmp/t.exr" \
  > /dev/null 2>&1 || bad "reference failed"
info=$(oiiotool --info -v "$tmp/h.exr")
for ch in H0.ao H1.ao H1.stderr H2.ao H3.ao H3.stderr; do
  echo "$info" | grep >/dev/null "$ch" && ok || bad "reference: no channel $ch"
done
echo "$info" | grep >/dev/null 'ssaoval.screen_space: "H0: thickness inf, guard band 0%, layers 1; H1: thickness inf, guard band 0%, layers 2; H2: thickness inf, guard band 10%, layers 1; H3' && ok \
  || bad "reference: the header does not name the variants"
oiiotool "$tmp/h.exr" --ch ao "$tmp/t.exr" --ch ao --diff > /dev/null 2>&1 && ok \
  || bad "reference: T's channel changed with the screen-space truth asked for"
expect_error "--layers: 3 is not 1 or 2" "$tmp/bad.exr" "$bin" reference \
  "$root/scenes/bundled/corner.gltf" --layers 3 -o "$tmp/bad.exr"
expect_error "--thickness: '-1' is not inf or a positive number" "$tmp/bad.exr" "$bin" reference \
  "$root/scenes/bundled/corner.gltf" --thickness inf,-1 -o "$tmp/bad.exr"
expect_error "--guard-band: 150 is not a percentage" "$tmp/bad.exr" "$bin" reference \
  "$root/scenes/bundled/corner.gltf" --guard-band 150 -o "$tmp/bad.exr"

cat > "$tmp/toy.json" <<EOF
{"size": [64, 36],
 "scenes": [{"file": "$root/scenes/bundled/room.gltf"}],
 "ssao": {"kernel": [8, 20], "noise": [4], "blur": [4], "bias": [0.025, 0.1], "repeat": 1,
          "method": ["ssao", "gtao"], "gtao": {"slices": [2], "falloff": [0.615, 0.1]}},
 "reference": {"stderr": 0.05, "max_spp": 64,
               "screen_space": {"thickness": ["0.5r", "inf"], "guard_band": [0, 10], "layers": [1, 2]}},
 "converged": {"kernel": 64}}
EOF
"$bin" sweep "$tmp/toy.json" -o "$tmp/s" > /dev/null 2> "$tmp/s.err" && ok || bad "sweep: $(cat "$tmp/s.err")"
[ -s "$tmp/s/points/room/reference.exr" ] && ok || bad "sweep: no reference copy beside the points"
# "0.5r": half the view's radius (the room's 0.5), in its scene units.
oiiotool --info -v "$tmp/s/points/room/reference.exr" | grep -q 'ssaoval.screen_space: "H0: thickness 0.25, guard band 0%, layers 1' \
  && ok || bad "a thickness per radius is not the view's: $(oiiotool --info -v "$tmp/s/points/room/reference.exr" | grep screen_space:)"

python3 - "$tmp/s/results.json" <<'PY' && ok || bad "twins and split: see above"
import json, math, sys
rows = {r["id"]: r for r in json.load(open(sys.argv[1]))["rows"]}
fail = []
# Twins keep what is not a sample count: a falloff, a bias.
for twin in ("gtao-converged-rs1-f0.1", "gtao-converged-rs1", "converged-rs1-d0.1", "converged-rs1"):
    if twin not in rows or not rows[twin]["converged"]:
        fail.append("no converged twin " + twin)
for r in rows.values():
    s, m = r["error_split"], r["metrics"]
    need = ["sampling_rmse", "sampling_bias", "estimator_rmse", "estimator_bias", "screen_rmse",
            "screen_bias", "off_screen_rmse", "hidden_rmse", "cross_share", "method_rmse"]
    if any(k not in s for k in need):
        fail.append(r["id"] + ": split lacks " + ",".join(k for k in need if k not in s))
        continue
    # The terms add up: biases exactly (means of differences), shares with the cross term.
    if abs(s["sampling_bias"] + s["estimator_bias"] + s["screen_bias"] - m["bias"]) > 1e-9:
        fail.append(r["id"] + ": biases do not add up to the error's")
    if abs(s["estimator_bias"] + s["screen_bias"] - s["method_bias"]) > 1e-9:
        fail.append(r["id"] + ": estimator + screen space is not the method's bias")
    if abs(s["sampling_share"] + s["estimator_share"] + s["screen_share"] + s["cross_share"] - 1) > 1e-9:
        fail.append(r["id"] + ": shares and cross term do not add up to 1")
    if r["converged"] and s["sampling_rmse"] != 0:
        fail.append(r["id"] + ": a twin's own sampling term is not 0")
# The falloff's twin is its own: points at falloff 0.1 split against it.
a = rows["gtao-sl4-st4-rs1-n4-b4-f0.1"]["error_split"]["method_rmse"]
b = rows["gtao-converged-rs1-f0.1"]["metrics"]["rmse"]
if abs(a - b) > 1e-9:
    fail.append("gtao at falloff 0.1 is not split against its own twin (%g vs %g)" % (a, b))
for f in fail:
    print("FAIL:", f)
sys.exit(1 if fail else 0)
PY
head -1 "$tmp/s/results.csv" | tr ',' '\n' | grep -qx 'estimator_rmse' && ok || bad "results.csv has no estimator_rmse column"

# compare --twin gives the row's numbers.
p=$tmp/s/points/room
"$bin" compare "$p/gtao-sl4-st4-rs1-n4-b4-f0.1.exr" "$p/reference.exr" \
  --twin "$p/gtao-converged-rs1-f0.1.exr" --json "$tmp/c.json" > "$tmp/c.out" 2>&1 && ok || bad "compare --twin: $(cat "$tmp/c.out")"
grep -q '^split    sampling rmse' "$tmp/c.out" && ok || bad "compare --twin printed no split"
python3 - "$tmp/c.json" "$tmp/s/results.json" <<'PY' && ok || bad "compare --twin and the sweep's row differ"
import json, sys
c = json.load(open(sys.argv[1]))["error_split"]
row = [r for r in json.load(open(sys.argv[2]))["rows"] if r["id"] == "gtao-sl4-st4-rs1-n4-b4-f0.1"][0]
sys.exit(0 if all(abs(c[k] - row["error_split"][k]) < 1e-12 for k in c) and len(c) >= 19 else 1)
PY
expect_error "--twin" "" "$bin" compare "$p/gtao-sl4-st4-rs1-n4-b4-f0.1.exr" "$p/reference.exr" \
  --twin "$tmp/t.exr"

expect_error "a converged twin has none" "$tmp/c2.json" "$bin" compare "$p/gtao-sl4-st4-rs1-n4-b4-f0.1.exr" \
  "$p/reference.exr" --twin "$p/gtao-sl4-st4-rs1-n4-b4-f0.615.exr" --json "$tmp/c2.json"

# A gate may limit each term.
printf '{"gates": [{"select": {"is_default": true}, "max": {"screen_rmse": 1e-6}}]}' > "$tmp/g.json"
out=$("$bin" gate "$tmp/g.json" "$tmp/s" 2>&1); rc=$?
[ $rc = 1 ] && echo "$out" | grep >/dev/null 'screen_rmse' && ok || bad "gate on screen_rmse: exit $rc: $out"

# Without a screen-space truth a limit on the estimator's term is not met
# by silence: the term was not measured, and the gate fails.
sed 's/"screen_space": {[^}]*}/"seed": 1/' "$tmp/toy.json" > "$tmp/noss.json"
"$bin" sweep "$tmp/noss.json" -o "$tmp/n" > /dev/null 2>&1 || bad "sweep without screen_space failed"
printf '{"gates": [{"select": {"is_default": true}, "max": {"estimator_rmse": 1}}]}' > "$tmp/g2.json"
out=$("$bin" gate "$tmp/g2.json" "$tmp/n" 2>&1); rc=$?
[ $rc = 1 ] && echo "$out" | grep >/dev/null 'estimator_rmse was not measured' && ok \
  || bad "a gate on an unmeasured term: exit $rc: $out"

# A reference copy that is not the plan's splits nothing, and says so.
cp -r "$tmp/s" "$tmp/x"
cp "$tmp/t.exr" "$tmp/x/points/room/reference.exr"
"$bin" sweep "$tmp/toy.json" -o "$tmp/x" --resume > /dev/null 2>&1
python3 - "$tmp/x/results.json" <<'PY' && ok || bad "a foreign reference copy was used to split"
import json, sys
d = json.load(open(sys.argv[1]))
sys.exit(0 if d.get("references_refused") == 1 and "size" in d.get("first_reference_refused", "")
         and all("estimator_rmse" not in r["error_split"] for r in d["rows"]) else 1)
PY

# Nor does a copy whose pixels were edited with its headers kept.
cp -r "$tmp/s" "$tmp/y"
oiiotool "$tmp/y/points/room/reference.exr" --mulc 0.5 -o "$tmp/y/points/room/reference.exr"
"$bin" sweep "$tmp/toy.json" -o "$tmp/y" --resume > /dev/null 2>&1
python3 - "$tmp/y/results.json" <<'PY' && ok || bad "an edited reference copy was used to split"
import json, sys
d = json.load(open(sys.argv[1]))
sys.exit(0 if d.get("references_refused") == 1 and "pixels" in d.get("first_reference_refused", "")
         and all("estimator_rmse" not in r["error_split"] for r in d["rows"]) else 1)
PY

# Bad screen_space in a sweep file: one line naming the key.
sed 's/"layers": \[1, 2\]/"layers": [1, 3]/' "$tmp/toy.json" > "$tmp/bad.json"
expect_error "reference.screen_space.layers[1]" "$tmp/bad" "$bin" sweep "$tmp/bad.json" -o "$tmp/bad"
sed 's/"thickness": \["0.5r", "inf"\]/"thick": [1]/' "$tmp/toy.json" > "$tmp/bad2.json"
expect_error "reference.screen_space" "$tmp/bad2" "$bin" sweep "$tmp/bad2.json" -o "$tmp/bad2"
sed 's/"0.5r"/"0.5m"/' "$tmp/toy.json" > "$tmp/bad3.json"
expect_error "'0.5m' is not \"inf\", a number (scene units) or a multiple of the radius" "$tmp/bad3" \
  "$bin" sweep "$tmp/bad3.json" -o "$tmp/bad3"
finish
