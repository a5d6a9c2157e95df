#pragma once
// What both binding files (conformod_python.cpp, shape_bindings.cpp) take from Python the same way: file paths,
// the corners argument and the module request (checked by the library's validateRequest, the CLI's check too).

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "conformod/errors.h"
#include "conformod/invariants/module.h"
#include "conformod/shape/corners_file.h"

namespace conformod::python {

/// A file path as Python passes it (str, bytes or os.PathLike) to the bytes the OS uses: os.fsencode, so a
/// name that is not valid UTF-8 (a str holding surrogate escapes, as os.listdir returns it) is not refused.
inline bool isFileSystemPath(const pybind11::handle& x) {
  return pybind11::isinstance<pybind11::str>(x) || pybind11::isinstance<pybind11::bytes>(x) ||
         pybind11::isinstance(x, pybind11::module_::import("os").attr("PathLike"));
}
/// \throw ValueError for a path with a NUL byte (the OS would read it only up to the NUL: another file).
inline std::string fileSystemPath(const pybind11::handle& x) {
  std::string path = pybind11::module_::import("os").attr("fsencode")(x).cast<std::string>();
  if (path.find('\0') != std::string::npos) throw pybind11::value_error("path contains a NUL byte");
  return path;
}

/// A library field as the keyword argument a Python caller passed: "outer_vertex=7", "error_estimate=True".
inline std::string keywordName(const RequestField& field) {
  const std::string value = field.value == "true" ? "True" : field.value == "false" ? "False" : field.value;
  return value.empty() ? field.name : field.name + "=" + value;
}

/// The `corners` argument: None or "auto" (automatic corners), "p1,p2,p3,p4", or a sequence of four ids.
/// Typed so that the signature says so (Optional[Union[str, List[int]]]).
using CornersArg = std::optional<std::variant<std::string, std::vector<long long>>>;

/// \throw InvalidRequestError for anything else (a malformed string, not four ids).
inline std::optional<CornerIds> cornersOf(const CornersArg& corners) {
  if (!corners) return std::nullopt;
  if (const auto* text = std::get_if<std::string>(&*corners)) return parseCornerList(*text, "corners");
  const auto& ids = std::get<std::vector<long long>>(*corners);
  if (ids.size() != 4) throw InvalidRequestError("corners must be four vertex ids, got " + std::to_string(ids.size()));
  return CornerIds{ids[0], ids[1], ids[2], ids[3]};
}

/// The keyword arguments of module() / module_file() (names and defaults: CONFORMOD_REQUEST_ARGS).
struct RequestArgs {
  CornersArg corners;
  double refineTo = 0;
  int maxVertices = 3'000'000;
  long long cutVertex = -1, outerVertex = -1, concentricVertex = -1, axisVertex = -1;
  double curvatureTolerance = 1e-10;
  bool errorEstimate = true;
  int order = 0;
  std::string solver = "auto";
  bool hyperbolicLengths = false;
};

/// The ModuleRequest, validated (validateRequest) before any file is read.
inline ModuleRequest requestOf(const RequestArgs& a) {
  ModuleRequest r;
  r.corners = cornersOf(a.corners);
  r.refineTolerance = a.refineTo;
  r.maxVertices = a.maxVertices;
  r.cutStartVertex = a.cutVertex;
  r.outerVertex = a.outerVertex;
  r.concentricVertex = a.concentricVertex;
  r.axisVertex = a.axisVertex;
  r.curvatureTolerance = a.curvatureTolerance;
  r.errorEstimate = a.errorEstimate;
  r.order = a.order;
  r.solver = parseLinearSolver(a.solver);  // InvalidRequestError naming the choices, as the CLI's --solver
  r.hyperbolicLengths = a.hyperbolicLengths;
  validateRequest(r);
  return r;
}

}  // namespace conformod::python
