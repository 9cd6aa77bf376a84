#include "cbpgo/ground_contraction.h"

#include <algorithm>
#include <limits>
#include <set>

#include "cbpgo/geometry/conversions.h"

namespace cbpgo {
namespace {

Constraint3d MakeConstraint(int id_begin, int id_end, const SE3<double>& z,
                            const Eigen::Matrix<double, 6, 6>& information) {
  Constraint3d c;
  c.id_begin = id_begin;
  c.id_end = id_end;
  c.t_be = ToPose3d(z);
  c.information = information;
  return c;
}

Constraint2d MakeConstraint(int id_begin, int id_end, const SE2<double>& z,
                            const Eigen::Matrix3d& information) {
  Constraint2d c;
  c.id_begin = id_begin;
  c.id_end = id_end;
  const Pose2d pose = ToPose2d(z);
  c.x = pose.x;
  c.y = pose.y;
  c.yaw_radians = pose.yaw_radians;
  c.information = information;
  return c;
}

SE3<double> ToGroup(const Pose3d& pose) { return ToSE3(pose); }
SE2<double> ToGroup(const Pose2d& pose) { return ToSE2(pose); }
SE3<double> Measurement(const Constraint3d& c) { return MeasurementSE3(c); }
SE2<double> Measurement(const Constraint2d& c) { return MeasurementSE2(c); }
SE3<double> Measurement(const PosePrior3d& p) { return MeasurementSE3(p); }
SE2<double> Measurement(const PosePrior2d& p) { return MeasurementSE2(p); }

template <typename Constraint, typename Pose>
Constraint Term(const Constraint& c, const Pose* begin_fixed,
                const Pose* end_fixed, int ground_id) {
  const auto z = Measurement(c);
  if (begin_fixed == nullptr && end_fixed == nullptr) return c;
  if (begin_fixed != nullptr && end_fixed != nullptr) {
    return MakeConstraint(
        ground_id, ground_id,
        ToGroup(*end_fixed).Inverse() * ToGroup(*begin_fixed) * z,
        c.information);
  }
  if (begin_fixed != nullptr) {
    return MakeConstraint(ground_id, c.id_end, ToGroup(*begin_fixed) * z,
                          c.information);
  }
  const auto ad_inverse = z.Inverse().Adjoint();  // Ad(Z)^-1
  const auto information =
      (ad_inverse.transpose() * c.information * ad_inverse).eval();
  // Symmetric up to rounding; exactly, for the checks downstream.
  return MakeConstraint(ground_id, c.id_begin,
                        ToGroup(*end_fixed) * z.Inverse(),
                        0.5 * (information + information.transpose()));
}

template <typename Prior, typename Pose>
auto PriorTerm(const Prior& p, const Pose* fixed, int ground_id) {
  const auto z = Measurement(p);
  if (fixed != nullptr) {
    return MakeConstraint(ground_id, ground_id, ToGroup(*fixed).Inverse() * z,
                          p.information);
  }
  return MakeConstraint(ground_id, p.id, z, p.information);
}

}  // namespace

Constraint3d ContractTerm(const Constraint3d& c, const Pose3d* begin_fixed,
                          const Pose3d* end_fixed, int ground_id) {
  return Term(c, begin_fixed, end_fixed, ground_id);
}
Constraint2d ContractTerm(const Constraint2d& c, const Pose2d* begin_fixed,
                          const Pose2d* end_fixed, int ground_id) {
  return Term(c, begin_fixed, end_fixed, ground_id);
}
Constraint3d ContractTerm(const PosePrior3d& prior, const Pose3d* fixed,
                          int ground_id) {
  return PriorTerm(prior, fixed, ground_id);
}
Constraint2d ContractTerm(const PosePrior2d& prior, const Pose2d* fixed,
                          int ground_id) {
  return PriorTerm(prior, fixed, ground_id);
}

namespace {

template <typename Constraints, typename Priors, typename Poses>
bool Contract(const Constraints& constraints, const Priors& priors,
              const std::vector<int>& fixed_ids, const Poses& poses,
              GroundedGraph<Constraints>* grounded, std::string* error) {
  *grounded = GroundedGraph<Constraints>();
  const std::set<int> fixed(fixed_ids.begin(), fixed_ids.end());
  for (const int id : fixed) {
    if (poses.count(id) == 0) {
      *error = "fixed vertex " + std::to_string(id) +
               " has no input pose to be held at";
      return false;
    }
  }
  using Graph = GroundedGraph<Constraints>;
  const auto valid = [](int id) {
    return id >= 0 && id <= std::numeric_limits<int>::max() - Graph::kIdShift;
  };
  int bad = 0;
  bool all_valid = true;
  const auto check = [&](int id) {
    if (all_valid && !valid(id)) {
      all_valid = false;
      bad = id;
    }
  };
  for (const auto& c : constraints) {
    check(c.id_begin);
    check(c.id_end);
  }
  for (const auto& p : priors) check(p.id);
  for (const auto& [id, pose] : poses) check(id);
  if (!all_valid) {
    *error = "vertex id " + std::to_string(bad) +
             " is out of range for fixed vertices and priors [0, 2^31 - 2)";
    return false;
  }
  const int g = Graph::kGroundId;
  const auto shifted = [](int id) { return id + Graph::kIdShift; };
  grounded->fixed_ids.assign(fixed.begin(), fixed.end());

  grounded->constraints.reserve(constraints.size() + priors.size());
  const auto fixed_pose = [&](int id) {
    const auto it = fixed.count(id) > 0 ? poses.find(id) : poses.end();
    return it == poses.end() ? nullptr : &it->second;
  };
  for (const auto& c : constraints) {
    auto term = c;
    term.id_begin = shifted(c.id_begin);
    term.id_end = shifted(c.id_end);
    grounded->constraints.push_back(ContractTerm(
        term, fixed_pose(c.id_begin), fixed_pose(c.id_end), g));
  }
  for (const auto& p : priors) {
    auto term = p;
    term.id = shifted(p.id);
    grounded->constraints.push_back(
        ContractTerm(term, fixed_pose(p.id), g));
  }
  return true;
}

}  // namespace

bool ContractToGround(const VectorOfConstraints& constraints,
                      const VectorOfPosePriors& priors,
                      const std::vector<int>& fixed_ids,
                      const MapOfPoses& poses, GroundedGraph3d* grounded,
                      std::string* error) {
  return Contract(constraints, priors, fixed_ids, poses, grounded, error);
}

bool ContractToGround(const VectorOfConstraints2d& constraints,
                      const VectorOfPosePriors2d& priors,
                      const std::vector<int>& fixed_ids,
                      const MapOfPoses2d& poses, GroundedGraph2d* grounded,
                      std::string* error) {
  return Contract(constraints, priors, fixed_ids, poses, grounded, error);
}

}  // namespace cbpgo
