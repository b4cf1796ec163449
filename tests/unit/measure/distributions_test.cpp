// Distributions on hand-placed states (measure/distributions.hpp): g(r) of
// square and simple-cubic lattices against their neighbour shells, the
// velocity profile and shear-band indicator of uniform shear and of a plug,
// and the contact-duration histogram of one binary collision. Expected
// values are written from the definitions, not from the code.
#include "partflow/measure/distributions.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../test_support.hpp"

namespace partflow {
namespace {

using test_support::Body;

constexpr int cells = 8;          // lattice sites per side
constexpr double spacing = 1.25;  // lattice constant in diameters

/// A lattice of `cells`^Dim unit disks/spheres with spacing a, site centres
/// at (i + 1/2) a, in a box of side cells * a sheared at rate 1; velocities
/// from `u_of_y`.
template <int Dim, class U>
ParticleData<Dim> lattice(U&& u_of_y) {
  std::vector<Body<Dim>> bodies;
  const int total = Dim == 2 ? cells * cells : cells * cells * cells;
  for (int n = 0; n < total; ++n) {
    Body<Dim> b;
    int rest = n;
    for (int a = 0; a < Dim; ++a, rest /= cells) b.x[a] = (rest % cells + 0.5) * spacing;
    b.v[0] = u_of_y(b.x[1]);
    bodies.push_back(b);
  }
  return test_support::make_particles<Dim>(bodies);
}

template <int Dim>
LeesEdwardsBox<Dim> lattice_box() {
  return LeesEdwardsBox<Dim>(test_support::uniform<Dim>(cells * spacing), 1.0);
}

template <int Dim>
void lattice_pair_correlation() {
  const auto box = lattice_box<Dim>();
  const auto p = lattice<Dim>([](double) { return 0.0; });
  Distributions<Dim> d(box, 1.0, cells, p.size());
  d.add(p, box, {}, {}, {}, 0, ContactEvents{});
  const DistributionTables t = d.tables(box, 1e-3, 1e-1);
  const double density = static_cast<double>(p.size()) / box.volume();
  // Neighbour shells below 2a: at a (2 Dim sites), a sqrt(2) (4 in 2D, 12
  // in 3D) and, in 3D, a sqrt(3) (8).
  const double first = spacing, second = spacing * std::sqrt(2.0), third = spacing * std::sqrt(3.0);
  const int first_count = 2 * Dim, second_count = Dim == 2 ? 4 : 12, third_count = Dim == 2 ? 0 : 8;
  for (std::size_t b = 0; b < t.gr_r_over_d.size(); ++b) {
    const double r1 = t.gr_r_over_d[b] - 0.01, r2 = t.gr_r_over_d[b] + 0.01;  // bins of 0.02 d
    const double shell = Dim == 2 ? pi * (r2 * r2 - r1 * r1) : 4.0 / 3.0 * pi * (r2 * r2 * r2 - r1 * r1 * r1);
    const auto in_bin = [&](double r) { return r1 <= r && r < r2; };
    const int expected = in_bin(first) ? first_count : in_bin(second) ? second_count : in_bin(third) ? third_count : 0;
    if (t.gr_r_over_d[b] < 2.0 * spacing - 0.05)
      EXPECT_NEAR(t.gr_g[b], expected / (density * shell), 1e-9) << Dim << "D, r = " << t.gr_r_over_d[b];
  }
}

TEST(Distributions, PairCorrelationOfASquareLattice) { lattice_pair_correlation<2>(); }
TEST(Distributions, PairCorrelationOfASimpleCubicLattice) { lattice_pair_correlation<3>(); }

template <int Dim>
void profiles() {
  const auto box = lattice_box<Dim>();
  const double half_height = 0.5 * box.length(1);  // gammadot L_y / 2 at rate 1
  // Uniform shear: u_x = gammadot (y - L_y/2), the imposed profile; the
  // rows sit at the bin centres, so the binned profile is exact.
  const auto uniform = lattice<Dim>([&](double y) { return box.imposed_velocity(y); });
  EXPECT_NEAR(Distributions<Dim>::shear_band_indicator(uniform, box, cells), 0.0, 1e-12);
  Distributions<Dim> d(box, 1.0, cells, uniform.size());
  d.add(uniform, box, {}, {}, {}, 0, ContactEvents{});
  const DistributionTables t = d.tables(box, 1e-3, 1e-1);
  ASSERT_EQ(t.profile_u.size(), static_cast<std::size_t>(cells));
  for (int b = 0; b < cells; ++b) {
    EXPECT_NEAR(t.profile_y_over_d[b], (b + 0.5) * spacing, 1e-12);
    EXPECT_NEAR(t.profile_u[b], (b + 0.5) * spacing - half_height, 1e-12);
    EXPECT_NEAR(t.profile_imposed[b], t.profile_u[b], 1e-12);
  }
  // A plug riding with the upper image (u_x = +gammadot L_y/2 everywhere):
  // deviation gammadot L_y/2 (1 - x_b) with x_b = 2 (b + 1/2)/n - 1 in bin b,
  // indicator = sqrt(mean_b (1 - x_b)^2), 1.146 for 8 bins.
  const auto plug = lattice<Dim>([&](double) { return half_height; });
  double expected = 0.0;
  for (int b = 0; b < cells; ++b) expected += std::pow(1.0 - (2.0 * (b + 0.5) / cells - 1.0), 2) / cells;
  EXPECT_NEAR(Distributions<Dim>::shear_band_indicator(plug, box, cells), std::sqrt(expected), 1e-12);
  // At rest: deviation -gammadot (y - L_y/2), indicator sqrt(mean_b x_b^2).
  const auto still = lattice<Dim>([](double) { return 0.0; });
  double at_rest = 0.0;
  for (int b = 0; b < cells; ++b) at_rest += std::pow(2.0 * (b + 0.5) / cells - 1.0, 2) / cells;
  EXPECT_NEAR(Distributions<Dim>::shear_band_indicator(still, box, cells), std::sqrt(at_rest), 1e-12);
}

TEST(Distributions, VelocityProfileAndBandIndicator2D) { profiles<2>(); }
TEST(Distributions, VelocityProfileAndBandIndicator3D) { profiles<3>(); }

template <int Dim>
void one_collision_duration() {
  // Head-on collision of two unit particles, e = 0.8: one contact ends,
  // with the duration the force pass counted, in the bin 2^(b-1) <= steps < 2^b.
  RunConfig c = test_support::contact_config(Dim, 0.8, 0.5);
  c.run.dt_fraction = 1.0 / 50.0;
  Vec<Dim> xi = test_support::uniform<Dim>(5.0), xj = xi;
  xj[0] += 1.01;
  Vec<Dim> vi{}, vj{};
  vi[0] = 0.5;
  vj[0] = -0.5;
  PreparedRun<Dim> run = prepare<Dim>(c, test_support::make_particles<Dim>({Body<Dim>{xi, vi}, Body<Dim>{xj, vj}}),
                                      test_support::still_box<Dim>(10.0));
  Simulation<Dim>& sim = run.simulation;
  const auto& p = sim.particles();
  std::int64_t in_contact = 0;
  for (int s = 0; s < 100000; ++s) {
    sim.step();
    if (p.position[1][0] - p.position[0][0] < 1.0)
      ++in_contact;
    else if (in_contact > 0)
      break;
  }
  // The expected duration is about T_bc / dt = 50 steps.
  ASSERT_GT(in_contact, 40);
  ASSERT_LT(in_contact, 60);
  const ContactEvents e = sim.take_events();
  EXPECT_EQ(e.ended, 1);
  EXPECT_NEAR(static_cast<double>(e.duration_steps), static_cast<double>(in_contact), 1.0);
  const int bin = static_cast<int>(std::floor(std::log2(static_cast<double>(e.duration_steps)))) + 1;
  for (int b = 0; b < duration_bins; ++b) EXPECT_EQ(e.duration_histogram[b], b == bin ? 1 : 0) << "bin " << b;
  Distributions<Dim> d(test_support::still_box<Dim>(10.0), 1.0, 4, p.size());
  d.add(p, test_support::still_box<Dim>(10.0), {}, {}, {}, 0, e);
  const DistributionTables t = d.tables(test_support::still_box<Dim>(10.0), run.plan.engine.dt, 1.0);
  EXPECT_EQ(t.duration_count[bin], 1);
  EXPECT_LE(t.duration_lower_T_bc[bin], e.duration_steps * run.plan.engine.dt);
  EXPECT_GT(t.duration_upper_T_bc[bin], e.duration_steps * run.plan.engine.dt);
}

TEST(Distributions, DurationHistogramOfOneCollision2D) { one_collision_duration<2>(); }
TEST(Distributions, DurationHistogramOfOneCollision3D) { one_collision_duration<3>(); }

}  // namespace
}  // namespace partflow
