#!/usr/bin/env bash
# Docs that resolve: in the repository's Markdown every relative link and
# every file path named in backquotes exists (a path is looked for from
# the repository's root and from the Markdown's folder; outputs a run
# makes, placeholders in capitals and globs are not paths of the tree);
# every "FILE.md, \"Section\"" that a source, a script or a page cites
# names a file and a heading (or a bold paragraph title) of it; and each
# top folder of sources has a README saying what it holds.
set -uo pipefail
root=$2
. "$(dirname "$0")/lib.sh"
python3 - "$root" > "$tmp/docs.out" <<'PY'
import os, re, subprocess, sys
root = sys.argv[1]
tracked = subprocess.run(["git", "-C", root, "ls-files"], capture_output=True, text=True).stdout.split()
if not tracked:  # not a git checkout (a copied tree): every file under it
    tracked = [os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs]
tracked = [f for f in tracked if "node_modules" not in f and not f.startswith(("build", ".git/"))]
bad = []
exts = (".c", ".h", ".cpp", ".sh", ".json", ".md", ".py", ".glsl", ".gltf", ".glb", ".cmake",
        ".frag", ".vert", ".pipe", ".txt", ".yml", ".xsd", ".gp")
outputs = ("out/", "build/", "report/", "points/", "evals/", "cache/", "shards/", "results/")
def exists(md_dir, p):
    return os.path.exists(os.path.join(root, p)) or os.path.exists(os.path.join(root, md_dir, p))
for f in (x for x in tracked if x.endswith(".md")):
    d = os.path.dirname(f)
    text = open(os.path.join(root, f), encoding="utf-8", errors="replace").read()
    for m in re.finditer(r"\[[^\]]*\]\(([^)\s]+)\)", text):
        t = m.group(1)
        if re.match(r"^[a-z]+:", t) or t.startswith("#"):
            continue
        if not exists(d, t.split("#")[0]):
            bad.append(f"{f}: link {t}")
    for m in re.finditer(r"`([^`\s]+)`", text):
        t = m.group(1).rstrip(".,;:")
        if ("/" not in t or not t.endswith(exts) or re.search(r"[A-Z]{2,}|[*$<{]|\.\.\.", t)
                or t.startswith(("/", "~", "../")) or t.startswith(outputs)):
            continue
        # A corpus file of Debian's assimp-testmodels, named by its folder there.
        if not exists(d, t) and not os.path.exists("/usr/share/assimp/models/glTF2/" + t):
            bad.append(f"{f}: path {t}")
cite = re.compile(r'(?<![\w$/.-])((?:[a-z_]+/)?(?:README|[a-z_][A-Za-z_]*)\.md),\s*\\?"([^"\\]+)\\?"')
heads = {}
def headings(md):
    if md not in heads:
        t = open(os.path.join(root, md), encoding="utf-8").read()
        hs = [h for h in re.findall(r"^#+\s+(.*)$", t, re.M)] + re.findall(r"\*\*([^*]+?)\.?\*\*", t)
        heads[md] = [re.sub(r"\s+", " ", h).strip() for h in hs]
    return heads[md]
for f in tracked:
    if not f.endswith(exts) or f.endswith((".gltf", ".glb", ".json")):
        continue
    text = open(os.path.join(root, f), encoding="utf-8", errors="replace").read()
    for m in cite.finditer(text):
        md = m.group(1)
        sec = re.sub(r"\s*\n\s*(?:\*|#|//)?\s*", " ", m.group(2)).strip()
        found = next((c for c in (md, os.path.join(os.path.dirname(f), md)) if os.path.isfile(os.path.join(root, c))), None)
        if not found:
            bad.append(f"{f}: cites {md}, which does not exist")
        elif not any(h == sec or h.startswith(sec) for h in headings(found)):
            bad.append(f'{f}: cites {md}, "{sec}": no such heading there')
# The methods' names where the docs list them (`--method a|b|c`) are the
# table's (ssao/ssao_method.c), every one of them, the design's first
# where it is listed.
table = re.findall(r'\.name = "(\w+)"', open(os.path.join(root, "ssao/ssao_method.c")).read())
for f in (x for x in tracked if x.endswith(".md")):
    for m in re.finditer(r"--method ([a-z]+(?:\|[a-z]+)+)", open(os.path.join(root, f)).read()):
        names = m.group(1).split("|")
        want = table if names[0] == table[0] else table[1:]
        if names != want:
            bad.append(f"{f}: --method {m.group(1)}, the table's: {'|'.join(want)}")
for d in sorted({x.split("/")[0] for x in tracked if "/" in x and x.endswith((".c", ".h", ".cpp", ".sh", ".py", ".json"))}):
    if not d.startswith(".") and not os.path.isfile(os.path.join(root, d, "README.md")):
        bad.append(f"{d}/: no README.md saying what it holds")
if bad:
    print("\n".join(bad))
PY
if [ -s "$tmp/docs.out" ]; then bad "what the docs name and does not exist:"; cat "$tmp/docs.out"; else ok; fi
finish
