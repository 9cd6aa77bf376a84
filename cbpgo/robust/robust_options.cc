#include "cbpgo/robust/robust_options.h"

#include <cmath>

namespace cbpgo {

bool RobustOptions::IsValid(std::string* error) const {
  if (!(odometry_confidence > 0.0 && odometry_confidence < 1.0)) {
    *error = "robust.odometry_confidence must be in (0, 1)";
    return false;
  }
  if (!(loss_scale > 0.0) || !std::isfinite(loss_scale)) {
    *error = "robust.loss_scale must be positive and finite";
    return false;
  }
  if (!(posterior_confidence >= 0.0 && posterior_confidence < 1.0)) {
    *error = "robust.posterior_confidence must be in [0, 1) (0: no second "
             "chance)";
    return false;
  }
  if (max_posterior_rounds < 0) {
    *error = "robust.max_posterior_rounds must be >= 0";
    return false;
  }
  return true;
}

const char* EdgeDecisionKindToString(EdgeDecision::Kind kind) {
  switch (kind) {
    case EdgeDecision::Kind::kTrusted:
      return "trusted";
    case EdgeDecision::Kind::kInlier:
      return "inlier";
    case EdgeDecision::Kind::kRejected:
      return "rejected";
  }
  return "unknown";
}

const char* EdgeDecisionReasonToString(EdgeDecision::Reason reason) {
  switch (reason) {
    case EdgeDecision::Reason::kOdometryTree:
      return "odometry_tree";
    case EdgeDecision::Reason::kConsistent:
      return "consistent";
    case EdgeDecision::Reason::kRehabilitated:
      return "posterior_consistent";
    case EdgeDecision::Reason::kOdometryCycle:
      return "odometry_cycle_chi2";
    case EdgeDecision::Reason::kRobustLoss:
      return "robust_loss";
    case EdgeDecision::Reason::kPosterior:
      return "posterior_chi2";
  }
  return "unknown";
}

}  // namespace cbpgo
