#include "cbpgo/incremental/loop_closure_gate.h"

#include <cmath>
#include <limits>

#include "Eigen/Cholesky"
#include "cbpgo/robust/innovation.h"

namespace cbpgo {

template <typename Traits>
double LoopClosureChiSquare(
    const typename Traits::Constraint& c, const mcb::Path& path,
    const std::vector<typename Traits::Pose>& relative,
    const typename Traits::Constraints& constraints,
    const CycleSpaceSystem<Traits::kTangentSize>* system, double* spread) {
  using Group = typename Traits::Group;
  using Matrix = typename Traits::Jacobian;
  using Blocks = std::vector<Matrix, Eigen::aligned_allocator<Matrix>>;
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  // The candidate cycle over local copies of its relative poses: the path,
  // then the loop closure backwards at its measurement.
  const int length = static_cast<int>(path.size());
  std::vector<Group> local(length + 1);
  mcb::Cycle cycle(length + 1);
  for (int h = 0; h < length; ++h) {
    local[h] = Traits::ToGroup(relative[path[h].edge]);
    cycle[h] = {h, path[h].direction};
  }
  local[length] = Traits::Measurement(c);
  cycle[length] = {length, -1};
  typename Traits::Tangent beta;
  Blocks blocks;
  if (!LinearizeCycle<Traits>(cycle, local, &beta, &blocks)) return kInfinity;
  // W = Omega^-1 at the measurement (there J = S, the square root of Omega).
  const auto own_term = [&](const Matrix& g, const Matrix& information) {
    const Eigen::LLT<Matrix> llt(information);
    return Matrix(g * llt.solve(g.transpose()));
  };
  const Matrix own_noise = own_term(blocks[length], c.information);
  Matrix own = own_noise;
  const int known = system == nullptr ? 0 : system->num_edges();
  std::vector<int> edges;
  Blocks g;
  for (int h = 0; h < length; ++h) {
    const int k = path[h].edge;
    if (k < known) {
      edges.push_back(k);
      g.push_back(blocks[h]);
    } else {
      own += own_term(blocks[h], constraints[k].information);
    }
  }
  Matrix conditional = own;
  if (system != nullptr &&
      !system->ConditionalCovariance(edges, g, own, &conditional)) {
    return kInfinity;
  }
  const Eigen::LDLT<Matrix> ldlt(conditional);
  const double chi2 = beta.dot(ldlt.solve(beta));
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      !std::isfinite(chi2)) {
    return kInfinity;
  }
  if (spread != nullptr) {
    *spread = PredictionSpread(own_noise, Matrix(conditional - own_noise));
  }
  return chi2;
}

template double LoopClosureChiSquare<CycleTraits2d>(
    const Constraint2d&, const mcb::Path&, const std::vector<Pose2d>&,
    const VectorOfConstraints2d&, const CycleSpaceSystem<3>*, double*);
template double LoopClosureChiSquare<CycleTraits3d>(
    const Constraint3d&, const mcb::Path&, const std::vector<Pose3d>&,
    const VectorOfConstraints&, const CycleSpaceSystem<6>*, double*);

}  // namespace cbpgo
