// neighbor/ owns the search for pairs that may touch: a cell grid that is
// aware of the Lees-Edwards offset, a half Verlet list with a skin, the
// per-pair contact history that lives next to each pair, and the criterion
// that decides when the list must be rebuilt. It must not compute forces.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "partflow/box/lees_edwards_box.hpp"
#include "partflow/core/byte_stream.hpp"
#include "partflow/core/parallel.hpp"
#include "partflow/core/vec.hpp"
#include "partflow/particles/particle_data.hpp"

namespace partflow {

/// State a contact carries from step to step. It survives list rebuilds and
/// boundary crossings because it is keyed by the particle pair, not by the
/// image through which the pair touches. Whether the pair touches is kept
/// apart, in NeighborList::in_contact: the force pass scans that flag for
/// every listed pair and reads this struct only for the touching ones.
template <int Dim>
struct ContactHistory {
  Vec<Dim> tangential_spring{};    // accumulated tangential displacement (Babic eq 5 / K_s)
  std::int64_t contact_start = 0;  // step at which the current contact began
  double onset_overlap = 0.0;      // overlap at the first step of contact (incremental normal spring)
};
// Checkpoints copy it byte for byte: no padding, or they would not be deterministic.
static_assert(sizeof(ContactHistory<2>) == 2 * 8 + 8 + 8 && sizeof(ContactHistory<3>) == 3 * 8 + 8 + 8,
              "ContactHistory must have no padding");

template <int Dim>
class NeighborList {
 public:
  /// Half list in compressed rows: partners of i (all > i) are
  /// partner[row_start[i] .. row_start[i+1]), sorted ascending.
  std::vector<std::uint32_t> row_start;
  std::vector<std::uint32_t> first;    // i of each pair
  std::vector<std::uint32_t> partner;  // j of each pair
  std::vector<ContactHistory<Dim>> history;
  std::vector<std::uint8_t> in_contact;  // 1 while the pair touches (history[k] is then live)
  /// Transposed index for the cross-thread pass of the force kernel: the
  /// pairs in which particle p is the partner j are
  /// as_partner[as_partner_start[p] ..], in increasing pair order.
  std::vector<std::uint32_t> as_partner_start;
  std::vector<std::uint32_t> as_partner;

  double skin = 0.0;
  int builds = 0;

  std::size_t pairs() const { return partner.size(); }

  /// Interaction range that the cell grid must cover.
  static double list_range(const ParticleData<Dim>& p, double skin) {
    const double rmax = p.final_radius.empty() ? 0.0 : *std::max_element(p.final_radius.begin(), p.final_radius.end());
    return 2.0 * rmax + skin;
  }

  /// Rebuild criterion. Relative to the imposed flow, a pair's separation
  /// changes by at most 2 max|d'| (non-affine displacements since the build)
  /// plus gammadot t (range + skin) (the affine shear of pairs whose y
  /// separation is within range). Nothing that was outside range + skin at
  /// build time can have come into contact while this stays below the skin.
  /// A cell whose height changed since the build by the factor 1 + e
  /// (pressure control: y rescaled affinely) passes box_strain = |e|, which
  /// adds |e| (range + skin) for the y separation of such pairs.
  bool needs_rebuild(const ParticleData<Dim>& p, double shear_rate, double time, double box_strain = 0.0) const {
    if (builds == 0) return true;
    double max2 = 0.0;
    for (const auto& d : p.nonaffine_displacement) max2 = std::max(max2, dot(d, d));
    double affine = std::abs(shear_rate) * (time - build_time_) * (range_ + skin);
    if (box_strain > 0.0) affine += box_strain * (range_ + skin);  // a fixed cell: the expression above, unchanged
    return 2.0 * std::sqrt(max2) + affine >= skin;
  }

  /// Build the list for the current configuration, carrying each surviving
  /// pair's history over from the previous list.
  void build(ParticleData<Dim>& p, const LeesEdwardsBox<Dim>& box, double time) {
    const std::size_t n = p.size();
    range_ = list_range(p, skin);
    build_cells(p, box);

    // Each thread scans the particles of a contiguous range. With at least
    // three cells along every axis it scans, for each particle, the later
    // particles of its own cell and the half stencil of 13 neighbour cells
    // (4 in 2D; half_stencil_cells), which sees every pair once; a pair
    // found from its higher-numbered particle is "backward" and is moved
    // to the lower one's row below. Otherwise (a cell of two cells along
    // some axis, where stencil cells coincide) it scans all 27 (9) cells
    // and keeps the partners j > i. Either way the rows are sorted at the
    // end, so the list is the same set of pairs in the same order whatever
    // the stencil and the thread count.
    const bool half = half_stencil_applies();
    const int threads = n < min_parallel_particles ? 1 : max_threads();
    if (row_parts_.size() < static_cast<std::size_t>(threads)) row_parts_.resize(static_cast<std::size_t>(threads));
    std::vector<std::uint32_t> forward_length(n, 0);
    const auto collect_rows = [&](std::size_t begin, std::size_t end, RowPart& part) {
      part.forward.clear();
      part.backward.clear();
      std::uint32_t cells[27];
      for (std::size_t i = begin; i < end; ++i) {
        const std::size_t row_begin = part.forward.size();
        const auto i32 = static_cast<std::uint32_t>(i);
        const Vec<Dim> xi = p.position[i];
        const auto within_reach = [&](std::uint32_t j) {
          Vec<Dim> r = p.position[j] - xi;
          double image_vx;
          box.minimum_image(r, image_vx);
          const double reach = p.final_radius[i] + p.final_radius[j] + skin;  // the sum of the pair in either order
          return dot(r, r) < reach * reach;
        };
        if (half) {
          const std::uint32_t own = cell_of_[i];
          for (std::uint32_t s = cell_start_[own]; s < cell_start_[own + 1]; ++s) {
            const std::uint32_t j = cell_particles_[s];  // ascending within a cell
            if (j > i32 && within_reach(j)) part.forward.push_back(j);
          }
          const int ncells = half_stencil_cells(own, xi, box, cells);
          for (int c = 0; c < ncells; ++c)
            for (std::uint32_t s = cell_start_[cells[c]]; s < cell_start_[cells[c] + 1]; ++s) {
              const std::uint32_t j = cell_particles_[s];
              if (!within_reach(j)) continue;
              if (j > i32)
                part.forward.push_back(j);
              else
                part.backward.push_back({j, i32});
            }
        } else {
          const int ncells = neighbor_cells(xi, box, cells);
          for (int c = 0; c < ncells; ++c)
            for (std::uint32_t s = cell_start_[cells[c]]; s < cell_start_[cells[c] + 1]; ++s) {
              const std::uint32_t j = cell_particles_[s];
              if (j > i32 && within_reach(j)) part.forward.push_back(j);
            }
        }
        forward_length[i] = static_cast<std::uint32_t>(part.forward.size() - row_begin);
      }
    };
    const auto chunk_begin = [&](int t) { return n * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads); };
    if (threads == 1) {
      collect_rows(0, n, row_parts_[0]);
    } else {
#pragma omp parallel for schedule(static, 1) num_threads(threads)
      for (int t = 0; t < threads; ++t)
        collect_rows(chunk_begin(t), chunk_begin(t + 1), row_parts_[static_cast<std::size_t>(t)]);
    }
    // Row i: its forward partners, then the backward pairs whose lower particle is i.
    std::vector<std::uint32_t> new_row_start(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) new_row_start[i + 1] = forward_length[i];
    for (int t = 0; t < threads; ++t)
      for (const auto& b : row_parts_[static_cast<std::size_t>(t)].backward) ++new_row_start[b.first + 1];
    for (std::size_t i = 0; i < n; ++i) new_row_start[i + 1] += new_row_start[i];
    std::vector<std::uint32_t> new_partner(new_row_start[n]);
    const auto place_forward = [&](int t) {
      const auto& rows = row_parts_[static_cast<std::size_t>(t)].forward;
      std::size_t from = 0;
      for (std::size_t i = chunk_begin(t); i < chunk_begin(t + 1); ++i) {
        std::copy_n(rows.begin() + static_cast<std::ptrdiff_t>(from), forward_length[i],
                    new_partner.begin() + new_row_start[i]);
        from += forward_length[i];
      }
    };
    for (int t = 0; t < threads; ++t) place_forward(t);
    if (half) {
      for (std::size_t i = 0; i < n; ++i) forward_length[i] += new_row_start[i];  // next free slot of row i
      for (int t = 0; t < threads; ++t)
        for (const auto& b : row_parts_[static_cast<std::size_t>(t)].backward)
          new_partner[forward_length[b.first]++] = b.partner;
    }
    parallel_for(n, min_parallel_particles, [&](std::size_t i) {
      std::sort(new_partner.begin() + new_row_start[i], new_partner.begin() + new_row_start[i + 1]);
    });

    // Carry history over: both rows are sorted, so a merge finds survivors.
    std::vector<ContactHistory<Dim>> new_history(new_partner.size());
    std::vector<std::uint8_t> new_in_contact(new_partner.size(), 0);
    if (!row_start.empty()) {
      for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t a = row_start[i];
        const std::uint32_t a_end = row_start[i + 1];
        for (std::uint32_t b = new_row_start[i]; b < new_row_start[i + 1]; ++b) {
          while (a < a_end && partner[a] < new_partner[b]) ++a;
          if (a < a_end && partner[a] == new_partner[b] && in_contact[a]) {
            new_history[b] = history[a];
            new_in_contact[b] = 1;
          }
        }
      }
    }
    row_start = std::move(new_row_start);
    partner = std::move(new_partner);
    history = std::move(new_history);
    in_contact = std::move(new_in_contact);
    first.resize(partner.size());
    for (std::size_t i = 0; i < n; ++i)
      for (std::uint32_t k = row_start[i]; k < row_start[i + 1]; ++k) first[k] = static_cast<std::uint32_t>(i);
    build_transpose(n);

    for (auto& d : p.nonaffine_displacement) d = Vec<Dim>{};
    build_time_ = time;
    ++builds;
  }

  /// The structural invariants the force kernel relies on (checked by
  /// debug asserts after every build, renumbering and load): rows in
  /// order, first < partner, partners sorted within a row, and each
  /// particle's as_partner entries in increasing pair order.
  bool invariants_hold(std::size_t n) const {
    if (row_start.size() != n + 1 || as_partner_start.size() != n + 1) return false;
    const std::size_t m = partner.size();
    if (first.size() != m || history.size() != m || in_contact.size() != m || as_partner.size() != m) return false;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t k = row_start[i]; k < row_start[i + 1]; ++k) {
        if (first[k] != i || partner[k] <= i || partner[k] >= n) return false;
        if (k > row_start[i] && partner[k] <= partner[k - 1]) return false;
      }
      for (std::uint32_t s = as_partner_start[i]; s < as_partner_start[i + 1]; ++s) {
        if (partner[as_partner[s]] != i) return false;
        if (s > as_partner_start[i] && as_partner[s] <= as_partner[s - 1]) return false;
      }
    }
    return row_start[n] == m && as_partner_start[n] == m;
  }

  /// The particles in cell order (z slowest, then y, then x): renumbering
  /// them in this order puts neighbours next to each other in memory, and
  /// gives each thread's contiguous particle range a compact slab of space.
  std::vector<std::uint32_t> spatial_order(const ParticleData<Dim>& p, const LeesEdwardsBox<Dim>& box) {
    range_ = list_range(p, skin);
    build_cells(p, box);
    return cell_particles_;
  }

  /// Follow a renumbering of the particles (new_index[old] = new): the
  /// touching pairs and their histories are kept, re-keyed and re-sorted;
  /// the next build() carries them over. A pair whose order flips (the
  /// half list keeps first < partner) has its tangential spring negated,
  /// since the spring is the displacement of partner relative to first.
  void renumber(const std::vector<std::uint32_t>& new_index) {
    struct Kept {
      std::uint32_t first, partner;
      ContactHistory<Dim> history;
    };
    std::vector<Kept> kept;
    for (std::size_t k = 0; k < partner.size(); ++k) {
      if (!in_contact[k]) continue;
      Kept c{new_index[first[k]], new_index[partner[k]], history[k]};
      if (c.first > c.partner) {
        std::swap(c.first, c.partner);
        c.history.tangential_spring = -c.history.tangential_spring;
      }
      kept.push_back(c);
    }
    std::sort(kept.begin(), kept.end(), [](const Kept& a, const Kept& b) {
      return a.first != b.first ? a.first < b.first : a.partner < b.partner;
    });
    const std::size_t n = row_start.empty() ? 0 : row_start.size() - 1;
    std::fill(row_start.begin(), row_start.end(), 0);
    first.resize(kept.size());
    partner.resize(kept.size());
    history.resize(kept.size());
    in_contact.assign(kept.size(), 1);
    for (std::size_t k = 0; k < kept.size(); ++k) {
      first[k] = kept[k].first;
      partner[k] = kept[k].partner;
      history[k] = kept[k].history;
      ++row_start[kept[k].first + 1];
    }
    for (std::size_t i = 0; i < n; ++i) row_start[i + 1] += row_start[i];
  }

  /// The list and its histories, exactly (checkpoints). The cell grid is
  /// rebuilt at the next list build and needs no saving.
  void save(ByteWriter& w) const {
    w.array(row_start);
    w.array(first);
    w.array(partner);
    w.array(history);
    w.array(in_contact);
    w.array(as_partner_start);
    w.array(as_partner);
    w.value(skin);
    w.value(builds);
    w.value(range_);
    w.value(build_time_);
  }
  /// Checks every length and index against the `particles` of the state,
  /// so that a damaged checkpoint is refused instead of read out of bounds.
  void load(ByteReader& r, std::size_t particles) {
    row_start = r.array_of_length<std::uint32_t>(particles + 1, "neighbor row starts");
    const std::size_t n_pairs = row_start.back();
    first = r.array_of_length<std::uint32_t>(n_pairs, "neighbor pairs (first)");
    partner = r.array_of_length<std::uint32_t>(n_pairs, "neighbor pairs (partner)");
    history = r.array_of_length<ContactHistory<Dim>>(n_pairs, "contact histories");
    in_contact = r.array_of_length<std::uint8_t>(n_pairs, "contact flags");
    as_partner_start = r.array_of_length<std::uint32_t>(particles + 1, "partner index starts");
    as_partner = r.array_of_length<std::uint32_t>(n_pairs, "partner index");
    for (std::size_t k = 0; k < n_pairs; ++k)
      if (first[k] >= partner[k] || partner[k] >= particles || as_partner[k] >= n_pairs)
        r.fail("neighbor pair " + std::to_string(k) + " out of range");
    if (row_start[0] != 0 || as_partner_start[0] != 0 || as_partner_start.back() != n_pairs)
      r.fail("neighbor rows do not match the pairs");
    for (std::size_t i = 0; i < particles; ++i)
      if (row_start[i] > row_start[i + 1] || as_partner_start[i] > as_partner_start[i + 1])
        r.fail("neighbor rows not ordered");
    skin = r.value<double>();
    builds = r.value<int>();
    range_ = r.value<double>();
    build_time_ = r.value<double>();
  }

 private:
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> cell_particles_;
  std::vector<std::uint32_t> cell_of_;
  /// What one thread's scan collected: the forward partners (j > i) of
  /// its particles, row after row, and the pairs it found from their
  /// higher-numbered particle (half stencil only).
  struct BackwardPair {
    std::uint32_t first, partner;  // first < partner
  };
  struct RowPart {
    std::vector<std::uint32_t> forward;
    std::vector<BackwardPair> backward;
  };
  std::vector<RowPart> row_parts_;  // per thread, reused across builds
  std::array<int, Dim> ncell_{};
  Vec<Dim> cell_size_{};
  double range_ = 0.0;
  double build_time_ = 0.0;

  int cell_coord(double x, int axis) const {
    // Clamped before the conversion: a diverging state (or NaN) must not overflow the int.
    const double c = x / cell_size_[axis];
    if (!(c >= 0.0)) return 0;
    if (c >= static_cast<double>(ncell_[axis] - 1)) return ncell_[axis] - 1;
    return static_cast<int>(c);
  }
  static int wrap_index(int c, int n) { return ((c % n) + n) % n; }

  std::uint32_t cell_index(const std::array<int, Dim>& c) const {
    std::uint32_t idx = 0;
    for (int a = Dim - 1; a >= 0; --a)
      idx = idx * static_cast<std::uint32_t>(ncell_[a]) + static_cast<std::uint32_t>(c[a]);
    return idx;
  }

  void build_cells(const ParticleData<Dim>& p, const LeesEdwardsBox<Dim>& box) {
    std::size_t total = 1;
    for (int a = 0; a < Dim; ++a) {
      ncell_[a] = std::max(1, static_cast<int>(std::floor(box.length(a) / range_)));
      cell_size_[a] = box.length(a) / ncell_[a];
      total *= static_cast<std::size_t>(ncell_[a]);
    }
    const std::size_t n = p.size();
    cell_start_.assign(total + 1, 0);
    cell_of_.resize(n);
    cell_particles_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::array<int, Dim> c;
      for (int a = 0; a < Dim; ++a) c[a] = cell_coord(p.position[i][a], a);
      cell_of_[i] = cell_index(c);
      ++cell_start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < total; ++c) cell_start_[c + 1] += cell_start_[c];
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_particles_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }

  /// The cells that can hold a partner of a particle at x. Rows beyond the y
  /// boundary are seen through the moving image layer, so their columns are
  /// centred on x shifted by the Lees-Edwards offset. Duplicates (grids with
  /// fewer than three cells along an axis) are removed.
  int neighbor_cells(const Vec<Dim>& x, const LeesEdwardsBox<Dim>& box, std::uint32_t* out) const {
    int count = 0;
    const int cy = cell_coord(x[1], 1);
    for (int dy = -1; dy <= 1; ++dy) {
      const int row = cy + dy;
      double xs = x[0];
      if (row < 0) xs += box.lees_edwards_offset();           // partners' lower images sit at x - offset
      if (row >= ncell_[1]) xs -= box.lees_edwards_offset();  // partners' upper images sit at x + offset
      const int cx = cell_coord(LeesEdwardsBox<Dim>::wrap_periodic(xs, box.length(0)), 0);
      for (int dx = -1; dx <= 1; ++dx) {
        std::array<int, Dim> c;
        c[0] = wrap_index(cx + dx, ncell_[0]);
        c[1] = wrap_index(row, ncell_[1]);
        const int zspan = (Dim == 3) ? 1 : 0;
        for (int dz = -zspan; dz <= zspan; ++dz) {
          if constexpr (Dim == 3) c[2] = wrap_index(cell_coord(x[2], 2) + dz, ncell_[2]);
          const std::uint32_t idx = cell_index(c);
          if (std::find(out, out + count, idx) == out + count) out[count++] = idx;
        }
      }
    }
    return count;
  }

  /// The half stencil sees every pair once only if no two of its cells
  /// coincide, i.e. with at least three cells along every axis.
  bool half_stencil_applies() const {
    for (int a = 0; a < Dim; ++a)
      if (ncell_[a] < 3) return false;
    return true;
  }

  /// The half stencil of the particle at x in cell `own` (its bin): the
  /// neighbour cells later in (z, y, x) order, i.e. in 3D the 9 cells of
  /// the slab dz = +1, the 3 of the row dy = +1 in the slab dz = 0 and the
  /// cell dx = +1 (13 of 26); in 2D the 3 cells of the row dy = +1 and the
  /// cell dx = +1 (4 of 8). Of a pair in different slabs only the particle
  /// in the lower slab scans the other's, of a pair in one slab and
  /// different rows the one in the lower row, of a pair in one row the one
  /// in the column to the left, so each pair is seen once. Rows beyond the
  /// y boundary are seen through the moving image layer as in
  /// neighbor_cells: their three columns centred on x shifted by the
  /// Lees-Edwards offset; that is why a slab or row is always taken whole
  /// (all three columns) and the x direction decides only within a row,
  /// which no boundary shifts. Requires half_stencil_applies().
  int half_stencil_cells(std::uint32_t own, const Vec<Dim>& x, const LeesEdwardsBox<Dim>& box,
                         std::uint32_t* out) const {
    std::array<int, Dim> o;
    std::uint32_t rest = own;
    for (int a = 0; a < Dim; ++a) {
      o[a] = static_cast<int>(rest % static_cast<std::uint32_t>(ncell_[a]));
      rest /= static_cast<std::uint32_t>(ncell_[a]);
    }
    int count = 0;
    // Three columns of the row cy + dy in the slab cz + dz (dz = 0 in 2D).
    const auto whole_row = [&](int dy, int dz) {
      const int row = o[1] + dy;
      int cx = o[0];
      if (row < 0 || row >= ncell_[1]) {
        const double xs = row < 0 ? x[0] + box.lees_edwards_offset() : x[0] - box.lees_edwards_offset();
        cx = cell_coord(LeesEdwardsBox<Dim>::wrap_periodic(xs, box.length(0)), 0);
      }
      std::array<int, Dim> c;
      c[1] = wrap_index(row, ncell_[1]);
      if constexpr (Dim == 3) c[2] = wrap_index(o[2] + dz, ncell_[2]);
      for (int dx = -1; dx <= 1; ++dx) {
        c[0] = wrap_index(cx + dx, ncell_[0]);
        out[count++] = cell_index(c);
      }
    };
    if constexpr (Dim == 3)
      for (int dy = -1; dy <= 1; ++dy) whole_row(dy, 1);
    whole_row(1, 0);
    std::array<int, Dim> c = o;
    c[0] = wrap_index(o[0] + 1, ncell_[0]);
    out[count++] = cell_index(c);
    return count;
  }

  void build_transpose(std::size_t n) {
    // as_partner lists, for each particle, the pairs in which it is the
    // partner in increasing pair order: the cross-thread pass of the force
    // kernel stops at the first pair of its own rows (Simulation::compute_forces).
    as_partner_start.assign(n + 1, 0);
    for (auto j : partner) ++as_partner_start[j + 1];
    for (std::size_t i = 0; i < n; ++i) as_partner_start[i + 1] += as_partner_start[i];
    as_partner.resize(partner.size());
    std::vector<std::uint32_t> fill(as_partner_start.begin(), as_partner_start.end() - 1);
    for (std::uint32_t k = 0; k < partner.size(); ++k) as_partner[fill[partner[k]]++] = k;
  }
};

}  // namespace partflow
