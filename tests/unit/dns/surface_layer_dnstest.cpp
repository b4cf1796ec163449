// The surface layer of the mirror forcing (dns.numerics.surface_layer, solver.hpp): fluid nodes a small
// fraction of dx outside a sphere are forced to the linear no-slip profile. Without it a fluid node a
// thousandth of dx behind a sphere grows a grid-scale oscillation at high cell Reynolds number until the
// run diverges (the Re_m = 100 runs of docs/validation/prdns.md, "Session 7"); with it the flow stays
// bounded, and the Stokes drag of a simple cubic array moves by less than 1% at D/dx = 10.
#include <gtest/gtest.h>

#include <cmath>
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
  std::array<double, 3> node{};
  explicit NearNodeCase(double delta) {
    spheres = SphereAssembly{1.0, grid.length(0), {}};
    node = grid.position(0, 15, 10, 10);
    const std::array<double, 3> e{4.93, -0.28, 0.31};
    const double n = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    std::array<double, 3> c{};
    for (int a = 0; a < 3; ++a) c[a] = node[a] - (0.5 + delta * grid.h) * e[a] / n;
    spheres.centres.push_back(c);
  }
};

SolverSettings high_reynolds(double layer) {
  SolverSettings s;
  s.nu = 1.0;
  s.convection = true;
  s.target_mean = {200.0, 0.0, 0.0};  // Re = 200 at D/dx = 10: cell Reynolds number about 20
  s.surface_layer = layer;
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

TEST(DnsSurfaceLayer, ANodeHuggingTheSurfaceDivergesWithoutItAndStaysBoundedWithIt) {
  const NearNodeCase near(0.001);
  Solver bare(near.grid, near.spheres, high_reynolds(0.0));
  const int diverged = step_of_divergence(bare, 400);
  EXPECT_GE(diverged, 0) << "the unforced node at 0.001 dx no longer diverges: the test lost its subject";
  Solver layered(near.grid, near.spheres, high_reynolds(0.05));
  EXPECT_EQ(step_of_divergence(layered, 800), -1);
  EXPECT_LT(max_fluid_speed(layered), 5.0 * 200.0);
  // The same sphere with its nearest node 0.3 dx off the surface is stable without the layer: the
  // instability belongs to the nearly touching node, not to the Reynolds number alone.
  const NearNodeCase far(0.3);
  Solver away(far.grid, far.spheres, high_reynolds(0.0));
  EXPECT_EQ(step_of_divergence(away, 800), -1);
}

TEST(DnsSurfaceLayer, LayerNodesAreForcedToTheLinearProfileFromTheSurface) {
  // Every layer node (a forced node in the fluid) takes u_d = delta / (delta + h) u(x_o) with x_o one h
  // further out along the radius: the stored weights sum to -delta / (delta + h), and their first moment
  // puts x_o at r + h on the node's ray.
  const NearNodeCase near(0.001);
  const Solver s(near.grid, near.spheres, high_reynolds(0.3));
  const Grid& g = s.grid();
  const double R = 0.5, h = g.h, L = g.length(0);
  int layer_nodes = 0;
  for (int c = 0; c < 3; ++c)
    for (const ForcedNode& f : s.forced_nodes()[c]) {
      if (!s.fluid_mask()[c][f.node]) continue;
      ++layer_nodes;
      const int i = static_cast<int>(f.node % g.n[0]), j = static_cast<int>(f.node / g.n[0] % g.n[1]),
                k = static_cast<int>(f.node / (g.plane_size()));
      const auto x = g.position(c, i, j, k);
      const auto d = s.spheres().displacement(x, 0);
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      ASSERT_GE(r, R);
      ASSERT_LT(r, R + 0.3 * h);
      ASSERT_TRUE(f.mirrored);
      EXPECT_NEAR(f.weight_sum, -(r - R) / (r - R + h), 1e-12);
      // x_o from the stencil: sum (w / w_sum) x_q, each corner taken as the image nearest the node.
      std::array<double, 3> xo{};
      for (int q = 0; q < 8; ++q) {
        const std::size_t m = f.stencil[q];
        auto xq = g.position(c, static_cast<int>(m % g.n[0]), static_cast<int>(m / g.n[0] % g.n[1]),
                             static_cast<int>(m / g.plane_size()));
        for (int a = 0; a < 3; ++a) xq[a] -= L * std::round((xq[a] - x[a]) / L);
        for (int a = 0; a < 3; ++a) xo[a] += f.weight[q] / f.weight_sum * xq[a];
      }
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(xo[a] - x[a], d[a] * h / r, 1e-12) << "component " << a;
    }
  EXPECT_GT(layer_nodes, 50);  // a 0.3 dx shell around a sphere of 5 dx radius, three components
}

TEST(DnsSurfaceLayer, RaisesTheStokesDragOfASimpleCubicArrayByLessThanOnePercent) {
  // Zick & Homsy phi = 0.125 (K = 4.292) at D/dx = 10, the sphere moved off the grid's symmetry so that
  // some fifty nodes lie within 0.05 dx outside it. The bare scheme is 1.8% above K_ZH here (from -0.4%
  // to +2.5% with the sphere's place on the grid). The layer raises K: +0.4% at 0.05 dx (+0.9% with
  // another offset; +0.1-0.25% at D/dx = 20), +4% at 0.3 dx (docs/validation/prdns.md, "Session 7").
  const DnsConfig cfg = load_dns_config(
      "[dns.particles]\nsolid_fraction = 0.125\n[dns.grid]\ncells_per_diameter = 10\n"
      "[dns.run]\nend_time = 2.0\nsteady_rate = 1e-5\n",
      "test");
  DnsCase cs = make_case(cfg);
  for (int a = 0; a < 3; ++a) cs.spheres.centres[0][a] += (0.137 + 0.11 * a) * cs.grid.h;
  const auto K = [&](double layer, int* layer_nodes) {
    SolverSettings s = cs.settings;
    s.surface_layer = layer;
    Solver solver(cs.grid, cs.spheres, s);
    *layer_nodes = 0;
    for (int c = 0; c < 3; ++c)
      for (const ForcedNode& f : solver.forced_nodes()[c]) *layer_nodes += solver.fluid_mask()[c][f.node];
    const Integration run = integrate(cfg, solver, FlowStatistics(solver));
    EXPECT_TRUE(run.steady);
    return run.samples.back().drag_mean;
  };
  int n0 = 0, n1 = 0, n3 = 0;
  const double bare = K(0.0, &n0), thin = K(0.05, &n1), thick = K(0.3, &n3);
  std::printf("K: bare %.5f, layer 0.05 %.5f (%d nodes), layer 0.3 %.5f (%d nodes)\n", bare, thin, n1, thick, n3);
  EXPECT_EQ(n0, 0);
  EXPECT_GT(n1, 20);
  EXPECT_NEAR(bare / 4.292 - 1.0, 0.018, 0.01);
  EXPECT_GT(thin / bare, 1.0);
  EXPECT_LT(thin / bare, 1.01);
  EXPECT_GT(thick / bare, 1.02);  // the layer acts (a layer that forced nothing would pass the first check)
}

}  // namespace
}  // namespace partflow::dns
