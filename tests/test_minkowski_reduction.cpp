// Minkowski reduction of Im Ω at genus 4 and 5 (invariants/siegel_reduction.h, docs/period-matrices.md "Siegel
// reduction"): Minkowski's conditions checked by brute force, independently of the enumeration the reduction uses;
// and the canonical form: random unimodular conjugates of one Y reduce to the same Y up to the signs of the basis
// vectors. With the LLL step that g >= 4 had before (δ = 0.99), 31 of the first test's 80 trials violate Minkowski's
// conditions and the second test fails (two forms from one Y, in 2 of its 20 trials): measured.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numeric>
#include <random>
#include <algorithm>
#include <vector>

#include "conformod/invariants/siegel_reduction.h"

using namespace conformod;

namespace {

/// A random positive definite g by g form AᵀA (A = 2I + noise) seen in a random unimodular basis U.
Eigen::MatrixXd skewedForm(std::mt19937& rng, int g, Eigen::MatrixXd* reducedBase = nullptr) {
  std::uniform_real_distribution<double> unit(-1, 1);
  Eigen::MatrixXd A(g, g);
  for (int i = 0; i < g * g; ++i) A(i / g, i % g) = unit(rng);
  A += 2 * Eigen::MatrixXd::Identity(g, g);
  if (reducedBase) *reducedBase = A.transpose() * A;
  Eigen::MatrixXi U = Eigen::MatrixXi::Identity(g, g);
  for (int k = 0; k < 3 * g; ++k) {
    const int i = static_cast<int>(rng() % g), j = static_cast<int>(rng() % g);
    if (i != j) U.col(i) += (static_cast<int>(rng() % 5) - 2) * U.col(j);
  }
  return U.cast<double>().transpose() * A.transpose() * A * U.cast<double>();
}

Eigen::MatrixXcd periodMatrix(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y) {
  Eigen::MatrixXcd omega(Y.rows(), Y.cols());
  omega.real() = X;
  omega.imag() = Y;
  return omega;
}

/// Minkowski's definition over the box [−r, r]^g: xᵀYx ≥ Y_kk whenever gcd(x_k, ..., x_g) = 1. Returns the number
/// of violations. (For g ≤ 4 the conditions with entries in {−1, 0, 1} are all of Minkowski's, for g = 5 entries
/// up to 2 are needed; r = 3 covers both.)
int minkowskiViolations(const Eigen::MatrixXd& Y, int r) {
  const int g = static_cast<int>(Y.rows()), side = 2 * r + 1;
  int total = 1, violations = 0;
  for (int k = 0; k < g; ++k) total *= side;
  Eigen::VectorXi x(g);
  for (int code = 0; code < total; ++code) {
    for (int k = 0, c = code; k < g; ++k, c /= side) x[k] = c % side - r;
    const Eigen::VectorXd xd = x.cast<double>();
    const double value = xd.dot(Y * xd);
    for (int k = 0; k < g; ++k) {
      int gcd = 0;
      for (int j = k; j < g; ++j) gcd = std::gcd(gcd, x[j]);
      if (gcd == 1 && value < Y(k, k) * (1 - 1e-10)) ++violations;
    }
  }
  return violations;
}

/// Whether Y and Z agree up to the signs of the basis vectors: |Y_ij| = |Z_ij| to 1e-9 of the largest entry (the
/// conjugates' rounding).
bool sameUpToSigns(const Eigen::MatrixXd& Y, const Eigen::MatrixXd& Z) {
  return (Y.cwiseAbs() - Z.cwiseAbs()).cwiseAbs().maxCoeff() <= 1e-9 * Y.cwiseAbs().maxCoeff();
}

}  // namespace

TEST(MinkowskiReduction, GenusFourAndFiveImaginaryPartsSatisfyMinkowskisConditions) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int g : {4, 5}) {
    for (int trial = 0; trial < 40; ++trial) {
      const Eigen::MatrixXd Y0 = skewedForm(rng, g);
      Eigen::MatrixXd X0(g, g);
      for (int i = 0; i < g; ++i)
        for (int j = 0; j <= i; ++j) X0(i, j) = X0(j, i) = unit(rng) / 2;
      const Eigen::MatrixXcd omega = periodMatrix(X0, Y0);
      const SiegelReduction r = reduceSiegel(omega);
      EXPECT_EQ(minkowskiViolations(r.omega.imag(), 3), 0) << "g " << g << " trial " << trial;
      EXPECT_LT((r.omega.real().array().abs() - 0.5).maxCoeff(), 1e-9);
      EXPECT_GE(std::abs(r.omega(0, 0)), 1 - 1e-9);
      EXPECT_LT((applySymplectic(r.transform, omega) - r.omega).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}

// Ω = iY with Y ≥ 2I has |Ω_11| ≥ 1 and Re Ω = 0 after any basis change, so the reduction is Minkowski's reduction
// of Y alone: ten random unimodular conjugates of one Y give one Y up to signs (generic Y: unique successive
// choices).
TEST(MinkowskiReduction, ConjugatesOfOneFormReduceToOneForm) {
  std::mt19937 rng(3);
  for (int g : {4, 5}) {
    for (int trial = 0; trial < 10; ++trial) {
      Eigen::MatrixXd base;
      skewedForm(rng, g, &base);
      base *= 2 / Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(base).eigenvalues()[0];  // λ_min 2: |Ω_11| >= 2
      std::vector<Eigen::MatrixXd> distinct;
      for (int c = 0; c < 10; ++c) {
        Eigen::MatrixXi U = Eigen::MatrixXi::Identity(g, g);
        for (int k = 0; k < 3 * g; ++k) {
          const int i = static_cast<int>(rng() % g), j = static_cast<int>(rng() % g);
          if (i != j) U.col(i) += (static_cast<int>(rng() % 5) - 2) * U.col(j);
        }
        const Eigen::MatrixXd Y = U.cast<double>().transpose() * base * U.cast<double>();
        const SiegelReduction r = reduceSiegel(periodMatrix(Eigen::MatrixXd::Zero(g, g), Y));
        EXPECT_LT(r.omega.real().cwiseAbs().maxCoeff(), 1e-9);
        const Eigen::MatrixXd reduced = r.omega.imag();
        if (std::none_of(distinct.begin(), distinct.end(), [&](const auto& d) { return sameUpToSigns(d, reduced); }))
          distinct.push_back(reduced);
      }
      EXPECT_EQ(distinct.size(), 1u) << "g " << g << " trial " << trial;
    }
  }
}
