// Pairwise consistency of two loop closures (PCM, Mangelson et al. 2018):
// the cycle that loop closures i: a_i -> b_i and j: a_j -> b_j close with
// the odometry between their ends, a_i -> a_j and b_j -> b_i in the spanning
// tree of odometry_cycles.h, tested with its exactly propagated first-order
// covariance (innovation.h). Two loop closures near each other at both ends
// close a short cycle: a true one then has a sharper test than its own
// odometry cycle, which is how a true loop closure that the posterior
// test finds just inconsistent (heavy-tailed, or stiff) is told from a wrong
// one that stands alone (robust_solver.h's last tests).
//
// With X_k = T_ak Z_k T_bk^-1 (the identity when loop closure k agrees with
// the tree poses) the cycle is C = T_bi^-1 X_i^-1 X_j T_bi. Perturbing the
// tree poses on the left (T_v <- Exp(delta_v) T_v) and the measurements on
// the right (Z_k <- Z_k Exp(n_k)),
//     X_k <- X_k Exp(u_k),  u_k = Ad(X_k^-1) delta_ak + Ad(T_bk) n_k - delta_bk,
//     C <- C Exp(g),  g = Ad(T_bi^-1) (u_j - Ad(Y^-1) u_i + (I - Ad(Y^-1))
//                                      delta_bi),  Y = X_i^-1 X_j,
// and Cov(delta_u, delta_v) = M_lca(u, v) (odometry_cycles.h). With j a
// self-loop of identity measurement the test is i's own odometry cycle.

#ifndef CBPGO_ROBUST_PAIRWISE_CONSISTENCY_H_
#define CBPGO_ROBUST_PAIRWISE_CONSISTENCY_H_

#include <limits>
#include <string>

#include "cbpgo/robust/odometry_cycles.h"
#include "cbpgo/spanning_tree.h"

namespace cbpgo {

template <typename Traits>
class PairwiseConsistency {
 public:
  // The test of one pair.
  struct Pair {
    // c^T Sigma_c^-1 c of the cycle's c = Log(C); +inf if not finite.
    double chi_square = 0.0;
    // How loose the pair predicts loop closure i: PredictionSpread
    // (innovation.h) of the cycle's covariance without i's own noise,
    // relative to i's own noise. Below i's own odometry-cycle spread when j
    // is close to i at both ends.
    double spread = 0.0;
  };

  // `tree` spans the connected graph of `constraints`; the constraints must
  // outlive this object. False, with *error, if an information matrix is
  // not positive definite.
  bool Build(const typename Traits::Constraints& constraints,
             const SpanningTree& tree, std::string* error);
  // The test of loop closures i and j (indices into the constraints). The
  // spread (a generalized eigenvalue problem, a third of a test) is +inf,
  // not computed, where chi_square > max_chi_square: a pair that fails its
  // test is asked nothing else (robust_solver.cc's corroboration search).
  Pair Test(int i, int j,
            double max_chi_square =
                std::numeric_limits<double>::infinity()) const;
  // Whether Test(i, j) has chi_square <= max_chi_square and spread <
  // max_spread, without the spread's eigenproblem.
  bool Corroborates(int i, int j, double max_chi_square,
                    double max_spread) const;

 private:
  using Matrix = typename Traits::Jacobian;
  using Vector = Eigen::Matrix<double, Traits::kTangentSize, 1>;
  // The pair's cycle c = Log(C), i's share of its covariance (own) and the
  // rest's.
  void Cycle(int i, int j, Vector* c, Matrix* own, Matrix* rest) const;
  // c^T Sigma^-1 c; +inf if not finite or Sigma not positive definite.
  static double ChiSquare(const Vector& c, const Matrix& covariance);

  const typename Traits::Constraints* constraints_ = nullptr;
  OdometryPropagation<Traits> odometry_;
};

}  // namespace cbpgo

#endif  // CBPGO_ROBUST_PAIRWISE_CONSISTENCY_H_
