#include "cbpgo/io/pose_graph_writer.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "cbpgo/io/pose_graph_reader.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

using ::testing::HasSubstr;

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/cbpgo_writer_" + name;
}

std::string ReadAll(const std::string& path) {
  std::ifstream stream(path);
  std::stringstream buffer;
  buffer << stream.rdbuf();
  return buffer.str();
}

TEST(PoseGraphWriter, WritesCeresPoses3dWithFullPrecision) {
  MapOfPoses poses;
  poses[7].p = Eigen::Vector3d(0.1 + 0.2, -1e300, 3);
  poses[7].q = Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5);  // w x y z
  poses[2] = Pose3d();
  const std::string path = TempPath("poses3d.txt");
  std::string error;
  ASSERT_TRUE(WritePoses(path, poses, &error)) << error;
  EXPECT_EQ(ReadAll(path),
            "2 0 0 0 0 0 0 1\n"
            "7 0.30000000000000004 -1.0000000000000001e+300 3 -0.5 0.5 -0.5 "
            "0.5\n");
  // %.17g round-trips every double exactly.
  const std::string text = ReadAll(path);
  const std::string second_line = text.substr(text.find('\n') + 1);
  EXPECT_EQ(std::strtod(second_line.c_str() + 2, nullptr), 0.1 + 0.2);
}

TEST(PoseGraphWriter, WritesCeresPoses2d) {
  MapOfPoses2d poses;
  poses[1] = {1.5, -2.0, M_PI};
  const std::string path = TempPath("poses2d.txt");
  std::string error;
  ASSERT_TRUE(WritePoses(path, poses, &error)) << error;
  EXPECT_EQ(ReadAll(path), "1 1.5 -2 3.1415926535897931\n");
}

TEST(PoseGraphWriter, WritesG2oUpperTriangleRowMajor) {
  MapOfPoses2d poses;
  poses[0] = Pose2d();
  VectorOfConstraints2d constraints(1);
  constraints[0].id_begin = 1;
  constraints[0].id_end = 0;
  constraints[0].x = 2;
  constraints[0].information << 10, 1, 2, 1, 20, 3, 2, 3, 30;
  const std::string path = TempPath("graph2d.g2o");
  std::string error;
  ASSERT_TRUE(WriteG2o(path, poses, constraints, &error)) << error;
  EXPECT_EQ(ReadAll(path),
            "VERTEX_SE2 0 0 0 0\n"
            "EDGE_SE2 1 0 2 0 0 10 1 2 20 3 30\n");

  MapOfPoses poses3d;
  VectorOfConstraints constraints3d(1);
  constraints3d[0].id_begin = 4;
  constraints3d[0].id_end = 5;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      constraints3d[0].information(r, c) = r <= c ? 10 * r + c : -1;
    }
  }
  const std::string path3d = TempPath("graph3d.g2o");
  ASSERT_TRUE(WriteG2o(path3d, poses3d, constraints3d, &error)) << error;
  EXPECT_EQ(ReadAll(path3d),
            "EDGE_SE3:QUAT 4 5 0 0 0 0 0 0 1 0 1 2 3 4 5 11 12 13 14 15 22 23 "
            "24 25 33 34 35 44 45 55\n");
}

TEST(PoseGraphWriter, RefusesNonFiniteValuesAndLeavesTheFile) {
  const std::string path = TempPath("refused.g2o");
  std::string error;
  {
    std::ofstream previous(path);
    previous << "previous contents\n";
  }
  MapOfPoses2d poses;
  poses[3].y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(WritePoses(path, poses, &error));
  EXPECT_THAT(error, HasSubstr(path + ": refusing to write pose 3"));
  EXPECT_FALSE(WriteG2o(path, poses, {}, &error));
  EXPECT_THAT(error, HasSubstr("pose 3"));

  MapOfPoses poses3d;
  poses3d[0] = Pose3d();
  VectorOfConstraints constraints(2);
  constraints[0].id_end = 1;
  constraints[1].id_begin = 1;
  constraints[1].id_end = 0;
  constraints[1].information(5, 5) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(WriteG2o(path, poses3d, constraints, &error));
  EXPECT_THAT(error,
              HasSubstr(path + ": refusing to write constraint 1 (1 -> 0)"));
  poses3d[0].q.w() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(WritePoses(path, poses3d, &error));
  EXPECT_THAT(error, HasSubstr("pose 0"));
  EXPECT_EQ(ReadAll(path), "previous contents\n");
}

// TUM: "timestamp tx ty tz qx qy qz qw" with the id as timestamp. Read back
// with the 3D poses reader (the same column layout).
TEST(PoseGraphWriter, WritesTum3dAsCeresColumns) {
  MapOfPoses poses;
  poses[9].p = Eigen::Vector3d(1e6, -2.5, 0.125);
  poses[9].q = Eigen::Quaterniond(
      Eigen::AngleAxisd(M_PI - 1e-9, Eigen::Vector3d(1, 2, 3).normalized()));
  poses[4] = Pose3d();
  const std::string path = TempPath("trajectory3d.tum");
  std::string error;
  ASSERT_TRUE(WriteTum(path, poses, &error)) << error;
  const std::string text = ReadAll(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), "4 0 0 0 0 0 0 1");
  MapOfPoses read;
  ASSERT_TRUE(ReadPoses(path, &read, &error)) << error;
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[9].p, poses[9].p);
  EXPECT_NEAR(read[9].q.angularDistance(poses[9].q), 0.0, 1e-15);
}

TEST(PoseGraphWriter, WritesTum2dInThePlaneWithYawQuaternion) {
  MapOfPoses2d poses;
  const double yaws[] = {0.0, 1e-8, -M_PI / 2, M_PI, -M_PI + 1e-9, 2.5};
  for (int k = 0; k < 6; ++k) poses[10 * k] = {1.0 * k, -2.0 * k, yaws[k]};
  const std::string path = TempPath("trajectory2d.tum");
  std::string error;
  ASSERT_TRUE(WriteTum(path, poses, &error)) << error;
  MapOfPoses read;
  ASSERT_TRUE(ReadPoses(path, &read, &error)) << error;
  ASSERT_EQ(read.size(), poses.size());
  for (const auto& [id, pose] : poses) {
    ASSERT_EQ(read.count(id), 1u) << id;
    const Pose3d& lifted = read[id];
    EXPECT_EQ(lifted.p, Eigen::Vector3d(pose.x, pose.y, 0.0)) << id;
    // The rotation about z by yaw: x axis -> (cos yaw, sin yaw, 0), z fixed.
    const Eigen::Matrix3d expected =
        Eigen::AngleAxisd(pose.yaw_radians, Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    EXPECT_LT((lifted.q.toRotationMatrix() - expected).norm(), 1e-15) << id;
  }
}

TEST(PoseGraphWriter, RefusesNonFiniteTumPoses) {
  const std::string path = TempPath("refused.tum");
  {
    std::ofstream previous(path);
    previous << "previous contents\n";
  }
  std::string error;
  MapOfPoses2d poses;
  poses[0] = Pose2d();
  poses[5].yaw_radians = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(WriteTum(path, poses, &error));
  EXPECT_THAT(error, HasSubstr(path + ": refusing to write pose 5"));
  MapOfPoses poses3d;
  poses3d[2].p.z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(WriteTum(path, poses3d, &error));
  EXPECT_THAT(error, HasSubstr("pose 2"));
  EXPECT_EQ(ReadAll(path), "previous contents\n");
}

TEST(PoseGraphWriter, WritesCovariancesRowByRow) {
  MapOfCovariances2d covariances;
  covariances[5] << 1, 2, 3, 2, 4, 5, 3, 5, 0.1;
  covariances[1].setZero();
  const std::string path = TempPath("covariances2d.txt");
  std::string error;
  ASSERT_TRUE(WriteCovariances(path, covariances, &error)) << error;
  EXPECT_EQ(ReadAll(path),
            "1 0 0 0 0 0 0 0 0 0\n"
            "5 1 2 3 2 4 5 3 5 0.10000000000000001\n");
  MapOfCovariances covariances3d;
  covariances3d[0].setIdentity();
  covariances3d[0](5, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(WriteCovariances(path, covariances3d, &error));
  EXPECT_THAT(error, HasSubstr("covariance of pose 0"));
  EXPECT_EQ(ReadAll(path).substr(0, 2), "1 ");  // the previous file
}

TEST(PoseGraphWriter, ReportsUnwritablePath) {
  const std::string path = TempPath("no_such_directory/poses.txt");
  std::string error;
  EXPECT_FALSE(WritePoses(path, MapOfPoses2d{{0, Pose2d()}}, &error));
  EXPECT_THAT(error, HasSubstr(path));
}

}  // namespace
}  // namespace cbpgo
