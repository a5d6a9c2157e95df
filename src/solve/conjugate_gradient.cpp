#include "conformod/solve/conjugate_gradient.h"

#include <cmath>
#include <deque>

namespace conformod {

ConjugateGradientReport conjugateGradient(const LinearOperator& A, const LinearOperator& M, Eigen::VectorXd b,
                                          Eigen::VectorXd& x, double energyAtStart,
                                          const ConjugateGradientOptions& options) {
  ConjugateGradientReport report;
  // Four vectors in all, with x: A p and M⁻¹ r are never needed at once (A p is used up in the updates before
  // M⁻¹ r is formed), so they share the buffer w.
  Eigen::VectorXd r = std::move(b), w, p;
  A(x, w);
  r -= w;
  M(r, w);
  p = w;
  double rz = r.dot(w);
  double energy = energyAtStart;
  std::deque<double> window;  // α_j (r_j, z_j) of the last `delay` steps: the energy each step removed
  double windowSum = 0;
  for (int k = 0; k < options.maxIterations; ++k) {
    if (!(rz > 0)) {  // the residual vanished (or lost positivity to rounding): x is the minimiser
      report.converged = true;
      report.relativeEnergyExcess = 0;
      break;
    }
    A(p, w);
    const double pq = p.dot(w);
    if (!(pq > 0)) break;
    const double alpha = rz / pq;
    x += alpha * p;
    r -= alpha * w;
    const double decrease = alpha * rz;
    energy -= decrease;
    window.push_back(decrease);
    windowSum += decrease;
    if (static_cast<int>(window.size()) > options.delay) {
      windowSum -= window.front();
      window.pop_front();
    }
    report.iterations = k + 1;
    report.relativeEnergyExcess = windowSum / std::abs(energy);
    if (static_cast<int>(window.size()) == options.delay &&
        windowSum <= options.relativeEnergyTolerance * std::abs(energy)) {
      report.converged = true;
      break;
    }
    M(r, w);
    const double rzNext = r.dot(w);
    p = w + (rzNext / rz) * p;
    rz = rzNext;
  }
  return report;
}

}  // namespace conformod
