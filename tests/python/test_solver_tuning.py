"""The solver-tuning switch from Python: off unless turned on, the OpenMP interposer absent unless the module was
built with -DCONFORMOD_PYTHON_SOLVER_TUNING=ON (CONFORMOD_EXPECT_INLINE_OPENMP says which), and the same numbers,
bit for bit, with the switch on and off when OpenBLAS runs on one thread (its multi-threaded kernels round
differently, README "Solver tuning"), set here before conformod loads OpenBLAS."""
import os
import unittest

os.environ["OPENBLAS_NUM_THREADS"] = "1"
import conformod as cm  # noqa: E402


def off_and_on(compute):
    before = cm.solver_tuning()["enabled"]
    try:
        cm.set_solver_tuning(False)
        off = compute()
        cm.set_solver_tuning(True)
        on = compute()
    finally:
        cm.set_solver_tuning(before)
    return off, on


class SolverTuning(unittest.TestCase):
    def test_default_is_off_and_interposer_as_built(self):
        expect_inline = os.environ.get("CONFORMOD_EXPECT_INLINE_OPENMP") == "1"
        self.assertEqual(cm.solver_tuning(), {"enabled": os.environ.get("CONFORMOD_SOLVER_TUNING", "0") != "0",
                                              "inline_openmp": expect_inline})

    def test_quadrilateral_and_annulus_are_bit_identical(self):
        g = cm.disk([0.0, 1.0, 2.5, 4.0], 0.08)
        c = cm.cone_frustum(1.0, 2.0, 1.5, 32)
        for V, F, corners in [(g.V, g.F, g.corners), (c.V, c.F, None)]:
            off, on = off_and_on(lambda: cm.module(V, F, corners=corners))
            self.assertEqual(off.module, on.module)
            self.assertEqual(off.bounds, on.bounds)
            inlined = on.solver["inlined_openmp_regions"]
            if cm.solver_tuning()["inline_openmp"]:
                self.assertGreater(inlined, 0)
            else:
                self.assertEqual(inlined, 0)
            self.assertEqual(off.solver["inlined_openmp_regions"], 0)


if __name__ == "__main__":
    unittest.main()
