// The rock field reproduces the Golombek & Rapp size-frequency model.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ftsim/world/scene.h"
#include "world_fixtures.h"

namespace ftsim::world {
namespace {

TEST(Golombek, ModelFormula) {
  EXPECT_DOUBLE_EQ(golombekQ(0.19), 1.79 + 0.152 / 0.19);
  EXPECT_DOUBLE_EQ(golombekArea(0.19, 0), 0.19);
  EXPECT_NEAR(golombekArea(0.05, 0.5), 0.05 * std::exp(-(1.79 + 0.152 / 0.05) * 0.5), 1e-15);
  EXPECT_EQ(golombekArea(0, 1), 0);
}

// Cumulative rock area fraction at D = 0.2 m and 0.5 m, averaged over seeds
// on a 100 m × 100 m field, within 10 % of the model (truncated at the
// largest diameter drawn).
class GolombekArea : public ::testing::TestWithParam<double> {};

TEST_P(GolombekArea, ReproducesTheCumulativeAreaAtTwoDiameters) {
  const double k = GetParam();
  RockParams p;
  p.abundance = k;
  constexpr double kSide = 100;
  constexpr int kSeeds = 12;
  for (const double d : {0.2, 0.5}) {
    double sum = 0;
    for (int s = 1; s <= kSeeds; ++s) {
      const auto rocks = drawRocks(p, kSide, kSide, {}, 1000 + static_cast<std::uint64_t>(s));
      sum += rockAreaFraction(rocks, d, kSide * kSide);
    }
    const double measured = sum / kSeeds;
    const double model = golombekArea(k, d) - golombekArea(k, p.max_diameter);
    EXPECT_NEAR(measured / model, 1.0, 0.10)
        << "k " << k << " D " << d << " measured " << measured << " model " << model;
  }
}

INSTANTIATE_TEST_SUITE_P(Sites, GolombekArea, ::testing::Values(0.05, 0.10, 0.19));

TEST(Golombek, CountsFollowTheAreaPerBin) {
  // N ≈ A (F(lo) − F(hi)) / (π E[D²]/4) in a bin, here 0.30–0.31 m.
  RockParams p;
  p.abundance = 0.19;
  long n = 0;
  constexpr int kSeeds = 10;
  for (int s = 0; s < kSeeds; ++s)
    for (const Rock& r : drawRocks(p, 100, 100, {}, 77 + static_cast<std::uint64_t>(s)))
      n += r.diameter >= 0.30 && r.diameter < 0.31 ? 1 : 0;
  const double d2 = (0.3 * 0.3 + 0.3 * 0.31 + 0.31 * 0.31) / 3;
  const double expected =
      1e4 * (golombekArea(0.19, 0.30) - golombekArea(0.19, 0.31)) / (std::numbers::pi * d2 / 4);
  EXPECT_NEAR(static_cast<double>(n) / kSeeds, expected, 4 * std::sqrt(expected / kSeeds));
}

TEST(Golombek, RockShapes) {
  RockParams p;
  p.abundance = 0.19;
  const auto rocks = drawRocks(p, 40, 40, {}, 5);
  ASSERT_GT(rocks.size(), 3000u);
  double ratio = 0;
  for (const Rock& r : rocks) {
    ASSERT_GE(r.diameter, p.min_diameter);
    ASSERT_LE(r.diameter, p.max_diameter);
    // Footprint area is that of the diameter's circle; axes as configured.
    EXPECT_NEAR(r.semi_major * r.semi_minor, r.diameter * r.diameter / 4, 1e-12);
    EXPECT_GE(r.semi_minor / r.semi_major, p.axis_ratio_min * (1 - 1e-12));
    EXPECT_GE(r.height, 0.2 * r.diameter - 1e-12);
    EXPECT_LE(r.height, 0.9 * r.diameter + 1e-12);
    EXPECT_GE(r.orientation, 0);
    EXPECT_LT(r.orientation, std::numbers::pi);
    ratio += r.height / r.diameter;
  }
  EXPECT_NEAR(ratio / static_cast<double>(rocks.size()), 0.5, 0.01);
}

TEST(Golombek, KeepOutDiscsAreRockFreeAndTheRestKeepsTheModel) {
  RockParams p;
  p.abundance = 0.19;
  const std::vector<KeepOut> keep{{10, 10, 3}, {30, 25, 2}};
  double sum = 0;
  for (int s = 0; s < 6; ++s) {
    const auto rocks = drawRocks(p, 40, 40, keep, 300 + static_cast<std::uint64_t>(s));
    for (const Rock& r : rocks)
      for (const KeepOut& k : keep)
        ASSERT_GE(std::hypot(r.x - k.x, r.y - k.y), k.radius + r.semi_major);
    sum += rockAreaFraction(rocks, 0.1, 40 * 40 - std::numbers::pi * (9 + 4));
  }
  EXPECT_NEAR(sum / 6 / (golombekArea(0.19, 0.1) - golombekArea(0.19, 2.0)), 1.0, 0.05);
}

TEST(Golombek, DeterministicInTheSeed) {
  RockParams p;
  const auto a = drawRocks(p, 10, 10, {}, 42), b = drawRocks(p, 10, 10, {}, 42),
             c = drawRocks(p, 10, 10, {}, 43);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x, b[i].x);
    EXPECT_EQ(a[i].diameter, b[i].diameter);
    EXPECT_EQ(a[i].height, b[i].height);
  }
  bool differ = a.size() != c.size();
  for (std::size_t i = 0; !differ && i < a.size(); ++i) differ = a[i].x != c[i].x;
  EXPECT_TRUE(differ);
}

TEST(Golombek, NoRocksWithoutAbundance) {
  RockParams p;
  p.abundance = 0;
  EXPECT_TRUE(drawRocks(p, 10, 10, {}, 1).empty());
}

}  // namespace
}  // namespace ftsim::world
