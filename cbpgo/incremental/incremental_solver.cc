#include "cbpgo/incremental/incremental_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>

#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/cycle_based_solver.h"
#include "cbpgo/chi_square.h"
#include "cbpgo/ground_contraction.h"
#include "cbpgo/incremental/loop_closure_gate.h"
#include "cbpgo/objective.h"
#include "cbpgo/spanning_tree.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

using Clock = std::chrono::steady_clock;

// The basis repairs (mcb/incremental_cycle_basis.h) wait for this many loop
// closures: a repair rewrites old cycles, and rewritten cycles rebuild the
// SQP's cycle-space system (a new symbolic analysis, every cycle
// relinearized, a factorization), which a border of this many new cycles
// costs anyway (kMaxBorderCycles of cycle_based_solver.cc). Repaired at once,
// 1493 of city10000's 10688 loop closures rewrote the system.
constexpr int kRepairEvery = 16;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// IncrementalSolver::kGroundId given as a pose id.
std::string ReservedIdError() {
  return "pose id " + std::to_string(std::numeric_limits<int>::min()) +
         " is reserved for the ground";
}

// The batch CB-MCB options the SQP of every update runs with.
SolverOptions ToSolverOptions(const IncrementalSolverOptions& options) {
  SolverOptions sqp;
  sqp.method = Method::kCycleBasedMinimumBasis;
  sqp.max_num_iterations = options.max_num_iterations;
  sqp.step_tolerance = options.step_tolerance;
  sqp.constraint_tolerance = options.constraint_tolerance;
  sqp.globalization = options.globalization;
  sqp.polish_constraints = options.polish_constraints;
  sqp.predicted_convergence = options.predicted_convergence;
  sqp.num_threads = options.num_threads;
  sqp.max_memory_bytes = options.max_memory_bytes;
  sqp.iteration_callback = options.iteration_callback;
  return sqp;
}

}  // namespace

bool IncrementalSolverOptions::IsValid(std::string* error) const {
  if (rebuild_basis_every < 0) {
    *error = "rebuild_basis_every must be >= 0";
    return false;
  }
  if (num_threads < 0) {
    *error = "num_threads must be >= 0";
    return false;
  }
  if (!(relinearization_ratio >= 0.0)) {
    *error = "relinearization_ratio must be >= 0";
    return false;
  }
  if (!(robust_confidence > 0.0 && robust_confidence < 1.0)) {
    *error = "robust_confidence must be in (0, 1)";
    return false;
  }
  if (!(robust_band >= 1.0) || !std::isfinite(robust_band)) {
    *error = "robust_band must be >= 1 and finite";
    return false;
  }
  if (!(robust_band_spread >= 0.0)) {
    *error = "robust_band_spread must be >= 0";
    return false;
  }
  if (robust_revise_every < 0) {
    *error = "robust_revise_every must be >= 0";
    return false;
  }
  if (max_memory_bytes <= 0) {
    *error = "max_memory_bytes must be positive";
    return false;
  }
  return ToSolverOptions(*this).IsValid(error);
}

std::string IncrementalSolverSummary::BriefReport() const {
  char line[256];
  std::snprintf(line, sizeof(line),
                "Incremental: %s, +%d poses +%d constraints (%d loop "
                "closures), %d iterations, f %.6e -> %.6e, |V| %d |E| %d nu "
                "%d, %.4f s",
                TerminationTypeToString(termination_type), num_new_poses,
                num_new_constraints, num_loop_closures, iterations,
                initial_cost, final_cost, num_vertices, num_edges, nu,
                total_seconds);
  return line;
}

std::string IncrementalSolverSummary::FullReport() const {
  std::string report = "cbpgo incremental update\n";
  char line[256];
  auto add = [&report, &line](const char* format, auto... values) {
    std::snprintf(line, sizeof(line), format, values...);
    report += line;
  };
  add("  %-28s %d poses, %d constraints, %d loop closures (%d kept out)\n",
      "new", num_new_poses, num_new_constraints, num_loop_closures,
      num_rejected);
  add("  %-28s %d vertices, %d edges, nu %d, %d pending constraints\n",
      "graph", num_vertices, num_edges, nu, num_pending_constraints);
  add("  %-28s weight %lld%s, %d cycles repaired\n", "cycle basis",
      static_cast<long long>(cycle_basis_total_weight),
      basis_rebuilt ? " (exact rebuild)" : "", num_basis_repairs);
  add("  %-28s %s, %d iterations\n", "SQP",
      optimized ? "ran" : "not needed (no new cycle)", iterations);
  add("  %-28s %.9e -> %.9e\n", "cost f", initial_cost, final_cost);
  add("  %-28s %.3e\n", "max cycle residual", max_constraint_residual);
  add("  %-28s basis %.6f, SQP %.6f, total %.6f\n", "time (s)",
      basis_seconds, sqp_seconds, total_seconds);
  add("  %-28s %s\n", "termination", TerminationTypeToString(termination_type));
  if (!message.empty()) report += "  message: " + message + "\n";
  return report;
}

template <int kDimension>
struct IncrementalSolver<kDimension>::Impl {
  using Traits =
      std::conditional_t<kDimension == 2, CycleTraits2d, CycleTraits3d>;
  using Group = typename Traits::Group;

  explicit Impl(const IncrementalSolverOptions& o)
      : options(o),
        sqp_options(ToSolverOptions(o)),
        basis(o.repair_cycle_basis, /*defer_repairs=*/true),
        gate_quantile(ChiSquareQuantile(o.robust_confidence,
                                        Traits::kTangentSize)) {}

  static constexpr int kGround = IncrementalSolver::kGroundId;

  // False if the constraint cannot enter a solve (the reason in *error):
  // a user's (Validate: no ground id) or in its ground form (ValidateTerm).
  static bool Validate(const Constraint& c, std::string* error);
  static bool ValidateTerm(const Constraint& c, std::string* error);
  // The first pose of the graph, its root.
  void AddAnchor(int id, const Pose& pose);
  // A validated constraint (in its ground form) joins the graph now, if an
  // endpoint is in it, or waits.
  void Add(const Constraint& c, int arrival);
  // Why `id` cannot be a new pose ("" if it can).
  std::string NewPoseError(int id) const;
  // The pose `id` is held at, or nullptr if it is free.
  const Pose* FixedPose(int id) const;
  bool grounded() const { return vertex_index.count(kGround) > 0; }
  // The pose of a vertex of the graph; the ground is at the identity.
  Pose PoseOf(int id) const { return id == kGround ? Pose() : poses.at(id); }
  // The ground was composed at `ground` in the anchor's frame: every pose
  // moves to the world frame (the ground at the identity), the anchor's
  // with them, and the fixed poses join poses().
  void ToWorldFrame(const Pose& ground);
  // The constraint joins the graph (an endpoint is in it), unless it is a
  // loop closure the robust gate keeps out.
  void Insert(const Constraint& c, int arrival);
  // The robust gate: loop closure c's chi2 (loop_closure_gate.h) between
  // basis vertices begin and end.
  double GateChiSquare(const Constraint& c, int begin, int end,
                       double* spread = nullptr);
  // Constraints waiting for `id`, now that it is in the graph.
  void JoinPending(int id);
  void FillState(IncrementalSolverSummary* summary) const;
  bool Rebuild(std::string* error);
  // Robust mode: the batch robust pipeline (robust/robust_solver.h) on
  // every loop closure the gate has met; where it keeps another set, the
  // graph is rebuilt from that set (the gate's decisions revised) and
  // *rebuilt is true.
  bool Revise(bool* rebuilt, std::string* error);

  const IncrementalSolverOptions options;
  const SolverOptions sqp_options;
  Constraints constraints;   // in the order they joined
  std::vector<int> constraint_arrivals;  // of each (AddConstraint/AddPrior)
  std::vector<Pose> relative;  // T_k, one per constraint
  SpanningTree tree;         // grown: each new pose's first constraint
  mcb::IncrementalCycleBasis basis;
  // The SQP with its state kept across updates (made at the first solve).
  std::unique_ptr<PersistentCycleBasedSolver<kDimension>> sqp;
  // Old cycles changed since the last solve (repair or rebuild).
  bool cycles_rewritten = false;
  int repairs_at_last_solve = 0;
  std::unordered_map<int, int> vertex_index;  // id -> basis vertex
  Poses poses;
  Poses guesses;  // AddPose'd, not yet in the graph
  Pose anchor_pose;
  bool has_anchor = false;
  // AddFixedPose'd poses; in poses() too once the ground is in the graph,
  // which never holds the ground itself (PoseOf).
  Poses fixed;
  typename Poses::const_iterator newest;
  // Constraints with no endpoint in the graph (and their arrivals), by
  // endpoint id.
  Constraints pending;
  std::vector<int> pending_arrival;
  std::vector<char> pending_joined;
  std::unordered_map<int, std::vector<int>> pending_at;
  int num_pending = 0;

  // AddConstraint and AddPrior calls so far; the robust gate's rejections.
  int arrivals = 0;
  const double gate_quantile;  // of chi2(d) at robust_confidence
  Constraints rejected;
  std::vector<int> rejected_arrivals;
  std::vector<double> rejected_chi_squares;
  int new_rejected = 0;

  bool needs_solve = false;
  int closures_since_rebuild = 0;
  int gated_since_revision = 0;  // loop closures the gate decided on
  bool revising = false;         // Revise() rebuilding: the gate is off
  int repairs_at_last_update = 0;  // basis.num_repairs() then
  double cost = 0.0;
  // Counts of the update in progress.
  int new_poses = 0;
  int new_constraints = 0;
  int new_closures = 0;
};

template <int kDimension>
bool IncrementalSolver<kDimension>::Impl::Validate(const Constraint& c,
                                                   std::string* error) {
  if (c.id_begin == kGround || c.id_end == kGround) {
    *error = ReservedIdError();
    return false;
  }
  return ValidateTerm(c, error);
}

template <int kDimension>
bool IncrementalSolver<kDimension>::Impl::ValidateTerm(const Constraint& c,
                                                       std::string* error) {
  const Group z = Traits::Measurement(c);
  if (!z.Log().allFinite()) {
    *error = "the measurement is not finite";
    return false;
  }
  // The SQP's own edge term: the check it would make when solving.
  return EdgeLinearization<Traits>::Create(z, c.information, error) !=
         nullptr;
}

template <int kDimension>
void IncrementalSolver<kDimension>::Impl::Insert(const Constraint& c,
                                                 int arrival) {
  const int k = static_cast<int>(constraints.size());
  const auto begin = vertex_index.find(c.id_begin);
  const auto end = vertex_index.find(c.id_end);
  CHECK(begin != vertex_index.end() || end != vertex_index.end());
  if (options.robust && !revising && begin != vertex_index.end() &&
      end != vertex_index.end()) {
    double spread = 0.0;
    const double chi2 = GateChiSquare(c, begin->second, end->second, &spread);
    // Within the quantile, or within the band on a sharp prediction
    // (IncrementalSolverOptions::robust_band). An edge to the ground (a
    // prior, or a constraint on a fixed pose) closes a cycle through the
    // ground, and where the Schur complement of the priors' free rotations
    // is lost to round-off (chi2 +inf: 3 of the 100 priors of the graph in
    // GateChiSquare) the gate cannot tell; the edge joins, and the
    // revisions (the batch pipeline's vertex-based tests) decide on it.
    const bool on_ground = c.id_begin == kGround || c.id_end == kGround;
    const bool pass =
        chi2 <= gate_quantile ||
        (chi2 <= options.robust_band * gate_quantile &&
         spread <= options.robust_band_spread) ||
        (on_ground && std::isinf(chi2));
    VLOG(2) << "robust gate: " << c.id_begin << " -> " << c.id_end
            << " (arrival " << arrival << ", nu " << basis.cycles().size()
            << "): chi2 " << chi2 << " against " << gate_quantile
            << ", spread " << spread << (pass ? ": in" : ": out");
    ++gated_since_revision;
    if (!pass) {
      rejected.push_back(c);
      rejected_arrivals.push_back(arrival);
      rejected_chi_squares.push_back(chi2);
      ++new_rejected;
      return;
    }
  }
  constraints.push_back(c);
  constraint_arrivals.push_back(arrival);
  relative.push_back(Traits::ToPose(Traits::Measurement(c)));
  ++new_constraints;
  if (begin != vertex_index.end() && end != vertex_index.end()) {
    // A loop closure: one new cycle (Sec. V). Its residual at the current
    // poses is what the SQP has to remove.
    bool new_cycle = false;
    basis.AddEdge(begin->second, end->second, 1, &new_cycle);
    CHECK(new_cycle);
    needs_solve = true;
    ++new_closures;
    ++closures_since_rebuild;
    const auto r = EdgeResidual(PoseOf(c.id_begin), PoseOf(c.id_end), c);
    cost += r.dot(c.information * r);
    return;
  }
  // A new pose: T_k = Z_k is optimal and nothing else moves.
  const bool forward = begin != vertex_index.end();
  const int parent = forward ? c.id_begin : c.id_end;
  const int child = forward ? c.id_end : c.id_begin;
  const int index = basis.AddVertex();
  vertex_index.emplace(child, index);
  // Oriented id_begin -> id_end, as T_k = T_begin^-1 T_end (types.h).
  const int parent_index = vertex_index.at(parent);
  basis.AddEdge(forward ? parent_index : index, forward ? index : parent_index,
                1, nullptr);
  tree.edges.push_back({k, parent, child, forward});
  tree.vertex_ids.insert(std::upper_bound(tree.vertex_ids.begin(),
                                          tree.vertex_ids.end(), child),
                         child);
  tree.component_sizes = {static_cast<int>(tree.vertex_ids.size())};
  const Group z = Traits::Measurement(c);
  const Group pose = Traits::ToGroup(PoseOf(parent)) *
                     (forward ? z : z.Inverse());
  if (child == kGround) {
    ToWorldFrame(Traits::ToPose(pose));
  } else {
    newest = poses.insert_or_assign(child, Traits::ToPose(pose)).first;
    guesses.erase(child);
    ++new_poses;
  }
  JoinPending(child);
}

template <int kDimension>
void IncrementalSolver<kDimension>::Impl::ToWorldFrame(const Pose& ground) {
  const Group to_world = Traits::ToGroup(ground).Inverse();
  for (auto& [id, pose] : poses) {
    if (fixed.count(id) == 0) {
      pose = Traits::ToPose(to_world * Traits::ToGroup(pose));
    }
  }
  anchor_pose = Traits::ToPose(to_world * Traits::ToGroup(anchor_pose));
  for (const auto& [id, pose] : fixed) {
    const auto [it, joined] = poses.emplace(id, pose);
    if (joined) {
      newest = it;
      ++new_poses;
    }
  }
}

template <int kDimension>
void IncrementalSolver<kDimension>::Impl::AddAnchor(int id, const Pose& pose) {
  has_anchor = true;
  anchor_pose = pose;
  vertex_index.emplace(id, basis.AddVertex());
  tree.root_id = id;
  tree.vertex_ids = {id};
  tree.component_sizes = {1};
  newest = poses.end();
  if (id != kGround) {
    newest = poses.emplace(id, pose).first;
    ++new_poses;
  }
}

template <int kDimension>
std::string IncrementalSolver<kDimension>::Impl::NewPoseError(int id) const {
  if (id == kGround) return ReservedIdError();
  if (vertex_index.count(id) > 0 || guesses.count(id) > 0 ||
      fixed.count(id) > 0) {
    return "pose " + std::to_string(id) + " was already added";
  }
  return "";
}

template <int kDimension>
const typename IncrementalSolver<kDimension>::Pose*
IncrementalSolver<kDimension>::Impl::FixedPose(int id) const {
  const auto it = fixed.find(id);
  return it == fixed.end() ? nullptr : &it->second;
}

template <int kDimension>
void IncrementalSolver<kDimension>::Impl::Add(const Constraint& c,
                                              int arrival) {
  if (!has_anchor) AddAnchor(c.id_begin, Pose());
  if (vertex_index.count(c.id_begin) > 0 || vertex_index.count(c.id_end) > 0) {
    Insert(c, arrival);
    return;
  }
  const int p = static_cast<int>(pending.size());
  pending.push_back(c);
  pending_arrival.push_back(arrival);
  pending_joined.push_back(0);
  pending_at[c.id_begin].push_back(p);
  if (c.id_end != c.id_begin) pending_at[c.id_end].push_back(p);
  ++num_pending;
}

template <int kDimension>
double IncrementalSolver<kDimension>::Impl::GateChiSquare(const Constraint& c,
                                                          int begin, int end,
                                                          double* spread) {
  // The free function (the member of the same name is the public query).
  // A loop closure's cycle avoids the ground where it can: the prediction
  // is the same through any path (every old cycle is closed and conditioned
  // on), but a path through two priors carries their free rotations (GPS:
  // information 1e-6, a covariance of 1e8 at a lever arm of 10 m), and the
  // Schur complement that removes them again lost its positive definiteness
  // to round-off (a 1000-pose 2D graph with a prior on every 10th pose: 30
  // true loop closures and 39 priors kept out, 53x f*).
  const auto ground = vertex_index.find(kGround);
  const int avoid = ground == vertex_index.end() ? -1 : ground->second;
  return cbpgo::LoopClosureChiSquare<Traits>(
      c, basis.ShortestPath(begin, end, avoid), relative, constraints,
      sqp == nullptr ? nullptr : sqp->system(), spread);
}

template <int kDimension>
void IncrementalSolver<kDimension>::Impl::JoinPending(int id) {
  const auto waiting = pending_at.find(id);
  if (waiting == pending_at.end()) return;
  const std::vector<int> indices = std::move(waiting->second);
  pending_at.erase(waiting);
  for (const int p : indices) {
    if (pending_joined[p]) continue;  // via its other endpoint
    pending_joined[p] = 1;
    --num_pending;
    Insert(pending[p], pending_arrival[p]);  // may add poses, which join theirs
  }
}

template <int kDimension>
void IncrementalSolver<kDimension>::Impl::FillState(
    IncrementalSolverSummary* summary) const {
  summary->num_vertices = static_cast<int>(poses.size());
  summary->num_edges = static_cast<int>(constraints.size());
  summary->nu = static_cast<int>(basis.cycles().size());
  summary->num_pending_constraints = num_pending;
  summary->cycle_basis_total_weight = basis.total_weight();
  summary->num_new_poses = new_poses;
  summary->num_new_constraints = new_constraints;
  summary->num_loop_closures = new_closures;
  summary->num_rejected = new_rejected;
  summary->num_basis_repairs = basis.num_repairs() - repairs_at_last_update;
  summary->final_cost = cost;
}

template <int kDimension>
bool IncrementalSolver<kDimension>::Impl::Rebuild(std::string* error) {
  mcb::MinimumCycleBasisOptions mcb_options;
  mcb_options.num_threads = options.num_threads;
  mcb_options.max_memory_bytes = options.max_memory_bytes;
  if (!basis.Rebuild(mcb_options, error)) return false;
  closures_since_rebuild = 0;
  cycles_rewritten = true;
  return true;
}

template <int kDimension>
bool IncrementalSolver<kDimension>::Impl::Revise(bool* rebuilt,
                                                 std::string* error) {
  gated_since_revision = 0;
  *rebuilt = false;
  // Every loop closure met so far with every edge of the graph, in arrival
  // order (the pipeline's tree is the odometry of that order).
  Constraints all = constraints;
  std::vector<int> arrival_of = constraint_arrivals;
  all.insert(all.end(), rejected.begin(), rejected.end());
  arrival_of.insert(arrival_of.end(), rejected_arrivals.begin(),
                    rejected_arrivals.end());
  std::vector<int> by_arrival(all.size());
  for (size_t i = 0; i < by_arrival.size(); ++i) {
    by_arrival[i] = static_cast<int>(i);
  }
  std::sort(by_arrival.begin(), by_arrival.end(),
            [&](int a, int b) { return arrival_of[a] < arrival_of[b]; });
  Constraints sorted;
  for (const int i : by_arrival) sorted.push_back(all[i]);
  SolverOptions batch;
  batch.method = Method::kCycleBasedMinimumBasis;
  batch.robust.enabled = true;
  batch.num_threads = options.num_threads;
  batch.max_memory_bytes = options.max_memory_bytes;
  Poses estimate;
  SolverSummary summary;
  if (!Solve(batch, sorted, &estimate, &summary) ||
      !summary.IsSolutionUsable()) {
    *error = "robust revision: " + summary.message;
    return false;
  }
  std::vector<char> out(sorted.size(), 0);
  for (const int k : summary.rejected_edges) {
    if (k >= 0 && k < static_cast<int>(out.size())) out[k] = 1;
  }
  bool same = true;
  for (size_t j = 0; j < sorted.size(); ++j) {
    const bool was_out = by_arrival[j] >= static_cast<int>(constraints.size());
    if (was_out != static_cast<bool>(out[j])) {
      VLOG(1) << "robust revision: " << sorted[j].id_begin << " -> "
              << sorted[j].id_end << (was_out ? " joins" : " leaves");
      same = false;
    }
  }
  if (same) return true;
  // Rebuilt from the anchor with the kept set, in arrival order, at the
  // pipeline's relative poses; the next solve starts there.
  const int newest_id = newest == poses.end() ? kGround : newest->first;
  const int counts[3] = {new_poses, new_constraints, new_closures};
  Constraints kept_out;
  std::vector<int> kept_out_arrivals;
  std::vector<double> kept_out_chi2;
  for (size_t j = 0; j < sorted.size(); ++j) {
    if (!out[j]) continue;
    kept_out.push_back(sorted[j]);
    kept_out_arrivals.push_back(arrival_of[by_arrival[j]]);
    kept_out_chi2.push_back(std::numeric_limits<double>::quiet_NaN());
  }
  const int root = tree.root_id;
  sqp.reset();  // it refers to the constraints, the tree and the basis
  constraints.clear();
  constraint_arrivals.clear();
  relative.clear();
  tree = SpanningTree();
  basis = mcb::IncrementalCycleBasis(options.repair_cycle_basis,
                                     /*defer_repairs=*/true);
  vertex_index.clear();
  cost = 0.0;
  AddAnchor(root, anchor_pose);
  revising = true;  // the pipeline has decided: no gate
  for (size_t j = 0; j < sorted.size(); ++j) {
    if (!out[j]) Add(sorted[j], arrival_of[by_arrival[j]]);
  }
  revising = false;
  for (size_t k = 0; k < constraints.size(); ++k) {
    const auto a = estimate.find(constraints[k].id_begin);
    const auto b = estimate.find(constraints[k].id_end);
    if (a == estimate.end() || b == estimate.end()) continue;
    relative[k] = Traits::ToPose(Traits::ToGroup(a->second).Inverse() *
                                 Traits::ToGroup(b->second));
  }
  rejected = std::move(kept_out);
  rejected_arrivals = std::move(kept_out_arrivals);
  rejected_chi_squares = std::move(kept_out_chi2);
  needs_solve = true;
  cycles_rewritten = true;
  repairs_at_last_solve = repairs_at_last_update = 0;
  closures_since_rebuild = 0;
  new_poses = counts[0];
  new_constraints = counts[1];
  new_closures = counts[2];
  newest = poses.find(newest_id);
  *rebuilt = true;
  return true;
}

template <int kDimension>
IncrementalSolver<kDimension>::IncrementalSolver(
    const IncrementalSolverOptions& options) {
  std::string error;
  CHECK(options.IsValid(&error)) << error;
  impl_ = std::make_unique<Impl>(options);
}

template <int kDimension>
IncrementalSolver<kDimension>::~IncrementalSolver() = default;

template <int kDimension>
bool IncrementalSolver<kDimension>::AddPose(int id, const Pose& guess,
                                            std::string* error) {
  Impl& s = *impl_;
  *error = s.NewPoseError(id);
  if (!error->empty()) return false;
  if (s.has_anchor) {
    s.guesses.emplace(id, guess);
    return true;
  }
  s.AddAnchor(id, guess);
  return true;
}

template <int kDimension>
bool IncrementalSolver<kDimension>::AddFixedPose(int id, const Pose& pose,
                                                 std::string* error) {
  Impl& s = *impl_;
  *error = s.NewPoseError(id);
  if (!error->empty()) return false;
  if (s.pending_at.count(id) > 0) {
    *error = "pose " + std::to_string(id) +
             " has constraints already: fix it before the first one";
    return false;
  }
  // The first pose is fixed: the ground is the anchor, at the identity.
  if (!s.has_anchor) s.AddAnchor(kGroundId, Pose());
  s.fixed.emplace(id, pose);
  if (s.grounded()) {
    s.newest = s.poses.emplace(id, pose).first;
    ++s.new_poses;
  }
  return true;
}

template <int kDimension>
bool IncrementalSolver<kDimension>::AddConstraint(const Constraint& c,
                                                  std::string* error) {
  Impl& s = *impl_;
  std::string why;
  if (!Impl::Validate(c, &why)) {
    *error = "constraint " + std::to_string(c.id_begin) + " -> " +
             std::to_string(c.id_end) + ": " + why;
    return false;
  }
  s.Add(ContractTerm(c, s.FixedPose(c.id_begin), s.FixedPose(c.id_end),
                     kGroundId),
        s.arrivals++);
  return true;
}

template <int kDimension>
bool IncrementalSolver<kDimension>::AddPrior(const Prior& prior,
                                             std::string* error) {
  Impl& s = *impl_;
  const Constraint c = ContractTerm(prior, s.FixedPose(prior.id), kGroundId);
  std::string why;
  if (prior.id == kGroundId) why = ReservedIdError();
  if (!why.empty() || !Impl::ValidateTerm(c, &why)) {
    *error = "prior on " + std::to_string(prior.id) + ": " + why;
    return false;
  }
  s.Add(c, s.arrivals++);
  return true;
}

template <int kDimension>
bool IncrementalSolver<kDimension>::Optimize(
    IncrementalSolverSummary* summary) {
  CHECK(summary != nullptr);
  Impl& s = *impl_;
  const auto start = Clock::now();
  *summary = IncrementalSolverSummary();
  summary->termination_type = TerminationType::CONVERGENCE;
  const int rebuild_every = s.options.rebuild_basis_every;
  if (rebuild_every > 0 && s.closures_since_rebuild >= rebuild_every) {
    const auto basis_start = Clock::now();
    std::string error;
    if (!s.Rebuild(&error)) {
      summary->termination_type = TerminationType::INVALID_INPUT;
      summary->message = error;
      s.FillState(summary);
      return false;
    }
    summary->basis_rebuilt = true;
    summary->basis_seconds = SecondsSince(basis_start);
  }
  if (s.options.robust && s.options.robust_revise_every > 0 &&
      s.gated_since_revision >= s.options.robust_revise_every) {
    std::string error;
    if (!s.Revise(&summary->revised, &error)) {
      summary->termination_type = TerminationType::INVALID_INPUT;
      summary->message = error;
      s.FillState(summary);
      return false;
    }
  }
  // One pending repair per loop closure since the last (a rebuild drops them).
  if (s.basis.num_pending_repairs() >= kRepairEvery) s.basis.RepairPending();
  summary->initial_cost = s.cost;
  if (s.needs_solve) {
    const auto sqp_start = Clock::now();
    SolverSummary& sqp = summary->sqp_summary;
    if (s.sqp == nullptr) {
      s.sqp = std::make_unique<PersistentCycleBasedSolver<kDimension>>(
          s.sqp_options,
          s.options.relinearization_ratio * s.options.step_tolerance,
          s.constraints,
          s.tree, s.basis.cycles());
    }
    const bool rewritten = s.cycles_rewritten ||
                           s.basis.num_repairs() != s.repairs_at_last_solve;
    s.cycles_rewritten = false;
    s.repairs_at_last_solve = s.basis.num_repairs();
    const bool ok = s.sqp->Solve(rewritten, s.anchor_pose, &s.relative,
                                 &s.poses, &sqp);
    // The poses are composed from the anchor: back to the world frame.
    const auto ground = s.poses.find(Impl::kGround);
    if (ground != s.poses.end()) {
      const Pose ground_pose = ground->second;
      s.poses.erase(ground);
      if (s.tree.root_id != Impl::kGround) s.ToWorldFrame(ground_pose);
    }
    summary->sqp_seconds = SecondsSince(sqp_start);
    if (!ok) {
      summary->termination_type = TerminationType::INVALID_INPUT;
      summary->message = sqp.message;
      s.FillState(summary);
      return false;
    }
    summary->optimized = true;
    summary->iterations = sqp.iterations;
    summary->max_constraint_residual = sqp.max_constraint_residual;
    summary->termination_type = sqp.termination_type;
    summary->message = sqp.message;
    s.cost = sqp.final_cost;
    s.needs_solve = false;
  } else {
    summary->message = "no new cycle: the estimate is the optimum";
  }
  s.FillState(summary);
  s.new_poses = s.new_constraints = s.new_closures = s.new_rejected = 0;
  s.repairs_at_last_update = s.basis.num_repairs();
  summary->total_seconds = SecondsSince(start);
  return true;
}

template <int kDimension>
bool IncrementalSolver<kDimension>::Update(const Constraints& new_constraints,
                                           const Poses& new_guesses,
                                           IncrementalSolverSummary* summary) {
  CHECK(summary != nullptr);
  const auto start = Clock::now();
  Impl& s = *impl_;
  auto reject = [summary, &s](const std::string& message) {
    *summary = IncrementalSolverSummary();
    summary->termination_type = TerminationType::INVALID_INPUT;
    summary->message = message;
    s.FillState(summary);
    return false;
  };
  for (const auto& [id, guess] : new_guesses) {
    const std::string why = s.NewPoseError(id);
    if (!why.empty()) return reject(why);
  }
  for (size_t i = 0; i < new_constraints.size(); ++i) {
    std::string why;
    if (!Impl::Validate(new_constraints[i], &why)) {
      return reject("new constraint " + std::to_string(i) + " (" +
                    std::to_string(new_constraints[i].id_begin) + " -> " +
                    std::to_string(new_constraints[i].id_end) + "): " + why);
    }
  }
  std::string error;
  for (const auto& [id, guess] : new_guesses) CHECK(AddPose(id, guess, &error));
  for (const Constraint& c : new_constraints) CHECK(AddConstraint(c, &error));
  const bool ok = Optimize(summary);
  summary->total_seconds = SecondsSince(start);
  return ok;
}

template <int kDimension>
bool IncrementalSolver<kDimension>::LoopClosureChiSquare(const Constraint& c,
                                                         double* chi2,
                                                         std::string* error,
                                                         double* spread) {
  Impl& s = *impl_;
  std::string why;
  if (!Impl::Validate(c, &why)) {
    *error = why;
    return false;
  }
  const Constraint term = ContractTerm(c, s.FixedPose(c.id_begin),
                                       s.FixedPose(c.id_end), kGroundId);
  const auto begin = s.vertex_index.find(term.id_begin);
  const auto end = s.vertex_index.find(term.id_end);
  if (begin == s.vertex_index.end() || end == s.vertex_index.end()) {
    *error = "constraint " + std::to_string(c.id_begin) + " -> " +
             std::to_string(c.id_end) + ": an endpoint is not in the graph";
    return false;
  }
  *chi2 = s.GateChiSquare(term, begin->second, end->second, spread);
  return true;
}

template <int kDimension>
bool IncrementalSolver<kDimension>::ReviseLoopClosures(
    IncrementalSolverSummary* summary) {
  CHECK(summary != nullptr);
  std::string error;
  bool revised = false;
  if (impl_->options.robust && !impl_->Revise(&revised, &error)) {
    *summary = IncrementalSolverSummary();
    summary->termination_type = TerminationType::INVALID_INPUT;
    summary->message = error;
    impl_->FillState(summary);
    return false;
  }
  const bool ok = Optimize(summary);
  summary->revised = revised;
  return ok;
}

template <int kDimension>
bool IncrementalSolver<kDimension>::RebuildCycleBasis(std::string* error) {
  return impl_->Rebuild(error);
}

template <int kDimension>
const typename IncrementalSolver<kDimension>::Poses&
IncrementalSolver<kDimension>::poses() const {
  return impl_->poses;
}

template <int kDimension>
const typename IncrementalSolver<kDimension>::Pose&
IncrementalSolver<kDimension>::NewestPose() const {
  CHECK(impl_->has_anchor && impl_->newest != impl_->poses.end())
      << "no pose yet";
  return impl_->newest->second;
}

template <int kDimension>
int IncrementalSolver<kDimension>::newest_id() const {
  CHECK(impl_->has_anchor && impl_->newest != impl_->poses.end())
      << "no pose yet";
  return impl_->newest->first;
}

template <int kDimension>
bool IncrementalSolver<kDimension>::GetPose(int id, Pose* pose) const {
  const auto it = impl_->poses.find(id);
  if (it == impl_->poses.end()) return false;
  *pose = it->second;
  return true;
}

template <int kDimension>
const typename IncrementalSolver<kDimension>::Constraints&
IncrementalSolver<kDimension>::constraints() const {
  return impl_->constraints;
}

template <int kDimension>
const std::vector<typename IncrementalSolver<kDimension>::Pose>&
IncrementalSolver<kDimension>::relative_poses() const {
  return impl_->relative;
}

template <int kDimension>
const mcb::IncrementalCycleBasis&
IncrementalSolver<kDimension>::cycle_basis() const {
  return impl_->basis;
}

template <int kDimension>
double IncrementalSolver<kDimension>::cost() const {
  return impl_->cost;
}

template <int kDimension>
int IncrementalSolver<kDimension>::num_pending_constraints() const {
  return impl_->num_pending;
}

template <int kDimension>
const typename IncrementalSolver<kDimension>::Constraints&
IncrementalSolver<kDimension>::rejected_constraints() const {
  return impl_->rejected;
}

template <int kDimension>
const std::vector<int>& IncrementalSolver<kDimension>::rejected_arrivals()
    const {
  return impl_->rejected_arrivals;
}

template <int kDimension>
const std::vector<double>&
IncrementalSolver<kDimension>::rejected_chi_squares() const {
  return impl_->rejected_chi_squares;
}

template class IncrementalSolver<2>;
template class IncrementalSolver<3>;

}  // namespace cbpgo
