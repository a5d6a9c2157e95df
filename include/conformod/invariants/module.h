#pragma once
/// \file module.h
/// One entry point for "the conformal module of this mesh": picks the method from the topology
/// (disk → quadrilateral, two loops → annulus, three or more → circle domain, closed genus 1 → torus) and reports the result
/// with stable input vertex ids. Shared by the CLI, the shape index and the Python module.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "conformod/invariants/annulus.h"
#include "conformod/invariants/bordered_hyperbolic_lengths.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/period_matrix.h"
#include "conformod/invariants/quadrilateral.h"
#include "conformod/invariants/torus.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

/// Auto: the method of the topology class; Double: the period matrix of the Schottky double (bordered surfaces).
enum class ModuleMethod { Auto, Double };
/// "auto", "double". \throw InvalidRequestError (InvalidValue) for any other text.
ModuleMethod moduleMethodFromString(const std::string& text);

struct ModuleRequest {
  /// Quadrilateral corners as input vertex ids; empty: automatic corners (autoCorners()).
  std::optional<std::array<long long, 4>> corners;
  double refineTolerance = 0;   ///< see QuadrilateralOptions / AnnulusOptions
  int maxVertices = 3'000'000;
  /// Quadrilateral / annulus: Lagrange element order, 1 or 2; 0 = the default (2). Circle domains refuse 1 and 2.
  int order = 0;
  /// Quadrilateral / annulus: Cholesky or conjugate gradient (iterative_harmonic.h); Auto by the problem size.
  /// Circle domains and tori refuse anything but Auto.
  LinearSolver solver = LinearSolver::Auto;
  long long cutStartVertex = -1;  ///< annulus: input id on the outer loop where the cut starts (-1: shortest cut)
  /// Circle domains (>= 3 loops), input ids, -1 for the default rule (circle_domain.h): a vertex on the loop
  /// to map to the unit circle, on the loop to make concentric, on the loop whose centre goes on +i·R.
  long long outerVertex = -1;
  long long concentricVertex = -1;
  long long axisVertex = -1;
  double curvatureTolerance = 1e-10;  ///< circle domains: Newton stops at max |K − K*| below this
  bool errorEstimate = true;          ///< circle domains: CircleDomainOptions::errorEstimate
  ModuleMethod method = ModuleMethod::Auto;
  /// The metric as edge lengths (#E of the connectivity, e.g. from `--lengths-from uv`) instead of the positions;
  /// closed surfaces of genus >= 1 and Schottky doubles only. Null: lengths of the embedding.
  std::shared_ptr<const Eigen::VectorXd> intrinsicLengths;
  /// Bordered surfaces with χ < 0 answered by a period matrix (genus >= 1, or ModuleMethod::Double): also the
  /// boundary geodesics' hyperbolic lengths with their uncertainties (bordered_hyperbolic_lengths.h; the estimate
  /// follows errorEstimate). Circle domains always report them (CircleDomainCircle::hyperbolicLength).
  bool hyperbolicLengths = false;
};

/// The order of the alternatives of ModuleResult.
enum class ModuleKind { Quadrilateral, Annulus, CircleDomain, Torus, PeriodMatrix };
/// "quadrilateral", "annulus", "circle_domain", "torus", "period_matrix".
std::string toString(ModuleKind kind);

/// A quadrilateral's solve plus its corners p1..p4 as input vertex ids (QuadrilateralResult::corners are internal).
struct QuadrilateralModule : QuadrilateralResult {
  std::array<long long, 4> inputCorners{};
};

/// A period matrix (period_matrix.h): of a closed surface of genus >= 2 or, for a bordered surface, of its
/// Schottky double (schottky_double.h), which has genus 2g + n − 1.
struct PeriodMatrixModule : PeriodMatrixResult {
  bool schottkyDouble = false;
  int splitEdges = 0;  ///< interior edges between boundary vertices split before doubling
  /// "genus<g>/<loops>" of the input surface (g its genus, loops its boundary loops), e.g. "genus2/0".
  std::string classKey;
  /// With ModuleRequest::hyperbolicLengths: of the input surface, per loop in topology.loops order.
  std::optional<BorderedHyperbolicLengths> hyperbolicLengths;
};

/// The typed result of the method that ran: exactly one per topology class, in ModuleKind order.
using ModuleResult =
    std::variant<QuadrilateralModule, AnnulusResult, CircleDomainResult, TorusResult, PeriodMatrixModule>;

/// What computeModule reports. Serialised by conformod/io/module_json.h (the CLI's and Python's JSON):
/// a new field goes into the typed result (or here) and into that one serializer.
struct ModuleReport {
  ModuleRequest request;  ///< what was asked (the JSON reports the refinement tolerance and error-estimate switch)
  TopologyInfo topology;
  double module = 0;  ///< quadrilateral h, annulus r, circle domain r1, torus Im τ, period matrix: smallest energy
  /// Rigorous bracket of module for the piecewise-linear surface (quadrilateral, annulus, torus: the Im τ side of
  /// the enclosure box, TorusResult holds the whole box); none for circle domains, whose quality figures are the
  /// circles' roundness and the estimated uncertainties.
  std::optional<Interval> bounds;
  std::vector<double> invariants;  ///< quadrilateral [h], annulus [r], circle domain r1, c2, r2, c3x, c3y, r3, ...;
                                   ///< torus [Re τ, Im τ] (mirror images identified, torus.h); period
                                   ///< matrix: the energy spectrum (basis-free)
  ModuleResult result;
  std::vector<std::string> warnings;
  double solveSeconds = 0;

  ModuleKind kind() const { return static_cast<ModuleKind>(result.index()); }
  /// The typed result if it is of that class, else nullptr.
  const QuadrilateralModule* quadrilateral() const { return std::get_if<QuadrilateralModule>(&result); }
  const AnnulusResult* annulus() const { return std::get_if<AnnulusResult>(&result); }
  const CircleDomainResult* circleDomain() const { return std::get_if<CircleDomainResult>(&result); }
  const TorusResult* torus() const { return std::get_if<TorusResult>(&result); }
  const PeriodMatrixModule* periodMatrix() const { return std::get_if<PeriodMatrixModule>(&result); }
  /// The planar image of whichever method ran.
  const PlanarMap& map() const;
};

/// Whether computeModule answers this topology and request with a period matrix: closed genus >= 2, bordered
/// genus >= 1, or ModuleMethod::Double.
bool usesPeriodMatrix(const TopologyInfo& topology, const ModuleRequest& request);

/// The request's own consistency (ranges of the tolerances, limits and element order), independent of the mesh;
/// computeModule calls it first. Front ends need no checks of their own. \throw InvalidRequestError.
void validateRequest(const ModuleRequest& request);

/// \throw TopologyError for closed surfaces other than tori, genus >= 1 with boundary, multi-component meshes and
/// other unsupported topologies;
/// InvalidRequestError for bad corners; NumericalError if a solve fails.
ModuleReport computeModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const ModuleRequest& request = {});
/// The same with the caller's topology of `mesh` (\pre topology == analyzeTopology(mesh, conn)): the topology is
/// computed once per call and passed to the invariant (the CLI has it from loading the file).
ModuleReport computeModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const TopologyInfo& topology,
                           const ModuleRequest& request = {});

}  // namespace conformod
