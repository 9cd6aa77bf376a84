// Cycle-consistency check of a pose graph's measurements: which loops of the
// graph do not close within their noise, and which edges (loop closures) are
// to blame. Vertex-based tools cannot offer it: the test needs the cycle
// space (Sec. V of the paper).
//
// For every cycle i of a cycle basis (minimum by default, Sec. VI) the
// measurements Z_k compose to C_i = prod_(k, s) in cycle i Z_k^s, which is the
// identity for exact measurements (Eq. (4)). Its error beta_i = Log(C_i)
// (tangent order of types.h) is, with the noise model Z_k = Z̄_k Exp(n_k),
// n_k ~ N(0, Omega_k^-1), to first order
//     beta_i ≈ sum_k G_ik n_k,   Sigma_beta_i = sum_k G_ik Omega_k^-1 G_ik^T,
// with G_ik = d Log(C_i) / d xi_k the cycle Jacobian blocks of
// cycle_linearization.h evaluated at the measurements. Hence
//     chi2_i = beta_i^T Sigma_beta_i^-1 beta_i ~ chi2(d),  d = 3 (2D) or 6
//     (3D),
// and cycle i is flagged when chi2_i exceeds the `confidence` quantile of
// chi2(d) (chi_square.h): a consistent cycle is flagged with probability
// 1 - confidence.
//
// Suspects. A wrong measurement makes every cycle through it inconsistent.
// The flagged cycles are explained greedily (a set cover): repeatedly take
// the edge that lies on the most still-unexplained flagged cycles; ties go to
// the edge on fewer consistent (unflagged) cycles, then to loop closures
// (|id_end - id_begin| != 1, the odometry rule of spanning_tree.h), then to
// the larger sum of chi2 over its flagged cycles, then to the lower index. The
// chosen edges, in that order, are the suspects; each explains the flagged
// cycles it was chosen for.

#ifndef CBPGO_CYCLE_CONSISTENCY_H_
#define CBPGO_CYCLE_CONSISTENCY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "cbpgo/mcb/graph.h"
#include "cbpgo/types.h"

namespace cbpgo {

struct CycleConsistencyOptions {
  // False, with a reason, if an option is out of range.
  bool IsValid(std::string* error) const;

  // Minimum cycle basis (short cycles: sharper blame) or the fundamental
  // basis of a BFS tree.
  bool minimum_cycle_basis = true;
  // Flag a cycle when P(chi2(d) <= chi2_i) exceeds this, in (0, 1).
  double confidence = 0.99;
  int num_threads = 0;  // for the cycle basis; 0 = all cores
  int64_t max_memory_bytes = int64_t{16} << 30;  // cycle basis memory cap
};

struct CycleCheck {
  // The cycle as (constraint index, direction) in walk order.
  mcb::Cycle cycle;
  Eigen::VectorXd error;  // beta = Log(C), size 3 or 6
  double chi_square = 0.0;
  bool flagged = false;
};

struct SuspectEdge {
  int constraint = 0;  // index into the input constraints
  int id_begin = 0;
  int id_end = 0;
  int num_cycles = 0;     // basis cycles through the edge
  int num_flagged = 0;    // of them flagged
  int num_explained = 0;  // flagged cycles attributed to it (>= 1)
};

struct CycleConsistencyReport {
  int dimension = 0;           // 2 or 3
  int degrees_of_freedom = 0;  // 3 or 6
  double confidence = 0.0;
  double threshold = 0.0;  // the chi2 quantile a cycle is compared with
  int num_flagged = 0;
  std::vector<CycleCheck> cycles;     // basis order
  std::vector<SuspectEdge> suspects;  // ranked, most suspect first

  // CSV, one record per line, the record kind first:
  //   # comment lines with the totals
  //   cycle,index,length,chi_square,flagged,beta_1;...;beta_d,edges
  //   suspect,rank,constraint,id_begin,id_end,num_cycles,num_flagged,num_explained
  // where edges is "k+" / "k-" (constraint index, direction) joined by ';'.
  std::string ToCsv() const;
  // One line: cycles, flagged, suspects, threshold.
  std::string BriefReport() const;
};

// Checks every cycle of a basis of the graph of `constraints` (edge index =
// constraint index; any number of connected components). Returns false with
// *error if an option is invalid, an information matrix is not positive
// definite, or the cycle basis fails (memory cap).
bool CheckCycleConsistency(const CycleConsistencyOptions& options,
                           const VectorOfConstraints& constraints,
                           CycleConsistencyReport* report, std::string* error);
bool CheckCycleConsistency(const CycleConsistencyOptions& options,
                           const VectorOfConstraints2d& constraints,
                           CycleConsistencyReport* report, std::string* error);

}  // namespace cbpgo

#endif  // CBPGO_CYCLE_CONSISTENCY_H_
