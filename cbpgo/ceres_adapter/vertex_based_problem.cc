#include "cbpgo/ceres_adapter/vertex_based_problem.h"

#include "cbpgo/ceres_adapter/pose_graph_cost_functions.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

ceres::CostFunction* EdgeCost(const Constraint3d& c,
                              const Eigen::Matrix<double, 6, 6>& sqrt_info) {
  return PoseGraph3dErrorTerm::Create(c.t_be, sqrt_info);
}

ceres::CostFunction* EdgeCost(const Constraint2d& c,
                              const Eigen::Matrix3d& sqrt_info) {
  return PoseGraph2dErrorTerm::Create(Pose2d{c.x, c.y, c.yaw_radians},
                                      sqrt_info);
}

}  // namespace

template <typename Poses>
std::unique_ptr<VertexBasedProblem<Poses>> VertexBasedProblem<Poses>::Create(
    const Constraints& constraints, const Poses& poses, int anchor_id,
    const ceres::LossFunction* loss, std::string* error) {
  CHECK(error != nullptr);
  std::unique_ptr<VertexBasedProblem> result(new VertexBasedProblem());
  VertexBasedProblem& p = *result;
  if (poses.count(anchor_id) == 0) {
    *error = "the anchor " + std::to_string(anchor_id) + " has no pose";
    return nullptr;
  }
  // One contiguous block of kAmbient doubles per vertex, in id order.
  for (const auto& c : constraints) {
    for (const int id : {c.id_begin, c.id_end}) {
      if (poses.count(id) == 0) {
        *error = "vertex " + std::to_string(id) + " has no pose";
        return nullptr;
      }
      p.block_of_.emplace(id, 0);
    }
  }
  p.block_of_.emplace(anchor_id, 0);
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
  for (size_t k = 0; k < constraints.size(); ++k) {
    const auto& c = constraints[k];
    decltype(c.information) sqrt_information;
    if (!SqrtInformation(c.information, &sqrt_information)) {
      *error = "constraint " + std::to_string(k) + " (" +
               std::to_string(c.id_begin) + " -> " + std::to_string(c.id_end) +
               "): the information matrix is not symmetric positive definite";
      return nullptr;
    }
    if (c.id_begin == c.id_end) {  // Ceres forbids a block twice in a term.
      p.self_loops_.push_back(c);
      continue;
    }
    // Ceres takes a mutable pointer but only calls the const Evaluate().
    p.problem_->AddResidualBlock(EdgeCost(c, sqrt_information),
                                 const_cast<ceres::LossFunction*>(loss),
                                 p.Block(c.id_begin), p.Block(c.id_end));
  }
  for (const auto& [id, block] : p.block_of_) {
    double* x = p.parameters_.data() + kAmbient * block;
    if (!p.problem_->HasParameterBlock(x)) {
      p.problem_->AddParameterBlock(x, kAmbient);
    }
    p.problem_->SetManifold(x, &p.manifold_);
  }
  p.problem_->SetParameterBlockConstant(p.Block(anchor_id));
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
    (*poses)[id] = Manifold::Unpack(parameters_.data() + kAmbient * block);
  }
}

template class VertexBasedProblem<MapOfPoses>;
template class VertexBasedProblem<MapOfPoses2d>;

}  // namespace cbpgo
