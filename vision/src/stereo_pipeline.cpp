// StereoPipeline: the stages of stereo_stages.h chained as in the seed, with
// the rectification tables cached per model pair, the correlator run in row
// stripes (cv::parallel_for_) and each row filtered while it is in cache.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "correlator_internal.h"
#include "ftsim/base/check.h"
#include "ftsim/base/errors.h"
#include "ftsim/vision/stereo.h"
#include "ftsim/vision/stereo_stages.h"

namespace ftsim::vision {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string sizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

/// Both models are already a rectified pair: CAHV with common A, H, V and a
/// baseline perpendicular to A.
bool alreadyRectified(const StereoModels& m) {
  if (m.left.type != CameraModelType::kCahv || m.right.type != CameraModelType::kCahv) return false;
  if (!(m.left.a == m.right.a && m.left.h == m.right.h && m.left.v == m.right.v)) return false;
  const Vec3 b = m.right.c - m.left.c;
  return std::abs(b.dot(m.left.a)) <= 1e-9 * b.norm();
}

/// The rectification of one raw model pair at one level.
struct Rectification {
  StereoModels raw;
  double cahvore_range = 0;
  StereoModels rectified;
  bool identity = false;  ///< the pair was already rectified: no resampling
  RemapTable left, right;
};

// A cv::Mat (single- or multi-channel, possibly with padded rows) as a
// stage buffer.
StageBuffer matBuffer(std::string_view stage, std::string_view buffer, const cv::Mat& m) {
  StageBuffer b;
  b.stage = stage;
  b.buffer = buffer;
  switch (m.depth()) {
    case CV_8U:
      b.element = StageElement::kU8;
      break;
    case CV_16S:
      b.element = StageElement::kS16;
      break;
    case CV_32S:
      b.element = StageElement::kS32;
      break;
    case CV_32F:
      b.element = StageElement::kF32;
      break;
    default:
      b.element = StageElement::kRecord;
  }
  b.element_size = m.elemSize1();
  b.rows = static_cast<std::size_t>(m.rows);
  b.row_bytes = static_cast<std::size_t>(m.cols) * m.elemSize();
  b.stride = m.step[0];
  const std::size_t span = m.rows > 0 ? (b.rows - 1) * b.stride + b.row_bytes : 0;
  b.bytes = {reinterpret_cast<std::byte*>(m.data), span};
  return b;
}

// Shows the left and right image of one boundary.
void probePair(const StageProbes& probes, std::string_view stage, const cv::Mat& left,
               const cv::Mat& right) {
  if (probes.empty()) return;
  probes(matBuffer(stage, stereo_stage::kLeft, left));
  probes(matBuffer(stage, stereo_stage::kRight, right));
}

// A row of `n` int16 values, `rows` rows `stride` values apart, that the
// kernel handed on as const but owns in its (mutable) workspace.
StageBuffer rowBuffer(std::string_view buffer, const std::int16_t* p, std::size_t rows,
                      std::size_t n, std::size_t stride, int y) {
  StageBuffer b;
  b.stage = stereo_stage::kCorrelateRow;
  b.buffer = buffer;
  b.element = StageElement::kS16;
  b.element_size = sizeof(std::int16_t);
  b.rows = rows;
  b.row_bytes = n * sizeof(std::int16_t);
  b.stride = stride * sizeof(std::int16_t);
  b.bytes = {reinterpret_cast<std::byte*>(const_cast<std::int16_t*>(p)),
             (rows - 1) * b.stride + b.row_bytes};
  b.index = y;
  return b;
}

// One output row: peak filter, L/R check and subpixel straight into the
// result images.
using detail::StatusCounts;

class FilterSink : public detail::RowSink {
 public:
  FilterSink(const detail::RowFilter& f, cv::Mat& disparity, cv::Mat& status,
             const StageProbes& probes, int num_disparities)
      : f_(f),
        disparity_(disparity),
        status_(status),
        scratch_(f.scratchBytes()),
        probes_(probes),
        num_disparities_(num_disparities) {}
  void row(const detail::RowWinners& w) override {
    if (!probes_.empty()) {
      const auto nc = static_cast<std::size_t>(f_.nc);
      probes_(rowBuffer(stereo_stage::kCosts, w.costs, static_cast<std::size_t>(num_disparities_),
                        nc, static_cast<std::size_t>(w.cost_stride), w.y));
      probes_(rowBuffer(stereo_stage::kLeftDisparity, w.left_d, 1, nc, nc, w.y));
    }
    f_.apply(w, disparity_.ptr<std::int16_t>(w.y), status_.ptr<std::uint8_t>(w.y), counts_,
             scratch_.data());
  }
  const StatusCounts& counts() const { return counts_; }

 private:
  const detail::RowFilter& f_;
  cv::Mat& disparity_;
  cv::Mat& status_;
  std::vector<unsigned char> scratch_;
  StatusCounts counts_{};
  const StageProbes& probes_;
  int num_disparities_;
};

class StereoPipelineImpl final : public StereoPipeline {
 public:
  explicit StereoPipelineImpl(const StereoParams& p) : params_(p) {}
  const StereoParams& params() const override { return params_; }
  StereoResult run(const cv::Mat& left, const cv::Mat& right,
                   const std::optional<StereoModels>& models, const StageProbes& probes) override;
  void forEachKeptBuffer(
      const std::function<void(std::string_view, std::span<std::byte>)>& f) override;

 private:
  std::shared_ptr<const Rectification> rectification(const StereoModels& raw);

  StereoParams params_;
  std::mutex cache_mutex_;
  // Kept in the slots they were made in, so that the kept buffers' order
  // (forEachKeptBuffer) does not depend on which pair was rectified last;
  // the least recently used slot is refilled when all are taken.
  struct CacheEntry {
    std::shared_ptr<const Rectification> r;
    std::uint64_t last_used = 0;
  };
  std::vector<CacheEntry> cache_;
  std::uint64_t uses_ = 0;
  static constexpr std::size_t kCacheEntries = 4;
};

void StereoPipelineImpl::forEachKeptBuffer(
    const std::function<void(std::string_view, std::span<std::byte>)>& f) {
  std::lock_guard<std::mutex> lock(cache_mutex_);
  f("params", std::as_writable_bytes(std::span(&params_, 1)));
  auto mat = [&](const std::string& name, const cv::Mat& m) {
    if (m.empty()) return;
    FTSIM_CHECK(m.isContinuous(), "remap tables are continuous");
    f(name, {reinterpret_cast<std::byte*>(m.data), m.total() * m.elemSize()});
  };
  for (std::size_t n = 0; n < cache_.size(); ++n) {
    const std::string at = "rectify/" + std::to_string(n) + "/";
    mat(at + "left-x", cache_[n].r->left.map_x);
    mat(at + "left-y", cache_[n].r->left.map_y);
    mat(at + "right-x", cache_[n].r->right.map_x);
    mat(at + "right-y", cache_[n].r->right.map_y);
  }
}

std::shared_ptr<const Rectification> StereoPipelineImpl::rectification(const StereoModels& raw) {
  std::lock_guard<std::mutex> lock(cache_mutex_);
  for (CacheEntry& e : cache_) {
    if (e.r->raw.left == raw.left && e.r->raw.right == raw.right &&
        e.r->cahvore_range == params_.cahvore_range) {
      e.last_used = ++uses_;
      return e.r;
    }
  }
  auto r = std::make_shared<Rectification>();
  r->raw = raw;
  r->cahvore_range = params_.cahvore_range;
  if (alreadyRectified(raw)) {
    r->rectified = raw;
    r->identity = true;
  } else {
    r->rectified = rectifiedModels(raw);
    r->left = rectificationMap(raw.left, r->rectified.left, params_.cahvore_range);
    r->right = rectificationMap(raw.right, r->rectified.right, params_.cahvore_range);
  }
  if (cache_.size() < kCacheEntries) {
    cache_.push_back({r, ++uses_});
  } else {
    auto oldest = std::min_element(
        cache_.begin(), cache_.end(),
        [](const CacheEntry& a, const CacheEntry& b) { return a.last_used < b.last_used; });
    *oldest = {r, ++uses_};
  }
  return r;
}

void checkInputs(const cv::Mat& left, const cv::Mat& right,
                 const std::optional<StereoModels>& models) {
  for (const auto& [m, name] : {std::pair{&left, "left"}, std::pair{&right, "right"}}) {
    if (m->empty()) throw InputError(std::string("stereo: the ") + name + " image is empty");
    if (m->type() != CV_8UC1)
      throw InputError(std::string("stereo: the ") + name +
                       " image is not 8-bit grey (one channel of CV_8U)");
  }
  if (left.size() != right.size())
    throw InputError("stereo: the left image is " + sizeText(left.size()) + " px, the right " +
                     sizeText(right.size()) + " px: expected equal sizes");
  if (!models) return;
  for (const auto& [m, name] :
       {std::pair{&models->left, "left"}, std::pair{&models->right, "right"}}) {
    if (m->width != left.cols || m->height != left.rows)
      throw InputError(std::string("stereo: the ") + name + " camera model is for " +
                       sizeText({m->width, m->height}) + " px images, the images are " +
                       sizeText(left.size()) + " px");
    const std::string why = checkModel(*m);
    if (!why.empty())
      throw InputError(std::string("stereo: the ") + name + " camera model is invalid: " + why);
  }
  if ((models->right.c - models->left.c).norm() <= 0)
    throw InputError("stereo: the camera models have no baseline (equal centres)");
}

StereoResult StereoPipelineImpl::run(const cv::Mat& left_in, const cv::Mat& right_in,
                                     const std::optional<StereoModels>& models_in,
                                     const StageProbes& probes) {
  const Clock::time_point t_start = Clock::now();
  const StereoParams& p = params_;
  checkInputs(left_in, right_in, models_in);
  if (p.usesDepthRange() && !models_in)
    throw InputError("stereo: a depth range needs camera models to convert it to disparities");
  const SimdLevel simd = resolveSimdLevel(p.simd);
  StereoResult res;
  res.level = p.levels;

  // 1. Pyramid.
  Clock::time_point t0 = Clock::now();
  cv::Mat left = left_in, right = right_in;
  std::optional<StereoModels> models = models_in;
  for (int l = 0; l < p.levels; ++l) {
    if (left.cols < 2 || left.rows < 2)
      throw InputError("stereo: a " + sizeText(left_in.size()) + " px image cannot be halved " +
                       std::to_string(p.levels) + " times");
    left = pyramidDown(left, simd);
    right = pyramidDown(right, simd);
    res.work.box_filtered_pixels += 2LL * left.cols * left.rows;
    if (models) models = StereoModels{halved(models->left), halved(models->right)};
  }
  res.size = left.size();
  res.host.pyramid = secondsSince(t0);

  // 2. Rectification (with models only; skipped for already-rectified pairs).
  t0 = Clock::now();
  if (models) {
    const auto rect = rectification(*models);
    res.rectified = rect->rectified;
    if (!rect->identity) {
      left = rectifyImage(left, rect->left);
      right = rectifyImage(right, rect->right);
      res.work.rectified_pixels = 2LL * left.cols * left.rows;
    }
    if (!(disparityDepthFactor(rect->rectified) > 0))
      throw InputError(
          "stereo: the right camera model is not to the right of the left one (disparities "
          "would be negative); swap the models");
  }
  res.host.rectify = secondsSince(t0);
  // The pipeline reads its own copies from here on: a probe that changes
  // them must not reach the caller's images (no models, no pyramid: `left`
  // is still the caller's).
  if (!probes.empty()) {
    if (left.data == left_in.data) left = left.clone();
    if (right.data == right_in.data) right = right.clone();
  }
  probePair(probes, stereo_stage::kRectify, left, right);
  res.left = left;

  // Disparity range and band.
  DisparitySearch search;
  search.window = p.window;
  search.max_input = 2 * p.prefilter_cap;
  search.uniqueness = p.uniqueness;
  if (p.usesDepthRange()) {
    const DisparityRange dr =
        disparityRangeForDepth(*res.rectified, p.depth_range[0], p.depth_range[1]);
    search.min_disparity = dr.min_disparity;
    search.num_disparities = dr.num_disparities;
  } else {
    search.min_disparity = p.min_disparity;
    search.num_disparities = p.ndisp;
  }
  res.min_disparity = search.min_disparity;
  res.num_disparities = search.num_disparities;
  const CorrelationBand band = correlationBand(res.size, search);
  if (band.empty())
    throw InputError("stereo: disparities " + std::to_string(search.min_disparity) + "-" +
                     std::to_string(search.maxDisparity()) + " px with a " +
                     std::to_string(p.window) + " px window leave nothing to search in a " +
                     sizeText(res.size) + " px image (level " + std::to_string(p.levels) +
                     "): expected largest disparity + window < width and window <= height");

  // 3. DoG (or x-gradient) prefilter, then pre-processing into the
  // correlator's input.
  t0 = Clock::now();
  auto prefilter = [&](const cv::Mat& m) {
    return p.prefilter == Prefilter::kDog ? dogFilter(m, p.dog_inner, p.dog_outer, simd)
                                          : xGradientFilter(m, simd);
  };
  const cv::Mat pf_left = prefilter(left);
  const cv::Mat pf_right = prefilter(right);
  probePair(probes, stereo_stage::kPrefilter, pf_left, pf_right);
  res.work.prefiltered_pixels = 2LL * res.size.area();
  res.host.prefilter = secondsSince(t0);
  t0 = Clock::now();
  const cv::Mat in_left = correlatorInput(pf_left, p.prefilter_cap, simd);
  const cv::Mat in_right = correlatorInput(pf_right, p.prefilter_cap, simd);
  probePair(probes, stereo_stage::kPreprocess, in_left, in_right);
  res.work.preprocessed_pixels = 2LL * res.size.area();
  res.host.preprocess = secondsSince(t0);

  // 4.–6. Correlator, peak filter, L/R check and subpixel, in row stripes.
  t0 = Clock::now();
  res.disparity = cv::Mat(res.size, CV_16SC1);
  res.status = cv::Mat(res.size, CV_8UC1);
  for (int y = 0; y < res.size.height; ++y) {  // the band's columns are written by the filter
    std::fill_n(res.disparity.ptr<std::int16_t>(y), res.size.width, kInvalidDisparity);
    std::memset(res.status.ptr<std::uint8_t>(y), static_cast<int>(DisparityStatus::kOutsideBand),
                res.size.width);
  }
  detail::RowFilter filter;
  filter.dmin = search.min_disparity;
  filter.dmax = search.maxDisparity();
  filter.nc = band.x_end - band.x_begin;
  filter.x_begin = band.x_begin;
  filter.options = {p.peak_filter, p.lr_check, p.lr_tolerance, p.max_cost * p.window * p.window};
  filter.level = simd;
  const int band_rows = band.y_end - band.y_begin;
  // With probes one stripe, so that correlate-row fires row by row in order
  // on this thread.
  const int stripes =
      probes.empty() ? std::clamp(cv::getNumThreads(), 1, std::max(1, band_rows / 32)) : 1;
  std::vector<StatusCounts> stripe_counts(stripes, StatusCounts{});
  cv::parallel_for_(
      cv::Range(0, stripes),
      [&](const cv::Range& range) {
        const detail::KernelWorkspace ws(search, band);
        const detail::KernelArgs args = ws.args(in_left, in_right);
        for (int s = range.start; s < range.end; ++s) {
          FilterSink sink(filter, res.disparity, res.status, probes, search.num_disparities);
          const int y0 =
              band.y_begin + static_cast<int>(static_cast<long>(band_rows) * s / stripes);
          const int y1 =
              band.y_begin + static_cast<int>(static_cast<long>(band_rows) * (s + 1) / stripes);
          if (y1 > y0) detail::correlateRows(args, simd, y0, y1, sink);
          stripe_counts[s] = sink.counts();
        }
      },
      stripes);
  StatusCounts counts{};
  for (const StatusCounts& c : stripe_counts)
    for (int v = 0; v < kDisparityStatusCount; ++v) counts[v] += c[v];
  counts[static_cast<int>(DisparityStatus::kOutsideBand)] =
      static_cast<std::int64_t>(res.size.area()) - static_cast<std::int64_t>(band_rows) * filter.nc;
  res.work.correlations = static_cast<std::int64_t>(band_rows) * filter.nc * search.num_disparities;
  res.host.correlate = secondsSince(t0);
  if (!probes.empty()) {
    probes(matBuffer(stereo_stage::kFilter, stereo_stage::kDisparity, res.disparity));
    probes(matBuffer(stereo_stage::kFilter, stereo_stage::kStatus, res.status));
  }

  // 5. Blob filter.
  t0 = Clock::now();
  const int min_blob = blobMinPixels(res.size, p);
  if (min_blob > 1) {
    const int step = static_cast<int>(std::lround(p.blob_max_step * kDisparityScale));
    const BlobFilterStats b = blobFilter(res.disparity, res.status, min_blob, step);
    res.filters.blob_regions = b.removed_regions;
    counts[static_cast<int>(DisparityStatus::kValid)] -= b.removed_pixels;
    counts[static_cast<int>(DisparityStatus::kBlob)] += b.removed_pixels;
    res.work.blob_filtered_pixels = res.size.area();
  }
  res.host.blob = secondsSince(t0);
  if (!probes.empty()) {
    probes(matBuffer(stereo_stage::kBlobFilter, stereo_stage::kDisparity, res.disparity));
    probes(matBuffer(stereo_stage::kBlobFilter, stereo_stage::kStatus, res.status));
  }

  // 7. Triangulation.
  t0 = Clock::now();
  if (res.rectified) {
    Triangulation t = triangulate(res.disparity, *res.rectified);
    res.xyz = std::move(t.xyz);
    res.range = std::move(t.range);
    res.mask = std::move(t.mask);
    res.points = std::move(t.points);
    res.work.triangulated_points = static_cast<std::int64_t>(res.points.size());
    if (!probes.empty()) {
      StageBuffer b = contiguousStageBuffer(stereo_stage::kTriangulate, stereo_stage::kPoints,
                                            std::span(res.points));
      b.element = StageElement::kF32;
      b.element_size = sizeof(float);
      probes(b);
    }
  } else {
    res.mask = cv::Mat(res.size, CV_8UC1);
    for (int y = 0; y < res.size.height; ++y) {
      const std::int16_t* d = res.disparity.ptr<std::int16_t>(y);
      std::uint8_t* m = res.mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < res.size.width; ++x) m[x] = d[x] == kInvalidDisparity ? 0 : 255;
    }
  }
  res.host.triangulate = secondsSince(t0);

  const StatusCounts& hist = counts;
  res.filters.valid = hist[0];
  res.filters.outside_band = hist[1];
  res.filters.range_end = hist[2];
  res.filters.left_right = hist[3];
  res.filters.flat = hist[4];
  res.filters.blob = hist[5];
  res.filters.ambiguous = hist[6];
  res.filters.high_cost = hist[7];
  res.host.total = secondsSince(t_start);
  return res;
}

}  // namespace

std::unique_ptr<StereoPipeline> StereoPipeline::create(const StereoParams& params) {
  if (const ParamCheck e = params.validate())
    throw ConfigError("stereo." + e->key + " = '" + e->value + "': expected " + e->expected);
  return std::make_unique<StereoPipelineImpl>(params);
}

}  // namespace ftsim::vision
