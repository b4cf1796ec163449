// io/config owns the user's input: the keys (io/config_keys.cpp: each key's
// type, range, units and help, once; defaults are the initialisers below),
// --set overrides, the rules between keys, and the one-message errors for
// bad input. It produces a validated RunConfig; it must not run anything.
// docs/config.md documents every key (tests/unit/io/config_docs_test.cpp).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "partflow/contact/contact_coefficients.hpp"
#include "partflow/sim/force_kernel.hpp"

namespace partflow {

/// Bad user input. The message names the source, the key, the value and
/// what is allowed; the command line turns it into exit code 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class InitialState { hexagonal, random_grow, file };
enum class StiffnessSpec { k_star, B, stiffness };

struct SystemConfig {
  int dimension = 2;
  std::optional<int> particles;
  std::optional<double> solid_fraction;
  double diameter = 1.0;
  double density = 1.0;
  std::optional<std::vector<double>> aspect;
  std::optional<std::vector<double>> box;
  double polydispersity = 0.0;
};

struct ContactConfig {
  NormalModel model = NormalModel::linear;
  StiffnessSpec stiffness_spec = StiffnessSpec::B;
  double stiffness_value = 0.0;  // the value of whichever of k_star, B, stiffness was given
  double restitution = 0.8;
  double friction = 0.5;
  double tangential_stiffness_ratio = 0.8;
  double tangential_damping_ratio = 0.0;
  FrictionLimit friction_limit = FrictionLimit::elastic;
  std::optional<double> exponent;
  bool incremental_normal_spring = false;  // normal_spring = "incremental" (Babic eq 4)
  bool tensile_normal_force = true;
  TorqueArm torque_arm = TorqueArm::radius;
};

struct RunSection {
  std::optional<double> strain;
  std::optional<std::int64_t> steps;
  double warmup_strain = 0.0;
  double dt_fraction = 1.0 / 50.0;
  std::uint64_t seed = 1;
  InitialState initial = InitialState::hexagonal;
  double fluctuation = 0.5;
  double grow_strain = 1.0;
  std::string initial_file;
  int threads = 0;
  ForceKernel force_kernel = ForceKernel::automatic;  // scalar or SIMD force pass (EngineSettings::force_kernel)
  // Largest overlap (fraction of the pair diameter) a file start may hold;
  // unset: follows the stiffness (run/prepare.cpp, initial_overlap_limit).
  std::optional<double> initial_max_overlap;
};

struct OutputConfig {
  double sample_interval = 0.01;       // strain between samples
  double snapshot_interval = 0.0;      // strain between snapshots, 0 = none
  double progress_interval = 2.0;      // seconds between progress lines
  double checkpoint_strain = 0.0;      // strain between checkpoints; 0 = by wall time only
  double checkpoint_interval = 300.0;  // wall-clock seconds between checkpoints; 0 = only when stopped and at the end
  double solidlike_age = 1.1;          // in T_bc: contacts older than this and not sliding are solidlike (seed 000)
  int profile_bins = 0;                // bins of the velocity profile u_x(y); 0 = about one per diameter
};

struct NeighborConfig {
  double skin = 0.2;  // in units of the mean diameter (docs/performance.md: skin scan)
  // Renumber the particles in cell order at every list build when there are
  // at least this many (docs/performance.md); below, the arrays fit in cache.
  std::int64_t sort_above = 4096;
};

struct RunConfig {
  SystemConfig system;
  ContactConfig contact;
  double shear_rate = 1.0;
  std::optional<double> shear_pressure;       // target tau_yy / (rho d^2 gammadot^2); unset: fixed cell height
  std::optional<double> shear_pressure_time;  // controller time constant T in strain (1 with shear_pressure)
  RunSection run;
  OutputConfig output;
  NeighborConfig neighbor;
  std::string source = "<built-in default>";
  std::string resolved_toml;  // the complete configuration with defaults filled in
};

/// The built-in default case: Babic et al. (1990) Table 2, B = 0.01, C = 0.8,
/// N = 30, a few seconds on one core.
std::string default_config_toml();

/// Parse TOML text (from `source`, a file name or "<built-in default>"),
/// apply `overrides` ("section.key=value"), validate, and fill defaults.
RunConfig load_config(const std::string& toml_text, const std::string& source,
                      const std::vector<std::string>& overrides);

/// `partflow config --keys`: every key with its type, default, units, allowed values and help
/// (io/config_keys.cpp).
void print_config_keys(std::ostream& os);

/// Read a file and call load_config; a missing or unreadable file is a ConfigError.
RunConfig load_config_file(const std::string& path, const std::vector<std::string>& overrides);

const char* to_string(InitialState s);
const char* to_string(FrictionLimit f);

}  // namespace partflow
