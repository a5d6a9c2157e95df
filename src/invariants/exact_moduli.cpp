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

Eigen::MatrixXcd exactSilholPeriodMatrix(const std::string& name) {
  using C = std::complex<double>;
  const double r2 = std::sqrt(2.0), r3 = std::sqrt(3.0);
  Eigen::MatrixXcd m(2, 2);
  if (name == "L3") {
    m << C(0, 5.0 / 3), C(0, -4.0 / 3), C(0, -4.0 / 3), C(0, 5.0 / 3);
  } else if (name == "S4") {
    const C a(-2.0 / 3, 2 * r2 / 3), b(1.0 / 3, -r2 / 3);
    m << a, b, b, a;
  } else if (name == "S6") {
    m << C(0, 2 / r3), C(0, -1 / r3), C(0, -1 / r3), C(0, 2 / r3);
  } else {
    throw InvalidRequestError("no exact period matrix for '" + name + "' (L3, S4 or S6)");
  }
  return m;
}

}  // namespace conformod
