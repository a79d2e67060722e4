// The closed-loop traverse in one process (world → stereo → GESTALT →
// drive): deterministic for a seed, makes progress and stays out of hazards
// on an easy field, stops at the goal (or where its estimate says it is), and
// rejects bad parameters naming the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "ftsim/app/cli.h"
#include "ftsim/app/config.h"
#include "ftsim/base/errors.h"
#include "ftsim/base/file_io.h"
#include "ftsim/base/param_yaml.h"
#include "ftsim/coproc/nav_jobs.h"
#include "ftsim/experiments/simulated_rover.h"
#include "ftsim/rh_proc/traverse.h"

namespace ftsim::rh_proc {
using namespace app;  // NOLINT
namespace {

// A sparse Phoenix-like field (k = 0.02) along the default 17 m diagonal.
world::ScenarioParams easyScenario(std::uint64_t seed) {
  world::ScenarioParams s;
  s.name = "easy";
  s.rock_abundance = 0.02;
  s.seed = seed;
  return s;
}

struct TraverseRun {
  TraverseSummary summary;
  std::vector<CycleRecord> records;
};

TraverseRun traverse(const world::ScenarioParams& s, int cycles) {
  TraverseParams tp;
  tp.max_cycles = cycles;
  tp.picture_every = 0;
  InProcessComputer computer;
  experiments::YardTraverse t(s, world::WorldParams{}, nav::GestaltParams{}, tp, computer,
                              experiments::masterOnlyModels());
  TraverseRun r;
  r.summary = t.run();
  r.records = t.records();
  return r;
}

TEST(Traverse, IsDeterministicForASeed) {
  const TraverseRun a = traverse(easyScenario(3), 5), b = traverse(easyScenario(3), 5);
  ASSERT_EQ(a.records.size(), b.records.size());
  ASSERT_EQ(a.records.size(), 5u);
  for (std::size_t i = 0; i < a.records.size(); ++i) {
    SCOPED_TRACE(i);
    const CycleRecord &x = a.records[i], &y = b.records[i];
    EXPECT_EQ(x.chosen, y.chosen);
    EXPECT_EQ(x.merged.goodness, y.merged.goodness);
    EXPECT_EQ(x.hazard.goodness, y.hazard.goodness);
    EXPECT_EQ(x.stereo_points, y.stereo_points);
    EXPECT_EQ(x.gestalt_points, y.gestalt_points);
    // Bit-identical poses (not merely close).
    EXPECT_EQ(x.true_after.x, y.true_after.x);
    EXPECT_EQ(x.true_after.y, y.true_after.y);
    EXPECT_EQ(x.true_after.yaw, y.true_after.yaw);
    EXPECT_EQ(x.estimate_after.x, y.estimate_after.x);
  }
  EXPECT_EQ(a.summary.path_length, b.summary.path_length);
  // Another seed is another world: some record differs.
  const TraverseRun c = traverse(easyScenario(4), 5);
  bool differs = false;
  for (std::size_t i = 0; i < c.records.size(); ++i)
    differs |= c.records[i].stereo_points != a.records[i].stereo_points;
  EXPECT_TRUE(differs);
}

TEST(Traverse, MakesProgressOnAnEasyFieldWithoutHazards) {
  const world::ScenarioParams s = easyScenario(5);
  const double start = std::hypot(s.goal[0] - s.start[0], s.goal[1] - s.start[1]);
  const TraverseRun r = traverse(s, 12);
  EXPECT_EQ(r.summary.hazards, 0u);
  ASSERT_EQ(r.records.size(), 12u);
  // 12 steps of 0.35 m could close 4.2 m; demand well over half of it.
  EXPECT_LT(r.summary.final_distance, start - 2.5);
  int safe = 0;
  for (const auto& rec : r.records) safe += rec.safe;
  EXPECT_EQ(safe, 12);
  // Every cycle imaged, kept points for GESTALT and drove.
  for (const auto& rec : r.records) {
    EXPECT_GT(rec.gestalt_points, 1000u);
    EXPECT_LE(rec.gestalt_points + rec.points_self_masked + rec.points_out_of_range,
              rec.stereo_points);
  }
}

TEST(Traverse, StopsAtTheGoalOrWhereItsEstimateSaysItArrived) {
  world::ScenarioParams s = easyScenario(6);
  // A goal 2 m straight ahead of the start pose.
  const double yaw = s.startYaw();
  s.goal = {s.start[0] + 2.0 * std::cos(yaw), s.start[1] + 2.0 * std::sin(yaw)};
  const TraverseRun r = traverse(s, 30);
  EXPECT_LT(r.summary.cycles, 12);
  // Reached is the truth within tolerance; otherwise it stopped because its
  // estimate said so.
  if (r.summary.end == TraverseEnd::kReachedGoal) {
    EXPECT_LE(r.summary.final_distance, s.goal_tolerance);
  } else {
    EXPECT_EQ(r.summary.end, TraverseEnd::kArrivedOffGoal);
    EXPECT_LE(r.summary.final_estimated_distance, s.goal_tolerance);
    EXPECT_GT(r.summary.final_distance, s.goal_tolerance);
  }
  EXPECT_TRUE(r.summary.final_distance <= s.goal_tolerance ||
              r.summary.final_estimated_distance <= s.goal_tolerance);
  // The true distance differs from the estimate by the odometry error.
  const CycleRecord& last = r.records.back();
  EXPECT_NEAR(r.summary.final_distance, last.distance_to_goal, 1e-12);
  EXPECT_LE(std::abs(r.summary.final_distance - r.summary.final_estimated_distance),
            last.odometry_error + 1e-9);
}

// `ftsim world drive` with the commands a traverse drove, on its scenario,
// puts the rover where the traverse did: both draw slip from
// world::slipSeed.
TEST(Traverse, WorldDriveOfItsCommandsSlipsTheSameWay) {
  const world::ScenarioParams s = easyScenario(3);
  const TraverseRun r = traverse(s, 4);
  ASSERT_EQ(r.records.size(), 4u);
  std::string motions;
  for (const CycleRecord& rec : r.records) {
    char line[128];
    if (rec.command.kind == nav::ArcKind::kPointTurn)
      std::snprintf(line, sizeof line, "turn %.17g\n", rec.command.turn / (std::numbers::pi / 180));
    else
      std::snprintf(line, sizeof line, "arc %.17g %.17g\n", rec.command.curvature,
                    rec.command.length);
    motions += line;
  }
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ftsim_slip_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  writeFileAtomically((dir / "scenario.yaml").string(), dumpParams(s));
  writeFileAtomically((dir / "motions.txt").string(), motions);
  std::ostringstream out, err;
  const int code = runCli({"world", "drive", "--scenario", (dir / "scenario.yaml").string(),
                           "--motions", (dir / "motions.txt").string(), "--json"},
                          out, err);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(code, 0) << err.str();
  std::istringstream lines(out.str());
  auto field = [](const std::string& l, const std::string& key) {
    const std::size_t at = l.find("\"" + key + "\":");
    EXPECT_NE(at, std::string::npos) << key << " in " << l;
    return std::stod(l.substr(at + key.size() + 3));
  };
  std::string l;
  double slip_total = 0;
  for (const CycleRecord& rec : r.records) {
    ASSERT_TRUE(std::getline(lines, l));
    SCOPED_TRACE(l);
    EXPECT_NEAR(field(l, "true_x"), rec.true_after.x, 1e-9);
    EXPECT_NEAR(field(l, "true_y"), rec.true_after.y, 1e-9);
    EXPECT_NEAR(field(l, "true_yaw_deg") * std::numbers::pi / 180, rec.true_after.yaw, 1e-9);
    EXPECT_NEAR(field(l, "odo_x"), rec.estimate_after.x, 1e-9);
    EXPECT_NEAR(field(l, "odo_y"), rec.estimate_after.y, 1e-9);
    slip_total += std::abs(field(l, "slip"));
  }
  EXPECT_GT(slip_total, 0);  // there was slip to agree on
}

TEST(Traverse, BadParametersAreRejectedNamingTheKey) {
  struct Case {
    const char* set;
    const char* key;
  };
  for (const Case& c : {Case{"traverse.max-cycles=0", "traverse.max-cycles"},
                        Case{"traverse.camera=mast", "traverse.camera"},
                        Case{"traverse.rear-camera=front", "traverse.rear-camera"},
                        Case{"traverse.max-point-range=-1", "traverse.max-point-range"},
                        Case{"traverse.stereo.window=8", "traverse.stereo.window"},
                        Case{"traverse.picture-every=-2", "traverse.picture-every"}}) {
    SCOPED_TRACE(c.set);
    try {
      loadConfig(std::nullopt, {c.set});
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.key), std::string::npos) << e.what();
    }
  }
}

TEST(MasterState, DigestCoversTheMapThePoseEstimateAndTheCycle) {
  MasterState a;
  a.map = nav::initMap(nav::GestaltParams{}, vision::Pose{});
  const voter::Digest d0 = a.digest();
  EXPECT_EQ(MasterState(a).digest(), d0);
  MasterState b = a;
  b.map.moments[b.map.moments.size() / 2].sz += 0.01;
  EXPECT_NE(b.digest(), d0);
  MasterState c = a;
  c.estimate.yaw = std::nextafter(c.estimate.yaw, 1.0);
  EXPECT_NE(c.digest(), d0);
  MasterState e = a;
  ++e.cycle;
  EXPECT_NE(e.digest(), d0);
}

// The seam a master-state injector uses: a hook sees the state at the start
// of every cycle. Changing the map there changes that cycle's state digest
// against the golden run's (and the cycles before it stay equal).
TEST(MasterState, AStateHookChangeShowsInTheCyclesDigest) {
  TraverseParams tp;
  tp.max_cycles = 3;
  tp.picture_every = 0;
  auto run = [&](bool corrupt) {
    InProcessComputer computer;
    experiments::YardTraverse t(easyScenario(3), world::WorldParams{}, nav::GestaltParams{}, tp,
                                computer, experiments::masterOnlyModels());
    if (corrupt)
      t.flight().setStateHook([](int cycle, MasterState& s) {
        if (cycle != 1) return;
        // Raise the best-observed cell by 30 cm (an upset in its z sum).
        auto best = std::max_element(s.map.moments.begin(), s.map.moments.end(),
                                     [](const auto& a, const auto& b) { return a.n < b.n; });
        best->sz += 0.3 * best->n;
      });
    t.run();
    return t.records();
  };
  const auto golden = run(false), faulty = run(true);
  ASSERT_EQ(golden.size(), 3u);
  ASSERT_GE(faulty.size(), 2u);  // the bump may well end it early
  EXPECT_EQ(faulty[0].state_digest, golden[0].state_digest);
  EXPECT_NE(faulty[1].state_digest, golden[1].state_digest);
  // Mission time runs on across cycles.
  EXPECT_EQ(golden[1].start, golden[0].end);
  EXPECT_GT(golden[2].end, golden[2].start);
}

}  // namespace
}  // namespace ftsim::rh_proc
