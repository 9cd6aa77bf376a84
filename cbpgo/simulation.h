// Simulated pose graphs with a known ground truth and a requested sparsity,
// for the Monte-Carlo experiments of Sec. IX-C of the paper (Fig. 5: re-noised
// benchmarks; Fig. 7: timing against the number of poses and the cycle ratio).
//
// Topology. The robot walks on a unit grid inside a box: in 2D it moves one
// cell forward per step and turns by multiples of 90 degrees (Manhattan-like);
// in 3D it moves along its body x axis with headings in the 24 rotations of the
// cube (yaw and pitch turns of 90 degrees). Pose i+1 follows pose i, and the
// odometry edge i -> i+1 always exists. Loop closures join poses i, j with
// |i - j| >= 2 whose cells are equal or adjacent (grid distance <= 1); they are
// drawn uniformly, without repetition, among all such pairs. The number of
// loop closures L is chosen so that the cycle ratio nu / |E| = L / (n - 1 + L)
// of the connected graph is the requested one (Sec. V); a walk with too
// few near pairs is repeated in a smaller box. Loop closures appear in time
// order, each after the odometry edge of its later pose, in a random
// direction (so that readers and solvers meet reversed edges).
//
// Noise (as Renoise): Z_k = T_i^-1 T_j Exp(n_k), n_k ~ N(0, diag(sigma^2)) in
// the tangent order [rho; phi] of types.h (exact SE(2)/SE(3) Exp of
// geometry/), information = diag(1 / sigma^2).
//
// Determinism: everything is drawn from std::mt19937_64 seeded with `seed`
// and cbpgo's own samplers (internal/random.h; no std::normal_distribution),
// so a seed gives the same graph on every platform.

#ifndef CBPGO_SIMULATION_H_
#define CBPGO_SIMULATION_H_

#include <cstdint>
#include <string>

#include "cbpgo/types.h"

namespace cbpgo {

struct SimulationOptions {
  // Returns false, with a reason, for options no graph can satisfy.
  bool IsValid(std::string* error) const;

  int dimension = 2;  // 2 (SE(2)) or 3 (SE(3))
  int num_poses = 1000;
  // nu / |E|, in [0, 1). Reached to within one percentage point, else
  // Simulate fails (e.g. 0.1 with 5 poses).
  double cycle_ratio = 0.1;
  // Standard deviations of the tangent noise; 0 gives exact measurements
  // whose information is that of kDefaultSigma (to stay positive definite).
  double translation_noise = 0.1;  // meters
  double rotation_noise = 0.01;    // radians
  uint64_t seed = 0;

  static constexpr double kDefaultSigma = 1e-3;
};

struct SimulatedGraph2d {
  MapOfPoses2d ground_truth;  // ids 0 .. num_poses - 1; pose 0 = identity
  VectorOfConstraints2d constraints;
};

struct SimulatedGraph3d {
  MapOfPoses ground_truth;
  VectorOfConstraints constraints;
};

// Returns false with *error when the options are invalid, the cycle ratio
// cannot be reached, or it would need more than 1e7 loop closures; *graph is
// then empty. options.dimension must match the
// graph type.
bool Simulate(const SimulationOptions& options, SimulatedGraph2d* graph,
              std::string* error);
bool Simulate(const SimulationOptions& options, SimulatedGraph3d* graph,
              std::string* error);

// Replaces the measurement and information of every constraint by a fresh
// noisy measurement of `truth` (the topology stays): the Monte-Carlo runs of
// Fig. 5. Uses noise.translation_noise, noise.rotation_noise and noise.seed.
// CHECKs that every endpoint is in `truth` and that the sigmas are >= 0.
void Renoise(const MapOfPoses& truth, const SimulationOptions& noise,
             VectorOfConstraints* constraints);
void Renoise(const MapOfPoses2d& truth, const SimulationOptions& noise,
             VectorOfConstraints2d* constraints);

// Simulated GPS: a prior on every `every`-th pose (ids 0, every, 2 every, ...
// of `truth`), measuring its true position plus N(0, sigma^2 I) noise, with
// information 1 / sigma^2 on the translation. GPS measures no orientation:
// the rotation is stated as the true one with information
// kRotationInformation (a standard deviation of 1000 rad), so that it adds
// nothing to f in practice while the information stays positive definite,
// as g2o's prior lines need.
struct GpsPriorOptions {
  int every = 0;       // 0: no priors
  double sigma = 1.0;  // meters, > 0
  uint64_t seed = 0;
  static constexpr double kRotationInformation = 1e-6;

  bool IsValid(std::string* error) const;
};

// CHECKs options.IsValid().
VectorOfPosePriors GpsPriors(const MapOfPoses& truth,
                             const GpsPriorOptions& options);
VectorOfPosePriors2d GpsPriors(const MapOfPoses2d& truth,
                               const GpsPriorOptions& options);

}  // namespace cbpgo

#endif  // CBPGO_SIMULATION_H_
