#include "cbpgo/robust/robust_options.h"

#include <cmath>

namespace cbpgo {

bool RobustOptions::IsValid(std::string* error) const {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    *error = "robust.confidence must be in (0, 1)";
    return false;
  }
  if (!(corroboration_confidence > 0.0 && corroboration_confidence < 1.0)) {
    *error = "robust.corroboration_confidence must be in (0, 1)";
    return false;
  }
  if (!(sharp_spread >= 0.0) || !std::isfinite(sharp_spread)) {
    *error = "robust.sharp_spread must be >= 0 and finite";
    return false;
  }
  if (!(spread_growth >= 1.0) || !std::isfinite(spread_growth)) {
    *error = "robust.spread_growth must be >= 1 and finite";
    return false;
  }
  if (!(max_factor_jump > 1.0)) {
    *error = "robust.max_factor_jump must be > 1";
    return false;
  }
  if (max_extra_rounds < 0) {
    *error = "robust.max_extra_rounds must be >= 0";
    return false;
  }
  if (max_rounds < 1) {
    *error = "robust.max_rounds must be >= 1";
    return false;
  }
  if (max_gauss_newton_iterations < 1) {
    *error = "robust.max_gauss_newton_iterations must be >= 1";
    return false;
  }
  if (!(gauss_newton_function_tolerance >= 0.0) ||
      !std::isfinite(gauss_newton_function_tolerance)) {
    *error =
        "robust.gauss_newton_function_tolerance must be non-negative and "
        "finite";
    return false;
  }
  if (!(gauss_newton_tolerance > 0.0) ||
      !std::isfinite(gauss_newton_tolerance)) {
    *error = "robust.gauss_newton_tolerance must be positive and finite";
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
