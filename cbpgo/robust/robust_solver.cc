#include "cbpgo/robust/robust_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <set>

#include "Eigen/Eigenvalues"
#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/chi_square.h"
#include "cbpgo/chordal_initialization.h"
#include "cbpgo/mcb/parallel_for.h"
#include "cbpgo/objective.h"
#include "cbpgo/robust/innovation.h"
#include "cbpgo/robust/odometry_cycles.h"
#include "cbpgo/robust/pairwise_consistency.h"
#include "cbpgo/robust/relative_pose_covariance.h"
#include "cbpgo/robust/tail_reach.h"
#include "cbpgo/spanning_tree.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

using Clock = std::chrono::steady_clock;

// The widest band of the rounds' data snooping and of the last tests, in
// units of the test's threshold: a rejected loop closure may join at the
// end while its chi2 (its cost to the rest of the graph) is within it, and
// an accepted one leaves only beyond it, so the two never trade a loop
// closure back and forth.
constexpr double kSecondChance = 4.0;
// How far beyond the accepted loop closures' own largest leave-one-out chi2
// the second chance reaches (see there).
constexpr double kTailMargin = 2.0;

// A drop in the rounds bent the estimate if Gauss-Newton without the dropped
// loop closures lowers the rest's f by more than this share: a weaker pull
// left the estimate in its basin (manhattan: 2 dropped in round 2, f of the
// rest 252 -> 245, 2.9%; over the 3-seed 2D benchmark the restart after
// such drops never ended lower than the solve from the estimate, by more
// than 3e-10 of f, in 30 cases, yet cost a second solve: 0.25 of 1.8 s on
// manhattan).
constexpr double kBend = 0.1;
// How far beyond the guard's cost the Gauss-Newton model's minimum must lie
// for a round to give up (GaussNewton): the model was within 5% of the
// converged f in sphere2500's rounds.
constexpr double kModelMargin = 1.25;
// In 2D a batch of this many loop closures or more is judged by its model
// only from the second iterate on. Closing that many long loops at once
// leaves the start far from the batch's optimum, and the first model can be
// far off even for true ones: city10000 clean, round 7, 9425 at once, first
// model 3256 against a guard of ~1400, the second 514, converged in three
// iterations (it was halved). Culprits picked at the start, where the true
// ones' s is the largest, miss the wrong ones (city10000 + 1000 random: 33
// wrong ones in a batch of 9458 held 3.5% of its s; five of six attempts
// failed, at 0.13-0.3 s each); after one step they stand out. A small
// batch keeps its first model: a wrong batch's iterates diverge (MIT's
// rounds of 5-45), and batches of 50-120 with grouped wrong ones (sim2d +
// 100x10 groups) ended with true ones rejected when judged later. Not in
// 3D, where the first model predicts well (above) and ChordalStart moves a
// far start (sphere2500 + 100x10 groups: 36 true ones rejected).
constexpr size_t kLateModelBatch = 200;
// How far beyond the test's threshold a loop closure's chi2 against the
// odometry's prediction must be for Retest() to skip its query. That chi2
// bounds the posterior's from below only to first order (its covariance is
// the odometry's, linearized at the odometry): over the 3-seed 2D sweep it
// reached 125 where the posterior's was within the widest band (4x the
// threshold, 65), up to 6.4x the posterior's. 100x (1627 in 2D) is far
// beyond both.
constexpr double kHopeless = 100.0;
// How far beyond the test's threshold a loop closure's chi2 against its last
// posterior prediction must be for Retest() to skip its query. While no loop
// closure has left the kept set since, the graph only gained information, so
// that prediction's covariance bounds the current one from above (at the
// same linearization) and the chi2 the current one from below. No decision
// reads a chi2 beyond kSecondChance times the threshold (the widest band).
// The bound is first order: the estimate moves between the tests. Over the
// benchmark's cases (every graph and outlier set, seed 0) it reached 5.8
// thresholds where the chi2 was within the band (MIT + 1000 random: 3.5),
// up to 6.4x the chi2, and skipped 77k queries with the same decisions
// (torus3D + 1000 local or random: 0.72-0.8x the time).
constexpr double kBeyondReach = 10.0;
// The pipeline's Gauss-Newton stops once its next step is this short
// against the tests' posterior: f - model = xi^T H xi, and no relative pose
// moves by more than sqrt(xi^T H xi / scale) (1) standard deviation of its
// scaled prediction (Cauchy-Schwarz), a worst case the step spreads over
// the whole graph; the clean solve converges to the method's own
// tolerances. Over the 3-seed 2D sweep and the 3D cases every decision
// stayed the same and f within 5e-7: 0.1 -> 1 cut the iterations by 6%
// (1757 -> 1646), as 0.1 had cut 20% from stopping on the step alone (the
// slow linear tails: sphere2500 + 100 random, four iterations of f
// 1778.67 -> 1778.64).
constexpr double kStepChiSquare = 1.0;
// In 3D, Gauss-Newton starts from the chordal initialization of the
// accepted graph (ChordalStart) where the estimate fits that graph this many
// times worse than its noise: a round that closes long loops at once leaves
// the odometry far from them, and Gauss-Newton's first steps on rotation
// errors from there overshoot (torus3D clean, round 0 with 2714 accepted:
// f 1.6e6 -> 1.2e7 -> ... in eight iterations of 0.14 s; chordal 0.25 s,
// then three). Over the 3D cases every decision and f stayed the same,
// Gauss-Newton iterations 269 -> 220; time 0.68-0.89x on sphere2500's cases,
// torus3D's within noise (medians of 3, the two builds alternating).
// Not in 2D, where Gauss-Newton recovers from such a step in one more, and
// the chordal solve costs two to five of its iterations (manhattan: five
// chordal starts saved three iterations and cost 0.19 s, 1.22x).
constexpr double kChordalStart = 10.0;

// The odometry cycles' variance factor (the first rounds' scale) is their
// chi2 at this quantile over chi2(d)'s: robust while fewer than 90% of the
// loop closures are wrong, if wrong ones fit their cycles worse than true
// ones. The median was not (intel + 1000 local, 56% wrong: scale 1 instead
// of ~0.02, 25 wrong 2-step loop closures kept, 3.8x f* -> 1.003x).
constexpr double kOdometryScaleQuantile = 0.1;

// A batch that fails AcceptGuarded's guard: its members whose s at the
// failed result is beyond this many times the batch's median leave it before
// it is tried again (at most kCulpritRetries times, then it is halved). A
// wrong loop closure keeps its error where the true ones spread theirs over
// the graph: sphere2500 + 1000 random, 15 failed batches of 90-1585, the
// wrong ones at 8-4500x the median s (12 of the 15 batches: every wrong one
// beyond 20x), the true ones' 99th percentile at 6-60x. A true one taken
// out only waits for a later round.
constexpr double kCulprit = 20.0;
constexpr int kCulpritRetries = 4;

// Loop closures whose ends lie within this many ids of each other's are
// siblings: a front end's run along a revisited stretch, or wrong ones
// sharing one error (grouped outliers: (v1 + j, v2 + j) for j < 10).
constexpr int kSiblingReach = 10;

// The stated information is over-confident, uniformly, where the kept
// graph's variance factor (f / d, unclamped) ends beyond this: the tests,
// clamped to the stated information (ClampedVarianceFactor), then reject
// true loop closures by the dozen (clean graphs with every information
// matrix times 4: smallGrid3D 92 of 173 rejected, 2.8x f*; torus3D 1953 of
// 4049, 2.8x; MIT 7 of 20, 3e7x). The decisions are made again with the
// information divided by that factor (RunRobustPipeline), which is where a
// graph whose information is right would be. The kept set comes from
// strict tests, so its factor is a low estimate (those graphs: 1.7-3.8 for
// 4) and a pass may be repeated. Over the benchmark's cases with their own
// information the kept factor stayed at most 1.2 where no wrong loop
// closure was kept.
constexpr double kOverconfident = 1.5;
constexpr int kMaxRescales = 3;
// The largest over-confidence believed (4x in standard deviation): beyond
// it the kept graph's factor says wrong loop closures were kept, and the
// decisions at the stated information stand (RunRobustPipeline). Kept
// wrong ones inflate a first factor too: smallGrid3D x4 + 100 random kept
// 9.2 at the stated information, then nothing wrong and f* after one pass.
constexpr double kMaxInformationScale = 16.0;
// A later pass corrects the first one's low estimate by less than this, and
// by less than the pass before it (MIT x4: 1.69 at the stated information,
// 1.62 at it divided by 1.69, with nothing rejected left); otherwise the
// kept graph grew with wrong loop closures instead of settling (MIT + 1000
// local, seeds 0-2: 3.1, 3.0, 4.0, then 3.3, 3.4, 2.8; seed 2 kept 942
// wrong ones at 11.3), and the decisions at the stated information stand.
constexpr double kSettled = 2.0;

// The loops of a connected graph: |E| - |V| + 1.
int Loops(size_t num_edges, size_t num_vertices) {
  return static_cast<int>(num_edges) - static_cast<int>(num_vertices) + 1;
}

// The rotation directions a covariance (tangent order: translation, then
// rotation) leaves free: a standard deviation of pi or more says nothing
// about a rotation, whatever the units of the translation. GPS-like priors
// state their rotation so (information 1e-6): its residual is then ~0, not
// the chi2 share of a dimension, and counting those dimensions biased the
// variance factor low (a simulated 3D graph with a prior on every 10th pose:
// 0.77 for 1.0, one true loop closure rejected, 1.11x f*).
template <typename Matrix>
int FreeRotations(const Matrix& covariance) {
  constexpr int kRotations = Matrix::RowsAtCompileTime == 6 ? 3 : 1;
  using Block = Eigen::Matrix<double, kRotations, kRotations>;
  const Eigen::SelfAdjointEigenSolver<Block> eigen(
      Block(covariance.template bottomRightCorner<kRotations, kRotations>()),
      Eigen::EigenvaluesOnly);
  return static_cast<int>(
      (eigen.eigenvalues().array() >= M_PI * M_PI).count());
}

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

template <typename Traits>
class RobustPipeline {
 public:
  using Constraints = typename Traits::Constraints;
  using Poses = typename Traits::Poses;
  using Matrix = typename Traits::Jacobian;
  static constexpr int kDof = Traits::kTangentSize;

  // Decides on `constraints`, the input's `original` constraints with their
  // information divided by `information_scale`; solves and reports on
  // `original`. With `may_rescale`, Run() stops before its clean solve
  // where the kept graph says the information is over-confident
  // (kOverconfident): overconfidence() is then its variance factor.
  RobustPipeline(const SolverOptions& options, const Constraints& constraints,
                 const Constraints& original, double information_scale,
                 bool may_rescale, SolverSummary* summary)
      : options_(options),
        constraints_(constraints),
        original_(original),
        information_scale_(information_scale),
        may_rescale_(may_rescale),
        summary_(summary),
        posterior_(options.num_threads) {}

  bool Run(Poses* poses, Poses* initial_poses);
  double overconfidence() const { return overconfidence_; }

 private:
  // The kept ones of the decisions' constraints (or of the original ones).
  Constraints Kept(bool original = false) const {
    const Constraints& from = original ? original_ : constraints_;
    Constraints kept;
    for (size_t k = 0; k < from.size(); ++k) {
      if (kept_[k]) kept.push_back(from[k]);
    }
    return kept;
  }
  // T_a^-1 T_b of loop closure k's ends at `poses`.
  typename Traits::Group Relative(const Poses& poses, int k) const {
    const auto& c = constraints_[k];
    return Traits::ToGroup(poses.at(c.id_begin)).Inverse() *
           Traits::ToGroup(poses.at(c.id_end));
  }
  // s = r^T Omega r of edge k at `poses` (of the original constraints with
  // `original`).
  double EdgeCost(const Poses& poses, int k, bool original = false) const {
    const auto& c = (original ? original_ : constraints_)[k];
    const auto r = EdgeResidual(poses.at(c.id_begin), poses.at(c.id_end), c);
    return r.dot(c.information * r);
  }
  // Gauss-Newton on the accepted graph from *poses, until the step, the
  // change of f or the next step's chi2 (kStepChiSquare) is small; `posterior`
  // is left factorized at the result. False, with *error, if H is singular.
  // With a finite guard_factor, the variance factor beyond which
  // AcceptGuarded undoes the round, it gives up where the round will be
  // undone whatever the remaining iterations do: once the Gauss-Newton
  // model's minimum is beyond kModelMargin times it, or f is beyond it and
  // an iteration after the second lowers f by less than a tenth (or raises
  // it). A wrong batch's tail is slow (sphere2500 + 100 random: 10
  // iterations at 0.2 s each). `batch_size`: the loop closures the guarded
  // round adds (kLateModelBatch). It starts with ChordalStart().
  bool GaussNewton(int anchor_id, Poses* poses,
                   RelativePoseCovariance<Traits>* posterior,
                   std::string* error,
                   double guard_factor =
                       std::numeric_limits<double>::infinity(),
                   size_t batch_size = 0);
  // In 3D, moves *poses to the chordal initialization
  // (chordal_initialization.h) of the accepted graph `kept` if the estimate
  // fits it more than kChordalStart times worse than its noise (kDof per
  // one of its `loops`, times scale_) and the chordal estimate's f is lower.
  void ChordalStart(const Constraints& kept, int loops, int anchor_id,
                    Poses* poses) const;
  // The accepted graph solved by the requested method into *summary: from
  // *poses, or (from_poses false) from the method's own start.
  bool SolveKept(bool from_poses, Poses* poses, SolverSummary* summary);
  // Tests every loop closure not kept against `poses` and `posterior`:
  // chi2 and spread of innovation.h into the vectors and the decisions.
  // The posterior predicts a relative pose at least as sharply as the
  // odometry alone does, so a loop closure whose chi2 against the odometry's
  // prediction is beyond hopeless_ gets that chi2 and its odometry spread
  // instead, without a query (kitti_00 + 1000 random: 635 of 1116 in round
  // 0, wrong ones; on loose odometry, manhattan or sphere2500, hardly any).
  // Likewise a loop closure whose chi2 against its last posterior
  // prediction is beyond beyond_reach_, while that prediction is valid
  // (kBeyondReach; torus3D + 1000 local: ~900 of ~1000 queries in each of
  // the rounds after the true loop closures are in).
  void Retest(const Poses& poses,
              const RelativePoseCovariance<Traits>& posterior,
              std::vector<double>* chi2, std::vector<double>* spread,
              std::vector<EdgeDecision>* decisions);
  // Takes loop closure k out of the kept set.
  void Reject(int k, std::vector<EdgeDecision>* decisions) {
    kept_[k] = 0;
    (*decisions)[k].kind = EdgeDecision::Kind::kRejected;
    (*decisions)[k].reason = EdgeDecision::Reason::kPosterior;
    (*decisions)[k].round = -1;
  }
  // Reject() of one kept at the last Retest(): the predictions queried so
  // far no longer bound the next ones.
  void Drop(int k, std::vector<EdgeDecision>* decisions) {
    Reject(k, decisions);
    first_valid_retest_ = retests_ + 1;
  }
  // Leave-one-out chi2 (innovation.h) at `poses` of every accepted loop
  // closure, into *edges and *loo.
  void AcceptedLeaveOneOut(const Poses& poses,
                           const RelativePoseCovariance<Traits>& posterior,
                           std::vector<int>* edges,
                           std::vector<double>* loo) const;
  // Group data snooping: an accepted loop closure with a rejected sibling
  // (kSiblingReach; a group partly accepted) is tested with its accepted
  // siblings, nearest first and at most kMaxJointPairs, left out together
  // (GroupLeaveOneOutChiSquare): wrong siblings hold each other in place,
  // so each passes leave-one-out while the others stay (sim2d + 10x10
  // groups, seed 1: two kept at chi2 8 and 7.5, together 56, 1.083x f*).
  // A group beyond `band` for one member and the test's threshold for each
  // other one leaves: the loop closures it returns.
  std::vector<int> GroupsBeyondBand(
      const Poses& poses, const RelativePoseCovariance<Traits>& posterior,
      double band) const;
  // How far a loop closure's chi2 may reach and be kept: kTailMargin times
  // the reach of the accepted ones' leave-one-out chi2 `loo` as one tail
  // (tail_reach.h), within [q, max(kSecondChance q, threshold)] for
  // q = threshold scale_. The top never cuts below the stated information's
  // own threshold: on intel (scale 0.018) true loop closures reach chi2 1.6
  // in one continuous tail, beyond 4q = 1.2.
  double Band(const std::vector<double>& loo, double threshold) const {
    const double q = threshold * scale_;
    return std::clamp(kTailMargin * TailReach(loo, q, kTailMargin), q,
                      std::max(kSecondChance * q, threshold));
  }
  // The a-posteriori variance factor of the kept graph at `poses`: f over
  // its degrees of freedom d (|E_kept| - |V| + 1), the factor by which the
  // stated covariances are too small (> 1) or too large (< 1) on this graph
  // (the geodesists' variance of unit weight). The tests divide chi2 by it,
  // so that on a graph whose information is uniformly pessimistic (intel:
  // 0.02) a wrong loop closure does not pass on the slack. Only ever
  // stricter: clamped to [1e-4, 1], 1 until 10 loop closures are kept (an
  // over-confident graph is the second chance's case).
  double VarianceFactor(const Poses& poses, int num_vertices) const;
  // f / d of the kept graph, unclamped; NaN below 10 loop closures.
  double RawVarianceFactor(const Poses& poses, int num_vertices) const;
  // d of the kept graph: kDof per loop, less the rotations its loop closures
  // leave free (FreeRotations; the tree's one bridge to a rotation-free
  // prior is the gauge of the rotation the others leave free).
  int DegreesOfFreedom(int num_vertices) const;
  // VarianceFactor() of a RawVarianceFactor().
  static double ClampedVarianceFactor(double raw) {
    return std::isfinite(raw) ? std::clamp(raw, 1e-4, 1.0) : 1.0;
  }
  // Whether a loop closure j with in_play[j] corroborates loop closure k
  // (RobustOptions::corroboration_confidence): their pair cycle passes at
  // `threshold` and predicts k more sharply than k's odometry cycle.
  bool Corroborated(int k, const std::vector<char>& in_play,
                    double threshold);
  // Corroborated() of each of the distinct loop closures `ks`, on the
  // threads (each search writes only its own loop closure's cache).
  std::vector<char> CorroboratedAll(const std::vector<int>& ks,
                                    const std::vector<char>& in_play,
                                    double threshold);
  // Appends (key[k], k) for each of `ks` that CorroboratedAll() finds
  // corroborated.
  void AppendCorroborated(const std::vector<int>& ks,
                          const std::vector<char>& in_play, double threshold,
                          const std::vector<double>& key,
                          std::vector<std::pair<double, int>>* out) {
    const std::vector<char> corroborated =
        CorroboratedAll(ks, in_play, threshold);
    for (size_t i = 0; i < ks.size(); ++i) {
      if (corroborated[i]) out->emplace_back(key[ks[i]], ks[i]);
    }
  }
  // Accepts the first *count of `candidates` (sorted, sharpest first) as of
  // `round` and solves the kept graph from *poses with solve(poses). Loop
  // closures that each passed alone may still contradict the graph
  // together (a group of wrong ones that agree with each other, or many on
  // loose predictions at once): while the variance factor jumps beyond
  // RobustOptions::max_factor_jump times `factor_before` (if finite), they
  // are undone and *poses restored; those whose s at the failed result
  // stands out (kCulprit) leave the batch and the rest is tried again, or
  // where none stands out, the first half. True if it shrank the batch;
  // *factor_after is RawVarianceFactor() at the result. Stops at a failed
  // solve, leaving it accepted.
  template <typename SolveFn>
  bool AcceptGuarded(const std::vector<std::pair<double, int>>& candidates,
                     double factor_before, int num_vertices, int round,
                     size_t* count, Poses* poses,
                     std::vector<EdgeDecision>* decisions, SolveFn solve,
                     double* factor_after);

  const SolverOptions& options_;
  const Constraints& constraints_;
  const Constraints& original_;
  const double information_scale_;
  const bool may_rescale_;
  double overconfidence_ = 1.0;
  SolverSummary* summary_;
  std::vector<char> kept_;
  std::vector<char> trusted_;  // the odometry tree's edges
  // Omega_k^-1 of every loop closure, and its FreeRotations().
  std::vector<Matrix, Eigen::aligned_allocator<Matrix>> covariances_;
  std::vector<int> free_rotations_;
  double scale_ = 1.0;  // VarianceFactor() of the last estimate
  SolverSummary last_;  // of the method's solve
  std::vector<std::pair<std::string, double>> stages_;
  PairwiseConsistency<Traits> pairwise_;
  std::vector<double> odometry_spread_;  // PredictionSpread of each's cycle
  // The odometry's prediction covariance of each loop closure, and the chi2
  // against it beyond which Retest() needs no query (kHopeless times the
  // test's threshold).
  std::vector<Matrix, Eigen::aligned_allocator<Matrix>> odometry_predictions_;
  double hopeless_ = std::numeric_limits<double>::infinity();
  // Each loop closure's last queried posterior prediction covariance and
  // the Retest() that queried it (-1: none); those of Retest() number
  // first_valid_retest_ on bound the current ones (Drop()).
  std::vector<Matrix, Eigen::aligned_allocator<Matrix>> last_predictions_;
  std::vector<int> predicted_in_;
  int retests_ = 0;
  int first_valid_retest_ = 0;
  double beyond_reach_ = std::numeric_limits<double>::infinity();
  // Every loop closure that corroborates k, once a search among those in
  // play found none (the pair tests do not change with the estimate).
  std::vector<std::vector<int>> corroborators_;
  std::vector<char> has_corroborators_;
  int gauss_newton_iterations_ = 0;
  // Whether the last GaussNewton() ended converged (not given up, not out of
  // iterations).
  bool gauss_newton_converged_ = false;
  // One for the whole pipeline: it keeps its symbolic analysis while the
  // accepted graph does not change (relative_pose_covariance.h).
  RelativePoseCovariance<Traits> posterior_;
  const SpanningTree* tree_ = nullptr;  // the odometry tree, set by Run()
};

template <typename Traits>
void RobustPipeline<Traits>::ChordalStart(const Constraints& kept, int loops,
                                          int anchor_id, Poses* poses) const {
  if (kDof != 6) return;
  const double cost = Objective(*poses, kept);
  if (!(cost > kChordalStart * kDof * loops * scale_)) return;
  Poses chordal = *poses;
  std::string error;
  if (!ChordalInitialization(kept, *tree_, poses->at(anchor_id), &chordal,
                             &error, options_.num_threads)) {
    return;  // Gauss-Newton reports a singular graph itself.
  }
  const double chordal_cost = Objective(chordal, kept);
  VLOG(2) << "robust chordal start: f " << cost << " -> " << chordal_cost;
  if (chordal_cost < cost) poses->swap(chordal);
}

template <typename Traits>
bool RobustPipeline<Traits>::GaussNewton(
    int anchor_id, Poses* poses, RelativePoseCovariance<Traits>* posterior,
    std::string* error, double guard_factor, size_t batch_size) {
  const Constraints kept = Kept();
  const int loops = Loops(kept.size(), poses->size());
  ChordalStart(kept, loops, anchor_id, poses);
  gauss_newton_converged_ = false;
  const double guard_cost = guard_factor * kDof * loops;
  Eigen::VectorXd step;
  typename RelativePoseCovariance<Traits>::GaussNewtonCosts costs;
  double previous_cost = std::numeric_limits<double>::infinity();
  for (int i = 0; i < options_.robust.max_gauss_newton_iterations; ++i) {
    if (!posterior->Compute(kept, *poses, anchor_id, error, &step, &costs)) {
      return false;
    }
    ++gauss_newton_iterations_;
    if (step.size() == 0 ||
        step.cwiseAbs().maxCoeff() < options_.robust.gauss_newton_tolerance) {
      gauss_newton_converged_ = true;
      return true;
    }
    // Converged in value: the last steps of a slow tail move f (and each
    // loop closure's chi2) by less than the tests can tell, as the last
    // step did or as the next one would (kStepChiSquare).
    const double cost = costs.cost;
    VLOG(2) << "robust Gauss-Newton " << i << ": f " << cost << ", model "
            << costs.model_cost << ", step " << step.cwiseAbs().maxCoeff();
    if (std::abs(previous_cost - cost) <=
            options_.robust.gauss_newton_function_tolerance * cost ||
        cost - costs.model_cost <= kStepChiSquare * scale_) {
      gauss_newton_converged_ = true;
      return true;
    }
    // In 3D the first iteration's model already predicts the converged f
    // (sphere2500 + 100 random: 1835 for 1779 accepted, 13415 where the
    // guard halved at 17345 after five more iterations of 0.18 s). In 2D a
    // wrong batch's model can look fine while the iterates diverge
    // (manhattan: model 409, f 3296 -> 5393), and a wrong batch just beyond
    // the guard creeps (sphere2500 + 1000 random: f 1597 -> 1485 over seven
    // iterations, 1.2x the guard, then undone), which the stall catches,
    // from the third iterate on: a true batch's first full step can
    // overshoot on the odometry's rotation errors before the second lands
    // (city10000 clean: f 2994 -> 4371 at model 7.0, where the next round's
    // batch went 2898 -> 1451 -> 6.97; stalled at the second iterate, rounds
    // 4 and 5 halved three times each, 3.3 -> 2.8 s).
    const bool model_judged =
        kDof == 6 || batch_size < kLateModelBatch || i >= 1;
    if ((model_judged && costs.model_cost > kModelMargin * guard_cost) ||
        (i >= 2 && cost > guard_cost && previous_cost - cost < 0.1 * cost)) {
      VLOG(1) << "robust Gauss-Newton: given up at f " << cost << ", model "
              << costs.model_cost;
      return true;
    }
    previous_cost = cost;
    posterior->Retract(step, poses);
  }
  // The posterior at the last iterate.
  return posterior->Compute(kept, *poses, anchor_id, error);
}

template <typename Traits>
void RobustPipeline<Traits>::Retest(
    const Poses& poses, const RelativePoseCovariance<Traits>& posterior,
    std::vector<double>* chi2, std::vector<double>* spread,
    std::vector<EdgeDecision>* decisions) {
  ++retests_;
  std::vector<int> edges;
  std::vector<std::pair<int, int>> pairs;
  // The queried ones' relative poses at `poses`.
  std::vector<typename Traits::Group,
              Eigen::aligned_allocator<typename Traits::Group>>
      relative;
  int skipped = 0, skipped_stale = 0;
  for (size_t k = 0; k < constraints_.size(); ++k) {
    if (kept_[k]) continue;
    const auto& c = constraints_[k];
    const typename Traits::Group x = Relative(poses, static_cast<int>(k));
    const double bound = InnovationChiSquare(
        Traits::Measurement(c), covariances_[k], x, odometry_predictions_[k]);
    if (bound > hopeless_) {
      (*chi2)[k] = (*decisions)[k].posterior_chi_square = bound;
      (*spread)[k] = (*decisions)[k].spread = odometry_spread_[k];
      (*decisions)[k].reason = EdgeDecision::Reason::kPosterior;
      ++skipped;
      continue;
    }
    if (predicted_in_[k] >= first_valid_retest_) {
      const double stale = InnovationChiSquare(
          Traits::Measurement(c), covariances_[k], x, last_predictions_[k]);
      if (stale > beyond_reach_) {
        // The spread stays the last query's.
        (*chi2)[k] = (*decisions)[k].posterior_chi_square = stale;
        (*decisions)[k].reason = EdgeDecision::Reason::kPosterior;
        ++skipped_stale;
        continue;
      }
    }
    edges.push_back(static_cast<int>(k));
    pairs.emplace_back(c.id_begin, c.id_end);
    relative.push_back(x);
  }
  VLOG(2) << "robust tests: " << edges.size() << " queries, " << skipped
          << " beyond the odometry's bound, " << skipped_stale
          << " beyond the last prediction's";
  std::vector<Matrix, Eigen::aligned_allocator<Matrix>> predictions;
  posterior.Covariances(pairs, options_.num_threads, &predictions);
  for (size_t i = 0; i < edges.size(); ++i) {
    const int k = edges[i];
    const auto& c = constraints_[k];
    const Matrix& prediction_covariance = predictions[i];
    (*chi2)[k] = InnovationChiSquare(Traits::Measurement(c), covariances_[k],
                                     relative[i], prediction_covariance);
    (*spread)[k] = PredictionSpread(covariances_[k], prediction_covariance);
    last_predictions_[k] = prediction_covariance;
    predicted_in_[k] = retests_;
    (*decisions)[k].posterior_chi_square = (*chi2)[k];
    (*decisions)[k].spread = (*spread)[k];
    (*decisions)[k].reason = EdgeDecision::Reason::kPosterior;
  }
}

template <typename Traits>
void RobustPipeline<Traits>::AcceptedLeaveOneOut(
    const Poses& poses, const RelativePoseCovariance<Traits>& posterior,
    std::vector<int>* edges, std::vector<double>* loo) const {
  edges->clear();
  loo->clear();
  std::vector<std::pair<int, int>> pairs;
  for (size_t k = 0; k < constraints_.size(); ++k) {
    if (!kept_[k] || trusted_[k]) continue;
    edges->push_back(static_cast<int>(k));
    pairs.emplace_back(constraints_[k].id_begin, constraints_[k].id_end);
  }
  std::vector<Matrix, Eigen::aligned_allocator<Matrix>> predictions;
  posterior.Covariances(pairs, options_.num_threads, &predictions);
  for (size_t i = 0; i < edges->size(); ++i) {
    const int k = (*edges)[i];
    const auto& c = constraints_[k];
    loo->push_back(LeaveOneOutChiSquare(
        Traits::Measurement(c), covariances_[k],
        Relative(poses, k), predictions[i]));
  }
}

template <typename Traits>
std::vector<int> RobustPipeline<Traits>::GroupsBeyondBand(
    const Poses& poses, const RelativePoseCovariance<Traits>& posterior,
    double band) const {
  using Group = typename Traits::Group;
  constexpr int kMaxGroup = RelativePoseCovariance<Traits>::kMaxJointPairs;
  // Loop closures by their ends (lower id first), sorted by the lower.
  std::vector<std::pair<std::pair<int, int>, int>> by_ends;
  for (size_t k = 0; k < constraints_.size(); ++k) {
    if (trusted_[k]) continue;
    const auto& c = constraints_[k];
    by_ends.push_back({std::minmax(c.id_begin, c.id_end), static_cast<int>(k)});
  }
  std::sort(by_ends.begin(), by_ends.end());
  // The groups to test, each once (members sorted).
  std::set<std::vector<int>> tested;
  std::vector<std::vector<int>> groups;
  std::vector<char> leaving(constraints_.size(), 0);
  for (size_t i = 0; i < by_ends.size(); ++i) {
    // Not a structured binding: the lambda below captures it (C++17).
    const std::pair<int, int> ends = by_ends[i].first;
    const int k = by_ends[i].second;
    if (!kept_[k]) continue;
    // (distance, sibling) of the accepted siblings; whether one is rejected.
    std::vector<std::pair<int, int>> siblings;
    bool rejected_sibling = false;
    auto visit = [&](size_t j) {
      const auto [other, m] = by_ends[j];
      if (IdDistance(other.first, ends.first) > kSiblingReach) return false;
      if (IdDistance(other.second, ends.second) <= kSiblingReach) {
        if (kept_[m]) {
          siblings.emplace_back(
              static_cast<int>(IdDistance(other.first, ends.first) +
                               IdDistance(other.second, ends.second)),
              m);
        } else {
          rejected_sibling = true;
        }
      }
      return true;
    };
    // Outward from i in both directions while the lower ends are in reach.
    for (size_t j = i + 1; j < by_ends.size() && visit(j); ++j) continue;
    for (size_t j = i; j-- > 0 && visit(j);) continue;
    if (!rejected_sibling || siblings.empty()) continue;
    std::sort(siblings.begin(), siblings.end());
    std::vector<int> members = {k};
    for (size_t j = 0; j < siblings.size() && members.size() < kMaxGroup;
         ++j) {
      members.push_back(siblings[j].second);
    }
    std::sort(members.begin(), members.end());
    if (tested.insert(members).second) groups.push_back(std::move(members));
  }
  // Their joint covariances at once, on the threads (independent solves).
  std::vector<std::vector<std::pair<int, int>>> group_pairs;
  for (const auto& members : groups) {
    group_pairs.emplace_back();
    for (const int m : members) {
      group_pairs.back().emplace_back(constraints_[m].id_begin,
                                      constraints_[m].id_end);
    }
  }
  std::vector<Eigen::MatrixXd> joints;
  posterior.JointCovariances(group_pairs, options_.num_threads, &joints);
  for (size_t g = 0; g < groups.size(); ++g) {
    const std::vector<int>& members = groups[g];
    std::vector<MeasurementError<Group, Matrix>> errors;
    for (const int m : members) {
      const auto& c = constraints_[m];
      errors.emplace_back(Traits::Measurement(c), covariances_[m],
                          Relative(poses, m));
    }
    const double chi2 = GroupLeaveOneOutChiSquare(errors, joints[g]);
    const int others = static_cast<int>(members.size()) - 1;
    const double reach =
        band +
        ChiSquareQuantile(options_.robust.confidence, kDof * others) * scale_;
    VLOG(2) << "robust group of " << members.size() << " from loop closure "
            << members.front() << ": chi2 " << chi2 << ", reach " << reach;
    if (!(chi2 <= reach)) {
      for (const int m : members) leaving[m] = 1;
    }
  }
  std::vector<int> result;
  for (size_t k = 0; k < leaving.size(); ++k) {
    if (leaving[k]) result.push_back(static_cast<int>(k));
  }
  return result;
}

template <typename Traits>
double RobustPipeline<Traits>::RawVarianceFactor(const Poses& poses,
                                                 int num_vertices) const {
  const Constraints kept = Kept();
  const int loops = Loops(kept.size(), num_vertices);
  const int dof = DegreesOfFreedom(num_vertices);
  if (loops < 10 || dof <= 0) return std::numeric_limits<double>::quiet_NaN();
  return Objective(poses, kept) / dof;
}

template <typename Traits>
int RobustPipeline<Traits>::DegreesOfFreedom(int num_vertices) const {
  int kept = 0, free = 0;
  for (size_t k = 0; k < kept_.size(); ++k) {
    if (!kept_[k]) continue;
    ++kept;
    if (!trusted_[k]) free += free_rotations_[k];
  }
  return kDof * Loops(kept, num_vertices) - free;
}

template <typename Traits>
template <typename SolveFn>
bool RobustPipeline<Traits>::AcceptGuarded(
    const std::vector<std::pair<double, int>>& candidates,
    double factor_before, int num_vertices, int round, size_t* count,
    Poses* poses, std::vector<EdgeDecision>* decisions, SolveFn solve,
    double* factor_after) {
  const Poses before = *poses;
  // The batch, in the candidates' order: culprits leave it, the rest keep
  // their order for a halving. It only shrinks: *count == batch.size().
  std::vector<int> batch;
  for (size_t i = 0; i < *count; ++i) batch.push_back(candidates[i].second);
  bool shrank = false;
  int retries = 0;
  while (true) {
    for (size_t i = 0; i < *count; ++i) {
      const int k = batch[i];
      kept_[k] = 1;
      (*decisions)[k].kind = EdgeDecision::Kind::kInlier;
      (*decisions)[k].reason = EdgeDecision::Reason::kConsistent;
      (*decisions)[k].round = round;
    }
    *factor_after = std::numeric_limits<double>::quiet_NaN();
    if (!solve(poses)) return shrank;
    *factor_after = RawVarianceFactor(*poses, num_vertices);
    if (*count < 2 || !std::isfinite(factor_before) ||
        !(*factor_after > options_.robust.max_factor_jump * factor_before)) {
      return shrank;
    }
    std::vector<double> s(*count);
    for (size_t i = 0; i < *count; ++i) s[i] = EdgeCost(*poses, batch[i]);
    std::vector<double> sorted = s;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2,
                     sorted.end());
    const double limit = kCulprit * sorted[sorted.size() / 2];
    // Not kept at the last Retest(): its predictions still bound.
    for (size_t i = 0; i < *count; ++i) Reject(batch[i], decisions);
    *poses = before;
    shrank = true;
    size_t kept = 0;
    if (retries < kCulpritRetries) {
      for (size_t i = 0; i < *count; ++i) {
        if (!(s[i] > limit)) batch[kept++] = batch[i];
      }
    }
    if (kept > 0 && kept < *count) {
      ++retries;
      VLOG(1) << "robust round " << round << ": variance factor "
              << factor_before << " -> " << *factor_after << " with "
              << *count << " accepted; " << *count - kept
              << " beyond " << kCulprit << "x the median s left";
      batch.resize(kept);
      *count = kept;
    } else {
      VLOG(1) << "robust round " << round << ": variance factor "
              << factor_before << " -> " << *factor_after << " with "
              << *count << " accepted; halved";
      *count /= 2;
      batch.resize(*count);
    }
  }
}

template <typename Traits>
bool RobustPipeline<Traits>::Corroborated(int k,
                                          const std::vector<char>& in_play,
                                          double threshold) {
  auto corroborates = [&](int j) {
    return pairwise_.Corroborates(k, j, threshold, odometry_spread_[k]);
  };
  if (has_corroborators_[k]) {
    for (const int j : corroborators_[k]) {
      if (in_play[j]) return true;
    }
    return false;
  }
  // Those in play, nearest in the input's order first: a front end lists
  // loop closures as it finds them, so a corroborating neighbor is usually
  // close by and the search ends early. The order changes no answer.
  const int num_edges = static_cast<int>(constraints_.size());
  for (int step = 1; step < num_edges; ++step) {
    for (const int j : {k - step, k + step}) {
      if (j >= 0 && j < num_edges && in_play[j] && !trusted_[j] &&
          corroborates(j)) {
        return true;
      }
    }
  }
  // Every one that corroborates k, for later searches among other loop
  // closures in play: of those in play now none does (above), so only the
  // others are tested (torus3D + 1000 local: 227k pair tests -> 126k,
  // sphere2500 + 1000 random 41k -> 38k; the same decisions).
  has_corroborators_[k] = 1;
  for (int j = 0; j < num_edges; ++j) {
    if (j != k && !trusted_[j] && !in_play[j] && corroborates(j)) {
      corroborators_[k].push_back(j);
    }
  }
  return false;
}

template <typename Traits>
std::vector<char> RobustPipeline<Traits>::CorroboratedAll(
    const std::vector<int>& ks, const std::vector<char>& in_play,
    double threshold) {
  std::vector<char> corroborated(ks.size(), 0);
  mcb::ParallelFor(
      0, static_cast<int>(ks.size()), options_.num_threads,
      [&](int, int i) {
        corroborated[i] = Corroborated(ks[i], in_play, threshold);
      },
      /*min_per_thread=*/4);
  return corroborated;
}

template <typename Traits>
double RobustPipeline<Traits>::VarianceFactor(const Poses& poses,
                                              int num_vertices) const {
  return ClampedVarianceFactor(RawVarianceFactor(poses, num_vertices));
}

template <typename Traits>
bool RobustPipeline<Traits>::SolveKept(bool from_poses, Poses* poses,
                                       SolverSummary* summary) {
  const auto start = Clock::now();
  SolverOptions options = options_;
  options.robust.enabled = false;
  if (from_poses) options.initialization = Initialization::kInput;
  // From the estimate, the rounds' Gauss-Newton optimum of the same graph,
  // the method's first step is already short: stopping after it
  // (SolverOptions::predicted_convergence) saves the factorization that
  // only certified it (sphere2500 clean: 2 -> 1, clean solve 0.27 -> 0.14 s;
  // torus3D 0.50 -> 0.34 s; final f within 3e-9).
  if (from_poses) options.predicted_convergence = true;
  *summary = SolverSummary();
  const bool ok = Solve(options, Kept(/*original=*/true), poses, summary,
                        nullptr);
  stages_.emplace_back(from_poses ? "clean_solve" : "clean_solve_restart",
                       SecondsSince(start));
  return ok;
}

template <typename Traits>
bool RobustPipeline<Traits>::Run(Poses* poses, Poses* initial_poses) {
  const auto run_start = Clock::now();
  const RobustOptions& robust = options_.robust;
  const int num_edges = static_cast<int>(constraints_.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<int> extra_ids;
  for (const auto& [id, pose] : *poses) extra_ids.push_back(id);
  const SpanningTree tree =
      BuildSpanningTree(EdgeEndpoints(constraints_), extra_ids);
  tree_ = &tree;
  if (!tree.IsConnected()) {
    // Solve() reports the input error.
    SolverOptions options = options_;
    options.robust.enabled = false;
    return Solve(options, constraints_, poses, summary_, initial_poses);
  }
  auto fail = [this](const std::string& message) {
    *summary_ = SolverSummary();
    summary_->termination_type = TerminationType::INVALID_INPUT;
    summary_->message = message;
    return false;
  };

  // 1. The tree trusted, the estimate at the odometry; the first tests
  // against the odometry cycles.
  auto stage_start = Clock::now();
  std::string error;
  std::vector<double> chi2, spread;
  if (!OdometryCycleChiSquares(constraints_, tree, &chi2, &error, &spread,
                               &odometry_predictions_) ||
      !pairwise_.Build(constraints_, tree, &error)) {
    return fail(error);
  }
  odometry_spread_ = spread;
  corroborators_.assign(num_edges, {});
  has_corroborators_.assign(num_edges, 0);
  kept_.assign(num_edges, 0);
  std::vector<EdgeDecision> decisions(num_edges);
  covariances_.resize(num_edges);
  free_rotations_.assign(num_edges, 0);
  trusted_.assign(num_edges, 0);
  for (const auto& edge : tree.edges) {
    kept_[edge.constraint] = trusted_[edge.constraint] = 1;
  }
  for (int k = 0; k < num_edges; ++k) {
    EdgeDecision& d = decisions[k];
    d.posterior_chi_square = d.spread = d.s = nan;
    if (kept_[k]) {
      d.odometry_chi_square = nan;
      continue;
    }
    if (!ConstraintCovariance(constraints_[k], k, &covariances_[k], &error)) {
      return fail(error);
    }
    free_rotations_[k] = FreeRotations(covariances_[k]);
    d.kind = EdgeDecision::Kind::kRejected;
    d.reason = EdgeDecision::Reason::kOdometryCycle;
    d.odometry_chi_square = chi2[k];
    d.spread = spread[k];
  }
  const auto anchor = poses->find(tree.root_id);
  const typename Traits::Pose anchor_pose =
      anchor != poses->end() ? anchor->second : typename Traits::Pose();
  Poses estimate;
  ComposeAlongTree(tree, Measurements(constraints_), anchor_pose, &estimate);
  const Poses start = estimate;
  if (initial_poses != nullptr) *initial_poses = start;
  stages_.emplace_back("odometry_cycles", SecondsSince(stage_start));

  // 2. Rounds of acceptance, sharpest prediction first.
  const double threshold = ChiSquareQuantile(robust.confidence, kDof);
  hopeless_ = kHopeless * threshold;
  beyond_reach_ = kBeyondReach * threshold;
  last_predictions_.resize(num_edges);
  predicted_in_.assign(num_edges, -1);
  const double corroboration =
      ChiSquareQuantile(robust.corroboration_confidence, kDof);
  // Before any loop closure is kept the variance factor comes from the
  // odometry cycles themselves (kOdometryScaleQuantile), at most 1. On intel
  // (pessimistic information, odometry-cycle chi2 ~0.01) it keeps the first
  // rounds from accepting wrong loop closures on short cycles, which pass
  // the test at the stated information.
  // Each chi2 against its own dimensions' quantile (FreeRotations).
  {
    std::vector<double> odometry;
    for (int k = 0; k < num_edges; ++k) {
      const int dof = kDof - free_rotations_[k];
      if (!kept_[k] && dof > 0) {
        odometry.push_back(chi2[k] /
                           ChiSquareQuantile(kOdometryScaleQuantile, dof));
      }
    }
    if (odometry.size() >= 10) {
      const size_t at =
          static_cast<size_t>(kOdometryScaleQuantile * odometry.size());
      std::nth_element(odometry.begin(), odometry.begin() + at,
                       odometry.end());
      scale_ = std::clamp(odometry[at], 1e-4, 1.0);
      VLOG(1) << "robust: variance factor from the odometry cycles " << scale_;
    }
  }
  double test_seconds = 0.0, gauss_newton_seconds = 0.0;
  const int num_vertices = static_cast<int>(tree.vertex_ids.size());
  int rounds = 0;
  // Whether loop closures left the kept set after the estimate had moved
  // with them (the restart's case, below): in the rounds, once the rest's
  // f fell by more than kBend as the estimate relaxed without them. A
  // shrunk round does not count: it restores the estimate from before.
  bool bent = false;
  // Whether chi2 and spread are those at the estimate, a converged
  // Gauss-Newton's, with posterior_ factorized there.
  bool tested_at_optimum = false;
  // `schedule` counts the rounds of the spread schedule; a round that had to
  // halve its acceptance does not advance it, within max_extra_rounds.
  int schedule = 0;
  const int max_iterations = robust.max_rounds + robust.max_extra_rounds;
  for (int round = 0; schedule < robust.max_rounds && round < max_iterations;
       ++round) {
    // In play: the accepted loop closures and those that pass; of the
    // latter, those beyond the corroboration threshold need a corroborator.
    std::vector<char> in_play(num_edges, 0);
    for (int k = 0; k < num_edges; ++k) {
      in_play[k] = kept_[k] || chi2[k] <= threshold * scale_;
    }
    std::vector<std::pair<double, int>> passing;
    std::vector<int> to_corroborate;
    for (int k = 0; k < num_edges; ++k) {
      if (kept_[k] || !in_play[k]) continue;
      if (chi2[k] <= corroboration * scale_) {
        passing.emplace_back(spread[k], k);
      } else {
        to_corroborate.push_back(k);
      }
    }
    AppendCorroborated(to_corroborate, in_play, threshold, spread, &passing);
    if (passing.empty()) break;
    std::sort(passing.begin(), passing.end());
    // Round r of the schedule takes the passing loop closures of spread up
    // to sharp_spread growth^r (at least up to twice the sharpest one); the
    // last takes every passing one. A reach by spread, not a share of the
    // passing ones: the share grows with the wrong loop closures, which pass
    // on loose predictions (intel + 1000 random: the first round's share
    // reached spread 3e4 and took in wrong ones the rounds never shed).
    const bool last = schedule + 1 >= robust.max_rounds;
    const double reach =
        std::max(robust.sharp_spread * std::pow(robust.spread_growth, schedule),
                 2.0 * passing[0].first);
    size_t count = 0;
    while (count < passing.size() &&
           (last || passing[count].first <= reach)) {
      ++count;
    }
    const double factor_before =
        round > 0 ? RawVarianceFactor(estimate, num_vertices) : nan;
    RelativePoseCovariance<Traits>& posterior = posterior_;
    bool solved = true;
    double factor_after = nan;
    const bool shrank = AcceptGuarded(
        passing, factor_before, num_vertices, round, &count, &estimate,
        &decisions,
        [&](Poses* p) {
          stage_start = Clock::now();
          solved = GaussNewton(
              tree.root_id, p, &posterior, &error,
              count >= 2 && std::isfinite(factor_before)
                  ? robust.max_factor_jump * factor_before
                  : std::numeric_limits<double>::infinity(),
              count);
          gauss_newton_seconds += SecondsSince(stage_start);
          return solved;
        },
        &factor_after);
    if (!solved) return fail("robust: " + error);
    rounds = round + 1;
    VLOG(1) << "robust round " << round << ": accepted " << count << " of "
            << passing.size() << " passing";

    stage_start = Clock::now();
    // Below 10 accepted loop closures the kept graph says nothing yet: the
    // odometry cycles' estimate stays.
    if (std::isfinite(factor_after)) {
      scale_ = ClampedVarianceFactor(factor_after);
    }
    // Data snooping: an accepted loop closure that the others now contradict
    // (leave-one-out chi2 beyond Band()) leaves the kept set and is tested
    // again with the rest; a wrong one accepted early cannot then bend the
    // estimate against the true ones that follow.
    std::vector<int> accepted_edges;
    std::vector<double> loo;
    AcceptedLeaveOneOut(estimate, posterior, &accepted_edges, &loo);
    const double band = Band(loo, threshold);
    int dropped = 0;
    for (size_t i = 0; i < accepted_edges.size(); ++i) {
      const int k = accepted_edges[i];
      if (loo[i] > band) {
        Drop(k, &decisions);
        ++dropped;
      }
    }
    if (dropped > 0) {
      const double bent_cost = Objective(estimate, Kept());
      if (!GaussNewton(tree.root_id, &estimate, &posterior, &error)) {
        return fail("robust: " + error);
      }
      const double cost = Objective(estimate, Kept());
      if (bent_cost - cost > kBend * cost) bent = true;
      VLOG(1) << "robust round " << round << ": dropped " << dropped
              << ", f of the rest " << bent_cost << " -> " << cost;
    }
    Retest(estimate, posterior, &chi2, &spread, &decisions);
    tested_at_optimum = gauss_newton_converged_;
    test_seconds += SecondsSince(stage_start);
    // A shrunk round repeats its step of the schedule, while the extra
    // rounds left can still finish it.
    if (!shrank ||
        max_iterations - (round + 1) <= robust.max_rounds - schedule) {
      ++schedule;
    }
  }
  stages_.emplace_back("gauss_newton", gauss_newton_seconds);
  stages_.emplace_back("posterior_tests", test_seconds);

  // 3. Last tests, at the optimum of the kept graph by Gauss-Newton: its
  // posterior is the tests' anyway, and a pass costs a few factorizations,
  // not a solve by the requested method (manhattan + 100 random: three
  // passes, 0.25 s each by CB-MCB).
  // Where the rounds' last Gauss-Newton converged (by the same criteria) and
  // their tests ran at its result, neither is repeated: the first pass below
  // reads the same chi2 and the same posterior (torus3D clean: a
  // factorization, a selected inverse and the queries, 7.2 -> 6.8 s).
  *poses = estimate;
  stage_start = Clock::now();
  if (!tested_at_optimum &&
      !GaussNewton(tree.root_id, poses, &posterior_, &error)) {
    return fail("robust: " + error);
  }
  gauss_newton_seconds = SecondsSince(stage_start);
  // Last tests at the optimum of the kept graph (scaled by its variance
  // factor, as in the rounds), against Band(): an accepted loop closure
  // beyond it leaves (a wrong one the rounds took before the true ones that
  // contradict it arrived: MIT + 100 random, one at leave-one-out chi2 60
  // where the true ones reach 7.6, 43x -> 1.02x); a rejected one within it
  // joins; Gauss-Newton runs again. The band keeps a stiff true
  // loop closure the rounds' tests at Gauss-Newton iterates found just
  // inconsistent (manhattan: one of information 1e4 at chi2 30 > q = 21),
  // which costs little to keep and a lot to drop (its s would be ~6500 at
  // the result without it). The band is the first pass's at most: the loop
  // closures the last tests admit must not widen the band that admitted
  // them (MIT + 100 local: each pass's band grew by the tail just admitted,
  // 21 -> 84, and let in 36 wrong ones, 42x -> 11x).
  double widest = std::numeric_limits<double>::infinity();
  double first_factor = nan;
  // The pass that dropped each loop closure (-1: none). A dropped one joins
  // again in a later pass only within q, not on the band's second chance:
  // the last pass's joining is not tested again, so one that left on its
  // leave-one-out chi2 would come back for good (sim2d + 10x10 groups, seed
  // 2: a wrong one at chi2 28.7 dropped in the second pass, back in the
  // third at 25 with a corroborator, 1.037x f*; intel + 1000 random, seed 0,
  // 1.061x). Within q it may: the leave-one-out chi2 is first order at the
  // estimate with it, the test at the estimate without it (tinyGrid3D: a
  // true one dropped at leave-one-out 22.5 costs the rest 10.8, chi2 11).
  std::vector<int> dropped_in(num_edges, -1);
  for (int again = 0; again < 3; ++again) {
    stage_start = Clock::now();
    // Gauss-Newton left the posterior factorized at *poses.
    const RelativePoseCovariance<Traits>& posterior = posterior_;
    scale_ = VarianceFactor(*poses, num_vertices);
    if (again > 0 || !tested_at_optimum) {
      Retest(*poses, posterior, &chi2, &spread, &decisions);
    }
    // The band: as far out as the accepted loop closures' leave-one-out
    // chi2 reach as one tail (tail_reach.h), kTailMargin beyond it, within
    // Band()'s range. An accepted one beyond the band leaves (a wrong
    // one that the rounds took before the true ones that contradict it
    // arrived), a rejected one within it may join.
    std::vector<int> accepted_edges;
    std::vector<double> loo;
    AcceptedLeaveOneOut(*poses, posterior, &accepted_edges, &loo);
    const double band = std::min(Band(loo, threshold), widest);
    widest = band;
    int dropped = 0;
    auto drop = [&](int k) {
      Drop(k, &decisions);
      dropped_in[k] = again;
      ++dropped;
    };
    // Beyond the test's threshold an accepted loop closure stays only if
    // another accepted one corroborates it, as one joins below: the band is
    // for a heavy tail, whose true members have neighbors that share their
    // error (kitti_00 + 1000 local, seed 1: a wrong 8-step one accepted in
    // round 0 at leave-one-out chi2 ~8 against q = 4.2, 1.082x f* -> 1.0).
    // Decided before any leaves, so that the order does not matter.
    const double q = threshold * scale_;
    std::vector<char> leave(accepted_edges.size(), 0);
    std::vector<int> beyond_q, at;  // within the band, beyond q
    for (size_t i = 0; i < accepted_edges.size(); ++i) {
      leave[i] = !(loo[i] <= band);
      if (!leave[i] && loo[i] > q) {
        beyond_q.push_back(accepted_edges[i]);
        at.push_back(static_cast<int>(i));
      }
    }
    const std::vector<char> stays =
        CorroboratedAll(beyond_q, kept_, threshold);
    for (size_t i = 0; i < at.size(); ++i) leave[at[i]] = !stays[i];
    for (size_t i = 0; i < accepted_edges.size(); ++i) {
      if (leave[i]) {
        drop(accepted_edges[i]);
        decisions[accepted_edges[i]].posterior_chi_square = loo[i];
      }
    }
    for (const int k : GroupsBeyondBand(*poses, posterior, band)) {
      if (kept_[k]) drop(k);
    }
    VLOG(1) << "robust second chance: band " << band << " (q "
            << q << "), dropped " << dropped;
    // Beyond the test's threshold q a loop closure joins only if an
    // accepted one corroborates it: manhattan's stiff true ones lie among
    // others that agree with them, while MIT's wrong ones within the band
    // (chi2 17-34 against a band of 33 with 100 local) stand alone. Within
    // q none is asked for (asking from the corroboration threshold on, as
    // the rounds do, drops two of manhattan's true ones: 1.003x f*).
    std::vector<std::pair<double, int>> joining;
    std::vector<int> candidates;  // never dropped, within the band beyond q
    for (int k = 0; k < num_edges; ++k) {
      if (kept_[k] || dropped_in[k] == again) continue;
      if (dropped_in[k] >= 0) {
        if (chi2[k] <= q) joining.emplace_back(chi2[k], k);
      } else if (chi2[k] <= band) {
        if (chi2[k] <= q) {
          joining.emplace_back(chi2[k], k);
        } else {
          candidates.push_back(k);
        }
      }
    }
    AppendCorroborated(candidates, kept_, threshold, chi2, &joining);
    std::sort(joining.begin(), joining.end());
    stages_.emplace_back("posterior_tests", SecondsSince(stage_start));
    if (dropped > 0) bent = true;
    if (joining.empty() && dropped == 0) break;
    // Those joining are guarded as a round is, against the variance factor
    // of the first pass (MIT + 1000 random: the band reached 65 and let in
    // hundreds of wrong loop closures at once, and passes that each stay
    // within the jump still add up).
    if (!std::isfinite(first_factor)) {
      first_factor = RawVarianceFactor(*poses, num_vertices);
    }
    const double factor_before = first_factor;
    size_t count = joining.size();
    bool solved = true;
    double factor_after = nan;
    AcceptGuarded(
        joining, factor_before, num_vertices, rounds, &count, poses,
        &decisions,
        [&](Poses* p) {
          stage_start = Clock::now();
          solved = GaussNewton(tree.root_id, p, &posterior_, &error);
          gauss_newton_seconds += SecondsSince(stage_start);
          return solved;
        },
        &factor_after);
    if (!solved) return fail("robust: " + error);
  }
  stages_.emplace_back("last_tests/gauss_newton", gauss_newton_seconds);
  if (may_rescale_) {
    // A pass at the information divided by `factor` divides every chi2 by
    // it; it is run only if a rejected loop closure would then lie within
    // the band (its chi2 from the last pass, before its Gauss-Newton):
    // otherwise it would keep the same set (clean prefixes of smallGrid3D
    // with nothing rejected: 2x the time for a 7e-6 change of f).
    const double factor = RawVarianceFactor(*poses, num_vertices);
    bool could_join = false;
    for (int k = 0; k < num_edges && factor > kOverconfident && !could_join;
         ++k) {
      could_join = !kept_[k] && chi2[k] <= factor * widest;
    }
    if (could_join) {
      VLOG(1) << "robust: variance factor " << factor
              << " of the kept graph: over-confident information, decided "
                 "again divided by it";
      overconfidence_ = factor;
      return true;
    }
  }

  // 4. The clean graph by the requested method, from the estimate.
  if (!SolveKept(true, poses, &last_)) {
    *summary_ = last_;
    return false;
  }
  // The kept graph also from the method's own start (CB: the measurements),
  // keeping the lower f: the rounds' Gauss-Newton can leave the estimate in
  // another basin after a wrong loop closure bent it and left (MIT + 10x10
  // groups, seed 2: every false one rejected, every true one kept, yet f
  // 3.97x from the estimate and f* from the measurements, before the
  // corroboration rule kept that wrong one out). Only then (`bent`): an
  // estimate that only ever moved with the loop closures it keeps is the
  // incremental solution of the kept graph (sphere2500 clean: the restart
  // was a second full solve, 1.0 of 6.9 s). And only if the result fails
  // the global test, f beyond chi2(d)'s `confidence` quantile at the stated
  // information (that MIT result: f 164 for a quantile of ~100): over the
  // 3-seed 2D sweep and the 3D cases the restart never ended lower by more
  // than 3e-9 of f where it passed, and cost 0.6 s of 4 on sphere2500's.
  auto passes_global_test = [&] {
    const int dof = DegreesOfFreedom(num_vertices);
    return dof > 0 && last_.final_cost / information_scale_ <=
                          ChiSquareQuantile(robust.confidence, dof);
  };
  if (bent && last_.IsSolutionUsable() &&
      options_.initialization != Initialization::kInput &&
      !passes_global_test()) {
    Poses restart = *poses;
    SolverSummary summary;
    if (SolveKept(false, &restart, &summary) && summary.IsSolutionUsable() &&
        summary.final_cost < last_.final_cost) {
      poses->swap(restart);
      last_ = summary;
    }
  }

  const ceres::LossFunction* loss = options_.loss_function.get();
  for (int k = 0; k < num_edges; ++k) {
    decisions[k].s = EdgeCost(*poses, k, /*original=*/true);
    if (loss == nullptr || !kept_[k] ||
        decisions[k].kind == EdgeDecision::Kind::kTrusted) {
      continue;
    }
    double derivative = 1.0;
    EvaluateLoss(loss, decisions[k].s, &derivative);
    if (derivative < kRejectedLossDerivative) {
      decisions[k].kind = EdgeDecision::Kind::kRejected;
      decisions[k].reason = EdgeDecision::Reason::kRobustLoss;
    }
  }

  // The summary: the method's, on the whole input graph.
  *summary_ = last_;
  summary_->num_edges = num_edges;
  summary_->nu = num_edges - summary_->num_vertices + 1;
  summary_->robust = true;
  summary_->robust_rounds = rounds;
  summary_->robust_gauss_newton_iterations = gauss_newton_iterations_;
  summary_->robust_variance_factor = scale_;
  summary_->robust_information_scale = information_scale_;
  summary_->initial_cost = Objective(start, original_);
  summary_->final_cost = Objective(*poses, original_);
  summary_->has_loss_function = loss != nullptr;
  summary_->initial_robust_cost = summary_->initial_cost;
  summary_->final_robust_cost =
      loss != nullptr ? RobustObjective(*poses, original_, loss)
                      : summary_->final_cost;
  summary_->edge_decisions = std::move(decisions);
  summary_->rejected_edges.clear();
  for (int k = 0; k < num_edges; ++k) {
    if (summary_->edge_decisions[k].kind == EdgeDecision::Kind::kRejected) {
      summary_->rejected_edges.push_back(k);
    }
  }
  summary_->stage_seconds.clear();
  for (const auto& [stage, seconds] : stages_) {
    summary_->AddStageTime(stage, seconds);
  }
  for (const auto& [stage, seconds] : last_.stage_seconds) {
    summary_->AddStageTime("clean_solve/" + stage, seconds);
  }
  summary_->total_seconds = SecondsSince(run_start);
  return true;
}

// The pipeline on a copy: it overwrites the poses before its last solves, and
// a rejected input (false) must leave the caller's poses untouched, as Solve
// promises (found by fuzz/solver_fuzzer.cc: an indefinite information on a
// tree edge is only refused by the clean solve).
template <typename Traits>
bool RunRobustPipeline(const SolverOptions& options,
                       const typename Traits::Constraints& constraints,
                       typename Traits::Poses* poses, SolverSummary* summary,
                       typename Traits::Poses* initial_poses) {
  const auto start = Clock::now();
  // Over-confident information (kOverconfident): the decisions again, with
  // every information matrix divided by the factor found so far.
  // Decided on: the input's constraints until a pass rescales.
  typename Traits::Constraints scaled;
  const typename Traits::Constraints* decided_on = &constraints;
  double information_scale = 1.0;
  double rescaled_seconds = 0.0;
  typename Traits::Poses result;
  bool fall_back = false;
  double last_factor = std::numeric_limits<double>::infinity();
  for (int rescales = 0;; ++rescales) {
    const auto pass_start = Clock::now();
    RobustPipeline<Traits> pipeline(options, *decided_on, constraints,
                                    information_scale,
                                    rescales < kMaxRescales && !fall_back,
                                    summary);
    result = *poses;
    if (!pipeline.Run(&result, initial_poses)) return false;
    const double factor = pipeline.overconfidence();
    if (!(factor > 1.0)) break;
    rescaled_seconds += SecondsSince(pass_start);
    VLOG(1) << "robust: pass " << rescales << " kept graph's variance factor "
            << factor << " at information divided by " << information_scale;
    information_scale *= factor;
    // A later pass's factor beyond kSettled, or a division beyond
    // kMaxInformationScale: wrong loop closures were kept, the information
    // is not that over-confident. The decisions at the stated information
    // stand, made again (the first pass stopped before its clean solve).
    // The over-confident clean graphs of the benchmark (x4) settle in one
    // pass: factors 1.7-3.8.
    const bool unsettled =
        rescales > 0 && !(factor < std::min(last_factor, kSettled));
    last_factor = factor;
    if (unsettled || information_scale > kMaxInformationScale) {
      VLOG(1) << "robust: factor not settling (or the division beyond "
              << kMaxInformationScale << "), back to the stated information";
      fall_back = true;
      decided_on = &constraints;
      information_scale = 1.0;
      continue;
    }
    if (decided_on == &constraints) scaled = constraints;
    decided_on = &scaled;
    for (auto& c : scaled) c.information /= factor;
  }
  if (rescaled_seconds > 0.0) {
    // The passes that stopped before their clean solve.
    summary->AddStageTime("over_confident_passes", rescaled_seconds);
    summary->total_seconds = SecondsSince(start);
  }
  poses->swap(result);
  return true;
}

}  // namespace

bool SolveRobust(const SolverOptions& options,
                 const VectorOfConstraints& constraints, MapOfPoses* poses,
                 SolverSummary* summary, MapOfPoses* initial_poses) {
  return RunRobustPipeline<CycleTraits3d>(options, constraints, poses, summary,
                                          initial_poses);
}

bool SolveRobust(const SolverOptions& options,
                 const VectorOfConstraints2d& constraints, MapOfPoses2d* poses,
                 SolverSummary* summary, MapOfPoses2d* initial_poses) {
  return RunRobustPipeline<CycleTraits2d>(options, constraints, poses, summary,
                                          initial_poses);
}

}  // namespace cbpgo
