#include "partflow/sim/simulation.hpp"

#include "partflow/core/parallel.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace partflow {

template <int Dim>
Simulation<Dim>::Simulation(const RunConfig& config) : config_(config) {
  make_initial_state<Dim>(config_, particles_, box_);
  finish_setup();
  if (config_.run.initial == InitialState::file) refuse_overlapping_start();
}

template <int Dim>
Simulation<Dim>::Simulation(const RunConfig& config, ParticleData<Dim> particles, LeesEdwardsBox<Dim> box)
    : config_(config), box_(box), particles_(std::move(particles)) {
  finish_setup();
}

template <int Dim>
void Simulation<Dim>::finish_setup() {
  const double lightest = *std::min_element(particles_.mass.begin(), particles_.mass.end());
  derived_ = derive_parameters(config_, lightest);
  law_ = make_contact_law(config_, derived_);
  solidlike_age_steps_ = static_cast<std::int64_t>(
      std::floor(config_.output.solidlike_age * derived_.binary_collision_time / derived_.dt));
  neighbors_.skin = config_.neighbor.skin * config_.system.diameter;
  const double range = NeighborList<Dim>::list_range(particles_, neighbors_.skin);
  for (int a = 0; a < Dim; ++a)
    if (box_.length(a) < 2.0 * range)
      throw ConfigError(config_.source + ": system: the cell side L_" + std::string(1, "xyz"[a]) + " = " +
                        std::to_string(box_.length(a)) + " is shorter than twice the interaction range " +
                        std::to_string(range) + " (largest diameter + neighbor.skin); use more particles or a "
                        "smaller skin");
  update_radii();
  neighbors_.build(particles_, box_, time_);
  cache_pair_coefficients();
  // Initial forces, so that the first half kick uses F(t = 0).
  compute_forces(false);
}

template <int Dim>
void Simulation<Dim>::cache_pair_coefficients() {
  // Masses never change during a run, so each listed pair's reduced mass
  // and sqrt(m_eff k) (both dashpots) are computed once per list build
  // instead of once per contact and step: one division and up to two
  // square roots less per contact, with bit-identical results.
  const std::size_t n = neighbors_.pairs();
  pair_effective_mass_.resize(n);
  pair_damping_scale_.resize(n);
  const auto& m = particles_.mass;
  for (std::size_t k = 0; k < n; ++k) {
    const double me = m[neighbors_.first[k]] * m[neighbors_.partner[k]] / (m[neighbors_.first[k]] + m[neighbors_.partner[k]]);
    pair_effective_mass_[k] = me;
    pair_damping_scale_[k] = std::sqrt(me * derived_.stiffness);
  }
}

template <int Dim>
void Simulation<Dim>::refuse_overlapping_start() const {
  // A file start may hold touching particles (a collision caught in the
  // act), but overlaps beyond 5% of the pair diameter would be released
  // violently at the first step: most likely a unit or diameter mistake.
  constexpr double tolerance = 0.05;
  const auto& p = particles_;
  for (std::size_t k = 0; k < neighbors_.pairs(); ++k) {
    const std::uint32_t i = neighbors_.first[k], j = neighbors_.partner[k];
    Vec<Dim> r = p.position[j] - p.position[i];
    double vx;
    box_.minimum_image(r, vx);
    const double rsum = p.radius[i] + p.radius[j];
    const double overlap = rsum - norm(r);
    const double d = 4.0 * p.radius[i] * p.radius[j] / rsum;
    if (overlap > tolerance * d)
      throw ConfigError(config_.run.initial_file + ": particles " + std::to_string(i) + " and " + std::to_string(j) +
                        " overlap by " + std::to_string(overlap / d) + " of their diameter; at most " +
                        std::to_string(tolerance) + " is allowed in an initial configuration");
  }
}

template <int Dim>
void Simulation<Dim>::refresh_inverse_radii() {
  inverse_radius_.resize(particles_.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) inverse_radius_[i] = 1.0 / particles_.radius[i];
}

template <int Dim>
void Simulation<Dim>::compute_forces(bool sample) {
  std::visit(
      [&](const auto& law) {
        if (sample) compute_forces<std::decay_t<decltype(law)>, true>(law);
        else compute_forces<std::decay_t<decltype(law)>, false>(law);
      },
      law_);
}

template <int Dim>
void Simulation<Dim>::update_radii() {
  if (inverse_radius_.size() != particles_.size()) refresh_inverse_radii();
  if (derived_.grow_steps <= 0) return;
  // Campbell (2002) section 2: inserted at half size, grown while shearing.
  const double s = std::min(1.0, static_cast<double>(step_) / static_cast<double>(derived_.grow_steps));
  const double factor = 0.5 + 0.5 * s;
  for (std::size_t i = 0; i < particles_.size(); ++i) particles_.radius[i] = factor * particles_.final_radius[i];
  refresh_inverse_radii();
}

template <int Dim>
void Simulation<Dim>::step() {
  step(nullptr);
}

template <int Dim>
void Simulation<Dim>::step(InstantSample<Dim>* sample) {
  const double dt = derived_.dt;
  auto& p = particles_;
  const std::size_t n = p.size();
  const double g = box_.shear_rate();
  const double half_ly = 0.5 * box_.length(1);
  parallel_for(n, min_parallel_particles, [&](std::size_t i) {
    const double inv_m = 1.0 / p.mass[i];
    p.velocity[i] += (0.5 * dt * inv_m) * p.force[i];
    p.angular_velocity[i] += (0.5 * dt / p.inertia[i]) * p.torque[i];
    Vec<Dim> drift = dt * p.velocity[i];
    p.position[i] += drift;
    drift[0] -= dt * g * (p.position[i][1] - 0.5 * drift[1] - half_ly);
    p.nonaffine_displacement[i] += drift;
  });
  box_.advance(dt);
  time_ += dt;
  ++step_;
  for (std::size_t i = 0; i < n; ++i) box_.wrap(p.position[i], p.velocity[i]);
  update_radii();
  rebuild_if_needed();
  compute_forces(sample != nullptr);
  parallel_for(n, min_parallel_particles, [&](std::size_t i) {
    p.velocity[i] += (0.5 * dt / p.mass[i]) * p.force[i];
    p.angular_velocity[i] += (0.5 * dt / p.inertia[i]) * p.torque[i];
  });
  if (sample) {
    *sample = InstantSample<Dim>{};
    sample->time = time_;
    sample->strain = g * time_;
    accumulate_particles(p, box_, *sample);
    accumulate_contacts(pair_samples_, neighbors_.pairs(), solidlike_age_steps_, *sample);
    normalise(*sample, box_.volume());
  }
}

template <int Dim>
void Simulation<Dim>::rebuild_if_needed() {
  if (neighbors_.needs_rebuild(particles_, box_.shear_rate(), time_)) {
    neighbors_.build(particles_, box_, time_);
    cache_pair_coefficients();
  }
}

template <int Dim>
template <class Law, bool Measure>
void Simulation<Dim>::compute_forces(const Law& law) {
  const std::size_t npairs = neighbors_.pairs();
  if (pair_forces_.size() < npairs) pair_forces_.resize(npairs + npairs / 4 + 16);
  if (Measure && pair_samples_.size() < npairs) pair_samples_.resize(npairs + npairs / 4 + 16);
  // Everything the kernels touch is read through local pointers and a
  // local copy of the box: through references to the containers the
  // compiler must reload each data pointer after every store.
  auto& p = particles_;
  const Vec<Dim>* const position = p.position.data();
  const Vec<Dim>* const velocity = p.velocity.data();
  const Spin<Dim>* const spin = p.angular_velocity.data();
  const double* const radius = p.radius.data();
  const double* const inverse_radius = inverse_radius_.data();
  const std::uint32_t* const first = neighbors_.first.data();
  const std::uint32_t* const partner = neighbors_.partner.data();
  ContactHistory<Dim>* const history = neighbors_.history.data();
  std::uint8_t* const in_contact = neighbors_.in_contact.data();
  PairForce<Dim>* const pair_force = pair_forces_.data();
  PairSample<Dim>* const pair_sample = pair_samples_.data();
  const double* const effective_mass = pair_effective_mass_.data();
  const double* const damping_scale = pair_damping_scale_.data();
  const LeesEdwardsBox<Dim> box = box_;
  const double dt = derived_.dt;
  const std::int64_t now = step_;

  // The pairs are processed in three stages per batch of touching pairs
  // (ContactBatch, about 20 kB, stays in L1):
  //  1. over the listed pairs, in order: minimum image and distance test;
  //     a contact that just ended is closed (rare), a touching pair has its
  //     inputs gathered into the batch (structure of arrays);
  //  2. over the batch: the contact law (Babic eqs 1-6), no memory access
  //     but the batch, a loop the compiler vectorises (omp simd);
  //  3. over the batch: springs back into the histories, pair forces into
  //     the buffer and, with Scatter, force and torques onto the particles.
  // Contributions reach each particle in increasing pair index either way.
  Vec<Dim>* const force = p.force.data();
  Spin<Dim>* const torque = p.torque.data();
  constexpr int S = spin_components<Dim>;
  const auto run_batch = [=, &law]<bool Scatter>(ContactBatch<Dim>& b, int count, ForceTally& tally) {
#pragma GCC ivdep
    for (int c = 0; c < count; ++c) {
      Vec<Dim> r, dv, spring;
      Spin<Dim> spin_sum;
      for (int a = 0; a < Dim; ++a) {
        r[a] = b.separation[a][c];
        dv[a] = b.velocity_difference[a][c];
        spring[a] = b.spring[a][c];
      }
      for (int a = 0; a < S; ++a) spin_sum[a] = b.spin_sum[a][c];
      const double dist = std::sqrt(dot(r, r));
      ContactGeometry<Dim> g;
      g.normal = (1.0 / dist) * r;
      g.overlap = b.radius_sum[c] - dist;
      g.onset_overlap = b.onset_overlap[c];
      g.effective_mass = b.effective_mass[c];
      g.damping_scale = b.damping_scale[c];
      g.contact_diameter = 1.0 / b.inverse_diameter[c];
      // Babic eq 2: the contact points move at v_j - w_j x R_j n and
      // v_i + w_i x R_i n, so their difference is dv - (R_i w_i + R_j w_j) x n.
      g.relative_velocity = dv - cross(spin_sum, g.normal);
      g.normal_velocity = dot(g.relative_velocity, g.normal);
      g.tangential_velocity = g.relative_velocity - g.normal_velocity * g.normal;
      const ContactForce<Dim> cf = law.template evaluate<Measure>(g, dt, spring);
      const Spin<Dim> t = torque_of(cf.force, g.normal);
      for (int a = 0; a < Dim; ++a) {
        b.spring[a][c] = spring[a];
        b.force[a][c] = cf.force[a];
      }
      for (int a = 0; a < S; ++a) b.torque_per_radius[a][c] = t[a];
      b.overlap_ratio[c] = g.overlap * b.inverse_diameter[c];
      if constexpr (Measure) b.measured[c] = cf;
    }
    for (int c = 0; c < count; ++c) {
      const std::uint32_t k = b.pair[c];
      const std::uint32_t i = first[k], j = partner[k];
      PairForce<Dim>& out = pair_force[k];
      for (int a = 0; a < Dim; ++a) {
        history[k].tangential_spring[a] = b.spring[a][c];
        out.on_partner[a] = b.force[a][c];
      }
      for (int a = 0; a < S; ++a) out.torque_per_radius[a] = b.torque_per_radius[a][c];
      tally.max_overlap = std::max(tally.max_overlap, b.overlap_ratio[c]);
      if constexpr (Measure) {
        Vec<Dim> r;
        for (int a = 0; a < Dim; ++a) r[a] = b.separation[a][c];
        pair_sample[k] = PairSample<Dim>{r, b.measured[c], now - history[k].contact_start, true};
      }
      if constexpr (Scatter) {
        force[i] -= out.on_partner;
        force[j] += out.on_partner;
        torque[i] += radius[i] * out.torque_per_radius;
        torque[j] += radius[j] * out.torque_per_radius;
      }
    }
  };
  const auto pair_kernel = [=, &run_batch]<bool Scatter>(std::size_t begin, std::size_t end, ContactBatch<Dim>& b,
                                                         ForceTally& tally) {
    int count = 0;
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t i = first[k], j = partner[k];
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
          ++tally.events.duration_histogram[std::min<int>(duration_bins - 1,
                                                          std::bit_width(static_cast<std::uint64_t>(lasted)))];
          history[k] = ContactHistory<Dim>{};
          in_contact[k] = 0;
        }
        if constexpr (!Scatter) pair_force[k] = PairForce<Dim>{};  // the gather reads every pair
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
      for (int a = 0; a < Dim; ++a) {
        b.separation[a][count] = r[a];
        b.velocity_difference[a][count] = dv[a];
        b.spring[a][count] = h.tangential_spring[a];
      }
      for (int a = 0; a < S; ++a) b.spin_sum[a][count] = spin_sum[a];
      b.radius_sum[count] = rsum;
      // 1/d = (1/R_i + 1/R_j) / 4 with d = 4 R_i R_j / (R_i + R_j): no division per contact.
      b.inverse_diameter[count] = 0.25 * (inverse_radius[i] + inverse_radius[j]);
      b.onset_overlap[count] = h.onset_overlap;
      b.effective_mass[count] = effective_mass[k];
      b.damping_scale[count] = damping_scale[k];
      if (++count == ContactBatch<Dim>::capacity) {
        run_batch.template operator()<Scatter>(b, count, tally);
        count = 0;
      }
    }
    if (count > 0) run_batch.template operator()<Scatter>(b, count, tally);
  };

  const std::size_t threads = static_cast<std::size_t>(max_threads());
  if (tallies_.size() < threads) tallies_.resize(threads);
  if (batches_.size() < threads) batches_.resize(threads);
  for (auto& t : tallies_) t = ForceTally{};
  if (npairs < min_parallel_pairs || threads == 1) {
    // Serial: contributions arrive in increasing pair index, which is
    // exactly the order in which gather_forces() adds them, so this path
    // and the threaded one give bit-identical forces.
    const std::size_t n = p.size();
    for (std::size_t a = 0; a < n; ++a) {
      force[a] = Vec<Dim>{};
      torque[a] = Spin<Dim>{};
    }
    pair_kernel.template operator()<true>(0, npairs, batches_[0], tallies_[0]);
  } else {
    // Threaded: each thread takes a contiguous range of pairs into the
    // buffer, then the gather sums per particle.
    parallel_chunks(npairs, 0, [&](std::size_t begin, std::size_t end, int t) {
      pair_kernel.template operator()<false>(begin, end, batches_[static_cast<std::size_t>(t)],
                                             tallies_[static_cast<std::size_t>(t)]);
    });
    gather_forces();
  }
  ForceTally total;
  for (const ForceTally& part : tallies_) {
    total.events.ended += part.events.ended;
    total.events.duration_steps += part.events.duration_steps;
    for (int b = 0; b < duration_bins; ++b) total.events.duration_histogram[b] += part.events.duration_histogram[b];
    total.max_overlap = std::max(total.max_overlap, part.max_overlap);
  }
  events_.ended += total.events.ended;
  events_.duration_steps += total.events.duration_steps;
  for (int b = 0; b < duration_bins; ++b) events_.duration_histogram[b] += total.events.duration_histogram[b];
  max_relative_overlap_ = total.max_overlap;
}

template <int Dim>
void Simulation<Dim>::gather_forces() {
  auto& p = particles_;
  const auto& nl = neighbors_;
  const PairForce<Dim>* const pair_force = pair_forces_.data();
  const std::size_t n = p.size();
  parallel_for(n, min_parallel_particles, [&](std::size_t i) {
    // Increasing pair index: first the pairs of earlier rows in which i is
    // the partner, then i's own row (the order of the serial pass).
    Vec<Dim> f{};
    Spin<Dim> t{};
    const double ri = p.radius[i];
    for (std::uint32_t s = nl.as_partner_start[i]; s < nl.as_partner_start[i + 1]; ++s) {
      const PairForce<Dim>& pf = pair_force[nl.as_partner[s]];
      f += pf.on_partner;
      t += ri * pf.torque_per_radius;
    }
    for (std::uint32_t k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
      f -= pair_force[k].on_partner;
      t += ri * pair_force[k].torque_per_radius;
    }
    p.force[i] = f;
    p.torque[i] = t;
  });
}

template <int Dim>
ContactEvents Simulation<Dim>::take_events() {
  const ContactEvents e = events_;
  events_.ended = events_.duration_steps = 0;
  events_.duration_histogram.fill(0);
  return e;
}

template <int Dim>
std::vector<ContactRecord<Dim>> Simulation<Dim>::contacts() const {
  std::vector<ContactRecord<Dim>> out;
  for (std::size_t k = 0; k < neighbors_.pairs(); ++k) {
    if (!neighbors_.in_contact[k]) continue;
    const std::uint32_t i = neighbors_.first[k], j = neighbors_.partner[k];
    Vec<Dim> r = particles_.position[j] - particles_.position[i];
    double vx;
    box_.minimum_image(r, vx);
    out.push_back({i, j, r, pair_forces_[k].on_partner});
  }
  return out;
}

template <int Dim>
Vec<Dim> Simulation<Dim>::peculiar_momentum() const {
  Vec<Dim> m{};
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    Vec<Dim> u = particles_.velocity[i];
    u[0] -= box_.imposed_velocity(particles_.position[i][1]);
    m += particles_.mass[i] * u;
  }
  return m;
}

template <int Dim>
double Simulation<Dim>::mechanical_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i)
    e += 0.5 * particles_.mass[i] * dot(particles_.velocity[i], particles_.velocity[i]) +
         0.5 * particles_.inertia[i] * dot(particles_.angular_velocity[i], particles_.angular_velocity[i]);
  const auto& p = particles_;
  std::visit(
      [&](const auto& law) {
        for (std::size_t k = 0; k < neighbors_.pairs(); ++k) {
          const std::uint32_t i = neighbors_.first[k], j = neighbors_.partner[k];
          Vec<Dim> r = p.position[j] - p.position[i];
          double vx;
          box_.minimum_image(r, vx);
          const double overlap = p.radius[i] + p.radius[j] - norm(r);
          if (overlap > 0.0) {
            const double d = 4.0 * p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
            e += law.normal.elastic_energy(overlap, d);
            const auto& s = neighbors_.history[k].tangential_spring;
            e += 0.5 * law.normal.factor(overlap, d) * law.tangential.stiffness * dot(s, s);
          }
        }
      },
      law_);
  return e;
}

template <int Dim>
void Simulation<Dim>::save(CheckpointWriter& w) const {
  const auto& p = particles_;
  w.value<std::int32_t>(Dim);
  w.array(p.position);
  w.array(p.velocity);
  w.array(p.angular_velocity);
  w.array(p.force);
  w.array(p.torque);
  w.array(p.radius);
  w.array(p.final_radius);
  w.array(p.mass);
  w.array(p.inertia);
  w.array(p.nonaffine_displacement);
  w.value(box_.lengths());
  w.value(box_.lees_edwards_offset());
  neighbors_.save(w);
  // Pairs apart carry zero force; the serial force pass leaves their
  // buffer entries stale, so they are written as zeros (the bytes of a
  // checkpoint do not depend on the thread count).
  std::vector<PairForce<Dim>> forces(neighbors_.pairs());
  for (std::size_t k = 0; k < forces.size(); ++k)
    if (neighbors_.in_contact[k]) forces[k] = pair_forces_[k];
  w.array(forces);
  w.value(events_);
  w.value(time_);
  w.value(step_);
}

template <int Dim>
void Simulation<Dim>::load(CheckpointReader& r) {
  if (r.value<std::int32_t>() != Dim) r.fail("dimension");
  auto& p = particles_;
  p.position = r.array<Vec<Dim>>();
  p.velocity = r.array<Vec<Dim>>();
  p.angular_velocity = r.array<Spin<Dim>>();
  p.force = r.array<Vec<Dim>>();
  p.torque = r.array<Spin<Dim>>();
  p.radius = r.array<double>();
  p.final_radius = r.array<double>();
  p.mass = r.array<double>();
  p.inertia = r.array<double>();
  p.nonaffine_displacement = r.array<Vec<Dim>>();
  const auto lengths = r.value<Vec<Dim>>();
  box_ = LeesEdwardsBox<Dim>(lengths, config_.shear_rate);
  box_.set_lees_edwards_offset(r.value<double>());
  neighbors_.load(r);
  pair_forces_ = r.array<PairForce<Dim>>();
  pair_samples_.clear();
  events_ = r.value<ContactEvents>();
  time_ = r.value<double>();
  step_ = r.value<std::int64_t>();
  cache_pair_coefficients();
  refresh_inverse_radii();
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace partflow
