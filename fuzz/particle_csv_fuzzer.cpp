// libFuzzer target for the CSV reader of run.initial_file (io/particle_file):
// any text must either give particles (each diameter > 0, every value
// finite) or be refused with a ConfigError naming the file; anything else
// (a crash, another exception, a sanitizer report) is a bug. Both
// dimensions read the same text. Corpus: fuzz/corpus/particle_csv/.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/io/config.hpp"
#include "partflow/io/particle_file.hpp"

namespace {

template <int Dim>
void read_as(const std::string& text) {
  std::istringstream in(text);
  try {
    const partflow::ParticleFile<Dim> f = partflow::read_particle_csv<Dim>(in, "fuzz.csv");
    if (f.size() < 2 || f.velocity.size() != f.size() || f.diameter.size() != f.size()) std::abort();
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (!(f.diameter[i] > 0.0) || !std::isfinite(f.diameter[i])) std::abort();
      for (int a = 0; a < Dim; ++a)
        if (!std::isfinite(f.position[i][a]) || !std::isfinite(f.velocity[i][a])) std::abort();
    }
    // Wrapping into a cell must terminate for any finite position (a start file's particles are wrapped).
    partflow::Vec<Dim> side;
    for (int a = 0; a < Dim; ++a) side[a] = 10.0;
    const partflow::LeesEdwardsBox<Dim> box(side, 1.0);
    (void)partflow::to_particle_data<Dim>(f, 1.0, box);
  } catch (const partflow::ConfigError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  read_as<2>(text);
  read_as<3>(text);
  return 0;
}
