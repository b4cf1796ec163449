// Micro-benchmarks of partflow's hot paths on realistic, dense, sheared
// states (docs/performance.md):
//   BM_Contact<Dim, Law>   ContactLaw<...>::evaluate on the ContactGeometry of
//                          every touching pair of a steady sheared state
//                          (items = contacts)
//   BM_NeighborBuild<Dim>  NeighborList::build on that state (items = particles)
//   BM_Step<Dim, Law>      one full Simulation::step (items = particle-steps)
//   BM_StepKernel<Dim, Law> the same with the scalar (/0) or the SIMD (/1) force pass
// States: 3D nu = 0.6, k* = 1e4 (Campbell 2002, examples/campbell2002_nu060.toml)
// and 2D C = 0.8, B = 0.01 (Babic 1990 defaults), mu = 0.5, K_s = K_n, grown
// (3D: random-grow) and then sheared for a few strain units before any timing.
// Each state is built once per process and cached; the benchmark copies it.
#include <benchmark/benchmark.h>
#include <hwy/targets.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "partflow/contact/contact_law.hpp"
#include "partflow/io/config.hpp"
#include "partflow/run/prepare.hpp"
#include "partflow/sim/simulation.hpp"

namespace {

using namespace partflow;

enum class Model { linear, hertz };
const char* model_name(Model m) { return m == Model::linear ? "linear" : "hertz"; }

/// Configuration text of a benchmark state.
std::string config_text(int dim, Model model, int n) {
  std::string t;
  if (dim == 3) {
    t = "[system]\ndimension = 3\nparticles = " + std::to_string(n) +
        "\nsolid_fraction = 0.6\n"
        "[contact]\nmodel = \"" +
        model_name(model) +
        "\"\nk_star = 1e4\nrestitution = 0.7\nfriction = 0.5\n"
        "tangential_stiffness_ratio = 1.0\n"
        "[run]\ninitial = \"random-grow\"\ngrow_strain = 1.0\nstrain = 100.0\nwarmup_strain = 1.0\n";
  } else {
    t = "[system]\ndimension = 2\nparticles = " + std::to_string(n) +
        "\nsolid_fraction = 0.8\n"
        "[contact]\nmodel = \"" +
        model_name(model) +
        "\"\nB = 0.01\nrestitution = 0.8\nfriction = 0.5\n"
        "tangential_stiffness_ratio = 1.0\n"
        "[run]\ninitial = \"random-grow\"\ngrow_strain = 1.0\nstrain = 100.0\nwarmup_strain = 1.0\n";
  }
  return t;
}

/// Strain sheared after the growth before a state counts as steady. Kept
/// small so that the whole suite finishes in about a minute; the throughput
/// script uses longer warm-ups.
constexpr double kSteadyStrain = 1.0;

template <int Dim>
const PreparedRun<Dim>& steady_state(Model model, int n) {
  static std::map<std::pair<int, int>, std::unique_ptr<PreparedRun<Dim>>> cache;
  auto key = std::make_pair(static_cast<int>(model), n);
  auto it = cache.find(key);
  if (it != cache.end()) return *it->second;
  const RunConfig cfg = load_config(config_text(Dim, model, n), "bench", {});
  auto run = std::make_unique<PreparedRun<Dim>>(prepare<Dim>(cfg));
  const RunPlan& d = run->plan;
  const std::int64_t steps =
      d.engine.grow_steps + static_cast<std::int64_t>(kSteadyStrain / (d.schedule.shear_rate * d.engine.dt));
  for (std::int64_t s = 0; s < steps; ++s) run->simulation.step();
  return *cache.emplace(key, std::move(run)).first->second;
}

template <int Dim>
std::size_t touching(const Simulation<Dim>& sim) {
  std::size_t c = 0;
  for (const auto flag : sim.neighbors().in_contact) c += flag;
  return c;
}

/// Geometry of every touching pair, computed as Simulation::compute_forces does.
template <int Dim>
void contact_geometries(const Simulation<Dim>& sim, double stiffness, std::vector<ContactGeometry<Dim>>& geo,
                        std::vector<Vec<Dim>>& springs) {
  const auto& p = sim.particles();
  const auto& nl = sim.neighbors();
  for (std::size_t k = 0; k < nl.pairs(); ++k) {
    const std::uint32_t i = nl.first[k], j = nl.partner[k];
    Vec<Dim> r = p.position[j] - p.position[i];
    double image_vx;
    sim.box().minimum_image(r, image_vx);
    const double dist2 = dot(r, r);
    const double rsum = p.radius[i] + p.radius[j];
    if (dist2 >= rsum * rsum) continue;
    const double m_eff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
    ContactGeometry<Dim> g = contact_geometry(p, i, j, r, image_vx);
    g.damping_scale = std::sqrt(m_eff * stiffness);
    geo.push_back(g);
    springs.push_back(nl.history[k].tangential_spring);
  }
}

template <int Dim, class Law>
void BM_Contact(benchmark::State& state) {
  const Model model = std::is_same_v<Law, ContactLaw<LinearSpring>> ? Model::linear : Model::hertz;
  const PreparedRun<Dim>& steady = steady_state<Dim>(model, static_cast<int>(state.range(0)));
  std::vector<ContactGeometry<Dim>> geo;
  std::vector<Vec<Dim>> springs;
  contact_geometries(steady.simulation, steady.plan.contact.stiffness, geo, springs);
  const Law law = std::get<Law>(make_contact_law(steady.plan.contact));
  const double dt = steady.plan.engine.dt;
  const std::vector<Vec<Dim>> springs0 = springs;
  std::size_t sliding = 0;
  for (auto _ : state) {
    for (std::size_t c = 0; c < geo.size(); ++c) {
      const ContactForce<Dim> f = law.evaluate(geo[c], dt, springs[c]);
      benchmark::DoNotOptimize(f.force);
      sliding += f.sliding;
    }
    state.PauseTiming();
    springs = springs0;  // every iteration sees the same spring histories
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * geo.size()));
  state.counters["contacts"] = static_cast<double>(geo.size());
  state.counters["sliding_frac"] =
      static_cast<double>(sliding) / static_cast<double>(state.iterations() * std::max<std::size_t>(1, geo.size()));
}

template <int Dim>
void BM_NeighborBuild(benchmark::State& state) {
  const auto& sim = steady_state<Dim>(Model::linear, static_cast<int>(state.range(0))).simulation;
  ParticleData<Dim> p = sim.particles();
  NeighborList<Dim> nl = sim.neighbors();
  for (auto _ : state) {
    nl.build(p, sim.box(), sim.time());
    benchmark::DoNotOptimize(nl.partner.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * p.size()));
  state.counters["pairs"] = static_cast<double>(nl.pairs());
}

template <int Dim>
void time_steps(benchmark::State& state, Simulation<Dim>& sim) {
  const int builds0 = sim.neighbors().builds;
  for (auto _ : state) sim.step();
  const auto n = static_cast<std::int64_t>(sim.particles().size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * n);
  state.counters["contacts"] = static_cast<double>(touching(sim));
  state.counters["pairs"] = static_cast<double>(sim.neighbors().pairs());
  state.counters["steps_per_build"] =
      static_cast<double>(state.iterations()) / std::max(1, sim.neighbors().builds - builds0);
  state.counters["contact_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(touching(sim)), benchmark::Counter::kIsRate);
}

template <int Dim, Model M>
void BM_Step(benchmark::State& state) {
  const auto& base = steady_state<Dim>(M, static_cast<int>(state.range(0))).simulation;
  Simulation<Dim> sim = base;  // copy: every benchmark starts from the same steady state
  time_steps(state, sim);
  state.SetLabel(sim.simd_force_pass() ? std::string("simd ") + simd_target_name() : "scalar");
}

/// BM_Step with the force pass chosen: range(1) = 0 the scalar reference
/// (sim/pair_kernel.hpp), 1 the SIMD pass (sim/simd_force_pass.cpp) on the
/// instruction set the dispatch picks, 2 / 3 the SIMD pass restricted to
/// AVX2 / SSE4 (what older CPUs would run; skipped where not supported).
/// Same state, same process.
template <int Dim, Model M>
void BM_StepKernel(benchmark::State& state) {
  const auto& base = steady_state<Dim>(M, static_cast<int>(state.range(0))).simulation;
  Simulation<Dim> sim = base;
  const std::int64_t restrict_to[] = {0, 0, HWY_AVX2, HWY_SSE4};
  const std::int64_t target = restrict_to[state.range(1)];
  if (target != 0) {
    if ((hwy::SupportedTargets() & target) == 0) {
      state.SkipWithError("instruction set not supported here");
      return;
    }
    hwy::SetSupportedTargetsForTest(target);
  }
  sim.set_force_kernel(state.range(1) == 0 ? ForceKernel::scalar : ForceKernel::simd);
  time_steps(state, sim);
  state.SetLabel(sim.simd_force_pass() ? std::string("simd ") + simd_target_name() : "scalar");
  hwy::SetSupportedTargetsForTest(0);
}

/// The steady state with its particles renumbered in spatial order (bins of one
/// diameter, ordered by y, then z, then x), as a file start so that nothing
/// is regrown: what the step costs if the code sorted particles (LAMMPS does,
/// every 1000 steps by default). The contact histories start empty, so the
/// state is sheared for 0.05 strain before timing. Compare with BM_Step.
template <int Dim>
void BM_StepSorted(benchmark::State& state) {
  const auto& base = steady_state<Dim>(Model::linear, static_cast<int>(state.range(0))).simulation;
  RunConfig cfg = load_config(config_text(Dim, Model::linear, static_cast<int>(state.range(0))), "bench", {});
  const auto& p = base.particles();
  const std::size_t n = p.size();
  std::vector<std::uint64_t> key(n);
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t k = 0;
    const int axes[3] = {1, 2, 0};
    for (int a : axes) {
      if (a >= Dim) continue;
      k = k * 4096 + static_cast<std::uint64_t>(p.position[i][a] / cfg.system.diameter);
    }
    key[i] = k;
    order[i] = i;
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  ParticleData<Dim> q;
  q.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t i = order[s];
    q.position[s] = p.position[i];
    q.velocity[s] = p.velocity[i];
    q.angular_velocity[s] = p.angular_velocity[i];
    q.radius[s] = p.radius[i];
    q.final_radius[s] = p.final_radius[i];
    q.mass[s] = p.mass[i];
    q.inertia[s] = p.inertia[i];
  }
  cfg.run.initial = InitialState::file;  // no growth: radii stay as they are
  PreparedRun<Dim> sim_run = prepare<Dim>(cfg, std::move(q), base.box());
  Simulation<Dim>& sim = sim_run.simulation;
  const auto warm = static_cast<std::int64_t>(0.05 / (cfg.shear_rate * sim_run.plan.engine.dt));
  for (std::int64_t s = 0; s < warm; ++s) sim.step();
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(n));
  state.counters["contacts"] = static_cast<double>(touching(sim));
  state.counters["strain_timed"] = static_cast<double>(state.iterations()) * sim_run.plan.engine.dt * cfg.shear_rate;
}

// Sizes: 3D 1000 and 8000 spheres, 2D 1000 and 8000 disks.
BENCHMARK(BM_Contact<3, ContactLaw<LinearSpring>>)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Contact<3, ContactLaw<HertzSpring>>)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Contact<2, ContactLaw<LinearSpring>>)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Contact<2, ContactLaw<HertzSpring>>)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NeighborBuild<3>)->Arg(1000)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NeighborBuild<2>)->Arg(1000)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Step<3, Model::linear>)->Arg(1000)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Step<3, Model::hertz>)->Arg(1000)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Step<2, Model::linear>)->Arg(1000)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Step<2, Model::hertz>)->Arg(1000)->Arg(8000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepKernel<3, Model::linear>)
    ->Args({8000, 0})
    ->Args({8000, 1})
    ->Args({8000, 2})
    ->Args({8000, 3})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepKernel<3, Model::hertz>)->Args({8000, 0})->Args({8000, 1})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepKernel<2, Model::linear>)->Args({8000, 0})->Args({8000, 1})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepSorted<3>)->Arg(8000)->Arg(27000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Step<3, Model::linear>)
    ->Name("BM_Step<3, Model::linear>/unsorted")
    ->Arg(27000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
