// A cycle basis of a growing multigraph, kept up to date edge by edge: the
// basis of the incremental solver (incremental/incremental_solver.h).
//
// Growth, one edge at a time (the cycle-space facts the solver relies on):
//  - an edge that joins two components (a new pose with its odometry edge)
//    leaves ν = |E| - |V| + c unchanged: no cycle is added;
//  - an edge e = (u, v) inside a component (a loop closure, a parallel edge,
//    a self-loop) raises ν by one, and the basis gains N = e + P, P a
//    shortest v -> u path of the graph before e (Dijkstra, stopped once u is
//    settled, so it explores only the ball of radius d(v, u)). N is
//    independent of the old cycles, the only one that contains e, so the
//    result is a basis; it is the shortest cycle through e.
//
// Repair. A new edge can make old basis cycles non-minimal: a chord that
// halves a long loop C. For every old cycle C that shares edges with N and
// for which C + N (symmetric difference) is a single cycle lighter than C,
// C is replaced by C + N. The exchange keeps a basis: C = (C + N) + N lies in
// the span of the new set. On the chord example (P runs along C) this turns
// C into the other half. It is a local repair, not a guarantee: the exact
// minimum (Rebuild(), Algorithm 1 of the paper via MinimumCycleBasis) is
// computed on request; the incremental solver measures the weight ratio
// against it (test/mcb/incremental_cycle_basis_test.cc, the benchmark).
//
// Deferred repair (`defer_repairs`): AddEdge queues the new cycle and
// RepairPending() repairs through the queued ones, in the order they were
// added. Still a basis at every step (a queued cycle N stays in the set, so
// each exchange C -> C + N keeps it one), only heavier until the call: the
// incremental solver repairs once per several loop closures, since every
// repair rewrites old cycles and so the whole cycle-space system.
//
// Vertices are dense indices 0..NumVertices()-1, edges are numbered in
// insertion order (the graph() of mcb::Graph); cycles refer to those edges.

#ifndef CBPGO_MCB_INCREMENTAL_CYCLE_BASIS_H_
#define CBPGO_MCB_INCREMENTAL_CYCLE_BASIS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "cbpgo/mcb/graph.h"
#include "cbpgo/mcb/minimum_cycle_basis.h"

namespace cbpgo {
namespace mcb {

class IncrementalCycleBasis {
 public:
  // `repair`: replace old cycles by lighter ones through each new edge (see
  // above); false keeps every cycle as it was added. `defer_repairs`: only
  // when RepairPending() is called (see above).
  explicit IncrementalCycleBasis(bool repair = true,
                                 bool defer_repairs = false)
      : repair_(repair), defer_repairs_(defer_repairs) {}

  // Returns the index of the new vertex.
  int AddVertex();
  // Adds the edge u - v (valid vertices, weight > 0) and returns its index.
  // If u and v were already connected, appends the new cycle (index
  // cycles().size() - 1 afterwards) and repairs; *new_cycle (may be null) is
  // true then.
  int AddEdge(int u, int v, int64_t weight, bool* new_cycle);

  // With defer_repairs: repairs through every cycle added since the last
  // call (or Rebuild()), oldest first; returns the cycles it replaced.
  int RepairPending();
  int num_pending_repairs() const {
    return static_cast<int>(pending_repairs_.size());
  }

  // Replaces the basis by an exact minimum cycle basis of graph() (and drops
  // the pending repairs). False,
  // with *error, if MinimumCycleBasis fails (its memory cap); the basis is
  // then unchanged.
  bool Rebuild(const MinimumCycleBasisOptions& options, std::string* error);

  const Graph& graph() const { return graph_; }
  // ν cycles: closed walks without repeated edges, GF(2)-independent.
  const std::vector<Cycle>& cycles() const { return cycles_; }
  int64_t total_weight() const { return total_weight_; }
  // Cycles replaced by the repair since construction.
  int num_repairs() const { return num_repairs_; }

  // The shortest path from `from` to `to` (connected) as oriented edges, by
  // Dijkstra over the current graph: the path AddEdge(to, from) would close
  // (the robust gate's prediction of a loop closure before it is added).
  // With `avoid` (a vertex other than the two ends), the shortest path that
  // does not pass through it, where there is one.
  Path ShortestPath(int from, int to, int avoid = -1);

 private:
  int Find(int x);
  // C + N as a closed walk if it is a single cycle; false otherwise.
  bool SymmetricDifferenceCycle(const Cycle& a, const Cycle& b,
                                Cycle* sum) const;
  void IndexCycle(int index, int sign);
  // Clears what ShortestPath() wrote to the workspace.
  void ResetSearch();
  void Repair(int new_cycle);

  bool repair_;
  bool defer_repairs_;
  std::vector<int> pending_repairs_;  // cycles, oldest first
  Graph graph_;
  std::vector<int> component_;  // union-find parent, per vertex
  std::vector<Cycle> cycles_;
  std::vector<std::vector<int>> edge_cycles_;  // per edge: cycles through it
  int64_t total_weight_ = 0;
  int num_repairs_ = 0;

  // Dijkstra's workspace, reset through touched_ (O(ball) per query).
  std::vector<int64_t> distance_;
  std::vector<int> predecessor_edge_;
  std::vector<int> touched_;
};

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_INCREMENTAL_CYCLE_BASIS_H_
