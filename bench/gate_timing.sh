#!/usr/bin/env bash
# Timing gates against identical runs (reports/README.md, "Timing"): the
# same sweep run RUNS times on a warm cache, every pair gated both ways
# with the documented default time gate ({"regression": {"frame_seconds":
# {"sigmas": 3}}}): how many checks fail between runs that changed nothing
# (false reds), and the per-point time ratios between runs; then one run
# with a user shader that does twice the work, gated against each of the
# identical runs, which must fail.
#
#   bash bench/gate_timing.sh [RUNS] [OUT]
#
# Defaults: 6 runs, /tmp/ssaoval-gate-timing, 320x180 (SIZE, HEIGHT),
# PASSES=3. Prints a table; writes
# OUT/summary.json.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
runs=${1:-6}
out=${2:-/tmp/ssaoval-gate-timing}
bin=$root/build/ssaoval
export SSAOVAL_PROGRESS=0 MESA_SHADER_CACHE_DIR=${MESA_SHADER_CACHE_DIR:-$root/build/mesa-cache}
rm -rf "$out"; mkdir -p "$out"
b=$root/scenes/bundled
cp "$root/ssao/examples/ao_minimal.frag" "$out/mine.frag"
# The slow twin: its fetches made PASSES times over (default 3), about
# twice the frame time at this size (the sweep has no blur, so that the AO
# pass is most of a frame; the depth pre-pass stays as it is); the summary
# says the ratio measured.
python3 - "$out/mine.frag" "$out/slow.frag" "${PASSES:-3}" <<'PY'
import sys
src = open(sys.argv[1]).read()
passes = int(sys.argv[3])
loop = "    for (int i = 0; i < 4; i++) {"
assert loop in src
# Every pass counts (occ / (4 passes) is the same AO), and each samples a
# hair further out, so that no compiler can merge the fetches.
src = src.replace("    float occ = 0.0;\n", "    float occ = 0.0;\n    for (int pass = 0; pass < %d; pass++) {\n" % passes, 1)
src = src.replace("dirs[i] * step)", "dirs[i] * step * (1.0 + 1e-4 * float(pass)))", 1)
src = src.replace("    o_ao = clamp(1.0 - u_strength * occ / 4.0", "    }\n    o_ao = clamp(1.0 - u_strength * occ / %.1f" % (4.0 * passes), 1)
open(sys.argv[2], "w").write(src)
PY
sweep() { # FRAGMENT OUT_JSON
  cat > "$2" <<JSON
{"size": [${SIZE:-320}, ${HEIGHT:-180}],
 "scenes": [{"file": "$b/corner.gltf"}, {"file": "$b/room.gltf"}, {"file": "$b/sphere_plane.gltf"},
            {"file": "$b/trees.gltf"}],
 "ssao": {"method": ["ssao", "mine"], "kernel": [8, 20, 64], "noise": [4, "off"], "blur": ["off"],
          "grid": ["kernel", "noise"], "repeat": 5,
          "custom": {"mine": {"fragment": "$1", "uniforms": {"u_strength": [1]}}}},
 "reference": {"stderr": 0.05, "max_spp": 64}, "converged": {"kernel": 64}}
JSON
}
sweep "$out/mine.frag" "$out/same.json"
sweep "$out/slow.frag" "$out/slow.json"
printf '{"gates": [{"name": "time", "regression": {"frame_seconds": {"sigmas": 3}}}]}\n' > "$out/gate.json"
"$bin" sweep "$out/same.json" -o "$out/warmup" --cache "$out/cache" > /dev/null
for i in $(seq 1 "$runs"); do
  "$bin" sweep "$out/same.json" -o "$out/run$i" --cache "$out/cache" > /dev/null
done
"$bin" sweep "$out/slow.json" -o "$out/slow" --cache "$out/cache" > /dev/null
red=0 pairs=0
for i in $(seq 1 "$runs"); do
  for j in $(seq 1 "$runs"); do
    [ "$i" = "$j" ] && continue
    pairs=$((pairs + 1))
    rc=0; "$bin" gate "$out/gate.json" "$out/run$i" --baseline "$out/run$j" > "$out/gate-$i-$j.txt" || rc=$?
    [ "$rc" = 1 ] && red=$((red + 1))
    [ "$rc" -le 1 ] || { cat "$out/gate-$i-$j.txt"; exit 1; }
  done
done
caught=0
for j in $(seq 1 "$runs"); do
  rc=0; "$bin" gate "$out/gate.json" "$out/slow" --baseline "$out/run$j" > "$out/gate-slow-$j.txt" || rc=$?
  [ "$rc" = 1 ] && caught=$((caught + 1))
done
python3 - "$out" "$runs" "$pairs" "$red" "$caught" "${PASSES:-3}" <<'PY'
import glob, json, math, re, statistics, sys
out, runs, pairs, red, caught = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
def times(d):
    return {(r["scene"], r["id"]): r["timing"]["frame_seconds"]
            for r in json.load(open(d + "/results.json"))["rows"] if not r["converged"]}
t = [times(f"{out}/run{i}") for i in range(1, runs + 1)]
slow = times(out + "/slow")
logs = [math.log(a[k] / b[k]) for i, a in enumerate(t) for j, b in enumerate(t) if i < j for k in a]
ratios = [math.exp(x) for x in logs]
mine = [k for k in slow if k[1].startswith("mine")]
slow_ratios = sorted(slow[k] / statistics.median(x[k] for x in t) for k in mine)
slow_ratio = statistics.median(slow_ratios)
# The slow twin's checks that failed, of all its checks against every run.
slow_checks = slow_failed = 0
for f in glob.glob(out + "/gate-slow-*.txt"):
    for line in open(f):
        w = line.split()
        if len(w) > 2 and w[1].startswith("mine") and w[-1] in ("pass", "FAIL"):
            slow_checks += 1
            slow_failed += w[-1] == "FAIL"
fails = sum(int(re.search(r"(\d+) failed", open(f).read().splitlines()[-1]).group(1))
            for f in glob.glob(out + "/gate-[0-9]*.txt"))
s = {"runs": runs, "points_timed": len(t[0]), "pairs_gated": pairs, "pairs_red": red,
     "checks_failed_between_identical_runs": fails,
     "ratio_min": min(ratios), "ratio_max": max(ratios),
     "log_ratio_sd": statistics.pstdev(logs),
     "slow_shader_time_ratio": slow_ratio, "slow_shader_ratio_range": [slow_ratios[0], slow_ratios[-1]],
     "slow_runs_caught": caught, "slow_checks": slow_checks, "slow_checks_failed": slow_failed}
json.dump(s, open(out + "/summary.json", "w"), indent=1)
print(f"{runs} identical runs, {len(t[0])} timed points each: {red} of {pairs} ordered pairs red "
      f"({fails} failed checks); per-point time ratios {min(ratios):.3f} to {max(ratios):.3f}, "
      f"sd of log ratio {statistics.pstdev(logs):.4f}")
print(f"its shader with {sys.argv[6]}x the fetches: {slow_ratio:.2f}x the time (points "
      f"{slow_ratios[0]:.2f}x to {slow_ratios[-1]:.2f}x), the gate red against {caught} of {runs} "
      f"runs, {slow_failed} of its {slow_checks} checks failed")
PY
