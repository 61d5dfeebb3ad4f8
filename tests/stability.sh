#!/usr/bin/env bash
# ssaoval stability at a small size: it must finish with exit 0 (no NaN or
# infinity anywhere, the reference invariant), and an independent reader
# (OpenImageIO's iinfo --stats) must find no NaN or infinity in any channel
# of any output EXR it wrote. The HTML names every case.
set -uo pipefail
bin=$1
. "$(dirname "$0")/lib.sh"

"$bin" stability -o "$tmp/s" --size 48x27 --spp 32 > "$tmp/out.txt" 2>&1; rc=$?
[ $rc = 0 ] && ok || bad "stability: exit $rc: $(cat "$tmp/out.txt")"
n=$(ls "$tmp"/s/stability/*.exr 2>/dev/null | wc -l)
cases=$(python3 -c "import json; print(len(json.load(open('$tmp/s/stability.json'))['cases']))")
# A reference and one image per variant: the design's six (depth formats,
# normals, remedies) and one per other method of ssao/ssao_method.c.
methods=$("$bin" render --help | grep -c '^    [a-z]*: ')
[ "$methods" -ge 4 ] || bad "render --help lists $methods methods"
[ "$n" -eq $((cases * (1 + 6 + methods - 1))) ] && ok || bad "$n EXRs for $cases cases (want a reference and $((6 + methods - 1)) variants each)"
# One iinfo over every file; each "Stats NanCount:" / "InfCount:" line lists one count per channel.
iinfo --stats "$tmp"/s/stability/*.exr > "$tmp/stats.txt" 2>&1
lines=$(grep -c 'Stats NanCount:' "$tmp/stats.txt")
dirty=$(grep -E 'Stats (NanCount|InfCount):' "$tmp/stats.txt" | tr -s ' ' '\n' | grep -cE '^[1-9][0-9]*$')
[ "$lines" = "$n" ] || bad "iinfo read $lines of $n files"
[ "$dirty" = 0 ] && ok || bad "$dirty channels with NaN or infinity"
python3 - "$tmp/s/stability.json" "$tmp/s/stability.html" "$((6 + methods - 1))" <<'PY' && ok || bad "stability.json/html incomplete"
import json, sys
d = json.load(open(sys.argv[1])); html = open(sys.argv[2]).read()
names = [c["case"] for c in d["cases"]]
need = {"open_plane_grazing", "open_plane_nf_1e6", "room_scale_1e-4", "room_scale_1e4", "room_far",
        "thin_walls_off", "room_radius_subpixel", "room_radius_screen", "room_kernel_1",
        "room_kernel_4096", "degenerate"}
ok = need <= set(names) and all(n in html for n in names) and d["nonfinite"] == 0
ok = ok and all(len(c["variants"]) == int(sys.argv[3]) for c in d["cases"])
ok = ok and all("halo_width_px" in v for c in d["cases"] if c["case"].startswith("thin_walls") for v in c["variants"])
ok = ok and all(c["reference_invariance"]["holds"] for c in d["cases"] if "reference_invariance" in c)
sys.exit(0 if ok else 1)
PY
# The remedies lower the design's false occlusion on the open plane at
# far/near 1e5; HBAO's angle bias and GTAO's tangent-plane threshold leave a
# plane unoccluded, at any distance (exact texel-centre positions).
python3 - "$tmp/s/stability.json" <<'PY' && ok || bad "remedies or horizon methods: false occlusion on the open plane"
import json, sys
d = json.load(open(sys.argv[1]))
fo = {}
for c in d["cases"]:
    for v in c["variants"]:
        fo[(c["case"], v["variant"])] = v["false_occlusion"]
base = fo[("open_plane_nf_1e5", "f32")]
ok = base > 0.01
ok = ok and fo[("open_plane_nf_1e5", "bias_depth")] < base and fo[("open_plane_nf_1e5", "normal_offset")] < base
ok = ok and all(fo[(c, m)] == 0 for c in ("open_plane_grazing", "open_plane_nf_1e5", "open_plane_nf_1e6")
                for m in ("hbao", "gtao", "alchemy"))
print("  open plane 1e5: false occlusion f32 %.4f, bias_depth %.4f, normal_offset %.4f" %
      (base, fo[("open_plane_nf_1e5", "bias_depth")], fo[("open_plane_nf_1e5", "normal_offset")]))
sys.exit(0 if ok else 1)
PY
finish
