// The SAD correlator: its definition (brute force), the scalar reference and
// every SIMD level this CPU runs, which must agree bit for bit.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "ftsim/base/errors.h"
#include "ftsim/vision/stereo_stages.h"
#include "stereo_synth.h"

namespace ftsim::vision {
namespace {

std::vector<SimdLevel> vectorLevels() {
  std::vector<SimdLevel> out;
  for (SimdLevel l : {SimdLevel::kSse2, SimdLevel::kAvx2, SimdLevel::kAvx512})
    if (simdLevelSupported(l)) out.push_back(l);
  return out;
}

// Every element of two CV_16S matrices (any dimensionality) is equal.
::testing::AssertionResult sameInts(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.dims != b.dims || a.total() != b.total())
    return ::testing::AssertionFailure() << "shapes differ";
  const cv::Mat fa = a.reshape(1, 1), fb = b.reshape(1, 1);
  for (std::size_t i = 0; i < a.total(); ++i)
    if (fa.at<std::int16_t>(0, static_cast<int>(i)) != fb.at<std::int16_t>(0, static_cast<int>(i)))
      return ::testing::AssertionFailure()
             << "element " << i << ": " << fa.at<std::int16_t>(0, static_cast<int>(i)) << " vs "
             << fb.at<std::int16_t>(0, static_cast<int>(i));
  return ::testing::AssertionSuccess();
}

void expectSameWinners(const CorrelationWinners& a, const CorrelationWinners& b) {
  EXPECT_TRUE(sameInts(a.left_disparity, b.left_disparity)) << "left disparity";
  EXPECT_TRUE(sameInts(a.left_cost, b.left_cost)) << "left cost";
  EXPECT_TRUE(sameInts(a.left_cost_below, b.left_cost_below)) << "cost below";
  EXPECT_TRUE(sameInts(a.left_cost_above, b.left_cost_above)) << "cost above";
  EXPECT_TRUE(sameInts(a.right_disparity, b.right_disparity)) << "right disparity";
  EXPECT_TRUE(sameInts(a.right_cost, b.right_cost)) << "right cost";
  EXPECT_TRUE(sameInts(a.ambiguous, b.ambiguous)) << "ambiguous";
  EXPECT_TRUE(sameInts(a.costs, b.costs)) << "cost volume";
}

TEST(Correlator, BandIsWhereTheWholeRangeAndWindowFit) {
  DisparitySearch s;
  s.min_disparity = 2;
  s.num_disparities = 10;  // 2 … 11
  s.window = 5;
  const CorrelationBand b = correlationBand({40, 20}, s);
  EXPECT_EQ(b.x_begin, 11 + 2);
  EXPECT_EQ(b.x_end, 40 - 2);
  EXPECT_EQ(b.y_begin, 2);
  EXPECT_EQ(b.y_end, 18);
  EXPECT_EQ(b.right_begin, 2);
  EXPECT_EQ(b.right_end, 38 - 2);
  s.num_disparities = 40;
  EXPECT_TRUE(correlationBand({40, 20}, s).empty());
}

TEST(Correlator, ScalarReferenceMatchesTheDefinition) {
  const int rows = 17, cols = 29;
  DisparitySearch s;
  s.min_disparity = 2;
  s.num_disparities = 6;
  s.window = 3;
  s.max_input = 62;
  s.uniqueness = 20;
  const cv::Mat l = synth::randomImage(rows, cols, s.max_input, 11);
  const cv::Mat r = synth::randomImage(rows, cols, s.max_input, 12);
  const CorrelationWinners w = correlate(l, r, s, SimdLevel::kScalar, true);
  const CorrelationBand& b = w.band;
  const int h = s.window / 2, dmax = s.maxDisparity();
  auto cost = [&](int x, int y, int d) {
    int sum = 0;
    for (int i = -h; i <= h; ++i)
      for (int j = -h; j <= h; ++j)
        sum += std::abs(l.at<std::uint8_t>(y + i, x + j) - r.at<std::uint8_t>(y + i, x + j - d));
    return sum;
  };
  for (int y = b.y_begin; y < b.y_end; ++y) {
    for (int x = b.x_begin; x < b.x_end; ++x) {
      int best = 1 << 30, bd = -1;
      for (int d = s.min_disparity; d <= dmax; ++d) {
        const int c = cost(x, y, d);
        ASSERT_EQ(c, w.costs.at<std::int16_t>(y - b.y_begin, x - b.x_begin, d - s.min_disparity));
        if (c < best) best = c, bd = d;
      }
      ASSERT_EQ(w.left_disparity.at<std::int16_t>(y, x), bd);
      ASSERT_EQ(w.left_cost.at<std::int16_t>(y, x), best);
      ASSERT_EQ(w.left_cost_below.at<std::int16_t>(y, x),
                bd > s.min_disparity ? cost(x, y, bd - 1) : -1);
      ASSERT_EQ(w.left_cost_above.at<std::int16_t>(y, x), bd < dmax ? cost(x, y, bd + 1) : -1);
      bool ambiguous = false;
      for (int d = s.min_disparity; d <= dmax; ++d)
        if (std::abs(d - bd) >= 2 && cost(x, y, d) <= best + best * s.uniqueness / 100)
          ambiguous = true;
      ASSERT_EQ(w.ambiguous.at<std::int16_t>(y, x), ambiguous ? 1 : 0);
    }
    for (int xr = b.right_begin; xr < b.right_end; ++xr) {
      int best = 1 << 30, bd = -1;
      for (int d = s.min_disparity; d <= dmax; ++d) {
        if (xr + d < b.x_begin || xr + d >= b.x_end) continue;
        const int c = cost(xr + d, y, d);
        if (c < best) best = c, bd = d;
      }
      ASSERT_EQ(w.right_disparity.at<std::int16_t>(y, xr), bd) << "xr " << xr;
      ASSERT_EQ(w.right_cost.at<std::int16_t>(y, xr), best);
    }
  }
  // Outside the band nothing is claimed.
  EXPECT_EQ(w.left_disparity.at<std::int16_t>(0, 0), CorrelationWinners::kNoWinner);
  EXPECT_EQ(w.left_disparity.at<std::int16_t>(5, b.x_begin - 1), CorrelationWinners::kNoWinner);
}

TEST(Correlator, TiesGoToTheSmallerDisparity) {
  // A constant pair: every disparity costs 0, so every winner is the first.
  const cv::Mat flat(21, 40, CV_8UC1, cv::Scalar(7));
  DisparitySearch s;
  s.min_disparity = 3;
  s.num_disparities = 8;
  s.window = 5;
  for (SimdLevel l : {SimdLevel::kScalar, SimdLevel::kAuto}) {
    const CorrelationWinners w = correlate(flat, flat, s, l);
    EXPECT_EQ(w.left_disparity.at<std::int16_t>(10, 30), 3);
    EXPECT_EQ(w.right_disparity.at<std::int16_t>(10, 20), 3);
    EXPECT_EQ(w.left_cost.at<std::int16_t>(10, 30), 0);
  }
}

TEST(Correlator, EverySimdLevelMatchesTheScalarReferenceOnRandomOddSizes) {
  const std::vector<SimdLevel> levels = vectorLevels();
  ASSERT_FALSE(levels.empty()) << "no vector level on this CPU";
  struct Case {
    int rows, cols, dmin, ndisp, window, max_input, uniqueness;
  };
  const Case cases[] = {
      {37, 61, 0, 16, 7, 62, 0},   {33, 257, 5, 64, 7, 62, 15}, {77, 131, 0, 1, 3, 255, 0},
      {29, 97, 3, 2, 5, 200, 50},  {41, 113, 0, 3, 9, 62, 10},  {23, 199, 1, 33, 15, 126, 0},
      {19, 83, 0, 17, 17, 100, 5}, {45, 71, 7, 9, 11, 254, 0},  {35, 301, 0, 127, 5, 62, 25},
  };
  std::uint64_t seed = 1000;
  for (const Case& c : cases) {
    DisparitySearch s;
    s.min_disparity = c.dmin;
    s.num_disparities = c.ndisp;
    s.window = c.window;
    s.max_input = c.max_input;
    s.uniqueness = c.uniqueness;
    const cv::Mat l = synth::randomImage(c.rows, c.cols, c.max_input, ++seed);
    // The right image: the left shifted a little plus noise, so that real
    // minima, ties and ambiguities all occur.
    cv::Mat r = synth::randomImage(c.rows, c.cols, c.max_input, ++seed);
    for (int y = 0; y < c.rows; ++y)
      for (int x = 0; x + c.dmin + c.ndisp / 2 < c.cols; ++x)
        if ((x + y) % 3) r.at<std::uint8_t>(y, x) = l.at<std::uint8_t>(y, x + c.dmin + c.ndisp / 2);
    const CorrelationWinners ref = correlate(l, r, s, SimdLevel::kScalar, true);
    for (SimdLevel level : levels) {
      SCOPED_TRACE(std::string(toString(level)) + " " + std::to_string(c.cols) + "x" +
                   std::to_string(c.rows) + " d" + std::to_string(c.dmin) + "+" +
                   std::to_string(c.ndisp) + " w" + std::to_string(c.window));
      expectSameWinners(ref, correlate(l, r, s, level, true));
    }
  }
}

TEST(Correlator, BadSearchesAreInputErrors) {
  const cv::Mat img = synth::randomImage(20, 30, 62, 1);
  DisparitySearch s;
  s.num_disparities = 8;
  s.window = 4;
  EXPECT_THROW(correlate(img, img, s), InputError);  // even window
  s.window = 5;
  s.num_disparities = 26;  // largest disparity 25 + window 5 < 30: one column left
  EXPECT_NO_THROW(correlate(img, img, s));
  s.num_disparities = 27;
  EXPECT_THROW(correlate(img, img, s), InputError);  // no band
  s.num_disparities = 8;
  s.max_input = 40;
  EXPECT_THROW(correlate(img, img, s), InputError);  // pixels above max_input
  s.max_input = 62;
  EXPECT_THROW(correlate(img, img(cv::Rect(0, 0, 29, 20)), s), InputError);  // sizes
  EXPECT_THROW(correlate(cv::Mat(), img, s), InputError);
  EXPECT_NO_THROW(correlate(img, img, s));
}

TEST(Subpixel, QuadraticVertexRoundedToSixteenths) {
  EXPECT_EQ(subpixelOffset(10, 0, 10), 0);
  // Vertex of the parabola through (−1, b), (0, a), (1, c): (b − c) / (2(b + c − 2a)).
  for (int b = 1; b < 60; b += 7)
    for (int c = 1; c < 60; c += 5) {
      const double exact = 16.0 * (b - c) / (2.0 * (b + c));
      const int got = subpixelOffset(b, 0, c);
      EXPECT_LE(std::abs(got - exact), 0.5) << b << " " << c;
      EXPECT_GE(got, -8);
      EXPECT_LE(got, 8);
    }
  EXPECT_EQ(subpixelOffset(3, 1, 1), 8);  // flat on the right: half a pixel
  EXPECT_EQ(subpixelOffset(1, 1, 3), -8);
  EXPECT_EQ(subpixelOffset(9, 1, 5), 3);   // 16·4 / (2·12) = 2.67 → 3
  EXPECT_EQ(subpixelOffset(5, 1, 9), -3);  // symmetric
}

}  // namespace
}  // namespace ftsim::vision
