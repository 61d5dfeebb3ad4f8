#!/usr/bin/env bash
# The Khronos glTF validator as an independent judge of what the loader
# reads: both run over assimp-testmodels' glTF2 folder and the project's own
# cases (tests/gltf_cases/). Every file where they disagree (one accepts,
# the other refuses) must be listed, with the reason, in the table of
# scenes/README.md, and every file listed there must still disagree.
set -uo pipefail
bin=$1 src=$2
corpus=/usr/share/assimp/models
node_dir=$src/tests/validator
fail() { echo "FAIL: $*"; echo "0 passed, 1 failed"; exit 1; }
[ -d "$corpus/glTF2" ] || fail "$corpus/glTF2 missing (scripts/setup.sh installs assimp-testmodels)"
[ -d "$node_dir/node_modules/gltf-validator" ] || fail "the validator is not installed (scripts/setup.sh runs npm ci in tests/validator)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

files=()
while IFS= read -r -d '' f; do files+=("$f"); done < <(find "$corpus/glTF2" \( -name '*.gltf' -o -name '*.glb' \) -print0 | sort -z)
for f in "$src"/tests/gltf_cases/*.gltf; do files+=("$f"); done
node "$node_dir/validate.js" "${files[@]}" > "$tmp/validator.tsv" || fail "the validator did not run"
[ "$(wc -l < "$tmp/validator.tsv")" -eq "${#files[@]}" ] || fail "the validator judged $(wc -l < "$tmp/validator.tsv") of ${#files[@]} files"

agree=0
: > "$tmp/found"
while IFS=$'\t' read -r f errors codes; do
  case $f in
    "$corpus"/*) name=${f#"$corpus"/} ;;
    *) name=tests/gltf_cases/$(basename "$f") ;;
  esac
  timeout 60 "$bin" scene-info "$f" > /dev/null 2>&1
  rc=$?
  [ "$rc" -eq 0 ] || [ "$rc" -eq 2 ] || fail "$name: scene-info exit $rc (a crash or an internal error)"
  loader=$([ "$rc" -eq 0 ] && echo accepts || echo refuses)
  validator=$([ "$errors" -eq 0 ] && echo accepts || echo refuses)
  if [ "$loader" = "$validator" ]; then
    agree=$((agree + 1))
  else
    printf '%s\t%s\t%s\n' "$name" "$loader" "$validator" >> "$tmp/found"
    echo "  differ: $name: loader $loader, validator $validator ${codes:+($codes)}"
  fi
done < "$tmp/validator.tsv"

# The documented list: rows "| `FILE` | accepts|refuses | accepts|refuses | why |".
sed -n 's/^| `\([^`]*\)` | \(accepts\|refuses\) | \(accepts\|refuses\) | .*/\1\t\2\t\3/p' \
  "$src/scenes/README.md" | sort > "$tmp/documented"
sort -o "$tmp/found" "$tmp/found"
pass=0 failed=0
if diff "$tmp/documented" "$tmp/found" > "$tmp/diff"; then
  pass=$((pass + 1))
else
  echo "FAIL: the disagreements differ from scenes/README.md's table (< documented, > found):"
  cat "$tmp/diff"
  failed=$((failed + 1))
fi
[ "$agree" -ge 40 ] && pass=$((pass + 1)) || { echo "FAIL: only $agree files agreed"; failed=$((failed + 1)); }
echo "  ${#files[@]} files: $agree agree, $(wc -l < "$tmp/found") differ (each listed in scenes/README.md)"
echo "$pass passed, $failed failed"
[ "$failed" -eq 0 ]
