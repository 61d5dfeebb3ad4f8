#!/usr/bin/env bash
# A sweep split into shards run by GNU parallel on this machine, two at a
# time, sharing one reference cache, then merged: the merged results equal
# a single run's (every metric of every point; timings are measurements and
# are left out), and the merge of the shards is complete.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
command -v parallel >/dev/null || { skip "GNU parallel is not installed"; finish; exit; }

cat > "$tmp/toy.json" <<JSON
{"size": [48, 27],
 "scenes": [{"file": "$root/scenes/bundled/corner.gltf"}, {"file": "$root/scenes/bundled/room.gltf"}],
 "ssao": {"kernel": [8, 20], "noise": [4, "off"], "blur": [4], "repeat": 1, "seed": [1, 2]},
 "reference": {"stderr": 0.05, "max_spp": 64}, "converged": {"kernel": 64}}
JSON
metrics_of() {
  python3 - "$1" <<'PY'
import json, sys
rows = json.load(open(sys.argv[1] + "/results.json"))["rows"]
for r in sorted(rows, key=lambda r: (r["scene"], r["id"])):
    prov = {k: v for k, v in r["provenance"].items() if k != "reference"}
    print(r["scene"], r["id"], json.dumps(r["metrics"], sort_keys=True),
          json.dumps(r["error_split"], sort_keys=True), json.dumps(prov, sort_keys=True))
PY
}

"$bin" sweep "$tmp/toy.json" -o "$tmp/one" > /dev/null 2>&1 && ok || bad "single run failed"
parallel --will-cite -j 2 --halt now,fail=1 \
  "'$bin' sweep '$tmp/toy.json' -o '$tmp/shards/{}' --shard {}/3 --cache '$tmp/shared'" ::: 1 2 3 \
  > "$tmp/par.out" 2>&1 && ok || bad "parallel shards failed: $(tail -3 "$tmp/par.out")"
"$bin" sweep --merge "$tmp"/shards/1 "$tmp"/shards/2 "$tmp"/shards/3 -o "$tmp/merged" > /dev/null 2> "$tmp/merge.err" \
  && ! grep -q missing "$tmp/merge.err" && ok || bad "merge: $(cat "$tmp/merge.err")"
[ "$(metrics_of "$tmp/one")" = "$(metrics_of "$tmp/merged")" ] && ok \
  || bad "merged shards differ from one run: $(diff <(metrics_of "$tmp/one") <(metrics_of "$tmp/merged") | head -4)"
# The shared cache holds one reference per scene, whichever shard made it.
[ "$(ls "$tmp"/shared/ref-*.exr | wc -l)" = 2 ] && ok || bad "shared cache: $(ls "$tmp/shared")"
"$bin" report "$tmp/merged" > /dev/null 2>&1 && ok || bad "report of the merged folder failed"
finish
