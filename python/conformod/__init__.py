"""Conformal modules (complete conformal invariants) of genus-0 triangle meshes with boundary, with rigorous
brackets, and the shape layer on top: descriptors, distances, equivalence verdicts and the SQLite shape index.

The compiled part is ``conformod._conformod``; everything it defines is re-exported here. Distributed indexing
on a Dask cluster lives in ``conformod.dask`` (import it explicitly; it needs python3-distributed).
"""


def _load_compiled_module():
    """Loads the compiled module conformod._conformod in the flavour the process asked for.

    With CONFORMOD_SOLVER_TUNING set (and not "0") when conformod is first imported, the build of the module that
    carries the solver tuning's OpenMP interposer (_conformod_inline_openmp*.so: the CLI's solver, CHOLMOD's OpenMP
    regions inline) is loaded under the name conformod._conformod; otherwise the default build, which defines no
    OpenMP symbol. Same module, same API; conformod.solver_tuning()["inline_openmp"] says which one is loaded. The
    choice is made once per process (docs/performance.md "Solver tuning"); set_solver_tuning switches the tuning itself."""
    import importlib.machinery
    import importlib.util
    import os
    import sys
    if os.environ.get("CONFORMOD_SOLVER_TUNING", "0") in ("", "0"):
        return
    folder = os.path.dirname(os.path.abspath(__file__))
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = os.path.join(folder, "_conformod_inline_openmp" + suffix)
        if os.path.exists(path):
            name = __name__ + "._conformod"  # its PyInit__conformod is found by this name
            spec = importlib.util.spec_from_file_location(name, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[name] = module
            spec.loader.exec_module(module)
            globals()["_conformod"] = module
            return


_load_compiled_module()
from ._conformod import *  # noqa: F401,F403,E402
from ._conformod import __doc__ as _compiled_doc, __version__  # noqa: F401,E402
from .results import *  # noqa: F401,F403,E402  (typed results: ModuleResult, Interval, ...)

__doc__ = (__doc__ or "") + "\n" + (_compiled_doc or "")
