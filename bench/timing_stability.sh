#!/usr/bin/env bash
# Timing stability (bench/README.md): the same sweep run twice on a warm
# cache, the second time with a busy loop beside it, and how much of what
# the report says held still: per scene, Kendall's tau between the two
# runs' orderings of the settings by time (by CPU time and by wall time,
# both measured in each run), and whether the budget picks and the Pareto
# front (up to marked ties) came out the same, for a report ranked by each
# clock; and that the errors held still too: the same in both runs, and
# no tie of a pick hiding an error difference beyond both spreads (the
# reference's noise and the seeds').
#
#   bash bench/timing_stability.sh [SWEEP.json] [OUT] [BUSY_SECONDS]
#
# Defaults: the main job's sweep, /tmp/ssaoval-stability, 120 s of busy
# loop (it starts with the second run, so a long sweep sees it for part of
# its run: a load that comes and goes). Prints a table; writes OUT/summary.json.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
sweep=${1:-$root/reports/sweeps/default.json}
out=${2:-/tmp/ssaoval-stability}
busy=${3:-120}
bin=$root/build/ssaoval
export SSAOVAL_PROGRESS=0 MESA_SHADER_CACHE_DIR=${MESA_SHADER_CACHE_DIR:-$root/build/mesa-cache}
mkdir -p "$out"
# REUSE=1: judge the runs already in OUT again (after a change to the
# report's rules), without sweeping.
if [ "${REUSE:-0}" = 1 ] && [ -f "$out/a/results.json" ] && [ -f "$out/b/results.json" ]; then
  t0=0 t1=$(python3 -c "import json; print(json.load(open('$out/summary.json'))['run_a_seconds'])")
  t2=$(python3 -c "import json; s = json.load(open('$out/summary.json')); print($t1 + s['run_b_seconds_busy'])")
else
  # The cache first (references and converged images), untimed here.
  "$bin" sweep "$sweep" -o "$out/warmup" --cache "$out/cache" > /dev/null
  rm -rf "$out/a" "$out/b"
  t0=$(date +%s.%N)
  "$bin" sweep "$sweep" -o "$out/a" --cache "$out/cache" > /dev/null
  t1=$(date +%s.%N)
  timeout "$busy" sh -c 'while :; do :; done' &
  loop=$!
  "$bin" sweep "$sweep" -o "$out/b" --cache "$out/cache" > /dev/null
  t2=$(date +%s.%N)
  kill "$loop" 2> /dev/null || true
  wait "$loop" 2> /dev/null || true
fi
# A copy of each run ranked by each clock: the report ranks by
# timing.frame_seconds and its quartiles, so the wall clock's replace them.
for run in a b; do
  for clock in cpu wall; do
    d=$out/$run-$clock
    rm -rf "$d"; mkdir -p "$d"
    cp "$out/$run/plan.json" "$d/"
    ln -s "$out/$run/points" "$d/points"
    python3 - "$out/$run/results.json" "$d/results.json" "$clock" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
if sys.argv[3] == "wall":
    for r in d["rows"]:
        t = r["timing"]
        t["frame_seconds"], t["frame_q1"], t["frame_q3"] = t["wall_frame_seconds"], t["wall_q1"], t["wall_q3"]
json.dump(d, open(sys.argv[2], "w"))
PY
    "$bin" report "$d" > /dev/null
  done
done
python3 - "$out" "$(python3 -c "print($t1 - $t0)")" "$(python3 -c "print($t2 - $t1)")" <<'PY'
import json, sys
out, ta, tb = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])

def rows(run):
    d = json.load(open(f"{out}/{run}/results.json"))
    return {(r["scene"], r["id"]): r for r in d["rows"] if not r["converged"]}

def tau(x, y):
    """Kendall's tau-b of two equal-length lists."""
    n, c, d, tx, ty = len(x), 0, 0, 0, 0
    for i in range(n):
        for j in range(i + 1, n):
            a, b = x[i] - x[j], y[i] - y[j]
            if a == 0 and b == 0:
                continue
            if a == 0:
                tx += 1
            elif b == 0:
                ty += 1
            elif (a > 0) == (b > 0):
                c += 1
            else:
                d += 1
    den = ((c + d + tx) * (c + d + ty)) ** 0.5
    return (c - d) / den if den else 1.0

ra, rb = rows("a"), rows("b")
scenes = sorted({s for s, _ in ra})
summary = {"run_a_seconds": ta, "run_b_seconds_busy": tb, "scenes": {}}
print(f"run a {ta:.1f} s; run b (busy loop beside it) {tb:.1f} s")
print(f"{'scene':18} {'tau cpu':>8} {'tau wall':>8} {'ratio spread cpu':>17} {'wall':>6}   picks cpu/wall   front cpu/wall")
worst = {"cpu": 1.0, "wall": 1.0}
same_all = {"cpu": True, "wall": True}
for s in scenes + ["all_scenes"]:
    line = {}
    if s != "all_scenes":
        keys = sorted(k for k in ra if k[0] == s and k in rb)
        for clock, key in (("cpu", "cpu_frame_seconds"), ("wall", "wall_frame_seconds")):
            x = [ra[k]["timing"][key] for k in keys]
            y = [rb[k]["timing"][key] for k in keys]
            line["tau_" + clock] = tau(x, y)
            worst[clock] = min(worst[clock], line["tau_" + clock])
            # how far each setting's time ratio to the scene's median moved
            mx, my = sorted(x)[len(x) // 2], sorted(y)[len(y) // 2]
            moves = sorted(abs((b / my) / (a / mx) - 1) for a, b in zip(x, y))
            line["ratio_change_p90_" + clock] = moves[int(0.9 * (len(moves) - 1))]
    for clock in ("cpu", "wall"):
        va = json.load(open(f"{out}/a-{clock}/report/verdicts.json"))
        vb = json.load(open(f"{out}/b-{clock}/report/verdicts.json"))
        va = va["all_scenes"] if s == "all_scenes" else va["scenes"][s]
        vb = vb["all_scenes"] if s == "all_scenes" else vb["scenes"][s]
        # Up to marked ties: the same pick, or one run's pick marked a tie
        # in the other.
        def held(x, y):
            return x["pick"] == y["pick"] or (x["pick"] is not None and x["pick"] in y["ties"]) \
                or (y["pick"] is not None and y["pick"] in x["ties"])
        picks = all(held(x, y) for x, y in zip(va["budgets"], vb["budgets"]))
        # Up to marked ties: every confident member of one front is on the other.
        fa = {e["id"] for e in va["front"]}
        fb = {e["id"] for e in vb["front"]}
        ca = {e["id"] for e in va["front"] if not e["tie"]}
        cb = {e["id"] for e in vb["front"] if not e["tie"]}
        front = ca <= fb and cb <= fa
        line["picks_same_" + clock], line["front_same_" + clock] = picks, front
        same_all[clock] &= picks and front
    summary["scenes"][s] = line
    yn = lambda b: "same" if b else "DIFF"
    if s == "all_scenes":
        print(f"{s:18} {'':>8} {'':>8} {'':>17} {'':>6}   {yn(line['picks_same_cpu']):>4}/{yn(line['picks_same_wall']):<4}       "
              f"{yn(line['front_same_cpu']):>4}/{yn(line['front_same_wall'])}")
    else:
        print(f"{s:18} {line['tau_cpu']:8.3f} {line['tau_wall']:8.3f} {line['ratio_change_p90_cpu']:16.1%} "
              f"{line['ratio_change_p90_wall']:6.1%}   {yn(line['picks_same_cpu']):>4}/{yn(line['picks_same_wall']):<4}       "
              f"{yn(line['front_same_cpu']):>4}/{yn(line['front_same_wall'])}")
# Errors: the same inputs and seeds give the same errors in both runs (the
# settings' means over their seeds too), and no tie of a pick hides an error
# difference larger than both spreads: within 2 standard uncertainties of
# the difference (the reference's noise over the pixels and each setting's
# seed standard error, from results.json's "seeds").
def unc(r, metric="rmse"):
    m, sd = r["metrics"], r.get("seeds") or {}
    ref = m["ref_noise"] / m["valid_pixels"] ** 0.5 if m.get("ref_noise") is not None and m.get("valid_pixels") else 0
    se = (sd.get("stderr") or {}).get(metric) or 0
    return (ref * ref + se * se) ** 0.5
def mean(r, metric="rmse"):
    return ((r.get("seeds") or {}).get("mean") or {}).get(metric, r["metrics"][metric])
errors_same = all(ra[k]["metrics"]["rmse"] == rb[k]["metrics"]["rmse"] and mean(ra[k]) == mean(rb[k])
                  for k in ra if k in rb)
hidden = []
va = json.load(open(f"{out}/a-cpu/report/verdicts.json"))
for s, v in va["scenes"].items():
    for b in v["budgets"]:
        if b["pick"] is None or (s, b["pick"]) not in ra:
            continue
        p = ra[(s, b["pick"])]
        for t in b["ties"]:
            q = ra.get((s, t))
            # A tie may be better than the pick beyond the spreads (it might
            # fit the budget: a tie of time); worse beyond them, it would be
            # a difference called a tie.
            if q and mean(q) - mean(p) > 2 * (unc(p) ** 2 + unc(q) ** 2) ** 0.5:
                hidden.append((s, b["budget"], b["pick"], t))
summary["errors_same"] = errors_same
summary["ties_hiding_an_error_difference"] = hidden
print(f"errors: the same in both runs: {errors_same}; ties hiding an error difference beyond both "
      f"spreads: {len(hidden)}{' ' + str(hidden[:3]) if hidden else ''}")
summary["worst_tau"] = worst
summary["all_verdicts_same"] = same_all
print(f"worst tau: cpu {worst['cpu']:.3f}, wall {worst['wall']:.3f}; every pick and front the same: "
      f"cpu {same_all['cpu']}, wall {same_all['wall']}")
json.dump(summary, open(f"{out}/summary.json", "w"), indent=1)
PY
