#include "conformod/invariants/exact_moduli.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "conformod/errors.h"

namespace conformod {

double quadrilateralModuleOfCircle(const std::vector<double>& angles) {
  if (angles.size() != 4) throw InvalidRequestError("circle quadrilateral needs four angles");
  std::array<std::complex<double>, 4> z;
  for (int k = 0; k < 4; ++k) z[k] = std::polar(1.0, angles[k]);
  const double c = std::abs(z[0] - z[2]) * std::abs(z[1] - z[3]) / (std::abs(z[0] - z[1]) * std::abs(z[2] - z[3]));
  const double r = 1 / std::sqrt(c);
  return std::comp_ellint_1(std::sqrt(1 - r * r)) / std::comp_ellint_1(r);
}

double revolutionAnnulusModule(double conformalLength) { return std::exp(-conformalLength); }

double cylinderModule(double R, double H) { return revolutionAnnulusModule(H / R); }

double coneFrustumModule(double R1, double R2, double L) { return std::pow(R1 / R2, L / (R2 - R1)); }

double catenoidModule(double c, double H) { return revolutionAnnulusModule(2 * H / c); }

double eccentricAnnulusModule(double c, double rho) {
  const double b = 1 - c * c + rho * rho;
  return (b - std::sqrt(b * b - 4 * rho * rho)) / (2 * rho);
}

std::complex<double> exactTorusOfRevolution(double R, double r) {
  const double s = std::sqrt(R * R - r * r) / r;
  return {0.0, std::max(s, 1 / s)};
}

}  // namespace conformod
