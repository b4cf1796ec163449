// libFuzzer target for the snapshot reader of run.initial_file
// (io/particle_file read_snapshot, snapshot_count): a partflow snapshot
// (group /snapshot: attributes dimension, box, time, strain, step,
// lees_edwards_offset; datasets diameter, position, velocity,
// angular_velocity) is built from the input with io/hdf5, each item kept,
// dropped, resized or given extreme values (NaN, inf, 1e300, negative,
// empty), and read back as 2D and 3D. It must either give particles or be
// refused with a ConfigError; anything else (a crash, another exception, a
// sanitizer report) is a bug. Building the file with HDF5 itself keeps the
// fuzzing on partflow's checks of what a file holds, not on the bytes of
// HDF5's format (libhdf5 is not instrumented).
#include <fuzzer/FuzzedDataProvider.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/io/config.hpp"
#include "partflow/io/hdf5.hpp"
#include "partflow/io/particle_file.hpp"

namespace {

double value(FuzzedDataProvider& in, double typical) {
  switch (in.ConsumeIntegralInRange<int>(0, 9)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return -typical;
    case 3:
      return 1e300;
    case 4:
      return 0.0;
    case 5:
      return in.ConsumeFloatingPoint<double>();
    case 6:
      return typical * in.ConsumeFloatingPointInRange<double>(-100.0, 100.0);
    default:
      return typical * in.ConsumeProbability<double>();
  }
}

std::vector<double> values(FuzzedDataProvider& in, std::size_t n, double typical) {
  std::vector<double> v(n);
  // Mostly sensible values with a few bad ones: a whole array of NaN is refused at the first.
  for (auto& x : v) x = in.ConsumeBool() ? typical * (0.5 + in.ConsumeProbability<double>()) : value(in, typical);
  return v;
}

void attribute(FuzzedDataProvider& in, const partflow::hdf5::Group& g, const char* name, std::size_t count,
               double typical) {
  switch (in.ConsumeIntegralInRange<int>(0, 5)) {
    case 0:
      return;  // missing
    case 1: {  // wrong length (empty included)
      const auto v = values(in, in.ConsumeIntegralInRange<std::size_t>(0, 4), typical);
      g.write_attribute_doubles(name, v);
      return;
    }
    case 2:
      g.write_attribute_string(name, in.ConsumeRandomLengthString(8));
      return;
    default: {
      const auto v = values(in, count, typical);
      if (count == 1 && in.ConsumeBool())
        g.write_attribute_double(name, v[0]);
      else
        g.write_attribute_doubles(name, v);
    }
  }
}

void dataset(FuzzedDataProvider& in, const partflow::hdf5::Group& g, const char* name, std::size_t n, bool columns,
             double typical) {
  const int how = in.ConsumeIntegralInRange<int>(0, 5);
  if (how == 0) return;  // missing
  std::size_t rows = n, cols = columns ? 3 : 1;
  if (how == 1) rows = in.ConsumeIntegralInRange<std::size_t>(0, n + 2);
  if (how == 2) cols = in.ConsumeIntegralInRange<std::size_t>(1, 4);
  const auto v = values(in, rows * cols, typical);
  if (how == 3 || !columns)
    g.write_dataset(name, v, {static_cast<hsize_t>(rows * cols)});
  else
    g.write_dataset(name, v, {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)});
}

template <int Dim>
void read_as(const std::string& path) {
  try {
    (void)partflow::snapshot_count(path);
    const partflow::ParticleFile<Dim> f = partflow::read_snapshot<Dim>(path);
    if (!f.box) std::abort();
    for (int a = 0; a < Dim; ++a)
      if (!((*f.box)[a] > 0.0)) std::abort();
    for (double d : f.diameter)
      if (!(d > 0.0)) std::abort();
    // The caller wraps the particles into the file's cell (run/initial_state): must terminate.
    partflow::LeesEdwardsBox<Dim> box(*f.box, 1.0);
    box.set_lees_edwards_offset(f.lees_edwards_offset);
    (void)partflow::to_particle_data<Dim>(f, 1.0, box);
  } catch (const partflow::ConfigError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const fs::path path =
      fs::temp_directory_path() / ("partflow_snapshot_fuzz_" + std::to_string(getpid()) + ".h5");
  FuzzedDataProvider in(data, size);
  const std::size_t n = in.ConsumeIntegralInRange<std::size_t>(0, 6);
  const int dim = in.ConsumeIntegralInRange<int>(2, 3);
  try {
    partflow::hdf5::write_file(path, partflow::Durability::replace, [&](const partflow::hdf5::Group& root) {
      const auto g = root.create_group(in.ConsumeBool() ? "snapshot" : "snapshots_");
      attribute(in, g, "dimension", 1, dim);
      attribute(in, g, "box", static_cast<std::size_t>(dim), 10.0);
      attribute(in, g, "time", 1, 1.0);
      attribute(in, g, "strain", 1, 1.0);
      attribute(in, g, "step", 1, 100.0);
      attribute(in, g, "lees_edwards_offset", 1, 1.0);
      dataset(in, g, "diameter", n, false, 1.0);
      dataset(in, g, "position", n, true, 5.0);
      dataset(in, g, "velocity", n, true, 1.0);
      dataset(in, g, "angular_velocity", n, true, 1.0);
    });
  } catch (const partflow::hdf5::Error&) {
    return 0;  // io/hdf5 cannot write it (an empty attribute): not an input of the reader
  }
  read_as<2>(path.string());
  read_as<3>(path.string());
  return 0;
}
