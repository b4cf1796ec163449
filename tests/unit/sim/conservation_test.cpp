// Conservation laws of the engine. e = 1, mu = 0 in a still periodic box:
// mechanical energy is conserved to the integrator's second order over many
// collisions. Total momentum is conserved always, and under shear the
// peculiar momentum (relative to the imposed profile) is conserved.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "../test_support.hpp"

namespace partflow {
namespace {

template <int Dim>
ParticleData<Dim> gas(std::size_t n, double side, std::uint64_t seed, double shear_rate) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<test_support::Body<Dim>> bodies;
  const int per_side = static_cast<int>(std::ceil(std::pow(static_cast<double>(n), 1.0 / Dim)));
  const double a = side / per_side;
  for (std::size_t i = 0; i < n; ++i) {
    test_support::Body<Dim> b;
    std::size_t rest = i;
    for (int d = 0; d < Dim; ++d) {
      b.x[d] = (static_cast<double>(rest % per_side) + 0.5) * a;
      rest /= per_side;
      b.v[d] = u(rng) - 0.5;
    }
    b.v[0] += shear_rate * (b.x[1] - 0.5 * side);
    b.w[0] = u(rng) - 0.5;
    b.diameter = 0.9 + 0.2 * u(rng);
    bodies.push_back(b);
  }
  return test_support::make_particles<Dim>(bodies);
}

template <int Dim>
double energy_drift(double dt_fraction, std::int64_t collisions_wanted, std::int64_t* collisions_seen) {
  RunConfig c = test_support::contact_config(Dim, 1.0, 0.0);
  c.run.dt_fraction = dt_fraction;
  const std::size_t n = Dim == 2 ? 64 : 125;
  const double side = Dim == 2 ? 9.0 : 6.0;
  PreparedRun<Dim> sim_run = prepare<Dim>(c, gas<Dim>(n, side, 7, 0.0), test_support::still_box<Dim>(side));
  Simulation<Dim>& sim = sim_run.simulation;
  const double e0 = sim.mechanical_energy();
  double sum = 0.0;
  int samples = 0;
  std::int64_t ended = 0;
  for (int blocks = 0; ended < collisions_wanted; ++blocks) {
    if (blocks > 200000) throw std::runtime_error("fewer collisions than wanted after 1e7 steps");  // a bound
    for (int s = 0; s < 50; ++s) sim.step();
    ended += sim.take_events().ended;
    sum += std::abs(sim.mechanical_energy() - e0) / e0;
    ++samples;
  }
  *collisions_seen = ended;
  return sum / samples;
}

template <int Dim>
void energy_conserved() {
  std::int64_t seen = 0;
  // Velocity Verlet is symplectic: the energy error stays bounded, of order
  // (omega dt)^2 while particles overlap, and does not drift. The mean error
  // over the run is the measure. Measured (2D / 3D): 3.7e-4 / 1.6e-4 at
  // T_bc/25, 2.3e-4 / 5.9e-5 at T_bc/50, 2.3e-5 / 1.2e-5 at T_bc/100: the
  // chaotic trajectories differ between runs, so single ratios scatter, but
  // a 4x smaller dt must gain more than first order would (4x); second
  // order predicts 16x.
  const double coarse = energy_drift<Dim>(1.0 / 25.0, 3000, &seen);
  EXPECT_GE(seen, 3000);
  const double mid = energy_drift<Dim>(1.0 / 50.0, 3000, &seen);
  const double fine = energy_drift<Dim>(1.0 / 100.0, 3000, &seen);
  std::printf("mean |dE|/E: dt=T/25 %.3g, T/50 %.3g, T/100 %.3g\n", coarse, mid, fine);
  EXPECT_LT(mid, 1e-3);
  EXPECT_LT(fine, coarse / 4.0);
}

TEST(Conservation, ElasticFrictionlessEnergy2D) { energy_conserved<2>(); }
TEST(Conservation, ElasticFrictionlessEnergy3D) { energy_conserved<3>(); }

template <int Dim>
void momentum_conserved(double shear_rate) {
  RunConfig c = test_support::contact_config(Dim, 0.7, 0.5, 1e4, shear_rate);
  const double side = Dim == 2 ? 9.0 : 5.5;
  const std::size_t n = Dim == 2 ? 64 : 125;
  auto particles = gas<Dim>(n, side, 11, shear_rate);
  // Remove the net peculiar momentum so that the check is against zero.
  Vec<Dim> p0{};
  double m = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Vec<Dim> u = particles.velocity[i];
    u[0] -= shear_rate * (particles.position[i][1] - 0.5 * side);
    p0 += particles.mass[i] * u;
    m += particles.mass[i];
  }
  for (std::size_t i = 0; i < n; ++i) particles.velocity[i] -= (1.0 / m) * p0;
  PreparedRun<Dim> sim_run =
      prepare<Dim>(c, std::move(particles), LeesEdwardsBox<Dim>(test_support::uniform<Dim>(side), shear_rate));
  Simulation<Dim>& sim = sim_run.simulation;
  std::int64_t ended = 0;
  for (int s = 0; s < 20000; ++s) {
    sim.step();
    if (s % 500 == 0) {
      const Vec<Dim> pm = sim.peculiar_momentum();
      // Round-off only: pair forces are applied as exact opposites.
      for (int a = 0; a < Dim; ++a) ASSERT_NEAR(pm[a], 0.0, 1e-10 * m) << "step " << s;
    }
    ended += sim.take_events().ended;
  }
  EXPECT_GT(ended, 100);  // the check covered many collisions (and, sheared, many boundary crossings)
}

TEST(Conservation, MomentumStill2D) { momentum_conserved<2>(0.0); }
TEST(Conservation, MomentumStill3D) { momentum_conserved<3>(0.0); }
TEST(Conservation, PeculiarMomentumUnderShear2D) { momentum_conserved<2>(2.0); }
TEST(Conservation, PeculiarMomentumUnderShear3D) { momentum_conserved<3>(2.0); }

}  // namespace
}  // namespace partflow
