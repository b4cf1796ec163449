#include "partflow/io/config_keys.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <sstream>
#include <type_traits>

namespace partflow::config_keys {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr Range above(double lo) { return {lo, inf, false, true}; }
constexpr Range at_least(double lo) { return {lo, inf, true, true}; }
constexpr Range between(double lo, double hi) { return {lo, hi, true, true}; }
constexpr Range above_up_to(double lo, double hi) { return {lo, hi, false, true}; }
constexpr Range between_open(double lo, double hi) { return {lo, hi, false, false}; }

/// The member of RunConfig at Path, e.g. at<&RunConfig::run, &RunSection::seed>.
template <auto... Path>
auto& at(RunConfig& c) {
  return (c.*....*Path);
}

template <auto... Path>
Choice choice() {
  return {[](const RunConfig& c) { return static_cast<int>(at<Path...>(const_cast<RunConfig&>(c))); },
          [](RunConfig& c, int i) {
            auto& f = at<Path...>(c);
            f = static_cast<std::remove_reference_t<decltype(f)>>(i);
          }};
}

constexpr auto sys = &RunConfig::system;
constexpr auto con = &RunConfig::contact;
constexpr auto run = &RunConfig::run;
constexpr auto out = &RunConfig::output;
constexpr auto nb = &RunConfig::neighbor;

// Each row: section, key, field, range, allowed (error message), units, help[, default rule, choices, group].
// Docs: docs/config.md has one table row per key (checked by tests/unit/io/config_docs_test.cpp).
// clang-format off
const std::vector<Key> table = {
    // [system]
    {"system", "dimension", &at<sys, &SystemConfig::dimension>, between(2, 3), "2 or 3", "-",
     "2 (disks) or 3 (spheres)"},
    {"system", "particles", &at<sys, &SystemConfig::particles>, between(2, 1e8),
     "2 <= N <= 1e8", "-", "number of particles N",
     "required unless system.box + system.solid_fraction, or initial = \"file\""},
    {"system", "solid_fraction", &at<sys, &SystemConfig::solid_fraction>,
     between_open(0, 1), "0 < solid_fraction < 0.9069 (2D, hexagonal packing) or 0.7405 (3D, close packing)", "-",
     "area (2D) or volume (3D) fraction of solids: C (Babic), nu (Campbell)",
     "required unless system.box + system.particles, or initial = \"file\""},
    {"system", "diameter", &at<sys, &SystemConfig::diameter>, above(0), "diameter > 0",
     "length", "mean particle diameter d"},
    {"system", "density", &at<sys, &SystemConfig::density>, above(0), "density > 0",
     "mass/length^2 (2D), mass/length^3 (3D)", "solid density rho (per unit area in 2D)"},
    {"system", "aspect", &at<sys, &SystemConfig::aspect>, above(0), "every entry > 0", "-",
     "cell side ratios, one per dimension; the volume follows from N and the solid fraction",
     "square / cube; for hexagonal the lattice closest to square", {}, "cell shape"},
    {"system", "box", &at<sys, &SystemConfig::box>, above(0), "every entry > 0", "length",
     "absolute cell side lengths; then N or the solid fraction follows", nullptr, {}, "cell shape"},
    {"system", "polydispersity", &at<sys, &SystemConfig::polydispersity>, between(0, 0.5),
     "0 <= polydispersity <= 0.5", "-", "relative half-width p: diameters uniform on [d(1-p), d(1+p)]"},
    // [contact]
    {"contact", "model", choice<con, &ContactConfig::model>(), {}, nullptr, "-",
     "normal law: linear F = k delta, hertz F = k sqrt(delta/d) delta, power F = k0 delta^n",
     nullptr, {to_string(NormalModel::linear), to_string(NormalModel::hertz), to_string(NormalModel::power)}},
    {"contact", "k_star", Stiffness{StiffnessSpec::k_star}, above(0), "must be > 0", "-",
     "k / (rho d^Dim gammadot^2) (Campbell eq 6.8)", nullptr, {}, "stiffness"},
    {"contact", "B", Stiffness{StiffnessSpec::B}, above(0), "must be > 0", "-",
     "gammadot / sqrt(k/m) (Babic section 3.1)", nullptr, {}, "stiffness"},
    {"contact", "stiffness", Stiffness{StiffnessSpec::stiffness}, above(0), "must be > 0",
     "force/length (force/length^n)", "k itself; for power the k0 of F = k0 delta^n", nullptr, {}, "stiffness"},
    {"contact", "restitution", &at<con, &ContactConfig::restitution>, above_up_to(0, 1),
     "0 < restitution <= 1", "-", "binary-impact coefficient of restitution e; sets the normal dashpot (Babic eq 7)"},
    {"contact", "friction", &at<con, &ContactConfig::friction>, at_least(0),
     "friction >= 0", "-", "Coulomb friction coefficient mu"},
    {"contact", "tangential_stiffness_ratio",
     &at<con, &ContactConfig::tangential_stiffness_ratio>, between(0, 2),
     "0 <= K_s/K_n <= 2", "-", "K_s / K_n"},
    {"contact", "tangential_damping_ratio", &at<con, &ContactConfig::tangential_damping_ratio>,
     between(0, 1), "0 <= zeta_s <= 1", "-", "zeta_s of the tangential dashpot, off while sliding (Babic eq 6)"},
    {"contact", "friction_limit", choice<con, &ContactConfig::friction_limit>(), {}, nullptr, "-",
     "force that caps the tangential one: elastic = mu max(f k delta, 0) (Babic eq A22), total = mu max(F_n, 0), "
     "total_absolute = mu |F_n| (LAMMPS)", nullptr, {"elastic", "total", "total_absolute"}},
    {"contact", "exponent", &at<con, &ContactConfig::exponent>, between(1, 3), "1 <= n <= 3",
     "-", "n of F = k0 delta^n (Campbell eq 6.3); only with, and required by, model = \"power\""},
    {"contact", "normal_spring", choice<con, &ContactConfig::incremental_normal_spring>(), {}, nullptr, "-",
     "overlap: F = f k delta; incremental: Babic eq 4, k (delta - delta_0)", nullptr, {"overlap", "incremental"}},
    {"contact", "tensile_normal_force", &at<con, &ContactConfig::tensile_normal_force>, {},
     nullptr, "-", "whether the normal force may pull; false clips F_n at 0"},
    {"contact", "torque_arm", choice<con, &ContactConfig::torque_arm>(), {}, nullptr, "-",
     "lever arm of the contact force: radius = R (Babic), contact_point = R - delta/2 (LAMMPS pair granular)",
     nullptr, {"radius", "contact_point"}},
    // [shear]
    {"shear", "rate", &at<&RunConfig::shear_rate>, above(0), "rate > 0", "1/time",
     "imposed shear rate gammadot"},
    {"shear", "pressure", &at<&RunConfig::shear_pressure>, above(0),
     "pressure > 0 (the target tau_yy in units of rho d^2 gammadot^2, = 1 / I^2)", "rho d^2 gammadot^2",
     "target normal stress tau_yy: the cell height L_y follows it (sim/pressure_control.hpp); unset: fixed cell"},
    {"shear", "pressure_time", &at<&RunConfig::shear_pressure_time>, above(0),
     "pressure_time > 0 (strain)", "strain",
     "time constant T of the height controller, in units of 1/gammadot; only with shear.pressure",
     "1 with shear.pressure"},
    // [run]
    {"run", "strain", &at<run, &RunSection::strain>, above(0), "strain > 0", "strain",
     "total strain gammadot t", "20 if neither run.strain nor run.steps", {}, "run length"},
    {"run", "steps", &at<run, &RunSection::steps>, between(1, 1e12), "1 <= steps <= 1e12", "-",
     "total number of time steps", nullptr, {}, "run length"},
    {"run", "warmup_strain", &at<run, &RunSection::warmup_strain>, at_least(0),
     "warmup_strain >= 0", "strain", "strain excluded from time averages",
     "run.strain / 6, at least run.grow_strain for random-grow; with run.steps 0 (random-grow: run.grow_strain)"},
    {"run", "dt_fraction", &at<run, &RunSection::dt_fraction>, above_up_to(0, 0.1),
     "0 < dt_fraction <= 0.1 (above T_bc/10 a collision spans fewer than ten steps and dense "
     "packings, whose fastest modes are several times faster than a binary contact, go unstable)",
     "-", "time step as a fraction of the lightest pair's collision time T_bc (Babic eq 8, Campbell eq 2.2)"},
    {"run", "seed", &at<run, &RunSection::seed>, at_least(0), "seed >= 0", "-",
     "random seed (initial positions and velocities)"},
    {"run", "initial", choice<run, &RunSection::initial>(), {}, nullptr, "-",
     "start: hexagonal lattice (2D, Babic 3.2), random insertion and growth (Campbell 2), or run.initial_file",
     "\"hexagonal\" in 2D, \"random-grow\" in 3D", {"hexagonal", "random-grow", "file"}},
    {"run", "fluctuation", &at<run, &RunSection::fluctuation>, at_least(0),
     "fluctuation >= 0 (in units of gammadot d)", "gammadot d", "magnitude v' of the random initial velocities"},
    {"run", "grow_strain", &at<run, &RunSection::grow_strain>, above(0), "grow_strain > 0",
     "strain", "strain over which random-grow particles grow from half to full size"},
    {"run", "initial_file", &at<run, &RunSection::initial_file>, {}, "an existing file", "-",
     "CSV of particles (needs system.box) or a partflow HDF5 snapshot (.h5); only with initial = \"file\""},
    {"run", "threads", &at<run, &RunSection::threads>, between(0, 1024),
     "0 (all cores) or 1..1024", "-", "OpenMP threads; 0 = all cores (or OMP_NUM_THREADS)"},
    {"run", "force_kernel", choice<run, &RunSection::force_kernel>(), {}, nullptr, "-",
     "force pass of the steps that do not sample: automatic = the SIMD pass where it was measured faster "
     "(AVX-512), else scalar; scalar = the reference kernel; simd = the SIMD pass on any instruction set",
     nullptr, {to_string(ForceKernel::automatic), to_string(ForceKernel::scalar), to_string(ForceKernel::simd)}},
    {"run", "initial_max_overlap", &at<run, &RunSection::initial_max_overlap>, above_up_to(0, 0.5),
     "0 < initial_max_overlap <= 0.5 (fraction of the pair diameter)", "-",
     "largest overlap a file start may hold, as a fraction of the pair diameter",
     "40 x the peak overlap of a binary collision at gammadot d (from B, k_star and the model), within 0.05..0.5"},
    // [output]
    {"output", "sample_interval", &at<out, &OutputConfig::sample_interval>, above(0),
     "sample_interval > 0 (strain between samples)", "strain", "strain between samples of the time series"},
    {"output", "snapshot_interval", &at<out, &OutputConfig::snapshot_interval>, at_least(0),
     "snapshot_interval >= 0 (0 = no snapshots)", "strain", "strain between particle snapshots; 0 = none"},
    {"output", "progress_interval", &at<out, &OutputConfig::progress_interval>, above(0),
     "progress_interval > 0 (seconds)", "s", "seconds between progress updates on stderr"},
    {"output", "checkpoint_interval", &at<out, &OutputConfig::checkpoint_interval>,
     at_least(0), "checkpoint_interval >= 0 (wall-clock seconds; 0 = only when stopped)", "s",
     "wall-clock seconds between checkpoints; 0 = only when stopped and at the end"},
    {"output", "checkpoint_strain", &at<out, &OutputConfig::checkpoint_strain>, at_least(0),
     "checkpoint_strain >= 0 (0 = by wall time only)", "strain", "strain between checkpoints; 0 = by wall time only"},
    {"output", "solidlike_age", &at<out, &OutputConfig::solidlike_age>, at_least(0),
     "solidlike_age >= 0 (in binary collision times T_bc)", "T_bc",
     "a contact older than this and not sliding counts as solidlike"},
    {"output", "profile_bins", &at<out, &OutputConfig::profile_bins>, between(0, 10000),
     "0 (automatic) or 1..10000", "-", "bins in y of the velocity profile; 0 = about one per diameter"},
    // [neighbor]
    {"neighbor", "skin", &at<nb, &NeighborConfig::skin>, above_up_to(0, 2),
     "0 < skin <= 2 (in mean diameters)", "d", "Verlet skin added to the contact distance"},
    {"neighbor", "sort_above", &at<nb, &NeighborConfig::sort_above>, at_least(0),
     "a particle count >= 0 (0: always renumber spatially; larger than N: never)", "particles",
     "renumber the particles in cell order at every list build when there are at least this many"},
};
// clang-format on

std::string quoted_choices(const Key& k) {
  std::string names;
  for (const char* n : k.choices) names += (names.empty() ? "\"" : ", \"") + std::string(n) + "\"";
  return names;
}

template <class T>
struct unwrap_optional {
  using type = T;
};
template <class T>
struct unwrap_optional<std::optional<T>> {
  using type = T;
};

/// The value as the user wrote it: strings in double quotes.
std::string node_text(const toml::node& n) {
  std::ostringstream os;
  if (auto s = n.as_string())
    os << '"' << s->get() << '"';
  else
    n.visit([&](auto&& v) { os << v; });
  return os.str();
}

/// Reads one key's value, checking its type and range; every error names source, key and value.
class ValueReader {
 public:
  ValueReader(const Key& k, const std::string& source) : k_(k), source_(source) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw ConfigError(source_ + ": " + k_.dotted() + ": " + what);
  }
  [[noreturn]] void wrong_type(const toml::node& n, const std::string& what) const {
    fail("value " + node_text(n) + " is not " + what);
  }
  template <class T>
  T in_range(T v) const {
    if (!k_.range.contains(static_cast<double>(v))) {
      std::ostringstream os;
      os << "value " << static_cast<double>(v) << " is out of range: " << k_.allowed;
      fail(os.str());
    }
    return v;
  }
  static bool is_number(const toml::node& n) { return n.is_floating_point() || n.is_integer(); }
  double number(const toml::node& n) const {
    if (!is_number(n)) wrong_type(n, "a number");
    const double v = *n.value<double>();
    if (!std::isfinite(v)) wrong_type(n, "a finite number");
    return in_range(v);
  }
  std::int64_t integer(const toml::node& n) const {
    if (n.is_integer()) return in_range(*n.value<std::int64_t>());
    const double d = n.is_floating_point() ? *n.value<double>() : 0.5;
    if (d != std::floor(d) || !(std::abs(d) < 9e15)) wrong_type(n, "an integer");
    return in_range(static_cast<std::int64_t>(d));
  }
  bool boolean(const toml::node& n) const {
    if (!n.is_boolean()) wrong_type(n, "true or false");
    return *n.value<bool>();
  }
  std::string text(const toml::node& n) const {
    if (!n.is_string()) wrong_type(n, "a string (put it in double quotes)");
    return *n.value<std::string>();
  }
  int choice(const toml::node& n) const {
    const std::string s = text(n);
    for (std::size_t i = 0; i < k_.choices.size(); ++i)
      if (s == k_.choices[i]) return static_cast<int>(i);
    fail("value \"" + s + "\" is not one of " + quoted_choices(k_));
  }
  std::vector<double> numbers(const toml::node& n, int dim) const {
    const auto* arr = n.as_array();
    if (!arr) wrong_type(n, "an array of numbers like [1.0, 1.0]");
    std::vector<double> out;
    for (const auto& e : *arr) {
      if (!is_number(e)) wrong_type(n, "an array of numbers");
      out.push_back(number(e));
    }
    if (static_cast<int>(out.size()) != dim)
      fail("has " + std::to_string(out.size()) + " entries; a " + std::to_string(dim) + "D cell needs " +
           std::to_string(dim));
    return out;
  }

 private:
  const Key& k_;
  const std::string& source_;
};

template <class T>
void insert_value(toml::table& sec, const char* name, const T& v) {
  if constexpr (std::is_same_v<T, std::uint64_t>) {
    sec.insert(name, static_cast<std::int64_t>(v));
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.empty()) sec.insert(name, v);
  } else if constexpr (std::is_same_v<T, std::optional<std::vector<double>>>) {
    toml::array a;
    for (double x : v.value_or(std::vector<double>{})) a.push_back(x);
    if (v) sec.insert(name, a);
  } else if constexpr (std::is_same_v<T, typename unwrap_optional<T>::type>) {
    sec.insert(name, v);
  } else if (v) {
    sec.insert(name, *v);
  }
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] =
          std::min({row[j] + 1, row[j - 1] + 1, diag + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

/// Key k's value in c into its section of the resolved configuration (optional keys when set).
void write(const Key& k, const RunConfig& c, toml::table& section) {
  RunConfig& fields = const_cast<RunConfig&>(c);  // the accessors only name a member; nothing is changed
  std::visit(
      [&](auto f) {
        using F = decltype(f);
        if constexpr (std::is_same_v<F, Choice>) {
          section.insert(k.name, k.choices[static_cast<std::size_t>(f.get(c))]);
        } else if constexpr (std::is_same_v<F, Stiffness>) {
          if (c.contact.stiffness_spec == f.spec) section.insert(k.name, c.contact.stiffness_value);
        } else {
          insert_value(section, k.name, f(fields));
        }
      },
      k.field);
}

}  // namespace

const std::vector<Key>& keys() { return table; }

const Key* find(std::string_view section, std::string_view name) {
  for (const Key& k : table)
    if (k.section == section && k.name == name) return &k;
  return nullptr;
}

std::vector<std::string> section_names() {
  std::vector<std::string> out;
  for (const Key& k : table)
    if (out.empty() || out.back() != k.section) out.emplace_back(k.section);
  return out;
}

std::vector<std::string> key_names(std::string_view section) {
  std::vector<std::string> out;
  for (const Key& k : table)
    if (k.section == section) out.emplace_back(k.name);
  return out;
}

void check_section(std::string_view section, const std::string& source) {
  if (key_names(section).empty())
    throw ConfigError(source + ": unknown section [" + std::string(section) + "]; did you mean [" +
                      nearest(std::string(section), section_names()) + "]?");
}

const Key& known(std::string_view section, std::string_view name, const std::string& source) {
  check_section(section, source);
  if (const Key* k = find(section, name)) return *k;
  const std::string sec(section);
  throw ConfigError(source + ": unknown key " + sec + "." + std::string(name) + "; did you mean " + sec + "." +
                    nearest(std::string(name), key_names(section)) + "?");
}

std::vector<std::string> group_names() {
  std::vector<std::string> out;
  for (const Key& k : table)
    if (k.group && std::find(out.begin(), out.end(), k.group) == out.end()) out.emplace_back(k.group);
  return out;
}

std::vector<const Key*> group(std::string_view name) {
  std::vector<const Key*> out;
  for (const Key& k : table)
    if (k.group && !name.empty() && name == k.group) out.push_back(&k);
  return out;
}

bool is_text(const Key& k) {
  return std::holds_alternative<Choice>(k.field) || std::holds_alternative<Field<std::string>>(k.field);
}

std::string type_name(const Key& k) {
  return std::visit(
      [&](auto f) -> std::string {
        using F = decltype(f);
        if constexpr (std::is_same_v<F, Choice>)
          return "one of " + quoted_choices(k);
        else if constexpr (std::is_same_v<F, Stiffness>)
          return "number";
        else {
          using V = typename unwrap_optional<std::remove_reference_t<decltype(f(std::declval<RunConfig&>()))>>::type;
          if constexpr (std::is_same_v<V, bool>)
            return "true/false";
          else if constexpr (std::is_integral_v<V>)
            return "integer";
          else if constexpr (std::is_same_v<V, double>)
            return "number";
          else if constexpr (std::is_same_v<V, std::string>)
            return "string";
          else
            return "array of numbers";
        }
      },
      k.field);
}

std::optional<std::string> fixed_default(const Key& k) {
  if (k.default_rule) return std::nullopt;
  RunConfig c;
  std::ostringstream os;
  std::visit(
      [&](auto f) {
        using F = decltype(f);
        if constexpr (std::is_same_v<F, Choice>)
          os << '"' << k.choices[static_cast<std::size_t>(f.get(c))] << '"';
        else if constexpr (!std::is_same_v<F, Stiffness>) {
          const auto& v = f(c);
          using T = std::remove_cvref_t<decltype(v)>;
          if constexpr (std::is_same_v<T, bool>)
            os << (v ? "true" : "false");
          else if constexpr (std::is_same_v<T, std::string>)
            os << (v.empty() ? "" : '"' + v + '"');
          else if constexpr (std::is_arithmetic_v<T>)
            os << v;
        }
      },
      k.field);
  if (os.str().empty()) return std::nullopt;
  return os.str();
}

std::string default_text(const Key& k) {
  if (k.default_rule) return k.default_rule;
  return fixed_default(k).value_or("none");
}

void read(const Key& k, const toml::node& n, RunConfig& c, const std::string& source) {
  const ValueReader r(k, source);
  std::visit(
      [&](auto f) {
        using F = decltype(f);
        if constexpr (std::is_same_v<F, Choice>) {
          f.set(c, r.choice(n));
        } else if constexpr (std::is_same_v<F, Stiffness>) {
          c.contact.stiffness_spec = f.spec;
          c.contact.stiffness_value = r.number(n);
        } else {
          auto& field = f(c);
          using V = typename unwrap_optional<std::remove_reference_t<decltype(field)>>::type;
          if constexpr (std::is_same_v<V, bool>)
            field = r.boolean(n);
          else if constexpr (std::is_integral_v<V>)
            field = static_cast<V>(r.integer(n));
          else if constexpr (std::is_same_v<V, double>)
            field = r.number(n);
          else if constexpr (std::is_same_v<V, std::string>)
            field = r.text(n);
          else
            field = r.numbers(n, c.system.dimension);
        }
      },
      k.field);
}

double number_value(const Key& k, const RunConfig& c) {
  RunConfig& fields = const_cast<RunConfig&>(c);  // the accessors only name a member; nothing is changed
  if (const auto* f = std::get_if<Field<double>>(&k.field)) return (*f)(fields);
  if (const auto* f = std::get_if<Field<std::optional<double>>>(&k.field)) return (*f)(fields).value_or(0.0);
  return std::numeric_limits<double>::quiet_NaN();
}

std::string resolved_toml(const RunConfig& c) {
  toml::table out;
  for (const Key& k : keys()) {
    if (!out.contains(k.section)) out.insert(k.section, toml::table{});
    write(k, c, *out.get_as<toml::table>(k.section));
  }
  std::ostringstream os;
  os << out << "\n";
  return os.str();
}

}  // namespace partflow::config_keys

namespace partflow {

namespace {
const char* choice_name(const char* section, const char* key, int index) {
  return config_keys::find(section, key)->choices.at(static_cast<std::size_t>(index));
}
}  // namespace

// The contact law's names belong to contact/ (where the enum moves with issue 9); defined
// here until then, outside the table, which takes them from it.
const char* to_string(InitialState s) { return choice_name("run", "initial", static_cast<int>(s)); }
const char* to_string(FrictionLimit f) { return choice_name("contact", "friction_limit", static_cast<int>(f)); }

void print_config_keys(std::ostream& os) {
  using namespace config_keys;
  os << "partflow configuration keys (docs/config.md has the full reference; set them in the TOML file\n"
        "or with --set section.key=value)\n";
  std::string section;
  for (const Key& k : keys()) {
    if (k.section != section) os << "\n[" << (section = k.section) << "]\n";
    os << "  " << k.name << "  (" << type_name(k) << "; default " << default_text(k) << "; units " << k.units
       << ")\n      " << k.help;
    if (k.allowed) os << "\n      allowed: " << k.allowed;
    if (k.group) os << "\n      alternatives: at most one key of the group \"" << k.group << "\"";
    os << "\n";
  }
}

}  // namespace partflow
