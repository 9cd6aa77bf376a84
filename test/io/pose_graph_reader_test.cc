#include "cbpgo/io/pose_graph_reader.h"

#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <string>

#include "cbpgo/io/pose_graph_writer.h"
#include "glog/logging.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

using ::testing::HasSubstr;

// Writes `contents` to a fresh file in the test's temporary directory.
std::string WriteTemp(const std::string& name, const std::string& contents) {
  const std::string path = ::testing::TempDir() + "/cbpgo_reader_" + name;
  std::ofstream stream(path, std::ios::binary | std::ios::trunc);
  stream << contents;
  return path;
}

// Six valid 2D lines; a bad record appended to them is line 7.
const char kSixGoodLines2d[] =
    "# a comment\n"
    "VERTEX_SE2 0 0 0 0\n"
    "VERTEX_SE2 1 1 0 0\n"
    "\n"
    "VERTEX_SE2 2 2 0 0\n"
    "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n";

const char kSixGoodLines3d[] =
    "# a comment\n"
    "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n"
    "VERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n"
    "\n"
    "VERTEX_SE3:QUAT 2 2 0 0 0 0 0 1\n"
    "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 "
    "1\n";

const char kIdentity6[] = "1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1";

// Reads a file expected to be rejected; returns the message.
std::string ReadError(const std::string& name, const std::string& contents) {
  const std::string path = WriteTemp(name, contents);
  PoseGraphFile file;
  std::string error;
  EXPECT_FALSE(ReadPoseGraphFile(path, &file, &error)) << contents;
  EXPECT_THAT(error, HasSubstr(path));
  // Never a partial graph.
  EXPECT_EQ(file.dimension, 0);
  EXPECT_TRUE(file.graph2d.constraints.empty());
  EXPECT_TRUE(file.graph2d.poses.empty());
  EXPECT_TRUE(file.graph3d.constraints.empty());
  EXPECT_TRUE(file.graph3d.poses.empty());
  return error;
}

std::string BadLine7(const std::string& name, const std::string& line) {
  return ReadError(
      name, kSixGoodLines2d + line + "\nEDGE_SE2 1 2 1 0 0 1 0 0 1 0 1\n");
}

std::string BadLine7In3d(const std::string& name, const std::string& line) {
  return ReadError(name, kSixGoodLines3d + line + "\n");
}

// ---------------------------------------------------------------------------
// Good files.

TEST(PoseGraphReader, ReadsG2o2dWithInformationUpperTriangle) {
  const std::string path =
      WriteTemp("g2o2d.g2o",
                "VERTEX_SE2 5 1.5 -2.25 0.125\n"
                "VERTEX_SE2 3 0 0 3.0\n"
                "EDGE_SE2 5 3 0.5 0.25 -0.75 10 1 2 20 3 30\n");
  PoseGraph2d graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph2d(path, &graph, &error)) << error;
  EXPECT_TRUE(graph.has_vertices);
  ASSERT_EQ(graph.poses.size(), 2u);
  EXPECT_EQ(graph.poses.at(5).x, 1.5);
  EXPECT_EQ(graph.poses.at(5).y, -2.25);
  EXPECT_EQ(graph.poses.at(5).yaw_radians, 0.125);
  EXPECT_EQ(graph.poses.at(3).yaw_radians, 3.0);
  ASSERT_EQ(graph.constraints.size(), 1u);
  const Constraint2d& c = graph.constraints[0];
  EXPECT_EQ(c.id_begin, 5);
  EXPECT_EQ(c.id_end, 3);
  EXPECT_EQ(c.x, 0.5);
  EXPECT_EQ(c.y, 0.25);
  EXPECT_EQ(c.yaw_radians, -0.75);
  Eigen::Matrix3d expected;
  expected << 10, 1, 2, 1, 20, 3, 2, 3, 30;
  EXPECT_EQ(c.information, expected);
  EXPECT_EQ(graph.constraint_lines, std::vector<int>{3});
}

TEST(PoseGraphReader, ReadsToro2dInformationInToroOrder) {
  // EDGE2 i j dx dy dth Ixx Ixy Iyy Itt Ixt Iyt
  const std::string path = WriteTemp("toro2d.graph",
                                     "VERTEX2 0 0 0 0\nVERTEX2 1 1 2 0.5\n"
                                     "EDGE2 0 1 1 2 0.5 10 1 20 30 2 3\n");
  PoseGraph2d graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph2d(path, &graph, &error)) << error;
  ASSERT_EQ(graph.constraints.size(), 1u);
  Eigen::Matrix3d expected;
  expected << 10, 1, 2, 1, 20, 3, 2, 3, 30;
  EXPECT_EQ(graph.constraints[0].information, expected);
  EXPECT_EQ(graph.poses.at(1).y, 2.0);
  EXPECT_EQ(graph.constraints[0].yaw_radians, 0.5);
}

TEST(PoseGraphReader, ReadsG2o3dNormalizesQuaternionAndFillsInformation) {
  // Make it diagonally dominant so it is positive definite.
  const std::string information =
      "100 1 2 3 4 5 100 6 7 8 9 100 10 11 12 100 13 14 100 15 100";
  const std::string path = WriteTemp("g2o3d.g2o",
                                     "VERTEX_SE3:QUAT 7 1 2 3 0 0 0 2\n"
                                     "VERTEX_SE3:QUAT 9 0 0 0 0 0 1 1\n"
                                     "EDGE_SE3:QUAT 9 7 0.5 0.25 -1 0 0 2 0 " +
                                         information + "\n");
  PoseGraph3d graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph3d(path, &graph, &error)) << error;
  ASSERT_EQ(graph.poses.size(), 2u);
  EXPECT_EQ(graph.poses.at(7).p, Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(graph.poses.at(7).q.w(), 1.0);
  EXPECT_DOUBLE_EQ(graph.poses.at(9).q.z(), std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(graph.poses.at(9).q.w(), std::sqrt(0.5));
  ASSERT_EQ(graph.constraints.size(), 1u);
  const Constraint3d& c = graph.constraints[0];
  EXPECT_EQ(c.id_begin, 9);
  EXPECT_EQ(c.id_end, 7);
  EXPECT_EQ(c.t_be.p, Eigen::Vector3d(0.5, 0.25, -1));
  EXPECT_DOUBLE_EQ(c.t_be.q.z(), 1.0);
  Eigen::Matrix<double, 6, 6> expected;
  expected << 100, 1, 2, 3, 4, 5,  //
      1, 100, 6, 7, 8, 9,          //
      2, 6, 100, 10, 11, 12,       //
      3, 7, 10, 100, 13, 14,       //
      4, 8, 11, 13, 100, 15,       //
      5, 9, 12, 14, 15, 100;
  EXPECT_EQ(c.information, expected);
}

TEST(PoseGraphReader, ReadsToro3dEulerZyx) {
  const double roll = 0.1, pitch = -0.2, yaw = 0.3;
  const std::string angles = "0.1 -0.2 0.3";
  const std::string path =
      WriteTemp("toro3d.graph",
                "VERTEX3 0 1 2 3 " + angles + "\nVERTEX3 1 0 0 0 0 0 0\n" +
                    "EDGE3 0 1 4 5 6 " + angles + " " + kIdentity6 + "\n");
  PoseGraph3d graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph3d(path, &graph, &error)) << error;
  // R = Rz(yaw) Ry(pitch) Rx(roll), built independently of the reader.
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch),
               sp = std::sin(pitch), cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d rx, ry, rz;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  const Eigen::Matrix3d expected = rz * ry * rx;
  EXPECT_LT((graph.poses.at(0).q.toRotationMatrix() - expected).norm(), 1e-14);
  EXPECT_LT((graph.constraints[0].t_be.q.toRotationMatrix() - expected).norm(),
            1e-14);
  EXPECT_EQ(graph.constraints[0].t_be.p, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(graph.constraints[0].information,
            (Eigen::Matrix<double, 6, 6>::Identity()));
}

TEST(PoseGraphReader, AcceptsMessyButValidFiles) {
  // CRLF, tabs, trailing blanks, comments, blank lines, an unknown tag, ids
  // neither contiguous nor sorted, a reversed and a parallel edge, FIX, and
  // g2o mixed with TORO.
  const std::string path =
      WriteTemp("messy.g2o",
                "# header\r\n"
                "\r\n"
                "VERTEX_SE2 10 0 0 0  \r\n"
                "VERTEX2\t4\t1\t0\t0\t\r\n"
                "   VERTEX_SE2 7 2 0 0 # trailing comment\r\n"
                "LANDMARK 1 2 3\r\n"
                "EDGE_SE2 10 4 1 0 0 1 0 0 1 0 1\r\n"
                "EDGE2 7 4 -1 0 0 1 0 1 1 0 0\r\n"
                "EDGE_SE2 7 4 -1 0 0 2 0 0 2 0 2\r\n"
                "FIX 10\r\n"
                "   \t  \r\n");
  PoseGraph2d graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph2d(path, &graph, &error)) << error;
  EXPECT_EQ(graph.poses.size(), 3u);
  ASSERT_EQ(graph.constraints.size(), 3u);
  EXPECT_EQ(graph.constraint_lines, (std::vector<int>{7, 8, 9}));
  EXPECT_EQ(graph.constraints[1].id_begin, 7);
  EXPECT_EQ(graph.constraints[1].id_end, 4);
  EXPECT_EQ(graph.constraints[2].information(2, 2), 2.0);
  EXPECT_EQ(graph.fixed_ids, std::vector<int>{10});
  EXPECT_EQ(graph.poses.at(7).x, 2.0);
}

TEST(PoseGraphReader, SkipsUtf8ByteOrderMark) {
  const std::string path =
      WriteTemp("bom.g2o",
                "\xEF\xBB\xBFVERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\n"
                "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n");
  PoseGraph2d graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph2d(path, &graph, &error)) << error;
  EXPECT_EQ(graph.poses.size(), 2u);
}

// Collects the warnings glog emits while it is alive.
class WarningCollector : public google::LogSink {
 public:
  WarningCollector() { google::AddLogSink(this); }
  ~WarningCollector() override { google::RemoveLogSink(this); }
  void send(google::LogSeverity severity, const char* /*full_filename*/,
            const char* /*base_filename*/, int /*line*/,
            const google::LogMessageTime& /*time*/, const char* message,
            size_t message_len) override {
    if (severity == google::GLOG_WARNING) {
      warnings.emplace_back(message, message_len);
    }
  }
  std::vector<std::string> warnings;
};

TEST(PoseGraphReader, OneWarningCountsUnknownTagsAndNamesTheFirst) {
  const std::string path =
      WriteTemp("unknown.g2o",
                "VERTEX_SE2 0 0 0 0\nVERTEX_XY 5 1 2\nVERTEX_SE2 1 1 0 0\n"
                "EDGE_SE2_XY 0 5 1 2 1 0 1\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n"
                "PARAMS_SE2OFFSET 0 0 0 0\n");
  PoseGraph2d graph;
  std::string error;
  std::vector<std::string> warnings;
  {
    WarningCollector collector;
    ASSERT_TRUE(ReadPoseGraph2d(path, &graph, &error)) << error;
    warnings = collector.warnings;
  }
  EXPECT_EQ(graph.poses.size(), 2u);
  EXPECT_EQ(graph.constraints.size(), 1u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr(path + ": skipped 3 line(s)"));
  EXPECT_THAT(warnings[0], HasSubstr("'VERTEX_XY' at line 2"));
}

TEST(PoseGraphReader, ReadsPriorsFixAndCountsSkippedConstraintLines) {
  const std::string path2 = WriteTemp(
      "priors2d.g2o",
      std::string(kSixGoodLines2d) +
          "EDGE_SE2_PRIOR 2 1.5 -2 0.25 4 0.5 0 4 0 9\n"
          "FIX 1\nEDGE_SE2_XY 0 5 1 2 1 0 1\nEDGE_SE2_XY 0 5 1 2 1 0 1\n"
          "EDGE_FOO 1 2\n");
  PoseGraph2d graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph2d(path2, &graph, &error)) << error;
  ASSERT_EQ(graph.priors.size(), 1u);
  EXPECT_EQ(graph.priors[0].id, 2);
  EXPECT_EQ(graph.priors[0].x, 1.5);
  EXPECT_EQ(graph.priors[0].y, -2.0);
  EXPECT_EQ(graph.priors[0].yaw_radians, 0.25);
  EXPECT_EQ(graph.priors[0].information(0, 1), 0.5);
  EXPECT_EQ(graph.priors[0].information(1, 0), 0.5);
  EXPECT_EQ(graph.priors[0].information(2, 2), 9.0);
  EXPECT_EQ(graph.prior_lines, (std::vector<int>{7}));
  EXPECT_EQ(graph.fixed_ids, (std::vector<int>{1}));
  EXPECT_EQ(graph.skipped_constraint_lines,
            (std::vector<std::pair<std::string, int>>{{"EDGE_SE2_XY", 2},
                                                     {"EDGE_FOO", 1}}));

  // The offset may follow its prior; an identity quaternion of either sign.
  const std::string path3 = WriteTemp(
      "priors3d.g2o", std::string(kSixGoodLines3d) +
                          "EDGE_SE3_PRIOR 1 7 1 2 3 0 0 0.6 0.8 " + kIdentity6 +
                          "\nPARAMS_SE3OFFSET 7 0 0 0 0 0 0 -1\n");
  PoseGraph3d graph3;
  ASSERT_TRUE(ReadPoseGraph3d(path3, &graph3, &error)) << error;
  ASSERT_EQ(graph3.priors.size(), 1u);
  EXPECT_EQ(graph3.priors[0].id, 1);
  EXPECT_EQ(graph3.priors[0].t_w.p, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(graph3.priors[0].t_w.q.z(), 0.6, 1e-15);
  EXPECT_EQ(graph3.priors[0].information,
            (Eigen::Matrix<double, 6, 6>::Identity()));
  EXPECT_TRUE(graph3.skipped_constraint_lines.empty());
}

TEST(PoseGraphReader, RoundTripPriorsAndFixThroughWriter) {
  MapOfPoses poses;
  poses[0] = Pose3d();
  poses[1].p = Eigen::Vector3d(1, 0, 0);
  VectorOfConstraints constraints(1);
  constraints[0].id_begin = 0;
  constraints[0].id_end = 1;
  constraints[0].t_be = poses[1];
  VectorOfPosePriors priors(2);
  priors[0].id = 1;
  priors[0].t_w.p = Eigen::Vector3d(0.1, 1.0 / 3.0, -2.0);
  priors[0].t_w.q = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  priors[0].information(1, 4) = priors[0].information(4, 1) = 0.25;
  priors[1].id = 0;
  const std::string path = ::testing::TempDir() + "/cbpgo_priors_rt.g2o";
  std::string error;
  ASSERT_TRUE(WriteG2o(path, poses, constraints, priors, {1, 0}, &error))
      << error;
  PoseGraph3d graph;
  ASSERT_TRUE(ReadPoseGraph3d(path, &graph, &error)) << error;
  EXPECT_EQ(graph.fixed_ids, (std::vector<int>{1, 0}));
  ASSERT_EQ(graph.priors.size(), 2u);
  for (int p = 0; p < 2; ++p) {
    EXPECT_EQ(graph.priors[p].id, priors[p].id);
    EXPECT_EQ(graph.priors[p].t_w.p, priors[p].t_w.p);
    EXPECT_LT((graph.priors[p].t_w.q.coeffs() - priors[p].t_w.q.coeffs())
                  .norm(),
              1e-15);
    EXPECT_EQ(graph.priors[p].information, priors[p].information);
  }

  MapOfPoses2d poses2;
  poses2[0] = Pose2d();
  poses2[1] = Pose2d{1, 0, 0};
  VectorOfConstraints2d constraints2(1);
  constraints2[0].id_begin = 0;
  constraints2[0].id_end = 1;
  VectorOfPosePriors2d priors2(1);
  priors2[0].id = 1;
  priors2[0].x = 0.1;
  priors2[0].yaw_radians = -3.0;
  priors2[0].information(0, 2) = priors2[0].information(2, 0) = 0.125;
  ASSERT_TRUE(WriteG2o(path, poses2, constraints2, priors2, {}, &error))
      << error;
  PoseGraph2d graph2;
  ASSERT_TRUE(ReadPoseGraph2d(path, &graph2, &error)) << error;
  EXPECT_TRUE(graph2.fixed_ids.empty());
  ASSERT_EQ(graph2.priors.size(), 1u);
  EXPECT_EQ(graph2.priors[0].x, 0.1);
  EXPECT_EQ(graph2.priors[0].yaw_radians, -3.0);
  EXPECT_EQ(graph2.priors[0].information, priors2[0].information);
}

// Damaged copies of a valid file are read or rejected with FILE:LINE or
// FILE: — never a crash, a hang or a partial graph.
TEST(PoseGraphReader, SurvivesRandomlyDamagedFiles) {
  const std::string good = std::string(kSixGoodLines3d) +
                           "EDGE_SE3:QUAT 2 1 1 0 0 0 0 0 1 " + kIdentity6 +
                           "\nFIX 0\n";
  std::mt19937_64 rng(99);
  const std::string alphabet = " \t\r\n#-+.e0123456789nainfEDGX_:";
  int accepted = 0;
  // Damaged tags give one unknown-tag warning per file: keep the log short.
  const int saved_minloglevel = FLAGS_minloglevel;
  FLAGS_minloglevel = google::GLOG_ERROR;
  for (int trial = 0; trial < 400; ++trial) {
    std::string damaged = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % damaged.size();
      switch (rng() % 3) {
        case 0:
          damaged[at] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          damaged.erase(at, 1 + rng() % 8);
          break;
        default:
          damaged.insert(at, 1, alphabet[rng() % alphabet.size()]);
      }
      if (damaged.empty()) damaged = "#";
    }
    const std::string path = WriteTemp("damaged.g2o", damaged);
    PoseGraphFile file;
    std::string error;
    if (ReadPoseGraphFile(path, &file, &error)) {
      ++accepted;
      EXPECT_GT(file.dimension, 0);
    } else {
      EXPECT_EQ(error.rfind(path + ":", 0), 0u) << error;
      EXPECT_EQ(file.dimension, 0);
      EXPECT_TRUE(file.graph3d.constraints.empty());
      EXPECT_TRUE(file.graph3d.poses.empty());
    }
  }
  FLAGS_minloglevel = saved_minloglevel;
  // Some edits (inside comments, digits for digits) keep the file valid.
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, 400);
}

TEST(PoseGraphReader, FileWithoutVerticesAndWithoutFinalNewline) {
  const std::string path = WriteTemp(
      "novertex.g2o",
      "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 2 0 1 0 0 1 0 0 1 0 1");
  PoseGraphFile file;
  std::string error;
  ASSERT_TRUE(ReadPoseGraphFile(path, &file, &error)) << error;
  EXPECT_EQ(file.dimension, 2);
  EXPECT_FALSE(file.graph2d.has_vertices);
  EXPECT_TRUE(file.graph2d.poses.empty());
  EXPECT_EQ(file.graph2d.constraints.size(), 2u);
  EXPECT_EQ(file.graph2d.constraints[1].id_begin, 2);
}

TEST(PoseGraphReader, EdgeEndpointsInFileOrder) {
  const std::string path =
      WriteTemp("endpoints.g2o",
                "EDGE_SE3:QUAT 4 2 0 0 0 0 0 0 1 " + std::string(kIdentity6) +
                    "\nEDGE3 2 4 0 0 0 0 0 0 " + kIdentity6 + "\n");
  PoseGraphFile file;
  std::string error;
  ASSERT_TRUE(ReadPoseGraphFile(path, &file, &error)) << error;
  EXPECT_EQ(EdgeEndpoints(file),
            (std::vector<std::pair<int, int>>{{4, 2}, {2, 4}}));
  EXPECT_TRUE(EdgeEndpoints(PoseGraphFile()).empty());
}

TEST(PoseGraphReader, DimensionMismatchOfTypedReaders) {
  const std::string path2d = WriteTemp("dim2.g2o", kSixGoodLines2d);
  const std::string path3d = WriteTemp("dim3.g2o", kSixGoodLines3d);
  PoseGraph2d graph2d;
  PoseGraph3d graph3d;
  std::string error;
  EXPECT_FALSE(ReadPoseGraph2d(path3d, &graph2d, &error));
  EXPECT_THAT(error, HasSubstr(path3d + ": is a 3D"));
  EXPECT_FALSE(ReadPoseGraph3d(path2d, &graph3d, &error));
  EXPECT_THAT(error, HasSubstr(path2d + ": is a 2D"));
  EXPECT_TRUE(ReadPoseGraph2d(path2d, &graph2d, &error)) << error;
  EXPECT_TRUE(ReadPoseGraph3d(path3d, &graph3d, &error)) << error;
}

// ---------------------------------------------------------------------------
// Round trips with the writer: every double comes back bit for bit.

TEST(PoseGraphReader, RoundTrip2dThroughWriter) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uniform(-1e3, 1e3);
  MapOfPoses2d poses;
  VectorOfConstraints2d constraints;
  for (int i = 0; i < 20; ++i) {
    poses[3 * i + 1] = {uniform(rng), uniform(rng) * 1e-9, uniform(rng)};
  }
  for (int k = 0; k < 30; ++k) {
    Constraint2d c;
    c.id_begin = 3 * (k % 20) + 1;
    c.id_end = 3 * ((k * 7 + 1) % 20) + 1;
    if (c.id_begin == c.id_end) continue;
    c.x = uniform(rng);
    c.y = uniform(rng);
    c.yaw_radians = uniform(rng) / 1e3;
    const Eigen::Matrix3d a = Eigen::Matrix3d::Random();
    const Eigen::Matrix3d spd = a * a.transpose() + Eigen::Matrix3d::Identity();
    c.information = 0.5 * (spd + spd.transpose());  // exactly symmetric
    constraints.push_back(c);
  }
  const std::string path = ::testing::TempDir() + "/cbpgo_roundtrip2d.g2o";
  std::string error;
  ASSERT_TRUE(WriteG2o(path, poses, constraints, &error)) << error;
  PoseGraph2d graph;
  ASSERT_TRUE(ReadPoseGraph2d(path, &graph, &error)) << error;
  ASSERT_EQ(graph.poses.size(), poses.size());
  for (const auto& [id, pose] : poses) {
    EXPECT_EQ(graph.poses.at(id).x, pose.x);
    EXPECT_EQ(graph.poses.at(id).y, pose.y);
    EXPECT_EQ(graph.poses.at(id).yaw_radians, pose.yaw_radians);
  }
  ASSERT_EQ(graph.constraints.size(), constraints.size());
  for (size_t k = 0; k < constraints.size(); ++k) {
    EXPECT_EQ(graph.constraints[k].id_begin, constraints[k].id_begin);
    EXPECT_EQ(graph.constraints[k].id_end, constraints[k].id_end);
    EXPECT_EQ(graph.constraints[k].x, constraints[k].x);
    EXPECT_EQ(graph.constraints[k].y, constraints[k].y);
    EXPECT_EQ(graph.constraints[k].yaw_radians, constraints[k].yaw_radians);
    EXPECT_EQ(graph.constraints[k].information, constraints[k].information);
    EXPECT_EQ(graph.constraint_lines[k],
              static_cast<int>(poses.size() + k + 1));
  }
}

TEST(PoseGraphReader, RoundTrip3dThroughWriter) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  MapOfPoses poses;
  VectorOfConstraints constraints;
  for (int i = 0; i < 10; ++i) {
    poses[i].p =
        1e5 * Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
    poses[i].q = Eigen::Quaterniond(uniform(rng), uniform(rng), uniform(rng),
                                    uniform(rng))
                     .normalized();
  }
  for (int k = 0; k < 15; ++k) {
    Constraint3d c;
    c.id_begin = (k + 1) % 10;
    c.id_end = k % 10;
    c.t_be = poses[k % 10];
    const Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Random();
    const Eigen::Matrix<double, 6, 6> spd =
        a * a.transpose() + Eigen::Matrix<double, 6, 6>::Identity();
    c.information = 0.5 * (spd + spd.transpose());
    constraints.push_back(c);
  }
  const std::string path = ::testing::TempDir() + "/cbpgo_roundtrip3d.g2o";
  std::string error;
  ASSERT_TRUE(WriteG2o(path, poses, constraints, &error)) << error;
  PoseGraph3d graph;
  ASSERT_TRUE(ReadPoseGraph3d(path, &graph, &error)) << error;
  ASSERT_EQ(graph.poses.size(), poses.size());
  for (const auto& [id, pose] : poses) {
    EXPECT_EQ(graph.poses.at(id).p, pose.p);
    // Re-normalization may move the last bit.
    EXPECT_LT((graph.poses.at(id).q.coeffs() - pose.q.coeffs()).norm(), 1e-15);
  }
  ASSERT_EQ(graph.constraints.size(), constraints.size());
  for (size_t k = 0; k < constraints.size(); ++k) {
    EXPECT_EQ(graph.constraints[k].id_begin, constraints[k].id_begin);
    EXPECT_EQ(graph.constraints[k].t_be.p, constraints[k].t_be.p);
    EXPECT_LT(
        (graph.constraints[k].t_be.q.coeffs() - constraints[k].t_be.q.coeffs())
            .norm(),
        1e-15);
    EXPECT_EQ(graph.constraints[k].information, constraints[k].information);
  }
}

// ---------------------------------------------------------------------------
// The Ceres poses format.

TEST(ReadPoses, RoundTripThroughWritePoses) {
  MapOfPoses2d poses2d;
  poses2d[3] = {0.1 + 0.2, -1e300, M_PI};
  poses2d[1] = {1e-310, 0.0, -0.5};
  MapOfPoses poses3d;
  poses3d[9].p = Eigen::Vector3d(1.0 / 3.0, 2e8, -7);
  poses3d[9].q = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  poses3d[0] = Pose3d();
  const std::string path2d = ::testing::TempDir() + "/cbpgo_poses2d.txt";
  const std::string path3d = ::testing::TempDir() + "/cbpgo_poses3d.txt";
  std::string error;
  ASSERT_TRUE(WritePoses(path2d, poses2d, &error)) << error;
  ASSERT_TRUE(WritePoses(path3d, poses3d, &error)) << error;
  MapOfPoses2d read2d;
  MapOfPoses read3d;
  ASSERT_TRUE(ReadPoses(path2d, &read2d, &error)) << error;
  ASSERT_TRUE(ReadPoses(path3d, &read3d, &error)) << error;
  ASSERT_EQ(read2d.size(), 2u);
  for (const auto& [id, pose] : poses2d) {
    EXPECT_EQ(read2d.at(id).x, pose.x);
    EXPECT_EQ(read2d.at(id).y, pose.y);
    EXPECT_EQ(read2d.at(id).yaw_radians, pose.yaw_radians);
  }
  ASSERT_EQ(read3d.size(), 2u);
  for (const auto& [id, pose] : poses3d) {
    EXPECT_EQ(read3d.at(id).p, pose.p);
    EXPECT_EQ(read3d.at(id).q.coeffs(), pose.q.coeffs());
  }
  // A 3D file is not a 2D one.
  EXPECT_FALSE(ReadPoses(path3d, &read2d, &error));
  EXPECT_THAT(error, HasSubstr(path3d + ":1: a 2D pose needs 4 fields"));
  EXPECT_TRUE(read2d.empty());
}

TEST(ReadPoses, BadInputNamesFileAndLine) {
  const std::string good = "# poses\n0 0 0 0\n\n1 1 0 0\n2 2 0 0\n3 3 0 0\n";
  struct Case {
    std::string line;
    std::string message;
  };
  for (const Case& c : std::vector<Case>{
           {"4 1 2",
            ":7: a 2D pose needs 4 fields (id x y yaw_radians), found 3"},
           {"4 1 2 3 4", ":7: a 2D pose needs 4 fields"},
           {"4 1 2 x3", ":7: 'x3' is not a number"},
           {"4 1 inf 0", ":7: 'inf' is not finite"},
           {"-4 1 2 0", ":7: vertex id -4 is out of range"},
           {"2 1 2 0",
            ":7: duplicate vertex id 2 (first defined at line 5)"}}) {
    SCOPED_TRACE(c.line);
    const std::string path = WriteTemp("bad_poses.txt", good + c.line + "\n");
    MapOfPoses2d poses;
    std::string error;
    EXPECT_FALSE(ReadPoses(path, &poses, &error));
    EXPECT_THAT(error, HasSubstr(path + c.message));
    EXPECT_TRUE(poses.empty());
  }
  const std::string empty = WriteTemp("no_poses.txt", "# nothing\n");
  MapOfPoses poses;
  std::string error;
  EXPECT_FALSE(ReadPoses(empty, &poses, &error));
  EXPECT_THAT(error, HasSubstr(empty + ": no poses"));
  const std::string zero_q = WriteTemp("zero_q.txt", "0 0 0 0 0 0 0 0\n");
  EXPECT_FALSE(ReadPoses(zero_q, &poses, &error));
  EXPECT_THAT(error, HasSubstr(zero_q + ":1: quaternion cannot be normalized"));
}

// ---------------------------------------------------------------------------
// Bad input: one test per kind; the message names file and line.

TEST(PoseGraphReaderError, TooFewFields) {
  EXPECT_THAT(
      BadLine7("few", "EDGE_SE2 1 2 1 0 0 1 0 0 1 0"),
      HasSubstr(":7: EDGE_SE2 needs 11 fields after the tag, found 10"));
}

TEST(PoseGraphReaderError, TooManyFields) {
  EXPECT_THAT(BadLine7("many", "VERTEX_SE2 3 0 0 0 0"),
              HasSubstr(":7: VERTEX_SE2 needs 4 fields"));
}

TEST(PoseGraphReaderError, TooFewFields3d) {
  EXPECT_THAT(BadLine7In3d("few3d", "VERTEX_SE3:QUAT 3 0 0 0 0 0 0"),
              HasSubstr(":7: VERTEX_SE3:QUAT needs 8 fields"));
}

TEST(PoseGraphReaderError, NotANumber) {
  EXPECT_THAT(BadLine7("nan_token", "EDGE_SE2 1 2 1.0abc 0 0 1 0 0 1 0 1"),
              HasSubstr(":7: '1.0abc' is not a number"));
}

TEST(PoseGraphReaderError, NulByteInsideANumber) {
  EXPECT_THAT(BadLine7("nul", std::string("VERTEX_SE2 3 1\0x 0 0", 20)),
              HasSubstr(":7: '1"));
  EXPECT_THAT(BadLine7("nul_id", std::string("VERTEX_SE2 3\0 1 0 0", 19)),
              HasSubstr(":7: '3"));
}

TEST(PoseGraphReaderError, IdNotAnInteger) {
  EXPECT_THAT(BadLine7("id_float", "EDGE_SE2 1 2.0 1 0 0 1 0 0 1 0 1"),
              HasSubstr(":7: '2.0' is not an integer vertex id"));
}

TEST(PoseGraphReaderError, NegativeId) {
  EXPECT_THAT(BadLine7("id_negative", "VERTEX_SE2 -3 0 0 0"),
              HasSubstr(":7: vertex id -3 is out of range"));
}

TEST(PoseGraphReaderError, NaN) {
  EXPECT_THAT(BadLine7("nan", "EDGE_SE2 1 2 1 nan 0 1 0 0 1 0 1"),
              HasSubstr(":7: 'nan' is not finite"));
}

TEST(PoseGraphReaderError, Inf) {
  EXPECT_THAT(BadLine7("inf", "EDGE_SE2 1 2 1 0 0 1 0 0 1 0 -inf"),
              HasSubstr(":7: '-inf' is not finite"));
  EXPECT_THAT(BadLine7("overflow", "VERTEX_SE2 3 1e999 0 0"),
              HasSubstr(":7: '1e999' is not finite"));
}

TEST(PoseGraphReaderError, QuaternionCannotBeNormalized) {
  EXPECT_THAT(BadLine7In3d("quat", "VERTEX_SE3:QUAT 3 0 0 0 0 0 1e-7 0"),
              HasSubstr(":7: quaternion cannot be normalized"));
}

TEST(PoseGraphReaderError, InformationNotPositiveDefinite) {
  // Indefinite: [[1, 2], [2, 1]] block.
  EXPECT_THAT(BadLine7("indefinite", "EDGE_SE2 1 2 1 0 0 1 2 0 1 0 1"),
              HasSubstr(":7: information matrix is not positive definite"));
  // Singular (zero rotation information).
  EXPECT_THAT(BadLine7("singular", "EDGE_SE2 1 2 1 0 0 1 0 0 1 0 0"),
              HasSubstr(":7: information matrix is not positive definite"));
  std::string zero6 = "0";
  for (int k = 1; k < 21; ++k) zero6 += " 0";
  EXPECT_THAT(
      BadLine7In3d("singular3d", "EDGE_SE3:QUAT 1 2 0 0 0 0 0 0 1 " + zero6),
      HasSubstr(":7: information matrix is not positive definite"));
}

TEST(PoseGraphReaderError, EdgeToUndefinedVertex) {
  EXPECT_THAT(BadLine7("undefined", "EDGE_SE2 2 9 1 0 0 1 0 0 1 0 1"),
              HasSubstr(":7: edge 2 -> 9: vertex 9 has no VERTEX line"));
}

TEST(PoseGraphReaderError, DuplicateVertexId) {
  EXPECT_THAT(BadLine7("duplicate", "VERTEX_SE2 1 5 5 0"),
              HasSubstr(":7: duplicate vertex id 1 (first defined at line 3)"));
}

TEST(PoseGraphReaderError, SelfLoop) {
  EXPECT_THAT(BadLine7("selfloop", "EDGE_SE2 2 2 1 0 0 1 0 0 1 0 1"),
              HasSubstr(":7: self-loop edge 2 -> 2"));
}

TEST(PoseGraphReaderError, NoEdges) {
  const std::string error =
      ReadError("noedges", "# only vertices\nVERTEX_SE2 0 0 0 0\n");
  EXPECT_THAT(error, HasSubstr("noedges: no edges"));
  EXPECT_THAT(ReadError("empty", ""), HasSubstr("empty: no edges"));
}

TEST(PoseGraphReaderError, Mixed2dAnd3d) {
  EXPECT_THAT(BadLine7("mixed", "VERTEX_SE3:QUAT 3 0 0 0 0 0 0 1"),
              HasSubstr(":7: 3D record VERTEX_SE3:QUAT in a 2D file (2D since "
                        "line 2)"));
}

TEST(PoseGraphReaderError, FixOfUnknownVertex) {
  EXPECT_THAT(BadLine7("fix", "FIX 0 42"),
              HasSubstr(":7: FIX of unknown vertex 42"));
}

TEST(PoseGraphReaderError, PriorOnUnknownVertex) {
  EXPECT_THAT(BadLine7("prior_unknown", "EDGE_SE2_PRIOR 9 0 0 0 1 0 0 1 0 1"),
              HasSubstr(":7: prior on unknown vertex 9 (no VERTEX line)"));
  EXPECT_THAT(
      ReadError("prior_unknown_noverts",
                "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n"
                "EDGE_SE2_PRIOR 5 0 0 0 1 0 0 1 0 1\n"),
      HasSubstr(":2: prior on unknown vertex 5 (on no edge)"));
}

TEST(PoseGraphReaderError, PriorWithBadInformationOrFields) {
  EXPECT_THAT(BadLine7("prior_info", "EDGE_SE2_PRIOR 1 0 0 0 1 0 0 1 0 -1"),
              HasSubstr(":7: information matrix is not positive definite"));
  EXPECT_THAT(BadLine7("prior_fields", "EDGE_SE2_PRIOR 1 0 0 0 1 0 0 1 0"),
              HasSubstr(":7: EDGE_SE2_PRIOR needs 10 fields"));
}

TEST(PoseGraphReaderError, Se3PriorOffsetUnknownOrNotIdentity) {
  const std::string prior =
      std::string("EDGE_SE3_PRIOR 1 3 1 2 3 0 0 0 1 ") + kIdentity6;
  EXPECT_THAT(BadLine7In3d("prior_no_offset", prior),
              HasSubstr(":7: EDGE_SE3_PRIOR refers to offset 3, which no "
                        "PARAMS_SE3OFFSET line defines"));
  EXPECT_THAT(
      BadLine7In3d("prior_offset_t",
                   "PARAMS_SE3OFFSET 3 0 0.1 0 0 0 0 1\n" + prior),
      HasSubstr(":8: EDGE_SE3_PRIOR with the non-identity offset 3 "
                "(PARAMS_SE3OFFSET at line 7): only the identity offset is "
                "supported"));
  EXPECT_THAT(
      BadLine7In3d("prior_offset_q",
                   prior + "\nPARAMS_SE3OFFSET 3 0 0 0 0 0 0.1 1"),
      HasSubstr(":7: EDGE_SE3_PRIOR with the non-identity offset 3"));
  EXPECT_THAT(BadLine7In3d("offset_duplicate",
                           "PARAMS_SE3OFFSET 3 0 0 0 0 0 0 1\n"
                           "PARAMS_SE3OFFSET 3 0 0 0 0 0 0 1"),
              HasSubstr(":8: duplicate PARAMS_SE3OFFSET id 3"));
  EXPECT_THAT(BadLine7("prior3d_in_2d", prior),
              HasSubstr(":7: 3D record EDGE_SE3_PRIOR in a 2D file"));
}

TEST(PoseGraphReaderError, FixAndPriorsTogetherAreRead) {
  // Not an error: FIX and priors in one file (a prior on a fixed vertex is a
  // constant of f).
  const std::string path = WriteTemp(
      "fix_and_priors.g2o", std::string(kSixGoodLines2d) +
                                "FIX 0\nEDGE_SE2_PRIOR 0 0 0 0 1 0 0 1 0 1\n"
                                "EDGE_SE2_PRIOR 2 0 0 0 1 0 0 1 0 1\n");
  PoseGraph2d graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph2d(path, &graph, &error)) << error;
  EXPECT_EQ(graph.fixed_ids, (std::vector<int>{0}));
  EXPECT_EQ(graph.priors.size(), 2u);
}

TEST(PoseGraphReaderError, MissingFile) {
  const std::string path = ::testing::TempDir() + "/cbpgo_no_such_file.g2o";
  PoseGraphFile file;
  std::string error;
  EXPECT_FALSE(ReadPoseGraphFile(path, &file, &error));
  EXPECT_THAT(error, HasSubstr(path + ": cannot open"));
  EXPECT_FALSE(ReadPoseGraphFile(::testing::TempDir(), &file, &error));
  EXPECT_THAT(error, HasSubstr("is a directory"));
}

// ---------------------------------------------------------------------------
// The datasets (REFERENCE.md).

struct DatasetCounts {
  const char* name;
  int dimension;
  int num_vertices;
  int num_edges;
  bool has_vertices;
};

class PoseGraphReaderDataset : public ::testing::TestWithParam<DatasetCounts> {
};

TEST_P(PoseGraphReaderDataset, CountsMatchReference) {
  const DatasetCounts& expected = GetParam();
  CBPGO_REQUIRE_DATASET(expected.name);
  PoseGraphFile file;
  std::string error;
  ASSERT_TRUE(
      ReadPoseGraphFile(testing::DatasetPath(expected.name), &file, &error))
      << error;
  ASSERT_EQ(file.dimension, expected.dimension);
  std::set<int> ids;
  int num_edges, num_poses;
  bool has_vertices;
  if (file.dimension == 2) {
    for (const auto& c : file.graph2d.constraints) {
      ids.insert(c.id_begin);
      ids.insert(c.id_end);
    }
    num_edges = file.graph2d.constraints.size();
    num_poses = file.graph2d.poses.size();
    has_vertices = file.graph2d.has_vertices;
    EXPECT_EQ(static_cast<int>(file.graph2d.constraint_lines.size()),
              num_edges);
  } else {
    for (const auto& c : file.graph3d.constraints) {
      ids.insert(c.id_begin);
      ids.insert(c.id_end);
      EXPECT_NEAR(c.t_be.q.norm(), 1.0, 1e-15);
    }
    num_edges = file.graph3d.constraints.size();
    num_poses = file.graph3d.poses.size();
    has_vertices = file.graph3d.has_vertices;
  }
  EXPECT_EQ(has_vertices, expected.has_vertices);
  EXPECT_EQ(num_edges, expected.num_edges);
  EXPECT_EQ(static_cast<int>(ids.size()), expected.num_vertices);
  if (has_vertices) {
    EXPECT_EQ(num_poses, expected.num_vertices);
  }
}

INSTANTIATE_TEST_SUITE_P(
    All, PoseGraphReaderDataset,
    ::testing::Values(DatasetCounts{"MIT.g2o", 2, 808, 827, true},
                      DatasetCounts{"intel.g2o", 2, 1728, 2512, true},
                      DatasetCounts{"kitti_00.g2o", 2, 4541, 4677, false},
                      DatasetCounts{"manhattan.g2o", 2, 3500, 5453, false},
                      DatasetCounts{"city10000.g2o", 2, 10000, 20687, true},
                      DatasetCounts{"tinyGrid3D.g2o", 3, 9, 11, true},
                      DatasetCounts{"smallGrid3D.g2o", 3, 125, 297, true},
                      DatasetCounts{"sphere2500.g2o", 3, 2500, 4949, true},
                      DatasetCounts{"torus3D.g2o", 3, 5000, 9048, true}),
    [](const ::testing::TestParamInfo<DatasetCounts>& info) {
      std::string name = info.param.name;
      name = name.substr(0, name.find('.'));
      return name;
    });

TEST(PoseGraphReaderDataset, Kitti00ReversedLoopClosures) {
  CBPGO_REQUIRE_DATASET("kitti_00.g2o");
  PoseGraph2d graph;
  std::string error;
  ASSERT_TRUE(
      ReadPoseGraph2d(testing::DatasetPath("kitti_00.g2o"), &graph, &error))
      << error;
  int reversed = 0;
  for (const auto& c : graph.constraints) reversed += c.id_begin > c.id_end;
  EXPECT_EQ(reversed, 137);
}

// The in-memory entry points accept exactly what the file readers accept,
// with the given name in messages.
TEST(PoseGraphReaderFromString, SameResultAsTheFileReader) {
  const std::string contents = std::string(kSixGoodLines3d) +
                               "EDGE_SE3:QUAT 1 2 1 0 0 0 0 0 2 " + kIdentity6 +
                               "\n";
  PoseGraphFile from_file, from_string;
  std::string error;
  ASSERT_TRUE(
      ReadPoseGraphFile(WriteTemp("same.g2o", contents), &from_file, &error))
      << error;
  ASSERT_TRUE(ReadPoseGraphFromString(contents, "memory", &from_string, &error))
      << error;
  ASSERT_EQ(from_string.dimension, 3);
  ASSERT_EQ(from_string.graph3d.constraints.size(),
            from_file.graph3d.constraints.size());
  EXPECT_EQ(from_string.graph3d.constraint_lines,
            from_file.graph3d.constraint_lines);
  EXPECT_EQ(from_string.graph3d.poses.size(), 3u);
  EXPECT_FALSE(ReadPoseGraphFromString(contents + "EDGE_SE3:QUAT 0 1\n",
                                       "memory", &from_string, &error));
  EXPECT_EQ(error.rfind("memory:8: ", 0), 0u) << error;
  EXPECT_EQ(from_string.dimension, 0);

  MapOfPoses2d poses;
  ASSERT_TRUE(ReadPosesFromString("3 1 2 0.5\n", "p", &poses, &error)) << error;
  EXPECT_EQ(poses.at(3).y, 2.0);
  EXPECT_FALSE(ReadPosesFromString("3 1 2\n", "p", &poses, &error));
  EXPECT_EQ(error.rfind("p:1: ", 0), 0u) << error;
  EXPECT_TRUE(poses.empty());
}

// Fuzzer finding (fuzz/pose_graph_fuzzer, fuzz/poses_fuzzer): a quaternion
// component of 1e308 is finite, but its square overflows, so the norm was inf
// and "normalizing" gave a NaN quaternion that the reader accepted. Huge
// components now normalize correctly.
TEST(PoseGraphReaderFuzzRegression, HugeQuaternionComponentsNormalize) {
  PoseGraphFile file;
  std::string error;
  ASSERT_TRUE(ReadPoseGraphFromString(
      "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n"
      "VERTEX_SE3:QUAT 1 1 0 0 0.391e308 -0.18 -0.89 0.04\n"
      "EDGE_SE3:QUAT 0 1 1 0 0 1e308 1e308 -1e308 1e308 " +
          std::string(kIdentity6) + "\n",
      "huge", &file, &error))
      << error;
  const Eigen::Quaterniond& q = file.graph3d.poses.at(1).q;
  EXPECT_TRUE(q.coeffs().allFinite());
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  EXPECT_NEAR(q.x(), 1.0, 1e-15);  // the other components vanish beside 1e307
  const Eigen::Quaterniond& z = file.graph3d.constraints[0].t_be.q;
  EXPECT_NEAR(z.norm(), 1.0, 1e-15);
  EXPECT_NEAR(z.w(), 0.5, 1e-15);
  EXPECT_NEAR(z.z(), -0.5, 1e-15);

  MapOfPoses poses;
  ASSERT_TRUE(
      ReadPosesFromString("0 0 0 0 0 0 01e308 0\n", "poses", &poses, &error))
      << error;
  EXPECT_NEAR(poses.at(0).q.z(), 1.0, 1e-15);
  EXPECT_NEAR(poses.at(0).q.norm(), 1.0, 1e-15);
  // Still rejected: a quaternion that is (nearly) zero.
  EXPECT_FALSE(
      ReadPosesFromString("0 0 0 0 1e-300 0 0 0\n", "poses", &poses, &error));
  EXPECT_THAT(error, HasSubstr("poses:1: quaternion cannot be normalized"));
}

}  // namespace
}  // namespace cbpgo
