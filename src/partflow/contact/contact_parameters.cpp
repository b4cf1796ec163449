#include "partflow/contact/contact_parameters.hpp"

#include <algorithm>
#include <cmath>

namespace partflow {

double mean_particle_mass(const RunConfig& c) {
  const double dia = c.system.diameter;
  return c.system.density * (c.system.dimension == 2 ? particle_volume<2>(dia) : particle_volume<3>(dia));
}

DerivedParameters derive_parameters(const RunConfig& c, double lightest_mass) {
  DerivedParameters d;
  const int dim = c.system.dimension;
  const double dia = c.system.diameter, rho = c.system.density, g = c.shear_rate;
  d.mass = mean_particle_mass(c);
  const double scale = rho * std::pow(dia, dim) * g * g;  // rho d^Dim gammadot^2
  switch (c.contact.stiffness_spec) {
    case StiffnessSpec::stiffness:
      // For the power law the user gives k0 of F = k0 delta^n; k = k0 d^(n-1).
      d.stiffness = c.contact.stiffness_value *
                    (c.contact.model == NormalModel::power ? std::pow(dia, *c.contact.exponent - 1.0) : 1.0);
      break;
    case StiffnessSpec::k_star: d.stiffness = c.contact.stiffness_value * scale; break;
    case StiffnessSpec::B: d.stiffness = d.mass * g * g / (c.contact.stiffness_value * c.contact.stiffness_value); break;
  }
  d.B = g * std::sqrt(d.mass / d.stiffness);
  d.k_star = d.stiffness / scale;
  d.tangential_stiffness = c.contact.tangential_stiffness_ratio * d.stiffness;
  d.damping_ratio = damping_ratio_from_restitution(c.contact.restitution);
  d.damping_coefficient = 2.0 * d.damping_ratio * std::sqrt(0.5 * d.mass * d.stiffness);
  // Babic eq 8 / Campbell eq 2.2 with the reduced mass m_eff = m/2 of an equal pair.
  auto collision_time = [&](double m_eff) {
    return pi / std::sqrt(d.stiffness / m_eff * (1.0 - d.damping_ratio * d.damping_ratio));
  };
  d.binary_collision_time = collision_time(0.5 * d.mass);
  d.shortest_collision_time = collision_time(0.5 * std::min(d.mass, lightest_mass));
  d.dt = c.run.dt_fraction * d.shortest_collision_time;
  if (c.run.steps) {
    d.total_steps = *c.run.steps;
  } else {
    d.total_steps = static_cast<std::int64_t>(std::ceil(*c.run.strain / (g * d.dt) - 1e-9));
  }
  d.total_strain = static_cast<double>(d.total_steps) * g * d.dt;
  auto steps_of = [&](double strain) { return static_cast<std::int64_t>(std::llround(strain / (g * d.dt))); };
  d.warmup_steps = std::min(steps_of(c.run.warmup_strain), d.total_steps - 1);
  d.sample_every = std::max<std::int64_t>(1, steps_of(c.output.sample_interval));
  d.snapshot_every = c.output.snapshot_interval > 0.0 ? std::max<std::int64_t>(1, steps_of(c.output.snapshot_interval)) : 0;
  d.grow_steps = c.run.initial == InitialState::random_grow ? std::max<std::int64_t>(1, steps_of(c.run.grow_strain)) : 0;
  return d;
}

AnyContactLaw make_contact_law(const RunConfig& c, const DerivedParameters& d) {
  const ViscousDashpot dashpot{d.damping_ratio};
  const SpringSlider slider{d.tangential_stiffness, c.contact.tangential_damping_ratio, c.contact.friction,
                            c.contact.friction_limit};
  const NormalSpring form = c.contact.incremental_normal_spring ? NormalSpring::incremental : NormalSpring::overlap;
  const bool tensile = c.contact.tensile_normal_force;
  switch (c.contact.model) {
    case NormalModel::hertz: return ContactLaw<HertzSpring>{{d.stiffness}, dashpot, slider, form, tensile};
    case NormalModel::power:
      return ContactLaw<PowerSpring>{{d.stiffness, *c.contact.exponent}, dashpot, slider, form, tensile};
    case NormalModel::linear: break;
  }
  return ContactLaw<LinearSpring>{{d.stiffness}, dashpot, slider, form, tensile};
}

}  // namespace partflow
