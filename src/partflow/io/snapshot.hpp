// io/snapshot owns the configuration snapshots of a run (docs/outputs.md,
// "Snapshots"): one HDF5 file per snapshot (DIR/snapshots/NNNNNN.h5) and an
// index DIR/snapshots.h5 that links them as /snapshots/NNNNNN (here), an
// XDMF time series DIR/snapshots.xmf for ParaView (io/xdmf) and a
// LAMMPS-style text dump DIR/snapshots.dump for OVITO (io/lammps_dump).
// Reading a snapshot back is io/particle_file's. The writer takes a plain
// SnapshotFrame, so io/ knows nothing of the simulation that fills it.
//
// Crash safety: every snapshot file, the index and the XDMF are written to a
// temporary name and renamed (io/atomic_file), so a kill never damages an
// earlier snapshot. The dump is append-only: a kill can at worst cut the
// frame being written.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/core/byte_stream.hpp"
#include "partflow/core/vec.hpp"
#include "partflow/io/xdmf.hpp"
#include "partflow/particles/particle_data.hpp"

namespace partflow {

/// One moment of a run, as views of the engine's state. Particles are in
/// the engine's order; particles.id numbers them as in the initial state,
/// which is the row order of every snapshot.
template <int Dim>
struct SnapshotFrame {
  const ParticleData<Dim>& particles;
  const LeesEdwardsBox<Dim>& box;
  /// The touching pairs: engine indices of the two particles and the
  /// contact force on the partner (-force on first); all three the same length.
  std::span<const std::uint32_t> contact_first;
  std::span<const std::uint32_t> contact_partner;
  std::span<const Vec<Dim>> contact_force;
  double time = 0.0;
  double strain = 0.0;
  std::int64_t step = 0;
};

/// Writes the snapshot series of one run into a directory.
class SnapshotWriter {
 public:
  /// Starts a new series in `dir` (which must exist): removes the snapshot
  /// files of an earlier run there (snapshots/, snapshots.h5, .xmf, .dump).
  explicit SnapshotWriter(std::string dir);

  /// Continues the series in `dir` as save() recorded it at a checkpoint
  /// (`partflow run --resume`): numbering, index, XDMF and dump go on from
  /// there; snapshots written after that checkpoint (by a run killed later)
  /// are dropped, and the resumed run writes them again.
  SnapshotWriter(std::string dir, ByteReader& checkpoint);

  /// The series so far, for a checkpoint: the entries, the last step and
  /// the length of the append-only dump.
  void save(ByteWriter& w) const;

  /// Write `frame` as the next snapshot. A second call at the same step is
  /// ignored (the end of a run that falls on the interval).
  template <int Dim>
  void write(const SnapshotFrame<Dim>& frame);

  std::size_t written() const { return entries_.size(); }

 private:
  std::string dir_;
  int dimension_ = 0;
  std::int64_t last_step_ = -1;
  std::vector<XdmfSnapshot> entries_;

  void write_index() const;
};

}  // namespace partflow
