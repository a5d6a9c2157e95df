#pragma once
/// \file estimate_stop_rule.h
/// When the error estimate's fine solves may stop (circle_domain_estimate.h, and the hyperbolic lengths' estimate).
///
/// An estimate from two solves, on the mesh (x_h, converged) and on its subdivision (x_{h/2}), reports
/// ~|x_h − x_{h/2}|. The fine solve only needs x_{h/2} to be far more accurate than that difference: stopped at a
/// Newton iterate x_k with iteration error e_k = |x_k − x*|, the reported difference moves by at most e_k. The rule
/// stops once every quantity has e_k <= fraction · |x_k − reference| (reference = x_h), so the estimate changes by
/// at most that fraction of itself (default 1e-3).
///
/// e_k is not known; it is estimated a posteriori from two consecutive iterates. Once Newton contracts (residual
/// ratio ρ = ε_k / ε_{k−1} <= kMaxContraction), the error of a smooth function of the iterate contracts like the
/// residual, e_k ≈ ρ e_{k−1}, and e_{k−1} <= |x_k − x_{k−1}| + e_k, so e_k <= ρ / (1 − ρ) · |x_k − x_{k−1}| (the
/// standard bound of a contraction). On exact domains, where |x_h − x_{h/2}| is at rounding level, the rule never
/// holds before the solve's own tolerance, so the estimate there is unchanged.

#include <vector>

namespace conformod {

/// Fraction of the estimated difference the fine solve's remaining iteration error may reach.
// mutant stop-rule-300x-looser [^EstimateStopRule\.]: "kEstimateStopFraction = 1e-3" -> "kEstimateStopFraction = 0.3"
inline constexpr double kEstimateStopFraction = 1e-3;

class EstimateStopRule {
 public:
  /// Newton residual ratios above this are not yet in the contracting regime: no stop.
  static constexpr double kMaxContraction = 0.1;
  /// Iterates with a residual above this are not checked (the quantities may be costly, e.g. a layout).
  static constexpr double kCheckBelow = 1e-2;

  explicit EstimateStopRule(std::vector<double> reference, double fraction = kEstimateStopFraction)
      : reference_(std::move(reference)), fraction_(fraction) {}

  /// Whether the iterate with max-norm residual `residual` should be passed to converged() (the previous one
  /// is then the one the contraction is measured from).
  bool worthChecking(double residual) const { return residual <= kCheckBelow; }

  /// The quantities x (same layout as the reference) at the current iterate and its residual; true if the solve
  /// may stop here. Successive calls must be successive iterates.
  bool converged(const std::vector<double>& x, double residual);

 private:
  std::vector<double> reference_, previous_;
  double previousResidual_ = 0;
  double fraction_;
};

}  // namespace conformod
