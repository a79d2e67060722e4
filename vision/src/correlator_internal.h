// Internal interface between the correlator kernels (scalar reference and the
// SIMD levels) and their users (the public correlate(), the pipeline). A
// kernel processes a range of band rows and hands each finished row's winners
// to a RowSink, so the pipeline can filter a row while it is still in cache.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <opencv2/core.hpp>

#include "ftsim/base/check.h"
#include "ftsim/vision/stereo_stages.h"

namespace ftsim::vision::detail {

/// One finished row. Left arrays are indexed by k = x − band.x_begin,
/// k ∈ [0, nc); right arrays by q = xr − band.right_begin, q ∈ [0, nc + D − 1);
/// the cost of (k, d) is costs[(d − min_disparity) · cost_stride + k].
struct RowWinners {
  int y = 0;
  const std::int16_t* left_d = nullptr;
  const std::int16_t* left_cost = nullptr;
  const std::int16_t* costs = nullptr;
  std::ptrdiff_t cost_stride = 0;
  const std::int16_t* right_d = nullptr;
  const std::int16_t* right_cost = nullptr;
  /// Non-zero where the left minimum is ambiguous; nullptr when uniqueness is off.
  const std::int16_t* ambiguous = nullptr;
};

class RowSink {
 public:
  virtual ~RowSink() = default;
  virtual void row(const RowWinners& w) = 0;
};

/// 64-byte aligned int16 buffer.
class AlignedI16 {
 public:
  AlignedI16() = default;
  explicit AlignedI16(std::size_t n)
      : p_(static_cast<std::int16_t*>(std::aligned_alloc(64, roundUp(n * sizeof(std::int16_t))))) {
    FTSIM_CHECK(p_ != nullptr, "out of memory");
  }
  std::int16_t* get() const { return p_.get(); }

 private:
  static std::size_t roundUp(std::size_t bytes) { return (bytes + 63) / 64 * 64 + 64; }
  struct Free {
    void operator()(std::int16_t* p) const { std::free(p); }
  };
  std::unique_ptr<std::int16_t, Free> p_;
};

/// Everything a kernel needs for one call: geometry and scratch buffers.
/// Buffers are sized for any lane count up to kMaxLanes.
struct KernelArgs {
  static constexpr int kMaxLanes = 32;
  const std::uint8_t* left = nullptr;  ///< row 0, column 0
  const std::uint8_t* right = nullptr;
  std::ptrdiff_t left_step = 0, right_step = 0;  ///< bytes per row
  int r = 3;                                     ///< half window
  int dmin = 0, dmax = 0;
  int nc = 0;                 ///< band columns
  int uniqueness = 0;         ///< [%] 0 = no ambiguity flags
  std::int16_t* v = nullptr;  ///< vertical sums, D rows of v_stride
  std::ptrdiff_t v_stride = 0;
  /// Costs of the current row: D rows of c_stride, column k of disparity d at
  /// c[(d − dmin)·c_stride + k].
  std::int16_t* c = nullptr;
  std::ptrdiff_t c_stride = 0;
  std::int16_t* lbest = nullptr;  ///< [c_stride]
  std::int16_t* ld = nullptr;
  std::int16_t* rbest = nullptr;  ///< [c_stride + D + 2·kMaxLanes]
  std::int16_t* rd = nullptr;
  std::int16_t* threshold = nullptr;  ///< [c_stride] uniqueness threshold per column
  std::int16_t* ambiguous = nullptr;  ///< [c_stride]
};

/// The uniqueness threshold of a winner cost: best + ⌊best · u / 100⌋ + 1
/// (costs below it are "at most u % worse"), saturated to int16.
inline std::int16_t uniquenessThreshold(int best, int u) {
  const int t = best + best * u / 100 + 1;
  return static_cast<std::int16_t>(t > 0x7FFF ? 0x7FFF : t);
}

/// Owns the scratch buffers of KernelArgs for one band geometry.
class KernelWorkspace {
 public:
  KernelWorkspace(const DisparitySearch& search, const CorrelationBand& band);
  /// Arguments for images `left`, `right` (CV_8U, with kCorrelatorPadding
  /// readable bytes after each row for the SIMD levels).
  KernelArgs args(const cv::Mat& left, const cv::Mat& right) const;

 private:
  DisparitySearch search_;
  int nc_ = 0;
  std::ptrdiff_t v_stride_ = 0, c_stride_ = 0;
  AlignedI16 v_, c_, lbest_, ld_, rbest_, rd_, threshold_, ambiguous_;
};

/// Runs band rows [y0, y1) with the kernel of `level` (not kAuto).
void correlateRows(const KernelArgs& args, SimdLevel level, int y0, int y1, RowSink& sink);

/// The scalar reference and the SIMD kernels (correlator_simd.cpp).
void correlateRowsScalar(const KernelArgs& args, int y0, int y1, RowSink& sink);
void correlateRowsSse2(const KernelArgs& args, int y0, int y1, RowSink& sink);
void correlateRowsAvx2(const KernelArgs& args, int y0, int y1, RowSink& sink);
void correlateRowsAvx512(const KernelArgs& args, int y0, int y1, RowSink& sink);

/// Whether each row of `m` is followed by at least `pad` readable bytes of
/// the same allocation.
bool hasRightPadding(const cv::Mat& m, int pad);

/// Status counts, indexed by DisparityStatus.
using StatusCounts = std::array<std::int64_t, kDisparityStatusCount>;

/// Peak filter, left/right check, uniqueness, max-cost and subpixel for one
/// row, writing the band columns of `disparity` / `status` rows (pointers at
/// column 0) and adding their statuses to `counts`. `level` picks the
/// vectorised version (AVX2, AVX-512) or the scalar reference; both give
/// identical results.
struct RowFilter {
  int dmin = 0, dmax = 0, nc = 0, x_begin = 0;
  DisparityFilterOptions options;
  SimdLevel level = SimdLevel::kScalar;
  /// Bytes of scratch apply() needs.
  std::size_t scratchBytes() const { return 4 * static_cast<std::size_t>(nc + 64); }
  void apply(const RowWinners& w, std::int16_t* disparity, std::uint8_t* status,
             StatusCounts& counts, unsigned char* scratch) const;
  void applyScalar(const RowWinners& w, std::int16_t* disparity, std::uint8_t* status,
                   StatusCounts& counts) const;
};

void filterRowAvx2(const RowWinners& w, const RowFilter& f, std::int16_t* disparity,
                   std::uint8_t* status, StatusCounts& counts, unsigned char* scratch);
void filterRowAvx512(const RowWinners& w, const RowFilter& f, std::int16_t* disparity,
                     std::uint8_t* status, StatusCounts& counts, unsigned char* scratch);

}  // namespace ftsim::vision::detail
