// Machine probes for the roofline in docs/performance.md:
//  * STREAM-like copy / triad bandwidth (arrays far larger than the caches),
//    one thread and all OpenMP threads;
//  * peak double-precision flop rate of FMA chains: scalar (what partflow's
//    scalar contact loop can at best use) and SIMD (GCC vector extensions,
//    compiled with -march=native, so AVX-512 where the CPU has it).
// Usage: partflow_stream [MiB per array, default 256]
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

template <class F>
double best_of(int reps, F&& f) {
  double best = 1e30;
  for (int r = 0; r < reps; ++r) {
    const double t0 = now();
    f();
    best = std::min(best, now() - t0);
  }
  return best;
}

void bandwidth(std::size_t n, int threads) {
  std::vector<double> a(n), b(n), c(n);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::size_t i = 0; i < n; ++i) a[i] = 1.0, b[i] = 2.0, c[i] = 0.0;  // first touch by the same threads
  const double s = 3.0;
  const double t_copy = best_of(5, [&] {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::size_t i = 0; i < n; ++i) c[i] = a[i];
  });
  const double t_triad = best_of(5, [&] {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
  });
  // STREAM counts 2 (copy) and 3 (triad) arrays moved; write-allocate traffic is not counted.
  std::printf("threads %d: copy %.1f GB/s   triad %.1f GB/s   (%.0f MiB per array; check %g)\n", threads,
              2.0 * 8.0 * n / t_copy / 1e9, 3.0 * 8.0 * n / t_triad / 1e9, 8.0 * n / 1048576.0, a[n / 2]);
}

typedef double v8 __attribute__((vector_size(64)));

double scalar_fma_peak(int threads) {
  const long iters = 200'000'000;
  double total = 0.0;
  const double t = best_of(3, [&] {
    double sum = 0.0;
#pragma omp parallel num_threads(threads) reduction(+ : sum)
    {
      double x[12];
      for (int k = 0; k < 12; ++k) x[k] = 1.0 + 1e-9 * k;
      const double m = 0.999999999, ad = 1e-12;
      for (long i = 0; i < iters / 12; ++i)
        for (int k = 0; k < 12; ++k) x[k] = __builtin_fma(x[k], m, ad);
      for (int k = 0; k < 12; ++k) sum += x[k];
    }
    total = sum;
  });
  if (total == 42.0) std::puts("");
  return 2.0 * (iters / 12 * 12) * threads / t / 1e9;
}

double simd_fma_peak(int threads) {
  const long iters = 50'000'000;
  double total = 0.0;
  const double t = best_of(3, [&] {
    double sum = 0.0;
#pragma omp parallel num_threads(threads) reduction(+ : sum)
    {
      v8 x[12];
      for (int k = 0; k < 12; ++k)
        for (int l = 0; l < 8; ++l) x[k][l] = 1.0 + 1e-9 * (k * 8 + l);
      const v8 m = {0.999999999, 0.999999999, 0.999999999, 0.999999999,
                    0.999999999, 0.999999999, 0.999999999, 0.999999999};
      const v8 ad = {1e-12, 1e-12, 1e-12, 1e-12, 1e-12, 1e-12, 1e-12, 1e-12};
      for (long i = 0; i < iters / 12; ++i)
        for (int k = 0; k < 12; ++k) x[k] = x[k] * m + ad;  // contracted to FMA (-ffp-contract=fast is GCC's default)
      for (int k = 0; k < 12; ++k)
        for (int l = 0; l < 8; ++l) sum += x[k][l];
    }
    total = sum;
  });
  if (total == 42.0) std::puts("");
  return 2.0 * 8.0 * (iters / 12 * 12) * threads / t / 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  const double mib = argc > 1 ? std::atof(argv[1]) : 256.0;
  const std::size_t n = static_cast<std::size_t>(mib * 1048576.0 / 8.0);
  const int maxt = omp_get_max_threads();
  bandwidth(n, 1);
  if (maxt > 1) bandwidth(n, maxt);
  std::printf("peak FMA, scalar double: 1 thread %.2f GFlop/s, %d threads %.2f GFlop/s\n", scalar_fma_peak(1), maxt,
              scalar_fma_peak(maxt));
  std::printf("peak FMA, 8-wide double vectors: 1 thread %.2f GFlop/s, %d threads %.2f GFlop/s\n", simd_fma_peak(1),
              maxt, simd_fma_peak(maxt));
  return 0;
}
