#include "conformod/invariants/module.h"

#include <chrono>
#include <limits>

#include "conformod/errors.h"

namespace conformod {

std::string toString(ModuleKind kind) {
  switch (kind) {
    case ModuleKind::Quadrilateral: return "quadrilateral";
    case ModuleKind::Annulus: return "annulus";
    case ModuleKind::CircleDomain: return "circle_domain";
  }
  return "unknown";
}

namespace {

/// Quadrilateral and annulus: a module with a rigorous bracket, possibly from a capped refinement.
void setLinearResult(ModuleReport& report, double module, const Interval& bounds, bool refinementLimited) {
  report.module = module;
  report.bounds = bounds;
  report.invariants = {module};
  if (refinementLimited)
    report.warnings.push_back("refinement stopped at the vertex limit before reaching the requested tolerance");
}

}  // namespace

const PlanarMap& ModuleReport::map() const {
  if (quadrilateral) return quadrilateral->map;
  if (annulus) return annulus->map;
  return circleDomain->map;
}

ModuleReport computeModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const ModuleRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  ModuleReport report;
  report.topology = analyzeTopology(mesh, conn);
  const TopologyInfo& topo = report.topology;
  if (topo.topologyClass == TopologyClass::Closed)
    throw TopologyError("mesh is a closed surface; conformal modules need a surface with boundary");
  if (topo.components != 1)
    throw TopologyError("mesh has " + std::to_string(topo.components) + " connected components; expected one");
  if (topo.genus != 0)
    throw TopologyError("mesh has genus " + std::to_string(topo.genus) + "; conformal modules need a genus-0 surface");

  if (topo.topologyClass != TopologyClass::MultiplyConnected &&
      (request.outerVertex >= 0 || request.concentricVertex >= 0 || request.axisVertex >= 0))
    throw InvalidRequestError("--outer-vertex / --concentric-vertex / --axis-vertex apply to surfaces with 3 or more "
                              "boundary loops; this mesh has " + std::to_string(topo.loops.size()));

  switch (topo.topologyClass) {
    case TopologyClass::Disk: {
      report.kind = ModuleKind::Quadrilateral;
      std::array<int, 4> corners{};
      if (request.corners) {
        corners = resolveCorners(mesh, conn, *request.corners);
      } else {
        corners = autoCorners(mesh, conn);
      }
      QuadrilateralOptions opt;
      opt.refineTolerance = request.refineTolerance;
      opt.maxVertices = request.maxVertices;
      auto q = computeQuadrilateralModule(mesh, conn, corners, opt);
      for (int k = 0; k < 4; ++k) report.corners[k] = mesh.inputVertex[corners[k]];
      setLinearResult(report, q.module, q.bounds, q.refinementLimited);
      report.quadrilateral = std::move(q);
      break;
    }
    case TopologyClass::Annulus: {
      if (request.corners) throw InvalidRequestError("--corners applies to disks only; this mesh is an annulus");
      report.kind = ModuleKind::Annulus;
      AnnulusOptions opt;
      opt.refineTolerance = request.refineTolerance;
      opt.maxVertices = request.maxVertices;
      if (request.cutStartVertex >= 0) opt.cutStartVertex = mesh.internalFromInput(request.cutStartVertex);
      auto a = computeAnnulusModule(mesh, conn, opt);
      setLinearResult(report, a.module, a.bounds, a.refinementLimited);
      report.annulus = std::move(a);
      break;
    }
    case TopologyClass::MultiplyConnected: {
      if (request.corners)
        throw InvalidRequestError("--corners applies to disks only; this mesh has " +
                                  std::to_string(topo.loops.size()) + " boundary loops");
      report.kind = ModuleKind::CircleDomain;
      CircleDomainOptions opt;
      opt.curvatureTolerance = request.curvatureTolerance;
      auto internal = [&mesh](long long id) { return id >= 0 ? mesh.internalFromInput(id) : -1; };
      opt.outerVertex = internal(request.outerVertex);
      opt.concentricVertex = internal(request.concentricVertex);
      opt.axisVertex = internal(request.axisVertex);
      opt.errorEstimate = request.errorEstimate;
      auto c = computeCircleDomain(mesh, conn, opt);
      report.warnings.insert(report.warnings.end(), c.warnings.begin(), c.warnings.end());
      report.module = c.module;
      report.hasBounds = false;
      report.bounds = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
      report.invariants = c.invariants;
      report.circleDomain = std::move(c);
      break;
    }
    case TopologyClass::Closed:
    case TopologyClass::Unsupported:
      throw TopologyError("unsupported topology");
  }
  report.solveSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace conformod
