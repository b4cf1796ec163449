// Thread-parallel loops over particles or pairs. A loop runs in an OpenMP
// region only when it is long enough to pay for one: entering a region
// costs futex calls even with a single thread, which for Babic's 30 disks
// was a third of the run time.
#pragma once

#include <cstddef>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace partflow {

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

/// body(i, acc) for i in [0, n) with one accumulator per thread, merged in
/// thread order by merge(total, part): deterministic for a given thread
/// count (exact for integer counts).
template <class Acc, class Body, class Merge>
Acc parallel_reduce(std::size_t n, std::size_t min_parallel, Body&& body, Merge&& merge) {
  Acc total{};
  if (n < min_parallel || max_threads() == 1) {
    for (std::size_t i = 0; i < n; ++i) body(i, total);
    return total;
  }
  std::vector<Acc> parts(static_cast<std::size_t>(max_threads()));
#pragma omp parallel
  {
#ifdef _OPENMP
    Acc& mine = parts[static_cast<std::size_t>(omp_get_thread_num())];
#else
    Acc& mine = parts[0];
#endif
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) body(i, mine);
  }
  for (const Acc& part : parts) merge(total, part);
  return total;
}

}  // namespace partflow
