// Normal elastic laws. Each is a value type holding its coefficients and
// returning the dimensionless factor f(delta/d) that multiplies every
// force of the contact (seed 000, slide "contact model": F_n = f (k_n delta n
// - gamma_n m_eff v_n), F_t = f (-k_t u_t - gamma_t m_eff v_t)), and the
// elastic energy stored at a given overlap.
#pragma once

#include <cmath>
#include <concepts>

namespace partflow {

template <class L>
concept NormalLaw = requires(const L law, double overlap, double diameter) {
  { law.stiffness } -> std::convertible_to<double>;
  { law.factor(overlap, diameter) } -> std::convertible_to<double>;
  { law.elastic_energy(overlap, diameter) } -> std::convertible_to<double>;
};

/// Hookean spring F = k delta (Babic et al. 1990 eq 4 integrated; Campbell
/// 2002 eq 6.1): f = 1.
struct LinearSpring {
  double stiffness;
  static constexpr double factor(double, double) { return 1.0; }
  double elastic_energy(double overlap, double) const { return 0.5 * stiffness * overlap * overlap; }
};

/// Hertzian spring F = k sqrt(delta/d) delta (seed 000 with f =
/// sqrt(delta/d); Silbert et al. 2001; Campbell 2002 eq 6.2 with k_H =
/// k / sqrt(d)).
struct HertzSpring {
  double stiffness;
  static double factor(double overlap, double diameter) { return std::sqrt(overlap / diameter); }
  double elastic_energy(double overlap, double diameter) const {
    return stiffness * factor(overlap, diameter) * overlap * overlap / 2.5;
  }
};

/// Power law F = k0 delta^n (Campbell 2002 eq 6.3), written as k (delta/d)^(n-1)
/// delta with k = k0 d^(n-1), so that k/(rho d^3 gammadot^2) is Campbell's
/// k0/(rho d^(4-n) gammadot^2) (eq 6.8). The dashpot is scaled by the same
/// f = (delta/d)^(n-1), as for Hertz: docs/theory.md says why.
struct PowerSpring {
  double stiffness;
  double exponent;
  double factor(double overlap, double diameter) const { return std::pow(overlap / diameter, exponent - 1.0); }
  double elastic_energy(double overlap, double diameter) const {
    return stiffness * factor(overlap, diameter) * overlap * overlap / (exponent + 1.0);
  }
};

}  // namespace partflow
