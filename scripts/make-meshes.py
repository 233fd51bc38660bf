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
import struct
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


# ---------------------------------------------------------------------------------------------
# Imported-surface assets (issue "Real imported surfaces"): a CAD-like part, a grooved plate, a
# bumpy surface and a two-material plate.

def binary_stl(vertices, triangles, name):
    out = bytearray((name.encode("ascii") + b" " * 80)[:80])
    out += struct.pack("<I", len(triangles))
    for t in triangles:
        out += struct.pack("<3f", *unit_normal(vertices, t))
        for i in t:
            out += struct.pack("<3f", *vertices[i])
        out += b"\0\0"
    return bytes(out)


def binary_ply(vertices, triangles, header):
    """Big-endian: Debian's assimp 5.2.5 skips whitespace bytes after end_header, so a binary
    body that starts with 0x0a (-0.02f little-endian does) is read one byte off. The check
    below makes sure the body does not start with one."""
    lines = ["ply", "format binary_big_endian 1.0"]
    lines += ["comment " + h for h in header]
    lines += ["element vertex %d" % len(vertices),
              "property float x", "property float y", "property float z",
              "element face %d" % len(triangles),
              "property list uchar int vertex_indices",
              "end_header"]
    out = bytearray(("\n".join(lines) + "\n").encode("ascii"))
    body = len(out)
    for v in vertices:
        out += struct.pack(">3f", *v)
    for t in triangles:
        out += struct.pack(">B3i", 3, *t)
    assert out[body] not in b" \t\r\n\v\f", "binary PLY body starts with a whitespace byte"
    return bytes(out)


def closed_check(triangles):
    """Every directed edge once, and its reverse once: a closed, consistently wound shell."""
    directed = {}
    for t in triangles:
        for k in range(3):
            e = (t[k], t[(k + 1) % 3])
            assert e not in directed, "edge %r twice in one direction" % (e,)
            directed[e] = True
    for (a, b) in directed:
        assert (b, a) in directed, "open edge %r" % ((a, b),)


def signed_volume(vertices, triangles):
    vol = 0.0
    for t in triangles:
        a, b, c = (vertices[i] for i in t)
        vol += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0
    return vol


def panel_profile():
    """Top line of the CAD part's cross-section in the xz plane (mm): a 10 mm flat at z = 18,
    a fillet of radius 8 into a 30 degree slope 28 mm long, a fillet of radius 8 back to a
    6 mm level lip. Returns points (x, z) and the unit upward normals there."""
    pts, normals = [], []
    x, z, heading = -30.0, 18.0, 0.0  # heading: angle of the tangent below +x (rad)

    def emit():
        pts.append((x, z))
        normals.append((math.sin(heading), math.cos(heading)))

    def straight(length, step=1.0):
        nonlocal x, z
        n = max(1, int(round(length / step)))
        for _ in range(n):
            x += length / n * math.cos(heading)
            z -= length / n * math.sin(heading)
            emit()

    def arc(radius, turn, step_deg=3.0):
        """turn > 0 bends downwards (a convex edge), < 0 upwards (a concave fillet)."""
        nonlocal x, z, heading
        n = max(1, int(round(abs(math.degrees(turn)) / step_deg)))
        # Centre below the line (s = 1) for a downward bend, above it (s = -1) for an upward
        # one; the point of heading h is centre + s R (sin h, cos h).
        s = 1.0 if turn > 0 else -1.0
        cx = x - s * radius * math.sin(heading)
        cz = z - s * radius * math.cos(heading)
        for k in range(1, n + 1):
            h = heading + turn * k / n
            pts.append((cx + s * radius * math.sin(h), cz + s * radius * math.cos(h)))
            normals.append((math.sin(h), math.cos(h)))
        heading += turn
        x, z = pts[-1]

    emit()
    straight(10.0)
    arc(8.0, math.radians(30.0))
    straight(28.0)
    arc(8.0, -math.radians(30.0))
    straight(6.0)
    return pts, normals


def cad_part():
    """A 30 mm wide, 2 mm thick curved panel (mm, z up): the profile above extruded along y,
    with its underside offset 2 mm along the normals; a closed solid."""
    top, normals = panel_profile()
    thickness, width, cells_y = 2.0, 30.0, 12
    bottom = [(p[0] - thickness * n[0], p[1] - thickness * n[1]) for p, n in zip(top, normals)]
    m = len(top)
    vertices = []
    for j in range(cells_y + 1):
        y = width * (j / cells_y - 0.5)
        for (px, pz) in top:
            vertices.append((px, y, pz))
        for (px, pz) in bottom:
            vertices.append((px, y, pz))

    def T(i, j):
        return j * 2 * m + i

    def B(i, j):
        return j * 2 * m + m + i

    tris = []
    for j in range(cells_y):
        for i in range(m - 1):
            # Top: seen from above, +x then +y is counter-clockwise.
            tris.append((T(i, j), T(i + 1, j), T(i + 1, j + 1)))
            tris.append((T(i, j), T(i + 1, j + 1), T(i, j + 1)))
            tris.append((B(i, j), B(i + 1, j + 1), B(i + 1, j)))
            tris.append((B(i, j), B(i, j + 1), B(i + 1, j + 1)))
        # The two ends of the profile (x = first and last point).
        tris.append((T(0, j), T(0, j + 1), B(0, j + 1)))
        tris.append((T(0, j), B(0, j + 1), B(0, j)))
        last = m - 1
        tris.append((T(last, j), B(last, j + 1), T(last, j + 1)))
        tris.append((T(last, j), B(last, j), B(last, j + 1)))
    # Side caps at y = -width/2 (j = 0, facing -y) and +width/2 (facing +y): strips between
    # the top and bottom lines.
    for i in range(m - 1):
        tris.append((T(i, 0), B(i, 0), B(i + 1, 0)))
        tris.append((T(i, 0), B(i + 1, 0), T(i + 1, 0)))
        tris.append((T(i, cells_y), B(i + 1, cells_y), B(i, cells_y)))
        tris.append((T(i, cells_y), T(i + 1, cells_y), B(i + 1, cells_y)))
    closed_check(tris)
    assert signed_volume(vertices, tris) > 0, "inside out"
    for t in tris:
        unit_normal(vertices, t)  # no degenerate triangle
    return vertices, tris


def grooved_plate(length, width, grooves, cells_y, step=1.0):
    """A level sheet on [-length/2, length/2] x [-width/2, width/2] at z = 0 (mm) with straight
    grooves along y: `grooves` is a list of (x centre, width, depth). Vertical groove walls.
    The profile in x is extruded along y; triangles face up."""
    profile = [(-length / 2, 0.0)]
    x = -length / 2
    for (xc, w, d) in sorted(grooves):
        a, b = xc - w / 2, xc + w / 2
        n = max(1, int(math.ceil((a - x) / step)))
        for k in range(1, n + 1):
            profile.append((x + (a - x) * k / n, 0.0))
        profile += [(a, -d), (b, -d), (b, 0.0)]
        x = b
    n = max(1, int(math.ceil((length / 2 - x) / step)))
    for k in range(1, n + 1):
        profile.append((x + (length / 2 - x) * k / n, 0.0))
    m = len(profile)
    vertices = []
    for j in range(cells_y + 1):
        y = width * (j / cells_y - 0.5)
        for (px, pz) in profile:
            vertices.append((px, y, pz))
    tris = []
    for j in range(cells_y):
        for i in range(m - 1):
            a, b = j * m + i, j * m + i + 1
            c, d = (j + 1) * m + i + 1, (j + 1) * m + i
            # Counter-clockwise seen from the fluid side (above, or from inside the groove
            # for the walls): (a, b, c) with b after a along the profile and c across in +y.
            tris.append((a, b, c))
            tris.append((a, c, d))
    return vertices, tris


def bumpy(size, cells, bumps):
    """A square sheet of side `size` (m) centred at the origin: z = sum of Gaussian bumps
    (x0, y0, height, radius). Triangles face up."""
    vertices = []
    for j in range(cells + 1):
        for i in range(cells + 1):
            x = size * (i / cells - 0.5)
            y = size * (j / cells - 0.5)
            z = sum(h * math.exp(-((x - x0) ** 2 + (y - y0) ** 2) / (r * r)) for (x0, y0, h, r) in bumps)
            vertices.append((x, y, z))
    tris = []
    n = cells + 1
    for j in range(cells):
        for i in range(cells):
            a = j * n + i
            tris.append((a, a + 1, a + n + 1))
            tris.append((a, a + n + 1, a + n))
    for t in tris:
        assert unit_normal(vertices, t)[2] > 0
    return vertices, tris


def two_material_obj(length, width, cells_x, cells_y, header):
    """A level plate in metres, the half x < 0 in material "steel" (object steel_half), the half
    x > 0 in "ptfe" (object ptfe_half), sharing one vertex list."""
    v, t, _ = grid_plate(length, width, cells_x, cells_y, 0.0)
    lines = ["# " + h for h in header]
    lines.append("mtllib two_materials.mtl")
    lines += ["v %s %s %s" % tuple(fmt(c) for c in p) for p in v]
    halves = {"steel": [], "ptfe": []}
    for tri in t:
        cx = sum(v[i][0] for i in tri) / 3.0
        halves["steel" if cx < 0 else "ptfe"].append(tri)
    for name in ("steel", "ptfe"):
        lines.append("o %s_half" % name)
        lines.append("usemtl %s" % name)
        lines += ["f %d %d %d" % (a + 1, b + 1, c + 1) for (a, b, c) in halves[name]]
    return "\n".join(lines) + "\n", len(halves["steel"]), len(halves["ptfe"])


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

    # The CAD-like part: a curved, filleted panel in mm, z up, binary STL.
    v, t = cad_part()
    files["cad_part.stl"] = binary_stl(v, t, "cad_part: curved panel with fillets, mm, z up, CC0")

    # The grooved plate, mm: scratches narrower than a particle (0.3 mm) and wider grooves.
    grooves = [(-9.0, 0.10, 0.05), (-6.0, 0.20, 0.10), (-3.0, 0.25, 0.10),
               (0.0, 0.60, 0.30), (3.0, 1.00, 0.30), (6.0, 0.15, 0.05), (9.0, 0.60, 0.30)]
    v, t = grooved_plate(30.0, 20.0, grooves, 10)
    files["grooved_plate.obj"] = obj_text(v, t, [
        "grooved_plate.obj: written by scripts/make-meshes.py, CC0 (public domain).",
        "A level 30 mm x 20 mm sheet at z = 0 in millimetres with straight grooves along y",
        "(x centre, width, depth in mm): " + ", ".join("(%g, %g, %g)" % g for g in grooves) + ".",
        "Triangles are counter-clockwise seen from the fluid side (above).",
    ]).replace("o tilted_plate", "o grooved_plate")

    # A bumpy surface in metres, binary PLY.
    bumps = [(-0.008, -0.004, 0.0015, 0.004), (0.006, 0.005, 0.002, 0.005),
             (0.004, -0.008, -0.001, 0.003), (-0.004, 0.009, 0.001, 0.003)]
    v, t = bumpy(0.04, 60, bumps)
    files["bumpy.ply"] = binary_ply(v, t, [
        "bumpy.ply: written by scripts/make-meshes.py, CC0 (public domain).",
        "A 40 mm square sheet in metres, z = sum of Gaussian bumps and one dip, 60 x 60 quads.",
    ])

    # The two-material plate, metres: OBJ with its .mtl.
    text, steel, ptfe = two_material_obj(0.04, 0.02, 8, 4, [
        "two_materials.obj: written by scripts/make-meshes.py, CC0 (public domain).",
        "A level 40 mm x 20 mm plate at z = 0 in metres: x < 0 is object steel_half in",
        "material steel, x > 0 is object ptfe_half in material ptfe (two_materials.mtl).",
    ])
    assert steel == ptfe == 32
    files["two_materials.obj"] = text
    files["two_materials.mtl"] = ("# two_materials.mtl: written by scripts/make-meshes.py, CC0.\n"
                                  "newmtl steel\nKd 0.6 0.6 0.65\n\nnewmtl ptfe\nKd 0.95 0.95 0.95\n")
    return files


def main(argv):
    check = "--check" in argv[1:]
    files = build()
    os.makedirs(MESHES, exist_ok=True)
    stale = []
    for name in sorted(files):
        path = os.path.join(MESHES, name)
        data = files[name]
        data = data.encode("utf-8") if isinstance(data, str) else data
        if check:
            try:
                with open(path, "rb") as f:
                    if f.read() != data:
                        stale.append(name)
            except OSError:
                stale.append(name)
            continue
        with open(path, "wb") as f:
            f.write(data)
        print("wrote %s" % os.path.relpath(path))
    if stale:
        print("out of date (rerun scripts/make-meshes.py): " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
