#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ in the clang ASan + UBSan build
# build-asan/ (cmake/asan_build.sh; cmake/sanitize.sh runs the tests from the
# same build) and runs each for a bounded time. Fails on any crash, leak, UB
# report, invariant violation or timeout; the offending input is left in
# build-asan/fuzz-artifacts/ (reproduce: build-asan/fuzz/TARGET FILE).
#   bash fuzz/run_fuzzers.sh [total_seconds]      (default 120)
# The time is split by weight: solver_fuzzer half of it, the two readers a
# quarter each (120: 60 s solver, 30 s per reader). With 2 or more cores the
# solver runs beside the two readers (one after the other), so 120 s of
# fuzzing take 60 s of wall time.
# Seeds: fuzz/seeds/ (fuzz/seeds/solver/ for the solver; those are written
# by fuzz/make_solver_seeds.py) plus small pieces cut from the datasets at run
# time ($CBPGO_DATA_DIR, default ../shared/datasets beside the checkout; the
# datasets themselves are never copied into the repository).
# CBPGO_FUZZ_SEED (default 1) fixes libFuzzer's seed so CI runs repeat; pass
# another value for a different exploration.
set -euo pipefail

total="${1:-120}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${CBPGO_ASAN_BUILD_DIR:-$root/build-asan}"
data="${CBPGO_DATA_DIR:-$root/../shared/datasets}"
targets=(pose_graph_fuzzer poses_fuzzer solver_fuzzer)

source "$root/cmake/asan_build.sh"
cbpgo_asan_configure "$root" "$build"
cmake --build "$build" --target "${targets[@]}" -j "$(nproc 2>/dev/null || echo 2)"

# Seeds. Pose graphs: the head and tail of every dataset (vertices, odometry,
# loop closures), and the 2D heads rewritten as TORO (EDGE2 takes its
# information as xx xy yy tt xt yt). Poses: the VERTEX lines without tags.
seeds="$build/fuzz-seeds"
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
weight_sum=4   # solver_fuzzer 2, each reader 1 (below)
artifacts="$build/fuzz-artifacts"
mkdir -p "$artifacts"

# fuzz TARGET: runs it for its share of the time; non-zero on a finding.
fuzz() {
  local target="$1" weight="$2" per_target dict=() corpus
  per_target=$(( total * weight / weight_sum ))
  [ "$per_target" -ge 1 ] || per_target=1
  [ "$target" = solver_fuzzer ] || dict=(-dict="$root/fuzz/pose_graph.dict")
  corpus="$build/fuzz-corpus/$target"
  mkdir -p "$corpus"
  echo "== $target: ${per_target} s"
  if ! "$build/fuzz/$target" "$corpus" "$seeds/$target" \
      "${dict[@]}" -max_total_time="$per_target" \
      -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
      -seed="${CBPGO_FUZZ_SEED:-1}" \
      -artifact_prefix="$artifacts/$target-" \
      > "$build/fuzz-$target.log" 2>&1; then
    echo "== $target FAILED; see $build/fuzz-$target.log and $artifacts/" >&2
    grep -E "ERROR|runtime error|invariant|SUMMARY|Test unit written" \
      "$build/fuzz-$target.log" | head -n 20 >&2 || true
    return 1
  fi
  echo "== $target:" \
    "$(grep -E "stat::number_of_executed_units|cov:" "$build/fuzz-$target.log" | tail -n 2 | tr '\n' ' ')"
}

# Lanes: the solver in one (background when there is a second core), the
# readers one after the other in the other.
status=0
if [ "$(nproc 2>/dev/null || echo 1)" -ge 2 ]; then
  fuzz solver_fuzzer 2 & solver_pid=$!
else
  fuzz solver_fuzzer 2 || status=1
fi
fuzz pose_graph_fuzzer 1 || status=1
fuzz poses_fuzzer 1 || status=1
if [ -n "${solver_pid:-}" ]; then wait "$solver_pid" || status=1; fi
exit "$status"
