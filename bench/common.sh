# Shared helpers of bench/throughput.sh and bench/vs_lammps.sh (sourced).
# Installs what is missing with apt-get and builds partflow into build-bench.
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$ROOT/build-bench"
PARTFLOW="$BUILD/partflow"

# apt_need PACKAGE...: install the Debian packages that are not installed yet.
apt_need() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "bench: installing ${missing[*]}" >&2
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  # Wait for a concurrent apt/dpkg (up to 15 min) instead of failing.
  local log
  log=$(mktemp)
  # dpkg's progress goes to a log, shown only if the install fails.
  if ! { $sudo apt-get -o DPkg::Lock::Timeout=900 update -qq &&
    DEBIAN_FRONTEND=noninteractive $sudo apt-get -o DPkg::Lock::Timeout=900 install -y -qq --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
    tail -30 "$log" >&2
    echo "bench: apt-get failed (log: $log)" >&2
    return 1
  fi
  rm -f "$log"
}

# ensure_build: configure and build partflow + benchmarks into build-bench (Release, portable flags).
ensure_build() {
  apt_need g++ cmake make libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libhdf5-dev libbenchmark-dev \
    python3 time
  if [ ! -f "$BUILD/CMakeCache.txt" ]; then
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DPARTFLOW_BENCH=ON -DPARTFLOW_TESTS=OFF >/dev/null
  fi
  if ! cmake --build "$BUILD" -j "$(nproc)" --target partflow partflow_micro_bench partflow_stream \
      >"$BUILD/bench-build.log" 2>&1; then
    tail -40 "$BUILD/bench-build.log" >&2
    echo "bench: build failed (full log: $BUILD/bench-build.log)" >&2
    return 1
  fi
}

# machine_line: one line describing the CPU.
machine_line() {
  local model cores
  model=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
  cores=$(nproc)
  echo "$model, $cores cores, $(awk '/MemTotal/ {printf "%.1f GiB", $2/1048576}' /proc/meminfo)"
}
