// Tangential spring, optional tangential dashpot and Coulomb slider
// (Cundall & Strack 1979 as used by Babic et al. 1990 section 2.1, eqs 5-6,
// and Campbell 2002 figure 1).
#pragma once

#include "partflow/contact/contact_geometry.hpp"

namespace partflow {

/// Which normal force caps the tangential force, |F_t| <= mu F_lim.
/// (The order is that of contact.friction_limit's choices, io/config_keys.cpp.)
enum class FrictionLimit {
  elastic,         // F_lim = max(spring part f k delta, 0): Babic et al. 1990 eq A22 (mu K_n n)
  total,           // F_lim = max(spring + dashpot, 0): no friction while the dashpot pulls
  total_absolute,  // F_lim = |spring + dashpot|: LAMMPS (pair granular Fncrit = fabs(Fntot),
                   // gran/hooke/history fn = xmu fabs(ccel r)); tensile contacts keep friction
};

struct SpringSlider {
  double stiffness;      // K_s (= tangential_stiffness_ratio * k)
  double damping_ratio;  // zeta_s: C_s = 2 zeta_s sqrt(m_eff K_n) (Babic eq 6, reduced mass)
  double friction;       // mu
  FrictionLimit limit;

  /// Rotate the stored spring into the current tangent plane, keeping its
  /// length (the contact rolled since the last step), then integrate it by
  /// qdot dt (Babic eq 5) and apply the slider. `spring` is the pair's history.
  /// Returns the tangential force on j.
  /// With Measure = false (steps that are not sampled) only the force and
  /// the spring are computed; the energy and power terms are left at zero.
  template <bool Measure, int Dim>
  [[gnu::always_inline]] inline Vec<Dim> evaluate(const ContactGeometry<Dim>& g, double f, double limit_force,
                                                  double dt, Vec<Dim>& spring, ContactForce<Dim>& out) const {
    const double old_length2 = dot(spring, spring);
    spring -= dot(spring, g.normal) * g.normal;
    const double new_length2 = dot(spring, spring);
    // Written as selects, not branches, so that the batch loop over
    // contacts vectorises. x / x = 1 exactly, so an unrotated spring is
    // left bit for bit as it was.
    const double keep_length = std::sqrt(old_length2 / (new_length2 > 0.0 ? new_length2 : 1.0));
    spring *= new_length2 > 0.0 ? keep_length : 1.0;
    spring += dt * g.tangential_velocity;

    const double kt = f * stiffness;
    const double ct = 2.0 * damping_ratio * f * g.damping_scale;  // damping_scale = sqrt(m_eff K_n), Babic eq 6
    Vec<Dim> ft = -(kt * spring) - ct * g.tangential_velocity;
    const double ft_mag = norm(ft);
    const double cap = friction * (limit_force > 0.0 ? limit_force : 0.0);
    const bool sliding = ft_mag > cap;  // then ft_mag > 0
    out.sliding = sliding;
    // Sliding: the force sits at the Coulomb limit along the trial
    // direction and the spring is reset to carry exactly that force, with
    // no tangential damping (Babic section 2.1: "D_s = 0" while sliding).
    const double to_limit = cap / (sliding ? ft_mag : 1.0);
    ft *= sliding ? to_limit : 1.0;
    if constexpr (Measure) {
      if (sliding) {
        // The slider dissipates the force times the slip, the part of this
        // step's tangential displacement that the spring did not take up.
        // Babic eq 13 counts F_s |qdot| instead, which also includes the
        // power that goes into the springs of sliding contacts whose limit
        // grows; the two differ in steady state by a few percent of Gamma,
        // and only the slip form closes the energy balance of eq 17
        // (docs/theory.md).
        const double trial_length = std::sqrt(dot(spring, spring));
        const double reset_length = kt > 0.0 ? std::sqrt(dot(ft, ft)) / kt : 0.0;
        out.friction_power = dt > 0.0 ? cap * (trial_length - reset_length) / dt : 0.0;
        out.friction_power_sliding_velocity = -dot(ft, g.tangential_velocity);
      } else {
        out.tangential_damping_power = ct * dot(g.tangential_velocity, g.tangential_velocity);
      }
    }
    // (With K_s = 0 the spring carries no force and the value stored is moot.)
    const Vec<Dim> reset = -(1.0 / (kt > 0.0 ? kt : 1.0)) * ft;
    for (int a = 0; a < Dim; ++a) spring[a] = sliding ? reset[a] : spring[a];
    if constexpr (Measure) {
      out.tangential_force = norm(ft);
      out.tangential_potential_energy = 0.5 * kt * dot(spring, spring);
    }
    return ft;
  }
};

}  // namespace partflow
