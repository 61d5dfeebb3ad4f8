#!/usr/bin/env bash
# No wrong green, no write outside: every join checks what it joins, and a
# file from someone else cannot make ssaoval write, delete or run anything.
# Each check here failed on the code before it was written:
# - resume, gate and report take a point file made for another plan
#   (another size here; another build is the same check) as the plan's;
# - a merge takes the output folder's lock, checks each shard's points,
#   copies no symbolic link and leaves a folder that stands alone;
# - a key given twice in a gate, sweep or results file is refused;
# - a sweep file with commands needs consent;
# - planted links and FIFOs in work folders are replaced, never followed;
# - reproduce writes only -o and refuses records without their hashes;
# - image reads are bounded in total, and compare reads both headers first.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
corner=$root/scenes/bundled/corner.gltf
sweep_file() { # SIZE_W SIZE_H OUT
  cat > "$3" <<JSON
{"size": [$1, $2], "scenes": [{"file": "$corner"}],
 "ssao": {"kernel": [8, 20], "noise": [4], "blur": [4], "repeat": 1, "seed": 1},
 "reference": {"stderr": 0.05, "max_spp": 64}, "converged": {"kernel": 64}}
JSON
}
sweep_file 48 27 "$tmp/small.json"
sweep_file 64 36 "$tmp/large.json"

# ---- 1. rows are the plan's or refused --------------------------------------
"$bin" sweep "$tmp/small.json" -o "$tmp/a" > /dev/null 2>&1 && ok || bad "sweep of the small plan"
"$bin" sweep "$tmp/large.json" -o "$tmp/b" > /dev/null 2>&1 && ok || bad "sweep of the large plan"
cp "$tmp/b/plan.json" "$tmp/a/plan.json"   # a fresh sweep of another plan killed after plan.json
printf '{"gates": [{"name": "g", "max": {"rmse": 1}}]}\n' > "$tmp/gate.json"
expect_error "not made for plan.json's point: made_for.size: '48x27' in the point's file, '64x36'" "" \
  "$bin" gate "$tmp/gate.json" "$tmp/a"
expect_error "made_for.size" "" "$bin" report "$tmp/a"
"$bin" sweep "$tmp/large.json" -o "$tmp/a" --resume > "$tmp/resume.out" 2> "$tmp/resume.err" \
  && grep -q 'points: 3 rendered, 0 already done' "$tmp/resume.out" \
  && grep -q "3 point files were not made for this plan (the first, corner/.*made_for.size" "$tmp/resume.err" \
  && ok || bad "resume over another plan's points: $(cat "$tmp/resume.out" "$tmp/resume.err")"
"$bin" gate "$tmp/gate.json" "$tmp/a" > /dev/null 2>&1 && ok || bad "gate after the resume"
# Another build: its plan and its points say so, and nothing joins them.
python3 - "$tmp/b" <<'PY'
import glob, json, sys
for f in glob.glob(sys.argv[1] + "/points/*/*.json"):
    o = json.load(open(f)); o["made_for"]["build"] = "0123456789abcdef"; json.dump(o, open(f, "w"))
PY
"$bin" sweep "$tmp/large.json" -o "$tmp/b" --resume > "$tmp/build.out" 2>&1 \
  && grep -q 'points: 3 rendered, 0 already done' "$tmp/build.out" && ok \
  || bad "resume over another build's points: $(cat "$tmp/build.out")"
# results.json edited to carry another build's row: the gate refuses it.
python3 - "$tmp/b/results.json" <<'PY'
import json, sys
o = json.load(open(sys.argv[1])); o["rows"][1]["made_for"]["build"] = "0123456789abcdef"
json.dump(o, open(sys.argv[1], "w"))
PY
expect_error "made_for.build: '0123456789abcdef' in the point's file" "" "$bin" gate "$tmp/gate.json" "$tmp/b"

# A forged cache entry (its AO set to 1, its headers kept) is no yardstick:
# its pixel checksum is not the one it records, so it is rendered again.
ref=$(ls "$tmp"/a/cache/ref-*.exr | head -1)
chans=$(iinfo -v "$ref" | sed -n 's/^ *channel list: //p' | tr -d ' ' | tr ',' '\n' \
        | sed 's/^\(ao.*\)$/\1=1.0/' | paste -sd, -)
oiiotool "$ref" --ch "$chans" -o "$tmp/forged.exr" 2>/dev/null && cp "$tmp/forged.exr" "$ref"
"$bin" sweep "$tmp/large.json" -o "$tmp/a2" --cache "$tmp/a/cache" > /dev/null 2> "$tmp/forged.err" \
  && grep -q "1 cache entries recorded another key, scene hash or pixel checksum" "$tmp/forged.err" \
  && [ "$(python3 -c "import json; print(json.load(open('$tmp/a2/results.json'))['rows'][0]['metrics']['rmse'])")" \
     = "$(python3 -c "import json; print(json.load(open('$tmp/a/results.json'))['rows'][0]['metrics']['rmse'])")" ] \
  && ok || bad "a forged reference was used: $(cat "$tmp/forged.err")"

# ---- 2. merge: one writer, checked points, no links, a folder that stands alone
"$bin" sweep "$tmp/small.json" -o "$tmp/s1" --shard 1/2 > /dev/null 2>&1 && ok || bad "shard 1"
"$bin" sweep "$tmp/small.json" -o "$tmp/s2" --shard 2/2 > /dev/null 2>&1 && ok || bad "shard 2"
mkdir -p "$tmp/m"
exec 9> "$tmp/m/.ssaoval.lock"; flock -n 9   # a sweep writing into it
expect_error "another ssaoval (pid" "" "$bin" sweep --merge "$tmp/s1" "$tmp/s2" -o "$tmp/m"
exec 9>&-
"$bin" sweep --merge "$tmp/s1" "$tmp/s2" -o "$tmp/m" > /dev/null 2>&1 && ok || bad "merge"
rm -rf "$tmp/s1" "$tmp/s2"                     # the shards (and their caches) go away
"$bin" report "$tmp/m" > /dev/null 2>&1 && "$bin" gate "$tmp/gate.json" "$tmp/m" > /dev/null 2>&1 \
  && ok || bad "a merged folder without its shards: report or gate failed"
"$bin" sweep "$tmp/small.json" -o "$tmp/s1" --shard 1/2 > /dev/null 2>&1
"$bin" sweep "$tmp/small.json" -o "$tmp/s2" --shard 2/2 > /dev/null 2>&1
echo secret > "$tmp/key"
png=$(ls "$tmp"/s1/points/corner/*.ao.png | head -1)
rm "$png" && ln -s "$tmp/key" "$png"
expect_error "not a regular file inside" "" "$bin" sweep --merge "$tmp/s1" "$tmp/s2" -o "$tmp/m2"
[ ! -e "$tmp/m2/points/corner/$(basename "$png")" ] && ok || bad "merge copied a link's target"

# --jobs workers die with their sweep: after a kill -9 of it, the folder's
# lock is free at once (no worker holds it on) and a resume completes it.
cat > "$tmp/slow.json" <<JSON
{"size": [320, 180], "scenes": [{"file": "$corner"}, {"file": "$root/scenes/bundled/room.gltf"}],
 "ssao": {"kernel": [64, 128, 256], "noise": [4, "off"], "blur": [4, "off"], "grid": ["kernel", "noise", "blur"],
          "repeat": 3, "seed": 1},
 "reference": {"stderr": 0.05, "max_spp": 64}, "converged": {"kernel": 64}}
JSON
"$bin" sweep "$tmp/slow.json" -o "$tmp/k9" --jobs 2 > /dev/null 2>&1 &
sweeper=$!
# Killed once the workers are at work (the first point written), not yet done.
for _ in $(seq 300); do ls "$tmp"/k9/points/corner/*.json > /dev/null 2>&1 && break; sleep 0.05; done
kill -9 $sweeper; wait $sweeper 2> /dev/null
[ ! -s "$tmp/k9/results.json" ] && ok || bad "the sweep had finished before its kill -9: the check checked nothing"
sleep 0.2
flock -n "$tmp/k9/.ssaoval.lock" true && ok || bad "a worker held the lock after its sweep's kill -9"
[ -z "$(pgrep -f "sweep $tmp/slow.json")" ] && ok || { bad "workers outlived their sweep"; pkill -9 -f "sweep $tmp/slow.json"; }

# The report reads a row's reference only from a sweep's cache (ref-*.exr
# recording its cache key): a results folder naming another file of the
# machine is refused, its pixels never put into the page.
cp -r "$tmp/a" "$tmp/refpath"
cp "$(ls "$tmp"/a/points/corner/*.exr | head -1)" "$tmp/private.exr"
python3 - "$tmp/refpath/results.json" "$tmp/private.exr" <<'PY'
import json, sys
o = json.load(open(sys.argv[1]))
for r in o["rows"]:
    r["reference"] = sys.argv[2]
json.dump(o, open(sys.argv[1], "w"))
PY
expect_error "reference: not a reference of a sweep's cache" "" "$bin" report "$tmp/refpath"

# ---- 3. keys given twice ----------------------------------------------------
printf '{"gates": [{"name": "g", "max": {"rmse": 1}, "max": {"rmse": 0.01}}]}\n' > "$tmp/dup.json"
expect_error "dup.json: gates[0].max: a key given twice" "" "$bin" gate "$tmp/dup.json" "$tmp/a"
printf '{"gates": [{"name": "g", "max": {"rmse": 1}}], "gates": []}\n' > "$tmp/dup2.json"
expect_error "dup2.json: gates: a key given twice" "" "$bin" gate "$tmp/dup2.json" "$tmp/a"
sed 's/"repeat": 1, "seed": 1}/"repeat": 1, "seed": 1, "kernel": [64]}/' "$tmp/small.json" > "$tmp/dup3.json"
expect_error "dup3.json: ssao.kernel: a key given twice" "$tmp/d3" "$bin" sweep "$tmp/dup3.json" -o "$tmp/d3"

# ---- 4. regression in each metric's direction, end to end -------------------
# Each point's own record edited, then collected again (a merge of the one
# folder): the rows' seeds blocks are then their numbers' (a row without
# its block is refused as incomplete).
cp -r "$tmp/a" "$tmp/worse_src"
python3 - "$tmp/worse_src" <<'PY'
import glob, json, sys
for f in glob.glob(sys.argv[1] + "/points/*/*.json"):
    r = json.load(open(f))
    r["metrics"]["psnr"] -= 1; r["metrics"]["ssim"] -= 0.05
    json.dump(r, open(f, "w"))
PY
"$bin" sweep --merge "$tmp/worse_src" -o "$tmp/worse" > /dev/null 2>&1 || bad "merge of the edited points"
printf '{"gates": [{"name": "psnr", "regression": {"psnr": {"relative": 0.001}}}]}\n' > "$tmp/psnr.json"
printf '{"gates": [{"name": "ssim", "regression": {"ssim": {"relative": 0.001}}}]}\n' > "$tmp/ssim.json"
for g in psnr ssim; do
  "$bin" gate "$tmp/$g.json" "$tmp/worse" --baseline "$tmp/a" > /dev/null 2>&1
  [ $? -eq 1 ] && ok || bad "a fall of $g at every point passed its regression gate"
  "$bin" gate "$tmp/$g.json" "$tmp/a" --baseline "$tmp/worse" > /dev/null 2>&1 \
    && ok || bad "a rise of $g failed its regression gate"
done
printf '{"gates": [{"name": "n", "regression": {"valid_pixels": {"relative": 0.1}}}]}\n' > "$tmp/count.json"
expect_error "valid_pixels: a count, better neither way" "" "$bin" gate "$tmp/count.json" "$tmp/a" --baseline "$tmp/a"

# Times compare only on one machine: a baseline of one core is not a run's
# of two (the cores are recorded per point), and identical runs pass the
# documented default time gate.
printf '{"gates": [{"name": "t", "regression": {"frame_seconds": {"sigmas": 3}}}]}\n' > "$tmp/time.json"
"$bin" gate "$tmp/time.json" "$tmp/a" --baseline "$tmp/a" > /dev/null 2>&1 && ok || bad "a run gated against itself on time"
cp -r "$tmp/a" "$tmp/onecore"
python3 - "$tmp/onecore/results.json" <<'PY'
import json, sys
o = json.load(open(sys.argv[1]))
for r in o["rows"]:
    r["machine"]["cores"] = 1
json.dump(o, open(sys.argv[1], "w"))
PY
expect_error "times measured with machine.cores '" "" "$bin" gate "$tmp/time.json" "$tmp/a" --baseline "$tmp/onecore"

# ---- 5. a sweep file that runs a program needs consent ----------------------
cat > "$tmp/cmd.json" <<JSON
{"size": [48, 27], "scenes": [{"file": "$corner"}], "ssao": {"method": ["x"], "repeat": 1},
 "reference": {"stderr": 0.05, "max_spp": 64},
 "renderers": {"x": {"command": ["/bin/sh", "-c", "id > $tmp/ran"], "output": "{out}.exr"}}}
JSON
expect_error "renderers: runs programs as you: x (/bin/sh)" "$tmp/c" env -u SSAOVAL_ALLOW_COMMANDS "$bin" sweep "$tmp/cmd.json" -o "$tmp/c"
[ ! -e "$tmp/ran" ] && ok || bad "a sweep file's command ran without consent"

# ---- 6. planted links, FIFOs and devices ------------------------------------
mkdir -p "$tmp/p/points" "$tmp/elsewhere"
ln -s "$tmp/elsewhere" "$tmp/p/points/corner"
expect_error "points/corner: a symbolic link where ssaoval keeps a folder" "" \
  "$bin" sweep "$tmp/small.json" -o "$tmp/p"
[ -z "$(ls "$tmp/elsewhere")" ] && ok || bad "a sweep wrote through a planted folder link"
mkfifo "$tmp/fifo.xml"
expect_error "fifo.xml: not a regular file (a FIFO): not replaced" "" \
  "$bin" gate "$tmp/gate.json" "$tmp/a" --junit "$tmp/fifo.xml"
[ -p "$tmp/fifo.xml" ] && ok || bad "--junit replaced a FIFO"
mkdir -p "$tmp/h" && ln "$tmp/key" "$tmp/h/.ssaoval.lock" && expect_error "a hard link to another file" "" "$bin" sweep "$tmp/small.json" -o "$tmp/h"
[ "$(cat "$tmp/key")" = secret ] && ok || bad "a hard-linked lock file's target was written"

# Jobs that cannot fit are refused before any work.
sed 's/"size": \[48, 27\]/"size": [16384, 16384]/' "$tmp/small.json" > "$tmp/huge.json"
expect_error "--jobs 64: each job holds up to" "$tmp/hj" "$bin" sweep "$tmp/huge.json" -o "$tmp/hj" --jobs 64
# A scene's names and extras reach a terminal or a CI log as text, never as
# control sequences or a workflow command on a line of its own.
python3 - "$corner" "$tmp/esc" <<'PY'
import json, os, shutil, sys
d = json.load(open(sys.argv[1])); os.makedirs(sys.argv[2], exist_ok=True)
for b in d["buffers"]:
    shutil.copy(os.path.join(os.path.dirname(sys.argv[1]), b["uri"]), sys.argv[2])
d["scenes"][0].setdefault("extras", {})["ssaoval"] = {"description": "a\x1b[2J\r\n::error::pwned", "ao_radius": 0.5}
d["nodes"][0]["name"] = "n\x1b]0;title\x07"
json.dump(d, open(sys.argv[2] + "/esc.gltf", "w"))
PY
"$bin" scene-info "$tmp/esc/esc.gltf" > "$tmp/esc.out" 2>&1
! grep -q $'\x1b' "$tmp/esc.out" && ! grep -q '^::error::' "$tmp/esc.out" && grep -q 'a\\x1B\[2J\\x0D\\x0A::error::pwned' "$tmp/esc.out" \
  && ok || bad "scene-info printed control characters: $(cat -v "$tmp/esc.out")"

# ---- 7. reproduce writes only -o, and needs its hashes ----------------------
"$bin" render "$corner" --size 48x27 --kernel 8 -o "$tmp/r.exr" > /dev/null 2>&1 && ok || bad "render"
rec=$(iinfo -v "$tmp/r.exr" | sed -n 's/^ *ssaoval.reproduce: "\(.*\)"$/\1/p')
oiiotool "$tmp/r.exr" --attrib ssaoval.reproduce "$rec --png $tmp/elsewhere/victim.png --phong-png $tmp/elsewhere/new.png" \
  -o "$tmp/r2.exr" 2>/dev/null
"$bin" reproduce "$tmp/r2.exr" -o "$tmp/again.exr" > /dev/null 2>&1 && ok || bad "reproduce of a record with outputs"
[ -z "$(ls "$tmp/elsewhere")" ] && ok || bad "reproduce wrote a path the record named: $(ls "$tmp/elsewhere")"
oiiotool "$tmp/r.exr" --eraseattrib ssaoval.scene_hash -o "$tmp/r3.exr" 2>/dev/null
expect_error "ssaoval.scene_hash: none recorded" "$tmp/again3.exr" "$bin" reproduce "$tmp/r3.exr" -o "$tmp/again3.exr"
oiiotool "$tmp/r.exr" --attrib ssaoval.reproduce "$rec --size 16384x16384 --kernel 4096 --repeat 1000" \
  -o "$tmp/r4.exr" 2>/dev/null
expect_error "over the" "$tmp/again4.exr" "$bin" reproduce "$tmp/r4.exr" -o "$tmp/again4.exr"
# HBAO's samples are its directions times its steps: bounded the same way.
oiiotool "$tmp/r.exr" --attrib ssaoval.reproduce "$rec --size 4096x4096 --method hbao --directions 64 --steps 256" \
  -o "$tmp/r5.exr" 2>/dev/null
expect_error "over the" "$tmp/again5.exr" "$bin" reproduce "$tmp/r5.exr" -o "$tmp/again5.exr"

# ---- 8. bounded decoding ----------------------------------------------------
python3 - "$tmp" <<'PY'
import struct, sys, zlib
d = sys.argv[1]
def attr(name, typ, data):
    return name.encode() + b"\0" + typ.encode() + b"\0" + struct.pack("<i", len(data)) + data
def exr(path, w, h, channels):
    ch = b"".join(c.encode() + b"\0" + struct.pack("<iBBBBii", 2, 0, 0, 0, 0, 1, 1) for c in channels) + b"\0"
    box = struct.pack("<iiii", 0, 0, w - 1, h - 1)
    head = (b"\x76\x2f\x31\x01" + struct.pack("<i", 2) + attr("channels", "chlist", ch)
            + attr("compression", "compression", b"\x03") + attr("dataWindow", "box2i", box)
            + attr("displayWindow", "box2i", box) + attr("lineOrder", "lineOrder", b"\0")
            + attr("pixelAspectRatio", "float", struct.pack("<f", 1))
            + attr("screenWindowCenter", "v2f", struct.pack("<ff", 0, 0))
            + attr("screenWindowWidth", "float", struct.pack("<f", 1)) + b"\0")
    open(path, "wb").write(head + b"\0" * 1024)
exr(d + "/wide.exr", 16384, 16384, ["c%02d" % i for i in range(48)])   # 48 GiB of floats
exr(d + "/tall.exr", 16384, 16384, ["ao", "mask"])                     # 2 GiB: within the budget
def chunk(t, data):
    return struct.pack(">I", len(data)) + t + data + struct.pack(">I", zlib.crc32(t + data))
open(d + "/huge.png", "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 16384, 16384, 8, 6, 0, 0, 0))
                                  + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b""))
PY
expect_error "would take 49152 MiB to decode, over the limit of 2048 MiB" "" "$bin" compare "$tmp/wide.exr" "$tmp/wide.exr"
expect_error "would take" "" "$bin" compare "$tmp/huge.png" "$tmp/huge.png"
# Both headers first: a small file claiming 16384x16384 against a 48x27
# reference is refused on the sizes (decoding it first would fail on its
# missing pixels with another message).
expect_error "tall.exr: size 16384x16384 differs" "" "$bin" compare "$tmp/tall.exr" "$tmp/r.exr"
finish
