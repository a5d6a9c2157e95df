// conformod.set_solver_tuning / conformod.solver_tuning: the process-wide solver-tuning switch
// (include/conformod/solve/solver_tuning.h, docs/performance.md "Solver tuning").

#include <pybind11/pybind11.h>

#include "conformod/solve/solver_tuning.h"

namespace py = pybind11;

void registerSolverBindings(py::module_ m) {
  m.def("set_solver_tuning", &conformod::setSolverTuning, py::arg("enabled"),
        "Turns the sparse solver's process-level tuning on or off for the whole process (off by default in Python; "
        "CONFORMOD_SOLVER_TUNING=1 starts it on): OpenBLAS on one thread during each solve (process-wide, restored "
        "afterwards), huge-page hints on SuiteSparse's large blocks, and CHOLMOD's OpenMP regions inline when this "
        "build of the module has the OpenMP interposer: the one `import conformod` loads when CONFORMOD_SOLVER_TUNING=1 "
        "is set at import (or any build made with -DCONFORMOD_PYTHON_SOLVER_TUNING=ON). Results are bit-identical "
        "either way.");
  m.def(
      "solver_tuning",
      [] {
        py::dict d;
        d["enabled"] = conformod::solverTuningEnabled();
        d["inline_openmp"] = conformod::solverTuningInlinesOpenMP();
        return d;
      },
      "{'enabled': the switch, 'inline_openmp': whether this build of the module can inline CHOLMOD's OpenMP "
      "regions}.");
}
