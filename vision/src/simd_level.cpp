#include "ftsim/vision/simd_level.h"

#include <string>

#include "ftsim/base/errors.h"

namespace ftsim::vision {
namespace {
constexpr EnumName<SimdLevel> kNames[] = {{SimdLevel::kAuto, "auto"},
                                          {SimdLevel::kScalar, "scalar"},
                                          {SimdLevel::kSse2, "sse2"},
                                          {SimdLevel::kAvx2, "avx2"},
                                          {SimdLevel::kAvx512, "avx512"}};
}  // namespace

std::span<const EnumName<SimdLevel>> enumNames(SimdLevel) { return kNames; }

std::string_view toString(SimdLevel level) {
  for (const auto& n : kNames)
    if (n.value == level) return n.name;
  return "?";
}

bool simdLevelSupported(SimdLevel level) {
  switch (level) {
    case SimdLevel::kAuto:
    case SimdLevel::kScalar:
      return true;
#if defined(__x86_64__)
    case SimdLevel::kSse2:
      return true;  // part of x86-64
    case SimdLevel::kAvx2:
      return __builtin_cpu_supports("avx2") != 0;
    case SimdLevel::kAvx512:
      return __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512bw") != 0;
#else
    default:
      return false;
#endif
  }
  return false;
}

SimdLevel detectedSimdLevel() {
  static const SimdLevel detected = [] {
    for (SimdLevel l : {SimdLevel::kAvx512, SimdLevel::kAvx2, SimdLevel::kSse2})
      if (simdLevelSupported(l)) return l;
    return SimdLevel::kScalar;
  }();
  return detected;
}

SimdLevel resolveSimdLevel(SimdLevel requested) {
  if (requested == SimdLevel::kAuto) return detectedSimdLevel();
  if (!simdLevelSupported(requested))
    throw InputError("SIMD level '" + std::string(toString(requested)) +
                     "' is not supported by this CPU (best here: '" +
                     std::string(toString(detectedSimdLevel())) + "')");
  return requested;
}

}  // namespace ftsim::vision
