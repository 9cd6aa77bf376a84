// Linearization of cycle-based PGO (Appendix A of the paper) through Ceres.
//
// The variables are the relative poses T_k, one per edge (constraint) k, with
// right perturbations T_k * Exp(xi_k) (xi_k in the tangent order of types.h).
//
// Edges (Appendix A-A). r_k = S_k eta_k, eta_k = Log(Z_k^-1 T_k), S_k^T S_k =
// Omega_k; its tangent Jacobian is J_k = d r_k / d xi_k = S_k A_k with
// A_k = J_r^-1(eta_k). Evaluated by the Ceres cost function
// RelativePose{2,3}dErrorTerm times the manifold's PlusJacobian.
//
// Cycles (Appendix A-B). A cycle i is a closed walk (k_1, s_1) ... (k_L, s_L)
// (edge, direction +1/-1); its product C_i = T_k1^s1 ... T_kL^sL must be the
// identity (Eq. (4)); beta_i = Log(C_i). Splitting C_i = P_h T_kh^sh Q_h
// around entry h (prefix P_h, suffix Q_h, computed for all h in O(L)), the
// block G_ih = d Log(C_i) / d xi_kh is the Jacobian of ONE small Ceres cost
// function, CycleEdge{2,3}dTerm(P_h, Q_h, s_h), with P_h and Q_h held
// constant. In closed form (Eq. (8) with its left factor kept):
//     G_ih = J_l^-1(beta_i) s_h Ad(P(alpha)),
// P(alpha) = P_h T_kh if s_h = +1, P_h if s_h = -1. The factor J_l^-1(beta_i)
// premultiplies the whole block row of cycle i, so the SQP step (which only
// needs the row space of the constraint) is the paper's.
//
// The traits below bundle the 2D and 3D types so that the cycle-based solver
// is written once; only this module's .cc includes Ceres.

#ifndef CBPGO_CERES_ADAPTER_CYCLE_LINEARIZATION_H_
#define CBPGO_CERES_ADAPTER_CYCLE_LINEARIZATION_H_

#include <memory>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "cbpgo/geometry/conversions.h"
#include "cbpgo/mcb/graph.h"
#include "cbpgo/types.h"

namespace ceres {
class CostFunction;
}  // namespace ceres

namespace cbpgo {

struct CycleTraits3d {
  static constexpr int kDimension = 3;
  static constexpr int kTangentSize = 6;
  using Group = SE3<double>;
  using Pose = Pose3d;
  using Poses = MapOfPoses;
  using Constraint = Constraint3d;
  using Constraints = VectorOfConstraints;
  using Tangent = Eigen::Matrix<double, 6, 1>;
  using Jacobian = Eigen::Matrix<double, 6, 6>;

  static Group ToGroup(const Pose& pose) { return ToSE3(pose); }
  static Pose ToPose(const Group& group) { return ToPose3d(group); }
  static Group Measurement(const Constraint& c) { return MeasurementSE3(c); }
  static void SetMeasurement(const Group& t, Constraint* c) {
    c->t_be = ToPose3d(t);
  }
};

struct CycleTraits2d {
  static constexpr int kDimension = 2;
  static constexpr int kTangentSize = 3;
  using Group = SE2<double>;
  using Pose = Pose2d;
  using Poses = MapOfPoses2d;
  using Constraint = Constraint2d;
  using Constraints = VectorOfConstraints2d;
  using Tangent = Eigen::Matrix<double, 3, 1>;
  using Jacobian = Eigen::Matrix<double, 3, 3>;

  static Group ToGroup(const Pose& pose) { return ToSE2(pose); }
  static Pose ToPose(const Group& group) { return ToPose2d(group); }
  static Group Measurement(const Constraint& c) { return MeasurementSE2(c); }
  static void SetMeasurement(const Group& t, Constraint* c) {
    const Pose2d z = ToPose2d(t);
    c->x = z.x;
    c->y = z.y;
    c->yaw_radians = z.yaw_radians;
  }
};

// T^direction for direction +1 / -1.
template <typename Group>
Group Oriented(const Group& t, int direction) {
  return direction > 0 ? t : t.Inverse();
}

// C = T_k1^s1 ... T_kL^sL of a cycle over `relative_poses` (one per edge).
template <typename Group>
Group CycleProduct(const mcb::Cycle& cycle,
                   const std::vector<Group>& relative_poses) {
  Group product;
  for (const mcb::OrientedEdge& entry : cycle) {
    product = product * Oriented(relative_poses[entry.edge], entry.direction);
  }
  return product;
}

// The weighted residual and its tangent Jacobian of one edge.
template <typename Traits>
class EdgeLinearization {
 public:
  using Group = typename Traits::Group;
  using Tangent = typename Traits::Tangent;
  using Jacobian = typename Traits::Jacobian;

  // Null, with *error, if `information` is not symmetric positive definite.
  static std::unique_ptr<EdgeLinearization> Create(
      const Group& measurement, const Jacobian& information,
      std::string* error);
  ~EdgeLinearization();

  // r = S Log(Z^-1 T) (S^T S = Omega) and J = d r / d xi of T * Exp(xi) at
  // xi = 0. False if Ceres reports a failed evaluation.
  bool Linearize(const Group& relative_pose, Tangent* residual,
                 Jacobian* jacobian) const;
  // r alone, without the Jacobian: every merit evaluation and every edge
  // whose Jacobian is reused (fluid relinearization) needs it. The same
  // function as the cost function's, on the group directly (no round trip
  // through the manifold's ambient vector, whose rotation the group would
  // rebuild with trigonometric or normalization work). False if not finite.
  bool Residual(const Group& relative_pose, Tangent* residual) const;

 private:
  EdgeLinearization(ceres::CostFunction* cost, const Group& measurement,
                    const Jacobian& sqrt_information);
  std::unique_ptr<ceres::CostFunction> cost_;
  Group measurement_inverse_;  // Z^-1
  Jacobian sqrt_information_;  // S
};

// beta = Log(C) of `cycle` and, for every entry h, blocks[h] = d Log(C) /
// d xi_(k_h) (see the header comment). `blocks` is resized to cycle.size().
// False if an evaluation fails.
template <typename Traits>
bool LinearizeCycle(
    const mcb::Cycle& cycle,
    const std::vector<typename Traits::Group>& relative_poses,
    typename Traits::Tangent* beta,
    std::vector<typename Traits::Jacobian,
                Eigen::aligned_allocator<typename Traits::Jacobian>>* blocks);

}  // namespace cbpgo

#endif  // CBPGO_CERES_ADAPTER_CYCLE_LINEARIZATION_H_
