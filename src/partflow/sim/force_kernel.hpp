// The choice of force pass (EngineSettings::force_kernel), apart from the
// SIMD pass itself (simd_force_pass.hpp) so that the configuration (io/,
// run.force_kernel) can name it without the kernels' headers.
#pragma once

namespace partflow {

/// Which force pass the engine runs. The names are run.force_kernel's
/// values (io/config_keys.cpp lists them in this order).
enum class ForceKernel {
  automatic,  // the SIMD pass where it was measured faster (AVX-512), else scalar
  scalar,     // process_pairs (pair_kernel.hpp), the reference
  simd,       // the Highway pass even on the portable fallback target (for tests)
};

/// "automatic", "scalar" or "simd". Inline, so that the configuration's
/// readers (io/, and the fuzz targets built from them) need no kernel code.
constexpr const char* to_string(ForceKernel k) {
  switch (k) {
    case ForceKernel::automatic:
      return "automatic";
    case ForceKernel::scalar:
      return "scalar";
    case ForceKernel::simd:
      return "simd";
  }
  return "?";
}

}  // namespace partflow
