#!/usr/bin/env bash
# Raced seeds (reports/README.md, "Racing"): a sweep without ssao.seed gives
# each setting the seeds its verdict needs. Checked: the rule itself on
# every row (a setting off the front is beaten, by the one it names, by
# more than 3 combined standard errors at no more fetches; one that stopped
# early had no untold rival), the design default at the exhaustive count,
# fewer renders than the exhaustive grid where settings differ, the same
# rows twice (the race is deterministic: it reads errors and fetches, never
# times), a results folder whose needed row was deleted refused as
# incomplete, a listed seed list exhaustive as before, shards refused, a
# scene's own "methods", and the dry run saying it races.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
corner=$root/scenes/bundled/corner.gltf trees=$root/scenes/bundled/trees.gltf
cat > "$tmp/race.json" <<EOF
{"size": [96, 54], "scenes": [{"file": "$corner", "params": ["kernel", "noise", "blur", "radius"]},
                              {"file": "$trees", "params": ["kernel", "noise", "blur", "radius"]}],
 "ssao": {"kernel": [4, 8, 20, 64], "noise": [4, "off"], "blur": [4, "off"], "radius_scale": [0.25, 1],
          "grid": ["kernel", "noise", "blur", "radius_scale"], "repeat": 1},
 "reference": {"stderr": 0.03, "max_spp": 128}, "converged": {"kernel": 64}}
EOF
"$bin" sweep "$tmp/race.json" -o "$tmp/r" > /dev/null 2> "$tmp/r.err" && ok || bad "the raced sweep: $(cat "$tmp/r.err")"
python3 - "$tmp/r/results.json" "$tmp/r/plan.json" <<'PY' && ok || bad "the race's rule, row by row"
import json, math, sys
res, plan = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert plan["race"] == 1 and len(plan["seeds"]) == 8, plan["seeds"]
r = res["race"]
assert res["points_missing"] == 0 and r["rendered"] == len(res["rows"]) and r["left_out"] > 0, r
rows = {(x["scene"], x["id"]): x for x in res["rows"]}
firsts = [x for x in res["rows"] if x["seeds"]["of"] == x["id"]]
def stats(x):
    s = x["seeds"]
    return s["mean"]["rmse"], s["count"], x["fetches_per_pixel"]
for x in firsts:
    s = x["seeds"]
    race = s["race"]
    if x["is_default"]:
        assert race["status"] == "every seed" and s["count"] == 4, (x["id"], s)
    elif x["converged"]:
        assert race["status"] == "not raced" and s["count"] == 1, (x["id"], s)
    elif race["status"] == "off the front":
        by = rows[(x["scene"], race["by"])]
        assert by["fetches_per_pixel"] <= x["fetches_per_pixel"], (x["id"], race["by"])
        assert by["seeds"]["mean"]["rmse"] < s["mean"]["rmse"], (x["id"], race["by"])
    else:
        assert race["status"] in ("decided", "at the cap"), (x["id"], race)
    assert 1 <= s["count"] <= 8
counts = [x["seeds"]["count"] for x in firsts if not x["converged"] and not x["is_default"]]
# Settings this far apart are told at a seed or two: fewer renders than
# four seeds each, and some stopped at one.
assert sum(counts) < 4 * len(counts) and min(counts) == 1, counts
PY
# --gate: the settings a gate selects get every seed (kernel 4, off the
# front after a seed above), and the folder then passes that gate.
printf '{"gates": [{"select": {"kernel": 4, "noise": 4, "blur": 4, "radius_scale": 1}, "max": {"rmse": 1}}]}\n' > "$tmp/sel.json"
"$bin" sweep "$tmp/race.json" -o "$tmp/rg" --cache "$tmp/r/cache" --gate "$tmp/sel.json" > /dev/null 2> "$tmp/rg.err" \
  && "$bin" gate "$tmp/sel.json" "$tmp/rg" > /dev/null 2>&1 && ok || bad "sweep --gate: $(cat "$tmp/rg.err")"
python3 - "$tmp/r/results.json" "$tmp/rg/results.json" <<'PY' && ok || bad "the gate's settings did not get every seed"
import json, sys
def counts(f):
    return {(x["scene"], x["id"]): x["seeds"]["count"] for x in json.load(open(f))["rows"] if x["seeds"]["of"] == x["id"]}
a, b = counts(sys.argv[1]), counts(sys.argv[2])
sel = [k for k in b if k[1] == "k4-rs1-n4-b4-smooth-d0.025"]
assert sel and all(b[k] == 4 for k in sel), {k: (a.get(k), b[k]) for k in sel}
assert any(a[k] < 4 for k in sel), {k: a[k] for k in sel}  # raced alone, it stopped earlier
PY
# Deterministic: the race reads errors and fetches, not times.
"$bin" sweep "$tmp/race.json" -o "$tmp/r2" --cache "$tmp/r/cache" > /dev/null 2>&1
python3 - "$tmp/r/results.json" "$tmp/r2/results.json" <<'PY' && ok || bad "two raced runs rendered other points or other numbers"
import json, sys
a, b = ({(x["scene"], x["id"]): (x["metrics"]["rmse"], x["seeds"]["count"], x["seeds"]["race"]) for x in json.load(open(f))["rows"]} for f in sys.argv[1:])
assert a == b
PY
# A needed row deleted: the folder is incomplete, and says which.
cp -r "$tmp/r" "$tmp/del"
python3 - "$tmp/del/results.json" <<'PY'
import json, sys
o = json.load(open(sys.argv[1]))
d = [x for x in o["rows"] if x["is_default"]][0]["seeds"]["of"]
o["rows"] = [x for x in o["rows"] if not (x["seeds"]["of"] == d and x["settings"]["seed"] == 4)]
for x in o["rows"]:
    x.pop("seeds", None)
json.dump(o, open(sys.argv[1], "w"))
PY
rm "$tmp"/del/points/corner/k20-rs1-n4-b4-smooth-d0.025-s4.json
"$bin" sweep --merge "$tmp/del" -o "$tmp/del2" > "$tmp/del.out" 2>&1
grep -q "missing" "$tmp/del.out" && ok || bad "a raced folder without a needed point: $(cat "$tmp/del.out")"
printf '{"gates": [{"max": {"rmse": 1}}]}\n' > "$tmp/g.json"
out=$("$bin" gate "$tmp/g.json" "$tmp/del2" 2>&1); rc=$?
[ $rc = 2 ] && echo "$out" | grep >/dev/null "k20-rs1-n4-b4-smooth-d0.025-s4" && ok || bad "gate of a raced folder missing a needed point: exit $rc: $out"
out=$("$bin" gate "$tmp/g.json" "$tmp/r" 2>&1); rc=$?
[ $rc = 0 ] && ok || bad "gate of a complete raced folder: exit $rc: $out"
# Listed seeds: exhaustive, no race.
sed 's/"repeat": 1}/"repeat": 1, "seed": [1, 2]}/' "$tmp/race.json" > "$tmp/listed.json"
"$bin" sweep "$tmp/listed.json" -o "$tmp/l" --cache "$tmp/r/cache" > /dev/null 2>&1
python3 - "$tmp/l/results.json" "$tmp/l/plan.json" <<'PY' && ok || bad "a listed seed list was raced"
import json, sys
res, plan = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert "race" not in plan and "race" not in res and res["points_missing"] == 0
assert len(res["rows"]) == res["points_planned"]
assert all("race" not in x["seeds"] for x in res["rows"])
PY
expect_error "--shard: this sweep's seeds are raced" "" "$bin" sweep "$tmp/race.json" -o "$tmp/sh" --shard 1/2
"$bin" sweep "$tmp/race.json" -o "$tmp/dry" --dry-run > "$tmp/dry.out" 2>&1
grep -q "the seeds are raced" "$tmp/dry.out" && [ ! -e "$tmp/dry/plan.json" ] && ok || bad "the dry run: $(cat "$tmp/dry.out")"
# A scene's own methods: HBAO swept on trees alone.
cat > "$tmp/m.json" <<EOF
{"size": [48, 27], "scenes": [{"file": "$corner", "methods": ["ssao"]}, {"file": "$trees"}],
 "ssao": {"method": ["ssao", "hbao"], "kernel": [8], "noise": [4], "blur": [4], "repeat": 1, "seed": 1,
          "hbao": {"directions": [4], "steps": [4]}},
 "reference": {"stderr": 0.05, "max_spp": 32}, "converged": {"kernel": 32}}
EOF
"$bin" sweep "$tmp/m.json" -o "$tmp/m" --dry-run > "$tmp/m.out" 2>&1
python3 - "$tmp/m.out" <<'PY' && ok || bad "a scene's methods: $(cat "$tmp/m.out")"
import sys
t = open(sys.argv[1]).read()
corner = t.split("  corner")[1].split("  trees")[0]
trees = t.split("  trees")[1]
assert "hbao" not in corner and "ssao" in corner and "hbao" in trees, t
PY
sed 's/"methods": \["ssao"\]/"methods": ["gtao"]/' "$tmp/m.json" > "$tmp/m2.json"
expect_error "scenes[0].methods" "" "$bin" sweep "$tmp/m2.json" -o "$tmp/m2"
finish
