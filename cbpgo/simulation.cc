#include "cbpgo/simulation.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>
#include <vector>

#include "cbpgo/geometry/conversions.h"
#include "cbpgo/internal/random.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

// The walk and the noise use separate streams of one seed, so that Renoise
// with the same seed does not replay the walk's numbers.
constexpr uint64_t kWalkStream = 0x9E3779B97F4A7C15ull;
// Requests beyond this many loop closures are refused rather than attempted.
constexpr double kMaxLoopClosures = 1e7;

using internal::Random;

// A pose of the grid walk: its cell and its heading, a rotation of the cube
// (2D: about z only). The robot moves along its body x axis.
struct GridPose {
  Eigen::Vector3i cell;
  Eigen::Matrix3i rotation;
};

Eigen::Matrix3i RotationZ(int quarter_turns) {
  const int c[4] = {1, 0, -1, 0};
  const int s[4] = {0, 1, 0, -1};
  const int k = ((quarter_turns % 4) + 4) % 4;
  Eigen::Matrix3i r;
  r << c[k], -s[k], 0, s[k], c[k], 0, 0, 0, 1;
  return r;
}

Eigen::Matrix3i RotationY(int quarter_turns) {
  const int c[4] = {1, 0, -1, 0};
  const int s[4] = {0, 1, 0, -1};
  const int k = ((quarter_turns % 4) + 4) % 4;
  Eigen::Matrix3i r;
  r << c[k], 0, s[k], 0, 1, 0, -s[k], 0, c[k];
  return r;
}

// A walk of n poses inside the box [0, side)^dimension, starting at its
// center with the identity heading. Mostly straight; a turn that would leave
// the box is replaced by one of the turns that stay inside (turning back
// always does).
std::vector<GridPose> Walk(int dimension, int n, int side, Random* random) {
  // Body-frame turns: straight, left, right, back, and in 3D pitch up/down.
  std::vector<Eigen::Matrix3i> turns = {RotationZ(0), RotationZ(1),
                                        RotationZ(-1), RotationZ(2)};
  std::vector<double> weights = {0.6, 0.2, 0.2, 0.0};
  if (dimension == 3) {
    turns.push_back(RotationY(1));
    turns.push_back(RotationY(-1));
    weights = {0.6, 0.1, 0.1, 0.0, 0.1, 0.1};
  }
  auto inside = [&](const Eigen::Vector3i& cell) {
    for (int a = 0; a < dimension; ++a) {
      if (cell[a] < 0 || cell[a] >= side) return false;
    }
    return true;
  };
  std::vector<GridPose> walk(n);
  walk[0].cell = Eigen::Vector3i::Zero();
  walk[0].cell.head(dimension).setConstant(side / 2);
  walk[0].rotation = Eigen::Matrix3i::Identity();
  std::vector<int> allowed;
  for (int i = 1; i < n; ++i) {
    const GridPose& previous = walk[i - 1];
    double u = random->Uniform();
    int turn = 0;
    while (turn + 1 < static_cast<int>(turns.size()) && u >= weights[turn]) {
      u -= weights[turn++];
    }
    auto next_cell = [&](int t) {
      return Eigen::Vector3i(previous.cell +
                             (previous.rotation * turns[t]).col(0));
    };
    if (!inside(next_cell(turn))) {
      allowed.clear();
      for (int t = 0; t < static_cast<int>(turns.size()); ++t) {
        if (inside(next_cell(t))) allowed.push_back(t);
      }
      CHECK(!allowed.empty());
      turn = allowed[random->Below(allowed.size())];
    }
    walk[i].rotation = previous.rotation * turns[turn];
    walk[i].cell = next_cell(turn);
  }
  return walk;
}

// The loop closures (i, j), i <= j - 2, with cells equal or adjacent: L of
// them drawn uniformly without repetition. Returns false if the walk has
// fewer than L such pairs.
//
// The candidate pairs are enumerated implicitly: for each j, the earlier
// poses in its own and its 2 * dimension neighbor cells, cell by cell (each
// cell's list is in time order). Pair number k is found from the prefix sums,
// so that drawing L of C candidates costs O(n + L log L), not O(C).
bool DrawLoopClosures(const std::vector<GridPose>& walk, int dimension,
                      int side, int64_t num_loops, Random* random,
                      std::vector<std::vector<int>>* loops_of,
                      int64_t* num_candidates) {
  const int n = static_cast<int>(walk.size());
  const int64_t num_cells =
      dimension == 2 ? int64_t{side} * side : int64_t{side} * side * side;
  auto cell_index = [&](const Eigen::Vector3i& cell) {
    return cell[0] + int64_t{side} * (cell[1] + int64_t{side} * cell[2]);
  };
  std::vector<std::vector<int>> cells(num_cells);
  for (int i = 0; i < n; ++i) cells[cell_index(walk[i].cell)].push_back(i);

  // neighbors[j]: the cells near pose j; count[j]: poses i <= j - 2 in them.
  std::vector<std::vector<int64_t>> neighbors(n);
  std::vector<int64_t> first_candidate(n + 1, 0);
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3i& cell = walk[j].cell;
    neighbors[j].push_back(cell_index(cell));
    for (int a = 0; a < dimension; ++a) {
      for (const int step : {-1, 1}) {
        Eigen::Vector3i near = cell;
        near[a] += step;
        if (near[a] >= 0 && near[a] < side) {
          neighbors[j].push_back(cell_index(near));
        }
      }
    }
    int64_t count = 0;
    for (const int64_t c : neighbors[j]) {
      count += std::lower_bound(cells[c].begin(), cells[c].end(), j - 1) -
               cells[c].begin();
    }
    first_candidate[j + 1] = first_candidate[j] + count;
  }
  *num_candidates = first_candidate[n];
  if (*num_candidates < num_loops) return false;

  // Floyd's sampling of num_loops distinct numbers in [0, C).
  const int64_t total = *num_candidates;
  std::unordered_set<int64_t> chosen;
  chosen.reserve(static_cast<size_t>(num_loops) * 2);
  for (int64_t top = total - num_loops; top < total; ++top) {
    const int64_t t = static_cast<int64_t>(random->Below(top + 1));
    if (!chosen.insert(t).second) chosen.insert(top);
  }
  std::vector<int64_t> sorted(chosen.begin(), chosen.end());
  std::sort(sorted.begin(), sorted.end());

  loops_of->assign(n, {});
  int j = 0;
  for (const int64_t k : sorted) {
    while (first_candidate[j + 1] <= k) ++j;
    int64_t local = k - first_candidate[j];
    for (const int64_t c : neighbors[j]) {
      const int64_t in_cell =
          std::lower_bound(cells[c].begin(), cells[c].end(), j - 1) -
          cells[c].begin();
      if (local < in_cell) {
        (*loops_of)[j].push_back(cells[c][local]);
        break;
      }
      local -= in_cell;
    }
  }
  return true;
}

// The walk and the edges, before noise: (id_begin, id_end) in file order.
bool SimulateTopology(const SimulationOptions& options,
                      std::vector<GridPose>* walk,
                      std::vector<std::pair<int, int>>* edges,
                      std::string* error) {
  if (!options.IsValid(error)) return false;
  const int n = options.num_poses;
  const double r = options.cycle_ratio;
  // nu = L for a connected graph with n - 1 odometry edges and L loop
  // closures, so nu / |E| = L / (n - 1 + L) (Sec. V).
  const double exact_loops = r * (n - 1) / (1.0 - r);
  if (exact_loops > kMaxLoopClosures) {
    *error = "cycle ratio " + std::to_string(r) + " with " + std::to_string(n) +
             " poses needs " + std::to_string(exact_loops) +
             " loop closures; too many";
    return false;
  }
  const int64_t num_loops = std::llround(exact_loops);
  const double reached =
      static_cast<double>(num_loops) / static_cast<double>(n - 1 + num_loops);
  if (std::abs(reached - r) > 0.01) {
    *error = "cycle ratio " + std::to_string(r) + " cannot be reached with " +
             std::to_string(n) + " poses (closest: " + std::to_string(reached) +
             ")";
    return false;
  }

  Random random(options.seed ^ kWalkStream);
  // A box of about one cell per pose: loop closures where the walk crosses
  // itself. Denser boxes give more near pairs when more are requested.
  const int dimension = options.dimension;
  int side =
      static_cast<int>(std::ceil(dimension == 2 ? std::sqrt(n) : std::cbrt(n)));
  side = std::max(side, 2);
  std::vector<std::vector<int>> loops_of;
  while (true) {
    *walk = Walk(dimension, n, side, &random);
    int64_t num_candidates = 0;
    if (DrawLoopClosures(*walk, dimension, side, num_loops, &random, &loops_of,
                         &num_candidates)) {
      break;
    }
    if (side == 2) {
      *error = "cycle ratio " + std::to_string(r) + " needs " +
               std::to_string(num_loops) + " loop closures but a walk of " +
               std::to_string(n) + " poses has only " +
               std::to_string(num_candidates) + " pairs of near poses";
      return false;
    }
    side = std::max(2, static_cast<int>(side * 0.8));
    VLOG(1) << "Simulate: " << num_candidates << " near pairs < " << num_loops
            << "; walking again in a box of side " << side;
  }

  edges->clear();
  edges->reserve(n - 1 + num_loops);
  for (int j = 1; j < n; ++j) {
    edges->emplace_back(j - 1, j);
    for (const int i : loops_of[j]) {
      if (random.Uniform() < 0.5) {
        edges->emplace_back(i, j);
      } else {
        edges->emplace_back(j, i);
      }
    }
  }
  return true;
}

// The true pose of a grid pose, relative to the walk's first pose.
void SetTruth(const GridPose& pose, const GridPose& origin, Pose2d* truth) {
  const Eigen::Vector3i p = pose.cell - origin.cell;
  truth->x = p.x();
  truth->y = p.y();
  truth->yaw_radians = std::atan2(pose.rotation(1, 0), pose.rotation(0, 0));
}

void SetTruth(const GridPose& pose, const GridPose& origin, Pose3d* truth) {
  truth->p = (pose.cell - origin.cell).cast<double>();
  truth->q = Eigen::Quaterniond(pose.rotation.cast<double>()).normalized();
}

double Information(double sigma) {
  const double s = sigma > 0.0 ? sigma : SimulationOptions::kDefaultSigma;
  return 1.0 / (s * s);
}

// Z = T_i^-1 T_j Exp(n), n = [sigma_t * N(0, 1) ...; sigma_r * N(0, 1) ...].
void SetNoisyMeasurement(const Pose2d& begin, const Pose2d& end,
                         const SimulationOptions& noise, Random* random,
                         Constraint2d* constraint) {
  Eigen::Vector3d n;
  n << noise.translation_noise * random->Normal(),
      noise.translation_noise * random->Normal(),
      noise.rotation_noise * random->Normal();
  const SE2<double> z =
      ToSE2(begin).Inverse() * ToSE2(end) * SE2<double>::Exp(n);
  constraint->x = z.translation().x();
  constraint->y = z.translation().y();
  constraint->yaw_radians = z.theta();
  constraint->information =
      Eigen::Vector3d(Information(noise.translation_noise),
                      Information(noise.translation_noise),
                      Information(noise.rotation_noise))
          .asDiagonal();
}

void SetNoisyMeasurement(const Pose3d& begin, const Pose3d& end,
                         const SimulationOptions& noise, Random* random,
                         Constraint3d* constraint) {
  Vector6<double> n;
  for (int a = 0; a < 3; ++a) n[a] = noise.translation_noise * random->Normal();
  for (int a = 3; a < 6; ++a) n[a] = noise.rotation_noise * random->Normal();
  constraint->t_be =
      ToPose3d(ToSE3(begin).Inverse() * ToSE3(end) * SE3<double>::Exp(n));
  Vector6<double> diagonal;
  diagonal << Eigen::Vector3d::Constant(Information(noise.translation_noise)),
      Eigen::Vector3d::Constant(Information(noise.rotation_noise));
  constraint->information = diagonal.asDiagonal();
}

template <typename Poses, typename Constraints>
void RenoiseConstraints(const Poses& truth, const SimulationOptions& noise,
                        Constraints* constraints) {
  CHECK(constraints != nullptr);
  CHECK_GE(noise.translation_noise, 0.0);
  CHECK_GE(noise.rotation_noise, 0.0);
  Random random(noise.seed);
  for (auto& constraint : *constraints) {
    const auto begin = truth.find(constraint.id_begin);
    const auto end = truth.find(constraint.id_end);
    CHECK(begin != truth.end()) << "no truth for " << constraint.id_begin;
    CHECK(end != truth.end()) << "no truth for " << constraint.id_end;
    SetNoisyMeasurement(begin->second, end->second, noise, &random,
                        &constraint);
  }
}

template <typename Graph>
bool SimulateGraph(const SimulationOptions& options, int dimension,
                   Graph* graph, std::string* error) {
  CHECK(graph != nullptr);
  CHECK(error != nullptr);
  *graph = Graph();
  if (options.dimension != dimension) {
    *error = "a " + std::to_string(dimension) +
             "D graph was asked for with options.dimension = " +
             std::to_string(options.dimension);
    return false;
  }
  std::vector<GridPose> walk;
  std::vector<std::pair<int, int>> edges;
  if (!SimulateTopology(options, &walk, &edges, error)) return false;
  for (int i = 0; i < static_cast<int>(walk.size()); ++i) {
    SetTruth(walk[i], walk[0], &graph->ground_truth[i]);
  }
  graph->constraints.resize(edges.size());
  for (size_t k = 0; k < edges.size(); ++k) {
    graph->constraints[k].id_begin = edges[k].first;
    graph->constraints[k].id_end = edges[k].second;
  }
  RenoiseConstraints(graph->ground_truth, options, &graph->constraints);
  return true;
}

PosePrior3d GpsPrior(int id, const Pose3d& truth, const Eigen::Vector3d& noise,
                     double sigma) {
  PosePrior3d prior;
  prior.id = id;
  prior.t_w = truth;
  prior.t_w.p += noise;
  Vector6<double> diagonal;
  diagonal << Eigen::Vector3d::Constant(1.0 / (sigma * sigma)),
      Eigen::Vector3d::Constant(GpsPriorOptions::kRotationInformation);
  prior.information = diagonal.asDiagonal();
  return prior;
}

PosePrior2d GpsPrior(int id, const Pose2d& truth, const Eigen::Vector3d& noise,
                     double sigma) {
  PosePrior2d prior;
  prior.id = id;
  prior.x = truth.x + noise.x();
  prior.y = truth.y + noise.y();
  prior.yaw_radians = truth.yaw_radians;
  prior.information =
      Eigen::Vector3d(1.0 / (sigma * sigma), 1.0 / (sigma * sigma),
                      GpsPriorOptions::kRotationInformation)
          .asDiagonal();
  return prior;
}

template <typename Priors, typename Poses>
Priors MakeGpsPriors(const Poses& truth, const GpsPriorOptions& options,
                     int dimension) {
  std::string error;
  CHECK(options.IsValid(&error)) << error;
  Priors priors;
  if (options.every == 0) return priors;
  Random random(options.seed);
  for (const auto& [id, pose] : truth) {
    if (id % options.every != 0) continue;
    Eigen::Vector3d noise = Eigen::Vector3d::Zero();
    for (int a = 0; a < dimension; ++a) noise[a] = options.sigma * random.Normal();
    priors.push_back(GpsPrior(id, pose, noise, options.sigma));
  }
  return priors;
}

}  // namespace

bool GpsPriorOptions::IsValid(std::string* error) const {
  if (every < 0) {
    *error = "the GPS prior interval must be >= 0 (0 = none), not " +
             std::to_string(every);
    return false;
  }
  if (!(sigma > 0.0 && std::isfinite(sigma))) {
    *error = "the GPS sigma must be positive and finite";
    return false;
  }
  return true;
}

VectorOfPosePriors GpsPriors(const MapOfPoses& truth,
                             const GpsPriorOptions& options) {
  return MakeGpsPriors<VectorOfPosePriors>(truth, options, 3);
}

VectorOfPosePriors2d GpsPriors(const MapOfPoses2d& truth,
                               const GpsPriorOptions& options) {
  return MakeGpsPriors<VectorOfPosePriors2d>(truth, options, 2);
}

bool SimulationOptions::IsValid(std::string* error) const {
  if (dimension != 2 && dimension != 3) {
    *error = "dimension must be 2 or 3, not " + std::to_string(dimension);
    return false;
  }
  if (num_poses < 2) {
    *error = "num_poses must be at least 2, not " + std::to_string(num_poses);
    return false;
  }
  if (!(cycle_ratio >= 0.0 && cycle_ratio < 1.0)) {
    *error = "cycle_ratio must be in [0, 1) (nu < |E|), not " +
             std::to_string(cycle_ratio);
    return false;
  }
  if (!(translation_noise >= 0.0 && std::isfinite(translation_noise)) ||
      !(rotation_noise >= 0.0 && std::isfinite(rotation_noise))) {
    *error = "noise standard deviations must be finite and >= 0";
    return false;
  }
  return true;
}

bool Simulate(const SimulationOptions& options, SimulatedGraph2d* graph,
              std::string* error) {
  return SimulateGraph(options, 2, graph, error);
}

bool Simulate(const SimulationOptions& options, SimulatedGraph3d* graph,
              std::string* error) {
  return SimulateGraph(options, 3, graph, error);
}

void Renoise(const MapOfPoses& truth, const SimulationOptions& noise,
             VectorOfConstraints* constraints) {
  RenoiseConstraints(truth, noise, constraints);
}

void Renoise(const MapOfPoses2d& truth, const SimulationOptions& noise,
             VectorOfConstraints2d* constraints) {
  RenoiseConstraints(truth, noise, constraints);
}

}  // namespace cbpgo
