// The catalogue of bad inputs, each with the parts its one error message
// must contain. Used by the loader test (tests/unit/io/config_test.cpp) and
// by the command-line test, which also checks exit code 2 and that nothing
// is written (tests/unit/cli/cli_test.cpp).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace partflow::test_support {

inline const char* bad_input_base = R"(
[system]
dimension = 2
particles = 30
solid_fraction = 0.8
[contact]
B = 0.01
)";

struct BadInput {
  std::string text;
  std::vector<std::string> sets;
  std::vector<std::string> expected;  // substrings of the one message
};

/// Readable test parameters: the file's size, the overrides and the expected parts.
inline void PrintTo(const BadInput& b, std::ostream* os) {
  *os << "{" << b.text.size() << "-byte file; --set";
  for (const auto& s : b.sets) *os << " " << s;
  *os << "; expects";
  for (const auto& e : b.expected) *os << " \"" << e << "\"";
  *os << "}";
}

inline std::vector<BadInput> bad_inputs() {
  const std::string base = bad_input_base;
  return {
      BadInput{"[system\ndimension = 2\n", {}, {"case.toml:1", "malformed TOML"}},
      BadInput{base, {"contact.frction=0.3"}, {"contact.frction", "did you mean contact.friction"}},
      BadInput{std::string(base) + "[shaer]\nrate = 1\n", {}, {"[shaer]", "[shear]"}},
      BadInput{base, {"contact.friction=\"high\""}, {"contact.friction", "\"high\"", "not a number"}},
      // --set replaces the file's stiffness (tests/unit/io/config_test.cpp); two stiffnesses in one place do not.
      BadInput{
          base, {"contact.k_star=100", "contact.stiffness=5"}, {"more than one stiffness", "k_star, B or stiffness"}},
      BadInput{std::string(base) + "k_star = 100\n", {}, {"more than one stiffness given (k_star, B)"}},
      BadInput{"[system]\nparticles = 30\nsolid_fraction = 0.8\n", {}, {"no stiffness given"}},
      BadInput{base, {"system.particles=1"}, {"system.particles", "2 <= N"}},
      BadInput{base, {"system.solid_fraction=0.95"}, {"system.solid_fraction", "0.95", "hexagonal packing"}},
      BadInput{base, {"system.dimension=3", "system.solid_fraction=0.8"}, {"system.solid_fraction", "close packing"}},
      BadInput{base, {"contact.restitution=0"}, {"contact.restitution", "0 < restitution <= 1"}},
      BadInput{base, {"contact.restitution=1.2"}, {"contact.restitution", "1.2"}},
      BadInput{base, {"contact.friction=-0.1"}, {"contact.friction", "friction >= 0"}},
      BadInput{base, {"contact.B=-1"}, {"contact.B", "must be > 0"}},
      BadInput{base, {"shear.rate=-1"}, {"shear.rate", "rate > 0"}},
      BadInput{base, {"run.dt_fraction=0.5"}, {"run.dt_fraction", "0.5", "unstable"}},
      BadInput{base, {"contact.model=power"}, {"contact.exponent", "required"}},
      BadInput{base, {"contact.exponent=1.5"}, {"contact.exponent", "only used with model = \"power\""}},
      BadInput{
          base, {"contact.model=quadratic"}, {"contact.model", "\"quadratic\"", "\"linear\", \"hertz\", \"power\""}},
      BadInput{base, {"run.strain=5", "run.steps=100"}, {"run.steps", "not both"}},
      BadInput{base,
               {"system.dimension=3", "system.solid_fraction=0.6", "run.initial=hexagonal"},
               {"run.initial", "2D start"}},
      BadInput{base, {"run.initial=file"}, {"run.initial_file", "required"}},
      BadInput{base, {"system.aspect=[1,2,3]"}, {"system.aspect", "2D cell needs 2"}},
      BadInput{base, {"contact.friction_limit=coulomb"}, {"contact.friction_limit", "\"elastic\", \"total\""}},
      BadInput{
          base, {"run.force_kernel=avx512"}, {"run.force_kernel", "\"avx512\"", "\"automatic\", \"scalar\", \"simd\""}},
      BadInput{base, {"frictionless"}, {"--set frictionless", "section.key=value"}},
      // Regressions found by fuzz/config_fuzzer.cpp (toml++ UB on non-ASCII input).
      BadInput{std::string(base) + "\xEF\xBB\xBF[run]\n", {}, {"case.toml:8:", "non-ASCII"}},
      BadInput{"[\xC8\x92", {}, {"case.toml:1:2", "non-ASCII"}},
      BadInput{base, {"run.initial_file=\xC3\xA9.csv"}, {"non-ASCII"}},
      // Keys the table knows are checked at --set, naming the assignment.
      BadInput{base, {"run.stran=5"}, {"--set run.stran=5", "did you mean run.strain"}},
      BadInput{base, {"contact.friction=inf"}, {"contact.friction", "inf", "not a finite number"}},
      BadInput{base, {"run.strain=5", "run.warmup_strain=6"}, {"run.warmup_strain", "6", "warmup_strain < run.strain"}},
      BadInput{base, {"system.aspect=[1,1]", "system.box=[10,10]"}, {"system.box", "aspect or box, not both"}},
      // Every strain becomes a step count: bounded before anything converts it (issue 10).
      BadInput{base, {"run.strain=1e30"}, {"run.strain", "1e+30", "at most 1e+12 steps"}},
      BadInput{base, {"contact.B=1e-20"}, {"run.strain", "at most 1e+12 steps"}},
      BadInput{base, {"output.snapshot_interval=1e300"}, {"output.snapshot_interval", "at most 1e+12 steps"}},
      BadInput{base, {"run.steps=2e12"}, {"run.steps", "1 <= steps <= 1e12"}},
      // Starts: a file only with initial = "file", and keys the file sets are refused.
      BadInput{base, {"run.initial_file=start.csv"}, {"run.initial_file", "only read with run.initial = \"file\""}},
      BadInput{base,
               {"run.initial_max_overlap=0.1"},
               {"run.initial_max_overlap", "0.1", "only used with run.initial = \"file\""}},
      BadInput{base, {"run.initial=file", "run.initial_file=start.csv"}, {"system.box", "required", "from CSV"}},
      BadInput{std::string(base) + "[run]\ninitial = \"file\"\ninitial_file = \"run.h5\"\n",
               {},
               {"system.particles", "set by run.initial_file"}},
      BadInput{base,
               {"run.initial=file", "run.initial_file=run.h5", "system.polydispersity=0.2"},
               {"system.polydispersity", "set by run.initial_file"}},
      BadInput{base, {"system.box=[10,10]"}, {"system.box", "hexagonal start sets the cell"}},
      BadInput{base, {"system.particles=31"}, {"run.initial", "even number of rows", "31"}},
      // Pressure-controlled cell (sim/pressure_control.hpp).
      BadInput{base, {"shear.pressure=-2"}, {"shear.pressure", "-2", "pressure > 0"}},
      BadInput{base, {"shear.pressure=0"}, {"shear.pressure", "pressure > 0"}},
      BadInput{base, {"shear.pressure=10", "shear.pressure_time=0"}, {"shear.pressure_time", "pressure_time > 0"}},
      BadInput{base, {"shear.pressure_time=0.5"}, {"shear.pressure_time", "only used with shear.pressure"}}};
}

}  // namespace partflow::test_support
