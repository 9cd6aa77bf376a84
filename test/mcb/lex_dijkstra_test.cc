#include "cbpgo/mcb/lex_dijkstra.h"

#include <algorithm>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "gtest/gtest.h"
#include "test/mcb/cycle_basis_checks.h"

namespace cbpgo {
namespace mcb {
namespace {

// The order of lex_dijkstra.h (Definition 3 after the perturbation r) as a
// strict order on simple paths given as edge lists.
struct PathKey {
  int64_t weight;
  int64_t perturbation;
  int length;
  std::vector<int> edges;  // sorted
};

bool LexLess(const PathKey& a, const PathKey& b) {
  if (a.weight != b.weight) return a.weight < b.weight;
  if (a.perturbation != b.perturbation) {
    return a.perturbation < b.perturbation;
  }
  if (a.length != b.length) return a.length < b.length;
  std::vector<int> only_a, only_b;
  std::set_difference(a.edges.begin(), a.edges.end(), b.edges.begin(),
                      b.edges.end(), std::back_inserter(only_a));
  std::set_difference(b.edges.begin(), b.edges.end(), a.edges.begin(),
                      a.edges.end(), std::back_inserter(only_b));
  if (only_a.empty() || only_b.empty()) return false;  // same edge set
  return only_a.front() < only_b.front();
}

// Smallest s-t path by enumerating every simple path (DFS); r_e from `tree`.
PathKey BruteForceLexPath(const Graph& graph, const LexDijkstra& tree, int s,
                          int t) {
  PathKey best{-1, 0, 0, {}};
  std::vector<char> on_path(graph.NumVertices(), 0);
  std::vector<int> edges;
  int64_t weight = 0;
  auto dfs = [&](auto&& self, int x) -> void {
    if (x == t) {
      int64_t perturbation = 0;
      for (const int e : edges) perturbation += tree.EdgePerturbation(e);
      PathKey key{weight, perturbation, static_cast<int>(edges.size()), edges};
      std::sort(key.edges.begin(), key.edges.end());
      if (best.weight < 0 || LexLess(key, best)) best = key;
      return;
    }
    on_path[x] = 1;
    for (const Incidence& incidence : graph.Incident(x)) {
      if (on_path[incidence.neighbor]) continue;  // also skips self-loops
      edges.push_back(incidence.edge);
      weight += graph.edge(incidence.edge).weight;
      self(self, incidence.neighbor);
      weight -= graph.edge(incidence.edge).weight;
      edges.pop_back();
    }
    on_path[x] = 0;
  };
  dfs(dfs, s);
  return best;
}

std::vector<int> SortedEdges(const Path& path) {
  std::vector<int> edges;
  for (const OrientedEdge& oriented : path) edges.push_back(oriented.edge);
  std::sort(edges.begin(), edges.end());
  return edges;
}

TEST(LexDijkstra, PrefersFewerEdgesThenSmallerEdgeIndex) {
  // 0-1-3 (edges 0, 1: weight 2, 2 edges) vs 0-3 direct (edge 2, weight 2)
  // vs 0-2-3 (edges 3, 4). Definition 3 itself: no perturbation.
  LexDijkstraOptions off;
  off.perturb = false;
  Graph graph(4);
  graph.AddEdge(0, 1);     // 0
  graph.AddEdge(1, 3);     // 1
  graph.AddEdge(0, 3, 2);  // 2
  graph.AddEdge(0, 2);     // 3
  graph.AddEdge(2, 3);     // 4
  graph.AddEdge(1, 3);     // 5, parallel to 1
  LexDijkstra tree(graph, off);
  tree.Run(0);
  EXPECT_EQ(tree.Distance(3), 2);
  EXPECT_EQ(tree.NumEdges(3), 1);
  EXPECT_EQ(tree.ParentEdge(3), 2);
  // Without the direct edge: 0-1-3 by edge 1 beats 0-1-3 by edge 5 and
  // 0-2-3 (min index 0 < 3).
  Graph two(4);
  two.AddEdge(0, 2);  // 0
  two.AddEdge(2, 3);  // 1
  two.AddEdge(0, 1);  // 2
  two.AddEdge(1, 3);  // 3
  LexDijkstra other(two, off);
  other.Run(3);
  EXPECT_EQ(other.ParentEdge(0), 0);
  EXPECT_EQ(other.Parent(0), 2);
  EXPECT_EQ(other.Branch(0), 2);
  EXPECT_EQ(other.BranchEdge(0), 1);
  EXPECT_EQ(other.PathTo(0), (Path{{1, -1}, {0, -1}}));
  EXPECT_EQ(other.Branch(3), 3);
  EXPECT_EQ(other.ParentEdge(3), -1);
  EXPECT_TRUE(other.PathTo(3).empty());
}

// Perturbed (the default) and unperturbed (plain Definition 3, where the
// edge-count and edge-index steps decide every tie) against brute force.
TEST(LexDijkstra, MatchesBruteForceLexicographicPaths) {
  for (const bool perturb : {true, false}) {
    std::mt19937 rng(11);
    testing::RandomGraphOptions options;
    options.max_vertices = 7;
    options.max_edges = 11;
    LexDijkstraOptions lex_options;
    lex_options.perturb = perturb;
    int compared = 0;
    int64_t tie_breaks = 0;
    for (int trial = 0; trial < 400; ++trial) {
      options.max_weight = trial % 2 ? 1 : 3;
      const Graph graph = testing::RandomGraph(options, &rng);
      LexDijkstra tree(graph, lex_options);
      for (int s = 0; s < graph.NumVertices(); ++s) {
        tree.Run(s);
        tie_breaks += tree.num_tie_breaks();
        for (int t = 0; t < graph.NumVertices(); ++t) {
          const PathKey expected = BruteForceLexPath(graph, tree, s, t);
          ASSERT_EQ(tree.Reached(t), expected.weight >= 0);
          if (!tree.Reached(t)) continue;
          const Path path = tree.PathTo(t);
          EXPECT_EQ(tree.Distance(t), expected.weight);
          EXPECT_EQ(tree.Perturbation(t), expected.perturbation);
          EXPECT_EQ(tree.NumEdges(t), expected.length);
          EXPECT_EQ(SortedEdges(path), expected.edges)
              << s << "->" << t << (perturb ? " perturbed" : "");
          ++compared;
        }
      }
    }
    EXPECT_GT(compared, 5000);
    // The walk of step 4 is exercised without r and (almost) never with it.
    if (perturb) {
      EXPECT_EQ(tie_breaks, 0);
    } else {
      EXPECT_GT(tie_breaks, 1000);
    }
  }
}

TEST(LexDijkstra, PerturbationIsBoundedAndOffMeansZero) {
  for (const int n : {1, 2, 3, 1000, 1 << 20, (1 << 20) + 1}) {
    Graph graph(n);
    int k = 0;
    while ((int64_t{1} << k) < n) ++k;
    const LexDijkstra perturbed(graph);
    LexDijkstraOptions off;
    off.perturb = false;
    const LexDijkstra plain(graph, off);
    std::set<int64_t> distinct;
    for (int e = 0; e < 2000; ++e) {
      const int64_t r = perturbed.EdgePerturbation(e);
      EXPECT_GE(r, 0);
      // (|V| - 1) r_e of a simple path stays below 2^62.
      EXPECT_LT(r, int64_t{1} << (62 - k));
      EXPECT_EQ(plain.EdgePerturbation(e), 0);
      distinct.insert(r);
    }
    EXPECT_GT(distinct.size(), 1990u);
  }
}

// With room for the edge index and >= 16 hash bits, r_e leads with e: it is
// strictly increasing in the edge index (Definition 3's preference for low
// indices, which keeps neighbouring trees aligned), and still bounded.
TEST(LexDijkstra, PerturbationLeadsWithTheEdgeIndexWhenThereIsRoom) {
  std::mt19937 rng(5);
  const int n = 3000;
  Graph graph(n);
  for (int e = 0; e < 9000; ++e) {
    graph.AddEdge(rng() % n, rng() % n, 1 + rng() % 50);
  }
  int k = 0;
  while ((int64_t{1} << k) < n) ++k;
  const LexDijkstra tree(graph);
  for (int e = 0; e + 1 < graph.NumEdges(); ++e) {
    ASSERT_LT(tree.EdgePerturbation(e), tree.EdgePerturbation(e + 1)) << e;
  }
  EXPECT_LT(tree.EdgePerturbation(graph.NumEdges() - 1),
            int64_t{1} << (62 - k));
  // Low bits still vary: not just a multiple of the index.
  std::set<int64_t> low;
  for (int e = 0; e < 1000; ++e) low.insert(tree.EdgePerturbation(e) & 0xff);
  EXPECT_GT(low.size(), 200u);
}

// Weights so large that w(P) 2^b + r(P) leaves little or no room for r: the
// result is still the exact smallest path, without overflow.
TEST(LexDijkstra, HugeWeightsStayExact) {
  std::mt19937 rng(21);
  testing::RandomGraphOptions options;
  options.max_vertices = 7;
  options.max_edges = 11;
  options.max_weight = 3;
  for (int trial = 0; trial < 50; ++trial) {
    const Graph small = testing::RandomGraph(options, &rng);
    Graph graph(small.NumVertices());
    for (int e = 0; e < small.NumEdges(); ++e) {
      graph.AddEdge(small.edge(e).u, small.edge(e).v,
                    small.edge(e).weight << 54);
    }
    LexDijkstra tree(graph);
    for (int s = 0; s < graph.NumVertices(); ++s) {
      tree.Run(s);
      for (int t = 0; t < graph.NumVertices(); ++t) {
        const PathKey expected = BruteForceLexPath(graph, tree, s, t);
        ASSERT_EQ(tree.Reached(t), expected.weight >= 0);
        if (!tree.Reached(t)) continue;
        EXPECT_EQ(tree.Distance(t), expected.weight);
        EXPECT_EQ(tree.Perturbation(t), expected.perturbation);
        EXPECT_EQ(SortedEdges(tree.PathTo(t)), expected.edges);
      }
    }
  }
  // No room at all: r_e = 0, Definition 3 (here: the smaller index).
  Graph two(2);
  two.AddEdge(0, 1, int64_t{1} << 61);
  two.AddEdge(0, 1, int64_t{1} << 61);
  LexDijkstra tree(two);
  EXPECT_EQ(tree.EdgePerturbation(0), 0);
  EXPECT_EQ(tree.EdgePerturbation(1), 0);
  tree.Run(1);
  EXPECT_EQ(tree.Distance(0), int64_t{1} << 61);
  EXPECT_EQ(tree.ParentEdge(0), 0);
}

// Parallel edges of equal weight: exact (w, r, length) ties only without r.
TEST(LexDijkstra, ParallelEdgesUseTheSmallerIndexWithoutPerturbation) {
  Graph graph(3);
  graph.AddEdge(0, 1);  // 0
  graph.AddEdge(1, 2);  // 1
  graph.AddEdge(1, 2);  // 2
  graph.AddEdge(0, 1);  // 3
  LexDijkstraOptions off;
  off.perturb = false;
  LexDijkstra plain(graph, off);
  plain.Run(0);
  EXPECT_EQ(SortedEdges(plain.PathTo(2)), (std::vector<int>{0, 1}));
  EXPECT_GT(plain.num_tie_breaks(), 0);
  LexDijkstra perturbed(graph);
  perturbed.Run(0);
  const auto r = [&](int e) { return perturbed.EdgePerturbation(e); };
  const int first = r(0) < r(3) ? 0 : 3;
  const int second = r(1) < r(2) ? 1 : 2;
  EXPECT_EQ(perturbed.ParentEdge(1), first);
  EXPECT_EQ(perturbed.ParentEdge(2), second);
  EXPECT_EQ(perturbed.Perturbation(2), r(first) + r(second));
}

// Definition 1 and the tree invariants, on larger graphs with many ties.
TEST(LexDijkstra, PathsAreConsistentAndTreeInvariantsHold) {
  std::mt19937 rng(3);
  testing::RandomGraphOptions options;
  options.max_vertices = 30;
  options.max_edges = 70;
  for (int trial = 0; trial < 40; ++trial) {
    options.max_weight = trial % 3 == 0 ? 4 : 1;
    const Graph graph = testing::RandomGraph(options, &rng);
    const int n = graph.NumVertices();
    std::vector<std::vector<Path>> paths(n, std::vector<Path>(n));
    std::vector<std::vector<char>> reached(n, std::vector<char>(n, 0));
    LexDijkstraOptions lex_options;
    lex_options.perturb = trial % 2 == 0;
    LexDijkstra tree(graph, lex_options);
    for (int s = 0; s < n; ++s) {
      tree.Run(s);
      for (int v = 0; v < n; ++v) {
        reached[s][v] = tree.Reached(v);
        if (!tree.Reached(v)) continue;
        paths[s][v] = tree.PathTo(v);
        if (v == s) continue;
        // LEMON-style invariant: dist(v) = dist(parent) + w(parent edge).
        const int p = tree.Parent(v);
        EXPECT_EQ(tree.Distance(v),
                  tree.Distance(p) + graph.edge(tree.ParentEdge(v)).weight);
        EXPECT_EQ(tree.NumEdges(v), tree.NumEdges(p) + 1);
        EXPECT_EQ(tree.Perturbation(v),
                  tree.Perturbation(p) +
                      tree.EdgePerturbation(tree.ParentEdge(v)));
        EXPECT_EQ(graph.Opposite(tree.ParentEdge(v), v), p);
        EXPECT_EQ(graph.Tail(paths[s][v].front()), s);
        EXPECT_EQ(graph.Head(paths[s][v].back()), v);
        EXPECT_EQ(tree.BranchEdge(v), paths[s][v].front().edge);
        EXPECT_EQ(tree.Branch(v), graph.Head(paths[s][v].front()));
      }
    }
    for (int s = 0; s < n; ++s) {
      for (int t = 0; t < n; ++t) {
        if (!reached[s][t]) continue;
        // P_st = P_ts as edge sets (uniqueness of lexicographic paths).
        EXPECT_EQ(SortedEdges(paths[s][t]), SortedEdges(paths[t][s]));
        // Every subpath P_ab of P_st is the chosen P_ab (Definition 1).
        const Path& path = paths[s][t];
        std::vector<int> vertices{s};
        for (const OrientedEdge& o : path) vertices.push_back(graph.Head(o));
        for (size_t i = 0; i < vertices.size(); ++i) {
          for (size_t j = i + 1; j < vertices.size(); ++j) {
            const Path sub(path.begin() + i, path.begin() + j);
            EXPECT_EQ(SortedEdges(sub),
                      SortedEdges(paths[vertices[i]][vertices[j]]));
          }
        }
      }
    }
  }
}

TEST(LexDijkstra, RunUntilSettledAgreesOnTheTargets) {
  std::mt19937 rng(8);
  testing::RandomGraphOptions options;
  options.max_vertices = 40;
  options.max_edges = 80;
  options.max_weight = 3;
  for (int trial = 0; trial < 20; ++trial) {
    const Graph graph = testing::RandomGraph(options, &rng);
    LexDijkstra full(graph), partial(graph);
    std::uniform_int_distribution<int> vertex(0, graph.NumVertices() - 1);
    const int s = vertex(rng);
    full.Run(s);
    const std::vector<int> targets{vertex(rng), vertex(rng), vertex(rng)};
    partial.RunUntilSettled(s, targets);
    for (const int t : targets) {
      ASSERT_EQ(partial.Reached(t), full.Reached(t));
      if (!full.Reached(t)) continue;
      EXPECT_EQ(partial.ParentEdge(t), full.ParentEdge(t));
      EXPECT_EQ(partial.BranchEdge(t), full.BranchEdge(t));
      EXPECT_EQ(partial.Distance(t), full.Distance(t));
    }
    EXPECT_LE(partial.SettledOrder().size(), full.SettledOrder().size());
  }
}

// Truncated at radius R, a run settles exactly the ball d <= R, with the full
// run's paths there (the same tie-breaks); one instance serves both runs, so
// the reset after a truncated run is exercised too.
TEST(LexDijkstra, TruncatedRunIsTheFullTreeInsideTheBall) {
  std::mt19937 rng(12);
  testing::RandomGraphOptions options;
  options.max_vertices = 40;
  options.max_edges = 90;
  for (int trial = 0; trial < 60; ++trial) {
    const int64_t kMaxWeights[] = {1, 3, int64_t{1} << 40};
    options.max_weight = kMaxWeights[trial % 3];
    const Graph graph = testing::RandomGraph(options, &rng);
    LexDijkstraOptions lex_options;
    lex_options.perturb = trial % 2 == 0;
    LexDijkstra full(graph, lex_options), truncated(graph, lex_options);
    std::uniform_int_distribution<int> vertex(0, graph.NumVertices() - 1);
    for (int run = 0; run < 5; ++run) {
      const int s = vertex(rng);
      full.Run(s);
      EXPECT_TRUE(full.Complete());
      int64_t eccentricity = 0;
      for (int v = 0; v < graph.NumVertices(); ++v) {
        if (full.Reached(v)) {
          eccentricity = std::max(eccentricity, full.Distance(v));
        }
      }
      // A radius at a vertex's distance (ties at the boundary), or between.
      std::uniform_int_distribution<int> pick(0, graph.NumVertices() - 1);
      const int at = pick(rng);
      const int64_t radius =
          (full.Reached(at) ? full.Distance(at) : 0) + (run % 2);
      truncated.Run(s, radius);
      for (int v = 0; v < graph.NumVertices(); ++v) {
        const bool inside = full.Reached(v) && full.Distance(v) <= radius;
        ASSERT_EQ(truncated.Reached(v), inside) << "trial " << trial;
        if (!inside) continue;
        EXPECT_EQ(truncated.Distance(v), full.Distance(v));
        EXPECT_EQ(truncated.Perturbation(v), full.Perturbation(v));
        EXPECT_EQ(truncated.ParentEdge(v), full.ParentEdge(v));
        EXPECT_EQ(truncated.BranchEdge(v), full.BranchEdge(v));
        EXPECT_EQ(truncated.NumEdges(v), full.NumEdges(v));
      }
      // Complete unless vertices beyond the radius were queued.
      if (radius >= eccentricity) {
        EXPECT_TRUE(truncated.Complete());
      } else {
        EXPECT_FALSE(truncated.Complete());
      }
    }
  }
}

TEST(ForEachLexDijkstraTree, SameTreesForEveryThreadCount) {
  std::mt19937 rng(6);
  testing::RandomGraphOptions options;
  options.max_vertices = 60;
  options.max_edges = 120;
  const Graph graph = testing::RandomGraph(options, &rng);
  const int n = graph.NumVertices();
  std::vector<std::vector<int>> reference;
  for (const int threads : {1, 2, 5}) {
    std::vector<std::vector<int>> parents(n);
    std::vector<int> visits(n, 0);
    ForEachLexDijkstraTree(graph, threads, [&](int, const LexDijkstra& tree) {
      ++visits[tree.source()];
      for (int v = 0; v < n; ++v) {
        parents[tree.source()].push_back(tree.ParentEdge(v));
      }
    });
    EXPECT_EQ(visits, std::vector<int>(n, 1));
    if (reference.empty()) reference = parents;
    EXPECT_EQ(parents, reference) << threads << " threads";
  }
  std::vector<int> dijkstra_visits(n, 0);
  ForEachDijkstraTree(graph, 2, [&](int, int source, const Dijkstra& tree) {
    ++dijkstra_visits[source];
    EXPECT_TRUE(tree.Reached(source));
  });
  EXPECT_EQ(dijkstra_visits, std::vector<int>(n, 1));
}

TEST(Dijkstra, DistancesEqualLexDijkstraIncludingLargeWeights) {
  std::mt19937 rng(4);
  testing::RandomGraphOptions options;
  options.max_vertices = 30;
  options.max_edges = 60;
  for (int trial = 0; trial < 20; ++trial) {
    // Weights above MonotoneQueue::kMaxBucketWeight switch to the heap.
    options.max_weight = trial % 2 ? 5 : 1000000;
    const Graph graph = testing::RandomGraph(options, &rng);
    Dijkstra plain(graph);
    LexDijkstra lex(graph);
    for (int s = 0; s < graph.NumVertices(); ++s) {
      plain.Run(s);
      lex.Run(s);
      for (int v = 0; v < graph.NumVertices(); ++v) {
        ASSERT_EQ(plain.Reached(v), lex.Reached(v));
        if (plain.Reached(v)) {
          EXPECT_EQ(plain.Distance(v), lex.Distance(v));
        }
      }
    }
  }
}

}  // namespace
}  // namespace mcb
}  // namespace cbpgo
