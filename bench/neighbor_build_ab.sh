#!/usr/bin/env bash
# Neighbour-list build of two source trees (docs/performance.md, "Half-stencil
# neighbour build"): compiles bench/neighbor_build_harness.cpp against the
# NeighborList header of each, with the portable build's flags, and runs the
# two binaries alternately, in reversed order in even rounds.
#
#   bash bench/neighbor_build_ab.sh OLD_SRC_DIR NEW_SRC_DIR    # e.g. /tmp/old/src src
#   ROUNDS=5 bash bench/neighbor_build_ab.sh ...
set -euo pipefail
OLD=${1:?usage: neighbor_build_ab.sh OLD_SRC_DIR NEW_SRC_DIR}
NEW=${2:?usage: neighbor_build_ab.sh OLD_SRC_DIR NEW_SRC_DIR}
ROUNDS=${ROUNDS:-3}
HERE=$(cd "$(dirname "$0")" && pwd)
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
for which in old new; do
  src=$OLD; [ "$which" = new ] && src=$NEW
  g++ -std=c++20 -O3 -DNDEBUG -fno-math-errno -fno-trapping-math -fopenmp -I"$src" \
    "$HERE/neighbor_build_harness.cpp" -o "$OUT/$which"
done
echo "machine: $(nproc) CPUs, load average $(cut -d' ' -f1-3 /proc/loadavg)"
for round in $(seq 1 "$ROUNDS"); do
  order="old new"
  [ $((round % 2)) -eq 0 ] && order="new old"
  for which in $order; do
    echo "round $round, $which ($(date -u +%H:%M:%S) UTC):"
    OMP_NUM_THREADS=1 "$OUT/$which"
  done
done
