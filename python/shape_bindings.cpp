// The shape layer in Python: descriptors, distances, the equivalence verdict and the SQLite shape index, each a
// thin binding of the C++ function the CLI calls (shape_descriptor.h, shape_distance.h, shape_index.h). Every
// dict these bindings return is the CLI's JSON (shape_json.h) parsed by Python's json module: one serializer.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "conformod/errors.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/shape/content_hash.h"
#include "conformod/shape/corners_file.h"
#include "conformod/shape/shape_descriptor.h"
#include "conformod/shape/shape_distance.h"
#include "conformod/shape/shape_index.h"
#include "conformod/io/shape_json.h"
#include "python_common.h"

namespace py = pybind11;
using namespace conformod;

namespace {

py::object fromJson(const std::string& text) { return py::module_::import("json").attr("loads")(text); }
std::string toJson(const py::handle& obj) {
  return py::module_::import("json").attr("dumps")(obj, py::arg("allow_nan") = false).cast<std::string>();
}

using python::fileSystemPath;
using python::isFileSystemPath;

using python::CornersArg;
using python::cornersOf;  // None / 'auto' / "p1,p2,p3,p4" / four ids, shared with module()
using python::keywordName;

ShapeDescriptor descriptorFromDict(const py::handle& d) { return descriptorFromJson(toJson(d)); }

/// describe() for a path: the same computation as `conformod compare` / `index add` (describeFile).
IndexEntry describePath(const std::string& path, const CornersArg& corners, double refineTo, int maxVertices) {
  const auto c = cornersOf(corners);
  py::gil_scoped_release release;
  return describeFile(path, c, refineTo, maxVertices);
}

/// Anything describe() accepts, as a descriptor: a Descriptor, its dict, a ModuleResult, a mesh path.
ShapeDescriptor asDescriptor(const py::handle& x) {
  if (py::isinstance<ShapeDescriptor>(x)) return x.cast<ShapeDescriptor>();
  if (py::isinstance<py::dict>(x)) return descriptorFromDict(x);
  if (isFileSystemPath(x)) return describePath(fileSystemPath(x), std::nullopt, 0, 3'000'000).descriptor;
  if (py::hasattr(x, "descriptor")) {
    py::object d = x.attr("descriptor");
    if (d.is_none()) throw InvalidRequestError("this module result has no descriptor (non-finite invariants)");
    return d.cast<ShapeDescriptor>();
  }
  throw InvalidRequestError("expected a Descriptor, its dict, a ModuleResult or a mesh path");
}

ComparisonOptions comparisonOptions(const std::string& metric, double tolerance, double allowance,
                                    const std::string& of) {
  if (!(tolerance >= 0)) throw InvalidRequestError("tolerance must be >= 0");
  ComparisonOptions o;
  o.of = verdictOfFromString(of);
  o.metric = distanceMetricFromString(metric);
  o.tolerance = tolerance;
  o.discretizationAllowance = allowance;
  return o;
}

std::vector<std::string> pathList(const py::object& paths) {
  std::vector<std::string> out;
  if (isFileSystemPath(paths)) out.push_back(fileSystemPath(paths));
  else
    for (const py::handle& p : paths) out.push_back(fileSystemPath(p));
  return out;
}

std::shared_ptr<const CornersFile> cornersFileOf(const py::object& x) {
  if (x.is_none()) return nullptr;
  if (py::isinstance<CornersFile>(x)) return std::make_shared<CornersFile>(x.cast<CornersFile>());
  return std::make_shared<CornersFile>(CornersFile::read(fileSystemPath(x)));
}

/// What Index.prepare() returns and Index.commit() takes: the task and the batch options it was prepared with.
struct PreparedTask {
  IndexTask task;
  std::optional<std::string> label;
  double refineTo = 0;
  int maxVertices = 3'000'000;
  bool errorEstimate = true;
};

struct PyIndex {
  std::unique_ptr<ShapeIndex> index;
  std::string path;
  ShapeIndex& get() const {
    if (!index) throw InvalidRequestError(path + ": the shape index is closed");
    return *index;
  }
};

IndexAddOptions addOptions(const py::object& label, const CornersFile* cornersFile, double refineTo, int maxVertices,
                           bool errorEstimate = true) {
  ModuleRequest limits;  // the library's range checks, as for module()
  limits.refineTolerance = refineTo;
  limits.maxVertices = maxVertices;
  validateRequest(limits);
  IndexAddOptions o;
  if (!label.is_none()) o.label = label.cast<std::string>();
  o.cornersFile = cornersFile;
  o.refineTolerance = refineTo;
  o.maxVertices = maxVertices;
  o.errorEstimate = errorEstimate;
  return o;
}

EntryFilter filterOf(const py::object& kind, const py::object& loops, const py::object& label, const py::object& ids) {
  EntryFilter f;
  if (!kind.is_none()) f.kind = moduleKindFromString(kind.cast<std::string>());
  if (!loops.is_none()) f.loops = loops.cast<int>();
  if (!label.is_none()) f.label = label.cast<std::string>();
  if (!ids.is_none()) f.ids = ids.cast<std::vector<long long>>();
  return f;
}

/// The query of Index.query / classify: (descriptor, content hash or "").
std::pair<ShapeDescriptor, std::string> queryOf(const PyIndex& self, const py::object& x, const CornersArg& corners,
                                                double refineTo) {
  if (!isFileSystemPath(x)) return {asDescriptor(x), ""};
  const std::string path = fileSystemPath(x);
  const auto c = cornersOf(corners);
  py::gil_scoped_release release;
  IndexEntry e = self.get().describeQuery(path, c, refineTo);
  return {std::move(e.descriptor), e.contentHash};
}

/// One file's outcome as the dict of `index add --json`'s "files" list.
py::object outcomeDict(const IndexAddOutcome& o) {
  IndexAddSummary s;
  s.outcomes.push_back(o);
  const py::object summary = fromJson(addSummaryToJson(s));
  const py::list files = summary["files"];
  return files[0];
}

py::list neighbourList(const std::vector<Neighbour>& ns) {
  py::list out;
  int rank = 1;
  for (const Neighbour& n : ns) out.append(fromJson(neighbourToJson(n, rank++, &keywordName)));
  return out;
}

constexpr const char* kAddDoc = R"(Computes and stores descriptors of mesh files, exactly like `conformod index add`:
keyed by content hash, one transaction per file (an interrupted batch resumes), bad files become error rows.
paths: one path or an iterable of paths. jobs: worker threads. label: stored with every file (None keeps labels).
corners_file: a path or a CornersFile (lines 'PATH-OR-BASENAME<TAB>p1,p2,p3,p4'). refine_to / max_vertices: as
module(). progress: optional callable(done, total, outcome_dict) called after each file. Ctrl-C stops starting new
files (those in flight are committed) and raises KeyboardInterrupt. Returns the CLI's `--json` summary as a dict.)";

}  // namespace

namespace {

void registerDescriptorClass(py::module_& m) {
  py::class_<ShapeDescriptor>(m, "Descriptor",
                              "The conformal fingerprint of one surface: class, invariants with their uncertainty, "
                              "labelling. to_dict() / from_dict() are the CLI's JSON.")
      .def_property_readonly("kind", [](const ShapeDescriptor& d) { return toString(d.kind); })
      .def_property_readonly("class_key", &ShapeDescriptor::classKey, "'quadrilateral/1', 'annulus/2', 'circle_domain/4', 'torus/0', 'genus2/0'")
      .def_readonly("loop_count", &ShapeDescriptor::loopCount)
      .def_readonly("invariants", &ShapeDescriptor::invariants)
      .def_readonly("uncertainty", &ShapeDescriptor::uncertainty, "half-width of each invariant (inf: unknown)")
      .def_property_readonly("bounds",
                             [](const ShapeDescriptor& d) -> py::object {
                               if (!d.bounds) return py::none();
                               return py::make_tuple(d.bounds->lo, d.bounds->hi);
                             }, "rigorous bracket of invariants[0] (quadrilateral, annulus), else None")
      .def_readonly("quality", &ShapeDescriptor::quality)
      .def_readonly("genus", &ShapeDescriptor::genus, "period matrices: the surface's genus (class genus<g>/<loops>)")
      .def_property_readonly("invariant_bounds",
                             [](const ShapeDescriptor& d) -> py::object {
                               if (d.invariantBounds.empty()) return py::none();
                               py::list out;
                               for (const Interval& b : d.invariantBounds) out.append(py::make_tuple(b.lo, b.hi));
                               return out;
                             }, "period matrices: rigorous bracket of each energy, else None")
      .def_readonly("reduced_period_matrix", &ShapeDescriptor::reducedPeriodMatrix,
                    "period matrices: the Siegel-reduced Omega (complex, g by g), else empty")
      .def_property_readonly("reflection_spectrum",
                             [](const ShapeDescriptor& d) -> py::object {
                               if (d.reflectionSpectrum.empty()) return py::none();
                               py::list out;
                               for (std::size_t i = 0; i < d.reflectionSpectrum.size(); ++i)
                                 out.append(py::make_tuple(d.reflectionSpectrum[i], d.reflectionSpectrumBounds[i].lo,
                                                           d.reflectionSpectrumBounds[i].hi));
                               return out;
                             }, "bordered period matrices: (energy, lo, hi) of the reflection spectrum, else None")
      .def_readonly("canonical_reflection_form", &ShapeDescriptor::canonicalReflectionForm,
                    "bordered period matrices: the canonical adapted Omega H'/2 + iT' (complex), else empty")
      .def_property_readonly("sampling_uncertainty",
                             [](const ShapeDescriptor& d) -> py::object {
                               if (d.samplingUncertainty.empty()) return py::none();
                               return py::cast(d.samplingUncertainty);
                             }, "estimated distance of each invariant to the smooth surface's (NaN: unknown), or None")
      .def_property_readonly("sampling_side",
                             [](const ShapeDescriptor& d) -> py::object {
                               if (d.samplingSide.empty()) return py::none();
                               return py::cast(d.samplingSide);
                             }, "per invariant, the side the smooth value lies on (+1 above, -1 below, 0 either), "
                                "or None (either, for all)")
      .def_readonly("corners", &ShapeDescriptor::corners)
      .def_property_readonly("labelling", [](const ShapeDescriptor& d) { return py::object(fromJson(descriptorToJson(d))["labelling"]); })
      .def("to_dict", [](const ShapeDescriptor& d) { return fromJson(descriptorToJson(d)); })
      .def("to_json", [](const ShapeDescriptor& d) { return descriptorToJson(d); })
      .def_static("from_dict", [](const py::dict& d) { return descriptorFromDict(d); }, py::arg("d"))
      .def_static("from_json", [](const std::string& s) { return descriptorFromJson(s); }, py::arg("text"))
      .def("__eq__", [](const ShapeDescriptor& a, const ShapeDescriptor& b) {
        return descriptorToJson(a) == descriptorToJson(b);
      })
      .def(py::pickle([](const ShapeDescriptor& d) { return descriptorToJson(d); },
                      [](const std::string& s) { return descriptorFromJson(s); }))
      .def("__repr__", [](const ShapeDescriptor& d) { return "<conformod.Descriptor " + descriptorToJson(d) + ">"; });
}

void registerComparisonClass(py::module_& m) {
  py::class_<ShapeComparison>(m, "Comparison", "Distance and equivalence verdict of two descriptors (compare()).")
      .def_readonly("distance", &ShapeComparison::distance)
      .def_property_readonly("distance_bounds",
                             [](const ShapeComparison& c) { return py::make_tuple(c.distanceBounds.lo, c.distanceBounds.hi); })
      .def_property_readonly("equivalent",
                             [](const ShapeComparison& c) { return py::object(fromJson(comparisonToJson(c, &keywordName))["equivalent"]); },
                             "True / False / None (undecided), as the CLI's JSON")
      .def_property_readonly("verdict", [](const ShapeComparison& c) { return toString(c.equivalent); })
      .def_readonly("rigorous", &ShapeComparison::rigorous)
      .def_property_readonly("of", [](const ShapeComparison& c) { return toString(c.of); },
                             "'smooth' or 'mesh': what the verdict is about")
      .def_property_readonly("reason", [](const ShapeComparison& c) { return explanation(c, &keywordName); },
                             "why the verdict is what it is, and what could decide it when undecided")
      .def_property_readonly("metric", [](const ShapeComparison& c) { return toString(c.metric); })
      .def_property_readonly(
          "correspondence",
          [](const ShapeComparison& c) {
            py::list out;
            for (const auto& p : c.correspondence) out.append(py::make_tuple(p.a, p.b, p.role));
            return out;
          },
          "matched metric: [(A's loop min_vertex, B's loop min_vertex, A's role), ...] of the closest correspondence")
      .def_readonly("mirrored", &ShapeComparison::mirrored, "matched metric: B matches A's mirror image")
      .def("to_dict", [](const ShapeComparison& c) { return fromJson(comparisonToJson(c, &keywordName)); })
      .def("__repr__", [](const ShapeComparison& c) { return "<conformod.Comparison " + comparisonToJson(c, &keywordName) + ">"; });
}

/// describe, distance, compare, content_hash, index_entry.
void registerShapeFunctions(py::module_& m) {
  m.def(
      "describe",
      [m](const py::object& x, const py::object& F, const CornersArg& corners, double refineTo, int maxVertices) {
        if (!F.is_none())
          return m.attr("module")(x, F, py::arg("corners") = py::cast(corners), py::arg("refine_to") = refineTo,
                                  py::arg("max_vertices") = maxVertices, py::arg("sampling_uncertainty") = true)
              .attr("descriptor")
              .cast<ShapeDescriptor>();
        if (isFileSystemPath(x)) return describePath(fileSystemPath(x), corners, refineTo, maxVertices).descriptor;
        return asDescriptor(x);
      },
      py::arg("x"), py::arg("F") = py::none(), py::kw_only(), py::arg("corners") = py::none(),
      py::arg("refine_to") = 0.0, py::arg("max_vertices") = 3'000'000,
      "The shape descriptor of: a mesh file path (the CLI's computation), arrays describe(V, F, corners=...), a "
      "ModuleResult (its .descriptor), or a descriptor dict (Descriptor.from_dict).");

  m.def(
      "distance",
      [](const py::object& a, const py::object& b, const std::string& metric) {
        return shapeDistance(asDescriptor(a), asDescriptor(b), distanceMetricFromString(metric));
      },
      py::arg("a"), py::arg("b"), py::arg("metric") = "auto",
      "Distance of two descriptors (or anything describe() takes) of the same class: metric 'auto' (default: "
      "'matched', labelling-free, for circle domains with >= 3 loops; 'log', |log h1 - log h2|, otherwise) or any "
      "other metric name the library knows ('matched', 'log', 'l2', 'hyperbolic'). "
      "Raises InvalidRequestError for different classes or an unknown metric.");

  m.def(
      "compare",
      [](const py::object& a, const py::object& b, double tolerance, const std::string& metric, double allowance,
         const std::string& of) {
        const ComparisonOptions o = comparisonOptions(metric, tolerance, allowance, of);
        const ShapeDescriptor da = asDescriptor(a), db = asDescriptor(b);
        return compareShapes(da, db, o);
      },
      py::arg("a"), py::arg("b"), py::kw_only(), py::arg("tolerance") = 0.05, py::arg("metric") = "auto",
      py::arg("allowance") = 0.0, py::arg("of") = "smooth",
      "`conformod compare`'s verdict: .equivalent is False when the brackets are disjoint, True when they overlap "
      "within `tolerance`, None (undecided) otherwise. of='smooth' (default): about the smooth surfaces the meshes "
      "sample (brackets widened by the descriptors' sampling uncertainty; undecided without it); of='mesh': about "
      "the meshes (rigorous for quadrilaterals, annuli, tori). .of says which.");

  m.def(
      "content_hash", [](const py::object& path) { return hashFile(fileSystemPath(path)).hex(); }, py::arg("path"),
      "The index's key of a file: FNV-1a 64 of its bytes, 16 hex digits.");

  m.def(
      "index_entry",
      [](const py::object& path, const CornersArg& corners, double refineTo, int maxVertices, bool errorEstimate) {
        const std::string p = fileSystemPath(path);
        const auto c = cornersOf(corners);
        std::string json;
        {
          py::gil_scoped_release release;
          json = entryToJson(computeIndexEntry(p, c, refineTo, maxVertices, errorEstimate));
        }
        return fromJson(json);
      },
      py::arg("path"), py::kw_only(), py::arg("corners") = py::none(), py::arg("refine_to") = 0.0,
      py::arg("max_vertices") = 3'000'000, py::arg("error_estimate") = true,
      "One file's index row as a dict (the computation of `index add`, on any machine); never raises for a bad "
      "file: it comes back with status 'error'. Index.commit() stores it.");
}

/// CornersFile and IndexTask (Index.prepare's result).
void registerIndexInputs(py::module_& m) {
  py::class_<CornersFile>(m, "CornersFile", "Per-file quadrilateral corners for Index.add (corners_file.h).")
      .def_static("read", [](const py::object& path) { return CornersFile::read(fileSystemPath(path)); }, py::arg("path"))
      .def_static("parse", &CornersFile::parse, py::arg("text"), py::arg("source_name") = "<string>")
      .def("find",
           [](const CornersFile& f, const py::object& path) -> py::object {
             const auto* c = f.find(fileSystemPath(path));
             if (!c) return py::none();
             return py::str(cornerListToString(*c));
           }, py::arg("path"), "'auto', 'p1,p2,p3,p4', or None when no line matches")
      .def("__len__", &CornersFile::size);

  py::class_<PreparedTask>(m, "IndexTask", "One file prepared by Index.prepare(); commit it with Index.commit().")
      .def_property_readonly("path", [](const PreparedTask& t) { return t.task.path; })
      .def_property_readonly("open_path", [](const PreparedTask& t) { return t.task.entry.path; },
                             "the absolute path a worker should open")
      .def_property_readonly("corners", [](const PreparedTask& t) -> py::object {
        if (!t.task.corners) return py::none();
        return py::str(cornerListToString(t.task.corners));
      })
      .def_property_readonly("refine_to", [](const PreparedTask& t) { return t.refineTo; })
      .def_property_readonly("max_vertices", [](const PreparedTask& t) { return t.maxVertices; })
      .def_property_readonly("error_estimate", [](const PreparedTask& t) { return t.errorEstimate; })
      .def_property_readonly("readable", [](const PreparedTask& t) { return t.task.readable; })
      .def_property_readonly("content_hash", [](const PreparedTask& t) { return t.task.entry.contentHash; })
      .def_property_readonly("bytes", [](const PreparedTask& t) { return t.task.entry.fileBytes; })
      .def_property_readonly("done", [](const PreparedTask& t) -> py::object {
        if (!t.task.done) return py::none();
        return outcomeDict(*t.task.done);
      }, "the outcome dict when nothing needs computing (already indexed), else None");
}

/// Index.add, prepare, commit.
void defineIndexAdding(py::class_<PyIndex>& index) {
  index
      .def(
          "add",
          [](PyIndex& self, const py::object& paths, int jobs, const py::object& label, const py::object& cornersFile,
             double refineTo, int maxVertices, const py::object& progress, bool errorEstimate) {
            const auto files = pathList(paths);
            const auto corners = cornersFileOf(cornersFile);
            IndexAddOptions o = addOptions(label, corners.get(), refineTo, maxVertices, errorEstimate);
            o.jobs = jobs;
            std::atomic<bool> interrupted{false};
            o.cancel = &interrupted;
            std::optional<py::error_already_set> callbackError;
            // Called from worker threads one at a time; the GIL is taken only here.
            o.progress = [&](const IndexProgress& p) {
              py::gil_scoped_acquire gil;
              if (PyErr_CheckSignals() != 0) {
                PyErr_Clear();
                interrupted = true;
              }
              if (progress.is_none() || callbackError) return;
              try {
                progress(p.done, p.total, outcomeDict(*p.last));
              } catch (py::error_already_set& e) {
                callbackError = std::move(e);
                interrupted = true;
              }
            };
            IndexAddSummary summary;
            {
              py::gil_scoped_release release;
              summary = self.get().add(files, o);
            }
            if (callbackError) throw *callbackError;
            if (interrupted) {
              PyErr_SetNone(PyExc_KeyboardInterrupt);
              throw py::error_already_set();
            }
            py::dict out = fromJson(addSummaryToJson(summary));
            out["jobs"] = jobs;
            return out;
          },
          py::arg("paths"), py::kw_only(), py::arg("jobs") = 1, py::arg("label") = py::none(),
          py::arg("corners_file") = py::none(), py::arg("refine_to") = 0.0, py::arg("max_vertices") = 3'000'000,
          py::arg("progress") = py::none(), py::arg("error_estimate") = true, kAddDoc)
      .def(
          "prepare",
          [](PyIndex& self, const py::object& path, const py::object& label, const py::object& cornersFile,
             double refineTo, int maxVertices, bool errorEstimate) {
            const auto corners = cornersFileOf(cornersFile);
            const IndexAddOptions o = addOptions(label, corners.get(), refineTo, maxVertices, errorEstimate);
            PreparedTask t;
            t.label = o.label;
            t.refineTo = refineTo;
            t.maxVertices = maxVertices;
            t.errorEstimate = errorEstimate;
            const std::string p = fileSystemPath(path);
            py::gil_scoped_release release;
            t.task = self.get().prepare(p, o);
            return t;
          },
          py::arg("path"), py::kw_only(), py::arg("label") = py::none(), py::arg("corners_file") = py::none(),
          py::arg("refine_to") = 0.0, py::arg("max_vertices") = 3'000'000, py::arg("error_estimate") = true,
          "First half of add() for one file (ShapeIndex::prepare): hashes it; .done is the outcome when it is "
          "already indexed, else compute index_entry(task.open_path, corners=task.corners, ...) anywhere and "
          "commit() it.")
      .def(
          "commit",
          [](PyIndex& self, const PreparedTask& t, const py::object& entry) {
            IndexEntry e = entryFromJson(py::isinstance<py::str>(entry) ? entry.cast<std::string>() : toJson(entry));
            IndexAddOptions o;
            o.label = t.label;
            std::optional<IndexAddOutcome> out;
            {
              py::gil_scoped_release release;
              out = self.get().commit(t.task, std::move(e), o);
            }
            return outcomeDict(*out);
          },
          py::arg("task"), py::arg("entry"),
          "Stores an entry computed by index_entry() (dict or JSON) for a prepared task, in one transaction, with "
          "add()'s rules. Returns the outcome dict {path, status, id, message, seconds}.");
}

/// Index.query, classify, list, get, descriptor, stats, matrix, len, iteration.
void defineIndexQueries(py::class_<PyIndex>& index) {
  index
      .def(
          "query",
          [](const PyIndex& self, const py::object& x, int k, const std::string& metric, double tolerance,
             double allowance, const CornersArg& corners, double refineTo, const std::string& of) {
            const ComparisonOptions o = comparisonOptions(metric, tolerance, allowance, of);
            const auto [q, hash] = queryOf(self, x, corners, refineTo);
            std::vector<Neighbour> ns;
            {
              py::gil_scoped_release release;
              ns = self.get().nearest(q, k, o);
            }
            return neighbourList(ns);
          },
          py::arg("x"), py::kw_only(), py::arg("k") = 5, py::arg("metric") = "auto", py::arg("tolerance") = 0.05,
          py::arg("allowance") = 0.0, py::arg("corners") = py::none(), py::arg("refine_to") = 0.0,
          py::arg("of") = "smooth",
          "The k nearest entries of the same class (`index query --json`'s neighbours): x a mesh path (its indexed "
          "row is reused) or anything describe() takes.")
      .def(
          "classify",
          [](const PyIndex& self, const py::object& x, int k, const std::string& metric, double tolerance,
             double allowance, const CornersArg& corners, double refineTo, bool includeSelf, const std::string& of) {
            const ComparisonOptions o = comparisonOptions(metric, tolerance, allowance, of);
            const auto [q, hash] = queryOf(self, x, corners, refineTo);
            std::optional<Classification> c;
            {
              py::gil_scoped_release release;
              c = self.get().classify(q, k, o, includeSelf ? "" : hash);
            }
            py::dict out;
            out["label"] = c->label;
            out["votes"] = c->votes;
            out["tally"] = c->tally;
            out["neighbours"] = neighbourList(c->neighbours);
            return out;
          },
          py::arg("x"), py::kw_only(), py::arg("k") = 5, py::arg("metric") = "auto", py::arg("tolerance") = 0.05,
          py::arg("allowance") = 0.0, py::arg("corners") = py::none(), py::arg("refine_to") = 0.0,
          py::arg("include_self") = false, py::arg("of") = "smooth",
          "k-NN label vote among labelled entries of x's class: {label, votes, tally, neighbours}. Entries with "
          "x's own content (x a path) do not vote unless include_self.")
      .def(
          "list",
          [](const PyIndex& self, const py::object& kind, const py::object& loops, const py::object& label,
             const py::object& ids) {
            py::list out;
            for (const IndexEntry& e : self.get().entries(filterOf(kind, loops, label, ids)))
              out.append(fromJson(entryToJson(e)));
            return out;
          },
          py::arg("kind") = py::none(), py::arg("loops") = py::none(), py::arg("label") = py::none(),
          py::arg("ids") = py::none(), "Entry dicts (`index list --json`), optionally filtered, in id order.")
      .def(
          "get",
          [](const PyIndex& self, long long id) -> py::object {
            const auto e = self.get().entry(id);
            if (!e) return py::none();
            return fromJson(entryToJson(*e));
          },
          py::arg("id"))
      .def("descriptor",
           [](const PyIndex& self, long long id) -> py::object {
             const auto e = self.get().entry(id);
             if (!e || !e->ok) return py::none();
             return py::cast(e->descriptor);
           }, py::arg("id"), "The Descriptor of entry `id` (None for error rows and unknown ids).")
      .def("stats", [](const PyIndex& self) { return fromJson(statsToJson(self.get().stats())); },
           "`index stats --json` as a dict.")
      .def(
          "matrix",
          [](const PyIndex& self, const std::string& metric, const py::object& kind, const py::object& loops,
             const py::object& label) {
            DistanceMatrix dm = self.get().matrix(filterOf(kind, loops, label, py::none()), distanceMetricFromString(metric));
            const auto n = static_cast<py::ssize_t>(dm.entries.size());
            py::array_t<double> D({n, n});
            std::copy(dm.distances.begin(), dm.distances.end(), D.mutable_data());
            std::vector<long long> ids;
            for (const auto& e : dm.entries) ids.push_back(e.id);
            return py::make_tuple(ids, D);
          },
          py::arg("metric") = "auto", py::arg("kind") = py::none(), py::arg("loops") = py::none(),
          py::arg("label") = py::none(), "(ids, D): pairwise distances of ok entries (NaN between classes).")
      .def("__len__", [](const PyIndex& self) { return self.get().size(); })
      .def("__iter__", [](const PyIndex& self) {
        py::list all;
        for (const IndexEntry& e : self.get().entries()) all.append(fromJson(entryToJson(e)));
        return py::iter(all);
      })
      .def("__repr__", [](const PyIndex& self) { return "<conformod.Index " + self.path + (self.index ? ">" : " (closed)>"); });
}

void registerIndexClass(py::module_& m) {
  py::class_<PyIndex> index(m, "Index",
                            "The SQLite shape index of `conformod index` (same file format): add, query, classify, "
                            "list, stats, iteration over entry dicts. Use as a context manager or call close().");
  index
      .def(py::init([](const py::object& path, bool readonly) {
             PyIndex i;
             i.path = fileSystemPath(path);
             i.index = std::make_unique<ShapeIndex>(i.path, readonly ? ShapeIndex::Mode::ReadOnly
                                                                     : ShapeIndex::Mode::CreateOrOpen);
             return i;
           }),
           py::arg("path"), py::arg("readonly") = false)
      .def_property_readonly("path", [](const PyIndex& i) { return i.path; })
      .def("close", [](PyIndex& i) { i.index.reset(); })
      .def("__enter__", [](PyIndex& i) -> PyIndex& { return i; }, py::return_value_policy::reference)
      .def("__exit__", [](PyIndex& i, const py::args&) { i.index.reset(); });
  defineIndexAdding(index);
  defineIndexQueries(index);
}

/// write_obj, circle_domain_mesh, subdivide.
void registerMeshUtilities(py::module_& m) {
  m.def(
      "write_obj",
      [](const py::object& path, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
        writeObj(fileSystemPath(path), V, F);
      },
      py::arg("path"), py::arg("V"), py::arg("F"), "Writes (V, F) as an OBJ file (atomically: temp file + rename).");
  m.def("circle_domain_mesh", &circleDomainMesh, py::arg("centers"), py::arg("radii"), py::arg("max_edge"),
        "Unit disk minus round holes (centres (x, y), radii), every boundary vertex on its circle, boundary edges of "
        "about max_edge.");
  m.def(
      "subdivide",
      [](Eigen::MatrixX3d V, Eigen::MatrixX3i F) {
        subdivideMidpoint(V, F);
        return py::make_tuple(V, F);
      },
      py::arg("V"), py::arg("F"), "Midpoint (1-to-4) subdivision: same surface, old ids kept, new vertices appended.");
}

}  // namespace

void registerShapeBindings(py::module_ m) {
  registerDescriptorClass(m);
  registerComparisonClass(m);
  registerShapeFunctions(m);
  registerIndexInputs(m);
  registerIndexClass(m);
  registerMeshUtilities(m);
}
