// Configuration loading: defaults, --set overrides, derived parameters, and
// one clear message per kind of bad input (key, value, what is allowed).
#include <gtest/gtest.h>

#include <cmath>

#include "partflow/contact/contact_parameters.hpp"
#include "partflow/io/config.hpp"

namespace partflow {
namespace {

const char* base = R"(
[system]
dimension = 2
particles = 30
solid_fraction = 0.8
[contact]
B = 0.01
)";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    load_config(text, "case.toml", sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultCaseLoads) {
  const RunConfig c = load_config(default_config_toml(), "<built-in default>", {});
  EXPECT_EQ(c.system.dimension, 2);
  EXPECT_EQ(*c.system.particles, 30);
  EXPECT_EQ(c.contact.stiffness_spec, StiffnessSpec::B);
  EXPECT_DOUBLE_EQ(c.contact.restitution, 0.8);
  EXPECT_FALSE(c.resolved_toml.empty());
  // The resolved config reloads to the same configuration.
  const RunConfig again = load_config(c.resolved_toml, "resolved", {});
  EXPECT_EQ(again.resolved_toml, c.resolved_toml);
}

TEST(Config, SetOverridesAnyKey) {
  const RunConfig c = load_config(base, "case.toml",
                                  {"contact.friction=0.1", "contact.model=hertz", "run.strain=5", "system.aspect=[2,1]"});
  EXPECT_DOUBLE_EQ(c.contact.friction, 0.1);
  EXPECT_EQ(c.contact.model, NormalModel::hertz);
  EXPECT_DOUBLE_EQ(*c.run.strain, 5.0);
  ASSERT_TRUE(c.system.aspect.has_value());
  EXPECT_DOUBLE_EQ((*c.system.aspect)[0], 2.0);
}

TEST(Config, DerivedParametersFollowBabic) {
  // Babic section 3.2: dt* = gammadot t_c / 50 = 0.0445 B; zeta_n = 0.0709 for e = 0.8 (eq 7).
  const RunConfig c = load_config(base, "case.toml", {});
  const double m = pi / 4.0;
  const DerivedParameters d = derive_parameters(c, m);
  EXPECT_NEAR(d.damping_ratio, 0.0709, 5e-5);
  EXPECT_NEAR(d.dt * c.shear_rate, 0.0445 * 0.01, 5e-7);
  EXPECT_NEAR(d.B, 0.01, 1e-14);
  // 2D: k_star = k / (rho d^2 gammadot^2) = (m/B^2) / rho = pi / (4 B^2).
  EXPECT_NEAR(d.k_star, pi / (4.0 * 0.01 * 0.01), 1e-8);
}

TEST(Config, CampbellKStarGivesTheStatedTimeStep) {
  // Campbell section 5: gammadot T_bc = 0.0005 at k_star = 1e7 (3D, e = 0.7).
  const RunConfig c = load_config(
      "[system]\ndimension = 3\nparticles = 1000\nsolid_fraction = 0.6\n[contact]\nk_star = 1e7\nrestitution = 0.7\n",
      "case.toml", {});
  const DerivedParameters d = derive_parameters(c, pi / 6.0);
  EXPECT_NEAR(d.binary_collision_time * c.shear_rate, 0.0005, 0.00002);
  // ... and D^2/m^2 = 0.013 (2k/m) for e = 0.7.
  EXPECT_NEAR(std::pow(d.damping_coefficient / d.mass, 2) / (2.0 * d.stiffness / d.mass), 0.013, 0.0005);
}

struct BadInput {
  std::string text;
  std::vector<std::string> sets;
  std::vector<std::string> expected;  // substrings of the one message
};

class ConfigErrors : public ::testing::TestWithParam<BadInput> {};

TEST_P(ConfigErrors, NameKeyValueAndWhatIsAllowed) {
  const auto& bad = GetParam();
  const std::string message = error_of(bad.text, bad.sets);
  ASSERT_FALSE(message.empty()) << "accepted: " << bad.text;
  for (const auto& part : bad.expected) EXPECT_NE(message.find(part), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(
    Config, ConfigErrors,
    ::testing::Values(
        BadInput{"[system\ndimension = 2\n", {}, {"case.toml:1", "malformed TOML"}},
        BadInput{base, {"contact.frction=0.3"}, {"contact.frction", "did you mean contact.friction"}},
        BadInput{std::string(base) + "[shaer]\nrate = 1\n", {}, {"[shaer]", "[shear]"}},
        BadInput{base, {"contact.friction=\"high\""}, {"contact.friction", "\"high\"", "not a number"}},
        BadInput{base, {"contact.k_star=100"}, {"more than one stiffness", "k_star, B or stiffness"}},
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
        BadInput{base, {"contact.model=quadratic"}, {"contact.model", "\"quadratic\"", "\"linear\", \"hertz\", \"power\""}},
        BadInput{base, {"run.strain=5", "run.steps=100"}, {"run.steps", "not both"}},
        BadInput{base, {"system.dimension=3", "system.solid_fraction=0.6", "run.initial=hexagonal"}, {"run.initial", "2D start"}},
        BadInput{base, {"run.initial=file"}, {"run.initial_file", "required"}},
        BadInput{base, {"system.aspect=[1,2,3]"}, {"system.aspect", "2D cell needs 2"}},
        BadInput{base, {"contact.friction_limit=coulomb"}, {"contact.friction_limit", "\"elastic\", \"total\""}},
        BadInput{base, {"frictionless"}, {"--set frictionless", "section.key=value"}},
        // Regressions found by fuzz/config_fuzzer.cpp (toml++ UB on non-ASCII input).
        BadInput{std::string(base) + "\xEF\xBB\xBF[run]\n", {}, {"case.toml:8:", "non-ASCII"}},
        BadInput{"[\xC8\x92", {}, {"case.toml:1:2", "non-ASCII"}},
        BadInput{base, {"run.initial_file=\xC3\xA9.csv"}, {"non-ASCII"}}));

}  // namespace
}  // namespace partflow
