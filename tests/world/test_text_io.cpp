// Motion lists and pose-path CSV.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "ftsim/base/errors.h"
#include "ftsim/world/text_io.h"

namespace ftsim::world {
namespace {

using ::testing::HasSubstr;

TEST(Motions, ParsesArcsStraightsAndTurns) {
  const auto m =
      parseMotions("# a drive\narc 0.5 0.35\n\nstraight -1.5  # back\nturn 90\n", "m.txt");
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].kind, Motion::Kind::kArc);
  EXPECT_DOUBLE_EQ(m[0].curvature, 0.5);
  EXPECT_DOUBLE_EQ(m[0].length, 0.35);
  EXPECT_DOUBLE_EQ(m[1].curvature, 0);
  EXPECT_DOUBLE_EQ(m[1].length, -1.5);
  EXPECT_EQ(m[2].kind, Motion::Kind::kPointTurn);
  EXPECT_DOUBLE_EQ(m[2].angle, std::numbers::pi / 2);
  EXPECT_EQ(m[0].text(), "arc 0.5 0.35");
  EXPECT_EQ(m[1].text(), "straight -1.5");
  EXPECT_EQ(m[2].text(), "turn 90");
  // text() reads back.
  EXPECT_EQ(parseMotions(m[0].text(), "x")[0].curvature, 0.5);
}

TEST(Motions, RejectsBadLinesNamingTheLine) {
  auto error = [](const char* text) {
    try {
      parseMotions(text, "m.txt");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error("arc 1 1\nfly 3\n"), HasSubstr("m.txt:2: unknown motion 'fly'"));
  EXPECT_THAT(error("arc 1\n"), HasSubstr("m.txt:1: 'arc' takes 2 numbers"));
  EXPECT_THAT(error("turn ninety\n"), HasSubstr("'ninety' is not a finite number"));
  EXPECT_THAT(error("straight nan\n"), HasSubstr("not a finite number"));
}

TEST(PathCsv, ReadsTrueAndOdometryOrPlainPaths) {
  const auto p =
      parsePathCsv("motion,true_x,true_y,odo_x,odo_y\n0,1,2,1,2\n1,1.5,2.5,1.6,2.4\n", "p.csv");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].name, "true");
  EXPECT_EQ(p[1].name, "odometry");
  ASSERT_EQ(p[1].points.size(), 2u);
  EXPECT_DOUBLE_EQ(p[1].points[1].x(), 1.6);
  const auto q = parsePathCsv("x,y,yaw\n3,4,0\n", "q.csv");
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].name, "path");
  EXPECT_THROW(parsePathCsv("a,b\n1,2\n", "r.csv"), InputError);
  EXPECT_THROW(parsePathCsv("x,y\n1\n", "r.csv"), InputError);
  EXPECT_THROW(parsePathCsv("x,y\n1,zz\n", "r.csv"), InputError);
}

}  // namespace
}  // namespace ftsim::world
