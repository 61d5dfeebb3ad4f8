#!/usr/bin/env python3
"""Wraps a .glb's scene in a node scaled by SX SY SZ: the same object at
another size or aspect, for the view finder's tests.

    rescale.py IN.glb OUT.glb SX SY SZ
"""
import json, struct, sys
src, dst, sx, sy, sz = sys.argv[1], sys.argv[2], *map(float, sys.argv[3:6])
b = open(src, 'rb').read()
magic, ver, length = struct.unpack('<4sII', b[:12])
jl, jt = struct.unpack('<II', b[12:20]); js = json.loads(b[20:20+jl])
rest = b[20+jl:]
for n in js['nodes']:
    n.pop('matrix', None)
root = js['scenes'][js.get('scene', 0)]['nodes']
js['nodes'].append({'children': root, 'scale': [sx, sy, sz]})
js['scenes'][js.get('scene', 0)]['nodes'] = [len(js['nodes']) - 1]
j = json.dumps(js).encode(); j += b' ' * ((4 - len(j) % 4) % 4)
out = struct.pack('<4sII', b'glTF', 2, 12 + 8 + len(j) + len(rest)) + struct.pack('<II', len(j), 0x4E4F534A) + j + rest
open(dst, 'wb').write(out)
