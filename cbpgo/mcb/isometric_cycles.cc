#include "cbpgo/mcb/isometric_cycles.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "cbpgo/mcb/check.h"
#include "cbpgo/mcb/parallel_for.h"

namespace cbpgo {
namespace mcb {

void AppendHortonCandidates(const Graph& graph, const LexDijkstra& tree,
                            std::vector<HortonCandidate>* candidates) {
  const int x = tree.source();
  // Every edge is written to the next slot and kept only if it qualifies:
  // the tests below depend on the tree shape and mispredict as branches
  // (with the perturbed order they were ~2/3 of this loop's time).
  size_t size = candidates->size();
  candidates->resize(size + graph.NumEdges());
  HortonCandidate* out = candidates->data();
  for (int e = 0; e < graph.NumEdges(); ++e) {
    const Edge& edge = graph.edge(e);
    const int first_u = tree.BranchEdge(edge.u);
    const int first_v = tree.BranchEdge(edge.v);
    // Remark 4 / Lemma 2 preconditions: e on P_xu or P_xv, or both paths
    // leaving x by the same edge, give no simple cycle. (Unreached endpoints
    // answer -1; two unreached ones or a self-loop have first_u == first_v.)
    const bool keep = (first_u != first_v) & tree.Reached(edge.u) &
                      tree.Reached(edge.v) & (tree.ParentEdge(edge.u) != e) &
                      (tree.ParentEdge(edge.v) != e);
    HortonCandidate& candidate = out[size];
    candidate.source = x;
    candidate.edge = e;
    candidate.first_edge_u = first_u;
    candidate.first_edge_v = first_v;
    candidate.length = tree.NumEdges(edge.u) + tree.NumEdges(edge.v) + 1;
    candidate.weight =
        tree.Distance(edge.u) + tree.Distance(edge.v) + edge.weight;
    size += keep;
  }
  candidates->resize(size);
}

void AppendHortonCandidatesInBand(const Graph& graph, const LexDijkstra& tree,
                                  int64_t min_weight_exclusive,
                                  int64_t max_weight,
                                  std::vector<HortonCandidate>* candidates) {
  const int x = tree.source();
  const size_t begin = candidates->size();
  // Only edges between settled vertices can qualify: with a truncated tree
  // this visits the ball's edges instead of all |E| (the point of the band).
  for (const int a : tree.SettledOrder()) {
    const int64_t distance_a = tree.Distance(a);
    for (const Incidence& incidence : graph.Incident(a)) {
      const int e = incidence.edge;
      const Edge& edge = graph.edge(e);
      // Each edge once, from its u end; self-loops give no candidate.
      if (edge.u != a || edge.v == a || !tree.Reached(edge.v)) continue;
      const int64_t weight = distance_a + tree.Distance(edge.v) + edge.weight;
      if (weight <= min_weight_exclusive || weight > max_weight) continue;
      const int first_u = tree.BranchEdge(a);
      const int first_v = tree.BranchEdge(edge.v);
      // The degeneracy tests of AppendHortonCandidates.
      if (first_u == first_v || tree.ParentEdge(a) == e ||
          tree.ParentEdge(edge.v) == e) {
        continue;
      }
      HortonCandidate candidate;
      candidate.source = x;
      candidate.edge = e;
      candidate.first_edge_u = first_u;
      candidate.first_edge_v = first_v;
      candidate.length = tree.NumEdges(a) + tree.NumEdges(edge.v) + 1;
      candidate.weight = weight;
      candidates->push_back(candidate);
    }
  }
  std::sort(candidates->begin() + begin, candidates->end(),
            [](const HortonCandidate& p, const HortonCandidate& q) {
              return p.edge < q.edge;
            });
}

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

// Appends the self-loops of the weight band (and of `relevant_edge` if not
// null) as 1-cycles, then sorts every candidate by (weight, source, edge).
void AppendSelfLoopsAndSort(const Graph& graph,
                            const IsometricCyclesOptions& options,
                            const std::vector<char>* relevant_edge,
                            std::vector<IsometricCycle>* cycles) {
  for (int e = 0; e < graph.NumEdges(); ++e) {
    const Edge& edge = graph.edge(e);
    if (edge.u != edge.v ||
        (relevant_edge != nullptr && !(*relevant_edge)[e]) ||
        edge.weight <= options.min_weight_exclusive ||
        edge.weight > options.max_weight) {
      continue;
    }
    IsometricCycle cycle;
    cycle.weight = edge.weight;
    cycle.source = edge.u;
    cycle.edge = e;
    cycle.walk = {OrientedEdge{e, 1}};
    cycle.edges = {e};
    cycles->push_back(std::move(cycle));
  }
  std::sort(cycles->begin(), cycles->end(),
            [](const IsometricCycle& a, const IsometricCycle& b) {
              return std::tie(a.weight, a.source, a.edge) <
                     std::tie(b.weight, b.source, b.edge);
            });
}

std::string MemoryMessage(const char* stage, int64_t bytes, int64_t cap) {
  // MiB rounded up: "~1 MiB > 1 MiB" would read as no excess.
  return std::string("minimum cycle basis needs more memory than allowed (") +
         stage + ": ~" + std::to_string((bytes + (1 << 20) - 1) >> 20) +
         " MiB > max_memory_bytes " + std::to_string(cap >> 20) + " MiB)";
}

constexpr uint8_t kNotInTree = 255;

// The answer to one Lemma-2 query (x', v): first and last edge of P_x'v.
struct Answer {
  int first = -1;
  int last = -1;
};

}  // namespace

bool ComputeIsometricCycles(const Graph& graph,
                            const IsometricCyclesOptions& options,
                            std::vector<IsometricCycle>* cycles,
                            IsometricCyclesStatistics* statistics,
                            std::string* error) {
  CBPGO_MCB_CHECK(options.num_threads >= 1);
  *statistics = IsometricCyclesStatistics();
  cycles->clear();
  const int n = graph.NumVertices();
  // Threads only pay off beyond ~10^6 arc relaxations in total: on tiny
  // reduced graphs (MIT: 37 vertices) starting them costs more than the work.
  const int64_t work = int64_t{n} * (graph.NumEdges() + 1);
  const int threads = static_cast<int>(std::max<int64_t>(
      1, std::min<int64_t>(options.num_threads, work / 1000000 + 1)));
  statistics->num_threads = threads;

  // Per-thread LexDijkstra: state, labels, nodes, settled order; CSR copy
  // and per-arc keys; candidate buffer.
  const int64_t per_thread_bytes =
      int64_t{n} * 56 +
      int64_t{graph.NumEdges()} * (2 * 24 + sizeof(HortonCandidate));
  const int64_t base_bytes = threads * per_thread_bytes + int64_t{n} * 32;
  if (base_bytes > options.max_memory_bytes) {
    *error = MemoryMessage("shortest-path workspaces", base_bytes,
                           options.max_memory_bytes);
    return false;
  }

  // Optional cache of every tree's first/last path edges, 2 bytes per pair:
  // an edge is stored as its position in the incidence list of the vertex it
  // is incident to (first edge at the source, last edge at v), so vertices of
  // degree > 255 disable the cache.
  int max_degree = 0;
  for (int x = 0; x < n; ++x)
    max_degree = std::max(max_degree, graph.Degree(x));
  const int64_t cache_bytes = int64_t{n} * n * 2;
  // Only for full trees: a truncated tree fills a small part of its row, and
  // allocating and filling |V|^2 bytes then costs more than pass 2 saves
  // (city10000, first deepening round: 1.08 s and 188 MB peak with the
  // cache, 0.56 s and 46 MB without).
  const bool cached = options.max_weight == LexDijkstra::kNoRadius &&
                      options.max_tree_cache_bytes > 0 && max_degree <= 255 &&
                      cache_bytes <= options.max_tree_cache_bytes &&
                      base_bytes + cache_bytes <= options.max_memory_bytes;
  statistics->trees_cached = cached;
  // position[e] = (index of e in Incident(u(e)), in Incident(v(e))).
  std::vector<std::pair<uint8_t, uint8_t>> position;
  auto position_at = [&](int e, int x) -> uint8_t {
    return graph.edge(e).u == x ? position[e].first : position[e].second;
  };
  std::vector<uint8_t> cached_first;  // [x * n + v]: BranchEdge(v), tree x
  std::vector<uint8_t> cached_last;   // [x * n + v]: ParentEdge(v), tree x
  if (cached) {
    position.resize(graph.NumEdges());
    for (int x = 0; x < n; ++x) {
      const std::vector<Incidence>& incident = graph.Incident(x);
      for (size_t k = 0; k < incident.size(); ++k) {
        auto& slot = position[incident[k].edge];
        (graph.edge(incident[k].edge).u == x ? slot.first : slot.second) =
            static_cast<uint8_t>(k);
      }
    }
    // Positions are <= 254; 255 marks a pair outside the (truncated) tree.
    cached_first.assign(static_cast<size_t>(n) * n, kNotInTree);
    cached_last.resize(static_cast<size_t>(n) * n);
  }
  const int64_t cache_in_use = cached ? cache_bytes : 0;

  // Pass 1: a tree per source, candidates per source (in edge order).
  auto start = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<LexDijkstra>> trees(threads);
  for (auto& tree : trees) tree.reset(new LexDijkstra(graph, options.shortest_paths));
  // Per-thread buffer of |E| slots (AppendHortonCandidates writes every
  // edge); each source keeps an exact-size copy of its candidates.
  std::vector<std::vector<HortonCandidate>> scratch(threads);
  std::vector<std::vector<HortonCandidate>> per_source(n);
  std::atomic<int64_t> total_candidates(0);
  std::atomic<bool> over_budget(false);
  const int64_t candidate_budget =
      (options.max_memory_bytes - base_bytes - cache_in_use) /
      static_cast<int64_t>(2 * sizeof(HortonCandidate) + 2 * sizeof(Answer) +
                           24);
  const bool band = options.min_weight_exclusive > 0 ||
                    options.max_weight != LexDijkstra::kNoRadius;
  // Enough for every candidate of the band (see the options).
  const int64_t radius = options.max_weight == LexDijkstra::kNoRadius
                             ? LexDijkstra::kNoRadius
                             : options.max_weight / 2;
  std::atomic<bool> truncated(false);
  ParallelFor(0, n, threads, [&](int thread, int x) {
    if (over_budget.load(std::memory_order_relaxed)) return;
    LexDijkstra& tree = *trees[thread];
    tree.Run(x, radius);
    if (!tree.Complete()) truncated.store(true, std::memory_order_relaxed);
    if (cached) {
      uint8_t* first = cached_first.data() + static_cast<size_t>(x) * n;
      uint8_t* last = cached_last.data() + static_cast<size_t>(x) * n;
      for (const int v : tree.SettledOrder()) {
        if (v == x) continue;
        first[v] = position_at(tree.BranchEdge(v), x);
        last[v] = position_at(tree.ParentEdge(v), v);
      }
    }
    scratch[thread].clear();
    if (band) {
      AppendHortonCandidatesInBand(graph, tree, options.min_weight_exclusive,
                                   options.max_weight, &scratch[thread]);
    } else {
      AppendHortonCandidates(graph, tree, &scratch[thread]);
    }
    per_source[x].assign(scratch[thread].begin(), scratch[thread].end());
    if (total_candidates.fetch_add(per_source[x].size()) +
            static_cast<int64_t>(per_source[x].size()) >
        candidate_budget) {
      over_budget = true;
    }
  });
  statistics->pass1_seconds = SecondsSince(start);
  statistics->trees_truncated = truncated.load();
  const int64_t num_candidates = total_candidates.load();
  statistics->num_candidates = num_candidates;
  const int64_t candidate_bytes =
      num_candidates *
      static_cast<int64_t>(sizeof(HortonCandidate) + 2 * sizeof(Answer) + 24);
  statistics->peak_memory_estimate_bytes =
      base_bytes + cache_in_use + 2 * candidate_bytes;
  if (over_budget) {
    *error = MemoryMessage("Horton candidates",
                           statistics->peak_memory_estimate_bytes,
                           options.max_memory_bytes);
    return false;
  }

  // Flatten to one array ordered by (source, edge); offset[x] starts x's.
  start = std::chrono::steady_clock::now();
  std::vector<int64_t> offset(n + 1, 0);
  for (int x = 0; x < n; ++x) offset[x + 1] = offset[x] + per_source[x].size();
  std::vector<HortonCandidate> candidates;
  candidates.reserve(num_candidates);
  for (int x = 0; x < n; ++x) {
    candidates.insert(candidates.end(), per_source[x].begin(),
                      per_source[x].end());
    std::vector<HortonCandidate>().swap(per_source[x]);
  }
  auto lookup = [&](int x, int e) -> int64_t {
    auto first = candidates.begin() + offset[x];
    auto last = candidates.begin() + offset[x + 1];
    auto it = std::lower_bound(
        first, last, e,
        [](const HortonCandidate& c, int edge) { return c.edge < edge; });
    return it != last && it->edge == e ? it - candidates.begin() : -1;
  };

  std::vector<Answer> answers;
  if (!cached) {
    // Queries: slot 2i+side of candidate i, side 0 takes u = u(e), side 1
    // u = v(e); none when x == u (Lemma 2, case 1). Bucketed by x'.
    std::vector<int64_t> query_offset(n + 1, 0);
    auto query_source = [&](const HortonCandidate& c, int side) {
      const int first = side == 0 ? c.first_edge_u : c.first_edge_v;
      return first < 0 ? -1 : graph.Opposite(first, c.source);
    };
    for (const HortonCandidate& c : candidates) {
      for (int side = 0; side < 2; ++side) {
        const int target = query_source(c, side);
        if (target >= 0) ++query_offset[target + 1];
      }
    }
    for (int x = 0; x < n; ++x) query_offset[x + 1] += query_offset[x];
    statistics->num_queries = query_offset[n];
    std::vector<int64_t> query_slot(query_offset[n]);
    {
      std::vector<int64_t> fill(query_offset.begin(), query_offset.end() - 1);
      for (int64_t i = 0; i < num_candidates; ++i) {
        for (int side = 0; side < 2; ++side) {
          const int target = query_source(candidates[i], side);
          if (target >= 0) query_slot[fill[target]++] = 2 * i + side;
        }
      }
    }
    auto query_vertex = [&](int64_t slot) {
      const Edge& e = graph.edge(candidates[slot / 2].edge);
      return slot % 2 == 0 ? e.v : e.u;  // v of the side
    };

    // Pass 2: answer every query from the tree of its x'.
    answers.resize(2 * num_candidates);
    {
      std::vector<std::vector<int>> targets(threads);
      ParallelFor(0, n, threads, [&](int thread, int x) {
        if (query_offset[x] == query_offset[x + 1]) return;
        std::vector<int>& wanted = targets[thread];
        wanted.clear();
        for (int64_t q = query_offset[x]; q < query_offset[x + 1]; ++q) {
          wanted.push_back(query_vertex(query_slot[q]));
        }
        LexDijkstra& tree = *trees[thread];
        tree.RunUntilSettled(x, wanted, radius);
        for (int64_t q = query_offset[x]; q < query_offset[x + 1]; ++q) {
          const int v = query_vertex(query_slot[q]);
          if (!tree.Reached(v)) continue;
          answers[query_slot[q]] =
              Answer{tree.BranchEdge(v), tree.ParentEdge(v)};
        }
      });
    }
    std::vector<int64_t>().swap(query_slot);
  }  // !cached
  trees.clear();
  auto answer = [&](int64_t slot, int x_prime, int v) {
    if (!cached) return answers[slot];
    // Queried pairs are distinct vertices of one component (non-degenerate
    // candidates), so the entry was written in pass 1 unless v lies outside
    // x_prime's truncated tree (then, as in pass 2, no link: case 2c).
    const size_t at = static_cast<size_t>(x_prime) * n + v;
    if (cached_first[at] == kNotInTree) return Answer();
    return Answer{graph.Incident(x_prime)[cached_first[at]].edge,
                  graph.Incident(v)[cached_last[at]].edge};
  };

  // Lemma 2 links.
  std::vector<int64_t> link(2 * num_candidates, -1);
  for (int64_t i = 0; i < num_candidates; ++i) {
    const HortonCandidate& c = candidates[i];
    const Edge& e = graph.edge(c.edge);
    for (int side = 0; side < 2; ++side) {
      const int u = side == 0 ? e.u : e.v;
      const int v = side == 0 ? e.v : e.u;
      if (c.source == u) {
        link[2 * i + side] = lookup(v, c.edge);  // case 1
        continue;
      }
      const int first = side == 0 ? c.first_edge_u : c.first_edge_v;
      const int x_prime = graph.Opposite(first, c.source);
      const Answer reply = answer(2 * i + side, x_prime, v);
      if (reply.first == first) {
        link[2 * i + side] = lookup(x_prime, c.edge);  // case 2a
      } else if (reply.last == c.edge) {
        link[2 * i + side] = lookup(v, first);  // case 2b
      }  // else case 2c: not isometric
    }
  }
  std::vector<Answer>().swap(answers);
  std::vector<uint8_t>().swap(cached_first);
  std::vector<uint8_t>().swap(cached_last);

  // Theorem 1: walk each double-linked cycle of representations.
  std::vector<char> visited(num_candidates, 0);
  std::vector<int64_t> members;
  struct AtVertex {
    int vertex;
    int edge_a;
    int edge_b;
  };
  std::vector<AtVertex> at_vertex;
  auto incident = [&](const HortonCandidate& c, int side) {
    const Edge& e = graph.edge(c.edge);
    if (side == 0) return c.source == e.u ? c.edge : c.first_edge_u;
    return c.source == e.v ? c.edge : c.first_edge_v;
  };
  for (int64_t i = 0; i < num_candidates; ++i) {
    if (visited[i]) continue;
    members.clear();
    bool isometric = true;
    int64_t previous = -1;
    int64_t current = i;
    while (true) {
      visited[current] = 1;
      members.push_back(current);
      const int64_t l0 = link[2 * current];
      const int64_t l1 = link[2 * current + 1];
      if (l0 < 0 || l1 < 0) {
        isometric = false;
        break;
      }
      const int64_t next = l0 != previous ? l0 : l1;
      const bool mutual =
          link[2 * next] == current || link[2 * next + 1] == current;
      if (!mutual) {
        isometric = false;
        break;
      }
      if (next == i) break;
      if (visited[next] ||
          static_cast<int>(members.size()) >= candidates[i].length) {
        isometric = false;
        break;
      }
      previous = current;
      current = next;
    }
    if (!isometric ||
        static_cast<int>(members.size()) != candidates[i].length) {
      continue;
    }
    // One representation per cycle vertex; chain their incident edges.
    at_vertex.clear();
    for (const int64_t m : members) {
      at_vertex.push_back(AtVertex{candidates[m].source,
                                   incident(candidates[m], 0),
                                   incident(candidates[m], 1)});
    }
    std::sort(at_vertex.begin(), at_vertex.end(),
              [](const AtVertex& a, const AtVertex& b) {
                return a.vertex < b.vertex;
              });
    IsometricCycle cycle;
    cycle.source = candidates[i].source;
    cycle.edge = candidates[i].edge;
    cycle.weight = candidates[i].weight;
    int x = cycle.source;
    int g = incident(candidates[i], 0);
    bool consistent = true;
    for (int step = 0; step < candidates[i].length; ++step) {
      cycle.walk.push_back(OrientedEdge{g, graph.DirectionFrom(g, x)});
      x = graph.Opposite(g, x);
      auto it = std::lower_bound(
          at_vertex.begin(), at_vertex.end(), x,
          [](const AtVertex& a, int vertex) { return a.vertex < vertex; });
      if (it == at_vertex.end() || it->vertex != x) {
        consistent = false;
        break;
      }
      g = it->edge_a == g ? it->edge_b : it->edge_a;
    }
    consistent = consistent && x == cycle.source &&
                 graph.Weight(cycle.walk) == cycle.weight;
    CBPGO_MCB_CHECK(consistent);  // Theorem 1 guarantees it
    for (const OrientedEdge& oriented : cycle.walk) {
      cycle.edges.push_back(oriented.edge);
    }
    std::sort(cycle.edges.begin(), cycle.edges.end());
    cycles->push_back(std::move(cycle));
  }

  // Self-loops: isometric 1-cycles (those of the band).
  AppendSelfLoopsAndSort(graph, options, nullptr, cycles);
  statistics->pass2_seconds = SecondsSince(start);
  return true;
}

bool ComputeHortonCyclesFromSources(const Graph& graph,
                                    const std::vector<int>& sources,
                                    const std::vector<char>& relevant_edge,
                                    const IsometricCyclesOptions& options,
                                    std::vector<IsometricCycle>* cycles,
                                    IsometricCyclesStatistics* statistics,
                                    std::string* error) {
  CBPGO_MCB_CHECK(options.num_threads >= 1);
  *statistics = IsometricCyclesStatistics();
  cycles->clear();
  const auto start = std::chrono::steady_clock::now();
  const int n = graph.NumVertices();
  const int num_sources = static_cast<int>(sources.size());
  const int64_t work = int64_t{num_sources} * (graph.NumEdges() + 1);
  const int threads = static_cast<int>(std::max<int64_t>(
      1, std::min<int64_t>({options.num_threads, work / 1000000 + 1,
                            std::max(num_sources, 1)})));
  statistics->num_threads = threads;
  const int64_t radius = options.max_weight == LexDijkstra::kNoRadius
                             ? LexDijkstra::kNoRadius
                             : options.max_weight / 2;
  std::vector<std::unique_ptr<LexDijkstra>> trees(threads);
  for (auto& tree : trees) {
    tree.reset(new LexDijkstra(graph, options.shortest_paths));
  }
  // Per thread: whether the tree path to v holds a relevant edge.
  std::vector<std::vector<char>> on_path(threads, std::vector<char>(n, 0));
  std::vector<std::vector<IsometricCycle>> per_source(num_sources);
  std::atomic<bool> truncated(false);
  std::atomic<int64_t> bytes(0);
  std::atomic<bool> over_budget(false);
  ParallelFor(0, num_sources, threads, [&](int thread, int index) {
    if (over_budget.load(std::memory_order_relaxed)) return;
    const int x = sources[index];
    LexDijkstra& tree = *trees[thread];
    tree.Run(x, radius);
    if (!tree.Complete()) truncated.store(true, std::memory_order_relaxed);
    std::vector<char>& relevant_to = on_path[thread];
    for (const int v : tree.SettledOrder()) {  // parents first
      relevant_to[v] = v != x && (relevant_to[tree.Parent(v)] ||
                                  relevant_edge[tree.ParentEdge(v)]);
    }
    std::vector<HortonCandidate> band;
    AppendHortonCandidatesInBand(graph, tree, options.min_weight_exclusive,
                                 options.max_weight, &band);
    int64_t added = 0;
    for (const HortonCandidate& c : band) {
      const Edge& e = graph.edge(c.edge);
      if (!relevant_edge[c.edge] && !relevant_to[e.u] && !relevant_to[e.v]) {
        continue;  // dependent on the accepted cycles, and stays so
      }
      IsometricCycle cycle;
      cycle.weight = c.weight;
      cycle.source = x;
      cycle.edge = c.edge;
      cycle.walk = tree.PathTo(e.u);
      cycle.walk.push_back(OrientedEdge{c.edge, 1});
      const Path back = tree.PathTo(e.v);
      for (auto it = back.rbegin(); it != back.rend(); ++it) {
        cycle.walk.push_back(OrientedEdge{it->edge, -it->direction});
      }
      for (const OrientedEdge& oriented : cycle.walk) {
        cycle.edges.push_back(oriented.edge);
      }
      std::sort(cycle.edges.begin(), cycle.edges.end());
      added += static_cast<int64_t>(sizeof(IsometricCycle) +
                                    cycle.walk.size() * 12);
      per_source[index].push_back(std::move(cycle));
    }
    if (bytes.fetch_add(added) + added > options.max_memory_bytes) {
      over_budget = true;
    }
  });
  statistics->trees_truncated = truncated.load();
  statistics->peak_memory_estimate_bytes = bytes.load();
  if (over_budget) {
    *error = MemoryMessage("Horton candidates of the late rounds",
                           bytes.load(), options.max_memory_bytes);
    return false;
  }
  for (auto& list : per_source) {
    statistics->num_candidates += static_cast<int64_t>(list.size());
    for (IsometricCycle& cycle : list) cycles->push_back(std::move(cycle));
    std::vector<IsometricCycle>().swap(list);
  }
  AppendSelfLoopsAndSort(graph, options, &relevant_edge, cycles);
  statistics->pass1_seconds = SecondsSince(start);
  return true;
}

}  // namespace mcb
}  // namespace cbpgo
