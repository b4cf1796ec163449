// The least mirror distance (dns.numerics.mirror_distance, solver.hpp): a forced node shallower than
// l dx reads its desired velocity at l dx outside the surface, scaled by depth / (l dx), instead of at its
// pure mirror point on the surface. With l = 0 a fluid node a thousandth of dx behind a sphere grows a
// grid-scale oscillation at high cell Reynolds number until the run diverges (the Re_m = 100 runs of
// docs/validation/prdns.md, "Session 7"); with l = 1 the flow stays bounded, and the Stokes drag of a
// simple cubic array is closer to Zick & Homsy.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "dns_test_support.hpp"
#include "partflow/dns/run.hpp"
#include "partflow/dns/solver.hpp"
#include "partflow/dns/statistics.hpp"

namespace partflow::dns {
namespace {

/// One sphere (D = 1, D/dx = 10, L = 2 D) placed so that the u node (15, 10, 10) is `delta` dx outside
/// its surface, behind it, along a direction near the mean flow (as in the diverging random assembly).
struct NearNodeCase {
  Grid grid{{20, 20, 20}, 0.1};
  SphereAssembly spheres;
  explicit NearNodeCase(double delta) {
    spheres = SphereAssembly{1.0, grid.length(0), {}};
    const auto node = grid.position(0, 15, 10, 10);
    const std::array<double, 3> e{4.93, -0.28, 0.31};
    const double n = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    std::array<double, 3> c{};
    for (int a = 0; a < 3; ++a) c[a] = node[a] - (0.5 + delta * grid.h) * e[a] / n;
    spheres.centres.push_back(c);
  }
};

SolverSettings high_reynolds(double mirror_distance) {
  SolverSettings s;
  s.nu = 1.0;
  s.convection = true;
  s.target_mean = {200.0, 0.0, 0.0};  // Re = 200 at D/dx = 10: cell Reynolds number about 20
  s.mirror_distance = mirror_distance;
  return s;
}

double max_fluid_speed(const Solver& s) {
  double m = 0.0;
  for (int c = 0; c < 3; ++c)
    for (std::size_t n = 0; n < s.grid().cells(); ++n)
      if (s.fluid_mask()[c][n]) m = std::max(m, std::abs(s.velocity().c[c][n]));
  return m;
}

/// Steps until max |u| over the fluid exceeds 50 U (or is not finite); returns the step, or -1.
int step_of_divergence(Solver& s, int steps) {
  for (int n = 0; n < steps; ++n) {
    s.step(s.stable_dt());
    const double m = max_fluid_speed(s);
    if (!std::isfinite(m) || m > 50.0 * 200.0) return n;
  }
  return -1;
}

TEST(DnsMirrorDistance, ANodeHuggingTheSurfaceDivergesWithThePureMirrorAndStaysBoundedAtOneDx) {
  const NearNodeCase near(0.001);
  Solver pure(near.grid, near.spheres, high_reynolds(0.0));
  EXPECT_GE(step_of_divergence(pure, 400), 0) << "the pure mirror no longer diverges: the test lost its subject";
  Solver kept(near.grid, near.spheres, high_reynolds(1.0));
  EXPECT_EQ(step_of_divergence(kept, 800), -1);
  EXPECT_LT(max_fluid_speed(kept), 5.0 * 200.0);
  // The same sphere with its nearest node 0.3 dx off the surface is stable with the pure mirror too:
  // the instability belongs to the nearly touching node, not to the Reynolds number alone.
  const NearNodeCase far(0.3);
  Solver away(far.grid, far.spheres, high_reynolds(0.0));
  EXPECT_EQ(step_of_divergence(away, 800), -1);
}

TEST(DnsMirrorDistance, ShallowNodesReadTheLinearProfileOneDxOutside) {
  // A node at depth d < l h takes u_d = -(d / (l h)) u(x_m), x_m at R + l h on its ray: the weights sum to
  // d / (l h) and their first moment is x_m. Deeper nodes keep the pure mirror point 2R - r (sum 1).
  const NearNodeCase near(0.001);
  const Solver s(near.grid, near.spheres, high_reynolds(1.0));
  const Grid& g = s.grid();
  const double R = 0.5, h = g.h, L = g.length(0);
  int shallow = 0, deep = 0;
  for (int c = 0; c < 3; ++c)
    for (const ForcedNode& f : s.forced_nodes()[c]) {
      if (!f.mirrored) continue;
      const std::size_t n = f.node;
      const auto x = g.position(c, static_cast<int>(n % g.n[0]), static_cast<int>(n / g.n[0] % g.n[1]),
                                static_cast<int>(n / g.plane_size()));
      const auto d = s.spheres().displacement(x, 0);
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), depth = R - r;
      const double distance = std::max(depth, h);
      (depth < h ? shallow : deep) += 1;
      EXPECT_NEAR(f.weight_sum, depth / distance, 1e-12);
      std::array<double, 3> xm{};  // sum (w / w_sum) x_q, each corner the image nearest the node
      for (int q = 0; q < 8; ++q) {
        const std::size_t m = f.stencil[q];
        auto xq = g.position(c, static_cast<int>(m % g.n[0]), static_cast<int>(m / g.n[0] % g.n[1]),
                             static_cast<int>(m / g.plane_size()));
        for (int a = 0; a < 3; ++a) xq[a] -= L * std::round((xq[a] - x[a]) / L);
        for (int a = 0; a < 3; ++a) xm[a] += f.weight[q] / f.weight_sum * xq[a];
      }
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(xm[a] - x[a], d[a] / r * (depth + distance), 1e-12);
    }
  EXPECT_GT(shallow, 100);
  EXPECT_GT(deep, 50);
}

TEST(DnsMirrorDistance, HalvesTheStokesErrorOfASimpleCubicArrayAtTwentyCellsPerDiameter) {
  // Zick & Homsy phi = 0.125 (K = 4.292) at D/dx = 20: K/K_ZH - 1 = +1.31% with the pure mirror, +0.74%
  // with l = 1 (docs/validation/prdns.md, "Session 7"; with the sphere off the grid's symmetry +0.9-1.2%
  // and +0.3-0.6%).
  const DnsConfig cfg = load_dns_config(
      "[dns.particles]\nsolid_fraction = 0.125\n[dns.grid]\ncells_per_diameter = 20\n"
      "[dns.run]\nend_time = 2.0\nsteady_rate = 1e-5\n",
      "test");
  const DnsCase cs = make_case(cfg);
  const auto K = [&](double mirror_distance) {
    SolverSettings s = cs.settings;
    s.mirror_distance = mirror_distance;
    Solver solver(cs.grid, cs.spheres, s);
    const Integration run = integrate(cfg, solver, FlowStatistics(solver));
    EXPECT_TRUE(run.steady);
    return run.samples.back().drag_mean;
  };
  const double pure = K(0.0) / 4.292 - 1.0, kept = K(1.0) / 4.292 - 1.0;
  std::printf("K/K_ZH - 1: pure mirror %+.4f, mirror_distance 1 %+.4f\n", pure, kept);
  EXPECT_GT(pure, 0.005);
  EXPECT_GT(kept, 0.0);
  EXPECT_LT(kept, 0.01);
  EXPECT_LT(kept, 0.7 * pure);
}

}  // namespace
}  // namespace partflow::dns
