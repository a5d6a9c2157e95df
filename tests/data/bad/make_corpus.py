#!/usr/bin/env python3
"""Writes the bad-input corpus used by tests/test_bad_input.cpp (run from anywhere; deterministic).

Every file is tiny. The reference surface is a 2 x 1 rectangle on a 4 x 2 grid (15 vertices, 16 triangles):
vertex id = j * 5 + i at (0.5 i, 0.5 j), corners 0, 4, 14, 10, exact quadrilateral module h / w = 0.5.
The committed files are the source of truth; this script documents how they were made.
"""
import math
import os
import random
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def rect(w=2.0, h=1.0, nx=4, ny=2):
    """Same layout as conformod's rectangleMesh: ids row by row, alternating diagonals."""
    V = [(w * i / nx, h * j / ny, 0.0) for j in range(ny + 1) for i in range(nx + 1)]
    F = []
    vid = lambda i, j: j * (nx + 1) + i
    for j in range(ny):
        for i in range(nx):
            v00, v10, v01, v11 = vid(i, j), vid(i + 1, j), vid(i, j + 1), vid(i + 1, j + 1)
            if (i + j) % 2 == 0:
                F += [(v00, v10, v11), (v00, v11, v01)]
            else:
                F += [(v00, v10, v01), (v10, v11, v01)]
    return V, F


def num(x):
    return repr(float(x)) if isinstance(x, float) else str(x)


def obj_text(V, F, header="", one_based=True):
    s = header
    s += "".join("v %s %s %s\n" % tuple(num(c) for c in v) for v in V)
    s += "".join("f " + " ".join(str(i + 1 if one_based else i) for i in f) + "\n" for f in F)
    return s


def off_text(V, F):
    s = "OFF\n%d %d 0\n" % (len(V), len(F))
    s += "".join("%s %s %s\n" % tuple(num(c) for c in v) for v in V)
    s += "".join("%d %s\n" % (len(f), " ".join(map(str, f))) for f in F)
    return s


def ply_header(fmt, nv, nf, coord="float", list_count="uchar", list_index="int"):
    return ("ply\nformat %s 1.0\ncomment conformod bad-input corpus\nelement vertex %d\n"
            "property %s x\nproperty %s y\nproperty %s z\nelement face %d\n"
            "property list %s %s vertex_indices\nend_header\n"
            % (fmt, nv, coord, coord, coord, nf, list_count, list_index)).encode()


def ply_ascii(V, F):
    s = ply_header("ascii", len(V), len(F)).decode()
    s += "".join("%s %s %s\n" % tuple(num(c) for c in v) for v in V)
    s += "".join("%d %s\n" % (len(f), " ".join(map(str, f))) for f in F)
    return s.encode()


def ply_binary(V, F, big_endian=False, coord="double"):
    e = ">" if big_endian else "<"
    c = "d" if coord == "double" else "f"
    out = bytearray(ply_header("binary_big_endian" if big_endian else "binary_little_endian", len(V), len(F), coord))
    for v in V:
        out += struct.pack(e + c * 3, *v)
    for f in F:
        out += struct.pack(e + "B" + "i" * len(f), len(f), *f)
    return bytes(out)


def stl_triangles(V, F):
    return [tuple(V[i] for i in f) for f in F]


def stl_ascii(tris, name="rect"):
    s = "solid %s\n" % name
    for t in tris:
        s += "  facet normal 0 0 1\n    outer loop\n"
        s += "".join("      vertex %s %s %s\n" % tuple(num(c) for c in p) for p in t)
        s += "    endloop\n  endfacet\n"
    return s + "endsolid %s\n" % name


def stl_binary(tris, header=b"conformod bad-input corpus", count=None):
    out = bytearray(header.ljust(80, b" ")[:80])
    out += struct.pack("<I", len(tris) if count is None else count)
    for t in tris:
        out += struct.pack("<3f", 0, 0, 1)
        for p in t:
            out += struct.pack("<3f", *p)
        out += b"\0\0"
    return bytes(out)


def welded_ids(tris):
    """STL vertex ids: exact-coordinate welding in order of first appearance."""
    ids = {}
    for t in tris:
        for p in t:
            ids.setdefault(p, len(ids))
    return ids


def write(name, data):
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(os.path.join(HERE, name), mode, newline="" if mode == "w" else None) as f:
        f.write(data)


def main():
    V, F = rect()
    tris = stl_triangles(V, F)

    # --- valid references in every format (module 0.5 with corners 0,4,14,10) ---
    write("rect.obj", obj_text(V, F, "# 2 x 1 rectangle, corners 0 4 14 10, module 0.5\n"))
    write("rect.off", off_text(V, F))
    write("rect_ascii.ply", ply_ascii(V, F))
    write("rect_binary_le.ply", ply_binary(V, F))
    write("rect_binary_be.ply", ply_binary(V, F, big_endian=True, coord="float"))
    write("rect_ascii.stl", stl_ascii(tris))
    write("rect_binary.stl", stl_binary(tris))
    # A binary STL whose header starts with "solid" (common in the wild) must still read as binary.
    write("rect_binary_solid_header.stl", stl_binary(tris, header=b"solid exported by some CAD tool"))
    w = welded_ids(tris)
    print("rect STL welded corner ids:", [w[V[i]] for i in (0, 4, 14, 10)])
    Vs, Fs = rect(1.0, 1.0, 2, 2)
    ts = stl_triangles(Vs, Fs)
    write("square_binary.stl", stl_binary(ts))
    ws = welded_ids(ts)
    print("square STL welded corner ids:", [ws[Vs[i]] for i in (0, 2, 8, 6)])

    # Real-world variants: binary OFF, COFF with colours and comments, PLY with extra properties and elements.
    out = bytearray(b"OFF BINARY\n")
    out += struct.pack(">3i", len(V), len(F), 0)
    for v in V:
        out += struct.pack(">3f", *v)
    for f in F:
        out += struct.pack(">4i", 3, *f) + struct.pack(">i", 0)
    write("rect_binary.off", bytes(out))
    s = "COFF # with colours\n# a comment line\n\n%d %d 0\n" % (len(V), len(F))
    s += "".join("%s %s %s 255 0 0 255\n" % tuple(num(c) for c in v) for v in V)
    s += "".join("3 %d %d %d 0.5 0.5 0.5\n" % f for f in F)
    write("rect_colours.off", s)
    out = bytearray(("ply\r\nformat binary_little_endian 1.0\r\nobj_info exported\r\nelement vertex %d\r\n"
                     "property float nx\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\n"
                     "property uchar red\r\nproperty list uchar float junk\r\nelement face %d\r\n"
                     "property uchar flags\r\nproperty list uint8 uint32 vertex_index\r\n"
                     "property list uchar float texcoord\r\nelement edge 1\r\nproperty int vertex1\r\n"
                     "property int vertex2\r\nend_header\r\n" % (len(V), len(F))).encode())
    for v in V:
        out += struct.pack("<f3dBBff", 0.0, *v, 255, 2, 1.5, 2.5)
    for f in F:
        out += struct.pack("<BB3IB", 7, 3, *f, 0)
    out += struct.pack("<2i", 0, 1)
    write("rect_extra_properties.ply", bytes(out))

    # --- safe repairs ---
    # Unreferenced vertices: two unused points first, so every input id is shifted by 2 (corners 2,6,16,12).
    write("unreferenced_vertices.obj",
          obj_text([(9.0, 9.0, 9.0), (-9.0, 0.0, 0.0)] + V, [tuple(i + 2 for i in f) for f in F],
                   "# ids 0 and 1 are unused; rectangle corners are 2 6 16 12\n"))
    # Exact duplicates: vertex 15 duplicates corner 14 and vertex 16 duplicates interior vertex 7;
    # faces use the copies in places.
    Fd = [tuple(15 if (i == 14 and k % 2 == 0) else 16 if (i == 7 and k % 3 == 0) else i for i in f)
          for k, f in enumerate(F)]
    write("duplicate_vertices.obj",
          obj_text(V + [V[14], V[7]], Fd, "# vertex 15 = vertex 14 (a corner), vertex 16 = vertex 7\n"))
    # Inconsistent orientation: faces 3 and 10 listed clockwise.
    Ff = [(f[0], f[2], f[1]) if k in (3, 10) else f for k, f in enumerate(F)]
    write("flipped_faces.obj", obj_text(V, Ff, "# faces 3 and 10 are flipped\n"))
    # Whole surface clockwise (every face flipped): nothing to repair, orientation is a convention.
    # Quads: each grid cell as one quad.
    Q = [(j * 5 + i, j * 5 + i + 1, (j + 1) * 5 + i + 1, (j + 1) * 5 + i) for j in range(2) for i in range(4)]
    write("quads.obj", obj_text(V, Q, "# the rectangle as 8 quads\n"))
    write("quads.off", off_text(V, Q))
    # Relative (negative) indices, legal OBJ: each face refers back from the vertices read so far.
    s = "# relative indices: -1 is the last vertex read\n"
    s += "".join("v %s %s %s\n" % tuple(num(c) for c in v) for v in V)
    s += "".join("f " + " ".join(str(i - len(V)) for i in f) + "\n" for f in F)
    write("negative_indices.obj", s)
    # Texture/normal references, tabs, CRLF line ends, comments, groups: ordinary real-world OBJ.
    s = "# exported\r\nmtllib none.mtl\r\no rect\r\n"
    s += "".join("v\t%s\t%s\t%s\r\n" % tuple(num(c) for c in v) for v in V)
    s += "".join("vt %s %s\r\n" % (num(v[0] / 2), num(v[1])) for v in V)
    s += "vn 0 0 1\r\ng all\r\ns off\r\nusemtl none\r\n"
    s += "".join("f " + " ".join("%d/%d/1" % (i + 1, i + 1) for i in f) + "\r\n" for f in F)
    write("slashes_tabs_crlf.obj", s)

    # --- unreadable / invalid files (exit 3) ---
    write("empty.obj", "")
    write("comments_only.obj", "# nothing here\n\n   \n")
    write("rect.xyz", obj_text(V, F))
    write("no_faces.obj", "".join("v %s %s %s\n" % tuple(num(c) for c in v) for v in V))
    text = obj_text(V, F)
    write("truncated.obj", text[: text.index("f 7 ") + 4])           # ends inside a face: "f 7 "
    text = off_text(V, F)
    write("truncated.off", text[: int(len(text) * 0.8)])
    data = ply_ascii(V, F)
    write("truncated_ascii.ply", data[: int(len(data) * 0.8)])
    data = ply_binary(V, F)
    write("truncated_binary.ply", data[: len(data) - 30])
    text = stl_ascii(tris)
    write("truncated_ascii.stl", text[: int(len(text) * 0.6)])
    data = stl_binary(tris)
    write("truncated_binary.stl", data[: 84 + 50 * 10 + 17])           # header says 16 facets, 10.34 present
    rng = random.Random(20261214)
    garbage = bytes(rng.randrange(256) for _ in range(2048))
    for ext in ("obj", "off", "ply", "stl"):
        write("garbage." + ext, garbage)
    # Headers claiming absurd sizes: must be refused at once, without allocating.
    write("huge_counts.off", "OFF\n1000000000 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    write("huge_counts_binary.stl", stl_binary(tris[:2], count=1000000000))
    write("huge_vertices.ply", ply_header("binary_little_endian", 1000000000, 1)
          + struct.pack("<3d", 0, 0, 0) * 3 + struct.pack("<Biii", 3, 0, 1, 2))
    write("huge_vertices_ascii.ply", ply_header("ascii", 1000000000, 1) + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    # A face list whose length field (int) claims 2^31 - 1 indices.
    write("huge_face_list.ply", ply_header("binary_little_endian", 3, 1, "double", "int", "int")
          + struct.pack("<9d", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<i", 2**31 - 1) + struct.pack("<3i", 0, 1, 2))
    write("huge_face_list_ascii.ply", ply_header("ascii", 3, 1) + b"0 0 0\n1 0 0\n0 1 0\n99999999999999999 0 1 2\n")
    # Non-finite coordinates.
    Vn = list(V)
    Vn[7] = (float("nan"), 0.5, 0.0)
    write("nan.obj", obj_text(Vn, F))
    write("nan.off", off_text(Vn, F))
    Vi = list(V)
    Vi[3] = (1.5, float("inf"), 0.0)
    write("inf.obj", obj_text(Vi, F))
    write("nan_binary.ply", ply_binary(Vn, F))
    write("nan_binary.stl", stl_binary(stl_triangles(Vn, F)))
    # Index out of range.
    write("index_out_of_range.obj", obj_text(V, F[:-1] + [(0, 1, 98)]))        # last face 'f 1 2 99'
    write("index_out_of_range.off", off_text(V, F[:-1] + [(0, 1, 98)]))
    write("index_out_of_range.ply", ply_ascii(V, F[:-1] + [(0, 1, 98)]))
    write("index_negative_out_of_range.obj", obj_text(V, F[:-1]) + "f -1 -2 -99\n")
    write("index_zero.obj", obj_text(V, F[:-1]) + "f 0 1 2\n")
    write("two_vertex_face.obj", obj_text(V, F[:-1]) + "f 1 2\n")
    # Degenerate faces.
    write("degenerate_face.obj", obj_text(V + [(0.25, 0.0, 0.0)], F + [(0, 15, 1)],
                                          "# face 16 = vertices 0, 15, 1: collinear, zero area\n"))
    write("repeated_vertex_face.obj", obj_text(V, F[:-1] + [(0, 1, 1)]))
    write("face_with_its_duplicate.obj", obj_text(V + [V[1]], F[:-1] + [(0, 1, 15)]))
    # A face listed twice (here reversed): every interior edge of it is then on three faces.
    write("duplicate_face.obj", obj_text(V, F + [(F[5][0], F[5][2], F[5][1])], "# face 16 repeats face 5\n"))
    # Non-manifold.
    write("nonmanifold_edge.obj", obj_text(V + [(0.25, 0.25, 1.0)], F + [(0, 6, 15)],
                                           "# the interior edge (0, 6) is on faces 0, 1 and 16\n"))
    bow = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0),
           (-1.0, 0.0, 0.0), (-1.0, -1.0, 0.0), (0.0, -1.0, 0.0)]
    write("bowtie.obj", obj_text(bow, [(0, 1, 2), (0, 2, 3), (0, 4, 5), (0, 5, 6)],
                                 "# two fans that share only vertex 0\n"))
    tet = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
    tetF = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)]
    tet2 = [(-x, -y, -z) for (x, y, z) in tet[1:]]
    write("pinched_tetrahedra.obj", obj_text(tet + tet2, tetF + [(0, 5, 4), (0, 4, 6), (4, 5, 6), (0, 6, 5)],
                                             "# two closed tetrahedra that share only vertex 0\n"))
    # Moebius strip: 8 segments, a half twist.
    n = 8
    Vm, Fm = [], []
    for k in range(n):
        t = 2 * math.pi * k / n
        for s_ in (-0.3, 0.3):
            Vm.append((round((1 + s_ * math.cos(t / 2)) * math.cos(t), 12),
                       round((1 + s_ * math.cos(t / 2)) * math.sin(t), 12), round(s_ * math.sin(t / 2), 12)))
    for k in range(n):
        a, b = 2 * k, 2 * k + 1
        if k + 1 < n:
            c, d = 2 * k + 2, 2 * k + 3
        else:
            c, d = 1, 0  # the half twist
        Fm += [(a, c, d), (a, d, b)]
    write("moebius.obj", obj_text(Vm, Fm, "# a Moebius strip: not orientable\n"))

    # --- unsupported topology (exit 4 for module) ---
    write("tetrahedron.obj", obj_text(tet, tetF, "# closed\n"))
    write("tetrahedron.off", off_text(tet, tetF))
    sq = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)]
    write("two_components.obj", obj_text(sq + [(x + 3, y, z) for (x, y, z) in sq],
                                         [(0, 1, 2), (0, 2, 3), (4, 5, 6), (4, 6, 7)], "# two separate squares\n"))
    # Torus (6 x 4 grid on a torus of revolution) with one triangle removed: genus 1, one boundary loop.
    nu, nv = 6, 4
    Vt, Ft = [], []
    for i in range(nu):
        for j in range(nv):
            u, v = 2 * math.pi * i / nu, 2 * math.pi * j / nv
            Vt.append(tuple(round(c, 12) for c in ((2 + math.cos(v)) * math.cos(u), (2 + math.cos(v)) * math.sin(u),
                                                    math.sin(v))))
    tid = lambda i, j: (i % nu) * nv + (j % nv)
    for i in range(nu):
        for j in range(nv):
            Ft += [(tid(i, j), tid(i + 1, j), tid(i + 1, j + 1)), (tid(i, j), tid(i + 1, j + 1), tid(i, j + 1))]
    write("torus.obj", obj_text(Vt, Ft, "# closed torus\n"))
    write("torus_with_hole.obj", obj_text(Vt, Ft[1:], "# torus minus one triangle: genus 1, one boundary loop\n"))
    # Annulus (for --corners on an annulus): 8 x 1 ring.
    n = 8
    Va = [(math.cos(2 * math.pi * k / n) * r, math.sin(2 * math.pi * k / n) * r, 0.0) for r in (1.0, 2.0)
          for k in range(n)]
    Va = [tuple(round(c, 12) for c in v) for v in Va]
    Fa = []
    for k in range(n):
        a, b, c, d = k, (k + 1) % n, n + (k + 1) % n, n + k
        Fa += [(a, b, c), (a, c, d)]
    write("annulus.obj", obj_text(Va, Fa, "# a planar annulus, inner radius 1, outer radius 2\n"))


if __name__ == "__main__":
    main()
