// The force pass split over threads (Simulation::compute_forces, ARCHITECTURE.md
// "Data flow of one step", 6-7) against the same pass on one thread: a dense
// sheared 3D state with more than 8192 touching pairs (the size above which
// the pass runs in parallel, core/parallel.hpp), one force pass from the
// same state with 1 and with 2 threads, every particle's force and torque
// compared. The two differ only in the order of the sums (a partner owned
// by a later thread gets the earlier threads' pairs after the barrier), so
// they agree to round-off; a contribution that is dropped or added twice at
// the thread boundary (the forces or the torques of the pairs whose partner
// another thread owns) changes hundreds of particles by O(1).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "partflow/contact/contact_coefficients.hpp"
#include "partflow/core/byte_stream.hpp"
#include "partflow/core/parallel.hpp"
#include "partflow/sim/simulation.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace partflow {
namespace {

constexpr int cells = 8;                 // FCC unit cells per side: 4 cells^3 = 2048 spheres, 12 neighbours each
constexpr double spacing = 0.98;         // nearest-neighbour distance, d = 1 on average: overlaps ~2 % of d
constexpr double jitter = 0.004;         // uniform displacement per coordinate
constexpr double polydispersity = 0.01;  // diameters uniform on [0.99, 1.01]

/// A compressed, jittered FCC lattice of slightly polydisperse spheres in
/// simple shear (u_x = gammadot (y - L/2)) with random velocity
/// fluctuations and spins.
ParticleData<3> dense_sheared_state(double side, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double a = side / cells;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  ParticleData<3> p;
  p.resize(4 * cells * cells * cells);
  std::size_t q = 0;
  for (int x = 0; x < cells; ++x)
    for (int y = 0; y < cells; ++y)
      for (int z = 0; z < cells; ++z)
        for (const auto& b : basis) {
          p.set_particle(q, 1.0 + polydispersity * u(rng), 1.0);
          const int c[3] = {x, y, z};
          for (int d = 0; d < 3; ++d) p.position[q][d] = (c[d] + b[d] + 0.25) * a + jitter * u(rng);
          for (int d = 0; d < 3; ++d) p.velocity[q][d] = 0.3 * u(rng);
          p.velocity[q][0] += p.position[q][1] - 0.5 * side;
          for (int d = 0; d < 3; ++d) p.angular_velocity[q][d] = u(rng);
          ++q;
        }
  return p;
}

struct Pass {
  std::vector<Vec<3>> force;
  std::vector<Spin<3>> torque;
  std::vector<double> contact_force_sum;  // per particle: sum of |F| over its contacts (the scale of round-off)
  std::size_t contacts = 0, pairs = 0;
};

/// One step from the saved state on `threads` threads: the half kick and
/// drift use the saved forces, so the positions, velocities and histories
/// the force pass sees are the same for every thread count.
Pass one_pass(const std::vector<unsigned char>& state, const ParticleData<3>& start, const LeesEdwardsBox<3>& box,
              const AnyContactLaw& law, const EngineSettings& settings, int threads) {
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
  Simulation<3> sim(start, box, law, settings);
  ByteReader r(state, "saved state");
  sim.load(r);
  sim.step();
  Pass out;
  out.force = sim.particles().force;
  out.torque = sim.particles().torque;
  out.pairs = sim.neighbors().pairs();
  out.contact_force_sum.assign(out.force.size(), 0.0);
  for (const auto& c : sim.contacts()) {
    out.contact_force_sum[c.first] += norm(c.force);
    out.contact_force_sum[c.partner] += norm(c.force);
    ++out.contacts;
  }
  return out;
}

void one_and_two_threads_agree(const ContactCoefficients& k) {
#ifndef _OPENMP
  GTEST_SKIP() << "built without OpenMP: the force pass has one thread";
#else
  const int threads_before = omp_get_max_threads();
  std::mt19937_64 rng(20261216);
  const double side = cells * spacing * std::sqrt(2.0);
  const LeesEdwardsBox<3> box({{side, side, side}}, 1.0);
  const ParticleData<3> start = dense_sheared_state(side, rng);
  const AnyContactLaw law = make_contact_law(k);
  EngineSettings settings;
  settings.dt = 0.02 * binary_collision_time(k.stiffness, k.damping_ratio, 0.5 * start.mass[0]);
  settings.skin = 0.2;
  // Twenty steps on one thread load the tangential springs (some contacts
  // slide), then the state is saved.
  omp_set_num_threads(1);
  Simulation<3> warm(start, box, law, settings);
  for (int s = 0; s < 20; ++s) warm.step();
  ByteWriter w;
  warm.save(w);

  const Pass one = one_pass(w.bytes(), start, box, law, settings, 1);
  const Pass two = one_pass(w.bytes(), start, box, law, settings, 2);
  const int threads_used = omp_get_max_threads();
  omp_set_num_threads(threads_before);
  ASSERT_EQ(threads_used, 2);
  ASSERT_GE(one.contacts, min_parallel_pairs);  // so that the pass really runs on two threads
  ASSERT_GE(one.pairs, min_parallel_pairs);
  ASSERT_EQ(one.contacts, two.contacts);

  double force2 = 0, torque2 = 0, force_diff2 = 0, torque_diff2 = 0;
  int bad_force = 0, bad_torque = 0;
  for (std::size_t i = 0; i < one.force.size(); ++i) {
    const double scale = one.contact_force_sum[i];
    const double r = 0.5 * (1.0 + polydispersity);  // largest radius: the torque scale
    const double df = norm(one.force[i] - two.force[i]), dq = norm(one.torque[i] - two.torque[i]);
    bad_force += df > 1e-12 * scale;
    bad_torque += dq > 1e-12 * r * scale;
    force2 += dot(one.force[i], one.force[i]);
    torque2 += dot(one.torque[i], one.torque[i]);
    force_diff2 += df * df;
    torque_diff2 += dq * dq;
  }
  EXPECT_EQ(bad_force, 0) << "particles whose force differs beyond round-off between 1 and 2 threads";
  EXPECT_EQ(bad_torque, 0) << "particles whose torque differs beyond round-off between 1 and 2 threads";
  EXPECT_LE(std::sqrt(force_diff2 / force2), 1e-12);
  EXPECT_LE(std::sqrt(torque_diff2 / torque2), 1e-12);
  // The state has real tangential forces: the torques are not a round-off residue.
  EXPECT_GT(std::sqrt(torque2), 1e-2 * std::sqrt(force2));
#endif
}

ContactCoefficients dense_law() {
  ContactCoefficients k;
  k.stiffness = 2e4;
  k.damping_ratio = damping_ratio_from_restitution(0.7);
  k.tangential_stiffness = 0.8 * k.stiffness;
  k.tangential_damping_ratio = 0.2;
  k.friction = 0.5;
  return k;
}

TEST(ThreadSplit, OneAndTwoThreadsGiveTheSameForcesAndTorques) { one_and_two_threads_agree(dense_law()); }

TEST(ThreadSplit, OneAndTwoThreadsAgreeWithLammpsConventions) {
  // The contact-point arm puts the partner's torque through a different
  // factor (PairForce::torque_per_radius), and the |F_n| cap; Hertz.
  ContactCoefficients k = dense_law();
  k.model = NormalModel::hertz;
  k.torque_arm = TorqueArm::contact_point;
  k.friction_limit = FrictionLimit::total_absolute;
  one_and_two_threads_agree(k);
}

}  // namespace
}  // namespace partflow
