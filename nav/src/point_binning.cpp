// Stage 2 of a GESTALT step: range points from the rover frame into the
// map frame and into their cells.
//
// The map-frame point is computed in single precision, as the seed's "float
// range XYZ map" (rounding of about 1 µm on a 9 m grid, 30 µm on a 400 m
// one: far below stereo's errors); the offsets from the cell centre are
// then widened to double for the moment sums.
//
// Two kernels: the plain scalar reference and an SSE2 one (the x86-64
// baseline, so no run-time dispatch is needed), four points per step. They
// agree bit for bit: the same float operations in the same order and the
// same truncations, and this file is built with -ffp-contract=off so that no
// compiler (or -march) fuses the reference's multiply-adds; tests/nav checks
// it on random and hostile inputs. The vector kernel is several times faster: the scalar loop's
// conversions and classification branches dominated a whole step.
#include <algorithm>
#include <cmath>

#include "ftsim/base/check.h"
#include "internal.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace ftsim::nav::detail {

MapFrame::MapFrame(const MapState& m, const vision::Pose& estimate)
    : tx_(static_cast<float>(estimate.x - (m.x0 + static_cast<double>(m.origin_ix) * m.xstep))),
      ty_(static_cast<float>(estimate.y - (m.y0 + static_cast<double>(m.origin_iy) * m.ystep))),
      rover_z_(estimate.z),
      w_(m.xelts),
      h_(m.yelts),
      xstep_(static_cast<float>(m.xstep)),
      ystep_(static_cast<float>(m.ystep)),
      inv_x_(static_cast<float>(1.0 / m.xstep)),
      inv_y_(static_cast<float>(1.0 / m.ystep)) {
  // Cell indices are formed exactly in float arithmetic.
  FTSIM_CHECK(static_cast<std::int64_t>(w_) * h_ <= (std::int64_t{1} << 24),
              "a grid of at most 2^24 cells");
  const vision::Mat3 r = estimate.rotation();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r_[3 * i + j] = static_cast<float>(r(i, j));
}

void MapFrame::binOne(const Eigen::Vector3f& p, std::size_t k, PointBins& out) const {
  const float px = p.x(), py = p.y(), pz = p.z();
  const float mx = r_[0] * px + r_[1] * py + r_[2] * pz + tx_;
  const float my = r_[3] * px + r_[4] * py + r_[5] * pz + ty_;
  const float mz = r_[6] * px + r_[7] * py + r_[8] * pz;
  // Off the map or not finite: NaN fails every comparison, and a non-finite
  // input coordinate makes x or y non-finite (the rotation mixes every
  // coordinate into both).
  const float fx = mx * inv_x_, fy = my * inv_y_;
  const bool on = fx >= 0 && fy >= 0 && fx < static_cast<float>(w_) &&
                  fy < static_cast<float>(h_) && mz - mz == 0;
  const int ix = on ? static_cast<int>(fx) : 0;  // fx < w: at most w - 1
  const int iy = on ? static_cast<int>(fy) : 0;
  out.cell[k] = on ? iy * w_ + ix : kOffGrid;
  out.x[k] = mx - (static_cast<float>(ix) + 0.5f) * xstep_;
  out.y[k] = my - (static_cast<float>(iy) + 0.5f) * ystep_;
  out.z[k] = static_cast<double>(mz) + rover_z_;
}

void MapFrame::binScalar(std::span<const Eigen::Vector3f> points, PointBins& out) const {
  FTSIM_CHECK(points.size() <= kPointChunk, "points are binned one chunk at a time");
  for (std::size_t k = 0; k < points.size(); ++k) binOne(points[k], k, out);
  out.size = points.size();
}

#if defined(__SSE2__)

bool MapFrame::hasVectorKernel() { return true; }

namespace {

// Stores four floats as four doubles.
inline void storeWide(double* dst, __m128 v) {
  _mm_storeu_pd(dst, _mm_cvtps_pd(v));
  _mm_storeu_pd(dst + 2, _mm_cvtps_pd(_mm_movehl_ps(v, v)));
}

}  // namespace

void MapFrame::binVector(std::span<const Eigen::Vector3f> points, PointBins& out) const {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points are packed x, y, z");
  FTSIM_CHECK(points.size() <= kPointChunk, "points are binned one chunk at a time");
  const std::size_t n = points.size();
  const __m128 r00 = _mm_set1_ps(r_[0]), r01 = _mm_set1_ps(r_[1]), r02 = _mm_set1_ps(r_[2]);
  const __m128 r10 = _mm_set1_ps(r_[3]), r11 = _mm_set1_ps(r_[4]), r12 = _mm_set1_ps(r_[5]);
  const __m128 r20 = _mm_set1_ps(r_[6]), r21 = _mm_set1_ps(r_[7]), r22 = _mm_set1_ps(r_[8]);
  const __m128 tx = _mm_set1_ps(tx_), ty = _mm_set1_ps(ty_);
  const __m128 inv_x = _mm_set1_ps(inv_x_), inv_y = _mm_set1_ps(inv_y_);
  const __m128 wf = _mm_set1_ps(static_cast<float>(w_)), hf = _mm_set1_ps(static_cast<float>(h_));
  const __m128 xs = _mm_set1_ps(xstep_), ys = _mm_set1_ps(ystep_);
  const __m128 zero = _mm_setzero_ps(), half = _mm_set1_ps(0.5f);
  const __m128d rz = _mm_set1_pd(rover_z_);
  const __m128i off = _mm_set1_epi32(kOffGrid);
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const float* q = points[k].data();
    const __m128 a = _mm_loadu_ps(q);                                 // x0 y0 z0 x1
    const __m128 b = _mm_loadu_ps(q + 4);                             // y1 z1 x2 y2
    const __m128 c = _mm_loadu_ps(q + 8);                             // z2 x3 y3 z3
    const __m128 t1 = _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 1, 3, 2));  // x2 y2 x3 y3
    const __m128 t2 = _mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 0, 2, 1));  // y0 z0 y1 z1
    const __m128 px = _mm_shuffle_ps(a, t1, _MM_SHUFFLE(2, 0, 3, 0));
    const __m128 py = _mm_shuffle_ps(t2, t1, _MM_SHUFFLE(3, 1, 2, 0));
    const __m128 pz = _mm_shuffle_ps(t2, c, _MM_SHUFFLE(3, 0, 3, 1));
    // ((r0·px + r1·py) + r2·pz), as the scalar expression associates.
    auto row = [&](__m128 c0, __m128 c1, __m128 c2) {
      return _mm_add_ps(_mm_add_ps(_mm_mul_ps(c0, px), _mm_mul_ps(c1, py)), _mm_mul_ps(c2, pz));
    };
    const __m128 mx = _mm_add_ps(row(r00, r01, r02), tx);
    const __m128 my = _mm_add_ps(row(r10, r11, r12), ty);
    const __m128 mz = row(r20, r21, r22);
    const __m128 fx = _mm_mul_ps(mx, inv_x), fy = _mm_mul_ps(my, inv_y);
    // Ordered comparisons (false on NaN); z − z is 0 only for finite z.
    const __m128 on =
        _mm_and_ps(_mm_and_ps(_mm_and_ps(_mm_cmpge_ps(fx, zero), _mm_cmpge_ps(fy, zero)),
                              _mm_and_ps(_mm_cmplt_ps(fx, wf), _mm_cmplt_ps(fy, hf))),
                   _mm_cmpeq_ps(_mm_sub_ps(mz, mz), zero));
    const __m128 ix = _mm_cvtepi32_ps(_mm_cvttps_epi32(_mm_and_ps(on, fx)));
    const __m128 iy = _mm_cvtepi32_ps(_mm_cvttps_epi32(_mm_and_ps(on, fy)));
    // iy·w + ix is an exact integer in float (at most 2^24 cells).
    const __m128i cell = _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(iy, wf), ix));
    const __m128i on_i = _mm_castps_si128(on);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out.cell + k),
                     _mm_or_si128(_mm_and_si128(on_i, cell), _mm_andnot_si128(on_i, off)));
    storeWide(out.x + k, _mm_sub_ps(mx, _mm_mul_ps(_mm_add_ps(ix, half), xs)));
    storeWide(out.y + k, _mm_sub_ps(my, _mm_mul_ps(_mm_add_ps(iy, half), ys)));
    _mm_storeu_pd(out.z + k, _mm_add_pd(_mm_cvtps_pd(mz), rz));
    _mm_storeu_pd(out.z + k + 2, _mm_add_pd(_mm_cvtps_pd(_mm_movehl_ps(mz, mz)), rz));
  }
  for (; k < n; ++k) binOne(points[k], k, out);  // the last one to three points
  out.size = n;
}

#else

bool MapFrame::hasVectorKernel() { return false; }

void MapFrame::binVector(std::span<const Eigen::Vector3f> points, PointBins& out) const {
  binScalar(points, out);
}

#endif

void MapFrame::bin(std::span<const Eigen::Vector3f> points, PointBins& out) const {
  binVector(points, out);  // the reference itself where this build has no vector kernel
}

}  // namespace ftsim::nav::detail
