#!/usr/bin/env bash
# Scalar against SIMD force pass (docs/performance.md, "Second round"), by
# micro-benchmark, alternating two binaries in the same minutes:
#
#   bash bench/force_kernel_ab.sh OLD_MICRO_BENCH NEW_MICRO_BENCH
#   ROUNDS=5 THREADS=2 bash bench/force_kernel_ab.sh ...
#
# OLD is a partflow_micro_bench built from an earlier commit (e.g. main:
# `git worktree add /tmp/old main && cmake -S /tmp/old -B /tmp/old/b
# -DPARTFLOW_BENCH=ON && cmake --build /tmp/old/b --target
# partflow_micro_bench`); it runs BM_Step<3, linear>/8000. NEW is this
# tree's, which runs the same BM_Step (automatic kernel choice) and
# BM_StepKernel/8000/0 (scalar) and /1 (SIMD) on one state in one process.
# Each round runs both binaries, in reversed order in even rounds. Printed:
# per round the median CPU and wall time per step of each and the ratios;
# CPU time is the robust one on a shared machine.
set -euo pipefail
OLD=${1:?usage: force_kernel_ab.sh OLD_MICRO_BENCH NEW_MICRO_BENCH}
NEW=${2:?usage: force_kernel_ab.sh OLD_MICRO_BENCH NEW_MICRO_BENCH}
ROUNDS=${ROUNDS:-3}
THREADS=${THREADS:-1}
OUT=$(mktemp -d)
run() {  # run BINARY FILTER FILE
  OMP_NUM_THREADS=$THREADS "$1" --benchmark_filter="$2" --benchmark_repetitions=3 --benchmark_min_time=0.5 \
    --benchmark_format=json >"$3" 2>/dev/null
}
echo "machine: $(nproc) CPUs, load average $(cut -d' ' -f1-3 /proc/loadavg); threads $THREADS"
for round in $(seq 1 "$ROUNDS"); do
  order="old new"
  [ $((round % 2)) -eq 0 ] && order="new old"
  for which in $order; do
    if [ "$which" = old ]; then
      run "$OLD" 'BM_Step<3, Model::linear>/8000$' "$OUT/old-$round.json"
    else
      run "$NEW" 'BM_Step<3, Model::linear>/8000$|BM_StepKernel<3, Model::linear>/8000/[01]$' "$OUT/new-$round.json"
    fi
  done
done
OUT="$OUT" ROUNDS="$ROUNDS" python3 - <<'PY'
import json, os, statistics
out, rounds = os.environ["OUT"], int(os.environ["ROUNDS"])
def medians(path):
    m = {}
    for b in json.load(open(path))["benchmarks"]:
        if b.get("run_type") == "aggregate":
            continue
        m.setdefault(b["name"], []).append((b["cpu_time"], b["real_time"], b.get("contacts", 0)))
    return {k: tuple(statistics.median(x[i] for x in v) for i in range(3)) for k, v in m.items()}
step = "BM_Step<3, Model::linear>/8000"
scalar, simd = "BM_StepKernel<3, Model::linear>/8000/0", "BM_StepKernel<3, Model::linear>/8000/1"
print("| round | old | new scalar pass | new SIMD pass | new automatic | SIMD vs scalar (same process) | old vs automatic |")
print("|---|---|---|---|---|---|---|")
def cell(t):
    return f"{t[0]:.0f} us CPU ({t[0] * 1e3 / t[2]:.0f} ns/contact; wall {t[1]:.0f})"
for r in range(1, rounds + 1):
    o, n = medians(f"{out}/old-{r}.json"), medians(f"{out}/new-{r}.json")
    print(f"| {r} | {cell(o[step])} | {cell(n[scalar])} | {cell(n[simd])} | {cell(n[step])} | "
          f"{n[scalar][0] / n[simd][0]:.2f}x | {o[step][0] / n[step][0]:.2f}x |")
PY
rm -rf "$OUT"
