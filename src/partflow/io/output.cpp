#include "partflow/io/output.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <hdf5.h>

#include "partflow/version.hpp"

namespace partflow {
namespace {

nlohmann::json value_json(double mean, double stderr_, std::size_t blocks) {
  nlohmann::json v;
  v["mean"] = std::isfinite(mean) ? nlohmann::json(mean) : nlohmann::json(nullptr);
  v["stderr"] = std::isfinite(stderr_) ? nlohmann::json(stderr_) : nlohmann::json(nullptr);
  v["blocks"] = blocks;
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

/// Ratio a/b of two means with first-order error propagation (treating the
/// two errors as independent, which overstates the error when they are
/// positively correlated, as tau_xy and tau_yy are).
std::pair<double, double> ratio(const MeanEstimate& a, const MeanEstimate& b) {
  const double r = a.mean / b.mean;
  const double e = std::abs(r) * std::sqrt(std::pow(a.stderr_ / a.mean, 2) + std::pow(b.stderr_ / b.mean, 2));
  return {r, e};
}

}  // namespace

std::string version_string() { return build_info::version; }

nlohmann::json make_summary(const RunConfig& c, const DerivedParameters& d, const TimeSeries& ts, const RunInfo& info,
                            const Spectrum& spectrum) {
  nlohmann::json s;
  s["partflow_version"] = version_string();
  s["complete"] = info.complete;
  s["steps"] = info.steps;
  s["wall_time_s"] = info.wall_seconds;
  s["threads"] = info.threads;
  s["particles"] = info.particles;
  s["box"] = info.box;
  s["dimension"] = c.system.dimension;
  s["samples_averaged"] = ts.samples() - static_cast<std::size_t>(ts.first_averaged_sample);
  s["neighbor_builds"] = info.neighbor_builds;
  s["build"] = {{"type", build_info::build_type}, {"compiler", build_info::compiler}};
  s["seed"] = c.run.seed;
  s["derived"] = {{"mass", d.mass},
                  {"stiffness", d.stiffness},
                  {"tangential_stiffness", d.tangential_stiffness},
                  {"damping_ratio", d.damping_ratio},
                  {"damping_coefficient", d.damping_coefficient},
                  {"binary_collision_time", d.binary_collision_time},
                  {"dt", d.dt},
                  {"dt_star", d.dt * c.shear_rate},
                  {"B", d.B},
                  {"k_star", d.k_star},
                  {"total_steps", d.total_steps},
                  {"warmup_steps", d.warmup_steps},
                  {"total_strain", d.total_strain}};
  s["config"] = c.resolved_toml;

  const auto avg = average(ts);
  auto is_ratio = [](const std::string& n) {
    return n == "slip_fraction" || n == "order_parameter" || n.rfind("fabric.", 0) == 0;
  };
  for (const auto& name : ts.names) {
    if (name == "time" || name == "strain" || name == "contacts_ended" || name == "contact_duration_steps" ||
        name == "contacts" || name.rfind("contacts_", 0) == 0 || name.rfind("fabric_sum.", 0) == 0 || is_ratio(name))
      continue;
    const auto& m = avg.at(name);
    put(s, name, value_json(m.mean, m.stderr_, m.blocks));
  }
  // Per-contact averages as ratios of time-averaged sums (time_series.hpp).
  const auto& contacts = avg.at("contacts");
  auto per_contact = [&](const std::string& key, const std::string& numerator) {
    const auto [r, e] = ratio(avg.at(numerator), contacts);
    put(s, key, value_json(r, e, std::min(avg.at(numerator).blocks, contacts.blocks)));
  };
  per_contact("slip_fraction", "contacts_sliding");
  per_contact("order_parameter", "contacts_solidlike");
  for (const auto& name : ts.names)
    if (name.rfind("fabric_sum.", 0) == 0) per_contact("fabric." + name.substr(11), name);
  // Elastic scaling tau d / k (3D) or tau / k (2D) = tau* / k_star
  // (Campbell eqs 4.2-4.3), where the contact has a linear stiffness.
  if (c.contact.model == NormalModel::linear) {
    for (const auto& name : ts.names) {
      if (name.rfind("stress.inertial.", 0) != 0) continue;
      const auto& m = avg.at(name);
      put(s, "stress.elastic." + name.substr(16), value_json(m.mean / d.k_star, m.stderr_ / d.k_star, m.blocks));
    }
  }
  // Streaming (kinetic) share of each stress component (seed 000: < 3% in
  // the intermediate and dense regimes).
  for (const auto& name : ts.names) {
    if (name.rfind("stress_kinetic.inertial.", 0) != 0) continue;
    const std::string comp = name.substr(24);
    const auto [fr, fre] = ratio(avg.at(name), avg.at("stress.inertial." + comp));
    put(s, "streaming_fraction." + comp, value_json(fr, fre, avg.at(name).blocks));
  }
  const auto& xy = avg.at("stress.inertial.xy");
  const auto& yy = avg.at("stress.inertial.yy");
  const auto [sr, sre] = ratio(xy, yy);
  put(s, "stress_ratio", value_json(sr, sre, std::min(xy.blocks, yy.blocks)));
  // Babic eq 17: in steady state tau_xy gammadot = Gamma; in the scaled
  // variables tau_xy* = Gamma*.
  const auto& diss = avg.at("dissipation.total");
  const auto [eb, ebe] = ratio(xy, diss);
  put(s, "energy_balance_residual", value_json(eb - 1.0, ebe, std::min(xy.blocks, diss.blocks)));
  // Contact durations over the averaging window (Campbell section 4).
  double ended = 0.0, dur = 0.0;
  const auto* ce = ts.column("contacts_ended");
  const auto* cd = ts.column("contact_duration_steps");
  for (std::size_t k = static_cast<std::size_t>(ts.first_averaged_sample); k < ts.samples(); ++k) {
    ended += (*ce)[k];
    dur += (*cd)[k];
  }
  const double tc_ratio = ended > 0 ? dur / ended * d.dt / d.binary_collision_time : NAN;
  put(s, "contact_time_ratio", value_json(tc_ratio, NAN, 0));
  s["contacts_ended"] = ended;
  // c / (f t_c) with t_c of Babic eq 8: = 1 for purely binary collisions.
  const auto& cn = avg.at("coordination_number");
  const auto& f = avg.at("collision_frequency");
  const auto [cf, cfe] = ratio(cn, f);
  const double tc_star = d.binary_collision_time * c.shear_rate;
  put(s, "c_over_f_tc", value_json(cf / tc_star, cfe / tc_star, std::min(cn.blocks, f.blocks)));
  // Babic fig 22: dominant angular frequency of tau_xy, in units of gammadot.
  if (!spectrum.empty())
    s["spectrum"]["stress_xy"] = {{"dominant_frequency_periodogram", spectrum.dominant_periodogram},
                                  {"dominant_frequency_smoothed", spectrum.dominant_smoothed},
                                  {"lag_window_samples", spectrum.lag_window},
                                  {"frequency_resolution", spectrum.angular_frequency.size() > 1
                                                               ? spectrum.angular_frequency[1]
                                                               : 0.0}};
  return s;
}

void write_file_atomic(const std::string& dir, const std::string& name, const std::string& text) {
  const std::filesystem::path final_path = std::filesystem::path(dir) / name;
  const std::filesystem::path tmp = std::filesystem::path(dir) / ("." + name + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("write failed for " + tmp.string() + " (disk full?)");
  }
  std::filesystem::rename(tmp, final_path);
}

void write_timeseries_h5(const std::string& path, const TimeSeries& ts, const Spectrum& spectrum) {
  const std::string tmp = path + ".tmp";
  const hid_t file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw std::runtime_error("cannot create " + tmp);
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const hsize_t n = ts.samples();
  auto write_n = [&](const std::string& name, const double* data, hsize_t count) {
    const hid_t space = H5Screate_simple(1, &count, nullptr);
    const hid_t ds = H5Dcreate2(file, name.c_str(), H5T_IEEE_F64LE, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    if (ds < 0 || H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      throw std::runtime_error("cannot write dataset " + name + " in " + tmp);
    H5Dclose(ds);
    H5Sclose(space);
  };
  auto write = [&](const std::string& name, const double* data) { write_n(name, data, n); };
  std::vector<double> steps(ts.step.begin(), ts.step.end());
  write("/timeseries/step", steps.data());
  for (std::size_t c = 0; c < ts.names.size(); ++c) {
    const auto& col = ts.columns[c];
    write("/timeseries/" + ts.names[c], col.data());
    // Babic eq 16: cumulative time average from the first sample.
    std::vector<double> cum(col.size());
    double sum = 0.0;
    for (std::size_t k = 0; k < col.size(); ++k) cum[k] = (sum += col[k]) / static_cast<double>(k + 1);
    write("/cumulative/" + ts.names[c], cum.data());
  }
  if (!spectrum.empty()) {
    const hsize_t m = spectrum.angular_frequency.size();
    write_n("/spectrum/stress_xy/angular_frequency", spectrum.angular_frequency.data(), m);
    write_n("/spectrum/stress_xy/periodogram", spectrum.periodogram.data(), m);
    write_n("/spectrum/stress_xy/smoothed", spectrum.smoothed.data(), m);
  }
  const hid_t attr_space = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(file, "first_averaged_sample", H5T_STD_I64LE, attr_space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attr, H5T_NATIVE_INT64, &ts.first_averaged_sample);
  H5Aclose(attr);
  H5Sclose(attr_space);
  H5Pclose(lcpl);
  H5Fflush(file, H5F_SCOPE_GLOBAL);
  H5Fclose(file);
  std::filesystem::rename(tmp, path);
}

void write_run_outputs(const std::string& dir, const RunConfig& c, const nlohmann::json& summary,
                       const TimeSeries& ts, const Spectrum& spectrum) {
  write_file_atomic(dir, "config.toml", c.resolved_toml);
  write_timeseries_h5((std::filesystem::path(dir) / "timeseries.h5").string(), ts, spectrum);
  // summary.csv: one row, the averaged quantities with dotted names.
  std::ostringstream header, row;
  header.precision(17);
  row.precision(10);
  bool first = true;
  std::function<void(const nlohmann::json&, const std::string&)> walk = [&](const nlohmann::json& j,
                                                                         const std::string& prefix) {
    if (j.is_object() && j.contains("mean") && j.contains("stderr")) {
      for (const char* part : {"mean", "stderr"}) {
        header << (first ? "" : ",") << prefix << (std::string(part) == "mean" ? "" : ".stderr");
        row << (first ? "" : ",");
        if (!j[part].is_null()) row << j[part].get<double>();
        first = false;
      }
      return;
    }
    if (j.is_object())
      for (auto it = j.begin(); it != j.end(); ++it)
        if (it.key() != "derived" && it.key() != "build") walk(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key());
  };
  walk(summary, "");
  write_file_atomic(dir, "summary.csv", header.str() + "\n" + row.str() + "\n");
  write_file_atomic(dir, "summary.json", summary.dump(2) + "\n");  // last: its presence marks a finished run
}

}  // namespace partflow
