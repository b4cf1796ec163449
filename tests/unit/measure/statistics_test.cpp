// Time statistics: the block-averaged standard error against the exact
// value for a correlated AR(1) series, and the spectra against a known
// periodic signal.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "partflow/core/vec.hpp"
#include "partflow/measure/spectrum.hpp"
#include "partflow/measure/statistics.hpp"

namespace partflow {
namespace {

TEST(BlockAverage, MatchesExactErrorOfCorrelatedSeries) {
  // AR(1): x_t = a x_{t-1} + noise, unit innovation variance. The standard
  // error of the mean of n samples is sqrt(var (1 + a)/(1 - a) / n) with
  // var = 1/(1 - a^2). Over 40 independent series the mean ratio of
  // estimate to exact must be within 15% of 1 (the estimate itself
  // scatters by ~1/sqrt(2 * 16 blocks) = 18% per series).
  const double a = 0.95;
  const std::size_t n = 1 << 16;
  const double exact = std::sqrt(1.0 / (1.0 - a * a) * (1.0 + a) / (1.0 - a) / static_cast<double>(n));
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  double ratio = 0.0;
  for (int series = 0; series < 40; ++series) {
    std::vector<double> x(n);
    double v = 0.0;
    for (auto& xi : x) xi = v = a * v + g(rng);
    const MeanEstimate m = block_average(x);
    ratio += m.stderr_ / exact / 40.0;
    EXPECT_GE(m.blocks, 8u);
  }
  EXPECT_NEAR(ratio, 1.0, 0.15);
}

TEST(BlockAverage, UncorrelatedSeriesUsesAllSamples) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 2.0);
  std::vector<double> x(4096);
  for (auto& xi : x) xi = g(rng);
  const MeanEstimate m = block_average(x);
  EXPECT_NEAR(m.stderr_, 2.0 / 64.0, 0.2 * 2.0 / 64.0);
}

TEST(Spectrum, FindsTheFrequencyOfAPeriodicSignal) {
  // Babic fig 22's case in miniature: a cycle at omega = 16.3 in noise.
  const double dt = 0.01, omega = 16.3;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(20000);
  for (std::size_t t = 0; t < x.size(); ++t) x[t] = 3.0 + std::sin(omega * t * dt) + 0.5 * g(rng);
  const Spectrum s = power_spectrum(x, dt);
  const double resolution = s.angular_frequency[1];
  EXPECT_NEAR(s.dominant_periodogram, omega, resolution);
  // The smoothed estimate trades resolution for variance: bandwidth ~ 2 pi / (M dt).
  EXPECT_NEAR(s.dominant_smoothed, omega, 2.0 * pi / (s.lag_window * dt));
  // Parseval: the one-sided periodogram integrates to the variance (1/2 + 1/4).
  double integral = 0.0;
  for (std::size_t k = 1; k + 1 < s.periodogram.size(); ++k) integral += s.periodogram[k] * resolution;
  EXPECT_NEAR(integral, 0.75, 0.03);
  double smooth_integral = 0.0;
  for (std::size_t k = 1; k + 1 < s.smoothed.size(); ++k) smooth_integral += s.smoothed[k] * resolution;
  EXPECT_NEAR(smooth_integral, 0.75, 0.03);
}

}  // namespace
}  // namespace partflow
