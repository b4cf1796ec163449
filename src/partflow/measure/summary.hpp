// The typed summary of a run: the time average and standard error of every
// averaged column, and the derived quantities of the papers as named
// functions of those averages (ratios of time-averaged sums, elastic
// scaling, energy balance, contact-time ratio). io/output only serialises
// it; no physics is computed from column names anywhere else.
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "partflow/measure/observables.hpp"
#include "partflow/measure/statistics.hpp"
#include "partflow/measure/time_series.hpp"

namespace partflow {

/// What the derived quantities need besides the series, from the run's plan.
struct SummaryInputs {
  int dimension = 2;
  /// k_star of a linear contact (tau d/k = tau* / k_star, Campbell eqs
  /// 4.2-4.3); NaN when the stiffness is not a constant.
  double linear_k_star = std::nan("");
  double dt = 0.0;
  double binary_collision_time = 0.0;
  double shear_rate = 0.0;
  double sample_strain = 0.0;  // strain between samples: converts correlation times to strain
};

struct Summary {
  /// Dotted name (summary.json path) -> estimate, averaged columns and
  /// derived quantities alike.
  std::map<std::string, MeanEstimate> values;
  double contacts_ended = 0.0;  // over the averaging window
  std::size_t samples_averaged = 0;
  /// Quantities whose averaging window holds fewer than ~10 correlation
  /// times (statistics.hpp): their error bars are lower bounds.
  std::vector<std::string> too_short;
  double sample_strain = 0.0;  // strain between samples (correlation times are in samples)
};

/// An estimate in another unit: mean and error divided by `unit`.
inline MeanEstimate in_units_of(const MeanEstimate& a, double unit) {
  MeanEstimate r = a;
  r.mean = a.mean / unit;
  r.stderr_ = a.stderr_ / unit;
  return r;
}

/// Per-contact average as the ratio of time-averaged sums (time_series.hpp:
/// a sample with one contact must not weigh like one with a hundred), with
/// the error of the ratio of paired series (statistics.hpp, ratio_of_means).
inline MeanEstimate per_contact_average(const std::vector<double>& sum, const std::vector<double>& contacts) {
  return ratio_of_means(sum, contacts);
}

/// Babic eq 17: in steady state tau_xy gammadot = Gamma; in the scaled
/// variables tau_xy* = Gamma*, so tau_xy*/Gamma* - 1 vanishes.
///
/// The error is not that of a ratio of two noisy means: by eq 9,
/// tau_xy* - Gamma* = dE*/dgamma with E* = T_t* + T_r* + V*, a time
/// derivative, whose spectral density vanishes at zero frequency, so any
/// lag-window estimate of its mean's error is dominated by noise (it came
/// out 9x the seed scatter). Instead the sampled mean is split exactly into
///   mean(tau* - Gamma*) = [E*(end) - E*(start)] / Delta gamma + mean(q),
///   q_k = (tau* - Gamma*)_k - (E*_{k+1} - E*_k) / (gamma_{k+1} - gamma_k),
/// plus the last sample's share. The boundary term's error is
/// sqrt(2) sd(E*) / Delta gamma (start and end states uncorrelated over a
/// window much longer than E's correlation time; smaller otherwise, so
/// conservative); q, the quadrature error of sampling a rough power signal,
/// decorrelates within a few samples, anticorrelated at lag 1 (tau_int
/// about 0.2), and has no slow tail, so its mean's error is the windowed
/// estimate without the block-level bound (which would floor tau_int at 1
/// and overstate the error 1.3x). The two add in quadrature; the denominator's error
/// is second order because the numerator is near zero. Measured on 32
/// seeds of the default case (400 strain): mean reported error 0.0011
/// against a seed-to-seed SD of 0.0012 (chi^2 34.2 for 31 dof); the
/// ratio-of-means error was 0.0130.
inline MeanEstimate energy_balance_residual(const std::vector<double>& shear_stress,
                                            const std::vector<double>& dissipation,
                                            const std::vector<double>& fluctuation_energy,
                                            const std::vector<double>& strain) {
  MeanEstimate r = ratio_of_means(shear_stress, dissipation);
  r.mean -= 1.0;
  const std::size_t n = shear_stress.size();
  if (n < 3 || fluctuation_energy.size() != n || strain.size() != n) return r;
  const double span = strain.back() - strain.front();
  if (!(span > 0.0)) return r;
  std::vector<double> quadrature(n - 1);
  double mean_dissipation = 0.0, mean_energy = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    mean_dissipation += dissipation[k] / static_cast<double>(n);
    mean_energy += fluctuation_energy[k] / static_cast<double>(n);
  }
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double dgamma = strain[k + 1] - strain[k];
    if (!(dgamma > 0.0)) return r;
    quadrature[k] = shear_stress[k] - dissipation[k] - (fluctuation_energy[k + 1] - fluctuation_energy[k]) / dgamma;
  }
  double energy_variance = 0.0;
  for (const double e : fluctuation_energy) energy_variance += (e - mean_energy) * (e - mean_energy);
  energy_variance /= static_cast<double>(n - 1);
  const MeanEstimate q = block_average(quadrature, false);
  const double boundary = std::sqrt(2.0 * energy_variance) / span;
  MeanEstimate out = q;
  out.mean = r.mean;
  out.samples = n;
  out.stderr_ = std::sqrt(q.stderr_ * q.stderr_ + boundary * boundary) / std::abs(mean_dissipation);
  return out;
}

/// c / (f t_c) with t_c of Babic eq 8 in units of 1/gammadot: = 1 for purely binary collisions.
inline MeanEstimate c_over_f_tc(const std::vector<double>& coordination, const std::vector<double>& frequency,
                                double tc_star) {
  return in_units_of(ratio_of_means(coordination, frequency), tc_star);
}

/// The inertial number I = gammadot d / sqrt(p / rho) (GDR MiDi 2004) from
/// the scaled pressure p* = p / (rho d^2 gammadot^2): I = p*^(-1/2), with
/// the error propagated to first order, dI = I dp* / (2 p*).
inline MeanEstimate inertial_number(const MeanEstimate& pressure_star) {
  MeanEstimate r = pressure_star;
  r.mean = 1.0 / std::sqrt(pressure_star.mean);
  r.stderr_ = 0.5 * r.mean * pressure_star.stderr_ / pressure_star.mean;
  return r;
}

/// Mean contact duration over T_bc (Campbell section 4) from the event counts of the window.
inline double contact_time_ratio(double ended, double duration_steps, double dt, double binary_collision_time) {
  return ended > 0 ? duration_steps / ended * dt / binary_collision_time : std::nan("");
}

template <int Dim>
Summary summarise(const TimeSeries& ts, const SummaryInputs& in) {
  Summary out;
  const auto first = static_cast<std::size_t>(ts.first_averaged_sample);
  out.samples_averaged = ts.samples() - first;
  out.sample_strain = in.sample_strain;
  std::map<std::string, std::vector<double>> tail;  // the averaging window of each column
  double ended = 0.0, duration = 0.0;
  for (std::size_t c = 0; c < ts.names.size(); ++c) {
    const auto& col = ts.columns[c];
    const auto begin = col.begin() + static_cast<std::ptrdiff_t>(std::min(first, col.size()));
    switch (ts.kinds[c]) {
      case ColumnKind::averaged:
        tail[ts.names[c]].assign(begin, col.end());
        out.values[ts.names[c]] = block_average(tail[ts.names[c]]);
        break;
      case ColumnKind::sum:
      case ColumnKind::clock:
        tail[ts.names[c]].assign(begin, col.end());
        break;
      case ColumnKind::event_count:
        for (auto it = begin; it != col.end(); ++it) (ts.names[c] == "contacts_ended" ? ended : duration) += *it;
        break;
      case ColumnKind::per_sample:
        break;
    }
  }
  const auto& contacts = tail.at("contacts");
  out.values["slip_fraction"] = per_contact_average(tail.at("contacts_sliding"), contacts);
  out.values["order_parameter"] = per_contact_average(tail.at("contacts_solidlike"), contacts);
  for (const auto& [comp, ab] : tensor_components<Dim>()) {
    out.values["fabric." + comp] = per_contact_average(tail.at("fabric_sum." + comp), contacts);
    const auto& total = tail.at("stress.inertial." + comp);
    if (std::isfinite(in.linear_k_star))
      out.values["stress.elastic." + comp] = in_units_of(out.values.at("stress.inertial." + comp), in.linear_k_star);
    // Streaming (kinetic) share of each component (seed 000: < 3% in the
    // intermediate and dense regimes).
    out.values["streaming_fraction." + comp] = ratio_of_means(tail.at("stress_kinetic.inertial." + comp), total);
    // Share of the solidlike contacts (seed 000, "solidlike stress"); the fluidlike share is 1 minus it.
    out.values["solidlike_fraction." + comp] = ratio_of_means(tail.at("stress_solidlike.inertial." + comp), total);
  }
  const auto& xy = tail.at("stress.inertial.xy");
  out.values["stress_ratio"] = ratio_of_means(xy, tail.at("stress.inertial.yy"));
  // mu = tau_xy / p, the friction coefficient of the mu(I) rheology, and I.
  out.values["friction_coefficient"] = ratio_of_means(xy, tail.at("pressure"));
  out.values["inertial_number"] = inertial_number(out.values.at("pressure"));
  // The same with the normal stress tau_yy, the pressure a pressure-controlled
  // cell holds (sim/pressure_control.hpp): mu = stress_ratio, I = inertial_number_yy.
  out.values["inertial_number_yy"] = inertial_number(out.values.at("stress.inertial.yy"));
  std::vector<double> fluctuation_energy = tail.at("energy.translational");  // T_t* + T_r* + V* (Babic eq 9)
  const auto& rotational = tail.at("energy.rotational");
  const auto& potential = tail.at("energy.potential");
  for (std::size_t k = 0; k < fluctuation_energy.size(); ++k) fluctuation_energy[k] += rotational[k] + potential[k];
  out.values["energy_balance_residual"] =
      energy_balance_residual(xy, tail.at("dissipation.total"), fluctuation_energy, tail.at("strain"));
  MeanEstimate tc;
  tc.mean = contact_time_ratio(ended, duration, in.dt, in.binary_collision_time);
  out.values["contact_time_ratio"] = tc;
  out.contacts_ended = ended;
  out.values["c_over_f_tc"] = c_over_f_tc(tail.at("coordination_number"), tail.at("collision_frequency"),
                                          in.binary_collision_time * in.shear_rate);
  for (const auto& [name, v] : out.values)
    if (v.samples > 0 && v.too_short) out.too_short.push_back(name);
  return out;
}

}  // namespace partflow
