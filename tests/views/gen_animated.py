#!/usr/bin/env python3
"""A glTF whose camera moves: a floor and a box, a node "rig" that animation
0 slides from x = 0 to x = 2 over a second (INTERP: LINEAR, or CUBICSPLINE
with flat tangents: a smoothstep), and its child "cam", 1.6 up and 3 back,
which the same animation turns 90 degrees left (STEP) at half a second.
For tests/motion.sh, which knows the poses that makes.

    gen_animated.py OUT.gltf [LINEAR|CUBICSPLINE [STEP|LINEAR]]

The third argument is the turn's interpolation (STEP; LINEAR slerps it
over the half second).
"""
import base64, json, math, os, struct, sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from boxes import box_mesh  # noqa: E402

out = sys.argv[1]
interp = sys.argv[2] if len(sys.argv) > 2 else "LINEAR"
turn_interp = sys.argv[3] if len(sys.argv) > 3 else "STEP"
boxes = [((-5, -0.2, -5), (5, 0, 5)), ((-0.5, 0, -1.5), (0.5, 1, -0.5))]
pos, idx = box_mesh(boxes)
blob = bytearray()
views, accessors = [], []


def add(data, fmt, count, typ, comp=5126, mn=None, mx=None):
    while len(blob) % 4:
        blob.append(0)
    off = len(blob)
    blob.extend(b"".join(struct.pack(fmt, *d) if isinstance(d, (list, tuple)) else struct.pack(fmt, d) for d in data))
    views.append({"buffer": 0, "byteOffset": off, "byteLength": len(blob) - off})
    acc = {"bufferView": len(views) - 1, "componentType": comp, "count": count, "type": typ}
    if mn is not None:
        acc["min"], acc["max"] = mn, mx
    accessors.append(acc)
    return len(accessors) - 1


ap = add(pos, "<3f", len(pos), "VEC3", mn=[min(p[k] for p in pos) for k in range(3)],
         mx=[max(p[k] for p in pos) for k in range(3)])
ai = add(idx, "<I", len(idx), "SCALAR", comp=5125)
t_slide = add([0.0, 1.0], "<f", 2, "SCALAR", mn=[0.0], mx=[1.0])
if interp == "CUBICSPLINE":  # in-tangent, value, out-tangent per key
    slide = add([(0, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, 0), (2, 0, 0), (0, 0, 0)], "<3f", 6, "VEC3")
else:
    slide = add([(0, 0, 0), (2, 0, 0)], "<3f", 2, "VEC3")
t_turn = add([0.0, 0.5], "<f", 2, "SCALAR", mn=[0.0], mx=[0.5])
s = math.sin(math.pi / 4)
turn = add([(0, 0, 0, 1), (0, s, 0, s)], "<4f", 2, "VEC4")
gltf = {
    "asset": {"version": "2.0", "generator": "ssaoval tests/views/gen_animated.py"},
    "scene": 0, "scenes": [{"nodes": [0, 1]}],
    "nodes": [{"mesh": 0, "name": "set"}, {"name": "rig", "children": [2]},
              {"name": "cam", "camera": 0, "translation": [0, 1.6, 3]}],
    "cameras": [{"type": "perspective", "name": "cam",
                 "perspective": {"yfov": 1.0, "znear": 0.05, "zfar": 50, "aspectRatio": 1.7777}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": ap}, "indices": ai}]}],
    "animations": [{"channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}},
                                 {"sampler": 1, "target": {"node": 2, "path": "rotation"}}],
                    "samplers": [{"input": t_slide, "output": slide, "interpolation": interp},
                                 {"input": t_turn, "output": turn, "interpolation": turn_interp}]}],
    "buffers": [{"byteLength": len(blob),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
    "bufferViews": views, "accessors": accessors,
}
json.dump(gltf, open(out, "w"))
