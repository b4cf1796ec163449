// derive_plan: the one place where the user's physical parameters (e, mu,
// k_star or B or k, gammadot, dt_fraction, strain) become the coefficients
// and intervals of a run (sim/run_plan.hpp). Kept apart from prepare.cpp so
// that the config fuzzer can check every loadable configuration derives.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "partflow/run/prepare.hpp"

namespace partflow {

double mean_particle_mass(const RunConfig& c) {
  const double dia = c.system.diameter;
  return c.system.density * (c.system.dimension == 2 ? particle_volume<2>(dia) : particle_volume<3>(dia));
}

RunPlan derive_plan(const RunConfig& c, double lightest_mass) {
  RunPlan d;
  const int dim = c.system.dimension;
  const double dia = c.system.diameter, rho = c.system.density, g = c.shear_rate;
  d.dimension = dim;
  d.mass = mean_particle_mass(c);
  const double scale = rho * std::pow(dia, dim) * g * g;  // rho d^Dim gammadot^2
  ContactCoefficients& k = d.contact;
  k.model = c.contact.model;
  switch (c.contact.stiffness_spec) {
    case StiffnessSpec::stiffness:
      // For the power law the user gives k0 of F = k0 delta^n; k = k0 d^(n-1).
      k.stiffness = c.contact.stiffness_value *
                    (c.contact.model == NormalModel::power ? std::pow(dia, *c.contact.exponent - 1.0) : 1.0);
      break;
    case StiffnessSpec::k_star:
      k.stiffness = c.contact.stiffness_value * scale;
      break;
    case StiffnessSpec::B:
      k.stiffness = d.mass * g * g / (c.contact.stiffness_value * c.contact.stiffness_value);
      break;
  }
  if (c.contact.model == NormalModel::power) k.exponent = *c.contact.exponent;
  d.B = g * std::sqrt(d.mass / k.stiffness);
  d.k_star = k.stiffness / scale;
  k.tangential_stiffness = c.contact.tangential_stiffness_ratio * k.stiffness;
  k.tangential_damping_ratio = c.contact.tangential_damping_ratio;
  k.friction = c.contact.friction;
  k.friction_limit = c.contact.friction_limit;
  k.spring_form = c.contact.incremental_normal_spring ? NormalSpring::incremental : NormalSpring::overlap;
  k.tensile_normal_force = c.contact.tensile_normal_force;
  k.torque_arm = c.contact.torque_arm;
  k.damping_ratio = damping_ratio_from_restitution(c.contact.restitution);
  d.damping_coefficient = 2.0 * k.damping_ratio * std::sqrt(0.5 * d.mass * k.stiffness);
  // Babic eq 8 / Campbell eq 2.2 with the reduced mass m_eff = m/2 of an equal pair.
  d.binary_collision_time = binary_collision_time(k.stiffness, k.damping_ratio, 0.5 * d.mass);
  d.shortest_collision_time =
      binary_collision_time(k.stiffness, k.damping_ratio, 0.5 * std::min(d.mass, lightest_mass));

  EngineSettings& e = d.engine;
  e.dt = c.run.dt_fraction * d.shortest_collision_time;
  e.solidlike_age_steps =
      static_cast<std::int64_t>(std::floor(c.output.solidlike_age * d.binary_collision_time / e.dt));
  e.skin = c.neighbor.skin * dia;
  e.sort_above = c.neighbor.sort_above;
  e.force_kernel = c.run.force_kernel;
  if (c.shear_pressure) {  // sim/pressure_control.hpp: the target in engine units, the rate gammadot / T
    e.pressure.target = *c.shear_pressure * rho * dia * dia * g * g;
    e.pressure.rate = g / *c.shear_pressure_time;
  }

  RunSchedule& s = d.schedule;
  s.shear_rate = g;
  s.total_steps = c.run.steps ? *c.run.steps : static_cast<std::int64_t>(std::ceil(*c.run.strain / (g * e.dt) - 1e-9));
  s.total_strain = static_cast<double>(s.total_steps) * g * e.dt;
  auto steps_of = [&](double strain) { return static_cast<std::int64_t>(std::llround(strain / (g * e.dt))); };
  s.warmup_steps = std::min(steps_of(c.run.warmup_strain), s.total_steps - 1);
  s.sample_every = std::max<std::int64_t>(1, steps_of(c.output.sample_interval));
  s.snapshot_every =
      c.output.snapshot_interval > 0.0 ? std::max<std::int64_t>(1, steps_of(c.output.snapshot_interval)) : 0;
  s.checkpoint_every = c.output.checkpoint_strain > 0.0
                           ? std::max<std::int64_t>(1, std::llround(c.output.checkpoint_strain / (g * e.dt)))
                           : 0;
  s.checkpoint_wall_seconds = c.output.checkpoint_interval;
  e.grow_steps =
      c.run.initial == InitialState::random_grow ? std::max<std::int64_t>(1, steps_of(c.run.grow_strain)) : 0;
  s.scales = scales_of(rho, dia, g);
  s.energy_scale = d.mass * std::pow(g * dia, 2);
  return d;
}

std::string describe(const RunConfig& c, const RunPlan& d) {
  const ContactCoefficients& k = d.contact;
  std::ostringstream os;
  os.precision(4);
  os << "contact " << to_string(k.model) << ": k = " << k.stiffness << ", K_s = " << k.tangential_stiffness
     << ", zeta_n = " << k.damping_ratio << " (e = " << c.contact.restitution << "), C_n = " << d.damping_coefficient
     << ", mu = " << k.friction << " (limit " << to_string(k.friction_limit) << ")\n"
     << "B = " << d.B << ", k_star = " << d.k_star << ", T_bc = " << d.binary_collision_time << ", dt = " << d.engine.dt
     << " (gammadot dt = " << d.engine.dt * d.schedule.shear_rate << ")\n"
     << "steps = " << d.schedule.total_steps << " (strain " << d.schedule.total_strain << "), warm-up "
     << d.schedule.warmup_steps << " steps, sample every " << d.schedule.sample_every << " steps\n";
  if (c.shear_pressure)
    os << "pressure control: L_y holds tau_yy* = " << *c.shear_pressure
       << " (I = " << 1.0 / std::sqrt(*c.shear_pressure) << "), time constant " << *c.shear_pressure_time
       << " strain\n";
  return os.str();
}

}  // namespace partflow
