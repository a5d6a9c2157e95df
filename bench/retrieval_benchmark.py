#!/usr/bin/env python3
"""Retrieval benchmark: how well do the conformal fingerprints find surfaces of the same conformal class?

A generated, labelled corpus: a class is one conformal structure, its members are conformally equivalent
surfaces that look different (rigid motions and scalings, other triangulations of the surface, midpoint
subdivisions, 3D inversions in spheres that miss the surface; for annuli also other frusta and cylinders with the
same modulus; quadrilaterals keep the same corners throughout; face-like 4-loop circle domains with a
mirror-symmetric pair of eyes, whose members include planar inversions that make an eye the outer loop, a disk
automorphism, a stereographic lift and the mirror image with reversed faces; circle domains and faces also have
planar univalent images that are not Moebius maps, whose holes are no longer round). Reported, as the Princeton Shape Benchmark /
SHREC tracks define them (each object queries all others, its own class is relevant):
  NN  fraction of queries whose nearest neighbour is in the query's class,
  FT  first tier: recall in the top |C| - 1,  ST  second tier: recall in the top 2 (|C| - 1),
  mAP mean over queries of the average precision (mean of the precision at each relevant object's rank),
for the conformal descriptor under each metric (`conformod.distance`; other classes of topology are at infinite
distance: 'auto' = the labelling-free matched distance for circle domains, 'log' the labelled vector, 'hyperbolic'
the sorted hyperbolic lengths) and for the D2 shape distribution (Osada et al. 2002: histogram of distances between random surface
point pairs, divided by their mean for scale invariance, L1 distance), plus the confusion matrix of
`conformod.compare`'s verdict (true / false / undecided) against the ground truth for every comparable pair.

    PYTHONPATH=build/python python3 bench/retrieval_benchmark.py [--json OUT.json] [--metrics log,l2,...]
"""
import argparse
import json
import math
import sys
import time

import numpy as np

import conformod as cm

# ---- the corpus ---------------------------------------------------------------------------------------------


def rotation(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def rigid(V, seed, scale):
    rng = np.random.default_rng(seed)
    return scale * V @ rotation(rng.normal(size=3), rng.uniform(0.5, 2.5)).T + rng.normal(size=3) * 3


def invert(V, center_offset, radius_factor):
    """Inversion in a sphere centred outside the surface's bounding box (so the sphere's centre misses it)."""
    lo, hi = V.min(axis=0), V.max(axis=0)
    size = np.linalg.norm(hi - lo)
    c = hi + np.asarray(center_offset) * size
    d = V - c
    rho = radius_factor * size
    return c + rho * rho * d / np.sum(d * d, axis=1)[:, None]


def members(variants, corners_of):
    """Ten members from four triangulations A..D of one conformal structure (see the module comment)."""
    (A, B, C, D) = variants
    sub = lambda m: cm.subdivide(*m)
    out = [(rigid(A[0], 1, 2.5), A[1], "A rigid x2.5"),
           (*sub(A), "A subdivided"),
           (invert(A[0], (0.4, 0.2, 0.6), 1.0), A[1], "A inverted"),
           (B[0], B[1], "B"),
           (rigid(B[0], 2, 0.3), B[1], "B rigid x0.3"),
           (invert(B[0], (-0.3, 0.5, 0.8), 1.5), B[1], "B inverted"),
           (C[0], C[1], "C")]
    V, F = sub(C)
    out.append((rigid(V, 3, 7.0), F, "C subdivided, rigid x7"))
    out.append((rigid(invert(C[0], (0.6, -0.4, 0.5), 0.8), 4, 1.0), C[1], "C inverted, rigid"))
    out.append((D[0], D[1], "D"))
    return [(V, F, corners_of[name[0]], name) for V, F, name in out]


def quadrilateral_classes():
    angle_sets = [(0.0, 1.0, 2.5, 4.0), (0.0, 1.5, 3.0, 4.5), (0.0, 0.6, 3.2, 3.8), (0.0, 2.0, 3.0, 5.0),
                  (0.0, 0.8, 1.6, 2.4), (0.0, 1.2, 3.5, 4.2), (0.3, 1.0, 1.7, 5.5)]
    for angles in angle_sets:
        variants, corners = [], {}
        for name, h in zip("ABCD", (0.07, 0.09, 0.11, 0.06)):
            g = cm.disk(list(angles), h)
            variants.append((g.V, g.F))
            corners[name] = list(g.corners)
        yield f"disk {angles}", members(variants, corners)


def annulus_classes():
    # Frusta (r1, r2, slant) of modulus r = (r1/r2)^(slant/(r2-r1)) and cylinders (R, H) of r = exp(-H/R).
    for r in (0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75):
        t = -math.log(r)
        shapes = []
        for exponent, r1, n in ((0.5, 1.0, 40), (0.25, 0.7, 48), (0.75, 1.3, 44)):
            r2 = r1 * r ** -exponent  # then slant = (r2 - r1) / exponent > r2 - r1 gives modulus r
            shapes.append(cm.cone_frustum(r1, r2, t * (r2 - r1) / math.log(r2 / r1), n))
        shapes.append(cm.cylinder(1.0, t, 40))
        variants = [(g.V, g.F) for g in shapes]
        exact = [g.exact_module for g in shapes]
        yield f"annulus r={r} (exact {', '.join(f'{e:.3f}' for e in exact)})", members(
            variants, {k: None for k in "ABCD"})


def circle_domain_classes():
    configs = [([(0.4, 0.0), (-0.4, 0.1)], [0.2, 0.15]), ([(0.3, 0.3), (-0.3, -0.3)], [0.15, 0.15]),
               ([(0.5, 0.0), (-0.2, 0.0)], [0.1, 0.3]), ([(0.0, 0.5), (0.0, -0.4)], [0.25, 0.1]),
               ([(0.45, -0.2), (-0.35, 0.35)], [0.2, 0.25]), ([(0.1, 0.55), (0.2, -0.45)], [0.12, 0.2])]
    for centers, radii in configs:
        variants = []
        for h in (0.08, 0.1, 0.12, 0.07):
            g = cm.circle_domain_mesh([np.array(c) for c in centers], radii, h)
            variants.append((g.V, g.F))
        yield f"circle domain {centers} {radii}", members(variants, {k: None for k in "ABCD"}) + [
            (V, variants[k][1], None, name) for k, V, name in univalent_images(variants)]


def planar(V, f):
    """Vertices moved by the complex map f in the plane z = 0."""
    z = f(V[:, 0] + 1j * V[:, 1])
    return np.column_stack([z.real, z.imag, np.zeros(len(z))])


def univalent_images(variants):
    """Conformal images of the unit-disk domains that are not Moebius maps, so the flow has to work: their
    boundaries are no longer circles. Each map is univalent on the unit disk (Re f' > 0, or exp on a strip of
    height < 2 pi), so the image is a conformally equivalent domain sampled at the mapped vertices."""
    maps = ((0, lambda z: z + 0.25 * z * z, "A univalent z + z^2/4"),
            (2, lambda z: z / (1 - 0.3 * z) ** 2, "C univalent Koebe z/(1 - 0.3z)^2"),
            (3, lambda z: np.exp(0.8 * z), "D univalent exp(0.8z)"))
    return [(k, planar(variants[k][0], f), name) for k, f, name in maps]


def stereographic(V, scale=0.8):
    """Inverse stereographic projection of scale * z onto the unit sphere (conformal)."""
    x, y = scale * V[:, 0], scale * V[:, 1]
    q = x * x + y * y
    return np.column_stack([2 * x / (1 + q), 2 * y / (1 + q), (q - 1) / (1 + q)])


def face_classes():
    """Face-like 4-loop domains: a mouth on the imaginary axis and a mirror-symmetric pair of eyes, so the eyes'
    hyperbolic lengths tie exactly and either may be labelled the axis circle. Members: four triangulations, a
    disk automorphism, planar inversions that make an eye the outer loop, a stereographic lift, a 3D inversion and
    the mirror image with its faces reversed."""
    configs = [((0.35, 0.3, 0.15), (-0.4, 0.2)), ((0.3, 0.35, 0.12), (-0.35, 0.25)), ((0.4, 0.2, 0.1), (-0.45, 0.15)),
               ((0.25, 0.4, 0.15), (-0.3, 0.18)), ((0.45, 0.1, 0.13), (-0.5, 0.12)), ((0.3, 0.45, 0.1), (-0.2, 0.3))]
    for (ex, ey, er), (my, mr) in configs:
        centers, radii = [np.array([-ex, ey]), np.array([ex, ey]), np.array([0.0, my])], [er, er, mr]
        A, B, C, D = ((g.V, g.F) for g in (cm.circle_domain_mesh(centers, radii, h) for h in (0.08, 0.1, 0.12, 0.07)))
        a = 0.3 + 0.2j
        left, right = complex(-ex, ey), complex(ex, ey)
        out = [(A[0], A[1], "A"), (B[0], B[1], "B"), (C[0], C[1], "C"), (D[0], D[1], "D"),
               (planar(A[0], lambda z: (z - a) / (1 - np.conj(a) * z)), A[1], "A disk automorphism"),
               (planar(A[0], lambda z: er / (z - left)), A[1], "A inverted: left eye outer"),
               (planar(B[0], lambda z: er / (z - right)), B[1], "B inverted: right eye outer"),
               (stereographic(C[0]), C[1], "C stereographic lift"),
               (invert(D[0], (0.4, 0.2, 0.6), 1.0), D[1], "D inverted (3D)"),
               (planar(B[0], np.conj), B[1][:, ::-1].copy(), "B mirrored, faces reversed")]
        out += [(V, (A, B, C, D)[k][1], name) for k, V, name in univalent_images((A, B, C, D))]
        yield f"face eyes (+-{ex}, {ey}) r {er}, mouth (0, {my}) r {mr}", [(V, F, None, n) for V, F, n in out]


# ---- descriptors ----------------------------------------------------------------------------------------------


def d2_histogram(V, F, rng, pairs=4000, bins=64, top=4.0):
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    def sample(n):
        t = rng.choice(len(F), size=n, p=area / area.sum())
        u, v = rng.random(n), rng.random(n)
        flip = u + v > 1
        u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
        return a[t] + u[:, None] * (b[t] - a[t]) + v[:, None] * (c[t] - a[t])
    d = np.linalg.norm(sample(pairs) - sample(pairs), axis=1)
    h, _ = np.histogram(d / d.mean(), bins=bins, range=(0, top))
    return h / h.sum()


# ---- retrieval figures ------------------------------------------------------------------------------------------


def retrieval_scores(D, labels):
    """NN, FT, ST, mAP (Princeton Shape Benchmark) for the distance matrix D (inf: incomparable)."""
    n = len(labels)
    labels = np.asarray(labels)
    nn = ft = st = ap = 0.0
    for q in range(n):
        others = np.array([i for i in range(n) if i != q])
        order = others[np.lexsort((others, D[q, others]))]
        relevant = labels[order] == labels[q]
        k = int(relevant.sum())
        nn += relevant[0]
        ft += relevant[:k].sum() / k
        st += relevant[:2 * k].sum() / k
        hits = np.flatnonzero(relevant)
        ap += np.mean((np.arange(len(hits)) + 1) / (hits + 1))
    return {"NN": nn / n, "FT": ft / n, "ST": st / n, "mAP": ap / n}


def pair_type(a, b):
    """How two members of one class are related (member names as members() gives them): the same mesh up to a
    similarity or a midpoint subdivision (the same piecewise-linear surface), one a 3D inversion of the other's
    mesh, two different meshes of the smooth surface (another triangulation or, for annuli, another frustum), or one
    a planar univalent (non-Moebius) image of a circle domain."""
    if "univalent" in a + b:
        return "non-Moebius conformal image"
    if a[0] != b[0]:
        return "different meshes"
    if "inverted" in a + b or "automorphism" in a + b or "lift" in a + b:
        return "inversion / Moebius image"
    return "mirror image" if "mirrored" in a + b else "same PL surface"


def verdict_confusion(members, tolerance):
    """compare()'s verdicts over the pairs of one kind's (class id, member name, descriptor): by ground truth, and
    for the same-class pairs by pair_type()."""
    verdict = lambda e: "undecided" if e is None else str(e).lower()
    table = {truth: {"true": 0, "false": 0, "undecided": 0} for truth in ("same class", "different class")}
    same = {}
    for a in range(len(members)):
        for b in range(a + 1, len(members)):
            (ca, na, da), (cb, nb, db) = members[a], members[b]
            if da.class_key != db.class_key:
                continue
            v = verdict(cm.compare(da, db, tolerance=tolerance).equivalent)
            table["same class" if ca == cb else "different class"][v] += 1
            if ca == cb:
                same.setdefault(pair_type(na, nb), {"true": 0, "false": 0, "undecided": 0})[v] += 1
    return table, same


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--json", help="write the results here")
    p.add_argument("--metrics", default="auto,log,hyperbolic,l2",
                   help="conformod.distance metrics to report (comma-separated; 'auto' is the labelling-free 'matched' "
                        "for circle domains, 'log' the labelled vector, 'hyperbolic' the sorted hyperbolic lengths)")
    p.add_argument("--kinds", default="quadrilateral,annulus,circle_domain,face",
                   help="the kinds of class to generate (comma-separated)")
    p.add_argument("--tolerance", type=float, default=0.05, help="compare() tolerance (default 0.05, the CLI's)")
    args = p.parse_args()

    t0 = time.monotonic()
    objects = []  # (class id, kind name, member name, descriptor, D2)
    rng = np.random.default_rng(12)
    classes = []
    generators = (("quadrilateral", quadrilateral_classes), ("annulus", annulus_classes),
                  ("circle_domain", circle_domain_classes), ("face", face_classes))
    for kind, gen in (g for g in generators if g[0] in args.kinds.split(",")):
        for cname, ms in gen():
            cid = len(classes)
            classes.append({"class": cname, "kind": kind})
            for V, F, corners, mname in ms:
                d = cm.describe(V, F, corners=corners)
                objects.append((cid, kind, mname, d, d2_histogram(V, F, rng)))
    n = len(objects)
    labels = [o[0] for o in objects]
    print(f"{len(classes)} classes, {n} surfaces, descriptors in {time.monotonic() - t0:.1f} s", file=sys.stderr)

    results = {"classes": classes, "objects": n, "retrieval": {}, "retrieval_by_kind": {}, "confusion": {},
               "confusion_same_class_by_pair": {}}
    kinds = tuple(k for k in ("quadrilateral", "annulus", "circle_domain", "face") if k in args.kinds.split(","))
    matrices = {}  # name -> (distance matrix, the kinds it applies to)
    for metric in args.metrics.split(","):
        D = np.full((n, n), np.inf)
        applies = set(kinds)
        try:
            for i in range(n):
                for j in range(n):
                    if objects[i][1] in applies and objects[i][3].class_key == objects[j][3].class_key:
                        try:
                            D[i, j] = cm.distance(objects[i][3], objects[j][3], metric=metric)
                        except cm.InvalidRequestError:  # e.g. hyperbolic: circle domains only
                            applies.discard(objects[i][1])
        except cm.UsageError as e:
            print(f"metric {metric}: {e}", file=sys.stderr)
            continue
        matrices[f"conformal ({metric})"] = (D, [k for k in kinds if k in applies])
    H = np.array([o[4] for o in objects])
    matrices["D2 baseline"] = (np.abs(H[:, None, :] - H[None, :, :]).sum(axis=2), list(kinds))
    for name, (D, applies) in matrices.items():
        idx = [i for i, o in enumerate(objects) if o[1] in applies]  # all objects unless the metric is partial
        results["retrieval"][name] = {**retrieval_scores(D[np.ix_(idx, idx)], [labels[i] for i in idx]),
                                      "kinds": applies}
        for kind in applies:
            idx = [i for i, o in enumerate(objects) if o[1] == kind]
            results["retrieval_by_kind"].setdefault(name, {})[kind] = retrieval_scores(
                D[np.ix_(idx, idx)], [labels[i] for i in idx])

    for kind in kinds:
        results["confusion"][kind], results["confusion_same_class_by_pair"][kind] = verdict_confusion(
            [(o[0], o[2], o[3]) for o in objects if o[1] == kind], args.tolerance)

    # The spread of each class (what the verdicts see): largest log distance between two members.
    spread = {}
    for cid, c in enumerate(classes):
        ds = [o[3] for o in objects if o[0] == cid]
        spread[c["class"]] = max(cm.distance(a, b, metric="log") for a in ds for b in ds if a.class_key == b.class_key)
    results["class_spread_log"] = spread
    # ... against the closest pair of members of different classes of the same kind.
    Dlog = matrices.get("conformal (log)", (None,))[0]
    if Dlog is not None:
        gap = {}
        for kind in kinds:
            idx = [i for i, o in enumerate(objects) if o[1] == kind]
            gap[kind] = min(Dlog[i, j] for i in idx for j in idx if labels[i] != labels[j])
        results["closest_other_class_log"] = gap
        print("\n| kind | largest within-class log distance | smallest between-class log distance |\n|---|---:|---:|")
        for kind in gap:
            within = max(spread[c["class"]] for c in classes if c["kind"] == kind)
            print(f"| {kind} | {within:.4f} | {gap[kind]:.4f} |")
    results["seconds"] = time.monotonic() - t0
    results["descriptors"] = [{"class": classes[o[0]]["class"], "member": o[2], "descriptor": o[3].to_dict()}
                              for o in objects]

    print("| descriptor | surfaces | NN | FT | ST | mAP | " + " | ".join(f"mAP {k}" for k in kinds) + " |\n"
          "|---|---|---:|---:|---:|---:|" + "---:|" * len(kinds))
    for name, s in results["retrieval"].items():
        by = results["retrieval_by_kind"][name]
        per_kind = " | ".join(f"{by[k]['mAP']:.3f}" if k in by else "—" for k in kinds)
        which = "all" if len(s["kinds"]) == len(kinds) else ", ".join(s["kinds"])
        print(f"| {name} | {which} | {s['NN']:.3f} | {s['FT']:.3f} | {s['ST']:.3f} | {s['mAP']:.3f} | {per_kind} |")
    print(f"\n| compare (tolerance {args.tolerance}) | truth | true | false | undecided |\n|---|---|---:|---:|---:|")
    for kind, table in results["confusion"].items():
        for truth, t in table.items():
            print(f"| {kind} | {truth} | {t['true']} | {t['false']} | {t['undecided']} |")
        for pair, t in sorted(results["confusion_same_class_by_pair"][kind].items()):
            print(f"| {kind} | same class: {pair} | {t['true']} | {t['false']} | {t['undecided']} |")
    print("\nlargest within-class log distance per class:", file=sys.stderr)
    for c, s in spread.items():
        print(f"  {s:.4f}  {c}", file=sys.stderr)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
