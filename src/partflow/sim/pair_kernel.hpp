// The force kernel of sim/: from the neighbor list, the particles and the
// contact histories to pair forces and per-particle force and torque sums.
// It owns the order of the work and the data layout of the contact batch;
// the physics of one contact is contact/'s, called once per touching pair.
// It allocates nothing and dispatches nothing at run time: the contact law
// and the Measure variant are template parameters.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>

#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/contact/contact_geometry.hpp"
#include "partflow/core/vec.hpp"
#include "partflow/measure/contact_events.hpp"
#include "partflow/measure/observables.hpp"
#include "partflow/neighbor/neighbor_list.hpp"

namespace partflow {

/// Per-pair force output of the force pass: read back for partners owned by
/// another thread, for snapshots and for checkpoints. Both
/// torques follow from one vector: the arm of i is a_i n and that of j is
/// -a_j n, so T_i = a_i n x (-F) = a_i (F x n) and T_j = a_j (F x n), with
/// a = R (contact.torque_arm = "radius") or a = R - delta/2 ("contact_point";
/// ContactLaw::torque_arm_shift).
template <int Dim>
struct PairForce {
  Vec<Dim> on_partner;  // force F on j; -F acts on i
  // The torque on j divided by R_j: (a_j / R_j) F x n (= F x n for the radius arm).
  Spin<Dim> torque_per_radius;
};

/// What the force pass counts besides forces (one per thread, merged).
struct ForceTally {
  ContactEvents events;
  double max_overlap = 0.0;  // largest overlap / contact diameter
};

/// Inputs and outputs of up to `capacity` touching pairs in structure-of-
/// arrays form, so that the contact-law loop over them vectorises
/// (Simulation::compute_forces).
template <int Dim>
struct ContactBatch {
  static constexpr int capacity = 64;
  static constexpr int spin = spin_components<Dim>;
  std::uint32_t pair[capacity];
  alignas(64) double separation[Dim][capacity];           // x_j - x_i, minimum image
  alignas(64) double velocity_difference[Dim][capacity];  // v_j (+ image velocity) - v_i
  alignas(64) double spin_sum[spin][capacity];            // R_i w_i + R_j w_j
  alignas(64) double spring[Dim][capacity];               // tangential spring, in and out
  alignas(64) double radius_sum[capacity];
  alignas(64) double inverse_diameter[capacity];
  alignas(64) double onset_overlap[capacity];
  alignas(64) double damping_scale[capacity];
  alignas(64) double force[Dim][capacity];  // on j
  alignas(64) double torque_per_radius[spin][capacity];
  alignas(64) double overlap_ratio[capacity];  // overlap / contact diameter
  alignas(64) double arm_shift[capacity];      // R - torque arm, the same for i and j (0 for the radius arm)
  ContactForce<Dim> measured[capacity];        // sampling steps only
};

/// The geometry of a touching pair from its minimum-image separation
/// r = x_j - x_i, velocity difference dv = v_j (+ image velocity) - v_i and
/// spin sum R_i w_i + R_j w_j: Babic et al. 1990 eqs 1-3. The contact
/// points move at v_j - w_j x R_j n and v_i + w_i x R_i n, so their
/// relative velocity is dv - (R_i w_i + R_j w_j) x n. onset_overlap and
/// damping_scale are left to the caller.
template <int Dim>
[[gnu::always_inline]] inline ContactGeometry<Dim> contact_geometry(const Vec<Dim>& r, const Vec<Dim>& dv,
                                                                    const Spin<Dim>& spin_sum, double radius_sum,
                                                                    double inverse_diameter) {
  const double dist = std::sqrt(dot(r, r));
  ContactGeometry<Dim> g;
  g.normal = (1.0 / dist) * r;
  g.overlap = radius_sum - dist;
  g.onset_overlap = 0.0;
  g.damping_scale = 0.0;
  g.contact_diameter = 1.0 / inverse_diameter;
  g.relative_velocity = dv - cross(spin_sum, g.normal);
  g.normal_velocity = dot(g.relative_velocity, g.normal);
  g.tangential_velocity = g.relative_velocity - g.normal_velocity * g.normal;
  return g;
}

/// The arrays the kernel reads and writes, as plain pointers. The kernel
/// copies them into locals first: read through the containers (or through
/// a lambda's captures), every pointer would be reloaded after each store.
template <int Dim>
struct PairKernelArrays {
  const Vec<Dim>* position;
  const Vec<Dim>* velocity;
  const Spin<Dim>* spin;
  const double* radius;
  const double* inverse_radius;
  Vec<Dim>* force;
  Spin<Dim>* torque;
  const std::uint32_t* first;
  const std::uint32_t* partner;
  ContactHistory<Dim>* history;
  std::uint8_t* in_contact;
  PairForce<Dim>* pair_force;
  PairSample<Dim>* pair_sample;  // sampling steps only
  const double* damping_scale;   // sqrt(m_eff k) per listed pair
  LeesEdwardsBox<Dim> box;
  double dt;
  std::int64_t now;  // step index
};

/// Stages 2 and 3 for the `count` contacts gathered in b.
template <bool Measure, int Dim, class Law>
[[gnu::always_inline]] inline void run_batch(const PairKernelArrays<Dim>& a, const Law& law, ContactBatch<Dim>& b,
                                             int count, std::uint32_t owned_end, ForceTally& tally) {
  const double* const radius = a.radius;
  const double* const inverse_radius = a.inverse_radius;
  const std::uint32_t* const first = a.first;
  const std::uint32_t* const partner = a.partner;
  auto* const history = a.history;
  auto* const pair_force = a.pair_force;
  [[maybe_unused]] auto* const pair_sample = a.pair_sample;
  auto* const force = a.force;
  auto* const torque = a.torque;
  [[maybe_unused]] const std::int64_t now = a.now;
  constexpr int S = spin_components<Dim>;
  // Stage 2: no memory access but the batch; the compiler vectorises it.
#pragma GCC ivdep
  for (int c = 0; c < count; ++c) {
    Vec<Dim> r, dv, spring;
    Spin<Dim> spin_sum;
    for (int d = 0; d < Dim; ++d) {
      r[d] = b.separation[d][c];
      dv[d] = b.velocity_difference[d][c];
      spring[d] = b.spring[d][c];
    }
    for (int d = 0; d < S; ++d) spin_sum[d] = b.spin_sum[d][c];
    ContactGeometry<Dim> g = contact_geometry(r, dv, spin_sum, b.radius_sum[c], b.inverse_diameter[c]);
    g.onset_overlap = b.onset_overlap[c];
    g.damping_scale = b.damping_scale[c];
    const ContactForce<Dim> cf = law.template evaluate<Measure>(g, a.dt, spring);
    const Spin<Dim> t = torque_of(cf.force, g.normal);
    for (int d = 0; d < Dim; ++d) {
      b.spring[d][c] = spring[d];
      b.force[d][c] = cf.force[d];
    }
    for (int d = 0; d < S; ++d) b.torque_per_radius[d][c] = t[d];
    b.overlap_ratio[c] = g.overlap * b.inverse_diameter[c];
    b.arm_shift[c] = law.torque_arm_shift(g.overlap);
    if constexpr (Measure) b.measured[c] = cf;
  }
  // Stage 3, in pair order.
  for (int c = 0; c < count; ++c) {
    const std::uint32_t k = b.pair[c];
    const std::uint32_t i = first[k], j = partner[k];
    PairForce<Dim>& out = pair_force[k];
    for (int d = 0; d < Dim; ++d) {
      history[k].tangential_spring[d] = b.spring[d][c];
      out.on_partner[d] = b.force[d][c];
    }
    // Torque arms a = R - shift (PairForce); with the radius arm shift = 0,
    // so R - 0 and 1 - 0 / R are exact and the torques are R (F x n) bit for bit.
    const double shift = b.arm_shift[c];
    const double partner_arm_over_radius = 1.0 - shift * inverse_radius[j];
    Spin<Dim> t;
    for (int d = 0; d < S; ++d) {
      t[d] = b.torque_per_radius[d][c];
      out.torque_per_radius[d] = partner_arm_over_radius * t[d];
    }
    tally.max_overlap = std::max(tally.max_overlap, b.overlap_ratio[c]);
    if constexpr (Measure) {
      Vec<Dim> r;
      for (int d = 0; d < Dim; ++d) r[d] = b.separation[d][c];
      pair_sample[k] = PairSample<Dim>{r, b.radius_sum[c], b.measured[c], now - history[k].contact_start, true};
    }
    force[i] -= out.on_partner;
    torque[i] += (radius[i] - shift) * t;
    // A partner owned by a later thread takes the force from the buffer
    // after the pass (Simulation::compute_forces); with one thread every
    // partner is owned.
    if (j < owned_end) [[likely]] {
      force[j] += out.on_partner;
      torque[j] += radius[j] * out.torque_per_radius;
    }
  }
}

// The pairs are processed in three stages per batch of touching pairs
// (ContactBatch, about 20 kB, stays in L1):
//  1. over the listed pairs, in order: minimum image and distance test;
//     a contact that just ended is closed (rare), a touching pair has its
//     inputs gathered into the batch (structure of arrays);
//  2. over the batch: the contact law (Babic eqs 1-6), no memory access
//     but the batch, a loop the compiler vectorises;
//  3. over the batch: springs back into the histories, pair forces into
//     the buffer, force and torques onto the particles (the partner only
//     if it is below owned_end).
// Within one call, contributions reach each particle in increasing pair index.
template <bool Measure, int Dim, class Law>
void process_pairs(const PairKernelArrays<Dim> a, const Law& law, std::size_t begin, std::size_t end,
                   std::uint32_t owned_end, ContactBatch<Dim>& b, ForceTally& thread_tally) {
  // A local tally: the per-thread tallies sit side by side in memory, and
  // updating them per contact would bounce a shared cache line.
  ForceTally tally = thread_tally;
  const auto* const position = a.position;
  const auto* const velocity = a.velocity;
  const auto* const spin = a.spin;
  const double* const radius = a.radius;
  const double* const inverse_radius = a.inverse_radius;
  const std::uint32_t* const first = a.first;
  const std::uint32_t* const partner = a.partner;
  auto* const history = a.history;
  std::uint8_t* const in_contact = a.in_contact;
  [[maybe_unused]] auto* const pair_sample = a.pair_sample;
  const double* const damping_scale = a.damping_scale;
  const LeesEdwardsBox<Dim> box = a.box;
  const std::int64_t now = a.now;
  constexpr int S = spin_components<Dim>;
  int count = 0;
  for (std::size_t k = begin; k < end; ++k) {
    const std::uint32_t i = first[k], j = partner[k];
    assert(i < j);  // the half list: one writer per history, and i's row is owned by this call
    Vec<Dim> r = position[j] - position[i];
    double image_vx;
    box.minimum_image(r, image_vx);
    const double dist2 = dot(r, r);
    const double rsum = radius[i] + radius[j];
    if (dist2 >= rsum * rsum) {
      if (in_contact[k]) [[unlikely]] {
        ++tally.events.ended;
        const std::int64_t lasted = now - history[k].contact_start;
        tally.events.duration_steps += lasted;
        ++tally.events
              .duration_histogram[std::min<int>(duration_bins - 1, std::bit_width(static_cast<std::uint64_t>(lasted)))];
        history[k] = ContactHistory<Dim>{};
        in_contact[k] = 0;
      }
      if constexpr (Measure) pair_sample[k].touching = false;
      continue;
    }
    ContactHistory<Dim>& h = history[k];
    if (!in_contact[k]) {
      in_contact[k] = 1;
      h = ContactHistory<Dim>{};
      h.contact_start = now;
      h.onset_overlap = rsum - std::sqrt(dist2);
    }
    Vec<Dim> dv = velocity[j] - velocity[i];
    dv[0] += image_vx;
    const Spin<Dim> spin_sum = radius[i] * spin[i] + radius[j] * spin[j];
    b.pair[count] = static_cast<std::uint32_t>(k);
    for (int d = 0; d < Dim; ++d) {
      b.separation[d][count] = r[d];
      b.velocity_difference[d][count] = dv[d];
      b.spring[d][count] = h.tangential_spring[d];
    }
    for (int d = 0; d < S; ++d) b.spin_sum[d][count] = spin_sum[d];
    b.radius_sum[count] = rsum;
    // 1/d = (1/R_i + 1/R_j) / 4 with d = 4 R_i R_j / (R_i + R_j): no division per contact.
    b.inverse_diameter[count] = 0.25 * (inverse_radius[i] + inverse_radius[j]);
    b.onset_overlap[count] = h.onset_overlap;
    b.damping_scale[count] = damping_scale[k];
    if (++count == ContactBatch<Dim>::capacity) {
      run_batch<Measure>(a, law, b, count, owned_end, tally);
      count = 0;
    }
  }
  if (count > 0) run_batch<Measure>(a, law, b, count, owned_end, tally);
  thread_tally = tally;
}

}  // namespace partflow
