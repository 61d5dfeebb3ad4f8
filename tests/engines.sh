#!/usr/bin/env bash
# The worked examples of external renderers (scripts/engines/), run at small
# sizes: Cycles' AO pass (a path tracer written elsewhere) must agree with
# the reference within the two renderers' own noise, a permanent
# cross-check of the reference; EEVEE's screen-space AO (under xvfb-run)
# must sweep, report and time like any point. Both pass the convention check.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
# These sweep files are ours: their commands run with consent.
export SSAOVAL_ALLOW_COMMANDS=1
# The sweep file of the README, at a test's size: one scene, fewer settings.
python3 - "$root/scripts/engines/blender.json" "$tmp/bl.json" "$root" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
root = sys.argv[3]
s["size"] = [64, 36]
s["scenes"] = [{"file": root + "/scenes/bundled/corner.gltf"}]
s["ssao"].update({"kernel": [8], "repeat": 1, "seed": [1, 2]})
for r in s["renderers"].values():
    r["command"] = [root + "/scripts/engines/" + w[2:] if w.startswith("./") else w
                    for w in r["command"]]
    r.pop("converged", None)
s["renderers"]["cycles"]["params"] = {"samples": [256]}
s["renderers"]["eevee"]["params"] = {"distance": [1], "samples": [16]}
json.dump(s, open(sys.argv[2], "w"))
PY
"$bin" sweep "$tmp/bl.json" -o "$tmp/bl" --jobs 2 > /dev/null 2> "$tmp/bl.err" && ok || bad "blender sweep: $(tail -3 "$tmp/bl.err")"
pts=$tmp/bl/points/corner
# Cycles' own noise from its two seeds: E (c1 - c2)^2 = 2 sigma_c^2.
"$bin" compare "$pts/cycles-rs1-samples256.exr" "$pts/cycles-rs1-samples256-s2.exr" --json "$tmp/c12.json" > /dev/null \
  && ok || bad "compare of Cycles' two seeds"
python3 - "$pts/cycles-rs1-samples256.json" "$tmp/c12.json" <<'PY' && ok || bad "Cycles against the reference: beyond their noise"
import json, math, sys
m = json.load(open(sys.argv[1]))["metrics"]
sc2 = json.load(open(sys.argv[2]))["rmse"] ** 2 / 2     # Cycles' variance
noise2 = sc2 + m["ref_noise"] ** 2                                 # + the reference's
n = m["valid_pixels"]
# A mean of n squared errors of variance `noise2` lies within 4 of its
# standard errors (sqrt(2 / n) of it, for Gaussian errors) of noise2; the
# mean error within 4 standard errors of 0.
rmse_ok = m["rmse"] ** 2 <= noise2 * (1 + 4 * math.sqrt(2 / n))
bias_ok = abs(m["bias"]) <= 4 * math.sqrt(noise2 / n)
print(f"cycles 256 spp: rmse {m['rmse']:.5f}, noise sqrt({sc2:.3g} + {m['ref_noise'] ** 2:.3g}) = "
      f"{math.sqrt(noise2):.5f}, bias {m['bias']:.2e} (4 se {4 * math.sqrt(noise2 / n):.2e}), {n} px")
sys.exit(0 if rmse_ok and bias_ok else 1)
PY
python3 - "$tmp/bl/results.json" <<'PY' && ok || bad "EEVEE's row"
import json, sys
rows = {r["id"]: r for r in json.load(open(sys.argv[1]))["rows"]}
e = rows["eevee-rs1-distance1-samples16"]
# Both return their depth (Z): scored on their own first surfaces, which
# are the reference's but at a few pixels (counted, not scored).
for r in (e, rows["cycles-rs1-samples256"]):
    m = r["metrics"]
    assert r["mask"] == "own" and m["mask_disagree"] <= 0.02 * m["valid_pixels"], (r["id"], m)
assert e["timing"]["clock"] == "json:render_cpu_seconds" and e["timing"]["frame_seconds"] > 0
assert 0 < e["metrics"]["rmse"] < 0.5 and "eevee.sh" in e["provenance"]["command"]
PY
"$bin" report "$tmp/bl" > "$tmp/report.out" 2>&1 && grep -q 'eevee distance=1 samples=16' "$tmp/bl/index.html" && ok \
  || bad "the report lacks EEVEE: $(cat "$tmp/report.out")"
finish
