#include "cbpgo/robust/relative_pose_covariance.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "Eigen/Core"
#include "cholmod.h"
#include "cbpgo/internal/openmp_team_limit.h"
#include "cbpgo/mcb/parallel_for.h"
#include "cbpgo/robust/innovation.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

// A CHOLMOD view of the upper triangle of a symmetric n x n matrix in
// compressed columns (sorted rows); only its pattern without values.
cholmod_sparse UpperTriangle(int n, std::vector<int>* outer,
                             std::vector<int>* inner,
                             std::vector<double>* values) {
  cholmod_sparse a{};
  a.nrow = a.ncol = n;
  a.nzmax = inner->size();
  a.p = outer->data();
  a.i = inner->data();
  a.x = values != nullptr ? values->data() : nullptr;
  a.stype = 1;
  a.itype = CHOLMOD_INT;
  a.xtype = values != nullptr ? CHOLMOD_REAL : CHOLMOD_PATTERN;
  a.dtype = CHOLMOD_DOUBLE;
  a.sorted = 1;
  a.packed = 1;
  return a;
}

// The fill-reducing ordering of H: nested dissection (METIS, through
// CHOLMOD) of the pose graph `pattern` (upper triangle, one column per pose
// other than the anchor), each pose's kDim columns kept together, as
// CHOLMOD's user permutation (order[new] = old). A covariance query's
// forward solve walks the elimination tree from its two poses to the root,
// and nested dissection keeps that tree shallow: on kitti_00 (a long chain
// with few loops) AMD's tree gives queries a reach of ~2900 columns, this
// one ~70, for about the same nnz(L). AMD on the same pose graph if METIS
// fails.
std::vector<int> PoseNestedDissection(std::vector<int>* outer,
                                      std::vector<int>* inner, int dim,
                                      cholmod_common* common) {
  const int poses = static_cast<int>(outer->size()) - 1;
  cholmod_sparse graph = UpperTriangle(poses, outer, inner, nullptr);
  std::vector<int> order(poses);
  if (poses > 0 &&
      !cholmod_metis(&graph, nullptr, 0, /*postorder=*/1, order.data(),
                     common) &&
      !cholmod_amd(&graph, nullptr, 0, order.data(), common)) {
    std::iota(order.begin(), order.end(), 0);
  }
  std::vector<int> columns(static_cast<size_t>(poses) * dim);
  for (int k = 0; k < poses; ++k) {
    for (int d = 0; d < dim; ++d) columns[k * dim + d] = order[k] * dim + d;
  }
  return columns;
}

}  // namespace

// H is factorized by CHOLMOD (supernodal on dense factors: blocks through
// BLAS), and the queries work on its nodes (supernodes, or columns of a
// simplicial factor).
template <typename Traits>
struct RelativePoseCovariance<Traits>::Factor {
  static constexpr int kDim = Traits::kTangentSize;
  Factor() {
    cholmod_start(&common);
    common.print = 0;
    // CHOLMOD's choice (supernodal once flops / nnz(L) >= 40): a chain's
    // supernodes would be kDim x kDim blocks, each a BLAS call (kitti_00's
    // Gauss-Newton 2x slower than simplicial).
    common.supernodal = CHOLMOD_AUTO;
    common.final_ll = 1;
    common.nmethods = 1;
    common.method[0].ordering = CHOLMOD_GIVEN;
  }
  ~Factor() {
    if (l != nullptr) cholmod_free_factor(&l, &common);
    cholmod_finish(&common);
  }
  Factor(const Factor&) = delete;
  Factor& operator=(const Factor&) = delete;

  std::unordered_map<int, int> index;  // id -> pose index
  std::vector<Group> poses;            // by index
  std::vector<int> block;              // by index: first column, -1: anchor
  cholmod_common common;
  int num_threads = 1;  // of CHOLMOD's factorization (openmp_team_limit.h)
  // P H P^T = L L^T; its symbolic analysis is kept while H's pattern is
  // the same (the same poses, anchor and edges: Gauss-Newton iterations on
  // one accepted graph).
  cholmod_factor* l = nullptr;
  std::vector<int> outer, inner;       // H's pattern at the analysis
  std::vector<int> inverse_permutation;  // column of H -> column of L
  // The fill-reducing ordering of the last nested dissection, and nnz(L)
  // with it then; kept for new patterns on the same columns until one
  // fills L more than kMaxRefill times that.
  std::vector<int> order;
  double ordered_lnz = 0.0;
  static constexpr double kMaxRefill = 1.25;
  // L by nodes, a supernodal factor's supernodes or a simplicial one's
  // columns: node k holds the columns [first[k], first[k+1]), its
  // num_rows[k] row indices at rows + row_begin[k] (its own columns first,
  // sorted) and a num_rows[k] x (its columns) column-major block of values
  // at values + value_begin[k]; parent[k] is its parent in the elimination
  // tree of the nodes (-1: a root), node_of[j] the node of column j.
  std::vector<int> first, num_rows, parent, node_of;
  std::vector<long> row_begin, value_begin;
  const int* rows = nullptr;
  const double* values = nullptr;
  long num_values = 0;
  int max_below = 0;  // the most rows of a node below its own columns
  // The node view of l after a factorization.
  void BuildNodes();
  // On a supernodal factor, queries are solved kBatch at a time, one
  // right-hand side of kDim columns each: the supernodes near the root,
  // which every query reaches, are then read once per batch and multiplied
  // as matrices (BLAS 3), not once per query (sphere2500 clean: posterior
  // tests 4.9 -> 3.1 s before the selected inverse). On a simplicial one
  // (sparse: short reaches, little shared) one at a time, so no query pays
  // for another's reach.
  static constexpr int kBatch = 8;
  // The cost of a node's dense operations beyond their flops, in flops.
  static constexpr double kNodeCost = 1000.0;
  // y of the forward solve for kCount queries at once: n x (kCount kDim).
  template <int kCount>
  using Solution =
      Eigen::Matrix<double, Eigen::Dynamic, kCount * kDim, Eigen::RowMajor>;
  // Workspaces of the forward solve, one per thread of Covariances(): y is
  // zero outside a solve.
  struct Workspace {
    Solution<1> narrow;
    Solution<kBatch> wide;
    Eigen::MatrixXd update;  // the rows of one node below its columns
    std::vector<char> visited;
    std::vector<int> reach;
  };
  mutable std::vector<Workspace> workspaces;
  // The selected inverse: P H^-1 P^T on the pattern of L, in L's layout
  // (node k's block at value_begin[k]; its diagonal block full). A loop
  // closure of the factorized graph is in that pattern (its two poses'
  // blocks of H are), so its covariance is three block lookups instead of
  // a forward solve (sphere2500 clean: posterior tests 3.1 -> 1.0 s);
  // empty until Covariances() first needs it after a factorization.
  mutable std::vector<double> z;

  // Fills z (Takahashi's recurrences by nodes, from the root down): with
  // W = L_RJ L_JJ^-1 for node k's columns J and rows R below,
  // Z_RJ = -Z_RR W and Z_JJ = (L_JJ L_JJ^T)^-1 - W^T Z_RJ, Z_RR gathered
  // from the ancestors (R is a clique of the filled graph, so in the
  // pattern). Disjoint subtrees on `num_threads` threads (0: the
  // hardware's).
  void SelectedInverse(int num_threads) const;
  // Its flops at node k (and kNodeCost), and in all.
  double SelectedInverseCost(int k) const {
    const double width = first[k + 1] - first[k];
    const double below = num_rows[k] - width;
    return kNodeCost + width * width * width +
           2.0 * below * width * (width + below);
  }
  double SelectedInverseCost() const {
    double cost = 0.0;
    for (size_t k = 0; k < num_rows.size(); ++k) {
      cost += SelectedInverseCost(static_cast<int>(k));
    }
    return cost;
  }
  // Where L's (and z's) entry (i, j) or (j, i) is; -1 outside the pattern.
  long Position(int i, int j) const;
  // Covariance() from z; false if a block is outside the pattern.
  bool CovarianceFromSelectedInverse(int id_a, int id_b,
                                     Matrix* covariance) const;

  // Analyzes (if the pattern changed) and factorizes the upper triangle of
  // H in compressed columns; false if H is not positive definite.
  bool Factorize(int columns, std::vector<int> h_outer,
                 std::vector<int> h_inner, std::vector<double> h_values,
                 std::vector<int>* pose_outer, std::vector<int>* pose_inner);
  Workspace NewWorkspace() const {
    Workspace w;
    const int columns = static_cast<int>(node_of.size());
    w.narrow.setZero(columns, kDim);  // Covariance()'s
    if (Batch() > 1) w.wide.setZero(columns, kBatch * kDim);
    w.update.resize(max_below, kBatch * kDim);
    w.visited.assign(parent.size(), 0);
    return w;
  }
  int Batch() const { return l != nullptr && l->is_super ? kBatch : 1; }
  // At least `threads` workspaces; with `wide`, each with a wide y (a
  // simplicial factor's have none: Batch() is 1).
  void EnsureWorkspaces(int threads, bool wide = false) const {
    while (static_cast<int>(workspaces.size()) < threads) {
      workspaces.push_back(NewWorkspace());
    }
    for (int t = 0; wide && t < threads; ++t) {
      if (workspaces[t].wide.rows() == 0) {
        workspaces[t].wide.setZero(static_cast<int>(node_of.size()),
                                   kBatch * kDim);
      }
    }
  }
  // Covariance() of pairs[0, count), count <= kCount (1 or kBatch: w's
  // narrow or wide y), into covariances; with `joint`, also their joint
  // covariance (JointCovariance()).
  template <int kCount>
  void Solve(const std::pair<int, int>* pairs, int count, Workspace* w,
             Matrix* covariances, Eigen::MatrixXd* joint = nullptr) const;
};

template <typename Traits>
bool RelativePoseCovariance<Traits>::Factor::Factorize(
    int columns, std::vector<int> h_outer, std::vector<int> h_inner,
    std::vector<double> h_values, std::vector<int>* pose_outer,
    std::vector<int>* pose_inner) {
  cholmod_sparse h = UpperTriangle(columns, &h_outer, &h_inner, &h_values);
  if (columns == 0) {  // only the anchor: nothing moves
    if (l != nullptr) cholmod_free_factor(&l, &common);
    inverse_permutation.clear();
    first.assign(1, 0);
    num_rows.clear();
    parent.clear();
    node_of.clear();
    row_begin.clear();
    value_begin.clear();
    num_values = max_below = 0;
    z.clear();
    workspaces.clear();
    return true;
  }
  const bool same_pattern = l != nullptr && outer == h_outer &&
                            inner == h_inner;
  if (!same_pattern) {
    // On a sparse (simplicial) factor, the last ordering first, while it
    // fills L little more than it did when computed: the accepted graph
    // changes by a few loop closures a round, and nested dissection cost
    // more than the factorization (kitti_00 + 1000 random: 6 of 10 ms per
    // new pattern). A dense one's flops grow faster than its fill
    // (sphere2500: Gauss-Newton 1.6 -> 2.2 s with the old orderings).
    const bool was_simplicial = l != nullptr && !l->is_super;
    if (l != nullptr) cholmod_free_factor(&l, &common);
    if (was_simplicial && static_cast<int>(order.size()) == columns) {
      l = cholmod_analyze_p(&h, order.data(), nullptr, 0, &common);
      CHECK(l != nullptr) << "cholmod_analyze_p: status " << common.status;
      if (common.lnz > kMaxRefill * ordered_lnz) {
        cholmod_free_factor(&l, &common);
      } else {
        VLOG(3) << "relative pose covariance: the last ordering reused";
      }
    }
    if (l == nullptr) {
      order = PoseNestedDissection(pose_outer, pose_inner, kDim, &common);
      l = cholmod_analyze_p(&h, order.data(), nullptr, 0, &common);
      CHECK(l != nullptr) << "cholmod_analyze_p: status " << common.status;
      ordered_lnz = common.lnz;
    }
    outer = std::move(h_outer);
    inner = std::move(h_inner);
  }
  bool factorized;
  {
    const internal::OpenMpTeamLimit limit(num_threads);
    factorized = cholmod_factorize(&h, l, &common);
  }
  if (!factorized || common.status != CHOLMOD_OK ||
      (!l->is_super && !(l->is_ll && l->is_monotonic))) {
    // Refactorized from a fresh analysis next time.
    cholmod_free_factor(&l, &common);
    return false;
  }
  if (!same_pattern) {
    const int* perm = static_cast<const int*>(l->Perm);
    inverse_permutation.assign(columns, 0);
    for (int k = 0; k < columns; ++k) inverse_permutation[perm[k]] = k;
  }
  BuildNodes();
  VLOG(3) << "relative pose covariance: " << columns << " columns, "
          << (l->is_super ? "supernodal" : "simplicial") << ", "
          << num_rows.size() << " nodes, " << num_values << " values";
  z.clear();
  // The workspaces are zero outside a solve: kept while the sizes are.
  if (!same_pattern) workspaces.clear();
  return true;
}

template <typename Traits>
void RelativePoseCovariance<Traits>::Factor::BuildNodes() {
  const int n = static_cast<int>(l->n);
  values = static_cast<const double*>(l->x);
  if (l->is_super) {
    const int nsuper = static_cast<int>(l->nsuper);
    const int* super = static_cast<const int*>(l->super);
    const int* pi = static_cast<const int*>(l->pi);
    const int* px = static_cast<const int*>(l->px);
    rows = static_cast<const int*>(l->s);
    first.assign(super, super + nsuper + 1);
    num_rows.resize(nsuper);
    row_begin.resize(nsuper);
    value_begin.resize(nsuper);
    for (int k = 0; k < nsuper; ++k) {
      num_rows[k] = pi[k + 1] - pi[k];
      row_begin[k] = pi[k];
      value_begin[k] = px[k];
    }
    num_values = static_cast<long>(l->xsize);
  } else {
    const int* p = static_cast<const int*>(l->p);
    const int* nz = static_cast<const int*>(l->nz);
    rows = static_cast<const int*>(l->i);
    first.resize(n + 1);
    std::iota(first.begin(), first.end(), 0);
    num_rows.assign(nz, nz + n);
    row_begin.assign(p, p + n);
    value_begin.assign(p, p + n);
    num_values = static_cast<long>(l->nzmax);
  }
  const int nodes = static_cast<int>(num_rows.size());
  node_of.resize(n);
  parent.assign(nodes, -1);
  max_below = 0;
  for (int k = 0; k < nodes; ++k) {
    for (int j = first[k]; j < first[k + 1]; ++j) node_of[j] = k;
  }
  for (int k = 0; k < nodes; ++k) {
    const int width = first[k + 1] - first[k];
    const int below = num_rows[k] - width;
    max_below = std::max(max_below, below);
    if (below > 0) parent[k] = node_of[rows[row_begin[k] + width]];
  }
}

template <typename Traits>
RelativePoseCovariance<Traits>::RelativePoseCovariance(int num_threads)
    : num_threads_(num_threads) {}
template <typename Traits>
RelativePoseCovariance<Traits>::~RelativePoseCovariance() = default;

template <typename Traits>
bool RelativePoseCovariance<Traits>::Compute(
    const typename Traits::Constraints& constraints,
    const typename Traits::Poses& poses, int anchor_id, std::string* error,
    Eigen::VectorXd* gauss_newton_step, GaussNewtonCosts* costs) {
  constexpr int kDim = Traits::kTangentSize;
  if (factor_ == nullptr) factor_ = std::make_unique<Factor>();
  Factor& f = *factor_;
  f.num_threads = num_threads_;
  f.index.clear();
  f.poses.clear();
  f.block.clear();
  int columns = 0;
  for (const auto& [id, pose] : poses) {
    f.index.emplace(id, static_cast<int>(f.poses.size()));
    f.poses.push_back(Traits::ToGroup(pose));
    f.block.push_back(id == anchor_id ? -1 : columns);
    if (id != anchor_id) columns += kDim;
  }
  const int num_blocks = columns / kDim;
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(columns);
  double cost = 0.0;
  // H's upper triangle by blocks (CHOLMOD factorizes the upper one; a lower
  // one it would transpose first): each edge adds kDim x kDim blocks at
  // (row block, column block), row block <= column block, bucketed by
  // column block and summed by position.
  std::vector<Matrix, Eigen::aligned_allocator<Matrix>> values;
  std::vector<std::pair<int, int>> positions;  // (column block, row block)
  values.reserve(constraints.size() * 3);
  positions.reserve(constraints.size() * 3);
  // `value` is H's block at (row, col), row >= col: stored at (col, row).
  auto add = [&](int row, int col, const Matrix& value) {
    if (row < 0 || col < 0) return;
    positions.emplace_back(row / kDim, col / kDim);
    values.push_back(value.transpose());
  };
  for (size_t k = 0; k < constraints.size(); ++k) {
    const auto& c = constraints[k];
    if (c.id_begin == c.id_end) {  // constant: in f, not in H
      const auto r = Traits::Measurement(c).Inverse().Log();
      cost += r.dot(c.information * r);
      continue;
    }
    Matrix covariance;
    if (!ConstraintCovariance(c, static_cast<int>(k), &covariance, error)) {
      return false;
    }
    const int i = f.index.at(c.id_begin);
    const int j = f.index.at(c.id_end);
    const Group relative = f.poses[i].Inverse() * f.poses[j];
    const auto r = (Traits::Measurement(c).Inverse() * relative).Log();
    const Matrix a_j = RightJacobianInverse(r);
    const Matrix a_i = -a_j * relative.Inverse().Adjoint();
    const Matrix& omega = c.information;
    const int bi = f.block[i], bj = f.block[j];
    add(bi, bi, a_i.transpose() * omega * a_i);
    add(bj, bj, a_j.transpose() * omega * a_j);
    if (bi > bj) add(bi, bj, a_i.transpose() * omega * a_j);
    if (bj > bi) add(bj, bi, a_j.transpose() * omega * a_i);
    cost += r.dot(omega * r);
    if (bi >= 0) gradient.segment<kDim>(bi) += a_i.transpose() * omega * r;
    if (bj >= 0) gradient.segment<kDim>(bj) += a_j.transpose() * omega * r;
  }
  std::vector<int> bucket(num_blocks + 1, 0);
  for (const auto& [col, row] : positions) ++bucket[col + 1];
  std::partial_sum(bucket.begin(), bucket.end(), bucket.begin());
  std::vector<std::pair<int, int>> order(positions.size());  // (row, value)
  {
    std::vector<int> next(bucket.begin(), bucket.end() - 1);
    for (size_t e = 0; e < positions.size(); ++e) {
      order[next[positions[e].first]++] = {positions[e].second,
                                           static_cast<int>(e)};
    }
  }
  // The blocks' pattern is the pose graph's (for the ordering).
  std::vector<int> pose_outer(num_blocks + 1, 0), pose_inner;
  std::vector<Matrix, Eigen::aligned_allocator<Matrix>> sums;
  for (int cb = 0; cb < num_blocks; ++cb) {
    std::sort(order.begin() + bucket[cb], order.begin() + bucket[cb + 1]);
    for (int e = bucket[cb]; e < bucket[cb + 1];) {
      Matrix sum = values[order[e].second];
      int next = e + 1;
      while (next < bucket[cb + 1] && order[next].first == order[e].first) {
        sum += values[order[next++].second];
      }
      pose_inner.push_back(order[e].first);
      sums.push_back(sum);
      e = next;
    }
    pose_outer[cb + 1] = static_cast<int>(pose_inner.size());
  }
  std::vector<int> h_outer(columns + 1, 0), h_inner;
  std::vector<double> h_values;
  h_inner.reserve(sums.size() * kDim * kDim);
  h_values.reserve(sums.size() * kDim * kDim);
  for (int cb = 0; cb < num_blocks; ++cb) {
    for (int d = 0; d < kDim; ++d) {
      const int col = cb * kDim + d;
      for (int p = pose_outer[cb]; p < pose_outer[cb + 1]; ++p) {
        const int rb = pose_inner[p];
        // The diagonal block's lower part is not stored.
        for (int e = 0; e < (rb == cb ? d + 1 : kDim); ++e) {
          h_inner.push_back(rb * kDim + e);
          h_values.push_back(sums[p](e, d));
        }
      }
      h_outer[col + 1] = static_cast<int>(h_inner.size());
    }
  }
  if (!f.Factorize(columns, std::move(h_outer), std::move(h_inner),
                   std::move(h_values), &pose_outer, &pose_inner)) {
    *error = "the information matrix of the poses is not positive definite";
    return false;
  }
  if (gauss_newton_step != nullptr && columns == 0) {
    gauss_newton_step->resize(0);
  } else if (gauss_newton_step != nullptr) {
    cholmod_dense b{};
    b.nrow = columns;
    b.ncol = 1;
    b.nzmax = columns;
    b.d = columns;
    b.x = gradient.data();
    b.xtype = CHOLMOD_REAL;
    b.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* x = cholmod_solve(CHOLMOD_A, f.l, &b, &f.common);
    CHECK(x != nullptr) << "cholmod_solve: status " << f.common.status;
    *gauss_newton_step =
        -Eigen::Map<const Eigen::VectorXd>(static_cast<double*>(x->x), columns);
    cholmod_free_dense(&x, &f.common);
    if (!gauss_newton_step->allFinite()) {
      *error = "the Gauss-Newton step is not finite";
      return false;
    }
  }
  if (costs != nullptr) {
    costs->cost = costs->model_cost = cost;
    if (gauss_newton_step != nullptr && columns > 0) {
      costs->model_cost += gradient.dot(*gauss_newton_step);
    }
  }
  return true;
}

template <typename Traits>
void RelativePoseCovariance<Traits>::Retract(
    const Eigen::VectorXd& step, typename Traits::Poses* poses) const {
  constexpr int kDim = Traits::kTangentSize;
  CHECK(factor_ != nullptr);
  for (auto& [id, pose] : *poses) {
    const int column = factor_->block[factor_->index.at(id)];
    if (column < 0) continue;
    pose = Traits::ToPose(
        Traits::ToGroup(pose) *
        Group::Exp(typename Traits::Tangent(step.segment<kDim>(column))));
  }
}

template <typename Traits>
template <int kCount>
void RelativePoseCovariance<Traits>::Factor::Solve(
    const std::pair<int, int>* pairs, int count, Workspace* w,
    Matrix* covariances, Eigen::MatrixXd* joint) const {
  // U^T: the rows of pose a hold -Ad(T_b^-1 T_a)^T, those of b identity;
  // permuted into the factor's order (P H P^T = L L^T). Query q owns the
  // columns [q kDim, (q + 1) kDim) of y.
  Solution<kCount>* solution;
  if constexpr (kCount == 1) {
    solution = &w->narrow;
  } else {
    solution = &w->wide;
  }
  Solution<kCount>& y = *solution;
  std::vector<char>& visited = w->visited;
  std::vector<int>& reach = w->reach;
  reach.clear();
  auto set_rows = [&](int pose, int q, const Matrix& value) {
    if (block[pose] < 0) return;
    for (int row = 0; row < kDim; ++row) {
      const int r = inverse_permutation[block[pose] + row];
      y.row(r).template segment<kDim>(q * kDim) += value.row(row);
      for (int k = node_of[r]; k >= 0 && !visited[k]; k = parent[k]) {
        visited[k] = 1;
        reach.push_back(k);
      }
    }
  };
  for (int q = 0; q < count; ++q) {
    covariances[q].setZero();
    const int a = index.at(pairs[q].first);
    const int b = index.at(pairs[q].second);
    if (a == b) continue;
    set_rows(a, q, -(poses[b].Inverse() * poses[a]).Adjoint().transpose());
    set_rows(b, q, Matrix::Identity());
  }
  if (joint != nullptr) joint->setZero(count * kDim, count * kDim);
  if (reach.empty()) return;
  // Y = L^-1 P U^T over the reach's nodes in increasing order (a node's
  // ancestors come after it), then Cov_q = Y_q^T Y_q. A query whose own
  // reach misses a node has zero rows there: the batch's
  // union costs only flops, not accuracy.
  std::sort(reach.begin(), reach.end());
  using Block = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
  constexpr int kWidth = kCount * kDim;
  for (const int k : reach) {
    const int nscol = first[k + 1] - first[k];
    const int nsrow = num_rows[k];
    const Block lk(values + value_begin[k], nsrow, nscol,
                   Eigen::OuterStride<>(nsrow));
    auto yk = y.middleRows(first[k], nscol);
    const int below = nsrow - nscol;
    const int* node_rows = rows + row_begin[k];
    if (nscol < kDim) {
      // A narrow node (a simplicial factor's column): the products' call
      // overhead would exceed their flops, so row by row.
      for (int c = 0; c < nscol; ++c) {
        yk.row(c) /= lk(c, c);
        for (int i = c + 1; i < nsrow; ++i) {
          y.row(node_rows[i]) -= lk(i, c) * yk.row(c);
        }
      }
    } else {
      lk.topRows(nscol).template triangularView<Eigen::Lower>().solveInPlace(
          yk);
      if (below > 0) {
        auto update = w->update.topLeftCorner(below, kWidth);
        update.noalias() = lk.bottomRows(below) * yk;
        for (int i = 0; i < below; ++i) {
          y.row(node_rows[nscol + i]) -= update.row(i);
        }
      }
    }
    for (int q = 0; q < count; ++q) {
      const auto yq = yk.template middleCols<kDim>(q * kDim);
      covariances[q].noalias() += yq.transpose() * yq;
    }
    if (joint != nullptr) {
      const auto used = yk.leftCols(count * kDim);
      joint->noalias() += used.transpose() * used;
    }
  }
  for (const int k : reach) {
    y.middleRows(first[k], first[k + 1] - first[k]).setZero();
    visited[k] = 0;
  }
}

template <typename Traits>
void RelativePoseCovariance<Traits>::Factor::SelectedInverse(
    int num_threads) const {
  const int nodes = static_cast<int>(num_rows.size());
  z.assign(num_values, 0.0);
  using Block = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
  using MutableBlock = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
  using View = Eigen::Map<Eigen::MatrixXd>;
  int widest = 0;
  for (int k = 0; k < nodes; ++k) {
    widest = std::max(widest, first[k + 1] - first[k]);
  }
  // Buffers at their largest size, viewed at each node's; one set per
  // thread.
  struct Buffers {
    std::vector<double> w, z_rr, inverse;
  };
  auto node = [&](int k, Buffers* b) {
    const int nscol = first[k + 1] - first[k];
    const int nsrow = num_rows[k];
    const int below = nsrow - nscol;
    const Block lk(values + value_begin[k], nsrow, nscol,
                   Eigen::OuterStride<>(nsrow));
    MutableBlock zk(z.data() + value_begin[k], nsrow, nscol,
                    Eigen::OuterStride<>(nsrow));
    View inverse(b->inverse.data(), nscol, nscol);
    inverse.setIdentity();
    lk.topRows(nscol).template triangularView<Eigen::Lower>().solveInPlace(
        inverse);  // L_JJ^-1
    zk.topRows(nscol).noalias() = inverse.transpose() * inverse;
    if (below == 0) return;
    View w(b->w.data(), below, nscol);
    w = lk.bottomRows(below);
    lk.topRows(nscol)
        .template triangularView<Eigen::Lower>()
        .template solveInPlace<Eigen::OnTheRight>(w);
    // Z_RR from the ancestors' columns: row r1 >= r2 of column r2 sits in
    // r2's node's row list, found by a merge walk.
    const int* below_rows = rows + row_begin[k] + nscol;
    View z_rr(b->z_rr.data(), below, below);
    for (int j2 = 0; j2 < below; ++j2) {
      const int r2 = below_rows[j2];
      const int k2 = node_of[r2];
      const int* rows2 = rows + row_begin[k2];
      const int n2 = num_rows[k2];
      const double* column =
          z.data() + value_begin[k2] + static_cast<long>(r2 - first[k2]) * n2;
      int p = r2 - first[k2];
      for (int j1 = j2; j1 < below; ++j1) {
        while (rows2[p] < below_rows[j1]) ++p;
        DCHECK_EQ(rows2[p], below_rows[j1]);
        z_rr(j1, j2) = z_rr(j2, j1) = column[p];
      }
    }
    zk.bottomRows(below).noalias() = -z_rr * w;
    zk.topRows(nscol).noalias() -= w.transpose() * zk.bottomRows(below);
  };
  auto new_buffers = [&] {
    return Buffers{std::vector<double>(static_cast<size_t>(max_below) * widest),
                   std::vector<double>(static_cast<size_t>(max_below) *
                                       max_below),
                   std::vector<double>(static_cast<size_t>(widest) * widest)};
  };
  // A node needs only its ancestors' Z (its rows below are their columns),
  // so disjoint subtrees of the elimination tree are independent. The nodes
  // are in postorder (a subtree is the range [lowest[k], k]): the top of the
  // tree runs first, from the root down, then the subtrees below it in
  // parallel, each from its root down; every node computes what it would
  // alone, so the result does not depend on the threads.
  const int threads = std::min(mcb::ResolveNumThreads(num_threads), 8);
  std::vector<int> lowest(nodes);
  std::vector<double> cost(nodes);
  std::vector<int> size(nodes, 1);
  bool postordered = true;
  for (int k = 0; k < nodes; ++k) {
    lowest[k] = k;
    cost[k] = SelectedInverseCost(k);
  }
  for (int k = 0; k < nodes; ++k) {
    const int p = parent[k];
    if (p < 0) continue;
    if (p <= k) postordered = false;
    if (!postordered) break;
    lowest[p] = std::min(lowest[p], lowest[k]);
    cost[p] += cost[k];
    size[p] += size[k];
  }
  for (int k = 0; postordered && k < nodes; ++k) {
    postordered = k - lowest[k] + 1 == size[k];
  }
  // Split the largest subtree into its root (to the top) and its children
  // while it is more than a 1 / (2 threads) share of the work.
  std::vector<int> subtrees;  // roots
  std::vector<char> top(nodes, 0);
  if (threads > 1 && postordered) {
    double total = 0.0;
    for (int k = 0; k < nodes; ++k) {
      if (parent[k] < 0) {
        subtrees.push_back(k);
        total += cost[k];
      }
    }
    std::vector<std::vector<int>> child_lists(nodes);
    for (int k = 0; k < nodes; ++k) {
      if (parent[k] >= 0) child_lists[parent[k]].push_back(k);
    }
    while (true) {
      const auto largest = std::max_element(
          subtrees.begin(), subtrees.end(),
          [&](int a, int b) { return cost[a] < cost[b]; });
      if (largest == subtrees.end() ||
          cost[*largest] <= total / (2.0 * threads) ||
          child_lists[*largest].empty()) {
        break;
      }
      const int k = *largest;
      subtrees.erase(largest);
      top[k] = 1;
      for (const int c : child_lists[k]) subtrees.push_back(c);
    }
  }
  if (subtrees.size() < 2) {
    Buffers b = new_buffers();
    for (int k = nodes - 1; k >= 0; --k) node(k, &b);
    return;
  }
  {
    Buffers b = new_buffers();
    for (int k = nodes - 1; k >= 0; --k) {
      if (top[k]) node(k, &b);
    }
  }
  VLOG(3) << "selected inverse: " << subtrees.size() << " subtrees on "
          << threads << " threads";
  // The largest first, so that the dynamic hand-out balances.
  std::sort(subtrees.begin(), subtrees.end(),
            [&](int a, int b) { return cost[a] > cost[b]; });
  std::vector<Buffers> buffers;
  for (int t = 0; t < threads; ++t) buffers.push_back(new_buffers());
  mcb::ParallelFor(0, static_cast<int>(subtrees.size()), threads,
                   [&](int thread, int i) {
                     const int root = subtrees[i];
                     for (int k = root; k >= lowest[root]; --k) {
                       node(k, &buffers[thread]);
                     }
                   });
}

template <typename Traits>
long RelativePoseCovariance<Traits>::Factor::Position(int i, int j) const {
  if (i < j) std::swap(i, j);
  const int k = node_of[j];
  const int nsrow = num_rows[k];
  const int* node_rows = rows + row_begin[k];
  const int* p =
      std::lower_bound(node_rows + (j - first[k]), node_rows + nsrow, i);
  if (p == node_rows + nsrow || *p != i) return -1;
  return value_begin[k] + static_cast<long>(j - first[k]) * nsrow +
         (p - node_rows);
}

template <typename Traits>
bool RelativePoseCovariance<Traits>::Factor::CovarianceFromSelectedInverse(
    int id_a, int id_b, Matrix* covariance) const {
  const int a = index.at(id_a);
  const int b = index.at(id_b);
  covariance->setZero();
  if (a == b) return true;
  // Cov = U Sigma U^T with U = [-Ad(T_b^-1 T_a), I] on the poses (a, b);
  // the anchor's rows and columns of Sigma are zero.
  auto sigma = [&](int pose1, int pose2, Matrix* out) {
    out->setZero();
    if (block[pose1] < 0 || block[pose2] < 0) return true;
    for (int r = 0; r < kDim; ++r) {
      for (int c = 0; c < kDim; ++c) {
        const long p = Position(inverse_permutation[block[pose1] + r],
                                inverse_permutation[block[pose2] + c]);
        if (p < 0) return false;
        (*out)(r, c) = z[p];
      }
    }
    return true;
  };
  Matrix aa, bb, ab;
  if (!sigma(a, b, &ab)) return false;
  sigma(a, a, &aa);
  sigma(b, b, &bb);
  const Matrix u_a = -(poses[b].Inverse() * poses[a]).Adjoint();
  *covariance = u_a * aa * u_a.transpose() + bb + u_a * ab +
                ab.transpose() * u_a.transpose();
  return true;
}

template <typename Traits>
typename RelativePoseCovariance<Traits>::Matrix
RelativePoseCovariance<Traits>::Covariance(int id_a, int id_b) const {
  CHECK(factor_ != nullptr);
  const std::pair<int, int> pair(id_a, id_b);
  Matrix covariance;
  factor_->EnsureWorkspaces(1);
  factor_->template Solve<1>(&pair, 1, &factor_->workspaces[0], &covariance);
  return covariance;
}

template <typename Traits>
Eigen::MatrixXd RelativePoseCovariance<Traits>::JointCovariance(
    const std::vector<std::pair<int, int>>& pairs) const {
  std::vector<Eigen::MatrixXd> joints;
  JointCovariances({pairs}, 1, &joints);
  return joints[0];
}

template <typename Traits>
void RelativePoseCovariance<Traits>::JointCovariances(
    const std::vector<std::vector<std::pair<int, int>>>& groups,
    int num_threads, std::vector<Eigen::MatrixXd>* joints) const {
  CHECK(factor_ != nullptr);
  static_assert(kMaxJointPairs == Factor::kBatch);
  Factor& f = *factor_;
  const int num_groups = static_cast<int>(groups.size());
  joints->assign(num_groups, Eigen::MatrixXd());
  if (num_groups == 0) return;
  const int threads = std::max(
      1, std::min(mcb::ResolveNumThreads(num_threads), num_groups));
  f.EnsureWorkspaces(threads, /*wide=*/true);
  mcb::ParallelFor(0, num_groups, threads, [&](int thread, int g) {
    const auto& pairs = groups[g];
    CHECK_LE(pairs.size(), static_cast<size_t>(kMaxJointPairs));
    Matrix covariances[Factor::kBatch];
    f.template Solve<Factor::kBatch>(pairs.data(),
                                     static_cast<int>(pairs.size()),
                                     &f.workspaces[thread], covariances,
                                     &(*joints)[g]);
  });
}

template <typename Traits>
void RelativePoseCovariance<Traits>::Covariances(
    const std::vector<std::pair<int, int>>& pairs, int num_threads,
    std::vector<Matrix, Eigen::aligned_allocator<Matrix>>* covariances) const {
  CHECK(factor_ != nullptr);
  const Factor& f = *factor_;
  constexpr int kBatch = Factor::kBatch;
  const int batch_size = f.Batch();
  constexpr int kDim = Traits::kTangentSize;
  // Batches of pairs whose reaches overlap most: by the deeper endpoint's
  // node (CHOLMOD's nodes are in postorder, so neighbours in this
  // order share most of their paths to the root). Fixed before the threads
  // split them, so the numbers do not depend on the thread count.
  auto depth_key = [&f](const std::pair<int, int>& pair) {
    auto node = [&f](int id) {
      const int column = f.block[f.index.at(id)];
      return column < 0 ? std::numeric_limits<int>::max()
                        : f.node_of[f.inverse_permutation[column]];
    };
    const int a = node(pair.first), b = node(pair.second);
    return std::make_pair(std::min(a, b), std::max(a, b));
  };
  covariances->resize(pairs.size());
  // Pairs whose blocks lie in L's pattern (the factorized graph's own loop
  // closures) from the selected inverse when their forward solves would
  // cost more (both counted in flops, plus a call overhead per node: on
  // kitti_00's chain the solves are short and the selected inverse is not
  // worth it; on sphere2500 it is ~5x cheaper); the others by solves.
  std::vector<char> solved(pairs.size(), 0);
  if (f.l != nullptr) {
    std::vector<char> in_pattern(pairs.size(), 0);
    std::vector<int> stamp(f.num_rows.size(), -1);
    double solve_cost = 0.0;
    for (size_t i = 0; i < pairs.size(); ++i) {
      const int a = f.block[f.index.at(pairs[i].first)];
      const int b = f.block[f.index.at(pairs[i].second)];
      in_pattern[i] =
          a < 0 || b < 0 ||
          f.Position(f.inverse_permutation[a], f.inverse_permutation[b]) >= 0;
      if (!in_pattern[i]) continue;
      for (const int column : {a, b}) {
        if (column < 0) continue;
        for (int k = f.node_of[f.inverse_permutation[column]];
             k >= 0 && stamp[k] != static_cast<int>(i); k = f.parent[k]) {
          stamp[k] = static_cast<int>(i);
          solve_cost += Factor::kNodeCost +
                        2.0 * kDim * f.num_rows[k] * (f.first[k + 1] - f.first[k]);
        }
      }
    }
    if (solve_cost > f.SelectedInverseCost()) {
      if (f.z.empty()) f.SelectedInverse(num_threads);
      for (size_t i = 0; i < pairs.size(); ++i) {
        solved[i] = in_pattern[i] && f.CovarianceFromSelectedInverse(
                                         pairs[i].first, pairs[i].second,
                                         &(*covariances)[i]);
      }
    }
  }
  std::vector<std::pair<std::pair<int, int>, int>> keyed;
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (!solved[i]) keyed.push_back({depth_key(pairs[i]), static_cast<int>(i)});
  }
  std::sort(keyed.begin(), keyed.end());
  const int num_batches =
      static_cast<int>((keyed.size() + batch_size - 1) / batch_size);
  const int threads = std::max(
      1, std::min(mcb::ResolveNumThreads(num_threads), num_batches));
  f.EnsureWorkspaces(threads);
  mcb::ParallelFor(0, num_batches, threads, [&](int thread, int batch) {
    const int begin = batch * batch_size;
    const int count =
        std::min(batch_size, static_cast<int>(keyed.size()) - begin);
    std::pair<int, int> batch_pairs[kBatch];
    Matrix batch_covariances[kBatch];
    for (int q = 0; q < count; ++q) {
      batch_pairs[q] = pairs[keyed[begin + q].second];
    }
    if (batch_size == 1) {
      f.template Solve<1>(batch_pairs, count, &f.workspaces[thread],
                          batch_covariances);
    } else {
      f.template Solve<kBatch>(batch_pairs, count, &f.workspaces[thread],
                               batch_covariances);
    }
    for (int q = 0; q < count; ++q) {
      (*covariances)[keyed[begin + q].second] = batch_covariances[q];
    }
  });
}

template class RelativePoseCovariance<CycleTraits2d>;
template class RelativePoseCovariance<CycleTraits3d>;

}  // namespace cbpgo
