#!/usr/bin/env bash
# The report in a real browser: a toy sweep, ssaoval report, then headless
# Chromium loads index.html from disk: no console message, every image
# loaded (the page counts them on load), every linked file present, the
# facts the page must state. Keeps a screenshot (SCREENSHOT, for CI).
set -uo pipefail
bin=$1 root=$2 shot=${3:-}
. "$(dirname "$0")/lib.sh"

cat > "$tmp/toy.json" <<JSON
{"description": "A toy sweep <of> two views & their story", "size": [96, 54],
 "scenes": [{"file": "$root/scenes/bundled/corner.gltf"},
            {"file": "$root/scenes/bundled/open_plane.gltf"}],
 "ssao": {"kernel": [8, 20, 64], "noise": [4, "off"], "blur": [4, "off"], "radius_scale": [0.5, 1],
          "repeat": 1, "seed": [1, 2]},
 "reference": {"stderr": 0.05, "max_spp": 64}, "converged": {"kernel": 128}}
JSON
"$bin" sweep "$tmp/toy.json" -o "$tmp/r" > /dev/null 2>&1 || bad "sweep failed"
"$bin" report "$tmp/r" > /dev/null 2> "$tmp/report.err" && [ -s "$tmp/r/index.html" ] && ok || bad "report: $(cat "$tmp/report.err")"
page=$tmp/r/index.html

# Every src and href that names a file exists (relative to the page or absolute).
python3 - "$page" <<'PY' && ok || bad "the page links to missing files"
import os, re, sys
page = sys.argv[1]; base = os.path.dirname(page)
html = open(page).read()
refs = re.findall(r'(?:src|href)="([^"#]+)"', html)
missing = [r for r in refs if not os.path.exists(r if r.startswith("/") else os.path.join(base, r))]
print("\n".join("missing: " + m for m in missing))
sys.exit(1 if missing or len(refs) < 20 else 0)
PY
for fact in "ssaoval 0" "GL renderer: llvmpipe" "Machine: Linux" "generated 20" "Pareto-optimal" "budget" "sd over 2 seeds" \
            "Phong composite, SSAO on" "false occlusion" "Least error" "A toy sweep &lt;of&gt; two views &amp; their story" \
            "on 2 views of 2 scenes" "band edges found" "-band.png" "-fetches.png" "frame ms (interval)" \
            "interleaved over each view"; do
  grep -qF -- "$fact" "$page" && ok || bad "the page does not state '$fact'"
done
# One interactive plot per view, a point per candidate setting, each naming
# its setting and linking to its JSON and images (which exist).
python3 - "$page" <<'PY' && ok || bad "the interactive plots: missing points or images"
import os, re, sys
page = sys.argv[1]; base = os.path.dirname(page); html = open(page).read()
plots = html.count('<div class="svgplot">')
pts = re.findall(r'<a class="pt" href="([^"]+)" data-img="([^"]+)" data-ref="([^"]+)" data-label="([^"]+)"', html)
files = {f for p in pts for f in p[:3]}
ok = plots == 2 and len(pts) >= 10 and all(os.path.exists(os.path.join(base, f)) for f in files)
ok = ok and 'the design default' in html and html.count('class="frontlabel"') >= 2
sys.exit(0 if ok else 1)
PY
# What the page recommends, as data: every view's front and budget picks.
python3 - "$tmp/r/report/verdicts.json" <<'PY' && ok || bad "report/verdicts.json: missing or incomplete"
import json, sys
v = json.load(open(sys.argv[1]))
ok = set(v["scenes"]) == {"corner", "open_plane"} and all(
    x["front"] and len(x["budgets"]) == 4 and all("pick" in b and "ties" in b for b in x["budgets"])
    for x in v["scenes"].values())
sys.exit(0 if ok else 1)
PY
# The open plane measures false occlusion only: no banding panel for it, and
# the note says why.
grep -q 'banding does not apply' "$page" && ok || bad "open plane: no note on banding"

browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  skip "chromium is not installed"
else
  flags=(--headless --no-sandbox --disable-gpu --hide-scrollbars --enable-logging=stderr --log-level=0
         --virtual-time-budget=10000 --user-data-dir="$tmp/profile")
  timeout 120 "$browser" "${flags[@]}" --dump-dom "file://$page" > "$tmp/dom.html" 2> "$tmp/console.txt"
  imgs=$(grep -o 'data-images="[0-9]*"' "$tmp/dom.html" | grep -o '[0-9]*')
  broken=$(grep -o 'data-broken-images="[0-9]*"' "$tmp/dom.html" | grep -o '[0-9]*')
  [ -n "$imgs" ] && [ "$imgs" -ge 10 ] && [ "$broken" = 0 ] && ok || bad "browser: ${imgs:-?} images, ${broken:-?} broken"
  ! grep -q 'CONSOLE' "$tmp/console.txt" && ok || bad "console messages: $(grep CONSOLE "$tmp/console.txt" | head -3)"
  # The pixel-peeping viewer: one per shown point; opened as #selftest the
  # page flips its first viewer to the error (key 3), zooms (key +) and
  # points at the centre pixel: what the canvas shows and the readout must
  # change.
  timeout 120 "$browser" "${flags[@]}" --dump-dom "file://$page#selftest" > "$tmp/self.html" 2> "$tmp/self.txt"
  viewers=$(grep -o 'data-viewers="[0-9]*"' "$tmp/self.html" | grep -o '[0-9]*')
  [ -n "$viewers" ] && [ "$viewers" -ge 4 ] && ok || bad "viewers: ${viewers:-none}"
  grep -q 'data-flip-changed="true"' "$tmp/self.html" && ok || bad "flipping the viewer changed nothing"
  grep -q 'data-zoom-changed="true"' "$tmp/self.html" && ok || bad "zooming the viewer changed nothing"
  grep -q 'data-readout="pixel [0-9]*,[0-9]*: ssao [0-9.]*  ref [0-9.]*  error' "$tmp/self.html" \
    && ok || bad "no pixel readout: $(grep -o 'data-readout="[^"]*"' "$tmp/self.html")"
  ! grep -q 'CONSOLE' "$tmp/self.txt" && ok || bad "console messages in the viewer: $(grep CONSOLE "$tmp/self.txt" | head -3)"
  # The interactive plot: hovering a point names it, clicking opens its
  # images (the image loads), in the page's self-test.
  grep -q 'data-plot-hover="true"' "$tmp/self.html" && ok || bad "hovering a plotted point named nothing"
  grep -q 'data-plot-click="true"' "$tmp/self.html" && grep -q 'data-plot-click-image="true"' "$tmp/self.html" \
    && ok || bad "clicking a plotted point did not open its image"
  if [ -n "$shot" ]; then
    timeout 120 "$browser" "${flags[@]}" --window-size=1400,3000 --screenshot="$shot" "file://$page" > /dev/null 2>&1
    [ -s "$shot" ] && ok || bad "no screenshot at $shot"
  fi
fi
finish
