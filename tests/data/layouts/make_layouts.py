#!/usr/bin/env python3
"""Writes the real-world layout corpus used by tests/test_layouts.cpp (deterministic; run from anywhere).

Each file is a layout that real exporters and scanners write. The reference surface is the bad-input
corpus's 2 x 1 rectangle on a 4 x 2 grid (15 vertices, id = 5 j + i at (0.5 i, 0.5 j), corners 0, 4, 14, 10,
exact quadrilateral module 0.5 for any triangulation), written in the layout; where the layout changes the
surface (a slit, a notch) the test compares with a clean triangle file of the same surface.
"""
import os
import struct
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bad"))
from make_corpus import rect, num, obj_text  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def write(name, data):
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def slit():
    """The rectangle cut along the middle row from the left side to the centre: vertices 5 and 6 (on the slit)
    are stored twice (15, 16); the faces below the slit use the copies. The file's surface is a disk with a slit."""
    V, F = rect()
    V = V + [V[5], V[6]]
    below = {0, 1, 2, 3}  # triangles of cells (0,0) and (1,0)
    F2 = [tuple({5: 15, 6: 16}.get(v, v) if f in below else v for v in t) for f, t in enumerate(F)]
    return V, F2


def notch():
    """A 3 x 3 square grid (16 vertices, id 4 j + i at (i, j)) without its centre cell and its corner cell (0,0):
    the remaining 7 cells form a ring around the hole whose two ends touch at the point (1,1), stored twice
    (vertex 5 for cell (1,0), vertex 16 for cell (0,1)). As stored: a disk. Merging the copies would pinch it."""
    V = [(float(i), float(j), 0.0) for j in range(4) for i in range(4)] + [(1.0, 1.0, 0.0)]
    F = []
    for j in range(3):
        for i in range(3):
            if (i, j) in ((1, 1), (0, 0)):
                continue
            a, b, c, d = 4 * j + i, 4 * j + i + 1, 4 * (j + 1) + i + 1, 4 * (j + 1) + i
            if (i, j) == (0, 1):
                b = 16
            F += [(a, b, c), (a, c, d)]
    return V, F


def two_touching_disks():
    """Two 1 x 1 squares side by side (2 x 2 cells each), the shared side stored twice: two components."""
    V, F = [], []
    for piece in range(2):
        base = len(V)
        V += [(piece + 0.5 * i, 0.5 * j, 0.0) for j in range(3) for i in range(3)]
        for j in range(2):
            for i in range(2):
                a = base + 3 * j + i
                F += [(a, a + 1, a + 4), (a, a + 4, a + 3)]
    return V, F


def stl_ascii(V, F, name="layout"):
    s = "solid %s\r\n" % name
    for t in F:
        s += "facet normal 0 0 1\r\nouter loop\r\n"
        s += "".join("vertex %s %s %s\r\n" % tuple(num(c) for c in V[v]) for v in t)
        s += "endloop\r\nendfacet\r\n"
    return s + "endsolid %s\r\n" % name


def stl_binary(V, F, header=b"solid exported by a CAD program"):
    b = header.ljust(80, b" ") + struct.pack("<I", len(F))
    for t in F:
        b += struct.pack("<3f", 0, 0, 1) + b"".join(struct.pack("<3f", *V[v]) for v in t) + b"\0\0"
    return b


def strips(nx=4, ny=2):
    """One strip per grid row, restarted with -1: (0,j),(0,j+1),(1,j),(1,j+1),..."""
    s = []
    for j in range(ny):
        for i in range(nx + 1):
            s += [j * (nx + 1) + i, (j + 1) * (nx + 1) + i]
        s.append(-1)
    return s[:-1]


def ply_strips(binary):
    V, _ = rect()
    s = strips()
    head = ("ply\nformat %s 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
            "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
            % ("binary_little_endian" if binary else "ascii", len(V))).encode()
    if binary:
        body = b"".join(struct.pack("<3f", *v) for v in V) + struct.pack("<i", len(s))
        body += b"".join(struct.pack("<i", i) for i in s)
    else:
        body = ("".join("%s %s %s\n" % tuple(num(c) for c in v) for v in V) +
                "%d %s\n" % (len(s), " ".join(map(str, s)))).encode()
    return head + body


def ply_scanner():
    """Binary PLY as scanners write it: double coordinates, normals, colours and a confidence per vertex,
    uint list counts and indices, a per-face flags property."""
    V, F = rect()
    head = ("ply\nformat binary_little_endian 1.0\ncomment scanner output\nobj_info made by make_layouts.py\n"
            "element vertex %d\nproperty double x\nproperty double y\nproperty double z\nproperty float nx\n"
            "property float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
            "property float confidence\nelement face %d\nproperty list uint uint vertex_indices\n"
            "property int flags\nend_header\n" % (len(V), len(F))).encode()
    body = b"".join(struct.pack("<3d3f3Bf", *v, 0, 0, 1, 200, 100, 50, 0.9) for v in V)
    body += b"".join(struct.pack("<I3Ii", 3, *t, 7) for t in F)
    return head + body


def obj_textured():
    """CRLF, v/vt/vn on every corner, negative (relative) indices, groups and a material."""
    V, F = rect()
    s = "# exported with texture coordinates\r\nmtllib layout.mtl\r\no rect\r\n"
    s += "".join("v %s %s %s\r\nvt %s %s\r\nvn 0 0 1\r\n" % (num(x), num(y), num(z), num(x / 2), num(y))
                 for x, y, z in V)
    s += "g faces\r\nusemtl skin\r\ns 1\r\n"
    n = len(V)
    s += "".join("f " + " ".join("%d/%d/%d" % (v - n, v - n, v - n) for v in t) + "\r\n" for t in F)
    return s


def quads_sharing_two_edges(triangulated=False):
    """A unit square (0,1,2,3) and a planar dart (2,1,0,4) glued along the path 0-1-2: the fan of the dart from
    its first corner repeats the square's triangle (0,1,2) and runs outside the dart."""
    V = [(1.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, 1.0, 0.0), (-1.0, -0.5, 0.0)]
    if triangulated:  # the triangulation without defects: the square's shorter diagonal, the dart's inner one
        return V, [(0, 1, 2), (0, 2, 3), (1, 0, 4), (2, 1, 4)]
    return V, [(0, 1, 2, 3), (2, 1, 0, 4)]


def main():
    write("slit.obj", obj_text(*slit()))
    write("notch.obj", obj_text(*notch()))
    write("two_touching_disks.obj", obj_text(*two_touching_disks()))
    write("two_touching_disks.stl", stl_ascii(*two_touching_disks()))
    write("quads_sharing_two_edges.obj", obj_text(*quads_sharing_two_edges()))
    write("quads_sharing_two_edges_triangles.obj", obj_text(*quads_sharing_two_edges(True)))
    write("tristrips_ascii.ply", ply_strips(False))
    write("tristrips_binary.ply", ply_strips(True))
    write("scanner_binary.ply", ply_scanner())
    write("textured_crlf.obj", obj_textured())
    write("solid_header_binary.stl", stl_binary(*rect()))
    V, F = rect()
    write("noff_one_line.off", "nOFF 3 %d %d 0\n" % (len(V), len(F)) +
          "".join("%s %s %s\n" % tuple(num(c) for c in v) for v in V) +
          "".join("3 %d %d %d\n" % t for t in F))
    for e in (-150, 150):
        write("rect_1e%d.obj" % e, obj_text([tuple(c * 10.0 ** e for c in v) for v in V], F))


if __name__ == "__main__":
    main()
