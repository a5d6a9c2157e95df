"""The shape layer in Python against exact answers, invariances and the CLI itself (same JSON, same verdicts,
same SQLite file)."""
import json
import math
import os
import subprocess
import tempfile
import threading
import unittest

import numpy as np

import conformod as cm

CLI = os.environ.get("CONFORMOD_CLI", "")


def cli(*args, check=True):
    if not os.path.isfile(CLI):
        raise AssertionError(f"CONFORMOD_CLI={CLI!r} is not the conformod executable")
    r = subprocess.run([CLI, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"conformod {' '.join(args)} exited {r.returncode}: {r.stderr}")
    return r


def rigid_scaled(V, scale=3.7):
    """A rotation about a skew axis, a scaling and a translation."""
    a = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    R = np.eye(3) + math.sin(0.7) * K + (1 - math.cos(0.7)) * K @ K
    return scale * V @ R.T + np.array([5.0, -2.0, 1.0])


class Descriptors(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.rect = {}
        for h in (0.5, 0.6, 2.0):
            g = cm.rectangle(1.0, h, 10, max(2, round(10 * h)))
            path = os.path.join(cls.tmp.name, f"rect{h}.obj")
            cm.write_obj(path, g.V, g.F)
            cls.rect[h] = (g, path)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_rectangle_descriptor_is_exact_from_arrays_file_and_result(self):
        g, path = self.rect[0.5]
        corners = list(g.corners)
        from_arrays = cm.describe(g.V, g.F, corners=corners)
        from_file = cm.describe(path, corners=corners)
        from_result = cm.describe(cm.module(g.V, g.F, corners=corners, sampling_uncertainty=True))
        self.assertEqual(from_arrays.kind, "quadrilateral")
        self.assertEqual(from_arrays.class_key, "quadrilateral/1")
        self.assertAlmostEqual(from_arrays.invariants[0], 0.5, delta=1e-10)
        lo, hi = from_arrays.bounds
        self.assertTrue(lo <= 0.5 <= hi)
        self.assertEqual(list(from_arrays.corners), corners)
        self.assertEqual(from_arrays, from_result)
        # The file goes through OBJ text at 17 digits: same to the last bits but the module, to 1e-12.
        self.assertAlmostEqual(from_file.invariants[0], from_arrays.invariants[0], delta=1e-12)

    def test_dict_is_the_cli_json_and_round_trips(self):
        g, path = self.rect[0.6]
        c = ",".join(map(str, g.corners))
        j = json.loads(cli("compare", path, path, "--corners", c, "--json").stdout)
        d = cm.describe(path, corners=c)
        self.assertEqual(d.to_dict(), j["a"]["descriptor"])
        self.assertEqual(cm.Descriptor.from_dict(j["a"]["descriptor"]), d)
        self.assertEqual(cm.Descriptor.from_json(d.to_json()), d)
        self.assertEqual(cm.Descriptor.from_dict(json.loads(json.dumps(d.to_dict()))).invariants, d.invariants)
        broken = d.to_dict()
        broken["bounds"] = [broken["invariants"][0] * 1.1, broken["invariants"][0] * 1.2]
        with self.assertRaises(cm.InvalidRequestError):
            cm.Descriptor.from_dict(broken)

    def test_matched_circle_domain_verdict_and_correspondence_are_the_clis(self):
        # A face whose eyes are mirror images, and its mirror image with reversed faces: the same conformal class
        # (orientation reversal identified), whatever labelling either got.
        g = cm.circle_domain_mesh([np.array([-0.35, 0.3]), np.array([0.35, 0.3]), np.array([0.0, -0.4])],
                                  [0.15, 0.15, 0.2], 0.1)
        a, b = os.path.join(self.tmp.name, "face.obj"), os.path.join(self.tmp.name, "face_mirror.obj")
        cm.write_obj(a, g.V, g.F)
        W = g.V.copy()
        W[:, 0] *= -1
        cm.write_obj(b, W, g.F[:, ::-1].copy())
        j = json.loads(cli("compare", a, b, "--json").stdout)
        c = cm.compare(cm.describe(a), cm.describe(b))
        self.assertEqual(j["metric"], "matched")
        self.assertEqual(c.metric, "matched")
        self.assertIs(c.equivalent, True)
        self.assertIs(j["equivalent"], True)
        self.assertLess(c.distance, 1e-9)
        self.assertEqual([(p["a"], p["b"], p["role"]) for p in j["correspondence"]], c.correspondence)
        self.assertEqual(len(c.correspondence), 4)
        # The same vertices name the same loops in both files: each loop is matched to itself or to its mirror
        # partner (the eyes), and the outer circle to the outer circle.
        self.assertEqual(sorted(p[0] for p in c.correspondence), sorted(p[1] for p in c.correspondence))
        self.assertEqual(c.to_dict()["mirrored"], c.mirrored)
        self.assertAlmostEqual(cm.distance(cm.describe(a), cm.describe(b)), c.distance, delta=1e-15)

    def test_log_and_l2_distances_of_rectangles_are_the_exact_formulas(self):
        a = cm.describe(self.rect[0.5][1], corners=list(self.rect[0.5][0].corners))
        b = cm.describe(self.rect[2.0][1], corners=list(self.rect[2.0][0].corners))
        self.assertAlmostEqual(cm.distance(a, b), math.log(4.0), delta=1e-9)
        self.assertAlmostEqual(cm.distance(a, b, metric="log"), math.log(4.0), delta=1e-9)
        self.assertAlmostEqual(cm.distance(a, b, metric="l2"), 1.5, delta=1e-9)
        with self.assertRaises(cm.UsageError):
            cm.distance(a, b, metric="no-such-metric")
        annulus = cm.describe(*(lambda g: (g.V, g.F))(cm.cone_frustum(1.0, 2.0, 1.5, 24)))
        with self.assertRaises(cm.InvalidRequestError):
            cm.distance(a, annulus)

    def test_request_errors_name_the_keyword_and_usage_error_is_the_request_error(self):
        self.assertIs(cm.UsageError, cm.InvalidRequestError)
        g, path = self.rect[0.5]
        a = cm.describe(path, corners=list(g.corners))
        cases = [(lambda: cm.distance(a, a, metric="cosine"), "metric", "cosine"),
                 (lambda: cm.compare(a, a, of="both"), "of", "both"),
                 (lambda: cm.describe(path, corners="1,2,x,4"), "corners", "1,2,x,4"),
                 (lambda: cm.read_mesh(path, weld="fuzzy"), "weld", "fuzzy")]
        for call, field, value in cases:
            with self.assertRaises(cm.UsageError) as caught:  # the name callers catch keeps catching them
                call()
            e = caught.exception
            self.assertIsInstance(e, cm.InvalidRequestError)
            self.assertEqual((e.kind, e.field, e.value), ("invalid_value", field, value))
            self.assertEqual(str(e), f"{field}={value}: {e.reason}")
            self.assertNotIn("--", str(e))
        # A hint that names a parameter names the keyword: the file's own connectivity is broken, welding helps.
        bad = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "bad", "duplicate_vertices.obj")
        with self.assertRaises(cm.InvalidInputError) as caught:
            cm.read_mesh(bad)
        self.assertIn("weld=exact merges them", str(caught.exception))
        self.assertNotIn("--", str(caught.exception))
        self.assertEqual((caught.exception.kind, caught.exception.field), ("invalid_input", None))
        _, _, repairs = cm.read_mesh(bad, weld="exact")  # as the hint says
        self.assertTrue(any("merged 2 exactly duplicated vertices" in r for r in repairs), repairs)

    def test_compare_verdicts_are_the_clis(self):
        g, path = self.rect[0.5]
        moved = os.path.join(self.tmp.name, "moved.obj")
        cm.write_obj(moved, rigid_scaled(g.V), g.F)
        c = ",".join(map(str, g.corners))
        other_path = self.rect[0.6][1]
        oc = ",".join(map(str, self.rect[0.6][0].corners))
        disk = cm.disk([0.0, 1.0, 2.5, 4.0], 0.3)
        disk_path = os.path.join(self.tmp.name, "disk.obj")
        cm.write_obj(disk_path, disk.V, disk.F)
        dc = ",".join(map(str, disk.corners))
        cases = [((path, c), (moved, c), 0.05, True),       # rigid motion + scaling: equivalent
                 ((path, c), (other_path, oc), 0.05, False),  # h = 0.5 vs 0.6: disjoint rigorous brackets
                 ((disk_path, dc), (disk_path, dc), 1e-6, None)]  # coarse disk: bracket wider than 1e-6
        for (pa, ca), (pb, cb), tol, expected in cases:
            r = cm.compare(cm.describe(pa, corners=ca), cm.describe(pb, corners=cb), tolerance=tol)
            j = json.loads(cli("compare", pa, pb, "--corners-a", ca, "--corners-b", cb, "--tolerance", str(tol),
                               "--json").stdout)
            self.assertIs(r.equivalent, expected, r.reason)
            self.assertIs(j["equivalent"], expected)
            for key in ("distance", "distance_bounds", "equivalent", "verdict", "rigorous"):
                self.assertEqual(r.to_dict()[key], j[key], key)
            # The same reason; its hint names Python's keywords where the CLI names its flags.
            self.assertEqual(r.to_dict()["reason"], r.reason)
            self.assertEqual(r.reason, j["reason"].replace("--refine-to", "refine_to").replace("--tolerance", "tolerance"))
            self.assertNotIn("--", r.reason)
            if expected is None:
                self.assertIn("or raise tolerance", r.reason)
                self.assertIn("or raise --tolerance", j["reason"])
                of_mesh = cm.compare(cm.describe(pa, corners=ca), cm.describe(pb, corners=cb), tolerance=tol, of="mesh")
                self.assertIsNone(of_mesh.equivalent)
                self.assertTrue(of_mesh.reason.endswith("; refine (refine_to) or raise tolerance"), of_mesh.reason)

    def test_verdicts_of_the_smooth_surfaces_and_of_the_meshes(self):
        """Two meshings of one cylinder (r = e^{-1.5}): different PL surfaces (rigorously not equivalent), one smooth
        surface (equivalent within the sampling uncertainty); another cylinder (r = e^{-1.2}) is refused by both."""
        a, b, other = (cm.describe(*(lambda g: (g.V, g.F))(cm.cylinder(1.0, h, n)))
                       for h, n in ((1.5, 20), (1.5, 31), (1.2, 31)))
        self.assertEqual(len(a.sampling_uncertainty), 1)
        self.assertGreater(a.sampling_uncertainty[0], abs(a.invariants[0] - math.exp(-1.5)))
        smooth, mesh = cm.compare(a, b), cm.compare(a, b, of="mesh")
        self.assertEqual((smooth.of, smooth.equivalent, smooth.rigorous), ("smooth", True, False), smooth.reason)
        self.assertEqual((mesh.of, mesh.equivalent, mesh.rigorous), ("mesh", False, True), mesh.reason)
        self.assertIs(cm.compare(a, other).equivalent, False)
        self.assertEqual(cm.compare(a, b).to_dict()["of"], "smooth")
        bare = cm.describe(cm.module(*(lambda g: (g.V, g.F))(cm.cylinder(1.0, 1.5, 20))))
        self.assertIsNone(bare.sampling_uncertainty)
        unknown = cm.compare(bare, b)
        self.assertIsNone(unknown.equivalent)
        self.assertIn("sampling uncertainty", unknown.reason)
        with self.assertRaises(cm.InvalidRequestError):
            cm.compare(a, b, of="surface")

    def test_a_subdivided_circle_domain_is_judged_on_the_hull_of_both_readings(self):
        """The generator samples its circles; a midpoint subdivision's boundary midpoints are on chords, so its
        sampling uncertainty is one-sided (towards the curved reading) and it is "yes" against the generated mesh.
        The side is in the descriptor's dict and survives from_dict."""
        g = cm.circle_domain_mesh([np.array([0.5, 0.0]), np.array([-0.2, 0.0])], [0.1, 0.3], 0.08)
        exact = cm.describe(g.V, g.F)
        self.assertIsNone(exact.sampling_side)
        self.assertEqual(exact.sampling_uncertainty, [0.0] * 3)
        sub = cm.describe(*cm.subdivide(g.V, g.F))
        self.assertEqual(len(sub.sampling_side), 3)
        self.assertTrue(all(s in (-1, 1) for s in sub.sampling_side), sub.sampling_side)
        self.assertEqual(sub.to_dict()["sampling_side"], sub.sampling_side)
        self.assertEqual(cm.Descriptor.from_dict(sub.to_dict()).sampling_side, sub.sampling_side)
        c = cm.compare(exact, sub)
        self.assertIs(c.equivalent, True, c.reason)

    def test_threads_describe_concurrently_with_the_serial_results(self):
        g = cm.disk([0.0, 1.0, 2.5, 4.0], 0.05)
        serial = cm.describe(g.V, g.F, corners=list(g.corners))
        out = [None] * 4
        def work(i):
            out[i] = cm.describe(g.V, g.F, corners=list(g.corners))
        threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for d in out:
            self.assertEqual(d, serial)


class ShapeIndexInPython(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        cls.files, lines = [], []
        for k, h in enumerate([0.5, 0.7, 1.0, 1.4, 2.0]):
            g = cm.rectangle(1.0, h, 8, max(2, round(8 * h)))
            p = os.path.join(d, f"rect{k}.obj")
            cm.write_obj(p, g.V, g.F)
            cls.files.append(p)
            lines.append(f"rect{k}.obj\t{','.join(map(str, g.corners))}")
        for k, (r1, r2) in enumerate([(1.0, 2.0), (1.0, 3.0)]):
            g = cm.cone_frustum(r1, r2, 2.5, 24)
            p = os.path.join(d, f"annulus{k}.obj")
            cm.write_obj(p, g.V, g.F)
            cls.files.append(p)
        bad = os.path.join(d, "bad.obj")
        with open(bad, "w") as f:
            f.write("not a mesh\n")
        cls.files.append(bad)
        cls.corners = os.path.join(d, "corners.tsv")
        with open(cls.corners, "w") as f:
            f.write("\n".join(lines) + "\n")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def db(self, name):
        return os.path.join(self.tmp.name, name)

    def test_python_and_cli_build_the_same_index_and_read_each_other(self):
        with cm.Index(self.db("py.db")) as index:
            s = index.add(self.files, jobs=2, label="shape", corners_file=self.corners)
            self.assertEqual((s["added"], s["failed"]), (7, 1))
            self.assertEqual(len(index), 8)
            py_rows = index.list()
            self.assertEqual(list(index), py_rows)
        cli("index", "add", self.db("cli.db"), *self.files, "--label", "shape", "--corners-file", self.corners)
        cli_rows = json.loads(cli("index", "list", self.db("cli.db"), "--json").stdout)["entries"]
        key = lambda e: (e["path"], e["content_hash"], e["status"], json.dumps(e.get("descriptor")), str(e.get("error")))
        self.assertEqual(sorted(map(key, py_rows)), sorted(map(key, cli_rows)))
        # Python reads the CLI's file; its stats are the CLI's.
        with cm.Index(self.db("cli.db"), readonly=True) as index:
            self.assertEqual(index.stats()["by_class"], {"annulus/2": 2, "quadrilateral/1": 5})
            stats = index.stats()
        cli_stats = json.loads(cli("index", "stats", self.db("cli.db"), "--json").stdout)
        stats.pop("compute_s"), cli_stats.pop("compute_s")
        self.assertEqual(stats, cli_stats)
        # Re-adding is a no-op; a new label relabels.
        with cm.Index(self.db("py.db")) as index:
            self.assertEqual(index.add(self.files, corners_file=self.corners)["unchanged"], 8)
            self.assertEqual(index.add(self.files[:2], label="other", corners_file=self.corners)["relabelled"], 2)

    def test_query_is_brute_force_nearest_and_classify_votes(self):
        with cm.Index(self.db("q.db")) as index:
            index.add(self.files[:3], label="thin", corners_file=self.corners)
            index.add(self.files[3:5], label="tall", corners_file=self.corners)
            index.add(self.files[5:])
            probe = cm.describe(cm.rectangle(1.0, 1.9, 8, 15).V, cm.rectangle(1.0, 1.9, 8, 15).F,
                                corners=list(cm.rectangle(1.0, 1.9, 8, 15).corners))
            ns = index.query(probe, k=3)
            quads = [e for e in index.list(kind="quadrilateral")]
            brute = sorted(quads, key=lambda e: abs(math.log(e["descriptor"]["invariants"][0] / 1.9)))[:3]
            self.assertEqual([n["id"] for n in ns], [e["id"] for e in brute])
            self.assertAlmostEqual(ns[0]["distance"], abs(math.log(2.0 / 1.9)), delta=1e-9)
            self.assertEqual([n["rank"] for n in ns], [1, 2, 3])
            c = index.classify(probe, k=2)
            self.assertEqual((c["label"], c["votes"]), ("tall", 2))
            # A path query reuses the indexed row (the file itself is its own nearest neighbour, at distance 0);
            # classify leaves the file itself out of the vote.
            corners = cm.CornersFile.read(self.corners).find(self.files[4])
            own = [e for e in index.list() if e["path"] == self.files[4]][0]
            first = index.query(self.files[4], k=1, corners=corners)[0]
            self.assertEqual((first["id"], first["distance"]), (own["id"], 0.0))
            self.assertNotIn(own["id"], [n["id"] for n in index.classify(self.files[4], k=1, corners=corners)["neighbours"]])
            ids, D = index.matrix(kind="annulus")
            self.assertEqual(D.shape, (2, 2))
            self.assertEqual(D[0, 0], 0.0)
            self.assertAlmostEqual(D[0, 1], cm.distance(index.descriptor(ids[0]), index.descriptor(ids[1])), delta=0)
        with self.assertRaises(cm.Error):
            index.stats()  # closed by the with block

    def test_prepare_and_commit_store_what_add_stores(self):
        with cm.Index(self.db("pc.db")) as index:
            for path in self.files:
                task = index.prepare(path, label="x", corners_file=self.corners)
                self.assertIsNone(task.done)
                out = index.commit(task, cm.index_entry(task.open_path, corners=task.corners))
                self.assertEqual(out["status"], "failed" if path.endswith("bad.obj") else "added")
            self.assertEqual(index.prepare(self.files[0], corners_file=self.corners).done["status"], "unchanged")
            rows = index.list()
        with cm.Index(self.db("add.db")) as index:
            index.add(self.files, label="x", corners_file=self.corners)
            reference = index.list()
        strip = lambda e: {k: v for k, v in e.items() if k not in ("id", "timings_s", "added_at")}
        self.assertEqual(sorted(map(json.dumps, map(strip, rows))), sorted(map(json.dumps, map(strip, reference))))


if __name__ == "__main__":
    unittest.main()
