#!/usr/bin/env bash
# ssaoval gate as CI runs it: a pass, a fail (with its heatmap), a value
# exactly at the limit, a regression caught against a baseline, a moved
# value caught by a stability limit, JUnit XML, --update-baseline, missing
# results and malformed gate files (exit 2, one line, every problem).
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"

cat > "$tmp/toy.json" <<JSON
{"size": [64, 36], "scenes": [{"file": "$root/scenes/bundled/corner.gltf"}],
 "ssao": {"kernel": [8, 20], "noise": [4], "blur": [4], "repeat": 1},
 "reference": {"stderr": 0.05, "max_spp": 64}, "converged": {"kernel": 64}}
JSON
"$bin" sweep "$tmp/toy.json" -o "$tmp/r" > /dev/null 2>&1 || bad "sweep failed"
rmse=$(python3 -c "import json; print(repr([r for r in json.load(open('$tmp/r/results.json'))['rows'] if r['is_default']][0]['metrics']['rmse']))")

gate() { printf '%s' "$1" > "$tmp/g.json"; shift; "$bin" gate "$tmp/g.json" "$@"; }

# scaled_baseline F: $tmp/base/results.json is the results with every rmse times F
# (beside the plan they came from).
scaled_baseline() {
  edited_baseline "r['metrics']['rmse'] *= float(sys.argv[2])" "$1"
}
# edited_baseline PYTHON ARG: $tmp/base holds $tmp/r's points, each point's
# JSON r edited by PYTHON (sys.argv[2] is ARG, seeds the plan's seed list),
# collected again by a merge: its rows' seeds blocks are their numbers'
# (a row without its block is refused as incomplete).
edited_baseline() {
  rm -rf "$tmp/base" "$tmp/base_src" && cp -r "$tmp/r" "$tmp/base_src"
  python3 - "$tmp/base_src" "$2" "${3:-}" <<PY
import glob, json, sys
seeds = json.load(open(sys.argv[1] + "/plan.json"))["seeds"]
for f in glob.glob(sys.argv[1] + "/points/*/*.json"):
    r = json.load(open(f))
    $1
    json.dump(r, open(f, "w"))
PY
  "$bin" sweep --merge "$tmp/base_src" -o "$tmp/base" > /dev/null 2>&1 || bad "merge of the edited baseline"
}

out=$(gate '{"gates": [{"select": {"is_default": true}, "max": {"rmse": 0.9}, "min": {"ssim": 0.1}}]}' "$tmp/r"); rc=$?
[ $rc = 0 ] && echo "$out" | grep >/dev/null '2 checks, 2 passed, 0 failed, 0 skipped: pass' && ok || bad "pass: exit $rc: $out"

out=$(gate '{"gates": [{"select": {"is_default": true}, "max": {"rmse": 0.001}}]}' "$tmp/r" --junit "$tmp/j.xml"); rc=$?
[ $rc = 1 ] && echo "$out" | grep >/dev/null 'FAIL' && ok || bad "fail: exit $rc: $out"
heat=$(echo "$out" | sed -n 's/.*heatmap: //p')
[ -n "$heat" ] && [ -s "$heat" ] && ok || bad "a failure names no heatmap file: $out"
python3 - "$tmp/j.xml" <<'PY' && ok || bad "JUnit XML"
import sys, xml.etree.ElementTree as E
s = E.parse(sys.argv[1]).getroot().find("testsuite")
cases = s.findall("testcase")
sys.exit(0 if s.get("tests") == "1" and s.get("failures") == "1" and len(cases) == 1 and cases[0].find("failure") is not None else 1)
PY
# What CI viewers show: the attributes the Jenkins schema requires (checked
# by xmllint against the project's statement of them), and a failure's text
# that says the metric, the point, the value, the limit and the margin (GitLab
# shows the text alone).
command -v xmllint > /dev/null || skip "xmllint (libxml2-utils) is missing"
xmllint --noout --schema "$root/tests/junit/jenkins-junit.xsd" "$tmp/j.xml" 2> "$tmp/xsd.err" && ok \
  || bad "JUnit fails the schema: $(cat "$tmp/xsd.err")"
python3 - "$tmp/j.xml" <<'PY' && ok || bad "JUnit failure text"
import sys, xml.etree.ElementTree as E
f = E.parse(sys.argv[1]).getroot().find("testsuite").find("testcase").find("failure")
t = f.text
sys.exit(0 if all(k in t for k in ("gate: gates[0]", "point: corner/", "check: rmse <= 0.001",
                                   "value: 0.", "limit: 0.001", "margin: -"))
         and "margin" in f.get("message") else 1)
PY
echo "$out" | grep >/dev/null '^gate: gates\[0\]$' && ok || bad "the console does not name the gate: $out"
out=$(gate '{"gates": [{"select": {"is_default": true}, "max": {"rmse": 0.001}}, {"name": "later", "regression": {"rmse": {"relative": 0.1}}}]}' "$tmp/r" --skip-regression --summary-md "$tmp/sum.md" --junit "$tmp/j2.xml"); rc=$?
[ $rc = 1 ] && echo "$out" | grep >/dev/null '3 checks, 0 passed, 1 failed, 2 skipped: FAIL' && ok || bad "skips counted: $out"
grep -q '3 checks: 0 passed, 1 failed, 2 skipped' "$tmp/sum.md" && grep -qF '| gates\[0\] | corner/' "$tmp/sum.md" \
  && ok || bad "summary-md: $(cat "$tmp/sum.md")"
xmllint --noout --schema "$root/tests/junit/jenkins-junit.xsd" "$tmp/j2.xml" 2> /dev/null && ok || bad "JUnit with a skip fails the schema"
mkdir -p "$tmp/md"
# A failure's JUnit message names its point; GitLab's attachment form
# carries its heatmap; the summary shows it as an image relative to the
# summary file (the artifact holds both).
out=$(gate '{"gates": [{"select": {"is_default": true}, "max": {"rmse": 0.001}}]}' "$tmp/r" --junit "$tmp/jf.xml" --summary-md "$tmp/md/fail.md"); rc=$?
python3 - "$tmp/jf.xml" "$tmp/md/fail.md" <<'PY' && ok || bad "a failure's point, attachment or image: $out"
import os, re, sys, xml.etree.ElementTree as E
c = E.parse(sys.argv[1]).getroot().find("testsuite").find("testcase")
assert c.find("failure").get("message").startswith("corner/"), c.find("failure").get("message")
att = re.fullmatch(r"\[\[ATTACHMENT\|(.+)\]\]", c.find("system-out").text).group(1)
assert os.path.isfile(att), att
img = re.search(r"!\[heatmap\]\(([^)]+)\)", open(sys.argv[2]).read()).group(1)
assert os.path.isfile(os.path.join(os.path.dirname(sys.argv[2]), img)) and not img.startswith("/"), img
PY
xmllint --noout --schema "$root/tests/junit/jenkins-junit.xsd" "$tmp/jf.xml" 2> /dev/null && ok || bad "a failure's JUnit with its attachment fails the schema"
expect_error "gates[1].name: 'a' is the name of gates[0] too" "" \
  gate '{"gates": [{"name": "a", "max": {"rmse": 1}}, {"name": "a", "max": {"rmse": 2}}]}' "$tmp/r"
long=$(printf 'n%.0s' $(seq 120))
expect_error "gates[0].name: expected a string of at most 95 characters" "" \
  gate "{\"gates\": [{\"name\": \"$long\", \"max\": {\"rmse\": 1}}]}" "$tmp/r"

# Exactly at the limit passes (the value printed with full precision).
out=$(gate "{\"gates\": [{\"select\": {\"is_default\": true}, \"max\": {\"rmse\": $rmse}, \"min\": {\"rmse\": $rmse}}]}" "$tmp/r"); rc=$?
[ $rc = 0 ] && ok || bad "a value at the limit failed: $out"

# Regression against a baseline: a copy of the results with rmse 10% lower
# is the baseline; the real results then grew by ~11% > 5%.
mkdir -p "$tmp/base"
scaled_baseline 0.9
reg='{"gates": [{"regression": {"rmse": {"relative": 0.05, "sigmas": 3}}}]}'
out=$(gate "$reg" "$tmp/r" --baseline "$tmp/base"); rc=$?
[ $rc = 1 ] && echo "$out" | grep >/dev/null 'rmse <= baseline' && ok || bad "regression not caught: exit $rc: $out"
# Within the allowance (2% lower baseline) it passes.
scaled_baseline 0.98
out=$(gate "$reg" "$tmp/r" --baseline "$tmp/base"); rc=$?
[ $rc = 0 ] && ok || bad "a 2% change failed a 5% regression limit: $out"
# What a CI page shows of a pass: every regression check's smallest
# detectable change (its allowance at its seeds and sigmas: the console's
# "detects" column, JUnit's output, the summary), each check's real time
# (its point's timed frames), and the summary's headroom: each gate's
# tightest check.
out=$(gate "$reg" "$tmp/r" --baseline "$tmp/base" --junit "$tmp/jp.xml" --summary-md "$tmp/pass.md"); rc=$?
python3 - "$tmp/jp.xml" "$tmp/pass.md" "$tmp/r/results.json" <<'PY' && ok || bad "the pass's detectable change, times or headroom: $out"
import json, re, sys, xml.etree.ElementTree as E
s = E.parse(sys.argv[1]).getroot().find("testsuite")
cases = s.findall("testcase")
rows = {(r["scene"], r["id"]): r for r in json.load(open(sys.argv[3]))["rows"]}
for c in cases:
    scene = c.get("classname").split(".", 1)[1]
    point = c.get("name").split(": ")[0]
    t = rows[(scene, point)]["timing"]
    assert abs(float(c.get("time")) - t["wall_frame_seconds"] * t["repeat"]) < 1e-5, (c.get("time"), t)
    det = c.find("system-out").text
    assert re.match(r"detects: [0-9.e-]+ \([0-9.]+%\)$", det), det
assert float(s.get("time")) > 0
md = open(sys.argv[2]).read()
assert "The tightest check of each gate" in md and "| detects |" in md and "%)" in md, md
PY
echo "$out" | grep >/dev/null "detects  result$" && ok || bad "the console has no detects column: $out"
xmllint --noout --schema "$root/tests/junit/jenkins-junit.xsd" "$tmp/jp.xml" 2> /dev/null && ok || bad "a pass's JUnit fails the schema"
# A stability limit catches a move either way: a 10% higher baseline.
scaled_baseline 1.1
out=$(gate '{"gates": [{"stable": {"rmse": {"relative": 0.02}}}]}' "$tmp/r" --baseline "$tmp/base"); rc=$?
[ $rc = 1 ] && ok || bad "stability limit missed an improvement-looking move: exit $rc"
out=$(gate "$reg" "$tmp/r" --baseline "$tmp/base"); rc=$?
[ $rc = 0 ] && ok || bad "regression limit failed an improvement: $out"

# Seeds (reports/README.md, "Seeds"): a regression compares a setting with
# its baseline seed by seed. shifted_baseline A B: every seed's rmse in the
# baseline times A (odd seeds) or B (even seeds, by their index in the plan).
shifted_baseline() {
  edited_baseline "r['metrics']['rmse'] *= float(sys.argv[2] if seeds.index(r['settings']['seed']) % 2 == 0 else sys.argv[3])" "$1" "$2"
}
tight='{"gates": [{"regression": {"rmse": {"relative": 0.01, "sigmas": 3}}}]}'
# Every seed 2% better in the baseline: the same seeds moved alike, the
# paired differences have no spread, a 2% regression fails a 1% limit (one
# check per setting, on its first seed's row; a one-seed allowance of the
# typical spread would have let it through).
shifted_baseline 0.98 0.98
out=$(gate "$tight" "$tmp/r" --baseline "$tmp/base"); rc=$?
settings=$(python3 -c "import json; print(sum(1 for r in json.load(open('$tmp/r/results.json'))['rows'] if r['seeds']['of'] == r['id'] and not r['converged']))")
[ $rc = 1 ] && [ "$(echo "$out" | grep -c 'rmse <= baseline')" = "$settings" ] \
  && ! echo "$out" | grep >/dev/null -- '-s[0-9] ' && ok || bad "a 2% shift of every seed was not caught once per setting: exit $rc: $out"
# A gate that selects a further seed alone still checks its setting (on
# that row: never no check at all).
out=$(gate '{"gates": [{"select": {"seed": 2}, "regression": {"rmse": {"relative": 0.01, "sigmas": 3}}}]}' "$tmp/r" --baseline "$tmp/base"); rc=$?
[ $rc = 1 ] && [ "$(echo "$out" | grep -c -- '-s2 .*rmse <= baseline.*FAIL')" = "$settings" ] \
  && ok || bad "a gate of seed 2 alone: exit $rc: $out"
# Seeds moved either way by 3% (a changed kernel would): their mean holds,
# the spread of the differences is the allowance, and it passes.
shifted_baseline 0.97 1.03
out=$(gate "$tight" "$tmp/r" --baseline "$tmp/base"); rc=$?
[ $rc = 0 ] && ok || bad "seeds moved either way, their mean held, failed: exit $rc: $out"

# --update-baseline: writes a baseline when the absolute limits pass (even
# past a regression against the old one: that is what an intended change
# looks like), not when an absolute limit fails.
out=$(gate "$reg" "$tmp/r" --baseline "$tmp/new" --update-baseline); rc=$?
# same_results A B: the same rows and metrics (a baseline is written
# portable: its paths differ from the results').
same_results() {
  python3 - "$1" "$2" <<'PY'
import json, sys
a, b = (json.load(open(f))["rows"] for f in sys.argv[1:])
key = lambda rows: sorted((r["scene"], r["id"], json.dumps(r["metrics"], sort_keys=True)) for r in rows)
sys.exit(0 if key(a) == key(b) else 1)
PY
}
[ $rc = 0 ] && same_results "$tmp/r/results.json" "$tmp/new/results.json" && ok || bad "--update-baseline: $out"
out=$(gate '{"gates": [{"max": {"rmse": 0.001}}]}' "$tmp/r" --baseline "$tmp/base" --update-baseline); rc=$?
[ $rc = 1 ] && ! same_results "$tmp/r/results.json" "$tmp/base/results.json" && ok || bad "a failing absolute limit updated the baseline"
cp "$tmp/base/results.json" "$tmp/old.json"
out=$(gate '{"gates": [{"stable": {"rmse": {"relative": 0.001}}, "max": {"rmse": 0.9}}]}' "$tmp/r" --baseline "$tmp/base" --update-baseline); rc=$?
[ $rc = 0 ] && same_results "$tmp/r/results.json" "$tmp/base/results.json" && ok || bad "an intended change (stability check failing) did not update the baseline: exit $rc"

# Bad input: exit 2, one line naming the file and the key.
printf '{"gates": [{"max": {"rmse": 1}}]}' > "$tmp/ok.json"
expect_error "results.json: no results" "" "$bin" gate "$tmp/ok.json" "$tmp/nowhere"
expect_error "no baseline results" "" "$bin" gate "$tmp/ok.json" "$tmp/r" --baseline "$tmp/nobase"
printf '{"gates": [{"max": {"rmsee": 1, "banding": "x"}, "colour": 1}], "extra": 2}' > "$tmp/bad.json"
expect_error "gates[0].max.rmsee: unknown metric" "" "$bin" gate "$tmp/bad.json" "$tmp/r"
msg=$("$bin" gate "$tmp/bad.json" "$tmp/r" 2>&1)
missing=""
for part in "gates[0].max.rmsee" "gates[0].max.banding: expected a number" "gates[0].colour: unknown key" "extra: unknown key"; do
  case "$msg" in *"$part"*) ;; *) missing="$missing $part";; esac
done
[ -z "$missing" ] && ok || bad "not every problem at once (missing$missing): $msg"
printf '{"gates": [{"scene": "nosuch", "max": {"rmse": 1}}]}' > "$tmp/none.json"
expect_error "no result matches scene 'nosuch'" "" "$bin" gate "$tmp/none.json" "$tmp/r"
printf '{"gates": [{"regression": {"rmse": {"percent": 5}}}]}' > "$tmp/reg.json"
expect_error "regression.rmse.percent: unknown key" "" "$bin" gate "$tmp/reg.json" "$tmp/r"
printf '{"gates": ' > "$tmp/trunc.json"
expect_error "not valid JSON" "" "$bin" gate "$tmp/trunc.json" "$tmp/r"
printf '{"gates": [{"name": "empty"}]}' > "$tmp/empty.json"
expect_error "no max, min, regression or stable limit" "" "$bin" gate "$tmp/empty.json" "$tmp/r"

finish
