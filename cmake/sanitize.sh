#!/usr/bin/env bash
# Builds everything with AddressSanitizer + UndefinedBehaviorSanitizer
# (CBPGO_SANITIZE=ON) in build-asan/ and runs the whole test suite there.
#   bash cmake/sanitize.sh [ctest arguments...]     e.g. -R io_ to run a subset
# Any sanitizer report fails the test that triggered it (UBSan does not
# recover; ASan aborts on the first error; LeakSanitizer fails at exit).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${CBPGO_ASAN_BUILD_DIR:-$root/build-asan}"
jobs="$(nproc 2>/dev/null || echo 2)"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

start=$(date +%s)
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCBPGO_SANITIZE=ON -DCBPGO_INSTALL=OFF
cmake --build "$build" -j "$jobs"
built=$(date +%s)
status=0
(cd "$build" && ctest --output-on-failure -j "$jobs" "$@") || status=$?
end=$(date +%s)
echo "== sanitize.sh: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s, ctest status $status"
exit "$status"
