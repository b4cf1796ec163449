#include "partflow/io/particle_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "partflow/io/config.hpp"
#include "partflow/io/hdf5.hpp"

namespace partflow {
namespace {

namespace fs = std::filesystem;

std::string trimmed(std::string s) {
  s.erase(0, s.find_first_not_of(" \t\r"));
  s.erase(s.find_last_not_of(" \t\r") + 1);
  return s;
}

std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(trimmed(cell));
  return cells;
}

}  // namespace

template <int Dim>
ParticleFile<Dim> read_particle_csv(std::istream& in, const std::string& source) {
  const std::vector<std::string> required =
      Dim == 2 ? std::vector<std::string>{"x", "y", "vx", "vy", "wz", "diameter"}
               : std::vector<std::string>{"x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "diameter"};
  std::string line;
  if (!std::getline(in, line)) throw ConfigError(source + ": empty file; expected a header row");
  const std::vector<std::string> header = cells_of(line);
  std::map<std::string, std::size_t> column;
  for (std::size_t k = 0; k < header.size(); ++k) column[header[k]] = k;
  for (const auto& r : required)
    if (!column.count(r))
      throw ConfigError(source + ": header has no column \"" + r + "\"; a " + std::to_string(Dim) +
                        "D file needs x, y" + (Dim == 3 ? ", z" : "") + ", velocities, spins and diameter");
  const auto column_name = [&](std::size_t k) {
    return k < header.size() ? "column \"" + header[k] + "\"" : "column " + std::to_string(k + 1);
  };
  const std::size_t dcol = column.at("diameter");
  std::vector<std::vector<double>> rows;
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string at = source + ":" + std::to_string(lineno) + ": ";
    const std::vector<std::string> cells = cells_of(line);
    std::vector<double> v;
    for (std::size_t k = 0; k < cells.size(); ++k) {
      const std::string& cell = cells[k];
      std::size_t used = 0;
      double x = NAN;
      try {
        x = std::stod(cell, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != cell.size() || !std::isfinite(x))
        throw ConfigError(at + "value \"" + cell + "\" in " + column_name(k) + " is not a finite number");
      v.push_back(x);
    }
    if (v.size() < header.size())
      throw ConfigError(at + std::to_string(v.size()) + " values, header has " + std::to_string(header.size()));
    if (!(v[dcol] > 0.0))
      throw ConfigError(at + "value \"" + cells[dcol] + "\" in " + column_name(dcol) + ": the diameter of particle " +
                        std::to_string(rows.size()) + " must be > 0");
    rows.push_back(std::move(v));
  }
  if (rows.size() < 2) throw ConfigError(source + ": needs at least 2 particles, found " + std::to_string(rows.size()));
  ParticleFile<Dim> f;
  f.position.resize(rows.size());
  f.velocity.resize(rows.size());
  f.angular_velocity.resize(rows.size());
  f.diameter.resize(rows.size());
  const char* axes[] = {"x", "y", "z"};
  const char* vel[] = {"vx", "vy", "vz"};
  const char* spin3[] = {"wx", "wy", "wz"};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& v = rows[i];
    f.diameter[i] = v[dcol];
    for (int a = 0; a < Dim; ++a) {
      f.position[i][a] = v[column.at(axes[a])];
      f.velocity[i][a] = v[column.at(vel[a])];
    }
    if constexpr (Dim == 2)
      f.angular_velocity[i][0] = v[column.at("wz")];
    else
      for (int a = 0; a < 3; ++a) f.angular_velocity[i][a] = v[column.at(spin3[a])];
  }
  return f;
}

template <int Dim>
ParticleFile<Dim> read_particle_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the initial configuration (run.initial_file)");
  return read_particle_csv<Dim>(in, path);
}

// ---------------------------------------------------------------------------
// partflow HDF5 snapshots (layout: docs/outputs.md, "Snapshots"; io/snapshot.cpp)

namespace {

std::vector<double> read_doubles(hid_t g, const char* name, const std::vector<hsize_t>& want, const std::string& path) {
  const hdf5::Handle ds = hdf5::open_dataset(g, name);
  if (!ds.valid()) throw ConfigError(path + ": snapshot has no dataset \"" + name + "\"");
  const auto dims = hdf5::dataset_extent(ds.get());
  if (!dims) throw ConfigError(path + ": cannot read the shape of snapshot dataset \"" + name + "\"");
  if (*dims != want) {
    std::string got, exp;
    for (auto d : *dims) got += (got.empty() ? "" : " x ") + std::to_string(d);
    for (auto d : want) exp += (exp.empty() ? "" : " x ") + std::to_string(d);
    throw ConfigError(path + ": snapshot dataset \"" + name + "\" is " + got + ", expected " + exp);
  }
  auto v = hdf5::read_doubles(ds.get());
  if (!v) throw ConfigError(path + ": cannot read snapshot dataset \"" + name + "\"");
  return std::move(*v);
}

std::vector<double> read_attribute(hid_t g, const char* name, const std::string& path) {
  if (!hdf5::has_attribute(g, name)) throw ConfigError(path + ": snapshot has no attribute \"" + name + "\"");
  auto v = hdf5::read_attribute_doubles(g, name);
  if (!v) throw ConfigError(path + ": cannot read snapshot attribute \"" + name + "\"");
  return std::move(*v);
}

std::vector<std::string> snapshot_names(hid_t group, const std::string& path) {
  auto names = hdf5::member_names(group);
  if (!names) throw ConfigError(path + ": cannot list the snapshots of the index");
  return std::move(*names);
}

hdf5::File open_file(const std::string& path) {
  if (!fs::is_regular_file(path))
    throw ConfigError(path + ": cannot open the snapshot file (run.initial_file): no such file");
  try {
    return hdf5::File::open_read_only(path);
  } catch (const hdf5::Error&) {
    throw ConfigError(path +
                      ": not an HDF5 file (run.initial_file ending in .h5 must be a partflow "
                      "snapshot: DIR/snapshots.h5 or DIR/snapshots/NNNNNN.h5)");
  }
}

}  // namespace

std::size_t snapshot_count(const std::string& path) {
  const hdf5::QuietErrors quiet;
  const hdf5::File file = open_file(path);
  if (hdf5::has_link(file.id(), "snapshots")) {
    const hdf5::Handle g = hdf5::open_group(file.id(), "snapshots");
    if (!g.valid()) throw ConfigError(path + ": cannot open the group /snapshots");
    return snapshot_names(g.get(), path).size();
  }
  return hdf5::has_link(file.id(), "snapshot") ? 1 : 0;
}

template <int Dim>
ParticleFile<Dim> read_snapshot(const std::string& path, long index) {
  const hdf5::QuietErrors quiet;
  const hdf5::File file = open_file(path);
  ParticleFile<Dim> s;
  hdf5::Handle g;
  if (hdf5::has_link(file.id(), "snapshots")) {
    const hdf5::Handle all = hdf5::open_group(file.id(), "snapshots");
    if (!all.valid()) throw ConfigError(path + ": cannot open the group /snapshots");
    const auto names = snapshot_names(all.get(), path);
    if (names.empty()) throw ConfigError(path + ": the snapshot index holds no snapshots");
    const long k = index < 0 ? static_cast<long>(names.size()) + index : index;
    if (k < 0 || k >= static_cast<long>(names.size()))
      throw ConfigError(path + ": snapshot " + std::to_string(index) + " requested, the file holds " +
                        std::to_string(names.size()));
    s.name = names[static_cast<std::size_t>(k)];
    // The snapshots are external links to snapshots/NNNNNN.h5 next to the index.
    std::string prefix = fs::path(path).parent_path().string();
    if (!prefix.empty()) prefix += "/";
    g = hdf5::open_group(all.get(), s.name, prefix);
    if (!g.valid())
      throw ConfigError(path + ": cannot open snapshot " + s.name + " (its file " + prefix + "snapshots/" + s.name +
                        ".h5 is missing or damaged)");
  } else if (hdf5::has_link(file.id(), "snapshot")) {
    g = hdf5::open_group(file.id(), "snapshot");
    if (!g.valid()) throw ConfigError(path + ": cannot open the group /snapshot");
    s.name = fs::path(path).stem().string();
  } else {
    throw ConfigError(path + ": not a partflow snapshot (no group /snapshots or /snapshot)");
  }
  // Attributes are doubles in the file: range-check before any integer cast
  // (a damaged file may hold anything; found by fuzz/snapshot_fuzzer).
  const double dimension = read_attribute(g.get(), "dimension", path)[0];
  if (dimension != 2.0 && dimension != 3.0)
    throw ConfigError(path + ": snapshot attribute \"dimension\" is " + std::to_string(dimension) +
                      ", expected 2 or 3");
  const int dim = static_cast<int>(dimension);
  if (dim != Dim)
    throw ConfigError(path + ": the snapshot is " + std::to_string(dim) +
                      "D but system.dimension = " + std::to_string(Dim));
  const auto lengths = read_attribute(g.get(), "box", path);
  if (lengths.size() != static_cast<std::size_t>(Dim))
    throw ConfigError(path + ": snapshot attribute \"box\" has " + std::to_string(lengths.size()) +
                      " values, expected " + std::to_string(Dim));
  s.time = read_attribute(g.get(), "time", path)[0];
  s.strain = read_attribute(g.get(), "strain", path)[0];
  const double step = read_attribute(g.get(), "step", path)[0];
  if (!(step >= 0.0 && step < 9.0e18) || step != std::floor(step))
    throw ConfigError(path + ": snapshot attribute \"step\" is " + std::to_string(step) +
                      ", expected a whole number >= 0");
  s.step = static_cast<std::int64_t>(step);
  s.lees_edwards_offset = read_attribute(g.get(), "lees_edwards_offset", path)[0];

  hsize_t n = 0;
  {
    const hdf5::Handle dia_ds = hdf5::open_dataset(g.get(), "diameter");
    if (!dia_ds.valid()) throw ConfigError(path + ": snapshot has no dataset \"diameter\"");
    const auto dims = hdf5::dataset_extent(dia_ds.get());
    if (!dims || dims->size() != 1) throw ConfigError(path + ": snapshot dataset \"diameter\" is not 1-D");
    n = (*dims)[0];
  }
  if (n < 2) throw ConfigError(path + ": needs at least 2 particles, found " + std::to_string(n));
  s.diameter = read_doubles(g.get(), "diameter", {n}, path);
  const auto pos = read_doubles(g.get(), "position", {n, 3}, path);
  const auto vel = read_doubles(g.get(), "velocity", {n, 3}, path);
  const auto spin = read_doubles(g.get(), "angular_velocity", {n, 3}, path);

  Vec<Dim> l;
  for (int a = 0; a < Dim; ++a) {
    l[a] = lengths[static_cast<std::size_t>(a)];
    if (!(l[a] > 0.0)) throw ConfigError(path + ": snapshot box length " + std::to_string(a) + " is not > 0");
  }
  s.box = l;
  s.position.resize(n);
  s.velocity.resize(n);
  s.angular_velocity.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(s.diameter[i] > 0.0)) throw ConfigError(path + ": particle " + std::to_string(i) + ": diameter must be > 0");
    for (int a = 0; a < Dim; ++a) {
      s.position[i][a] = pos[3 * i + a];
      s.velocity[i][a] = vel[3 * i + a];
    }
    if constexpr (Dim == 2)
      s.angular_velocity[i][0] = spin[3 * i + 2];
    else
      for (int a = 0; a < 3; ++a) s.angular_velocity[i][a] = spin[3 * i + a];
  }
  return s;
}

template <int Dim>
ParticleData<Dim> to_particle_data(const ParticleFile<Dim>& f, double density, const LeesEdwardsBox<Dim>& box) {
  ParticleData<Dim> p;
  p.resize(f.size());
  // LeesEdwardsBox::wrap moves a particle by one cell length at a time (it is made for particles that
  // left the cell in the last step): a position far outside, such as y = 1e300, would never come back
  // (found by fuzz/particle_csv_fuzzer). Files from other codes may hold unwrapped positions, a few
  // cells out; more than max_cells lengths is no position in this cell.
  constexpr double max_cells = 1000.0;
  for (std::size_t i = 0; i < f.size(); ++i)
    for (int a = 0; a < Dim; ++a) {
      const double x = f.position[i][a], l = box.length(a);
      if (!(std::abs(x) <= max_cells * l)) {
        std::ostringstream m;
        m << "run.initial_file: particle " << i << ": "
          << "xyz"[a] << " = " << x << " is more than " << max_cells << " cell lengths (L = " << l << ") from the cell";
        throw ConfigError(m.str());
      }
    }
  for (std::size_t i = 0; i < f.size(); ++i) {
    p.set_particle(i, f.diameter[i], density);
    p.position[i] = f.position[i];
    p.velocity[i] = f.velocity[i];
    p.angular_velocity[i] = f.angular_velocity[i];
    box.wrap(p.position[i], p.velocity[i]);
  }
  return p;
}

template ParticleFile<2> read_particle_csv<2>(std::istream&, const std::string&);
template ParticleFile<2> read_particle_csv<2>(const std::string&);
template ParticleFile<2> read_snapshot<2>(const std::string&, long);
template ParticleData<2> to_particle_data<2>(const ParticleFile<2>&, double, const LeesEdwardsBox<2>&);
template ParticleFile<3> read_particle_csv<3>(std::istream&, const std::string&);
template ParticleFile<3> read_particle_csv<3>(const std::string&);
template ParticleFile<3> read_snapshot<3>(const std::string&, long);
template ParticleData<3> to_particle_data<3>(const ParticleFile<3>&, double, const LeesEdwardsBox<3>&);

}  // namespace partflow
