// sim/ owns one simple-shear run: it assembles box, particles, neighbor list
// and contact law from a validated configuration, advances them step by
// step (velocity Verlet), and hands samples to measure/. It must not parse
// input or write files; io/ and cli/ do that.
//
// Data flow of one step (ARCHITECTURE.md): half kick -> drift (+ non-affine
// displacement) -> Lees-Edwards advance and wrap -> growth -> neighbor
// rebuild if the skin is used up -> pair forces (parallel over pairs, into a
// pair buffer) -> gather per particle (parallel, fixed order) -> half kick.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/contact/contact_law.hpp"
#include "partflow/contact/contact_parameters.hpp"
#include "partflow/io/config.hpp"
#include "partflow/measure/observables.hpp"
#include "partflow/neighbor/neighbor_list.hpp"
#include "partflow/particles/particle_data.hpp"
#include "partflow/sim/pair_kernel.hpp"

namespace partflow {

/// One touching pair as of the last force pass (snapshots, pictures).
template <int Dim>
struct ContactRecord {
  std::uint32_t first, partner;
  Vec<Dim> branch;  // x_partner - x_first, minimum image
  Vec<Dim> force;   // on partner; -force on first
};

/// The geometry of a touching pair i, j of p with minimum-image separation
/// r = x_j - x_i and the x velocity image_vx that j's image carries, formed
/// exactly as the force kernel forms it (pair_kernel.hpp); for tests and
/// benchmarks that evaluate one contact at a time. onset_overlap and
/// damping_scale are left to the caller.
template <int Dim>
inline ContactGeometry<Dim> contact_geometry(const ParticleData<Dim>& p, std::uint32_t i, std::uint32_t j,
                                             const Vec<Dim>& r, double image_vx, double effective_mass) {
  Vec<Dim> dv = p.velocity[j] - p.velocity[i];
  dv[0] += image_vx;
  const Spin<Dim> spin_sum = p.radius[i] * p.angular_velocity[i] + p.radius[j] * p.angular_velocity[j];
  ContactGeometry<Dim> g = contact_geometry(r, dv, spin_sum, p.radius[i] + p.radius[j],
                                            0.25 * (1.0 / p.radius[i] + 1.0 / p.radius[j]));
  g.effective_mass = effective_mass;
  return g;
}

template <int Dim>
class Simulation {
 public:
  /// Set up from a validated configuration: initial state, box, contact law.
  explicit Simulation(const RunConfig& config);

  /// Set up from explicit particles and box (tests, file starts).
  Simulation(const RunConfig& config, ParticleData<Dim> particles, LeesEdwardsBox<Dim> box);

  void step();
  /// Advance one step and, if `sample`, fill the instantaneous averages.
  void step(InstantSample<Dim>* sample);

  const ParticleData<Dim>& particles() const { return particles_; }
  ParticleData<Dim>& particles() { return particles_; }
  const LeesEdwardsBox<Dim>& box() const { return box_; }
  const NeighborList<Dim>& neighbors() const { return neighbors_; }
  const DerivedParameters& derived() const { return derived_; }
  const RunConfig& config() const { return config_; }
  double time() const { return time_; }
  std::int64_t steps_done() const { return step_; }
  /// Events since the last call; resets the counters.
  ContactEvents take_events();
  /// Largest overlap relative to the pair diameter at the last force pass.
  double max_relative_overlap() const { return max_relative_overlap_; }

  /// Per-pair samples of the last sampling step (valid for neighbors().pairs()).
  const std::vector<PairSample<Dim>>& pair_samples() const { return pair_samples_; }

  /// Everything needed to continue bit-identically (checkpoints): the
  /// particles, box offset, neighbor list with histories, pair forces,
  /// pending events, time and step. The configuration is saved by the caller.
  void save(CheckpointWriter& w) const;
  void load(CheckpointReader& r);

  /// The touching pairs and their forces as of the last step.
  std::vector<ContactRecord<Dim>> contacts() const;

  /// Total momentum relative to the imposed profile (exactly conserved).
  Vec<Dim> peculiar_momentum() const;
  /// Kinetic (translational + rotational, lab frame) plus elastic energy.
  double mechanical_energy() const;

 private:
  RunConfig config_;
  DerivedParameters derived_;
  LeesEdwardsBox<Dim> box_;
  ParticleData<Dim> particles_;
  NeighborList<Dim> neighbors_;
  AnyContactLaw law_;
  std::vector<PairForce<Dim>> pair_forces_;
  std::vector<PairSample<Dim>> pair_samples_;
  ContactEvents events_;
  double time_ = 0.0;
  std::int64_t step_ = 0;
  double max_relative_overlap_ = 0.0;
  std::int64_t solidlike_age_steps_ = 0;
  std::vector<double> pair_effective_mass_;  // per listed pair, rebuilt with the list
  std::vector<double> pair_damping_scale_;   // sqrt(m_eff k) per listed pair
  std::vector<double> inverse_radius_;       // 1 / radius, refreshed with the radii
  std::vector<ForceTally> tallies_;          // per thread
  std::vector<ContactBatch<Dim>> batches_;   // per thread

  void finish_setup();
  void refuse_overlapping_start() const;
  void cache_pair_coefficients();
  void update_radii();
  void rebuild_if_needed();
  void sort_particles_if_large();
  void refresh_inverse_radii();
  /// Pair forces and the per-particle force and torque sums.
  template <class Law, bool Measure>
  void compute_forces(const Law& law);
  void compute_forces(bool sample);
};

/// Place particles and set velocities as the configuration asks
/// (hexagonal / random-grow / file). Throws ConfigError on impossible set-ups.
template <int Dim>
void make_initial_state(const RunConfig& c, ParticleData<Dim>& p, LeesEdwardsBox<Dim>& box);

}  // namespace partflow
