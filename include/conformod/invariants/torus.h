#pragma once
/// \file torus.h
/// Conformal modulus τ of a closed genus-1 surface: the surface is conformally the flat torus C / (Z + τZ)
/// (Gu and Yau, *Global conformal surface parameterization*, 2003; docs/math.md "Tori").
///
/// Method: a homology basis (a, b) by tree–cotree; closed 1-forms with prescribed periods as P1 functions on
/// the surface cut along a and b with constant jumps (cut_forms.h); their harmonic representatives (one
/// factorization, two right-hand sides). For the flat torus with lattice (1, τ) the least Dirichlet energy of a
/// closed 1-form with periods p along a and q along b is E(p, q) = |pτ − q|² / Im τ, a quadratic form M(p, q)
/// of determinant 1. The discrete energies give the quadratic form M_h ≥ M; τ is the point of the upper half
/// plane whose form is proportional to M_h, τ = (−M12 + i√det M_h) / M22, i.e. the period ratio ∫_b φ / ∫_a φ of
/// the discrete holomorphic form φ = ω + i*ω.
///
/// Enclosure (rigorous for the piecewise-linear surface, docs/math.md "Rigorous bounds"): every discrete energy is
/// an upper bound of the smooth minimum, so |pτ − q|² ≤ E_h(p, q) Im τ for every real (p, q), i.e. the form of
/// τ is below the discrete one, M(τ) ≤ M_h. That set is exactly a disk, with diameter from
/// (−M12 + i)/M22 to (−M12 + i det M_h)/M22 (period_matrix.h); the box around it contains τ.
///
/// Reduction: `tauOriented` is in the standard fundamental domain −½ ≤ Re τ < ½, |τ| ≥ 1, with Re τ ≤ 0 when
/// |τ| = 1 (the orientation of the faces decides between τ and its mirror image −τ̄). `tau` identifies mirror
/// images (a mesh's face orientation is arbitrary, like the other invariants' labellings): 0 ≤ Re τ ≤ ½, |τ| ≥ 1.
/// The box is in the basis that reduces the point estimate (for `tau`, mirrored with it when Re τ < 0); when
/// the box crosses the boundary of the fundamental domain, the true reduced value may be the image of a point
/// of the box under z ↦ z ± 1 or z ↦ −1/z (compareShapes accounts for that).

#include <array>
#include <complex>
#include <vector>

#include "conformod/invariants/planar_map.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

struct TorusOptions {
  /// Refine by 1-to-4 midpoint subdivision until max(box widths) / Im τ <= refineTolerance. 0: none.
  double refineTolerance = 0;
  int maxVertices = 3'000'000;
};

struct TorusResult {
  std::complex<double> tau;          ///< mirror images identified: 0 ≤ Re τ ≤ ½, |τ| ≥ 1
  std::complex<double> tauOriented;  ///< −½ ≤ Re τ < ½, |τ| ≥ 1 (Re τ ≤ 0 on |τ| = 1), for the face orientation
  Interval re, im;                   ///< box containing τ (mirror-identified frame): rigorous for the PL surface
  Interval reOriented;               ///< Re range of the same box in tauOriented's frame (Im range: im)
  /// Unreduced modulus ∫_b φ / ∫_a φ of the holomorphic form in the tree–cotree basis (a, b), with b oriented so
  /// that Im > 0; periods of φ normalised to ∫_a φ = 1.
  std::complex<double> tauUnreduced;
  /// (α, β, γ, δ) in SL(2, Z) with tauOriented = (α τ_u + β) / (γ τ_u + δ), τ_u = tauUnreduced.
  std::array<int, 4> reduction{1, 0, 0, 1};
  /// Discrete energies E_h(p, q) for (p, q) = (0,1), (1,0), (1,1), (1,−1) in the reduced basis (with rounding margin).
  std::array<double, 4> energies{};
  /// Homology basis as vertex cycles (internal ids of the input mesh, first vertex not repeated).
  std::vector<int> loopA, loopB;
  /// The surface cut open along a and b (seam vertices duplicated) with flat-torus coordinates: the lattice is
  /// (1, tauOriented). map.V is #V'' by 3 (for the intrinsic entry point: the flat image itself, z = 0), `cutVertex` names the vertex of
  /// the (possibly refined) mesh each row came from.
  PlanarMap map;
  std::vector<int> cutVertex;
  int vertices = 0;                  ///< vertices of the mesh the result was computed on (after refinement)
  int refinementRounds = 0;
  bool refinementLimited = false;
  FactorizationStats solver;
};

/// A box [re] × [im] of the upper half plane.
struct TauBox {
  Interval re, im;
};

/// τ of the embedded closed genus-1 mesh. \throw TopologyError unless the mesh is one closed surface of genus 1;
/// NumericalError if a solve fails.
TorusResult computeTorusModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const TorusOptions& options = {});

/// τ from connectivity and intrinsic edge lengths only (#E, indexed by conn's edges): e.g. an intrinsically flat
/// torus that has no embedding. Refinement splits every triangle at its edge midpoints in its own flat metric.
TorusResult computeTorusModule(const SurfaceMesh& conn, const Eigen::VectorXd& lengths, const TorusOptions& options = {});

/// Reduces τ (Im τ > 0) into the standard fundamental domain; `matrix` receives (α, β, γ, δ) with result
/// (α τ + β)/(γ τ + δ). mirror = true additionally maps Re τ < 0 to −τ̄.
std::complex<double> reduceModulus(std::complex<double> tau, bool mirror, std::array<int, 4>* matrix = nullptr);

/// Hyperbolic (Poincaré upper half plane) distance between two moduli, minimised over their images under
/// SL(2, Z) (and mirror images when mirror = true): the distance in the moduli space of tori.
double moduliDistance(std::complex<double> tau1, std::complex<double> tau2, bool mirror = true);

}  // namespace conformod
