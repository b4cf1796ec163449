// Time statistics of a sampled quantity: mean and a standard error that
// accounts for time correlation by block averaging (Flyvbjerg & Petersen
// 1989, J. Chem. Phys. 91, 461).
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace partflow {

struct MeanEstimate {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double stderr_ = std::numeric_limits<double>::quiet_NaN();  // NaN: too few samples to say
  std::size_t blocks = 0;       // independent blocks the error rests on
  std::size_t samples = 0;
};

/// Repeatedly pair up neighbouring samples (block size 1, 2, 4, ...). The
/// naive standard error of the block means grows with block size until the
/// blocks are longer than the correlation time, then stays flat within its
/// own uncertainty SE / sqrt(2 (nb - 1)). We take the first level from which
/// every larger level (with at least 8 blocks) agrees within that
/// uncertainty; if none plateaus, the largest estimate (a conservative
/// bound) from the coarsest level with 8 blocks.
inline MeanEstimate block_average(const std::vector<double>& x) {
  MeanEstimate out;
  out.samples = x.size();
  if (x.empty()) return out;
  double sum = 0.0;
  for (double v : x) sum += v;
  out.mean = sum / static_cast<double>(x.size());
  if (x.size() < 16) {
    out.blocks = x.size();
    if (x.size() >= 2) {
      double ss = 0.0;
      for (double v : x) ss += (v - out.mean) * (v - out.mean);
      out.stderr_ = std::sqrt(ss / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()));
    }
    return out;
  }
  std::vector<double> level(x);
  std::vector<double> se, err;
  std::vector<std::size_t> nb;
  while (level.size() >= 8) {
    const std::size_t m = level.size();
    double mean = 0.0;
    for (double v : level) mean += v;
    mean /= static_cast<double>(m);
    double ss = 0.0;
    for (double v : level) ss += (v - mean) * (v - mean);
    const double s = std::sqrt(ss / static_cast<double>(m - 1) / static_cast<double>(m));
    se.push_back(s);
    err.push_back(s / std::sqrt(2.0 * static_cast<double>(m - 1)));
    nb.push_back(m);
    std::vector<double> next(m / 2);
    for (std::size_t k = 0; k < m / 2; ++k) next[k] = 0.5 * (level[2 * k] + level[2 * k + 1]);
    level.swap(next);
  }
  std::size_t pick = se.size() - 1;
  for (std::size_t l = 0; l < se.size(); ++l) {
    bool plateau = true;
    for (std::size_t m = l + 1; m < se.size(); ++m)
      if (se[m] > se[l] + err[l] + err[m]) plateau = false;
    if (plateau) {
      pick = l;
      break;
    }
  }
  if (pick == se.size() - 1) {
    // No plateau before the coarsest level: take the largest estimate.
    for (std::size_t l = 0; l < se.size(); ++l)
      if (se[l] > se[pick]) pick = l;
  }
  out.stderr_ = se[pick];
  out.blocks = nb[pick];
  return out;
}

}  // namespace partflow
