// The one place where the user's physical parameters (e, mu, k_star or B or
// k, gammadot, dt_fraction, strain) become the coefficients the engine
// uses. Everything printed at start-up and written to summary.json as
// "derived" comes from here.
#pragma once

#include <cstdint>

#include "partflow/contact/contact_law.hpp"
#include "partflow/io/config.hpp"

namespace partflow {

struct DerivedParameters {
  double mass = 0.0;             // m of a particle of the mean diameter d
  double stiffness = 0.0;        // k (linear: K_n; hertz/power: the k of f(delta/d) k delta)
  double tangential_stiffness = 0.0;  // K_s
  double damping_ratio = 0.0;    // zeta_n (Babic eq 7)
  double damping_coefficient = 0.0;   // C_n of an equal pair, 2 zeta_n sqrt(m/2 k)
  double binary_collision_time = 0.0; // T_bc of an equal pair (Babic eq 8, Campbell eq 2.2)
  double shortest_collision_time = 0.0;  // T_bc of the lightest pair (sets dt when polydisperse)
  double dt = 0.0;
  double B = 0.0;                // gammadot / sqrt(k/m) (Babic section 3.1)
  double k_star = 0.0;           // k / (rho d^Dim gammadot^2) (Campbell section 3; 2D: rho areal)
  std::int64_t total_steps = 0;
  std::int64_t warmup_steps = 0;
  std::int64_t sample_every = 1;
  std::int64_t snapshot_every = 0;  // 0 = no snapshots
  std::int64_t grow_steps = 0;
  double total_strain = 0.0;
};

/// m of a particle of the mean diameter: rho pi d^2/4 (2D) or rho pi d^3/6 (3D).
double mean_particle_mass(const RunConfig& c);

/// Derive every coefficient; `lightest_mass` is the smallest particle mass
/// (equal to the mean-diameter mass unless polydisperse).
DerivedParameters derive_parameters(const RunConfig& c, double lightest_mass);

/// Build the run-time contact law from the configuration and derived values.
AnyContactLaw make_contact_law(const RunConfig& c, const DerivedParameters& d);

}  // namespace partflow
