#!/usr/bin/env python3
"""Triangle count of a glTF file per node instance, computed independently of
ssaoval's loader (plain JSON and accessor counts, no tinygltf): the corpus
test compares it with `ssaoval scene-info --json`.

TRIANGLES: count // 3; TRIANGLE_STRIP and TRIANGLE_FAN: count - 2; other
modes: 0. The count is that of the indices accessor, else of POSITION."""
import json
import struct
import sys


def load(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] == b"glTF":
        length, kind = struct.unpack_from("<II", data, 12)
        return json.loads(data[20:20 + length])
    return json.loads(data)


def triangles(doc, mesh):
    total = 0
    for prim in doc["meshes"][mesh]["primitives"]:
        mode = prim.get("mode", 4)
        acc = prim.get("indices", prim["attributes"]["POSITION"])
        n = doc["accessors"][acc]["count"]
        if mode == 4:
            total += n // 3
        elif mode in (5, 6):
            total += max(0, n - 2)
    return total


def main():
    doc = load(sys.argv[1])
    scenes = doc.get("scenes", [])
    scene = doc.get("scene", 0)
    if scenes:
        roots = scenes[scene].get("nodes", [])
    else:
        children = {c for n in doc.get("nodes", []) for c in n.get("children", [])}
        roots = [i for i in range(len(doc.get("nodes", []))) if i not in children]
    total, stack = 0, list(roots)
    while stack:
        node = doc["nodes"][stack.pop()]
        if "mesh" in node:
            total += triangles(doc, node["mesh"])
        stack.extend(node.get("children", []))
    print(total)


main()
