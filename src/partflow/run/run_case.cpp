#include "partflow/run/run_case.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "partflow/io/atomic_file.hpp"
#include "partflow/io/checkpoint.hpp"
#include "partflow/io/output.hpp"
#include "partflow/io/snapshot.hpp"
#include "partflow/measure/sampler.hpp"
#include "partflow/measure/spectrum.hpp"
#include "partflow/measure/summary.hpp"
#include "partflow/run/prepare.hpp"
#include "partflow/run/snapshot_frame.hpp"

namespace partflow {
namespace {

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

std::string host_name() {
  char buf[256] = {};
  return ::gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string("unknown");
}

int thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Stop on a numerical blow-up (NaN, or overlaps beyond half a diameter: dt
/// or the stiffness is wrong), after a diagnostic snapshot.
template <int Dim>
[[noreturn]] void throw_blow_up(const RunConfig& c, const RunPlan& plan, const Simulation<Dim>& sim, std::int64_t step,
                                double overlap, const std::optional<std::string>& dir) {
  std::size_t worst = 0;
  double worst_speed = -1.0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    const double v = norm(sim.particles().velocity[i]);
    if (!std::isfinite(v) || v > worst_speed) worst = i, worst_speed = std::isfinite(v) ? v : INFINITY;
    if (!std::isfinite(v)) break;
  }
  std::string where;
  if (dir) {
    const std::string diag = (std::filesystem::path(*dir) / "diagnostic").string();
    std::filesystem::create_directories(diag);
    try {
      SnapshotWriter writer(diag);
      write_snapshot(writer, sim);
      where = "; diagnostic snapshot in " + diag;
    } catch (const std::exception&) {
    }
  }
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "numerical blow-up at step %lld (strain %.4g): largest overlap %.3g of the pair diameter, fastest "
                "particle %zu at speed %.3g. Likely cause: the time step is too large for the stiffness (lower "
                "run.dt_fraction, now %g) or the contact is too soft for this shear rate (raise the stiffness)%s",
                static_cast<long long>(step), sim.time() * plan.schedule.shear_rate, overlap, worst, worst_speed,
                c.run.dt_fraction, where.c_str());
  throw std::runtime_error(buf);
}

template <int Dim>
void save_checkpoint(const std::string& path, const RunConfig& c, const Simulation<Dim>& sim,
                     const Sampler<Dim>& sampler, const std::optional<SnapshotWriter>& snapshots) {
  ByteWriter w;
  w.value(checkpoint_magic);
  w.text(c.resolved_toml);
  sim.save(w);
  sampler.save(w);
  w.value<std::uint8_t>(snapshots ? 1 : 0);
  if (snapshots) snapshots->save(w);
  write_checkpoint(path, w);
}

/// DIR/run.json: the record of a run directory, written at start-up, after
/// every checkpoint and at the end (docs/reliability.md), so that even a
/// run killed before its first checkpoint leaves a readable account: the
/// status, the resolved configuration and one entry per segment (a fresh
/// start or a --resume) with its strain range, wall time and threads.
class RunRecord {
 public:
  RunRecord(std::optional<std::string> dir, const RunConfig& c, const RunInfo& info, bool resume,
            std::int64_t start_step, double strain_per_step)
      : dir_(std::move(dir)), strain_per_step_(strain_per_step) {
    if (resume && dir_) {
      std::ifstream in(path());
      const auto old = nlohmann::json::parse(in, nullptr, false);
      if (old.is_object() && old.contains("segments") && old["segments"].is_array()) segments_ = old["segments"];
      // A segment killed after its last checkpoint: it ends where the checkpoint does
      // (the steps after it are repeated by this one).
      if (!segments_.empty()) {
        auto& last = segments_.back();
        if (last.value("ended", "") == "running") last["ended"] = "killed";
        last["end_step"] = start_step;
        last["end_strain"] = static_cast<double>(start_step) * strain_per_step;
      }
    }
    doc_["partflow_version"] = version_string();
    doc_["config_toml"] = c.resolved_toml;
    segment_ = {
        {"started", info.started},           {"host", info.host},
        {"command_line", info.command_line}, {"pid", static_cast<long long>(::getpid())},
        {"threads", info.threads},           {"resumed", resume},
        {"start_step", start_step},          {"start_strain", static_cast<double>(start_step) * strain_per_step}};
  }
  /// Rewrite run.json with this segment at `step` after `wall` seconds.
  void update(const std::string& status, std::int64_t step, double wall) {
    segment_["end_step"] = step;
    segment_["end_strain"] = static_cast<double>(step) * strain_per_step_;
    segment_["wall_time_s"] = wall;
    segment_["ended"] = status;
    if (!dir_) return;
    nlohmann::json doc = doc_;
    doc["status"] = status;
    doc["segments"] = segments();
    write_file_atomically(path(), doc.dump(2) + "\n", Durability::replace);
  }
  nlohmann::json segments() const {
    nlohmann::json all = segments_;
    all.push_back(segment_);
    return all;
  }

 private:
  std::optional<std::string> dir_;
  double strain_per_step_;
  nlohmann::json doc_, segment_, segments_ = nlohmann::json::array();
  std::string path() const { return (std::filesystem::path(*dir_) / "run.json").string(); }
};

template <int Dim>
CaseResult run_dim(const RunConfig& c, const std::optional<std::string>& dir, const ProgressCallback& progress,
                   const RunControl& control, const StartCallback& on_start) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  RunInfo info;
  info.started = utc_now();
  info.host = host_name();
  info.command_line = control.command_line;
  info.threads = thread_count();
  if (const char* policy = std::getenv("OMP_WAIT_POLICY")) info.omp_wait_policy = policy;
  PreparedRun<Dim> prepared = prepare<Dim>(c);
  const RunPlan& plan = prepared.plan;
  const RunSchedule& sched = plan.schedule;
  Simulation<Dim>& sim = prepared.simulation;
  // Sampling steps always run the scalar kernel (it fills the energies);
  // force_pass is the pass of all other steps, resolved once by the engine.
  info.force_kernel = to_string(plan.engine.force_kernel);
  info.force_pass = sim.simd_force_pass() ? "simd" : "scalar";
  info.simd_target = simd_target_name();
  const double dt = plan.engine.dt;
  CaseResult r;
  InstantSample<Dim> sample;
  Sampler<Dim> sampler(sim.box(), c.system.diameter, c.output.profile_bins, sim.particles().size(), sched.warmup_steps,
                       dt, sched.scales);
  // Snapshots (docs/outputs.md): the initial state, every snapshot_every
  // steps and the end. A resumed run continues the series the checkpoint
  // recorded (numbering, index, XDMF and dump).
  std::optional<SnapshotWriter> snapshots;
  if (control.resume) {
    // The configuration was read from the same checkpoint by the caller
    // (with a longer run length when a finished run is extended).
    ByteReader reader = read_checkpoint(checkpoint_path(*dir));
    const std::string& stored = control.checkpoint_config.empty() ? c.resolved_toml : control.checkpoint_config;
    if (reader.text() != stored) reader.fail("configuration differs");
    sim.load(reader);
    sampler.load(reader);
    if (reader.value<std::uint8_t>() != 0) snapshots.emplace(*dir, reader);
    if (!reader.at_end()) reader.fail("trailing data");
    if (sim.steps_done() > sched.total_steps)
      throw ConfigError(c.source + ": run." + (c.run.steps ? "steps" : "strain") + ": the run in " + *dir +
                        " has already done " + std::to_string(sim.steps_done()) + " steps (strain " +
                        std::to_string(static_cast<double>(sim.steps_done()) * dt * sched.shear_rate) +
                        "); to extend it give a longer run (now " + std::to_string(sched.total_steps) + " steps)");
  }
  RunRecord record(dir, c, info, control.resume, sim.steps_done(), dt * sched.shear_rate);
  if (dir) {
    // The resolved configuration and the record at start-up: a run killed
    // before its first checkpoint still says what it was (docs/reliability.md).
    write_file_atomic(*dir, "config.toml", c.resolved_toml);
    record.update("running", sim.steps_done(), wall());
  }
  if (on_start) on_start(plan);
  if (dir && sched.snapshot_every > 0 && !control.resume) {
    snapshots.emplace(*dir);
    write_snapshot(*snapshots, sim);
  }
  auto last_checkpoint = std::chrono::steady_clock::now();
  const auto checkpoint = [&](const char* status) {
    save_checkpoint(checkpoint_path(*dir), c, sim, sampler, snapshots);
    record.update(status, sim.steps_done(), wall());
  };
  try {
    for (std::int64_t s = sim.steps_done() + 1; s <= sched.total_steps; ++s) {
      const bool take = (s % sched.sample_every == 0) || s == sched.total_steps;
      sim.step(take ? &sample : nullptr);
      if (take) {
        const ContactEvents ev = sim.take_events();
        sampler.take({s, sample, ev, sim.particles(), sim.box(), sim.pair_samples(), sim.neighbors().first,
                      sim.neighbors().partner, sim.neighbors().pairs()});
        const double overlap = sim.max_relative_overlap();
        // Fluctuation energy per particle beyond 1e6 m (gammadot d)^2: no
        // shear flow of these particles produces it; the integration diverged.
        const double energy_per_particle = (sample.translational_energy + sample.rotational_energy) *
                                           sim.box().volume() / static_cast<double>(sim.particles().size());
        if (!std::isfinite(sample.kinetic_flux[0][0]) || !std::isfinite(sample.contact_flux[0][0]) || overlap > 0.5 ||
            energy_per_particle > 1e6 * sched.energy_scale)
          throw_blow_up(c, plan, sim, s, overlap, dir);
      }
      if (snapshots && (s % sched.snapshot_every == 0 || s == sched.total_steps)) write_snapshot(*snapshots, sim);
      if (progress && (s & 1023) == 0) progress(s, sched.total_steps);
      const bool stop =
          (control.interrupted && *control.interrupted) || (control.stop_at_step > 0 && s == control.stop_at_step);
      const bool by_strain = sched.checkpoint_every > 0 && s % sched.checkpoint_every == 0;
      const bool by_time = (s & 255) == 0 && sched.checkpoint_wall_seconds > 0 &&
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count() >=
                               sched.checkpoint_wall_seconds;
      if (dir && (by_strain || by_time) && !(stop && s < sched.total_steps)) {
        checkpoint("running");
        last_checkpoint = std::chrono::steady_clock::now();
      }
      if (stop && s < sched.total_steps) {
        r.complete = false;
        if (dir) checkpoint("stopped");
        break;
      }
    }
    if (dir && r.complete) checkpoint("complete");
  } catch (...) {
    try {
      record.update("failed", sim.steps_done(), wall());
    } catch (const std::exception&) {  // keep the first error (a full disk fails both)
    }
    throw;
  }
  if (progress && r.complete) progress(sched.total_steps, sched.total_steps);
  info.steps = sim.steps_done();
  info.complete = r.complete;
  info.wall_seconds = wall();
  record.update(r.complete ? "complete" : "stopped", sim.steps_done(), info.wall_seconds);
  info.segments = record.segments();
  info.particles = sim.particles().size();
  for (int a = 0; a < Dim; ++a) info.box.push_back(sim.box().length(a));
  info.neighbor_builds = static_cast<std::size_t>(sim.neighbors().builds);
  double solid = 0.0;
  for (double r : sim.particles().final_radius) solid += particle_volume<Dim>(2.0 * r);
  info.solid_fraction = solid / sim.box().volume();
  r.series = sampler.series();
  // Spectrum of tau_xy over the averaging window (Babic section 5, fig 22),
  // on the regular sampling grid (the final sample may be off it).
  std::vector<double> shear_stress;
  const auto* xy = r.series.column("stress.inertial.xy");
  for (std::size_t k = static_cast<std::size_t>(r.series.first_averaged_sample); k < r.series.samples(); ++k)
    if (r.series.step[k] % sched.sample_every == 0) shear_stress.push_back((*xy)[k]);
  const Spectrum spectrum =
      power_spectrum(shear_stress, static_cast<double>(sched.sample_every) * dt * sched.shear_rate);
  SummaryInputs inputs;
  inputs.dimension = Dim;
  if (plan.contact.model == NormalModel::linear) inputs.linear_k_star = plan.k_star;
  inputs.dt = dt;
  inputs.binary_collision_time = plan.binary_collision_time;
  inputs.shear_rate = sched.shear_rate;
  inputs.sample_strain = static_cast<double>(sched.sample_every) * dt * sched.shear_rate;
  // A run stopped before its first sample after the warm-up has nothing to
  // average: its partial summary holds the run's facts only (a complete run
  // always samples its last step).
  const bool averaged = r.series.samples() > static_cast<std::size_t>(r.series.first_averaged_sample);
  const Summary summary = averaged ? summarise<Dim>(r.series, inputs) : Summary{};
  r.summary = summary_json(c, plan, summary, info, spectrum);
  r.summary["distributions"] =
      distributions_json(sampler.distributions().tables(sim.box(), dt, plan.binary_collision_time));
  if (control.resume) r.summary["resumed"] = true;
  if (dir) write_run_outputs(*dir, c, r.summary, r.series, spectrum);
  return r;
}

}  // namespace

std::string checkpoint_path(const std::string& output_dir) {
  return (std::filesystem::path(output_dir) / "checkpoint.bin").string();
}

std::string checkpoint_config(const std::string& output_dir) {
  ByteReader reader = read_checkpoint(checkpoint_path(output_dir));
  return reader.text();
}

CaseResult run_case(const RunConfig& config, const std::optional<std::string>& output_dir,
                    const ProgressCallback& progress, const RunControl& control, const StartCallback& on_start) {
  if (control.resume && !output_dir) throw std::invalid_argument("resume needs an output directory");
  if (config.system.dimension == 2) return run_dim<2>(config, output_dir, progress, control, on_start);
  return run_dim<3>(config, output_dir, progress, control, on_start);
}

}  // namespace partflow
