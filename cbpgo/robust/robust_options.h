// Options and per-edge decisions of the robust pipeline (robust_solver.h):
// the back end for graphs whose loop closures may be wrong.

#ifndef CBPGO_ROBUST_ROBUST_OPTIONS_H_
#define CBPGO_ROBUST_ROBUST_OPTIONS_H_

#include <string>

namespace cbpgo {

struct RobustOptions {
  // False, with a reason, if an option is out of range.
  bool IsValid(std::string* error) const;

  // The whole pipeline of robust_solver.h: odometry trusted, loop closures
  // screened on their odometry cycles, a robust solve, the clean graph
  // solved again, rejected edges given a posterior second chance.
  bool enabled = false;
  // Loop closures whose cycle with the odometry tree fails the chi-square
  // test at this confidence are rejected before any solve
  // (odometry_cycles.h). The test covers drift (exact propagated
  // covariance), so only edges that contradict the odometry fail.
  double odometry_confidence = 0.9999;
  // Scale a (Mahalanobis distance) of the Geman-McClure loss of the robust
  // solve; an edge is rejected there when s = r^T Omega r > a^2.
  double loss_scale = 7.0;
  // A rejected loop closure is accepted again when its innovation at the
  // clean solution passes the chi-square test at this confidence with the
  // posterior covariance of its relative pose (relative_pose_covariance.h):
  // consistency with the other edges, not with its own stated information,
  // so an over-confident true loop closure is kept. 0: no second chance.
  double posterior_confidence = 0.999;
  // Rounds of (second chance, re-solve) at most.
  int max_posterior_rounds = 2;
};

// What the pipeline decided for one edge, and why.
struct EdgeDecision {
  enum class Kind {
    kTrusted,   // an edge of the odometry tree: a known inlier
    kInlier,    // a loop closure the result keeps
    kRejected,  // a loop closure the result leaves out
  };
  enum class Reason {
    kOdometryTree,      // trusted (kTrusted)
    kConsistent,        // passed every test (kInlier)
    kRehabilitated,     // rejected, then passed the posterior test (kInlier)
    kOdometryCycle,     // its odometry cycle failed the chi-square test
    kRobustLoss,        // the robust solve rejected it (s > a^2)
    kPosterior,         // failed the posterior test at the clean solution
  };
  Kind kind = Kind::kTrusted;
  Reason reason = Reason::kOdometryTree;
  // The statistics behind the decision (NaN where not computed): the
  // odometry-cycle chi-square, s = r^T Omega r at the robust solution, and
  // the posterior innovation chi-square.
  double odometry_chi_square = 0.0;
  double robust_s = 0.0;
  double posterior_chi_square = 0.0;
};

const char* EdgeDecisionKindToString(EdgeDecision::Kind kind);
const char* EdgeDecisionReasonToString(EdgeDecision::Reason reason);

}  // namespace cbpgo

#endif  // CBPGO_ROBUST_ROBUST_OPTIONS_H_
