// Rung 6 of the PR-DNS ladder (issue 13), validation tier (label validation, about 15 s of one
// core): one sphere in a periodic box at Re = 10 against Schiller & Naumann (1933),
// F = 1 + 0.15 Re^0.687 = 1.729, with the periodic images removed by a box-size extrapolation.
// The mean flow is along (1, 0.8, 0.6): along a lattice axis the sphere would sit in the wake of
// its upstream image one box length ahead, which lowers F by 20% at L = 4 D (docs/validation/prdns.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "dns_test_support.hpp"
#include "partflow/dns/run.hpp"

namespace partflow::dns {
namespace {

double single_sphere_drag(double box_over_D, const char* direction) {
  const double phi = std::numbers::pi / 6.0 / std::pow(box_over_D, 3);
  const std::string toml = "[dns.particles]\nsolid_fraction = " + std::to_string(phi) +
                           "\n[dns.fluid]\nre_m = 10\nconvection = true\ndirection = " + direction +
                           "\n[dns.grid]\ncells_per_diameter = 8\n[dns.run]\nend_time = 3.0\nsteady_rate = 1e-3\n";
  const Integration run = run_case(toml, "single sphere").run;
  EXPECT_TRUE(run.steady) << "L = " << box_over_D << " D";
  std::printf("single sphere, Re = 10, L = %g D, direction %s: F = %.4f\n", box_over_D, direction,
              run.samples.back().drag_mean);
  return run.samples.back().drag_mean;
}

TEST(DnsValidation, SingleSphereAgainstSchillerNaumann) {
  const char* tilted = "[1.0, 0.8, 0.6]";
  const double F3 = single_sphere_drag(3.0, tilted), F4 = single_sphere_drag(4.0, tilted);
  // The images raise F (blockage): +42% at L = 3 D, +24% at 4 D over Schiller & Naumann.
  EXPECT_GT(F3, F4);
  EXPECT_GT(F4, 1.15 * schiller_naumann(10.0));
  // Box-size study (L = 3, 4, 6, 8 D in docs/validation/prdns.md): F - F_inf falls as L^-2 here
  // (faster than Stokes flow's L^-1: inertia screens the images beyond the Oseen length D/Re).
  const double q = std::pow(4.0 / 3.0, 2.0);
  const double extrapolated = (q * F4 - F3) / (q - 1.0);
  std::printf("extrapolated (L^-2): F = %.4f, Schiller-Naumann %.4f\n", extrapolated, schiller_naumann(10.0));
  EXPECT_NEAR(extrapolated / schiller_naumann(10.0), 1.0, 0.05);
}

}  // namespace
}  // namespace partflow::dns
