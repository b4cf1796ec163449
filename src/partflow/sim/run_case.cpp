#include "partflow/sim/run_case.hpp"

#include <chrono>
#include <sstream>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "partflow/io/output.hpp"
#include "partflow/io/snapshot.hpp"
#include "partflow/measure/distributions.hpp"
#include "partflow/measure/spectrum.hpp"
#include "partflow/sim/simulation.hpp"

namespace partflow {
namespace {

int thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

template <int Dim>
CaseResult run_dim(const RunConfig& c, const std::optional<std::string>& dir, const ProgressCallback& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  Simulation<Dim> sim(c);
  const auto& d = sim.derived();
  const Scales sc = scales_of(c);
  CaseResult r;
  InstantSample<Dim> sample;
  std::int64_t last_sample_step = 0;
  // Snapshots (docs/outputs.md): the initial state, every snapshot_every steps and the end.
  std::optional<SnapshotWriter> snapshots;
  if (dir && d.snapshot_every > 0) {
    snapshots.emplace(*dir);
    snapshots->write(sim);
  }
  Distributions<Dim> distributions(sim.box(), c.system.diameter, c.output.profile_bins, sim.particles().size());
  for (std::int64_t s = 1; s <= d.total_steps; ++s) {
    const bool take = (s % d.sample_every == 0) || s == d.total_steps;
    sim.step(take ? &sample : nullptr);
    if (take) {
      const ContactEvents ev = sim.take_events();
      const double band =
          Distributions<Dim>::shear_band_indicator(sim.particles(), sim.box(), distributions.profile_bins());
      append_sample(r.series, s, sample, ev, static_cast<double>(s - last_sample_step) * d.dt, sim.particles().size(),
                    band, sc);
      if (s <= d.warmup_steps) r.series.first_averaged_sample = static_cast<std::int64_t>(r.series.samples());
      else
        distributions.add(sim.particles(), sim.box(), sim.pair_samples(), sim.neighbors().first,
                          sim.neighbors().partner, sim.neighbors().pairs(), ev);
      last_sample_step = s;
    }
    if (snapshots && (s % d.snapshot_every == 0 || s == d.total_steps)) snapshots->write(sim);
    if (progress && (s & 1023) == 0) progress(s, d.total_steps);
  }
  if (progress) progress(d.total_steps, d.total_steps);
  RunInfo info;
  info.steps = d.total_steps;
  info.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  info.threads = thread_count();
  info.particles = sim.particles().size();
  for (int a = 0; a < Dim; ++a) info.box.push_back(sim.box().length(a));
  info.neighbor_builds = static_cast<std::size_t>(sim.neighbors().builds);
  // Spectrum of tau_xy over the averaging window (Babic section 5, fig 22),
  // on the regular sampling grid (the final sample may be off it).
  std::vector<double> shear_stress;
  const auto* xy = r.series.column("stress.inertial.xy");
  for (std::size_t k = static_cast<std::size_t>(r.series.first_averaged_sample); k < r.series.samples(); ++k)
    if (r.series.step[k] % d.sample_every == 0) shear_stress.push_back((*xy)[k]);
  const Spectrum spectrum = power_spectrum(shear_stress, static_cast<double>(d.sample_every) * d.dt * c.shear_rate);
  r.summary = make_summary(c, d, r.series, info, spectrum);
  r.summary["distributions"] = distributions.to_json(sim.box(), d.dt, d.binary_collision_time);
  if (dir) write_run_outputs(*dir, c, r.summary, r.series, spectrum);
  return r;
}

}  // namespace

CaseResult run_case(const RunConfig& config, const std::optional<std::string>& output_dir,
                    const ProgressCallback& progress) {
  if (config.system.dimension == 2) return run_dim<2>(config, output_dir, progress);
  return run_dim<3>(config, output_dir, progress);
}

std::string describe_derived(const RunConfig& c) {
  // Derived values of the mean particle; the run recomputes them with the
  // actual lightest particle, which only matters when polydisperse.
  const DerivedParameters d = derive_parameters(c, c.system.density * (c.system.dimension == 2
                                                                             ? particle_volume<2>(c.system.diameter)
                                                                             : particle_volume<3>(c.system.diameter)));
  std::ostringstream os;
  os.precision(4);
  os << "contact " << to_string(c.contact.model) << ": k = " << d.stiffness << ", K_s = " << d.tangential_stiffness
     << ", zeta_n = " << d.damping_ratio << " (e = " << c.contact.restitution << "), C_n = " << d.damping_coefficient
     << ", mu = " << c.contact.friction << " (limit " << to_string(c.contact.friction_limit) << ")\n"
     << "B = " << d.B << ", k_star = " << d.k_star << ", T_bc = " << d.binary_collision_time << ", dt = " << d.dt
     << " (gammadot dt = " << d.dt * c.shear_rate << ")\n"
     << "steps = " << d.total_steps << " (strain " << d.total_strain << "), warm-up " << d.warmup_steps
     << " steps, sample every " << d.sample_every << " steps\n";
  return os.str();
}

}  // namespace partflow
