#include "cbpgo/robust/robust_solver.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/chi_square.h"
#include "cbpgo/objective.h"
#include "cbpgo/robust/innovation.h"
#include "cbpgo/robust/odometry_cycles.h"
#include "cbpgo/robust/relative_pose_covariance.h"
#include "cbpgo/spanning_tree.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

using Clock = std::chrono::steady_clock;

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

  RobustPipeline(const SolverOptions& options, const Constraints& constraints,
                 SolverSummary* summary)
      : options_(options), constraints_(constraints), summary_(summary) {}

  bool Run(Poses* poses, Poses* initial_poses);

 private:
  // Solves the graph of the edges with kept_[k] from *poses (the input's
  // poses on the first call, the last result after), with `loss` or none.
  bool SolveKept(const std::shared_ptr<const ceres::LossFunction>& loss,
                 bool warm_start, const char* stage, Poses* poses,
                 Poses* initial_poses);
  double EdgeS(const Poses& poses, int k) const {
    const auto& c = constraints_[k];
    const auto r = EdgeResidual(poses.at(c.id_begin), poses.at(c.id_end), c);
    return r.dot(c.information * r);
  }
  void Reject(int k, EdgeDecision::Reason reason) {
    kept_[k] = 0;
    decisions_[k].kind = EdgeDecision::Kind::kRejected;
    decisions_[k].reason = reason;
  }

  const SolverOptions& options_;
  const Constraints& constraints_;
  SolverSummary* summary_;
  std::vector<char> kept_;
  std::vector<EdgeDecision> decisions_;
  SolverSummary last_;  // of the last solve
  int iterations_ = 0;
  std::vector<std::pair<std::string, double>> stages_;
};

template <typename Traits>
bool RobustPipeline<Traits>::SolveKept(
    const std::shared_ptr<const ceres::LossFunction>& loss, bool warm_start,
    const char* stage, Poses* poses, Poses* initial_poses) {
  const auto start = Clock::now();
  Constraints kept;
  for (size_t k = 0; k < constraints_.size(); ++k) {
    if (kept_[k]) kept.push_back(constraints_[k]);
  }
  SolverOptions options = options_;
  options.robust.enabled = false;
  options.loss_function = loss;
  if (warm_start) options.initialization = Initialization::kInput;
  last_ = SolverSummary();
  const bool ok = Solve(options, kept, poses, &last_, initial_poses);
  iterations_ += last_.iterations;
  stages_.emplace_back(stage, SecondsSince(start));
  return ok;
}

template <typename Traits>
bool RobustPipeline<Traits>::Run(Poses* poses, Poses* initial_poses) {
  const auto run_start = Clock::now();
  const RobustOptions& robust = options_.robust;
  const int num_edges = static_cast<int>(constraints_.size());
  std::vector<int> extra_ids;
  for (const auto& [id, pose] : *poses) extra_ids.push_back(id);
  const SpanningTree tree =
      BuildSpanningTree(EdgeEndpoints(constraints_), extra_ids);
  kept_.assign(num_edges, 1);
  decisions_.assign(num_edges, EdgeDecision());
  const double nan = std::numeric_limits<double>::quiet_NaN();

  // 1-2. Trusted tree; loop closures against their odometry cycles.
  std::string error;
  std::vector<double> odometry_chi2;
  if (!tree.IsConnected()) {
    // Solve() reports the input error.
    const bool ok = SolveKept(nullptr, false, "solve", poses, initial_poses);
    *summary_ = last_;
    return ok;
  }
  auto stage_start = Clock::now();
  if (!OdometryCycleChiSquares(constraints_, tree, &odometry_chi2, &error)) {
    *summary_ = SolverSummary();
    summary_->termination_type = TerminationType::INVALID_INPUT;
    summary_->message = error;
    return false;
  }
  std::vector<char> is_tree_edge(num_edges, 0);
  for (const auto& edge : tree.edges) is_tree_edge[edge.constraint] = 1;
  const double odometry_threshold =
      ChiSquareQuantile(robust.odometry_confidence, kDof);
  for (int k = 0; k < num_edges; ++k) {
    EdgeDecision& d = decisions_[k];
    d.robust_s = d.posterior_chi_square = nan;
    if (is_tree_edge[k]) {
      d.odometry_chi_square = nan;
      continue;
    }
    d.kind = EdgeDecision::Kind::kInlier;
    d.reason = EdgeDecision::Reason::kConsistent;
    d.odometry_chi_square = odometry_chi2[k];
    if (!(odometry_chi2[k] <= odometry_threshold)) {
      Reject(k, EdgeDecision::Reason::kOdometryCycle);
    }
  }
  stages_.emplace_back("odometry_cycles", SecondsSince(stage_start));

  // 3. Robust solve of the tree and the passing loop closures.
  std::shared_ptr<const ceres::LossFunction> loss = options_.loss_function;
  if (loss == nullptr) {
    loss = std::make_shared<GemanMcClureLoss>(robust.loss_scale);
  }
  Poses start;
  if (!SolveKept(loss, false, "robust_solve", poses, &start)) {
    *summary_ = last_;
    return false;
  }
  if (last_.IsSolutionUsable()) {
    for (int k = 0; k < num_edges; ++k) {
      if (is_tree_edge[k] || !kept_[k]) continue;
      decisions_[k].robust_s = EdgeS(*poses, k);
      double derivative = 1.0;
      EvaluateLoss(loss.get(), decisions_[k].robust_s, &derivative);
      if (derivative < kRejectedLossDerivative) {
        Reject(k, EdgeDecision::Reason::kRobustLoss);
      }
    }

    // 4. The clean graph from that result.
    if (!SolveKept(nullptr, true, "clean_solve", poses, nullptr)) {
      *summary_ = last_;
      return false;
    }
  }

  // 5. Second chance against the posterior of the clean solution.
  const double posterior_threshold =
      robust.posterior_confidence > 0.0
          ? ChiSquareQuantile(robust.posterior_confidence, kDof)
          : 0.0;
  for (int round = 0; robust.posterior_confidence > 0.0 &&
                      round < robust.max_posterior_rounds &&
                      last_.IsSolutionUsable();
       ++round) {
    stage_start = Clock::now();
    Constraints kept;
    for (int k = 0; k < num_edges; ++k) {
      if (kept_[k]) kept.push_back(constraints_[k]);
    }
    RelativePoseCovariance<Traits> posterior;
    if (!posterior.Compute(kept, *poses, tree.root_id, &error)) {
      LOG(WARNING) << "robust: no posterior second chance: " << error;
      break;
    }
    int num_accepted = 0;
    for (int k = 0; k < num_edges; ++k) {
      if (kept_[k]) continue;
      const auto& c = constraints_[k];
      Matrix covariance;
      if (!ConstraintCovariance(c, k, &covariance, &error)) continue;
      const double chi2 = InnovationChiSquare(
          Traits::Measurement(c), covariance,
          Traits::ToGroup(poses->at(c.id_begin)).Inverse() *
              Traits::ToGroup(poses->at(c.id_end)),
          posterior.Covariance(c.id_begin, c.id_end));
      decisions_[k].posterior_chi_square = chi2;
      if (chi2 <= posterior_threshold) {
        kept_[k] = 1;
        decisions_[k].kind = EdgeDecision::Kind::kInlier;
        decisions_[k].reason = EdgeDecision::Reason::kRehabilitated;
        ++num_accepted;
      }
    }
    stages_.emplace_back("posterior_test", SecondsSince(stage_start));
    if (num_accepted == 0) break;
    if (!SolveKept(nullptr, true, "clean_solve", poses, nullptr)) {
      *summary_ = last_;
      return false;
    }
  }

  // The summary: the last solve's, on the whole input graph.
  *summary_ = last_;
  summary_->num_edges = num_edges;
  summary_->nu = num_edges - summary_->num_vertices + 1;
  summary_->iterations = iterations_;
  summary_->has_loss_function = true;
  summary_->initial_cost = Objective(start, constraints_);
  summary_->initial_robust_cost = RobustObjective(start, constraints_, loss.get());
  summary_->final_cost = Objective(*poses, constraints_);
  summary_->final_robust_cost = RobustObjective(*poses, constraints_, loss.get());
  summary_->robust = true;
  summary_->edge_decisions = decisions_;
  summary_->rejected_edges.clear();
  summary_->num_rehabilitated = 0;
  for (int k = 0; k < num_edges; ++k) {
    if (!kept_[k]) summary_->rejected_edges.push_back(k);
    if (decisions_[k].reason == EdgeDecision::Reason::kRehabilitated) {
      ++summary_->num_rehabilitated;
    }
  }
  summary_->stage_seconds.clear();
  for (const auto& [stage, seconds] : stages_) {
    summary_->AddStageTime(stage, seconds);
  }
  summary_->total_seconds = SecondsSince(run_start);
  if (initial_poses != nullptr) *initial_poses = std::move(start);
  return true;
}

}  // namespace

bool SolveRobust(const SolverOptions& options,
                 const VectorOfConstraints& constraints, MapOfPoses* poses,
                 SolverSummary* summary, MapOfPoses* initial_poses) {
  RobustPipeline<CycleTraits3d> pipeline(options, constraints, summary);
  return pipeline.Run(poses, initial_poses);
}

bool SolveRobust(const SolverOptions& options,
                 const VectorOfConstraints2d& constraints, MapOfPoses2d* poses,
                 SolverSummary* summary, MapOfPoses2d* initial_poses) {
  RobustPipeline<CycleTraits2d> pipeline(options, constraints, summary);
  return pipeline.Run(poses, initial_poses);
}

}  // namespace cbpgo
