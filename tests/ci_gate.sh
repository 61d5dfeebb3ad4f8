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
