#include "partflow/io/output.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "partflow/io/atomic_file.hpp"
#include "partflow/io/config_keys.hpp"
#include "partflow/io/hdf5.hpp"
#include "partflow/version.hpp"

namespace partflow {
namespace {

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

/// One averaged quantity (docs/outputs.md): mean, standard error, the
/// correlation time in strain, the effective number of independent
/// samples, and whether the window was too short for its own correlation time.
nlohmann::json value_json(const MeanEstimate& m, double sample_strain) {
  nlohmann::json v;
  v["mean"] = number_or_null(m.mean);
  v["stderr"] = number_or_null(m.stderr_);
  v["blocks"] = m.blocks;
  if (m.samples > 0) {
    v["correlation_time"] = number_or_null(m.correlation_time * sample_strain);
    v["effective_samples"] = number_or_null(m.n_eff);
    v["too_short"] = m.too_short;
  }
  return v;
}

void put(nlohmann::json& root, const std::string& dotted, nlohmann::json value) {
  root[nlohmann::json::json_pointer("/" + [&] {
    std::string s = dotted;
    for (auto& ch : s)
      if (ch == '.') ch = '/';
    return s;
  }())] = std::move(value);
}

/// The resolved configuration as a JSON object (toml++'s JSON formatter).
nlohmann::json toml_to_json(const std::string& toml_text) {
  std::ostringstream os;
  os << toml::json_formatter{toml::parse(toml_text)};
  return nlohmann::json::parse(os.str());
}

}  // namespace

std::string version_string() { return build_info::version; }

nlohmann::json summary_json(const RunConfig& c, const RunPlan& d, const Summary& summary, const RunInfo& info,
                            const Spectrum& spectrum) {
  nlohmann::json s;
  s["partflow_version"] = version_string();
  s["complete"] = info.complete;
  s["steps"] = info.steps;
  // Wall time and thread-seconds over every segment (a resumed run adds its
  // earlier segments'); threads: those of the last segment.
  double wall = info.segments.empty() ? info.wall_seconds : 0.0;
  double thread_seconds = info.segments.empty() ? info.wall_seconds * info.threads : 0.0;
  for (const auto& seg : info.segments) {
    wall += seg.value("wall_time_s", 0.0);
    thread_seconds += seg.value("wall_time_s", 0.0) * seg.value("threads", 1);
  }
  s["wall_time_s"] = wall;
  s["threads"] = info.threads;
  s["particles"] = info.particles;
  s["box"] = info.box;
  s["dimension"] = d.dimension;
  s["samples_averaged"] = summary.samples_averaged;
  s["neighbor_builds"] = info.neighbor_builds;
  s["build"] = {
      {"type", build_info::build_type}, {"compiler", build_info::compiler}, {"git_commit", build_info::git_commit}};
  s["provenance"] = {{"started", info.started},
                     {"host", info.host},
                     {"command_line", info.command_line},
                     {"threads", info.threads},
                     {"git_commit", build_info::git_commit},
                     {"thread_wall_time_s", thread_seconds},
                     {"omp_wait_policy", info.omp_wait_policy},
                     {"force_kernel", info.force_kernel},
                     {"force_pass", info.force_pass},
                     {"simd_target", info.simd_target},
                     {"segments", info.segments}};
  s["solid_fraction"] = info.solid_fraction;
  s["seed"] = c.run.seed;
  s["derived"] = {{"mass", d.mass},
                  {"stiffness", d.contact.stiffness},
                  {"tangential_stiffness", d.contact.tangential_stiffness},
                  {"damping_ratio", d.contact.damping_ratio},
                  {"damping_coefficient", d.damping_coefficient},
                  {"binary_collision_time", d.binary_collision_time},
                  {"dt", d.engine.dt},
                  {"dt_star", d.engine.dt * d.schedule.shear_rate},
                  {"B", d.B},
                  {"k_star", d.k_star},
                  {"total_steps", d.schedule.total_steps},
                  {"warmup_steps", d.schedule.warmup_steps},
                  {"total_strain", d.schedule.total_strain}};
  // The configuration twice: as an object for programs (sweep tables,
  // h5py/pandas users) and as the exact resolved TOML that reproduces the run.
  s["config"] = toml_to_json(c.resolved_toml);
  s["config_toml"] = c.resolved_toml;
  for (const auto& [name, m] : summary.values) put(s, name, value_json(m, summary.sample_strain));
  s["too_short"] = summary.too_short;
  s["contacts_ended"] = summary.contacts_ended;
  // Babic fig 22: dominant angular frequency of tau_xy, in units of gammadot.
  if (!spectrum.empty())
    s["spectrum"]["stress_xy"] = {
        {"dominant_frequency_periodogram", spectrum.dominant_periodogram},
        {"dominant_frequency_smoothed", spectrum.dominant_smoothed},
        {"lag_window_samples", spectrum.lag_window},
        {"frequency_resolution", spectrum.angular_frequency.size() > 1 ? spectrum.angular_frequency[1] : 0.0}};
  return s;
}

nlohmann::json distributions_json(const DistributionTables& t) {
  nlohmann::json j;
  j["contact_number"] = {{"contacts", t.contact_number},
                         {"fraction", t.contact_number_fraction},
                         {"note", "last entry counts particles with that many contacts or more"}};
  j["contact_angle"] = {{"angle_deg", t.angle_deg}, {"fraction", t.angle_fraction}};
  j["contact_duration"] = {
      {"lower_T_bc", t.duration_lower_T_bc}, {"upper_T_bc", t.duration_upper_T_bc}, {"count", t.duration_count}};
  j["velocity_profile"] = {
      {"y_over_d", t.profile_y_over_d}, {"u_x_over_gammadot_d", t.profile_u}, {"imposed", t.profile_imposed}};
  j["pair_correlation"] = {{"r_over_d", t.gr_r_over_d}, {"g", t.gr_g}};
  j["samples"] = t.samples;
  return j;
}

void write_file_atomic(const std::string& dir, const std::string& name, const std::string& text) {
  // Durable: the callers write results (summaries, the resolved config, a
  // study's case files and report) once, at the end of a step of work.
  write_file_atomically(std::filesystem::path(dir) / name, text, Durability::durable);
}

void write_timeseries_h5(const std::string& path, const TimeSeries& ts, const Spectrum& spectrum) {
  // Durable: written once, at the end of a run, next to summary.json.
  hdf5::write_file(path, Durability::durable, [&](const hdf5::Group& root) {
    const hsize_t n = ts.samples();
    const std::vector<double> steps(ts.step.begin(), ts.step.end());
    root.write_dataset("/timeseries/step", steps, {n});
    std::vector<double> cum;
    for (std::size_t c = 0; c < ts.names.size(); ++c) {
      const auto& col = ts.columns[c];
      root.write_dataset("/timeseries/" + ts.names[c], col, {n});
      // Babic eq 16: cumulative time average from the first sample.
      cum.resize(col.size());
      double sum = 0.0;
      for (std::size_t k = 0; k < col.size(); ++k) cum[k] = (sum += col[k]) / static_cast<double>(k + 1);
      root.write_dataset("/cumulative/" + ts.names[c], cum, {n});
    }
    if (!spectrum.empty()) {
      const hsize_t m = spectrum.angular_frequency.size();
      root.write_dataset("/spectrum/stress_xy/angular_frequency", spectrum.angular_frequency, {m});
      root.write_dataset("/spectrum/stress_xy/periodogram", spectrum.periodogram, {m});
      root.write_dataset("/spectrum/stress_xy/smoothed", spectrum.smoothed, {m});
    }
    root.write_attribute_int64("first_averaged_sample", ts.first_averaged_sample);
  });
}

namespace {

/// summary.json with the quantities every run reports in some model or
/// dimension added as nulls, so that summary.csv has the same columns for
/// every model (linear, hertz, power) in 2D and 3D: each tensor gets its
/// six 3D components, and the elastic-unit stress (linear only) mirrors
/// the inertial one. tests/unit/cli/restart_test.cpp compares the headers.
nlohmann::json with_every_column(nlohmann::json s) {
  static const std::vector<std::string> comps = {"xx", "yy", "zz", "xy", "xz", "yz"};
  const auto is_value = [](const nlohmann::json& j) { return j.is_object() && j.contains("mean"); };
  const nlohmann::json missing = {{"mean", nullptr}, {"stderr", nullptr}};
  std::function<void(nlohmann::json&)> complete = [&](nlohmann::json& j) {
    if (!j.is_object() || is_value(j)) return;
    const bool tensor = j.contains("xx") && j.contains("xy") && is_value(j["xx"]);
    if (tensor)
      for (const auto& c : comps)
        if (!j.contains(c)) j[c] = missing;
    for (auto& [key, child] : j.items())
      if (key != "config" && key != "derived" && key != "build" && key != "distributions") complete(child);
  };
  complete(s);
  if (s.contains("stress") && s["stress"].contains("inertial") && !s["stress"].contains("elastic")) {
    s["stress"]["elastic"] = s["stress"]["inertial"];
    for (auto& [key, v] : s["stress"]["elastic"].items()) v = missing;
  }
  return s;
}

}  // namespace

std::string summary_csv(const nlohmann::json& summary_in) {
  const nlohmann::json summary = with_every_column(summary_in);
  // One row: `complete`, every configuration key (config.<section>.<key>,
  // empty where the run did not set it), the derived record and the
  // averaged quantities with dotted names, each followed by its .stderr.
  std::ostringstream header, row;
  row.precision(10);
  bool first = true;
  const auto cell = [&](const std::string& name, const nlohmann::json& v) {
    header << (first ? "" : ",") << name;
    row << (first ? "" : ",");
    first = false;
    if (v.is_number())
      row << v.get<double>();
    else if (v.is_boolean())
      row << (v.get<bool>() ? "true" : "false");
    else if (v.is_string())
      row << '"' << v.get<std::string>() << '"';
    else if (v.is_array()) {
      row << '"';
      for (std::size_t k = 0; k < v.size(); ++k) row << (k ? " " : "") << v[k].get<double>();
      row << '"';
    }
  };
  cell("complete", summary["complete"]);
  for (const char* key : {"particles", "solid_fraction", "steps"})
    cell(key, summary.contains(key) ? summary[key] : nlohmann::json());
  const nlohmann::json& config = summary.contains("config") ? summary["config"] : nlohmann::json::object();
  for (const auto& k : config_keys::keys()) {
    const bool has = config.contains(k.section) && config[k.section].contains(k.name);
    cell("config." + k.dotted(), has ? config[k.section][k.name] : nlohmann::json());
  }
  if (summary.contains("derived"))
    for (const auto& [key, v] : summary["derived"].items()) cell("derived." + key, v);
  std::function<void(const nlohmann::json&, const std::string&)> walk = [&](const nlohmann::json& j,
                                                                            const std::string& prefix) {
    if (j.is_object() && j.contains("mean") && j.contains("stderr")) {
      cell(prefix, j["mean"]);
      cell(prefix + ".stderr", j["stderr"]);
      return;
    }
    if (j.is_object())
      for (auto it = j.begin(); it != j.end(); ++it)
        if (it.key() != "derived" && it.key() != "build" && it.key() != "config")
          walk(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key());
  };
  walk(summary, "");
  return header.str() + "\n" + row.str() + "\n";
}

void remove_run_outputs(const std::string& dir) {
  namespace fs = std::filesystem;
  // What partflow writes into a run directory (docs/outputs.md), and the
  // temporaries DIR/.NAME.tmp... of io/atomic_file.
  static const std::vector<std::string> owned = {
      "summary.json", "summary.csv",  "timeseries.h5", "config.toml",    "checkpoint.bin",    "run.json",
      "snapshots",    "snapshots.h5", "snapshots.xmf", "snapshots.dump", "configuration.png", "diagnostic"};
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    bool ours = std::find(owned.begin(), owned.end(), name) != owned.end();
    for (const auto& o : owned)
      if (name.rfind("." + o + ".tmp", 0) == 0) ours = true;
    if (ours) fs::remove_all(e.path());
  }
}

void write_run_outputs(const std::string& dir, const RunConfig& c, const nlohmann::json& summary, const TimeSeries& ts,
                       const Spectrum& spectrum) {
  write_file_atomic(dir, "config.toml", c.resolved_toml);
  write_timeseries_h5((std::filesystem::path(dir) / "timeseries.h5").string(), ts, spectrum);
  write_file_atomic(dir, "summary.csv", summary_csv(summary));
  write_file_atomic(dir, "summary.json", summary.dump(2) + "\n");  // last: its presence marks a finished run
}

}  // namespace partflow
