// Tolerant agreement of two results of one job kind (heterogeneous
// co-processors): range points and map moments within their epsilon agree,
// too many elements beyond it do not, a different chosen arc or point pixel
// never agrees, and an undecodable result agrees with nothing.
#include <gtest/gtest.h>

#include "ftsim/coproc/job_kinds.h"
#include "ftsim/coproc/nav_jobs.h"
#include "coproc_test_jobs.h"

namespace ftsim::coproc {
namespace {

class StereoTolerance : public ::testing::Test {
 protected:
  void SetUp() override {
    bytes_ = runStereoJob(encode(test::stereoJob()));
    result_ = decodeStereoResult(bytes_);
    ASSERT_GT(result_.points.size(), 1000u);
  }
  // The result with `every` n-th point moved by `dz` [m] in z.
  Bytes moved(std::size_t every, float dz) const {
    StereoJobResult r = decodeStereoResult(bytes_);
    for (std::size_t i = 0; i < r.points.size(); i += every) r.points[i].z() += dz;
    return encode(r);
  }
  Bytes bytes_;
  StereoJobResult result_;
};

TEST_F(StereoTolerance, PointsWithinEpsilonAgree) {
  const ToleranceParams t;
  EXPECT_TRUE(tolerantAgree(JobKind::kStereo, bytes_, bytes_, t));
  const Bytes near = moved(1, static_cast<float>(t.points_eps_m / 2));
  ASSERT_NE(near, bytes_);
  EXPECT_TRUE(tolerantAgree(JobKind::kStereo, bytes_, near, t));
  EXPECT_TRUE(tolerantAgree(JobKind::kStereo, near, bytes_, t));
}

TEST_F(StereoTolerance, BeyondMaxBadFractionTheyDoNot) {
  ToleranceParams t;
  const auto far = static_cast<float>(4 * t.points_eps_m);
  // One coordinate in every 20th point is 1/60 of the elements (> 1 %).
  const Bytes many = moved(20, far);
  EXPECT_FALSE(tolerantAgree(JobKind::kStereo, bytes_, many, t));
  // One in every 500th point: 1/1500 of the elements, within 1 %.
  EXPECT_TRUE(tolerantAgree(JobKind::kStereo, bytes_, moved(500, far), t));
  // The fraction is the parameter's, not a constant.
  t.max_bad_fraction = 0.05;
  EXPECT_TRUE(tolerantAgree(JobKind::kStereo, bytes_, many, t));
  t.max_bad_fraction = 0;
  EXPECT_FALSE(tolerantAgree(JobKind::kStereo, bytes_, moved(500, far), t));
}

TEST_F(StereoTolerance, PointPixelsMustMatchExactly) {
  StereoJobResult r = decodeStereoResult(bytes_);
  r.pixels.back() += 1;
  EXPECT_FALSE(tolerantAgree(JobKind::kStereo, bytes_, encode(r)));
}

class GestaltTolerance : public ::testing::Test {
 protected:
  void SetUp() override {
    bytes_ = runGestaltJob(encode(test::gestaltJob()));
    const nav::GestaltOutput g = decodeGestaltResult(bytes_);
    for (std::size_t i = 0; i < g.map.moments.size(); ++i)
      if (g.map.moments[i].n > 0) filled_.push_back(i);
    ASSERT_GT(filled_.size(), 50u);
  }
  // The result with the sx moment of the first `cells` filled cells scaled
  // by (1 + rel).
  Bytes scaled(std::size_t cells, double rel) const {
    nav::GestaltOutput g = decodeGestaltResult(bytes_);
    for (std::size_t k = 0; k < cells && k < filled_.size(); ++k) {
      nav::CellMoments& c = g.map.moments[filled_[k]];
      c.sx *= 1 + rel;
      c.sxx *= 1 + rel;
    }
    return encodeGestaltResult(g);
  }
  Bytes bytes_;
  std::vector<std::size_t> filled_;  // cells holding points
};

TEST_F(GestaltTolerance, MapWithinEpsilonAgrees) {
  const ToleranceParams t;
  EXPECT_TRUE(tolerantAgree(JobKind::kGestalt, bytes_, bytes_, t));
  const Bytes near = scaled(filled_.size(), t.map_rel_eps / 4);
  ASSERT_NE(near, bytes_);
  EXPECT_TRUE(tolerantAgree(JobKind::kGestalt, bytes_, near, t));
}

TEST_F(GestaltTolerance, BeyondMaxBadFractionItDoesNot) {
  const ToleranceParams t;
  const std::size_t elements = 10 * decodeGestaltResult(bytes_).map.moments.size();
  // Two of ten moments of every filled cell: more than 1 % of the elements.
  ASSERT_GT(2 * filled_.size(), elements / 100);
  EXPECT_FALSE(tolerantAgree(JobKind::kGestalt, bytes_, scaled(filled_.size(), 1e-2), t));
  // A few cells: within 1 %.
  ASSERT_LT(2 * 5u, elements / 100);
  EXPECT_TRUE(tolerantAgree(JobKind::kGestalt, bytes_, scaled(5, 1e-2), t));
}

TEST_F(GestaltTolerance, ADifferentChosenArcNeverAgrees) {
  nav::GestaltOutput g = decodeGestaltResult(bytes_);
  g.chosen = g.chosen == 0 ? 1 : 0;
  const Bytes other = encodeGestaltResult(g);
  ToleranceParams loose;
  loose.max_bad_fraction = 1.0;  // however loose the map comparison
  loose.map_rel_eps = 1e6;
  EXPECT_FALSE(tolerantAgree(JobKind::kGestalt, bytes_, other, loose));
  // Nor a different command for the same arc.
  g = decodeGestaltResult(bytes_);
  g.command.length += 0.01;
  EXPECT_FALSE(tolerantAgree(JobKind::kGestalt, bytes_, encodeGestaltResult(g), loose));
}

TEST(Tolerance, AnUndecodableResultAgreesWithNothing) {
  const Bytes stereo = runStereoJob(encode(test::stereoJob()));
  const Bytes gestalt = runGestaltJob(encode(test::gestaltJob()));
  const Bytes cut_stereo(stereo.begin(), stereo.begin() + stereo.size() / 2);
  const Bytes cut_gestalt(gestalt.begin(), gestalt.begin() + gestalt.size() / 2);
  const Bytes junk = {1, 2, 3};
  EXPECT_FALSE(tolerantAgree(JobKind::kStereo, stereo, cut_stereo));
  EXPECT_FALSE(tolerantAgree(JobKind::kStereo, cut_stereo, stereo));
  EXPECT_FALSE(tolerantAgree(JobKind::kStereo, cut_stereo, cut_stereo));  // not even itself
  EXPECT_FALSE(tolerantAgree(JobKind::kGestalt, gestalt, cut_gestalt));
  EXPECT_FALSE(tolerantAgree(JobKind::kGestalt, junk, junk));
  // A result of the other kind does not decode as this one.
  EXPECT_FALSE(tolerantAgree(JobKind::kStereo, stereo, gestalt));
  // Kinds without a tolerant comparison compare bytes.
  EXPECT_TRUE(tolerantAgree(JobKind::kEcho, junk, junk));
  EXPECT_FALSE(tolerantAgree(JobKind::kEcho, junk, Bytes{1, 2, 4}));
}

TEST(Tolerance, ParametersAreValidatedNamingTheKey) {
  ToleranceParams t;
  EXPECT_FALSE(t.validate());
  t.points_eps_m = 0;
  ASSERT_TRUE(t.validate());
  EXPECT_EQ(t.validate()->key, "points-eps");
  t = {};
  t.map_rel_eps = -1;
  ASSERT_TRUE(t.validate());
  EXPECT_EQ(t.validate()->key, "map-rel-eps");
  t = {};
  t.max_bad_fraction = 1.5;
  ASSERT_TRUE(t.validate());
  EXPECT_EQ(t.validate()->key, "max-bad-fraction");
}

}  // namespace
}  // namespace ftsim::coproc
