#pragma once
/// \file interval_scan.h
/// Two descriptors' per-entry intervals compared entry by entry: the range of their Euclidean distance and the
/// scan behind an interval verdict (the first disjoint entry, else the widest hull). Used by shape_distance.cpp
/// and spectrum_distance.cpp.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "conformod/invariants/planar_map.h"

namespace conformod {

/// The range of sqrt(Σ (x_i − y_i)²) over x_i ∈ a[i], y_i ∈ b[i]: it separates per entry.
inline Interval separableDistanceRange(const std::vector<Interval>& a, const std::vector<Interval>& b) {
  double minSq = 0, maxSq = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double gap = std::max({0.0, a[i].lo - b[i].hi, b[i].lo - a[i].hi});
    const double spread = std::max(a[i].hi - b[i].lo, b[i].hi - a[i].lo);
    minSq += gap * gap;
    maxSq += spread * spread;
  }
  return {std::sqrt(minSq), std::sqrt(maxSq)};
}

struct IntervalScan {
  std::size_t disjoint;  ///< the first entry whose intervals are disjoint; the entry count if none
  double gap = 0;        ///< that entry's gap
  std::size_t widest = 0;
  double widestHull = 0;  ///< the widest hull of an entry's two intervals, up to the first disjoint entry
  bool overlaps(std::size_t n) const { return disjoint == n; }
};

/// Scans entry by entry and stops at the first disjoint pair.
inline IntervalScan scanIntervals(const std::vector<Interval>& a, const std::vector<Interval>& b) {
  IntervalScan s{a.size()};
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].hi < b[i].lo || b[i].hi < a[i].lo) {
      s.disjoint = i;
      s.gap = std::max(b[i].lo - a[i].hi, a[i].lo - b[i].hi);
      return s;
    }
    const double hull = std::max(a[i].hi, b[i].hi) - std::min(a[i].lo, b[i].lo);
    if (!(hull <= s.widestHull)) {
      s.widestHull = hull;
      s.widest = i;
    }
  }
  return s;
}

}  // namespace conformod
