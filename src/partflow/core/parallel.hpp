// Thread-parallel loops over particles or pairs. A loop runs in an OpenMP
// region only when it is long enough to pay for one: entering a region
// costs futex calls even with a single thread, which for Babic's 30 disks
// was a third of the run time.
#pragma once

#include <algorithm>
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

/// Split [0, n) into one contiguous chunk per thread (the same split as
/// OpenMP's static schedule would make) and call body(begin, end, chunk)
/// once per chunk, concurrently; chunk < max_threads(). Returns the number
/// of chunks. With one
/// thread, or n < min_parallel, it is one chunk run on the calling thread.
template <class Body>
int parallel_chunks(std::size_t n, std::size_t min_parallel, Body&& body) {
  const int threads = n < min_parallel ? 1 : max_threads();
  if (threads == 1) {
    body(std::size_t{0}, n, 0);
    return 1;
  }
  int used = threads;
#pragma omp parallel num_threads(threads)
  {
#ifdef _OPENMP
    const int t = omp_get_thread_num();
    const int count = omp_get_num_threads();
#else
    const int t = 0, count = 1;
#endif
    const std::size_t per = n / static_cast<std::size_t>(count), extra = n % static_cast<std::size_t>(count);
    const std::size_t ut = static_cast<std::size_t>(t);
    const std::size_t begin = ut * per + std::min(ut, extra);
#pragma omp master
    used = count;
    body(begin, begin + per + (ut < extra ? 1 : 0), t);
  }
  return used;
}

}  // namespace partflow
