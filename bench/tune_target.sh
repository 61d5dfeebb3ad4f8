#!/usr/bin/env bash
# The tuner against the grid (reports/README.md, "Tuning"): for each of the
# four methods, `ssaoval tune` at the design default's fetches per pixel on
# the default sweep's views and reference, trained on the corner, the room
# and the trees, held out on the rest of the stills, beside the best
# setting of the exhaustive grid (the default sweep with every seed), and
# the share of the grid's renders the search took.
#   bash bench/tune_target.sh [OUT] [GRID_OUT]
# GRID_OUT: a finished run of the default sweep with "seed": [1, 2, 3, 4]
# (made into OUT/grid when not given: about 100 s on a warm cache).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${SSAOVAL:-$root/build/ssaoval}
out=${1:-$root/build/tune-target}
grid=${2:-}
mkdir -p "$out"
export SSAOVAL_PROGRESS=${SSAOVAL_PROGRESS:-0}
python3 - "$root" "$out" <<'PY'
import copy, json, sys
root, out = sys.argv[1:]
d = json.load(open(root + "/reports/sweeps/default.json"))
def entry(s):
    s = copy.deepcopy(s)
    s["file"] = root + "/" + s["file"].replace("../../", "")
    for k in ("params", "description", "methods"):
        s.pop(k, None)
    return s
by = {s.get("name") or s["file"].split("/")[-1].split(".")[0]: s for s in d["scenes"]}
train = [entry(by[n]) for n in ("corner", "room", "trees")]
held = [entry(by[n]) for n in ("sphere_plane", "plates", "thin_walls", "haus", "engine")]
# The seed draws SSAO's kernel: it trains on two seeds, the others on one.
plan = {"gtao": ([1], [2, 3, 4], 11, None), "hbao": ([1], [2, 3, 4], 11, None),
        "alchemy": ([1], [2, 3, 4], 16, None),
        "ssao": ([1, 2], [3, 4], 30, None)}
for m, (seeds, held_seeds, evals, params) in plan.items():
    t = {"size": d["size"], "scenes": train, "reference": d["reference"],
         "tune": {"methods": [m], "budget": {"fetches_per_pixel": "default"}, "seeds": seeds,
                  "held_out_seeds": held_seeds, "evaluations": evals, "held_out_scenes": held}}
    if params:
        t["tune"]["params"] = params
    json.dump(t, open(f"{out}/{m}.json", "w"), indent=1)
g = copy.deepcopy(d)
for s in g["scenes"]:
    s["file"] = root + "/" + s["file"].replace("../../", "")
    for v in s.get("views", []):
        if "path" in v:
            v["path"] = root + "/" + v["path"].replace("../../", "")
g["ssao"]["seed"] = [1, 2, 3, 4]
json.dump(g, open(f"{out}/grid.json", "w"), indent=1)
PY
if [ -z "$grid" ]; then
  grid=$out/grid
  [ -f "$grid/results.json" ] || "$bin" sweep "$out/grid.json" -o "$grid" --cache "$out/cache" > /dev/null
fi
for m in gtao hbao alchemy ssao; do
  mkdir -p "$out/$m"
  [ -d "$out/$m/cache" ] || cp -r "$out/cache" "$out/$m/cache" 2> /dev/null || true
  "$bin" tune "$out/$m.json" -o "$out/$m" --grid "$grid" > /dev/null
done
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
def cell(b, k):
    x = b.get(k)
    se = x["stderr"]
    return "%.4f" % x["mean"] + (" ± %.4f" % se if se is not None and se >= 5e-5 else "")
print("| method | search renders / grid's | held-out seeds: tuned, grid's best | held-out scenes: tuned, grid's best |")
print("|---|---|---|---|")
for m in ("gtao", "hbao", "alchemy", "ssao"):
    t = json.load(open(f"{out}/{m}/tune.json"))["methods"][m]
    g = t["grid"]
    print(f"| {m} | {t['search_renders']} / {g['renders']} ({100 * g['search_share']:.0f}%) | "
          f"{cell(t['held_out_seeds'], 'tuned')}, {cell(t['held_out_seeds'], 'grid')} | "
          f"{cell(t['held_out_scenes'], 'tuned')}, {cell(t['held_out_scenes'], 'grid')} |")
PY
