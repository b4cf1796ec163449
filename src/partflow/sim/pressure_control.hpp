// sim/pressure_control: a simple-shear cell whose height L_y (the gradient
// direction) follows a target normal stress tau_yy (docs/theory.md,
// "Pressure-controlled shear"). It owns the controller law, the affine
// rescaling of y that keeps the Lees-Edwards images consistent, the tau_yy
// it acts on (measured after every force pass) and its checkpoint state.
// Simulation calls it at two points of the step; it must not read the
// configuration (run/plan.cpp derives PressureControlSettings).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/core/byte_stream.hpp"
#include "partflow/neighbor/neighbor_list.hpp"
#include "partflow/particles/particle_data.hpp"
#include "partflow/sim/pair_kernel.hpp"

namespace partflow {

/// The controller's parameters in engine units (run/plan.cpp).
struct PressureControlSettings {
  double target = 0.0;  // tau_yy to hold (force/length in 2D, force/area in 3D); 0: the cell is fixed
  double rate = 0.0;    // gammadot / T, T = shear.pressure_time: the largest |d ln L_y / dt|
  bool enabled() const { return target > 0.0; }
};

/// The controller law (docs/theory.md, "Pressure-controlled shear"):
///   d ln L_y / dt = (gammadot / T) clamp(tau_yy / p - 1, -1, 1),
/// the first-order form L_y' = L_y (tau_yy - p) / (p t_c) with t_c = T / gammadot.
/// - Linear in tau_yy: a bounded L_y has d ln L_y / dt = 0 on average, so
///   the time average of tau_yy is p exactly, however large its
///   fluctuations (a form nonlinear in tau_yy, (tau - p)/(tau + p) or
///   ln(tau/p), holds a biased average instead: measured +7% at N = 30).
/// - Relative error: the gain does not depend on the stress unit or the
///   stiffness. Near the target the relaxation rate is gammadot K / T with
///   K = -d ln tau_yy / d ln L_y; per step gammadot dt K / T stays below
///   ~0.05 / T for every k*, because dt = T_bc / 50 and the stiffest
///   response, elastic, is K ~ d / delta <~ 1 / (gammadot T_bc).
/// - The clamp bounds |d ln L_y / dt| by gammadot / T: tau_yy = 0 (a dilute
///   transient) or a stress spike (a start far above the target) move the
///   cell no faster than that. It is inactive while 0 <= tau_yy <= 2p,
///   where the average above is exact.
inline double height_strain_rate(double tau_yy, double target, double rate) {
  return rate * std::clamp(tau_yy / target - 1.0, -1.0, 1.0);
}

/// tau_yy of the state after a force pass, compression positive, as a
/// sample would report it (measure/observables.hpp): the contact sum
/// r_y F_y over touching pairs (r = x_j - x_i, F on j) plus the streaming
/// sum m v_y^2 (the imposed flow has no y component), over the cell volume.
template <int Dim>
double normal_stress_yy(const ParticleData<Dim>& p, const LeesEdwardsBox<Dim>& box, const NeighborList<Dim>& nl,
                        const PairForce<Dim>* pair_force) {
  double flux = 0.0;
  for (std::size_t k = 0; k < nl.pairs(); ++k) {
    if (!nl.in_contact[k]) continue;
    Vec<Dim> r = p.position[nl.partner[k]] - p.position[nl.first[k]];
    double image_vx;
    box.minimum_image(r, image_vx);
    flux += r[1] * pair_force[k].on_partner[1];
  }
  for (std::size_t i = 0; i < p.size(); ++i) flux += p.mass[i] * p.velocity[i][1] * p.velocity[i][1];
  return flux / box.volume();
}

/// Change L_y by `factor`, moving every particle affinely, y -> factor y
/// (the cell centre L_y / 2, where the imposed velocity is zero, maps to
/// the new centre). Each particle keeps its velocity relative to the imposed
/// profile, v_x - gammadot (y - L_y/2), so v_x gains gammadot (factor - 1)
/// (y - L_y/2). x and the Lees-Edwards offset are untouched: a pair
/// through the image layer maps to (r_x, factor r_y) with the relative
/// velocity of the new profile, exactly as a pair inside the cell does.
template <int Dim>
void rescale_height(ParticleData<Dim>& p, LeesEdwardsBox<Dim>& box, double factor) {
  const double g = box.shear_rate(), half = 0.5 * box.length(1);
  box.set_height(factor * box.length(1));
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i][0] += g * (factor - 1.0) * (p.position[i][1] - half);
    p.position[i][1] *= factor;
    box.wrap(p.position[i], p.velocity[i]);  // factor y can round onto the new L_y
  }
}

template <int Dim>
class PressureController {
 public:
  PressureController() = default;
  /// min_height: the smallest L_y the engine can run (twice the interaction range).
  PressureController(const PressureControlSettings& s, double min_height, const LeesEdwardsBox<Dim>& box)
      : settings_(s), min_height_(min_height), height_at_build_(box.length(1)) {}

  bool enabled() const { return settings_.enabled(); }
  const PressureControlSettings& settings() const { return settings_; }
  /// tau_yy at the last force pass, engine units.
  double measured_stress() const { return measured_; }

  /// One step of the controller, between the drift and the neighbor-list
  /// check: the rate from the tau_yy of the previous force pass.
  void adjust(ParticleData<Dim>& p, LeesEdwardsBox<Dim>& box, double dt) {
    const double factor = 1.0 + height_strain_rate(measured_, settings_.target, settings_.rate) * dt;
    if (factor * box.length(1) < min_height_)
      throw std::runtime_error("pressure control: the cell height L_y would fall to " +
                               std::to_string(factor * box.length(1)) + ", below twice the interaction range " +
                               std::to_string(min_height_) +
                               "; shear.pressure is too high for this many particles (use more particles)");
    rescale_height(p, box, factor);
  }
  void measure(const ParticleData<Dim>& p, const LeesEdwardsBox<Dim>& box, const NeighborList<Dim>& nl,
               const PairForce<Dim>* pair_force) {
    measured_ = normal_stress_yy(p, box, nl, pair_force);
  }

  /// |L_y / L_y(last build) - 1| for the neighbor-list criterion (0 when off).
  double box_strain_since_build(const LeesEdwardsBox<Dim>& box) const {
    return enabled() ? std::abs(box.length(1) / height_at_build_ - 1.0) : 0.0;
  }
  void list_built(const LeesEdwardsBox<Dim>& box) { height_at_build_ = box.length(1); }

  /// The state beyond the box (which Simulation saves): the last tau_yy
  /// and the height at the last list build.
  void save(ByteWriter& w) const {
    w.value(measured_);
    w.value(height_at_build_);
  }
  void load(ByteReader& r) {
    measured_ = r.value<double>();
    height_at_build_ = r.value<double>();
    if (!(height_at_build_ > 0.0)) r.fail("pressure control: cell height");
  }

 private:
  PressureControlSettings settings_;
  double min_height_ = 0.0;
  double measured_ = 0.0;
  double height_at_build_ = 0.0;
};

}  // namespace partflow
