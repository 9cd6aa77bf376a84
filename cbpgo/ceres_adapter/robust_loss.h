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
#include "ceres/loss_function.h"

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

// F_rho with the prior terms: plus sum_p rho(r_p^T Omega_p r_p),
// r_p = Log(Z_p^-1 T_id) (objective.h; CHECK: every id in `poses`).
double RobustObjective(const MapOfPoses& poses,
                       const VectorOfConstraints& constraints,
                       const VectorOfPosePriors& priors,
                       const ceres::LossFunction* loss);
double RobustObjective(const MapOfPoses2d& poses,
                       const VectorOfConstraints2d& constraints,
                       const VectorOfPosePriors2d& priors,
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

// An edge whose IRLS weight rho'(s_k) is below this counts as rejected by
// the loss: it pulls with less than a quarter of an inlier's weight.
// Geman-McClure: s > a^2; Cauchy: s > 3 a^2; Huber: s > 16 a^2.
constexpr double kRejectedLossDerivative = 0.25;

// The constraints (indices into `constraints`, increasing) that `loss`
// rejects at `poses`: rho'(r_k^T Omega_k r_k) < kRejectedLossDerivative, with
// r_k as in RobustObjective(). Empty for a null loss (CHECK: every endpoint
// in `poses`).
std::vector<int> RejectedEdges(const MapOfPoses& poses,
                               const VectorOfConstraints& constraints,
                               const ceres::LossFunction* loss);
std::vector<int> RejectedEdges(const MapOfPoses2d& poses,
                               const VectorOfConstraints2d& constraints,
                               const ceres::LossFunction* loss);

// Geman-McClure: rho(s) = a^2 s / (a^2 + s). Quadratic for s << a^2 and
// bounded by a^2 (redescending: rho'(s) = a^4 / (a^2 + s)^2 ~ a^4 / s^2), so
// an outlier adds at most a^2 and nearly no pull, unlike Cauchy's
// a^2 log(1 + s / a^2), which keeps rewarding any decrease of a large s.
class GemanMcClureLoss : public ceres::LossFunction {
 public:
  explicit GemanMcClureLoss(double a) : a2_(a * a) {}
  void Evaluate(double s, double rho[3]) const override;

 private:
  const double a2_;
};

// The names the tools accept: "none", "huber", "cauchy", "soft_l1", "arctan",
// "tukey", "geman_mcclure", separated by '|'.
const char* LossFunctionNames();

// The scale a loss is used with when none is given (scale 0); 1 for "none"
// (unused), 0 for an unknown name. Redescending losses (geman_mcclure,
// tukey): 7, so a^2 = 49 lies above consistent edges' s (chi2(3) / chi2(6):
// 11.3 / 16.8 at 0.99; at most 14 at manhattan's optimum) and below wrong
// loop closures' (>= 300 on the tested graphs): one scale held every tested
// graph within 1% (docs/hardening.md). Unbounded losses (huber, cauchy,
// soft_l1, arctan): 3, three standard deviations along one axis; their pull
// on outliers grows with the scale (Cauchy 3 measured within 1.5% on the
// simulated graphs, 5% on intel).
double DefaultLossScale(const std::string& name);

// The loss `name` of scale `scale` (a Mahalanobis distance, see above; 0:
// DefaultLossScale(name)); null for "none". False, with *error, for an
// unknown name or a scale that is neither 0 nor positive and finite.
bool MakeLossFunction(const std::string& name, double scale,
                      std::shared_ptr<const ceres::LossFunction>* loss,
                      std::string* error);

}  // namespace cbpgo

#endif  // CBPGO_CERES_ADAPTER_ROBUST_LOSS_H_
