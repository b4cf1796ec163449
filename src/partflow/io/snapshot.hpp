// io/snapshot owns the configuration snapshots of a run (docs/outputs.md,
// "Snapshots"): one HDF5 file per snapshot (DIR/snapshots/NNNNNN.h5), an
// index DIR/snapshots.h5 that links them as /snapshots/NNNNNN, an XDMF time
// series DIR/snapshots.xmf for ParaView and a LAMMPS-style text dump
// DIR/snapshots.dump for OVITO; and reading a snapshot back as an initial
// configuration.
//
// Crash safety: every snapshot file, the index and the XDMF are written to a
// temporary name and renamed, so a kill never damages an earlier snapshot.
// The dump is append-only: a kill can at worst cut the frame being written.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/particles/particle_data.hpp"

namespace partflow {

template <int Dim>
class Simulation;

/// Writes the snapshot series of one run into a directory.
class SnapshotWriter {
 public:
  /// Starts a new series in `dir` (which must exist): removes the snapshot
  /// files of an earlier run there (snapshots/, snapshots.h5, .xmf, .dump).
  explicit SnapshotWriter(std::string dir);

  /// Write the current state of `sim` as the next snapshot. A second call
  /// at the same step is ignored (the end of a run that falls on the interval).
  template <int Dim>
  void write(const Simulation<Dim>& sim);

  std::size_t written() const { return entries_.size(); }

 private:
  struct Entry {
    std::string name;  // "NNNNNN"
    double time;
    std::size_t particles;
    std::size_t contacts;
  };
  std::string dir_;
  int dimension_ = 0;
  std::int64_t last_step_ = -1;
  std::vector<Entry> entries_;

  void write_index() const;
  void write_xdmf() const;
};

/// One snapshot read back.
template <int Dim>
struct SnapshotState {
  ParticleData<Dim> particles;  // positions, velocities, spins, sizes; mass and inertia from `density`
  LeesEdwardsBox<Dim> box;      // lengths and Lees-Edwards offset from the file, shear rate from the caller
  double time = 0.0;
  double strain = 0.0;
  std::int64_t step = 0;
  std::string name;  // "NNNNNN"
};

/// Number of snapshots in a partflow snapshot file: the index DIR/snapshots.h5
/// (all of them) or one DIR/snapshots/NNNNNN.h5 (1).
std::size_t snapshot_count(const std::string& path);

/// Read snapshot `index` (0-based; -1 = the last) of the index file, or the
/// one snapshot of a per-snapshot file. Throws ConfigError (naming the file
/// and what is wrong) on a missing file, a wrong dimension or bad datasets.
template <int Dim>
SnapshotState<Dim> read_snapshot(const std::string& path, double density, double shear_rate, long index = -1);

}  // namespace partflow
