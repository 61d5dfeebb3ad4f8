#!/usr/bin/env bash
# scene-info on every glTF 2.0 file of Debian's assimp-testmodels: valid files
# load with the independently counted triangles, broken ones give their
# one-line error and exit 2, none crashes or hangs.
set -uo pipefail
bin=$1 here=$2
root=/usr/share/assimp/models/glTF2
[ -d "$root" ] || { echo "FAIL: $root missing (scripts/setup.sh installs assimp-testmodels)"; echo "0 passed, 1 failed"; exit 1; }
pass=0 fail=0
while IFS= read -r -d '' f; do
  rel=${f#$root/}
  want=$(awk -F'\t' -v r="$rel" '$1 == r { print $2 }' "$here/corpus_expected.txt")
  out=$(timeout 60 "$bin" scene-info --json "$f" 2>&1); rc=$?
  if [ -n "$want" ]; then
    lines=$(printf '%s\n' "$out" | wc -l)
    if [ "$rc" -eq 2 ] && [ "$lines" -eq 1 ] && [[ "$out" == "ssaoval: $f: "*"$want"* ]]; then
      pass=$((pass + 1))
    else
      echo "FAIL: $rel: want exit 2 and '$want', got exit $rc: $out"; fail=$((fail + 1))
    fi
  else
    expect=$(python3 "$here/corpus_counts.py" "$f")
    got=$(printf '%s' "$out" | python3 -c 'import json,sys; print(json.load(sys.stdin)["triangles"])' 2>/dev/null)
    if [ "$rc" -eq 0 ] && [ "$got" = "$expect" ]; then
      pass=$((pass + 1))
    else
      echo "FAIL: $rel: exit $rc, triangles '$got', independent count $expect: ${out:0:200}"; fail=$((fail + 1))
    fi
  fi
done < <(find "$root" \( -name '*.gltf' -o -name '*.glb' \) -print0 | sort -z)
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ] && [ "$pass" -ge 40 ]
