// A contact law composed at compile time from a normal elastic law, a
// viscous normal dashpot and the tangential spring-slider. The force driver
// (Simulation::compute_forces) calls evaluate() once per touching pair; nothing
// here is virtual and nothing allocates.
#pragma once

#include <algorithm>
#include <cmath>
#include <variant>

#include "partflow/contact/contact_geometry.hpp"
#include "partflow/contact/normal_laws.hpp"
#include "partflow/contact/tangential.hpp"

namespace partflow {

/// Normal dashpot F_d = -f C_n v_n with C_n = 2 zeta_n sqrt(m_eff k). With
/// m_eff the reduced mass of the pair this gives, for the linear law, the
/// binary restitution e = exp(-pi zeta_n / sqrt(1 - zeta_n^2)) (Babic eq 7)
/// and the contact time t_c = pi / sqrt((k/m_eff)(1 - zeta_n^2)) (Babic eq 8
/// with m_eff = m/2; Campbell eqs 2.1-2.2).
struct ViscousDashpot {
  double damping_ratio;  // zeta_n
  /// C_n from sqrt(m_eff k), which the force driver caches per pair.
  double coefficient_from_scale(double damping_scale) const { return 2.0 * damping_ratio * damping_scale; }
  double coefficient(double effective_mass, double stiffness) const {
    return coefficient_from_scale(std::sqrt(effective_mass * stiffness));
  }
};

/// zeta_n from the binary restitution e (Babic eq 7).
inline double damping_ratio_from_restitution(double restitution) {
  const double l = std::log(restitution);
  return -l / std::sqrt(pi * pi + l * l);
}

/// How the normal spring force is formed (Babic et al. 1990 eq 4 variants).
enum class NormalSpring {
  overlap,      // f k delta: the spring is at rest when the surfaces touch
  incremental,  // Babic eq 4, F_n accumulated from K_n ndot dt from the first step of contact:
                // k (delta - delta_onset), with delta_onset the overlap first detected
};

/// Where the contact force acts for the torques (contact.torque_arm; the
/// order is that of its choices, io/config_keys.cpp).
enum class TorqueArm {
  radius,         // arm R_i n from i and -R_j n from j (Babic et al. 1990 eq 2's lever arm R;
                  // LAMMPS gran/hooke/history)
  contact_point,  // arm (R_i - delta/2) n and -(R_j - delta/2) n: the middle of the overlap
                  // on the line of centres, one point for both particles (LAMMPS pair granular,
                  // dist_to_contact = radi - 0.5 delta)
};

/// The length subtracted from each radius to form the torque arms, per unit
/// overlap: 0 for TorqueArm::radius, 1/2 for TorqueArm::contact_point. A
/// number rather than a branch, so that the kernel's torque line is the same
/// for both (R - 0 delta = R exactly: the radius arm stays bit for bit).
constexpr double arm_shift_per_overlap(TorqueArm a) { return a == TorqueArm::contact_point ? 0.5 : 0.0; }

template <NormalLaw Normal>
struct ContactLaw {
  Normal normal;
  ViscousDashpot damping;
  SpringSlider tangential;
  NormalSpring spring_form = NormalSpring::overlap;
  bool tensile_normal_force = true;  // false: F_n = max(F_n, 0), no dashpot pull at separation
  // The torque arms are R_i - arm_shift delta and R_j - arm_shift delta
  // (arm_shift_per_overlap(TorqueArm)); the force kernel applies them.
  double arm_shift = 0.0;

  /// The length by which both torque arms are shorter than the radii at this overlap.
  double torque_arm_shift(double overlap) const { return arm_shift * overlap; }

  /// sqrt(m_eff k) of a pair of reduced mass m_eff: both dashpots scale
  /// with it (ContactGeometry::damping_scale; the force driver caches it
  /// per listed pair, since masses do not change during a run).
  double damping_scale(double effective_mass) const { return std::sqrt(effective_mass * normal.stiffness); }

  /// Measure = true also fills the energies and dissipation rates of the
  /// pair (sampling steps); false computes only the force and the history.
  template <bool Measure = true, int Dim>
  [[gnu::always_inline]] inline ContactForce<Dim> evaluate(const ContactGeometry<Dim>& g, double dt,
                                                           Vec<Dim>& spring) const {
    // Only sampling steps read the energy and power fields: zeroing the
    // whole struct on every contact cost a `rep stos` per pair.
    ContactForce<Dim> out;
    if constexpr (Measure) out = ContactForce<Dim>{};
    const double f = normal.factor(g.overlap, g.contact_diameter);
    const double k = normal.stiffness;
    const double compression = spring_form == NormalSpring::overlap ? g.overlap : g.overlap - g.onset_overlap;
    const double spring_force = f * k * compression;
    const double cn = f * damping.coefficient_from_scale(g.damping_scale);
    double fn = spring_force - cn * g.normal_velocity;
    fn = tensile_normal_force ? fn : std::max(fn, 0.0);
    out.normal_spring_force = spring_force;
    out.normal_force = fn;
    if constexpr (Measure) {
      out.normal_damping_power = cn * g.normal_velocity * g.normal_velocity;
      // The energy stored in the spring that acts: for the incremental form
      // (Babic eq 4) the spring is at rest at the onset overlap, so its
      // energy is 1/2 f k (delta - delta_onset)^2 (exact for the linear law,
      // f = 1; for f(delta) it is the energy of the spring frozen at this f).
      out.normal_potential_energy = spring_form == NormalSpring::overlap
                                        ? normal.elastic_energy(g.overlap, g.contact_diameter)
                                        : 0.5 * f * k * compression * compression;
    }
    // The force that caps the tangential one (SpringSlider clips it at 0):
    // Babic eq A22's spring part, the total, or the total's magnitude.
    const double limit = tangential.limit == FrictionLimit::elastic ? spring_force
                         : tangential.limit == FrictionLimit::total ? fn
                                                                    : std::abs(fn);
    const Vec<Dim> ft = tangential.template evaluate<Measure>(g, f, limit, dt, spring, out);
    out.force = fn * g.normal + ft;
    return out;
  }
};

/// The run-time choice among the laws, resolved once per step by std::visit.
using AnyContactLaw = std::variant<ContactLaw<LinearSpring>, ContactLaw<HertzSpring>, ContactLaw<PowerSpring>>;

}  // namespace partflow
