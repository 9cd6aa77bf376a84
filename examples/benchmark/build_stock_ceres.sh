#!/usr/bin/env bash
# Builds the stock, unmodified Ceres pose_graph_2d / pose_graph_3d examples of
# the installed Ceres version (Debian's ceres-solver source package) against
# the installed libceres-dev, entirely under WORK_DIR (default build/stock_ceres):
#   WORK_DIR/apt/       private apt configuration (deb-src entry, lists, cache);
#                       the system's apt sources are never touched
#   WORK_DIR/src/       `apt-get source` output (ceres-solver-<version>/)
#   WORK_DIR/project/   a generated CMake project of just the two examples
#   WORK_DIR/bin/       pose_graph_2d, pose_graph_3d
# Needs network access to deb.debian.org and dpkg-source (apt-get install dpkg-dev).
# Prints the bin directory on success; exits non-zero with a reason otherwise.
set -euo pipefail

WORK_DIR=${1:-build/stock_ceres}
mkdir -p "$WORK_DIR"
WORK_DIR=$(cd "$WORK_DIR" && pwd)
BIN="$WORK_DIR/bin"
if [[ -x "$BIN/pose_graph_2d" && -x "$BIN/pose_graph_3d" ]]; then
  echo "$BIN"; exit 0
fi

VERSION=$(dpkg-query -W -f='${Version}' libceres-dev 2>/dev/null || true)
if [[ -z "$VERSION" ]]; then
  echo "ERROR: libceres-dev is not installed (dpkg-query found no version)" >&2; exit 1
fi
if ! command -v dpkg-source >/dev/null; then
  echo "ERROR: dpkg-source missing: apt-get install dpkg-dev" >&2; exit 1
fi
CODENAME=$(. /etc/os-release && echo "${VERSION_CODENAME:-bookworm}")

APT="$WORK_DIR/apt"
mkdir -p "$APT/lists/partial" "$APT/cache/archives/partial" "$WORK_DIR/src"
echo "deb-src http://deb.debian.org/debian $CODENAME main" > "$APT/sources.list"
APT_OPTS=(-o "Dir::Etc::SourceList=$APT/sources.list" -o "Dir::Etc::SourceParts=-"
          -o "Dir::State::Lists=$APT/lists" -o "Dir::Cache=$APT/cache"
          -o "APT::Sandbox::User=root")

SRC=$(ls -d "$WORK_DIR"/src/ceres-solver-*/ 2>/dev/null | head -1 || true)
if [[ -z "$SRC" ]]; then
  apt-get "${APT_OPTS[@]}" -q update >&2
  (cd "$WORK_DIR/src" && apt-get "${APT_OPTS[@]}" -q source "ceres-solver=$VERSION" >&2)
  SRC=$(ls -d "$WORK_DIR"/src/ceres-solver-*/ | head -1)
fi
EX="${SRC%/}/examples/slam"

PROJ="$WORK_DIR/project"
mkdir -p "$PROJ"
# The examples include "common/read_g2o.h" and their own headers relative to
# examples/slam; compile them in place, unmodified.
cat > "$PROJ/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.16)
project(stock_ceres_pose_graph CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Ceres REQUIRED)
find_package(gflags REQUIRED)
foreach(d 2d 3d)
  add_executable(pose_graph_\${d} $EX/pose_graph_\${d}/pose_graph_\${d}.cc)
  target_include_directories(pose_graph_\${d} PRIVATE $EX)
  target_link_libraries(pose_graph_\${d} PRIVATE Ceres::ceres gflags)
endforeach()
CMAKE
ls "$EX/pose_graph_2d" "$EX/pose_graph_3d" >&2
cmake -S "$PROJ" -B "$PROJ/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_RUNTIME_OUTPUT_DIRECTORY="$BIN" >&2
cmake --build "$PROJ/build" -j2 >&2
echo "$BIN"
