// Independent reference checks for cycle bases, used by the mcb tests.
//
// Nothing here reuses the library's algorithms: GF(2) rank by dense
// elimination on bit rows, brute-force enumeration of all circuits of tiny
// graphs, and a random multigraph generator with self-loops, parallel edges,
// several components and degree-2 chains.

#ifndef CBPGO_TEST_MCB_CYCLE_BASIS_CHECKS_H_
#define CBPGO_TEST_MCB_CYCLE_BASIS_CHECKS_H_

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "cbpgo/mcb/graph.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace mcb {
namespace testing {

// Rank over GF(2) of edge sets (each a list of edge indices; a repeated index
// cancels) in a space of `num_edges` coordinates.
inline int Gf2Rank(const std::vector<std::vector<int>>& sets, int num_edges) {
  const int words = (num_edges + 63) / 64;
  std::vector<std::vector<uint64_t>> rows;
  for (const auto& set : sets) {
    std::vector<uint64_t> row(words, 0);
    for (const int e : set) row[e / 64] ^= uint64_t{1} << (e % 64);
    rows.push_back(std::move(row));
  }
  int rank = 0;
  for (int column = 0;
       column < num_edges && rank < static_cast<int>(rows.size()); ++column) {
    const uint64_t bit = uint64_t{1} << (column % 64);
    int pivot = -1;
    for (int r = rank; r < static_cast<int>(rows.size()); ++r) {
      if (rows[r][column / 64] & bit) {
        pivot = r;
        break;
      }
    }
    if (pivot < 0) continue;
    std::swap(rows[pivot], rows[rank]);
    for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
      if (r != rank && (rows[r][column / 64] & bit)) {
        for (int w = 0; w < words; ++w) rows[r][w] ^= rows[rank][w];
      }
    }
    ++rank;
  }
  return rank;
}

inline std::vector<int> EdgeSet(const Cycle& cycle) {
  std::vector<int> set;
  for (const OrientedEdge& oriented : cycle) set.push_back(oriented.edge);
  return set;
}

// Checks: exactly ν cycles, each a closed walk without repeated edges, all
// GF(2)-independent. Returns the total weight.
inline int64_t ExpectCycleBasis(const Graph& graph,
                                const std::vector<Cycle>& cycles) {
  EXPECT_EQ(static_cast<int>(cycles.size()), graph.CycleSpaceDimension());
  std::vector<std::vector<int>> sets;
  int64_t total = 0;
  for (size_t i = 0; i < cycles.size(); ++i) {
    std::string why;
    EXPECT_TRUE(graph.IsCycle(cycles[i], &why)) << "cycle " << i << ": " << why;
    sets.push_back(EdgeSet(cycles[i]));
    total += graph.Weight(cycles[i]);
  }
  EXPECT_EQ(Gf2Rank(sets, graph.NumEdges()), static_cast<int>(cycles.size()));
  return total;
}

// Weight of a minimum cycle basis by brute force: every circuit (connected
// edge set in which every vertex has degree 2, a self-loop counting 2) of a
// graph with at most ~16 edges, sorted by weight, greedy GF(2) elimination.
inline int64_t BruteForceMinimumCycleBasisWeight(const Graph& graph) {
  const int m = graph.NumEdges();
  const int n = graph.NumVertices();
  std::vector<std::pair<int64_t, uint32_t>> circuits;
  for (uint32_t mask = 1; mask < (uint32_t{1} << m); ++mask) {
    std::vector<int> degree(n, 0);
    int64_t weight = 0;
    int start = -1;
    for (int e = 0; e < m; ++e) {
      if (!(mask >> e & 1)) continue;
      ++degree[graph.edge(e).u];
      ++degree[graph.edge(e).v];
      weight += graph.edge(e).weight;
      start = graph.edge(e).u;
    }
    bool two_regular = true;
    for (int x = 0; x < n; ++x) two_regular &= degree[x] == 0 || degree[x] == 2;
    if (!two_regular) continue;
    // Connected: flood over the chosen edges.
    std::vector<char> seen(n, 0);
    std::vector<int> stack{start};
    seen[start] = 1;
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      for (const Incidence& incidence : graph.Incident(x)) {
        if ((mask >> incidence.edge & 1) && !seen[incidence.neighbor]) {
          seen[incidence.neighbor] = 1;
          stack.push_back(incidence.neighbor);
        }
      }
    }
    bool connected = true;
    for (int x = 0; x < n; ++x) connected &= degree[x] == 0 || seen[x];
    if (connected) circuits.emplace_back(weight, mask);
  }
  std::sort(circuits.begin(), circuits.end());
  // Greedy elimination on 32-bit rows kept in reduced form by leading bit.
  std::vector<uint32_t> basis(32, 0);
  int64_t total = 0;
  for (const auto& circuit : circuits) {
    uint32_t row = circuit.second;
    for (int bit = 31; bit >= 0 && row != 0; --bit) {
      if (!(row >> bit & 1)) continue;
      if (basis[bit] == 0) {
        basis[bit] = row;
        total += circuit.first;
        row = 0;
      } else {
        row ^= basis[bit];
      }
    }
  }
  return total;
}

struct RandomGraphOptions {
  int max_vertices = 8;
  int max_edges = 12;
  int64_t max_weight = 1;  // 1 = unweighted
};

// A random multigraph: a few components, random chords, occasional self-loops
// and parallel edges, some edges subdivided into degree-2 chains.
inline Graph RandomGraph(const RandomGraphOptions& options, std::mt19937* rng) {
  std::uniform_int_distribution<int> vertex_count(1, options.max_vertices);
  std::uniform_int_distribution<int64_t> weight(1, options.max_weight);
  std::uniform_int_distribution<int> percent(0, 99);
  const int n = vertex_count(*rng);
  Graph graph(n);
  std::uniform_int_distribution<int> edge_count(0, options.max_edges);
  const int m = edge_count(*rng);
  std::uniform_int_distribution<int> any_vertex(0, n - 1);
  for (int i = 0; i < m; ++i) {
    const int u = any_vertex(*rng);
    int v = any_vertex(*rng);
    const int kind = percent(*rng);
    if (kind < 8) {
      v = u;  // self-loop
    } else if (kind < 20 && graph.NumEdges() > 0) {
      std::uniform_int_distribution<int> any_edge(0, graph.NumEdges() - 1);
      const Edge twin = graph.edge(any_edge(*rng));  // parallel edge
      graph.AddEdge(twin.u, twin.v, weight(*rng));
      continue;
    } else if (kind < 30 && graph.NumVertices() < options.max_vertices + 3 &&
               graph.NumEdges() + 2 <= options.max_edges) {
      const int middle = graph.AddVertex();  // a degree-2 chain vertex
      graph.AddEdge(u, middle, weight(*rng));
      graph.AddEdge(middle, v, weight(*rng));
      ++i;
      continue;
    }
    graph.AddEdge(u, v, weight(*rng));
  }
  return graph;
}

}  // namespace testing
}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_TEST_MCB_CYCLE_BASIS_CHECKS_H_
