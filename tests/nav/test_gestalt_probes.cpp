// gestaltStep's stage boundaries: no probes change nothing, a probe sees
// every documented boundary in order with per-cell / per-arc sizes, and a bit
// flipped in a live buffer flows into the result, the same way each time.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ftsim/nav/gestalt.h"
#include "nav_test_util.h"

namespace ftsim::nav {
namespace {

namespace gs = gestalt_stage;

const std::vector<test::Rock> kRocks = {{2.0, 0.1, 0.3, 0.35}, {3.0, -1.2, 0.25, 0.15}};

GestaltParams params() {
  GestaltParams p;
  p.x0 = p.y0 = -4.5;
  p.xN = p.yN = 4.5;
  p.xstep = p.ystep = 0.2;
  return p;
}

GestaltOutput stepWith(const StageProbes& probes) {
  const GestaltParams p = params();
  vision::Pose a;
  a.z = 0.01;
  return gestaltStep(p, initMap(p, a), test::scenePoints(a, kRocks, 5), a, {8, 1}, probes);
}

TEST(GestaltProbes, EmptyOrReadOnlyProbesLeaveTheResultBitIdentical) {
  const GestaltParams p = params();
  vision::Pose a;
  a.z = 0.01;
  const auto golden =
      canonicalBytes(gestaltStep(p, initMap(p, a), test::scenePoints(a, kRocks, 5), a, {8, 1}));
  EXPECT_EQ(canonicalBytes(stepWith(StageProbes{})), golden);
  int calls = 0;
  EXPECT_EQ(canonicalBytes(stepWith(StageProbes([&](const StageBuffer&) { ++calls; }))), golden);
  EXPECT_EQ(calls, 13);  // the boundaries of the table in gestalt.h
}

TEST(GestaltProbes, ProbeSeesEveryStageInOrderWithTheBufferSizes) {
  const GestaltParams p = params();
  const std::size_t cells = static_cast<std::size_t>(p.xelts()) * p.yelts();
  std::vector<std::pair<std::string, std::string>> seen;
  const GestaltOutput out = stepWith(StageProbes([&](const StageBuffer& b) {
    seen.emplace_back(b.stage, b.buffer);
    EXPECT_EQ(b.index, -1);
    EXPECT_EQ(b.bytes.size(), b.valueBytes());
    std::size_t per = 1;
    if (b.buffer == gs::kMoments) {
      EXPECT_EQ(b.element, StageElement::kF64);
      per = sizeof(CellMoments);
    } else if (b.buffer == gs::kIdle) {
      EXPECT_EQ(b.element, StageElement::kU32);
      per = 4;
    } else {
      EXPECT_EQ(b.element, StageElement::kU8);
    }
    const std::size_t n = b.stage == gs::kPathVotes ? candidateArcs(p).size() : cells;
    EXPECT_EQ(b.valueBytes(), n * per) << b.stage << "/" << b.buffer;
  }));
  const std::vector<std::pair<std::string, std::string>> want = {
      {"init", "moments"},
      {"add_to_grid", "moments"},
      {"add_to_grid", "idle"},
      {"traversability", "goodness"},
      {"traversability", "certainty"},
      {"traversability", "unknown"},
      {"path_votes", "hazard-goodness"},
      {"path_votes", "hazard-certainty"},
      {"path_votes", "waypoint-goodness"},
      {"path_votes", "waypoint-certainty"},
      {"path_votes", "merged-goodness"},
      {"path_votes", "merged-certainty"},
      {"path_votes", "vetoed"}};
  EXPECT_EQ(seen, want);
  EXPECT_GT(out.work.points_added, 1000u);
}

// Flips bit `bit` of value byte `at` of stage/buffer.
StageProbes flipper(std::string_view stage, std::string_view buffer, std::size_t at, int bit) {
  return StageProbes([=](const StageBuffer& b) {
    if (b.stage == stage && b.buffer == buffer) b.bytes[b.offsetOf(at)] ^= std::byte(1u << bit);
  });
}

TEST(GestaltProbes, ABitFlippedAtAStageChangesTheResultDeterministically) {
  const GestaltOutput golden = stepWith(StageProbes::none());
  const auto chosen = golden.chosen;
  ASSERT_GE(golden.merged.goodness[chosen], 128);
  // The chosen arc's merged vote loses its top bit: the step picks another.
  const GestaltOutput a = stepWith(flipper(gs::kPathVotes, gs::kMergedGoodness, chosen, 7));
  EXPECT_NE(canonicalBytes(a), canonicalBytes(golden));
  EXPECT_EQ(a.merged.goodness[chosen], golden.merged.goodness[chosen] - 128);
  EXPECT_EQ(canonicalBytes(a),
            canonicalBytes(stepWith(flipper(gs::kPathVotes, gs::kMergedGoodness, chosen, 7))));
  // A moment of a cell with data, before the plane fits: the map and the
  // analysis change.
  const std::size_t cell = test::cellAt(golden.map, 2.0, 0.1);
  ASSERT_GT(golden.map.moments[cell].n, 0);
  const std::size_t sz = cell * sizeof(CellMoments) + 3 * sizeof(double) + 6;  // Σz, a high byte
  const GestaltOutput b = stepWith(flipper(gs::kAddToGrid, gs::kMoments, sz, 4));
  EXPECT_NE(b.map.moments[cell], golden.map.moments[cell]);
  EXPECT_NE(canonicalBytes(b), canonicalBytes(golden));
  EXPECT_EQ(canonicalBytes(b),
            canonicalBytes(stepWith(flipper(gs::kAddToGrid, gs::kMoments, sz, 4))));
}

}  // namespace
}  // namespace ftsim::nav
