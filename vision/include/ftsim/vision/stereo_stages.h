// The stages of the stereo pipeline as free functions, for tests, tools and
// the pipeline itself (ftsim/vision/stereo.h). All are pure integer functions
// of their inputs (triangulation: of doubles, in a fixed order), so every
// SIMD level gives bit-identical results. Thread-safe.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "ftsim/vision/rectify.h"
#include "ftsim/vision/simd_level.h"
#include "ftsim/vision/stereo.h"

namespace ftsim::vision {

// --- 1. Pyramid --------------------------------------------------------------

/// One pyramid level of an 8-bit image: each output pixel is the rounded mean
/// of a 2×2 block, (a + b + c + d + 2) >> 2; the size is floor(size / 2), as
/// `halved()` assumes for the camera model.
cv::Mat pyramidDown(const cv::Mat& image, SimdLevel simd = SimdLevel::kAuto);

// --- 3. Prefilter ------------------------------------------------------------

/// Difference of Gaussians with box approximations, the seed's Laplacian
/// approximation: CV_16S response = round(mean over the inner × inner box −
/// mean over the outer × outer box) [grey levels], borders replicated.
/// `inner` and `outer` are odd, inner < outer ≤ 31 (inner 1 = the pixel).
cv::Mat dogFilter(const cv::Mat& image, int inner, int outer, SimdLevel simd = SimdLevel::kAuto);

/// Horizontal Sobel gradient, the alternative prefilter (StereoBM's): CV_16S
/// response = Σ of [1 2 1]ᵀ × [−1 0 1] over the 3×3 neighbourhood [grey
/// levels], borders replicated.
cv::Mat xGradientFilter(const cv::Mat& image, SimdLevel simd = SimdLevel::kAuto);

/// Columns of readable padding the vectorised correlator needs to the right of
/// every input row (correlatorInput provides them; correlate copies otherwise).
inline constexpr int kCorrelatorPadding = 128;

/// Pre-processing: the correlator's 8-bit input, clamp(response, −cap, cap) +
/// cap (so 0 … 2·cap). The result is a view whose rows are followed by
/// kCorrelatorPadding zero bytes.
cv::Mat correlatorInput(const cv::Mat& response, int cap, SimdLevel simd = SimdLevel::kAuto);

// --- 4. Correlator -----------------------------------------------------------

/// What the correlator searches.
struct DisparitySearch {
  int min_disparity = 0;     ///< [px] ≥ 0
  int num_disparities = 64;  ///< [px] > 0
  int window = 7;            ///< [px] odd side of the SAD window
  /// Largest input pixel value; max_input × window² must stay below 32767 so
  /// that costs fit the 16-bit sliding sums.
  int max_input = 62;
  /// [%] when > 0 the pass also flags ambiguous minima: some disparity at least
  /// 2 px from the winner costs ≤ best + ⌊best · uniqueness / 100⌋.
  int uniqueness = 0;
  int maxDisparity() const { return min_disparity + num_disparities - 1; }
};

/// Where the correlator produces winners: left-image columns [x_begin, x_end)
/// (the window fits and the whole range can be searched), rows [y_begin,
/// y_end), and the right-image columns [right_begin, right_end) that some
/// left pixel of the band can match.
struct CorrelationBand {
  int x_begin = 0, x_end = 0, y_begin = 0, y_end = 0, right_begin = 0, right_end = 0;
  bool empty() const { return x_end <= x_begin || y_end <= y_begin; }
};
CorrelationBand correlationBand(cv::Size size, const DisparitySearch& search);

/// The raw winners of one correlator pass. Cost C(x, y, d) is the SAD of the
/// window centred on left (x, y) against right (x − d, y). Left winners take
/// the lowest cost over the range, right winners the lowest cost over the
/// disparities whose left pixel lies in the band; ties go to the smaller
/// disparity. Pixels outside the band hold kNoWinner.
struct CorrelationWinners {
  static constexpr std::int16_t kNoWinner = -1;
  DisparitySearch search;
  CorrelationBand band;
  cv::Mat left_disparity;   ///< CV_16S integer winner [px]
  cv::Mat left_cost;        ///< CV_16S its cost
  cv::Mat left_cost_below;  ///< CV_16S cost at winner − 1, kNoWinner at the range start
  cv::Mat left_cost_above;  ///< CV_16S cost at winner + 1, kNoWinner at the range end
  cv::Mat right_disparity;  ///< CV_16S right-referenced winner per right pixel [px]
  cv::Mat right_cost;       ///< CV_16S its cost
  cv::Mat ambiguous;        ///< CV_16S 1 where the minimum is ambiguous (uniqueness > 0), else 0
  /// With `with_costs`: every cost, CV_16S of rows × (x_end − x_begin) ×
  /// num_disparities, index (y − y_begin, x − x_begin, d − min_disparity).
  cv::Mat costs;
};

/// Runs the correlator (sliding sums; the level's SIMD kernel or the scalar
/// reference). Inputs are CV_8U of equal size with values ≤ search.max_input.
/// Throws InputError when the band is empty (range or window too large).
CorrelationWinners correlate(const cv::Mat& left, const cv::Mat& right,
                             const DisparitySearch& search, SimdLevel simd = SimdLevel::kAuto,
                             bool with_costs = false);

// --- 5./6. Peak filter, left/right check, subpixel ---------------------------

struct DisparityFilterOptions {
  bool peak_filter = true;
  bool lr_check = true;
  int lr_tolerance = 1;  ///< [px]
  int max_cost = 0;      ///< largest accepted SAD of the winner; 0 = no limit
};

/// Integer quadratic interpolation of the costs below, at and above a minimum:
/// the offset [px × kDisparityScale] of the parabola's vertex, rounded to
/// nearest (halves away from zero). Requires below + above > 2·at.
int subpixelOffset(int below, int at, int above);

/// Peak filter, left/right check, uniqueness and max-cost (in that order) and
/// subpixel on a correlator pass: the fixed-point disparity (CV_16S) and
/// status (CV_8U) of the whole image.
void filterWinners(const CorrelationWinners& winners, const DisparityFilterOptions& options,
                   cv::Mat& disparity, cv::Mat& status);

// --- 5. Blob filter ----------------------------------------------------------

struct BlobFilterStats {
  std::int64_t removed_pixels = 0;
  std::int64_t removed_regions = 0;
};

/// Removes (sets to kInvalidDisparity, status kBlob) every 4-connected region
/// of valid disparities whose neighbours differ by at most `max_step`
/// [px × kDisparityScale] and that has fewer than `min_pixels` pixels.
/// `status` (CV_8U, may be empty) is updated alongside.
BlobFilterStats blobFilter(cv::Mat& disparity, cv::Mat& status, int min_pixels, int max_step);

/// The blob size threshold [px] for an image: the larger of blob-min-pixels
/// and blob-min-percent of its area (rounded up).
int blobMinPixels(cv::Size size, const StereoParams& params);

// --- Geometry ------------------------------------------------------------------

/// For a rectified pair (common A, H, V): disparity × depth = this factor
/// [px·m], i.e. focal length [px] × baseline [m]. Depth is along A.
double disparityDepthFactor(const StereoModels& rectified);

struct DisparityRange {
  int min_disparity = 0;
  int num_disparities = 0;
};

/// The integer disparities [px] that cover depths [near, far] [m] for a
/// rectified pair: from floor(f·b / far) (at least 0) to ceil(f·b / near).
DisparityRange disparityRangeForDepth(const StereoModels& rectified, double near, double far);

// --- 7. Triangulation ----------------------------------------------------------

struct Triangulation {
  cv::Mat xyz;    ///< CV_32FC3 [m], NaN where invalid
  cv::Mat range;  ///< CV_32F [m] distance from the left camera centre, NaN where invalid
  cv::Mat mask;   ///< CV_8U 255 where a point exists
  std::vector<cv::Point3f> points;  ///< row-major order of `mask`
};

/// XYZ of every valid fixed-point disparity (> 0) through the rectified pair,
/// in the models' frame (the rover frame).
Triangulation triangulate(const cv::Mat& disparity, const StereoModels& rectified);

}  // namespace ftsim::vision
