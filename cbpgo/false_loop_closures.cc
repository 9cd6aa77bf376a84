#include "cbpgo/false_loop_closures.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "cbpgo/internal/random.h"
#include "cbpgo/io/pose_graph_reader.h"  // QuaternionFromRollPitchYaw
#include "cbpgo/spanning_tree.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

using internal::Random;
using Mode = FalseLoopClosureOptions::Mode;

constexpr double kRadiansPerDegree = M_PI / 180.0;

// Vertex indices a < b, uniform over the pairs with b - a >= min_gap in
// [0, last]. Shifting b down by min_gap - 1 maps them one to one onto the
// distinct pairs of [0, last - min_gap + 1], which are drawn directly (no
// rejection, so a tight graph costs no more than a loose one).
std::pair<int, int> PairWithGap(int last, int min_gap, Random* random) {
  const uint64_t m = static_cast<uint64_t>(last - min_gap + 1);  // >= 1
  int a = static_cast<int>(random->Below(m + 1));
  int b = static_cast<int>(random->Below(m));
  if (b >= a) ++b;
  if (a > b) std::swap(a, b);
  return {a, b + min_gap - 1};
}

// Vertex indices a < b in [0, n), uniform over the pairs with
// 2 <= b - a <= window. Rejection from a box that holds every such pair; the
// window is clamped to n - 1, so at least about half of the box is accepted.
std::pair<int, int> LocalPair(int n, int window, Random* random) {
  window = std::min(window, n - 1);
  while (true) {
    const int a = static_cast<int>(random->Below(n - 2));
    const int b = a + 2 + static_cast<int>(random->Below(window - 1));
    if (b < n) return {a, b};
  }
}

// The vertices, sorted by id, without duplicates.
template <typename Constraints>
std::vector<int> VertexIds(const Constraints& constraints) {
  std::vector<int> ids;
  ids.reserve(2 * constraints.size());
  for (const auto& c : constraints) {
    ids.push_back(c.id_begin);
    ids.push_back(c.id_end);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

// The first loop closure by ids (not odometry i -> i +- 1), else the first
// constraint: whose information the false edges copy.
template <typename Constraints>
int TemplateConstraint(const Constraints& constraints) {
  for (size_t k = 0; k < constraints.size(); ++k) {
    if (!IsOdometry(constraints[k].id_begin, constraints[k].id_end)) {
      return static_cast<int>(k);
    }
  }
  return 0;
}

void DrawMeasurement(const FalseLoopClosureOptions& options, Random* random,
                     Constraint2d* c) {
  c->x = options.translation_sigma * random->Normal();
  c->y = options.translation_sigma * random->Normal();
  c->yaw_radians =
      options.rotation_sigma_degrees * kRadiansPerDegree * random->Normal();
}

void DrawMeasurement(const FalseLoopClosureOptions& options, Random* random,
                     Constraint3d* c) {
  for (int a = 0; a < 3; ++a) {
    c->t_be.p[a] = options.translation_sigma * random->Normal();
  }
  const double sigma = options.rotation_sigma_degrees * kRadiansPerDegree;
  const double roll = sigma * random->Normal();
  const double pitch = sigma * random->Normal();
  const double yaw = sigma * random->Normal();
  c->t_be.q = QuaternionFromRollPitchYaw(roll, pitch, yaw);
}

template <typename Constraints>
bool AddFalseEdges(const FalseLoopClosureOptions& options,
                   Constraints* constraints, std::vector<int>* false_edges,
                   std::string* error) {
  CHECK(constraints != nullptr);
  CHECK(false_edges != nullptr);
  CHECK(error != nullptr);
  false_edges->clear();
  if (!options.IsValid(error)) return false;
  if (constraints->empty()) {
    *error = "the graph has no constraints to add false loop closures to";
    return false;
  }
  const std::vector<int> ids = VertexIds(*constraints);
  const int n = static_cast<int>(ids.size());
  const int group = options.mode == Mode::kGroup ? options.group_size : 1;
  const int needed = options.mode == Mode::kGroup ? 2 * group + 1 : 3;
  if (n < needed) {
    *error = std::string(FalseLoopClosureModeToString(options.mode)) +
             " false loop closures" +
             (options.mode == Mode::kGroup
                  ? " in groups of " + std::to_string(group)
                  : std::string()) +
             " need at least " + std::to_string(needed) +
             " vertices; the graph has " + std::to_string(n);
    return false;
  }

  const auto information =
      (*constraints)[TemplateConstraint(*constraints)].information;
  const size_t original_size = constraints->size();
  constraints->reserve(original_size + options.num_outliers);
  Random random(options.seed);
  for (int drawn = 0; drawn < options.num_outliers; drawn += group) {
    std::pair<int, int> ab;
    switch (options.mode) {
      case Mode::kRandom:
        ab = PairWithGap(n - 1, 2, &random);
        break;
      case Mode::kLocal:
        ab = LocalPair(n, options.local_window, &random);
        break;
      case Mode::kGroup:
        // b + G - 1 <= n - 1 and b - a >= G + 1.
        ab = PairWithGap(n - group, group + 1, &random);
        break;
    }
    typename Constraints::value_type edge;
    DrawMeasurement(options, &random, &edge);
    edge.information = information;
    for (int j = 0; j < group; ++j) {
      edge.id_begin = ids[ab.first + j];
      edge.id_end = ids[ab.second + j];
      DCHECK_GE(ab.second - ab.first, 2);
      constraints->push_back(edge);
    }
  }
  for (size_t k = original_size; k < constraints->size(); ++k) {
    false_edges->push_back(static_cast<int>(k));
  }
  return true;
}

}  // namespace

bool FalseLoopClosureOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (mode != Mode::kRandom && mode != Mode::kLocal && mode != Mode::kGroup) {
    *error = "unknown false loop closure mode " +
             std::to_string(static_cast<int>(mode));
    return false;
  }
  if (num_outliers < 0) {
    *error = "num_outliers must be >= 0, not " + std::to_string(num_outliers);
    return false;
  }
  if (group_size < 1) {
    *error = "group_size must be >= 1, not " + std::to_string(group_size);
    return false;
  }
  if (mode == Mode::kGroup && num_outliers % group_size != 0) {
    *error = "num_outliers (" + std::to_string(num_outliers) +
             ") must be a multiple of group_size (" +
             std::to_string(group_size) + ") in group mode";
    return false;
  }
  if (local_window < 2) {
    // A window of 1 holds only the next vertex, i.e. odometry.
    *error = "local_window must be >= 2, not " + std::to_string(local_window);
    return false;
  }
  if (!(translation_sigma >= 0.0 && std::isfinite(translation_sigma)) ||
      !(rotation_sigma_degrees >= 0.0 &&
        std::isfinite(rotation_sigma_degrees))) {
    *error = "translation_sigma and rotation_sigma_degrees must be finite "
             "and >= 0";
    return false;
  }
  return true;
}

const char* FalseLoopClosureModeToString(FalseLoopClosureOptions::Mode mode) {
  switch (mode) {
    case Mode::kRandom:
      return "random";
    case Mode::kLocal:
      return "local";
    case Mode::kGroup:
      return "group";
  }
  return "unknown";
}

bool StringToFalseLoopClosureMode(const std::string& name,
                                  FalseLoopClosureOptions::Mode* mode) {
  CHECK(mode != nullptr);
  for (const Mode m : {Mode::kRandom, Mode::kLocal, Mode::kGroup}) {
    if (name == FalseLoopClosureModeToString(m)) {
      *mode = m;
      return true;
    }
  }
  return false;
}

bool AddFalseLoopClosures(const FalseLoopClosureOptions& options,
                          VectorOfConstraints2d* constraints,
                          std::vector<int>* false_edges, std::string* error) {
  return AddFalseEdges(options, constraints, false_edges, error);
}

bool AddFalseLoopClosures(const FalseLoopClosureOptions& options,
                          VectorOfConstraints* constraints,
                          std::vector<int>* false_edges, std::string* error) {
  return AddFalseEdges(options, constraints, false_edges, error);
}

}  // namespace cbpgo
