#ifndef CBPGO_IO_SOLVER_SUMMARY_JSON_H_
#define CBPGO_IO_SOLVER_SUMMARY_JSON_H_

#include <string>

#include "cbpgo/solver.h"

namespace cbpgo {

// The machine-readable form of a SolverSummary written by the tools'
// --summary_json:
//   {"method", "init", "dimension", "vertices", "edges", "nu",
//    "reduced_vertices", "reduced_edges", "mcb_total_weight", "iterations",
//    "initial_cost", "final_cost", robust fields ("robust_loss",
//    "initial_robust_cost", "final_robust_cost", "rejected_edges", "robust",
//    with --robust "edge_decisions": [{"decision", "reason",
//    "odometry_chi2", "posterior_chi2", "spread", "round", "s"}, ...] in
//    edge order, "robust_rounds", "robust_gauss_newton_iterations"),
//    "max_constraint_residual", "converged",
//    "termination", "message", "threads",
//    "seconds": {"total", <stage>...},
//    "iterations_log": [{"iteration", "cost", "constraint_norm", "step_norm",
//                        "step_size", "seconds"}, ...]}
// Costs are the shared objective f of objective.h. Non-finite numbers are
// written as null.
std::string SolverSummaryToJson(const SolverSummary& summary);

}  // namespace cbpgo

#endif  // CBPGO_IO_SOLVER_SUMMARY_JSON_H_
