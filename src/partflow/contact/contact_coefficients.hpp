// The coefficients a contact law is built from, in engine units: the
// stiffness k, the normal damping ratio, the tangential spring and slider.
// Derived from the user's e, mu, k_star or B once, at the boundary
// (run/prepare); unit tests write them as literals. contact/ owns the
// enums that name the laws; it never sees the configuration.
#pragma once

#include "partflow/contact/contact_law.hpp"

namespace partflow {

enum class NormalModel { linear, hertz, power };

struct ContactCoefficients {
  NormalModel model = NormalModel::linear;
  double stiffness = 0.0;                 // k (linear: K_n; hertz/power: the k of f(delta/d) k delta)
  double exponent = 1.0;                  // n of the power law F = k0 delta^n (power only)
  double damping_ratio = 0.0;             // zeta_n (Babic eq 7)
  double tangential_stiffness = 0.0;      // K_s
  double tangential_damping_ratio = 0.0;  // zeta_t of the tangential dashpot
  double friction = 0.0;                  // mu
  FrictionLimit friction_limit = FrictionLimit::elastic;
  NormalSpring spring_form = NormalSpring::overlap;  // Babic eq 4 variants
  bool tensile_normal_force = true;
  TorqueArm torque_arm = TorqueArm::radius;  // lever arm of the contact force for the torques
};

/// The run-time contact law with these coefficients.
AnyContactLaw make_contact_law(const ContactCoefficients& c);

/// Babic eq 8 / Campbell eq 2.2: the duration of a binary collision of a
/// pair of reduced mass m_eff under the linear law, pi / sqrt(k/m_eff (1 - zeta^2)).
inline double binary_collision_time(double stiffness, double damping_ratio, double effective_mass) {
  return pi / std::sqrt(stiffness / effective_mass * (1.0 - damping_ratio * damping_ratio));
}

const char* to_string(NormalModel m);

}  // namespace partflow
