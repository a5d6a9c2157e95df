"""The solver-tuning switch from Python: off unless turned on, the OpenMP interposer absent from the default build of
the module unless it was built with -DCONFORMOD_PYTHON_SOLVER_TUNING=ON (CONFORMOD_EXPECT_INLINE_OPENMP says which),
present in the build `import conformod` loads when CONFORMOD_SOLVER_TUNING=1 is set at import (the Dask workers'),
and the same numbers, bit for bit, with the switch on and off and in both builds when OpenBLAS runs on one thread (its
multi-threaded kernels round differently, docs/performance.md "Solver tuning"), set here before conformod loads OpenBLAS."""
import json
import os
import subprocess
import sys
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


CASES = """
import json, sys
import conformod as cm
g = cm.disk([0.0, 1.0, 2.5, 4.0], 0.08)
c = cm.cone_frustum(1.0, 2.0, 1.5, 32)
out = {"tuning": cm.solver_tuning(), "compiled": cm._conformod.__file__, "results": []}
for V, F, corners in [(g.V, g.F, g.corners), (c.V, c.F, None)]:
    r = cm.module(V, F, corners=corners)
    out["results"].append([r.module.hex(), r.bounds.lo.hex(), r.bounds.hi.hex(), r.solver["inlined_openmp_regions"]])
json.dump(out, sys.stdout)
"""


def run_cases(tuning):
    """CASES in a fresh interpreter whose environment has CONFORMOD_SOLVER_TUNING=tuning (None: unset)."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    env.pop("CONFORMOD_SOLVER_TUNING", None)
    if tuning is not None:
        env["CONFORMOD_SOLVER_TUNING"] = tuning
    out = subprocess.run([sys.executable, "-c", CASES], env=env, capture_output=True, text=True, timeout=120)
    if out.returncode != 0:
        raise AssertionError(out.stderr)
    return json.loads(out.stdout)


class ModuleBuildChosenAtImport(unittest.TestCase):
    def test_tuning_at_import_loads_the_inlining_build_with_bit_identical_results(self):
        expect_inline = os.environ.get("CONFORMOD_EXPECT_INLINE_OPENMP") == "1"
        default, stock, tuned = run_cases(None), run_cases("0"), run_cases("1")
        self.assertEqual(default["tuning"], {"enabled": False, "inline_openmp": expect_inline})
        self.assertEqual(stock["tuning"], {"enabled": False, "inline_openmp": expect_inline})
        self.assertEqual(tuned["tuning"], {"enabled": True, "inline_openmp": True})
        self.assertIn("_conformod_inline_openmp", os.path.basename(tuned["compiled"]))
        self.assertNotIn("_conformod_inline_openmp", os.path.basename(stock["compiled"]))
        for off, on in zip(stock["results"], tuned["results"]):
            self.assertEqual(off[:3], on[:3])  # module and bracket, bit for bit
            self.assertEqual(off[3], 0)
            self.assertGreater(on[3], 0)  # CHOLMOD's OpenMP regions ran inline


if __name__ == "__main__":
    unittest.main()
