#include "cbpgo/io/solver_summary_json.h"

#include "cbpgo/io/json_writer.h"

namespace cbpgo {

std::string SolverSummaryToJson(const SolverSummary& summary) {
  JsonWriter json;
  json.BeginObject();
  json.Key("method").String(MethodToString(summary.method));
  if (!summary.method_reason.empty()) {
    json.Key("method_reason").String(summary.method_reason);
  }
  json.Key("init").String(InitializationToString(summary.initialization));
  json.Key("dimension").Int(summary.dimension);
  json.Key("vertices").Int(summary.num_vertices);
  json.Key("edges").Int(summary.num_edges);
  json.Key("nu").Int(summary.nu);
  json.Key("fixed_vertices").Int(summary.num_fixed_vertices);
  json.Key("priors").Int(summary.num_priors);
  // Per tag: lines that look like constraints and were not read.
  json.Key("skipped_constraint_lines").BeginObject();
  for (const auto& [tag, lines] : summary.skipped_constraint_lines) {
    json.Key(tag).Int(lines);
  }
  json.EndObject();
  json.Key("reduced_vertices").Int(summary.reduced_vertices);
  json.Key("reduced_edges").Int(summary.reduced_edges);
  json.Key("mcb_total_weight").Int(summary.cycle_basis_total_weight);
  json.Key("iterations").Int(summary.iterations);
  json.Key("initial_cost").Double(summary.initial_cost);
  json.Key("final_cost").Double(summary.final_cost);
  json.Key("robust_loss").Bool(summary.has_loss_function);
  json.Key("initial_robust_cost").Double(summary.initial_robust_cost);
  json.Key("final_robust_cost").Double(summary.final_robust_cost);
  json.Key("robust_starts").Int(summary.num_robust_starts);
  json.Key("robust_start").Int(summary.robust_start);
  json.Key("robust_restarts").Int(summary.num_robust_restarts);
  json.Key("rehabilitated").Int(summary.num_rehabilitated);
  json.Key("factorizations").Int(summary.num_factorizations);
  json.Key("preconditioned_steps").Int(summary.num_preconditioned_steps);
  json.Key("rejected_edges").BeginArray();
  for (const int k : summary.rejected_edges) json.Int(k);
  json.EndArray();
  json.Key("robust").Bool(summary.robust);
  if (summary.robust) {
    // Per edge, in input order: the decision, its reason and statistics.
    json.Key("edge_decisions").BeginArray();
    for (const EdgeDecision& d : summary.edge_decisions) {
      json.BeginObject();
      json.Key("decision").String(EdgeDecisionKindToString(d.kind));
      json.Key("reason").String(EdgeDecisionReasonToString(d.reason));
      json.Key("odometry_chi2").Double(d.odometry_chi_square);
      json.Key("posterior_chi2").Double(d.posterior_chi_square);
      json.Key("spread").Double(d.spread);
      json.Key("round").Int(d.round);
      json.Key("s").Double(d.s);
      json.EndObject();
    }
    json.EndArray();
    json.Key("robust_rounds").Int(summary.robust_rounds);
    json.Key("robust_variance_factor").Double(summary.robust_variance_factor);
    json.Key("robust_information_scale")
        .Double(summary.robust_information_scale);
    json.Key("robust_gauss_newton_iterations")
        .Int(summary.robust_gauss_newton_iterations);
  }
  json.Key("max_constraint_residual").Double(summary.max_constraint_residual);
  json.Key("converged").Bool(summary.converged());
  json.Key("termination")
      .String(TerminationTypeToString(summary.termination_type));
  json.Key("message").String(summary.message);
  json.Key("threads").Int(summary.num_threads);
  json.Key("seconds").BeginObject();
  json.Key("total").Double(summary.total_seconds);
  for (const auto& [stage, seconds] : summary.stage_seconds) {
    json.Key(stage).Double(seconds);
  }
  json.EndObject();
  json.Key("iterations_log").BeginArray();
  for (const IterationSummary& iteration : summary.iterations_log) {
    json.BeginObject();
    json.Key("iteration").Int(iteration.iteration);
    json.Key("cost").Double(iteration.cost);
    json.Key("robust_cost").Double(iteration.robust_cost);
    json.Key("constraint_norm").Double(iteration.constraint_norm);
    json.Key("step_norm").Double(iteration.step_norm);
    json.Key("step_size").Double(iteration.step_size);
    json.Key("seconds").Double(iteration.seconds);
    json.EndObject();
  }
  json.EndArray();
  json.EndObject();
  return json.str();
}

}  // namespace cbpgo
