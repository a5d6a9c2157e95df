#pragma once
/// \file outward_rounding.h
/// Bounds on exact real results from IEEE-754 double arithmetic in round-to-nearest, without changing the
/// rounding mode. If r = fl(x ∘ y) for a correctly rounded operation (+, −, ×, ÷, sqrt), the exact result lies
/// in [pred(r), succ(r)]; roundedDown/roundedUp return numbers at or beyond those neighbours (r ∓ (|r|·2⁻⁵² +
/// 2⁻¹⁰⁷⁴): at least one ulp, also for subnormal results). Used to make the module brackets rigorous.

#include "conformod/invariants/planar_map.h"

namespace conformod {

/// A number <= every real that rounds to r (r finite). NaN or −inf stays so.
double roundedDown(double r);
/// A number >= every real that rounds to r.
double roundedUp(double r);

/// Lower bound of exp(x) for exact x: glibc's exp is accurate to 1 ulp; two ulps are subtracted.
double expDown(double x);
double expUp(double x);

/// An enclosure of 2π.
Interval twoPiEnclosure();

}  // namespace conformod
