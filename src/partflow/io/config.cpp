// Loading a configuration: ASCII check, TOML parse, known keys, --set, then
// every key of the table (io/config_keys.cpp) and the rules between keys,
// in the order load_config applies them.
#include "partflow/io/config.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

#include "partflow/core/vec.hpp"
#include "partflow/io/config_keys.hpp"

namespace partflow {
namespace {

using config_keys::Key;
using config_keys::keys;
using config_keys::Stiffness;

/// partflow configurations are ASCII. toml++ 3.3 (Debian 12) reaches
/// undefined behaviour (__builtin_unreachable) on some non-ASCII characters,
/// also where a malformed line makes it read ahead (found by
/// fuzz/config_fuzzer.cpp), so every non-ASCII byte is refused with its
/// position before the parser sees the text (docs/config.md).
void check_ascii(std::string_view text, const std::string& source) {
  std::size_t line = 1, column = 0;
  for (const char ch : text) {
    ++column;
    if (ch == '\n') {
      ++line;
      column = 0;
    } else if (static_cast<unsigned char>(ch) >= 0x80) {
      throw ConfigError(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                        ": a non-ASCII character; partflow configurations must be plain ASCII (file names too)");
    }
  }
}

std::string text_of(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void check_known_keys(const toml::table& root, const std::string& source) {
  for (const auto& [name, node] : root) {
    const std::string sec(name.str());
    config_keys::check_section(sec, source);
    const auto* tbl = node.as_table();
    if (!tbl) throw ConfigError(source + ": " + sec + " must be a section [" + sec + "], not a value");
    for (const auto& [key, value] : *tbl) (void)config_keys::known(sec, key.str(), source);
  }
}

/// --set section.key=value. A bare word is a string (--set contact.model=hertz); for a string or
/// choice key any unquoted value is (--set run.initial_file=1.csv).
std::pair<const Key*, toml::table> parse_assignment(const std::string& assignment) {
  const std::string source = "--set " + assignment;
  check_ascii(assignment, source);
  const auto eq = assignment.find('=');
  const auto dot_pos = assignment.find('.');
  if (eq == std::string::npos || dot_pos == std::string::npos || dot_pos > eq)
    throw ConfigError(source + ": expected section.key=value, e.g. --set contact.friction=0.1");
  const Key& key =
      config_keys::known(assignment.substr(0, dot_pos), assignment.substr(dot_pos + 1, eq - dot_pos - 1), source);
  const std::string value = assignment.substr(eq + 1);
  if (config_keys::is_text(key) && (value.empty() || (value[0] != '"' && value[0] != '\'')))
    return {&key, toml::table{{"v", value}}};
  try {
    return {&key, toml::parse("v = " + value)};
  } catch (const toml::parse_error&) {
    return {&key, toml::table{{"v", value}}};
  }
}

/// What the particles of a start file set; with initial = "file" these keys are refused.
constexpr const char* set_by_start_file[] = {"particles", "solid_fraction", "aspect", "polydispersity"};

/// Apply the overrides after the file. --set replaces within a group: a stiffness (run length,
/// cell shape) given by --set replaces the file's, and a start file (--set run.initial=file)
/// replaces the file's system.particles, solid_fraction, aspect and polydispersity; two of one
/// group given by --set are still refused.
void apply_overrides(toml::table& root, const std::vector<std::string>& overrides) {
  std::vector<std::pair<const Key*, toml::table>> sets;
  for (const auto& o : overrides) sets.push_back(parse_assignment(o));
  for (const auto& [key, value] : sets)
    for (const Key* other : config_keys::group(key->group ? key->group : ""))
      if (auto* sec = root.get_as<toml::table>(other->section)) sec->erase(other->name);
  for (const auto& [key, value] : sets)
    if (key == config_keys::find("run", "initial") && value.get("v")->value<std::string>() == "file")
      for (const char* name : set_by_start_file)
        if (auto* sec = root.get_as<toml::table>("system")) sec->erase(name);
  for (const auto& [key, value] : sets) {
    if (!root.contains(key->section)) root.insert(key->section, toml::table{});
    root.get_as<toml::table>(key->section)->insert_or_assign(key->name, *value.get("v"));
  }
}

/// Reads the keys of the table from the TOML tree, each checked for its type and range.
class Reader {
 public:
  Reader(const toml::table& root, std::string source) : root_(root), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ConfigError(source_ + ": " + key + ": " + what);
  }
  void require(bool ok, const std::string& key, double value, const std::string& allowed) const {
    if (!ok) fail(key, "value " + text_of(value) + " is out of range: " + allowed);
  }
  const toml::node* find(std::string_view section, std::string_view key) const {
    const auto* sec = root_.get_as<toml::table>(section);
    return sec ? sec->get(key) : nullptr;
  }
  bool given(std::string_view section, std::string_view key) const { return find(section, key) != nullptr; }

 private:
  const toml::table& root_;
  std::string source_;
};

// Rules between keys, applied in this order after every key is read.

/// At most one key of each group of alternatives; exactly one stiffness.
void one_key_per_group(const Reader& r) {
  for (const std::string& group : config_keys::group_names()) {
    const std::vector<const Key*> members = config_keys::group(group);
    std::string names, given, last_given;
    for (std::size_t i = 0; i < members.size(); ++i) {
      names += (i == 0 ? "" : i + 1 == members.size() ? " or " : ", ") + std::string(members[i]->name);
      if (r.given(members[i]->section, members[i]->name))
        given += (given.empty() ? "" : ", ") + std::string(members[i]->name), last_given = members[i]->dotted();
    }
    const bool required = group == "stiffness";
    const std::string give = required ? "give exactly one of " + names : "give either " + names + ", not both";
    if (given.find(',') != std::string::npos)
      r.fail(last_given, "more than one " + group + " given (" + given + "): " + give);
    if (required && given.empty()) r.fail(members[0]->section, "no " + group + " given: " + give);
  }
}

void exponent_only_with_power(const Reader& r, const RunConfig& c) {
  const bool power = c.contact.model == NormalModel::power;
  if (c.contact.exponent && !power)
    r.fail("contact.exponent",
           "is only used with model = \"power\" (model is \"" + std::string(to_string(c.contact.model)) + "\")");
  if (power && !c.contact.exponent)
    r.fail("contact.exponent", "is required with model = \"power\" (F = k0 delta^n, Campbell 2002 eq 6.3)");
}

void solid_fraction_below_close_packing(const Reader& r, const RunConfig& c) {
  const bool disks = c.system.dimension == 2;
  const double max_packing = disks ? pi / (2.0 * std::sqrt(3.0)) : pi / (3.0 * std::sqrt(2.0));
  if (c.system.solid_fraction)
    r.require(*c.system.solid_fraction < max_packing, "system.solid_fraction", *c.system.solid_fraction,
              "0 < solid_fraction < " + std::to_string(max_packing) +
                  (disks ? " (hexagonal packing of disks)" : " (close packing of spheres)"));
}

/// 2D starts on a lattice by default (Babic 1990 section 3.2), 3D by random growth (Campbell 2002 section 2).
void initial_state_for_dimension(const Reader& r, RunConfig& c) {
  if (!r.given("run", "initial") && c.system.dimension == 3) c.run.initial = InitialState::random_grow;
  if (c.run.initial != InitialState::hexagonal) return;
  if (c.system.dimension == 3)
    r.fail("run.initial",
           "value \"hexagonal\" is a 2D start (Babic 1990 section 3.2); in 3D use \"random-grow\" "
           "(Campbell 2002 section 2) or \"file\"");
  if (c.system.box)
    r.fail("system.box",
           "a hexagonal start sets the cell from the lattice; give system.solid_fraction and "
           "system.aspect instead");
  if (c.system.particles && *c.system.particles % 2 != 0)
    r.fail("run.initial", "value \"hexagonal\" needs system.particles = nx * ny with an even number of rows ny (got " +
                              std::to_string(*c.system.particles) + "); use an even N or \"random-grow\"");
}

/// The warm-up not given is a sixth of the run (the built-in case: 10 of 60 strain), so that
/// --set run.strain scales it, and covers the growth of a random-grow start; with run.steps
/// (no strain before dt is derived) it is 0, or run.grow_strain.
void warmup_and_growth_within_run(const Reader& r, RunConfig& c) {
  if (!c.run.strain && !c.run.steps) c.run.strain = 20.0;
  const bool grow = c.run.initial == InitialState::random_grow;
  if (grow && c.run.strain && *c.run.strain <= c.run.grow_strain)
    r.fail("run.strain",
           "value " + text_of(*c.run.strain) + " must exceed run.grow_strain = " + text_of(c.run.grow_strain));
  if (!r.given("run", "warmup_strain")) {
    c.run.warmup_strain = std::max(c.run.strain ? *c.run.strain / 6.0 : 0.0, grow ? c.run.grow_strain : 0.0);
    return;
  }
  if (c.run.strain)
    r.require(c.run.warmup_strain < *c.run.strain, "run.warmup_strain", c.run.warmup_strain,
              "warmup_strain < run.strain = " + text_of(*c.run.strain) + " (leave it out to get run.strain / 6)");
  if (grow && c.run.warmup_strain < c.run.grow_strain)
    r.fail("run.warmup_strain", "value " + text_of(c.run.warmup_strain) + " is smaller than run.grow_strain = " +
                                    text_of(c.run.grow_strain) + ": averages would include the growth phase");
}

/// A file start takes N, the diameters and (a snapshot) the cell from the file; keys that would
/// be ignored are refused, and a file is only read with initial = "file".
void file_start_takes_particles_from_the_file(const Reader& r, const RunConfig& c) {
  const bool file = c.run.initial == InitialState::file;
  if (!file && !c.run.initial_file.empty())
    r.fail("run.initial_file",
           "is only read with run.initial = \"file\" (initial is \"" + std::string(to_string(c.run.initial)) + "\")");
  if (!file && c.run.initial_max_overlap)
    r.fail("run.initial_max_overlap", "value " + text_of(*c.run.initial_max_overlap) +
                                          " is only used with run.initial = \"file\" (initial is \"" +
                                          std::string(to_string(c.run.initial)) + "\"): leave it out");
  if (!file) return;
  if (c.run.initial_file.empty())
    r.fail("run.initial_file", "is required with initial = \"file\" (a CSV file or a partflow HDF5 snapshot)");
  const std::string& f = c.run.initial_file;
  if (!(f.size() >= 3 && f.compare(f.size() - 3, 3, ".h5") == 0) && !c.system.box)
    r.fail("system.box", "is required with initial = \"file\" from CSV (the file holds particles, not the cell)");
  for (const char* key : set_by_start_file)  // a polydispersity of 0 (the resolved default) sets nothing
    if (r.given("system", key) && !(std::string_view(key) == "polydispersity" && c.system.polydispersity == 0.0))
      r.fail(std::string("system.") + key, "is set by run.initial_file (the file's particles); leave it out");
}

void cell_from_count_and_fraction(const Reader& r, const RunConfig& c) {
  if (c.run.initial == InitialState::file) return;
  const bool has_n = c.system.particles.has_value(), has_phi = c.system.solid_fraction.has_value();
  if (c.system.box && has_n == has_phi)
    r.fail("system.box",
           std::string("with a box give system.particles or system.solid_fraction") + (has_n ? ", not both" : ""));
  if (!c.system.box && !has_n) r.fail("system.particles", "is required (the number of particles N)");
  if (!c.system.box && !has_phi) r.fail("system.solid_fraction", "is required (C in 2D, nu in 3D)");
}

/// Every strain (units "strain") becomes a step count strain / (gammadot dt); refuse more steps
/// than run.steps allows, or a time step that is not a finite positive number, before anything
/// converts them (a double beyond int64 is undefined behaviour). Bound: dt >= dt_fraction T_bc of
/// the lightest pair with zeta_n = 0 (Babic eq 8), T_bc = pi sqrt(m_min / 2k), m_min >= m (1 - p)^Dim
/// (a file start's lightest particle is not known here); k as derive_plan (run/plan.cpp).
void step_counts_bounded(const Reader& r, const RunConfig& c) {
  const double d = c.system.diameter, g = c.shear_rate, v = c.contact.stiffness_value;
  const double m = c.system.density * (c.system.dimension == 2 ? particle_volume<2>(d) : particle_volume<3>(d));
  double k = m * g * g / (v * v);  // B = gammadot sqrt(m / k)
  if (c.contact.stiffness_spec == StiffnessSpec::k_star)
    k = v * c.system.density * std::pow(d, c.system.dimension) * g * g;
  if (c.contact.stiffness_spec == StiffnessSpec::stiffness) k = v * std::pow(d, c.contact.exponent.value_or(1.0) - 1.0);
  const double m_min = m * std::pow(1.0 - c.system.polydispersity, c.system.dimension);
  const double strain_per_step = g * c.run.dt_fraction * pi * std::sqrt(m_min / (2.0 * k));
  std::string stiffness;
  for (const Key& key : keys())
    if (const auto* spec = std::get_if<Stiffness>(&key.field); spec && spec->spec == c.contact.stiffness_spec)
      stiffness = key.dotted();
  if (!(std::isfinite(k) && k > 0.0 && std::isfinite(strain_per_step) && strain_per_step > 0.0))
    r.fail(stiffness, "with system.diameter, system.density and shear.rate this gives k = " + text_of(k) +
                          ", m = " + text_of(m) + " and gammadot dt = " + text_of(strain_per_step) +
                          ": not a finite positive time step");
  const double max_steps = config_keys::find("run", "steps")->range.hi;
  for (const Key& key : keys()) {
    const double strain = std::string_view(key.units) == "strain" ? config_keys::number_value(key, c) : 0.0;
    if (strain > 0.0 && !(strain / strain_per_step <= max_steps))
      r.fail(key.dotted(), "value " + text_of(strain) + " is about " + text_of(strain / strain_per_step) +
                               " time steps (gammadot dt >= " + text_of(strain_per_step) + "); at most " +
                               text_of(max_steps) + " steps are allowed");
  }
}

/// The height controller's time constant only with a target pressure; 1 strain by default.
void pressure_time_only_with_pressure(const Reader& r, RunConfig& c) {
  if (c.shear_pressure_time && !c.shear_pressure)
    r.fail("shear.pressure_time", "is only used with shear.pressure (the target tau_yy of a pressure-controlled cell)");
  if (c.shear_pressure && !c.shear_pressure_time) c.shear_pressure_time = 1.0;
}

}  // namespace

std::string default_config_toml() {
  return R"(# Built-in default: Babic, Shen & Shen (1990) Table 2, B = 0.01, C = 0.8.
# The warm-up is left to its default, run.strain / 6 (here 66.7), so that --set run.strain scales it.
[system]
dimension = 2
particles = 30
solid_fraction = 0.8

[contact]
model = "linear"
B = 0.01
restitution = 0.8
friction = 0.5
tangential_stiffness_ratio = 0.8

[shear]
rate = 1.0

[run]
strain = 400.0
initial = "hexagonal"
fluctuation = 0.5
seed = 1
)";
}

toml::table parse_toml(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << source << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": malformed TOML: " << e.description();
    throw ConfigError(os.str());
  }
}

RunConfig load_config(const std::string& toml_text_in, const std::string& source,
                      const std::vector<std::string>& overrides) {
  // A leading UTF-8 byte-order mark is harmless; any other non-ASCII byte is refused.
  constexpr std::string_view bom = "\xEF\xBB\xBF";
  std::string_view toml_text = toml_text_in;
  if (toml_text.substr(0, 3) == bom) toml_text.remove_prefix(3);
  check_ascii(toml_text, source);
  toml::table root = parse_toml(toml_text, source);
  check_known_keys(root, source);
  apply_overrides(root, overrides);

  const Reader r(root, source);
  RunConfig c;
  c.source = source;
  for (const Key& k : keys())
    if (const toml::node* n = r.find(k.section, k.name)) config_keys::read(k, *n, c, source);
  one_key_per_group(r);
  exponent_only_with_power(r, c);
  solid_fraction_below_close_packing(r, c);
  initial_state_for_dimension(r, c);
  warmup_and_growth_within_run(r, c);
  file_start_takes_particles_from_the_file(r, c);
  cell_from_count_and_fraction(r, c);
  step_counts_bounded(r, c);
  pressure_time_only_with_pressure(r, c);
  c.resolved_toml = config_keys::resolved_toml(c);
  return c;
}

RunConfig load_config_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the configuration file (does it exist and is it readable?)");
  std::ostringstream os;
  os << in.rdbuf();
  return load_config(os.str(), path, overrides);
}

}  // namespace partflow
