// The random numbers of cbpgo's simulations (simulation.h,
// false_loop_closures.h): std::mt19937_64 with samplers of our own. The
// standard fixes mt19937_64's output sequence but not that of
// std::uniform_*_distribution or std::normal_distribution, so a seed gives the
// same numbers on every platform only if the samplers are ours.
//
// Internal: not part of the API (installed only because the library's headers
// are installed as a tree).

#ifndef CBPGO_INTERNAL_RANDOM_H_
#define CBPGO_INTERNAL_RANDOM_H_

#include <cmath>
#include <cstdint>
#include <random>

namespace cbpgo {
namespace internal {

class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1), 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  // Uniform in [0, n), n > 0; rejection removes the bias of engine_() % n.
  uint64_t Below(uint64_t n) {
    const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    uint64_t value;
    do {
      value = engine_();
    } while (value >= limit);
    return value % n;
  }

  // Standard normal (Marsaglia's polar method).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double scale = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * scale;
    has_spare_ = true;
    return u * scale;
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace internal
}  // namespace cbpgo

#endif  // CBPGO_INTERNAL_RANDOM_H_
