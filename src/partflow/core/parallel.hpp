// Thread-parallel loops over particles or pairs. A loop runs in an OpenMP
// region only when it is long enough to pay for one: entering a region
// costs futex calls even with a single thread, which for Babic's 30 disks
// was a third of the run time.
#pragma once

#include <cstddef>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace partflow {

/// Loops shorter than these run serially (ARCHITECTURE.md: small systems).
inline constexpr std::size_t min_parallel_particles = 2048;
inline constexpr std::size_t min_parallel_pairs = 8192;

inline int max_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// body(i) for i in [0, n), static schedule.
template <class Body>
void parallel_for(std::size_t n, std::size_t min_parallel, Body&& body) {
  if (n < min_parallel || max_threads() == 1) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) body(i);
}

}  // namespace partflow
