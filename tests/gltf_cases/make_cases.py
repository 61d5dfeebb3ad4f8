#!/usr/bin/env python3
"""Writes the project's own small glTF cases (valid and broken) beside this
script, each self-contained (buffers as data URIs). tests/validator.sh runs
the loader and the Khronos validator over them and the assimp-testmodels
corpus; scenes/README.md lists where the two disagree, and why.
Deterministic: the same bytes on every run (the committed files)."""
import base64, json, os, struct, zlib

here = os.path.dirname(os.path.abspath(__file__))


def data_uri(b, mime="application/octet-stream"):
    return "data:%s;base64,%s" % (mime, base64.b64encode(b).decode())


def png_rgba(w, h, px):
    """An RGBA PNG of w x h; px: bytes, 4 per pixel, rows top first."""
    raw = b"".join(b"\0" + px[y * w * 4:(y + 1) * w * 4] for y in range(h))
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def quad(positions=None, uv=False, mode=None):
    """A unit quad in y = 0: POSITION (+ TEXCOORD_0), 16-bit indices."""
    pos = positions or [(-1, 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1)]
    idx = [0, 2, 1, 0, 3, 2]
    pb = b"".join(struct.pack("<3f", *p) for p in pos)
    ib = struct.pack("<6H", *idx)
    tb = b"".join(struct.pack("<2f", *t) for t in [(0, 0), (1, 0), (1, 1), (0, 1)]) if uv else b""
    buf = pb + ib + tb
    finite = [p for p in pos if all(c == c and abs(c) != float("inf") for c in p)]
    lo = [min(p[k] for p in finite) for k in range(3)] if finite else [0, 0, 0]
    hi = [max(p[k] for p in finite) for k in range(3)] if finite else [0, 0, 0]
    doc = {
        "asset": {"version": "2.0", "generator": "ssaoval tests/gltf_cases/make_cases.py"},
        "buffers": [{"byteLength": len(buf), "uri": data_uri(buf)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(pb), "target": 34962},
                        {"buffer": 0, "byteOffset": len(pb), "byteLength": len(ib), "target": 34963}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                       "min": lo, "max": hi},
                      {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }
    if mode is not None:
        doc["meshes"][0]["primitives"][0]["mode"] = mode
    if uv:
        doc["bufferViews"].append({"buffer": 0, "byteOffset": len(pb) + len(ib),
                                   "byteLength": len(tb), "target": 34962})
        doc["accessors"].append({"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"})
        doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 2
    return doc


def masked(doc, texcoord_attr=True):
    checker = bytes(sum(([200, 200, 200, 255 if (x + y) % 2 == 0 else 0]
                         for y in range(4) for x in range(4)), []))
    doc["images"] = [{"uri": data_uri(png_rgba(4, 4, checker), "image/png")}]
    doc["samplers"] = [{"magFilter": 9728, "minFilter": 9728}]
    doc["textures"] = [{"source": 0, "sampler": 0}]
    doc["materials"] = [{"alphaMode": "MASK", "alphaCutoff": 0.5,
                         "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    doc["meshes"][0]["primitives"][0]["material"] = 0
    if not texcoord_attr:
        del doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"]
    return doc


cases = {}
cases["quad"] = quad()
cases["masked_checker"] = masked(quad(uv=True))
cases["masked_no_texcoord"] = masked(quad(uv=True), texcoord_attr=False)
d = masked(quad(uv=True))
d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] = {
    "KHR_texture_transform": {"scale": [2, 2]}}
d["extensionsUsed"] = ["KHR_texture_transform"]
cases["masked_texture_transform"] = d
cases["nan_position"] = quad(positions=[(float("nan"), 0, -1), (1, 0, -1), (1, 0, 1), (-1, 0, 1)])
d = quad()
d["bufferViews"][0]["byteLength"] += 64
cases["buffer_view_too_long"] = d
d = quad()
d["accessors"][1]["count"] = 60
cases["indices_past_view"] = d
d = quad()
d["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]
cases["node_cycle"] = d
cases["points_only"] = quad(mode=0)
d = quad()
d["meshes"][0]["name"] = 5
cases["name_not_string"] = d
d = quad()
d["meshes"][0]["primitives"][0]["extensions"] = {
    "KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}}
d["extensionsUsed"] = d["extensionsRequired"] = ["KHR_draco_mesh_compression"]
cases["draco_not_a_stream"] = d
d = quad()
d["cameras"] = [{"type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}}]
d["nodes"].append({"camera": 0, "translation": [0, 5, 0]})
d["scenes"][0]["nodes"].append(1)
cases["orthographic_camera"] = d

for name, doc in sorted(cases.items()):
    text = json.dumps(doc, indent=1, sort_keys=True, allow_nan=True) + "\n"
    with open(os.path.join(here, name + ".gltf"), "w") as f:
        f.write(text)
