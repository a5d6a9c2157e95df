#include "conformod/solve/outward_rounding.h"

#include <cmath>
#include <numbers>

#include "outward_interval.h"

namespace conformod {

double roundedDown(double r) { return outward::down(r); }
double roundedUp(double r) { return outward::up(r); }

// glibc documents exp as accurate to within 1 ulp in round-to-nearest; widening by two ulps (relative 2·2⁻⁵²,
// applied twice through down/up) stays on the safe side of that claim.
// mutant exp-down-unwidened [^BracketRounding\.]: "outward::down(outward::down(std::exp(x)))" -> "std::exp(x)"
double expDown(double x) { return outward::down(outward::down(std::exp(x))); }
double expUp(double x) { return outward::up(outward::up(std::exp(x))); }

Interval twoPiEnclosure() {
  constexpr double twoPi = 2 * std::numbers::pi;  // 2·fl(π) is exact; fl(π) is within half an ulp of π
  // mutant two-pi-upper-unwidened [^BracketRounding\.]: "outward::up(twoPi)" -> "twoPi"
  return {outward::down(twoPi), outward::up(twoPi)};
}

}  // namespace conformod
