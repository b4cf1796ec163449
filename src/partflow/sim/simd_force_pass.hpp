// The explicitly vectorised force pass of sim/: the same work as
// process_pairs (pair_kernel.hpp, the scalar reference) written once with
// Google Highway and compiled for several instruction sets (SSE4, AVX2,
// AVX-512, NEON and a portable fallback); the best one the CPU supports is
// picked at run time (HWY_DYNAMIC_DISPATCH), so the portable build runs
// everywhere. docs/performance.md says why Highway and what it bought.
//
// What it covers: distance test and Lees-Edwards minimum image over the
// listed pairs, several pairs per instruction; gather of the touching
// pairs' positions, velocities, spins, radii and tangential springs; the
// contact law (linear, Hertz, power: one code path, the normal law a
// template parameter; 2D and 3D through the same code); forces, torques
// and springs scattered back in pair order, so that every particle
// receives its contributions in the order the scalar kernel adds them.
// Steps that sample (Measure = true) and law options it does not implement
// stay on the scalar kernel (simd_law() returns nothing for those).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

#include "partflow/contact/contact_coefficients.hpp"
#include "partflow/contact/contact_law.hpp"
#include "partflow/sim/force_kernel.hpp"
#include "partflow/sim/pair_kernel.hpp"

namespace partflow {

/// The coefficients of a contact law in the form the SIMD pass reads.
struct SimdLaw {
  NormalModel model = NormalModel::linear;
  double stiffness = 0.0;
  double exponent = 1.0;  // power law only
  double damping_ratio = 0.0;
  double tangential_stiffness = 0.0;
  double tangential_damping_ratio = 0.0;
  double friction = 0.0;
  bool limit_is_spring = true;     // FrictionLimit::elastic; false: total or total_absolute
  bool limit_is_absolute = false;  // FrictionLimit::total_absolute: |spring + dashpot| (LAMMPS)
  double arm_shift = 0.0;          // ContactLaw::arm_shift: torque arms R - arm_shift delta
  bool incremental = false;        // NormalSpring::incremental
  bool tensile_normal_force = true;
};

/// The SIMD form of `law`, or nothing if the law has an option the SIMD
/// pass does not implement (then the engine runs the scalar kernel). Every
/// option of ContactLaw must be handled here: a size guard in the .cpp
/// fails to compile when a field is added to the law without it.
std::optional<SimdLaw> simd_law(const ContactLaw<LinearSpring>& law);
std::optional<SimdLaw> simd_law(const ContactLaw<HertzSpring>& law);
std::optional<SimdLaw> simd_law(const ContactLaw<PowerSpring>& law);

/// Scratch of one thread's SIMD pass: touching pairs in structure-of-
/// arrays form, `capacity` per batch plus room for one vector beyond.
template <int Dim>
struct SimdBatch {
  static constexpr int capacity = 64;
  static constexpr int slack = 16;  // >= the most double lanes of any target
  static constexpr int size = capacity + slack;
  static constexpr int spin = spin_components<Dim>;
  alignas(64) std::int64_t pair[size];
  alignas(64) std::int64_t first[size];
  alignas(64) std::int64_t partner[size];
  alignas(64) double separation[Dim][size];  // x_j - x_i, minimum image
  alignas(64) double image_vx[size];         // x velocity of j's image relative to j
  alignas(64) double radius_sum[size];
  alignas(64) double distance2[size];
  alignas(64) double force[Dim][size];  // on j
  alignas(64) double torque_per_radius[spin][size];
  alignas(64) double spring[Dim][size];
  alignas(64) double arm_shift[size];  // R - torque arm (0 for the radius arm)
};

/// The pairs [begin, end) of `a` as process_pairs<false> computes them
/// (same outputs, same order of the sums; see the file comment).
void simd_process_pairs(const PairKernelArrays<2>& a, const SimdLaw& law, std::size_t begin, std::size_t end,
                        std::uint32_t owned_end, SimdBatch<2>& b, ForceTally& tally);
void simd_process_pairs(const PairKernelArrays<3>& a, const SimdLaw& law, std::size_t begin, std::size_t end,
                        std::uint32_t owned_end, SimdBatch<3>& b, ForceTally& tally);

/// The instruction set the run-time dispatch picked on this CPU ("AVX3",
/// "AVX2", "SSE4", "NEON", "EMU128", ...).
const char* simd_target_name();
/// False when the dispatch picked the portable emulation (no vector unit
/// the build compiled for).
bool simd_target_is_vector();
/// Whether ForceKernel::automatic runs the SIMD pass on the picked
/// instruction set: only where it was measured faster than the scalar
/// kernel (AVX-512; docs/performance.md, "Second round").
bool simd_target_is_preferred();

}  // namespace partflow
