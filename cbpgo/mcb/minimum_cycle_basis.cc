#include "cbpgo/mcb/minimum_cycle_basis.h"

#include <algorithm>
#include <chrono>
#include <sstream>
#include <string>
#include <vector>

#include "cbpgo/mcb/fundamental_cycle_basis.h"
#include "cbpgo/mcb/isometric_cycles.h"
#include "cbpgo/mcb/lex_dijkstra.h"
#include "cbpgo/mcb/parallel_for.h"
#include "cbpgo/mcb/simplify_graph.h"
#include "cbpgo/mcb/support_vectors.h"

namespace cbpgo {
namespace mcb {

bool MinimumCycleBasisOptions::IsValid(std::string* error) const {
  if (num_threads < 0) {
    *error = "num_threads must be >= 0 (0 = all hardware threads)";
    return false;
  }
  if (max_tree_cache_bytes < 0) {
    *error = "max_tree_cache_bytes must be >= 0";
    return false;
  }
  if (initial_radius < 0) {
    *error = "initial_radius must be >= 0 (0 = automatic)";
    return false;
  }
  if (max_memory_bytes <= 0) {
    *error = "max_memory_bytes must be positive";
    return false;
  }
  return true;
}

std::string MinimumCycleBasisSummary::BriefReport() const {
  std::ostringstream out;
  out << "MCB " << (success ? "SUCCESS" : "FAILURE") << ": |V|=" << num_vertices
      << " |E|=" << num_edges << " nu=" << nu
      << " total_weight=" << total_weight << " time=" << total_seconds << "s";
  if (!success) out << " (" << message << ")";
  return out.str();
}

std::string MinimumCycleBasisSummary::FullReport() const {
  std::ostringstream out;
  out << "Cycle basis report\n"
      << "  status                 " << (success ? "SUCCESS" : "FAILURE")
      << "\n";
  if (!message.empty()) out << "  message                " << message << "\n";
  out << "  vertices               " << num_vertices << "\n"
      << "  edges                  " << num_edges << "\n"
      << "  components             " << num_components << "\n"
      << "  nu                     " << nu << "\n"
      << "  reduced vertices       " << reduced_vertices << "\n"
      << "  reduced edges          " << reduced_edges << "\n"
      << "  candidates             " << num_candidates << "\n"
      << "  isometric cycles       " << num_isometric_cycles << "\n"
      << "  total weight           " << total_weight << "\n"
      << "  threads                " << num_threads << "\n"
      << "  trees cached           " << (trees_cached ? "yes" : "no") << "\n"
      << "  deepening rounds       " << num_rounds << "\n"
      << "  max weight covered     " << max_weight_covered << "\n"
      << "  peak memory estimate   " << peak_memory_estimate_bytes / 1048576.0
      << " MiB\n"
      << "  seconds: simplify      " << simplify_seconds << "\n"
      << "           apsp          " << apsp_seconds << "\n"
      << "           isometric     " << isometric_seconds << "\n"
      << "           independence  " << independence_seconds << "\n"
      << "           reconstruct   " << reconstruct_seconds << "\n"
      << "           total         " << total_seconds << "\n";
  return out.str();
}

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

// Resets *summary and fills the input-graph fields.
void StartSummary(const Graph& graph, MinimumCycleBasisSummary* summary) {
  *summary = MinimumCycleBasisSummary();
  summary->num_vertices = graph.NumVertices();
  summary->num_edges = graph.NumEdges();
  summary->num_components = graph.ConnectedComponents(nullptr);
  summary->nu =
      summary->num_edges - summary->num_vertices + summary->num_components;
}

}  // namespace

std::vector<Cycle> FundamentalCycleBasis(
    const Graph& graph, const MinimumCycleBasisOptions& options,
    MinimumCycleBasisSummary* summary) {
  (void)options;  // single-threaded, O(|V| + |E| + basis) memory
  const auto start = std::chrono::steady_clock::now();
  StartSummary(graph, summary);
  summary->num_threads = 1;
  std::vector<Cycle> cycles =
      FundamentalCycles(graph, BuildBreadthFirstForest(graph));
  for (const Cycle& cycle : cycles)
    summary->total_weight += graph.Weight(cycle);
  summary->total_seconds = SecondsSince(start);
  summary->success = true;
  return cycles;
}

std::vector<Cycle> MinimumCycleBasis(const Graph& graph,
                                     const MinimumCycleBasisOptions& options,
                                     MinimumCycleBasisSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  StartSummary(graph, summary);
  summary->num_threads = ResolveNumThreads(options.num_threads);
  std::string error;
  if (!options.IsValid(&error)) {
    summary->message = "invalid options: " + error;
    return {};
  }

  // Algorithm 1, line 1 (Sec. VI-D): same cycle space, far fewer vertices.
  auto stage = std::chrono::steady_clock::now();
  const SimplifiedGraph simplified = SimplifyGraph(graph);
  const Graph& reduced = simplified.graph;
  summary->reduced_vertices = reduced.NumVertices();
  summary->reduced_edges = reduced.NumEdges();
  summary->simplify_seconds = SecondsSince(stage);

  // Lines 2-11, by iterative deepening (see the header): each round adds
  // the isometric cycles of the next weight band (lines 2-4, Sec.
  // VI-A/B/F) and continues the greedy on them (lines 5-11, Sec. VI-C).
  const int nu = summary->nu;
  SupportVectorIndependenceTest independence(reduced);
  // The chosen cycles, in greedy order.
  std::vector<IsometricCycle> kept;
  kept.reserve(nu);
  const int64_t kUnbounded = LexDijkstra::kNoRadius;
  int64_t radius = options.initial_radius;
  if (radius == 0) {
    // Chains make reduced edges long; a ball of a few typical edges is
    // where the shortest cycles live.
    std::vector<int64_t> weights;
    for (const Edge& edge : reduced.edges()) weights.push_back(edge.weight);
    if (!weights.empty()) {
      std::nth_element(weights.begin(), weights.begin() + weights.size() / 2,
                       weights.end());
      radius = 4 * weights[weights.size() / 2];
    }
    radius = std::max<int64_t>(radius, 1);
  }
  if (!options.truncate_trees) radius = kUnbounded;
  int64_t covered = 0;  // every cycle of weight <= covered has been offered
  std::vector<IsometricCycle> isometric;
  // Late rounds: the edges through which a cycle can still be independent
  // (SupportVectorIndependenceTest::CanMakeIndependent) and their endpoints
  // as sources; empty sources: all of them, with the isometric reduction.
  std::vector<char> relevant(reduced.NumEdges(), 0);
  std::vector<int> sources;
  // At least one round, so that the statistics are filled when nu = 0.
  do {
    // L = 2R + 1 (integer weights: W <= 2R + 1 gives max distance <= R).
    const int64_t max_weight =
        radius >= (kUnbounded - 1) / 2 ? kUnbounded : 2 * radius + 1;
    IsometricCyclesOptions isometric_options;
    isometric_options.num_threads = summary->num_threads;
    isometric_options.max_memory_bytes = options.max_memory_bytes;
    isometric_options.max_tree_cache_bytes = options.max_tree_cache_bytes;
    isometric_options.min_weight_exclusive = covered;
    isometric_options.max_weight = max_weight;
    IsometricCyclesStatistics statistics;
    const bool ok =
        sources.empty()
            ? ComputeIsometricCycles(reduced, isometric_options, &isometric,
                                     &statistics, &error)
            : ComputeHortonCyclesFromSources(reduced, sources, relevant,
                                             isometric_options, &isometric,
                                             &statistics, &error);
    ++summary->num_rounds;
    summary->apsp_seconds += statistics.pass1_seconds;
    summary->isometric_seconds += statistics.pass2_seconds;
    summary->num_candidates += statistics.num_candidates;
    summary->num_isometric_cycles += static_cast<int64_t>(isometric.size());
    summary->peak_memory_estimate_bytes =
        std::max(summary->peak_memory_estimate_bytes,
                 statistics.peak_memory_estimate_bytes +
                     static_cast<int64_t>(kept.capacity() *
                                          sizeof(IsometricCycle)));
    summary->trees_cached |= statistics.trees_cached;
    summary->num_threads = statistics.num_threads;
    if (!ok) {
      summary->message = error;
      summary->total_seconds = SecondsSince(start);
      return {};
    }

    stage = std::chrono::steady_clock::now();
    for (IsometricCycle& cycle : isometric) {
      if (static_cast<int>(kept.size()) == nu) break;
      if (independence.TestAndAdd(cycle.edges)) {
        kept.push_back(std::move(cycle));
      }
    }
    summary->independence_seconds += SecondsSince(stage);
    summary->max_weight_covered = max_weight == kUnbounded ? -1 : max_weight;
    if (max_weight == kUnbounded) break;  // every isometric cycle was offered
    covered = max_weight;
    // Complete trees saw every vertex: the rest comes in one last round.
    radius = statistics.trees_truncated ? 2 * radius : kUnbounded;
    // Once few vertices touch the edges that can still make a cycle
    // independent, grow trees from those only (isometric_cycles.h); the
    // cycles then differ from the full computation's, their weights not:
    // every cycle of weight <= t is a sum of isometric ones of weight <= t,
    // each either spanned by the accepted cycles or independent of them and
    // then a candidate from each of its vertices, among them an endpoint of
    // a relevant edge; so after every band the accepted cycles span all
    // cycles up to its weight, as the greedy needs.
    std::vector<char> is_source(reduced.NumVertices(), 0);
    sources.clear();
    for (int e = 0; e < reduced.NumEdges(); ++e) {
      relevant[e] = independence.CanMakeIndependent(e);
      if (!relevant[e]) continue;
      for (const int z : {reduced.edge(e).u, reduced.edge(e).v}) {
        if (!is_source[z]) {
          is_source[z] = 1;
          sources.push_back(z);
        }
      }
    }
    std::sort(sources.begin(), sources.end());
    if (2 * sources.size() >= static_cast<size_t>(reduced.NumVertices()) ||
        sources.empty()) {
      sources.clear();  // cheaper (or as cheap) with every source
    }
  } while (static_cast<int>(kept.size()) < nu);
  std::vector<IsometricCycle>().swap(isometric);
  if (static_cast<int>(kept.size()) != nu) {
    summary->message = "internal error: only " + std::to_string(kept.size()) +
                       " of nu = " + std::to_string(nu) +
                       " independent isometric cycles";
    summary->total_seconds = SecondsSince(start);
    return {};
  }

  // Line 12: chain edges back to degree-2 chains.
  stage = std::chrono::steady_clock::now();
  std::vector<Cycle> basis;
  basis.reserve(nu);
  for (const IsometricCycle& cycle : kept) {
    basis.push_back(ReconstructCycle(simplified, cycle.walk));
    summary->total_weight += cycle.weight;
  }
  summary->reconstruct_seconds = SecondsSince(stage);
  summary->total_seconds = SecondsSince(start);
  summary->success = true;
  return basis;
}

}  // namespace mcb
}  // namespace cbpgo
