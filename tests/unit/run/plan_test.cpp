// The derived record of a run (run/plan.cpp): the coefficients and the
// time step the papers state for their cases, and one derivation for the
// report, the engine and the summary.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "../bad_inputs.hpp"
#include "partflow/io/config.hpp"
#include "partflow/run/prepare.hpp"

namespace partflow {
namespace {

const char* base = test_support::bad_input_base;

TEST(RunPlan, DerivedParametersFollowBabic) {
  // Babic section 3.2: dt* = gammadot t_c / 50 = 0.0445 B; zeta_n = 0.0709 for e = 0.8 (eq 7).
  const RunConfig c = load_config(base, "case.toml", {});
  const double m = pi / 4.0;
  const RunPlan d = derive_plan(c, m);
  EXPECT_NEAR(d.contact.damping_ratio, 0.0709, 5e-5);
  EXPECT_NEAR(d.engine.dt * c.shear_rate, 0.0445 * 0.01, 5e-7);
  EXPECT_NEAR(d.B, 0.01, 1e-14);
  // 2D: k_star = k / (rho d^2 gammadot^2) = (m/B^2) / rho = pi / (4 B^2).
  EXPECT_NEAR(d.k_star, pi / (4.0 * 0.01 * 0.01), 1e-8);
}

TEST(RunPlan, ForceKernelReachesTheEngine) {
  EXPECT_EQ(derive_plan(load_config(base, "case.toml", {}), pi / 4.0).engine.force_kernel, ForceKernel::automatic);
  for (const auto& [name, kernel] : {std::pair{"scalar", ForceKernel::scalar}, std::pair{"simd", ForceKernel::simd}}) {
    const RunConfig c = load_config(base, "case.toml", {std::string("run.force_kernel=") + name});
    EXPECT_EQ(derive_plan(c, pi / 4.0).engine.force_kernel, kernel) << name;
    EXPECT_STREQ(to_string(kernel), name);
  }
}

TEST(RunPlan, CampbellKStarGivesTheStatedTimeStep) {
  // Campbell section 5: gammadot T_bc = 0.0005 at k_star = 1e7 (3D, e = 0.7).
  const RunConfig c = load_config(
      "[system]\ndimension = 3\nparticles = 1000\nsolid_fraction = 0.6\n[contact]\nk_star = 1e7\nrestitution = 0.7\n",
      "case.toml", {});
  const RunPlan d = derive_plan(c, pi / 6.0);
  EXPECT_NEAR(d.binary_collision_time * c.shear_rate, 0.0005, 0.00002);
  // ... and D^2/m^2 = 0.013 (2k/m) for e = 0.7.
  EXPECT_NEAR(std::pow(d.damping_coefficient / d.mass, 2) / (2.0 * d.contact.stiffness / d.mass), 0.013, 0.0005);
}

TEST(RunPlan, PolydisperseStepFollowsTheLightestParticle) {
  // The report, the progress line and the engine use one plan made from the
  // actual particles: with p = 0.2 the lightest pair sets dt, and the
  // step count follows it (was announced from the mean mass before).
  // (random-grow: a hexagonal lattice at C = 0.8 has no room for p = 0.2.)
  const RunConfig c =
      load_config(base, "case.toml", {"system.polydispersity=0.2", "run.initial=random-grow", "run.grow_strain=0.5"});
  const PreparedRun<2> run = prepare<2>(c);
  double lightest = 1e300;
  for (double m : run.simulation.particles().mass) lightest = std::min(lightest, m);
  EXPECT_LT(lightest, mean_particle_mass(c));
  const RunPlan expected = derive_plan(c, lightest);
  EXPECT_EQ(run.plan.engine.dt, expected.engine.dt);
  EXPECT_EQ(run.plan.schedule.total_steps, expected.schedule.total_steps);
  EXPECT_EQ(run.simulation.dt(), run.plan.engine.dt);
  EXPECT_LT(run.plan.engine.dt, derive_plan(c, mean_particle_mass(c)).engine.dt);
  EXPECT_NEAR(run.plan.schedule.total_strain, *c.run.strain, run.plan.engine.dt * c.shear_rate);
}

/// Peak overlap of a head-on collision of two mean particles at relative speed
/// gammadot d, by direct integration of m/2 x'' = -k d (x/d)^n (velocity Verlet).
double integrated_peak_overlap(const RunPlan& plan, double n, double d, double gammadot) {
  const double m_eff = 0.5 * plan.mass, k = plan.contact.stiffness;
  double x = 0.0, v = gammadot * d;
  const double dt = 1e-4 * d / v;
  const auto accel = [&](double x) { return x > 0.0 ? -k * d * std::pow(x / d, n) / m_eff : 0.0; };
  double a = accel(x);
  for (int step = 0; step < 100000000 && v > 0.0; ++step) {
    x += v * dt + 0.5 * a * dt * dt;
    const double a_new = accel(x);
    v += 0.5 * (a + a_new) * dt;
    a = a_new;
  }
  return x / d;
}

TEST(RunPlan, InitialOverlapLimitFollowsTheStiffness) {
  // The closed form of binary_collision_overlap against a direct integration,
  // for linear, Hertz and power (n = 2) contacts.
  for (const auto& [sets, n] : std::vector<std::pair<std::vector<std::string>, double>>{
           {{"contact.B=0.01"}, 1.0},
           {{"contact.B=0.03", "contact.model=hertz"}, 1.5},
           {{"contact.B=0.02", "contact.model=power", "contact.exponent=2"}, 2.0}}) {
    const RunConfig c = load_config(base, "case.toml", sets);
    const RunPlan plan = derive_plan(c, mean_particle_mass(c));
    const double expected = integrated_peak_overlap(plan, n, c.system.diameter, c.shear_rate);
    EXPECT_NEAR(binary_collision_overlap(plan), expected, 1e-3 * expected) << sets.back();
  }
  const auto limit = [](std::vector<std::string> sets, std::optional<double> given = {}) {
    RunConfig c = load_config(base, "case.toml", sets);
    c.run.initial_max_overlap = given;  // the key itself is only accepted with a file start
    return initial_overlap_limit(c, derive_plan(c, mean_particle_mass(c)));
  };
  // Linear: 40 B / sqrt(2), within [0.05, 0.5].
  EXPECT_NEAR(limit({"contact.B=0.005"}), 40.0 * 0.005 / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(limit({"contact.B=0.0005"}), 0.05);     // stiff: the floor
  EXPECT_EQ(limit({"contact.B=0.05"}), 0.5);        // soft: the blow-up threshold
  EXPECT_EQ(limit({"contact.B=0.005"}, 0.3), 0.3);  // the key, when given
}

}  // namespace
}  // namespace partflow
