// The stereo pipeline's stage boundaries: no probes change nothing, a probe
// sees every documented boundary in order with the buffers' real sizes, and a
// bit flipped in a live buffer flows into the result, the same way each time.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ftsim/vision/stereo.h"
#include "stereo_synth.h"
#include "synthetic_cameras.h"

namespace ftsim::vision {
namespace {

namespace ss = stereo_stage;

struct Pair {
  cv::Mat left, right;
  StereoModels models;
};

// A random pair shifted by 6 px, with a left/right CAHV pair whose focal
// lengths differ slightly, so the pipeline really resamples (rectifies).
Pair pair() {
  Pair p;
  const cv::Mat base = synth::randomImage(80, 144, 255, 11);
  p.left = base.clone();
  p.right = cv::Mat(base.size(), CV_8UC1, cv::Scalar(0));
  base.colRange(6, base.cols).copyTo(p.right.colRange(0, base.cols - 6));
  Mat3 axes;
  axes << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  p.models.left = makeCahv(144, 80, 110, axes, {0, 0.1, 1});
  p.models.right = makeCahv(144, 80, 111, axes, {0, -0.1, 1});
  return p;
}

StereoParams params() {
  StereoParams s;
  s.ndisp = 16;
  s.window = 5;
  s.blob_min_pixels = 10;
  return s;
}

bool sameMat(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() &&
         (a.empty() || cv::norm(a, b, cv::NORM_INF) == 0);
}

bool sameResult(const StereoResult& a, const StereoResult& b) {
  if (a.points.size() != b.points.size()) return false;
  for (std::size_t i = 0; i < a.points.size(); ++i)
    if (std::memcmp(&a.points[i], &b.points[i], sizeof(cv::Point3f)) != 0) return false;
  return sameMat(a.disparity, b.disparity) && sameMat(a.status, b.status) &&
         a.filters == b.filters && a.work == b.work;
}

StereoResult runWith(const StageProbes& probes) {
  const Pair p = pair();
  return StereoPipeline::create(params())->run(p.left, p.right, p.models, probes);
}

TEST(StereoProbes, EmptyOrReadOnlyProbesLeaveTheResultBitIdentical) {
  const Pair p = pair();
  const StereoResult plain = StereoPipeline::create(params())->run(p.left, p.right, p.models);
  EXPECT_TRUE(sameResult(plain, runWith(StageProbes{})));
  int calls = 0;
  EXPECT_TRUE(sameResult(plain, runWith(StageProbes([&](const StageBuffer&) { ++calls; }))));
  EXPECT_GT(calls, 0);
}

TEST(StereoProbes, ProbeSeesEveryStageInOrderWithTheBufferSizes) {
  std::vector<std::pair<std::string, std::string>> seen;
  std::vector<std::int64_t> rows_seen;
  std::size_t point_bytes = 0;
  const StereoParams sp = params();
  const StereoResult r = runWith(StageProbes([&](const StageBuffer& b) {
    const std::size_t px = 80 * 144;
    if (b.stage == ss::kCorrelateRow) {
      if (b.buffer == ss::kCosts) {
        rows_seen.push_back(b.index);
        EXPECT_EQ(b.rows, static_cast<std::size_t>(sp.ndisp));
        EXPECT_GE(b.stride, b.row_bytes);
      } else {
        EXPECT_EQ(b.rows, 1u);
      }
      EXPECT_EQ(b.element, StageElement::kS16);
      EXPECT_GT(b.row_bytes, 0u);
      EXPECT_LT(b.row_bytes, 144 * 2u);
      if (!seen.empty() && seen.back().first == ss::kCorrelateRow) return;  // one entry
    } else if (b.stage == ss::kTriangulate) {
      point_bytes = b.valueBytes();
      EXPECT_EQ(b.element, StageElement::kF32);
    } else {
      EXPECT_EQ(b.index, -1);
      const bool s16 = b.stage == ss::kPrefilter || b.buffer == ss::kDisparity;
      EXPECT_EQ(b.element_size, s16 ? 2u : 1u) << b.stage << "/" << b.buffer;
      EXPECT_EQ(b.rows, 80u);
      EXPECT_EQ(b.valueBytes(), px * b.element_size) << b.stage << "/" << b.buffer;
      EXPECT_GE(b.bytes.size(), b.valueBytes());
    }
    seen.emplace_back(b.stage, b.buffer);
  }));
  const std::vector<std::pair<std::string, std::string>> want = {
      {"rectify", "left"},          {"rectify", "right"},      {"prefilter", "left"},
      {"prefilter", "right"},       {"preprocess", "left"},    {"preprocess", "right"},
      {"correlate-row", "costs"},   {"filter", "disparity"},   {"filter", "status"},
      {"blob-filter", "disparity"}, {"blob-filter", "status"}, {"triangulate", "points"}};
  EXPECT_EQ(seen, want);
  ASSERT_FALSE(rows_seen.empty());
  for (std::size_t i = 1; i < rows_seen.size(); ++i) EXPECT_EQ(rows_seen[i], rows_seen[i - 1] + 1);
  EXPECT_EQ(point_bytes, r.points.size() * 3 * sizeof(float));
  EXPECT_GT(r.points.size(), 100u);
}

// Flips bit `bit` of value byte `at` of stage/buffer (the first time it fires).
StageProbes flipper(std::string_view stage, std::string_view buffer, std::size_t at, int bit) {
  auto done = std::make_shared<bool>(false);
  return StageProbes([=](const StageBuffer& b) {
    if (*done || b.stage != stage || b.buffer != buffer) return;
    b.bytes[b.offsetOf(at % b.valueBytes())] ^= std::byte(1u << bit);
    *done = true;
  });
}

TEST(StereoProbes, ABitFlippedInTheDisparityChangesTheResultDeterministically) {
  const StereoResult golden = runWith(StageProbes::none());
  // A valid pixel in the middle of the image: its disparity's high bits.
  const std::size_t px = 40 * 144 + 70;
  ASSERT_NE(golden.disparity.at<std::int16_t>(40, 70), kInvalidDisparity);
  const StereoResult a = runWith(flipper(ss::kFilter, ss::kDisparity, 2 * px + 1, 2));
  const StereoResult b = runWith(flipper(ss::kFilter, ss::kDisparity, 2 * px + 1, 2));
  EXPECT_FALSE(sameResult(golden, a));
  EXPECT_TRUE(sameResult(a, b));
  // Upstream too: one pixel of the correlator's left input.
  const StereoResult c = runWith(flipper(ss::kPreprocess, ss::kLeft, px, 5));
  EXPECT_FALSE(sameResult(golden, c));
  EXPECT_TRUE(sameResult(c, runWith(flipper(ss::kPreprocess, ss::kLeft, px, 5))));
}

TEST(StereoProbes, AProbeNeverReachesTheCallersImages) {
  const Pair p = pair();
  const cv::Mat before = p.left.clone();
  StereoParams sp = params();
  // Without models nothing is resampled: the rectify boundary would be the
  // caller's own image without the pipeline's copy.
  StereoPipeline::create(sp)->run(p.left, p.right, std::nullopt,
                                  flipper(ss::kRectify, ss::kLeft, 0, 7));
  EXPECT_TRUE(sameMat(before, p.left));
}

}  // namespace
}  // namespace ftsim::vision
