// Measurements of one PR-DNS state (Tenneti, Garg & Subramaniam 2011;
// Mehrabadi et al. 2015; slides of seed 000 part 1):
//   F      = F_total / (3 pi mu D U),  U = |volume mean of u| = (1 - phi)|<W>|
//            (the superficial velocity; with it F is Zick & Homsy's K);
//   k_f    = (1/2) <u''.u''>_f, R_ij = <u''_i u''_j>_f, b_ij = R_ij/(2 k_f) - delta_ij/3,
//            over the fluid cell centres, u'' = u - <u>_f (components
//            interpolated to the centres); the mean flow is along x, so the
//            frame is already aligned with the mean slip (e_par = e_x);
//   dissipation = 2 mu <I_f S_ij S_ij> (per unit volume of the box; slides,
//            TKE equation), with I_f the fluid volume fraction of each cell
//            (sub-sampled 4^3 per cell) and S_ij from the grid velocities, which
//            inside the surface are the IB's extrapolated ones;
//   discrete energy budget: rho g.U + <u.f_IB> rho = mu <grad_h u : grad_h u>
//            over all nodes, exact at steady state for this scheme (convection
//            and pressure do no work on the periodic MAC grid);
//   Pi     = 18 phi mu F U^2 / D^2 = 18 phi (1 - phi)^2 (mu / D^2) F |<W>|^2 (slides),
//            and the mean-pressure-gradient work rho g.U; at steady state all
//            three agree (the energy budget; the IB work is O(dt)).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "partflow/dns/solver.hpp"

namespace partflow::dns {

struct Sample {
  double time = 0.0;
  std::vector<double> drag;          // F of each particle (component along the mean flow)
  double drag_mean = 0.0;            // mean of `drag`
  std::array<double, 3> gradient{};  // g = -grad<P>/rho_f (per unit mass)
  std::array<double, 3> superficial{};
  std::array<double, 3> fluid_mean{};  // <u>_f over fluid centres
  double k_f = 0.0;
  std::array<std::array<double, 3>, 3> reynolds{};    // R_ij
  std::array<std::array<double, 3>, 3> anisotropy{};  // b_ij
  double dissipation = 0.0;                           // per unit volume
  double pi_drag = 0.0;                               // 18 phi mu F U^2 / D^2
  double pi_work = 0.0;                               // rho g.U
  double ib_power = 0.0;          // rho <u . f_IB> per unit volume (negative: the IB removes energy)
  double grid_dissipation = 0.0;  // mu <grad_h u : grad_h u> over all nodes
  double surface_slip = 0.0;      // max |u| at points on the sphere surfaces / U
};

class FlowStatistics {
 public:
  explicit FlowStatistics(const Solver& s);
  Sample measure(const Solver& s) const;
  /// Integral length scale of the parallel (x) fluctuation along the mean flow (slides):
  /// L_par = (1/R_par(0)) int_0^inf R_par(r) dr, R_par(r) = <u''_par(x) u''_par(x + r e_x)> over pairs of
  /// fluid cell centres; the integral (trapezoid, lags of one cell) runs to the first zero crossing
  /// of R_par or to half the box, whichever comes first.
  double parallel_integral_length(const Solver& s) const;

 private:
  std::vector<std::uint8_t> fluid_centre_;
  std::vector<float> fluid_fraction_;
  std::size_t fluid_centres_ = 0;
  std::vector<std::array<double, 3>> surface_points_;
};

/// Trilinear interpolation of staggered component c at x (periodic).
double interpolate(const Grid& g, const Field& f, int c, const std::array<double, 3>& x);

/// Force on each particle from the stress on a concentric control sphere of radius
/// R_c = R + offset h (a check on the IB force, which comes from the forcing instead).
/// Momentum balance of the fluid shell between the sphere and the control surface at
/// steady state (e.g. Batchelor 1967 section 3.2; the mean-pressure part as in TGS11 eq 8):
///   F = oint_{S_c} (-p' n + mu (grad u + grad u^T) n - rho u (u.n)) dA + rho g (4/3) pi R_c^3,
/// with p' the pressure fluctuation, g = -grad<P>/rho_f acting on the shell fluid and, through
/// the mean pressure, on the particle. Pressure and velocity are trilinear from the grid,
/// velocity gradients central differences of interpolants over +-h/2; the surface is a
/// Fibonacci lattice of `points` points with equal weights. `valid[p]` is false where the
/// control sphere overlaps another sphere or its own periodic image (the balance then does not hold).
struct SurfaceStressForces {
  std::vector<std::array<double, 3>> force;  // N, per particle
  std::vector<bool> valid;
};
SurfaceStressForces surface_stress_forces(const Solver& s, double offset_cells, int points = 4000);

}  // namespace partflow::dns
