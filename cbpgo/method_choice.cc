#include "cbpgo/method_choice.h"

#include <cstdio>

namespace cbpgo {

MethodChoice ChooseMethod(int num_vertices, int num_edges,
                          Initialization requested, double rotation_noise) {
  MethodChoice choice;
  const int nu = num_edges - num_vertices + 1;
  const double ratio =
      num_vertices > 0 ? static_cast<double>(nu) / num_vertices : 0.0;
  const bool vertex_based = ratio > kAutoVertexBasedCycleRatio;
  choice.method =
      vertex_based ? Method::kVertexBased : Method::kCycleBasedMinimumBasis;
  choice.initialization = requested;
  if (vertex_based && (requested == Initialization::kDefault ||
                       requested == Initialization::kMeasurements)) {
    choice.initialization = Initialization::kChordal;
  }
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), "nu / |V| = %d / %d = %.2f %s %.1f",
                nu, num_vertices, ratio, vertex_based ? ">" : "<=",
                kAutoVertexBasedCycleRatio);
  choice.reason = std::string(MethodToString(choice.method)) + ": " + buffer +
                  (vertex_based ? " (the cycle space is the larger system)"
                                : " (the cycle space is the smaller system)");
  const bool from_measurements = requested == Initialization::kDefault ||
                                 requested == Initialization::kMeasurements;
  if (!vertex_based && from_measurements) {
    choice.also_from_chordal = rotation_noise > kAutoTwoStartRotationNoise;
    std::snprintf(buffer, sizeof(buffer),
                  "; rotation noise of the odometry cycles ~%.3f rad %s %.2f",
                  rotation_noise, choice.also_from_chordal ? ">" : "<=",
                  kAutoTwoStartRotationNoise);
    choice.reason += buffer;
    if (choice.also_from_chordal) {
      choice.reason += ": from the measurements, then from the chordal "
                       "relaxation unless the first converged in < " +
                       std::to_string(kAutoChordalStartIterations) +
                       " iterations, the lower f kept";
    } else {
      choice.reason += ": from the measurements";
    }
  }
  return choice;
}

}  // namespace cbpgo
