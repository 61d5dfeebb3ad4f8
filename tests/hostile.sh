#!/usr/bin/env bash
# Input from someone else, as a hostile user would bring it: names, paths,
# descriptions and extras that are code in gnuplot, HTML, JavaScript, a
# shell or a spreadsheet; planted links; FIFOs, devices, folders and huge
# images; coordinates no renderer holds; shaders that write NaN; outputs
# that fail half-way. Every case is data or a one-line refusal, never code,
# a hang, an abort or a partial output.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
corner=$root/scenes/bundled/corner.gltf room=$root/scenes/bundled/room.gltf
export SSAOVAL_PROGRESS=0

# ---- 1. no string becomes code: sweep + report + CSV + reproduce ----------
# The hostile string, in every place a user's string goes: the scene file's
# name (so the scene's name), its extras' description and measures, the
# sweep's description, the folder names. A run of the code in it would
# create a file named PWNED.
scenes="$tmp/in dir's"
mkdir -p "$scenes"
python3 - "$corner" "$scenes" <<'PY'
import json, os, shutil, sys
src, out = sys.argv[1], sys.argv[2]
d = json.load(open(src))
x = d["scenes"][0].setdefault("extras", {}).setdefault("ssaoval", {})
x["description"] = "</script><script>alert(2)</script> '\"<>&;#%\n\t end"
x["measures"] = "<img src=x onerror=alert(3)>"
# No '/' (a file name), no '.' (the name ends at the first).
name = "x';system(\"id>PWNED\");#<script>alert(1)<|script>\"&%?=a"
for b in d["buffers"]:
    shutil.copy(os.path.join(os.path.dirname(src), b["uri"]), out)
# The file's own name carries the string; '/' cannot be in a file name.
json.dump(d, open(os.path.join(out, name + ".gltf"), "w"))
PY
gltf=$(ls "$scenes"/*.gltf)
name=$(basename "$gltf" .gltf)
cat > "$tmp/evil.json" <<EOF
{"description": $(python3 -c 'import json,sys; print(json.dumps(sys.argv[1]))' "</script><b>sweep's \"desc\"</b>&amp;;#%"),
 "size": [48, 27],
 "scenes": [{"file": $(python3 -c 'import json,sys; print(json.dumps(sys.argv[1]))' "$gltf")}],
 "ssao": {"kernel": [8, 16], "noise": ["off"], "blur": ["off"], "repeat": 1},
 "reference": {"stderr": 0.05, "max_spp": 32}, "converged": {"kernel": 32}}
EOF
out="$tmp/out dir's;#"
"$bin" sweep "$tmp/evil.json" -o "$out" > /dev/null 2> "$tmp/sweep.err" && ok || bad "sweep of a hostile name: $(cat "$tmp/sweep.err")"
"$bin" report "$out" > /dev/null 2> "$tmp/report.err" && [ -s "$out/index.html" ] && ok \
  || bad "report of a hostile name: $(cat "$tmp/report.err")"
[ -z "$(find "$tmp" -name 'PWNED*')" ] && ok || bad "a name ran as gnuplot code: $(find "$tmp" -name 'PWNED*')"
# gnuplot drew the plots (the name is a title, escaped) and names no path of ours.
ls "$out"/report/*-kernel.png > /dev/null 2>&1 && ok || bad "no plot drawn for a hostile name"
! grep -qF "$out" "$out/report/plots.gp" && ok || bad "plots.gp names the sweep folder's path"
python3 - "$out" "$name" <<'PY' && ok || bad "index.html: a string became markup, or a link is broken"
import html.parser, os, sys, urllib.parse
out, name = sys.argv[1], sys.argv[2]
page = open(os.path.join(out, "index.html"), encoding="utf-8").read()
class P(html.parser.HTMLParser):
    def __init__(s):
        super().__init__(); s.tags = []; s.links = []; s.text = []
    def handle_starttag(s, tag, attrs):
        s.tags.append(tag)
        for k, v in attrs:
            if k in ("href", "src"):
                s.links.append(v)
    def handle_data(s, d):
        s.text.append(d)
p = P(); p.feed(page)
bad = []
# Only the page's own tags: none from the strings (img onerror, b, script inline).
if p.tags.count("img") != page.count("<img "):
    bad.append("img")
if "<b>sweep" in page or "onerror=alert" in page.replace("&lt;img src=x onerror=alert(3)&gt;", ""):
    bad.append("raw markup")
if "alert(2)</script>" in page:
    bad.append("description closes a script")
text = "".join(p.text)
if name not in text:
    bad.append("the name is not shown as text")
# Every relative link resolves to a file (the name percent-encoded).
for l in p.links:
    u = urllib.parse.urlsplit(l)
    if u.scheme or u.netloc:
        bad.append("absolute link " + l); continue
    f = os.path.join(out, urllib.parse.unquote(u.path))
    if not os.path.exists(f) and not f.endswith(".exr") and "/cache/" not in f:
        bad.append("broken " + l)
if bad:
    print(bad); sys.exit(1)
PY
# The viewer's data scripts: JavaScript that only assigns data, keyed as
# the page asks for.
if command -v node > /dev/null; then
  node - "$out" <<'JS' && ok || bad "a viewer data script is not plain data"
const fs = require("fs"), path = require("path"), vm = require("vm");
const out = process.argv[2], dir = path.join(out, "report");
const page = fs.readFileSync(path.join(out, "index.html"), "utf8");
let n = 0;
for (const f of fs.readdirSync(dir).filter((f) => f.endsWith("-data.js"))) {
  const window = {};
  vm.runInNewContext(fs.readFileSync(path.join(dir, f), "utf8"), {window});
  const keys = Object.keys(window.ssaovalData);
  if (keys.length !== 1 || !page.includes('data-key="' + keys[0] + '"')) process.exit(1);
  n++;
}
process.exit(n > 0 ? 0 : 1);
JS
else
  skip "node is missing: the viewer data scripts are not checked"
fi
python3 - "$out" "$name" <<'PY' && ok || bad "results.csv: a name shifted the columns or stayed a formula"
import csv, sys
rows = list(csv.reader(open(sys.argv[1] + "/results.csv", newline="")))
head, body = rows[0], rows[1:]
name = sys.argv[2]
ok = body and all(len(r) == len(head) for r in body)
# A string a spreadsheet would evaluate (= + - @) is prefixed with '.
want = "'" + name if name[0] in "=+-@" else name
ok = ok and all(r[0] == want for r in body)
sys.exit(0 if ok else 1)
PY
# A formula name: quoted, and disarmed with a leading '.
cp "$corner" "$tmp/=1+2,a.gltf"; cp "$root/scenes/bundled/corner.bin" "$tmp/"
python3 -c "
import json, sys
d = json.load(open(sys.argv[1])); d['scenes'][0]['file'] = sys.argv[2]
json.dump(d, open(sys.argv[3], 'w'))" "$tmp/evil.json" "$tmp/=1+2,a.gltf" "$tmp/formula.json"
"$bin" sweep "$tmp/formula.json" -o "$tmp/formula" > /dev/null 2>&1 \
  && python3 -c "
import csv, sys
r = list(csv.reader(open('$tmp/formula/results.csv', newline='')))
sys.exit(0 if len(r) > 1 and all(len(x) == len(r[0]) and x[0] == \"'=1+2,a\" for x in r[1:]) else 1)" \
  && ok || bad "a formula scene name in results.csv"
# reproduce: a pipe named like a command line, in a folder with a quote,
# pasted into a shell, runs ssaoval and nothing else.
pipe="$scenes/x;touch PWNED2;.pipe"
cp "$root/ssao/default.pipe" "$pipe"
(cd "$tmp" && "$bin" render "$room" --size 32x18 --pipe "$pipe" -o r1.exr > /dev/null 2>&1) && ok || bad "render --pipe with a hostile name"
# (iinfo prints the value C-escaped: \\ and \" undone)
cmd=$(iinfo -v "$tmp/r1.exr" 2>/dev/null | sed -n 's/^ *ssaoval.reproduce: "\(.*\)"$/\1/p' \
      | python3 -c 'import sys; print(sys.stdin.read().strip().encode().decode("unicode_escape"))')
[ -n "$cmd" ] && ok || bad "no ssaoval.reproduce recorded"
(cd "$tmp" && PATH="$(dirname "$bin"):$PATH" eval "$cmd -o r2.exr" > /dev/null 2>&1) && [ -s "$tmp/r2.exr" ] && ok \
  || bad "the recorded command did not run: $cmd"
[ -z "$(find "$tmp" -name 'PWNED2*')" ] && ok || bad "the recorded command ran a pipe name as shell code"

# ---- 2. temporary files: never through a planted link ---------------------
echo "victim" > "$tmp/victim"
mkdir -p "$tmp/t"
sh -c 'for n in 0 1 2 3 4 5; do ln -s "$1/victim" "$1/t/.s.exr.tmp.$$.$n"; ln -s "$1/victim" "$1/t/.s.json.tmp.$$.$n"; done
       exec "$2" render "$3" --size 32x18 -o "$1/t/s.exr"' sh "$tmp" "$bin" "$room" > /dev/null 2>&1 \
  && [ "$(cat "$tmp/victim")" = victim ] && [ -f "$tmp/t/s.exr" ] && [ ! -L "$tmp/t/s.exr" ] && [ ! -L "$tmp/t/s.json" ] \
  && ok || bad "a planted link at a temporary name was written through"

# ---- 3. bounded input ------------------------------------------------------
mkfifo "$tmp/fifo.gltf" "$tmp/fifo.frag"
# bounded: run CMD under a timeout; a hang (124) is a failure of its own.
bounded() { timeout 20 "$@"; }
expect_error "not a regular file (a FIFO)" "" bounded "$bin" scene-info "$tmp/fifo.gltf"
expect_error "not a regular file (a device)" "" bounded "$bin" scene-info /dev/zero
expect_error "not a regular file (a device)" "$tmp/z" bounded "$bin" sweep /dev/zero -o "$tmp/z"
expect_error "not a regular file (a device)" "" bounded "$bin" gate /dev/zero "$out"
expect_error "not a regular file (a folder)" "" bounded "$bin" scene-info "$tmp"
mkdir -p "$tmp/u/dir"
cp "$root/scenes/bundled/corner.bin" "$tmp/u/"
for kind in dir fifo; do
  [ $kind = fifo ] && mkfifo "$tmp/u/fifo"
  sed "s/\"corner.bin\"/\"$kind\"/" "$corner" > "$tmp/u/$kind.gltf"
done
expect_error "not a regular file (a folder)" "" bounded "$bin" scene-info "$tmp/u/dir.gltf"
expect_error "not a regular file (a FIFO)" "" bounded "$bin" scene-info "$tmp/u/fifo.gltf"
sed 's#output=AORaw:r32f$#output=AORaw:r32f fragment=fifo.frag#' "$root/ssao/default.pipe" > "$tmp/fifo.pipe"
expect_error "not a regular file (a FIFO)" "$tmp/f.exr" bounded "$bin" render "$room" --size 32x18 --pipe "$tmp/fifo.pipe" -o "$tmp/f.exr"
sed 's#output=AORaw:r32f$#output=AORaw:r32f fragment=/dev/zero#' "$root/ssao/default.pipe" > "$tmp/zero.pipe"
expect_error "not a regular file (a device)" "$tmp/f.exr" bounded "$bin" render "$room" --size 32x18 --pipe "$tmp/zero.pipe" -o "$tmp/f.exr"
# A small PNG that declares 20000 x 20000: refused from its header, as a
# mask and as an image to compare.
python3 - "$root/tests/gltf_cases/masked_checker.gltf" "$tmp" <<'PY'
import base64, json, struct, sys, zlib
def chunk(t, b): return struct.pack(">I", len(b)) + t + b + struct.pack(">I", zlib.crc32(t + b) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 20000, 20000, 8, 6, 0, 0, 0)) \
    + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b"")
open(sys.argv[2] + "/huge.png", "wb").write(png)
# As a mask: 16384 x 16384 (the most a decoder here would take: 1 GiB of RGBA).
png = png.replace(struct.pack(">II", 20000, 20000), struct.pack(">II", 16384, 16384))
png = png[:8] + chunk(b"IHDR", struct.pack(">IIBBBBB", 16384, 16384, 8, 6, 0, 0, 0)) + png[8 + 25:]
d = json.load(open(sys.argv[1]))
d["images"][0]["uri"] = "data:image/png;base64," + base64.b64encode(png).decode()
json.dump(d, open(sys.argv[2] + "/huge_mask.gltf", "w"))
PY
expect_error "16384x16384, outside 1..8192" "$tmp/m.exr" bounded "$bin" reference "$tmp/huge_mask.gltf" --size 32x18 --radius 0.5 --spp 4 -o "$tmp/m.exr"
"$bin" reference "$corner" --size 32x18 --spp 8 -o "$tmp/cref.exr" 2>/dev/null
expect_error "image size 20000x20000 is outside" "" bounded "$bin" compare "$tmp/huge.png" "$tmp/cref.exr" --channel Y
# Planning is linear and bounded: a grid of a million points is refused
# before any work, at once, without --max-points.
python3 - "$corner" > "$tmp/big.json" <<'PY'
import json, sys
print(json.dumps({"scenes": [{"file": sys.argv[1]}],
                  "ssao": {"kernel": list(range(1, 33)), "bias": [0.001 * i for i in range(32)],
                           "noise": list(range(1, 33)), "blur": list(range(1, 33)),
                           "grid": ["kernel", "bias", "noise", "blur"]}}))
PY
expect_error "more than 20000 points" "$tmp/big" bounded "$bin" sweep "$tmp/big.json" -o "$tmp/big"
# A renderer's parameters on a grid of half-integers (whose doubles differ
# only in their high bits): 100,000 points planned within the bound too
# (the point set's hash once let them collide: 156 s), then refused for
# want of consent to run the command.
python3 - "$corner" > "$tmp/params.json" <<'PY'
import json, sys
print(json.dumps({"scenes": [{"file": sys.argv[1]}], "ssao": {"method": ["x"]},
                  "renderers": {"x": {"command": ["/bin/true"] + ["{p%d}" % i for i in range(5)],
                                      "params": {"p%d" % i: [v * 0.5 for v in range(10)] for i in range(5)},
                                      "grid": ["p%d" % i for i in range(5)]}}}))
PY
expect_error "renderers: runs programs as you" "$tmp/params" bounded env -u SSAOVAL_ALLOW_COMMANDS \
  "$bin" sweep "$tmp/params.json" -o "$tmp/params" --max-points 200000

# ---- 4. coordinates the renderers hold ------------------------------------
expect_error "over the 1e+09" "$tmp/c.exr" "$bin" reference "$corner" --look-from 1e19,0,0 --look-at 0,0,0 --size 32x18 --radius 0.5 -o "$tmp/c.exr"
expect_error "over the 1e+09" "$tmp/c.exr" "$bin" render "$corner" --look-from 1e19,0,0 --look-at 0,0,0 --size 32x18 -o "$tmp/c.exr"
expect_error "over the 1e+06 SSAO's depth buffer resolves" "$tmp/c.exr" "$bin" render "$corner" --near 1e-7 --size 32x18 -o "$tmp/c.exr"
printf '{"size": [32, 18], "scenes": [{"file": "%s", "views": [{"name": "far", "look_from": [1e300, 0, 0], "look_at": [0, 0, 0]}]}]}\n' "$corner" > "$tmp/far.json"
expect_error "scenes[0].views[0]: look_from/look_at/up: 1e+300 is 1e+300 from the scene's centre, over the 1e+09" "$tmp/far" "$bin" sweep "$tmp/far.json" -o "$tmp/far"
expect_error "--radius: 1e+12 is over the limit" "$tmp/c.exr" "$bin" render "$corner" --radius 1e12 --size 32x18 -o "$tmp/c.exr"
# Two images that do not show the same surface are not scored.
"$bin" reference "$room" --size 32x18 --spp 8 -o "$tmp/rref.exr" 2>/dev/null
"$bin" render "$corner" --size 32x18 -o "$tmp/cs.exr" 2>/dev/null
"$bin" compare "$tmp/cs.exr" "$tmp/rref.exr" --force > /dev/null 2> "$tmp/mask.err"
"$bin" compare "$tmp/cs.exr" "$tmp/rref.exr" > /dev/null 2>&1; rc=$?
# (the scene files differ too: with --force only the mask refusal is left)
grep -q "masks disagree" "$tmp/mask.err" && [ $rc = 2 ] && ok || bad "compare scored two different surfaces: $(cat "$tmp/mask.err")"

# A user shader's uniforms, checked against the linked program: a misspelt
# one (it would set nothing: AO 1 everywhere) and one the shader uses that
# nothing sets (it would read 0) are exit 2 naming them.
cp "$root/ssao/examples/ao_minimal.frag" "$tmp/mine.frag"
sed "s#output=AORaw:r32f\$#output=AORaw:r32f fragment=mine.frag uniform.u_strenght=1#" "$root/ssao/default.pipe" > "$tmp/typo.pipe"
expect_error "uniform.u_strenght: $tmp/mine.frag has no active uniform of that name" "$tmp/t.exr" \
  "$bin" render "$room" --size 32x18 --pipe "$tmp/typo.pipe" -o "$tmp/t.exr"
sed "s#output=AORaw:r32f\$#output=AORaw:r32f fragment=mine.frag#" "$root/ssao/default.pipe" > "$tmp/unset.pipe"
expect_error "uniform u_strength is used but nothing sets it" "$tmp/t.exr" \
  "$bin" render "$room" --size 32x18 --pipe "$tmp/unset.pipe" -o "$tmp/t.exr"

# ---- 5. no NaN from any source --------------------------------------------
sed 's/o_ao = clamp(1.0 - u_strength \* occ \/ 4.0, 0.0, 1.0);/o_ao = u_strength * 7.5; if (P.x > 0.0) o_ao = 0.0 \/ 0.0;/' \
  "$root/ssao/examples/ao_minimal.frag" > "$tmp/nan.frag"
grep -q '7.5' "$tmp/nan.frag" || bad "the NaN shader was not made"
for v in 1 nan inf 1e999; do
  sed "s#output=AORaw:r32f\$#output=AORaw:r32f fragment=nan.frag uniform.u_strength=$v#" "$root/ssao/default.pipe" > "$tmp/u_$v.pipe"
done
expect_error "nan.frag: " "$tmp/n.exr" "$bin" render "$room" --size 32x18 --pipe "$tmp/u_1.pipe" -o "$tmp/n.exr"
for v in nan inf 1e999; do
  expect_error "uniform.u_strength: '$v' is not a finite float" "$tmp/n.exr" "$bin" render "$room" --size 32x18 --pipe "$tmp/u_$v.pipe" -o "$tmp/n.exr"
done
"$bin" render "$room" --size 32x18 --pipe "$tmp/u_1.pipe" --clamp-ao -o "$tmp/n.exr" > /dev/null 2>&1 \
  && iinfo -v "$tmp/n.exr" | grep -q 'ssaoval.ao_clamped: "[1-9]' \
  && iinfo -v "$tmp/n.exr" | grep -q 'ssaoval.pipe_uniforms: "AOPass.u_strength=1"' \
  && iinfo -v "$tmp/n.exr" | grep -q 'ssaoval.pipe_hash' \
  && python3 -c "
import subprocess, sys
out = subprocess.run(['oiiotool', '$tmp/n.exr', '--ch', 'ao', '--printstats'], capture_output=True, text=True).stdout
sys.exit(0 if 'NaN' not in out.split('Stats Min')[1].split('\n')[0] else 1)" \
  && ok || bad "--clamp-ao: not clamped, or not recorded"

# llvmpipe's loop cap (ssao/README.md): 65535 iterations per invocation,
# then the loop ends without a word. The documented figure, checked.
cat > "$tmp/loop.frag" <<'EOF'
#version 450 core
uniform float u_n;
in vec2 v_uv;
layout(location = 0) out float o_ao;
void main()
{
    float c = 0.0;
    for (int i = 0; i < int(u_n); i++)
        c += 1.0;
    o_ao = c / u_n;
}
EOF
max_ao_raw() { oiiotool "$1" --ch ao_raw --printstats 2>/dev/null | sed -n 's/.*Stats Max: \([0-9.]*\).*/\1/p'; }
for n in 60000 100000; do
  sed "s#output=AORaw:r32f\$#output=AORaw:r32f fragment=loop.frag uniform.u_n=$n#" "$root/ssao/default.pipe" > "$tmp/loop$n.pipe"
  "$bin" render "$room" --size 8x4 --blur off --pipe "$tmp/loop$n.pipe" -o "$tmp/loop$n.exr" > /dev/null 2>&1
done
[ "$(max_ao_raw "$tmp/loop60000.exr")" = 1.000000 ] && [ "$(max_ao_raw "$tmp/loop100000.exr")" = 0.655350 ] \
  && ok || bad "llvmpipe's loop cap is not the 65535 iterations ssao/README.md documents"

# ---- 6. all or nothing; I/O failures exit 1; flags without overflow --------
expect_error "--size: '4294967336x18' is not WxH" "$tmp/o.exr" "$bin" render "$room" --size 4294967336x18 -o "$tmp/o.exr"
expect_error "up does not apply to the glTF camera" "$tmp/o.exr" "$bin" render "$room" --size 32x18 --up 0,0,1 -o "$tmp/o.exr"
"$bin" render "$room" --size 32x18 --yfov 30 -o "$tmp/y.exr" > /dev/null 2>&1 \
  && iinfo -v "$tmp/y.exr" | grep -q 'yfov_deg=29.99999\|yfov_deg=30 ' && ok || bad "--yfov with a glTF camera not applied or not recorded"
# A write that fails (the file-size limit, as a full disk would): exit 1,
# and neither the EXR nor its JSON nor the PNG.
(trap '' XFSZ; ulimit -f 8; exec "$bin" render "$room" --size 64x36 -o "$tmp/io.exr" --png "$tmp/io.png") > /dev/null 2> "$tmp/io.err"; rc=$?
[ $rc = 1 ] && [ ! -e "$tmp/io.exr" ] && [ ! -e "$tmp/io.json" ] && [ ! -e "$tmp/io.png" ] \
  && [ -z "$(ls -a "$tmp" | grep '\.tmp\.')" ] && ok || bad "a failed write: exit $rc, $(ls "$tmp" | grep '^io'): $(cat "$tmp/io.err")"

# ---- 7. files outside the scene's folder -----------------------------------
mkdir -p "$tmp/o/in"
cp "$root/scenes/bundled/corner.bin" "$tmp/o/outside.bin"
sed 's/"corner.bin"/"..\/outside.bin"/' "$corner" > "$tmp/o/in/up.gltf"
ln -s ../outside.bin "$tmp/o/in/link.bin"
sed 's/"corner.bin"/"link.bin"/' "$corner" > "$tmp/o/in/link.gltf"
expect_error "outside the scene's folder" "" "$bin" scene-info "$tmp/o/in/up.gltf"
expect_error "outside the scene's folder" "" "$bin" scene-info "$tmp/o/in/link.gltf"
"$bin" --allow-outside-files scene-info "$tmp/o/in/up.gltf" > /dev/null 2>&1 && ok || bad "--allow-outside-files"
SSAOVAL_ALLOW_OUTSIDE_FILES=1 "$bin" scene-info "$tmp/o/in/link.gltf" > /dev/null 2>&1 && ok || bad "SSAOVAL_ALLOW_OUTSIDE_FILES=1"

finish
