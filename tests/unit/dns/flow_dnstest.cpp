// Rungs 2-4 of the PR-DNS ladder (issue 13): exact decaying solutions of the
// Navier-Stokes equations (spatial and temporal order), the mean-flow
// controller, and a fixed sphere in still fluid.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>

#include "partflow/dns/solver.hpp"
#include "partflow/dns/statistics.hpp"

namespace partflow::dns {
namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;
using Exact = std::function<double(int c, const std::array<double, 3>& x, double t)>;

/// 2D Taylor-Green vortex, exact for the Navier-Stokes equations:
/// u = sin x cos y e^{-2 nu t}, v = -cos x sin y e^{-2 nu t} (Taylor & Green 1937).
Exact taylor_green(double nu) {
  return [nu](int c, const std::array<double, 3>& x, double t) {
    const double f = std::exp(-2.0 * nu * t);
    if (c == 0) return std::sin(x[0]) * std::cos(x[1]) * f;
    if (c == 1) return -std::cos(x[0]) * std::sin(x[1]) * f;
    return 0.0;
  };
}

/// The Taylor-Green vortex carried by a uniform stream (U0, V0): Galilean
/// invariance makes u(x - U0 t, y - V0 t) + (U0, V0) exact too. Unlike the
/// vortex at rest, its convective term is not a pure gradient, so the
/// projection cannot hide an error in N(u).
Exact translated_taylor_green(double nu, double U0, double V0) {
  return [nu, U0, V0](int c, const std::array<double, 3>& x, double t) {
    const std::array<double, 3> y{x[0] - U0 * t, x[1] - V0 * t, x[2]};
    return taylor_green(nu)(c, y, t) + (c == 0 ? U0 : (c == 1 ? V0 : 0.0));
  };
}

/// 3D Arnold-Beltrami-Childress flow (A = B = C = 1), curl u = u, so N(u) is a
/// gradient and u decays exactly as e^{-nu t} (e.g. Ethier & Steinman 1994 use Beltrami fields).
Exact abc_flow(double nu) {
  return [nu](int c, const std::array<double, 3>& x, double t) {
    const double f = std::exp(-nu * t);
    if (c == 0) return (std::sin(x[2]) + std::cos(x[1])) * f;
    if (c == 1) return (std::sin(x[0]) + std::cos(x[2])) * f;
    return (std::sin(x[1]) + std::cos(x[0])) * f;
  };
}

void set_field(const Grid& g, Velocity& u, const Exact& e, double t) {
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) u.c[c][g.index(i, j, k)] = e(c, g.position(c, i, j, k), t);
}

double max_error(const Grid& g, const Velocity& u, const Exact& e, double t) {
  double err = 0;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i)
          err = std::max(err, std::abs(u.c[c][g.index(i, j, k)] - e(c, g.position(c, i, j, k), t)));
  return err;
}

/// Runs the exact solution to t_end on an n^2 x nz grid with time step dt (0: stable_dt / 4).
double solution_error(int n, int nz, const Exact& e, double nu, double t_end, double dt = 0.0) {
  const Grid g{{n, n, nz}, two_pi / n};
  SolverSettings s;
  s.nu = nu;
  s.hold_mean = false;  // the exact solutions have zero mean and no gradient
  Solver solver(g, SphereAssembly{}, s);
  set_field(g, solver.velocity(), e, 0.0);
  const double step = dt > 0 ? dt : 0.25 * solver.stable_dt();
  for (long n = 0; solver.time() < t_end - 1e-12; ++n) {  // bounded: a step that does not advance fails
    if (n >= 10000000) throw std::runtime_error("time stepping did not reach the end in 1e7 steps");
    solver.step(std::min(step, t_end - solver.time()));
  }
  return max_error(g, solver.velocity(), e, t_end);
}

TEST(DnsTaylorGreen, SecondOrderInSpace2D) {
  const double nu = 0.1;
  const auto e = taylor_green(nu);
  const double e16 = solution_error(16, 1, e, nu, 1.0), e32 = solution_error(32, 1, e, nu, 1.0),
               e64 = solution_error(64, 1, e, nu, 1.0);
  const double p1 = std::log2(e16 / e32), p2 = std::log2(e32 / e64);
  std::printf("TGV 2D max errors 16/32/64: %.4g %.4g %.4g, orders %.3f %.3f\n", e16, e32, e64, p1, p2);
  EXPECT_NEAR(p1, 2.0, 0.15) << e16 << " " << e32;
  EXPECT_NEAR(p2, 2.0, 0.15) << e32 << " " << e64;
}

TEST(DnsTaylorGreen, SecondOrderInSpaceInAUniformStream) {
  const double nu = 0.1;
  const auto e = translated_taylor_green(nu, 1.0, 0.5);
  const double e16 = solution_error(16, 1, e, nu, 1.0), e32 = solution_error(32, 1, e, nu, 1.0),
               e64 = solution_error(64, 1, e, nu, 1.0);
  std::printf("translated TGV 2D max errors 16/32/64: %.4g %.4g %.4g, orders %.3f %.3f\n", e16, e32, e64,
              std::log2(e16 / e32), std::log2(e32 / e64));
  EXPECT_NEAR(std::log2(e16 / e32), 2.0, 0.15);
  EXPECT_NEAR(std::log2(e32 / e64), 2.0, 0.15);
  EXPECT_LT(e64, 2e-3);
}

TEST(DnsTaylorGreen, SecondOrderInSpace3DBeltrami) {
  const double nu = 0.1;
  const auto e = abc_flow(nu);
  const double e8 = solution_error(8, 8, e, nu, 0.5), e16 = solution_error(16, 16, e, nu, 0.5),
               e32 = solution_error(32, 32, e, nu, 0.5);
  std::printf("ABC 3D max errors 8/16/32: %.4g %.4g %.4g, orders %.3f %.3f\n", e8, e16, e32, std::log2(e8 / e16),
              std::log2(e16 / e32));
  EXPECT_NEAR(std::log2(e8 / e16), 2.0, 0.2) << e8 << " " << e16;
  EXPECT_NEAR(std::log2(e16 / e32), 2.0, 0.15) << e16 << " " << e32;
}

TEST(DnsTaylorGreen, TimeOrderOfRk3WithProjection) {
  // Against a run with a 16 times smaller step on the same grid: the temporal error alone.
  const double nu = 0.1;
  const auto e = taylor_green(nu);
  const Grid g{{32, 32, 1}, two_pi / 32};
  const auto run = [&](double dt) {
    SolverSettings s;
    s.nu = nu;
    s.hold_mean = false;
    s.cfl = 1.5;
    Solver solver(g, SphereAssembly{}, s);
    set_field(g, solver.velocity(), e, 0.0);
    for (long n = 0; solver.time() < 2.0 - 1e-12; ++n) {  // bounded: a step that does not advance fails
      if (n >= 10000000) throw std::runtime_error("time stepping did not reach the end in 1e7 steps");
      solver.step(std::min(dt, 2.0 - solver.time()));
    }
    return solver.velocity();
  };
  const Velocity ref = run(0.2 / 16);
  const auto diff = [&](const Velocity& u) {
    double m = 0;
    for (int c = 0; c < 2; ++c)
      for (std::size_t n = 0; n < g.cells(); ++n) m = std::max(m, std::abs(u.c[c][n] - ref.c[c][n]));
    return m;
  };
  const double d1 = diff(run(0.2)), d2 = diff(run(0.1));
  std::printf("TGV 2D time error dt = 0.2, 0.1: %.4g %.4g, order %.3f\n", d1, d2, std::log2(d1 / d2));
  EXPECT_GT(std::log2(d1 / d2), 2.5) << d1 << " " << d2;  // third order: 3.0
}

TEST(DnsController, HoldsTheMeanFlowWithoutParticles) {
  const Grid g{{12, 10, 8}, 0.1};
  SolverSettings s;
  s.nu = 0.01;
  s.target_mean = {1.0, -0.5, 0.25};
  Solver solver(g, SphereAssembly{}, s);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (auto& c : solver.velocity().c)
    for (auto& x : c) x = 0.3 + u(rng);
  for (int n = 0; n < 20; ++n) {
    solver.step(solver.stable_dt());
    const auto m = solver.volume_mean();
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(m[c], s.target_mean[c], 1e-13) << "step " << n << " component " << c;
  }
  // Once at the target, no gradient is needed (no particles, periodic box).
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(solver.mean_gradient()[c], 0.0, 1e-10);
}

TEST(DnsController, HoldsTheMeanFlowThroughASphereAndBalancesItsForce) {
  const double D = 1.0, phi = 0.125, L = box_for(1, D, phi);
  const Grid g{{12, 12, 12}, L / 12};
  SolverSettings s;
  s.nu = 1.0;
  s.convection = false;
  s.target_mean = {0.01, 0.0, 0.0};
  Solver solver(g, single_sphere(D, L), s);
  // The controlled quantity is the superficial velocity (1 - phi) <u>_f over the fluid nodes, not
  // the volume mean over all nodes: the mirror values on the solid nodes point against the flow, so
  // holding the volume mean (the controller before session 5) left the fluid flux 7% above the
  // target here (D/dx = 7.5). The projection after the forcing moves it by a small steady amount.
  for (int n = 0; n < 400; ++n) {
    solver.step(solver.stable_dt());
    if (n >= 200) EXPECT_NEAR(solver.superficial_velocity()[0] / 0.01, 1.0, 2e-3) << "step " << n;
  }
  EXPECT_LT(solver.volume_mean()[0], 0.0099);  // the band's reversed values: not the controlled mean
  // At steady state the force on the sphere balances the mean pressure gradient over the box:
  // F_total = rho g L^3 (Newton's third law for the fluid in the periodic cell).
  EXPECT_NEAR(solver.particle_forces()[0][0] / (s.rho * solver.mean_gradient()[0] * L * L * L), 1.0, 1e-6);
  EXPECT_NEAR(solver.particle_forces()[0][1], 0.0, 1e-12);
}

TEST(DnsSphere, FixedSphereInStillFluidStaysStill) {
  const double D = 1.0, L = 2.0;
  const Grid g{{16, 16, 16}, L / 16};
  SolverSettings s;
  s.nu = 0.1;
  s.convection = true;
  Solver solver(g, SphereAssembly{D, L, {{0.93, 1.07, 1.01}}}, s);
  for (int n = 0; n < 50; ++n) solver.step(solver.stable_dt());
  double m = 0;
  for (const auto& c : solver.velocity().c)
    for (double v : c) m = std::max(m, std::abs(v));
  EXPECT_LT(m, 1e-14);
  EXPECT_NEAR(solver.particle_forces()[0][0], 0.0, 1e-14);
}

TEST(DnsSphere, SpuriousFlowFromAnInitialDisturbanceDecaysToRest) {
  // A disturbance in the fluid around the fixed sphere dies out: nothing feeds energy in.
  const double D = 1.0, L = 2.0;
  const Grid g{{12, 12, 12}, L / 12};
  SolverSettings s;
  s.nu = 1.0;
  s.convection = true;
  Solver solver(g, SphereAssembly{D, L, {{1.0, 1.0, 1.0}}}, s);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& c : solver.velocity().c)
    for (auto& x : c) x = u(rng);
  const double e0 = kinetic_energy(g, solver.velocity());
  for (long n = 0; solver.time() < 1.0; ++n) {  // bounded: a step that does not advance fails
    if (n >= 10000000) throw std::runtime_error("time stepping did not reach the end in 1e7 steps");
    solver.step(solver.stable_dt());
  }
  EXPECT_LT(kinetic_energy(g, solver.velocity()) / e0, 1e-12);
}

TEST(DnsSpheres, RandomSequentialAdditionPlacesSeparatedSpheresAtTheFraction) {
  const double L = box_for(30, 1.0, 0.25);
  const SphereAssembly s = random_sequential_addition(30, 1.0, L, 7, 0.05);
  EXPECT_EQ(s.centres.size(), 30u);
  EXPECT_NEAR(s.solid_fraction(), 0.25, 1e-12);
  EXPECT_GE(smallest_gap(s), 0.05 - 1e-12);
  EXPECT_THROW(random_sequential_addition(30, 1.0, box_for(30, 1.0, 0.5), 7, 0.0), std::runtime_error);
}

TEST(DnsController, ForcesOnSeveralSpheresBalanceTheMeanGradient) {
  // Three random spheres, Stokes flow: at steady state sum_I F_I = rho g L^3.
  const double L = box_for(3, 1.0, 0.15);
  const Grid g{{14, 14, 14}, L / 14};
  SolverSettings st;
  st.convection = false;
  st.target_mean = {0.01, 0.0, 0.0};
  Solver solver(g, random_sequential_addition(3, 1.0, L, 3, 0.1), st);
  for (long n = 0; solver.time() < 0.6; ++n) {  // bounded: a step that does not advance fails
    if (n >= 10000000) throw std::runtime_error("time stepping did not reach the end in 1e7 steps");
    solver.step(solver.stable_dt());
  }
  double fx = 0.0;
  for (const auto& f : solver.particle_forces()) fx += f[0];
  EXPECT_NEAR(fx / (st.rho * solver.mean_gradient()[0] * L * L * L), 1.0, 1e-5);
}

TEST(DnsStatistics, ParallelIntegralLengthOfACosineIsLOver2Pi) {
  // u'' = A cos(2 pi x / L): R_par(r) = (A^2 / 2) cos(2 pi r / L), first zero at L/4, so
  // L_par = int_0^{L/4} cos(2 pi r / L) dr = L / (2 pi).
  const int n = 32;
  const Grid g{{n, 8, 8}, 1.0 / n};
  Solver solver(g, SphereAssembly{}, SolverSettings{});
  auto& u = solver.velocity().c[0];
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < n; ++i) u[g.index(i, j, k)] = 1.0 + 0.1 * std::cos(two_pi * i / n);
  const FlowStatistics stats(solver);
  EXPECT_NEAR(stats.parallel_integral_length(solver) / (1.0 / two_pi), 1.0, 0.01);
  const Sample s = stats.measure(solver);
  EXPECT_NEAR(s.k_f, 0.5 * 0.5 * 0.01 * std::pow(std::cos(std::numbers::pi / n), 2), 1e-12);  // centre average
  EXPECT_NEAR(s.anisotropy[0][0], 2.0 / 3.0, 1e-12);
}

}  // namespace
}  // namespace partflow::dns
