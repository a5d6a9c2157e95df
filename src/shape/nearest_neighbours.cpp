// The shape index's queries over its rows: the k nearest entries (a scan of the numeric columns with a bounded
// heap), classification by their labels, and the distance matrix.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>

#include "conformod/shape/circle_domain_matching.h"
#include "index_database.h"

namespace conformod {

using detail::Statement;

namespace {
struct Candidate {
  double distance;
  long long id;
  bool operator<(const Candidate& o) const { return distance != o.distance ? distance < o.distance : id < o.id; }
};

std::vector<Candidate> nearestCandidates(sqlite3* db, const std::string& dbPath, const ShapeDescriptor& query, std::size_t k,
                                         DistanceMetric metric, const std::string& excludeHash,
                                         const EntryFilter& filter, bool labelledOnly) {
  EntryFilter f = filter;
  f.kind = query.kind;
  f.loops = query.loopCount;
  if (query.kind == ModuleKind::PeriodMatrix) f.genus = query.genus;
  detail::Where w = detail::whereOf(f);
  if (labelledOnly) w.sql += " AND label<>''";
  Statement s(db, dbPath, "SELECT id, content_hash, invariants, labelling FROM entries" + w.sql);
  for (std::size_t i = 0; i < w.texts.size(); ++i) s.bind(static_cast<int>(i + 1), w.texts[i]);
  // Max-heap of the k best so far: only the numeric columns are decoded for the scan.
  std::priority_queue<Candidate> best;
  ShapeDescriptor scratch;
  scratch.kind = query.kind;
  scratch.loopCount = query.loopCount;
  metric = resolvedMetric(metric, query);
  std::optional<MatchedDistance> matched;  // the query's orbit, built once
  if (metric == DistanceMetric::Matched) matched.emplace(query);
  auto distanceTo = [&](const ShapeDescriptor& d) {
    if (!matched) return shapeDistanceUnchecked(query, d, metric);
    // Entries no closer than the k-th best so far are pruned (+inf): they cannot enter the heap.
    return (*matched)(d, best.size() < k ? std::numeric_limits<double>::infinity() : std::nextafter(best.top().distance, INFINITY));
  };
  while (s.step()) {
    if (!excludeHash.empty() && s.text(1) == excludeHash) continue;
    s.doubles(2, scratch.invariants);
    if (scratch.invariants.size() != query.invariants.size()) continue;
    if (metric == DistanceMetric::Hyperbolic) {
      labellingFromJson(s.text(3), scratch);  // the lengths live in the labelling
      if (scratch.sortedHyperbolicLengths().empty()) continue;  // entries from before the hyperbolic lengths
    } else if (!query.reflectionSpectrum.empty()) {
      // A bordered period matrix's reflection spectrum lives there too. The energies' part of the distance is a
      // lower bound of the whole, so a row it already excludes is not decoded.
      scratch.reflectionSpectrum.clear();
      if (best.size() >= k && !(Candidate{distanceTo(scratch), s.integer(0)} < best.top())) continue;
      labellingFromJson(s.text(3), scratch);
    }
    const Candidate c{distanceTo(scratch), s.integer(0)};
    if (best.size() < k) best.push(c);
    else if (c < best.top()) {
      best.pop();
      best.push(c);
    }
  }
  std::vector<Candidate> out;
  while (!best.empty()) {
    out.push_back(best.top());
    best.pop();
  }
  std::reverse(out.begin(), out.end());
  return out;
}
}  // namespace

std::vector<Neighbour> ShapeIndex::nearest(const ShapeDescriptor& query, int k, const ComparisonOptions& options,
                                           const std::string& excludeHash, const EntryFilter& filter) const {
  if (k < 1) throw invalidValue({"k", std::to_string(k)}, "must be at least 1");
  validateDescriptor(query);
  std::vector<Candidate> found;
  {
    std::lock_guard<std::mutex> g(impl_->lock);
    found = nearestCandidates(impl_->db, impl_->path, query, static_cast<std::size_t>(k), options.metric, excludeHash, filter,
                              false);
  }
  std::vector<Neighbour> out;
  for (const Candidate& c : found) {
    auto e = entry(c.id);
    if (!e) continue;
    Neighbour n{std::move(*e), c.distance, {}};
    n.comparison = compareShapes(query, n.entry.descriptor, options);
    out.push_back(std::move(n));
  }
  return out;
}

Classification ShapeIndex::classify(const ShapeDescriptor& query, int k, const ComparisonOptions& options,
                                    const std::string& excludeHash) const {
  if (k < 1) throw invalidValue({"k", std::to_string(k)}, "must be at least 1");
  validateDescriptor(query);
  std::vector<Candidate> found;
  {
    std::lock_guard<std::mutex> g(impl_->lock);
    found = nearestCandidates(impl_->db, impl_->path, query, static_cast<std::size_t>(k), options.metric, excludeHash, {}, true);
  }
  if (found.empty())
    throw InvalidRequestError("the index has no labelled " + query.classKey() +
                              " entries to classify against (add entries with a label first)");
  Classification out;
  std::map<std::string, double> distanceSum;
  for (const Candidate& c : found) {
    auto e = entry(c.id);
    if (!e) continue;
    ++out.tally[e->label];
    distanceSum[e->label] += c.distance;
    Neighbour n{std::move(*e), c.distance, {}};
    n.comparison = compareShapes(query, n.entry.descriptor, options);
    out.neighbours.push_back(std::move(n));
  }
  for (const auto& [label, votes] : out.tally) {
    if (votes > out.votes || (votes == out.votes && distanceSum[label] < distanceSum[out.label])) {
      out.label = label;
      out.votes = votes;
    }
  }
  return out;
}

DistanceMatrix ShapeIndex::matrix(const EntryFilter& filter, DistanceMetric metric) const {
  EntryFilter f = filter;
  f.okOnly = true;
  DistanceMatrix m;
  m.entries = entries(f);
  const std::size_t n = m.entries.size();
  m.distances.assign(n * n, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < n; ++i) {
    const ShapeDescriptor& a = m.entries[i].descriptor;
    std::optional<MatchedDistance> matched;  // a's orbit, built once for its row
    if (resolvedMetric(metric, a) == DistanceMetric::Matched) matched.emplace(a);
    for (std::size_t j = i; j < n; ++j) {
      const ShapeDescriptor& b = m.entries[j].descriptor;
      if (a.classKey() != b.classKey()) continue;
      m.distances[i * n + j] = m.distances[j * n + i] =
          i == j ? 0.0 : matched ? (*matched)(b) : shapeDistanceUnchecked(a, b, metric);
    }
  }
  return m;
}

}  // namespace conformod
