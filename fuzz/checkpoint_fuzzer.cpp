// libFuzzer target for the checkpoint reader (io/checkpoint, and the load
// members of Simulation, NeighborList, TimeSeries and the distributions
// that `partflow run --resume` calls): the input is a list of edits to a
// valid checkpoint of a small 2D run (made once at start-up with the
// current format, so the target never goes stale): overwrite bytes, put a
// 64-bit value (a length or counter: 0, -1, huge, off by one), erase,
// insert or truncate. The run is then resumed from the damaged checkpoint.
// It must finish or be refused with an exception derived from
// std::runtime_error (CheckpointError, ConfigError, a diagnosed blow-up);
// a crash, a logic_error or bad_alloc, a sanitizer report or a hang
// (libFuzzer -timeout) is a bug.
#include <fuzzer/FuzzedDataProvider.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "partflow/io/config.hpp"
#include "partflow/run/run_case.hpp"

namespace {

namespace fs = std::filesystem;

// N = 30 disks, 400 steps; the checkpoint is taken after step 200.
const char* const case_toml =
    "[system]\nparticles = 30\nsolid_fraction = 0.7\n[contact]\nB = 0.05\n"
    "[run]\nsteps = 400\nwarmup_strain = 0.1\n[output]\ncheckpoint_interval = 0\n";

fs::path work_dir(const char* name) {
  return fs::temp_directory_path() / ("partflow_checkpoint_fuzz_" + std::to_string(getpid()) + "_" + name);
}

const partflow::RunConfig& config() {
  static const partflow::RunConfig c = partflow::load_config(case_toml, "fuzz.toml", {});
  return c;
}

/// The bytes of a valid checkpoint, made once.
const std::string& valid_checkpoint() {
  static const std::string bytes = [] {
    const fs::path dir = work_dir("valid");
    fs::remove_all(dir);
    fs::create_directories(dir);
    partflow::RunControl stop;
    stop.stop_at_step = 200;
    partflow::run_case(config(), dir.string(), {}, stop);
    std::ifstream in(partflow::checkpoint_path(dir.string()), std::ios::binary);
    std::string b{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    fs::remove_all(dir);
    if (b.size() < 64) throw std::logic_error("checkpoint_fuzzer: no valid checkpoint made");
    return b;
  }();
  return bytes;
}

std::string damaged(FuzzedDataProvider& in) {
  std::string b = valid_checkpoint();
  const int edits = in.ConsumeIntegralInRange<int>(1, 4);
  for (int e = 0; e < edits && !b.empty(); ++e) {
    const std::size_t at = in.ConsumeIntegralInRange<std::size_t>(0, b.size() - 1);
    switch (in.ConsumeIntegralInRange<int>(0, 4)) {
      case 0: {  // overwrite
        const std::string bytes = in.ConsumeBytesAsString(in.ConsumeIntegralInRange<std::size_t>(1, 16));
        b.replace(at, std::min(bytes.size(), b.size() - at), bytes.substr(0, b.size() - at));
        break;
      }
      case 1: {  // a 64-bit value, as a length or a counter would be stored
        std::uint64_t v = 0;
        std::memcpy(&v, b.data() + std::min(at, b.size() - std::min<std::size_t>(8, b.size())),
                    std::min<std::size_t>(8, b.size()));
        const std::uint64_t choices[] = {
            0, 1, v - 1, v + 1, v / 2, v * 2, ~0ULL, 1ULL << 62, in.ConsumeIntegral<std::uint64_t>()};
        const std::uint64_t put = choices[in.ConsumeIntegralInRange<std::size_t>(0, std::size(choices) - 1)];
        if (at + 8 <= b.size()) std::memcpy(b.data() + at, &put, 8);
        break;
      }
      case 2:  // erase
        b.erase(at, in.ConsumeIntegralInRange<std::size_t>(1, 64));
        break;
      case 3:  // insert
        b.insert(at, in.ConsumeBytesAsString(in.ConsumeIntegralInRange<std::size_t>(1, 16)));
        break;
      default:  // truncate
        b.resize(at);
    }
  }
  return b;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const std::string bytes = damaged(in);
  const fs::path dir = work_dir("resume");
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(partflow::checkpoint_path(dir.string()), std::ios::binary) << bytes;
  partflow::RunControl resume;
  resume.resume = true;
  try {
    partflow::run_case(config(), dir.string(), {}, resume);
  } catch (const std::runtime_error&) {
    // refused (or a diagnosed blow-up of a damaged state): fine
  }
  return 0;
}
