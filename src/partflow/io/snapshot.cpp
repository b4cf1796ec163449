#include "partflow/io/snapshot.hpp"

#include <cstdio>
#include <filesystem>

#include "partflow/io/atomic_file.hpp"
#include "partflow/io/hdf5.hpp"
#include "partflow/io/lammps_dump.hpp"
#include "partflow/version.hpp"

namespace partflow {
namespace {

namespace fs = std::filesystem;

std::string snapshot_name(std::size_t k) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06zu", k);
  return buf;
}

/// Durability::replace for every snapshot file: snapshots are many and the
/// index and XDMF are rewritten after each one; a snapshot lost to a power
/// failure costs little (the checkpoint is the durable state of a run).
constexpr Durability snapshot_durability = Durability::replace;

}  // namespace

SnapshotWriter::SnapshotWriter(std::string dir) : dir_(std::move(dir)) {
  const fs::path d(dir_);
  fs::remove_all(d / "snapshots");
  for (const char* f : {"snapshots.h5", "snapshots.xmf", "snapshots.dump"}) fs::remove(d / f);
  fs::create_directories(d / "snapshots");
}

SnapshotWriter::SnapshotWriter(std::string dir, ByteReader& r) : dir_(std::move(dir)) {
  const fs::path d(dir_);
  dimension_ = static_cast<int>(r.value<std::int64_t>());
  last_step_ = r.value<std::int64_t>();
  const auto dump_bytes = r.value<std::uint64_t>();
  const auto n = r.value<std::uint64_t>();
  if (n > (1u << 30)) r.fail("snapshot count");
  for (std::uint64_t k = 0; k < n; ++k) {
    XdmfSnapshot e;
    e.name = r.text();
    e.time = r.value<double>();
    e.particles = r.value<std::uint64_t>();
    e.contacts = r.value<std::uint64_t>();
    entries_.push_back(std::move(e));
  }
  fs::create_directories(d / "snapshots");
  // Later snapshots than the checkpoint's: the run repeats those steps.
  for (std::size_t k = entries_.size();; ++k) {
    const fs::path later = d / "snapshots" / (snapshot_name(k) + ".h5");
    if (!fs::exists(later)) break;
    fs::remove(later);
  }
  const fs::path dump = d / "snapshots.dump";
  if (fs::exists(dump) && fs::file_size(dump) > dump_bytes) fs::resize_file(dump, dump_bytes);
  if (!entries_.empty()) {
    write_index();
    write_file_atomically(d / "snapshots.xmf", xdmf_series(entries_), snapshot_durability);
  }
}

void SnapshotWriter::save(ByteWriter& w) const {
  const fs::path dump = fs::path(dir_) / "snapshots.dump";
  w.value<std::int64_t>(dimension_);
  w.value<std::int64_t>(last_step_);
  w.value<std::uint64_t>(fs::exists(dump) ? fs::file_size(dump) : 0);
  w.value<std::uint64_t>(entries_.size());
  for (const auto& e : entries_) {
    w.text(e.name);
    w.value<double>(e.time);
    w.value<std::uint64_t>(e.particles);
    w.value<std::uint64_t>(e.contacts);
  }
}

template <int Dim>
void SnapshotWriter::write(const SnapshotFrame<Dim>& frame) {
  if (frame.step == last_step_) return;
  last_step_ = frame.step;
  dimension_ = Dim;
  const auto& p = frame.particles;
  const auto& box = frame.box;
  const std::size_t n = p.size();
  const std::size_t m = frame.contact_first.size();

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
    if constexpr (Dim == 2)
      spin[3 * q + 2] = p.angular_velocity[i][0];
    else
      for (int a = 0; a < 3; ++a) spin[3 * q + a] = p.angular_velocity[i][a];
    dia[q] = 2.0 * p.radius[i];
    id[q] = static_cast<std::int32_t>(q);
  }
  // Contacts: pairs, force on the partner, its normal component, branch
  // vector (x_partner - x_first, minimum image), and segment end points
  // x_first, x_first + branch (which stay near the cell instead of spanning
  // it when the pair is across a boundary).
  std::vector<std::int32_t> pairs(2 * m), segments(2 * m);
  std::vector<double> force(3 * m, 0.0), branch(3 * m, 0.0), normal_force(m), points(6 * m, 0.0);
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint32_t i = frame.contact_first[k], j = frame.contact_partner[k];
    const Vec<Dim>& f = frame.contact_force[k];
    Vec<Dim> r = p.position[j] - p.position[i];
    double image_vx;
    box.minimum_image(r, image_vx);
    pairs[2 * k] = static_cast<std::int32_t>(row_of[i]);
    pairs[2 * k + 1] = static_cast<std::int32_t>(row_of[j]);
    segments[2 * k] = static_cast<std::int32_t>(2 * k);
    segments[2 * k + 1] = static_cast<std::int32_t>(2 * k + 1);
    const double len = norm(r);
    normal_force[k] = len > 0.0 ? dot(f, r) / len : 0.0;
    for (int a = 0; a < Dim; ++a) {
      force[3 * k + a] = f[a];
      branch[3 * k + a] = r[a];
      points[6 * k + a] = p.position[i][a];
      points[6 * k + 3 + a] = p.position[i][a] + r[a];
    }
  }

  const std::string name = snapshot_name(entries_.size());
  const fs::path file = fs::path(dir_) / "snapshots" / (name + ".h5");
  hdf5::write_file(file, snapshot_durability, [&](const hdf5::Group& root) {
    const hdf5::Group g = root.create_group("snapshot");
    const hsize_t hn = n, hm = m;
    g.write_dataset("id", id, {hn});
    g.write_dataset("position", pos, {hn, 3});
    g.write_dataset("velocity", vel, {hn, 3});
    g.write_dataset("angular_velocity", spin, {hn, 3});
    g.write_dataset("diameter", dia, {hn});
    g.write_dataset("contact_pairs", pairs, {hm, 2});
    g.write_dataset("contact_force", force, {hm, 3});
    g.write_dataset("contact_normal_force", normal_force, {hm});
    g.write_dataset("contact_branch", branch, {hm, 3});
    g.write_dataset("contact_points", points, {2 * hm, 3});
    g.write_dataset("contact_segments", segments, {hm, 2});
    g.write_attribute_double("time", frame.time);
    g.write_attribute_double("strain", frame.strain);
    g.write_attribute_int64("step", frame.step);
    g.write_attribute_int64("dimension", Dim);
    double lengths[Dim];
    for (int a = 0; a < Dim; ++a) lengths[a] = box.length(a);
    g.write_attribute_doubles("box", lengths);
    g.write_attribute_double("lees_edwards_offset", box.lees_edwards_offset());
    g.write_attribute_double("shear_rate", box.shear_rate());
    g.write_attribute_int64("particles", static_cast<std::int64_t>(n));
    g.write_attribute_int64("contacts", static_cast<std::int64_t>(m));
    g.write_attribute_string("partflow_version", std::string(build_info::version));
  });
  entries_.push_back({name, frame.time, n, m});
  write_index();
  write_file_atomically(fs::path(dir_) / "snapshots.xmf", xdmf_series(entries_), snapshot_durability);
  append_lammps_dump(fs::path(dir_) / "snapshots.dump", {.step = frame.step,
                                                         .dimension = Dim,
                                                         .length_x = box.length(0),
                                                         .length_y = box.length(1),
                                                         .length_z = Dim == 3 ? box.length(Dim - 1) : 0.0,
                                                         .lees_edwards_offset = box.lees_edwards_offset(),
                                                         .position = pos,
                                                         .velocity = vel,
                                                         .spin = spin,
                                                         .diameter = dia});
}

void SnapshotWriter::write_index() const {
  hdf5::write_file(fs::path(dir_) / "snapshots.h5", snapshot_durability, [&](const hdf5::Group& root) {
    {
      const hdf5::Group g = root.create_group("snapshots");
      for (const auto& e : entries_) g.link_external(e.name, "snapshots/" + e.name + ".h5", "/snapshot");
    }
    root.write_attribute_int64("dimension", dimension_);
    root.write_attribute_int64("snapshots", static_cast<std::int64_t>(entries_.size()));
    root.write_attribute_string("partflow_version", std::string(build_info::version));
  });
}

template void SnapshotWriter::write<2>(const SnapshotFrame<2>&);
template void SnapshotWriter::write<3>(const SnapshotFrame<3>&);

}  // namespace partflow
