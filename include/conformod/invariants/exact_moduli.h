#pragma once
/// \file exact_moduli.h
/// Closed-form conformal moduli of model surfaces (docs/math.md: the "Exact answers" of each section): the values tests, benchmarks
/// and `conformod generate` compare computed moduli against. Pure formulas, no meshes.

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

namespace conformod {

/// Quadrilateral module h of the unit disk (or any round disk) with marked boundary points at the four given angles
/// (radians, in cyclic order): with the cross-ratio c = |z1−z3||z2−z4| / (|z1−z2||z3−z4|) and r = 1/√c,
/// h = K'(r)/K(r), K the complete elliptic integral of the first kind (modulus r), K'(r) = K(√(1−r²)).
/// \throw InvalidRequestError unless angles.size() == 4.
double quadrilateralModuleOfCircle(const std::vector<double>& angles);

/// Annulus module of a surface of revolution whose profile has conformal length T = ∫ ds/ρ (arc length s, distance
/// ρ to the axis): r = e^{−T}.
double revolutionAnnulusModule(double conformalLength);
/// Circular cylinder of radius R and height H: r = e^{−H/R}.
double cylinderModule(double R, double H);
/// Cone frustum with radii R1 < R2 and slant length L: r = (R1/R2)^{L/(R2−R1)}.
double coneFrustumModule(double R1, double R2, double L);
/// Catenoid ρ(z) = c cosh(z/c) over z ∈ [−H, H]: r = e^{−2H/c}.
double catenoidModule(double c, double H);

/// Annulus module of the unit disk minus one round hole with centre at distance c from 0 and radius ρ
/// (c + ρ < 1): r = [b − √(b² − 4ρ²)] / (2ρ), b = 1 − c² + ρ² (the textbook form; invariants/mobius.h computes
/// the same radius in a cancellation-free form).
double eccentricAnnulusModule(double c, double rho);

/// τ of the smooth torus of revolution with ring radius R and tube radius r < R, reduced: i·max(s, 1/s),
/// s = √(R² − r²)/r.
std::complex<double> exactTorusOfRevolution(double R, double r);

/// Period matrices of Silhol's square-tiled genus-2 surfaces (square_tiled_generators.h), up to Sp(4, Z):
/// "L3": (i/3)[[5, −4], [−4, 5]]; "S4": ⅓[[−2 + 2√2 i, 1 − √2 i], [1 − √2 i, −2 + 2√2 i]];
/// "S6": (i/√3)[[2, −1], [−1, 2]]. \throw InvalidRequestError for another name.
Eigen::MatrixXcd exactSilholPeriodMatrix(const std::string& name);

}  // namespace conformod
