#!/usr/bin/env bash
# The project's own accuracy gate: the CI sweep of the bundled scenes
# (gates/ci-sweep.json), gated by gates/ci.json against the committed
# baseline (gates/baseline). A change that makes the SSAO worse, or moves
# the reference, fails here. JUnit XML lands in OUT/ci-gate.xml.
set -uo pipefail
bin=$1 root=$2 out=$3
rm -rf "$out/ci-gate"
"$bin" sweep "$root/gates/ci-sweep.json" -o "$out/ci-gate" > /dev/null || exit 1
"$bin" gate "$root/gates/ci.json" "$out/ci-gate" --baseline "$root/gates/baseline" --junit "$out/ci-gate.xml"
rc=$?
[ $rc = 0 ] || exit $rc
# A gate that must see a change of a given size ("detect", relative to the
# baseline) and cannot is bad input naming what stops it: the relative
# allowance itself, or the seeds (what a kernel change spreads the paired
# seeds to: the two sides' own spread); one it can see passes.
. "$(dirname "$0")/lib.sh"
det() { printf '{"gates": [{"name": "r", "scene": "*", "regression": {"rmse": %s}}]}' "$1" > "$tmp/det.json"; }
det '{"relative": 0.05, "sigmas": 3, "detect": 0.01}'
expect_error "regression.rmse.detect 0.01: on " "" \
  "$bin" gate "$tmp/det.json" "$out/ci-gate" --baseline "$root/gates/baseline"
msg=$("$bin" gate "$tmp/det.json" "$out/ci-gate" --baseline "$root/gates/baseline" 2>&1 >/dev/null)
case "$msg" in *"its relative allowance 0.05 alone is more: lower it") ok ;; *) bad "detect under the relative allowance: $msg" ;; esac
det '{"relative": 0.005, "sigmas": 3, "detect": 0.02}'
msg=$("$bin" gate "$tmp/det.json" "$out/ci-gate" --baseline "$root/gates/baseline" 2>&1 >/dev/null)
case "$msg" in *" at 4 seeds: about "*" seeds needed (the sweep's ssao.seed)") ok ;; *) bad "detect beyond the seeds: $msg" ;; esac
det '{"relative": 0.005, "sigmas": 3, "detect": 0.99}'
"$bin" gate "$tmp/det.json" "$out/ci-gate" --baseline "$root/gates/baseline" > /dev/null 2>&1 && ok || bad "a detectable change refused"
finish
