#!/usr/bin/env bash
# ssaoval views: views worth measuring AO in, for scenes without cameras:
# on the bundled room (inside) and on a third-party model of Debian's assimp
# corpus (around it), each with at least the documented valid fraction,
# ready to paste into a sweep (which then runs), the same for a seed; and a
# view that starts inside a solid flagged by the sweep.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
room=$root/scenes/bundled/room.gltf
engine=/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb

# valid_at_least OUT MIN COUNT: COUNT views printed, each "valid P%" >= MIN.
valid_at_least() {
  python3 - "$1" "$2" "$3" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
v = [int(x) for x in re.findall(r"valid (\d+)% at", text)]
sys.exit(0 if len(v) == int(sys.argv[3]) and min(v) >= int(sys.argv[2]) else 1)
PY
}

"$bin" views "$room" -n 3 --size 96x54 --sheet "$tmp/sheet.png" > "$tmp/room.out" 2>&1; rc=$?
[ $rc = 0 ] && valid_at_least "$tmp/room.out" 50 3 && grep -q 'inside, 1.6 above the floor' "$tmp/room.out" && ok \
  || bad "room: exit $rc, or views under 50% valid: $(cat "$tmp/room.out")"
iinfo "$tmp/sheet.png" 2>/dev/null | grep -qE '496 x +98,' && ok || bad "the contact sheet: $(iinfo "$tmp/sheet.png" 2>&1)"

# --json: a sweep file's views, the same bytes for the same seed.
"$bin" views "$room" -n 3 --json > "$tmp/v1.json" && "$bin" views "$room" -n 3 --json > "$tmp/v2.json" \
  && cmp -s "$tmp/v1.json" "$tmp/v2.json" && ok || bad "views --json differs between two runs of one seed"
python3 - "$tmp/v1.json" "$room" "$tmp/sw.json" <<'PY' || bad "--json is not a views array"
import json, sys
views = json.load(open(sys.argv[1]))["views"]
assert len(views) == 3 and all(set(v) == {"name", "look_from", "look_at", "yfov"} for v in views)
json.dump({"size": [48, 27], "scenes": [{"file": sys.argv[2], "views": views}],
           "ssao": {"kernel": [8], "noise": [4], "blur": [4], "repeat": 1},
           "reference": {"stderr": 0.05, "max_spp": 16}, "converged": {"kernel": 16}}, open(sys.argv[3], "w"))
PY
"$bin" sweep "$tmp/sw.json" -o "$tmp/sw" > /dev/null 2> "$tmp/sw.err" && ! grep -q warning "$tmp/sw.err" && ok \
  || bad "the proposed views do not sweep cleanly: $(cat "$tmp/sw.err")"

# Scale: the room at 1e-3 and at 1e3 gets the same views, scaled (each eye
# halfway up a room not of a person's size).
"$bin" views "$root/scenes/bundled/room_1e-3.gltf" -n 2 --json > "$tmp/small.json" 2>&1 \
  && "$bin" views "$root/scenes/bundled/room_1e3.gltf" -n 2 --json > "$tmp/large.json" 2>&1 \
  && python3 - "$tmp/small.json" "$tmp/large.json" <<'PY' && ok || bad "views are not scale-invariant: $(cat "$tmp/small.json" "$tmp/large.json" | head -20)"
import json, sys
a, b = (json.load(open(f))["views"] for f in sys.argv[1:])
ok = len(a) == len(b) == 2
for u, v in zip(a, b):
    for k in ("look_from", "look_at"):
        ok &= all(abs(y - 1e6 * x) <= 1e-4 * max(1.0, abs(y)) for x, y in zip(u[k], v[k]))
sys.exit(0 if ok else 1)
PY

# A bundled object with no inside (a sphere on a plane): views around it.
"$bin" views "$root/scenes/bundled/sphere_plane.gltf" -n 2 --size 96x54 > "$tmp/sphere.out" 2>&1; rc=$?
[ $rc = 0 ] && valid_at_least "$tmp/sphere.out" 50 2 && grep -q 'around the object' "$tmp/sphere.out" && ok \
  || bad "sphere_plane: exit $rc: $(cat "$tmp/sphere.out")"
# A third-party model: most pixels surface (inside its casings, which are a
# tenth of it across, or around it).
if [ -f "$engine" ]; then
  "$bin" views "$engine" -n 2 --size 96x54 > "$tmp/engine.out" 2>&1; rc=$?
  [ $rc = 0 ] && valid_at_least "$tmp/engine.out" 50 2 && ok \
    || bad "2CylinderEngine: exit $rc: $(cat "$tmp/engine.out")"
else
  bad "$engine missing (scripts/setup.sh installs assimp-testmodels)"
fi

# A view that starts inside a solid (the bundled sphere) is flagged by name.
cat > "$tmp/inside.json" <<JSON
{"size": [48, 27], "scenes": [{"file": "$root/scenes/bundled/sphere_plane.gltf",
  "views": [{"name": "in_sphere", "look_from": [0, 0.5, 0], "look_at": [1, 0.5, 0]}]}],
 "ssao": {"kernel": [8], "repeat": 1}, "reference": {"stderr": 0.05, "max_spp": 16}, "converged": {"kernel": 16}}
JSON
"$bin" sweep "$tmp/inside.json" -o "$tmp/in" > /dev/null 2> "$tmp/in.err"
grep -q "view 'in_sphere' starts inside geometry" "$tmp/in.err" && ok || bad "a view inside the sphere was not flagged: $(cat "$tmp/in.err")"

expect_error "-n: " "" "$bin" views "$room" -n 0
expect_error "$tmp/none.gltf" "" "$bin" views "$tmp/none.gltf"
# A lone scanned object with no floor (the assimp corpus's Wuson figurine,
# converted as scenes/real/ are) at three scales and four aspects: every
# view proposed is around it, framed so that its surface covers at least
# half of the frame, and all the views asked for are found.
wuson=/usr/share/assimp/models/PLY/Wuson.ply
if assimp export "$wuson" "$tmp/wuson.glb" -fglb2 > /dev/null 2>&1; then
  for v in "1e-3 1e-3 1e-3" "1 1 1" "1e3 1e3 1e3" "10 1 1" "1 0.1 1" "0.3 3 0.3" "0.05 5 0.05"; do
    python3 "$root/tests/views/rescale.py" "$tmp/wuson.glb" "$tmp/w.glb" $v
    "$bin" views "$tmp/w.glb" -n 4 > "$tmp/w.out" 2>&1; rc=$?
    [ $rc = 0 ] && valid_at_least "$tmp/w.out" 50 4 && [ "$(grep -c 'around the object' "$tmp/w.out")" = 4 ] && ok \
      || bad "Wuson scaled $v: exit $rc: $(cat "$tmp/w.out")"
  done
else
  skip "assimp cannot convert $wuson"
fi

# Procedurally made levels (tests/views/gen_level.py): rooms with doorways,
# crates and pillars, alone and standing on open terrain up to 200 m wide
# (the rooms 1% of the bounds): the views asked for, all from inside.
for g in "4 3 1 0" "3 2 1 100" "3 2 2 200" "8 6 3 0"; do
  python3 "$root/tests/views/gen_level.py" "$tmp/level.gltf" $g
  "$bin" views "$tmp/level.gltf" -n 6 > "$tmp/l.out" 2>&1; rc=$?
  [ $rc = 0 ] && valid_at_least "$tmp/l.out" 50 6 && [ "$(grep -c 'inside, 1.6 above the floor' "$tmp/l.out")" = 6 ] && ok \
    || bad "level $g: exit $rc: $(cat "$tmp/l.out")"
done
# Asked for more views than it can find: fewer, and why, in numbers.
python3 "$root/tests/views/gen_level.py" "$tmp/one.gltf" 1 1 1 0
"$bin" views "$tmp/one.gltf" -n 64 > "$tmp/one.out" 2> "$tmp/one.err"; rc=$?
[ $rc = 0 ] && grep -qE "[0-9]+ of the 64 views asked for: of [0-9]+ candidates \(8 directions from each eye found inside\) [0-9]+ see surface" "$tmp/one.err" \
  && grep -q "ask for -n" "$tmp/one.err" && ok || bad "fewer views than asked: exit $rc: $(cat "$tmp/one.err")"
# --path: a walk through the views, each in sight of the one before; a
# path render --path takes.
"$bin" views "$room" -n 4 --path "$tmp/walk.json" > "$tmp/walk.out" 2>&1 \
  && grep -q "a walk through 4 of the 4 views" "$tmp/walk.out" \
  && "$bin" render "$room" --path "$tmp/walk.json" --size 32x18 -o "$tmp/walk" > /dev/null 2>&1 \
  && [ "$(python3 -c "import json; print(json.load(open('$tmp/walk/frames.json'))['frames'])")" = 73 ] && ok \
  || bad "views --path: $(cat "$tmp/walk.out")"
finish
