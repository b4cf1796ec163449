// box/ owns the periodic simple-shear cell: its side lengths, the
// Lees-Edwards offset of the image layers, wrapping of particles that leave
// the primary cell and minimum-image separations. It must not know about
// contacts or particle properties other than position and velocity.
//
// Convention (docs/theory.md): the cell is [0, L_x) x [0, L_y) (x [0, L_z)),
// x is the flow direction, y the gradient direction, velocities are lab-frame
// and the imposed profile is u_x = gammadot (y - L_y / 2). The image layer
// above the cell (y + L_y) is displaced by +offset in x and moves at
// +gammadot L_y relative to the primary cell (Babic et al. 1990, section 2.2
// and figure 3; Allen & Tildesley 1987, section 8.2). The offset is zero at
// t = 0 and is kept in [0, L_x).
#pragma once

#include <cmath>

#include "partflow/core/vec.hpp"

namespace partflow {

template <int Dim>
class LeesEdwardsBox {
 public:
  LeesEdwardsBox() = default;
  LeesEdwardsBox(Vec<Dim> lengths, double shear_rate) : lengths_(lengths), shear_rate_(shear_rate) {}

  const Vec<Dim>& lengths() const { return lengths_; }
  double length(int axis) const { return lengths_[axis]; }
  double shear_rate() const { return shear_rate_; }
  double volume() const {
    double v = 1.0;
    for (int a = 0; a < Dim; ++a) v *= lengths_[a];
    return v;
  }
  /// x displacement of the image layer above the cell, in [0, L_x).
  double lees_edwards_offset() const { return offset_; }
  void set_lees_edwards_offset(double offset) { offset_ = wrap_periodic(offset, lengths_[0]); }
  /// Relative x velocity of the image layer above: V = gammadot L_y (Babic 2.2).
  double image_velocity() const { return shear_rate_ * lengths_[1]; }

  /// Change the cell height L_y (pressure control, sim/pressure_control.hpp).
  /// The offset is the time integral of the image velocity gammadot L_y and
  /// is stored, not recomputed from L_y gammadot t, so it stays continuous:
  /// only its future rate changes. Particles must be rescaled by the caller.
  void set_height(double ly) { lengths_[1] = ly; }

  /// Advance the image layers by one time step.
  void advance(double dt) { offset_ = wrap_periodic(offset_ + image_velocity() * dt, lengths_[0]); }

  /// Imposed mean velocity at height y: u_x = gammadot (y - L_y/2).
  double imposed_velocity(double y) const { return shear_rate_ * (y - 0.5 * lengths_[1]); }

  /// Bring a particle that left the primary cell back in. Crossing the top
  /// (y >= L_y) it re-enters from the layer below: x shifts by -offset and
  /// v_x by -gammadot L_y; crossing the bottom, the opposite.
  void wrap(Vec<Dim>& x, Vec<Dim>& v) const {
    const double ly = lengths_[1];
    if (!(x[1] >= -ly && x[1] < 2.0 * ly)) {
      // More than one layer away (only a diverging run or a damaged state gets here; NaN too):
      // all layers at once, so that the loops below cannot run for ages.
      const double layers = std::floor(x[1] / ly);
      x[1] = std::fmod(x[1], ly);  // exact, where x - layers ly loses the digits that matter
      if (x[1] < 0.0) x[1] += ly;
      x[0] -= layers * offset_;
      v[0] -= layers * image_velocity();
    }
    while (x[1] >= ly) {
      x[1] -= ly;
      x[0] -= offset_;
      v[0] -= image_velocity();
    }
    while (x[1] < 0.0) {
      x[1] += ly;
      x[0] += offset_;
      v[0] += image_velocity();
    }
    for (int a = 0; a < Dim; ++a)
      if (a != 1) x[a] = wrap_periodic(x[a], lengths_[a]);
  }

  /// Minimum-image separation r = x_j - x_i and the velocity that j's image
  /// carries relative to j itself (nonzero only across the y boundary).
  /// Valid for |r| < min(L)/2, which the neighbor list guarantees.
  void minimum_image(Vec<Dim>& r, double& image_vx) const {
    const double ly = lengths_[1];
    image_vx = 0.0;
    if (std::abs(r[1]) > 0.5 * ly) [[unlikely]] {
      // Through the layer above or below: shifted by the Lees-Edwards
      // offset, so r_x can be anywhere in (-2 L_x, 2 L_x).
      const double side = r[1] > 0.0 ? 1.0 : -1.0;
      r[1] -= side * ly;
      r[0] -= side * offset_;
      image_vx = -side * image_velocity();
      r[0] = wrap_nearest(wrap_nearest(r[0], lengths_[0]), lengths_[0]);
    } else {
      r[0] = wrap_nearest(r[0], lengths_[0]);
    }
    if constexpr (Dim == 3) r[2] = wrap_nearest(r[2], lengths_[2]);
  }

  /// One periodic round: a separation in (-3L/2, 3L/2) into [-L/2, L/2],
  /// without a rounding call (a library call on baseline x86-64).
  static double wrap_nearest(double x, double l) {
    if (x > 0.5 * l) return x - l;
    if (x < -0.5 * l) return x + l;
    return x;
  }

  static double wrap_periodic(double x, double l) {
    // A particle leaves the cell by less than one length per step: a
    // compare and one subtraction (the same bits as the general formula
    // below) instead of a floor, which is a library call on baseline x86-64.
    if (x >= 0.0 && x < l) return x;
    if (x >= l && x < 2.0 * l) return x - l;
    if (x < 0.0 && x >= -l) {
      x += l;
      return x >= l ? x - l : x;  // x + l can round up to l for tiny |x|
    }
    x -= l * std::floor(x / l);
    if (x >= l) x -= l;  // guards the round-off case floor(x/l) = 0 with x == l
    return x;
  }

 private:
  Vec<Dim> lengths_{};
  double shear_rate_ = 0.0;
  double offset_ = 0.0;
};

}  // namespace partflow
