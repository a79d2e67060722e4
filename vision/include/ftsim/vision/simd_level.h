// Which vector instruction set the stereo kernels use.
//
// Every vectorised kernel has a plain scalar reference beside it; all levels
// give bit-identical integer results, so a level is a speed choice only. The
// choice is made at run time from the CPU (no global compiler flags): AVX-512
// (F + BW), AVX2, SSE2 (the x86-64 baseline) or the scalar reference.
// Thread-safe: detection reads CPUID once.
#pragma once

#include <span>
#include <string_view>

#include "ftsim/base/params.h"

namespace ftsim::vision {

enum class SimdLevel {
  kAuto,    ///< the best level this CPU supports
  kScalar,  ///< the plain scalar reference
  kSse2,
  kAvx2,
  kAvx512,  ///< AVX-512 F + BW
};

/// Config spellings: auto, scalar, sse2, avx2, avx512.
std::span<const EnumName<SimdLevel>> enumNames(SimdLevel);
std::string_view toString(SimdLevel level);

/// The best level this CPU supports (never kAuto).
SimdLevel detectedSimdLevel();

/// Whether this CPU runs `level` (kAuto and kScalar always).
bool simdLevelSupported(SimdLevel level);

/// `requested` made concrete: kAuto becomes the detected level. Throws
/// ftsim::InputError when the CPU does not support the requested level.
SimdLevel resolveSimdLevel(SimdLevel requested);

}  // namespace ftsim::vision
