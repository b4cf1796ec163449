// Spectral analysis of a sampled time series (Babic et al. 1990 section 5,
// fig 22: the rolling-layer cycle of tau_xy at C = 0.9, B = 0.001): the raw
// periodogram and the smoothed estimate with a Parzen lag window (Jenkins &
// Watts 1968), both with FFTW.
#pragma once

#include <vector>

namespace partflow {

struct Spectrum {
  std::vector<double> angular_frequency;  // omega_k = 2 pi k / (n dt), k = 0 .. n/2
  std::vector<double> periodogram;        // one-sided, power per unit angular frequency
  std::vector<double> smoothed;           // Parzen lag-window estimate on the same grid
  int lag_window = 0;                     // truncation lag M of the Parzen window, in samples
  double dominant_periodogram = 0.0;      // argmax over omega > 0
  double dominant_smoothed = 0.0;
  bool empty() const { return angular_frequency.empty(); }
};

/// `x` sampled every `dt`; `lag_window` M <= 0 picks M = n / 10 (at least 16).
/// Fewer than 16 samples give an empty spectrum.
Spectrum power_spectrum(const std::vector<double>& x, double dt, int lag_window = 0);

}  // namespace partflow
