#include "partflow/sim/simulation.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>

#include "partflow/core/parallel.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace partflow {

template <int Dim>
Simulation<Dim>::Simulation(ParticleData<Dim> particles, LeesEdwardsBox<Dim> box, AnyContactLaw law,
                            EngineSettings settings)
    : settings_(settings), box_(box), particles_(std::move(particles)), law_(std::move(law)) {
  if (particles_.size() < 2) throw SetupError("a simulation needs at least two particles");
  if (!(settings_.dt > 0.0)) throw SetupError("the time step must be positive");
  neighbors_.skin = settings_.skin;
  const double range = NeighborList<Dim>::list_range(particles_, neighbors_.skin);
  for (int a = 0; a < Dim; ++a)
    if (box_.length(a) < 2.0 * range)
      throw SetupError("the cell side L_" + std::string(1, "xyz"[a]) + " = " + std::to_string(box_.length(a)) +
                       " is shorter than twice the interaction range " + std::to_string(range) +
                       " (largest diameter + skin)");
  update_radii();
  sort_particles_if_large();
  neighbors_.build(particles_, box_, time_);
  assert(neighbors_.invariants_hold(particles_.size()));
  cache_pair_coefficients();
  resolve_force_kernel();
  // Initial forces, so that the first half kick uses F(t = 0).
  compute_forces(false);
  pressure_ = PressureController<Dim>(settings_.pressure, 2.0 * range, box_);
  if (pressure_.enabled()) pressure_.measure(particles_, box_, neighbors_, pair_forces_.data());
}

template <int Dim>
void Simulation<Dim>::cache_pair_coefficients() {
  // Masses never change during a run, so each listed pair's sqrt(m_eff k)
  // (both dashpots) is computed once per list build instead of once per
  // contact and step: one division and a square root less per contact.
  const std::size_t n = neighbors_.pairs();
  pair_damping_scale_.resize(n);
  const auto& m = particles_.mass;
  std::visit(
      [&](const auto& law) {
        for (std::size_t k = 0; k < n; ++k) {
          const double mi = m[neighbors_.first[k]], mj = m[neighbors_.partner[k]];
          pair_damping_scale_[k] = law.damping_scale(mi * mj / (mi + mj));
        }
      },
      law_);
}

template <int Dim>
void Simulation<Dim>::resolve_force_kernel() {
  // Once per run, outside the hot loop: the SIMD pass where it is asked
  // for (automatic: only on the instruction sets where it was measured
  // faster) and where it implements every option of the law; otherwise
  // the scalar reference.
  const ForceKernel k = settings_.force_kernel;
  const bool wanted = k == ForceKernel::simd || (k == ForceKernel::automatic && simd_target_is_preferred());
  simd_law_.reset();
  if (wanted) std::visit([&](const auto& law) { simd_law_ = simd_law(law); }, law_);
}

template <int Dim>
void Simulation<Dim>::set_force_kernel(ForceKernel kernel) {
  settings_.force_kernel = kernel;
  resolve_force_kernel();
}

template <int Dim>
typename Simulation<Dim>::PairOverlap Simulation<Dim>::largest_overlap() const {
  PairOverlap worst;
  const auto& p = particles_;
  for (std::size_t k = 0; k < neighbors_.pairs(); ++k) {
    const std::uint32_t i = neighbors_.first[k], j = neighbors_.partner[k];
    Vec<Dim> r = p.position[j] - p.position[i];
    double vx;
    box_.minimum_image(r, vx);
    const double rsum = p.radius[i] + p.radius[j];
    const double relative = (rsum - norm(r)) / (4.0 * p.radius[i] * p.radius[j] / rsum);
    if (relative > worst.relative_overlap) worst = {p.id[i], p.id[j], relative};
  }
  return worst;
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
        if (sample)
          compute_forces<std::decay_t<decltype(law)>, true>(law);
        else
          compute_forces<std::decay_t<decltype(law)>, false>(law);
      },
      law_);
}

template <int Dim>
void Simulation<Dim>::update_radii() {
  if (inverse_radius_.size() != particles_.size()) refresh_inverse_radii();
  if (settings_.grow_steps <= 0) return;
  // Campbell (2002) section 2: inserted at half size, grown while shearing.
  const double s = std::min(1.0, static_cast<double>(step_) / static_cast<double>(settings_.grow_steps));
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
  const double dt = settings_.dt;
  auto& p = particles_;
  const std::size_t n = p.size();
  const double g = box_.shear_rate();
  const double half_ly = 0.5 * box_.length(1);
  box_.advance(dt);
  const LeesEdwardsBox<Dim> box = box_;
  parallel_for(n, min_parallel_particles, [&](std::size_t i) {
    const double inv_m = 1.0 / p.mass[i];
    p.velocity[i] += (0.5 * dt * inv_m) * p.force[i];
    p.angular_velocity[i] += (0.5 * dt / p.inertia[i]) * p.torque[i];
    Vec<Dim> drift = dt * p.velocity[i];
    p.position[i] += drift;
    drift[0] -= dt * g * (p.position[i][1] - 0.5 * drift[1] - half_ly);
    p.nonaffine_displacement[i] += drift;
    box.wrap(p.position[i], p.velocity[i]);  // with the offset of the new time
  });
  time_ += dt;
  ++step_;
  if (pressure_.enabled() && step_ > settings_.grow_steps) pressure_.adjust(p, box_, dt);  // after any growth
  update_radii();
  rebuild_if_needed();
  compute_forces(sample != nullptr);
  parallel_for(n, min_parallel_particles, [&](std::size_t i) {
    p.velocity[i] += (0.5 * dt / p.mass[i]) * p.force[i];
    p.angular_velocity[i] += (0.5 * dt / p.inertia[i]) * p.torque[i];
  });
  if (pressure_.enabled()) pressure_.measure(p, box_, neighbors_, pair_forces_.data());
  if (sample) {
    *sample = InstantSample<Dim>{};
    sample->time = time_;
    sample->strain = g * time_;
    sample->height_controlled = pressure_.enabled();
    accumulate_particles(p, box_, *sample);
    accumulate_contacts(pair_samples_, neighbors_.pairs(), settings_.solidlike_age_steps, *sample);
    normalise(*sample, box_.volume());
  }
}

template <int Dim>
void Simulation<Dim>::rebuild_if_needed() {
  if (neighbors_.needs_rebuild(particles_, box_.shear_rate(), time_, pressure_.box_strain_since_build(box_))) {
    sort_particles_if_large();
    neighbors_.build(particles_, box_, time_);
    pressure_.list_built(box_);
    assert(neighbors_.invariants_hold(particles_.size()));
    cache_pair_coefficients();
  }
}

template <int Dim>
void Simulation<Dim>::sort_particles_if_large() {
  // Shear mixes particles along x within a strain of order one, so an
  // order set once decays; renumbering at each build keeps the partners
  // of a particle within a few cache lines of it (LAMMPS sorts atoms for
  // the same reason, by default every 1000 steps).
  const std::size_t n = particles_.size();
  if (static_cast<std::int64_t>(n) < settings_.sort_above) return;
  const std::vector<std::uint32_t> order = neighbors_.spatial_order(particles_, box_);
  std::vector<std::uint32_t> new_index(n);
  bool identity = true;
  for (std::size_t a = 0; a < n; ++a) {
    new_index[order[a]] = static_cast<std::uint32_t>(a);
    identity = identity && order[a] == a;
  }
  if (identity) return;
  particles_.permute(order);
  neighbors_.renumber(new_index);  // as_partner is rebuilt by the build() that follows
  refresh_inverse_radii();
}

template <int Dim>
template <class Law, bool Measure>
void Simulation<Dim>::compute_forces(const Law& law) {
  const std::size_t npairs = neighbors_.pairs();
  if (pair_forces_.size() < npairs) pair_forces_.resize(npairs + npairs / 4 + 16);
  if (Measure && pair_samples_.size() < npairs) pair_samples_.resize(npairs + npairs / 4 + 16);
  auto& p = particles_;
  assert(pair_forces_.size() >= npairs && pair_damping_scale_.size() == npairs &&
         (!Measure || pair_samples_.size() >= npairs));
  assert(inverse_radius_.size() == p.size());
  PairKernelArrays<Dim> arrays;
  arrays.position = p.position.data();
  arrays.velocity = p.velocity.data();
  arrays.spin = p.angular_velocity.data();
  arrays.radius = p.radius.data();
  arrays.inverse_radius = inverse_radius_.data();
  arrays.force = p.force.data();
  arrays.torque = p.torque.data();
  arrays.first = neighbors_.first.data();
  arrays.partner = neighbors_.partner.data();
  arrays.history = neighbors_.history.data();
  arrays.in_contact = neighbors_.in_contact.data();
  arrays.pair_force = pair_forces_.data();
  arrays.pair_sample = pair_samples_.data();
  arrays.damping_scale = pair_damping_scale_.data();
  arrays.box = box_;
  arrays.dt = settings_.dt;
  arrays.now = step_;

  const std::size_t n = p.size();
  const std::size_t threads = npairs < min_parallel_pairs ? 1 : static_cast<std::size_t>(max_threads());
  if (tallies_.size() < threads) tallies_.resize(threads);
  if (batches_.size() < threads) batches_.resize(threads);
  for (auto& t : tallies_) t = ForceTally{};
  // Sampling steps (rare) and laws the SIMD pass does not serve run the scalar kernel.
  const bool simd = !Measure && simd_law_.has_value();
  if (simd && simd_batches_.size() < threads) simd_batches_.resize(threads);
  const auto pass = [&](std::size_t begin, std::size_t end, std::uint32_t owned_end, std::size_t t) {
    if (simd)
      simd_process_pairs(arrays, *simd_law_, begin, end, owned_end, simd_batches_[t], tallies_[t]);
    else
      process_pairs<Measure>(arrays, law, begin, end, owned_end, batches_[t], tallies_[t]);
  };
  if (threads == 1) {
    for (auto& f : p.force) f = Vec<Dim>{};
    for (auto& t : p.torque) t = Spin<Dim>{};
    pass(0, npairs, static_cast<std::uint32_t>(n), 0);
  } else {
    // Each thread owns a contiguous range of particles, chosen so that
    // their rows hold about equal numbers of pairs. It evaluates the pairs
    // of its rows (so each history has one writer) and adds their forces to
    // its own particles directly; a partner owned by a later thread gets
    // the force from the pair buffer after a barrier. Sums are therefore
    // in a fixed order for a given thread count: runs are reproducible,
    // but a different thread count adds in a different order
    // (docs/reliability.md).
    const auto& row_start = neighbors_.row_start;
    const auto& as_partner_start = neighbors_.as_partner_start;
    const auto& as_partner = neighbors_.as_partner;
    const std::uint8_t* const in_contact = neighbors_.in_contact.data();
    const PairForce<Dim>* const pair_force = pair_forces_.data();
    const int team = static_cast<int>(threads);
#pragma omp parallel num_threads(team)
    {
      const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
      const std::size_t count = static_cast<std::size_t>(omp_get_num_threads());
      const auto owned_begin = [&](std::size_t part) -> std::size_t {
        if (part >= count) return n;
        const auto target = static_cast<std::uint32_t>(npairs * part / count);
        return static_cast<std::size_t>(
            std::lower_bound(row_start.begin(), row_start.begin() + static_cast<std::ptrdiff_t>(n), target) -
            row_start.begin());
      };
      const std::size_t lo = owned_begin(t), hi = owned_begin(t + 1);
      for (std::size_t i = lo; i < hi; ++i) {
        p.force[i] = Vec<Dim>{};
        p.torque[i] = Spin<Dim>{};
      }
      pass(row_start[lo], row_start[hi], static_cast<std::uint32_t>(hi), t);
#pragma omp barrier
      // Pairs from earlier threads' rows in which an owned particle is the partner.
      const std::uint32_t own_first_pair = row_start[lo];
      for (std::size_t j = lo; j < hi; ++j) {
        const double rj = p.radius[j];
        for (std::uint32_t s = as_partner_start[j]; s < as_partner_start[j + 1]; ++s) {
          const std::uint32_t k = as_partner[s];
          if (k >= own_first_pair) break;  // sorted: the rest are this thread's own rows
          if (!in_contact[k]) continue;
          p.force[j] += pair_force[k].on_partner;
          p.torque[j] += rj * pair_force[k].torque_per_radius;
        }
      }
    }
  }
  ForceTally total;
  for (const ForceTally& part : tallies_) {
    add_events(total.events, part.events);
    total.max_overlap = std::max(total.max_overlap, part.max_overlap);
  }
  add_events(events_, total.events);
  max_relative_overlap_ = total.max_overlap;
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
void Simulation<Dim>::save(ByteWriter& w) const {
  w.value<std::int32_t>(Dim);
  particles_.for_each_field([&](const char*, const auto& field) { w.array(field); });
  w.value(box_.lengths());
  w.value(box_.lees_edwards_offset());
  neighbors_.save(w);
  // Pairs apart carry zero force; the force pass leaves their buffer
  // entries stale, so they are written as zeros (a checkpoint holds no
  // leftovers of earlier contacts).
  std::vector<PairForce<Dim>> forces(neighbors_.pairs());
  for (std::size_t k = 0; k < forces.size(); ++k)
    if (neighbors_.in_contact[k]) forces[k] = pair_forces_[k];
  w.array(forces);
  w.value(events_);
  w.value(time_);
  w.value(step_);
  if (pressure_.enabled()) pressure_.save(w);  // a fixed cell's checkpoint is as before
}

template <int Dim>
void Simulation<Dim>::load(ByteReader& r) {
  if (r.value<std::int32_t>() != Dim) r.fail("dimension");
  const std::size_t n = particles_.size();
  particles_.for_each_field([&](const char* name, auto& field) {
    field = r.template array_of_length<typename std::decay_t<decltype(field)>::value_type>(n, name);
  });
  const auto lengths = r.value<Vec<Dim>>();
  for (int a = 0; a < Dim; ++a)
    if (!(std::isfinite(lengths[a]) && lengths[a] > 0.0)) r.fail("cell lengths");
  // A saved state has every particle in the primary cell (the step wraps them) with finite
  // velocities; a damaged one would make the wrap loop for ages or the step blow up obscurely.
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < Dim; ++a) {
      const double x = particles_.position[i][a];
      if (!(x >= -lengths[a] && x <= 2.0 * lengths[a])) r.fail("particle positions");
      if (!std::isfinite(particles_.velocity[i][a])) r.fail("particle velocities");
    }
  box_ = LeesEdwardsBox<Dim>(lengths, box_.shear_rate());
  box_.set_lees_edwards_offset(r.value<double>());
  neighbors_.load(r, n);
  pair_forces_ = r.array_of_length<PairForce<Dim>>(neighbors_.pairs(), "pair forces");
  pair_samples_.clear();
  assert(neighbors_.invariants_hold(n));
  events_ = r.value<ContactEvents>();
  time_ = r.value<double>();
  step_ = r.value<std::int64_t>();
  if (pressure_.enabled()) pressure_.load(r);
  cache_pair_coefficients();
  refresh_inverse_radii();
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace partflow
