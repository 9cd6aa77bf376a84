#include "cbpgo/false_loop_closures.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

using ::testing::HasSubstr;
using Mode = FalseLoopClosureOptions::Mode;

constexpr double kDegree = M_PI / 180.0;

// Odometry (ids[k] -> ids[k + 1]) along `ids`, then loop closures every 10
// vertices back to the first one, with information 2 * identity (odometry:
// identity), so that the template of the false edges is recognizable.
template <typename Constraints>
Constraints Chain(const std::vector<int>& ids) {
  Constraints constraints;
  for (size_t k = 0; k + 1 < ids.size(); ++k) {
    typename Constraints::value_type c;
    c.id_begin = ids[k];
    c.id_end = ids[k + 1];
    constraints.push_back(c);
  }
  for (size_t k = 10; k < ids.size(); k += 10) {
    typename Constraints::value_type c;
    c.id_begin = ids[k];
    c.id_end = ids[0];
    c.information *= 2.0 + static_cast<double>(k);
    constraints.push_back(c);
  }
  return constraints;
}

std::vector<int> Range(int n) {
  std::vector<int> ids(n);
  for (int i = 0; i < n; ++i) ids[i] = i;
  return ids;
}

FalseLoopClosureOptions Options(Mode mode, int num_outliers, uint64_t seed = 1) {
  FalseLoopClosureOptions options;
  options.mode = mode;
  options.num_outliers = num_outliers;
  options.seed = seed;
  return options;
}

bool Same(const Constraint2d& a, const Constraint2d& b) {
  return a.id_begin == b.id_begin && a.id_end == b.id_end && a.x == b.x &&
         a.y == b.y && a.yaw_radians == b.yaw_radians &&
         a.information == b.information;
}

bool Same(const Constraint3d& a, const Constraint3d& b) {
  return a.id_begin == b.id_begin && a.id_end == b.id_end &&
         a.t_be.p == b.t_be.p && a.t_be.q.coeffs() == b.t_be.q.coeffs() &&
         a.information == b.information;
}

// Checks what every mode promises and returns the (begin, end) vertex indices
// of the false edges.
template <typename Constraints>
std::vector<std::pair<int, int>> ExpectFalseEdges(
    const Constraints& original, const Constraints& corrupted,
    const std::vector<int>& false_edges, const std::vector<int>& ids,
    int num_outliers) {
  std::vector<std::pair<int, int>> pairs;
  EXPECT_EQ(corrupted.size(), original.size() + num_outliers);
  EXPECT_EQ(static_cast<int>(false_edges.size()), num_outliers);
  for (size_t k = 0; k < original.size(); ++k) {
    EXPECT_TRUE(Same(original[k], corrupted[k])) << k;
  }
  std::map<int, int> index_of;
  for (size_t i = 0; i < ids.size(); ++i) index_of[ids[i]] = i;
  for (int f = 0; f < static_cast<int>(false_edges.size()); ++f) {
    EXPECT_EQ(false_edges[f], static_cast<int>(original.size()) + f);
    const auto& c = corrupted.at(false_edges[f]);
    EXPECT_TRUE(index_of.count(c.id_begin)) << c.id_begin;
    EXPECT_TRUE(index_of.count(c.id_end)) << c.id_end;
    const int a = index_of[c.id_begin];
    const int b = index_of[c.id_end];
    // b > a: no self-loop; b != a + 1: not odometry.
    EXPECT_GE(b - a, 2) << c.id_begin << " -> " << c.id_end;
    pairs.emplace_back(a, b);
  }
  return pairs;
}

template <typename Constraints>
void CheckRandomMode() {
  const std::vector<int> ids = Range(60);
  const Constraints original = Chain<Constraints>(ids);
  Constraints corrupted = original;
  std::vector<int> false_edges = {42};  // replaced, not appended to
  std::string error;
  ASSERT_TRUE(AddFalseLoopClosures(Options(Mode::kRandom, 100), &corrupted,
                                   &false_edges, &error))
      << error;
  const auto pairs =
      ExpectFalseEdges(original, corrupted, false_edges, ids, 100);
  // Uniform over the whole graph: both halves of it are reached.
  int far = 0;
  for (const auto& [a, b] : pairs) far += b - a > 20;
  EXPECT_GT(far, 30);
}

TEST(FalseLoopClosuresTest, RandomModeAppendsExactlyTheListedEdges2d) {
  CheckRandomMode<VectorOfConstraints2d>();
}

TEST(FalseLoopClosuresTest, RandomModeAppendsExactlyTheListedEdges3d) {
  CheckRandomMode<VectorOfConstraints>();
}

TEST(FalseLoopClosuresTest, NonContiguousIdsAreIndexedInSortedOrder) {
  // Ids 0, 10, 20, ..., listed out of order: "next vertex" is by position.
  std::vector<int> ids;
  for (int i = 0; i < 30; ++i) ids.push_back(10 * i);
  std::vector<int> shuffled = ids;
  std::reverse(shuffled.begin(), shuffled.end());
  const auto original = Chain<VectorOfConstraints2d>(shuffled);
  for (const Mode mode : {Mode::kRandom, Mode::kLocal}) {
    auto corrupted = original;
    std::vector<int> false_edges;
    std::string error;
    ASSERT_TRUE(AddFalseLoopClosures(Options(mode, 200), &corrupted,
                                     &false_edges, &error))
        << error;
    ExpectFalseEdges(original, corrupted, false_edges, ids, 200);
  }
}

TEST(FalseLoopClosuresTest, ThreeVerticesLeaveOnlyTheOneNonOdometryPair) {
  const auto original = Chain<VectorOfConstraints2d>({4, 7, 9});
  for (const Mode mode : {Mode::kRandom, Mode::kLocal}) {
    auto corrupted = original;
    std::vector<int> false_edges;
    std::string error;
    ASSERT_TRUE(AddFalseLoopClosures(Options(mode, 50), &corrupted,
                                     &false_edges, &error))
        << error;
    for (const int k : false_edges) {
      EXPECT_EQ(corrupted[k].id_begin, 4);
      EXPECT_EQ(corrupted[k].id_end, 9);
    }
  }
}

TEST(FalseLoopClosuresTest, LocalModeStaysInsideTheWindow) {
  const std::vector<int> ids = Range(300);
  const auto original = Chain<VectorOfConstraints>(ids);
  for (const int window : {2, 5, 20}) {
    SCOPED_TRACE(window);
    auto corrupted = original;
    std::vector<int> false_edges;
    std::string error;
    FalseLoopClosureOptions options = Options(Mode::kLocal, 500);
    options.local_window = window;
    ASSERT_TRUE(
        AddFalseLoopClosures(options, &corrupted, &false_edges, &error))
        << error;
    std::set<int> gaps;
    for (const auto& [a, b] :
         ExpectFalseEdges(original, corrupted, false_edges, ids, 500)) {
      EXPECT_LE(b - a, window);
      gaps.insert(b - a);
    }
    // 500 draws reach every gap 2 .. window (each has probability >= 1/19).
    EXPECT_EQ(static_cast<int>(gaps.size()), window - 1);
  }
}

TEST(FalseLoopClosuresTest, LocalWindowWiderThanTheGraph) {
  const std::vector<int> ids = Range(6);
  const auto original = Chain<VectorOfConstraints2d>(ids);
  auto corrupted = original;
  std::vector<int> false_edges;
  std::string error;
  ASSERT_TRUE(AddFalseLoopClosures(Options(Mode::kLocal, 100), &corrupted,
                                   &false_edges, &error))
      << error;
  ExpectFalseEdges(original, corrupted, false_edges, ids, 100);
}

template <typename Constraints>
void CheckGroupMode(int num_vertices) {
  const std::vector<int> ids = Range(num_vertices);
  const Constraints original = Chain<Constraints>(ids);
  Constraints corrupted = original;
  std::vector<int> false_edges;
  std::string error;
  FalseLoopClosureOptions options = Options(Mode::kGroup, 60);
  options.group_size = 10;
  ASSERT_TRUE(AddFalseLoopClosures(options, &corrupted, &false_edges, &error))
      << error;
  const auto pairs =
      ExpectFalseEdges(original, corrupted, false_edges, ids, 60);
  for (int g = 0; g < 6; ++g) {
    const auto& first = corrupted[false_edges[10 * g]];
    const int a = pairs[10 * g].first;
    const int b = pairs[10 * g].second;
    EXPECT_GT(b, a + 10);
    EXPECT_LT(b + 9, num_vertices);
    for (int j = 0; j < 10; ++j) {
      const auto& edge = corrupted[false_edges[10 * g + j]];
      EXPECT_EQ(pairs[10 * g + j], std::make_pair(a + j, b + j));
      Constraints pose_only = {first, edge};
      pose_only[1].id_begin = first.id_begin;
      pose_only[1].id_end = first.id_end;
      EXPECT_TRUE(Same(pose_only[0], pose_only[1])) << "group " << g;
    }
  }
  // Different groups draw different measurements.
  Constraints two = {corrupted[false_edges[0]], corrupted[false_edges[10]]};
  two[1].id_begin = two[0].id_begin;
  two[1].id_end = two[0].id_end;
  EXPECT_FALSE(Same(two[0], two[1]));
}

TEST(FalseLoopClosuresTest, GroupsAreParallelEdgesSharingOnePose2d) {
  CheckGroupMode<VectorOfConstraints2d>(100);
}

TEST(FalseLoopClosuresTest, GroupsAreParallelEdgesSharingOnePose3d) {
  CheckGroupMode<VectorOfConstraints>(100);
}

TEST(FalseLoopClosuresTest, GroupsInTheSmallestGraph) {
  // 2G + 1 = 21 vertices: only a = 0, b = G + 1 is possible.
  CheckGroupMode<VectorOfConstraints2d>(21);
}

TEST(FalseLoopClosuresTest, InformationIsThatOfTheFirstLoopClosure) {
  VectorOfConstraints2d constraints = Chain<VectorOfConstraints2d>(Range(40));
  // Reversed odometry is still odometry; the first loop closure is the one of
  // vertex 10 (information 12 * identity), not the later one of vertex 20.
  std::swap(constraints[3].id_begin, constraints[3].id_end);
  constraints[3].information *= 5.0;
  std::vector<int> false_edges;
  std::string error;
  ASSERT_TRUE(AddFalseLoopClosures(Options(Mode::kRandom, 10), &constraints,
                                   &false_edges, &error))
      << error;
  for (const int k : false_edges) {
    EXPECT_EQ(constraints[k].information, 12.0 * Eigen::Matrix3d::Identity());
  }

  // No loop closure: the first constraint's information.
  VectorOfConstraints odometry = Chain<VectorOfConstraints>(Range(8));
  odometry[0].information(0, 1) = odometry[0].information(1, 0) = 0.5;
  ASSERT_TRUE(AddFalseLoopClosures(Options(Mode::kRandom, 10), &odometry,
                                   &false_edges, &error))
      << error;
  for (const int k : false_edges) {
    EXPECT_EQ(odometry[k].information, odometry[0].information);
  }
}

template <typename Constraints>
void CheckDeterminism() {
  const Constraints original = Chain<Constraints>(Range(80));
  for (const Mode mode : {Mode::kRandom, Mode::kLocal, Mode::kGroup}) {
    Constraints a = original, b = original, c = original;
    std::vector<int> fa, fb, fc;
    std::string error;
    ASSERT_TRUE(AddFalseLoopClosures(Options(mode, 40, 5), &a, &fa, &error));
    ASSERT_TRUE(AddFalseLoopClosures(Options(mode, 40, 5), &b, &fb, &error));
    ASSERT_TRUE(AddFalseLoopClosures(Options(mode, 40, 6), &c, &fc, &error));
    EXPECT_EQ(fa, fb);
    bool all_same = true;
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_TRUE(Same(a[k], b[k])) << k;
      all_same &= Same(a[k], c[k]);
    }
    EXPECT_FALSE(all_same) << FalseLoopClosureModeToString(mode);
  }
}

TEST(FalseLoopClosuresTest, ASeedGivesTheSameEdgesAndSeedsDiffer2d) {
  CheckDeterminism<VectorOfConstraints2d>();
}

TEST(FalseLoopClosuresTest, ASeedGivesTheSameEdgesAndSeedsDiffer3d) {
  CheckDeterminism<VectorOfConstraints>();
}

// Sample mean and standard deviation of values that should be N(0, sigma).
// With n = 20000 draws the standard error of the mean is sigma / 141 and that
// of the standard deviation sigma / 200: the tolerances below are 7 and 10 of
// them. The seed is fixed, so the test cannot flake; the margins make it
// survive a change of seed as well.
void ExpectNormal(const std::vector<double>& values, double sigma,
                  const std::string& name) {
  double sum = 0, sum_squares = 0;
  for (const double v : values) {
    sum += v;
    sum_squares += v * v;
  }
  const double n = values.size();
  const double mean = sum / n;
  const double std_dev = std::sqrt(sum_squares / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.05 * sigma) << name;
  EXPECT_NEAR(std_dev, sigma, 0.05 * sigma) << name;
}

constexpr int kStatisticsDraws = 20000;

TEST(FalseLoopClosuresTest, MeasurementsHaveTheProtocolsSpread2d) {
  VectorOfConstraints2d constraints = Chain<VectorOfConstraints2d>(Range(50));
  const size_t original = constraints.size();
  std::vector<int> false_edges;
  std::string error;
  ASSERT_TRUE(AddFalseLoopClosures(Options(Mode::kRandom, kStatisticsDraws),
                                   &constraints, &false_edges, &error));
  std::vector<double> x, y, yaw;
  for (size_t k = original; k < constraints.size(); ++k) {
    x.push_back(constraints[k].x);
    y.push_back(constraints[k].y);
    yaw.push_back(constraints[k].yaw_radians);
  }
  ExpectNormal(x, 0.3, "x");
  ExpectNormal(y, 0.3, "y");
  ExpectNormal(yaw, 10 * kDegree, "yaw");
}

TEST(FalseLoopClosuresTest, MeasurementsHaveTheProtocolsSpread3d) {
  VectorOfConstraints constraints = Chain<VectorOfConstraints>(Range(50));
  const size_t original = constraints.size();
  std::vector<int> false_edges;
  std::string error;
  FalseLoopClosureOptions options = Options(Mode::kRandom, kStatisticsDraws);
  options.translation_sigma = 0.5;
  options.rotation_sigma_degrees = 5;
  ASSERT_TRUE(
      AddFalseLoopClosures(options, &constraints, &false_edges, &error));
  std::vector<std::vector<double>> values(6);
  for (size_t k = original; k < constraints.size(); ++k) {
    const Pose3d& t = constraints[k].t_be;
    for (int a = 0; a < 3; ++a) values[a].push_back(t.p[a]);
    EXPECT_NEAR(t.q.norm(), 1.0, 1e-12);
    // R = Rz(yaw) Ry(pitch) Rx(roll); |pitch| < 90 degrees, so unique.
    const Eigen::Matrix3d r = t.q.toRotationMatrix();
    values[3].push_back(std::atan2(r(2, 1), r(2, 2)));
    values[4].push_back(-std::asin(r(2, 0)));
    values[5].push_back(std::atan2(r(1, 0), r(0, 0)));
  }
  const char* names[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (int a = 0; a < 6; ++a) {
    ExpectNormal(values[a], a < 3 ? 0.5 : 5 * kDegree, names[a]);
  }
}

TEST(FalseLoopClosuresTest, ZeroOutliersAppendNothing) {
  const auto original = Chain<VectorOfConstraints2d>(Range(5));
  auto constraints = original;
  std::vector<int> false_edges = {1};
  std::string error;
  ASSERT_TRUE(AddFalseLoopClosures(Options(Mode::kRandom, 0), &constraints,
                                   &false_edges, &error));
  EXPECT_TRUE(false_edges.empty());
  EXPECT_EQ(constraints.size(), original.size());
}

TEST(FalseLoopClosuresTest, InvalidOptionsAreRejected) {
  struct Case {
    FalseLoopClosureOptions options;
    std::string message;
  };
  std::vector<Case> cases;
  auto add = [&](const std::string& message, auto change) {
    Case c;
    change(&c.options);
    c.message = message;
    cases.push_back(c);
  };
  using O = FalseLoopClosureOptions;
  add("num_outliers", [](O* o) { o->num_outliers = -1; });
  add("group_size", [](O* o) { o->group_size = 0; });
  add("multiple of group_size", [](O* o) {
    o->mode = Mode::kGroup;
    o->num_outliers = 25;
  });
  add("local_window", [](O* o) { o->local_window = 1; });
  add("translation_sigma", [](O* o) { o->translation_sigma = -0.1; });
  add("rotation_sigma", [](O* o) {
    o->rotation_sigma_degrees = std::numeric_limits<double>::quiet_NaN();
  });
  add("mode", [](O* o) { o->mode = static_cast<Mode>(7); });
  const auto original = Chain<VectorOfConstraints2d>(Range(50));
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    std::string error;
    EXPECT_FALSE(c.options.IsValid(&error));
    EXPECT_THAT(error, HasSubstr(c.message));
    auto constraints = original;
    std::vector<int> false_edges = {3};
    EXPECT_FALSE(AddFalseLoopClosures(c.options, &constraints, &false_edges,
                                      &error));
    EXPECT_EQ(constraints.size(), original.size());
    EXPECT_TRUE(false_edges.empty());
  }
  std::string error;
  EXPECT_TRUE(FalseLoopClosureOptions().IsValid(&error)) << error;
}

TEST(FalseLoopClosuresTest, TooSmallGraphsAreRejected) {
  std::string error;
  std::vector<int> false_edges;
  VectorOfConstraints2d empty;
  EXPECT_FALSE(AddFalseLoopClosures(Options(Mode::kRandom, 1), &empty,
                                    &false_edges, &error));
  EXPECT_THAT(error, HasSubstr("no constraints"));

  // Two vertices: the only pair is odometry.
  VectorOfConstraints two = Chain<VectorOfConstraints>({3, 8});
  for (const Mode mode : {Mode::kRandom, Mode::kLocal}) {
    EXPECT_FALSE(AddFalseLoopClosures(Options(mode, 1), &two, &false_edges,
                                      &error));
    EXPECT_THAT(error, HasSubstr("at least 3 vertices; the graph has 2"));
    EXPECT_EQ(two.size(), 1u);
  }
  // Groups of 10 need 21 vertices.
  VectorOfConstraints2d twenty = Chain<VectorOfConstraints2d>(Range(20));
  EXPECT_FALSE(AddFalseLoopClosures(Options(Mode::kGroup, 10), &twenty,
                                    &false_edges, &error));
  EXPECT_THAT(error, HasSubstr("at least 21 vertices; the graph has 20"));
}

TEST(FalseLoopClosuresTest, ModeNamesRoundTrip) {
  for (const Mode mode : {Mode::kRandom, Mode::kLocal, Mode::kGroup}) {
    Mode parsed = Mode::kRandom;
    ASSERT_TRUE(StringToFalseLoopClosureMode(
        FalseLoopClosureModeToString(mode), &parsed));
    EXPECT_EQ(parsed, mode);
  }
  Mode parsed;
  EXPECT_FALSE(StringToFalseLoopClosureMode("grouped", &parsed));
}

}  // namespace
}  // namespace cbpgo
