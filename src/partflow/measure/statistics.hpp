// Time statistics of a sampled quantity: the mean and a standard error that
// accounts for time correlation, the integrated autocorrelation time and
// the effective number of independent samples, for one series and for
// smooth functions (ratios) of several means of paired series.
//
// Estimator (block_average). The variance of the mean of n correlated
// samples is var(xbar) = sigma^2 tau_int / n with the integrated
// autocorrelation time, in samples,
//     tau_int = 1 + 2 sum_{t >= 1} rho(t)
// (rho the normalised autocorrelation function; AR(1) with coefficient phi:
// tau_int = (1 + phi)/(1 - phi); uncorrelated: 1). This is twice Sokal's
// tau_int, which starts the sum at 1/2. The sum is estimated over a window
// of M lags,
//     S(M) = C(0) + 2 sum_{t=1}^{M} C(t),   C(t) = 1/(m - t) sum_i (y_i - ybar)(y_{i+t} - ybar),
// with Sokal's automatic window: M is the smallest lag with
// M >= c tau(M), here c = 5 in the convention above (c = 10 in Sokal's)
// (Madras & Sokal 1988, J. Stat. Phys. 50, 109, appendix C; Sokal 1997,
// "Monte Carlo methods in statistical mechanics", Cargese lectures,
// section 3). Subtracting the sample mean biases every C(t) low by
// var(ybar) to first order, so E S(M) = S (1 - (2M + 1)/m); the
// bias-corrected
//     SE^2 = S(M) / (m - 2M - 1)
// is unbiased to that order and reduces to the textbook s^2/m at M = 0
// (Wolff 2004, Comput. Phys. Commun. 156, 143, hep-lat/0306017, section 3
// and its UWerr code: the same first-order correction, written as a factor
// 1 + (2W + 1)/N). Short runs are
// exactly where this matters: at n_eff = 20 and M = 5 tau the plain sum is
// 25% low in variance. The window is searched up to M = (m - 1)/6. A
// series whose window is not reached by then (shorter than about 30
// tau_int), or whose n_eff < 10, is flagged too_short; its SE is then the
// largest windowed estimate and should be read as a lower bound. A series of
// a few correlation times can look nearly uncorrelated, so no rule flags
// every one: on AR(1) series the flag is set for 98% of series with a true
// n_eff of 2, 94% at 5, 82% at 10, 58% at 20 and 2% at 100
// (tests/unit/measure/statistics_test.cpp).
//
// Long series are first averaged in consecutive bins so that at most
// max_bins remain for the windowed sum and the block levels below (the
// variance of the mean is unchanged by binning; the cost is O(n + m M)).
//
// The window rule stops where the autocorrelation first looks spent. Shear
// flows have, besides the fast collisional decay, a slow small-amplitude
// tail: for the default case (N = 30, C = 0.8, B = 0.01) rho(t) ~ 0.01-0.03
// out to ~10 strain, which raises tau_int from 12 samples (the window's
// value) to ~20, and a 50-strain run's error by ~1.3x. So the reported
// error is the larger of the windowed one and the largest among the block
// levels b = 1, 2, 4, ... (bins) that leave at least 4 blocks, each level by
// overlapping batch means,
//     SE_b^2 = b / ((n - b)(n - b + 1)) sum_{j=0}^{n-b} (mean of x_j..x_{j+b-1} - xbar)^2
// on the binned series (Meketon & Schmeiser 1984, "Overlapping batch means:
// something for nothing?", Proc. Winter Simulation Conf.; 2/3 of the
// variance of the plain block means at the same b). Measured: on AR(1)
// series this is conservative by 3-14% (6% for white noise); on 80
// 50-strain windows of four 1000-strain default runs it gives 1.03 (stress
// xy), 1.07 (yy) and 1.10 (coordination number) of the window-to-window
// SD, with chi^2/dof = 1.02, 1.10, 0.94, where the previous block-plateau
// rule (Flyvbjerg & Petersen 1989, >= 8 blocks) gave 0.83, 0.84, 0.86; over
// 16 seeds of the default run (whose scatter also carries the start-up)
// 0.85 (previous 0.65).
//
// Reported: tau_int, the windowed estimate above (the correlation time);
// n_eff = s^2 / SE^2 (s^2 the sample variance), the number of independent
// samples that would give the reported error, and correlation_time =
// n / n_eff >= tau_int, the integrated autocorrelation time the reported
// error implies.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace partflow {

struct MeanEstimate {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double stderr_ = std::numeric_limits<double>::quiet_NaN();  // NaN: too few samples to say
  std::size_t blocks = 0;                                     // floor(n_eff): independent samples the error rests on
  std::size_t samples = 0;
  // Integrated autocorrelation time in samples, 1 + 2 sum_{t>=1} rho(t),
  // so that stderr_^2 = s^2 tau_int / samples (s^2 the sample variance).
  // Multiply by the sample interval for a time (or strain).
  double tau_int = std::numeric_limits<double>::quiet_NaN();
  double n_eff = std::numeric_limits<double>::quiet_NaN();  // s^2 / stderr_^2 = samples / correlation_time
  // samples / n_eff: the tau_int the reported error implies (>= tau_int;
  // larger where a block level saw correlations beyond the window).
  double correlation_time = std::numeric_limits<double>::quiet_NaN();
  std::size_t window = 0;  // lags M summed, in samples
  bool too_short = true;   // n_eff < 10, or no window M >= c tau(M) within the first sixth of the series
};

namespace statistics_detail {

inline constexpr double window_factor = 5.0;  // c of M >= c tau_int(M)
inline constexpr double min_effective_samples = 10.0;
inline constexpr std::size_t max_bins = 4096;
inline constexpr std::size_t min_blocks = 4;  // block levels considered leave at least this many blocks

/// The windowed, bias-corrected variance of the mean of y (see the header).
/// Returns SE^2 and sets the window and whether it was found.
inline double variance_of_mean(const std::vector<double>& y, double ybar, std::size_t& window, bool& found) {
  const std::size_t m = y.size();
  double c0 = 0.0;
  for (double v : y) c0 += (v - ybar) * (v - ybar);
  c0 /= static_cast<double>(m);
  window = 0;
  found = false;
  if (c0 <= 0.0) {
    found = true;
    return 0.0;
  }
  const std::size_t max_window = (m - 1) / 6;
  double sum = c0;  // S(M)
  double best = c0 / static_cast<double>(m - 1), best_tau = 1.0;
  std::size_t best_window = 0;
  for (std::size_t t = 1; t <= max_window; ++t) {
    double ct = 0.0;
    for (std::size_t i = 0; i + t < m; ++i) ct += (y[i] - ybar) * (y[i + t] - ybar);
    sum += 2.0 * ct / static_cast<double>(m - t);
    const double var = sum / static_cast<double>(m - 2 * t - 1);
    const double tau = var * static_cast<double>(m) / c0;  // in units of y's samples, corrected
    if (tau > best_tau) best = var, best_tau = tau, best_window = t;
    if (static_cast<double>(t) >= window_factor * tau) {
      window = t;
      found = true;
      // Noise can make the sum negative for strongly alternating series:
      // fall back to the uncorrelated value then.
      return var > 0.0 ? var : c0 / static_cast<double>(m - 1);
    }
  }
  window = best_window;
  return best;
}

/// The largest overlapping-batch-means variance of the mean over block
/// sizes b = 1, 2, 4, ... with n / b >= min_blocks (header comment).
inline double largest_block_variance(const std::vector<double>& x, double xbar) {
  const std::size_t n = x.size();
  double best = 0.0;
  for (std::size_t b = 1; n / b >= min_blocks; b *= 2) {
    double window_sum = 0.0;
    for (std::size_t i = 0; i < b; ++i) window_sum += x[i];
    double ss = 0.0;
    for (std::size_t j = 0;; ++j) {
      const double d = window_sum / static_cast<double>(b) - xbar;
      ss += d * d;
      if (j + b >= n) break;
      window_sum += x[j + b] - x[j];
    }
    const double var = static_cast<double>(b) * ss / (static_cast<double>(n - b) * static_cast<double>(n - b + 1));
    best = std::max(best, var);
  }
  return best;
}

}  // namespace statistics_detail

/// Mean, standard error, tau_int and n_eff of a time series (the windowed
/// autocorrelation estimator with the block-level bound of the header
/// comment). The name is kept from
/// the block-averaging estimator it replaces. `block_bound = false` leaves
/// the bound out, for series known to have no slow tail and to be
/// anticorrelated (the bound's b = 1 level floors tau_int at about 1).
inline MeanEstimate block_average(const std::vector<double>& x, bool block_bound = true) {
  using namespace statistics_detail;
  MeanEstimate out;
  const std::size_t n = x.size();
  out.samples = n;
  if (n == 0) return out;
  double sum = 0.0;
  for (double v : x) sum += v;
  out.mean = sum / static_cast<double>(n);
  if (n < 2 || !std::isfinite(out.mean)) return out;
  double ss = 0.0;
  for (double v : x) ss += (v - out.mean) * (v - out.mean);
  const double s2 = ss / static_cast<double>(n - 1);
  // Bin to at most max_bins; the remainder (< one bin) is left out of the error.
  const std::size_t bin = (n + max_bins - 1) / max_bins;
  const std::size_t m = n / bin;
  std::vector<double> y(m);
  for (std::size_t k = 0; k < m; ++k) {
    double b = 0.0;
    for (std::size_t i = 0; i < bin; ++i) b += x[k * bin + i];
    y[k] = b / static_cast<double>(bin);
  }
  double ybar = 0.0;
  for (double v : y) ybar += v;
  ybar /= static_cast<double>(m);
  std::size_t window = 0;
  bool found = false;
  const double windowed = variance_of_mean(y, ybar, window, found);
  const double var = block_bound ? std::max(windowed, largest_block_variance(y, ybar)) : windowed;
  out.stderr_ = std::sqrt(var);
  out.window = window * bin;
  if (s2 > 0.0) {
    out.tau_int = static_cast<double>(n) * windowed / s2;
    out.n_eff = var > 0.0 ? s2 / var : static_cast<double>(n);
  } else {
    out.tau_int = 1.0;
    out.n_eff = static_cast<double>(n);
  }
  out.correlation_time = static_cast<double>(n) / out.n_eff;
  // A series holding NaN (a damaged checkpoint; fuzz/checkpoint_fuzzer) has no sample count: 0, not a cast of NaN.
  out.blocks =
      std::isfinite(out.n_eff) ? static_cast<std::size_t>(std::floor(std::min(out.n_eff, static_cast<double>(n)))) : 0;
  out.too_short = !found || out.n_eff < min_effective_samples;
  return out;
}

/// A smooth function f of the means of several paired series (sampled at
/// the same instants), with its error by the delta method applied to the
/// series themselves: the linearised series z_t = sum_a (df/dmu_a)
/// (x_a,t - mu_a) carries the cross-correlations of the series at every lag,
/// and its mean's error from block_average is the error of f (Wolff 2004,
/// section 2, eqs 16-20, "projected fluctuations"). The gradient is by
/// central differences. f takes the vector of means. The mean reported is
/// f(means), not the mean of f applied sample by sample (which is biased
/// and undefined where a denominator vanishes).
template <class F>
MeanEstimate function_of_means(const std::vector<const std::vector<double>*>& series, F&& f) {
  MeanEstimate out;
  if (series.empty()) return out;
  const std::size_t n = series[0]->size();
  for (const auto* s : series)
    if (s->size() != n) return out;  // not paired: nothing to say
  out.samples = n;
  if (n == 0) return out;
  const std::size_t k = series.size();
  std::vector<double> mu(k), sd(k);
  for (std::size_t a = 0; a < k; ++a) {
    double s = 0.0;
    for (double v : *series[a]) s += v;
    mu[a] = s / static_cast<double>(n);
    double q = 0.0;
    for (double v : *series[a]) q += (v - mu[a]) * (v - mu[a]);
    sd[a] = n > 1 ? std::sqrt(q / static_cast<double>(n - 1)) : 0.0;
  }
  out.mean = f(mu);
  if (n < 2 || !std::isfinite(out.mean)) return out;
  std::vector<double> grad(k, 0.0), probe = mu;
  for (std::size_t a = 0; a < k; ++a) {
    const double h = 1e-5 * std::max(std::abs(mu[a]), sd[a]);
    if (!(h > 0.0)) continue;  // a constant zero series contributes nothing
    probe[a] = mu[a] + h;
    const double up = f(probe);
    probe[a] = mu[a] - h;
    const double down = f(probe);
    probe[a] = mu[a];
    grad[a] = (up - down) / (2.0 * h);
  }
  std::vector<double> z(n, 0.0);
  for (std::size_t a = 0; a < k; ++a)
    for (std::size_t t = 0; t < n; ++t) z[t] += grad[a] * ((*series[a])[t] - mu[a]);
  MeanEstimate lin = block_average(z);
  lin.mean = out.mean;
  return lin;
}

/// mean(num) / mean(den) from paired series, with the delta-method error
/// including their covariance at every lag (function_of_means). Preferred
/// over the series of per-sample ratios num_t/den_t, whose mean is a
/// different (biased) quantity and which is undefined where den_t = 0 (e.g.
/// samples without contacts), and over independent-error propagation,
/// which ignores the (usually positive) correlation of num and den.
/// Measured on 20 seeds of the default case (30 strain warm-up): stress
/// ratio tau_xy/tau_yy 0.75-1.2 of the seed scatter (1.04 over 80 windows
/// of long runs; the independent-error formula 2-3x), slip fraction
/// 1.15-1.36 (independent: 3.9x). One limit: when the linearised series is
/// the time derivative of a bounded quantity, as tau_xy - Gamma = dE/dt is
/// for the energy balance (Babic eq 17), the true error falls like 1/n
/// (the boundary term |Delta E| / (T Gamma)), which no lag window resolves:
/// through this function the energy balance's error came out 8-10x the seed
/// scatter, so energy_balance_residual (measure/summary.hpp) splits off the
/// boundary term instead.
inline MeanEstimate ratio_of_means(const std::vector<double>& num, const std::vector<double>& den) {
  return function_of_means({&num, &den}, [](const std::vector<double>& m) { return m[0] / m[1]; });
}

}  // namespace partflow
