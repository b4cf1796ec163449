// Measurements of one PR-DNS state (Tenneti, Garg & Subramaniam 2011;
// Mehrabadi et al. 2015; slides of seed 000 part 1):
//   F      = F_total / (3 pi mu D U),  U = |volume mean of u| = (1 - phi)|<W>|
//            (the superficial velocity; with it F is Zick & Homsy's K);
//   k_f    = (1/2) <u''.u''>_f, R_ij = <u''_i u''_j>_f, b_ij = R_ij/(2 k_f) - delta_ij/3,
//            over the fluid cell centres, u'' = u - <u>_f (components
//            interpolated to the centres), in the grid axes and in the slip frame
//            (e_par = <W>/|<W>|, <W> = <u>_f for fixed spheres; slides: u''_par = u''.e_par,
//            u''_perp = u'' - u''_par e_par; k_par = <u''_par^2>/2, k_perp = <|u''_perp|^2>/2,
//            k_par + k_perp = k_f; slip_frame() gives the basis);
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
  std::vector<double> drag;             // F of each particle (component along the mean flow)
  double drag_mean = 0.0;               // mean of `drag`
  std::array<double, 3> gradient{};     // g = -grad<P>/rho_f (per unit mass)
  std::array<double, 3> superficial{};  // U = (1 - phi) <u>_f over the fluid nodes (Solver::superficial_velocity)
  std::array<double, 3> volume_mean{};  // mean of u over all nodes: what g works on in the discrete budget
  std::array<double, 3> fluid_mean{};   // <u>_f over fluid centres
  double k_f = 0.0;
  std::array<std::array<double, 3>, 3> reynolds{};         // R_ij
  std::array<std::array<double, 3>, 3> anisotropy{};       // b_ij
  std::array<double, 3> e_par{1.0, 0.0, 0.0};              // <u>_f / |<u>_f| (the mean slip direction)
  std::array<std::array<double, 3>, 3> slip_reynolds{};    // R_ab in the slip frame (a, b = par, perp1, perp2)
  std::array<std::array<double, 3>, 3> slip_anisotropy{};  // b_ab in the slip frame
  double dissipation = 0.0;                                // per unit volume
  double pi_drag = 0.0;                                    // 18 phi mu F U^2 / D^2
  double pi_work = 0.0;                                    // rho g.U (work on the fluid phase)
  double pi_work_all_nodes = 0.0;                          // rho g.volume_mean (the discrete budget's)
  double ib_power = 0.0;          // rho <u . f_IB> per unit volume (negative: the IB removes energy)
  double grid_dissipation = 0.0;  // mu <grad_h u : grad_h u> over all nodes
  double surface_slip = 0.0;      // max |u| at points on the sphere surfaces / U
};

class FlowStatistics {
 public:
  explicit FlowStatistics(const Solver& s);
  Sample measure(const Solver& s) const;
  /// Integral length scale of the parallel fluctuation along the mean slip (slides):
  /// L_par = (1/R_par(0)) int_0^inf R_par(r) dr, R_par(r) = <u''_par(x) u''_par(x + r e_par)>,
  /// u''_par = (u - <u>_f).e_par, e_par = <u>_f/|<u>_f|, over fluid cell centres x; the value at
  /// x + r e_par is interpolated trilinearly from the fluid centres of its cell corners only
  /// (normalised by their weight; a pair counts when that weight is >= 1/2), which is exact at
  /// lags on the grid (e_par along an axis). The integral (trapezoid, lags of one cell) runs to the
  /// first zero crossing of R_par or to half the lattice period along e_par, whichever is first.
  double parallel_integral_length(const Solver& s) const;

 private:
  std::vector<std::uint8_t> fluid_centre_;
  std::vector<float> fluid_fraction_;
  std::size_t fluid_centres_ = 0;
  std::vector<std::array<double, 3>> surface_points_;
};

/// The slip frame of a mean slip w (w != 0): rows e_par = w/|w|, e_perp1 = the grid axis least
/// aligned with w made orthogonal to it, e_perp2 = e_par x e_perp1 (right-handed). For w along x it
/// is the grid frame (x, y, z). w = 0 gives the grid frame.
std::array<std::array<double, 3>, 3> slip_frame(const std::array<double, 3>& w);

/// Interparticle length of the slides (seed 000 part 1, "length scale analysis"):
/// L_int = int_0^r_eff rho2(r) dr / int_0^r_eff rho2(r)/r dr, rho2 = n^2 g(r) the pair density of
/// the sphere centres (periodic minimum image). With g(r) = V/(N(N-1)) sum_{i != j} delta(r - r_ij)
/// / (4 pi r^2) both integrals are sums over pairs and the constants cancel, so exactly (no bins)
///   L_int = sum_{r_ij < r_eff} r_ij^-2 / sum_{r_ij < r_eff} r_ij^-3.
/// Returns 0 when no pair is closer than r_eff.
double interparticle_length(const SphereAssembly& s, double r_eff);
/// The radial distribution function g(r) of the sphere centres (minimum image) in `bins` bins of
/// width r_max / bins: counts over the ideal-gas count N (N-1)/V (4/3) pi (r2^3 - r1^3) / 2 per pair.
std::vector<double> pair_correlation(const SphereAssembly& s, double r_max, int bins);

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
