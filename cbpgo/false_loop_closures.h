// False loop closures added to a pose graph: the outlier benchmark of robust
// pose-graph SLAM (Sünderhauf & Protzel, "Switchable Constraints for Robust
// Pose Graph SLAM", IROS 2012; their Vertigo package), so that robust
// solvers can be measured on graphs whose outliers are known.
//
// Protocol. Let V be the endpoints of the existing constraints, sorted by id;
// "index" is a position in V (ids need not be contiguous), n = |V|. N false
// loop closures are appended after the existing constraints, each from
// V[a] to V[b] with a < b:
//  - kRandom: (a, b) uniform over all index pairs with b >= a + 2;
//  - kLocal:  (a, b) uniform over the pairs with 2 <= b - a <= local_window;
//  - kGroup:  N / G groups of G = group_size edges (V[a + j], V[b + j]),
//             j = 0 .. G - 1, sharing one relative pose; (a, b) uniform over
//             the pairs with b - a >= G + 1 and b + G - 1 < n, so that the 2G
//             vertices are distinct and no edge is odometry.
// b = a + 1 is never drawn: that edge would be odometry, not a loop closure;
// b > a, so there are no self-loops.
//
// The measurement is drawn around the identity, whatever the true poses:
//  - 2D: x, y ~ N(0, translation_sigma), yaw ~ N(0, rotation_sigma_degrees);
//  - 3D: x, y, z ~ N(0, translation_sigma); roll, pitch, yaw each
//        ~ N(0, rotation_sigma_degrees), composed as Z-Y-X Euler angles,
//        R = Rz(yaw) Ry(pitch) Rx(roll) (the convention of TORO's EDGE3, see
//        io/pose_graph_reader.h).
// Per edge (per group in kGroup) the draws come in the order: a, b, then
// x, y, (z,) then yaw (2D) or roll, pitch, yaw (3D).
//
// The information matrix of every false edge is that of the graph's first loop
// closure (the first constraint with |id_end - id_begin| != 1), or of the first
// constraint if there is none: the outliers claim the confidence of the true
// loop closures, so that no solver can tell them by their information alone.
//
// Determinism: std::mt19937_64 seeded with `seed` and cbpgo's own samplers
// (internal/random.h), so a seed gives the same edges on every platform.

#ifndef CBPGO_FALSE_LOOP_CLOSURES_H_
#define CBPGO_FALSE_LOOP_CLOSURES_H_

#include <cstdint>
#include <string>
#include <vector>

#include "cbpgo/types.h"

namespace cbpgo {

struct FalseLoopClosureOptions {
  enum class Mode {
    kRandom,  // endpoints anywhere in the graph
    kLocal,   // the later endpoint within local_window vertices of the first
    kGroup,   // groups of group_size parallel edges sharing one measurement
  };

  // Returns false, with a reason, for options that no graph can satisfy.
  // (Whether the graph has enough vertices is checked by
  // AddFalseLoopClosures.)
  bool IsValid(std::string* error) const;

  int num_outliers = 100;  // N >= 0; a multiple of group_size in kGroup
  Mode mode = Mode::kRandom;
  int group_size = 10;    // G >= 1 (kGroup)
  int local_window = 20;  // >= 2 (kLocal)
  double translation_sigma = 0.3;      // meters, >= 0
  double rotation_sigma_degrees = 10;  // >= 0
  uint64_t seed = 0;
};

// "random", "local", "group".
const char* FalseLoopClosureModeToString(FalseLoopClosureOptions::Mode mode);
// The inverse of FalseLoopClosureModeToString; false for another string.
bool StringToFalseLoopClosureMode(const std::string& name,
                                  FalseLoopClosureOptions::Mode* mode);

// Appends options.num_outliers false loop closures to *constraints (protocol
// above); *false_edges receives their indices into *constraints, i.e.
// original size .. size - 1, in order. Returns false with *error, leaving
// *constraints unchanged and *false_edges empty, when the options are invalid,
// *constraints is empty or has too few vertices for the mode (kRandom and
// kLocal need 3, kGroup 2 * group_size + 1).
bool AddFalseLoopClosures(const FalseLoopClosureOptions& options,
                          VectorOfConstraints2d* constraints,
                          std::vector<int>* false_edges, std::string* error);
bool AddFalseLoopClosures(const FalseLoopClosureOptions& options,
                          VectorOfConstraints* constraints,
                          std::vector<int>* false_edges, std::string* error);

}  // namespace cbpgo

#endif  // CBPGO_FALSE_LOOP_CLOSURES_H_
