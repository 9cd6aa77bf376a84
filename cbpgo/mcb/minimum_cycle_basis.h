// Minimum (length) cycle basis and fundamental cycle basis of a multigraph.
//
// A cycle basis is a set of ν = |E| - |V| + c cycles (c = number of connected
// components) whose edge-incidence vectors form a basis of the cycle space
// over GF(2). A minimum cycle basis (MCB) minimizes the total weight; its
// total is unique although the basis is not. Algorithm 1 of Bai et al.,
// "Sparse Pose Graph Optimization in Cycle Space" (T-RO 2021), Sec. VI:
//
//   1. SimplifyGraph: prune dangling trees, smooth degree-2 chains (VI-D).
//   2. Consistent APSP by lexicographic Dijkstra, in parallel (VI-F).
//   3. Horton candidates C(x, e) and their reduction to one representation
//      per isometric cycle via Lemma 2 / Theorem 1 (VI-A, VI-B).
//   4. Greedy independence test by support vectors (VI-C, Amaldi et al.).
//   5. Map the reduced cycles back to the original edges.
//
// Iterative deepening (steps 2-4): round k truncates every shortest-path
// tree at radius R_k = 2^k R_0 and computes only the isometric cycles of
// weight in (L_{k-1}, L_k], L_k = 2 R_k + 1, which the truncated trees give
// exactly (IsometricCyclesOptions, weight band); the greedy continues on
// them. Since the greedy scans cycles in (weight, source, edge) order, the
// rounds feed it the same sequence as one full computation, so the basis is
// the same; it stops at the first round that reaches rank ν. The basis
// cycles are short compared with the graph's diameter (city10000: 46 edges
// at most), so the trees stay small balls. A round whose trees were all
// complete is followed by a last one with no bound.
//
// Memory: the paper keeps all shortest-path trees as a dense |V̄| x |V̄|
// matrix. Here they are never needed together: pass 1 runs LexDijkstra from
// every source and emits its non-degenerate Horton candidates; pass 2 runs
// LexDijkstra again from every source that a Lemma-2 query is addressed to,
// stopping once the queried vertices are settled. Memory is then
// O(candidates + threads * (|V̄| + |Ē|)). Only when 2 |V̄|^2 bytes fit under
// max_tree_cache_bytes (a speed option) are the trees' first/last path edges
// kept from pass 1 instead, and pass 2 is skipped. Every large allocation is
// estimated first and refused above max_memory_bytes.
//
// Both functions return cycles on the edges of the input graph (Cycle: closed
// walk, walk order, no repeated edge). On failure (memory cap) they return an
// empty vector with summary->success == false and summary->message set.

#ifndef CBPGO_MCB_MINIMUM_CYCLE_BASIS_H_
#define CBPGO_MCB_MINIMUM_CYCLE_BASIS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "cbpgo/mcb/graph.h"

namespace cbpgo {
namespace mcb {

struct MinimumCycleBasisOptions {
  // Worker threads for the shortest-path stages; 0 = all hardware threads.
  // The result does not depend on it.
  int num_threads = 0;
  // Refuse (fail with a message) before any allocation whose estimate would
  // bring the working set above this many bytes.
  int64_t max_memory_bytes = int64_t{16} << 30;
  // Speed/memory trade-off for full trees (truncate_trees = false, or the
  // last round of the deepening): when 2 |V̄|^2 bytes (|V̄| = reduced
  // vertices) fit here, the shortest-path trees of pass 1 are kept and pass
  // 2 becomes a lookup; above it (or with 0) memory stays O(candidates +
  // threads |V̄|).
  int64_t max_tree_cache_bytes = int64_t{1} << 30;
  // Iterative deepening (see below): grow the shortest-path trees only to a
  // radius R, doubled each round. false: one round with full trees (the
  // same basis, slower).
  bool truncate_trees = true;
  // R of the first round; 0 = chosen from the edge weights.
  int64_t initial_radius = 0;

  // False with a reason if an option is out of range.
  bool IsValid(std::string* error) const;
};

struct MinimumCycleBasisSummary {
  bool success = false;
  // Why it failed, or empty.
  std::string message;

  // Input graph.
  int num_vertices = 0;
  int num_edges = 0;
  int num_components = 0;
  int nu = 0;  // cycle space dimension = number of cycles returned

  // Reduced graph (after pruning trees and smoothing degree-2 chains).
  int reduced_vertices = 0;
  int reduced_edges = 0;

  // Non-degenerate Horton candidates C(x, e) and isometric cycles among them.
  int64_t num_candidates = 0;
  int64_t num_isometric_cycles = 0;

  int64_t total_weight = 0;  // of the returned basis
  int num_threads = 0;       // threads actually used (1 on tiny reduced graphs)
  // Largest estimate of the algorithm's working set, in bytes.
  int64_t peak_memory_estimate_bytes = 0;
  // Whether the shortest-path trees were cached in some round (see the
  // options).
  bool trees_cached = false;
  // Iterative-deepening rounds run, and the largest cycle weight L the last
  // one covered (-1: unbounded, full trees).
  int num_rounds = 0;
  int64_t max_weight_covered = 0;

  // Wall-clock seconds per stage.
  double simplify_seconds = 0.0;
  // Summed over the rounds:
  double apsp_seconds = 0.0;       // pass 1 (shortest-path trees + candidates)
  double isometric_seconds = 0.0;  // pass 2 queries + Lemma 2 links + select
  double independence_seconds = 0.0;
  double reconstruct_seconds = 0.0;
  double total_seconds = 0.0;

  // One line.
  std::string BriefReport() const;
  // Several lines, every field.
  std::string FullReport() const;
};

// Minimum cycle basis of `graph` (weights as given, > 0).
std::vector<Cycle> MinimumCycleBasis(const Graph& graph,
                                     const MinimumCycleBasisOptions& options,
                                     MinimumCycleBasisSummary* summary);

// Fundamental cycle basis of a breadth-first spanning forest (rooted at the
// smallest vertex of each component; see fundamental_cycle_basis.h). Fills
// the input-graph fields, total_weight and the timings of `summary`.
std::vector<Cycle> FundamentalCycleBasis(
    const Graph& graph, const MinimumCycleBasisOptions& options,
    MinimumCycleBasisSummary* summary);

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_MINIMUM_CYCLE_BASIS_H_
