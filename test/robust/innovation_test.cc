#include "cbpgo/robust/innovation.h"

#include <random>

#include "gtest/gtest.h"

namespace cbpgo {
namespace {

// Two measurements of one relative pose: z1 = Z with covariance S1, z2 =
// Z Exp(delta) with covariance S2. To first order in delta their fusion is
// Z Exp(S1 (S1 + S2)^-1 delta) with covariance (S1^-1 + S2^-1)^-1, and z1's
// leave-one-out chi2 at the fusion is its innovation chi2 against z2.
template <typename Group>
struct TwoMeasurements {
  using Matrix = decltype(Group().Adjoint());
  using Tangent = decltype(Group().Log());
  Group z1, z2, joint;
  Matrix s1, s2, joint_covariance;

  TwoMeasurements(const Matrix& s1_in, const Matrix& s2_in,
                  std::mt19937* random)
      : s1(s1_in), s2(s2_in) {
    std::normal_distribution<double> normal;
    Tangent pose, delta;
    for (int i = 0; i < pose.size(); ++i) pose(i) = normal(*random);
    // Small, so that the first-order fusion above is exact to ~1e-8.
    for (int i = 0; i < delta.size(); ++i) delta(i) = 1e-6 * normal(*random);
    z1 = Group::Exp(pose);
    z2 = z1 * Group::Exp(delta);
    joint = z1 * Group::Exp((s1 * (s1 + s2).inverse() * delta).eval());
    joint_covariance = (s1.inverse() + s2.inverse()).inverse();
  }
};

template <typename Matrix>
Matrix RandomCovariance(double scale, std::mt19937* random) {
  std::normal_distribution<double> normal;
  Matrix a;
  for (int i = 0; i < a.size(); ++i) a(i) = normal(*random);
  return scale * (a * a.transpose() + 0.1 * Matrix::Identity());
}

template <typename Group>
void ExpectLeaveOneOutIsInnovation(double s2_scale) {
  using Matrix = decltype(Group().Adjoint());
  std::mt19937 random(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Matrix s1 = RandomCovariance<Matrix>(1e-12, &random);
    const Matrix s2 = RandomCovariance<Matrix>(1e-12 * s2_scale, &random);
    const TwoMeasurements<Group> m(s1, s2, &random);
    const double innovation = InnovationChiSquare(m.z1, m.s1, m.z2, m.s2);
    const double loo =
        LeaveOneOutChiSquare(m.z1, m.s1, m.joint, m.joint_covariance);
    EXPECT_NEAR(loo, innovation, 1e-3 * innovation)
        << "trial " << trial << " S2 scale " << s2_scale;
  }
}

TEST(LeaveOneOutChiSquare, IsTheInnovationAgainstTheOthers) {
  ExpectLeaveOneOutIsInnovation<SE2<double>>(1.0);
  ExpectLeaveOneOutIsInnovation<SE3<double>>(1.0);
}

// The others say much less than the measurement (redundancy ~1e-4): Q =
// S1 - Sigma_joint is then a small difference of large numbers, which a
// direct inverse loses to round-off; the test must not.
TEST(LeaveOneOutChiSquare, KeepsItsPowerWhenTheOthersAreLoose) {
  ExpectLeaveOneOutIsInnovation<SE2<double>>(1e4);
  ExpectLeaveOneOutIsInnovation<SE3<double>>(1e4);
}

// Loose in one direction only (the rotation of a long odometry chain): the
// chi2 of the others' directions remains.
TEST(LeaveOneOutChiSquare, DropsOnlyTheDirectionTheMeasurementDetermines) {
  std::mt19937 random(3);
  using Matrix = Eigen::Matrix3d;
  for (int trial = 0; trial < 20; ++trial) {
    const Matrix s1 = RandomCovariance<Matrix>(1e-12, &random);
    Matrix s2 = RandomCovariance<Matrix>(1e-12, &random);
    s2(2, 2) += 1.0;
    const TwoMeasurements<SE2<double>> m(s1, s2, &random);
    const double innovation = InnovationChiSquare(m.z1, m.s1, m.z2, m.s2);
    const double loo =
        LeaveOneOutChiSquare(m.z1, m.s1, m.joint, m.joint_covariance);
    EXPECT_GT(innovation, 0.0);
    EXPECT_NEAR(loo, innovation, 1e-3 * innovation) << "trial " << trial;
  }
}

// Two siblings z1a, z1b of one value (a wrong group's shared measurement)
// and z2 (the rest of the graph) of the same relative pose: left out
// together, the siblings' chi2 is the innovation of their fusion against
// z2; each left out alone is held by the other and sees less.
template <typename Group>
void ExpectGroupLeaveOneOutIsTheGroupsInnovation() {
  using Matrix = decltype(Group().Adjoint());
  constexpr int kDim = Matrix::RowsAtCompileTime;
  std::mt19937 random(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Matrix s1a = RandomCovariance<Matrix>(1e-12, &random);
    const Matrix s1b = RandomCovariance<Matrix>(1e-12, &random);
    const Matrix s2 = RandomCovariance<Matrix>(1e-12, &random);
    const Matrix siblings = (s1a.inverse() + s1b.inverse()).inverse();
    const TwoMeasurements<Group> m(siblings, s2, &random);
    const double innovation = InnovationChiSquare(m.z1, siblings, m.z2, s2);
    const std::vector<MeasurementError<Group, Matrix>> errors = {
        {m.z1, s1a, m.joint}, {m.z1, s1b, m.joint}};
    Eigen::MatrixXd joint_covariance(2 * kDim, 2 * kDim);
    joint_covariance << m.joint_covariance, m.joint_covariance,
        m.joint_covariance, m.joint_covariance;
    const double group = GroupLeaveOneOutChiSquare(errors, joint_covariance);
    EXPECT_NEAR(group, innovation, 1e-3 * innovation) << "trial " << trial;
    const double alone =
        LeaveOneOutChiSquare(m.z1, s1a, m.joint, m.joint_covariance);
    EXPECT_LT(alone, 0.9 * group) << "trial " << trial;
    // A group of one is the single test.
    EXPECT_NEAR(GroupLeaveOneOutChiSquare(
                    std::vector<MeasurementError<Group, Matrix>>{
                        {m.z1, s1a, m.joint}},
                    Eigen::MatrixXd(m.joint_covariance)),
                alone, 1e-9 * alone);
  }
}

TEST(GroupLeaveOneOutChiSquare, IsTheGroupsInnovationAgainstTheOthers) {
  ExpectGroupLeaveOneOutIsTheGroupsInnovation<SE2<double>>();
  ExpectGroupLeaveOneOutIsTheGroupsInnovation<SE3<double>>();
}

// Nothing else measures the relative pose: nothing tests the measurement.
TEST(LeaveOneOutChiSquare, IsZeroForAMeasurementAlone) {
  std::mt19937 random(5);
  const Eigen::Matrix3d s1 = RandomCovariance<Eigen::Matrix3d>(1e-4, &random);
  const SE2<double> z = SE2<double>::Exp(Eigen::Vector3d(1.0, -2.0, 0.3));
  EXPECT_EQ(LeaveOneOutChiSquare(z, s1, z, s1), 0.0);
}

// e^T Q^+ e over the redundancies above the floor, from a known
// eigendecomposition of the whitened Q: the Cholesky path (every redundancy
// above the floor) and the eigensolver's (one below it) give the same sum
// (the size of a group test, 8 loop closures in 3D).
TEST(RedundancyChiSquare, SumsTheRedundantDirections) {
  constexpr int kSize = 48;
  std::mt19937 random(11);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.01, 1.0);
  for (const double smallest : {0.3, 1e-9}) {
    Eigen::MatrixXd a(kSize, kSize), b(kSize, kSize);
    Eigen::VectorXd e(kSize);
    for (int i = 0; i < a.size(); ++i) a(i) = normal(random);
    for (int i = 0; i < b.size(); ++i) b(i) = normal(random);
    for (int i = 0; i < kSize; ++i) e(i) = normal(random);
    const Eigen::MatrixXd z_part =
        a * a.transpose() + 0.1 * Eigen::MatrixXd::Identity(kSize, kSize);
    const Eigen::MatrixXd v = b.householderQr().householderQ();
    Eigen::VectorXd redundancy(kSize);
    for (int i = 0; i < kSize; ++i) redundancy(i) = uniform(random);
    redundancy(0) = smallest;
    // Q = L V diag(r) V^T L^T for z_part = L L^T; joint_part = z_part - Q.
    const Eigen::MatrixXd l = z_part.llt().matrixL();
    const Eigen::MatrixXd q =
        l * v * redundancy.asDiagonal() * v.transpose() * l.transpose();
    const Eigen::VectorXd projected =
        v.transpose() * l.triangularView<Eigen::Lower>().solve(e);
    double expected = 0.0;
    for (int i = 0; i < kSize; ++i) {
      if (redundancy(i) > 1e-6) {
        expected += projected(i) * projected(i) / redundancy(i);
      }
    }
    EXPECT_NEAR(RedundancyChiSquare(z_part, Eigen::MatrixXd(z_part - q), e),
                expected, 1e-8 * expected)
        << "smallest redundancy " << smallest;
  }
}

}  // namespace
}  // namespace cbpgo
