#!/usr/bin/env bash
# Build the libFuzzer targets (fuzz/CMakeLists.txt; clang, ASan + UBSan,
# every sanitizer report fatal) and run each for its share of a fixed total
# time on a copy of its corpus fuzz/corpus/TARGET/ (docs/testing.md):
#   config        TOML configuration + --set overrides (fuzz/config_fuzzer.cpp)    share 2
#   particle_csv  the CSV reader of run.initial_file                                share 1
#   snapshot      the HDF5 snapshot reader of run.initial_file                      share 1
#   checkpoint    the checkpoint reader of --resume (edits of a valid checkpoint)   share 1
# Without targets: config, particle_csv and snapshot (CI: `scripts/fuzz.sh 30`).
# The checkpoint target runs when named (`scripts/fuzz.sh 60 checkpoint`): it
# compiles the whole engine with clang and the sanitizers (about 140 s of CPU),
# more than CI's fuzz step may cost.
# Stops at the first finding (a crash, a sanitizer report, a hang past 5 s, an
# uncaught exception) with a non-zero exit and the whole log of that target;
# the reproducer is written to build-fuzz/TARGET-crash-* (rerun:
# build-fuzz/fuzz/TARGET_fuzzer FILE). Otherwise prints each target's final
# statistics.
# usage: scripts/fuzz.sh [seconds] [target ...]   (default 20 s, every target)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(config particle_csv snapshot)
declare -A share=([config]=2 [particle_csv]=1 [snapshot]=1 [checkpoint]=1)
total_share=0
for t in "${targets[@]}"; do
  [ -n "${share[$t]:-}" ] || { echo "fuzz: unknown target $t (config particle_csv snapshot checkpoint)" >&2; exit 2; }
  total_share=$((total_share + share[$t]))
done
CXX=$(command -v clang++-14 || command -v clang++)
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_C_COMPILER="${CXX/++/}" \
  -DPARTFLOW_TESTS=OFF -DPARTFLOW_FUZZ=ON > /dev/null
cmake --build build-fuzz --target "${targets[@]/%/_fuzzer}" -j "$(nproc)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:${UBSAN_OPTIONS:-}"
export ASAN_OPTIONS="halt_on_error=1:${ASAN_OPTIONS:-}"
# The targets write their temporary files here (removed with it).
export TMPDIR="$work"
for t in "${targets[@]}"; do
  s=$((seconds * share[$t] / total_share))
  [ "$s" -ge 1 ] || s=1
  mkdir -p "$work/corpus-$t"
  cp fuzz/corpus/"$t"/* "$work/corpus-$t"/
  log=build-fuzz/fuzz-$t.log
  # The libFuzzer log goes to the file; on a finding all of it is printed (the report ends it).
  # A fixed seed (FUZZ_SEED to change) so that a CI finding is reproducible from its log.
  if ! ./build-fuzz/fuzz/"${t}"_fuzzer -seed="${FUZZ_SEED:-1}" -max_total_time="$s" -timeout=5 -rss_limit_mb=2048 \
    -print_final_stats=1 \
    -artifact_prefix=build-fuzz/"$t"- "$work/corpus-$t" > "$log" 2>&1; then
    cat "$log"
    echo "fuzz: ${t}_fuzzer found a bug (report above; reproducer build-fuzz/$t-crash-*, -leak-* or -timeout-*," \
      "rerun it with build-fuzz/fuzz/${t}_fuzzer FILE)" >&2
    exit 1
  fi
  grep -E '^(Done|stat::number_of_executed_units|stat::new_units_added)' "$log" | sed "s/^/  $t: /"
  echo "fuzz: ${t}_fuzzer ran ${s}s without a finding"
done
