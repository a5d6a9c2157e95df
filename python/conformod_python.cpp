// Python module `conformod`: the library's module computation on NumPy arrays or mesh files.
// Vertex ids in and out are rows of the V the caller passed (or positions in the file), as in the CLI.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "conformod/errors.h"
#include "conformod/invariants/module.h"
#include "conformod/elapsed.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/load_mesh.h"
#include "conformod/mesh/torus_generators.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/io/input_ids.h"
#include "conformod/io/module_json.h"
#include "conformod/shape/shape_descriptor.h"
#include "python_common.h"

namespace py = pybind11;
using namespace conformod;

namespace {

using python::CornersArg;
using python::RequestArgs;
using Clock = std::chrono::steady_clock;

// Any array-like (numpy.asarray of it): the checks below see its dtype before any conversion (a cast would
// truncate 1.9 to 1, wrap NaN and 1e20 to INT64_MIN, and drop imaginary parts).
using PointsArray = py::object;
using FacesArray = py::object;

py::array asArray(const py::object& x, const char* what) {
  py::array a = py::array::ensure(x);
  if (!a) throw InvalidInputError(std::string(what) + " is not an array");
  return a;
}

/// \throw TypeError for complex positions; InvalidInputError for another shape.
Eigen::MatrixX3d pointsFromArray(const PointsArray& object) {
  const py::array input = asArray(object, "V");
  if (input.dtype().kind() == 'c') throw py::type_error("V must be real: complex vertex positions");
  const auto V = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(input);
  if (!V || V.ndim() != 2 || V.shape(1) != 3)
    throw InvalidInputError("V must be an (n, 3) array of vertex positions");
  Eigen::MatrixX3d P(V.shape(0), 3);
  auto v = V.unchecked<2>();
  for (py::ssize_t i = 0; i < V.shape(0); ++i)
    for (int c = 0; c < 3; ++c) P(i, c) = v(i, c);
  return P;
}

/// Vertex ids as numbers, whatever the dtype: integral, finite and in int range, or InvalidInputError naming the
/// first face that is not (as `repr` of the value: 1.9, nan, 1e+20, 18446744073709551615).
Eigen::MatrixX3i facesFromArray(const FacesArray& object) {
  const py::array input = asArray(object, "F");
  const char kind = input.dtype().kind();
  if (kind != 'i' && kind != 'u' && kind != 'f')
    throw InvalidInputError("F must be an (m, 3) array of integer vertex ids, not of dtype " + py::str(input.dtype()).cast<std::string>());
  // Integer dtypes convert exactly up to 2^53 (ids beyond are refused anyway: over the int range).
  const py::object asFloat = input.attr("astype")("float64", py::arg("copy") = false);
  const auto F = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(asFloat);
  if (!F || F.ndim() != 2 || F.shape(1) != 3) throw InvalidInputError("F must be an (m, 3) array of vertex ids (triangles)");
  Eigen::MatrixX3i T(F.shape(0), 3);
  auto f = F.unchecked<2>();
  for (py::ssize_t i = 0; i < F.shape(0); ++i)
    for (int c = 0; c < 3; ++c) {
      const double id = f(i, c);
      if (!(id >= 0 && id <= std::numeric_limits<int>::max() && id == std::floor(id))) {
        const py::object original = input[py::make_tuple(i, c)];
        throw InvalidInputError("face " + std::to_string(i) + " references vertex " +
                                py::repr(original.attr("item")()).cast<std::string>() +
                                (id == std::floor(id) ? ", which is not a row of V" : ", which is not an integer id"));
      }
      T(i, c) = static_cast<int>(id);
    }
  return T;
}

/// The cleaned mesh of (V, F) and its connectivity; the cleaning runs without the GIL.
struct CleanedMesh {
  TriangleMesh mesh;
  std::optional<SurfaceMesh> conn;
  double seconds = 0;
};

CleanedMesh cleanArrays(const PointsArray& V, const FacesArray& F) {
  Eigen::MatrixX3d P = pointsFromArray(V);
  Eigen::MatrixX3i T = facesFromArray(F);
  py::gil_scoped_release release;
  const auto t0 = Clock::now();
  CleanedMesh m;
  m.mesh = triangleMeshFromArrays(std::move(P), std::move(T));
  m.conn.emplace(m.mesh.F, static_cast<int>(m.mesh.V.rows()), &m.mesh.inputVertex);
  m.seconds = secondsSince(t0);
  return m;
}

/// The solve (without the GIL), then the typed Python result (conformod.results.ModuleResult) built from the
/// module JSON (module_json.h) plus the arrays and the descriptor.
/// samplingUncertainty: the descriptor's (describeWithSampling), a second solve.
py::object moduleOf(const TriangleMesh& mesh, const SurfaceMesh& conn, const TopologyInfo& topology,
                    const ModuleRequest& request, ModuleJsonContext context, Clock::time_point t0,
                    bool samplingUncertainty) {
  std::optional<ModuleReport> report;
  std::string text;
  {
    py::gil_scoped_release release;  // the solve touches no Python object
    report.emplace(computeModule(mesh, conn, topology, request));
    context.warnings = moduleWarnings(mesh, *report);
    context.totalSeconds = secondsSince(t0);
    text = moduleReportToJson(*report, mesh, context);
  }
  std::optional<ShapeDescriptor> descriptor;
  try {
    if (samplingUncertainty) {
      py::gil_scoped_release release;
      descriptor = describeWithSampling(*report, mesh, conn);
    } else {
      descriptor = describe(*report);
    }
  } catch (const InvalidRequestError&) {
  }
  const PlanarMap& map = report->map();
  return py::module_::import("conformod.results")
      .attr("ModuleResult")
      .attr("_from_compiled")(text, inputUv(mesh, *report), map.V, map.F, map.uv, descriptor);
}

py::dict topologyDict(const TopologyInfo& info) {
  const py::object json = py::module_::import("json");
  py::dict d = json.attr("loads")(topologyToJson(info));
  py::list loops;
  for (const auto& l : info.loops) loops.append(json.attr("loads")(boundaryLoopToJson(l)));
  d["loops"] = loops;
  return d;
}

#define CONFORMOD_REQUEST_ARGS                                                                              \
  py::arg("corners") = py::none(), py::arg("refine_to") = 0.0, py::arg("max_vertices") = 3'000'000,        \
      py::arg("cut_vertex") = -1, py::arg("outer_vertex") = -1, py::arg("concentric_vertex") = -1,         \
      py::arg("axis_vertex") = -1, py::arg("curvature_tolerance") = 1e-10, py::arg("error_estimate") = true, \
      py::arg("order") = 0

const char* kRequestDoc = R"(
corners: None or 'auto' (automatic corners for a disk), or four boundary vertex ids p1..p4 in cyclic order.
refine_to: refine without changing the surface until the bracket's relative width is <= refine_to (0: never).
max_vertices: vertex limit of that refinement. cut_vertex: annulus, outer-loop vertex where the cut starts.
outer_vertex / concentric_vertex / axis_vertex: circle domains, a vertex on the loop to make the unit circle /
concentric / centred on the +imaginary axis. curvature_tolerance: circle domains, Newton stopping tolerance.
error_estimate: circle domains, estimate each invariant's error by a second solve on the interpolatory subdivision
(False: faster, uncertainty None).
order: quadrilaterals and annuli, Lagrange elements 1 (P1) or 2 (P2); 0 (default): P2.
solver: quadrilaterals and annuli, the linear solver: 'auto' (default: Cholesky while its memory, estimated first,
fits 640 MiB; else the conjugate gradient with multigrid), 'direct' or 'iterative' (the CLI's --solver).
sampling_uncertainty: also compute the descriptor's sampling uncertainty (a second solve on the smooth refinement of
the mesh; what verdicts about the smooth surface need, docs/sampling-uncertainty.md). describe() does.
hyperbolic_lengths: bordered surfaces of genus >= 1 (chi < 0): the boundary geodesics' hyperbolic lengths with their
validated uncertainties (result.hyperbolic_lengths; the CLI's --hyperbolic-lengths, docs/bordered-hyperbolic.md).

Returns a conformod.ModuleResult (conformod/results.py: typed, to_dict() is the CLI's JSON). Raises conformod.InvalidInputError (bad mesh), TopologyError (unsupported topology),
InvalidRequestError (bad corners or options) or NumericalError, all subclasses of conformod.Error.)";

}  // namespace

void registerShapeBindings(py::module_ m);  // shape_bindings.cpp
void registerSolverBindings(py::module_ m);  // solver_bindings.cpp

namespace {

// The Python types of the library's exceptions (created once per interpreter, never freed, as pybind11's own).
struct ErrorTypes {
  PyObject* error;
  PyObject* invalidInput;
  PyObject* topology;
  PyObject* invalidRequest;
  PyObject* numerical;
};
ErrorTypes errorTypes{};

PyObject* errorType(const Error& e) {
  switch (e.kind()) {
    case ErrorKind::InvalidRequest:
    case ErrorKind::InvalidValue: return errorTypes.invalidRequest;
    case ErrorKind::InvalidInput: return errorTypes.invalidInput;
    case ErrorKind::Topology: return errorTypes.topology;
    case ErrorKind::Numerical: return errorTypes.numerical;
  }
  return errorTypes.error;
}

/// The error's kind as the `kind` attribute of the Python exception: "invalid_value", "invalid_request", ...
const char* kindName(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::InvalidInput: return "invalid_input";
    case ErrorKind::Topology: return "topology";
    case ErrorKind::InvalidRequest: return "invalid_request";
    case ErrorKind::InvalidValue: return "invalid_value";
    case ErrorKind::Numerical: return "numerical";
  }
  return "error";
}

/// The Python exception of `e`, with its message and the attributes kind, field, value and reason (field and value
/// None unless the error is about one request field, named as its keyword).
py::object pythonException(const Error& e) {
  const std::string text = e.message(&python::keywordName);
  PyObject* message = PyUnicode_DecodeFSDefault(text.c_str());
  if (!message) {
    PyErr_Clear();
    message = PyUnicode_FromString(validUtf8(text).c_str());
  }
  const py::object exception = py::reinterpret_steal<py::object>(PyObject_CallOneArg(errorType(e), message));
  Py_XDECREF(message);
  if (!exception) throw py::error_already_set();
  exception.attr("kind") = kindName(e.kind());
  exception.attr("field") = e.field() ? py::object(py::str(e.field()->name)) : py::none();
  exception.attr("value") = e.field() ? py::object(py::str(e.field()->value)) : py::none();
  exception.attr("reason") = py::str(validUtf8(e.reason()));
  return exception;
}

// Messages start with the file's path, which need not be UTF-8: decoded as os.fsdecode does (surrogate escapes),
// so the message holds the same str the caller's path was, instead of failing to become a Python str.
void registerErrors(py::module_& m) {
  const auto type = [&](const char* name, PyObject* base) {
    const py::object t = py::reinterpret_steal<py::object>(
        PyErr_NewException((m.attr("__name__").cast<std::string>() + "." + name).c_str(), base, nullptr));
    if (!t) throw py::error_already_set();
    m.attr(name) = t;
    return t.inc_ref().ptr();
  };
  errorTypes.error = type("Error", PyExc_RuntimeError);
  errorTypes.invalidInput = type("InvalidInputError", errorTypes.error);
  errorTypes.topology = type("TopologyError", errorTypes.error);
  errorTypes.invalidRequest = type("InvalidRequestError", errorTypes.error);
  errorTypes.numerical = type("NumericalError", errorTypes.error);
  // UsageError: the name of the request error class for callers that catch it (one class: InvalidRequestError;
  // its `kind` attribute is "invalid_value" for a value the parameter never takes).
  m.attr("UsageError") = m.attr("InvalidRequestError");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      try {
        const py::object exception = pythonException(e);
        PyErr_SetObject(errorType(e), exception.ptr());
      } catch (py::error_already_set& failed) {
        failed.restore();
      }
    }
  });
}

}  // namespace

// The compiled part of the package `conformod` (python/conformod/__init__.py re-exports it).
PYBIND11_MODULE(_conformod, m) {
  m.doc() = "Conformal modules (complete conformal invariants) of genus-0 triangle meshes with boundary: "
            "quadrilateral h, annulus r, circle-domain centres and radii, with rigorous brackets.";
  m.attr("__version__") = CONFORMOD_VERSION;

  registerErrors(m);

  m.def(
      "module",
      [](const PointsArray& V, const FacesArray& F, const CornersArg& corners, double refineTo, int maxVertices, long long cutVertex, long long outerVertex, long long concentricVertex,
         long long axisVertex, double curvatureTolerance, bool errorEstimate, int order, const std::string& solver,
         bool samplingUncertainty, bool hyperbolicLengths) {
        const auto t0 = Clock::now();
        const ModuleRequest request = python::requestOf({corners, refineTo, maxVertices, cutVertex, outerVertex,
                                                         concentricVertex, axisVertex, curvatureTolerance,
                                                         errorEstimate, order, solver, hyperbolicLengths});
        const CleanedMesh m = cleanArrays(V, F);
        ModuleJsonContext context;
        context.cleanSeconds = m.seconds;
        return moduleOf(m.mesh, *m.conn, analyzeTopology(m.mesh, *m.conn), request, context, t0, samplingUncertainty);
      },
      py::arg("V"), py::arg("F"), CONFORMOD_REQUEST_ARGS, py::arg("solver") = "auto",
      py::arg("sampling_uncertainty") = false, py::arg("hyperbolic_lengths") = false,
      (std::string("Conformal module of the triangle mesh (V: (n, 3) positions, F: (m, 3) vertex ids). Vertex ids "
                   "are rows of V.\n") + kRequestDoc).c_str());

  m.def(
      "module_file",
      [](const py::object& pathArg, const CornersArg& corners, double refineTo, int maxVertices, long long cutVertex,
         long long outerVertex, long long concentricVertex, long long axisVertex, double curvatureTolerance,
         bool errorEstimate, int order, const std::string& weld, const std::string& solver, bool samplingUncertainty,
         bool hyperbolicLengths) {
        const auto t0 = Clock::now();
        const std::string path = python::fileSystemPath(pathArg);
        const ModuleRequest request = python::requestOf({corners, refineTo, maxVertices, cutVertex, outerVertex,
                                                         concentricVertex, axisVertex, curvatureTolerance,
                                                         errorEstimate, order, solver, hyperbolicLengths});
        const CleanOptions options{weldModeFromString(weld)};
        std::optional<LoadedMesh> m;
        {
          py::gil_scoped_release release;
          m.emplace(loadMesh(path, options));
          m->soup = PolygonSoup();  // the solve needs only the cleaned mesh
        }
        try {  // every message names the file
          return moduleOf(m->mesh, *m->conn, m->topology, request, moduleJsonContext(*m), t0, samplingUncertainty);
        } catch (const Error& e) {
          rethrowWithContext(e, path);
        }
      },
      py::arg("path"), CONFORMOD_REQUEST_ARGS, py::arg("weld") = "none", py::arg("solver") = "auto",
      py::arg("sampling_uncertainty") = false, py::arg("hyperbolic_lengths") = false,
      (std::string("Conformal module of a mesh file (OBJ, OFF, PLY, STL). Vertex ids are positions in the file.\n") +
       kRequestDoc).c_str());

  m.def(
      "read_mesh",
      [](const py::object& pathArg, const std::string& weld) {
        const std::string path = python::fileSystemPath(pathArg);
        const CleanOptions options{weldModeFromString(weld)};
        std::optional<LoadedMesh> m;
        Eigen::MatrixX3i F;
        {
          py::gil_scoped_release release;  // reading and cleaning touch no Python object
          m.emplace(loadMesh(path, options));
          F = inputFaces(m->mesh);
        }
        return py::make_tuple(m->inputPoints(), F, m->mesh.repairs);
      },
      py::arg("path"), py::arg("weld") = "none",
      "(V, F, repairs): the file's vertices in file order, its triangles (polygons triangulated without creating "
      "an edge the file already has, orientation made consistent; with weld='exact' exact duplicates merged onto "
      "the smallest id where the surface stays a manifold) as file ids, and the repairs made. Raises "
      "InvalidInputError (its message starting with the path) for anything that `conformod module` would refuse.");

  m.def(
      "topology",
      [](const PointsArray& V, const FacesArray& F) {
        const CleanedMesh m = cleanArrays(V, F);
        return topologyDict(analyzeTopology(m.mesh, *m.conn));
      },
      py::arg("V"), py::arg("F"), "genus, components, Euler characteristic, class and boundary loops of (V, F).");

  py::class_<GeneratedSurface>(m, "GeneratedSurface", "A surface with a known module (docs/math.md, the Exact answers of each section).")
      .def_readonly("V", &GeneratedSurface::V)
      .def_readonly("F", &GeneratedSurface::F)
      .def_readonly("corners", &GeneratedSurface::marked, "quadrilateral corners p1..p4, empty for annuli")
      .def_readonly("exact_module", &GeneratedSurface::exactModule, "quadrilateral h or annulus r; 0 if unknown");
  m.def("rectangle", &rectangleMesh, py::arg("width"), py::arg("height"), py::arg("nx"), py::arg("ny"),
        "Grid-triangulated rectangle; corners at its corners, exact h = height / width.");
  m.def("disk", &diskMesh, py::arg("angles"), py::arg("max_edge"),
        "Unit disk with four marked boundary points at the given angles (elliptic-integral exact h).");
  m.def("cylinder", &cylinderMesh, py::arg("radius"), py::arg("height"), py::arg("n_around"),
        "Circular cylinder (radius, height, vertices per ring); exact r = exp(-height / radius) for the smooth one.");
  m.def("cone_frustum", &coneFrustumMesh, py::arg("r1"), py::arg("r2"), py::arg("slant"), py::arg("n_around"),
        "Cone frustum with radii r1 < r2 and slant length; exact r = (r1/r2)^(slant/(r2-r1)).");
  m.def("torus_of_revolution", &torusOfRevolutionMesh, py::arg("R"), py::arg("r"), py::arg("n_around"),
        py::arg("n_tube"), py::arg("twist") = 0,
        "Torus of revolution (ring radius R, tube radius r < R); exact tau = i max(s, 1/s), s = sqrt(R^2 - r^2) / r "
        "(exact_module = Im tau).");

  registerShapeBindings(m);
  registerSolverBindings(m);
}
