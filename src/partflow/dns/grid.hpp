// partflow/dns: particle-resolved DNS of gas flow through fixed sphere
// assemblies (PUReIBM lineage: Tenneti, Garg & Subramaniam 2011, IJMF 37:1072).
// This folder owns the fluid solver (grid, operators, FFT Poisson solve,
// immersed boundary, mean-pressure-gradient controller, statistics, its own
// [dns] TOML reader and outputs). It depends on FFTW, OpenMP, HDF5,
// nlohmann-json and toml++ only, never on the DEM engine (sim/, io/config).
//
// grid.hpp: the uniform, triply periodic, staggered (MAC) grid of
// Harlow & Welch (1965). Cell (i,j,k) has its centre at ((i+1/2)h, (j+1/2)h,
// (k+1/2)h); pressure lives there. Velocity component c lives on the cell's
// lower face normal to c: u at (i h, (j+1/2)h, (k+1/2)h), v at
// ((i+1/2)h, j h, (k+1/2)h), w at ((i+1/2)h, (j+1/2)h, k h).
// Storage is x-fastest: index = i + nx (j + ny k). A 2D flow is the same grid
// with nz = 1: every z-difference of a periodic field with one cell is zero,
// so the 3D operators are exactly the 2D ones (no copied 2D variant).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace partflow::dns {

using Field = std::vector<double>;

struct Grid {
  std::array<int, 3> n{16, 16, 16};  // cells per direction (of the whole box)
  double h = 1.0;                    // cell size (uniform, all directions)
  // Slab of a z-decomposition over MPI ranks (parallel.hpp): this rank owns the global planes
  // k0 .. k0 + planes - 1 and stores `ghost` copies of its neighbours' planes on either side.
  // Serial (the default): planes = 0 means all n[2], ghost = 0, and every field is the whole box.
  int k0 = 0;
  int planes = 0;
  int ghost = 0;

  /// Cells of the whole box (the normalisation of every volume mean).
  std::size_t cells() const { return static_cast<std::size_t>(n[0]) * n[1] * n[2]; }
  double length(int axis) const { return n[axis] * h; }
  double volume() const { return cells() * h * h * h; }
  bool distributed() const { return ghost > 0; }
  int owned_planes() const { return planes > 0 ? planes : n[2]; }
  /// The owned global z-planes: k_begin() <= k < k_end().
  int k_begin() const { return k0; }
  int k_end() const { return k0 + owned_planes(); }
  bool owns_plane(int k) const { return k >= k_begin() && k < k_end(); }
  std::size_t plane_size() const { return static_cast<std::size_t>(n[0]) * n[1]; }
  /// Values stored per field on this rank: owned planes and ghosts (serial: cells()).
  std::size_t storage() const { return plane_size() * static_cast<std::size_t>(owned_planes() + 2 * ghost); }
  /// The owned part of a field as a range of storage indices (serial: all of it).
  std::size_t owned_begin() const { return plane_size() * static_cast<std::size_t>(ghost); }
  std::size_t owned_end() const { return owned_begin() + plane_size() * static_cast<std::size_t>(owned_planes()); }
  /// Storage index of cell (i, j, k), k a global plane in [0, n[2]) that this rank stores (owned or
  /// ghost; a ghost below plane 0 is the periodic image n[2] - 1, ...). Serial: i + nx (j + ny k).
  std::size_t index(int i, int j, int k) const {
    std::size_t kk = static_cast<std::size_t>(k);
    if (ghost > 0) {
      int d = k - k0 + ghost;
      if (d < 0) d += n[2];
      if (d >= n[2]) d -= n[2];
      kk = static_cast<std::size_t>(d);
    }
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(n[0]) * (j + static_cast<std::size_t>(n[1]) * kk);
  }
  /// Whether global plane k (periodic) is stored here, owned or ghost.
  bool stores_plane(int k) const {
    if (ghost == 0) return true;
    int d = ((k - k0 + ghost) % n[2] + n[2]) % n[2];
    return d < owned_planes() + 2 * ghost;
  }
  /// Periodic wrap of an index that is at most one box away.
  static int wrap(int i, int n) { return i < 0 ? i + n : (i >= n ? i - n : i); }
  Field field(double value = 0.0) const { return Field(storage(), value); }
  /// Position of the node of staggered component c (0..2), or of the cell
  /// centre for c = 3 (pressure).
  std::array<double, 3> position(int c, int i, int j, int k) const {
    std::array<double, 3> x{(i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h};
    if (c < 3) x[c] -= 0.5 * h;
    return x;
  }
};

/// Trilinear interpolation stencil of staggered component c (or the cell
/// centres, c = 3) at point x: 8 node indices (periodic) and their weights.
struct Stencil {
  std::array<std::size_t, 8> node{};
  std::array<double, 8> weight{};
};
inline Stencil trilinear(const Grid& g, int c, const std::array<double, 3>& x) {
  int base[3];
  double frac[3];
  for (int a = 0; a < 3; ++a) {
    const double t = x[a] / g.h - ((a == c) ? 0.0 : 0.5);  // component c's nodes sit at (i + o_a) h
    const double fl = std::floor(t);
    base[a] = static_cast<int>(fl);
    frac[a] = t - fl;
  }
  Stencil s;
  for (int corner = 0; corner < 8; ++corner) {
    int ijk[3];
    double w = 1.0;
    for (int a = 0; a < 3; ++a) {
      const int bit = (corner >> a) & 1;
      int idx = (base[a] + bit) % g.n[a];
      if (idx < 0) idx += g.n[a];
      ijk[a] = idx;
      w *= bit ? frac[a] : 1.0 - frac[a];
    }
    s.node[corner] = g.index(ijk[0], ijk[1], ijk[2]);
    s.weight[corner] = w;
  }
  return s;
}

/// The three staggered velocity components.
struct Velocity {
  std::array<Field, 3> c;
  explicit Velocity(const Grid& g) : c{g.field(), g.field(), g.field()} {}
  Velocity() = default;
};

}  // namespace partflow::dns
