// The stereo pipeline end to end on synthetic scenes with known answers:
// integer and fractional shifts, an occluding step, a textured ground plane
// seen by a CAHVOR pair; plus the stages (pyramid, prefilters, blob filter),
// work counts, determinism and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <deque>
#include <numeric>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ftsim/base/errors.h"
#include "ftsim/vision/disparity_io.h"
#include "ftsim/vision/stereo.h"
#include "ftsim/vision/stereo_stages.h"
#include "stereo_synth.h"
#include "synthetic_cameras.h"

namespace ftsim::vision {
namespace {

StereoParams params(int ndisp, int window = 7) {
  StereoParams p;
  p.ndisp = ndisp;
  p.window = window;
  return p;
}

std::vector<SimdLevel> allLevels() {
  std::vector<SimdLevel> out;
  for (SimdLevel l : {SimdLevel::kScalar, SimdLevel::kSse2, SimdLevel::kAvx2, SimdLevel::kAvx512})
    if (simdLevelSupported(l)) out.push_back(l);
  return out;
}

bool sameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

// --- Known shifts ----------------------------------------------------------------

TEST(StereoPipeline, IntegerShiftsAreRecoveredExactly) {
  // Three bands of rows shifted by 3, 8 and 13 px.
  const int rows = 120, cols = 160;
  const synth::Texture tex(5, 40, 2.5, 12.0);
  auto shift = [](int, int y) { return y < 40 ? 3.0 : (y < 80 ? 8.0 : 13.0); };
  const cv::Mat left = synth::render(tex, rows, cols, [](int, int) { return 0.0; });
  const cv::Mat right = synth::render(tex, rows, cols, shift);
  const StereoParams p = params(16);
  const StereoResult res = StereoPipeline::create(p)->run(left, right);
  // The raw winners of the correlator, on the same prefiltered images.
  DisparitySearch s;
  s.num_disparities = 16;
  s.window = 7;
  const CorrelationWinners w = correlate(correlatorInput(dogFilter(left, 1, 5), 31),
                                         correlatorInput(dogFilter(right, 1, 5), 31), s);
  long checked = 0, valid = 0;
  for (int y = w.band.y_begin; y < w.band.y_end; ++y) {
    if (std::abs(y - 40) <= 3 || std::abs(y - 80) <= 3) continue;  // windows straddling bands
    for (int x = w.band.x_begin; x < w.band.x_end; ++x) {
      ++checked;
      const int truth = static_cast<int>(shift(x, y));
      ASSERT_EQ(w.left_disparity.at<std::int16_t>(y, x), truth) << x << "," << y;
      const std::int16_t d = res.disparity.at<std::int16_t>(y, x);
      if (d == kInvalidDisparity) continue;
      ++valid;
      EXPECT_LE(std::abs(d - truth * kDisparityScale), kDisparityScale / 2) << x << "," << y;
    }
  }
  EXPECT_GT(checked, 10000);
  EXPECT_GE(valid, checked * 99 / 100);
}

TEST(StereoPipeline, FractionalShiftsAreWithinATenthOfAPixel) {
  const int rows = 90, cols = 200;
  const synth::Texture tex(9, 40, 4.0, 16.0);
  const cv::Mat left = synth::render(tex, rows, cols, [](int, int) { return 0.0; });
  for (const double s : {5.25, 7.5, 9.75, 11.1}) {
    const cv::Mat right = synth::render(tex, rows, cols, [&](int, int) { return s; });
    const StereoResult res = StereoPipeline::create(params(16))->run(left, right);
    double sum = 0;
    long n = 0, band = 0;
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < cols; ++x) {
        if (res.status.at<std::uint8_t>(y, x) ==
            static_cast<std::uint8_t>(DisparityStatus::kOutsideBand))
          continue;
        ++band;
        const std::int16_t d = res.disparity.at<std::int16_t>(y, x);
        if (d == kInvalidDisparity) continue;
        sum += std::abs(disparityPixels(d) - s);
        ++n;
      }
    EXPECT_GE(n, band * 95 / 100) << "shift " << s;
    EXPECT_LT(sum / n, 0.1) << "shift " << s;
  }
}

// --- Occlusion -------------------------------------------------------------------

TEST(StereoPipeline, LeftRightCheckRejectsTheOccludedBand) {
  // Background at disparity 6; a foreground slab over left columns [a, b) at
  // disparity 16 hides the background behind left columns [a − 10, a) from
  // the right camera.
  const int rows = 100, cols = 220, a = 110, b = 170, db = 6, df = 16;
  const synth::Texture back(21, 40, 2.5, 10.0), front(22, 40, 2.5, 10.0);
  cv::Mat left(rows, cols, CV_8UC1), right(rows, cols, CV_8UC1);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      left.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(std::lround(x >= a && x < b ? front(x, y) : back(x, y)));
      const bool fg = x + df >= a && x + df < b;
      right.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(std::lround(fg ? front(x + df, y) : back(x + db, y)));
    }
  StereoParams p = params(24);
  const StereoResult with = StereoPipeline::create(p)->run(left, right);
  p.lr_check = false;
  const StereoResult without = StereoPipeline::create(p)->run(left, right);
  long band = 0, rejected = 0, by_lr = 0, accepted_without = 0;
  long far = 0, far_ok = 0;
  for (int y = 3; y < rows - 3; ++y) {
    for (int x = a - (df - db); x < a; ++x) {
      ++band;
      const auto s = static_cast<DisparityStatus>(with.status.at<std::uint8_t>(y, x));
      rejected += s != DisparityStatus::kValid;
      by_lr += s == DisparityStatus::kLeftRight;
      accepted_without += without.disparity.at<std::int16_t>(y, x) != kInvalidDisparity;
    }
    // Well inside both surfaces the disparities are right.
    for (int x = 30; x < cols - 3; ++x) {
      if (x > a - (df - db) - 8 && x < a + 8) continue;
      if (x > b - 8 && x < b + 8) continue;
      ++far;
      const std::int16_t d = with.disparity.at<std::int16_t>(y, x);
      const int truth = x >= a && x < b ? df : db;
      far_ok += d != kInvalidDisparity && std::abs(disparityPixels(d) - truth) <= 0.5;
    }
  }
  EXPECT_GE(rejected, band * 8 / 10) << "occluded band pixels rejected";
  EXPECT_GE(by_lr, band / 2) << "of which by the left/right check";
  EXPECT_GE(accepted_without - (band - rejected), band * 4 / 10)
      << "without the check many occluded pixels pass";
  EXPECT_GE(far_ok, far * 95 / 100);
}

// --- Blob filter -------------------------------------------------------------------

cv::Mat invalidImage(int rows, int cols) {
  return cv::Mat(rows, cols, CV_16SC1, cv::Scalar(kInvalidDisparity));
}

TEST(BlobFilter, SmallIslandsVanishLargeOnesStay) {
  cv::Mat d = invalidImage(60, 80);
  d(cv::Rect(2, 2, 3, 3)).setTo(10 * kDisparityScale);      // 9 px
  d(cv::Rect(20, 10, 20, 10)).setTo(12 * kDisparityScale);  // 200 px
  // Two touching 6×5 halves 3 px apart in disparity: two regions of 30.
  d(cv::Rect(50, 40, 6, 5)).setTo(20 * kDisparityScale);
  d(cv::Rect(56, 40, 6, 5)).setTo(23 * kDisparityScale);
  // A 60 px ramp whose neighbours differ by half a pixel: one region.
  for (int x = 0; x < 30; ++x)
    d(cv::Rect(x, 55, 1, 2)).setTo(5 * kDisparityScale + x * kDisparityScale / 2);
  cv::Mat status(d.size(), CV_8UC1, cv::Scalar(0));
  const BlobFilterStats st = blobFilter(d, status, 50, kDisparityScale);
  EXPECT_EQ(d.at<std::int16_t>(3, 3), kInvalidDisparity);
  EXPECT_EQ(status.at<std::uint8_t>(3, 3), static_cast<std::uint8_t>(DisparityStatus::kBlob));
  EXPECT_EQ(d.at<std::int16_t>(15, 30), 12 * kDisparityScale);
  EXPECT_EQ(d.at<std::int16_t>(42, 52), kInvalidDisparity);
  EXPECT_EQ(d.at<std::int16_t>(42, 58), kInvalidDisparity);
  EXPECT_EQ(d.at<std::int16_t>(56, 29), 5 * kDisparityScale + 29 * kDisparityScale / 2);
  EXPECT_EQ(st.removed_pixels, 9 + 30 + 30);
  EXPECT_EQ(st.removed_regions, 3);
}

TEST(BlobFilter, PercentOfTheImageAppliesWhenLarger) {
  StereoParams p;
  p.blob_min_pixels = 10;
  p.blob_min_percent = 1.0;
  EXPECT_EQ(blobMinPixels({100, 50}, p), 50);
  p.blob_min_percent = 0.1;
  EXPECT_EQ(blobMinPixels({100, 50}, p), 10);
}

// A plain flood fill, the definition of the regions.
cv::Mat floodReference(cv::Mat d, int min_pixels, int step) {
  cv::Mat seen(d.size(), CV_8UC1, cv::Scalar(0));
  for (int y0 = 0; y0 < d.rows; ++y0)
    for (int x0 = 0; x0 < d.cols; ++x0) {
      if (seen.at<std::uint8_t>(y0, x0) || d.at<std::int16_t>(y0, x0) == kInvalidDisparity)
        continue;
      std::vector<cv::Point> region{{x0, y0}}, todo{{x0, y0}};
      seen.at<std::uint8_t>(y0, x0) = 1;
      while (!todo.empty()) {
        const cv::Point p = todo.back();
        todo.pop_back();
        for (const cv::Point q :
             {p + cv::Point(1, 0), p - cv::Point(1, 0), p + cv::Point(0, 1), p - cv::Point(0, 1)}) {
          if (q.x < 0 || q.y < 0 || q.x >= d.cols || q.y >= d.rows) continue;
          const std::int16_t v = d.at<std::int16_t>(q);
          if (seen.at<std::uint8_t>(q) || v == kInvalidDisparity ||
              std::abs(v - d.at<std::int16_t>(p)) > step)
            continue;
          seen.at<std::uint8_t>(q) = 1;
          region.push_back(q);
          todo.push_back(q);
        }
      }
      if (static_cast<int>(region.size()) < min_pixels)
        for (const cv::Point& q : region) d.at<std::int16_t>(q) = kInvalidDisparity;
    }
  return d;
}

TEST(BlobFilter, MatchesAFloodFillOnRandomDisparities) {
  std::mt19937_64 e(77);
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat d(37 + trial, 53 + 2 * trial, CV_16SC1);
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x)
        d.at<std::int16_t>(y, x) =
            e() % 4 == 0 ? kInvalidDisparity : static_cast<std::int16_t>(160 + e() % 40);
    const cv::Mat expected = floodReference(d.clone(), 3 + trial % 7, 16);
    cv::Mat none;
    blobFilter(d, none, 3 + trial % 7, 16);
    EXPECT_TRUE(sameBytes(d, expected)) << "trial " << trial;
  }
}

// --- Stages ------------------------------------------------------------------------

TEST(Pyramid, BoxAveragesTwoByTwoAndFloorsOddSizes) {
  cv::Mat img(5, 7, CV_8UC1);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(10 * x + y);
  for (SimdLevel l : allLevels()) {
    const cv::Mat half = pyramidDown(img, l);
    ASSERT_EQ(half.size(), cv::Size(3, 2));
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x) {
        const int sum =
            img.at<std::uint8_t>(2 * y, 2 * x) + img.at<std::uint8_t>(2 * y, 2 * x + 1) +
            img.at<std::uint8_t>(2 * y + 1, 2 * x) + img.at<std::uint8_t>(2 * y + 1, 2 * x + 1);
        EXPECT_EQ(half.at<std::uint8_t>(y, x), (sum + 2) / 4);
      }
  }
}

TEST(Prefilter, DogIsZeroOnFlatImagesAndCentreMinusSurroundOnAPeak) {
  cv::Mat flat(30, 40, CV_8UC1, cv::Scalar(90));
  EXPECT_EQ(cv::countNonZero(dogFilter(flat, 1, 5)), 0);
  cv::Mat peak(30, 40, CV_8UC1, cv::Scalar(0));
  peak.at<std::uint8_t>(15, 20) = 250;
  for (SimdLevel l : allLevels()) {
    const cv::Mat r = dogFilter(peak, 1, 5, l);
    EXPECT_EQ(r.at<std::int16_t>(15, 20), 240);  // 250 − 250/25
    EXPECT_EQ(r.at<std::int16_t>(15, 22), -10);  // inside the wide box only
    EXPECT_EQ(r.at<std::int16_t>(15, 23), 0);
    const cv::Mat r3 = dogFilter(peak, 3, 9, l);
    EXPECT_EQ(r3.at<std::int16_t>(15, 20), 25);  // round(250/9 − 250/81) = round(24.7)
  }
  const cv::Mat in = correlatorInput(dogFilter(peak, 1, 5), 31);
  EXPECT_EQ(in.at<std::uint8_t>(15, 20), 62);  // clamped to +cap, offset by cap
  EXPECT_EQ(in.at<std::uint8_t>(15, 22), 21);
  EXPECT_EQ(in.at<std::uint8_t>(0, 0), 31);
}

TEST(Prefilter, XGradientIsTheHorizontalSobel) {
  cv::Mat step(20, 30, CV_8UC1, cv::Scalar(10));
  step(cv::Rect(15, 0, 15, 20)).setTo(60);
  for (SimdLevel l : allLevels()) {
    const cv::Mat g = xGradientFilter(step, l);
    EXPECT_EQ(g.at<std::int16_t>(10, 14), 200);  // (1 + 2 + 1) · 50
    EXPECT_EQ(g.at<std::int16_t>(10, 15), 200);
    EXPECT_EQ(g.at<std::int16_t>(10, 13), 0);
    EXPECT_EQ(g.at<std::int16_t>(10, 0), 0);  // replicated border
  }
}

// --- Ground plane through a CAHVOR pair ----------------------------------------------

using synth::cahvorPair;
using synth::renderGround;

struct PlaneScene {
  StereoModels raw = cahvorPair();
  synth::Texture tex{31, 40, 0.04, 0.25};
  cv::Mat left = renderGround(raw.left, tex);
  cv::Mat right = renderGround(raw.right, tex);
};

const PlaneScene& planeScene() {
  static const PlaneScene s;
  return s;
}

// Heights above the plane of the points, in units of the height change that a
// disparity error of one pixel would cause there.
std::vector<double> planeErrors(const StereoResult& r) {
  const StereoModels& m = *r.rectified;
  const double f = disparityDepthFactor(m);
  std::vector<double> out;
  for (int y = 0; y < r.mask.rows; ++y)
    for (int x = 0; x < r.mask.cols; ++x) {
      if (!r.mask.at<std::uint8_t>(y, x)) continue;
      const cv::Vec3f p = r.xyz.at<cv::Vec3f>(y, x);
      const double d = disparityPixels(r.disparity.at<std::int16_t>(y, x));
      const Vec3 dir = (m.left.v - y * m.left.a).cross(m.left.h - x * m.left.a);
      const Vec3 u = dir / dir.dot(m.left.a);
      const double per_px = f / (d * d) * std::abs(u.z());  // |dZ/dd| [m/px]
      out.push_back(std::abs(p[2]) / per_px);
    }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(StereoPipeline, AGroundPlaneSeenByACahvorPairTriangulatesWithinTheStereoError) {
  const PlaneScene& s = planeScene();
  for (const int levels : {0, 1}) {
    StereoParams p;
    p.levels = levels;
    p.depth_range = {1.0, 10.0};
    const StereoResult r = StereoPipeline::create(p)->run(s.left, s.right, s.raw);
    ASSERT_TRUE(r.rectified.has_value());
    EXPECT_EQ(r.size, cv::Size(320 >> levels, 240 >> levels));
    EXPECT_EQ(r.rectified->left.width, 320 >> levels);
    const double f = disparityDepthFactor(*r.rectified);
    EXPECT_EQ(r.min_disparity, static_cast<int>(std::floor(f / 10.0)));
    EXPECT_EQ(r.min_disparity + r.num_disparities - 1, static_cast<int>(std::ceil(f / 1.0)));
    const std::vector<double> e = planeErrors(r);
    ASSERT_GT(e.size(), static_cast<std::size_t>(r.size.area() / 4)) << "level " << levels;
    EXPECT_EQ(static_cast<std::size_t>(r.work.triangulated_points), e.size());
    EXPECT_EQ(r.points.size(), e.size());
    EXPECT_LT(e[e.size() / 2], 0.15) << "median, level " << levels;
    EXPECT_LT(e[e.size() * 95 / 100], 0.5) << "95th percentile, level " << levels;
    // Ranges are consistent with the points.
    const int cx = r.size.width / 2, cy = r.size.height * 3 / 4;
    if (r.mask.at<std::uint8_t>(cy, cx)) {
      const cv::Vec3f p3 = r.xyz.at<cv::Vec3f>(cy, cx);
      const Vec3 c = r.rectified->left.c;
      EXPECT_NEAR(r.range.at<float>(cy, cx), (Vec3(p3[0], p3[1], p3[2]) - c).norm(), 1e-4);
    }
  }
}

TEST(StereoPipeline, ResultsAreBitIdenticalAcrossRunsThreadsAndSimdLevels) {
  const PlaneScene& s = planeScene();
  StereoParams p;
  p.depth_range = {1.0, 10.0};
  p.uniqueness = 10;
  p.max_cost = 20;
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  p.simd = SimdLevel::kScalar;
  const StereoResult ref = StereoPipeline::create(p)->run(s.left, s.right, s.raw);
  for (SimdLevel l : allLevels()) {
    for (const int t : {1, 2, 4}) {
      cv::setNumThreads(t);
      p.simd = l;
      auto pipe = StereoPipeline::create(p);
      for (int rep = 0; rep < 2; ++rep) {  // the second run uses the cached remap tables
        const StereoResult r = pipe->run(s.left, s.right, s.raw);
        SCOPED_TRACE(std::string(toString(l)) + " threads " + std::to_string(t));
        EXPECT_TRUE(sameBytes(r.disparity, ref.disparity));
        EXPECT_TRUE(sameBytes(r.status, ref.status));
        EXPECT_TRUE(sameBytes(r.xyz, ref.xyz));
        EXPECT_TRUE(sameBytes(r.range, ref.range));
        EXPECT_EQ(r.points.size(), ref.points.size());
        EXPECT_TRUE(r.points.empty() || std::memcmp(r.points.data(), ref.points.data(),
                                                    r.points.size() * sizeof(cv::Point3f)) == 0);
        EXPECT_EQ(r.work, ref.work);
        EXPECT_EQ(r.filters, ref.filters);
      }
    }
  }
  cv::setNumThreads(threads);
  // The x-gradient prefilter too.
  p.prefilter = Prefilter::kXGradient;
  p.simd = SimdLevel::kScalar;
  const StereoResult xref = StereoPipeline::create(p)->run(s.left, s.right, s.raw);
  for (SimdLevel l : allLevels()) {
    p.simd = l;
    EXPECT_TRUE(
        sameBytes(StereoPipeline::create(p)->run(s.left, s.right, s.raw).disparity, xref.disparity))
        << toString(l);
  }
}

// --- Counts, statuses, input --------------------------------------------------------

TEST(StereoPipeline, WorkCountsFollowTheGeometry) {
  const cv::Mat left = synth::randomImage(150, 203, 255, 3);
  const cv::Mat right = synth::randomImage(150, 203, 255, 4);
  StereoParams p = params(16);
  p.levels = 1;
  const StereoResult r = StereoPipeline::create(p)->run(left, right);
  ASSERT_EQ(r.size, cv::Size(101, 75));
  const std::int64_t area = 101 * 75;
  EXPECT_EQ(r.work.box_filtered_pixels, 2 * area);
  EXPECT_EQ(r.work.rectified_pixels, 0);
  EXPECT_EQ(r.work.prefiltered_pixels, 2 * area);
  EXPECT_EQ(r.work.preprocessed_pixels, 2 * area);
  EXPECT_EQ(r.work.correlations, std::int64_t{75 - 6} * (101 - 15 - 6) * 16);
  EXPECT_EQ(r.work.blob_filtered_pixels, area);
  EXPECT_EQ(r.work.triangulated_points, 0);
  const StereoFilterCounts& f = r.filters;
  EXPECT_EQ(f.valid + f.outside_band + f.range_end + f.left_right + f.flat + f.blob + f.ambiguous +
                f.high_cost,
            area);
  EXPECT_EQ(f.outside_band, area - (75 - 6) * (101 - 21));
  EXPECT_EQ(f.valid, cv::countNonZero(r.disparity != kInvalidDisparity));
  // Every counter names a row of the seed's timing tables.
  std::vector<std::string> rows;
  r.work.forEach([&](const char*, std::int64_t, const char* row) { rows.push_back(row); });
  EXPECT_EQ(rows, (std::vector<std::string>{"Pyramid level box filter",
                                            "DoG and pyrlevel downsample", "Rectification",
                                            "Pre-processing", "Correl, minim, subpix, lrlos",
                                            "Blob filtering", "Generating float range XYZ map"}));
}

TEST(StereoPipeline, BadInputIsAnInputError) {
  const cv::Mat img = synth::randomImage(60, 80, 255, 1);
  auto pipe = StereoPipeline::create(params(16));
  EXPECT_THROW(pipe->run(cv::Mat(), img), InputError);
  EXPECT_THROW(pipe->run(img, img(cv::Rect(0, 0, 79, 60)).clone()), InputError);
  cv::Mat colour;
  cv::cvtColor(img, colour, cv::COLOR_GRAY2BGR);
  EXPECT_THROW(pipe->run(colour, colour), InputError);
  cv::Mat wide;
  img.convertTo(wide, CV_16U);
  EXPECT_THROW(pipe->run(wide, wide), InputError);
  EXPECT_THROW(StereoPipeline::create(params(80))->run(img, img), InputError);  // ndisp ≥ width
  EXPECT_THROW(StereoPipeline::create(params(75))->run(img, img), InputError);  // no band left
  StereoParams depth = params(16);
  depth.depth_range = {0.5, 3.0};
  EXPECT_THROW(StereoPipeline::create(depth)->run(img, img), InputError);  // no models
  StereoModels wrong = cahvorPair();                                       // for 320×240 images
  EXPECT_THROW(pipe->run(img, img, wrong), InputError);
  std::swap(wrong.left, wrong.right);
  const PlaneScene& s = planeScene();
  EXPECT_THROW(pipe->run(s.left, s.right, wrong), InputError);  // right camera on the left
  EXPECT_NO_THROW(pipe->run(img, img));
}

TEST(StereoParams, InvalidParametersAreConfigErrorsNamingTheKey) {
  auto error = [](StereoParams p) {
    try {
      StereoPipeline::create(p);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  StereoParams p;
  p.window = 8;
  EXPECT_NE(error(p).find("stereo.window"), std::string::npos);
  p = {};
  p.window = 31;
  p.prefilter_cap = 31;  // 62 · 31² overflows 16-bit sums
  EXPECT_NE(error(p).find("stereo.window"), std::string::npos);
  p = {};
  p.ndisp = 0;
  EXPECT_NE(error(p).find("stereo.ndisp"), std::string::npos);
  p = {};
  p.dog_outer = 1;
  EXPECT_NE(error(p).find("stereo.dog-outer"), std::string::npos);
  p = {};
  p.depth_range = {3.0, 1.0};
  EXPECT_NE(error(p).find("stereo.depth-range"), std::string::npos);
  EXPECT_EQ(error(StereoParams{}), "(accepted)");
}

// --- Files -------------------------------------------------------------------------

TEST(DisparityIo, PfmAndPngRoundTrip) {
  cv::Mat d = invalidImage(7, 9);
  d.at<std::int16_t>(1, 2) = 5 * kDisparityScale + 3;
  d.at<std::int16_t>(6, 8) = 40 * kDisparityScale;
  const cv::Mat f = decodeDisparityPfm(encodeDisparityPfm(d));
  ASSERT_EQ(f.size(), d.size());
  EXPECT_FLOAT_EQ(f.at<float>(1, 2), 5.0f + 3.0f / 16);
  EXPECT_FLOAT_EQ(f.at<float>(6, 8), 40.0f);
  EXPECT_TRUE(std::isinf(f.at<float>(0, 0)));
  const std::string png = encodeDisparityPng(d);
  const cv::Mat u =
      cv::imdecode(std::vector<unsigned char>(png.begin(), png.end()), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(u.type(), CV_16UC1);
  EXPECT_EQ(u.at<std::uint16_t>(1, 2), 5 * 16 + 3);
  EXPECT_EQ(u.at<std::uint16_t>(0, 0), 0);
  const std::string ply = encodePointsPly({{1, 2, 3}, {4, 5, 6}}, {7, 8});
  EXPECT_NE(ply.find("element vertex 2\n"), std::string::npos);
  EXPECT_EQ(ply.size() - (ply.find("end_header\n") + 11), 2u * 15);
}

}  // namespace
}  // namespace ftsim::vision
