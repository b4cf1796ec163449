// MPI domain decomposition of the PR-DNS solver (issue 13, "Parallel"): slabs of whole z-planes
// (k, the slowest index of grid.hpp), split as FFTW-MPI splits the first dimension of its r2c
// transform (fftw_mpi_local_size_3d_transposed: blocks of ceil(nz / ranks) planes), so that the
// Poisson solve needs no redistribution. Each rank stores `ghost_planes` copies of its neighbours'
// planes below and above its own (periodic), refreshed by MPI_Sendrecv before every stencil.
//
// Everything here also builds without MPI (PARTFLOW_DNS_MPI undefined): a Communicator is then one
// rank and every operation is the identity. A Communicator of one rank (also MPI_COMM_SELF, or
// `mpirun -np 1`) runs the serial code path exactly: no ghosts, serial FFTW, the same bits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "partflow/dns/grid.hpp"

namespace partflow::dns {

/// Ghost width in planes. The widest stencil is the trilinear interpolation at a mirror point of
/// the immersed boundary (solver.cpp): a forced node lies less than 1.5 h inside the surface and its
/// mirror point as far outside, so node and mirror point are less than 3 h apart and the 2-point
/// interpolation stencil reaches at most 3 planes from the node's (floor(t - 3) .. floor(t + 3) + 1
/// with t the node's plane). The surface-stress check (statistics.cpp) needs 2, the finite
/// differences 1. Solver::build_forcing checks every mirror stencil against this width.
constexpr int ghost_planes = 3;

/// A decomposition the grid does not allow (too many ranks for its planes): bad input, exit 2.
struct DecompositionError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

class Communicator {
 public:
  /// One rank, no MPI: the serial solver.
  Communicator();
  /// MPI_COMM_WORLD if MPI is built and initialised (MpiSession), else one rank.
  static Communicator world();
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool parallel() const { return size_ > 1; }
  bool root() const { return rank_ == 0; }

  /// Element-wise sum over the ranks, added in rank order on every rank (MPI_Allgather, then the
  /// sum): the result has the same bits on every rank and from run to run, whatever the timing.
  void sum(double* x, std::size_t count) const;
  double sum(double x) const {
    sum(&x, 1);
    return x;
  }
  double max(double x) const;
  /// Rank root's `bytes` at `data` to every rank.
  void broadcast(void* data, std::size_t bytes, int root = 0) const;
  /// Every rank's value, in rank order, on every rank.
  std::vector<long> all_gather(long value) const;
  /// Concatenates every rank's `bytes` at `local` in rank order into `all` on rank 0 (MPI_Gatherv).
  void gather(const void* local, std::size_t bytes, std::vector<unsigned char>& all) const;
  /// Refreshes the ghost planes of a field of slab grid g from the neighbouring ranks (periodic).
  void exchange(const Grid& g, Field& f) const;
  void exchange(const Grid& g, Velocity& u) const;
  /// The owned planes of every rank's field, concatenated (rank 0 only; the whole-box field in
  /// serial layout, i + nx (j + ny k)). Serial: a copy.
  Field gather_field(const Grid& g, const Field& f) const;
  /// The inverse: every rank takes its owned planes from a whole-box field (given on every rank).
  void scatter_field(const Grid& g, const Field& whole, Field& f) const;
  /// Aborts every rank (a failure on one rank must not leave the others waiting in a collective).
  [[noreturn]] void abort(int code) const;

  struct Impl;
  const Impl* impl() const { return impl_.get(); }

 private:
  std::shared_ptr<const Impl> impl_;
  int rank_ = 0, size_ = 1;
};

/// Initialises MPI (MPI_THREAD_FUNNELED) when the process was started by mpirun (Open MPI's or a
/// PMI's environment), else does nothing; finalises at destruction if it initialised.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

 private:
  bool initialised_ = false;
};

/// Whether this build has the MPI path (MPI and fftw3_mpi found by CMake).
bool mpi_built();

/// The slab of `global` (a serial grid) that this rank owns: FFTW-MPI's split of the nz planes
/// and ghost_planes ghosts. One rank: `global` unchanged. Throws DecompositionError, with the grid,
/// the rank count and what is allowed, where a slab is thinner than the ghost width or the other
/// ranks together hold fewer than twice it (a ghost plane would then be needed twice).
Grid decompose(const Grid& global, const Communicator& comm);
/// The serial (whole-box) grid of a slab.
inline Grid whole(const Grid& slab) {
  Grid g;
  g.n = slab.n;
  g.h = slab.h;
  return g;
}

}  // namespace partflow::dns
