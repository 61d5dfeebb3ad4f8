#!/usr/bin/env bash
# What a stranger can hand over, as a hostile contributor would bring it: a
# record to reproduce, a results folder to report, gate or merge, a sweep
# file, a camera path (README, "Input from someone else"). Nothing is
# written, read, run or trusted outside what was asked, and a number the
# truth cannot resolve is never a 0. One case per hole of issue 44, each a
# check that failed before it was closed (named 44.N below).
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
room=$root/scenes/bundled/room.gltf corner=$root/scenes/bundled/corner.gltf
meta() { iinfo -v "$1" 2>/dev/null | sed -n "s/^ *$2: \"\(.*\)\"\$/\1/p"; }
record() { # IN OUT RECORD: IN's image with its record replaced
  oiiotool "$1" --attrib ssaoval.reproduce "$3" -o "$2" 2>/dev/null
}
# refused NEEDLE OUT CMD...: exit 2, the last line (reproduce says first what
# it re-runs) the error naming NEEDLE, and nothing at OUT.
refused() {
  local needle=$1 out=$2; shift 2
  local msg rc
  msg=$("$@" 2>&1 >/dev/null); rc=$?
  local last=$(printf '%s\n' "$msg" | tail -1)
  if [ "$rc" -ne 2 ]; then bad "$*: exit $rc, want 2 ($msg)"; return; fi
  case "$last" in ssaoval:*"$needle"*) ;; *) bad "$*: '$last' lacks '$needle'"; return;; esac
  if [ -n "$out" ] && [ -e "$out" ]; then bad "$*: left $out behind"; return; fi
  ok
}
# default_of DIR VIEW: the design default's point file stem in DIR.
default_of() {
  python3 -c "import json,sys; print([r['id'] for r in json.load(open(sys.argv[1]+'/results.json'))['rows'] if r['scene']==sys.argv[2] and r['is_default']][0])" "$1" "$2"
}

# ---- 44.1 reproduce: exact flags, every file verified, all the work counted --
"$bin" render "$room" --size 32x18 -o "$tmp/r.exr" > /dev/null 2>&1 || bad "render"
rec=$(meta "$tmp/r.exr" ssaoval.reproduce)
[ -n "$rec" ] && ok || bad "no record"
echo "mine" > "$tmp/victim.png"
for abbrev in "--pn=$tmp/victim.png" "--phong-=$tmp/victim.png"; do
  record "$tmp/r.exr" "$tmp/ab.exr" "$rec $abbrev"
  refused "unknown flag '${abbrev%%=*}' (flags are written in full" "$tmp/ab_again.exr" \
    "$bin" reproduce "$tmp/ab.exr" -o "$tmp/ab_again.exr"
done
[ "$(cat "$tmp/victim.png")" = mine ] && ok || bad "reproduce wrote the file an abbreviated flag named"
# Abbreviated settings are not taken past the work cap either; nor is any
# subcommand's abbreviation taken from a user.
record "$tmp/r.exr" "$tmp/big.exr" "$rec --siz 4096x4096 --kern 4096"
refused "unknown flag '--siz'" "$tmp/big_again.exr" "$bin" reproduce "$tmp/big.exr" -o "$tmp/big_again.exr"
expect_error "unknown flag '--kern'" "$tmp/k.exr" "$bin" render "$room" --size 8x4 --kern 8 -o "$tmp/k.exr"
expect_error "unknown flag '--ju'" "" "$bin" scene-info "$room" --ju
expect_error "--json: needs a value" "" "$bin" motion "$tmp" "$tmp" --json
# A reference's screen-space variants are work: each traces the rays again.
"$bin" reference "$room" --size 32x18 --spp 8 -o "$tmp/t.exr" > /dev/null 2>&1 || bad "reference"
trec=$(meta "$tmp/t.exr" ssaoval.reproduce)
record "$tmp/t.exr" "$tmp/tv.exr" "${trec/--size 32x18/--size 512x512} --spp 1024 --thickness inf,0.1,0.2,0.3 --guard-band 0,10,20,30 --layers 1,2"
expect_error "passes), over the 2.2e+09 reproduce runs" "$tmp/tv_again.exr" \
  timeout 60 "$bin" reproduce "$tmp/tv.exr" -o "$tmp/tv_again.exr"
# A path's frames reproduce one at a time: a record of a 1000-frame path is
# refused, not rendered.
printf '{"keyframes": [{"t": 0, "look_from": [0, 1.6, 2.3], "look_at": [0, 1, 0]}], "frames": 1000, "fps": 24}\n' > "$tmp/long.json"
record "$tmp/r.exr" "$tmp/p.exr" "$rec --path $tmp/long.json"
expect_error "--path: a path's frames are reproduced one at a time" "$tmp/p_again.exr" \
  timeout 60 "$bin" reproduce "$tmp/p.exr" -o "$tmp/p_again.exr"
# A record's pipe and its AO shader must be the ones that made the image:
# an edited shader (or one the record's pipe names in place of it) is never run.
cp "$root/ssao/examples/ao_minimal.frag" "$tmp/mine.frag"
sed "s#output=AORaw:r32f\$#output=AORaw:r32f fragment=mine.frag uniform.u_strength=1#" "$root/ssao/default.pipe" > "$tmp/mine.pipe"
"$bin" render "$room" --size 32x18 --pipe "$tmp/mine.pipe" -o "$tmp/u.exr" > /dev/null 2>&1 || bad "render with a user pipe"
"$bin" reproduce "$tmp/u.exr" -o "$tmp/u_again.exr" > /dev/null 2>&1 && ok || bad "a user pipe's image does not reproduce"
sed -i 's/o_ao = /o_ao = 0.5 * /' "$tmp/mine.frag"
grep -q '0.5 \*' "$tmp/mine.frag" || bad "the shader was not edited"
expect_error "the AO shader is not the one that made it" "$tmp/u_edit.exr" "$bin" reproduce "$tmp/u.exr" -o "$tmp/u_edit.exr"
cp "$root/ssao/examples/ao_minimal.frag" "$tmp/mine.frag"
echo "# edited" >> "$tmp/mine.pipe"
expect_error "the pipe file is not the one that made it" "$tmp/u_pipe.exr" "$bin" reproduce "$tmp/u.exr" -o "$tmp/u_pipe.exr"

# ---- a small sweep, its results folder the hostile input below ------------
cat > "$tmp/s.json" <<EOF
{"size": [48, 27], "scenes": [{"file": "$corner"}],
 "ssao": {"kernel": [8, 16], "noise": [4], "blur": ["off"], "repeat": 1, "seed": [1, 2]},
 "reference": {"stderr": 0.05, "max_spp": 32}, "converged": {"kernel": 32}}
EOF
"$bin" sweep "$tmp/s.json" -o "$tmp/a" > /dev/null 2> "$tmp/a.err" && ok || bad "the sweep: $(cat "$tmp/a.err")"
point=$tmp/a/points/corner/$(default_of "$tmp/a" corner).exr

# ---- 44.2 report writes through no planted link, waits on no FIFO ----------
cp -r "$tmp/a" "$tmp/l"
mkdir -p "$tmp/l/report"
echo "keep" > "$tmp/target1"; echo "keep" > "$tmp/target2"
ln -sf "$tmp/target1" "$tmp/l/report/gnuplot.log"
ln -sf "$tmp/target2" "$tmp/l/report/corner-time.png"
"$bin" report "$tmp/l" > /dev/null 2> "$tmp/l.err" && ok || bad "report with planted links: $(cat "$tmp/l.err")"
[ "$(cat "$tmp/target1")$(cat "$tmp/target2")" = keepkeep ] && ok || bad "report wrote through a planted link"
[ -f "$tmp/l/report/corner-time.png" ] && [ ! -L "$tmp/l/report/corner-time.png" ] && ok || bad "the plot is not a file of its own"
cp -r "$tmp/a" "$tmp/f"
mkdir -p "$tmp/f/report"
mkfifo "$tmp/f/report/gnuplot.log" "$tmp/f/report/corner-time.png"
timeout 60 "$bin" report "$tmp/f" > /dev/null 2> "$tmp/f.err"; rc=$?
[ $rc = 0 ] && [ -f "$tmp/f/report/gnuplot.log" ] && [ -f "$tmp/f/report/corner-time.png" ] && ok \
  || bad "report with planted FIFOs: exit $rc: $(cat "$tmp/f.err")"
[ -z "$(ls -a "$tmp/f/report" | grep '^\.gnuplot')" ] && ok || bad "gnuplot's private folder left behind"

# ---- 44.3 a file that never ends is not read ------------------------------
cat > "$tmp/proc.json" <<EOF
{"size": [48, 27], "scenes": [{"file": "$corner"}],
 "ssao": {"method": ["ssao", "mine"], "kernel": [8], "noise": [4], "blur": ["off"], "repeat": 1, "seed": 1,
          "custom": {"mine": {"fragment": "/proc/self/pagemap"}}}}
EOF
expect_error "/proc/self/pagemap'" "$tmp/pr" timeout 30 "$bin" sweep "$tmp/proc.json" -o "$tmp/pr" --dry-run
cat > "$tmp/proc2.json" <<EOF
{"size": [48, 27], "scenes": [{"file": "$corner"}],
 "ssao": {"method": ["x"], "repeat": 1, "seed": 1},
 "renderers": {"x": {"command": ["/bin/true", "{out}"], "inputs": ["/proc/self/pagemap"]}}}
EOF
expect_error "inputs[0]: /proc/self/pagemap: not a regular file (a /proc or /sys entry" "$tmp/pr2" \
  timeout 30 env -u SSAOVAL_ALLOW_COMMANDS "$bin" sweep "$tmp/proc2.json" -o "$tmp/pr2" --dry-run

# ---- 44.4 --merge copies nothing from outside the shard --------------------
cp -r "$tmp/a" "$tmp/shard"
echo "SECRET CONTENT" > "$tmp/ref-corner-0123456789abcdef.exr"
python3 - "$tmp/shard" "$tmp/ref-corner-0123456789abcdef.exr" <<'PY'
import glob, json, sys
for f in glob.glob(sys.argv[1] + "/points/corner/*.json"):
    r = json.load(open(f)); r["reference"] = sys.argv[2]; json.dump(r, open(f, "w"))
PY
"$bin" sweep --merge "$tmp/shard" -o "$tmp/m" > /dev/null 2>&1
! grep -rqs "SECRET CONTENT" "$tmp/m" && ok || bad "--merge copied a file a shard's point named"
# The shard's own reference copy, when it is the plan's, is what is copied.
"$bin" sweep --merge "$tmp/a" -o "$tmp/m2" > /dev/null 2> "$tmp/m2.err" && ls "$tmp"/m2/cache/ref-corner-*.exr > /dev/null 2>&1 \
  && cmp -s "$tmp/a/points/corner/reference.exr" "$(ls "$tmp"/m2/cache/ref-corner-*.exr)" && ok \
  || bad "merge of a good shard: $(cat "$tmp/m2.err")"
cp -r "$tmp/a" "$tmp/shard2"
"$bin" reference "$room" --size 48x27 --spp 8 -o "$tmp/other.exr" > /dev/null 2>&1
cp "$tmp/other.exr" "$tmp/shard2/points/corner/reference.exr"
expect_error "reference.exr: not this plan's reference" "" "$bin" sweep --merge "$tmp/shard2" -o "$tmp/m3"

# ---- 44.5 a flicker the truth's noise cannot resolve is not measured -------
printf '{"keyframes": [{"t": 0, "look_from": [-0.3, 1.6, 2.3], "look_at": [0, 1, 0]}, {"t": 1, "look_from": [0.3, 1.6, 2.3], "look_at": [0, 1, 0]}], "frames": 4, "fps": 3}\n' > "$tmp/pan.json"
cat > "$tmp/noisy.json" <<EOF
{"size": [48, 27], "scenes": [{"file": "$room", "name": "room", "params": ["blur"], "views": [{"name": "pan", "path": "$tmp/pan.json"}]}],
 "ssao": {"kernel": [16], "noise": [4], "blur": [4], "repeat": 1, "seed": 1},
 "reference": {"stderr": 0.05, "max_spp": 64, "path_stderr": 0.5, "path_max_spp": 16}}
EOF
expect_error "reference.path_stderr" "$tmp/noisy" "$bin" sweep "$tmp/noisy.json" -o "$tmp/noisy"
sed -i 's/"path_stderr": 0.5, "path_max_spp": 16/"path_stderr": 0.05, "path_max_spp": 64/' "$tmp/noisy.json"
"$bin" sweep "$tmp/noisy.json" -o "$tmp/noisy" > /dev/null 2> "$tmp/noisy.err" || bad "the noisy path sweep: $(cat "$tmp/noisy.err")"
python3 - "$tmp/noisy/results.json" <<'PY' && ok || bad "a flicker under the truth's noise read as a number"
import json, sys
rows = json.load(open(sys.argv[1]))["rows"]
assert rows
for r in rows:
    f = r["motion"]["flicker"]
    assert r["metrics"]["flicker"] is None and f["value"] is None, f
    assert "not measured at this reference's noise" in f["not_measured"], f
PY
printf '{"gates": [{"name": "still", "max": {"flicker": 1e-6}}]}\n' > "$tmp/fg.json"
out=$("$bin" gate "$tmp/fg.json" "$tmp/noisy" 2>&1); rc=$?
[ $rc = 1 ] && echo "$out" | grep >/dev/null "flicker was not measured at this reference's noise" && ok \
  || bad "a gate on an unresolved flicker: exit $rc: $out"
# motion: the same, and a warning.
"$bin" render "$room" --path "$tmp/pan.json" --size 48x27 -o "$tmp/mt" > /dev/null 2>&1 || bad "render --path"
"$bin" reference "$room" --path "$tmp/pan.json" --size 48x27 --spp 16 -o "$tmp/mr" > /dev/null 2>&1 || bad "reference --path"
"$bin" motion "$tmp/mt" "$tmp/mr" --json "$tmp/mo.json" > "$tmp/mo.out" 2> "$tmp/mo.err"
grep -q "warning: flicker not measured" "$tmp/mo.err" && grep -q "^flicker  n/a" "$tmp/mo.out" \
  && python3 -c "import json,sys; f=json.load(open('$tmp/mo.json'))['flicker']; sys.exit(0 if f['value'] is None and 'not_measured' in f else 1)" \
  && ok || bad "motion with a 16-spp truth: $(cat "$tmp/mo.out" "$tmp/mo.err")"
# At the truth's own precision it is measured (the same frames, 2048 spp).
"$bin" reference "$room" --path "$tmp/pan.json" --size 48x27 --spp 2048 -o "$tmp/mr2" > /dev/null 2>&1 || bad "reference --path"
"$bin" motion "$tmp/mt" "$tmp/mr2" > "$tmp/mo2.out" 2> "$tmp/mo2.err"
grep -q "^flicker  0\.[0-9]" "$tmp/mo2.out" && ! grep -q warning "$tmp/mo2.err" && ok \
  || bad "motion at 2048 spp: $(cat "$tmp/mo2.out" "$tmp/mo2.err")"

# ---- 44.6 / 44.9 frames checked at their headers before any is decoded -----
oiiotool --create 1024x1024 1 --chnames ao -d half -o "$tmp/huge.exr" 2>/dev/null
cp -r "$tmp/mt" "$tmp/mt2"; cp -r "$tmp/mr2" "$tmp/mr3"
cp "$tmp/huge.exr" "$tmp/mt2/frame-0003.exr"; cp "$tmp/huge.exr" "$tmp/mr3/frame-0003.exr"
expect_error "frame-0003.exr: 1024x1024 in its header, where frames.json says 48x27" "$tmp/g.gif" \
  "$bin" motion "$tmp/mt2" "$tmp/mr3" --gif "$tmp/g.gif"
# A frames.json whose size no image has is refused by name, never cast.
cp -r "$tmp/mt" "$tmp/mt4"
python3 - "$tmp/mt4/frames.json" <<'PY'
import json, sys
o = json.load(open(sys.argv[1])); o["size"] = [-1e300, 27]; json.dump(o, open(sys.argv[1], "w"))
PY
expect_error "frames.json: size[0]" "" "$bin" motion "$tmp/mt4" "$tmp/mr2"
# A sweep point's frames, and its image, in a results folder.
"$bin" report "$tmp/noisy" > /dev/null 2>&1 && grep -q "are <b>not measured</b> for any setting" "$tmp/noisy/index.html" \
  && ok || bad "the page does not say the flicker was not measured"
sed 's/"path_stderr": 0.05, "path_max_spp": 64/"path_stderr": 0.004, "path_max_spp": 2048/' "$tmp/noisy.json" > "$tmp/clean.json"
"$bin" sweep "$tmp/clean.json" -o "$tmp/nf" > /dev/null 2>&1 && "$bin" report "$tmp/nf" > /dev/null 2>&1 \
  && ls "$tmp"/nf/report/*-motion.gif > /dev/null 2>&1 && ok || bad "a path at a fine truth plays no frames"
frames=$tmp/nf/points/room-pan/$(default_of "$tmp/nf" room-pan).frames.exr
oiiotool --create 512x512 1 --chnames ao -d half -o "$frames" 2>/dev/null
expect_error "its size in its header is 512x512, where a 48x108 image belongs" "" "$bin" report "$tmp/nf"
cp -r "$tmp/a" "$tmp/h"
cp "$tmp/huge.exr" "$tmp/h/${point#$tmp/a/}"
expect_error "its size in its header is 1024x1024, where a 48x27 image belongs" "" "$bin" report "$tmp/h"

# ---- 44.7 a planted cache or points link receives nothing ------------------
mkdir -p "$tmp/o7" "$tmp/elsewhere"
ln -s "$tmp/elsewhere" "$tmp/o7/cache"
expect_error "cache: a symbolic link where ssaoval keeps a folder of its own" "" "$bin" sweep "$tmp/s.json" -o "$tmp/o7"
mkdir -p "$tmp/o8" "$tmp/elsewhere2"
ln -s "$tmp/elsewhere2" "$tmp/o8/points"
expect_error "points: a symbolic link where ssaoval keeps a folder of its own" "" "$bin" sweep "$tmp/s.json" -o "$tmp/o8"
[ -z "$(find "$tmp/elsewhere" "$tmp/elsewhere2" -mindepth 1)" ] && ok || bad "a planted link received: $(ls -R "$tmp/elsewhere" "$tmp/elsewhere2")"

# ---- 44.8 report and gate read nothing outside the results folder ----------
cp -r "$tmp/a" "$tmp/x"
cp "$point" "$tmp/outside.exr"
ln -sf "$tmp/outside.exr" "$tmp/x/${point#$tmp/a/}"
expect_error "not a regular file inside" "" "$bin" report "$tmp/x"
cp -r "$tmp/a" "$tmp/y"
python3 - "$tmp/y/results.json" "$tmp/other.exr" <<'PY'
import json, sys
o = json.load(open(sys.argv[1]))
for r in o["rows"]:
    r["reference"] = sys.argv[2]
json.dump(o, open(sys.argv[1], "w"))
PY
printf '{"gates": [{"name": "g", "max": {"rmse": 1e-9}}]}\n' > "$tmp/tight.json"
expect_error "reference: not a reference of a sweep's cache" "" "$bin" gate "$tmp/tight.json" "$tmp/y"
expect_error "reference: not a reference of a sweep's cache" "" "$bin" report "$tmp/y"
# The gate's heatmap is of the folder's own reference copy: one replaced by
# a link leaving the folder draws nothing.
cp -r "$tmp/a" "$tmp/z"
cp "$tmp/z/points/corner/reference.exr" "$tmp/ref-out.exr"
ln -sf "$tmp/ref-out.exr" "$tmp/z/points/corner/reference.exr"
out=$("$bin" gate "$tmp/tight.json" "$tmp/z" 2>&1); rc=$?
[ $rc = 1 ] && echo "$out" | grep >/dev/null "heatmap unavailable: .*not a regular file inside" && [ ! -d "$tmp/z/gate" ] && ok \
  || bad "the gate read a reference through a link: exit $rc: $out"

# ---- 44.10 rows with a block deleted are refused by name -------------------
for block in seeds settings timing; do
  cp -r "$tmp/a" "$tmp/b_$block"
  python3 - "$tmp/b_$block/results.json" "$block" <<'PY'
import json, sys
o = json.load(open(sys.argv[1]))
o["rows"][0].pop(sys.argv[2])
json.dump(o, open(sys.argv[1], "w"))
PY
done
expect_error 'no "seeds" block: the rows are incomplete' "" "$bin" gate "$tmp/tight.json" "$tmp/b_seeds"
expect_error "rows[0].settings: missing: the row is incomplete" "" "$bin" gate "$tmp/tight.json" "$tmp/b_settings"
expect_error "rows[0].timing: missing: the row is incomplete" "" "$bin" report "$tmp/b_timing"

finish
