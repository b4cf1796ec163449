#include "partflow/io/snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <hdf5.h>

#include "partflow/io/config.hpp"
#include "partflow/io/output.hpp"
#include "partflow/sim/simulation.hpp"

namespace partflow {
namespace {

namespace fs = std::filesystem;

/// An HDF5 identifier closed on scope exit.
class Hid {
 public:
  Hid(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Hid(Hid&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() {
    if (id_ >= 0) close_(id_);
  }
  operator hid_t() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// Silences the HDF5 error stack while probing files; restores it after.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

std::string snapshot_name(std::size_t k) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06zu", k);
  return buf;
}

void write_dataset(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, const void* data,
                   std::vector<hsize_t> dims, const std::string& where) {
  const Hid space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  const Hid ds(H5Dcreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  if (!ds.ok() || (count > 0 && H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0))
    throw std::runtime_error("cannot write dataset " + std::string(name) + " in " + where);
}

void write_attribute(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, const void* data, hsize_t n,
                     const std::string& where) {
  const Hid space(n == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  const Hid attr(H5Acreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Awrite(attr, mem_type, data) < 0)
    throw std::runtime_error("cannot write attribute " + std::string(name) + " in " + where);
}
void attr_double(hid_t loc, const char* name, double v, const std::string& where) {
  write_attribute(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v, 0, where);
}
void attr_int(hid_t loc, const char* name, std::int64_t v, const std::string& where) {
  write_attribute(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v, 0, where);
}
void attr_string(hid_t loc, const char* name, const std::string& v, const std::string& where) {
  const Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, std::max<std::size_t>(1, v.size()));
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  const Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  const Hid attr(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok() || H5Awrite(attr, type, v.data()) < 0)
    throw std::runtime_error("cannot write attribute " + std::string(name) + " in " + where);
}

/// Create `path` through a temporary name; `fill` writes the contents.
template <class Fill>
void write_h5_atomic(const fs::path& path, Fill fill) {
  const fs::path tmp = path.parent_path() / ("." + path.filename().string() + ".tmp");
  {
    const Hid file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) throw std::runtime_error("cannot create " + tmp.string());
    fill(static_cast<hid_t>(file), tmp.string());
    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) throw std::runtime_error("cannot flush " + tmp.string());
  }
  fs::rename(tmp, path);
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

}  // namespace

SnapshotWriter::SnapshotWriter(std::string dir) : dir_(std::move(dir)) {
  const fs::path d(dir_);
  fs::remove_all(d / "snapshots");
  for (const char* f : {"snapshots.h5", "snapshots.xmf", "snapshots.dump"}) fs::remove(d / f);
  fs::create_directories(d / "snapshots");
}

template <int Dim>
void SnapshotWriter::write(const Simulation<Dim>& sim) {
  if (sim.steps_done() == last_step_) return;
  last_step_ = sim.steps_done();
  dimension_ = Dim;
  const auto& p = sim.particles();
  const auto& box = sim.box();
  const std::size_t n = p.size();
  const auto contacts = sim.contacts();
  const std::size_t m = contacts.size();

  // Particles, padded to 3 components (z = 0 and spin (0, 0, w_z) in 2D).
  std::vector<double> pos(3 * n, 0.0), vel(3 * n, 0.0), spin(3 * n, 0.0), dia(n);
  // Written in the order of the particles' initial numbers, whatever order
  // the engine keeps them in (spatial sorting), so that row q of every
  // snapshot is the same particle (ParaView, OVITO and h5py follow rows).
  std::vector<std::int32_t> id(n);
  std::vector<std::uint32_t> row_of(n);  // engine index -> output row
  for (std::size_t i = 0; i < n; ++i) row_of[i] = p.id[i];
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t q = row_of[i];
    for (int a = 0; a < Dim; ++a) {
      pos[3 * q + a] = p.position[i][a];
      vel[3 * q + a] = p.velocity[i][a];
    }
    if constexpr (Dim == 2) spin[3 * q + 2] = p.angular_velocity[i][0];
    else for (int a = 0; a < 3; ++a) spin[3 * q + a] = p.angular_velocity[i][a];
    dia[q] = 2.0 * p.radius[i];
    id[q] = static_cast<std::int32_t>(q);
  }
  // Contacts: pairs, force on the partner, its normal component, branch
  // vector, and segment end points x_first, x_first + branch (which stay
  // near the cell instead of spanning it when the pair is across a boundary).
  std::vector<std::int32_t> pairs(2 * m), segments(2 * m);
  std::vector<double> force(3 * m, 0.0), branch(3 * m, 0.0), normal_force(m), points(6 * m, 0.0);
  for (std::size_t k = 0; k < m; ++k) {
    const auto& c = contacts[k];
    pairs[2 * k] = static_cast<std::int32_t>(row_of[c.first]);
    pairs[2 * k + 1] = static_cast<std::int32_t>(row_of[c.partner]);
    segments[2 * k] = static_cast<std::int32_t>(2 * k);
    segments[2 * k + 1] = static_cast<std::int32_t>(2 * k + 1);
    const double len = norm(c.branch);
    normal_force[k] = len > 0.0 ? dot(c.force, c.branch) / len : 0.0;
    for (int a = 0; a < Dim; ++a) {
      force[3 * k + a] = c.force[a];
      branch[3 * k + a] = c.branch[a];
      points[6 * k + a] = p.position[c.first][a];
      points[6 * k + 3 + a] = p.position[c.first][a] + c.branch[a];
    }
  }

  const std::string name = snapshot_name(entries_.size());
  const double time = sim.time();
  const double strain = box.shear_rate() * time;
  const fs::path file = fs::path(dir_) / "snapshots" / (name + ".h5");
  write_h5_atomic(file, [&](hid_t f, const std::string& where) {
    const Hid g(H5Gcreate2(f, "snapshot", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!g.ok()) throw std::runtime_error("cannot create group /snapshot in " + where);
    const hsize_t hn = n, hm = m;
    write_dataset(g, "id", H5T_STD_I32LE, H5T_NATIVE_INT32, id.data(), {hn}, where);
    write_dataset(g, "position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pos.data(), {hn, 3}, where);
    write_dataset(g, "velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, vel.data(), {hn, 3}, where);
    write_dataset(g, "angular_velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, spin.data(), {hn, 3}, where);
    write_dataset(g, "diameter", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, dia.data(), {hn}, where);
    write_dataset(g, "contact_pairs", H5T_STD_I32LE, H5T_NATIVE_INT32, pairs.data(), {hm, 2}, where);
    write_dataset(g, "contact_force", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, force.data(), {hm, 3}, where);
    write_dataset(g, "contact_normal_force", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, normal_force.data(), {hm}, where);
    write_dataset(g, "contact_branch", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, branch.data(), {hm, 3}, where);
    write_dataset(g, "contact_points", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, points.data(), {2 * hm, 3}, where);
    write_dataset(g, "contact_segments", H5T_STD_I32LE, H5T_NATIVE_INT32, segments.data(), {hm, 2}, where);
    attr_double(g, "time", time, where);
    attr_double(g, "strain", strain, where);
    attr_int(g, "step", sim.steps_done(), where);
    attr_int(g, "dimension", Dim, where);
    double lengths[3] = {0.0, 0.0, 0.0};
    for (int a = 0; a < Dim; ++a) lengths[a] = box.length(a);
    write_attribute(g, "box", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, lengths, Dim, where);
    attr_double(g, "lees_edwards_offset", box.lees_edwards_offset(), where);
    attr_double(g, "shear_rate", box.shear_rate(), where);
    attr_int(g, "particles", static_cast<std::int64_t>(n), where);
    attr_int(g, "contacts", static_cast<std::int64_t>(m), where);
    attr_string(g, "partflow_version", version_string(), where);
  });
  entries_.push_back({name, time, n, m});
  write_index();
  write_xdmf();

  // LAMMPS-style dump frame. The Lees-Edwards offset is the xy tilt of a
  // triclinic cell (the image above is displaced by (offset, L_y)), taken in
  // [-L_x/2, L_x/2); x is wrapped into that parallelogram (a shift by L_x,
  // which changes no velocity). Ids are 1-based: id = HDF5 index + 1.
  const double lx = box.length(0), ly = box.length(1);
  double tilt = box.lees_edwards_offset();
  if (tilt >= 0.5 * lx) tilt -= lx;
  double zlo, zhi;
  if constexpr (Dim == 3) {
    zlo = 0.0;
    zhi = box.length(2);
  } else {
    const double dmax = n ? *std::max_element(dia.begin(), dia.end()) : 1.0;
    zlo = -0.5 * dmax;
    zhi = 0.5 * dmax;
  }
  std::ostringstream os;
  os << "ITEM: TIMESTEP\n" << sim.steps_done() << "\nITEM: NUMBER OF ATOMS\n" << n << "\n"
     << "ITEM: BOX BOUNDS xy xz yz pp pp " << (Dim == 3 ? "pp" : "ff") << "\n"
     << fmt(std::min(0.0, tilt)) << " " << fmt(lx + std::max(0.0, tilt)) << " " << fmt(tilt) << "\n"
     << "0 " << fmt(ly) << " 0\n"
     << fmt(zlo) << " " << fmt(zhi) << " 0\n"
     << "ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz radius\n";
  for (std::size_t i = 0; i < n; ++i) {
    double x = pos[3 * i];
    x -= lx * std::floor((x - tilt * pos[3 * i + 1] / ly) / lx);
    os << i + 1 << " 1 " << fmt(x);
    for (int a = 1; a < 3; ++a) os << " " << fmt(pos[3 * i + a]);
    for (int a = 0; a < 3; ++a) os << " " << fmt(vel[3 * i + a]);
    for (int a = 0; a < 3; ++a) os << " " << fmt(spin[3 * i + a]);
    os << " " << fmt(0.5 * dia[i]) << "\n";
  }
  const std::string frame = os.str();
  std::ofstream dump(fs::path(dir_) / "snapshots.dump", std::ios::binary | std::ios::app);
  dump.write(frame.data(), static_cast<std::streamsize>(frame.size()));
  dump.flush();
  if (!dump) throw std::runtime_error("cannot append to " + (fs::path(dir_) / "snapshots.dump").string());
}

void SnapshotWriter::write_index() const {
  write_h5_atomic(fs::path(dir_) / "snapshots.h5", [&](hid_t f, const std::string& where) {
    const Hid g(H5Gcreate2(f, "snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!g.ok()) throw std::runtime_error("cannot create group /snapshots in " + where);
    for (const auto& e : entries_) {
      const std::string target = "snapshots/" + e.name + ".h5";
      if (H5Lcreate_external(target.c_str(), "/snapshot", g, e.name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
        throw std::runtime_error("cannot link " + target + " in " + where);
    }
    attr_int(f, "dimension", dimension_, where);
    attr_int(f, "snapshots", static_cast<std::int64_t>(entries_.size()), where);
    attr_string(f, "partflow_version", version_string(), where);
  });
}

void SnapshotWriter::write_xdmf() const {
  std::ostringstream x;
  auto item = [&](const std::string& file, const char* dataset, const std::string& dims, bool integer) {
    x << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << (integer ? "Int" : "Float")
      << "\" Precision=\"" << (integer ? 4 : 8) << "\" Format=\"HDF\">" << file << ":/snapshot/" << dataset
      << "</DataItem>";
  };
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n <Domain>\n"
    << "  <Grid Name=\"partflow\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& e : entries_) {
    const std::string file = "snapshots/" + e.name + ".h5";
    const std::string n = std::to_string(e.particles), m = std::to_string(e.contacts);
    x << "   <Grid Name=\"" << e.name << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
      << "    <Time Value=\"" << fmt(e.time) << "\"/>\n"
      << "    <Grid Name=\"particles\" GridType=\"Uniform\">\n"
      << "     <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\">";
    item(file, "id", n, true);
    x << "</Topology>\n     <Geometry GeometryType=\"XYZ\">";
    item(file, "position", n + " 3", false);
    x << "</Geometry>\n";
    for (const char* v : {"velocity", "angular_velocity"}) {
      x << "     <Attribute Name=\"" << v << "\" AttributeType=\"Vector\" Center=\"Node\">";
      item(file, v, n + " 3", false);
      x << "</Attribute>\n";
    }
    x << "     <Attribute Name=\"diameter\" AttributeType=\"Scalar\" Center=\"Node\">";
    item(file, "diameter", n, false);
    x << "</Attribute>\n     <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">";
    item(file, "id", n, true);
    x << "</Attribute>\n    </Grid>\n";
    // The contact network as line segments; left out of a snapshot without
    // contacts (an empty topology is not valid XDMF).
    if (e.contacts > 0) {
      x << "    <Grid Name=\"contacts\" GridType=\"Uniform\">\n"
        << "     <Topology TopologyType=\"Polyline\" NumberOfElements=\"" << m << "\" NodesPerElement=\"2\">";
      item(file, "contact_segments", m + " 2", true);
      x << "</Topology>\n     <Geometry GeometryType=\"XYZ\">";
      item(file, "contact_points", std::to_string(2 * e.contacts) + " 3", false);
      x << "</Geometry>\n     <Attribute Name=\"contact_normal_force\" AttributeType=\"Scalar\" Center=\"Cell\">";
      item(file, "contact_normal_force", m, false);
      x << "</Attribute>\n     <Attribute Name=\"contact_force\" AttributeType=\"Vector\" Center=\"Cell\">";
      item(file, "contact_force", m + " 3", false);
      x << "</Attribute>\n    </Grid>\n";
    }
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_file_atomic(dir_, "snapshots.xmf", x.str());
}

template void SnapshotWriter::write<2>(const Simulation<2>&);
template void SnapshotWriter::write<3>(const Simulation<3>&);

// ---------------------------------------------------------------------------
// Reading

namespace {

struct OpenSnapshot {
  Hid file;
  Hid group;
  std::string name;
};

std::vector<std::string> members(hid_t group) {
  std::vector<std::string> names;
  H5Literate(
      group, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
        static_cast<std::vector<std::string>*>(out)->push_back(name);
        return 0;
      },
      &names);
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<double> read_doubles(hid_t g, const char* name, std::vector<hsize_t> want, const std::string& path) {
  const Hid ds(H5Dopen2(g, name, H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) throw ConfigError(path + ": snapshot has no dataset \"" + name + "\"");
  const Hid space(H5Dget_space(ds), H5Sclose);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(0, H5Sget_simple_extent_ndims(space))));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  if (dims != want) {
    std::string got, exp;
    for (auto d : dims) got += (got.empty() ? "" : " x ") + std::to_string(d);
    for (auto d : want) exp += (exp.empty() ? "" : " x ") + std::to_string(d);
    throw ConfigError(path + ": snapshot dataset \"" + name + "\" is " + got + ", expected " + exp);
  }
  hsize_t count = 1;
  for (auto d : dims) count *= d;
  std::vector<double> v(count);
  if (count > 0 && H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw ConfigError(path + ": cannot read snapshot dataset \"" + name + "\"");
  return v;
}

std::vector<double> read_attribute(hid_t g, const char* name, const std::string& path) {
  if (H5Aexists(g, name) <= 0) throw ConfigError(path + ": snapshot has no attribute \"" + name + "\"");
  const Hid attr(H5Aopen(g, name, H5P_DEFAULT), H5Aclose);
  const Hid space(H5Aget_space(attr), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<double> v(static_cast<std::size_t>(std::max<hssize_t>(1, n)));
  if (!attr.ok() || H5Aread(attr, H5T_NATIVE_DOUBLE, v.data()) < 0)
    throw ConfigError(path + ": cannot read snapshot attribute \"" + name + "\"");
  return v;
}

std::size_t count_in(hid_t file) {
  if (H5Lexists(file, "snapshots", H5P_DEFAULT) > 0) {
    const Hid g(H5Gopen2(file, "snapshots", H5P_DEFAULT), H5Gclose);
    return members(g).size();
  }
  return H5Lexists(file, "snapshot", H5P_DEFAULT) > 0 ? 1 : 0;
}

Hid open_file(const std::string& path) {
  if (!fs::is_regular_file(path))
    throw ConfigError(path + ": cannot open the snapshot file (run.initial_file): no such file");
  Hid file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw ConfigError(path + ": not an HDF5 file (run.initial_file ending in .h5 must be a partflow "
                                           "snapshot: DIR/snapshots.h5 or DIR/snapshots/NNNNNN.h5)");
  return file;
}

}  // namespace

std::size_t snapshot_count(const std::string& path) {
  const QuietHdf5 quiet;
  const Hid file = open_file(path);
  return count_in(file);
}

template <int Dim>
SnapshotState<Dim> read_snapshot(const std::string& path, double density, double shear_rate, long index) {
  const QuietHdf5 quiet;
  const Hid file = open_file(path);
  SnapshotState<Dim> s;
  hid_t group = -1;
  if (H5Lexists(file, "snapshots", H5P_DEFAULT) > 0) {
    const Hid all(H5Gopen2(file, "snapshots", H5P_DEFAULT), H5Gclose);
    const auto names = members(all);
    if (names.empty()) throw ConfigError(path + ": the snapshot index holds no snapshots");
    const long k = index < 0 ? static_cast<long>(names.size()) + index : index;
    if (k < 0 || k >= static_cast<long>(names.size()))
      throw ConfigError(path + ": snapshot " + std::to_string(index) + " requested, the file holds " +
                        std::to_string(names.size()));
    s.name = names[static_cast<std::size_t>(k)];
    // The snapshots are external links to snapshots/NNNNNN.h5 next to the index.
    const Hid lapl(H5Pcreate(H5P_LINK_ACCESS), H5Pclose);
    std::string prefix = fs::path(path).parent_path().string();
    if (!prefix.empty()) prefix += "/";
    H5Pset_elink_prefix(lapl, prefix.c_str());
    group = H5Gopen2(all, s.name.c_str(), lapl);
    if (group < 0)
      throw ConfigError(path + ": cannot open snapshot " + s.name + " (its file " + prefix + "snapshots/" + s.name +
                        ".h5 is missing or damaged)");
  } else if (H5Lexists(file, "snapshot", H5P_DEFAULT) > 0) {
    group = H5Gopen2(file, "snapshot", H5P_DEFAULT);
    s.name = fs::path(path).stem().string();
  } else {
    throw ConfigError(path + ": not a partflow snapshot (no group /snapshots or /snapshot)");
  }
  const Hid g(group, H5Gclose);
  const int dim = static_cast<int>(read_attribute(g, "dimension", path)[0]);
  if (dim != Dim)
    throw ConfigError(path + ": the snapshot is " + std::to_string(dim) + "D but system.dimension = " +
                      std::to_string(Dim));
  const auto lengths = read_attribute(g, "box", path);
  if (lengths.size() != static_cast<std::size_t>(Dim))
    throw ConfigError(path + ": snapshot attribute \"box\" has " + std::to_string(lengths.size()) +
                      " values, expected " + std::to_string(Dim));
  s.time = read_attribute(g, "time", path)[0];
  s.strain = read_attribute(g, "strain", path)[0];
  s.step = static_cast<std::int64_t>(read_attribute(g, "step", path)[0]);
  const double offset = read_attribute(g, "lees_edwards_offset", path)[0];

  const Hid dia_ds(H5Dopen2(g, "diameter", H5P_DEFAULT), H5Dclose);
  if (!dia_ds.ok()) throw ConfigError(path + ": snapshot has no dataset \"diameter\"");
  hsize_t n = 0;
  {
    const Hid space(H5Dget_space(dia_ds), H5Sclose);
    if (H5Sget_simple_extent_ndims(space) != 1) throw ConfigError(path + ": snapshot dataset \"diameter\" is not 1-D");
    H5Sget_simple_extent_dims(space, &n, nullptr);
  }
  if (n < 2) throw ConfigError(path + ": needs at least 2 particles, found " + std::to_string(n));
  const auto dia = read_doubles(g, "diameter", {n}, path);
  const auto pos = read_doubles(g, "position", {n, 3}, path);
  const auto vel = read_doubles(g, "velocity", {n, 3}, path);
  const auto spin = read_doubles(g, "angular_velocity", {n, 3}, path);

  Vec<Dim> l;
  for (int a = 0; a < Dim; ++a) {
    l[a] = lengths[static_cast<std::size_t>(a)];
    if (!(l[a] > 0.0)) throw ConfigError(path + ": snapshot box length " + std::to_string(a) + " is not > 0");
  }
  s.box = LeesEdwardsBox<Dim>(l, shear_rate);
  s.box.set_lees_edwards_offset(offset);
  auto& p = s.particles;
  p.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(dia[i] > 0.0)) throw ConfigError(path + ": particle " + std::to_string(i) + ": diameter must be > 0");
    p.set_particle(i, dia[i], density);
    for (int a = 0; a < Dim; ++a) {
      p.position[i][a] = pos[3 * i + a];
      p.velocity[i][a] = vel[3 * i + a];
    }
    if constexpr (Dim == 2) p.angular_velocity[i][0] = spin[3 * i + 2];
    else for (int a = 0; a < 3; ++a) p.angular_velocity[i][a] = spin[3 * i + a];
    s.box.wrap(p.position[i], p.velocity[i]);  // identity for a snapshot partflow wrote
  }
  return s;
}

template SnapshotState<2> read_snapshot<2>(const std::string&, double, double, long);
template SnapshotState<3> read_snapshot<3>(const std::string&, double, double, long);

}  // namespace partflow
