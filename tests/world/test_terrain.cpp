// Terrain: generation, the min/max block levels, ray casting and shadows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "ftsim/base/random.h"
#include "ftsim/world/scene.h"
#include "ftsim/world/terrain.h"
#include "world_fixtures.h"

namespace ftsim::world {
namespace {

using testing::kDeg;

bool sameBytes(std::span<const float> a, std::span<const float> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size_bytes()) == 0;
}

TEST(Scene, SameSeedGivesTheSameBytesAndAnotherSeedDoesNot) {
  const YardParams p = testing::rockyYard(3.0, 0.19);
  const Scene a = Scene::generate(p, 9, {{1.5, 1.5, 0.5}});
  const Scene b = Scene::generate(p, 9, {{1.5, 1.5, 0.5}});
  const Scene c = Scene::generate(p, 10, {{1.5, 1.5, 0.5}});
  EXPECT_TRUE(sameBytes(a.terrain().heights().samples(), b.terrain().heights().samples()));
  EXPECT_TRUE(sameBytes(a.albedo().raster(), b.albedo().raster()));
  EXPECT_FALSE(sameBytes(a.terrain().heights().samples(), c.terrain().heights().samples()));
  EXPECT_FALSE(sameBytes(a.albedo().raster(), c.albedo().raster()));
  ASSERT_EQ(a.rocks().size(), b.rocks().size());
  for (std::size_t i = 0; i < a.rocks().size(); ++i)
    EXPECT_EQ(a.rocks()[i].base, b.rocks()[i].base);
}

TEST(Scene, GridMatchesTheParameters) {
  YardParams p = testing::flatYard(2.5);
  p.terrain.length = 1.5;
  p.terrain.cell = 0.02;
  const Scene s = Scene::generate(p, 1);
  EXPECT_EQ(s.terrain().heights().nx(), 126);
  EXPECT_EQ(s.terrain().heights().ny(), 76);
  EXPECT_DOUBLE_EQ(s.width(), 2.5);
  EXPECT_DOUBLE_EQ(s.length(), 1.5);
}

TEST(Scene, RegionalSlopeAndThePlaneBeyondTheYard) {
  const Scene s = Scene::generate(testing::flatYard(4.0, 12, 30), 1);
  const Terrain& t = s.terrain();
  const double g = std::tan(12 * kDeg);
  const Vec2 grad = t.heights().gradientAt(2.0, 2.0);
  EXPECT_NEAR(grad.x(), g * std::cos(30 * kDeg), 1e-5);
  EXPECT_NEAR(grad.y(), g * std::sin(30 * kDeg), 1e-5);
  EXPECT_NEAR(t.height(2.0, 2.0), 0.0, 1e-6);  // the plane passes through the centre
  // Continuous across the edge into the plane outside.
  EXPECT_NEAR(t.height(4.0 - 1e-9, 1.0), t.height(4.0 + 1e-3, 1.0) - g * std::cos(30 * kDeg) * 1e-3,
              1e-5);
  const Vec3 n = t.normal(5.0, -1.0);
  EXPECT_NEAR(std::acos(n.z()), 12 * kDeg, 1e-9);
}

TEST(Scene, RocksAreMergedIntoTheHeightfield) {
  YardParams p = testing::flatYard(3.0);
  const Scene s = Scene::withRocks(
      p, 1, {testing::roundRock(1.5, 1.5, 0.4, 0.2), testing::roundRock(0.8, 0.8, 0.2, 0.05)});
  const Terrain& t = s.terrain();
  EXPECT_NEAR(t.height(1.5, 1.5), 0.2, 1e-6);
  EXPECT_NEAR(t.height(1.5 + 0.1, 1.5), 0.2 * std::sqrt(1 - 0.25), 1e-3);
  EXPECT_NEAR(t.height(1.5 + 0.25, 1.5), 0.0, 1e-6);
  EXPECT_NEAR(t.height(0.8, 0.8), 0.05, 1e-6);
  EXPECT_DOUBLE_EQ(s.rocks()[0].base, 0.0);
  // The rock's albedo replaces the soil's.
  const double rock = s.albedo().sample(Vec3(1.5, 1.5, 0.2), 0.001);
  const double soil = s.albedo().sample(Vec3(0.3, 2.5, 0.0), 0.001);
  EXPECT_LT(rock, 0.7 * soil);
}

TEST(Terrain, BlockLevelsBoundTheirSamples) {
  const Scene s = Scene::generate(testing::rockyYard(1.3, 0.3), 4);
  const Terrain& t = s.terrain();
  const Heightfield& h = t.heights();
  ASSERT_GE(t.levels(), 7);
  EXPECT_EQ(t.blocksX(t.levels()), 1);
  EXPECT_EQ(t.blocksY(t.levels()), 1);
  EXPECT_FLOAT_EQ(t.blockMax(t.levels(), 0, 0), static_cast<float>(t.maxHeight()));
  for (int level = 1; level <= t.levels(); ++level) {
    const int size = 1 << level;
    for (int bj = 0; bj < t.blocksY(level); bj += 3)
      for (int bi = 0; bi < t.blocksX(level); bi += 3) {
        float lo = 1e9f, hi = -1e9f;
        for (int j = bj * size; j <= std::min((bj + 1) * size, h.ny() - 1); ++j)
          for (int i = bi * size; i <= std::min((bi + 1) * size, h.nx() - 1); ++i) {
            lo = std::min(lo, h(i, j));
            hi = std::max(hi, h(i, j));
          }
        ASSERT_EQ(t.blockMin(level, bi, bj), lo) << level << " " << bi << " " << bj;
        ASSERT_EQ(t.blockMax(level, bi, bj), hi) << level << " " << bi << " " << bj;
      }
  }
}

// Reference: march in 0.25 mm steps, then bisect the first crossing.
double referenceHit(const Terrain& t, const Vec3& o, const Vec3& d, double t_max) {
  constexpr double kStep = 2.5e-4;
  auto below = [&](double s) {
    const Vec3 p = o + s * d;
    return p.z() <= t.height(p.x(), p.y());
  };
  if (below(0)) return 0;
  for (double s = kStep; s <= t_max; s += kStep)
    if (below(s)) {
      double lo = s - kStep, hi = s;
      for (int i = 0; i < 40; ++i) (below(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
      return hi;
    }
  return std::numeric_limits<double>::infinity();
}

TEST(Terrain, CastRayFindsTheFirstHitOfTheBilinearSurface) {
  const Scene s = Scene::generate(testing::rockyYard(2.0, 0.3), 11);
  const Terrain& t = s.terrain();
  Rng rng(5);
  int agree = 0, hits = 0;
  constexpr int kRays = 300;
  for (int k = 0; k < kRays; ++k) {
    // From above the yard or beside it, downwards at 5–80 degrees.
    const Vec3 o(rng.uniform(-0.5, 2.5), rng.uniform(-0.5, 2.5), rng.uniform(0.3, 1.2));
    const double az = rng.uniform(0, 2 * std::numbers::pi), el = rng.uniform(5, 80) * kDeg;
    const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el));
    const RayHit h = t.castRay(o, d, 6.0);
    const double ref = referenceHit(t, o, d, 6.0);
    // Never later than a crossing the reference saw; equal except where the
    // ray only grazes a crest between two reference steps.
    ASSERT_LE(h.t, ref + 1e-6) << k;
    if (std::isfinite(ref)) ++hits;
    if (std::abs(h.t - ref) < 1e-5 || (std::isinf(ref) && std::isinf(h.t))) ++agree;
    if (h.hit()) {
      EXPECT_NEAR(h.point.z(), t.height(h.point.x(), h.point.y()), 1e-6);
      EXPECT_EQ(h.inside, t.heights().contains(h.point.x(), h.point.y()));
    }
  }
  EXPECT_GT(hits, kRays / 2);
  EXPECT_GE(agree, kRays * 99 / 100);
}

TEST(Terrain, RaysUpwardsOrAboveEverythingMiss) {
  const Scene s = Scene::generate(testing::rockyYard(2.0, 0.3), 11);
  const Terrain& t = s.terrain();
  EXPECT_FALSE(t.castRay(Vec3(1, 1, 2), Vec3(0.6, 0, 0.8), 100).hit());
  EXPECT_FALSE(t.castRay(Vec3(1, 1, t.maxHeight() + 0.1), Vec3(1, 0, 0), 100).hit());
  // Straight down.
  const RayHit h = t.castRay(Vec3(0.73, 1.21, 3), Vec3(0, 0, -1), 100);
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(h.point.z(), t.height(0.73, 1.21), 1e-9);
}

TEST(Terrain, OccludedAgreesWithTheRayCast) {
  const Scene s = Scene::generate(testing::rockyYard(2.0, 0.3), 12);
  const Terrain& t = s.terrain();
  Rng rng(6);
  int same = 0, blocked = 0;
  constexpr int kRays = 300;
  for (int k = 0; k < kRays; ++k) {
    const double x = rng.uniform(0.1, 1.9), y = rng.uniform(0.1, 1.9);
    const Vec3 o(x, y, t.height(x, y) + 0.002);
    const double az = rng.uniform(0, 2 * std::numbers::pi), el = rng.uniform(3, 60) * kDeg;
    const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const bool ref = std::isfinite(referenceHit(t, o, d, 3.0));
    const bool occ = t.occluded(o, d, 3.0);
    // A crossing the reference saw is always found.
    if (ref) {
      EXPECT_TRUE(occ) << k;
    }
    same += occ == ref ? 1 : 0;
    blocked += ref ? 1 : 0;
  }
  EXPECT_GT(blocked, kRays / 10);
  EXPECT_GE(same, kRays * 99 / 100);
}

TEST(ShadowMap, AgreesWithShadowRaysAtTheSamples) {
  const Scene s = Scene::generate(testing::rockyYard(2.0, 0.3), 13);
  const Terrain& t = s.terrain();
  for (const double az : {135.0, 20.0, 260.0}) {
    const Vec3 sun = Vec3(std::cos(30 * kDeg) * std::cos(az * kDeg),
                          std::cos(30 * kDeg) * std::sin(az * kDeg), std::sin(30 * kDeg));
    const ShadowMap map(t, sun);
    int same = 0, n = 0, shadowed = 0;
    const Heightfield& h = t.heights();
    for (int j = 3; j < h.ny(); j += 7)
      for (int i = 5; i < h.nx(); i += 7) {
        const double x = i * h.cell(), y = j * h.cell();
        const bool ray = t.occluded(Vec3(x, y, h(i, j) + 0.004), sun, 10);
        const bool mapped = map.depth(i, j) > 0.004;
        same += ray == mapped ? 1 : 0;
        shadowed += ray ? 1 : 0;
        ++n;
      }
    EXPECT_GT(shadowed, n / 20) << az;  // the test sees shadows at all
    EXPECT_GE(same, n * 96 / 100) << az << ": " << same << " of " << n;
  }
}

TEST(ShadowMap, FlatGroundIsLitAndTheSunBelowTheHorizonShadowsAll) {
  const Scene s = Scene::generate(testing::flatYard(1.0), 1);
  const ShadowMap lit(s.terrain(), Vec3(0.5, 0.5, 0.7).normalized());
  EXPECT_EQ(lit.depthAt(0.5, 0.5), 0);
  const ShadowMap night(s.terrain(), Vec3(0.5, 0.5, -0.7).normalized());
  EXPECT_TRUE(std::isinf(night.depthAt(0.5, 0.5)));
}

TEST(Random, NormalFromBitsIsAStandardNormal) {
  Rng rng(3);
  double sum = 0, sq = 0;
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) {
    const double v = normalFromBits(static_cast<std::uint32_t>(rng.bits() >> 32));
    sum += v;
    sq += v * v;
  }
  EXPECT_NEAR(sum / kN, 0, 0.01);
  EXPECT_NEAR(std::sqrt(sq / kN), 1, 0.01);
  EXPECT_NEAR(normalFromBits(0x80000000u), 0, 1e-3);
}

}  // namespace
}  // namespace ftsim::world
