#!/usr/bin/env bash
# Set up cbpgo on a fresh Debian 12 machine and run it:
#   bash cmake/bootstrap.sh demo   # install deps, build (Release), solve the built-in example
#   bash cmake/bootstrap.sh test   # install deps, build (Release), run the whole test suite
#   bash cmake/bootstrap.sh deps   # only install the missing Debian packages
# Dependencies are Debian's packages only; nothing is downloaded at build time.
set -euo pipefail

mode="${1:-demo}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${CBPGO_BUILD_DIR:-$root/build}"
jobs="$(nproc 2>/dev/null || echo 2)"
case "$mode" in
  demo|test|deps) ;;
  *) echo "usage: bash cmake/bootstrap.sh demo|test|deps" >&2; exit 1 ;;
esac

packages=(cmake ninja-build g++ libceres-dev libeigen3-dev libsuitesparse-dev
          libgoogle-glog-dev libgflags-dev libgtest-dev libgmock-dev)
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" \
    || missing+=("$package")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "== installing: ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

[ "$mode" = deps ] && exit 0

echo "== configuring and building (Release) in $build"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"

case "$mode" in
  demo)
    cd "$build"
    exec "$build/examples/pose_graph/cbpgo_pose_graph_2d"
    ;;
  test)
    data="${CBPGO_DATA_DIR:-$root/../shared/datasets}"
    if [ ! -d "$data" ]; then
      echo "*** No datasets at $data: the dataset tests will be SKIPPED, not run."
      echo "*** Set CBPGO_DATA_DIR to the folder with MIT.g2o, sphere2500.g2o, ... to run them."
    fi
    cd "$build"
    exec ctest --output-on-failure -j "$jobs"
    ;;
esac
