#include "cbpgo/ceres_adapter/vertex_based_solver.h"

#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/ceres_adapter/vertex_based_problem.h"
#include "cbpgo/internal/openmp_team_limit.h"
#include "cbpgo/mcb/parallel_for.h"
#include "cbpgo/objective.h"
#include "ceres/iteration_callback.h"
#include "ceres/problem.h"
#include "ceres/solver.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

// Logs every iteration and applies the step rule of Sec. IX. Ceres writes the
// current iterate into the parameter blocks before each call
// (update_state_every_iteration), so the step is measured in the tangent
// space between consecutive accepted iterates. Ceres' cost is F_rho / 2 of
// the residual blocks; with a robust loss the shared objective f of the
// iterate comes from `objective` (null: f = F_rho).
class StepRuleCallback : public ceres::IterationCallback {
 public:
  StepRuleCallback(const SolverOptions& options,
                   const ceres::Manifold& manifold,
                   const std::vector<double>* parameters, double constant_cost,
                   std::function<double()> objective,
                   std::chrono::steady_clock::time_point start,
                   SolverSummary* summary)
      : options_(options),
        manifold_(manifold),
        parameters_(parameters),
        previous_(*parameters),
        constant_cost_(constant_cost),
        objective_(std::move(objective)),
        start_(start),
        summary_(summary) {}

  ceres::CallbackReturnType operator()(
      const ceres::IterationSummary& ceres_summary) override {
    IterationSummary line;
    line.iteration = ceres_summary.iteration;
    line.robust_cost = 2.0 * ceres_summary.cost + constant_cost_;
    line.cost = objective_ ? objective_() : line.robust_cost;
    line.seconds = SecondsSince(start_);
    const bool moved =
        ceres_summary.iteration > 0 && ceres_summary.step_is_successful;
    if (moved) {
      line.step_norm = StepNorm();
      previous_ = *parameters_;
    }
    summary_->iterations_log.push_back(line);
    if (options_.iteration_callback) options_.iteration_callback(line);
    if (moved && line.step_norm < options_.step_tolerance) {
      step_rule_fired_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

  bool step_rule_fired() const { return step_rule_fired_; }

 private:
  double StepNorm() const {
    const int ambient = manifold_.AmbientSize();
    std::vector<double> delta(manifold_.TangentSize());
    double squared = 0.0;
    for (size_t i = 0; i < parameters_->size(); i += ambient) {
      manifold_.Minus(parameters_->data() + i, previous_.data() + i,
                      delta.data());
      for (const double d : delta) squared += d * d;
    }
    return std::sqrt(squared);
  }

  const SolverOptions& options_;
  const ceres::Manifold& manifold_;
  const std::vector<double>* parameters_;
  std::vector<double> previous_;
  const double constant_cost_;
  const std::function<double()> objective_;
  const std::chrono::steady_clock::time_point start_;
  SolverSummary* summary_;
  bool step_rule_fired_ = false;
};

template <typename Poses>
bool SolveVertexBasedImpl(
    const SolverOptions& options,
    const typename VertexBasedProblem<Poses>::Constraints& constraints,
    const typename VertexBasedProblem<Poses>::Priors& priors,
    const std::set<int>& fixed_ids, Poses* poses, SolverSummary* summary) {
  CHECK(poses != nullptr);
  CHECK(summary != nullptr);
  const auto start = std::chrono::steady_clock::now();
  const ceres::LossFunction* loss = options.loss_function.get();
  std::string error;
  const std::unique_ptr<VertexBasedProblem<Poses>> vb =
      VertexBasedProblem<Poses>::Create(constraints, priors, fixed_ids, *poses,
                                        loss, &error);
  if (vb == nullptr) {
    summary->termination_type = TerminationType::INVALID_INPUT;
    summary->message = "vertex-based solver: " + error;
    return false;
  }
  ceres::Problem& problem = vb->problem();
  // Terms that do not depend on the poses: a constant of F_rho.
  const double constant_cost =
      vb->constant_edges().empty() && vb->constant_priors().empty()
          ? 0.0
          : RobustObjective(*poses, vb->constant_edges(),
                            vb->constant_priors(), loss);

  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  if (!options.levenberg_marquardt) {
    solver_options.initial_trust_region_radius = 1e16;
    solver_options.max_trust_region_radius = 1e16;
  }
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  solver_options.max_num_iterations = options.max_num_iterations;
  solver_options.function_tolerance = 1e-16;
  solver_options.gradient_tolerance = 1e-16;
  solver_options.parameter_tolerance = 0.0;
  solver_options.num_threads = mcb::ResolveNumThreads(options.num_threads);
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.update_state_every_iteration = true;
  std::function<double()> objective;
  if (loss != nullptr) {
    objective = [&]() {
      Poses current;
      vb->GetPoses(&current);
      return Objective(current, constraints, priors);
    };
  }
  StepRuleCallback callback(options, vb->manifold(), &vb->parameters(),
                            constant_cost, objective, start, summary);
  solver_options.callbacks.push_back(&callback);

  summary->iterations_log.clear();
  summary->num_threads = solver_options.num_threads;
  summary->initial_cost = Objective(*poses, constraints, priors);
  summary->initial_robust_cost =
      RobustObjective(*poses, constraints, priors, loss);
  ceres::Solver::Summary ceres_summary;
  {
    // CHOLMOD's factorizations inside (openmp_team_limit.h).
    const internal::OpenMpTeamLimit limit(solver_options.num_threads);
    ceres::Solve(solver_options, &problem, &ceres_summary);
  }

  vb->GetPoses(poses);
  summary->final_cost = Objective(*poses, constraints, priors);
  summary->final_robust_cost =
      RobustObjective(*poses, constraints, priors, loss);
  summary->iterations =
      std::max(0, static_cast<int>(summary->iterations_log.size()) - 1);
  switch (ceres_summary.termination_type) {
    case ceres::USER_SUCCESS:
    case ceres::CONVERGENCE:
      summary->termination_type = TerminationType::CONVERGENCE;
      summary->message = callback.step_rule_fired()
                             ? "step norm below step_tolerance (Sec. IX)"
                             : "Ceres: " + ceres_summary.message;
      break;
    case ceres::NO_CONVERGENCE:
      summary->termination_type = TerminationType::NO_CONVERGENCE;
      summary->message = "reached max_num_iterations";
      break;
    default:
      summary->termination_type = TerminationType::FAILURE;
      summary->message = "Ceres: " + ceres_summary.message;
      break;
  }
  summary->stage_seconds.emplace_back(
      "linearization", ceres_summary.residual_evaluation_time_in_seconds +
                           ceres_summary.jacobian_evaluation_time_in_seconds);
  summary->stage_seconds.emplace_back(
      "factorization", ceres_summary.linear_solver_time_in_seconds);
  summary->stage_seconds.emplace_back("optimization",
                                      ceres_summary.minimizer_time_in_seconds);
  VLOG(1) << ceres_summary.FullReport();
  return true;
}

}  // namespace

bool SolveVertexBased(const SolverOptions& options,
                      const VectorOfConstraints& constraints, int anchor_id,
                      MapOfPoses* poses, SolverSummary* summary) {
  return SolveVertexBasedImpl<MapOfPoses>(options, constraints, {}, {anchor_id},
                                          poses, summary);
}

bool SolveVertexBased(const SolverOptions& options,
                      const VectorOfConstraints2d& constraints, int anchor_id,
                      MapOfPoses2d* poses, SolverSummary* summary) {
  return SolveVertexBasedImpl<MapOfPoses2d>(options, constraints, {},
                                            {anchor_id}, poses, summary);
}

bool SolveVertexBased(const SolverOptions& options,
                      const VectorOfConstraints& constraints,
                      const VectorOfPosePriors& priors,
                      const std::set<int>& fixed_ids, MapOfPoses* poses,
                      SolverSummary* summary) {
  return SolveVertexBasedImpl<MapOfPoses>(options, constraints, priors,
                                          fixed_ids, poses, summary);
}

bool SolveVertexBased(const SolverOptions& options,
                      const VectorOfConstraints2d& constraints,
                      const VectorOfPosePriors2d& priors,
                      const std::set<int>& fixed_ids, MapOfPoses2d* poses,
                      SolverSummary* summary) {
  return SolveVertexBasedImpl<MapOfPoses2d>(options, constraints, priors,
                                            fixed_ids, poses, summary);
}

}  // namespace cbpgo
