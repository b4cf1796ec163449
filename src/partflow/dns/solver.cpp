#include "partflow/dns/solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace partflow::dns {

namespace {

// Wray (1986) low-storage RK3 as in Spalart, Moser & Rogers (1991) eq 15.
constexpr std::array<double, 3> rk_gamma{8.0 / 15.0, 5.0 / 12.0, 3.0 / 4.0};
constexpr std::array<double, 3> rk_zeta{0.0, -17.0 / 60.0, -5.0 / 12.0};

/// Forcing band of the mirror scheme: interior nodes this deep (in h) or less are mirrored.
constexpr double mirror_band = 1.5;

double norm(const std::array<double, 3>& d) { return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]); }

}  // namespace

Solver::Solver(const Grid& grid, const SphereAssembly& spheres, const SolverSettings& settings,
               const Communicator& comm)
    : grid_(decompose(grid, comm)),  // first: a decomposition the grid does not allow throws before any work
      spheres_(spheres),
      settings_(settings),
      comm_(comm),
      poisson_(grid_, comm),
      u_(grid_),
      rhs_(grid_),
      rhs_prev_(grid_),
      work_(grid_),
      pressure_(grid_.field()),
      scratch_(grid_.field()) {
  if (!spheres_.centres.empty())
    for (int a = 0; a < 3; ++a)
      if (std::abs(grid_.length(a) - spheres_.box) > 1e-9 * spheres_.box)
        throw std::invalid_argument("the sphere box and the grid box differ");
  // Points beyond the forcing band would reach past the ghost planes of a slab (3 h: parallel.hpp).
  static_assert(2.0 * mirror_band <= ghost_planes);
  if (!(settings_.mirror_distance >= 0.0 && settings_.mirror_distance <= mirror_band))
    throw std::invalid_argument("mirror_distance " + std::to_string(settings_.mirror_distance) +
                                " is outside 0 <= mirror_distance <= 1.5 (the forcing band, in h)");
  force_.assign(spheres_.centres.size(), {0, 0, 0});
  if (!spheres_.centres.empty()) fluid_fraction_ = 1.0 - spheres_.solid_fraction();
  build_forcing();
}

void Solver::build_forcing() {
  const double R = spheres_.radius();
  const double h = grid_.h;
  for (int c = 0; c < 3; ++c) {
    fluid_[c].assign(grid_.storage(), 1);
    forced_[c].clear();
    for (int k = grid_.k_begin(); k < grid_.k_end(); ++k)  // the nodes this rank owns (all in serial)
      for (int j = 0; j < grid_.n[1]; ++j)
        for (int i = 0; i < grid_.n[0]; ++i) {
          const auto x = grid_.position(c, i, j, k);
          for (std::size_t p = 0; p < spheres_.centres.size(); ++p) {
            const auto d = spheres_.displacement(x, p);
            const double r = norm(d);
            if (r >= R) continue;
            ForcedNode f;
            f.node = static_cast<std::uint32_t>(grid_.index(i, j, k));
            f.particle = static_cast<std::int32_t>(p);
            fluid_[c][f.node] = 0;
            if (settings_.ib == ImmersedBoundary::mirror && R - r < mirror_band * h && r > 0.0) {
              // Mirror point r_m = 2R - r on the same ray (PUReIBM's reversed interior velocity).
              f.mirrored = true;
              std::array<double, 3> xm{};
              // At least mirror_distance h outside (header), with u_d scaled by depth / distance.
              const double depth = R - r, distance = std::max(depth, settings_.mirror_distance * h);
              const double scale = distance == depth ? (2.0 * R - r) / r : (R + distance) / r;
              for (int a = 0; a < 3; ++a) xm[a] = spheres_.centres[p][a] + d[a] * scale;
              const Stencil st = trilinear(grid_, c, xm);
              // The stencil's planes must be stored here (ghost width, parallel.hpp).
              const int base = static_cast<int>(std::floor(xm[2] / h - (c == 2 ? 0.0 : 0.5)));
              if (!grid_.stores_plane(base) || !grid_.stores_plane(base + 1))
                throw std::logic_error("mirror stencil of plane " + std::to_string(k) + " reaches plane " +
                                       std::to_string(base) + ", beyond the ghost width " +
                                       std::to_string(grid_.ghost));
              const double profile = depth / distance;  // 1 for the pure mirror point
              f.weight_sum = 0.0;
              for (int corner = 0; corner < 8; ++corner) {
                f.stencil[corner] = static_cast<std::uint32_t>(st.node[corner]);
                f.weight[corner] = profile * st.weight[corner];
                f.weight_sum += f.weight[corner];
              }
              if (distance == depth) f.weight_sum = 1.0;  // exactly: the pure mirror's shift is the shift itself
            }
            forced_[c].push_back(f);
            break;
          }
        }
    fluid_count_[c] = static_cast<std::size_t>(
        std::count(fluid_[c].begin() + grid_.owned_begin(), fluid_[c].begin() + grid_.owned_end(), 1));
    fluid_count_[c] = static_cast<std::size_t>(comm_.sum(static_cast<double>(fluid_count_[c])));
  }
}

double Solver::stable_dt() const {
  // Crank-Nicolson is unconditionally stable for the viscous term; viscous_number then only sets the step.
  double dt = settings_.nu > 0 ? settings_.viscous_number * grid_.h * grid_.h / settings_.nu : HUGE_VAL;
  if (settings_.convection) {
    double speed = 0.0;
    for (int c = 0; c < 3; ++c) {
      double m = 0.0;
      for (std::size_t n = grid_.owned_begin(); n < grid_.owned_end(); ++n) m = std::max(m, std::abs(u_.c[c][n]));
      speed += comm_.max(m);
    }
    // The controller's target sets the speed scale before the flow develops.
    speed = std::max(speed, norm(settings_.target_mean));
    if (speed > 0.0) dt = std::min(dt, settings_.cfl * grid_.h / speed);
  }
  return dt;
}

void Solver::step(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("time step must be positive and finite");
  g_step_ = {0, 0, 0};
  std::fill(pressure_.begin(), pressure_.end(), 0.0);
  for (auto& f : force_) f = {0, 0, 0};
  for (int c = 0; c < 3; ++c) forcing_[c].assign(forced_[c].size(), 0.0);
  for (int s = 0; s < 3; ++s) substage(dt, rk_gamma[s], rk_zeta[s], s == 0);
  // Each rank forced its own nodes: the particle forces are the sums of the ranks' parts.
  if (!force_.empty()) comm_.sum(force_.front().data(), 3 * force_.size());
  time_ += dt;
  ++steps_;
}

void Solver::substage(double dt, double gamma, double zeta, bool first) {
  const double alpha = gamma + zeta;
  const double adt = alpha * dt;
  const double nu = settings_.nu;
  // Explicit right-hand side H = -N(u) + nu L u (Crank-Nicolson: H = -N(u), the viscous term below).
  const bool implicit = settings_.viscous == ViscousScheme::crank_nicolson;
  // u_'s ghost planes are current here (refreshed after every projection); the loops run over the
  // owned part [b, e) of each field (all of it in serial).
  const std::size_t b = grid_.owned_begin(), e = grid_.owned_end();
  if (settings_.convection) convection(grid_, u_, rhs_);
  for (int c = 0; c < 3; ++c) {
    Field& r = rhs_.c[c];
    if (implicit) {
      if (settings_.convection) {
        for (std::size_t n = b; n < e; ++n) r[n] = -r[n];
      } else {
        std::fill(r.begin(), r.end(), 0.0);
      }
      continue;
    }
    laplacian(grid_, u_.c[c], scratch_);
    if (settings_.convection) {
      for (std::size_t n = b; n < e; ++n) r[n] = nu * scratch_[n] - r[n];
    } else {
      for (std::size_t n = b; n < e; ++n) r[n] = nu * scratch_[n];
    }
  }
  const double cell_volume = grid_.h * grid_.h * grid_.h;
  for (int c = 0; c < 3; ++c) {
    Field& a = work_.c[c];
    const Field& uc = u_.c[c];
    const Field& r = rhs_.c[c];
    const Field& rp = rhs_prev_.c[c];
    const double gdt = gamma * dt, zdt = first ? 0.0 : zeta * dt;
    for (std::size_t n = b; n < e; ++n) a[n] = uc[n] + gdt * r[n] + zdt * rp[n];
    if (implicit) {
      // Crank-Nicolson over the substage (SMR91 eq 15, alpha_k = beta_k = (gamma_k + zeta_k)/2):
      // (1 - (alpha dt nu / 2) L) a = u + gamma dt H + zeta dt H_prev + (alpha dt nu / 2) L u, solved by FFT.
      // The forcing and the projection below then act on this predictor, as in the explicit scheme (a
      // fractional step: the steady state depends on dt, docs/dns.md).
      laplacian(grid_, uc, scratch_);
      const double half = 0.5 * adt * nu;
      for (std::size_t n = b; n < e; ++n) a[n] += half * scratch_[n];
      poisson_.helmholtz(a, half);
    }
  }
  comm_.exchange(grid_, work_);  // the mirror stencils read the predictor across the slab boundary
  // Forcing and projection, repeated `forcing_iterations` times (multi-direct
  // forcing in the sense of Luo et al. 2007 / Breugem 2012: each pass forces the
  // solid nodes of the projected field again, so the no-slip error left by the
  // projection shrinks with every pass).
  for (int pass = 0; pass < settings_.forcing_iterations; ++pass) {
    for (int c = 0; c < 3; ++c) {
      Field& a = work_.c[c];
      // Desired velocities before the mean-gradient shift s = alpha dt g (the
      // shift adds -weight_sum s to each: -s at a pure mirror node, whose weights sum to 1).
      const auto& forced = forced_[c];
      desired_.resize(forced.size());
      for (std::size_t m = 0; m < forced.size(); ++m) {
        double v = 0.0;
        if (forced[m].mirrored)
          for (int q = 0; q < 8; ++q) v -= forced[m].weight[q] * a[forced[m].stencil[q]];
        desired_[m] = v;
      }
      double shift = 0.0;
      if (settings_.hold_mean) {
        // Superficial velocity after forcing = target (header): (1 - phi) sum_fluid (a + s) / N_f = U.
        shift = superficial_shortfall(a, c);
      } else if (pass == 0) {
        shift = adt * settings_.fixed_gradient[c];
      }
      for (std::size_t n = b; n < e; ++n) a[n] += shift;
      g_step_[c] += alpha * shift / adt;
      // Direct forcing on the solid nodes: f = (u_d - a) / (alpha dt); the particle feels -rho f h^3.
      for (std::size_t m = 0; m < forced.size(); ++m) {
        const double d = forced[m].mirrored ? desired_[m] - forced[m].weight_sum * shift : 0.0;
        const double f = (d - a[forced[m].node]) / adt;
        a[forced[m].node] = d;
        force_[forced[m].particle][c] -= alpha * settings_.rho * f * cell_volume;
        forcing_[c][m] += alpha * f;
      }
    }
    comm_.exchange(grid_, work_);                    // the forced nodes next to the slab boundary enter the divergence
    project(grid_, poisson_, work_, scratch_, adt);  // phi's ghosts are refreshed by the solve
    comm_.exchange(grid_, work_);                    // for the next pass or substage (and u_ after the step)
    if (settings_.hold_mean) {
      // The projection moved momentum between solid and fluid nodes, so the superficial velocity is
      // off its target by a small amount; a uniform velocity delta (divergence free: the projection
      // stands) puts it back exactly, and is part of the mean pressure gradient of the substage. The
      // solid nodes' share of it is removed, and counted in the force, by the next forcing.
      for (int c = 0; c < 3; ++c) {
        Field& a = work_.c[c];
        const double delta = superficial_shortfall(a, c);
        for (double& x : a) x += delta;  // ghost planes included: they stay current
        g_step_[c] += alpha * delta / adt;
      }
    }
    // RK-weighted like g: sum_s alpha_s p_s is the pressure that balances the step's weighted
    // right-hand side at the fluid nodes (the substages' p_s and g_s differ at steady state,
    // because each projection moves momentum between solid and fluid nodes).
    for (std::size_t n = 0; n < pressure_.size(); ++n) pressure_[n] += alpha * scratch_[n];
  }
  std::swap(u_, work_);
  std::swap(rhs_, rhs_prev_);
}

std::array<double, 3> Solver::volume_mean() const {
  std::array<double, 3> m{};
  for (int c = 0; c < 3; ++c) {
    double s = 0.0;
    for (std::size_t n = grid_.owned_begin(); n < grid_.owned_end(); ++n) s += u_.c[c][n];
    m[c] = comm_.sum(s) / static_cast<double>(grid_.cells());
  }
  return m;
}

double Solver::fluid_sum(const Field& f, int c) const {
  double s = 0.0;
  const auto& mask = fluid_[c];
  for (std::size_t n = grid_.owned_begin(); n < grid_.owned_end(); ++n) s += mask[n] ? f[n] : 0.0;
  return comm_.sum(s);  // each rank's part, added in rank order (parallel.hpp)
}

double Solver::superficial_shortfall(const Field& a, int c) const {
  const double fluid_nodes = static_cast<double>(fluid_count_[c]);
  return (settings_.target_mean[c] * fluid_nodes / fluid_fraction_ - fluid_sum(a, c)) / fluid_nodes;
}

std::array<double, 3> Solver::superficial_velocity() const {
  std::array<double, 3> m{};
  for (int c = 0; c < 3; ++c) m[c] = fluid_fraction_ * fluid_sum(u_.c[c], c) / static_cast<double>(fluid_count_[c]);
  return m;
}

double Solver::max_solid_velocity() const {
  double m = 0.0;
  for (int c = 0; c < 3; ++c)
    for (const auto& f : forced_[c])
      if (!f.mirrored) m = std::max(m, std::abs(u_.c[c][f.node]));
  return comm_.max(m);
}

}  // namespace partflow::dns
