#!/usr/bin/env bash
# Sweeps as users run them, on a toy sweep: the reference cache, --jobs,
# --shard and --merge, --resume after a point is lost and after SIGKILL and
# SIGINT, scene-declared parameters, and bad sweep files (one line naming the
# file and the key, exit 2, nothing written).
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"

cat > "$tmp/toy.json" <<EOF
{"size": [64, 36],
 "scenes": [{"file": "$root/scenes/bundled/corner.gltf"},
            {"file": "$root/scenes/bundled/open_plane.gltf", "name": "plane"}],
 "ssao": {"kernel": [8, 32], "noise": [4, "off"], "blur": [4, "off"], "radius_scale": [1, 2],
          "repeat": 1, "seed": 1},
 "reference": {"stderr": 0.05, "max_spp": 64},
 "converged": {"kernel": 64}}
EOF

# metrics_of DIR: every point's metrics, timings left out (they are measurements).
metrics_of() {
  python3 - "$1" <<'PY'
import json, sys
rows = json.load(open(sys.argv[1] + "/results.json"))["rows"]
for r in sorted(rows, key=lambda r: (r["scene"], r["id"])):
    print(r["scene"], r["id"], json.dumps(r["metrics"], sort_keys=True), json.dumps(r["error_split"], sort_keys=True))
PY
}

"$bin" sweep "$tmp/toy.json" -o "$tmp/a" > "$tmp/a.out" 2> "$tmp/a.err" && [ -s "$tmp/a/results.csv" ] && ok || bad "sweep: $(cat "$tmp/a.err")"
grep -q 'references: [1-9][0-9]* rendered' "$tmp/a.out" && ok || bad "first sweep did not render its references: $(cat "$tmp/a.out")"
planned=$(python3 -c "import json; print(len(json.load(open('$tmp/a/plan.json'))['points']))")
rows=$(python3 -c "import json; print(len(json.load(open('$tmp/a/results.json'))['rows']))")
[ "$planned" = "$rows" ] && [ "$(($(wc -l < "$tmp/a/results.csv") - 1))" = "$rows" ] && ok || bad "results: $rows rows for $planned points"
# The open plane declares kernel, radius, bias, range check: no noise or blur points.
python3 - "$tmp/a/plan.json" <<'PY' && ok || bad "the open plane swept parameters it does not declare"
import json, sys
pts = [p for p in json.load(open(sys.argv[1]))["points"] if p["scene"] == 1 and not p["converged"]]
sys.exit(0 if pts and all(p["noise"] == 4 and p["blur"] == 4 for p in pts) else 1)
PY
# Bias and sampling error apart: the converged point's own sampling error is 0.
python3 - "$tmp/a/results.json" <<'PY' && ok || bad "converged points: method/sampling split wrong"
import json, sys
rows = json.load(open(sys.argv[1]))["rows"]
conv = [r for r in rows if r["converged"]]
sys.exit(0 if conv and all(r["error_split"]["sampling_rmse"] == 0 and
                          abs(r["error_split"]["method_rmse"] - r["metrics"]["rmse"]) < 1e-12 for r in conv) else 1)
PY

# Timing: the AO passes interleaved over each scene's settings in rounds,
# with their quartiles; the composite apart; the converged yardstick one
# consecutive frame.
sed 's/"repeat": 1,/"repeat": 3,/' "$tmp/toy.json" > "$tmp/rounds.json"
"$bin" sweep "$tmp/rounds.json" -o "$tmp/rd" --cache "$tmp/a/cache" > /dev/null 2>&1
python3 - "$tmp/rd/results.json" <<'PY' && ok || bad "rounds: timing not interleaved, or no spread"
import json, sys
rows = json.load(open(sys.argv[1]))["rows"]
ok = True
for r in rows:
    t = r["timing"]
    if r["converged"]:
        ok &= t["rounds"] == 1 and t["order"] == "consecutive"
        continue
    n = sum(1 for x in rows if x["scene"] == r["scene"] and not x["converged"])
    ok &= t["rounds"] == 3 and t["order"] == f"interleaved over {n} settings"
    ok &= 0 < t["frame_q1"] <= t["frame_seconds"] <= t["frame_q3"]
    ok &= t["clock"] == "process-cpu" and t["cpu_frame_seconds"] == t["frame_seconds"]
    ok &= "Phong" not in t["pass_seconds"] or (r["is_default"] and t["composite_seconds"] > 0)
    ok &= r["is_default"] or t["composite_seconds"] == 0
sys.exit(0 if ok else 1)
PY

# Several seeds: every setting once per seed (ids of further seeds end in
# -sN), the converged points once; each row records its seed.
sed 's/"seed": 1}/"seed": [1, 5]}/' "$tmp/toy.json" > "$tmp/seeds.json"
"$bin" sweep "$tmp/seeds.json" -o "$tmp/sd" --cache "$tmp/a/cache" > /dev/null 2>&1
python3 - "$tmp/a/plan.json" "$tmp/sd/results.json" <<'PY' && ok || bad "two seeds: wrong points"
import json, sys
one = json.load(open(sys.argv[1]))["points"]
rows = json.load(open(sys.argv[2]))["rows"]
conv = sum(p["converged"] for p in one)
ids = {(r["scene"], r["id"]) for r in rows}
ok = len(rows) == conv + 2 * (len(one) - conv)
ok = ok and all((r["id"].endswith("-s5")) == (r["settings"]["seed"] == 5) for r in rows)
ok = ok and all(r["settings"]["seed"] == 1 for r in rows if r["converged"])
sys.exit(0 if ok and len(ids) == len(rows) else 1)
PY
# Each row carries its setting over its seeds: the mean, spread and the
# mean's standard error of every metric, measured from the two seeds; one
# seed says its spread is the method's typical one; results.csv the same.
python3 - "$tmp/sd/results.json" "$tmp/a/results.json" "$tmp/sd/results.csv" <<'PY' && ok || bad "the settings over their seeds"
import csv, json, math, sys
rows = {(r["scene"], r["id"]): r for r in json.load(open(sys.argv[1]))["rows"]}
k = ("corner", "k8-rs1-n4-b4-smooth-d0.025")
a, b = rows[k], rows[(k[0], k[1] + "-s5")]
s = a["seeds"]
x, y = a["metrics"]["rmse"], b["metrics"]["rmse"]
assert s == b["seeds"] and s["of"] == k[1] and s["count"] == 2 and s["spread"] == "measured", s
assert abs(s["mean"]["rmse"] - (x + y) / 2) < 1e-12, (s["mean"], x, y)
assert abs(s["sd"]["rmse"] - abs(x - y) / math.sqrt(2)) < 1e-12 and x != y
assert abs(s["stderr"]["rmse"] - s["sd"]["rmse"] / math.sqrt(2)) < 1e-12
one = json.load(open(sys.argv[2]))["rows"]
t = next(r for r in one if r["id"] == k[1] and r["scene"] == "corner")["seeds"]
assert t["count"] == 1 and t["spread"] == "typical" and abs(t["sd"]["rmse"] - t["typical"] * t["mean"]["rmse"]) < 1e-12, t
c = {(r["scene"], r["id"]): r for r in csv.DictReader(open(sys.argv[3]))}
assert float(c[k]["rmse_seed_mean"]) == float("%.9g" % s["mean"]["rmse"]) and c[k]["seeds"] == "2" \
    and c[k]["seed_spread"] == "measured", c[k]
PY

# The report says whether the seed's spread was measured: one seed, the
# page and verdicts.json say it is not (the typical one stands in); two,
# that it is.
"$bin" report "$tmp/a" > /dev/null 2>&1 && "$bin" report "$tmp/sd" > /dev/null 2>&1 \
  && python3 - "$tmp/a" "$tmp/sd" <<'PY' && ok || bad "the report does not say whether the seeds' spread was measured"
import json, sys
one, two = (json.load(open(d + "/report/verdicts.json"))["scenes"]["corner"]["seeds"] for d in sys.argv[1:])
assert one["spread"] == "unmeasured" and one["count"] == 1 and "typical" in one["note"], one
assert two["spread"] == "measured" and two["count"] == 2, two
page = open(sys.argv[1] + "/index.html").read()
assert "Seeds: the seed&#39;s spread is unmeasured" in page or "Seeds: the seed's spread is unmeasured" in page
assert "Seeds: 1 alone" in page and "Seeds: 1, 5 (every setting" in open(sys.argv[2] + "/index.html").read()
PY

# --dry-run: the plan and what the cache holds, nothing written. On a
# fresh folder: every reference and converged image to render; on the
# first run's folder: all of them in the cache, and with --resume every
# point done.
"$bin" sweep "$tmp/toy.json" -o "$tmp/dry" --dry-run > "$tmp/dry.out" 2>&1; rc=$?
[ $rc = 0 ] && [ ! -e "$tmp/dry" ] && grep -q "plan of .*toy.json: $planned points on 2 views, seeds 1 (one" "$tmp/dry.out" \
  && grep -q 'corner (64x36): .* points' "$tmp/dry.out" && grep -q 'ssao .* settings, 0 further seeds, [1-9][0-9]* converged' "$tmp/dry.out" \
  && grep -q "references 0 in the cache and 2 to render" "$tmp/dry.out" && grep -q 'estimate: about' "$tmp/dry.out" \
  && ok || bad "dry run on a fresh folder: exit $rc: $(cat "$tmp/dry.out")"
# The estimate counts the screen-space variants: four of them (two over a
# guard band's wider frame) cost more than none.
python3 - "$tmp/toy.json" "$tmp/toyss.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
t.setdefault("reference", {})["screen_space"] = {"thickness": ["0.5r"], "guard_band": [0, 10], "layers": [1, 2]}
json.dump(t, open(sys.argv[2], "w"))
PY
"$bin" sweep "$tmp/toyss.json" -o "$tmp/dry" --dry-run > "$tmp/dryss.out" 2>&1
python3 - "$tmp/dry.out" "$tmp/dryss.out" <<'PY' && ok || bad "the dry run's estimate does not count the screen-space variants: $(cat "$tmp/dryss.out")"
import re, sys
def refs(f):
    m = re.search(r"references ([0-9.e+-]+) s: the truth and ([0-9]+) screen-space variants", open(f).read())
    return float(m.group(1)), int(m.group(2))
(a, na), (b, nb) = refs(sys.argv[1]), refs(sys.argv[2])
assert na == 0 and nb == 4 and b > 2 * a > 0, (a, na, b, nb)
PY
before=$(find "$tmp/a" -newer "$tmp/a/results.json" | wc -l)
"$bin" sweep "$tmp/toy.json" -o "$tmp/a" --resume --dry-run > "$tmp/dry2.out" 2>&1; rc=$?
[ $rc = 0 ] && grep -q "in all: 0 points to render ($planned done), references 2 in the cache and 0 to render, converged images [0-9]* in the cache and 0 to render" "$tmp/dry2.out" \
  && [ "$(find "$tmp/a" -newer "$tmp/a/results.json" | wc -l)" = "$before" ] \
  && ok || bad "dry run on a done folder: exit $rc: $(cat "$tmp/dry2.out")"
# What a run would refuse, a dry run refuses: --resume into a folder of
# another plan.
sed 's/"kernel": \[8, 32\]/"kernel": [8, 24]/' "$tmp/toy.json" > "$tmp/dryother.json"
expect_error "--resume: the folder holds another plan" "" "$bin" sweep "$tmp/dryother.json" -o "$tmp/a" --resume --dry-run
# Progress in a log (no terminal): a line at every 5% or 10 s, and the last
# with the time taken (from the start with SSAOVAL_PROGRESS=log; a sweep
# this short would otherwise say nothing: 10 s first).
SSAOVAL_PROGRESS=log "$bin" sweep "$tmp/toy.json" -o "$tmp/log" --cache "$tmp/a/cache" > /dev/null 2> "$tmp/log.err"
[ "$(grep -c '^sweep: [0-9]*/[0-9]* ([0-9]*%), [0-9]* s, about [0-9]* s left$' "$tmp/log.err")" -ge 10 ] \
  && tail -1 "$tmp/log.err" | grep -q "^sweep: $planned/$planned done in [0-9]* s$" && ! grep -q $'\r' "$tmp/log.err" \
  && ok || bad "no progress lines in a log: $(cat "$tmp/log.err")"

# The reference cache: a second folder sharing it renders no reference.
"$bin" sweep "$tmp/toy.json" -o "$tmp/b" --cache "$tmp/a/cache" --jobs 2 > "$tmp/b.out" 2> "$tmp/b.err"
grep -q 'references: 0 rendered (0.0 s), [1-9][0-9]* from the cache; converged points: 0 rendered' "$tmp/b.out" \
  && ok || bad "cached reference rendered again: $(cat "$tmp/b.out" "$tmp/b.err")"
# --jobs 2 gives the same results as --jobs 1.
[ "$(metrics_of "$tmp/a")" = "$(metrics_of "$tmp/b")" ] && ok || bad "--jobs 2 results differ from --jobs 1"

# Shards and merge: the union is the whole sweep, with the same results.
"$bin" sweep "$tmp/toy.json" -o "$tmp/s1" --shard 1/2 --cache "$tmp/a/cache" > /dev/null 2>&1
"$bin" sweep "$tmp/toy.json" -o "$tmp/s2" --shard 2/2 --cache "$tmp/a/cache" > /dev/null 2>&1
n1=$(python3 -c "import json; print(len(json.load(open('$tmp/s1/results.json'))['rows']))")
n2=$(python3 -c "import json; print(len(json.load(open('$tmp/s2/results.json'))['rows']))")
[ $((n1 + n2)) = "$planned" ] && [ "$n1" -gt 0 ] && [ "$n2" -gt 0 ] && ok || bad "shards hold $n1 + $n2 of $planned points"
"$bin" sweep --merge "$tmp/s1" "$tmp/s2" -o "$tmp/m" > /dev/null && [ "$(metrics_of "$tmp/a")" = "$(metrics_of "$tmp/m")" ] \
  && ok || bad "merged shards differ from one run"

# --resume redoes exactly what is missing.
victim=$(ls "$tmp/b/points/corner/"k8*.json | head -1)
keep=$(ls "$tmp/b/points/corner/"k32*.json | head -1)
before=$(stat -c %y "$keep")
sleep 1
rm "$victim"
"$bin" sweep "$tmp/toy.json" -o "$tmp/b" --cache "$tmp/a/cache" --resume > /dev/null 2>&1
[ -s "$victim" ] && [ "$(stat -c %y "$keep")" = "$before" ] && ok || bad "--resume did not redo exactly the missing point"
[ "$(metrics_of "$tmp/a")" = "$(metrics_of "$tmp/b")" ] && ok || bad "resumed results differ"
# --resume refuses a folder that holds another plan.
sed 's/"kernel": \[8, 32\]/"kernel": [8, 16]/' "$tmp/toy.json" > "$tmp/other.json"
msg=$("$bin" sweep "$tmp/other.json" -o "$tmp/b" --resume 2>&1 >/dev/null); rc=$?
[ $rc = 2 ] && case "$msg" in *plan.json*--resume*) true;; *) false;; esac && ok || bad "--resume over another plan: exit $rc, $msg"

# Killed sweeps: SIGKILL and SIGINT after some points, then --resume, give
# the uninterrupted results; nothing finished is lost.
for sig in KILL INT; do
  out="$tmp/k$sig"
  "$bin" sweep "$tmp/toy.json" -o "$out" --cache "$tmp/a/cache" > /dev/null 2>&1 &
  pid=$!
  for _ in $(seq 200); do
    [ "$(ls "$out"/points/*/*.json 2>/dev/null | wc -l)" -ge 3 ] && break
    sleep 0.05
  done
  kill -s $sig $pid 2>/dev/null; wait $pid 2>/dev/null
  done_before=$(ls "$out"/points/*/*.json 2>/dev/null | wc -l)
  for f in "$out"/points/*/*.json; do python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$f" || bad "SIG$sig left a corrupt $f"; done
  "$bin" sweep "$tmp/toy.json" -o "$out" --cache "$tmp/a/cache" --resume > /dev/null 2>&1
  [ "$done_before" -ge 3 ] && [ "$(metrics_of "$tmp/a")" = "$(metrics_of "$out")" ] && ok || bad "SIG$sig then --resume: results differ ($done_before done before)"
done

# Bad sweep files: every problem in one line, exit 2, no output folder.
printf '{"scenes": [{"file": "%s/scenes/bundled/corner.gltf"}], "ssao": {"kernal": [8]}}' "$root" > "$tmp/e1.json"
expect_error "ssao.kernal: unknown key" "$tmp/never" "$bin" sweep "$tmp/e1.json" -o "$tmp/never"
printf '{"scenes": [{"file": "%s/scenes/bundled/corner.gltf"}], "ssao": {"kernel": [0, "x"], "noise": ["on"]}, "color": 1}' "$root" > "$tmp/e2.json"
expect_error "ssao.kernel[0]" "$tmp/never" "$bin" sweep "$tmp/e2.json" -o "$tmp/never"
msg=$("$bin" sweep "$tmp/e2.json" -o "$tmp/never" 2>&1)
case "$msg" in *"kernel[0]"*) ;; *) msg="";; esac
case "$msg" in *"kernel[1]"*) ;; *) msg="";; esac
case "$msg" in *"noise[0]"*) ;; *) msg="";; esac
case "$msg" in *"color: unknown key"*) ok;; *) bad "not every problem reported: $("$bin" sweep "$tmp/e2.json" -o "$tmp/never" 2>&1)";; esac
printf '{"scenes": [{"file": "missing.gltf"}]}' > "$tmp/e3.json"
expect_error "scenes[0].file: cannot open" "$tmp/never" "$bin" sweep "$tmp/e3.json" -o "$tmp/never"
printf '{"scenes": [' > "$tmp/e4.json"
expect_error "not valid JSON" "$tmp/never" "$bin" sweep "$tmp/e4.json" -o "$tmp/never"
printf '{"scenes": [{"file": "%s/scenes/bundled/corner.gltf"}], "size": [64]}' "$root" > "$tmp/e5.json"
expect_error "size: expected [WIDTH, HEIGHT]" "$tmp/never" "$bin" sweep "$tmp/e5.json" -o "$tmp/never"
msg=$("$bin" sweep "$tmp/toy.json" -o "$tmp/never" --shard 3/2 2>&1 >/dev/null); rc=$?
[ $rc = 2 ] && ok || bad "--shard 3/2: exit $rc"

# Methods side by side: each its own converged point, its rows labelled by
# method in results.csv and the report's plots; converged points are
# yardsticks, never candidates.
cat > "$tmp/methods.json" <<EOF
{"size": [64, 36], "scenes": [{"file": "$root/scenes/bundled/corner.gltf"}],
 "ssao": {"kernel": [8], "noise": [4], "blur": [4], "repeat": 1, "method": ["ssao", "hbao", "gtao"],
          "hbao": {"directions": [4], "steps": [2]}, "gtao": {"slices": [2], "steps": [2]}},
 "reference": {"stderr": 0.05, "max_spp": 64}, "converged": {"kernel": 64}}
EOF
"$bin" sweep "$tmp/methods.json" -o "$tmp/m" > /dev/null 2>&1 && "$bin" report "$tmp/m" > /dev/null 2>&1 \
  && ok || bad "a sweep across methods failed"
python3 - "$tmp/m" <<'PY' && ok || bad "methods: rows, converged points or labels missing"
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/results.csv")))
methods = {r["method"] for r in rows}
conv = {r["method"] for r in rows if r["converged"] == "1"}
dat = open(d + "/report/corner.dat").read()  # every setting, labelled, for the plots
html = open(d + "/index.html").read()
# The error split names the methods' converged settings (as yardsticks); no
# other part of the page offers them.
import re
html = re.sub(r'<p class="split">.*?<table class="split">.*?</table>', '', html, flags=re.S)
split_ok = all(r["method_rmse"] for r in rows if r["converged"] == "0")
ok = methods == {"ssao", "hbao", "gtao"} and conv == methods and split_ok
ok = ok and "hbao d4x2" in dat and "gtao sl2x2" in dat and "hbao-converged-rs1" not in html
sys.exit(0 if ok else 1)
PY

finish
