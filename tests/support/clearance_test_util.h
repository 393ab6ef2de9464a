// The gradients of a clearance model's distances by central differences, to check the
// witness-point gradients against:
//
//   Eigen::MatrixXd G;
//   model.distances(q, d, &G);
//   const Eigen::MatrixXd fd = weave::testing::centralDifferenceGradients(model, q, 1e-6);
//   EXPECT_NEAR(G(k, j), fd(k, j), 1e-4);
#pragma once

#include <Eigen/Core>

#include "weave/geometry/trajectory.h"

namespace weave::testing {

// Row k, column j: (d_k(q + h e_j) - d_k(q - h e_j)) / 2h.
inline Eigen::MatrixXd centralDifferenceGradients(const geometry::ClearanceModel& model, const Eigen::VectorXd& q,
                                                  double h) {
  Eigen::MatrixXd fd(model.numTerms(), model.numDofs());
  for (int j = 0; j < model.numDofs(); ++j) {
    Eigen::VectorXd qp = q, qm = q, dp, dm;
    qp[j] += h;
    qm[j] -= h;
    model.distances(qp, dp, nullptr);
    model.distances(qm, dm, nullptr);
    fd.col(j) = (dp - dm) / (2 * h);
  }
  return fd;
}

}  // namespace weave::testing
