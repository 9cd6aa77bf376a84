#include "cbpgo/ceres_adapter/cycle_linearization.h"

#include "cbpgo/ceres_adapter/pose_graph_cost_functions.h"
#include "cbpgo/ceres_adapter/se2_manifold.h"
#include "cbpgo/ceres_adapter/se3_manifold.h"
#include "ceres/autodiff_cost_function.h"
#include "ceres/cost_function.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

// The Ceres pieces of each dimension.
template <typename Traits>
struct CeresSide;

template <>
struct CeresSide<CycleTraits3d> {
  using Manifold = SE3Manifold;
  using EdgeTerm = RelativePose3dErrorTerm;
  using CycleTerm = CycleEdge3dTerm;
};

template <>
struct CeresSide<CycleTraits2d> {
  using Manifold = SE2Manifold;
  using EdgeTerm = RelativePose2dErrorTerm;
  using CycleTerm = CycleEdge2dTerm;
};

// Evaluates a one-block cost function at `group` and its tangent Jacobian:
// TangentJacobian (pose_graph_cost_functions.h) in fixed sizes, with no heap
// allocation — it runs once per edge and per cycle entry in every SQP
// iteration (a third of the time of an incremental replay went to the
// allocations of the dynamic version and of a cost function per entry).
template <typename Traits>
bool Evaluate(const ceres::CostFunction& cost, const typename Traits::Group& x,
              typename Traits::Tangent* residual,
              typename Traits::Jacobian* jacobian) {
  using Manifold = typename CeresSide<Traits>::Manifold;
  constexpr int kAmbient = Manifold::kAmbientSize;
  constexpr int kTangent = Traits::kTangentSize;
  static const Manifold manifold;
  double ambient[kAmbient];
  Manifold::FromGroup(x, ambient);
  // Ceres' Jacobians are row-major.
  Eigen::Matrix<double, kTangent, kAmbient, Eigen::RowMajor> ambient_jacobian;
  double* jacobians[1] = {ambient_jacobian.data()};
  const double* parameters[1] = {ambient};
  if (!cost.Evaluate(parameters, residual->data(), jacobians)) return false;
  Eigen::Matrix<double, kAmbient, kTangent, Eigen::RowMajor> plus;
  if (!manifold.PlusJacobian(ambient, plus.data())) return false;
  *jacobian = ambient_jacobian * plus;
  return true;
}

}  // namespace

template <typename Traits>
std::unique_ptr<EdgeLinearization<Traits>> EdgeLinearization<Traits>::Create(
    const Group& measurement, const Jacobian& information,
    std::string* error) {
  Jacobian sqrt_information;
  if (!SqrtInformation(information, &sqrt_information)) {
    *error = "information matrix is not symmetric positive definite";
    return nullptr;
  }
  return std::unique_ptr<EdgeLinearization>(new EdgeLinearization(
      CeresSide<Traits>::EdgeTerm::Create(measurement, sqrt_information),
      measurement, sqrt_information));
}

template <typename Traits>
EdgeLinearization<Traits>::EdgeLinearization(ceres::CostFunction* cost,
                                             const Group& measurement,
                                             const Jacobian& sqrt_information)
    : cost_(cost),
      measurement_inverse_(measurement.Inverse()),
      sqrt_information_(sqrt_information) {}

template <typename Traits>
EdgeLinearization<Traits>::~EdgeLinearization() = default;

template <typename Traits>
bool EdgeLinearization<Traits>::Linearize(const Group& relative_pose,
                                          Tangent* residual,
                                          Jacobian* jacobian) const {
  return Evaluate<Traits>(*cost_, relative_pose, residual, jacobian);
}

template <typename Traits>
bool EdgeLinearization<Traits>::Residual(const Group& relative_pose,
                                         Tangent* residual) const {
  *residual = sqrt_information_ * (measurement_inverse_ * relative_pose).Log();
  return residual->allFinite();
}

template <typename Traits>
bool LinearizeCycle(
    const mcb::Cycle& cycle,
    const std::vector<typename Traits::Group>& relative_poses,
    typename Traits::Tangent* beta,
    std::vector<typename Traits::Jacobian,
                Eigen::aligned_allocator<typename Traits::Jacobian>>* blocks) {
  using Group = typename Traits::Group;
  const int length = static_cast<int>(cycle.size());
  CHECK_GT(length, 0);
  blocks->resize(length);
  // suffix[h] = product of the entries after h; the prefix is accumulated on
  // the way: O(length) group products in all.
  std::vector<Group> suffix(length);
  for (int h = length - 2; h >= 0; --h) {
    const mcb::OrientedEdge& next = cycle[h + 1];
    suffix[h] =
        Oriented(relative_poses[next.edge], next.direction) * suffix[h + 1];
  }
  Group prefix;
  for (int h = 0; h < length; ++h) {
    const mcb::OrientedEdge& entry = cycle[h];
    // The term and its cost function on the stack (not Create()'s heap).
    using Term = typename CeresSide<Traits>::CycleTerm;
    Term functor(prefix, suffix[h], entry.direction);
    const ceres::AutoDiffCostFunction<Term, Term::kTangent, Term::kAmbient>
        term(&functor, ceres::DO_NOT_TAKE_OWNERSHIP);
    typename Traits::Tangent residual;
    if (!Evaluate<Traits>(term, relative_poses[entry.edge], &residual,
                          &(*blocks)[h])) {
      return false;
    }
    // Every split gives Log(C); the first one is taken as beta.
    if (h == 0) *beta = residual;
    prefix = prefix * Oriented(relative_poses[entry.edge], entry.direction);
  }
  return true;
}

template class EdgeLinearization<CycleTraits3d>;
template class EdgeLinearization<CycleTraits2d>;
template bool LinearizeCycle<CycleTraits3d>(
    const mcb::Cycle&, const std::vector<CycleTraits3d::Group>&,
    CycleTraits3d::Tangent*,
    std::vector<CycleTraits3d::Jacobian,
                Eigen::aligned_allocator<CycleTraits3d::Jacobian>>*);
template bool LinearizeCycle<CycleTraits2d>(
    const mcb::Cycle&, const std::vector<CycleTraits2d::Group>&,
    CycleTraits2d::Tangent*,
    std::vector<CycleTraits2d::Jacobian,
                Eigen::aligned_allocator<CycleTraits2d::Jacobian>>*);

}  // namespace cbpgo
