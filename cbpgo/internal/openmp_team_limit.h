// Caps the OpenMP teams of the code this thread calls, while the object
// lives. CHOLMOD (SuiteSparse 5, Debian 12's) opens the parallel regions of
// its supernodal factorization with a team of CHOLMOD_OMP_NUM_THREADS = 4,
// fixed when it was compiled, whatever the machine or the caller asks: on 2
// cores four threads, spinning between regions, for loops that clear and
// scatter memory (the flops are BLAS calls). With this limit, solves took
// 0.70-0.94x the time (plain and --robust on sphere2500, torus3D and
// city10000, the smallGrid3D replay; docs/performance.md).
//
// It sets this thread's dyn-var and nthreads-var, data-environment ICVs of
// OpenMP (other threads keep theirs), and restores them: with dynamic
// adjustment on, a region gets at most min(nthreads-var, the cores less
// their 15-minute load) threads (libgomp), whatever its num_threads clause
// asks. The runtime is
// the one already in the process (CHOLMOD's, found by name): cbpgo links
// none, and without one this does nothing.
//
// Internal: not part of the API.

#ifndef CBPGO_INTERNAL_OPENMP_TEAM_LIMIT_H_
#define CBPGO_INTERNAL_OPENMP_TEAM_LIMIT_H_

namespace cbpgo {
namespace internal {

class OpenMpTeamLimit {
 public:
  // At most `max_threads` (>= 1; 0: the hardware's) threads per team.
  explicit OpenMpTeamLimit(int max_threads);
  ~OpenMpTeamLimit();
  OpenMpTeamLimit(const OpenMpTeamLimit&) = delete;
  OpenMpTeamLimit& operator=(const OpenMpTeamLimit&) = delete;

  // Whether an OpenMP runtime is in the process (else the object is inert).
  static bool RuntimeLoaded();

 private:
  bool active_ = false;
  int saved_dynamic_ = 0;
  int saved_max_threads_ = 1;
};

}  // namespace internal
}  // namespace cbpgo

#endif  // CBPGO_INTERNAL_OPENMP_TEAM_LIMIT_H_
