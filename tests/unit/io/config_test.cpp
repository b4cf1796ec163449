// Configuration loading: defaults, --set overrides, derived parameters, and
// one clear message per kind of bad input (key, value, what is allowed).
#include <gtest/gtest.h>

#include <cmath>

#include "partflow/contact/contact_parameters.hpp"
#include "partflow/io/config.hpp"
#include "../bad_inputs.hpp"

namespace partflow {
namespace {

const char* base = test_support::bad_input_base;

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

using test_support::BadInput;

class ConfigErrors : public ::testing::TestWithParam<BadInput> {};

TEST_P(ConfigErrors, NameKeyValueAndWhatIsAllowed) {
  const auto& bad = GetParam();
  const std::string message = error_of(bad.text, bad.sets);
  ASSERT_FALSE(message.empty()) << "accepted: " << bad.text;
  for (const auto& part : bad.expected) EXPECT_NE(message.find(part), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(Config, ConfigErrors, ::testing::ValuesIn(test_support::bad_inputs()));

}  // namespace
}  // namespace partflow
