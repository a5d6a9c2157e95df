#pragma once
/// \file circle_domain_matching.h
/// The labelling-free ("matched") distance of two circle domains with n >= 3 loops (docs/verdicts.md).
///
/// A stored descriptor's invariant vector [r1, c2, r2, c3x, c3y, r3, ...] (mobius.h) determines its whole circle
/// domain: loop position 0 is the unit circle, 1 the circle of radius r1 at 0, 2 the circle of radius r2 at i·c2,
/// position k >= 3 the circle (c_kx + i c_ky, r_k). Every other normalisation, any loop o as outer, c as concentric
/// and a as axis, follows from it by Möbius maps (withInnerCircleAsOuter, then normalizeCircleDomainInOrder): no new
/// flow. In roles t = (o, c, a) the domain has the comparison coordinates
///   head(t) = (log r1, c2, log r2),   free(t) = {(x_j, y_j, log r_j) : j ∉ t}   (a set of n − 3 circles),
/// the Log metric's coordinates of the labelled vector (radii on a log scale).
///
/// Distance: d(A, B)² = min over role triples tA of A, tB of B, mirror m ∈ {id, conj} of B, and bijections π of the
/// free circles, of |head_A(tA) − head_B(tB)|² + Σ_j |free_A(tA)_j − m(free_B(tB))_π(j)|². Complex conjugation
/// (the mirror image: the same surface with its faces' orientation reversed) negates every free x in normalised
/// form; it is identified, as for tori. The minimum over both sides' labellings makes d symmetric (d(A,B) =
/// d(B,A): swapping A and B swaps the roles of tA and tB, and conj is an involution with |conj u − v| =
/// |u − conj v|), zero exactly when some correspondence of the loops maps one normalised domain onto the other
/// (or its mirror image), i.e. for conformally equivalent domains, and continuous in both descriptors (a minimum
/// over a fixed finite set of continuous functions): a tie of the labelling rule cannot make it jump.
///
/// Search: n(n−1)(n−2) triples per side, pruned by lower bounds: per (o, c) pair (log r1_A − log r1_B)² plus the
/// sorted matching of the other circles' log radii (both computed eagerly from one inversion and a closed-form
/// radius per circle), per axis pair |head_A − head_B|², per mirror the row minima of the free circles' costs; the
/// free circles are then matched by an assignment (Hungarian, O((n−3)³)). Bounded at kMaxMatchedLoops loops (compareShapes says so in one line).

#include <array>
#include <complex>
#include <limits>
#include <vector>

namespace conformod {

/// Largest loop count searched: (16·15)² role pairs, each bounded in O(1) before its (n − 2)² axis pairs.
inline constexpr int kMaxMatchedLoops = 16;

/// Loop count of a circle-domain invariant vector of length 3n − 6.
int loopCountOfInvariants(std::size_t invariantCount);

/// Roles of one side of a correspondence: loop positions (in the descriptor's loop order) of outer, concentric,
/// axis, then the free circles in the order matched to the other side's free circles.
struct MatchedRoles {
  std::vector<int> positions;  ///< a permutation of 0..n−1
  bool mirrored = false;       ///< compared as its mirror image (complex conjugate)
};

/// The comparison coordinates (log r1, c2, log r2, then x, y, log r per free circle) of the circle domain whose
/// invariant vector is `invariants`, in the roles `roles`. NaN entries if the vector is no valid circle domain.
std::vector<double> matchedCoordinates(const std::vector<double>& invariants, const MatchedRoles& roles);

/// The normalisations of one circle domain in every role triple, built lazily (one orbit per thread).
class CircleDomainOrbit {
 public:
  /// \throw InvalidRequestError unless 3 <= n <= kMaxMatchedLoops and the vector has 3n − 6 entries.
  explicit CircleDomainOrbit(const std::vector<double>& invariants);
  int loops() const { return n_; }

  /// The domain normalised with loop o outer and c concentric, and for each axis loop a its coordinates: c2 = |centre
  /// of a| (a rotation puts it on the +imaginary axis), log r2, and the free circles rotated likewise.
  struct Frame {
    bool built = false;
    std::vector<std::complex<double>> center;  ///< per position, before the axis rotation (o: 0, c: 0)
    std::vector<double> logRadius;             ///< per position (o: 0)
    std::vector<double> axisC2;                ///< per axis position a: |center[a]|
    std::vector<double> freeCoord;             ///< per axis a: (n − 3) × (x, y, log r) at [a · 3(n − 3)]
    std::vector<int> freePosition;             ///< per axis a: the free positions, increasing, at [a · (n − 3)]
  };
  /// log r1 of (o, c): the log concentric radius of loop c with loop o as the outer circle.
  double logR1(int o, int c) const { return logR1_[o * n_ + c]; }
  /// The n − 2 other circles' log radii with o outer and c concentric, increasing (their sorted matching bounds
  /// the radii's share of any correspondence from below).
  const double* sortedLogRadii(int o, int c) const { return &sortedLogRadii_[(static_cast<std::size_t>(o) * n_ + c) * (n_ - 2)]; }
  const Frame& frame(int o, int c) const;

 private:
  int n_;
  std::vector<std::complex<double>> circleCenter_;  ///< the canonical domain, per position (0: unit circle)
  std::vector<double> circleRadius_;
  std::vector<double> logR1_;
  std::vector<double> sortedLogRadii_;
  mutable std::vector<Frame> frames_;
};

struct CircleDomainMatch {
  double distance = std::numeric_limits<double>::infinity();  ///< +inf when no correspondence beats the cutoff
  MatchedRoles a, b;  ///< the minimising correspondence: a.positions[k] ↔ b.positions[k]
};

/// The matched distance (file comment) and its correspondence. `cutoff`: correspondences at distance >= cutoff
/// are pruned (the result is then +inf); infinity searches all.
CircleDomainMatch matchCircleDomains(const CircleDomainOrbit& a, const CircleDomainOrbit& b,
                                     double cutoff = std::numeric_limits<double>::infinity());

/// The loop correspondence of `m` (a.positions[k] ↔ b.positions[k], B mirrored or not) in another normalisation:
/// A's loops `outer`, `concentric`, `axis` (positions of A) in those roles, A's other loops as free circles in
/// increasing position, and on B's side the images of the same loops. Equivalence under a fixed correspondence
/// does not depend on the normalisation it is compared in; the propagated intervals do (docs/verdicts.md).
CircleDomainMatch inRolesOfA(const CircleDomainMatch& m, int outer, int concentric, int axis);

/// A's positions that the correspondence `m` maps onto B's positions 0, 1, 2 (B's stored outer, concentric, axis).
std::array<int, 3> preimagesOfStoredRoles(const CircleDomainMatch& m);

/// Whether some correspondence puts every coordinate of A within the boxes: |coord_A − coord_B| <= halfA + halfB
/// entry by entry, where `halfWidth(side, roles)` gives the coordinates' half-widths of a side (0: A, 1: B) in the
/// given triple (its free circles in position order, n − 3 triples of x, y, log r). Fills `found` with one.
bool someCorrespondenceOverlaps(const CircleDomainOrbit& a, const CircleDomainOrbit& b,
                                const std::vector<std::vector<double>>& halfA, const std::vector<std::vector<double>>& halfB,
                                CircleDomainMatch& found);

/// Index of the role triple (o, c, a) in the per-triple tables of someCorrespondenceOverlaps: (o·n + c)·n + a.
inline std::size_t tripleIndex(int n, int o, int c, int a) { return (static_cast<std::size_t>(o) * n + c) * n + a; }

/// Coordinates of every role triple (indexed by tripleIndex; entries of invalid triples empty): head, then the
/// free circles in increasing position order.
std::vector<std::vector<double>> orbitCoordinates(const CircleDomainOrbit& orbit);

/// Minimum-cost perfect assignment of an m × m cost matrix (row-major): returns the column of each row.
std::vector<int> minimumCostAssignment(const std::vector<double>& cost, int m);

}  // namespace conformod
