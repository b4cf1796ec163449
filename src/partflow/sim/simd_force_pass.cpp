// The Highway force pass (simd_force_pass.hpp). This file is compiled once
// per instruction set by hwy/foreach_target.h: everything between
// HWY_BEFORE_NAMESPACE and HWY_AFTER_NAMESPACE exists once per target, the
// HWY_ONCE part once. It is built with -ffp-contract=off (CMakeLists.txt)
// and forms every product and sum in the order of the scalar kernel
// (pair_kernel.hpp, contact/*.hpp), so that on the portable build, whose
// scalar code has no FMA, both paths give the same bits for the linear and
// Hertz laws; the power law's (delta/d)^(n-1) is exp((n-1) log(delta/d))
// here, within a few ulp of std::pow.

// The kernel keeps a vector's components in small arrays of SIMD vectors,
// which the sizeless vector types of SVE and RVV do not allow; on those
// machines the dispatch uses NEON or the portable target instead.
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128 | HWY_RVV)
#endif

#include "partflow/sim/simd_force_pass.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "partflow/sim/simd_force_pass.cpp"
// foreach_target.h must come first.
// clang-format off
#include <hwy/foreach_target.h>
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>
// clang-format on

HWY_BEFORE_NAMESPACE();
namespace partflow {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using DI = hn::RebindToSigned<D>;  // int64 lanes: gather indices
using V = hn::Vec<D>;
using VI = hn::Vec<DI>;
using M = hn::Mask<D>;

/// v * F for a small constant F by shifts and adds (64-bit lane multiplies
/// are missing below AVX-512): the index of element i of an array of
/// F-double records.
template <int F>
HWY_INLINE VI times(VI v) {
  static_assert(F >= 1 && F < 16);
  VI s = hn::Zero(DI());
  if constexpr ((F & 1) != 0) s = hn::Add(s, v);
  if constexpr ((F & 2) != 0) s = hn::Add(s, hn::ShiftLeft<1>(v));
  if constexpr ((F & 4) != 0) s = hn::Add(s, hn::ShiftLeft<2>(v));
  if constexpr ((F & 8) != 0) s = hn::Add(s, hn::ShiftLeft<3>(v));
  return s;
}

/// LeesEdwardsBox::wrap_nearest, lane by lane.
HWY_INLINE V wrap_nearest(V x, V l, V half_l, V minus_half_l) {
  return hn::IfThenElse(hn::Gt(x, half_l), hn::Sub(x, l), hn::IfThenElse(hn::Lt(x, minus_half_l), hn::Add(x, l), x));
}

template <int N>
HWY_INLINE V dot(const V (&a)[N], const V (&b)[N]) {
  V s = hn::Mul(a[0], b[0]);
  for (int c = 1; c < N; ++c) s = hn::Add(s, hn::Mul(a[c], b[c]));
  return s;
}

/// cross(w, n) of core/vec.hpp: omega x r (2D: w is the z spin).
HWY_INLINE void cross(const V (&w)[1], const V (&n)[2], V (&out)[2]) {
  out[0] = hn::Mul(hn::Neg(w[0]), n[1]);
  out[1] = hn::Mul(w[0], n[0]);
}
HWY_INLINE void cross(const V (&w)[3], const V (&n)[3], V (&out)[3]) {
  out[0] = hn::Sub(hn::Mul(w[1], n[2]), hn::Mul(w[2], n[1]));
  out[1] = hn::Sub(hn::Mul(w[2], n[0]), hn::Mul(w[0], n[2]));
  out[2] = hn::Sub(hn::Mul(w[0], n[1]), hn::Mul(w[1], n[0]));
}
/// torque_of(F, n) of core/vec.hpp: F x n.
HWY_INLINE void torque_of(const V (&f)[2], const V (&n)[2], V (&out)[1]) {
  out[0] = hn::Sub(hn::Mul(f[0], n[1]), hn::Mul(f[1], n[0]));
}
HWY_INLINE void torque_of(const V (&f)[3], const V (&n)[3], V (&out)[3]) { cross(f, n, out); }

// The normal laws' factor f(delta/d) (contact/normal_laws.hpp), one value type each.
struct LinearFactor {
  explicit LinearFactor(const SimdLaw&) {}
  HWY_INLINE V operator()(V, V) const { return hn::Set(D(), 1.0); }
};
struct HertzFactor {  // f = sqrt(delta/d)
  explicit HertzFactor(const SimdLaw&) {}
  HWY_INLINE V operator()(V overlap, V diameter) const { return hn::Sqrt(hn::Div(overlap, diameter)); }
};
struct PowerFactor {  // f = (delta/d)^(n-1) (Campbell 2002 eq 6.3), as exp((n-1) log(delta/d))
  explicit PowerFactor(const SimdLaw& law)
      : n_minus_1(law.exponent - 1.0), at_zero(std::pow(0.0, law.exponent - 1.0)) {}
  double n_minus_1, at_zero;
  HWY_INLINE V operator()(V overlap, V diameter) const {
    const D d;
    const V x = hn::Div(overlap, diameter);
    const M positive = hn::Gt(x, hn::Zero(d));
    const V safe = hn::IfThenElse(positive, x, hn::Set(d, 1.0));
    const V p = hn::Exp(d, hn::Mul(hn::Set(d, n_minus_1), hn::Log(d, safe)));
    return hn::IfThenElse(positive, p, hn::Set(d, at_zero));
  }
};

/// A listed pair that stopped touching (as process_pairs does it).
template <int Dim>
void close_contact(const PairKernelArrays<Dim>& a, std::size_t k, ForceTally& tally) {
  ++tally.events.ended;
  const std::int64_t lasted = a.now - a.history[k].contact_start;
  tally.events.duration_steps += lasted;
  ++tally.events
        .duration_histogram[std::min<int>(duration_bins - 1, std::bit_width(static_cast<std::uint64_t>(lasted)))];
  a.history[k] = ContactHistory<Dim>{};
  a.in_contact[k] = 0;
}

template <int Dim, class Factor>
class Pass {
 public:
  static constexpr int S = spin_components<Dim>;
  static constexpr int history_stride = static_cast<int>(sizeof(ContactHistory<Dim>) / sizeof(double));
  static constexpr int onset_slot = static_cast<int>(offsetof(ContactHistory<Dim>, onset_overlap) / sizeof(double));
  static_assert(sizeof(ContactHistory<Dim>) % sizeof(double) == 0 &&
                offsetof(ContactHistory<Dim>, tangential_spring) == 0);
  static_assert(sizeof(Vec<Dim>) == Dim * sizeof(double) && sizeof(Spin<Dim>) == S * sizeof(double));

  Pass(const PairKernelArrays<Dim>& a, const SimdLaw& law, std::uint32_t owned_end, SimdBatch<Dim>& b,
       ForceTally& tally)
      : a_(a), law_(law), factor_(law), owned_end_(owned_end), b_(b), tally_(tally) {}

  void run(std::size_t begin, std::size_t end) {
    const D d;
    const std::size_t lanes = hn::Lanes(d);
    std::size_t k = begin;
    const auto* first = reinterpret_cast<const std::int32_t*>(a_.first);
    const auto* partner = reinterpret_cast<const std::int32_t*>(a_.partner);
    for (; k + lanes <= end; k += lanes) listed(first + k, partner + k, a_.in_contact + k, k, lanes);
    if (k < end) {
      // The last partial vector: copies padded with the last pair, masked off.
      alignas(64) std::int32_t f[SimdBatch<Dim>::slack], p[SimdBatch<Dim>::slack];
      alignas(64) std::uint8_t c[SimdBatch<Dim>::slack];
      const std::size_t valid = end - k;
      for (std::size_t l = 0; l < lanes; ++l) {
        const std::size_t src = k + std::min(l, valid - 1);
        f[l] = first[src];
        p[l] = partner[src];
        c[l] = a_.in_contact[src];
      }
      listed(f, p, c, k, valid);
    }
    if (count_ > 0) flush();
    alignas(64) double m[SimdBatch<Dim>::slack];
    hn::StoreU(max_ratio_, d, m);
    for (std::size_t l = 0; l < lanes; ++l) tally_.max_overlap = std::max(tally_.max_overlap, m[l]);
  }

 private:
  const PairKernelArrays<Dim>& a_;
  const SimdLaw& law_;
  const Factor factor_;
  const std::uint32_t owned_end_;
  SimdBatch<Dim>& b_;
  ForceTally& tally_;
  int count_ = 0;
  V max_ratio_ = hn::Zero(D());

  /// Stage 1 for `valid` (<= lanes) listed pairs k, k+1, ...: minimum
  /// image and distance test; the touching ones are compressed into the
  /// batch. Contacts that begin or end (rare) are handled lane by lane.
  HWY_INLINE void listed(const std::int32_t* first, const std::int32_t* partner, const std::uint8_t* in_contact,
                         std::size_t k, std::size_t valid) {
    const D d;
    const DI di;
    const hn::Rebind<std::int32_t, D> d32;
    const hn::Rebind<std::uint8_t, D> du8;
    const hn::Rebind<std::uint32_t, D> du32;
    const hn::RebindToUnsigned<D> du64;
    const VI i = hn::PromoteTo(di, hn::LoadU(d32, first));
    const VI j = hn::PromoteTo(di, hn::LoadU(d32, partner));
    const VI i_dim = times<Dim>(i), j_dim = times<Dim>(j);
    const double* position = a_.position->c.data();
    V r[Dim];
    for (int c = 0; c < Dim; ++c)
      r[c] = hn::Sub(hn::GatherIndex(d, position + c, j_dim), hn::GatherIndex(d, position + c, i_dim));
    // LeesEdwardsBox::minimum_image: through the layer above or below,
    // shifted by the offset, then one or two periodic rounds in x.
    const LeesEdwardsBox<Dim>& box = a_.box;
    const double ly = box.length(1), lx = box.length(0);
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
    const M crossing = hn::Gt(hn::Abs(r[1]), hn::Set(d, 0.5 * ly));
    V image_vx = zero;
    if (!hn::AllFalse(d, crossing)) {
      const V side = hn::IfThenElse(hn::Gt(r[1], zero), one, hn::Set(d, -1.0));
      r[1] = hn::IfThenElse(crossing, hn::Sub(r[1], hn::Mul(side, hn::Set(d, ly))), r[1]);
      r[0] = hn::IfThenElse(crossing, hn::Sub(r[0], hn::Mul(side, hn::Set(d, box.lees_edwards_offset()))), r[0]);
      image_vx = hn::IfThenElseZero(crossing, hn::Mul(hn::Neg(side), hn::Set(d, box.image_velocity())));
      // The second round is the identity where the first left r_x in [-L_x/2, L_x/2].
      r[0] = wrap_nearest(r[0], hn::Set(d, lx), hn::Set(d, 0.5 * lx), hn::Set(d, -(0.5 * lx)));
    }
    r[0] = wrap_nearest(r[0], hn::Set(d, lx), hn::Set(d, 0.5 * lx), hn::Set(d, -(0.5 * lx)));
    if constexpr (Dim == 3) {
      const double lz = box.length(2);
      r[2] = wrap_nearest(r[2], hn::Set(d, lz), hn::Set(d, 0.5 * lz), hn::Set(d, -(0.5 * lz)));
    }
    const V dist2 = dot(r, r);
    const V rsum = hn::Add(hn::GatherIndex(d, a_.radius, i), hn::GatherIndex(d, a_.radius, j));
    const M in_range = hn::FirstN(d, valid);
    const M touching = hn::And(in_range, hn::Lt(dist2, hn::Mul(rsum, rsum)));
    const auto flags = hn::PromoteTo(du64, hn::PromoteTo(du32, hn::LoadU(du8, in_contact)));
    const M was_touching = hn::And(in_range, hn::RebindMask(d, hn::Ne(flags, hn::Zero(du64))));
    if (!hn::AllFalse(d, hn::Xor(touching, was_touching))) [[unlikely]]
      begin_or_end(touching, was_touching, dist2, rsum, k);
    // Compress the touching pairs into the batch.
    const auto touching_i = hn::RebindMask(di, touching);
    const int at = count_;
    hn::CompressStore(hn::Iota(di, static_cast<std::int64_t>(k)), touching_i, di, b_.pair + at);
    hn::CompressStore(i, touching_i, di, b_.first + at);
    hn::CompressStore(j, touching_i, di, b_.partner + at);
    for (int c = 0; c < Dim; ++c) hn::CompressStore(r[c], touching, d, b_.separation[c] + at);
    hn::CompressStore(image_vx, touching, d, b_.image_vx + at);
    hn::CompressStore(rsum, touching, d, b_.radius_sum + at);
    count_ += static_cast<int>(hn::CompressStore(dist2, touching, d, b_.distance2 + at));
    if (count_ >= SimdBatch<Dim>::capacity) flush();
  }

  /// Contacts that begin (history reset, onset overlap recorded) or end
  /// (closed and counted) in this vector of pairs.
  HWY_NOINLINE void begin_or_end(M touching, M was_touching, V dist2, V rsum, std::size_t k) {
    const D d;
    const std::size_t lanes = hn::Lanes(d);
    alignas(64) double d2[SimdBatch<Dim>::slack], rs[SimdBatch<Dim>::slack];
    // The masks go through vector stores: StoreMaskBits, read back bit by
    // bit, gave wrong lanes here on the AVX3 target (Highway 1.0.3, GCC 12;
    // the one-step test caught it), and this path is rare.
    alignas(64) double now_touching[SimdBatch<Dim>::slack], was_touching_before[SimdBatch<Dim>::slack];
    hn::StoreU(dist2, d, d2);
    hn::StoreU(rsum, d, rs);
    const V one = hn::Set(d, 1.0);
    hn::StoreU(hn::IfThenElseZero(touching, one), d, now_touching);
    hn::StoreU(hn::IfThenElseZero(was_touching, one), d, was_touching_before);
    for (std::size_t l = 0; l < lanes; ++l) {
      const bool now = now_touching[l] != 0.0, was = was_touching_before[l] != 0.0;
      if (now == was) continue;
      const std::size_t pair = k + l;
      if (was) {
        close_contact(a_, pair, tally_);
      } else {
        ContactHistory<Dim>& h = a_.history[pair];
        a_.in_contact[pair] = 1;
        h = ContactHistory<Dim>{};
        h.contact_start = a_.now;
        h.onset_overlap = rs[l] - std::sqrt(d2[l]);
      }
    }
  }

  /// Stages 2 and 3 for the batch: the contact law over the touching
  /// pairs, then springs, pair forces, forces and torques in pair order.
  HWY_NOINLINE void flush() {
    const D d;
    const DI di;
    const int lanes = static_cast<int>(hn::Lanes(d));
    const int padded = (count_ + lanes - 1) / lanes * lanes;
    SimdBatch<Dim>& b = b_;
    for (int c = count_; c < padded; ++c) {  // a copy of pair 0: valid indices, results unused
      b.pair[c] = b.pair[0];
      b.first[c] = b.first[0];
      b.partner[c] = b.partner[0];
      for (int e = 0; e < Dim; ++e) b.separation[e][c] = b.separation[e][0];
      b.image_vx[c] = b.image_vx[0];
      b.radius_sum[c] = b.radius_sum[0];
      b.distance2[c] = b.distance2[0];
    }
    const double* velocity = a_.velocity->c.data();
    const double* spin = a_.spin->c.data();
    const auto* history = reinterpret_cast<const double*>(a_.history);
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
    const V stiffness = hn::Set(d, law_.stiffness);
    const V two_zeta = hn::Set(d, 2.0 * law_.damping_ratio);
    const V tangential_stiffness = hn::Set(d, law_.tangential_stiffness);
    const V two_zeta_t = hn::Set(d, 2.0 * law_.tangential_damping_ratio);
    const V friction = hn::Set(d, law_.friction);
    const V arm_shift = hn::Set(d, law_.arm_shift);
    const V dt = hn::Set(d, a_.dt);
    for (int c0 = 0; c0 < padded; c0 += lanes) {
      const VI k = hn::Load(di, b.pair + c0);
      const VI i = hn::Load(di, b.first + c0);
      const VI j = hn::Load(di, b.partner + c0);
      // Gather (pair_kernel.hpp stage 1, second half).
      const VI i_dim = times<Dim>(i), j_dim = times<Dim>(j);
      const VI i_spin = times<S>(i), j_spin = times<S>(j);
      const VI k_hist = times<history_stride>(k);
      V r[Dim], dv[Dim], spring[Dim], spin_sum[S];
      for (int e = 0; e < Dim; ++e) {
        r[e] = hn::Load(d, b.separation[e] + c0);
        dv[e] = hn::Sub(hn::GatherIndex(d, velocity + e, j_dim), hn::GatherIndex(d, velocity + e, i_dim));
        spring[e] = hn::GatherIndex(d, history + e, k_hist);
      }
      dv[0] = hn::Add(dv[0], hn::Load(d, b.image_vx + c0));
      const V ri = hn::GatherIndex(d, a_.radius, i), rj = hn::GatherIndex(d, a_.radius, j);
      for (int e = 0; e < S; ++e)
        spin_sum[e] = hn::Add(hn::Mul(ri, hn::GatherIndex(d, spin + e, i_spin)),
                              hn::Mul(rj, hn::GatherIndex(d, spin + e, j_spin)));
      // 1/d = (1/R_i + 1/R_j) / 4 (as process_pairs).
      const V inverse_diameter = hn::Mul(hn::Set(d, 0.25), hn::Add(hn::GatherIndex(d, a_.inverse_radius, i),
                                                                   hn::GatherIndex(d, a_.inverse_radius, j)));
      const V onset = hn::GatherIndex(d, history + onset_slot, k_hist);
      const V damping_scale = hn::GatherIndex(d, a_.damping_scale, k);
      const V rsum = hn::Load(d, b.radius_sum + c0);

      // contact_geometry (pair_kernel.hpp): Babic et al. 1990 eqs 1-3.
      const V dist = hn::Sqrt(hn::Load(d, b.distance2 + c0));
      const V inverse_dist = hn::Div(one, dist);
      V n[Dim];
      for (int e = 0; e < Dim; ++e) n[e] = hn::Mul(inverse_dist, r[e]);
      const V overlap = hn::Sub(rsum, dist);
      const V diameter = hn::Div(one, inverse_diameter);
      V w_x_n[Dim], rv[Dim], vt[Dim];
      cross(spin_sum, n, w_x_n);
      for (int e = 0; e < Dim; ++e) rv[e] = hn::Sub(dv[e], w_x_n[e]);
      const V vn = dot(rv, n);
      for (int e = 0; e < Dim; ++e) vt[e] = hn::Sub(rv[e], hn::Mul(vn, n[e]));

      // ContactLaw::evaluate (contact/contact_law.hpp): normal spring and
      // dashpot F_n = f (k delta - C_n v_n), C_n = 2 zeta sqrt(m_eff k).
      const V f = factor_(overlap, diameter);
      const V compression = law_.incremental ? hn::Sub(overlap, onset) : overlap;
      const V spring_force = hn::Mul(hn::Mul(f, stiffness), compression);
      const V cn = hn::Mul(f, hn::Mul(two_zeta, damping_scale));
      V fn = hn::Sub(spring_force, hn::Mul(cn, vn));
      if (!law_.tensile_normal_force) fn = hn::IfThenElse(hn::Lt(fn, zero), zero, fn);  // std::max(fn, 0.0)
      const V limit = law_.limit_is_spring ? spring_force : (law_.limit_is_absolute ? hn::Abs(fn) : fn);

      // SpringSlider::evaluate (contact/tangential.hpp): Babic eqs 5-6,
      // Cundall & Strack 1979. Rotate the spring into the tangent plane
      // keeping its length, integrate by v_t dt, cap at mu F_lim.
      const V old_length2 = dot(spring, spring);
      const V along_n = dot(spring, n);
      for (int e = 0; e < Dim; ++e) spring[e] = hn::Sub(spring[e], hn::Mul(along_n, n[e]));
      const V new_length2 = dot(spring, spring);
      const M rotated = hn::Gt(new_length2, zero);
      const V keep_length = hn::Sqrt(hn::Div(old_length2, hn::IfThenElse(rotated, new_length2, one)));
      const V keep = hn::IfThenElse(rotated, keep_length, one);
      for (int e = 0; e < Dim; ++e) spring[e] = hn::Add(hn::Mul(spring[e], keep), hn::Mul(dt, vt[e]));
      const V kt = hn::Mul(f, tangential_stiffness);
      const V ct = hn::Mul(hn::Mul(two_zeta_t, f), damping_scale);
      V ft[Dim];
      for (int e = 0; e < Dim; ++e) ft[e] = hn::Sub(hn::Neg(hn::Mul(kt, spring[e])), hn::Mul(ct, vt[e]));
      const V ft_mag = hn::Sqrt(dot(ft, ft));
      const V cap = hn::Mul(friction, hn::IfThenElse(hn::Gt(limit, zero), limit, zero));
      const M sliding = hn::Gt(ft_mag, cap);
      const V to_limit = hn::Div(cap, hn::IfThenElse(sliding, ft_mag, one));
      const V scale = hn::IfThenElse(sliding, to_limit, one);
      const V minus_inverse_kt = hn::Neg(hn::Div(one, hn::IfThenElse(hn::Gt(kt, zero), kt, one)));
      V force[Dim], torque[S];
      for (int e = 0; e < Dim; ++e) {
        ft[e] = hn::Mul(ft[e], scale);
        // Sliding: the spring is reset to carry exactly the capped force.
        spring[e] = hn::IfThenElse(sliding, hn::Mul(minus_inverse_kt, ft[e]), spring[e]);
        force[e] = hn::Add(hn::Mul(fn, n[e]), ft[e]);
      }
      torque_of(force, n, torque);
      for (int e = 0; e < Dim; ++e) {
        hn::Store(force[e], d, b.force[e] + c0);
        hn::Store(spring[e], d, b.spring[e] + c0);
      }
      for (int e = 0; e < S; ++e) hn::Store(torque[e], d, b.torque_per_radius[e] + c0);
      hn::Store(hn::Mul(arm_shift, overlap), d, b.arm_shift + c0);  // ContactLaw::torque_arm_shift
      max_ratio_ = hn::Max(max_ratio_, hn::Mul(overlap, inverse_diameter));
    }
    // Stage 3, in pair order (pair_kernel.hpp run_batch).
    const double* const radius = a_.radius;
    auto* const pair_force = a_.pair_force;
    auto* const particle_force = a_.force;
    auto* const particle_torque = a_.torque;
    auto* const hist = a_.history;
    for (int c = 0; c < count_; ++c) {
      const auto k = static_cast<std::size_t>(b.pair[c]);
      const auto i = static_cast<std::uint32_t>(b.first[c]), j = static_cast<std::uint32_t>(b.partner[c]);
      PairForce<Dim>& out = pair_force[k];
      for (int e = 0; e < Dim; ++e) {
        hist[k].tangential_spring[e] = b.spring[e][c];
        out.on_partner[e] = b.force[e][c];
      }
      // Torque arms a = R - shift, as pair_kernel.hpp run_batch forms them: with the radius arm
      // shift = 0, and R - 0 and 1 - 0 / R are exact, so those torques are R (F x n) bit for bit.
      const double shift = b.arm_shift[c];
      const double partner_arm_over_radius = 1.0 - shift * a_.inverse_radius[j];
      Spin<Dim> t;
      for (int e = 0; e < S; ++e) {
        t[e] = b.torque_per_radius[e][c];
        out.torque_per_radius[e] = partner_arm_over_radius * t[e];
      }
      particle_force[i] -= out.on_partner;
      particle_torque[i] += (radius[i] - shift) * t;
      if (j < owned_end_) [[likely]] {
        particle_force[j] += out.on_partner;
        particle_torque[j] += radius[j] * out.torque_per_radius;
      }
    }
    count_ = 0;
  }
};

template <int Dim>
void ForcePass(const PairKernelArrays<Dim>& a, const SimdLaw& law, std::size_t begin, std::size_t end,
               std::uint32_t owned_end, SimdBatch<Dim>& b, ForceTally& tally) {
  // The law is chosen once per call, outside the loops.
  switch (law.model) {
    case NormalModel::linear:
      Pass<Dim, LinearFactor>(a, law, owned_end, b, tally).run(begin, end);
      return;
    case NormalModel::hertz:
      Pass<Dim, HertzFactor>(a, law, owned_end, b, tally).run(begin, end);
      return;
    case NormalModel::power:
      Pass<Dim, PowerFactor>(a, law, owned_end, b, tally).run(begin, end);
      return;
  }
}

void ForcePass2(const PairKernelArrays<2>& a, const SimdLaw& law, std::size_t begin, std::size_t end,
                std::uint32_t owned_end, SimdBatch<2>& b, ForceTally& tally) {
  ForcePass<2>(a, law, begin, end, owned_end, b, tally);
}
void ForcePass3(const PairKernelArrays<3>& a, const SimdLaw& law, std::size_t begin, std::size_t end,
                std::uint32_t owned_end, SimdBatch<3>& b, ForceTally& tally) {
  ForcePass<3>(a, law, begin, end, owned_end, b, tally);
}
const char* TargetName() { return hwy::TargetName(HWY_TARGET); }
bool TargetIsVector() { return HWY_TARGET != HWY_EMU128 && HWY_TARGET != HWY_SCALAR; }
// Measured on this machine (docs/performance.md): the step 1.1-1.4x faster
// with AVX-512; SSE4 about as fast as the scalar kernel, AVX2 2x slower
// (hardware or software gathers alike; not understood yet).
bool TargetIsPreferred() { return HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL; }

}  // namespace HWY_NAMESPACE
}  // namespace partflow
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace partflow {

HWY_EXPORT(ForcePass2);
HWY_EXPORT(ForcePass3);
HWY_EXPORT(TargetName);
HWY_EXPORT(TargetIsVector);
HWY_EXPORT(TargetIsPreferred);

void simd_process_pairs(const PairKernelArrays<2>& a, const SimdLaw& law, std::size_t begin, std::size_t end,
                        std::uint32_t owned_end, SimdBatch<2>& b, ForceTally& tally) {
  HWY_DYNAMIC_DISPATCH(ForcePass2)(a, law, begin, end, owned_end, b, tally);
}
void simd_process_pairs(const PairKernelArrays<3>& a, const SimdLaw& law, std::size_t begin, std::size_t end,
                        std::uint32_t owned_end, SimdBatch<3>& b, ForceTally& tally) {
  HWY_DYNAMIC_DISPATCH(ForcePass3)(a, law, begin, end, owned_end, b, tally);
}

const char* simd_target_name() { return HWY_DYNAMIC_DISPATCH(TargetName)(); }
bool simd_target_is_vector() { return HWY_DYNAMIC_DISPATCH(TargetIsVector)(); }
bool simd_target_is_preferred() { return HWY_DYNAMIC_DISPATCH(TargetIsPreferred)(); }

namespace {

// Every option of the law and of the kernel's inputs is named here by a
// structured binding, so that a field added to ContactLaw, SpringSlider,
// ViscousDashpot or PairKernelArrays stops this file from compiling until
// it is handled: read it into SimdLaw and implement it, or return nothing
// for the values the SIMD pass does not implement (those runs then take
// the scalar kernel, Simulation::resolve_force_kernel).
template <class Normal>
std::optional<SimdLaw> common_law(const ContactLaw<Normal>& law, NormalModel model) {
  const auto& [normal, damping, tangential, spring_form, tensile_normal_force, arm_shift] = law;
  const auto& [zeta_n] = damping;
  const auto& [k_t, zeta_t, mu, limit] = tangential;
  SimdLaw s;
  s.model = model;
  s.stiffness = normal.stiffness;
  s.damping_ratio = zeta_n;
  s.tangential_stiffness = k_t;
  s.tangential_damping_ratio = zeta_t;
  s.friction = mu;
  s.arm_shift = arm_shift;
  switch (limit) {
    case FrictionLimit::elastic:
      s.limit_is_spring = true;
      break;
    case FrictionLimit::total:
      s.limit_is_spring = false;
      break;
    case FrictionLimit::total_absolute:
      s.limit_is_spring = false;
      s.limit_is_absolute = true;
      break;
    default:
      return std::nullopt;
  }
  switch (spring_form) {
    case NormalSpring::overlap:
      s.incremental = false;
      break;
    case NormalSpring::incremental:
      s.incremental = true;
      break;
    default:
      return std::nullopt;
  }
  s.tensile_normal_force = tensile_normal_force;
  return s;
}

}  // namespace

/// The kernel inputs the SIMD pass reads (all of them; see above).
template <int Dim>
void names_every_kernel_input(const PairKernelArrays<Dim>& a) {
  [[maybe_unused]] const auto& [position, velocity, spin, radius, inverse_radius, force, torque, first, partner,
                                history, in_contact, pair_force, pair_sample, damping_scale, box, dt, now] = a;
}
template void names_every_kernel_input(const PairKernelArrays<2>&);
template void names_every_kernel_input(const PairKernelArrays<3>&);

std::optional<SimdLaw> simd_law(const ContactLaw<LinearSpring>& law) { return common_law(law, NormalModel::linear); }
std::optional<SimdLaw> simd_law(const ContactLaw<HertzSpring>& law) { return common_law(law, NormalModel::hertz); }
std::optional<SimdLaw> simd_law(const ContactLaw<PowerSpring>& law) {
  auto s = common_law(law, NormalModel::power);
  if (s) s->exponent = law.normal.exponent;
  return s;
}

}  // namespace partflow
#endif  // HWY_ONCE
