#include "cbpgo/ceres_adapter/vertex_based_problem.h"

#include "cbpgo/ceres_adapter/pose_graph_cost_functions.h"
#include "cbpgo/geometry/conversions.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

ceres::CostFunction* Cost(const Constraint3d& c,
                          const Eigen::Matrix<double, 6, 6>& sqrt_info) {
  return PoseGraph3dErrorTerm::Create(c.t_be, sqrt_info);
}
ceres::CostFunction* Cost(const Constraint2d& c,
                          const Eigen::Matrix3d& sqrt_info) {
  return PoseGraph2dErrorTerm::Create(Pose2d{c.x, c.y, c.yaw_radians},
                                      sqrt_info);
}
ceres::CostFunction* Cost(const PosePrior3d& p,
                          const Eigen::Matrix<double, 6, 6>& sqrt_info) {
  return PosePrior3dErrorTerm::Create(MeasurementSE3(p), sqrt_info);
}
ceres::CostFunction* Cost(const PosePrior2d& p,
                          const Eigen::Matrix3d& sqrt_info) {
  return PosePrior2dErrorTerm::Create(MeasurementSE2(p), sqrt_info);
}

// "constraint 3 (0 -> 1)" / "prior 2 (on 5)": the term an error names.
template <typename Constraint>
std::string TermName(size_t k, const Constraint& c) {
  return "constraint " + std::to_string(k) + " (" + std::to_string(c.id_begin) +
         " -> " + std::to_string(c.id_end) + ")";
}
std::string TermName(size_t k, const PosePrior3d& p) {
  return "prior " + std::to_string(k) + " (on " + std::to_string(p.id) + ")";
}
std::string TermName(size_t k, const PosePrior2d& p) {
  return "prior " + std::to_string(k) + " (on " + std::to_string(p.id) + ")";
}

}  // namespace

template <typename Poses>
std::unique_ptr<VertexBasedProblem<Poses>> VertexBasedProblem<Poses>::Create(
    const Constraints& constraints, const Poses& poses, int anchor_id,
    const ceres::LossFunction* loss, std::string* error) {
  if (poses.count(anchor_id) == 0) {
    *error = "the anchor " + std::to_string(anchor_id) + " has no pose";
    return nullptr;
  }
  return Create(constraints, Priors(), {anchor_id}, poses, loss, error);
}

template <typename Poses>
std::unique_ptr<VertexBasedProblem<Poses>> VertexBasedProblem<Poses>::Create(
    const Constraints& constraints, const Priors& priors,
    const std::set<int>& fixed_ids, const Poses& poses,
    const ceres::LossFunction* loss, std::string* error) {
  CHECK(error != nullptr);
  std::unique_ptr<VertexBasedProblem> result(new VertexBasedProblem());
  VertexBasedProblem& p = *result;
  p.fixed_ids_ = fixed_ids;
  // One contiguous block of kAmbient doubles per vertex, in id order.
  const auto add_vertex = [&](int id, const char* what) {
    if (poses.count(id) == 0) {
      *error = std::string(what) + std::to_string(id) + " has no pose";
      return false;
    }
    p.block_of_.emplace(id, 0);
    return true;
  };
  for (const auto& c : constraints) {
    for (const int id : {c.id_begin, c.id_end}) {
      if (!add_vertex(id, "vertex ")) return nullptr;
    }
  }
  for (const auto& prior : priors) {
    if (!add_vertex(prior.id, "the vertex of a prior, ")) return nullptr;
  }
  for (const int id : fixed_ids) {
    if (!add_vertex(id, "the fixed vertex ")) return nullptr;
  }
  p.parameters_.resize(kAmbient * p.block_of_.size());
  int next_block = 0;
  for (auto& [id, block] : p.block_of_) {
    block = next_block++;
    Manifold::Pack(poses.at(id), p.parameters_.data() + kAmbient * block);
  }

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  // The loss belongs to the caller (e.g. SolverOptions::loss_function).
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  p.problem_ = std::make_unique<ceres::Problem>(problem_options);
  const auto fixed = [&](int id) { return fixed_ids.count(id) > 0; };
  // Term k on `blocks` (none: a constant, listed), or false with *error.
  const auto add_term = [&](size_t k, const auto& term,
                            std::vector<double*> blocks, auto* constants) {
    std::decay_t<decltype(term.information)> sqrt_information;
    if (!SqrtInformation(term.information, &sqrt_information)) {
      *error = TermName(k, term) +
               ": the information matrix is not symmetric positive definite";
      return false;
    }
    if (blocks.empty()) {
      constants->push_back(term);
      return true;
    }
    // Ceres takes a mutable pointer but only calls the const Evaluate().
    p.problem_->AddResidualBlock(Cost(term, sqrt_information),
                                 const_cast<ceres::LossFunction*>(loss),
                                 blocks);
    return true;
  };
  for (size_t k = 0; k < constraints.size(); ++k) {
    const auto& c = constraints[k];
    const bool constant =
        c.id_begin == c.id_end || (fixed(c.id_begin) && fixed(c.id_end));
    if (!add_term(k, c,
                  constant ? std::vector<double*>{}
                           : std::vector<double*>{p.Block(c.id_begin),
                                                  p.Block(c.id_end)},
                  &p.constant_edges_)) {
      return nullptr;
    }
  }
  for (size_t k = 0; k < priors.size(); ++k) {
    if (!add_term(k, priors[k],
                  fixed(priors[k].id)
                      ? std::vector<double*>{}
                      : std::vector<double*>{p.Block(priors[k].id)},
                  &p.constant_priors_)) {
      return nullptr;
    }
  }
  for (const auto& [id, block] : p.block_of_) {
    double* x = p.parameters_.data() + kAmbient * block;
    if (!p.problem_->HasParameterBlock(x)) {
      p.problem_->AddParameterBlock(x, kAmbient);
    }
    p.problem_->SetManifold(x, &p.manifold_);
  }
  for (const int id : fixed_ids) {
    p.problem_->SetParameterBlockConstant(p.Block(id));
  }
  return result;
}

template <typename Poses>
double* VertexBasedProblem<Poses>::Block(int id) {
  const auto it = block_of_.find(id);
  CHECK(it != block_of_.end()) << "vertex " << id << " not in the problem";
  return parameters_.data() + kAmbient * it->second;
}

template <typename Poses>
void VertexBasedProblem<Poses>::GetPoses(Poses* poses) const {
  for (const auto& [id, block] : block_of_) {
    if (fixed_ids_.count(id) > 0 && poses->count(id) > 0) continue;
    (*poses)[id] = Manifold::Unpack(parameters_.data() + kAmbient * block);
  }
}

template class VertexBasedProblem<MapOfPoses>;
template class VertexBasedProblem<MapOfPoses2d>;

}  // namespace cbpgo
