// The energy-balance residual of Babic eq 17 and its error
// (measure/summary.hpp energy_balance_residual): on synthetic series whose
// power difference tau* - Gamma* is the sampled derivative of a bounded
// fluctuation energy plus a quadrature noise, the reported error must match
// the replica-to-replica scatter; the ratio-of-means error, which treats
// the derivative as ordinary noise, must not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "partflow/measure/summary.hpp"

namespace partflow {
namespace {

struct BalanceSeries {
  std::vector<double> shear_stress, dissipation, energy, strain;
};

/// E*: AR(1) with correlation time `energy_tau` samples around 1.0;
/// Gamma*: 2 + correlated noise; tau* = Gamma* + (E_{k+1} - E_k)/dgamma + q_k.
BalanceSeries synthetic(std::size_t n, double energy_tau, double quadrature_sd, std::mt19937_64& rng) {
  const double dgamma = 0.01, phi = (energy_tau - 1.0) / (energy_tau + 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  BalanceSeries s;
  double e = g(rng) * 0.05 / std::sqrt(1.0 - phi * phi), gam_noise = 0.0;
  std::vector<double> energy(n + 1);
  for (auto& x : energy) {
    x = 1.0 + e;
    e = phi * e + 0.05 * g(rng);
  }
  for (std::size_t k = 0; k < n; ++k) {
    gam_noise = 0.9 * gam_noise + 0.3 * g(rng);
    const double dissipation = 2.0 + gam_noise;
    s.dissipation.push_back(dissipation);
    s.shear_stress.push_back(dissipation + (energy[k + 1] - energy[k]) / dgamma + quadrature_sd * g(rng));
    s.energy.push_back(energy[k]);
    s.strain.push_back(static_cast<double>(k) * dgamma);
  }
  return s;
}

TEST(EnergyBalanceResidual, ErrorMatchesReplicaScatter) {
  for (const double quadrature_sd : {0.0, 0.5, 3.0}) {
    SCOPED_TRACE(::testing::Message() << "quadrature noise SD " << quadrature_sd);
    std::mt19937_64 rng(17);
    const int reps = 300;
    std::vector<double> residuals;
    double se = 0.0, ratio_se = 0.0;
    for (int r = 0; r < reps; ++r) {
      const auto s = synthetic(4000, 20.0, quadrature_sd, rng);
      const MeanEstimate m = energy_balance_residual(s.shear_stress, s.dissipation, s.energy, s.strain);
      residuals.push_back(m.mean);
      se += m.stderr_ / reps;
      ratio_se += ratio_of_means(s.shear_stress, s.dissipation).stderr_ / reps;
    }
    double mean = 0.0, sd = 0.0;
    for (double x : residuals) mean += x / reps;
    for (double x : residuals) sd += (x - mean) * (x - mean);
    sd = std::sqrt(sd / (reps - 1));
    // 300 replicas: the SD itself is known to about 4%; measured 0.99-1.08.
    std::printf("quadrature SD %.1f: mean SE / replica SD %.3f, ratio-of-means SE / SD %.2f\n", quadrature_sd, se / sd,
                ratio_se / sd);
    EXPECT_NEAR(se / sd, 1.0, 0.2) << "mean SE " << se << ", replica SD " << sd << ", ratio-of-means SE " << ratio_se;
    if (quadrature_sd < 1.0) {
      EXPECT_GT(ratio_se / sd, 2.0) << "the synthetic case no longer shows what the split is for";
    }
  }
}

TEST(EnergyBalanceResidual, MeanIsTheRatioOfMeansMinusOne) {
  std::mt19937_64 rng(3);
  const auto s = synthetic(2000, 10.0, 0.5, rng);
  double tau = 0.0, gam = 0.0;
  for (std::size_t k = 0; k < s.dissipation.size(); ++k) tau += s.shear_stress[k], gam += s.dissipation[k];
  EXPECT_NEAR(energy_balance_residual(s.shear_stress, s.dissipation, s.energy, s.strain).mean, tau / gam - 1.0, 1e-12);
}

}  // namespace
}  // namespace partflow
