# Sourced by cmake/sanitize.sh and fuzz/run_fuzzers.sh: both use the one
# clang ASan + UBSan build (CBPGO_SANITIZE=ON and CBPGO_FUZZ=ON) in
# build-asan/, so the instrumented library is compiled once for the fuzzers
# and the sanitizer test suite. The configure line lives only here: if the
# two scripts configured differently, each would rebuild everything.
#   cbpgo_asan_configure ROOT BUILD_DIR   (sets cbpgo_clang)

cbpgo_sudo() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

# clang and libFuzzer from Debian, as cmake/bootstrap.sh does for the build
# dependencies.
cbpgo_find_clang() {
  cbpgo_clang="${CXX:-}"
  if [ -z "$cbpgo_clang" ]; then
    for candidate in clang++ clang++-14 clang++-15 clang++-16; do
      if command -v "$candidate" >/dev/null; then cbpgo_clang="$candidate"; break; fi
    done
  fi
  local runtime_status
  runtime_status="$(dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null || true)"
  if [ -z "$cbpgo_clang" ] || [ "$runtime_status" != "install ok installed" ]; then
    echo "== installing clang and libFuzzer (clang libclang-rt-14-dev)"
    cbpgo_sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive cbpgo_sudo apt-get install -y -qq \
      --no-install-recommends clang libclang-rt-14-dev
    [ -n "$cbpgo_clang" ] || cbpgo_clang=clang++
  fi
}

cbpgo_asan_configure() {
  local root="$1" build="$2"
  cbpgo_find_clang
  # -O1 without NDEBUG: fast enough to build and run, with Eigen's and glog's
  # debug assertions on. -g1 (clang: line tables only) keeps file:line in the
  # reports at a fraction of full debug info's compile and link time.
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_COMPILER="$cbpgo_clang" \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
        -DCBPGO_SANITIZE=ON -DCBPGO_FUZZ=ON -DCBPGO_INSTALL=OFF >/dev/null
}
