#pragma once
/// \file error_estimate.h
/// Richardson estimate of a discretisation error from two solves: on the mesh (mesh size h) and on a subdivision of
/// it (h/2: the midpoint one keeps the piecewise-linear surface, the interpolatory one the smooth surface sampled). If the error of a
/// quantity behaves like C h^p, then x_h − x* ≈ (x_h − x_{h/2}) · 2^p / (2^p − 1), and the extrapolated value
/// is x* ≈ x_{h/2} + (x_{h/2} − x_h) / (2^p − 1). Used for the circle-domain invariants (order ≈ 2 under
/// interpolatory subdivision), which have no rigorous bracket; validated against exact domains in the tests.

#include <cmath>

namespace conformod {

struct RichardsonEstimate {
  double extrapolated = 0;  ///< x_{h/2} + (x_{h/2} − x_h) / (2^p − 1)
  double coarseError = 0;   ///< estimate of |x_h − x*|:     safety · |x_h − x_{h/2}| · 2^p / (2^p − 1)
  double fineError = 0;     ///< estimate of |x_{h/2} − x*|: safety · |x_h − x_{h/2}| / (2^p − 1)
};

/// \param coarse the value on the mesh, \param fine the value on its subdivision,
/// \param order p > 0 of the error in the mesh size, \param safety factor >= 1 applied to both error estimates.
inline RichardsonEstimate richardson(double coarse, double fine, double order, double safety = 1) {
  const double twoP = std::pow(2.0, order);
  const double diff = fine - coarse;
  return {fine + diff / (twoP - 1), safety * std::fabs(diff) * twoP / (twoP - 1), safety * std::fabs(diff) / (twoP - 1)};
}

}  // namespace conformod
