#include "terrain_march.h"

#include <bit>
#include <cstdint>
#include <limits>

#include "ftsim/base/check.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define FTSIM_MARCH_AVX512 1
#else
#define FTSIM_MARCH_AVX512 0
#endif

namespace ftsim::world::detail {

void MarchBatch::reset(std::size_t rays) {
  for (auto* v : {&ou, &ov, &oz, &du, &dv, &dz, &inv_du, &inv_dv, &inv_dz, &t0, &t1, &out})
    if (v->size() < rays) v->resize(rays);
  if (level.size() < rays) level.resize(rays);
  n = 0;
}

bool vectorMarchUsable(int top, std::size_t samples, std::size_t blocks) {
#if FTSIM_MARCH_AVX512
  // libgcc also checks that the OS saves the AVX-512 state.
  static const bool cpu = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                          __builtin_cpu_supports("avx512dq");
  constexpr std::size_t kIndexLimit = std::size_t{1} << 30;  // 32-bit gather indices, with room
  return cpu && top < 16 && samples < kIndexLimit && blocks < kIndexLimit;
#else
  (void)top;
  (void)samples;
  (void)blocks;
  return false;
#endif
}

#if FTSIM_MARCH_AVX512
#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl,avx512dq")

namespace {

using M8 = __mmask8;

// The scalar reference is written with std::min / std::max, which return
// their first argument on ties (±0) and unordered inputs: std::min(a, b) ==
// (b < a ? b : a), which is MINPD with the operands swapped.
inline __m512d minOf(__m512d a, __m512d b) { return _mm512_min_pd(b, a); }
inline __m256 maxOf(__m256 a, __m256 b) { return _mm256_max_ps(b, a); }
inline __m512d add(__m512d a, __m512d b) { return _mm512_add_pd(a, b); }
inline __m512d sub(__m512d a, __m512d b) { return _mm512_sub_pd(a, b); }
inline __m512d mul(__m512d a, __m512d b) { return _mm512_mul_pd(a, b); }
inline __m512d sel(__m512d old, M8 m, __m512d v) { return _mm512_mask_mov_pd(old, m, v); }
inline __m256i sel(__m256i old, M8 m, __m256i v) { return _mm256_mask_mov_epi32(old, m, v); }
inline __m512d toDouble(__m256i v) { return _mm512_cvtepi32_pd(v); }
inline M8 cmp(M8 m, __m512d a, __m512d b, const int pred) {
  return _mm512_mask_cmp_pd_mask(m, a, b, pred);
}
// Entry `idx` (0…15) of a 16-entry table, per lane.
inline __m256i lookup(__m512i table, __m256i idx) {
  return _mm512_castsi512_si256(_mm512_permutexvar_epi32(_mm512_zextsi256_si512(idx), table));
}

// cellRoot and firstRoot of terrain.cpp, lane by lane, in the same order of
// operations (no contraction: this file is built with -ffp-contract=off).
__m512d cellRoot(__m256 f00, __m256 f10, __m256 f01, __m256 f11, __m512d s, __m512d r, __m512d za,
                 __m512d du, __m512d dv, __m512d dz, __m512d tau_max) {
  const __m512d inf = _mm512_set1_pd(std::numeric_limits<double>::infinity());
  const __m512d zero = _mm512_setzero_pd();
  const __m512d sign = _mm512_set1_pd(-0.0);
  const __m512d h00 = _mm512_cvtps_pd(f00), h10 = _mm512_cvtps_pd(f10);
  const __m512d h01 = _mm512_cvtps_pd(f01), h11 = _mm512_cvtps_pd(f11);
  const __m512d e1 = sub(h10, h00), e2 = sub(h01, h00);
  const __m512d e3 = add(sub(sub(h00, h10), h01), h11);
  const __m512d c = sub(za, add(add(add(h00, mul(e1, s)), mul(e2, r)), mul(mul(e3, s), r)));
  const __m512d a = mul(mul(_mm512_xor_pd(e3, sign), du), dv);
  const __m512d b =
      sub(sub(sub(dz, mul(e1, du)), mul(e2, dv)), mul(e3, add(mul(s, dv), mul(r, du))));
  // a == 0 (a planar patch, or a ray along a grid axis): the linear case.
  const M8 linear = _mm512_cmp_pd_mask(a, zero, _CMP_EQ_OQ);
  __m512d lin_tau = inf;
  if (linear) {
    const __m512d lin = _mm512_div_pd(_mm512_xor_pd(c, sign), b);
    const M8 lin_ok = cmp(cmp(linear, b, zero, _CMP_LT_OQ), lin, tau_max, _CMP_LE_OQ);
    lin_tau = _mm512_mask_mov_pd(inf, lin_ok, lin);
  }
  // The quadratic.
  const __m512d disc = sub(mul(b, b), mul(mul(_mm512_set1_pd(4.0), a), c));
  const __m512d root = _mm512_sqrt_pd(disc);
  const __m512d signed_root = _mm512_or_pd(_mm512_and_pd(b, sign), _mm512_andnot_pd(sign, root));
  const __m512d q = mul(_mm512_set1_pd(-0.5), add(b, signed_root));
  const __m512d r1 = _mm512_div_pd(q, a);
  const __m512d r2 = _mm512_mask_div_pd(inf, _mm512_cmp_pd_mask(q, zero, _CMP_NEQ_UQ), c, q);
  const M8 swap = _mm512_cmp_pd_mask(r1, r2, _CMP_GT_OQ);
  const __m512d lo = _mm512_mask_mov_pd(r1, swap, r2), hi = _mm512_mask_mov_pd(r2, swap, r1);
  const M8 lo_ok = cmp(cmp(0xFF, lo, zero, _CMP_GE_OQ), lo, tau_max, _CMP_LE_OQ);
  const M8 hi_ok = cmp(cmp(0xFF, hi, zero, _CMP_GE_OQ), hi, tau_max, _CMP_LE_OQ);
  __m512d quad_tau = _mm512_mask_mov_pd(_mm512_mask_mov_pd(inf, hi_ok, hi), lo_ok, lo);
  quad_tau = _mm512_mask_mov_pd(quad_tau, _mm512_cmp_pd_mask(disc, zero, _CMP_LT_OQ), inf);
  const __m512d tau = _mm512_mask_mov_pd(quad_tau, linear, lin_tau);
  // The ray starts on or under the patch.
  return _mm512_mask_mov_pd(tau, _mm512_cmp_pd_mask(c, zero, _CMP_LE_OQ), zero);
}

// Eight rays' walks: each lane holds a ray as march() derives it, where its
// walk is, and the per-level quantities of its current level.
struct Lanes {
  __m512d ou, ov, oz, du, dv, dz, idu, idv, idz, t, t_end, za, tu, tv, size;
  __m256i level, bi, bj, su, sv, cu, cv, fine, job, nxl, nyl, offl;
  M8 live = 0;
  Lanes() {
    ou = ov = oz = du = dv = dz = idu = idv = idz = t = t_end = za = tu = tv = size =
        _mm512_setzero_pd();
    level = bi = bj = su = sv = cu = cv = fine = job = nxl = nyl = offl = _mm256_setzero_si256();
  }
};

// The walk of march<false>, eight lanes a step. Two sets of lanes are
// stepped in turn: one step's work hangs on a long chain of dependent
// latencies (gathers, the patch root), which the other set's step overlaps.
class Walker {
 public:
  Walker(const MarchGrid& g, MarchBatch& b)
      : g_(g),
        ou_(b.ou.data()),
        ov_(b.ov.data()),
        oz_(b.oz.data()),
        du_(b.du.data()),
        dv_(b.dv.data()),
        dz_(b.dz.data()),
        inv_du_(b.inv_du.data()),
        inv_dv_(b.inv_dv.data()),
        inv_dz_(b.inv_dz.data()),
        t0_(b.t0.data()),
        t1_(b.t1.data()),
        level_(b.level.data()),
        out_(b.out.data()),
        n_(b.n),
        top_(_mm256_set1_epi32(g.top)),
        stride_(_mm256_set1_epi32(g.stride)),
        cells_x_(_mm256_set1_epi32(g.lnx[0] - 1)),
        cells_y_(_mm256_set1_epi32(g.lny[0] - 1)),
        fine_cells_(_mm256_set1_epi32(g.fine_cells)),
        lnx_t_(_mm512_loadu_si512(g.lnx)),
        lny_t_(_mm512_loadu_si512(g.lny)),
        loff_t_(_mm512_loadu_si512(g.loff)) {}

  void run() {
    Lanes a, c;
    for (;;) {
      refill(a);
      refill(c);
      if (!(a.live | c.live)) break;
      step(a);
      step(c);
    }
  }

 private:
  // march()'s enter(): the level's block size and the t at which the ray
  // leaves its block along u and v.
  void enter(Lanes& l, M8 m) const {
    const __m256i one = _mm256_set1_epi32(1);
    l.size = sel(l.size, m, toDouble(_mm256_sllv_epi32(one, l.level)));
    l.tu = sel(l.tu, m, mul(sub(mul(toDouble(_mm256_add_epi32(l.bi, l.cu)), l.size), l.ou), l.idu));
    l.tv = sel(l.tv, m, mul(sub(mul(toDouble(_mm256_add_epi32(l.bj, l.cv)), l.size), l.ov), l.idv));
    l.nxl = sel(l.nxl, m, lookup(lnx_t_, l.level));
    l.nyl = sel(l.nyl, m, lookup(lny_t_, l.level));
    l.offl = sel(l.offl, m, lookup(loff_t_, l.level));
  }

  // Free lanes take the next rays of the batch (march()'s set-up).
  void refill(Lanes& l) {
    const M8 free = static_cast<M8>(~l.live);
    if (!free || next_ >= n_) return;
    M8 m = free;
    if (std::popcount(static_cast<unsigned>(m)) > n_ - next_) {
      m = 0;
      for (int i = 0, k = 0; i < 8 && k < n_ - next_; ++i)
        if (free >> i & 1) {
          m = static_cast<M8>(m | 1u << i);
          ++k;
        }
    }
    const __m512d zero = _mm512_setzero_pd();
    const __m256i zero_i = _mm256_setzero_si256(), one = _mm256_set1_epi32(1);
    const std::size_t at = static_cast<std::size_t>(next_);
    l.ou = _mm512_mask_expandloadu_pd(l.ou, m, ou_ + at);
    l.ov = _mm512_mask_expandloadu_pd(l.ov, m, ov_ + at);
    l.oz = _mm512_mask_expandloadu_pd(l.oz, m, oz_ + at);
    l.du = _mm512_mask_expandloadu_pd(l.du, m, du_ + at);
    l.dv = _mm512_mask_expandloadu_pd(l.dv, m, dv_ + at);
    l.dz = _mm512_mask_expandloadu_pd(l.dz, m, dz_ + at);
    l.idu = _mm512_mask_expandloadu_pd(l.idu, m, inv_du_ + at);
    l.idv = _mm512_mask_expandloadu_pd(l.idv, m, inv_dv_ + at);
    l.idz = _mm512_mask_expandloadu_pd(l.idz, m, inv_dz_ + at);
    l.t = _mm512_mask_expandloadu_pd(l.t, m, t0_ + at);
    l.t_end = _mm512_mask_expandloadu_pd(l.t_end, m, t1_ + at);
    l.level = _mm256_mask_expandloadu_epi32(l.level, m, level_ + at);
    l.job = _mm256_mask_expand_epi32(
        l.job, m,
        _mm256_add_epi32(_mm256_set1_epi32(next_), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
    next_ += std::popcount(static_cast<unsigned>(m));
    const M8 pos_u = _mm512_cmp_pd_mask(l.du, zero, _CMP_GE_OQ);
    const M8 pos_v = _mm512_cmp_pd_mask(l.dv, zero, _CMP_GE_OQ);
    l.su = sel(l.su, m, _mm256_mask_blend_epi32(pos_u, _mm256_set1_epi32(-1), one));
    l.sv = sel(l.sv, m, _mm256_mask_blend_epi32(pos_v, _mm256_set1_epi32(-1), one));
    l.cu = sel(l.cu, m, _mm256_maskz_mov_epi32(pos_u, one));
    l.cv = sel(l.cv, m, _mm256_maskz_mov_epi32(pos_v, one));
    // The start cell (truncation is the floor here: below 0 clamps to 0).
    const __m256i ci = _mm256_min_epi32(
        _mm256_max_epi32(_mm512_cvttpd_epi32(add(l.ou, mul(l.t, l.du))), zero_i), cells_x_);
    const __m256i cj = _mm256_min_epi32(
        _mm256_max_epi32(_mm512_cvttpd_epi32(add(l.ov, mul(l.t, l.dv))), zero_i), cells_y_);
    l.bi = sel(l.bi, m, _mm256_srav_epi32(ci, l.level));
    l.bj = sel(l.bj, m, _mm256_srav_epi32(cj, l.level));
    l.za = sel(l.za, m, add(l.oz, mul(l.t, l.dz)));
    l.fine = sel(l.fine, m,
                 _mm256_maskz_mov_epi32(_mm256_cmpeq_epi32_mask(l.level, zero_i), fine_cells_));
    enter(l, m);
    l.live = static_cast<M8>(l.live | m);
  }

  // One step of every live lane: test the current cell or block, then
  // descend into it, end, or move on to the next one.
  void step(Lanes& l) {
    const __m512d inf = _mm512_set1_pd(std::numeric_limits<double>::infinity());
    const __m256i zero_i = _mm256_setzero_si256(), one = _mm256_set1_epi32(1);
    const __m512d te = minOf(minOf(l.tu, l.tv), l.t_end);
    const __m512d zb = add(l.oz, mul(te, l.dz));
    const __m512d zlo = minOf(l.za, zb);
    // Every lane steps, also one whose ray has ended (its state stays inside
    // the grid): masking by `live` would make each step wait for the last
    // one's patch roots.
    const M8 at_cells = _mm256_cmpeq_epi32_mask(l.level, zero_i);
    const M8 at_blocks = static_cast<M8>(~at_cells);
    __m512d result = inf;
    M8 hit = 0, descend = 0;
    if (at_cells) {
      // The cell's bilinear patch, where the ray reaches its highest corner.
      const float* const h = g_.heights;
      const __m256i idx = _mm256_add_epi32(_mm256_mullo_epi32(l.bj, stride_), l.bi);
      const __m256 none = _mm256_setzero_ps();
      const __m256 f00 = _mm256_mmask_i32gather_ps(none, at_cells, idx, h, 4);
      const __m256 f10 = _mm256_mmask_i32gather_ps(none, at_cells, idx, h + 1, 4);
      const __m256 f01 = _mm256_mmask_i32gather_ps(none, at_cells, idx, h + g_.stride, 4);
      const __m256 f11 = _mm256_mmask_i32gather_ps(none, at_cells, idx, h + g_.stride + 1, 4);
      const __m512d top_corner = _mm512_cvtps_pd(maxOf(maxOf(f00, f10), maxOf(f01, f11)));
      const M8 reach = cmp(at_cells, zlo, top_corner, _CMP_LE_OQ);
      if (reach) {
        const __m512d s = sub(add(l.ou, mul(l.t, l.du)), toDouble(l.bi));
        const __m512d r = sub(add(l.ov, mul(l.t, l.dv)), toDouble(l.bj));
        const __m512d tau =
            cellRoot(f00, f10, f01, f11, s, r, l.za, l.du, l.dv, l.dz, sub(te, l.t));
        hit = cmp(reach, tau, inf, _CMP_LT_OQ);
        result = sel(result, hit, add(l.t, tau));
      }
    }
    if (at_blocks) {
      const __m256i k =
          _mm256_add_epi32(_mm256_add_epi32(_mm256_mullo_epi32(l.bj, l.nxl), l.bi), l.offl);
      const __m512d hmax = _mm512_cvtps_pd(
          _mm256_mmask_i32gather_ps(_mm256_setzero_ps(), at_blocks, k, g_.hi_all, 4));
      descend = cmp(at_blocks, zlo, hmax, _CMP_LE_OQ);
      if (descend) {
        // A descending ray is clear of the block until it sinks to its max.
        const M8 above = cmp(descend, l.za, hmax, _CMP_GT_OQ);
        l.t = sel(l.t, above, mul(sub(hmax, l.oz), l.idz));
        l.za = sel(l.za, above, add(l.oz, mul(l.t, l.dz)));
        l.level = _mm256_mask_sub_epi32(l.level, descend, l.level, one);
        const __m512d inv_half =
            _mm512_scalef_pd(_mm512_set1_pd(1.0), toDouble(_mm256_sub_epi32(zero_i, l.level)));
        const __m256i ui = _mm512_cvttpd_epi32(mul(add(l.ou, mul(l.t, l.du)), inv_half));
        const __m256i vj = _mm512_cvttpd_epi32(mul(add(l.ov, mul(l.t, l.dv)), inv_half));
        const __m256i lo_i = _mm256_slli_epi32(l.bi, 1), lo_j = _mm256_slli_epi32(l.bj, 1);
        const __m256i hi_i = _mm256_min_epi32(_mm256_add_epi32(lo_i, one),
                                              _mm256_sub_epi32(lookup(lnx_t_, l.level), one));
        const __m256i hi_j = _mm256_min_epi32(_mm256_add_epi32(lo_j, one),
                                              _mm256_sub_epi32(lookup(lny_t_, l.level), one));
        l.bi = sel(l.bi, descend, _mm256_min_epi32(_mm256_max_epi32(ui, lo_i), hi_i));
        l.bj = sel(l.bj, descend, _mm256_min_epi32(_mm256_max_epi32(vj, lo_j), hi_j));
        enter(l, descend);
      }
    }
    // The others move on to the next block, or end. (A lane that hit moves
    // too: it ends anyway, and its move need not wait for the root.)
    M8 move = static_cast<M8>(~descend);
    const M8 at_end = cmp(move, te, l.t_end, _CMP_GE_OQ);
    M8 done = static_cast<M8>(hit | at_end);
    move = static_cast<M8>(move & ~at_end);
    l.t = sel(l.t, move, te);
    l.za = sel(l.za, move, zb);
    const M8 along_u = cmp(move, l.tu, l.tv, _CMP_LE_OQ);
    const M8 along_v = static_cast<M8>(move & ~along_u);
    const __m256i nbi = _mm256_mask_add_epi32(l.bi, along_u, l.bi, l.su);
    const __m256i nbj = _mm256_mask_add_epi32(l.bj, along_v, l.bj, l.sv);
    const M8 out = static_cast<M8>(_mm256_mask_cmpge_epu32_mask(along_u, nbi, l.nxl) |
                                   _mm256_mask_cmpge_epu32_mask(along_v, nbj, l.nyl));
    done = static_cast<M8>(done | out);
    const M8 stepped = static_cast<M8>(move & ~out);
    // Up a level when the step leaves the parent block (not while the
    // first cells are walked one by one).
    const M8 in_fine = _mm256_mask_cmpgt_epi32_mask(stepped, l.fine, zero_i);
    l.fine = _mm256_mask_sub_epi32(l.fine, in_fine, l.fine, one);
    const __m256i crossed =
        _mm256_or_si256(_mm256_xor_si256(nbi, l.bi), _mm256_xor_si256(nbj, l.bj));
    const M8 up = _mm256_mask_cmpgt_epi32_mask(
        static_cast<M8>(stepped & ~in_fine & _mm256_cmplt_epi32_mask(l.level, top_)), crossed, one);
    l.bi = sel(l.bi, stepped, nbi);
    l.bj = sel(l.bj, stepped, nbj);
    if (up) {
      l.level = _mm256_mask_add_epi32(l.level, up, l.level, one);
      l.bi = _mm256_mask_srai_epi32(l.bi, up, l.bi, 1);
      l.bj = _mm256_mask_srai_epi32(l.bj, up, l.bj, 1);
      enter(l, up);
    }
    const M8 next_u = static_cast<M8>(stepped & ~up & along_u);
    const M8 next_v = static_cast<M8>(stepped & ~up & along_v);
    l.tu = sel(l.tu, next_u,
               mul(sub(mul(toDouble(_mm256_add_epi32(l.bi, l.cu)), l.size), l.ou), l.idu));
    l.tv = sel(l.tv, next_v,
               mul(sub(mul(toDouble(_mm256_add_epi32(l.bj, l.cv)), l.size), l.ov), l.idv));
    done = static_cast<M8>(done & l.live);
    if (done) {
      _mm512_mask_i32scatter_pd(out_, done, l.job, result, 8);
      l.live = static_cast<M8>(l.live & ~done);
    }
  }

  const MarchGrid& g_;
  const double *const ou_,
      *const ov_, *const oz_, *const du_, *const dv_, *const dz_, *const inv_du_,
                                                                      *const inv_dv_,
                                                                          *const inv_dz_,
                                                                              *const t0_,
                                                                                  *const t1_;
  const int* const level_;
  double* const out_;
  const int n_;
  int next_ = 0;
  const __m256i top_, stride_, cells_x_, cells_y_, fine_cells_;
  const __m512i lnx_t_, lny_t_, loff_t_;
};

}  // namespace

void marchVector(const MarchGrid& g, MarchBatch& b) { Walker(g, b).run(); }

#pragma GCC pop_options
#else
void marchVector(const MarchGrid&, MarchBatch&) {
  FTSIM_CHECK(false, "marchVector needs an x86-64 build with AVX-512");
}
#endif

}  // namespace ftsim::world::detail
