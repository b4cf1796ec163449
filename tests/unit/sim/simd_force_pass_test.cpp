// The SIMD force pass (sim/simd_force_pass.cpp) against the scalar
// reference (process_pairs, sim/pair_kernel.hpp): from the same dense
// sheared state, one step of each must give the same per-particle forces
// and torques, tangential springs and contact flags to round-off, for the
// linear, Hertz and power laws in 2D and 3D, with sliding and sticking
// contacts and contacts across the Lees-Edwards boundary; a short run of
// each must give the same stresses and energies. The kernel is also
// called directly on a sub-range with a partner cut (the two-thread case).
#include "partflow/sim/simd_force_pass.hpp"

#include <gtest/gtest.h>

// The same target list as sim/simd_force_pass.cpp.
#define HWY_DISABLED_TARGETS (HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128 | HWY_RVV)
#include <hwy/targets.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "partflow/io/config.hpp"
#include "partflow/run/prepare.hpp"
#include "partflow/sim/simulation.hpp"

namespace partflow {
namespace {

struct Case {
  int dim;
  std::string model;  // linear, hertz, power
  std::string extra;  // more [contact] keys
};

std::string config_text(const Case& c) {
  std::string t = "[system]\ndimension = " + std::to_string(c.dim) + "\nparticles = " + (c.dim == 3 ? "300" : "400") +
                  "\nsolid_fraction = " + (c.dim == 3 ? "0.6" : "0.8") + "\n[contact]\nmodel = \"" + c.model + "\"\n";
  if (c.model == "power") t += "exponent = 1.5\n";
  t += c.dim == 3 ? "k_star = 1e4\n" : "B = 0.01\n";
  t += "restitution = 0.7\nfriction = 0.5\ntangential_stiffness_ratio = 1.0\n" + c.extra;
  t += "[run]\ninitial = \"random-grow\"\ngrow_strain = 0.1\nstrain = 1.0\nwarmup_strain = 0.5\n";
  return t;
}

/// A state grown and sheared for 0.2 strain: many contacts, some sliding,
/// some across the Lees-Edwards boundary.
template <int Dim>
PreparedRun<Dim> sheared_state(const Case& c) {
  PreparedRun<Dim> run = prepare<Dim>(load_config(config_text(c), "test", {}));
  run.simulation.set_force_kernel(ForceKernel::scalar);
  const auto steps =
      run.plan.engine.grow_steps + static_cast<std::int64_t>(0.1 / (run.plan.schedule.shear_rate * run.plan.engine.dt));
  for (std::int64_t s = 0; s < steps; ++s) run.simulation.step();
  return run;
}

/// Sum of |F| over the contacts of each particle: the scale of its force.
template <int Dim>
std::vector<double> force_scale(const Simulation<Dim>& sim) {
  std::vector<double> s(sim.particles().size(), 0.0);
  for (const ContactRecord<Dim>& c : sim.contacts()) {
    s[c.first] += norm(c.force);
    s[c.partner] += norm(c.force);
  }
  return s;
}

template <int Dim>
int contacts_across_boundary(const Simulation<Dim>& sim) {
  int n = 0;
  const auto& p = sim.particles();
  for (const ContactRecord<Dim>& c : sim.contacts())
    n += std::abs(p.position[c.partner][1] - p.position[c.first][1]) > 0.5 * sim.box().length(1);
  return n;
}

/// One non-sampling step of each kernel from the same state.
template <int Dim>
void one_step_agrees(const Case& c) {
  SCOPED_TRACE(config_text(c));
  PreparedRun<Dim> run = sheared_state<Dim>(c);
  Simulation<Dim> scalar = run.simulation, simd = run.simulation, sampled = run.simulation;
  scalar.set_force_kernel(ForceKernel::scalar);
  simd.set_force_kernel(ForceKernel::simd);
  ASSERT_FALSE(scalar.simd_force_pass());
  ASSERT_TRUE(simd.simd_force_pass());
  scalar.step();
  simd.step();
  // What the state covers: sliding and sticking contacts, boundary crossings.
  InstantSample<Dim> sample;
  sampled.step(&sample);
  EXPECT_GT(sample.sliding_contacts, 5);
  EXPECT_GT(sample.contacts - sample.sliding_contacts, 5 * sample.sliding_contacts / 10);
  EXPECT_GT(contacts_across_boundary(scalar), 2);

  const auto& a = scalar.particles();
  const auto& b = simd.particles();
  const std::vector<double> scale = force_scale(scalar);
  double worst_force = 0.0, worst_torque = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (scale[i] == 0.0) {
      EXPECT_EQ(norm(b.force[i]), 0.0);
      continue;
    }
    worst_force = std::max(worst_force, norm(b.force[i] - a.force[i]) / scale[i]);
    worst_torque = std::max(worst_torque, norm(b.torque[i] - a.torque[i]) / (a.radius[i] * scale[i]));
  }
  EXPECT_LT(worst_force, 1e-12);
  EXPECT_LT(worst_torque, 1e-12);
  const auto& ha = scalar.neighbors();
  const auto& hb = simd.neighbors();
  ASSERT_EQ(ha.pairs(), hb.pairs());
  double worst_spring = 0.0;
  int touching = 0;
  for (std::size_t k = 0; k < ha.pairs(); ++k) {
    ASSERT_EQ(ha.in_contact[k], hb.in_contact[k]) << "pair " << k;
    EXPECT_EQ(ha.history[k].contact_start, hb.history[k].contact_start);
    EXPECT_EQ(ha.history[k].onset_overlap, hb.history[k].onset_overlap);
    if (!ha.in_contact[k]) continue;
    ++touching;
    const Vec<Dim>& s = ha.history[k].tangential_spring;
    worst_spring = std::max(worst_spring, norm(hb.history[k].tangential_spring - s) / std::max(norm(s), 1e-300));
  }
  EXPECT_GT(touching, 100);
  EXPECT_LT(worst_spring, 1e-12);
  EXPECT_EQ(scalar.max_relative_overlap(), simd.max_relative_overlap());
  std::printf("%dD %s: worst relative force %.3g, torque %.3g, spring %.3g; %lld of %lld contacts sliding\n", Dim,
              c.model.c_str(), worst_force, worst_torque, worst_spring, static_cast<long long>(sample.sliding_contacts),
              static_cast<long long>(sample.contacts));
}

TEST(SimdForcePass, OneStepAgreesWithScalar3D) {
  one_step_agrees<3>({3, "linear", ""});
  one_step_agrees<3>({3, "hertz", ""});
  one_step_agrees<3>({3, "power", ""});
  // The other law options: total friction limit, no tensile force, incremental spring, tangential dashpot.
  one_step_agrees<3>({3, "linear",
                      "friction_limit = \"total\"\ntensile_normal_force = false\nnormal_spring = \"incremental\"\n"
                      "tangential_damping_ratio = 0.3\n"});
  // LAMMPS' conventions (bench/vs_lammps.sh): the cap mu |F_n| of the total and the arm R - delta/2.
  one_step_agrees<3>({3, "linear", "friction_limit = \"total_absolute\"\ntorque_arm = \"contact_point\"\n"});
  one_step_agrees<3>({3, "hertz", "friction_limit = \"total_absolute\"\n"});
}

TEST(SimdForcePass, OneStepAgreesWithScalar2D) {
  one_step_agrees<2>({2, "linear", ""});
  one_step_agrees<2>({2, "hertz", ""});
  one_step_agrees<2>({2, "power", "friction_limit = \"total\"\ntangential_damping_ratio = 0.3\n"});
  one_step_agrees<2>({2, "linear", "friction_limit = \"total_absolute\"\ntorque_arm = \"contact_point\"\n"});
}

/// Every instruction set the build compiled and this CPU runs, the
/// portable fallback included: the dispatch is mocked to each in turn.
TEST(SimdForcePass, EveryCompiledTargetAgrees) {
  int tested = 0;
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
    hwy::SetSupportedTargetsForTest(target);
    SCOPED_TRACE(hwy::TargetName(target));
    ASSERT_STREQ(simd_target_name(), hwy::TargetName(target));
    std::printf("target %s\n", simd_target_name());
    one_step_agrees<3>({3, "power", "friction_limit = \"total\"\n"});
    one_step_agrees<2>({2, "hertz", "friction_limit = \"total_absolute\"\ntorque_arm = \"contact_point\"\n"});
    ++tested;
  }
  hwy::SetSupportedTargetsForTest(0);
  EXPECT_GE(tested, 2);
}

double relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(a), 1e-300); }

/// A short run (0.02 strain, two samples) of each kernel from the same
/// state: the averages agree to round-off amplified by the dynamics.
template <int Dim>
void short_run_agrees(const Case& c) {
  SCOPED_TRACE(config_text(c));
  PreparedRun<Dim> run = sheared_state<Dim>(c);
  Simulation<Dim> scalar = run.simulation, simd = run.simulation;
  scalar.set_force_kernel(ForceKernel::scalar);
  simd.set_force_kernel(ForceKernel::simd);
  const auto steps = static_cast<int>(0.01 / (run.plan.schedule.shear_rate * run.plan.engine.dt));
  InstantSample<Dim> sum_a{}, sum_b{};
  for (int sample = 0; sample < 2; ++sample) {
    for (int s = 1; s < steps; ++s) {
      scalar.step();
      simd.step();
    }
    InstantSample<Dim> sa, sb;
    scalar.step(&sa);
    simd.step(&sb);
    EXPECT_EQ(sa.contacts, sb.contacts);
    EXPECT_EQ(sa.sliding_contacts, sb.sliding_contacts);
    for (int x = 0; x < Dim; ++x)
      for (int y = 0; y < Dim; ++y) {
        sum_a.contact_flux[x][y] += sa.contact_flux[x][y];
        sum_b.contact_flux[x][y] += sb.contact_flux[x][y];
      }
    sum_a.friction_rate += sa.friction_rate;
    sum_b.friction_rate += sb.friction_rate;
    sum_a.translational_energy += sa.translational_energy;
    sum_b.translational_energy += sb.translational_energy;
  }
  for (int x = 0; x < Dim; ++x)
    for (int y = 0; y < Dim; ++y) EXPECT_LT(relative(sum_a.contact_flux[x][y], sum_b.contact_flux[x][y]), 1e-10);
  EXPECT_LT(relative(sum_a.friction_rate, sum_b.friction_rate), 1e-10);
  EXPECT_LT(relative(sum_a.translational_energy, sum_b.translational_energy), 1e-10);
  EXPECT_LT(relative(scalar.mechanical_energy(), simd.mechanical_energy()), 1e-10);
}

TEST(SimdForcePass, ShortRunAgreesWithScalar) {
  short_run_agrees<3>({3, "linear", ""});
  short_run_agrees<3>({3, "hertz", ""});
  short_run_agrees<3>({3, "power", ""});
  short_run_agrees<2>({2, "linear", ""});
  short_run_agrees<2>({2, "power", ""});
}

/// The kernel on its own, as one thread of several calls it: a sub-range
/// of the pairs whose length is no multiple of the vector width, partners
/// above owned_end left out of the particle sums.
TEST(SimdForcePass, SubRangeWithOwnedEnd) {
  PreparedRun<3> run = sheared_state<3>({3, "hertz", ""});
  const Simulation<3>& sim = run.simulation;
  const auto& p = sim.particles();
  const auto& nl = sim.neighbors();
  const auto law = std::get<ContactLaw<HertzSpring>>(sim.law());
  const std::size_t n = p.size(), npairs = nl.pairs();
  std::vector<double> inverse_radius(n), damping(npairs);
  for (std::size_t i = 0; i < n; ++i) inverse_radius[i] = 1.0 / p.radius[i];
  for (std::size_t k = 0; k < npairs; ++k) {
    const double mi = p.mass[nl.first[k]], mj = p.mass[nl.partner[k]];
    damping[k] = law.damping_scale(mi * mj / (mi + mj));
  }
  struct Copy {
    std::vector<Vec<3>> force;
    std::vector<Spin<3>> torque;
    std::vector<ContactHistory<3>> history;
    std::vector<std::uint8_t> in_contact;
    std::vector<PairForce<3>> pair_force;
    ForceTally tally;
  };
  const auto arrays = [&](Copy& c) {
    c.force.assign(n, Vec<3>{});
    c.torque.assign(n, Spin<3>{});
    c.history = nl.history;
    c.in_contact = nl.in_contact;
    c.pair_force.assign(npairs, PairForce<3>{});
    return PairKernelArrays<3>{p.position.data(), p.velocity.data(),     p.angular_velocity.data(),
                               p.radius.data(),   inverse_radius.data(), c.force.data(),
                               c.torque.data(),   nl.first.data(),       nl.partner.data(),
                               c.history.data(),  c.in_contact.data(),   c.pair_force.data(),
                               nullptr,           damping.data(),        sim.box(),
                               sim.dt(),          sim.steps_done()};
  };
  const std::uint32_t lo = 7, hi = static_cast<std::uint32_t>(n / 2);
  const std::size_t begin = nl.row_start[lo], end = nl.row_start[hi];
  ASSERT_NE((end - begin) % 8, 0u);
  Copy a, b;
  ContactBatch<3> batch;
  process_pairs<false>(arrays(a), law, begin, end, hi, batch, a.tally);
  SimdBatch<3> simd_batch;
  simd_process_pairs(arrays(b), *simd_law(law), begin, end, hi, simd_batch, b.tally);
  int partners_cut = 0;
  for (std::size_t k = begin; k < end; ++k) partners_cut += a.in_contact[k] && nl.partner[k] >= hi;
  EXPECT_GT(partners_cut, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double f = norm(a.force[i]);
    EXPECT_LE(norm(b.force[i] - a.force[i]), 1e-12 * f) << i;
    EXPECT_LE(norm(b.torque[i] - a.torque[i]), 1e-12 * norm(a.torque[i]) + 1e-300) << i;
    if (i >= hi || i < lo) {
      // Nothing of this range reaches particles beyond owned_end.
      if (i >= hi) EXPECT_EQ(f, 0.0);
    }
  }
  for (std::size_t k = 0; k < npairs; ++k) {
    ASSERT_EQ(a.in_contact[k], b.in_contact[k]);
    if (!a.in_contact[k] || k < begin || k >= end) continue;
    EXPECT_LE(norm(b.pair_force[k].on_partner - a.pair_force[k].on_partner), 1e-12 * norm(a.pair_force[k].on_partner));
  }
  EXPECT_EQ(a.tally.events.ended, b.tally.events.ended);
  EXPECT_EQ(a.tally.max_overlap, b.tally.max_overlap);
}

/// A law option the SIMD pass does not know sends the run to the scalar kernel.
TEST(SimdForcePass, UnknownLawOptionFallsBackToScalar) {
  PreparedRun<3> run = sheared_state<3>({3, "linear", ""});
  auto law = std::get<ContactLaw<LinearSpring>>(run.simulation.law());
  ASSERT_TRUE(simd_law(law).has_value());
  law.tangential.limit = static_cast<FrictionLimit>(17);
  EXPECT_FALSE(simd_law(law).has_value());
  law = std::get<ContactLaw<LinearSpring>>(run.simulation.law());
  law.spring_form = static_cast<NormalSpring>(17);
  EXPECT_FALSE(simd_law(law).has_value());
  // automatic picks SIMD exactly where it was measured faster (AVX-512).
  run.simulation.set_force_kernel(ForceKernel::automatic);
  EXPECT_EQ(run.simulation.simd_force_pass(), simd_target_is_preferred()) << simd_target_name();
  EXPECT_TRUE(!simd_target_is_preferred() || simd_target_is_vector());
  std::printf("SIMD target picked on this machine: %s\n", simd_target_name());
}

}  // namespace
}  // namespace partflow
