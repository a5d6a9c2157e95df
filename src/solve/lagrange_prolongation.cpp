#include "conformod/solve/lagrange_prolongation.h"

#include <array>

#include "conformod/errors.h"
#include "conformod/solve/lagrange_elements.h"

namespace conformod {
namespace {

/// The order-1 or order-2 Lagrange polynomial with face-local node values `u` at the barycentric point `b`. The
/// edge node k sits at the midpoint of corners k and k + 1.
double evaluateOnFace(int order, const double* u, const std::array<double, 3>& b) {
  if (order == 1) return u[0] * b[0] + u[1] * b[1] + u[2] * b[2];
  double value = 0;
  for (int k = 0; k < 3; ++k)
    value += u[k] * b[k] * (2 * b[k] - 1) + 4 * u[3 + k] * b[k] * b[(k + 1) % 3];
  return value;
}

}  // namespace

Eigen::MatrixXd faceNodeValues(const SurfaceMesh& mesh, int order, const Eigen::VectorXd& u) {
  const int nodes = order == 1 ? 3 : 6;
  if (u.size() != lagrangeDofCount(mesh, order))
    throw InvalidRequestError("face node values: the function has the wrong number of dofs");
  Eigen::MatrixXd values(mesh.nFaces(), nodes);
  int dofs[6];
  for (int f = 0; f < mesh.nFaces(); ++f) {
    faceDofs(mesh, order, f, dofs);
    for (int j = 0; j < nodes; ++j) values(f, j) = u[dofs[j]];
  }
  return values;
}

Eigen::VectorXd prolongToRefinement(const Eigen::MatrixXd& parentValues, int order, const SurfaceMesh& child,
                                    const FaceOrigin& step) {
  const int nodes = order == 1 ? 3 : 6;
  if (static_cast<int>(step.face.size()) != child.nFaces() || parentValues.cols() != nodes)
    throw InvalidRequestError("prolongation: the refinement step does not match the meshes");
  Eigen::VectorXd u(lagrangeDofCount(child, order));
  int dofs[6];
  double local[6];
  for (int f = 0; f < child.nFaces(); ++f) {
    const int parent = step.face[f];
    for (int j = 0; j < nodes; ++j) local[j] = parentValues(parent, j);
    const auto& bary = step.bary[f];
    faceDofs(child, order, f, dofs);
    for (int j = 0; j < nodes; ++j) {
      std::array<double, 3> b{};
      for (int i = 0; i < 3; ++i)  // corner j, or the midpoint of corners j − 3 and j − 2
        b[i] = j < 3 ? bary[3 * j + i] : 0.5 * (bary[3 * (j - 3) + i] + bary[3 * ((j - 2) % 3) + i]);
      u[dofs[j]] = evaluateOnFace(order, local, b);
    }
  }
  return u;
}

}  // namespace conformod
