"""The Python module against exact answers, invariances and the C++ library's own conventions (docs/math.md)."""
import math
import os
import unittest

import numpy as np

import conformod as cm

MESH_DIR = os.environ.get("CONFORMOD_MESH_DIR",
                          os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "data", "meshes"))


def require_mesh(name):
    """The repository ships its sample meshes (data/meshes), so a missing one is a failure, not a skip."""
    path = os.path.join(MESH_DIR, name)
    if not os.path.isfile(path):
        raise AssertionError(f"test mesh {path} is missing (data/meshes, or -DCONFORMOD_MESH_DIR=...)")
    return path


class ExactAnswers(unittest.TestCase):
    def test_rectangles_are_exact_and_bracketed(self):
        for width, height in [(2.0, 1.0), (1.0, 3.0)]:
            g = cm.rectangle(width, height, 8, 12)
            r = cm.module(g.V, g.F, corners=g.corners)
            self.assertEqual(r.kind, "quadrilateral")
            self.assertAlmostEqual(r.module, height / width, delta=1e-10 * height / width)
            lo, hi = r.bounds
            self.assertLessEqual(lo, height / width)
            self.assertGreaterEqual(hi, height / width)
            self.assertEqual(list(r.corners), list(g.corners))
            # The rectangle map: p1 -> 0, p2 -> 1, p3 -> 1 + ih, p4 -> ih.
            np.testing.assert_allclose(r.uv[g.corners], [[0, 0], [1, 0], [1, r.module], [0, r.module]], atol=1e-9)

    def test_frustum_converges_with_order_two(self):
        errors = []
        for n in (64, 128):
            g = cm.cone_frustum(1.0, 2.0, 1.5, n)
            r = cm.module(g.V, g.F)
            self.assertEqual(r.kind, "annulus")
            self.assertIsNone(r.corners)
            errors.append(abs(r.module / g.exact_module - 1))
        self.assertLess(errors[1], 2e-4)
        order = math.log2(errors[0] / errors[1])
        self.assertTrue(1.8 < order < 2.2, order)


class Invariances(unittest.TestCase):
    def setUp(self):
        self.g = cm.disk([0.0, 1.0, 2.5, 4.0], 0.1)
        self.r = cm.module(self.g.V, self.g.F, corners=self.g.corners)

    def test_disk_module_near_the_elliptic_formula(self):
        self.assertLess(abs(self.r.module / self.g.exact_module - 1), 1e-3)

    def test_p2_bracket_lies_inside_the_p1_bracket(self):
        # P1 functions are P2 functions on the same mesh, so the P2 energies are smaller: a nested, narrower bracket.
        p1 = cm.module(self.g.V, self.g.F, corners=self.g.corners, order=1)
        lo1, hi1 = p1.bounds
        lo2, hi2 = self.r.bounds
        self.assertLess(lo1, lo2)
        self.assertLess(hi2, hi1)
        self.assertLess(hi2 - lo2, 0.5 * (hi1 - lo1))
        with self.assertRaises(cm.InvalidRequestError):
            cm.module(self.g.V, self.g.F, corners=self.g.corners, order=3)

    def test_rigid_motion_scaling_and_reindexing(self):
        rng = np.random.default_rng(7)
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        perm = rng.permutation(len(self.g.V))  # new row k holds old vertex perm[k]
        new_id = np.empty_like(perm)
        new_id[perm] = np.arange(len(perm))
        V = 3.7 * self.g.V[perm] @ q.T + np.array([1.0, -2.0, 0.5])
        F = new_id[self.g.F]
        r = cm.module(V, F, corners=[int(new_id[c]) for c in self.g.corners])
        self.assertAlmostEqual(r.module, self.r.module, delta=1e-9 * self.r.module)
        # Vertex ids stay the caller's: uv row k of the moved mesh is the old vertex perm[k]'s image.
        np.testing.assert_allclose(r.uv, self.r.uv[perm], atol=1e-9)


class LinearSolvers(unittest.TestCase):
    def test_iterative_and_direct_solves_bracket_each_other(self):
        # Two independent solvers of the same discrete problems (CHOLMOD; conjugate gradient with multigrid, stopped
        # at a relative energy excess of 1e-10; on the disk (5K vertices) with a two-level hierarchy): each rigorous
        # bracket holds the other's module, and the modules agree far inside the brackets (7e-6 to 2e-2 wide):
        # measured 6.4e-15 relative at most.
        disk = cm.disk([0.0, 1.0, 2.5, 4.0], 0.04)
        frustum = cm.cone_frustum(1.0, 2.0, 1.5, 96)
        for name, g, corners in (("disk", disk, disk.corners), ("frustum", frustum, None)):
            for order in (1, 2):
                with self.subTest(name=name, order=order):
                    direct = cm.module(g.V, g.F, corners=corners, order=order, solver="direct")
                    iterative = cm.module(g.V, g.F, corners=corners, order=order, solver="iterative")
                    self.assertEqual(direct.to_dict()["solver"]["method"], "cholesky")
                    self.assertEqual(iterative.to_dict()["solver"]["method"], "conjugate_gradient_multigrid")
                    for a, b in ((direct, iterative), (iterative, direct)):
                        lo, hi = a.bounds
                        self.assertTrue(lo <= b.module <= hi, (name, order, lo, b.module, hi))
                    self.assertLess(abs(iterative.module / direct.module - 1), 1e-13)
        with self.assertRaisesRegex(cm.InvalidRequestError, "not one of auto, direct, iterative"):
            cm.module(disk.V, disk.F, corners=disk.corners, solver="cholesky")


class Threads(unittest.TestCase):
    def test_concurrent_solves_match_serial_ones(self):
        # The GIL is released during solves: threads run them at once, with the same results as one at a time.
        from concurrent.futures import ThreadPoolExecutor
        surfaces = [cm.disk([0.0, 1.0, 2.5, 4.0], 0.04), cm.cone_frustum(1.0, 2.0, 1.5, 96),
                    cm.rectangle(3.0, 1.0, 60, 20), cm.cylinder(1.0, 1.0, 96)] * 2
        def solve(g):
            return cm.module(g.V, g.F, corners=g.corners if len(g.corners) else None)
        serial = [solve(g) for g in surfaces]
        with ThreadPoolExecutor(max_workers=4) as pool:
            parallel = list(pool.map(solve, surfaces))
        for a, b in zip(serial, parallel):
            self.assertEqual(a.module, b.module)
            self.assertEqual(a.bounds, b.bounds)


class Errors(unittest.TestCase):
    def test_typed_exceptions(self):
        g = cm.rectangle(1.0, 1.0, 4, 4)
        tetra_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
        tetra_F = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]
        nan_V = g.V.copy()
        nan_V[3, 1] = np.nan
        cases = [
            (cm.InvalidInputError, lambda: cm.module(nan_V, g.F), "non-finite"),
            (cm.InvalidInputError, lambda: cm.module(g.V[:, :2], g.F), "(n, 3)"),
            (cm.InvalidInputError, lambda: cm.module(g.V, g.F + 1000), "references vertex"),
            (cm.TopologyError, lambda: cm.module(tetra_V, tetra_F), "closed"),
            (cm.InvalidRequestError, lambda: cm.module(g.V, g.F, corners=[0, 1, 2]), "four"),
            (cm.InvalidRequestError, lambda: cm.module(g.V, g.F, corners=[0, 4, 12, 6]), "not a boundary vertex"),
            (cm.InvalidRequestError, lambda: cm.module(g.V, g.F, refine_to=-1.0), "refine_to"),
            (cm.InvalidInputError, lambda: cm.module_file("/nonexistent/mesh.obj"), "no such file"),
        ]
        for kind, call, words in cases:
            with self.subTest(kind=kind.__name__, words=words):
                with self.assertRaises(kind) as caught:
                    call()
                self.assertIsInstance(caught.exception, cm.Error)
                self.assertIsInstance(caught.exception, RuntimeError)
                self.assertIn(words, str(caught.exception))


    def test_a_refused_parameter_is_named_as_the_keyword_passed(self):
        d = cm.circle_domain_mesh([(0.4, 0.0), (-0.4, 0.1)], [0.2, 0.15], 0.2)
        r = cm.rectangle(1.0, 1.0, 4, 4)
        for call, keyword in ((lambda: cm.module(d.V, d.F, outer_vertex=10**8), "outer_vertex=100000000: vertex"),
                              (lambda: cm.module(r.V, r.F, cut_vertex=0), "cut_vertex=0: applies to annuli"),
                              (lambda: cm.module(r.V, r.F, max_vertices=0), "max_vertices=0: must be positive")):
            with self.subTest(keyword=keyword):
                with self.assertRaises(cm.InvalidRequestError) as caught:
                    call()
                message = str(caught.exception)
                self.assertTrue(message.startswith(keyword), message)
                self.assertNotIn("--", message)  # no CLI flag a Python caller never typed
                self.assertLessEqual(len(message), 200)


class FilePaths(unittest.TestCase):
    """A path is what the OS calls the file: str, bytes or os.PathLike, its name not necessarily UTF-8."""

    def test_every_spelling_of_a_non_utf8_name_reads_the_same_file(self):
        import pathlib
        import shutil
        import tempfile

        g = cm.cone_frustum(1.0, 2.0, 1.5, 24)
        with tempfile.TemporaryDirectory() as folder:
            plain = os.path.join(folder, "frustum.obj")
            cm.write_obj(plain, g.V, g.F)
            raw = os.path.join(os.fsencode(folder), b"frustum_\xff.obj")  # not valid UTF-8
            shutil.copyfile(plain, raw)
            expected = cm.module_file(plain)
            for spelling in (raw, os.fsdecode(raw), pathlib.Path(os.fsdecode(raw))):
                with self.subTest(spelling=repr(spelling)):
                    r = cm.module_file(spelling)
                    self.assertEqual(r.module, expected.module)
                    self.assertEqual(tuple(r.bounds), tuple(expected.bounds))
                    V, F, _ = cm.read_mesh(spelling)
                    np.testing.assert_array_equal(V, g.V)
            missing = os.path.join(os.fsencode(folder), b"missing_\xfe.obj")
            with self.assertRaises(cm.InvalidInputError) as caught:
                cm.module_file(missing)
            # The message names the file as os.fsdecode spells it (losslessly), not a replacement.
            self.assertTrue(str(caught.exception).startswith(os.fsdecode(missing) + ": "), str(caught.exception))
            with self.assertRaises(TypeError):
                cm.module_file(42)


class RealScans(unittest.TestCase):
    def test_file_and_arrays_agree_and_p2_narrows_the_bracket(self):
        path = require_mesh("disk_face_bff.obj")
        corners = [610, 106, 2303, 14923]  # the README's example
        from_file = cm.module_file(path, corners=corners)
        V, F, repairs = cm.read_mesh(path)
        from_arrays = cm.module(V, F, corners=corners)
        self.assertEqual(from_file.module, from_arrays.module)
        self.assertEqual(from_file.bounds, from_arrays.bounds)
        # P2 (default) inside the P1 bracket of the same mesh (measured widths 2.4e-3 and 8.6e-3).
        lo, hi = from_file.bounds
        lo1, hi1 = cm.module(V, F, corners=corners, order=1).bounds
        self.assertTrue(lo1 < lo and hi < hi1, (lo1, lo, hi, hi1))
        self.assertLess((hi - lo) / from_file.module, 3e-3)
        self.assertEqual(from_file.uv.shape, (V.shape[0], 2))
        self.assertTrue(np.isfinite(from_file.uv).all())

    def test_refinement_narrows_the_bracket_around_the_same_value(self):
        path = require_mesh("disk_face_dense_gpp.obj")
        coarse = cm.module_file(path, corners="auto")
        fine = cm.module_file(path, corners="auto", refine_to=2e-3)
        self.assertLessEqual((fine.bounds[1] - fine.bounds[0]) / fine.module, 2e-3)
        # Refinement keeps the surface, so both rigorous brackets hold the same true module.
        self.assertLessEqual(max(coarse.bounds[0], fine.bounds[0]), min(coarse.bounds[1], fine.bounds[1]))
        self.assertGreater(len(fine.map_vertices), len(fine.uv))

    def test_circle_domain(self):
        r = cm.module_file(require_mesh("multi4_face_mask_eyes_mouth_choi.obj"))
        self.assertEqual(r.kind, "circle_domain")
        self.assertIsNone(r.bounds)
        self.assertEqual(len(r.invariants), 6)  # r1; c2, r2; c3x, c3y, r3
        self.assertEqual(sorted(c["role"] for c in r.circles), ["axis", "concentric", "free", "outer"])
        outer = next(c for c in r.circles if c["role"] == "outer")
        self.assertAlmostEqual(outer["radius"], 1.0, delta=1e-9)
        self.assertLess(max(c["roundness"] for c in r.circles), 1e-8)
        self.assertEqual(r.topology["boundary_loops"], 4)
        # The error estimate (default): one positive uncertainty per invariant, the same for the circle's radius.
        self.assertEqual(len(r.uncertainty), 6)
        self.assertTrue(all(u > 0 for u in r.uncertainty))
        concentric = next(c for c in r.circles if c["role"] == "concentric")
        self.assertEqual(concentric["radius_uncertainty"], r.uncertainty[0])
        self.assertEqual(r.solver["flipped_triangles"], 0)
        quick = cm.module_file(require_mesh("multi4_face_mask_eyes_mouth_choi.obj"), error_estimate=False)
        self.assertIsNone(quick.uncertainty)
        self.assertEqual(quick.invariants, r.invariants)  # the estimate never changes the reported value


class Torus(unittest.TestCase):
    def test_torus_of_revolution(self):
        # tau = i sqrt(3) for (R, r) = (2, 1); 64 x 32 vertices: error 3.5e-3 (second order, tests/test_torus.cpp).
        g = cm.torus_of_revolution(2.0, 1.0, 64, 32)
        r = cm.module(g.V, g.F)
        self.assertEqual(r.kind, "torus")
        tau = r.torus["tau"]
        self.assertAlmostEqual(tau.imag, g.exact_module, delta=5e-3)
        self.assertAlmostEqual(tau.real, 0.0, delta=1e-12)
        (re_lo, re_hi), (im_lo, im_hi) = r.torus["box"]
        self.assertTrue(re_lo <= tau.real <= re_hi and im_lo <= tau.imag <= im_hi)
        self.assertEqual(r.invariants, [tau.real, tau.imag])
        a, b = r.torus["homology_basis"]
        self.assertTrue(all(0 <= v < len(g.V) for v in a + b))
        self.assertTrue(np.isfinite(r.uv).all())


if __name__ == "__main__":
    unittest.main()
