#include "partflow/run/prepare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace partflow {
namespace {

/// A number in messages, four significant digits.
std::string text4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

template <int Dim>
PreparedRun<Dim> prepare(const RunConfig& c, ParticleData<Dim> particles, LeesEdwardsBox<Dim> box) {
  if (particles.size() < 2)
    throw ConfigError(c.source + ": system: a run needs at least two particles (got " +
                      std::to_string(particles.size()) + ")");
  const double lightest = *std::min_element(particles.mass.begin(), particles.mass.end());
  RunPlan plan = derive_plan(c, lightest);
  const double range = NeighborList<Dim>::list_range(particles, plan.engine.skin);
  for (int a = 0; a < Dim; ++a)
    if (box.length(a) < 2.0 * range)
      throw ConfigError(c.source + ": system: the cell side L_" + std::string(1, "xyz"[a]) + " = " +
                        std::to_string(box.length(a)) + " is shorter than twice the interaction range " +
                        std::to_string(range) +
                        " (largest diameter + neighbor.skin); use more particles or a "
                        "smaller skin");
  Simulation<Dim> sim(std::move(particles), box, make_contact_law(plan.contact), plan.engine);
  return {plan, std::move(sim)};
}

template <int Dim>
PreparedRun<Dim> prepare(const RunConfig& c) {
  ParticleData<Dim> p;
  LeesEdwardsBox<Dim> box;
  make_initial_state<Dim>(c, p, box);
  PreparedRun<Dim> run = prepare<Dim>(c, std::move(p), box);
  if (c.run.initial == InitialState::file) {
    // A file start may hold the overlaps of the dense sheared state it was
    // taken from, but overlaps far beyond what this stiffness produces would
    // be released violently at the first step: most likely a unit or
    // diameter mistake, or a state of a stiffer contact.
    const double limit = initial_overlap_limit(c, run.plan);
    const auto worst = run.simulation.largest_overlap();
    if (worst.relative_overlap > limit)
      throw ConfigError(c.run.initial_file + ": particles " + std::to_string(worst.first_id) + " and " +
                        std::to_string(worst.partner_id) + " overlap by " + text4(worst.relative_overlap) +
                        " of their diameter; run.initial_max_overlap = " + text4(limit) +
                        (c.run.initial_max_overlap ? "" : " (the default for B = " + text4(run.plan.B) + ")") +
                        " is allowed in an initial configuration; raise run.initial_max_overlap (at most 0.5) if "
                        "the state is a dense sheared one of this stiffness");
  }
  if (c.run.initial == InitialState::hexagonal && c.system.polydispersity > 0.0) {
    // A lattice start is overlap-free by design (Babic 3.2): its spacing a
    // must exceed the largest pair diameter the size distribution drew.
    const auto worst = run.simulation.largest_overlap();
    if (worst.relative_overlap > 0.0) {
      const double phi = *c.system.solid_fraction, p = c.system.polydispersity;
      // Spacing of the monodisperse lattice in units of d: phi = (pi/4) / (sqrt(3)/2 a^2).
      const double spacing = std::sqrt(std::numbers::pi / (2.0 * std::sqrt(3.0) * phi));
      throw ConfigError(c.source + ": system.polydispersity: value " + text4(p) +
                        " with run.initial = \"hexagonal\" and system.solid_fraction = " + text4(phi) +
                        " makes overlapping disks (particles " + std::to_string(worst.first_id) + " and " +
                        std::to_string(worst.partner_id) + " by " + text4(worst.relative_overlap) +
                        " of their diameter): the lattice spacing is about " + text4(spacing) +
                        " d; use polydispersity <= " + text4(std::max(0.0, spacing - 1.0)) +
                        " (sizes up to d (1 + p) then fit), a lower solid fraction, or run.initial = \"random-grow\"");
    }
  }
  return run;
}

double binary_collision_overlap(const RunPlan& plan) {
  const double n = plan.contact.model == NormalModel::linear  ? 1.0
                   : plan.contact.model == NormalModel::hertz ? 1.5
                                                              : plan.contact.exponent;
  return std::pow((n + 1.0) / 4.0 * plan.B * plan.B, 1.0 / (n + 1.0));
}

double initial_overlap_limit(const RunConfig& c, const RunPlan& plan) {
  if (c.run.initial_max_overlap) return *c.run.initial_max_overlap;
  return std::clamp(40.0 * binary_collision_overlap(plan), 0.05, 0.5);
}

template PreparedRun<2> prepare<2>(const RunConfig&);
template PreparedRun<3> prepare<3>(const RunConfig&);
template PreparedRun<2> prepare<2>(const RunConfig&, ParticleData<2>, LeesEdwardsBox<2>);
template PreparedRun<3> prepare<3>(const RunConfig&, ParticleData<3>, LeesEdwardsBox<3>);

}  // namespace partflow
