// measure/ owns what is computed from the state for output: instantaneous
// cell averages (Babic et al. 1990 eqs 10-15), their scaling into the
// papers' dimensionless groups, and time statistics with error bars. It
// reads particles, the box and the per-pair sample buffer; it must never
// change the state.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/contact/contact_geometry.hpp"
#include "partflow/particles/particle_data.hpp"

namespace partflow {

/// What the force pass records about one pair on a sampling step.
template <int Dim>
struct PairSample {
  Vec<Dim> branch;          // x_j - x_i, minimum image
  double radius_sum = 0.0;  // R_i + R_j: the length of Babic's branch vector D k (eq 15, A31)
  ContactForce<Dim> contact;
  std::int64_t age_steps = 0;  // steps since the contact began
  bool touching = false;
};

template <int Dim>
using Tensor = std::array<std::array<double, Dim>, Dim>;

/// Instantaneous cell averages, dimensional, per unit volume (area in 2D).
template <int Dim>
struct InstantSample {
  double time = 0.0;
  double strain = 0.0;
  // Momentum flux, compression positive: kinetic sum m u'u' (Babic eq 14)
  // and contact sum branch (x) force (eq 15), both divided by V.
  Tensor<Dim> kinetic_flux{};
  Tensor<Dim> contact_flux{};
  // The same contact sum with Babic's branch vector D k, D = R_i + R_j and k
  // the unit normal (eq 15 / A31), instead of the centre-to-centre vector
  // (D - delta) k: the two differ by the force-weighted overlap.
  Tensor<Dim> contact_flux_diameter_branch{};
  // The contact sum split by contact kind (seed 000, "solidlike stress"):
  // solidlike contacts (as counted in solidlike_contacts) and the rest;
  // the two add up to contact_flux.
  Tensor<Dim> solidlike_contact_flux{};
  Tensor<Dim> fluidlike_contact_flux{};
  double solid_fraction = 0.0;               // solids volume over cell volume (changes when the height is controlled)
  bool height_controlled = false;            // the cell height follows a target tau_yy (sim/pressure_control.hpp)
  double translational_energy = 0.0;         // eq 10
  double rotational_energy = 0.0;            // eq 11
  double normal_potential_energy = 0.0;      // eq 12, normal springs
  double tangential_potential_energy = 0.0;  // eq 12, tangential springs
  double normal_damping_rate = 0.0;          // eq 13, first term
  double tangential_damping_rate = 0.0;      // eq 13, second term
  double friction_rate = 0.0;                // eq 13, third term, as slider force x slip rate
  double friction_rate_eq13 = 0.0;           // eq 13, third term as printed: F_s |qdot|
  double mean_spin = 0.0;                    // <omega_z>
  std::int64_t contacts = 0;
  std::int64_t sliding_contacts = 0;
  std::int64_t solidlike_contacts = 0;  // not sliding and older than the solidlike age (seed 000)
  Tensor<Dim> fabric_sum{};             // sum over contacts of k_i k_j
};

/// Fill the contact part of a sample from the pair buffer (serial, in pair
/// order, so the result does not depend on the thread count).
/// A contact is solidlike when F_t < mu F_n (it is not sliding) and it has
/// lasted longer than `solidlike_age_steps` (seed 000, slide "order
/// parameter": 1.1 t_bc, after Volfson et al. 2003).
template <int Dim>
void accumulate_contacts(const std::vector<PairSample<Dim>>& pairs, std::size_t count, std::int64_t solidlike_age_steps,
                         InstantSample<Dim>& s) {
  for (std::size_t k = 0; k < count; ++k) {
    const auto& p = pairs[k];
    if (!p.touching) continue;
    ++s.contacts;
    const bool solidlike = !p.contact.sliding && p.age_steps > solidlike_age_steps;
    if (p.contact.sliding)
      ++s.sliding_contacts;
    else if (solidlike)
      ++s.solidlike_contacts;
    Tensor<Dim>& kind_flux = solidlike ? s.solidlike_contact_flux : s.fluidlike_contact_flux;
    for (int a = 0; a < Dim; ++a)
      for (int b = 0; b < Dim; ++b) {
        s.contact_flux[a][b] += p.branch[a] * p.contact.force[b];
        kind_flux[a][b] += p.branch[a] * p.contact.force[b];
      }
    const double len = norm(p.branch);
    const double to_diameter = p.radius_sum / len;
    for (int a = 0; a < Dim; ++a)
      for (int b = 0; b < Dim; ++b)
        s.contact_flux_diameter_branch[a][b] += to_diameter * p.branch[a] * p.contact.force[b];
    for (int a = 0; a < Dim; ++a)
      for (int b = 0; b < Dim; ++b) s.fabric_sum[a][b] += p.branch[a] * p.branch[b] / (len * len);
    s.normal_potential_energy += p.contact.normal_potential_energy;
    s.tangential_potential_energy += p.contact.tangential_potential_energy;
    s.normal_damping_rate += p.contact.normal_damping_power;
    s.tangential_damping_rate += p.contact.tangential_damping_power;
    s.friction_rate += p.contact.friction_power;
    s.friction_rate_eq13 += p.contact.friction_power_sliding_velocity;
  }
}

/// Fill the particle part of a sample: fluctuation velocities relative to
/// the imposed profile u_x = gammadot (y - L_y/2) (Babic eq 14 text).
template <int Dim>
void accumulate_particles(const ParticleData<Dim>& p, const LeesEdwardsBox<Dim>& box, InstantSample<Dim>& s) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec<Dim> u = p.velocity[i];
    u[0] -= box.imposed_velocity(p.position[i][1]);
    for (int a = 0; a < Dim; ++a)
      for (int b = 0; b < Dim; ++b) s.kinetic_flux[a][b] += p.mass[i] * u[a] * u[b];
    s.translational_energy += 0.5 * p.mass[i] * dot(u, u);
    s.rotational_energy += 0.5 * p.inertia[i] * dot(p.angular_velocity[i], p.angular_velocity[i]);
    s.mean_spin += p.angular_velocity[i][spin_components<Dim> - 1];  // z component
    s.solid_fraction += particle_volume<Dim>(2.0 * p.radius[i]);
  }
  s.mean_spin /= static_cast<double>(p.size());
}

/// Divide the extensive sums by the cell volume (area in 2D).
template <int Dim>
void normalise(InstantSample<Dim>& s, double volume) {
  const double inv = 1.0 / volume;
  for (int a = 0; a < Dim; ++a)
    for (int b = 0; b < Dim; ++b) {
      s.kinetic_flux[a][b] *= inv;
      s.contact_flux[a][b] *= inv;
      s.contact_flux_diameter_branch[a][b] *= inv;
      s.solidlike_contact_flux[a][b] *= inv;
      s.fluidlike_contact_flux[a][b] *= inv;
    }
  s.solid_fraction *= inv;
  for (double* q :
       {&s.translational_energy, &s.rotational_energy, &s.normal_potential_energy, &s.tangential_potential_energy,
        &s.normal_damping_rate, &s.tangential_damping_rate, &s.friction_rate, &s.friction_rate_eq13})
    *q *= inv;
}

/// Component names in summary order: 2D xx, yy, xy; 3D xx, yy, zz, xy, xz, yz.
template <int Dim>
std::vector<std::pair<std::string, std::array<int, 2>>> tensor_components() {
  if constexpr (Dim == 2)
    return {{"xx", {0, 0}}, {"yy", {1, 1}}, {"xy", {0, 1}}};
  else
    return {{"xx", {0, 0}}, {"yy", {1, 1}}, {"zz", {2, 2}}, {"xy", {0, 1}}, {"xz", {0, 2}}, {"yz", {1, 2}}};
}

/// Reported stress component from the momentum flux: normal components are
/// pressures (compression positive); shear components are the shear
/// resistance -Pi_ab, positive for the imposed shear, so that tau_xy
/// gammadot is the power input of Babic eq 17. Symmetrised.
template <int Dim>
double reported_stress(const Tensor<Dim>& flux, int a, int b) {
  if (a == b) return flux[a][a];
  return -0.5 * (flux[a][b] + flux[b][a]);
}

}  // namespace partflow
