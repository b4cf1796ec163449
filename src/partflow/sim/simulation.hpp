// sim/ owns the time integration of one simple-shear system: particles, a
// Lees-Edwards box, the neighbor list and a contact law, built from derived
// coefficients (EngineSettings, ContactCoefficients), never from the
// configuration; run/prepare derives those once. It advances the state
// step by step (velocity Verlet) and fills measure/'s instantaneous sample
// on sampling steps. It must not read input or write files.
//
// Data flow of one step (ARCHITECTURE.md): half kick -> drift (+ non-affine
// displacement) -> Lees-Edwards advance and wrap -> growth -> neighbor
// rebuild if the skin is used up (with spatial sorting) -> fused force pass
// (threads own particle ranges; forces on partners owned by a later thread
// go through the pair-force buffer after one barrier) -> half kick.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "partflow/box/boundary.hpp"
#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/contact/contact_law.hpp"
#include "partflow/measure/observables.hpp"
#include "partflow/neighbor/neighbor_list.hpp"
#include "partflow/particles/particle_data.hpp"
#include "partflow/sim/pair_kernel.hpp"
#include "partflow/sim/pressure_control.hpp"
#include "partflow/sim/simd_force_pass.hpp"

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
                                             const Vec<Dim>& r, double image_vx) {
  Vec<Dim> dv = p.velocity[j] - p.velocity[i];
  dv[0] += image_vx;
  const Spin<Dim> spin_sum = p.radius[i] * p.angular_velocity[i] + p.radius[j] * p.angular_velocity[j];
  ContactGeometry<Dim> g =
      contact_geometry(r, dv, spin_sum, p.radius[i] + p.radius[j], 0.25 * (1.0 / p.radius[i] + 1.0 / p.radius[j]));
  return g;
}

/// What the integrator needs beyond the contact law, in engine units.
struct EngineSettings {
  double dt = 0.0;
  std::int64_t grow_steps = 0;           // > 0: radii grow from half size over this many steps (random-grow)
  std::int64_t solidlike_age_steps = 0;  // contacts older than this and not sliding are solidlike
  double skin = 0.0;                     // neighbor-list skin, absolute length
  std::int64_t sort_above = 4096;        // renumber particles in cell order when N >= this
  PressureControlSettings pressure;      // target tau_yy for the cell height (off by default)
  ForceKernel force_kernel = ForceKernel::automatic;  // scalar or SIMD force pass (sim/simd_force_pass.hpp)
};

/// A set-up the engine cannot run (a cell too small for the interaction
/// range, inconsistent arrays). run/prepare checks user input before, with
/// messages in the user's terms; this is the engine's own guard.
class SetupError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};
template <int Dim>
class Simulation {
 public:
  /// The box carries the shear rate (its one source of truth in the engine).
  Simulation(ParticleData<Dim> particles, LeesEdwardsBox<Dim> box, AnyContactLaw law, EngineSettings settings);

  void step();
  /// Advance one step and, if `sample`, fill the instantaneous averages.
  void step(InstantSample<Dim>* sample);

  const ParticleData<Dim>& particles() const { return particles_; }
  ParticleData<Dim>& particles() { return particles_; }
  const LeesEdwardsBox<Dim>& box() const { return box_; }
  const NeighborList<Dim>& neighbors() const { return neighbors_; }
  const AnyContactLaw& law() const { return law_; }
  const EngineSettings& settings() const { return settings_; }
  double dt() const { return settings_.dt; }
  double time() const { return time_; }
  std::int64_t steps_done() const { return step_; }
  /// Events since the last call; resets the counters.
  ContactEvents take_events();
  /// Largest overlap relative to the pair diameter at the last force pass.
  double max_relative_overlap() const { return max_relative_overlap_; }
  /// The cell-height controller (sim/pressure_control.hpp); disabled unless settings().pressure is.
  const PressureController<Dim>& pressure_control() const { return pressure_; }
  /// Whether steps that do not sample run the SIMD force pass (resolved
  /// from EngineSettings::force_kernel, the law and the CPU once).
  bool simd_force_pass() const { return simd_law_.has_value(); }
  /// Choose the force pass again (tests and benchmarks compare the two).
  void set_force_kernel(ForceKernel kernel);

  /// The most overlapping listed pair of the current state (ids and
  /// overlap / pair diameter); for checking a start read from a file.
  struct PairOverlap {
    std::uint32_t first_id = 0, partner_id = 0;
    double relative_overlap = 0.0;
  };
  PairOverlap largest_overlap() const;

  /// Per-pair samples of the last sampling step (valid for neighbors().pairs()).
  const std::vector<PairSample<Dim>>& pair_samples() const { return pair_samples_; }

  /// Everything needed to continue bit-identically (checkpoints): the
  /// particles, box offset, neighbor list with histories, pair forces,
  /// pending events, time and step. The configuration is saved by the caller.
  void save(ByteWriter& w) const;
  /// Throws ByteStreamError on a stream that does not fit (another
  /// dimension, arrays of inconsistent length).
  void load(ByteReader& r);

  /// The touching pairs and their forces as of the last step.
  std::vector<ContactRecord<Dim>> contacts() const;

  /// Total momentum relative to the imposed profile (exactly conserved).
  Vec<Dim> peculiar_momentum() const;
  /// Kinetic (translational + rotational, lab frame) plus elastic energy.
  double mechanical_energy() const;

 private:
  EngineSettings settings_;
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
  std::vector<double> pair_damping_scale_;    // sqrt(m_eff k) per listed pair
  std::vector<double> inverse_radius_;        // 1 / radius, refreshed with the radii
  std::vector<ForceTally> tallies_;           // per thread
  std::vector<ContactBatch<Dim>> batches_;    // per thread
  std::optional<SimdLaw> simd_law_;           // set: the SIMD force pass runs
  std::vector<SimdBatch<Dim>> simd_batches_;  // per thread
  PressureController<Dim> pressure_;

  void cache_pair_coefficients();
  void update_radii();
  void rebuild_if_needed();
  void sort_particles_if_large();
  void refresh_inverse_radii();
  void resolve_force_kernel();
  /// Pair forces and the per-particle force and torque sums.
  template <class Law, bool Measure>
  void compute_forces(const Law& law);
  void compute_forces(bool sample);
};

}  // namespace partflow
