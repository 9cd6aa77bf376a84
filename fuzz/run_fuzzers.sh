#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, ASan + UBSan) in build-fuzz/
# and runs each for a bounded time. Fails on any crash, leak, UB report,
# invariant violation or timeout; the offending input is left in
# build-fuzz/artifacts/ (reproduce: build-fuzz/fuzz/TARGET FILE).
#   bash fuzz/run_fuzzers.sh [total_seconds]      (default 120)
# The time is split by weight: solver_fuzzer half of it, the two readers a
# quarter each (120: 60 s solver, 30 s per reader).
# Seeds: fuzz/seeds/ (fuzz/seeds/solver/ for the solver; those are written
# by fuzz/make_solver_seeds.py) plus small pieces cut from the datasets at run
# time ($CBPGO_DATA_DIR, default ../shared/datasets beside the checkout; the
# datasets themselves are never copied into the repository).
# CBPGO_FUZZ_SEED (default 1) fixes libFuzzer's seed so CI runs repeat; pass
# another value for a different exploration.
set -euo pipefail

total="${1:-120}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${CBPGO_FUZZ_BUILD_DIR:-$root/build-fuzz}"
data="${CBPGO_DATA_DIR:-$root/../shared/datasets}"
targets=(pose_graph_fuzzer poses_fuzzer solver_fuzzer)
weights=(1 1 2)

cxx="${CXX:-}"
if [ -z "$cxx" ]; then
  for candidate in clang++ clang++-14 clang++-15 clang++-16; do
    if command -v "$candidate" >/dev/null; then cxx="$candidate"; break; fi
  done
fi
runtime_status="$(dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null || true)"
if [ -z "$cxx" ] || [ "$runtime_status" != "install ok installed" ]; then
  # As cmake/bootstrap.sh does for the build dependencies: Debian's packages.
  echo "== installing clang and libFuzzer (clang libclang-rt-14-dev)"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq \
    --no-install-recommends clang libclang-rt-14-dev
  [ -n "$cxx" ] || cxx=clang++
fi

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_COMPILER="$cxx" -DCBPGO_FUZZ=ON -DCBPGO_BUILD_TESTS=OFF \
      -DCBPGO_BUILD_EXAMPLES=OFF -DCBPGO_INSTALL=OFF -DBUILD_SHARED_LIBS=OFF \
      >/dev/null
cmake --build "$build" --target "${targets[@]}" -j "$(nproc 2>/dev/null || echo 2)"

# Seeds. Pose graphs: the head and tail of every dataset (vertices, odometry,
# loop closures), and the 2D heads rewritten as TORO (EDGE2 takes its
# information as xx xy yy tt xt yt). Poses: the VERTEX lines without tags.
seeds="$build/seeds"
rm -rf "$seeds"
mkdir -p "$seeds/pose_graph_fuzzer" "$seeds/poses_fuzzer" "$seeds/solver_fuzzer"
cp "$root"/fuzz/seeds/solver/*.bin "$seeds/solver_fuzzer/"
cp "$root"/fuzz/seeds/*.g2o "$root"/fuzz/seeds/*.graph "$seeds/pose_graph_fuzzer/"
cp "$root"/fuzz/seeds/poses*.txt "$seeds/poses_fuzzer/"
if [ -d "$data" ]; then
  for dataset in "$data"/*.g2o; do
    name="$(basename "$dataset" .g2o)"
    head -n 12 "$dataset" > "$seeds/pose_graph_fuzzer/$name.head.g2o"
    { grep -m 6 VERTEX "$dataset" || true; tail -n 6 "$dataset"; } \
      > "$seeds/pose_graph_fuzzer/$name.tail.g2o"
    awk 'NR <= 12 && $1 == "VERTEX_SE2" { $1 = "VERTEX2"; print }
         NR <= 12 && $1 == "EDGE_SE2" {
           print "EDGE2", $2, $3, $4, $5, $6, $7, $8, $10, $12, $9, $11 }' \
      "$dataset" > "$seeds/pose_graph_fuzzer/$name.toro.graph"
    # (No "| head": with pipefail, a SIGPIPE in awk would fail the script.)
    awk 'n < 8 && $1 ~ /^VERTEX/ { $1 = ""; sub(/^ /, ""); print; ++n }
         NR > 200 { exit }' \
      "$dataset" > "$seeds/poses_fuzzer/$name.poses.txt"
  done
  find "$seeds" -empty -delete
else
  echo "run_fuzzers.sh: $data not found; fuzzing from fuzz/seeds only" >&2
fi

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
weight_sum=0
for weight in "${weights[@]}"; do weight_sum=$(( weight_sum + weight )); done
mkdir -p "$build/artifacts"
status=0
for index in "${!targets[@]}"; do
  target="${targets[$index]}"
  per_target=$(( total * ${weights[$index]} / weight_sum ))
  [ "$per_target" -ge 1 ] || per_target=1
  dict=()
  [ "$target" = solver_fuzzer ] || dict=(-dict="$root/fuzz/pose_graph.dict")
  corpus="$build/corpus/$target"
  mkdir -p "$corpus"
  echo "== $target: ${per_target} s"
  if ! "$build/fuzz/$target" "$corpus" "$seeds/$target" \
      "${dict[@]}" -max_total_time="$per_target" \
      -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
      -seed="${CBPGO_FUZZ_SEED:-1}" \
      -artifact_prefix="$build/artifacts/$target-" \
      > "$build/$target.log" 2>&1; then
    echo "== $target FAILED; see $build/$target.log and $build/artifacts/" >&2
    grep -E "ERROR|runtime error|invariant|SUMMARY|Test unit written" \
      "$build/$target.log" | head -n 20 >&2 || true
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$build/$target.log" | tail -n 2 || true
  fi
done
exit "$status"
