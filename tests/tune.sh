#!/usr/bin/env bash
# ssaoval tune (reports/README.md, "Tuning"): NLopt searches a method's
# continuous settings, each evaluation a cached sweep of one setting.
# Known answers: GTAO's falloff on the corner and the room agrees with a
# fine grid's best within its error bars (and halves the default's error,
# as measured by hand on a game level); SSAO's depth bias on the open plane
# reaches the region of no false occlusion (as good as the grid's best,
# better than the design's bias). Then: the same seeds give the same
# result, a rerun resumes from its cache (no render), the held-out seeds and
# scenes are measured beside the default, and bad tune blocks are one line.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
b=$root/scenes/bundled
cat > "$tmp/gtao.json" <<EOF
{"size": [96, 54], "scenes": [{"file": "$b/corner.gltf"}, {"file": "$b/room.gltf"}],
 "reference": {"stderr": 0.03, "max_spp": 128, "screen_space": {"thickness": ["0.5r"]}},
 "tune": {"methods": ["gtao"], "params": {"gtao": {"falloff": [0.001, 1]}}, "evaluations": 12,
          "held_out_scenes": [{"file": "$b/trees.gltf"}]}}
EOF
"$bin" tune "$tmp/gtao.json" -o "$tmp/t" > /dev/null 2> "$tmp/t.err" && ok || bad "tune gtao: $(cat "$tmp/t.err")"
# The grid: the same views and seeds, falloff from 0.001 to 1.
cat > "$tmp/grid.json" <<EOF
{"size": [96, 54], "scenes": [{"file": "$b/corner.gltf"}, {"file": "$b/room.gltf"}],
 "reference": {"stderr": 0.03, "max_spp": 128, "screen_space": {"thickness": ["0.5r"]}},
 "ssao": {"method": ["gtao"], "gtao": {"falloff": [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.615, 1]},
          "seed": [1, 2], "repeat": 1}}
EOF
"$bin" sweep "$tmp/grid.json" -o "$tmp/g" --cache "$tmp/t/cache" > /dev/null 2>&1 || bad "the grid"
python3 - "$tmp/t/tune.json" "$tmp/g/results.json" <<'PY' && ok || bad "GTAO's tuned falloff against the grid's best"
import json, math, sys
t = json.load(open(sys.argv[1]))["methods"]["gtao"]
rows = json.load(open(sys.argv[2]))["rows"]
by = {}
for r in rows:
    if r["converged"] or r["settings"].get("method") != "gtao":
        continue
    by.setdefault(r["settings"]["falloff"], []).append(r["metrics"]["rmse"])
grid = {f: sum(v) / len(v) for f, v in by.items() if len(v) == 4}  # 2 views x 2 seeds
best_f = min(grid, key=grid.get)
tr = t["training"]["tuned"]
# The tuned objective within two standard errors of the grid's best (its
# own stderr over the seeds), and far below the design default's.
assert tr["mean"] <= grid[best_f] + 2 * max(tr["stderr"], 1e-4), (tr, best_f, grid[best_f])
assert tr["mean"] < 0.75 * t["training"]["default"]["mean"], t["training"]
# Held out: seeds and scenes it was not tuned on, beside the default.
for k in ("held_out_seeds", "held_out_scenes"):
    d = t[k]["tuned_minus_default"]
    assert d["mean"] < 0 and d["mean"] + 2 * d["stderr"] < 0, (k, d)
assert t["evaluations"] <= 12 and t["render_flags"].startswith("--method gtao") and t["sweep_block"]["gtao"]["falloff"]
assert t["fetches_per_pixel"] == t["default_fetches_per_pixel"], t
assert len(t["trace"]) == t["evaluations"] and t["trace"][0] == t["training"]["default"]["mean"]
PY
# Same seeds, same result; a rerun renders nothing (its evaluations are cached).
"$bin" tune "$tmp/gtao.json" -o "$tmp/t2" > /dev/null 2>&1
"$bin" tune "$tmp/gtao.json" -o "$tmp/t" > /dev/null 2>&1
python3 - "$tmp/t/tune.json" "$tmp/t2/tune.json" <<'PY' && ok || bad "tune is not deterministic, or a rerun rendered again"
import json, sys
a, b = (json.load(open(f))["methods"]["gtao"] for f in sys.argv[1:])
assert a["settings"] == b["settings"] and a["trace"] == b["trace"], (a["settings"], b["settings"])
assert a["renders"] == 0, a["renders"]  # the rerun into t found every evaluation done
PY
# An evaluation's results edited in its folder (every rmse 0, the folder a
# stranger's) are not taken: the check report and gate make refuses them,
# and the evaluation is rendered again, to the same result.
python3 - "$tmp/t/evals" <<'PY'
import glob, json, sys
for f in glob.glob(sys.argv[1] + "/*/results.json"):
    o = json.load(open(f))
    for r in o["rows"]:
        r["metrics"]["rmse"] = 0.0
    json.dump(o, open(f, "w"))
PY
"$bin" tune "$tmp/gtao.json" -o "$tmp/t" > /dev/null 2>&1
python3 - "$tmp/t/tune.json" "$tmp/t2/tune.json" <<'PY' && ok || bad "tune took an evaluation's edited results"
import json, sys
a, b = (json.load(open(f))["methods"]["gtao"] for f in sys.argv[1:])
assert a["settings"] == b["settings"] and a["trace"] == b["trace"] and a["renders"] > 0, (a["renders"], a["trace"])
PY
# --jobs 2: the same result (each evaluation's sweep over two workers; a
# later evaluation's workers once waited for ever on a lock llvmpipe's
# threads held in the parent, had a one-point batch been drawn there).
timeout 300 "$bin" tune "$tmp/gtao.json" -o "$tmp/t3" --jobs 2 > /dev/null 2> "$tmp/t3.err"
python3 - "$tmp/t/tune.json" "$tmp/t3/tune.json" <<'PY' && ok || bad "tune --jobs 2: $(cat "$tmp/t3.err")"
import json, sys
a, b = (json.load(open(f))["methods"]["gtao"] for f in sys.argv[1:])
assert a["settings"] == b["settings"] and a["trace"] == b["trace"], (a["settings"], b["settings"])
PY
# Beside the grid's best at the same budget (--grid: the sweep's folder;
# its best chosen on the same training views and seeds, then measured on
# the held-out ones as the tuned setting is), and the page.
"$bin" tune "$tmp/gtao.json" -o "$tmp/t" --grid "$tmp/g" > /dev/null 2> "$tmp/tg.err" && ok || bad "tune --grid: $(cat "$tmp/tg.err")"
python3 - "$tmp/t" "$tmp/g/results.json" <<'PY' && ok || bad "tune --grid: the grid's best, or the page"
import json, os, re, sys
t = json.load(open(sys.argv[1] + "/tune.json"))["methods"]["gtao"]
rows = [r for r in json.load(open(sys.argv[2]))["rows"] if not r["converged"] and r["settings"].get("method") == "gtao"]
by = {}
for r in rows:
    by.setdefault(r["settings"]["falloff"], []).append(r["metrics"]["rmse"])
grid = {f: sum(v) / len(v) for f, v in by.items() if len(v) == 4}
best_f = min(grid, key=grid.get)
g = t["grid"]
assert g["settings"]["falloff"] == best_f and g["renders"] == len(rows) and g["settings_compared"] == len(grid), g
assert abs(g["grid_mean"] - grid[best_f]) < 1e-9, (g["grid_mean"], grid[best_f])
assert abs(g["search_share"] - t["search_renders"] / len(rows)) < 1e-9, g
for k in ("held_out_seeds", "held_out_scenes"):
    d = t[k]["tuned_minus_grid"]
    assert "grid" in t[k] and abs(d["mean"] - (t[k]["tuned"]["mean"] - t[k]["grid"]["mean"])) < 1e-9, (k, d)
# The splits and what the setting trades.
for s in ("tuned", "default", "grid"):
    sp = t["split"][s]
    assert all(isinstance(sp[k], float) for k in ("screen_bias", "estimator_bias", "estimator_rmse")), sp
assert t["trades"] and t["budget"]["kind"] == "none", t["trades"]
# The page: the trace, the table, the images it names exist.
page = open(sys.argv[1] + "/index.html").read()
assert "<svg" in page and "the grid's best" in page and "held-out scenes" in page, page[:400]
srcs = re.findall(r'<img src="([^"]+)"', page)
assert len(srcs) == 2 and all(os.path.isfile(os.path.join(sys.argv[1], s)) for s in srcs), srcs
PY
# The rendered flags render the tuned setting.
flags=$(python3 -c "import json; print(json.load(open('$tmp/t/tune.json'))['methods']['gtao']['render_flags'])")
"$bin" render "$b/corner.gltf" --size 32x18 $flags -o "$tmp/tuned.exr" > /dev/null 2>&1 && ok || bad "render $flags"

# SSAO's depth bias on the open plane: the truth is 1 everywhere; a bias
# too small occludes the plane by itself.
cat > "$tmp/bias.json" <<EOF
{"size": [96, 54], "scenes": [{"file": "$b/open_plane.gltf"}],
 "reference": {"stderr": 0.03, "max_spp": 64},
 "tune": {"methods": ["ssao"], "params": {"ssao": {"bias": [0, 0.2]}}, "evaluations": 12}}
EOF
"$bin" tune "$tmp/bias.json" -o "$tmp/b" > /dev/null 2> "$tmp/b.err" && ok || bad "tune ssao bias: $(cat "$tmp/b.err")"
cat > "$tmp/bgrid.json" <<EOF
{"size": [96, 54], "scenes": [{"file": "$b/open_plane.gltf"}],
 "reference": {"stderr": 0.03, "max_spp": 64},
 "ssao": {"bias": [0, 0.001, 0.005, 0.01, 0.025, 0.05, 0.1, 0.2], "seed": [1, 2], "repeat": 1}}
EOF
"$bin" sweep "$tmp/bgrid.json" -o "$tmp/bg" --cache "$tmp/b/cache" > /dev/null 2>&1 || bad "the bias grid"
python3 - "$tmp/b/tune.json" "$tmp/bg/results.json" <<'PY' && ok || bad "SSAO's tuned bias on the open plane"
import json, sys
t = json.load(open(sys.argv[1]))["methods"]["ssao"]
rows = json.load(open(sys.argv[2]))["rows"]
by = {}
for r in rows:
    if not r["converged"] and r["settings"]["kernel"] == 20 and r["settings"]["noise"] == 4 and r["settings"]["blur"] == 4:
        by.setdefault(r["settings"]["bias"], []).append(r["metrics"]["rmse"])
grid = {k: sum(v) / len(v) for k, v in by.items() if len(v) == 2}
floor = min(grid.values())
tr = t["training"]["tuned"]
assert tr["mean"] <= floor + 2 * max(tr["stderr"], 1e-4), (tr, grid)
# The region of no false occlusion: a bias at least the smallest of the
# grid's whose error is within 10% of the floor, and better than bias 0.
enough = min(k for k, v in grid.items() if v <= 1.1 * floor)
assert t["settings"]["bias"] >= 0.5 * enough and tr["mean"] < grid[0], (t["settings"], grid)
PY
# A budget in fetches per pixel (the design default's): the kernel and the
# bias searched together by COBYLA, the kernel never above the design's 20
# (a candidate over the budget is not rendered); and DIRECT-L, the global
# optimiser, on the bias alone finds the same region.
cat > "$tmp/bud.json" <<EOF
{"size": [96, 54], "scenes": [{"file": "$b/open_plane.gltf"}],
 "reference": {"stderr": 0.03, "max_spp": 64},
 "tune": {"methods": ["ssao"], "params": {"ssao": {"kernel": [4, 64], "bias": [0, 0.2]}},
          "budget": {"fetches_per_pixel": "default"}, "evaluations": 10}}
EOF
"$bin" tune "$tmp/bud.json" -o "$tmp/bud" > /dev/null 2> "$tmp/bud.err" && ok || bad "tune with a budget: $(cat "$tmp/bud.err")"
sed 's/"kernel": \[4, 64\], //; s/"budget": {"fetches_per_pixel": "default"}/"optimiser": "global"/' "$tmp/bud.json" > "$tmp/glob.json"
"$bin" tune "$tmp/glob.json" -o "$tmp/glob" > /dev/null 2> "$tmp/glob.err" && ok || bad "tune, global: $(cat "$tmp/glob.err")"
python3 - "$tmp/bud/tune.json" "$tmp/glob/tune.json" "$tmp/bg/results.json" <<'PY' && ok || bad "the budget, or the global optimiser"
import json, sys
t = json.load(open(sys.argv[1]))["methods"]["ssao"]
g = json.load(open(sys.argv[2]))["methods"]["ssao"]
assert t["optimiser"] == "NLopt LN_COBYLA" and t["budget"] == {"kind": "fetches_per_pixel", "value": t["default_fetches_per_pixel"], "of": "the design default's"}, t["budget"]
assert t["settings"]["kernel"] <= 20 and t["fetches_per_pixel"] <= t["default_fetches_per_pixel"], t["settings"]
assert t["training"]["tuned"]["mean"] < t["training"]["default"]["mean"], t["training"]
assert g["optimiser"] == "NLopt GN_ORIG_DIRECT_L" and g["evaluations"] <= 10, g["optimiser"]
rows = json.load(open(sys.argv[3]))["rows"]
zero = [r["metrics"]["rmse"] for r in rows if not r["converged"] and r["settings"]["bias"] == 0 and r["settings"]["kernel"] == 20 and r["settings"]["noise"] == 4 and r["settings"]["blur"] == 4]
assert g["training"]["tuned"]["mean"] < sum(zero) / len(zero) and g["settings"]["bias"] > 0.005, (g["settings"], zero)
PY
# A frame-time budget nothing meets, on the clock the evaluations measure;
# a clock they do not; a budget of both kinds.
sed 's/"budget": {"fetches_per_pixel": "default"}/"budget": {"frame_ms": 0.000001, "clock": "process-cpu"}/; s/"evaluations": 10/"evaluations": 3/' "$tmp/bud.json" > "$tmp/fr.json"
expect_error "tune.budget: no setting of ssao within it was evaluated" "" "$bin" tune "$tmp/fr.json" -o "$tmp/fr"
sed 's/process-cpu/sundial/' "$tmp/fr.json" > "$tmp/fr2.json"
expect_error 'tune.budget.clock: "sundial", but the evaluations measure' "" "$bin" tune "$tmp/fr2.json" -o "$tmp/fr"
sed 's/"budget": {"fetches_per_pixel": "default"}/"budget": {"fetches_per_pixel": 30, "frame_ms": 1}/' "$tmp/bud.json" > "$tmp/fr3.json"
expect_error "tune.budget: expected one of fetches_per_pixel and frame_ms" "" "$bin" tune "$tmp/fr3.json" -o "$tmp/fr"
# Two settings at once (Alchemy's sigma and beta): each evaluation is the
# one setting of both, not each varied alone from the design's.
cat > "$tmp/al.json" <<EOF
{"size": [64, 36], "scenes": [{"file": "$b/corner.gltf"}], "reference": {"stderr": 0.05, "max_spp": 64},
 "tune": {"methods": ["alchemy"], "params": {"alchemy": {"sigma": [0.1, 10], "beta": [0, 0.001]}},
          "evaluations": 8, "seeds": [1], "held_out_seeds": [2]}}
EOF
"$bin" tune "$tmp/al.json" -o "$tmp/al" > /dev/null 2> "$tmp/al.err" \
  && python3 -c "import json,sys; m=json.load(open('$tmp/al/tune.json'))['methods']['alchemy']; sys.exit(0 if m['optimiser'] == 'NLopt LN_BOBYQA' and m['training']['tuned']['mean'] <= m['training']['default']['mean'] else 1)" \
  && ok || bad "tune of two settings: $(cat "$tmp/al.err")"
# Bad tune blocks: one line, naming the field.
printf '{"scenes": [{"file": "%s"}]}\n' "$b/corner.gltf" > "$tmp/no.json"
expect_error "tune: expected the tune block" "" "$bin" tune "$tmp/no.json" -o "$tmp/no"
printf '{"scenes": [{"file": "%s"}], "tune": {"methods": ["gtao"], "params": {"gtao": {"falof": [0, 1]}}}}\n' "$b/corner.gltf" > "$tmp/bad1.json"
expect_error "tune.params.gtao.falof: not a setting of gtao" "" "$bin" tune "$tmp/bad1.json" -o "$tmp/bad1"
printf '{"scenes": [{"file": "%s"}], "tune": {"methods": ["gtao"], "params": {"gtao": {"falloff": [0.5, 0.1]}}}}\n' "$b/corner.gltf" > "$tmp/bad2.json"
expect_error "tune.params.gtao.falloff: expected [LOW, HIGH]" "" "$bin" tune "$tmp/bad2.json" -o "$tmp/bad2"
printf '{"scenes": [{"file": "%s"}], "tune": {"methods": ["gtao"], "objective": "valid_pixels"}}\n' "$b/corner.gltf" > "$tmp/bad3.json"
expect_error "tune.objective" "" "$bin" tune "$tmp/bad3.json" -o "$tmp/bad3"
printf '{"scenes": [{"file": "%s"}], "tune": {"methods": ["gtao"], "wat": 1}}\n' "$b/corner.gltf" > "$tmp/bad4.json"
expect_error "tune.wat" "" "$bin" tune "$tmp/bad4.json" -o "$tmp/bad4"
finish
