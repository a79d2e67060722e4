// The JPL stereo pipeline (seed §2 steps 1–7) as one object:
//
//   left, right 8-bit grey  ─ 1 pyramid (2×2 box, models halved per level)
//                           ─ 2 rectification (cached remap tables; skipped
//                               for already-rectified pairs and for pairs
//                               without models, e.g. Middlebury)
//                           ─ 3 DoG prefilter ─ pre-processing (clamp to ±cap)
//                           ─ 4 SAD correlator (sliding sums, SIMD), winners
//                               for the left and the right image in one pass
//                           ─ 5 peak filter, left/right check; 6 subpixel
//                           ─ 5 blob filter
//                           ─ 7 triangulation to rover-frame XYZ (with models)
//
// Everything but `StereoResult::host` is a deterministic function of the
// inputs and parameters: bit-identical run to run, for any SIMD level and any
// number of threads (the master digests and votes on it). The pipeline knows
// nothing of processes, sockets, faults or files.
//
// Stage boundaries (ftsim/base/stage_probe.h): run() shows these live
// buffers to its probes, in this order, and continues with whatever the
// probes leave in them. Names are stable (the stereo_stage constants).
//
//   stage           buffer          element  what
//   rectify         left, right     u8       the output-level images the
//                                            prefilter reads (rectified with
//                                            models; the pyramid output without)
//   prefilter       left, right     s16      DoG (or x-gradient) response
//   preprocess      left, right     u8       correlator input, 0 … 2·prefilter-cap;
//                                            rows padded (stride > row_bytes)
//   correlate-row   costs           s16      one band row (index = y): num-disparities
//                                            rows of band-width SAD costs, row d − min
//                   left-disparity  s16      that row's integer left winners [px]
//   filter          disparity       s16      whole image after peak, left/right,
//                                            uniqueness, max-cost and subpixel
//                                            [px × kDisparityScale]
//                   status          u8       DisparityStatus per pixel
//   blob-filter     disparity,      s16, u8  after the blob filter (fires also when
//                   status                   the filter is off)
//   triangulate     points          f32      x, y, z per point [m] (with models only)
//
// correlate-row fires once per band row in increasing y; with probes the
// correlator runs in one stripe so that order holds (results are the same
// for any number of stripes).
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "ftsim/base/stage_probe.h"
#include "ftsim/vision/rectify.h"
#include "ftsim/vision/stereo_params.h"

namespace ftsim::vision {

/// Stage and buffer names of the pipeline's boundaries (table above).
namespace stereo_stage {
inline constexpr std::string_view kRectify = "rectify";
inline constexpr std::string_view kPrefilter = "prefilter";
inline constexpr std::string_view kPreprocess = "preprocess";
inline constexpr std::string_view kCorrelateRow = "correlate-row";
inline constexpr std::string_view kFilter = "filter";
inline constexpr std::string_view kBlobFilter = "blob-filter";
inline constexpr std::string_view kTriangulate = "triangulate";

inline constexpr std::string_view kLeft = "left";
inline constexpr std::string_view kRight = "right";
inline constexpr std::string_view kCosts = "costs";
inline constexpr std::string_view kLeftDisparity = "left-disparity";
inline constexpr std::string_view kDisparity = "disparity";
inline constexpr std::string_view kStatus = "status";
inline constexpr std::string_view kPoints = "points";
}  // namespace stereo_stage

/// Fixed-point disparity (CV_16S): value = disparity [px] × kDisparityScale.
inline constexpr int kDisparityFracBits = 4;
inline constexpr int kDisparityScale = 1 << kDisparityFracBits;
/// The value of a pixel without a disparity. Never a real disparity: those
/// are ≥ 0 (min-disparity ≥ 0) and ≤ 2047 px.
inline constexpr std::int16_t kInvalidDisparity = std::numeric_limits<std::int16_t>::min();
/// Largest disparity [px] the fixed-point format holds.
inline constexpr int kMaxDisparity = 2047;

/// Disparity [px] of a fixed-point value (NaN for kInvalidDisparity).
inline float disparityPixels(std::int16_t fixed) {
  return fixed == kInvalidDisparity ? std::numeric_limits<float>::quiet_NaN()
                                    : static_cast<float>(fixed) / kDisparityScale;
}

/// Why a pixel has or lacks a disparity (`StereoResult::status`, CV_8U).
enum class DisparityStatus : std::uint8_t {
  kValid = 0,
  kOutsideBand =
      1,  ///< image border, window margin or the left band where the range cannot be searched
  kRangeEnd = 2,   ///< peak filter: the minimum is at an end of the search range
  kLeftRight = 3,  ///< left/right check: |dL − dR(x − dL)| > tolerance
  kFlat = 4,       ///< peak filter: a neighbouring disparity scores the same
  kBlob = 5,       ///< blob filter: part of a too-small region of similar disparity
  kAmbiguous = 6,  ///< uniqueness: a disparity ≥ 2 px away scores almost as well
  kHighCost = 7,   ///< max-cost: the best SAD is too high for a match
};
inline constexpr int kDisparityStatusCount = 8;
std::string_view toString(DisparityStatus s);

/// How many pixels ended in each DisparityStatus (deterministic).
struct StereoFilterCounts {
  std::int64_t valid = 0;
  std::int64_t outside_band = 0;
  std::int64_t range_end = 0;
  std::int64_t left_right = 0;
  std::int64_t flat = 0;
  std::int64_t blob = 0;
  std::int64_t ambiguous = 0;
  std::int64_t high_cost = 0;
  std::int64_t blob_regions = 0;  ///< regions the blob filter removed
  bool operator==(const StereoFilterCounts&) const = default;
};

/// Deterministic counts of the work the reference algorithm does, one counter
/// per stage. The timing model turns them into modelled seconds,
/// t = Σ cost[processor][stage] × count, with one stage per timing row of the
/// seed's Tables 2 and 3 (quoted in `forEach`). Counts follow from image
/// sizes and parameters only (never from the SIMD level, threads or stripes),
/// except triangulated points, which follow from the (deterministic)
/// disparities.
struct StereoWorkCounts {
  std::int64_t box_filtered_pixels = 0;  ///< pixels written by all 2×2 box reductions, both images
  std::int64_t prefiltered_pixels = 0;   ///< pixels through the DoG (or x-gradient), both images
  std::int64_t rectified_pixels = 0;     ///< pixels resampled by rectification, both images
  std::int64_t preprocessed_pixels = 0;  ///< pixels clamped into correlator input, both images
  std::int64_t correlations =
      0;  ///< pixel × disparity SAD window scores (left band pixels × ndisp)
  std::int64_t blob_filtered_pixels = 0;  ///< output pixels scanned by the blob filter
  std::int64_t triangulated_points = 0;   ///< disparities turned into XYZ points

  /// Calls f(key, count, table_row) for every counter, in pipeline order.
  template <class F>
  void forEach(F&& f) const {
    f("box-filtered-pixels", box_filtered_pixels, "Pyramid level box filter");
    f("prefiltered-pixels", prefiltered_pixels, "DoG and pyrlevel downsample");
    f("rectified-pixels", rectified_pixels, "Rectification");
    f("preprocessed-pixels", preprocessed_pixels, "Pre-processing");
    f("correlations", correlations, "Correl, minim, subpix, lrlos");
    f("blob-filtered-pixels", blob_filtered_pixels, "Blob filtering");
    f("triangulated-points", triangulated_points, "Generating float range XYZ map");
  }
  bool operator==(const StereoWorkCounts&) const = default;
};

/// Host wall-clock time per stage [s]: how long the simulator took. Never
/// part of a modelled or voted result.
struct StereoHostTimes {
  double pyramid = 0, rectify = 0, prefilter = 0, preprocess = 0, correlate = 0, blob = 0,
         triangulate = 0;
  double total = 0;  ///< the whole run(), including validation and set-up

  /// Calls f(key, seconds) for every stage, in pipeline order (total last).
  template <class F>
  void forEach(F&& f) const {
    f("pyramid", pyramid);
    f("rectify", rectify);
    f("prefilter", prefilter);
    f("preprocess", preprocess);
    f("correlate", correlate);
    f("blob", blob);
    f("triangulate", triangulate);
    f("total", total);
  }
};

struct StereoResult {
  /// CV_16S fixed-point left-image disparity at the output level
  /// [px × kDisparityScale]; kInvalidDisparity where there is none.
  cv::Mat disparity;
  cv::Mat status;           ///< CV_8U DisparityStatus per pixel
  int min_disparity = 0;    ///< [px] searched range at the output level …
  int num_disparities = 0;  ///< … [min, min + num − 1]
  int level = 0;            ///< pyramid level of the output
  cv::Size size;            ///< output image size [px]
  /// The left image the disparity refers to: 8-bit, at the output level,
  /// rectified when models were given.
  cv::Mat left;
  /// The rectified models at the output level (present when models were given).
  std::optional<StereoModels> rectified;
  /// CV_32FC3 rover-frame XYZ per pixel [m], NaN where invalid (with models).
  cv::Mat xyz;
  cv::Mat
      range;  ///< CV_32F distance from the left camera centre [m], NaN where invalid (with models)
  /// Valid points in row-major pixel order [m], rover frame (with models).
  std::vector<cv::Point3f> points;
  /// CV_8U 255 where a point exists (with models) or, without models, where a
  /// disparity exists.
  cv::Mat mask;
  StereoFilterCounts filters;
  StereoWorkCounts work;
  StereoHostTimes host;  ///< not deterministic
};

/// The pipeline. Build once per parameter set; run() on many pairs. The
/// rectification tables are cached per (model pair, level) and reused. run()
/// may be called from several threads at once (the cache is locked).
class StereoPipeline {
 public:
  /// Throws ftsim::ConfigError naming the key when `params` is invalid.
  static std::unique_ptr<StereoPipeline> create(const StereoParams& params = {});
  virtual ~StereoPipeline() = default;

  virtual const StereoParams& params() const = 0;

  /// Runs the pipeline on an 8-bit grey pair of equal size. `models` are the
  /// raw (unrectified) left/right camera models in the rover frame at the
  /// input resolution; without them the pair must already be rectified and no
  /// points are made. Throws ftsim::InputError for bad input (empty images,
  /// size or type mismatch, a disparity range or window the image cannot hold,
  /// models of another image size, a depth range without models, …).
  /// `probes` see the stage boundaries (table above); with none the run is
  /// exactly the run without this argument.
  virtual StereoResult run(const cv::Mat& left, const cv::Mat& right,
                           const std::optional<StereoModels>& models = std::nullopt,
                           const StageProbes& probes = StageProbes::none()) = 0;

  /// Calls `f(name, bytes)` for every buffer the pipeline keeps from one
  /// run() to the next and reads again — its parameters ("params", padding
  /// included) and each cached rectification map ("rectify/<n>/left-x",
  /// "…/left-y", "…/right-x", "…/right-y", n = 0 the most recent) — while
  /// holding the cache lock. The bytes are live (later runs use them) and
  /// valid only during the call.
  virtual void forEachKeptBuffer(
      const std::function<void(std::string_view name, std::span<std::byte> bytes)>& f) = 0;
};

}  // namespace ftsim::vision
