#!/usr/bin/env bash
# Builds with sanitizers (clang, -O1, line tables) and runs tests there.
#   bash cmake/sanitize.sh [ctest arguments...]
#       AddressSanitizer + UndefinedBehaviorSanitizer (CBPGO_SANITIZE=ON):
#       everything in build-asan/ (the fuzz targets too: it is the build
#       fuzz/run_fuzzers.sh uses, cmake/asan_build.sh), then the whole suite
#       (or the subset that the ctest arguments select, e.g. -R io_).
#   bash cmake/sanitize.sh thread [ctest arguments...]
#       ThreadSanitizer (CBPGO_SANITIZE_THREAD=ON) in build-tsan/: builds the
#       library and the concurrency test only and runs it (default ctest
#       arguments: -R SolverConcurrency). cmake/tsan.supp is the suppressions
#       file.
# Any sanitizer report fails the test that triggered it (UBSan does not
# recover; ASan aborts on the first error; LeakSanitizer fails at exit; TSan
# exits non-zero after a report).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="$(nproc 2>/dev/null || echo 2)"
mode=address
if [ "${1:-}" = thread ]; then
  mode=thread
  shift
fi

start=$(date +%s)
source "$root/cmake/asan_build.sh"
if [ "$mode" = address ]; then
  build="${CBPGO_ASAN_BUILD_DIR:-$root/build-asan}"
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  cbpgo_asan_configure "$root" "$build"
  cmake --build "$build" -j "$jobs"
  ctest_args=("$@")
else
  build="${CBPGO_TSAN_BUILD_DIR:-$root/build-tsan}"
  export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$root/cmake/tsan.supp}"
  cbpgo_find_clang
  # As the ASan build: -O1 without NDEBUG, line tables for the reports.
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_COMPILER="$cbpgo_clang" \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
        -DCBPGO_SANITIZE_THREAD=ON -DCBPGO_INSTALL=OFF \
        -DCBPGO_BUILD_EXAMPLES=OFF >/dev/null
  cmake --build "$build" -j "$jobs" --target solver_concurrency_test
  ctest_args=("$@")
  [ "${#ctest_args[@]}" -gt 0 ] || ctest_args=(-R SolverConcurrency)
fi
built=$(date +%s)
status=0
(cd "$build" && ctest --output-on-failure -j "$jobs" "${ctest_args[@]}") || status=$?
end=$(date +%s)
echo "== sanitize.sh ($mode): build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s, ctest status $status"
exit "$status"
