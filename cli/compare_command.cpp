// conformod compare A B: the distance between two surfaces' conformal invariants and an honest verdict on
// whether they are conformally equivalent (yes / no / undecided from the rigorous brackets or error estimates).

#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "conformod/errors.h"
#include "shape_commands.h"

namespace conformod::cli {
namespace {

struct CompareArgs {
  std::string a, b;
  std::string corners, cornersA, cornersB;
  std::string metric = "auto";
  double tolerance = 0.05;
  double allowance = 0;
  double refineTo = 0;
  bool noErrorEstimate = false;
  bool json = false;
  std::string weld = "none";
  std::string of = "smooth";
  std::string lengthsFrom;  // --lengths-from: "" (the embedding) or "uv"
};

std::string invariantsText(const ShapeDescriptor& d) {
  std::ostringstream s;
  s << std::setprecision(10);
  switch (d.kind) {
    case ModuleKind::Quadrilateral: s << "quadrilateral h = " << d.invariants[0]; break;
    case ModuleKind::Annulus: s << "annulus r = " << d.invariants[0]; break;
    case ModuleKind::Torus: s << "torus tau = " << d.invariants[0] << " + " << d.invariants[1] << "i"; break;
    case ModuleKind::PeriodMatrix: {
      s << d.classKey() << " energy spectrum [";
      for (std::size_t i = 0; i < d.invariants.size(); ++i) s << (i ? ", " : "") << d.invariants[i];
      s << "]  reduced Omega [";
      for (Eigen::Index i = 0; i < d.reducedPeriodMatrix.rows(); ++i)
        for (Eigen::Index k = i; k < d.reducedPeriodMatrix.cols(); ++k)
          s << (i + k ? ", " : "") << d.reducedPeriodMatrix(i, k).real() << (d.reducedPeriodMatrix(i, k).imag() < 0 ? "" : "+")
            << d.reducedPeriodMatrix(i, k).imag() << "i";
      s << "] (upper triangle)";
      if (!d.reflectionSpectrum.empty()) {
        s << "  reflection spectrum [";
        for (std::size_t i = 0; i < d.reflectionSpectrum.size(); ++i) s << (i ? ", " : "") << d.reflectionSpectrum[i];
        s << "]";
      }
      break;
    }
    case ModuleKind::CircleDomain: {
      s << "circle domain (" << d.loopCount << " loops) [";
      for (std::size_t i = 0; i < d.invariants.size(); ++i) s << (i ? ", " : "") << d.invariants[i];
      s << "]";
      break;
    }
  }
  if (d.bounds) s << "  bracket [" << d.bounds->lo << ", " << d.bounds->hi << "]";
  else if (!d.invariantBounds.empty()) {
    s << std::setprecision(6) << "  brackets [";
    for (const Interval& b : d.invariantBounds) s << (&b == &d.invariantBounds.front() ? "[" : ", [") << b.lo << ", " << b.hi << "]";
    s << "]";
  } else if (d.kind == ModuleKind::Torus)
    s << "  box Re +-" << std::setprecision(3) << d.uncertainty[0] << ", Im +-" << d.uncertainty[1];
  else {
    s << std::setprecision(3) << "  uncertainty [";
    for (std::size_t i = 0; i < d.uncertainty.size(); ++i) s << (i ? ", " : "") << d.uncertainty[i];
    s << "] (" << d.uncertaintySource << ")";
  }
  if (d.hasSamplingUncertainty() && d.kind != ModuleKind::CircleDomain) {
    s << std::setprecision(3) << "  sampling uncertainty [";
    for (std::size_t i = 0; i < d.samplingUncertainty.size(); ++i) s << (i ? ", " : "") << d.samplingUncertainty[i];
    s << "]";
  }
  if (d.corners) s << "  corners " << cornerListToString(d.corners);
  return s.str();
}

std::string correspondenceText(const ShapeComparison& c) {
  std::ostringstream s;
  for (const auto& p : c.correspondence) s << (&p == &c.correspondence.front() ? "" : ", ") << p.a << " -> " << p.b << " (" << p.role << ")";
  if (c.mirrored) s << "; B mirrored";
  return s.str();
}

void run(const CompareArgs& args) {
  if (!args.corners.empty() && (!args.cornersA.empty() || !args.cornersB.empty()))
    throw UsageError("use either --corners (both meshes) or --corners-a / --corners-b");
  if (args.refineTo < 0) throw UsageError("--refine-to must be positive");
  if (!args.lengthsFrom.empty() && (args.refineTo > 0 || !args.corners.empty() || !args.cornersA.empty() ||
                                    !args.cornersB.empty()))
    throw UsageError("--lengths-from uv applies to closed surfaces: it takes no --corners or --refine-to");
  if (!(args.tolerance >= 0)) throw UsageError("--tolerance must be >= 0");
  ComparisonOptions options;
  options.metric = distanceMetricFromString(args.metric);
  options.tolerance = args.tolerance;
  options.discretizationAllowance = args.allowance;
  options.of = verdictOfFromString(args.of);
  const std::string ca = args.cornersA.empty() ? args.corners : args.cornersA;
  const std::string cb = args.cornersB.empty() ? args.corners : args.cornersB;
  const auto cornersA = ca.empty() ? std::nullopt : parseCornerList(ca, "corners_a");
  const auto cornersB = cb.empty() ? std::nullopt : parseCornerList(cb, "corners_b");
  const WeldMode weld = weldModeFromString(args.weld);

  auto describeOne = [&](const std::string& path, const std::optional<CornerIds>& corners) {
    try {
      return describeFile(path, corners, args.refineTo, 3'000'000, !args.noErrorEstimate, weld,
                          options.of == VerdictOf::Smooth,
                          args.lengthsFrom == "uv" ? MetricSource::CornerUv : MetricSource::Embedding);
    } catch (const Error& e) {
      rethrowWithContext(e, path);
    }
  };
  const IndexEntry ea = describeOne(args.a, cornersA);
  const IndexEntry eb = describeOne(args.b, cornersB);
  const ShapeComparison c = compareShapes(ea.descriptor, eb.descriptor, options);
  // The labelled distance beside the matched one, else the other of log / l2.
  const DistanceMetric other = c.metric == DistanceMetric::Log ? DistanceMetric::L2 : DistanceMetric::Log;
  const double otherDistance = shapeDistanceUnchecked(ea.descriptor, eb.descriptor, other);

  std::vector<std::string> warnings;
  if (ea.descriptor.kind == ModuleKind::Quadrilateral && ca.empty())
    warnings.push_back(args.a + ": no corners given: used --corners auto");
  if (eb.descriptor.kind == ModuleKind::Quadrilateral && cb.empty())
    warnings.push_back(args.b + ": no corners given: used --corners auto");

  if (args.json) {
    nlohmann::json j = comparisonJson(c);
    j["a"] = {{"path", args.a}, {"content_hash", ea.contentHash}, {"descriptor", descriptorJson(ea.descriptor)}};
    j["b"] = {{"path", args.b}, {"content_hash", eb.contentHash}, {"descriptor", descriptorJson(eb.descriptor)}};
    j["class"] = ea.descriptor.classKey();
    j["metric"] = toString(c.metric);
    j["tolerance"] = options.tolerance;
    j["weld"] = args.weld;
    // The metric used and, always, the labelled log and l2 distances.
    j["distances"] = {{toString(c.metric), c.distance}, {toString(other), otherDistance}};
    for (DistanceMetric labelled : {DistanceMetric::Log, DistanceMetric::L2})
      if (!j["distances"].contains(toString(labelled)))
        j["distances"][toString(labelled)] = shapeDistanceUnchecked(ea.descriptor, eb.descriptor, labelled);
    j["same_content"] = ea.contentHash == eb.contentHash;
    j["warnings"] = warnings;
    printJson(j);
  } else {
    std::cout << "A: " << args.a << "  " << invariantsText(ea.descriptor) << "\n";
    std::cout << "B: " << args.b << "  " << invariantsText(eb.descriptor) << "\n";
    std::cout << std::setprecision(6) << "distance (" << toString(c.metric) << ") = " << c.distance
              << "  range [" << c.distanceBounds.lo << ", " << c.distanceBounds.hi << "]   (" << toString(other)
              << " = " << otherDistance << ")\n";
    if (!c.correspondence.empty()) std::cout << "correspondence (A -> B, min vertex): " << correspondenceText(c) << "\n";
    std::cout << "conformally equivalent (" << verdictSubject(c.of) << "): " << toString(c.equivalent) << " ("
              << explanation(c, &flagName) << ")\n";
  }
  for (const auto& w : warnings) std::cerr << "conformod: warning: " << w << "\n";
}

}  // namespace

void registerCompareCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "compare", "Distance between two surfaces' conformal invariants and whether they are conformally equivalent");
  auto args = std::make_shared<CompareArgs>();
  cmd->add_option("A", args->a, "first mesh file")->required();
  cmd->add_option("B", args->b, "second mesh file")->required();
  addCornersOption(*cmd, "--corners", args->corners, "quadrilateral corners P1,P2,P3,P4 (or 'auto') for both meshes");
  addCornersOption(*cmd, "--corners-a", args->cornersA, "corners of A (P1,P2,P3,P4 or 'auto')");
  addCornersOption(*cmd, "--corners-b", args->cornersB, "corners of B (P1,P2,P3,P4 or 'auto')");
  cmd->add_option("--metric", args->metric, kMetricHelp)->check(CLI::IsMember(kMetricNames));
  cmd->add_option("--tolerance", args->tolerance,
                  "largest hull of the two brackets (log scale, i.e. relative) still called equivalent (default 0.05)");
  cmd->add_option("--allowance", args->allowance,
                  "circle domains: widen each invariant's error estimate to at least this (relative for radii; default 0: "
                  "the estimate alone)");
  cmd->add_flag("--no-error-estimate", args->noErrorEstimate, kNoErrorEstimateHelp);
  cmd->add_option("--refine-to", args->refineTo, "refine both brackets to this relative width first");
  cmd->add_flag("--json", args->json, "print one JSON object on stdout");
  addWeldOption(*cmd, args->weld);
  addVerdictOfOption(*cmd, args->of);
  cmd->add_option("--lengths-from", args->lengthsFrom,
                  "uv: both metrics from the OBJ's per-corner texture coordinates, as `module --lengths-from uv` "
                  "(closed surfaces of genus >= 1; exact, so nothing is sampled)")
      ->check(CLI::IsMember({"uv"}));
  cmd->callback([args] { run(*args); });
}

}  // namespace conformod::cli
