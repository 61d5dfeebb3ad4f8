#!/usr/bin/env bash
# EEVEE needs a display: blender_ao.py under a virtual X server of its own
# (xvfb-run, on Mesa's llvmpipe here). `xvfb-run -a` picks the first free
# display number, and two started at once (a sweep's --jobs) can pick the
# same one: the loser's Xvfb fails to start, before Blender runs. Only that
# failure is tried again, on another number.
#   eevee.sh BLENDER_AO.py ARGS...   (the script's own arguments after it: the
#   script is named in the sweep's command, so that its bytes are in the
#   renderer's source hash)
set -uo pipefail
script=$1; shift
for try in 1 2 3 4 5; do
  err=$(mktemp)
  xvfb-run -a -n $((99 + RANDOM % 400)) -e "$err" \
    blender -b --factory-startup --python-exit-code 1 -P "$script" -- --engine eevee "$@"
  rc=$?
  if [ $rc -ne 0 ] && grep -q "Xvfb failed to start\|Server is already active" "$err" 2>/dev/null; then
    rm -f "$err"; sleep 0.$((RANDOM % 9 + 1)); continue
  fi
  [ $rc -ne 0 ] && cat "$err" >&2
  rm -f "$err"
  exit $rc
done
echo "eevee.sh: no display: Xvfb failed to start 5 times" >&2
exit 1
