// Undirected multigraph for cycle-basis computations.
//
// Vertices are 0..NumVertices()-1. Edge e (0..NumEdges()-1, insertion order)
// joins endpoints u(e) and v(e) and has a positive integer weight (default 1).
// Self-loops (u == v) and parallel edges are first-class: paths and cycles are
// always described by edges, never by vertex sequences (Sec. VI-E of the
// paper), so two parallel edges form a cycle of length 2 and a self-loop a
// cycle of length 1.
//
// Adjacency: Incident(x) lists every (edge, neighbor) pair at x, in edge
// insertion order; a self-loop appears twice at its vertex, so
// Incident(x).size() == Degree(x).

#ifndef CBPGO_MCB_GRAPH_H_
#define CBPGO_MCB_GRAPH_H_

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace cbpgo {
namespace mcb {

struct Edge {
  int u = 0;
  int v = 0;
  int64_t weight = 1;
};

// One traversal of an edge: direction +1 walks u(edge) -> v(edge), -1 walks
// v(edge) -> u(edge). A self-loop is always traversed with direction +1.
struct OrientedEdge {
  int edge = 0;
  int direction = 1;
};

inline bool operator==(const OrientedEdge& a, const OrientedEdge& b) {
  return a.edge == b.edge && a.direction == b.direction;
}

// A cycle as a closed walk in walk order: the head of each oriented edge is
// the tail of the next one, the head of the last is the tail of the first,
// and no edge is repeated.
using Cycle = std::vector<OrientedEdge>;

// A path from a start vertex as oriented edges in walk order (may be empty).
using Path = std::vector<OrientedEdge>;

struct Incidence {
  int edge = 0;
  int neighbor = 0;
};

class Graph {
 public:
  Graph() = default;
  explicit Graph(int num_vertices);

  // Returns the index of the new vertex.
  int AddVertex();
  // Returns the index of the new edge. Requires valid endpoints, weight > 0.
  int AddEdge(int u, int v, int64_t weight = 1);

  int NumVertices() const { return static_cast<int>(adjacency_.size()); }
  int NumEdges() const { return static_cast<int>(edges_.size()); }
  const Edge& edge(int e) const { return edges_[e]; }
  const std::vector<Edge>& edges() const { return edges_; }
  const std::vector<Incidence>& Incident(int x) const { return adjacency_[x]; }
  // Number of edge ends at x; a self-loop counts twice.
  int Degree(int x) const { return static_cast<int>(adjacency_[x].size()); }

  // Endpoints of an oriented edge in walk direction.
  int Tail(const OrientedEdge& oriented) const;
  int Head(const OrientedEdge& oriented) const;
  // The other endpoint of edge e seen from its endpoint x.
  int Opposite(int e, int x) const;
  // The direction (+1/-1) of walking edge e away from its endpoint x.
  int DirectionFrom(int e, int x) const;

  // Labels every vertex with its connected component (0, 1, ... in order of
  // the smallest vertex of each component); returns the number of components.
  // `component` may be null.
  int ConnectedComponents(std::vector<int>* component) const;

  // ν = |E| - |V| + (number of components): the dimension of the cycle space
  // over GF(2), i.e. the size of every cycle basis.
  int CycleSpaceDimension() const;

  // Sum of the edge weights of a cycle or path.
  int64_t Weight(const std::vector<OrientedEdge>& walk) const;

  // True iff `cycle` is a non-empty closed walk in this graph (valid edges,
  // consecutive oriented edges meet, last meets first) that uses no edge
  // twice. Otherwise false with the reason in *why (may be null).
  bool IsCycle(const Cycle& cycle, std::string* why) const;

 private:
  std::vector<Edge> edges_;
  std::vector<std::vector<Incidence>> adjacency_;
};

// The topology of a graph given by arbitrary integer vertex ids (e.g. a pose
// graph file): every id in `id_pairs` or `extra_ids` becomes a vertex, dense
// index = rank of the id in ascending order; edge k joins the ids of
// id_pairs[k] (so edge index = pair index), weight 1. *ids (may be null)
// receives the ascending ids, i.e. dense index -> id.
Graph GraphFromIdPairs(const std::vector<std::pair<int, int>>& id_pairs,
                       const std::vector<int>& extra_ids,
                       std::vector<int>* ids);

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_GRAPH_H_
