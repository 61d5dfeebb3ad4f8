"""Closed boxes as one triangle mesh, each face outward: what the test
scenes of this folder are built from (gen_level.py, gen_animated.py)."""


def box_mesh(boxes):
    """boxes: [((x0, y0, z0), (x1, y1, z1)), ...] -> positions, indices."""
    pos, idx = [], []
    for a, b in boxes:
        for axis in range(3):
            for side in (0, 1):
                u, v = (axis + 1) % 3, (axis + 2) % 3
                corners = []
                for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    p = [0.0] * 3
                    p[axis] = (a, b)[side][axis]
                    p[u] = (a, b)[du][u]
                    p[v] = (a, b)[dv][v]
                    corners.append(p)
                base = len(pos)
                pos += corners
                # (u, v) order faces +axis; flipped for the min side.
                quad = [0, 1, 2, 0, 2, 3] if side else [0, 2, 1, 0, 3, 2]
                idx += [base + q for q in quad]
    return pos, idx
