#include "cbpgo/ceres_adapter/robust_loss.h"

#include <cmath>

#include "cbpgo/geometry/conversions.h"
#include "cbpgo/objective.h"
#include "ceres/loss_function.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

// T_i^-1 T_j of every constraint: the relative poses that `poses` imply.
template <typename Group, typename Poses, typename Constraints,
          typename ToGroup>
std::vector<Group> ImpliedRelativePoses(const Poses& poses,
                                        const Constraints& constraints,
                                        const ToGroup& to_group) {
  std::vector<Group> relative;
  relative.reserve(constraints.size());
  for (const auto& c : constraints) {
    const auto begin = poses.find(c.id_begin);
    const auto end = poses.find(c.id_end);
    CHECK(begin != poses.end() && end != poses.end())
        << "RobustObjective: no pose for vertex "
        << (begin == poses.end() ? c.id_begin : c.id_end);
    relative.push_back(to_group(begin->second).Inverse() *
                       to_group(end->second));
  }
  return relative;
}

// sum_k rho(r_k^T Omega_k r_k) with r_k = residual_of(k).
template <typename Constraints, typename ResidualOf>
double SumOfLosses(const Constraints& constraints,
                   const ceres::LossFunction* loss,
                   const ResidualOf& residual_of) {
  double sum = 0.0;
  for (size_t k = 0; k < constraints.size(); ++k) {
    const auto r = residual_of(k);
    sum += EvaluateLoss(loss, r.dot(constraints[k].information * r));
  }
  return sum;
}

// The k with rho'(r_k^T Omega_k r_k) < kRejectedLossDerivative.
template <typename Group, typename Poses, typename Constraints,
          typename ToGroup>
std::vector<int> RejectedAt(const Poses& poses, const Constraints& constraints,
                            const ceres::LossFunction* loss,
                            const ToGroup& to_group) {
  std::vector<int> rejected;
  if (loss == nullptr) return rejected;
  const std::vector<Group> relative =
      ImpliedRelativePoses<Group>(poses, constraints, to_group);
  for (size_t k = 0; k < constraints.size(); ++k) {
    const auto r = RelativePoseResidual(relative[k], constraints[k]);
    double derivative = 1.0;
    EvaluateLoss(loss, r.dot(constraints[k].information * r), &derivative);
    if (derivative < kRejectedLossDerivative) {
      rejected.push_back(static_cast<int>(k));
    }
  }
  return rejected;
}

}  // namespace

std::vector<int> RejectedEdges(const MapOfPoses& poses,
                               const VectorOfConstraints& constraints,
                               const ceres::LossFunction* loss) {
  return RejectedAt<SE3<double>>(poses, constraints, loss,
                                 [](const Pose3d& p) { return ToSE3(p); });
}

std::vector<int> RejectedEdges(const MapOfPoses2d& poses,
                               const VectorOfConstraints2d& constraints,
                               const ceres::LossFunction* loss) {
  return RejectedAt<SE2<double>>(poses, constraints, loss,
                                 [](const Pose2d& p) { return ToSE2(p); });
}

void GemanMcClureLoss::Evaluate(double s, double rho[3]) const {
  const double d = a2_ + s;
  rho[0] = a2_ * s / d;
  rho[1] = a2_ * a2_ / (d * d);
  rho[2] = -2.0 * rho[1] / d;
}

double EvaluateLoss(const ceres::LossFunction* loss, double s,
                    double* derivative) {
  if (loss == nullptr) {
    if (derivative != nullptr) *derivative = 1.0;
    return s;
  }
  double rho[3];
  loss->Evaluate(s, rho);
  if (derivative != nullptr) *derivative = rho[1];
  return rho[0];
}

double RobustObjective(const MapOfPoses& poses,
                       const VectorOfConstraints& constraints,
                       const ceres::LossFunction* loss) {
  return RobustRelativePoseObjective(
      constraints,
      ImpliedRelativePoses<SE3<double>>(
          poses, constraints, [](const Pose3d& p) { return ToSE3(p); }),
      loss);
}

double RobustObjective(const MapOfPoses2d& poses,
                       const VectorOfConstraints2d& constraints,
                       const ceres::LossFunction* loss) {
  return RobustRelativePoseObjective(
      constraints,
      ImpliedRelativePoses<SE2<double>>(
          poses, constraints, [](const Pose2d& p) { return ToSE2(p); }),
      loss);
}

double RobustObjective(const MapOfPoses& poses,
                       const VectorOfConstraints& constraints,
                       const VectorOfPosePriors& priors,
                       const ceres::LossFunction* loss) {
  return RobustObjective(poses, constraints, loss) +
         SumOfLosses(priors, loss, [&](size_t p) {
           return PriorResidual(poses.at(priors[p].id), priors[p]);
         });
}

double RobustObjective(const MapOfPoses2d& poses,
                       const VectorOfConstraints2d& constraints,
                       const VectorOfPosePriors2d& priors,
                       const ceres::LossFunction* loss) {
  return RobustObjective(poses, constraints, loss) +
         SumOfLosses(priors, loss, [&](size_t p) {
           return PriorResidual(poses.at(priors[p].id), priors[p]);
         });
}

double RobustRelativePoseObjective(
    const VectorOfConstraints& constraints,
    const std::vector<SE3<double>>& relative_poses,
    const ceres::LossFunction* loss) {
  CHECK_EQ(constraints.size(), relative_poses.size());
  return SumOfLosses(constraints, loss, [&](size_t k) {
    return RelativePoseResidual(relative_poses[k], constraints[k]);
  });
}

double RobustRelativePoseObjective(
    const VectorOfConstraints2d& constraints,
    const std::vector<SE2<double>>& relative_poses,
    const ceres::LossFunction* loss) {
  CHECK_EQ(constraints.size(), relative_poses.size());
  return SumOfLosses(constraints, loss, [&](size_t k) {
    return RelativePoseResidual(relative_poses[k], constraints[k]);
  });
}

const char* LossFunctionNames() {
  return "none|huber|cauchy|soft_l1|arctan|tukey|geman_mcclure";
}

double DefaultLossScale(const std::string& name) {
  // Why these values: robust_loss.h.
  if (name == "geman_mcclure" || name == "tukey") return 7.0;
  if (name == "huber" || name == "cauchy" || name == "soft_l1" ||
      name == "arctan") {
    return 3.0;
  }
  return name == "none" ? 1.0 : 0.0;
}

bool MakeLossFunction(const std::string& name, double scale,
                      std::shared_ptr<const ceres::LossFunction>* loss,
                      std::string* error) {
  CHECK(loss != nullptr);
  if (DefaultLossScale(name) == 0.0) {
    *error = "unknown loss '" + name + "' (expected " +
             std::string(LossFunctionNames()) + ")";
    return false;
  }
  if (scale == 0.0) scale = DefaultLossScale(name);
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    *error = "the loss scale must be positive and finite";
    return false;
  }
  if (name == "none") {
    loss->reset();
  } else if (name == "huber") {
    *loss = std::make_shared<ceres::HuberLoss>(scale);
  } else if (name == "cauchy") {
    *loss = std::make_shared<ceres::CauchyLoss>(scale);
  } else if (name == "soft_l1") {
    *loss = std::make_shared<ceres::SoftLOneLoss>(scale);
  } else if (name == "arctan") {
    // Ceres' arctan parameter is in units of s = a^2 (robust_loss.h).
    *loss = std::make_shared<ceres::ArctanLoss>(scale * scale);
  } else if (name == "tukey") {
    *loss = std::make_shared<ceres::TukeyLoss>(scale);
  } else if (name == "geman_mcclure") {
    *loss = std::make_shared<GemanMcClureLoss>(scale);
  } else {
    LOG(FATAL) << "DefaultLossScale and MakeLossFunction disagree on " << name;
  }
  return true;
}

}  // namespace cbpgo
