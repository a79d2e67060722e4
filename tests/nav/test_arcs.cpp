// Arcs, hazard and waypoint votes, merge and selection (seed §4, steps 4–7).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "ftsim/nav/gestalt.h"
#include "nav_test_util.h"

namespace ftsim::nav {
namespace {

using test::centredParams;
using test::fillDisc;

auto flat = [](double, double) { return 0.0; };

std::size_t argmax(const std::vector<std::uint8_t>& v, std::size_t from, std::size_t to) {
  return static_cast<std::size_t>(
      std::max_element(v.begin() + static_cast<long>(from), v.begin() + static_cast<long>(to)) -
      v.begin());
}

TEST(GestaltArcs, CandidatesSpanTheCurvatureRange) {
  const GestaltParams p;
  const std::vector<Arc> arcs = candidateArcs(p);
  ASSERT_EQ(arcs.size(), 23u + 23u + 2u);
  EXPECT_EQ(arcs[0], (Arc{ArcKind::kForward, 2.0, 0}));
  EXPECT_NEAR(arcs[11].curvature, 0.0, 1e-15);
  EXPECT_EQ(arcs[22], (Arc{ArcKind::kForward, -2.0, 0}));
  EXPECT_EQ(arcs[23], (Arc{ArcKind::kBackward, 2.0, 0}));
  EXPECT_EQ(arcs[45], (Arc{ArcKind::kBackward, -2.0, 0}));
  for (int i = 1; i < 23; ++i)
    EXPECT_NEAR(arcs[i - 1].curvature - arcs[i].curvature, 4.0 / 22, 1e-12);
  EXPECT_EQ(arcs[46], (Arc{ArcKind::kPointTurn, 0, std::numbers::pi / 2}));
  EXPECT_EQ(arcs[47], (Arc{ArcKind::kPointTurn, 0, -std::numbers::pi / 2}));
}

TEST(GestaltArcs, SamplesFollowTheArcGeometry) {
  const GestaltParams p;
  // Straight ahead: from plan-min-dist to the evaluated length, evenly spaced.
  auto line = arcSamples(p, {ArcKind::kForward, 0, 0}, 1.0, 0.1);
  ASSERT_EQ(line.size(), 8u);
  EXPECT_DOUBLE_EQ(line.front().x, 0.3);
  EXPECT_NEAR(line.back().x, 1.0, 1e-12);
  for (const ArcSample& q : line) {
    EXPECT_EQ(q.y, 0.0);
    EXPECT_DOUBLE_EQ(q.dist, q.x);
  }
  // Hard left, forward: on the circle of radius 1/κ = 0.5 m centred 0.5 m left.
  for (const ArcSample& q : arcSamples(p, {ArcKind::kForward, 2.0, 0}, 3.0, 0.05)) {
    EXPECT_NEAR(std::hypot(q.x, q.y - 0.5), 0.5, 1e-12);
    EXPECT_NEAR(std::hypot(q.x, q.y), std::abs(2 * 0.5 * std::sin(q.dist)), 1e-12);  // chord
  }
  // Backing with κ > 0 goes to the rear-left; the last sample ends the length.
  const auto back = arcSamples(p, {ArcKind::kBackward, 1.0, 0}, 1.2, 0.1);
  EXPECT_LT(back.back().x, 0);
  EXPECT_GT(back.back().y, 0);
  EXPECT_NEAR(back.back().x, std::sin(-1.2), 1e-12);
  EXPECT_NEAR(back.back().dist, 1.2, 1e-12);
  // A point turn: the rover's position, then the two sweep circles at
  // (rover-length − rover-width)/2 = 0.1 m.
  const auto turn = arcSamples(p, {ArcKind::kPointTurn, 0, std::numbers::pi / 2}, 3.0, 0.02);
  EXPECT_EQ(turn.front().x, 0.0);
  EXPECT_EQ(turn.front().y, 0.0);
  for (std::size_t i = 1; i < turn.size(); ++i)
    EXPECT_NEAR(std::hypot(turn[i].x, turn[i].y), 0.1, 1e-12);
  EXPECT_NEAR(turn.back().dist, 0.1 * std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(turn[turn.size() - 2].y, 0.1, 1e-12);  // front swept to the left
}

TEST(GestaltArcs, AnArcThroughAnObstacleIsVetoed) {
  const GestaltParams p = centredParams();
  MapState m = initMap(p, {});
  // Flat ground, a 0.3 m block 1.5 m straight ahead.
  fillDisc(m, 0, 0, 3.2, [](double x, double y) {
    return (std::abs(x - 1.5) < 0.2 && std::abs(y) < 0.2) ? 0.3 : 0.0;
  });
  const GestaltOutput out = gestaltStep(p, m, {}, {}, {10, 0});
  // The rock cell and its configuration-space halo are obstacles.
  EXPECT_EQ(out.map.goodness[test::cellAt(out.map, 1.5, 0.1)], 0);
  EXPECT_EQ(out.map.goodness[test::cellAt(out.map, 1.5 - 0.5, 0.1)], 0);
  const std::size_t straight = 11;
  EXPECT_EQ(out.vetoed[straight], 1);
  EXPECT_EQ(out.hazard.goodness[straight], 0);
  EXPECT_EQ(out.merged.goodness[straight], 0);
  // Sharp turns stay clear of it.
  EXPECT_EQ(out.vetoed[0], 0);
  EXPECT_EQ(out.vetoed[22], 0);
  EXPECT_GT(out.hazard.goodness[0], 100);
  EXPECT_TRUE(out.safe);
  EXPECT_EQ(out.vetoed[out.chosen], 0);
  EXPECT_NE(out.chosen, straight);
  EXPECT_EQ(out.arcs[out.chosen].kind, ArcKind::kForward);
  // Without the rock the straight arc wins. (Data everywhere the arcs and
  // their patches reach, so every hazard vote is 255 and the tie between the
  // straight arc and its neighbours is symmetric.)
  GestaltParams wide = p;
  wide.grid_dist_timeout = 5;
  MapState clear = initMap(wide, {});
  fillDisc(clear, 0, 0, 4.5, flat);
  const GestaltOutput free = gestaltStep(wide, clear, {}, {}, {10, 0});
  EXPECT_EQ(free.hazard.goodness[straight], 255);
  EXPECT_EQ(free.vetoed[straight], 0);
  EXPECT_EQ(free.chosen, straight);
  EXPECT_EQ(free.command, (DriveCommand{ArcKind::kForward, 0.0, 0.35, 0.0}));
  EXPECT_FALSE(free.need_rear_images);
  EXPECT_GE(free.best_forward, 180);
}

TEST(GestaltArcs, MinAllowedGoodnessSetsTheVeto) {
  GestaltParams p = centredParams();
  MapState m = initMap(p, {});
  fillDisc(m, 0, 0, 3.2, [](double x, double y) {
    return (std::abs(x - 1.5) < 0.2 && std::abs(y) < 0.2) ? 0.3 : 0.0;
  });
  p.min_allowed_goodness = 0;  // nothing is below 0: no vetoes
  const GestaltOutput out = gestaltStep(p, m, {}, {}, {10, 0});
  EXPECT_EQ(std::count(out.vetoed.begin(), out.vetoed.end(), 1), 0);
  EXPECT_GT(out.hazard.goodness[11], 0);
}

// Curvature of the forward arc nearest to k.
std::size_t nearestArc(const std::vector<Arc>& arcs, double k, ArcKind kind) {
  std::size_t best = 0;
  double d = 1e9;
  for (std::size_t i = 0; i < arcs.size(); ++i)
    if (arcs[i].kind == kind && std::abs(arcs[i].curvature - k) < d) {
      d = std::abs(arcs[i].curvature - k);
      best = i;
    }
  return best;
}

TEST(GestaltWaypointVotes, PeakOnTheGoalArcWithGaussianSpread) {
  GestaltParams p = centredParams();
  p.vote_index_variance = 4.0;
  const MapState m = initMap(p, {});
  // Goal 10 m away, 15° to the left; tight curves face it after one step.
  const double bearing = 15 * std::numbers::pi / 180;
  const Eigen::Vector2d goal(10 * std::cos(bearing), 10 * std::sin(bearing));
  const GestaltOutput out = gestaltStep(p, m, {}, {}, goal);
  const std::size_t peak = nearestArc(out.arcs, bearing / p.step_length, ArcKind::kForward);
  EXPECT_EQ(peak, 7u);
  EXPECT_EQ(argmax(out.waypoint.goodness, 0, 23), peak);
  for (int i = 0; i < 23; ++i) {
    const double d = i - static_cast<double>(peak);
    EXPECT_EQ(out.waypoint.goodness[i], std::lround(255 * std::exp(-d * d / 8))) << i;
    EXPECT_EQ(out.waypoint.certainty[i], 192);
  }
  // Backward arcs run away from the goal: peak 128.
  EXPECT_EQ(
      *std::max_element(out.waypoint.goodness.begin() + 23, out.waypoint.goodness.begin() + 46),
      128);
  // Point turns sit beyond the hard forward arcs (index −1 and 23).
  EXPECT_EQ(out.waypoint.goodness[46], std::lround(255 * std::exp(-64.0 / 8)));
  EXPECT_EQ(out.waypoint.goodness[47], std::lround(255 * std::exp(-256.0 / 8)));

  // Broad curves: the circle through the goal, curvature 2y/d².
  p.tight_curve_fraction = 0;
  const GestaltOutput broad = gestaltStep(p, m, {}, {}, goal);
  const double k_broad = 2 * goal.y() / goal.squaredNorm();
  EXPECT_EQ(argmax(broad.waypoint.goodness, 0, 23),
            nearestArc(broad.arcs, k_broad, ArcKind::kForward));
  EXPECT_EQ(argmax(broad.waypoint.goodness, 0, 23), 11u);

  // Goal behind (slightly left): backward arcs peak at 255, forward at 128.
  // Facing it in one step needs more than max-curvature, so the forward peak
  // is the left point turn, one index beyond the hardest left arc.
  p.tight_curve_fraction = 1;
  const GestaltOutput behind = gestaltStep(p, m, {}, {}, {-10, 0.5});
  EXPECT_EQ(behind.waypoint.goodness[46], 128);
  EXPECT_EQ(behind.waypoint.goodness[0], std::lround(128 * std::exp(-1.0 / 8)));
  EXPECT_EQ(behind.waypoint.goodness[1], std::lround(128 * std::exp(-4.0 / 8)));
  const std::size_t back_peak =
      nearestArc(behind.arcs, std::atan2(0.5, 10) / p.step_length, ArcKind::kBackward);
  EXPECT_EQ(argmax(behind.waypoint.goodness, 23, 46), back_peak);
  EXPECT_EQ(behind.waypoint.goodness[back_peak], 255);
  EXPECT_GT(behind.arcs[back_peak].curvature, 0);  // backing to the rear-left
}

TEST(GestaltVotes, MergeRule) {
  const GestaltParams p = centredParams();
  MapState m = initMap(p, {});
  fillDisc(m, 0, 0, 1.5, flat);  // known near the rover, unknown farther out
  const GestaltOutput out = gestaltStep(p, m, {}, {}, {10, 2});
  int weighted = 0, minimum = 0;
  for (std::size_t a = 0; a < out.arcs.size(); ++a) {
    const int hg = out.hazard.goodness[a], hc = out.hazard.certainty[a];
    const int wg = out.waypoint.goodness[a], wc = out.waypoint.certainty[a];
    if (hg < 26 || wg < 26) {
      EXPECT_EQ(out.merged.goodness[a], std::min(hg, wg)) << a;
      ++minimum;
    } else {
      EXPECT_EQ(out.merged.goodness[a],
                std::lround(static_cast<double>(hg * hc + wg * wc) / (hc + wc)))
          << a;
      ++weighted;
    }
    EXPECT_EQ(out.merged.certainty[a], std::max(hc, wc));
  }
  EXPECT_GT(weighted, 0);
  EXPECT_EQ(out.chosen, selectArc(out.merged.goodness, out.arcs));
  // All unknown: hazard votes are the unknown goodness 11, below
  // min-vote-goodness, so every merged vote is 11 and the rear cameras are
  // asked for.
  const GestaltOutput blind = gestaltStep(p, initMap(p, {}), {}, {}, {10, 2});
  for (std::size_t a = 0; a < blind.arcs.size(); ++a) {
    EXPECT_EQ(blind.hazard.goodness[a], 11);
    EXPECT_EQ(blind.merged.goodness[a], 11);
  }
  EXPECT_EQ(blind.best_forward, 11);
  EXPECT_TRUE(blind.need_rear_images);
  (void)minimum;
}

TEST(GestaltSelection, MiddleOfTheLongestRun) {
  GestaltParams p;
  p.num_forward_arcs = 7;
  p.num_backward_arcs = 7;
  const std::vector<Arc> arcs = candidateArcs(p);  // 7 + 7 + 2
  auto pick = [&](std::vector<std::uint8_t> v) {
    v.resize(arcs.size(), 0);
    return selectArc(v, arcs);
  };
  // A single maximum.
  EXPECT_EQ(pick({1, 2, 9, 3}), 2u);
  // Runs of 1 and 3: the middle of the run of 3.
  EXPECT_EQ(pick({9, 0, 9, 9, 9, 0, 0}), 3u);
  // An even run: the lower middle.
  EXPECT_EQ(pick({0, 9, 9, 9, 9, 0, 0}), 2u);
  // Equal runs: the first.
  EXPECT_EQ(pick({9, 9, 0, 0, 9, 9, 0}), 0u);
  // Runs do not continue from the forward into the backward arcs: 5–6 and
  // 7–8 are runs of 2, so the backward run of 3 at 10–12 wins.
  EXPECT_EQ(pick({0, 0, 0, 0, 0, 9, 9, 9, 9, 0, 9, 9, 9, 0}), 11u);
  // Point turns stand alone.
  std::vector<std::uint8_t> turns(arcs.size(), 0);
  turns[14] = turns[15] = 9;
  turns[3] = 9;
  EXPECT_EQ(selectArc(turns, arcs), 3u);
  turns[3] = 0;
  EXPECT_EQ(selectArc(turns, arcs), 14u);
  // All equal: the middle of the forward arcs.
  EXPECT_EQ(selectArc(std::vector<std::uint8_t>(arcs.size(), 5), arcs), 3u);
}

TEST(GestaltSelection, BackwardChoiceDrivesBackward) {
  GestaltParams p = centredParams();
  p.grid_dist_timeout = 5;
  MapState m = initMap(p, {});
  fillDisc(m, 0, 0, 4.5, flat);
  const GestaltOutput out = gestaltStep(p, m, {}, {}, {-10, -3});
  ASSERT_EQ(out.arcs[out.chosen].kind, ArcKind::kBackward);
  EXPECT_EQ(out.command.kind, ArcKind::kBackward);
  EXPECT_EQ(out.command.length, -0.35);
  EXPECT_EQ(out.command.curvature, out.arcs[out.chosen].curvature);
  EXPECT_LT(out.command.curvature, 0);  // backing to the rear-right
  EXPECT_EQ(out.work.arcs_created, 48u);
  EXPECT_EQ(out.work.arc_cells_voted, out.work.arc_cells);
  EXPECT_EQ(out.work.votes, 48u);
}

TEST(GestaltSelection, PointTurnWhenEverythingAheadAndBehindIsBlocked) {
  GestaltParams p = centredParams();
  MapState m = initMap(p, {});
  // A ring of rock 0.9 m around the rover: every arc crosses it, a point
  // turn stays inside.
  fillDisc(m, 0, 0, 3.2, [](double x, double y) {
    const double r = std::hypot(x, y);
    return (r > 0.8 && r < 1.0) ? 0.4 : 0.0;
  });
  const GestaltOutput out = gestaltStep(p, m, {}, {}, {10, 3});
  for (std::size_t a = 0; a < 46; ++a) EXPECT_EQ(out.vetoed[a], 1) << a;
  EXPECT_EQ(out.vetoed[46], 0);
  EXPECT_EQ(out.arcs[out.chosen].kind, ArcKind::kPointTurn);
  EXPECT_EQ(out.command, (DriveCommand{ArcKind::kPointTurn, 0, 0, std::numbers::pi / 2}));
  EXPECT_TRUE(out.safe);
}

}  // namespace
}  // namespace ftsim::nav
