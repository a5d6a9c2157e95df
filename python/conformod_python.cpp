// Python module `conformod`: the library's module computation on NumPy arrays or mesh files.
// Vertex ids in and out are rows of the V the caller passed (or positions in the file), as in the CLI.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "conformod/errors.h"
#include "conformod/invariants/module.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/torus_generators.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/shape/shape_descriptor.h"

namespace py = pybind11;
using namespace conformod;

namespace {

/// What module() returns: plain values and NumPy arrays, ids in the caller's numbering.
struct ModuleResult {
  std::string kind;
  double module = 0;
  std::optional<std::pair<double, double>> bounds;
  std::vector<double> invariants;
  std::optional<std::vector<double>> uncertainty;  // circle domains with the error estimate
  std::optional<std::array<long long, 4>> corners;
  py::dict topology;
  py::list loops;
  py::list circles;
  py::object torus = py::none();
  /// Annulus: the core geodesic length 2π²/ln(1/r) and its bracket (from r's); else None.
  std::optional<double> hyperbolicLength;
  std::optional<std::pair<double, double>> hyperbolicLengthBounds;
  py::dict energies;
  py::dict solver;
  std::vector<std::string> warnings;
  Eigen::MatrixX2d uv;           // per input vertex; NaN rows for vertices the cleaning dropped
  Eigen::MatrixX3d mapVertices;  // the mesh the map lives on (the input, possibly refined)
  Eigen::MatrixX3i mapFaces;
  Eigen::MatrixX2d mapUv;
  std::optional<ShapeDescriptor> descriptor;  // shape_bindings.cpp; none if the invariants are not finite
};

Eigen::MatrixX3d pointsFromArray(const py::array_t<double, py::array::c_style | py::array::forcecast>& V) {
  if (V.ndim() != 2 || V.shape(1) != 3)
    throw InvalidInputError("V must be an (n, 3) array of vertex positions");
  Eigen::MatrixX3d P(V.shape(0), 3);
  auto v = V.unchecked<2>();
  for (py::ssize_t i = 0; i < V.shape(0); ++i)
    for (int c = 0; c < 3; ++c) P(i, c) = v(i, c);
  return P;
}

Eigen::MatrixX3i facesFromArray(const py::array_t<long long, py::array::c_style | py::array::forcecast>& F) {
  if (F.ndim() != 2 || F.shape(1) != 3) throw InvalidInputError("F must be an (m, 3) array of vertex ids (triangles)");
  Eigen::MatrixX3i T(F.shape(0), 3);
  auto f = F.unchecked<2>();
  for (py::ssize_t i = 0; i < F.shape(0); ++i)
    for (int c = 0; c < 3; ++c) {
      const long long id = f(i, c);
      if (id < 0 || id > std::numeric_limits<int>::max())
        throw InvalidInputError("face " + std::to_string(i) + " references vertex " + std::to_string(id) +
                                ", which is not a row of V");
      T(i, c) = static_cast<int>(id);
    }
  return T;
}

/// None / "auto" / four ids.
std::optional<std::array<long long, 4>> cornersFromObject(const py::object& corners) {
  if (corners.is_none()) return std::nullopt;
  if (py::isinstance<py::str>(corners)) {
    if (corners.cast<std::string>() == "auto") return std::nullopt;
    throw InvalidRequestError("corners must be None, 'auto' or four vertex ids");
  }
  std::vector<long long> ids;
  try {
    ids = corners.cast<std::vector<long long>>();
  } catch (const py::cast_error&) {
    throw InvalidRequestError("corners must be None, 'auto' or four vertex ids");
  }
  if (ids.size() != 4) throw InvalidRequestError("corners must be four vertex ids, got " + std::to_string(ids.size()));
  return std::array<long long, 4>{ids[0], ids[1], ids[2], ids[3]};
}

py::dict topologyDict(const TopologyInfo& info) {
  py::dict d;
  d["genus"] = info.genus;
  d["components"] = info.components;
  d["boundary_loops"] = info.loops.size();
  d["euler_characteristic"] = info.eulerCharacteristic;
  d["class"] = toString(info.topologyClass);
  return d;
}

py::list loopsList(const TopologyInfo& info) {
  py::list out;
  for (const auto& l : info.loops) {
    py::dict d;
    d["min_vertex"] = l.minVertex;
    d["vertices"] = l.vertices.size();
    d["length"] = l.length;
    out.append(d);
  }
  return out;
}

py::dict solverDict(const FactorizationStats& s) {
  py::dict d;
  d["analyze_s"] = s.analyzeSeconds;
  d["factor_s"] = s.factorSeconds;
  d["solve_s"] = s.solveSeconds;
  d["factorizations"] = s.factorCount;
  d["inlined_openmp_regions"] = s.inlinedOpenMPRegions;
  return d;
}

ModuleResult toResult(const TriangleMesh& mesh, const ModuleReport& r) {
  ModuleResult out;
  out.kind = toString(r.kind);
  out.module = r.module;
  if (r.hasBounds) out.bounds = std::make_pair(r.bounds.lo, r.bounds.hi);
  out.invariants = r.invariants;
  out.topology = topologyDict(r.topology);
  out.loops = loopsList(r.topology);
  for (const auto& w : mesh.repairs) out.warnings.push_back("repaired: " + w);
  out.warnings.insert(out.warnings.end(), r.warnings.begin(), r.warnings.end());
  if (r.quadrilateral) {
    out.corners = r.corners;
    out.energies["f1"] = r.quadrilateral->energyF1;
    out.energies["f2"] = r.quadrilateral->energyF2;
    out.solver = solverDict(r.quadrilateral->solver);
  } else if (r.annulus) {
    out.energies["f"] = r.annulus->energyF;
    out.energies["g"] = r.annulus->energyG;
    out.hyperbolicLength = annulusCoreGeodesicLength(r.module);
    out.hyperbolicLengthBounds = std::make_pair(annulusCoreGeodesicLength(r.bounds.lo), annulusCoreGeodesicLength(r.bounds.hi));
    out.solver = solverDict(r.annulus->solver);
  } else if (r.circleDomain) {
    for (const auto& c : r.circleDomain->circles) {
      py::dict d;
      d["min_vertex"] = c.minVertex;
      d["vertices"] = c.nVertices;
      d["length"] = c.length;
      d["role"] = c.role;
      d["center"] = py::make_tuple(c.center.x(), c.center.y());
      d["radius"] = c.radius;
      d["roundness"] = c.roundness;
      d["center_uncertainty"] = py::make_tuple(c.centerUncertainty.x(), c.centerUncertainty.y());
      d["radius_uncertainty"] = c.radiusUncertainty;
      d["hyperbolic_length"] = c.hyperbolicLength;
      d["hyperbolic_length_uncertainty"] = c.hyperbolicLengthUncertainty;
      out.circles.append(d);
    }
    if (r.circleDomain->estimate.computed) out.uncertainty = r.circleDomain->uncertainty;
    out.solver["flipped_triangles"] = r.circleDomain->flippedInputTriangles;
    out.solver["newton_steps"] = r.circleDomain->flow.newtonSteps;
    out.solver["final_curvature_error"] = r.circleDomain->flow.finalCurvatureError;
  } else if (r.torus) {
    const TorusResult& t = *r.torus;
    auto ids = [&mesh](const std::vector<int>& loop) {
      std::vector<int> out;
      for (int v : loop) out.push_back(mesh.inputVertex[v]);
      return out;
    };
    py::dict d;
    d["tau"] = t.tau;
    d["box"] = py::make_tuple(py::make_tuple(t.re.lo, t.re.hi), py::make_tuple(t.im.lo, t.im.hi));
    d["tau_oriented"] = t.tauOriented;
    d["tau_unreduced"] = t.tauUnreduced;
    d["reduction"] = t.reduction;
    d["homology_basis"] = py::make_tuple(ids(t.loopA), ids(t.loopB));
    out.torus = d;
    out.energies["0,1"] = t.energies[0];
    out.energies["1,0"] = t.energies[1];
    out.energies["1,1"] = t.energies[2];
    out.energies["1,-1"] = t.energies[3];
    out.solver = solverDict(t.solver);
  }
  const PlanarMap& map = r.map();
  out.mapVertices = map.V;
  out.mapFaces = map.F;
  out.mapUv = map.uv;
  try {
    out.descriptor = describe(r);
  } catch (const InvalidRequestError&) {
  }
  // The map's first rows are the cleaned mesh's vertices (refinement only appends); a torus map is cut open,
  // and each input vertex gets the first of its copies.
  out.uv = Eigen::MatrixX2d::Constant(mesh.nInputVertices, 2, std::numeric_limits<double>::quiet_NaN());
  std::vector<int> row(map.uv.rows());
  for (Eigen::Index i = 0; i < map.uv.rows(); ++i) row[i] = static_cast<int>(i);
  if (r.torus) {
    row.assign(mesh.V.rows(), -1);
    for (std::size_t i = r.torus->cutVertex.size(); i-- > 0;)
      if (r.torus->cutVertex[i] < mesh.V.rows()) row[r.torus->cutVertex[i]] = static_cast<int>(i);
  }
  for (int i = 0; i < mesh.nInputVertices; ++i)
    if (const int v = mesh.internalVertex[i]; v >= 0 && row[v] >= 0) out.uv.row(i) = map.uv.row(row[v]);
  return out;
}

struct Request {
  py::object corners;
  double refineTo;
  int maxVertices;
  long long cutVertex, outerVertex, concentricVertex, axisVertex;
  double curvatureTolerance;
  bool errorEstimate;
  int order;
};

ModuleRequest toRequest(const Request& q) {
  if (!(q.refineTo >= 0) || std::isinf(q.refineTo))
    throw InvalidRequestError("refine_to must be a positive finite number (or 0: no refinement)");
  if (q.maxVertices <= 0) throw InvalidRequestError("max_vertices must be positive");
  if (!(q.curvatureTolerance > 0)) throw InvalidRequestError("curvature_tolerance must be positive");
  ModuleRequest r;
  r.corners = cornersFromObject(q.corners);
  r.refineTolerance = q.refineTo;
  r.maxVertices = q.maxVertices;
  r.cutStartVertex = q.cutVertex;
  r.outerVertex = q.outerVertex;
  r.concentricVertex = q.concentricVertex;
  r.axisVertex = q.axisVertex;
  r.curvatureTolerance = q.curvatureTolerance;
  r.errorEstimate = q.errorEstimate;
  r.order = q.order;
  return r;
}

ModuleResult moduleOf(const TriangleMesh& mesh, const SurfaceMesh& conn, const ModuleRequest& request) {
  std::optional<ModuleReport> report;
  {
    py::gil_scoped_release release;  // the solve touches no Python object
    report.emplace(computeModule(mesh, conn, request));
  }
  return toResult(mesh, *report);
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
error_estimate: circle domains, estimate each invariant's error by a second solve on the midpoint subdivision
(False: faster, uncertainty None).
order: quadrilaterals and annuli, Lagrange elements 1 (P1) or 2 (P2); 0 (default): P2.

Returns a ModuleResult. Raises conformod.InvalidInputError (bad mesh), TopologyError (unsupported topology),
InvalidRequestError (bad corners or options) or NumericalError, all subclasses of conformod.Error.)";

}  // namespace

void registerShapeBindings(py::module_ m);  // shape_bindings.cpp
void registerSolverBindings(py::module_ m);  // solver_bindings.cpp

// The compiled part of the package `conformod` (python/conformod/__init__.py re-exports it).
PYBIND11_MODULE(_conformod, m) {
  m.doc() = "Conformal modules (complete conformal invariants) of genus-0 triangle meshes with boundary: "
            "quadrilateral h, annulus r, circle-domain centres and radii, with rigorous brackets.";
  m.attr("__version__") = CONFORMOD_VERSION;

  // Base first: pybind11 tries the most recently registered translator first, so subclasses win.
  const auto& error = py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  py::register_exception<InvalidInputError>(m, "InvalidInputError", error.ptr());
  py::register_exception<TopologyError>(m, "TopologyError", error.ptr());
  py::register_exception<InvalidRequestError>(m, "InvalidRequestError", error.ptr());
  py::register_exception<NumericalError>(m, "NumericalError", error.ptr());
  py::register_exception<UsageError>(m, "UsageError", error.ptr());

  py::class_<ModuleResult>(m, "ModuleResult", "The conformal invariants of one surface.")
      .def_readonly("kind", &ModuleResult::kind, "'quadrilateral', 'annulus', 'circle_domain' or 'torus'")
      .def_readonly("module", &ModuleResult::module, "quadrilateral h, annulus r, circle domain r1, torus Im tau")
      .def_readonly("bounds", &ModuleResult::bounds, "(lo, hi), rigorous for the piecewise-linear surface; None for circle domains")
      .def_readonly("invariants", &ModuleResult::invariants, "[h], [r], [r1, c2, r2, c3x, c3y, r3, ...] or [Re tau, Im tau]")
      .def_readonly("uncertainty", &ModuleResult::uncertainty,
                    "circle domains: estimated error of each invariant (Richardson, mesh vs midpoint subdivision); "
                    "None without the estimate and for the bracketed kinds (see bounds)")
      .def_readonly("corners", &ModuleResult::corners, "quadrilateral corners p1..p4 (input ids), else None")
      .def_readonly("topology", &ModuleResult::topology)
      .def_readonly("loops", &ModuleResult::loops, "boundary loops by decreasing 3D length")
      .def_readonly("circles", &ModuleResult::circles, "circle domains: one dict per loop")
      .def_readonly("torus", &ModuleResult::torus,
                    "tori: dict with tau (complex, 0 <= Re <= 1/2, |tau| >= 1), box ((re lo, hi), (im lo, hi)), "
                    "tau_oriented, tau_unreduced, reduction, homology_basis (two input-id loops); else None")
      .def_readonly("hyperbolic_length", &ModuleResult::hyperbolicLength,
                    "annulus: core geodesic length 2*pi^2/ln(1/r), else None (circle domains: per circle)")
      .def_readonly("hyperbolic_length_bounds", &ModuleResult::hyperbolicLengthBounds,
                    "annulus: its bracket from the bracket of r, else None")
      .def_readonly("energies", &ModuleResult::energies, "Dirichlet energies of the harmonic functions")
      .def_readonly("solver", &ModuleResult::solver)
      .def_readonly("warnings", &ModuleResult::warnings)
      .def_readonly("uv", &ModuleResult::uv, "(n_input, 2) image of each input vertex; NaN for dropped vertices")
      .def_readonly("map_vertices", &ModuleResult::mapVertices, "the mesh the map lives on (refined if asked)")
      .def_readonly("map_faces", &ModuleResult::mapFaces)
      .def_readonly("map_uv", &ModuleResult::mapUv)
      .def_readonly("descriptor", &ModuleResult::descriptor, "the shape Descriptor (conformod.describe)")
      .def("__repr__", [](const ModuleResult& r) {
        std::string s = "<conformod.ModuleResult " + r.kind + " module=" + std::to_string(r.module);
        if (r.bounds) s += " bounds=[" + std::to_string(r.bounds->first) + ", " + std::to_string(r.bounds->second) + "]";
        return s + ">";
      });

  m.def(
      "module",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& V,
         const py::array_t<long long, py::array::c_style | py::array::forcecast>& F, const py::object& corners,
         double refineTo, int maxVertices, long long cutVertex, long long outerVertex, long long concentricVertex,
         long long axisVertex, double curvatureTolerance, bool errorEstimate, int order) {
        const ModuleRequest request = toRequest({corners, refineTo, maxVertices, cutVertex, outerVertex,
                                                 concentricVertex, axisVertex, curvatureTolerance, errorEstimate,
                                                 order});
        const TriangleMesh mesh = triangleMeshFromArrays(pointsFromArray(V), facesFromArray(F));
        const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
        return moduleOf(mesh, conn, request);
      },
      py::arg("V"), py::arg("F"), CONFORMOD_REQUEST_ARGS,
      (std::string("Conformal module of the triangle mesh (V: (n, 3) positions, F: (m, 3) vertex ids). Vertex ids "
                   "are rows of V.\n") + kRequestDoc).c_str());

  m.def(
      "module_file",
      [](const std::string& path, const py::object& corners, double refineTo, int maxVertices, long long cutVertex,
         long long outerVertex, long long concentricVertex, long long axisVertex, double curvatureTolerance,
         bool errorEstimate, int order, const std::string& weld) {
        const ModuleRequest request = toRequest({corners, refineTo, maxVertices, cutVertex, outerVertex,
                                                 concentricVertex, axisVertex, curvatureTolerance, errorEstimate,
                                                 order});
        const CleanOptions options{weldModeFromString(weld)};
        std::optional<SurfaceMesh> conn;
        std::optional<TriangleMesh> mesh;
        {
          py::gil_scoped_release release;
          mesh.emplace(loadTriangleMesh(path, &conn, options));
        }
        try {  // every message names the file
          return moduleOf(*mesh, *conn, request);
        } catch (const Error& e) {
          rethrowWithContext(e, path);
        }
      },
      py::arg("path"), CONFORMOD_REQUEST_ARGS, py::arg("weld") = "none",
      (std::string("Conformal module of a mesh file (OBJ, OFF, PLY, STL). Vertex ids are positions in the file.\n") +
       kRequestDoc).c_str());

  m.def(
      "read_mesh",
      [](const std::string& path, const std::string& weld) {
        const CleanOptions options{weldModeFromString(weld)};
        const PolygonSoup soup = readPolygonSoup(path);
        TriangleMesh mesh;
        try {
          mesh = cleanPolygonSoup(soup, nullptr, options);
        } catch (const Error& e) {
          rethrowWithContext(e, path);
        }
        Eigen::MatrixX3i F(mesh.F.rows(), 3);
        for (Eigen::Index f = 0; f < F.rows(); ++f)
          for (int k = 0; k < 3; ++k) F(f, k) = mesh.inputVertex[mesh.F(f, k)];
        return py::make_tuple(soup.points, F, mesh.repairs);
      },
      py::arg("path"), py::arg("weld") = "none",
      "(V, F, repairs): the file's vertices in file order, its triangles (polygons triangulated without creating "
      "an edge the file already has, orientation made consistent; with weld='exact' exact duplicates merged onto "
      "the smallest id where the surface stays a manifold) as file ids, and the repairs made. Raises "
      "InvalidInputError (its message starting with the path) for anything that `conformod module` would refuse.");

  m.def(
      "topology",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& V,
         const py::array_t<long long, py::array::c_style | py::array::forcecast>& F) {
        const TriangleMesh mesh = triangleMeshFromArrays(pointsFromArray(V), facesFromArray(F));
        const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
        const TopologyInfo info = analyzeTopology(mesh, conn);
        py::dict d = topologyDict(info);
        d["loops"] = loopsList(info);
        return d;
      },
      py::arg("V"), py::arg("F"), "genus, components, Euler characteristic, class and boundary loops of (V, F).");

  py::class_<GeneratedSurface>(m, "GeneratedSurface", "A surface with a known module (MATH.md).")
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
