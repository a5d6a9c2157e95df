#include "conformod/invariants/estimate_stop_rule.h"

#include <cmath>

namespace conformod {

bool EstimateStopRule::converged(const std::vector<double>& x, double residual) {
  bool stop = false;
  if (previous_.size() == x.size() && x.size() == reference_.size() && previousResidual_ > 0) {
    const double rho = residual / previousResidual_;
    if (rho <= kMaxContraction) {
      stop = true;
      for (std::size_t i = 0; i < x.size() && stop; ++i)
        stop = rho / (1 - rho) * std::abs(x[i] - previous_[i]) <= fraction_ * std::abs(x[i] - reference_[i]);
    }
  }
  previous_ = x;
  previousResidual_ = residual;
  return stop;
}

}  // namespace conformod
