#!/usr/bin/env bash
# Build the config-loader fuzz target with clang's libFuzzer (+ASan/UBSan)
# and run it for a fixed time on a copy of the corpus in fuzz/corpus.
# usage: scripts/fuzz.sh [seconds]   (default 20)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-20}"
CXX=$(command -v clang++-14 || command -v clang++)
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_C_COMPILER="${CXX/++/}" \
  -DPARTFLOW_TESTS=OFF -DPARTFLOW_FUZZ=ON > /dev/null
cmake --build build-fuzz --target config_fuzzer -j "$(nproc)"
work=$(mktemp -d)
cp fuzz/corpus/* "$work"/
./build-fuzz/config_fuzzer -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 "$work" 2>&1 | tail -n 3
rm -rf "$work"
echo "fuzz: config_fuzzer ran ${seconds}s without a finding"
