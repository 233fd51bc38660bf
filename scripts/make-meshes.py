#!/usr/bin/env python3
"""Writes the small committed test meshes in meshes/ (see meshes/README.md).

    python3 scripts/make-meshes.py            # rewrites meshes/*.obj, *.stl, *.ply
    python3 scripts/make-meshes.py --check    # exit 1 if a committed file differs

Standard library only, and the output is deterministic (fixed formatting, no dates), so
rerunning it gives byte-identical files and CI never needs python.

Every triangle is wound counter-clockwise seen from the side a drop sits on: its right-hand
normal (b - a) x (c - a) points up / out of the solid, which is the front side (positive
signed distance) of collision::TriangleMesh. The script checks this before writing.
"""

import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
MESHES = os.path.normpath(os.path.join(HERE, "..", "meshes"))


def fmt(x):
    """Fixed 9 decimals, no negative zero: the same text on every platform."""
    s = "%.9f" % x
    if s.lstrip("-").strip("0.") == "":
        s = "0.000000000"
    return s


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def unit_normal(v, t):
    n = cross(sub(v[t[1]], v[t[0]]), sub(v[t[2]], v[t[0]]))
    length = math.sqrt(n[0] ** 2 + n[1] ** 2 + n[2] ** 2)
    assert length > 0, "degenerate triangle %r" % (t,)
    return (n[0] / length, n[1] / length, n[2] / length)


def grid_plate(length, width, cells_x, cells_y, slope_deg):
    """The plate of collision::make_slope_plate: centred at the origin, `length` along x and
    `width` along y before tilting, then rotated about +y by slope_deg so it descends towards
    +x; the front normal is (sin a, 0, cos a)."""
    a = math.radians(slope_deg)
    ca, sa = math.cos(a), math.sin(a)
    vertices = []
    for j in range(cells_y + 1):
        for i in range(cells_x + 1):
            x = length * (i / cells_x - 0.5)
            y = width * (j / cells_y - 0.5)
            # Rotation about +y: (x, y, 0) -> (x cos a, y, -x sin a).
            vertices.append((x * ca, y, -x * sa))

    def index(i, j):
        return j * (cells_x + 1) + i

    triangles = []
    for j in range(cells_y):
        for i in range(cells_x):
            # Counter-clockwise seen from +z before tilting (the front side), as in C++.
            triangles.append((index(i, j), index(i + 1, j), index(i + 1, j + 1)))
            triangles.append((index(i, j), index(i + 1, j + 1), index(i, j + 1)))
    return vertices, triangles, (sa, 0.0, ca)


def bowl(rim_radius, curvature_radius, rings, sectors):
    """A shallow spherical dish opening up: the inside of a sphere of `curvature_radius`
    whose lowest point is the origin, cut at `rim_radius` from the axis. Polar grid: one
    centre vertex and `rings` rings of `sectors` vertices."""
    vertices = [(0.0, 0.0, 0.0)]
    for r in range(1, rings + 1):
        rho = rim_radius * r / rings
        z = curvature_radius - math.sqrt(curvature_radius ** 2 - rho ** 2)
        for k in range(sectors):
            phi = 2.0 * math.pi * k / sectors
            vertices.append((rho * math.cos(phi), rho * math.sin(phi), z))

    def index(r, k):  # r = 1..rings
        return 1 + (r - 1) * sectors + (k % sectors)

    triangles = []
    for k in range(sectors):
        # Radially out, then anticlockwise about +z: counter-clockwise seen from above.
        triangles.append((0, index(1, k), index(1, k + 1)))
    for r in range(1, rings):
        for k in range(sectors):
            triangles.append((index(r, k), index(r + 1, k), index(r + 1, k + 1)))
            triangles.append((index(r, k), index(r + 1, k + 1), index(r, k + 1)))
    return vertices, triangles


def check_plate(vertices, triangles, normal):
    for t in triangles:
        n = unit_normal(vertices, t)
        assert all(abs(n[i] - normal[i]) < 1e-12 for i in range(3)), (t, n, normal)


def check_bowl(vertices, triangles, curvature_radius):
    # Inside of a sphere centred at (0, 0, R): the front normal points towards that centre.
    centre = (0.0, 0.0, curvature_radius)
    for t in triangles:
        n = unit_normal(vertices, t)
        mid = tuple(sum(vertices[i][c] for i in t) / 3.0 for c in range(3))
        to_centre = sub(centre, mid)
        assert n[2] > 0 and sum(n[i] * to_centre[i] for i in range(3)) > 0, (t, n)


def obj_text(vertices, triangles, header):
    lines = ["# " + h for h in header]
    lines.append("o tilted_plate")
    lines += ["v %s %s %s" % tuple(fmt(c) for c in v) for v in vertices]
    lines += ["f %d %d %d" % (t[0] + 1, t[1] + 1, t[2] + 1) for t in triangles]
    return "\n".join(lines) + "\n"


def stl_text(vertices, triangles, name):
    lines = ["solid " + name]
    for t in triangles:
        n = unit_normal(vertices, t)
        lines.append("  facet normal %s %s %s" % tuple(fmt(c) for c in n))
        lines.append("    outer loop")
        for i in t:
            lines.append("      vertex %s %s %s" % tuple(fmt(c) for c in vertices[i]))
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append("endsolid " + name)
    return "\n".join(lines) + "\n"


def ply_text(vertices, triangles, header):
    lines = ["ply", "format ascii 1.0"]
    lines += ["comment " + h for h in header]
    lines += ["element vertex %d" % len(vertices),
              "property float x", "property float y", "property float z",
              "element face %d" % len(triangles),
              "property list uchar int vertex_indices",
              "end_header"]
    lines += ["%s %s %s" % tuple(fmt(c) for c in v) for v in vertices]
    lines += ["3 %d %d %d" % t for t in triangles]
    return "\n".join(lines) + "\n"


def build():
    files = {}

    # 60 mm x 30 mm plate, 6 x 3 quads of 10 mm, tilted 20 degrees, in metres.
    v, t, n = grid_plate(0.060, 0.030, 6, 3, 20.0)
    check_plate(v, t, n)
    files["tilted_plate.obj"] = obj_text(v, t, [
        "tilted_plate.obj: written by scripts/make-meshes.py, CC0 (public domain).",
        "A 60 mm x 30 mm plate (6 x 3 quads, 36 triangles) in metres, centred at the origin,",
        "tilted 20 deg about y so it descends towards +x; normal (sin 20, 0, cos 20).",
        "Triangles are counter-clockwise seen from the upper (front) side.",
    ])

    # 40 mm square level plate, 4 x 4 quads of 10 mm, in millimetres (scene: scale 0.001).
    v, t, n = grid_plate(40.0, 40.0, 4, 4, 0.0)
    check_plate(v, t, n)
    files["level_plate.stl"] = stl_text(v, t, "level_plate")

    # Dish of 20 mm rim radius cut from a sphere of 40 mm radius (5.36 mm deep), in metres:
    # 8 rings x 24 sectors = 360 triangles.
    rim, curvature = 0.020, 0.040
    v, t = bowl(rim, curvature, 8, 24)
    check_bowl(v, t, curvature)
    files["bowl.ply"] = ply_text(v, t, [
        "bowl.ply: written by scripts/make-meshes.py, CC0 (public domain).",
        "A shallow dish opening up, in metres: the inside of a sphere of radius 0.04 m,",
        "lowest point at the origin, rim radius 0.02 m (depth 0.00536 m).",
        "Triangles are counter-clockwise seen from above (inside the dish).",
    ])
    return files


def main(argv):
    check = "--check" in argv[1:]
    files = build()
    os.makedirs(MESHES, exist_ok=True)
    stale = []
    for name in sorted(files):
        path = os.path.join(MESHES, name)
        if check:
            try:
                with open(path, "r", newline="") as f:
                    if f.read() != files[name]:
                        stale.append(name)
            except OSError:
                stale.append(name)
            continue
        with open(path, "w", newline="\n") as f:
            f.write(files[name])
        print("wrote %s" % os.path.relpath(path))
    if stale:
        print("out of date (rerun scripts/make-meshes.py): " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
