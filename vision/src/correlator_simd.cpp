// The SIMD levels of the correlator: SSE2, AVX2 and AVX-512 (F + BW)
// instantiations of correlator_kernel.inc. Each function carries its own
// target attribute, so no global compiler flag is needed and the CPU is
// chosen at run time (simd_level.h).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "correlator_internal.h"

#if defined(__x86_64__)
#include <immintrin.h>

namespace ftsim::vision::detail {

// --- SSE2 --------------------------------------------------------------------
namespace sse2 {
#define FTSIM_TARGET
#define FTSIM_OP [[gnu::always_inline]] inline
using Vec = __m128i;
using Mask = __m128i;
constexpr int kLanes = 8;
FTSIM_OP Vec loadWiden(const std::uint8_t* p) {
  return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)),
                           _mm_setzero_si128());
}
FTSIM_OP Vec load(const std::int16_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}
FTSIM_OP void store(std::int16_t* p, Vec v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); }
FTSIM_OP Vec add(Vec a, Vec b) { return _mm_add_epi16(a, b); }
FTSIM_OP Vec sub(Vec a, Vec b) { return _mm_sub_epi16(a, b); }
FTSIM_OP Vec absDiff(Vec a, Vec b) {
  return _mm_sub_epi16(_mm_max_epi16(a, b), _mm_min_epi16(a, b));
}
FTSIM_OP Vec vmin(Vec a, Vec b) { return _mm_min_epi16(a, b); }
FTSIM_OP Vec vmax(Vec a, Vec b) { return _mm_max_epi16(a, b); }
FTSIM_OP Vec vor(Vec a, Vec b) { return _mm_or_si128(a, b); }
FTSIM_OP Vec set1(std::int16_t x) { return _mm_set1_epi16(x); }
FTSIM_OP Mask less(Vec a, Vec b) { return _mm_cmplt_epi16(a, b); }
FTSIM_OP Vec select(Mask m, Vec a, Vec b) {
  return _mm_or_si128(_mm_and_si128(m, b), _mm_andnot_si128(m, a));
}
#include "correlator_kernel.inc"
#undef FTSIM_OP
#undef FTSIM_TARGET
}  // namespace sse2

// --- AVX2 --------------------------------------------------------------------
namespace avx2 {
#define FTSIM_TARGET __attribute__((target("avx2")))
#define FTSIM_OP [[gnu::always_inline]] FTSIM_TARGET inline
using Vec = __m256i;
using Mask = __m256i;
constexpr int kLanes = 16;
FTSIM_OP Vec loadWiden(const std::uint8_t* p) {
  return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}
FTSIM_OP Vec load(const std::int16_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}
FTSIM_OP void store(std::int16_t* p, Vec v) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v);
}
FTSIM_OP Vec add(Vec a, Vec b) { return _mm256_add_epi16(a, b); }
FTSIM_OP Vec sub(Vec a, Vec b) { return _mm256_sub_epi16(a, b); }
FTSIM_OP Vec absDiff(Vec a, Vec b) { return _mm256_abs_epi16(_mm256_sub_epi16(a, b)); }
FTSIM_OP Vec vmin(Vec a, Vec b) { return _mm256_min_epi16(a, b); }
FTSIM_OP Vec vmax(Vec a, Vec b) { return _mm256_max_epi16(a, b); }
FTSIM_OP Vec vor(Vec a, Vec b) { return _mm256_or_si256(a, b); }
FTSIM_OP Vec set1(std::int16_t x) { return _mm256_set1_epi16(x); }
FTSIM_OP Mask less(Vec a, Vec b) { return _mm256_cmpgt_epi16(b, a); }
FTSIM_OP Vec select(Mask m, Vec a, Vec b) { return _mm256_blendv_epi8(a, b, m); }
#include "correlator_kernel.inc"

using VecW = __m256i;
using MaskW = __m256i;
constexpr int kLanesW = 8;
FTSIM_OP VecW loadW16(const std::int16_t* p) {
  return _mm256_cvtepi16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}
FTSIM_OP VecW gatherW16(const std::int16_t* base, VecW idx) {
  const VecW g = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base), idx, 2);
  return _mm256_srai_epi32(_mm256_slli_epi32(g, 16), 16);
}
FTSIM_OP VecW addW(VecW a, VecW b) { return _mm256_add_epi32(a, b); }
FTSIM_OP VecW subW(VecW a, VecW b) { return _mm256_sub_epi32(a, b); }
FTSIM_OP VecW mulW(VecW a, VecW b) { return _mm256_mullo_epi32(a, b); }
FTSIM_OP VecW minW(VecW a, VecW b) { return _mm256_min_epi32(a, b); }
FTSIM_OP VecW maxW(VecW a, VecW b) { return _mm256_max_epi32(a, b); }
FTSIM_OP VecW absW(VecW a) { return _mm256_abs_epi32(a); }
FTSIM_OP VecW set1W(std::int32_t x) { return _mm256_set1_epi32(x); }
template <int N>
FTSIM_OP VecW shlW(VecW a) {
  return _mm256_slli_epi32(a, N);
}
FTSIM_OP void storeW(std::int32_t* p, VecW v) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v);
}
FTSIM_OP MaskW eqW(VecW a, VecW b) { return _mm256_cmpeq_epi32(a, b); }
FTSIM_OP MaskW gtW(VecW a, VecW b) { return _mm256_cmpgt_epi32(a, b); }
FTSIM_OP MaskW mOr(MaskW a, MaskW b) { return _mm256_or_si256(a, b); }
FTSIM_OP MaskW mNot(MaskW a) { return _mm256_xor_si256(a, _mm256_set1_epi32(-1)); }
FTSIM_OP MaskW mAndNot(MaskW a, MaskW b) { return _mm256_andnot_si256(b, a); }
FTSIM_OP VecW selectW(MaskW m, VecW a, VecW b) { return _mm256_blendv_epi8(a, b, m); }
FTSIM_OP VecW iotaW() { return _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7); }
FTSIM_OP int countW(MaskW m) {
  return __builtin_popcount(_mm256_movemask_ps(_mm256_castsi256_ps(m)));
}
FTSIM_OP void storeW16(std::int16_t* p, VecW v) {
  const __m256i packed = _mm256_permute4x64_epi64(_mm256_packs_epi32(v, v), 0x08);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm256_castsi256_si128(packed));
}
FTSIM_OP void storeW8(std::uint8_t* p, VecW v) {
  const __m256i w16 = _mm256_packs_epi32(v, v);      // 0-3 0-3 | 4-7 4-7
  const __m256i w8 = _mm256_packus_epi16(w16, w16);  // bytes 0-3 … | 4-7 …
  const __m256i both = _mm256_permutevar8x32_epi32(w8, _mm256_setr_epi32(0, 4, 0, 0, 0, 0, 0, 0));
  _mm_storel_epi64(reinterpret_cast<__m128i*>(p), _mm256_castsi256_si128(both));
}
#include "correlator_filter.inc"
#undef FTSIM_OP
#undef FTSIM_TARGET
}  // namespace avx2

// --- AVX-512 F + BW ----------------------------------------------------------
namespace avx512 {
#define FTSIM_TARGET __attribute__((target("avx512f,avx512bw")))
#define FTSIM_OP [[gnu::always_inline]] FTSIM_TARGET inline
using Vec = __m512i;
using Mask = __mmask32;
constexpr int kLanes = 32;
FTSIM_OP Vec loadWiden(const std::uint8_t* p) {
  return _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
}
FTSIM_OP Vec load(const std::int16_t* p) { return _mm512_loadu_si512(p); }
FTSIM_OP void store(std::int16_t* p, Vec v) { _mm512_storeu_si512(p, v); }
FTSIM_OP Vec add(Vec a, Vec b) { return _mm512_add_epi16(a, b); }
FTSIM_OP Vec sub(Vec a, Vec b) { return _mm512_sub_epi16(a, b); }
FTSIM_OP Vec absDiff(Vec a, Vec b) { return _mm512_abs_epi16(_mm512_sub_epi16(a, b)); }
FTSIM_OP Vec vmin(Vec a, Vec b) { return _mm512_min_epi16(a, b); }
FTSIM_OP Vec vmax(Vec a, Vec b) { return _mm512_max_epi16(a, b); }
FTSIM_OP Vec vor(Vec a, Vec b) { return _mm512_or_si512(a, b); }
FTSIM_OP Vec set1(std::int16_t x) { return _mm512_set1_epi16(x); }
FTSIM_OP Mask less(Vec a, Vec b) { return _mm512_cmplt_epi16_mask(a, b); }
FTSIM_OP Vec select(Mask m, Vec a, Vec b) { return _mm512_mask_blend_epi16(m, a, b); }
#include "correlator_kernel.inc"

using VecW = __m512i;
using MaskW = __mmask16;
constexpr int kLanesW = 16;
// The maskz_ forms: GCC 12 warns falsely (-Wmaybe-uninitialized) on the
// _mm512_undefined_epi32() inside the unmasked ones.
constexpr __mmask16 kAllW = 0xFFFF;
FTSIM_OP VecW loadW16(const std::int16_t* p) {
  return _mm512_maskz_cvtepi16_epi32(kAllW,
                                     _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
}
FTSIM_OP VecW gatherW16(const std::int16_t* base, VecW idx) {
  const VecW g = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), kAllW, idx, base, 2);
  return _mm512_maskz_srai_epi32(kAllW, _mm512_maskz_slli_epi32(kAllW, g, 16), 16);
}
FTSIM_OP VecW addW(VecW a, VecW b) { return _mm512_add_epi32(a, b); }
FTSIM_OP VecW subW(VecW a, VecW b) { return _mm512_sub_epi32(a, b); }
FTSIM_OP VecW mulW(VecW a, VecW b) { return _mm512_mullo_epi32(a, b); }
FTSIM_OP VecW minW(VecW a, VecW b) { return _mm512_maskz_min_epi32(kAllW, a, b); }
FTSIM_OP VecW maxW(VecW a, VecW b) { return _mm512_maskz_max_epi32(kAllW, a, b); }
FTSIM_OP VecW absW(VecW a) { return _mm512_maskz_abs_epi32(kAllW, a); }
FTSIM_OP VecW set1W(std::int32_t x) { return _mm512_set1_epi32(x); }
template <int N>
FTSIM_OP VecW shlW(VecW a) {
  return _mm512_maskz_slli_epi32(kAllW, a, N);
}
FTSIM_OP void storeW(std::int32_t* p, VecW v) { _mm512_storeu_si512(p, v); }
FTSIM_OP MaskW eqW(VecW a, VecW b) { return _mm512_cmpeq_epi32_mask(a, b); }
FTSIM_OP MaskW gtW(VecW a, VecW b) { return _mm512_cmpgt_epi32_mask(a, b); }
FTSIM_OP MaskW mOr(MaskW a, MaskW b) { return static_cast<MaskW>(a | b); }
FTSIM_OP MaskW mNot(MaskW a) { return static_cast<MaskW>(~a); }
FTSIM_OP MaskW mAndNot(MaskW a, MaskW b) { return static_cast<MaskW>(a & ~b); }
FTSIM_OP VecW selectW(MaskW m, VecW a, VecW b) { return _mm512_mask_blend_epi32(m, a, b); }
FTSIM_OP VecW iotaW() {
  return _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
}
FTSIM_OP int countW(MaskW m) { return __builtin_popcount(static_cast<unsigned>(m)); }
FTSIM_OP void storeW16(std::int16_t* p, VecW v) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm512_maskz_cvtepi32_epi16(kAllW, v));
}
FTSIM_OP void storeW8(std::uint8_t* p, VecW v) {
  _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm512_maskz_cvtepi32_epi8(kAllW, v));
}
#include "correlator_filter.inc"
#undef FTSIM_OP
#undef FTSIM_TARGET
}  // namespace avx512

void correlateRowsSse2(const KernelArgs& a, int y0, int y1, RowSink& sink) {
  sse2::rows(a, y0, y1, sink);
}
void correlateRowsAvx2(const KernelArgs& a, int y0, int y1, RowSink& sink) {
  avx2::rows(a, y0, y1, sink);
}
void correlateRowsAvx512(const KernelArgs& a, int y0, int y1, RowSink& sink) {
  avx512::rows(a, y0, y1, sink);
}
void filterRowAvx2(const RowWinners& w, const RowFilter& f, std::int16_t* disparity,
                   std::uint8_t* status, StatusCounts& counts, unsigned char* scratch) {
  avx2::filterRow(w, f, disparity, status, counts, scratch);
}
void filterRowAvx512(const RowWinners& w, const RowFilter& f, std::int16_t* disparity,
                     std::uint8_t* status, StatusCounts& counts, unsigned char* scratch) {
  avx512::filterRow(w, f, disparity, status, counts, scratch);
}

}  // namespace ftsim::vision::detail

#else  // not x86-64: only the scalar reference exists; simdLevelSupported says so.

namespace ftsim::vision::detail {
void correlateRowsSse2(const KernelArgs& a, int y0, int y1, RowSink& sink) {
  correlateRowsScalar(a, y0, y1, sink);
}
void correlateRowsAvx2(const KernelArgs& a, int y0, int y1, RowSink& sink) {
  correlateRowsScalar(a, y0, y1, sink);
}
void correlateRowsAvx512(const KernelArgs& a, int y0, int y1, RowSink& sink) {
  correlateRowsScalar(a, y0, y1, sink);
}
void filterRowAvx2(const RowWinners& w, const RowFilter& f, std::int16_t* disparity,
                   std::uint8_t* status, StatusCounts& counts, unsigned char* scratch) {
  f.applyScalar(w, disparity, status, counts);
  (void)scratch;
}
void filterRowAvx512(const RowWinners& w, const RowFilter& f, std::int16_t* disparity,
                     std::uint8_t* status, StatusCounts& counts, unsigned char* scratch) {
  f.applyScalar(w, disparity, status, counts);
  (void)scratch;
}
}  // namespace ftsim::vision::detail

#endif
