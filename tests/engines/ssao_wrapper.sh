#!/usr/bin/env bash
# An external renderer for tests/own_ao.sh: the suite's own SSAO run as a
# command (ssaoval render), told the camera through the sweep's
# placeholders, then, by MODE, made wrong the ways a real engine's camera
# goes wrong, or made to fail.
#   ssao_wrapper.sh MODE SSAOVAL SCENE OUT FROM AT UP YFOV_DEG NEAR FAR W H RADIUS KERNEL [CAMERA.json]
# MODE: ok | flip | mirror | shift | fov | size | inf | orphan, or fail | hang (at
# kernel 32 only: the convention check, at the first kernel, passes), or
# views that are not the view: degrees (yfov in radians read as degrees),
# half (half the field of view), away (looking the other way), constant (a
# flat 0.5), scene (another bundled scene drawn); fin (a block of pixels
# whose depth says another first surface). Channels: ao, depth.
set -euo pipefail
mode=$1 ssaoval=$2 scene=$3 out=$4 from=$5 at=$6 up=$7 yfov=$8 near=$9 far=${10}
w=${11} h=${12} radius=${13} kernel=${14} camera=${15:-}
# {camera}: the same values, as JSON of the types its readers expect.
if [ -n "$camera" ]; then
  python3 - "$camera" "$w" "$from" "$scene" <<'PY' || { echo "wrapper: bad camera.json" >&2; exit 4; }
import json, sys
c = json.load(open(sys.argv[1]))
assert c["width"] == int(sys.argv[2]) and c["scene"] == sys.argv[4]
assert c["look_from"] == [float(x) for x in sys.argv[3].split(",")]
assert all(len(c[k]) == 3 for k in ("look_from", "look_at", "up"))
assert all(len(c[k]) == 16 and all(isinstance(x, (int, float)) for x in c[k]) for k in ("view_matrix", "proj_matrix"))
assert isinstance(c["point"], str) and isinstance(c["yfov"], float) and c["kernel"] >= 1
PY
  # WRAPPER_FRAMELOG: each run's {frame} and {time} (a path view's), as told.
  [ -z "${WRAPPER_FRAMELOG:-}" ] || python3 -c "import json, sys; c = json.load(open(sys.argv[1])); print(c['frame'], c['time'])" \
    "$camera" >> "$WRAPPER_FRAMELOG"
fi
if [ "$kernel" = 32 ]; then
  case "$mode" in
    fail) echo "wrapper: the engine could not load $scene" >&2; exit 3 ;;
    hang) echo "wrapper: hanging" >&2
          [ -n "${WRAPPER_PIDFILE:-}" ] && echo $$ > "$WRAPPER_PIDFILE"
          exec sleep 600 ;;
  esac
fi
# orphan: leaves a process of its own session running (its pid in
# WRAPPER_PIDFILE), then draws as ok does.
if [ "$mode" = orphan ]; then
  setsid sleep 600 < /dev/null > /dev/null 2>&1 &
  [ -n "${WRAPPER_PIDFILE:-}" ] && echo $! > "$WRAPPER_PIDFILE"
fi
case "$mode" in
  degrees) yfov=$(python3 -c "import math; print(math.radians($yfov))") ;;
  half) yfov=$(python3 -c "print($yfov / 2)") ;;
  away) at=$(python3 -c "f=[float(x) for x in '$from'.split(',')]; a=[float(x) for x in '$at'.split(',')]
print(','.join(str(2*p-q) for p, q in zip(f, a)))") ;;
  scene) scene=$(dirname "$scene")/sphere_plane.gltf ;;
esac
size="${w}x${h}"
[ "$mode" = size ] && size="$((w + 1))x${h}"
if [ "$mode" = fov ]; then
  # The other axis: yfov taken as the horizontal field of view.
  yfov=$(python3 -c "import math; print(2*math.degrees(math.atan(math.tan(math.radians($yfov)/2)*$h/$w)))")
fi
"$ssaoval" render "$scene" --look-from "$from" --look-at "$at" --up "$up" --yfov "$yfov" \
  --near "$near" --far "$far" --size "$size" --radius "$radius" --kernel "$kernel" \
  --reproducible -o "$out.raw.exr" > /dev/null
case "$mode" in
  flip) oiiotool "$out.raw.exr" --ch ao --flip -o "$out.exr" ;;
  mirror) oiiotool "$out.raw.exr" --ch ao --flop -o "$out.exr" ;;
  shift) oiiotool "$out.raw.exr" --ch ao --cshift +1+0 -o "$out.exr" ;;
  constant) oiiotool "$out.raw.exr" --ch ao --mulc 0 --addc 0.5 -o "$out.exr" ;;
  # fin: a 4x4 block whose first surface is another (its depth 0.1): the
  # suite counts it, from the depth channel, and does not score it.
  fin) oiiotool "$out.raw.exr" --ch ao,depth --fill:color=1,0.1 4x4+20+10 -o "$out.exr" ;;
  inf) oiiotool "$out.raw.exr" --ch ao --mulc 0 --powc -1 -o "$out.exr" ;;
  *) oiiotool "$out.raw.exr" --ch ao,depth -o "$out.exr" ;;
esac
rm -f "$out.raw.exr"
