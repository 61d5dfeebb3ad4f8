#!/usr/bin/env python3
"""A procedurally made game level for the view finder's tests: a grid of
rooms (5 m square, 3 m tall, walls 0.2 m thick) joined by doorways, with
crates and pillars in them, floor and ceiling slabs; metres, no camera, no
ssaoval extras. Every part is a closed box (outward faces), as a level's
brushes are.

    gen_level.py OUT.gltf [COLS ROWS [SEED [GROUND]]]

GROUND (0: none) is the side of open terrain the rooms stand in, in metres:
a level whose rooms are a small part of its bounds.
"""
import base64, json, os, random, struct, sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from boxes import box_mesh  # noqa: E402

out = sys.argv[1]
cols, rows = (int(sys.argv[2]), int(sys.argv[3])) if len(sys.argv) > 3 else (4, 3)
rng = random.Random(int(sys.argv[4]) if len(sys.argv) > 4 else 1)
ground = float(sys.argv[5]) if len(sys.argv) > 5 else 0.0
ROOM, HEIGHT, WALL, DOOR, DOOR_H = 5.0, 3.0, 0.2, 1.2, 2.1
boxes = []  # (min, max)


def box(x0, y0, z0, x1, y1, z1):
    boxes.append(((x0, y0, z0), (x1, y1, z1)))


def wall_x(x0, x1, z, door):  # a wall along x at z
    if not door:
        return box(x0, 0, z - WALL / 2, x1, HEIGHT, z + WALL / 2)
    m = (x0 + x1) / 2
    box(x0, 0, z - WALL / 2, m - DOOR / 2, HEIGHT, z + WALL / 2)
    box(m + DOOR / 2, 0, z - WALL / 2, x1, HEIGHT, z + WALL / 2)
    box(m - DOOR / 2, DOOR_H, z - WALL / 2, m + DOOR / 2, HEIGHT, z + WALL / 2)


def wall_z(z0, z1, x, door):  # a wall along z at x
    if not door:
        return box(x - WALL / 2, 0, z0, x + WALL / 2, HEIGHT, z1)
    m = (z0 + z1) / 2
    box(x - WALL / 2, 0, z0, x + WALL / 2, HEIGHT, m - DOOR / 2)
    box(x - WALL / 2, 0, m + DOOR / 2, x + WALL / 2, HEIGHT, z1)
    box(x - WALL / 2, DOOR_H, m - DOOR / 2, x + WALL / 2, HEIGHT, m + DOOR / 2)


W, D = cols * ROOM, rows * ROOM
if ground > 0:  # terrain around the rooms, below their floor
    box(W / 2 - ground / 2, -1.0, D / 2 - ground / 2, W / 2 + ground / 2, -WALL, D / 2 + ground / 2)
box(-WALL, -WALL, -WALL, W + WALL, 0, D + WALL)                   # floor
box(-WALL, HEIGHT, -WALL, W + WALL, HEIGHT + WALL, D + WALL)      # ceiling
for r in range(rows + 1):
    for c in range(cols):
        wall_x(c * ROOM, (c + 1) * ROOM, r * ROOM, 0 < r < rows)
for c in range(cols + 1):
    for r in range(rows):
        wall_z(r * ROOM, (r + 1) * ROOM, c * ROOM, 0 < c < cols)
for r in range(rows):
    for c in range(cols):
        x, z = c * ROOM, r * ROOM
        for _ in range(rng.randint(1, 3)):  # crates against the walls
            s = rng.uniform(0.5, 1.0)
            side = rng.randrange(4)
            t = rng.uniform(0.6, ROOM - 0.6 - s)
            px, pz = [(x + t, z + 0.1), (x + t, z + ROOM - 0.1 - s),
                      (x + 0.1, z + t), (x + ROOM - 0.1 - s, z + t)][side]
            box(px, 0, pz, px + s, s, pz + s)
        if rng.random() < 0.5:  # a pillar
            box(x + 2.3, 0, z + 2.3, x + 2.7, HEIGHT, z + 2.7)

pos, idx = box_mesh(boxes)
blob = b"".join(struct.pack("<3f", *p) for p in pos)
ioff = len(blob)
blob += b"".join(struct.pack("<I", i) for i in idx)
lo = [min(p[k] for p in pos) for k in range(3)]
hi = [max(p[k] for p in pos) for k in range(3)]
gltf = {
    "asset": {"version": "2.0", "generator": "ssaoval tests/views/gen_level.py"},
    "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": "level"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "buffers": [{"byteLength": len(blob),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": ioff},
                    {"buffer": 0, "byteOffset": ioff, "byteLength": len(blob) - ioff}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3",
                   "min": lo, "max": hi},
                  {"bufferView": 1, "componentType": 5125, "count": len(idx), "type": "SCALAR"}],
}
with open(out, "w") as f:
    json.dump(gltf, f)
