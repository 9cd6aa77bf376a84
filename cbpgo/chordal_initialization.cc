#include "cbpgo/chordal_initialization.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "Eigen/CholmodSupport"
#include "Eigen/Core"
#include "Eigen/SVD"
#include "Eigen/SparseCore"
#include "cbpgo/geometry/conversions.h"
#include "cbpgo/internal/openmp_team_limit.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

// The 2D and 3D specifics; everything else is written once below.
struct Chordal3d {
  static constexpr int kDim = 3;              // rotation matrices are 3x3
  static constexpr int kRotationColumns = 3;  // unknown columns of R^T
  static constexpr int kTangent = 6;
  using Constraint = Constraint3d;
  using Pose = Pose3d;
  using Poses = MapOfPoses;
  using Rotation = Eigen::Matrix3d;
  using Translation = Eigen::Vector3d;

  static Rotation MeasuredRotation(const Constraint& c) {
    return c.t_be.q.normalized().toRotationMatrix();
  }
  static Translation MeasuredTranslation(const Constraint& c) {
    return c.t_be.p;
  }
  static double RotationWeight(const Constraint& c) {
    return c.information.bottomRightCorner<3, 3>().trace() / 3.0;
  }
  static Rotation PoseRotation(const Pose& pose) {
    return pose.q.normalized().toRotationMatrix();
  }
  static Translation PoseTranslation(const Pose& pose) { return pose.p; }
  static Pose MakePose(const Rotation& rotation, const Translation& t) {
    Pose pose;
    pose.q = Eigen::Quaterniond(rotation).normalized();
    pose.p = t;
    return pose;
  }
  // Nearest rotation to the relaxed X = R^T (Frobenius norm), det +1.
  static Rotation Project(const Eigen::Matrix3d& x) {
    const Eigen::Matrix3d relaxed = x.transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(
        relaxed, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0
                  ? -1.0
                  : 1.0;
    return svd.matrixU() * d * svd.matrixV().transpose();
  }
  static Eigen::Matrix3d Unknown(const Rotation& rotation) {
    return rotation.transpose();
  }
  static Eigen::Matrix<double, 6, 1> Log(const Rotation& rotation,
                                         const Translation& t) {
    return ToSE3(MakePose(rotation, t)).Log();
  }
};

struct Chordal2d {
  static constexpr int kDim = 2;
  static constexpr int kRotationColumns = 1;  // (cos, -sin): R^T e_1
  static constexpr int kTangent = 3;
  using Constraint = Constraint2d;
  using Pose = Pose2d;
  using Poses = MapOfPoses2d;
  using Rotation = Eigen::Matrix2d;
  using Translation = Eigen::Vector2d;

  static Rotation MeasuredRotation(const Constraint& c) {
    return Eigen::Rotation2Dd(c.yaw_radians).toRotationMatrix();
  }
  static Translation MeasuredTranslation(const Constraint& c) {
    return Translation(c.x, c.y);
  }
  static double RotationWeight(const Constraint& c) {
    return c.information(2, 2);
  }
  static Rotation PoseRotation(const Pose& pose) {
    return Eigen::Rotation2Dd(pose.yaw_radians).toRotationMatrix();
  }
  static Translation PoseTranslation(const Pose& pose) {
    return Translation(pose.x, pose.y);
  }
  static Pose MakePose(const Rotation& rotation, const Translation& t) {
    Pose pose;
    pose.x = t.x();
    pose.y = t.y();
    pose.yaw_radians = std::atan2(rotation(1, 0), rotation(0, 0));
    return pose;
  }
  static Rotation Project(const Eigen::Vector2d& x) {
    return Eigen::Rotation2Dd(std::atan2(-x(1), x(0))).toRotationMatrix();
  }
  static Eigen::Vector2d Unknown(const Rotation& rotation) {
    return rotation.transpose().col(0);
  }
  static Eigen::Vector3d Log(const Rotation& rotation, const Translation& t) {
    return ToSE2(MakePose(rotation, t)).Log();
  }
};

// The sparse Cholesky of both steps' normal equations. Their patterns are
// one (a D x D block per vertex pair an edge joins), so the symbolic
// analysis is done once. CHOLMOD, not Eigen's simplicial LDL^T: dense 3D
// graphs get supernodes (--init=chordal's initialization, medians of five:
// sphere2500 78 -> 44 ms, torus3D 167 -> 108 ms; city10000 78 -> 85 ms),
// and the robust pipeline's chordal starts factor such accepted graphs
// (torus3D clean, --robust: 0.88x the time).
struct NormalCholesky {
  explicit NormalCholesky(int num_threads) : num_threads(num_threads) {
    cholmod.cholmod().print = 0;
  }
  const int num_threads;
  bool analyzed = false;
  Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>, Eigen::Lower>
      cholmod;
};

// Weighted linear least squares over one D x M block unknown X_v per vertex,
// sum_k ||P_k X_j - Q_k X_i - D_k||^2_{W_k}, with the anchor's X known. The
// normal equations are assembled blockwise and solved by one sparse
// Cholesky factorization.
template <int D, int M>
class BlockLeastSquares {
 public:
  using Block = Eigen::Matrix<double, D, D>;
  using Unknown = Eigen::Matrix<double, D, M>;

  // Vertex indices are dense in [0, num_vertices); `anchor` is known.
  BlockLeastSquares(int num_vertices, int anchor, const Unknown& anchor_value)
      : num_vertices_(num_vertices),
        anchor_(anchor),
        anchor_value_(anchor_value),
        rhs_(Eigen::MatrixXd::Zero(D * (num_vertices - 1), M)) {}

  void AddTerm(int i, int j, const Block& q, const Block& p, Unknown d,
               const Block& w) {
    // Known values move to the right-hand side: e = P X_j - Q X_i - D.
    if (i == anchor_) d += q * anchor_value_;
    if (j == anchor_) d -= p * anchor_value_;
    const Block minus_q = -q;
    const int ui = Column(i);
    const int uj = Column(j);
    if (ui >= 0) {
      AddBlock(ui, ui, minus_q.transpose() * w * minus_q);
      rhs_.template block<D, M>(ui, 0) += minus_q.transpose() * w * d;
    }
    if (uj >= 0) {
      AddBlock(uj, uj, p.transpose() * w * p);
      rhs_.template block<D, M>(uj, 0) += p.transpose() * w * d;
    }
    if (ui >= 0 && uj >= 0) {
      const Block coupling = minus_q.transpose() * w * p;
      AddBlock(ui, uj, coupling);
      AddBlock(uj, ui, coupling.transpose());
    }
  }

  // On success, (*solution)[v] = X_v for every vertex, the anchor included.
  // With chol's analysis, if it has one (the pattern is the same).
  bool Solve(NormalCholesky* chol, std::vector<Unknown>* solution,
             std::string* error) {
    const int n = D * (num_vertices_ - 1);
    Eigen::SparseMatrix<double> normal(n, n);
    normal.setFromTriplets(triplets_.begin(), triplets_.end());
    triplets_.clear();
    if (!chol->analyzed) {
      chol->cholmod.analyzePattern(normal);
      chol->analyzed = chol->cholmod.info() == Eigen::Success;
    }
    if (chol->analyzed) {
      const internal::OpenMpTeamLimit limit(chol->num_threads);
      chol->cholmod.factorize(normal);
    }
    if (!chol->analyzed || chol->cholmod.info() != Eigen::Success) {
      *error = "the normal equations are singular (is the graph connected?)";
      return false;
    }
    const Eigen::MatrixXd x = chol->cholmod.solve(rhs_);
    if (chol->cholmod.info() != Eigen::Success || !x.allFinite()) {
      *error = "the linear solve produced non-finite values";
      return false;
    }
    solution->assign(num_vertices_, anchor_value_);
    for (int v = 0; v < num_vertices_; ++v) {
      if (v != anchor_) (*solution)[v] = x.template block<D, M>(Column(v), 0);
    }
    return true;
  }

 private:
  // First scalar row of vertex v, or -1 for the anchor.
  int Column(int v) const {
    if (v == anchor_) return -1;
    return D * (v < anchor_ ? v : v - 1);
  }
  void AddBlock(int row, int col, const Block& block) {
    for (int c = 0; c < D; ++c) {
      for (int r = 0; r < D; ++r) {
        triplets_.emplace_back(row + r, col + c, block(r, c));
      }
    }
  }

  const int num_vertices_;
  const int anchor_;
  const Unknown anchor_value_;
  Eigen::MatrixXd rhs_;
  std::vector<Eigen::Triplet<double>> triplets_;
};

template <typename Traits, typename Constraints>
bool Initialize(const Constraints& constraints, const SpanningTree& tree,
                const typename Traits::Pose& anchor, int num_threads,
                typename Traits::Poses* poses, std::string* error) {
  constexpr int D = Traits::kDim;
  constexpr int M = Traits::kRotationColumns;
  using Block = Eigen::Matrix<double, D, D>;
  using Rotation = typename Traits::Rotation;
  using Translation = typename Traits::Translation;

  const std::vector<int>& ids = tree.vertex_ids;
  const int num_vertices = static_cast<int>(ids.size());
  const int anchor_index = tree.IndexOf(tree.root_id);
  if (num_vertices == 1) {
    (*poses)[tree.root_id] = anchor;
    return true;
  }

  NormalCholesky chol(num_threads);
  // Step 1: relaxed rotations. Row r of R_j equals row r of R_i R~: in terms
  // of X = R^T, X_j = R~^T X_i, so every edge is one block term.
  const Rotation anchor_rotation = Traits::PoseRotation(anchor);
  BlockLeastSquares<D, M> rotations(num_vertices, anchor_index,
                                    Traits::Unknown(anchor_rotation));
  for (const auto& c : constraints) {
    const double w = Traits::RotationWeight(c);
    rotations.AddTerm(tree.IndexOf(c.id_begin), tree.IndexOf(c.id_end),
                      Traits::MeasuredRotation(c).transpose(),
                      Block::Identity(), Eigen::Matrix<double, D, M>::Zero(),
                      w * Block::Identity());
  }
  std::vector<Eigen::Matrix<double, D, M>> relaxed;
  if (!rotations.Solve(&chol, &relaxed, error)) {
    *error = "chordal initialization, rotations: " + *error;
    return false;
  }
  std::vector<Rotation> rotation(num_vertices);
  for (int v = 0; v < num_vertices; ++v) {
    rotation[v] =
        v == anchor_index ? anchor_rotation : Traits::Project(relaxed[v]);
  }

  // Step 2: translations. rho_k = L_k (t_j - t_i) - c_k with
  // L_k = V(phi_k)^-1 R~^T R_i^T and c_k = V(phi_k)^-1 R~^T t~; V^-1 is read
  // off the group logarithm, whose translation part is linear in t.
  // Minimizing [rho; phi]^T Omega [rho; phi] over rho with phi fixed is
  // ||rho + Omega_tt^-1 Omega_tr phi||^2_{Omega_tt}.
  BlockLeastSquares<D, 1> translations(num_vertices, anchor_index,
                                       Traits::PoseTranslation(anchor));
  for (const auto& c : constraints) {
    const int i = tree.IndexOf(c.id_begin);
    const int j = tree.IndexOf(c.id_end);
    const Rotation measured = Traits::MeasuredRotation(c);
    const Rotation error_rotation =
        measured.transpose() * rotation[i].transpose() * rotation[j];
    const Eigen::Matrix<double, Traits::kTangent - D, 1> phi =
        Traits::Log(error_rotation, Translation::Zero())
            .template tail<Traits::kTangent - D>();
    Block v_inverse;
    for (int col = 0; col < D; ++col) {
      v_inverse.col(col) = Traits::Log(error_rotation, Translation::Unit(col))
                               .template head<D>();
    }
    const Block l = v_inverse * measured.transpose() * rotation[i].transpose();
    const Block omega_tt = c.information.template topLeftCorner<D, D>();
    const Eigen::Matrix<double, D, Traits::kTangent - D> omega_tr =
        c.information.template topRightCorner<D, Traits::kTangent - D>();
    const Translation target =
        v_inverse * measured.transpose() * Traits::MeasuredTranslation(c) -
        omega_tt.ldlt().solve(omega_tr * phi);
    translations.AddTerm(i, j, l, l, target, omega_tt);
  }
  std::vector<Translation> translation;
  if (!translations.Solve(&chol, &translation, error)) {
    *error = "chordal initialization, translations: " + *error;
    return false;
  }

  for (int v = 0; v < num_vertices; ++v) {
    (*poses)[ids[v]] = v == anchor_index
                           ? anchor
                           : Traits::MakePose(rotation[v], translation[v]);
  }
  return true;
}

}  // namespace

bool ChordalInitialization(const VectorOfConstraints& constraints,
                           const SpanningTree& tree, const Pose3d& anchor_pose,
                           MapOfPoses* poses, std::string* error,
                           int num_threads) {
  return Initialize<Chordal3d>(constraints, tree, anchor_pose, num_threads,
                               poses, error);
}

bool ChordalInitialization(const VectorOfConstraints2d& constraints,
                           const SpanningTree& tree, const Pose2d& anchor_pose,
                           MapOfPoses2d* poses, std::string* error,
                           int num_threads) {
  return Initialize<Chordal2d>(constraints, tree, anchor_pose, num_threads,
                               poses, error);
}

}  // namespace cbpgo
