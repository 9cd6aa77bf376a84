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
  // accepted from the sharpest prediction to the loosest as each accepted
  // one tightens the estimate, then the clean graph solved.
  bool enabled = false;
  // A loop closure is accepted only while its innovation passes the
  // chi-square test at this confidence (innovation.h) against the current
  // estimate: first the odometry (odometry_cycles.h), then the posterior of
  // the accepted graph (relative_pose_covariance.h). A consistent loop
  // closure fails with probability 1 - confidence per test (the last
  // tests' band, tail_reach.h, gives a heavy-tailed true one a second
  // chance). 0.999: at 0.9999 a wrong loop closure on a loose prediction
  // passes up to chi2 21 (MIT + 100 local: 11x f*; at 0.999 1.14x), at 0.99
  // manhattan's stiff true ones fall outside the band (2.9x).
  double confidence = 0.999;
  // A loop closure whose chi2 passes the test but lies beyond this
  // confidence's threshold (scaled as the test's) is accepted only if
  // another loop closure still in play corroborates it: their pair cycle
  // (pairwise_consistency.h) passes the test at `confidence` and predicts
  // it more sharply than its own odometry cycle does. A true loop closure
  // that far out is one of several nearby that share its error (a heavy
  // tail); a wrong one that far out stands alone (MIT + 100 local: 2-step
  // loop closures at chi2 12-16 on loose odometry, 7.4x f* -> 1.0).
  // Below it every passing loop closure is accepted on its own test: a
  // true one there need not have a neighbor. 0.99: at 0.95 MIT + 1000
  // random loses more true ones than wrong ones (1.4x -> 1.85x f*).
  double corroboration_confidence = 0.99;
  // Round r of max_rounds accepts, of the loop closures that pass, those of
  // PredictionSpread (innovation.h: the prediction's covariance relative to
  // the loop closure's own) at most sharp_spread * spread_growth^r (and at
  // least up to twice the sharpest): the last round takes every passing
  // one.
  double sharp_spread = 1.0;
  double spread_growth = 8.0;
  int max_rounds = 8;
  // A round whose accepted loop closures raise the accepted graph's
  // variance factor (f over its degrees of freedom) more than
  // max_factor_jump times is undone and tried again without those whose
  // residual stands out at its result, or, where none does, with its
  // sharper half;
  // such a round repeats its step of the schedule, up to max_extra_rounds
  // times in all.
  double max_factor_jump = 3.0;
  int max_extra_rounds = 16;
  // Gauss-Newton iterations per round on the accepted graph (from the last
  // round's estimate), and their stop: the largest step component. The
  // rounds' estimate only feeds the tests (a step of 1e-3 changes s of an
  // edge of information 1e4 by ~0.01); the clean solve at the end converges
  // to SolverOptions' own tolerances.
  int max_gauss_newton_iterations = 10;
  double gauss_newton_tolerance = 1e-3;
  // ... or once an iteration changes f by at most this fraction of it.
  double gauss_newton_function_tolerance = 1e-6;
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
    kOdometryCycle,     // its odometry cycle failed the chi-square test
    kPosterior,         // failed the test against the accepted graph
    kRobustLoss,        // SolverOptions::loss_function rejects it at the end
  };
  Kind kind = Kind::kTrusted;
  Reason reason = Reason::kOdometryTree;
  // The statistics behind the decision (NaN where not computed): the
  // odometry-cycle chi-square, the last chi-square against the accepted
  // graph (far beyond any threshold, a lower bound of it: one against a
  // looser prediction, which saved the query), its PredictionSpread, the
  // round that accepted it (-1: never) and s = r^T Omega r at the result.
  double odometry_chi_square = 0.0;
  double posterior_chi_square = 0.0;
  double spread = 0.0;
  int round = -1;
  double s = 0.0;
};

const char* EdgeDecisionKindToString(EdgeDecision::Kind kind);
const char* EdgeDecisionReasonToString(EdgeDecision::Reason reason);

}  // namespace cbpgo

#endif  // CBPGO_ROBUST_ROBUST_OPTIONS_H_
