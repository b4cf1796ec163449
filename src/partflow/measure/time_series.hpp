// The sampled time series of a run: one column per dimensionless quantity,
// named exactly as in summary.json (docs/outputs.md), and the reduction of
// the columns to time averages with error bars.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "partflow/core/byte_stream.hpp"
#include "partflow/measure/contact_events.hpp"
#include "partflow/measure/observables.hpp"
#include "partflow/measure/statistics.hpp"

namespace partflow {

/// What a column is, declared where it is added: whether summary.json
/// reports its time average directly or it only feeds a derived quantity.
enum class ColumnKind : std::uint8_t {
  averaged,     // reported as mean +- standard error under its own name
  clock,        // time, strain: the axis of the series
  sum,          // an extensive count or sum that a per-contact ratio divides (measure/summary)
  per_sample,   // a per-sample ratio, for plots only: its time average is not the physical average
  event_count,  // events between samples (contact ends, durations): summed, not averaged
};

struct TimeSeries {
  std::vector<std::string> names;
  std::vector<ColumnKind> kinds;
  std::vector<std::vector<double>> columns;
  std::vector<std::int64_t> step;
  std::int64_t first_averaged_sample = 0;  // samples before this are warm-up

  void add(const std::string& name, double value, std::size_t& index, ColumnKind kind = ColumnKind::averaged) {
    if (index == names.size()) {
      names.push_back(name);
      kinds.push_back(kind);
      columns.emplace_back();
    }
    columns[index++].push_back(value);
  }
  const std::vector<double>* column(const std::string& name) const {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return &columns[k];
    return nullptr;
  }
  std::size_t samples() const { return step.size(); }

  void save(ByteWriter& w) const {
    w.value<std::uint64_t>(names.size());
    for (std::size_t c = 0; c < names.size(); ++c) {
      w.text(names[c]);
      w.array(columns[c]);
    }
    w.array(kinds);
    w.array(step);
    w.value(first_averaged_sample);
  }
  void load(ByteReader& r) {
    const auto n = r.value<std::uint64_t>();
    names.clear();
    kinds.clear();
    columns.clear();
    for (std::uint64_t c = 0; c < n; ++c) {
      names.push_back(r.text());
      columns.push_back(r.array<double>());
    }
    kinds = r.array_of_length<ColumnKind>(n, "time series column kinds");
    step = r.array<std::int64_t>();
    for (const auto& col : columns)
      if (col.size() != step.size()) r.fail("time series lengths");
    first_averaged_sample = r.value<std::int64_t>();
  }
};

/// Scales that make the papers' dimensionless groups (Babic section 3.1,
/// Campbell section 3): stress and energy by rho d^2 gammadot^2,
/// dissipation by rho d^2 gammadot^3, frequencies by gammadot.
struct Scales {
  double stress;
  double dissipation;
  double rate;
};

/// Babic section 3.1: rho d^2 gammadot^2, rho d^2 gammadot^3, gammadot.
inline Scales scales_of(double density, double diameter, double shear_rate) {
  const double d = diameter, g = shear_rate, rho = density;
  return {rho * d * d * g * g, rho * d * d * g * g * g, g};
}
/// Append one sample: instantaneous averages and the contact-end events
/// since the previous sample (interval `interval_time`).
template <int Dim>
void append_sample(TimeSeries& ts, std::int64_t step, const InstantSample<Dim>& s, const ContactEvents& ev,
                   double interval_time, std::size_t particles, double shear_band_indicator, const Scales& sc) {
  ts.step.push_back(step);
  std::size_t k = 0;
  ts.add("time", s.time, k, ColumnKind::clock);
  ts.add("strain", s.strain, k, ColumnKind::clock);
  for (const auto& [name, ab] : tensor_components<Dim>()) {
    const double kin = reported_stress<Dim>(s.kinetic_flux, ab[0], ab[1]) / sc.stress;
    const double con = reported_stress<Dim>(s.contact_flux, ab[0], ab[1]) / sc.stress;
    ts.add("stress.inertial." + name, kin + con, k);
    ts.add("stress_kinetic.inertial." + name, kin, k);
    ts.add("stress_contact.inertial." + name, con, k);
    // Babic eq 15 / A31 with the branch vector D k (docs/theory.md).
    const double con_d = reported_stress<Dim>(s.contact_flux_diameter_branch, ab[0], ab[1]) / sc.stress;
    ts.add("stress_diameter_branch.inertial." + name, kin + con_d, k);
  }
  // Seed 000 ("solidlike stress"): the stress of solidlike contacts, and
  // the fluidlike rest, the other contacts plus streaming; they sum to stress.
  for (const auto& [name, ab] : tensor_components<Dim>()) {
    const double kin = reported_stress<Dim>(s.kinetic_flux, ab[0], ab[1]) / sc.stress;
    ts.add("stress_solidlike.inertial." + name,
           reported_stress<Dim>(s.solidlike_contact_flux, ab[0], ab[1]) / sc.stress, k);
    ts.add("stress_fluidlike.inertial." + name,
           kin + reported_stress<Dim>(s.fluidlike_contact_flux, ab[0], ab[1]) / sc.stress, k);
  }
  // The solid fraction a pressure-controlled cell settles at (docs/outputs.md).
  if (s.height_controlled) ts.add("pressure_control.solid_fraction", s.solid_fraction, k);
  // Mean normal stress p = tr(tau) / Dim, compression positive: the
  // pressure of the mu(I) rheology (GDR MiDi 2004; da Cruz et al. 2005).
  double trace = 0.0;
  for (int a = 0; a < Dim; ++a)
    trace += reported_stress<Dim>(s.kinetic_flux, a, a) + reported_stress<Dim>(s.contact_flux, a, a);
  ts.add("pressure", trace / Dim / sc.stress, k);
  const double n = static_cast<double>(particles);
  ts.add("coordination_number", 2.0 * static_cast<double>(s.contacts) / n, k);
  ts.add("energy.translational", s.translational_energy / sc.stress, k);
  ts.add("energy.rotational", s.rotational_energy / sc.stress, k);
  ts.add("energy.potential", (s.normal_potential_energy + s.tangential_potential_energy) / sc.stress, k);
  ts.add("energy.potential_normal", s.normal_potential_energy / sc.stress, k);
  ts.add("energy.potential_tangential", s.tangential_potential_energy / sc.stress, k);
  ts.add("dissipation.normal_damping", s.normal_damping_rate / sc.dissipation, k);
  ts.add("dissipation.tangential_damping", s.tangential_damping_rate / sc.dissipation, k);
  ts.add("dissipation.friction", s.friction_rate / sc.dissipation, k);
  ts.add("dissipation.friction_eq13", s.friction_rate_eq13 / sc.dissipation, k);
  ts.add("dissipation.total", (s.normal_damping_rate + s.tangential_damping_rate + s.friction_rate) / sc.dissipation,
         k);
  ts.add("mean_spin", -s.mean_spin / sc.rate, k);  // Babic tabulates Omega scaled by -gammadot
  // Per-contact averages (slip fraction, order parameter, fabric) are
  // ratios; their time averages must be ratios of the time-averaged sums
  // (make_summary), not averages of per-sample ratios, which would weigh a
  // sample with one contact like one with a hundred, and count samples
  // without contacts as zero. The per-sample ratios are NaN without contacts.
  const double contacts = static_cast<double>(s.contacts);
  const double none = std::numeric_limits<double>::quiet_NaN();
  ts.add("contacts", contacts, k, ColumnKind::sum);
  ts.add("contacts_sliding", static_cast<double>(s.sliding_contacts), k, ColumnKind::sum);
  ts.add("contacts_solidlike", static_cast<double>(s.solidlike_contacts), k, ColumnKind::sum);
  ts.add("slip_fraction", s.contacts ? static_cast<double>(s.sliding_contacts) / contacts : none, k,
         ColumnKind::per_sample);
  ts.add("order_parameter", s.contacts ? static_cast<double>(s.solidlike_contacts) / contacts : none, k,
         ColumnKind::per_sample);
  for (const auto& [name, ab] : tensor_components<Dim>()) {
    ts.add("fabric_sum." + name, s.fabric_sum[ab[0]][ab[1]], k, ColumnKind::sum);
    ts.add("fabric." + name, s.contacts ? s.fabric_sum[ab[0]][ab[1]] / contacts : none, k, ColumnKind::per_sample);
  }
  // Both partners of an ended contact took part in a collision (docs/outputs.md).
  ts.add("collision_frequency", 2.0 * static_cast<double>(ev.ended) / (n * interval_time) / sc.rate, k);
  ts.add("shear_band_indicator", shear_band_indicator, k);
  ts.add("contacts_ended", static_cast<double>(ev.ended), k, ColumnKind::event_count);
  ts.add("contact_duration_steps", static_cast<double>(ev.duration_steps), k, ColumnKind::event_count);
}

/// Time average with standard error of every column over the samples after
/// the warm-up.
inline std::map<std::string, MeanEstimate> average(const TimeSeries& ts) {
  std::map<std::string, MeanEstimate> out;
  for (std::size_t c = 0; c < ts.names.size(); ++c) {
    const auto& col = ts.columns[c];
    std::vector<double> tail(col.begin() + std::min<std::ptrdiff_t>(ts.first_averaged_sample, col.size()), col.end());
    out[ts.names[c]] = block_average(tail);
  }
  return out;
}

}  // namespace partflow
