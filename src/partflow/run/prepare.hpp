// run/ owns one complete run, between the validated configuration (io/)
// and the command line or a study: it builds the initial state, derives
// every coefficient once (prepare), drives the step loop with sampling,
// checkpoints and snapshots (run_case), and hands the results to io/ to be
// written. It is the only layer that reads RunConfig and also constructs
// the engine.
#pragma once

#include <string>

#include "partflow/io/config.hpp"
#include "partflow/sim/run_plan.hpp"
#include "partflow/sim/simulation.hpp"

namespace partflow {

/// A run ready to step: the derived record and the engine built from it.
template <int Dim>
struct PreparedRun {
  RunPlan plan;
  Simulation<Dim> simulation;
};

/// Build the initial state the configuration asks for (hexagonal /
/// random-grow / file), derive the plan from it and construct the engine.
/// Throws ConfigError on an impossible set-up, in the user's terms.
template <int Dim>
PreparedRun<Dim> prepare(const RunConfig& c);

/// The same from explicit particles and box (tests, benchmarks).
template <int Dim>
PreparedRun<Dim> prepare(const RunConfig& c, ParticleData<Dim> particles, LeesEdwardsBox<Dim> box);

/// Derive the plan for particles whose lightest mass is `lightest_mass`
/// (the run-time plan uses the actual particles; see prepare).
RunPlan derive_plan(const RunConfig& c, double lightest_mass);

/// m of a particle of the mean diameter: rho pi d^2/4 (2D) or rho pi d^3/6 (3D).
double mean_particle_mass(const RunConfig& c);

/// Peak overlap, as a fraction of d, of a head-on binary collision of two
/// mean particles at relative speed gammadot d (undamped, so an upper bound):
/// energy 1/2 (m/2) (gammadot d)^2 = k d^2 x^(n+1) / (n+1) for F = k d x^n
/// (n = 1 linear, 3/2 Hertz, the exponent for power), so with
/// B = gammadot sqrt(m/k): x = ((n+1)/4 B^2)^(1/(n+1)); linear x = B/sqrt(2).
double binary_collision_overlap(const RunPlan& plan);

/// The largest overlap (fraction of the pair diameter) a file start may
/// hold: run.initial_max_overlap, else 40 x binary_collision_overlap within
/// [0.05, 0.5] (docs/config.md: partflow's own dense sheared states reach
/// 7-22 x; 0.5 is the blow-up threshold of the run itself).
double initial_overlap_limit(const RunConfig& c, const RunPlan& plan);

/// The start-up report: contact coefficients, B, k_star, T_bc, dt, steps.
std::string describe(const RunConfig& c, const RunPlan& plan);

/// Place particles and set velocities as the configuration asks. Throws
/// ConfigError on impossible set-ups. (run/initial_state.cpp)
template <int Dim>
void make_initial_state(const RunConfig& c, ParticleData<Dim>& p, LeesEdwardsBox<Dim>& box);

}  // namespace partflow
