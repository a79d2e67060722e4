// Whole GESTALT steps: determinism, work counts, host times, a few cycles of
// driving past a rock.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ftsim/nav/gestalt.h"
#include "nav_test_util.h"

namespace ftsim::nav {
namespace {

using test::Rock;

const std::vector<Rock> kRocks = {
    {2.0, 0.1, 0.3, 0.35}, {3.0, -1.2, 0.25, 0.15}, {1.2, 1.3, 0.2, 0.3}};

GestaltParams sceneParams(double cell) {
  GestaltParams p;
  p.x0 = p.y0 = -4.5;
  p.xN = p.yN = 4.5;
  p.xstep = p.ystep = cell;
  return p;
}

// Two cycles: the second after driving 0.35 m with a slight turn.
GestaltOutput twoCycles(const GestaltParams& p, std::uint64_t seed) {
  vision::Pose a;
  a.z = 0.01;
  vision::Pose b = a;
  b.x = 0.34;
  b.y = 0.05;
  b.yaw = 0.12;
  const Eigen::Vector2d goal(8, 1);
  const GestaltOutput first =
      gestaltStep(p, initMap(p, a), test::scenePoints(a, kRocks, seed), a, goal);
  return gestaltStep(p, first.map, test::scenePoints(b, kRocks, seed + 1), b, goal);
}

TEST(GestaltStep, IsDeterministic) {
  const GestaltParams p = sceneParams(0.2);
  const GestaltOutput x = twoCycles(p, 7);
  const GestaltOutput y = twoCycles(p, 7);
  EXPECT_EQ(canonicalBytes(x), canonicalBytes(y));
  EXPECT_EQ(x.map, y.map);
  EXPECT_EQ(x.work, y.work);
  // Moving the map in (reusing its storage) gives the same bytes.
  vision::Pose a;
  const auto pts = test::scenePoints(a, kRocks, 3);
  const GestaltOutput c = gestaltStep(p, initMap(p, a), pts, a, {8, 1});
  MapState fresh = initMap(p, a);
  const GestaltOutput d = gestaltStep(p, std::move(fresh), pts, a, {8, 1});
  EXPECT_EQ(canonicalBytes(c), canonicalBytes(d));
  // Other noise, other map.
  EXPECT_NE(canonicalBytes(twoCycles(p, 8)), canonicalBytes(x));
  // Host times are measured but not part of the canonical bytes.
  double total = 0;
  for (const double ms : x.host_ms) {
    EXPECT_GE(ms, 0.0);
    total += ms;
  }
  EXPECT_GT(total, 0.0);
}

TEST(GestaltStep, SteersAroundARockAhead) {
  const GestaltParams p = sceneParams(0.2);
  const GestaltOutput out = twoCycles(p, 11);
  EXPECT_TRUE(out.safe);
  EXPECT_FALSE(out.need_rear_images);
  EXPECT_EQ(out.arcs[out.chosen].kind, ArcKind::kForward);
  // The rock at (2.0, 0.1), 0.35 m tall, is an obstacle in the map.
  EXPECT_EQ(out.map.goodness[test::cellAt(out.map, 2.0, 0.1)], 0);
  // The arc straight at it (the rover's heading is 0.12 rad) is vetoed.
  std::size_t straight = 0;
  for (std::size_t a = 0; a < 23; ++a)
    if (std::abs(out.arcs[a].curvature) < 1e-9) straight = a;
  EXPECT_EQ(out.vetoed[straight], 1);
  EXPECT_NE(out.chosen, straight);
}

TEST(GestaltStep, RearImagesCallAgainOnTheSameMap) {
  GestaltParams p = sceneParams(0.2);
  // A goal behind the rover: forward waypoint votes peak at 128 and, with a
  // narrower Gaussian, fall off fast, so the best forward vote stays below
  // min-fwd-threshold.
  p.vote_index_variance = 25;
  vision::Pose pose;
  const Eigen::Vector2d goal(-6, 0.5);
  const MapState m = initMap(p, pose);
  const auto front = test::scenePoints(pose, kRocks, 2);
  const GestaltOutput first = gestaltStep(p, m, front, pose, goal);
  ASSERT_TRUE(first.need_rear_images);
  vision::Pose turned = pose;
  turned.yaw = std::numbers::pi;
  auto both = front;
  for (const auto& q : test::scenePoints(turned, {}, 3))
    both.emplace_back(-q.x(), -q.y(), q.z());  // rear camera points, rover frame
  const GestaltOutput second = gestaltStep(p, m, both, pose, goal);
  EXPECT_EQ(second.map.cycle, first.map.cycle);
  EXPECT_GT(second.work.points_added, first.work.points_added);
  EXPECT_EQ(second.arcs[second.chosen].kind, ArcKind::kBackward);
  EXPECT_TRUE(second.safe);
}

TEST(GestaltWorkCounts, ScaleWithGridResolution) {
  struct Row {
    double cell;
    GestaltWorkCounts w;
  };
  std::vector<Row> rows;
  for (const double cell : {0.5, 0.2, 0.1})
    rows.push_back({cell, twoCycles(sceneParams(cell), 5).work});
  for (const Row& r : rows) {
    const auto cells = static_cast<std::uint64_t>(std::lround(9.0 / r.cell));
    EXPECT_EQ(r.w.grid_cells, cells * cells);
    EXPECT_EQ(r.w.arcs_created, 48u);
    EXPECT_EQ(r.w.votes, 48u);
    EXPECT_EQ(r.w.xyz_points, rows[0].w.xyz_points);  // same points at every resolution
    EXPECT_EQ(r.w.points_added + r.w.points_off_grid, r.w.xyz_points);
    const int radius = sceneParams(r.cell).patchRadiusX();
    const auto patch = static_cast<std::uint64_t>((2 * radius + 1) * (2 * radius + 1));
    EXPECT_EQ(r.w.patch_cells_merged, r.w.useful_cells * patch);
    EXPECT_EQ(r.w.step_cells_compared, r.w.cells_analysed * patch);
    EXPECT_LE(r.w.planes_fitted, r.w.useful_cells);
    EXPECT_EQ(r.w.arc_cells_voted, r.w.arc_cells);
  }
  // Finer cells: more cells, more patch cells per cell, more cells per arc.
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const GestaltWorkCounts& coarse = rows[k - 1].w;
    const GestaltWorkCounts& fine = rows[k].w;
    EXPECT_GT(fine.useful_cells, 3 * coarse.useful_cells);
    EXPECT_GT(fine.patch_cells_merged, 10 * coarse.patch_cells_merged);
    EXPECT_GT(fine.cells_analysed, 3 * coarse.cells_analysed);
    EXPECT_GT(fine.arc_cells, 3 * coarse.arc_cells / 2);
    EXPECT_LT(fine.arc_cells, 4 * coarse.arc_cells);
  }
}

TEST(GestaltStages, LabelsFollowTheSeedTables) {
  EXPECT_EQ(stageLabel(GestaltStage::kInit), "Rover and grid initialization");
  EXPECT_EQ(stageLabel(GestaltStage::kFitPlanes), "Fit planes");
  EXPECT_EQ(stageLabel(GestaltStage::kTraversability), "Traversability analysis");
  EXPECT_EQ(stageLabel(GestaltStage::kPathVotes), "Path votes");
  EXPECT_EQ(stageLabel(GestaltStage::kXyzMap), "Generating float range XYZ map");
  EXPECT_EQ(stageKey(GestaltStage::kAddToGrid), "add_to_grid");
  int n = 0;
  GestaltWorkCounts{}.visit([&](GestaltStage s, const char* key, std::uint64_t) {
    EXPECT_LT(static_cast<std::size_t>(s), kGestaltStageCount) << key;
    ++n;
  });
  EXPECT_EQ(n, 21);
}

}  // namespace
}  // namespace ftsim::nav
