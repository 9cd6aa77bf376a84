// Robust losses on the edge terms of pose graph optimization, shared by the
// vertex-based (VB) and the cycle-based (CB) solver.
//
// Scale convention (one for VB and CB). Edge k contributes
//     rho(s_k),   s_k = r_k^T Omega_k r_k = ||S_k r_k||^2   (S_k^T S_k = Omega_k)
// to the robust cost  F_rho = sum_k rho(s_k),  where rho is a
// ceres::LossFunction evaluated at s_k, the edge's term of the shared
// objective f (objective.h). Like f, F_rho has no factor 1/2: Ceres' cost of
// the same problem is F_rho / 2. With no loss (null) rho(s) = s and F_rho = f.
//
// The scale a of the named losses is a Mahalanobis distance sqrt(s): the loss
// is (nearly) quadratic for s << a^2 and grows slower beyond, as in Ceres'
// Huber, SoftLOne, Cauchy and Tukey losses of parameter a. Ceres' ArctanLoss
// takes its parameter in units of s, so it is built with a^2 here, and
// --loss_scale means the same distance for every loss.

#ifndef CBPGO_CERES_ADAPTER_ROBUST_LOSS_H_
#define CBPGO_CERES_ADAPTER_ROBUST_LOSS_H_

#include <memory>
#include <string>
#include <vector>

#include "cbpgo/geometry/se2.h"
#include "cbpgo/geometry/se3.h"
#include "cbpgo/types.h"

namespace ceres {
class LossFunction;
}  // namespace ceres

namespace cbpgo {

// rho(s) and, if `derivative` is not null, rho'(s); (s, 1) for a null loss.
double EvaluateLoss(const ceres::LossFunction* loss, double s,
                    double* derivative = nullptr);

// F_rho = sum_k rho(r_k^T Omega_k r_k) with r_k = Log(Z_k^-1 T_i^-1 T_j):
// the robust counterpart of Objective() (CHECK: every endpoint in `poses`).
double RobustObjective(const MapOfPoses& poses,
                       const VectorOfConstraints& constraints,
                       const ceres::LossFunction* loss);
double RobustObjective(const MapOfPoses2d& poses,
                       const VectorOfConstraints2d& constraints,
                       const ceres::LossFunction* loss);

// The same with r_k = Log(Z_k^-1 T_k), one relative pose per constraint: the
// robust counterpart of RelativePoseObjective(), the cost CB minimizes.
double RobustRelativePoseObjective(
    const VectorOfConstraints& constraints,
    const std::vector<SE3<double>>& relative_poses,
    const ceres::LossFunction* loss);
double RobustRelativePoseObjective(
    const VectorOfConstraints2d& constraints,
    const std::vector<SE2<double>>& relative_poses,
    const ceres::LossFunction* loss);

// The names the tools accept: "none", "huber", "cauchy", "soft_l1", "arctan",
// "tukey", separated by '|'.
const char* LossFunctionNames();

// The loss `name` of scale `scale` (a Mahalanobis distance, see above); null
// for "none". False, with *error, for an unknown name or a scale that is not
// positive and finite.
bool MakeLossFunction(const std::string& name, double scale,
                      std::shared_ptr<const ceres::LossFunction>* loss,
                      std::string* error);

}  // namespace cbpgo

#endif  // CBPGO_CERES_ADAPTER_ROBUST_LOSS_H_
