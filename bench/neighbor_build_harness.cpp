// NeighborList::build alone on random states, header-only (no engine, no
// library), so that two source trees can be compared without building
// either: bench/neighbor_build_ab.sh compiles it against each and
// alternates them (docs/performance.md, "Half-stencil neighbour build").
// Prints CPU time per build (median over repetitions) and the pair count.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <vector>

#include "partflow/neighbor/neighbor_list.hpp"

using namespace partflow;

double cpu_now() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

template <int Dim>
void bench(std::size_t n, double fraction, bool sorted, int builds, int reps) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ParticleData<Dim> p;
  p.resize(n);
  const double d = 1.0;
  for (std::size_t i = 0; i < n; ++i) p.final_radius[i] = p.radius[i] = 0.5 * d;
  const double vol1 = Dim == 3 ? M_PI / 6.0 : M_PI / 4.0;
  const double side = std::pow(n * vol1 / fraction, 1.0 / Dim);
  Vec<Dim> lengths;
  for (int a = 0; a < Dim; ++a) lengths[a] = side;
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < Dim; ++a) p.position[i][a] = side * u(rng);
  LeesEdwardsBox<Dim> box(lengths, 1.0);
  box.set_lees_edwards_offset(0.3 * side);
  NeighborList<Dim> nl;
  nl.skin = 0.2 * d;
  if (sorted) p.permute(nl.spatial_order(p, box));  // as Simulation does for N >= 4096
  nl.build(p, box, 0.0);
  std::vector<double> per_build;
  for (int r = 0; r < reps; ++r) {
    const double t0 = cpu_now();
    for (int b = 0; b < builds; ++b) nl.build(p, box, 0.0);
    per_build.push_back((cpu_now() - t0) / builds);
  }
  std::sort(per_build.begin(), per_build.end());
  std::printf("%dD N=%zu %s: %.1f us per build (median of %d x %d; min %.1f, max %.1f), pairs %zu\n", Dim, n,
              sorted ? "sorted" : "unsorted", 1e6 * per_build[reps / 2], reps, builds, 1e6 * per_build.front(),
              1e6 * per_build.back(), nl.pairs());
}

int main() {
  bench<3>(8000, 0.6, true, 20, 7);
  bench<3>(1000, 0.6, false, 100, 7);
  bench<2>(8000, 0.8, true, 40, 7);
  bench<2>(1000, 0.8, false, 200, 7);
}
