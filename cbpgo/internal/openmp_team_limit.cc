#include "cbpgo/internal/openmp_team_limit.h"

#include <dlfcn.h>

#include <algorithm>

#include "cbpgo/mcb/parallel_for.h"

namespace cbpgo {
namespace internal {
namespace {

// The OpenMP C API (standard names and signatures) of the runtime in the
// process, looked up once; not loaded unless all four are there.
struct OpenMpApi {
  int (*get_dynamic)() = nullptr;
  void (*set_dynamic)(int) = nullptr;
  int (*get_max_threads)() = nullptr;
  void (*set_num_threads)(int) = nullptr;

  OpenMpApi() {
    get_dynamic = Find<int (*)()>("omp_get_dynamic");
    set_dynamic = Find<void (*)(int)>("omp_set_dynamic");
    get_max_threads = Find<int (*)()>("omp_get_max_threads");
    set_num_threads = Find<void (*)(int)>("omp_set_num_threads");
    loaded = get_dynamic && set_dynamic && get_max_threads && set_num_threads;
  }
  bool loaded = false;

 private:
  template <typename Function>
  static Function Find(const char* name) {
    return reinterpret_cast<Function>(dlsym(RTLD_DEFAULT, name));
  }
};

const OpenMpApi& Api() {
  static const OpenMpApi api;
  return api;
}

}  // namespace

bool OpenMpTeamLimit::RuntimeLoaded() { return Api().loaded; }

OpenMpTeamLimit::OpenMpTeamLimit(int max_threads) {
  const OpenMpApi& api = Api();
  if (!api.loaded) return;
  active_ = true;
  saved_dynamic_ = api.get_dynamic();
  saved_max_threads_ = api.get_max_threads();
  api.set_dynamic(1);
  api.set_num_threads(std::max(1, mcb::ResolveNumThreads(max_threads)));
}

OpenMpTeamLimit::~OpenMpTeamLimit() {
  if (!active_) return;
  const OpenMpApi& api = Api();
  api.set_num_threads(saved_max_threads_);
  api.set_dynamic(saved_dynamic_);
}

}  // namespace internal
}  // namespace cbpgo
