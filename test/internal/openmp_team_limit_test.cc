#include "cbpgo/internal/openmp_team_limit.h"

#include <dirent.h>
#include <dlfcn.h>

#include <thread>

#include "Eigen/CholmodSupport"
#include "Eigen/SparseCore"
#include "gtest/gtest.h"

namespace cbpgo {
namespace internal {
namespace {

// This thread's ICVs, read through the runtime in the process.
int Dynamic() {
  auto get = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "omp_get_dynamic"));
  return get();
}
int MaxThreads() {
  auto get =
      reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "omp_get_max_threads"));
  return get();
}

int ProcessThreads() {
  DIR* dir = opendir("/proc/self/task");
  if (dir == nullptr) return -1;
  int count = 0;
  while (const dirent* entry = readdir(dir)) count += entry->d_name[0] != '.';
  closedir(dir);
  return count;
}

// A dense SPD matrix as a sparse one: a single supernode, which CHOLMOD
// factorizes in OpenMP regions.
void FactorizeDense(int n) {
  Eigen::SparseMatrix<double> a(n, n);
  std::vector<Eigen::Triplet<double>> entries;
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      entries.emplace_back(i, j, i == j ? 2.0 * n : 1.0 / (1 + i - j));
    }
  }
  a.setFromTriplets(entries.begin(), entries.end());
  Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
  llt.cholmod().supernodal = CHOLMOD_SUPERNODAL;
  llt.compute(a);
  ASSERT_EQ(llt.info(), Eigen::Success);
}

TEST(OpenMpTeamLimitTest, SetsAndRestoresThisThreadsSettings) {
  if (!OpenMpTeamLimit::RuntimeLoaded()) {
    GTEST_SKIP() << "no OpenMP runtime in the process (CHOLMOD without it)";
  }
  const int dynamic = Dynamic(), max_threads = MaxThreads();
  {
    const OpenMpTeamLimit limit(1);
    EXPECT_EQ(Dynamic(), 1);
    EXPECT_EQ(MaxThreads(), 1);
    {
      const OpenMpTeamLimit inner(3);
      EXPECT_EQ(MaxThreads(), 3);
    }
    EXPECT_EQ(MaxThreads(), 1);
  }
  EXPECT_EQ(Dynamic(), dynamic);
  EXPECT_EQ(MaxThreads(), max_threads);
}

TEST(OpenMpTeamLimitTest, OtherThreadsKeepTheirs) {
  if (!OpenMpTeamLimit::RuntimeLoaded()) {
    GTEST_SKIP() << "no OpenMP runtime in the process (CHOLMOD without it)";
  }
  int other_dynamic = -1, other_max_threads = -1;
  std::thread reference([&] {
    other_dynamic = Dynamic();
    other_max_threads = MaxThreads();
  });
  reference.join();
  const OpenMpTeamLimit limit(1);
  std::thread other([&] {
    EXPECT_EQ(Dynamic(), other_dynamic);
    EXPECT_EQ(MaxThreads(), other_max_threads);
  });
  other.join();
}

// What the limit is for: CHOLMOD's supernodal factorization starts no
// threads under OpenMpTeamLimit(1), and (where it was built with OpenMP and
// this process has not started its threads yet) does without.
TEST(OpenMpTeamLimitTest, CholmodStartsNoThreadsUnderALimitOfOne) {
  if (!OpenMpTeamLimit::RuntimeLoaded()) {
    GTEST_SKIP() << "no OpenMP runtime in the process (CHOLMOD without it)";
  }
  const int before = ProcessThreads();
  ASSERT_GT(before, 0);
  {
    const OpenMpTeamLimit limit(1);
    FactorizeDense(600);
  }
  EXPECT_EQ(ProcessThreads(), before);
  FactorizeDense(600);
  if (ProcessThreads() == before) {
    GTEST_SKIP() << "CHOLMOD started no threads without the limit either "
                    "(built without OpenMP, or this process had started "
                    "them before): the limit's effect is not observable here";
  }
}

}  // namespace
}  // namespace internal
}  // namespace cbpgo
