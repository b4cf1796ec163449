// The Verlet list with skin must never miss a touching pair, under shear,
// across the moving Lees-Edwards boundary, with polydisperse sizes and with
// cell grids of fewer than three cells along an axis; and it must hold
// each pair once. The list itself, with the half stencil and with the
// full-stencil fallback of small grids, is the brute-force O(N^2) list of
// every pair within reach, in the same order.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>
#include <utility>

#include "partflow/run/prepare.hpp"
#include "partflow/sim/simulation.hpp"

namespace partflow {
namespace {

template <int Dim>
void never_misses_a_contact(int particles, double solid_fraction, double polydispersity, double skin) {
  RunConfig c;
  c.system.dimension = Dim;
  c.system.particles = particles;
  c.system.solid_fraction = solid_fraction;
  c.system.polydispersity = polydispersity;
  c.contact.stiffness_spec = StiffnessSpec::B;
  c.contact.stiffness_value = 0.03;  // soft and fast: large displacements per list lifetime
  c.run.initial = InitialState::random_grow;
  c.run.grow_strain = 0.5;
  c.run.strain = 3.0;
  c.neighbor.skin = skin;
  PreparedRun<Dim> sim_run = prepare<Dim>(c);
  Simulation<Dim>& sim = sim_run.simulation;
  const auto& p = sim.particles();
  int checks = 0, touching_total = 0;
  for (int s = 0; s < 6000; ++s) {
    sim.step();
    if (s % 37) continue;
    const auto& nl = sim.neighbors();
    std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
    for (std::size_t k = 0; k < nl.pairs(); ++k) {
      ASSERT_LT(nl.first[k], nl.partner[k]);
      ASSERT_TRUE(listed.insert({nl.first[k], nl.partner[k]}).second) << "pair listed twice";
    }
    for (std::uint32_t i = 0; i < p.size(); ++i)
      for (std::uint32_t j = i + 1; j < p.size(); ++j) {
        Vec<Dim> r = p.position[j] - p.position[i];
        double vx;
        sim.box().minimum_image(r, vx);
        if (norm(r) < p.radius[i] + p.radius[j]) {
          ++touching_total;
          ASSERT_TRUE(listed.count({i, j})) << "missed contact " << i << "-" << j << " at step " << s;
        }
      }
    ++checks;
  }
  EXPECT_GT(touching_total, checks);  // the check saw many contacts
  EXPECT_GT(sim.neighbors().builds, 5);
}

/// Every pair i < j whose minimum-image distance is below R_i + R_j + skin,
/// by row and partner: what NeighborList::build must produce, in this order.
template <int Dim>
std::vector<std::pair<std::uint32_t, std::uint32_t>> brute_force_pairs(const ParticleData<Dim>& p,
                                                                       const LeesEdwardsBox<Dim>& box, double skin) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      Vec<Dim> r = p.position[j] - p.position[i];
      double vx;
      box.minimum_image(r, vx);
      const double reach = p.final_radius[i] + p.final_radius[j] + skin;
      if (dot(r, r) < reach * reach) pairs.emplace_back(i, j);
    }
  return pairs;
}

/// Random positions (overlaps allowed: only the geometry matters here) and
/// radii uniform on [0.3, 0.7] d, in a cell of `cells` list ranges per side,
/// sheared to the Lees-Edwards offset `offset` L_x; the list must equal the
/// brute-force one. With more than one list range per cell side the
/// stencil reaches beyond the neighbouring cells' particles only at the
/// boundary, so dense random states exercise every stencil cell.
template <int Dim>
void list_equals_brute_force(std::size_t n, std::array<int, Dim> cells, double offset, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double skin = 0.2;
  ParticleData<Dim> p;
  p.resize(n);
  for (std::size_t i = 0; i < n; ++i) p.final_radius[i] = p.radius[i] = 0.3 + 0.4 * u(rng);
  const double range = NeighborList<Dim>::list_range(p, skin);
  Vec<Dim> lengths;
  for (int a = 0; a < Dim; ++a) lengths[a] = range * (cells[a] + 0.37 * u(rng));  // floor gives `cells` cells
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < Dim; ++a) p.position[i][a] = lengths[a] * u(rng);
  LeesEdwardsBox<Dim> box(lengths, 1.0);
  box.set_lees_edwards_offset(offset * lengths[0]);
  NeighborList<Dim> nl;
  nl.skin = skin;
  nl.build(p, box, 0.0);
  ASSERT_TRUE(nl.invariants_hold(n));
  const auto expected = brute_force_pairs(p, box, skin);
  ASSERT_GT(expected.size(), n);  // dense enough that every stencil cell holds partners
  std::vector<std::pair<std::uint32_t, std::uint32_t>> listed;
  for (std::size_t k = 0; k < nl.pairs(); ++k) listed.emplace_back(nl.first[k], nl.partner[k]);
  ASSERT_EQ(listed.size(), expected.size()) << "offset " << offset << ", seed " << seed;
  for (std::size_t k = 0; k < listed.size(); ++k)
    ASSERT_EQ(listed[k], expected[k]) << "pair " << k << " of " << listed.size() << ", offset " << offset;
}

TEST(NeighborList, HalfStencilEqualsBruteForce2D) {
  unsigned seed = 1;
  for (double offset : {0.0, 0.13, 0.5, 0.71, 0.999})
    for (const auto& cells : {std::array<int, 2>{3, 3}, std::array<int, 2>{7, 4}, std::array<int, 2>{5, 11}})
      list_equals_brute_force<2>(static_cast<std::size_t>(6 * cells[0] * cells[1]), cells, offset, seed++);
}

TEST(NeighborList, HalfStencilEqualsBruteForce3D) {
  unsigned seed = 100;
  for (double offset : {0.0, 0.13, 0.5, 0.71, 0.999})
    for (const auto& cells : {std::array<int, 3>{3, 3, 3}, std::array<int, 3>{5, 4, 3}, std::array<int, 3>{3, 6, 4}})
      list_equals_brute_force<3>(static_cast<std::size_t>(4 * cells[0] * cells[1] * cells[2]), cells, offset, seed++);
}

TEST(NeighborList, HalfStencilEqualsBruteForceOnSeveralThreads) {
  // Above min_parallel_particles the rows are collected by several threads
  // (where the machine has them): the same list.
  list_equals_brute_force<3>(3000, {9, 7, 8}, 0.42, 7);
  list_equals_brute_force<2>(3000, {30, 17}, 0.42, 8);
}

TEST(NeighborList, FullStencilFallbackEqualsBruteForce) {
  // Two cells along an axis: stencil cells coincide, the full stencil runs.
  list_equals_brute_force<2>(40, {2, 5}, 0.3, 11);
  list_equals_brute_force<2>(40, {5, 2}, 0.6, 12);
  list_equals_brute_force<3>(80, {2, 3, 4}, 0.3, 13);
  list_equals_brute_force<3>(80, {4, 3, 2}, 0.8, 14);
  list_equals_brute_force<3>(64, {2, 2, 2}, 0.5, 15);
}

TEST(NeighborList, NeverMissesAContactUnderShear2D) { never_misses_a_contact<2>(200, 0.8, 0.0, 0.3); }
TEST(NeighborList, NeverMissesAContactUnderShear3D) { never_misses_a_contact<3>(300, 0.6, 0.0, 0.3); }
TEST(NeighborList, NeverMissesAContactPolydisperse2D) { never_misses_a_contact<2>(200, 0.8, 0.3, 0.1); }
TEST(NeighborList, NeverMissesAContactSmallCell2D) { never_misses_a_contact<2>(30, 0.85, 0.0, 0.3); }
TEST(NeighborList, NeverMissesAContactSmallCell3D) { never_misses_a_contact<3>(40, 0.6, 0.2, 0.2); }

}  // namespace
}  // namespace partflow
