#include "cbpgo/ceres_adapter/vertex_based_solver.h"

#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cbpgo/ceres_adapter/pose_graph_cost_functions.h"
#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/ceres_adapter/se2_manifold.h"
#include "cbpgo/ceres_adapter/se3_manifold.h"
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

// What differs between 2D and 3D.
struct Traits3d {
  using Poses = MapOfPoses;
  using Constraints = VectorOfConstraints;
  using Priors = VectorOfPosePriors;
  using Constraint = Constraint3d;
  using Manifold = SE3Manifold;
  using Information = Eigen::Matrix<double, 6, 6>;
  static ceres::CostFunction* Cost(const Constraint3d& c,
                                   const Information& sqrt_information) {
    return PoseGraph3dErrorTerm::Create(c.t_be, sqrt_information);
  }
  static ceres::CostFunction* Cost(const PosePrior3d& p,
                                   const Information& sqrt_information) {
    return PosePrior3dErrorTerm::Create(MeasurementSE3(p), sqrt_information);
  }
};

struct Traits2d {
  using Poses = MapOfPoses2d;
  using Constraints = VectorOfConstraints2d;
  using Priors = VectorOfPosePriors2d;
  using Constraint = Constraint2d;
  using Manifold = SE2Manifold;
  using Information = Eigen::Matrix3d;
  static ceres::CostFunction* Cost(const Constraint2d& c,
                                   const Information& sqrt_information) {
    return PoseGraph2dErrorTerm::Create(Pose2d{c.x, c.y, c.yaw_radians},
                                        sqrt_information);
  }
  static ceres::CostFunction* Cost(const PosePrior2d& p,
                                   const Information& sqrt_information) {
    return PosePrior2dErrorTerm::Create(MeasurementSE2(p), sqrt_information);
  }
};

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

// "constraint 3 (0 -> 1)" / "prior 2 (on 5)": the term an error names.
std::string TermName(size_t k, const Constraint3d& c) {
  return "constraint " + std::to_string(k) + " (" + std::to_string(c.id_begin) +
         " -> " + std::to_string(c.id_end) + ")";
}
std::string TermName(size_t k, const Constraint2d& c) {
  return "constraint " + std::to_string(k) + " (" + std::to_string(c.id_begin) +
         " -> " + std::to_string(c.id_end) + ")";
}
std::string TermName(size_t k, const PosePrior3d& p) {
  return "prior " + std::to_string(k) + " (on " + std::to_string(p.id) + ")";
}
std::string TermName(size_t k, const PosePrior2d& p) {
  return "prior " + std::to_string(k) + " (on " + std::to_string(p.id) + ")";
}

// S with S^T S = Omega for every term, or false with the term named.
template <typename Terms, typename Information>
bool SqrtInformations(
    const Terms& terms,
    std::vector<Information, Eigen::aligned_allocator<Information>>* result,
    std::string* error) {
  result->resize(terms.size());
  for (size_t k = 0; k < terms.size(); ++k) {
    if (!SqrtInformation(terms[k].information, &(*result)[k])) {
      *error = TermName(k, terms[k]) +
               ": the information matrix is not symmetric positive definite";
      return false;
    }
  }
  return true;
}

template <typename Traits>
bool SolveVertexBasedImpl(const SolverOptions& options,
                          const typename Traits::Constraints& constraints,
                          const typename Traits::Priors& priors,
                          const std::set<int>& fixed_ids,
                          typename Traits::Poses* poses,
                          SolverSummary* summary) {
  CHECK(poses != nullptr);
  CHECK(summary != nullptr);
  const auto start = std::chrono::steady_clock::now();
  using Manifold = typename Traits::Manifold;
  constexpr int kAmbient = Manifold::kAmbientSize;

  const auto reject = [summary](const std::string& message) {
    summary->termination_type = TerminationType::INVALID_INPUT;
    summary->message = message;
    return false;
  };
  for (const int id : fixed_ids) {
    if (poses->count(id) == 0) {
      return reject("vertex-based solver: the fixed vertex " +
                    std::to_string(id) + " has no initial pose");
    }
  }

  // One contiguous block of kAmbient doubles per vertex, in id order.
  std::map<int, int> block_of;
  const auto add_vertex = [&](int id) {
    if (poses->count(id) == 0) return false;
    block_of.emplace(id, 0);
    return true;
  };
  for (const auto& c : constraints) {
    for (const int id : {c.id_begin, c.id_end}) {
      if (!add_vertex(id)) {
        return reject("vertex-based solver: vertex " + std::to_string(id) +
                      " has no initial pose");
      }
    }
  }
  for (const auto& p : priors) {
    if (!add_vertex(p.id)) {
      return reject("vertex-based solver: vertex " + std::to_string(p.id) +
                    " of a prior has no initial pose");
    }
  }
  for (const int id : fixed_ids) add_vertex(id);
  std::vector<double> parameters(kAmbient * block_of.size());
  int next_block = 0;
  for (auto& [id, block] : block_of) {
    block = next_block++;
    Manifold::Pack(poses->at(id), parameters.data() + kAmbient * block);
  }
  const auto block_pointer = [&](int id) {
    return parameters.data() + kAmbient * block_of.at(id);
  };

  using Information = typename Traits::Information;
  std::vector<Information, Eigen::aligned_allocator<Information>>
      sqrt_informations, prior_sqrt_informations;
  std::string error;
  if (!SqrtInformations(constraints, &sqrt_informations, &error) ||
      !SqrtInformations(priors, &prior_sqrt_informations, &error)) {
    return reject(error);
  }

  Manifold manifold;  // outlives `problem`, which does not own it
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  // The loss is shared with the caller's SolverOptions (solver.h).
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  const ceres::LossFunction* loss = options.loss_function.get();
  ceres::Problem problem(problem_options);
  double constant_cost = 0.0;
  // Terms of fixed vertices only, and self-loops (Ceres forbids a block twice
  // in a term), do not depend on the variables: constants of F_rho.
  typename Traits::Constraints constant_edges;
  typename Traits::Priors constant_priors;
  for (size_t k = 0; k < constraints.size(); ++k) {
    const auto& c = constraints[k];
    if (c.id_begin == c.id_end ||
        (fixed_ids.count(c.id_begin) > 0 && fixed_ids.count(c.id_end) > 0)) {
      constant_edges.push_back(c);
      continue;
    }
    // Ceres takes a mutable pointer but only calls the const Evaluate().
    problem.AddResidualBlock(Traits::Cost(c, sqrt_informations[k]),
                             const_cast<ceres::LossFunction*>(loss),
                             block_pointer(c.id_begin),
                             block_pointer(c.id_end));
  }
  for (size_t p = 0; p < priors.size(); ++p) {
    if (fixed_ids.count(priors[p].id) > 0) {
      constant_priors.push_back(priors[p]);
      continue;
    }
    problem.AddResidualBlock(Traits::Cost(priors[p], prior_sqrt_informations[p]),
                             const_cast<ceres::LossFunction*>(loss),
                             block_pointer(priors[p].id));
  }
  if (!constant_edges.empty() || !constant_priors.empty()) {
    constant_cost =
        RobustObjective(*poses, constant_edges, constant_priors, loss);
  }
  for (const auto& [id, block] : block_of) {
    double* x = parameters.data() + kAmbient * block;
    if (!problem.HasParameterBlock(x)) problem.AddParameterBlock(x, kAmbient);
    problem.SetManifold(x, &manifold);
  }
  for (const int id : fixed_ids) {
    problem.SetParameterBlockConstant(block_pointer(id));
  }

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
  solver_options.num_threads =
      options.num_threads > 0
          ? options.num_threads
          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.update_state_every_iteration = true;
  std::function<double()> objective;
  if (loss != nullptr) {
    objective = [&]() {
      typename Traits::Poses current;
      for (const auto& [id, block] : block_of) {
        current[id] = Manifold::Unpack(parameters.data() + kAmbient * block);
      }
      return Objective(current, constraints, priors);
    };
  }
  StepRuleCallback callback(options, manifold, &parameters, constant_cost,
                            objective, start, summary);
  solver_options.callbacks.push_back(&callback);

  summary->iterations_log.clear();
  summary->num_threads = solver_options.num_threads;
  summary->initial_cost = Objective(*poses, constraints, priors);
  summary->initial_robust_cost =
      RobustObjective(*poses, constraints, priors, loss);
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem, &ceres_summary);

  for (const auto& [id, block] : block_of) {
    // Fixed vertices keep their input bits (Pack/Unpack may round them).
    if (fixed_ids.count(id) > 0) continue;
    (*poses)[id] = Manifold::Unpack(parameters.data() + kAmbient * block);
  }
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
  return SolveVertexBasedImpl<Traits3d>(options, constraints, {}, {anchor_id},
                                        poses, summary);
}

bool SolveVertexBased(const SolverOptions& options,
                      const VectorOfConstraints2d& constraints, int anchor_id,
                      MapOfPoses2d* poses, SolverSummary* summary) {
  return SolveVertexBasedImpl<Traits2d>(options, constraints, {}, {anchor_id},
                                        poses, summary);
}

bool SolveVertexBased(const SolverOptions& options,
                      const VectorOfConstraints& constraints,
                      const VectorOfPosePriors& priors,
                      const std::set<int>& fixed_ids, MapOfPoses* poses,
                      SolverSummary* summary) {
  return SolveVertexBasedImpl<Traits3d>(options, constraints, priors,
                                        fixed_ids, poses, summary);
}

bool SolveVertexBased(const SolverOptions& options,
                      const VectorOfConstraints2d& constraints,
                      const VectorOfPosePriors2d& priors,
                      const std::set<int>& fixed_ids, MapOfPoses2d* poses,
                      SolverSummary* summary) {
  return SolveVertexBasedImpl<Traits2d>(options, constraints, priors,
                                        fixed_ids, poses, summary);
}

}  // namespace cbpgo
