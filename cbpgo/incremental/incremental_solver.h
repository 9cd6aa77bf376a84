// cbpgo::IncrementalSolver — online pose graph optimization in the cycle
// space: poses and constraints arrive one by one (a robot's front end), the
// estimate is kept at the optimum of the graph so far.
//
//   cbpgo::IncrementalSolverOptions options;
//   cbpgo::IncrementalSolver3d solver(options);
//   cbpgo::IncrementalSolverSummary summary;
//   solver.AddPose(0, Pose3d(), &error);        // the anchor, held fixed
//   for (each arrival) {
//     if (!solver.Update(new_constraints, new_guesses, &summary)) {
//       LOG(ERROR) << summary.message;          // rejected, nothing changed
//     }
//     use(solver.NewestPose());                 // O(1)
//   }
//   const MapOfPoses& map = solver.poses();     // the whole map, no copy
//
// Why the cycle space suits it (Sec. V of the paper): the variables are the
// relative poses T_k of the edges, constrained to compose to the identity
// around the cycles of a basis (Eq. (4)). A constraint that brings a new
// pose (odometry) adds a variable and no cycle: at the optimum T_k = Z_k,
// its residual is 0 and no other variable moves, so the new pose is the
// parent's composed with the measurement, O(1), and the estimate stays the
// optimum without solving. A constraint between two poses of the graph (a
// loop closure) adds one cycle (mcb/incremental_cycle_basis.h); the SQP of
// cycle_based_solver.h then runs on the grown basis, warm-started at the
// last optimum with the new edge at its measurement — every old cycle is
// closed there (to the constraint tolerance), only the new one is violated —
// until the batch stopping rule holds (step and cycle residuals below the
// tolerances), so the estimate is the batch optimum of the graph so far.
//
// The anchor (gauge) is the first pose added (AddPose), or id_begin of the
// first constraint at the identity when AddConstraint comes first; it keeps
// its pose, as the smallest id does in Solve(). A replay in id order thus
// has Solve()'s anchor. The graph grows from the anchor: a constraint with
// neither endpoint in the anchor's component waits (pending) until one is;
// a pose added by AddPose joins when a constraint reaches it, and its guess
// is then replaced by the composed pose (CB starts from the measurements,
// Sec. IX).
//
// Fixed poses and priors (FIX and EDGE_SE3_PRIOR / EDGE_SE2_PRIOR lines) are
// one ground vertex, as in Solve() (ground_contraction.h): the world frame at
// the identity, into which every fixed pose is contracted; a constraint on a
// fixed pose becomes a constraint on the ground as it arrives, a prior a
// constraint ground -> pose. Until the ground is reached the graph keeps the
// anchor's frame; once it is (the first prior or fixed pose in the graph),
// the estimate is in the world frame, the batch optimum of the same terms.
// Robust losses are not supported; options.robust gates the loop closures
// as they arrive.
//
// Memory in a long-running process: the factor of N is replaced as the graph
// grows, and glibc's default (dynamic) mmap threshold can leave the freed
// factors' pages resident in the heap (sphere2500's replay: peak RSS 1.97x a
// batch solve). cbpgo_incremental fixes the threshold with
// mallopt(M_MMAP_THRESHOLD, 1 << 20); a host process can do the same, or set
// MALLOC_MMAP_THRESHOLD_=1048576 (docs/incremental.md, section 7).

#ifndef CBPGO_INCREMENTAL_INCREMENTAL_SOLVER_H_
#define CBPGO_INCREMENTAL_INCREMENTAL_SOLVER_H_

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cbpgo/mcb/incremental_cycle_basis.h"
#include "cbpgo/solver.h"
#include "cbpgo/types.h"

namespace cbpgo {

struct IncrementalSolverOptions {
  // The SQP and its stopping rule, as SolverOptions (batch CB-MCB).
  int max_num_iterations = 50;
  double step_tolerance = 1e-3;
  double constraint_tolerance = 1e-3;
  bool globalization = true;
  // Off here (on in SolverOptions): the poses are composed along the tree
  // and f is theirs, so closing every cycle to 1e-10 after each update does
  // not change them (intel, smallGrid3D and city10000's first 4000 poses:
  // the same SQP iterations and f to 10 digits without it), yet it was a
  // quarter of the solves with the factor. relative_poses() then close the
  // cycles to constraint_tolerance.
  bool polish_constraints = false;
  // SolverOptions::predicted_convergence: an update stops after a full step
  // shorter than sqrt(step_tolerance) with the cycles closed, instead of
  // taking one more step to certify it (the next update starts from there).
  // Measured (docs/incremental.md section 9): 23-45% fewer SQP iterations,
  // 0.64-0.83x the replay time on five graphs (one of city10000's runs
  // 1.03x, the other 0.69x); in the benchmark's nine
  // replays prefix gaps <= 1.7e-4 (the issue allows 1e-3; <= 6e-8 before)
  // and final f within 1e-5 of f*.
  bool predicted_convergence = true;
  // Threads of the SQP's linearization and assembly. 1 by default: one
  // update is a small problem, where starting threads costs more than it
  // saves. 0 = all cores.
  int num_threads = 1;
  int64_t max_memory_bytes = int64_t{16} << 30;
  // Fluid relinearization (cycle_based_solver.h, PersistentCycleBasedSolver):
  // an edge's Jacobian is recomputed only once its relative pose has moved
  // more than relinearization_ratio * step_tolerance (tangent norm) since its
  // last linearization; residuals are always exact. Relative to the step
  // tolerance, so that the inexact QP step stays below the stopping rule's
  // resolution whatever the tolerance. 0: every edge and cycle in every
  // iteration (the batch SQP's iterates). Measured (docs/incremental.md,
  // sections 2 and 14): at 3, the replays of MIT, intel, kitti_00,
  // manhattan, smallGrid3D and sphere2500's first 1000 poses end within
  // 1.03e-5 of f* and 7e-5 of every checked prefix's optimum, as at 0.1,
  // in 0.63-0.70x the time on the 3D graphs; at 10, MIT's final f rose to
  // 1.3e-4 above f*.
  double relinearization_ratio = 3.0;

  // The cycle basis (mcb/incremental_cycle_basis.h): repair old cycles
  // through the new loop closures (deferred: once per 16 of them, each
  // repair rewrites the SQP's system); and an exact minimum cycle basis
  // (Algorithm 1) every `rebuild_basis_every` loop closures (0: only on
  // RebuildCycleBasis()). Repairs alone let the weight drift: 1.106 x the
  // exact MCB's on city10000, 1.072 on manhattan (20 checkpoints); every
  // 200 closures: 1.025 and 1.028, and the shorter basis made city10000's
  // replay faster, not slower (349 s against 418 s; docs/incremental.md).
  bool repair_cycle_basis = true;
  int rebuild_basis_every = 200;

  // Robust mode: every loop closure (a constraint that closes a cycle) is
  // tested before it enters the basis, against the estimate's
  // prediction of it (incremental/loop_closure_gate.h): it joins if its
  // chi2 is within the chi2(d) quantile q of robust_confidence, or within
  // robust_band * q on a sharp prediction (PredictionSpread, the
  // prediction's covariance over the loop closure's own noise, at most
  // robust_band_spread); otherwise it is kept out (rejected_constraints())
  // and not tested again. The edges that bring new poses (odometry) are
  // trusted: nothing predicts them. A prior, and a constraint on a fixed
  // pose, that closes a cycle through the ground is a loop closure too (the
  // first one, which brings the ground, is trusted as odometry is); one
  // whose chi2 the gate cannot compute (the free rotations of GPS-like
  // priors, lost to round-off) joins, and the revisions decide on it. The
  // band is for stiff true loop closures, which a first-order test at the
  // last estimate finds just
  // beyond q: manhattan's (information 1e4) reach chi2 17-34 against
  // q = 16.3 at spreads of 3-13 (12 of its 1954 kept out without the band).
  // A wrong one that lands in the band does so on a loose prediction
  // (intel + 10 random: chi2 28.1 at spread 9050, then 35 true ones failed
  // against the estimate it bent; a 120-pose simulated graph: 22.1 at
  // spread 84, then 3 true ones). The stated information is taken at its
  // scale: dividing by the graph's variance factor kept out true ones on
  // intel, whose information is pessimistic (docs/incremental.md, section
  // 11).
  bool robust = false;
  double robust_confidence = 0.999;
  double robust_band = 2.0;
  double robust_band_spread = 20.0;
  // Every this many gate decisions (0: never), the batch robust pipeline
  // (SolverOptions::robust, robust/robust_solver.h) runs on every loop
  // closure met so far, and where it keeps another set than the gate's the
  // graph is rebuilt from its set, at its estimate: a wrong loop closure
  // the gate let in leaves, a true one it kept out joins.
  int robust_revise_every = 100;

  // Called after every SQP iteration of every update. Must not throw.
  std::function<void(const IterationSummary&)> iteration_callback;

  bool IsValid(std::string* error) const;
};

// What one Update() / Optimize() did, and the state after it.
struct IncrementalSolverSummary {
  // CONVERGENCE also when nothing had to be solved (no new cycle);
  // INVALID_INPUT: the update was rejected and the solver is unchanged.
  TerminationType termination_type = TerminationType::CONVERGENCE;
  std::string message;

  // This update.
  int num_new_poses = 0;        // poses that joined the graph
  int num_new_constraints = 0;  // constraints that joined the graph
  int num_loop_closures = 0;    // of them, those that added a cycle
  int num_rejected = 0;         // loop closures the robust gate kept out
  bool optimized = false;       // the SQP ran
  bool basis_rebuilt = false;   // an exact minimum cycle basis was computed
  bool revised = false;  // robust: the graph was rebuilt from a revision
  int num_basis_repairs = 0;    // cycles the repair replaced
  int iterations = 0;
  double initial_cost = 0.0;  // f before the SQP (new edges at Z_k)
  double final_cost = 0.0;    // f of the estimate after the update
  double max_constraint_residual = 0.0;
  double basis_seconds = 0.0;
  double sqp_seconds = 0.0;
  double total_seconds = 0.0;
  // The SQP's own summary (stage times, iteration log) when it ran.
  SolverSummary sqp_summary;

  // The state after the update.
  int num_vertices = 0;
  int num_edges = 0;
  int nu = 0;
  int num_pending_constraints = 0;
  int64_t cycle_basis_total_weight = 0;

  bool IsSolutionUsable() const {
    return termination_type == TerminationType::CONVERGENCE ||
           termination_type == TerminationType::NO_CONVERGENCE;
  }
  bool converged() const {
    return termination_type == TerminationType::CONVERGENCE;
  }
  std::string BriefReport() const;  // one line
  std::string FullReport() const;   // several lines
};

template <int kDimension>
struct IncrementalTypes;
template <>
struct IncrementalTypes<2> {
  using Pose = Pose2d;
  using Poses = MapOfPoses2d;
  using Constraint = Constraint2d;
  using Constraints = VectorOfConstraints2d;
  using Prior = PosePrior2d;
  using Priors = VectorOfPosePriors2d;
};
template <>
struct IncrementalTypes<3> {
  using Pose = Pose3d;
  using Poses = MapOfPoses;
  using Constraint = Constraint3d;
  using Constraints = VectorOfConstraints;
  using Prior = PosePrior3d;
  using Priors = VectorOfPosePriors;
};

template <int kDimension>
class IncrementalSolver {
 public:
  using Pose = typename IncrementalTypes<kDimension>::Pose;
  using Poses = typename IncrementalTypes<kDimension>::Poses;
  using Constraint = typename IncrementalTypes<kDimension>::Constraint;
  using Constraints = typename IncrementalTypes<kDimension>::Constraints;
  using Prior = typename IncrementalTypes<kDimension>::Prior;

  // The ground's id in constraints() and cycle_basis(): no pose may have it.
  static constexpr int kGroundId = std::numeric_limits<int>::min();

  // CHECKs options.IsValid().
  explicit IncrementalSolver(const IncrementalSolverOptions& options);
  ~IncrementalSolver();
  IncrementalSolver(const IncrementalSolver&) = delete;
  IncrementalSolver& operator=(const IncrementalSolver&) = delete;

  // Adds the pose `id` (see the header comment: the first is the anchor).
  // False, with *error, if the id is already known; nothing changes then.
  bool AddPose(int id, const Pose& guess, std::string* error);
  // Adds the pose `id` held at `pose` (FIX): it keeps that pose in poses()
  // bit for bit, once the ground is in the graph (at once if it is the
  // first pose added). It must come before any constraint on it. False,
  // with *error, if the id is known or a constraint on it was added.
  bool AddFixedPose(int id, const Pose& pose, std::string* error);
  // Adds a prior (a measurement of the pose `prior.id` in the world frame),
  // which joins the graph as the constraint ground -> prior.id (or, on a
  // fixed pose, a constant term). False, with *error, as AddConstraint. Does
  // not optimize: call Optimize().
  bool AddPrior(const Prior& prior, std::string* error);
  // Adds a constraint (joins the graph now or when an endpoint does). False,
  // with *error, if its information matrix is not symmetric positive
  // definite or its measurement not finite; nothing changes then. Does not
  // optimize: call Optimize().
  bool AddConstraint(const Constraint& constraint, std::string* error);
  // Re-optimizes if a loop closure arrived since the last call (else the
  // estimate is already the optimum: nothing to do). False, with
  // summary->message, only if a memory cap (max_memory_bytes) stopped the
  // basis rebuild or the SQP's system; the constraints stay in and the next
  // call tries again. The SQP's outcome is summary->termination_type; a
  // FAILURE keeps its last finite iterate.
  bool Optimize(IncrementalSolverSummary* summary);
  // The guesses (AddPose, increasing id) and the constraints
  // (AddConstraint, in order), then Optimize(). All are validated first: an
  // invalid one rejects the whole update (INVALID_INPUT) and nothing
  // changes.
  bool Update(const Constraints& new_constraints, const Poses& new_guesses,
              IncrementalSolverSummary* summary);

  // The robust gate's chi2 of loop closure c (both endpoints in the graph)
  // against the current estimate (incremental/loop_closure_gate.h), and the
  // spread of its prediction (may be null): what options.robust decides
  // on. A front end may ask it of a candidate. False, with *error, if an
  // endpoint is not in the graph or c is invalid; nothing changes.
  bool LoopClosureChiSquare(const Constraint& c, double* chi2,
                            std::string* error, double* spread = nullptr);

  // Robust mode: the revision of options.robust_revise_every now, then
  // Optimize() (the gate's decisions revised by the batch robust pipeline).
  bool ReviseLoopClosures(IncrementalSolverSummary* summary);

  // Replaces the basis by an exact minimum cycle basis of the graph (the
  // optimum does not change: the cycle space is the same).
  bool RebuildCycleBasis(std::string* error);

  // The estimate of every pose of the graph (the anchor's component).
  const Poses& poses() const;
  // The pose that joined the graph last, and its id; O(1). CHECKs that the
  // graph has a pose.
  const Pose& NewestPose() const;
  int newest_id() const;
  // False if `id` is not in the graph.
  bool GetPose(int id, Pose* pose) const;
  // The constraints of the graph in the order they joined it (the edge
  // indices of cycle_basis()), and their estimated relative poses T_k. A
  // constraint on a fixed pose and a prior are there in their ground form
  // (kGroundId; ContractTerm of ground_contraction.h): the same terms of f.
  const Constraints& constraints() const;
  const std::vector<Pose>& relative_poses() const;
  const mcb::IncrementalCycleBasis& cycle_basis() const;
  // f (objective.h) of poses() on constraints().
  double cost() const;
  int num_pending_constraints() const;
  // With options.robust: the loop closures kept out, in the order the gate
  // met them, in their ground form (as constraints()); for each, its
  // arrival (0-based, counting AddConstraint and AddPrior calls, Update's
  // included) and its chi2 over the variance factor.
  const Constraints& rejected_constraints() const;
  const std::vector<int>& rejected_arrivals() const;
  const std::vector<double>& rejected_chi_squares() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

using IncrementalSolver2d = IncrementalSolver<2>;
using IncrementalSolver3d = IncrementalSolver<3>;

extern template class IncrementalSolver<2>;
extern template class IncrementalSolver<3>;

}  // namespace cbpgo

#endif  // CBPGO_INCREMENTAL_INCREMENTAL_SOLVER_H_
